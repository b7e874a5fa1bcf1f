//! Explicit parallelism, as an argument rather than a global switch.

use rayon::join;
use rayon::prelude::*;

/// How a loop over particles runs. Every function taking a `Par` gives bit-identical results
/// for both values and for any number of rayon threads: each particle writes only its own
/// output, and no floating-point reduction depends on how the work is split.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Par {
    /// One thread, in index order.
    Seq,
    /// Rayon's current thread pool.
    #[default]
    Rayon,
}

impl Par {
    /// The fewest items one rayon job of a loop over particles takes: `grain` with
    /// [`Par::Rayon`], all of them with [`Par::Seq`] (one job, run in index order). For the
    /// loops that zip several arrays in rayon directly: `.with_min_len(par.min_len(g))`.
    pub fn min_len(self, grain: usize) -> usize {
        match self {
            Par::Seq => usize::MAX,
            Par::Rayon => grain.max(1),
        }
    }
}

/// Rows handed to one task at the least; below this the work runs sequentially.
pub(crate) const GRAIN: usize = 512;

/// Items handed to one task at the most, for `with_max_len` on a parallel loop over
/// particles. Left to itself, rayon cuts a loop into about two pieces a thread and splits
/// a piece again only when another thread steals it, so a thread that finishes early may
/// wait for the other's last quarter of the particles (the plastic ones cost several times
/// an elastic one). Pieces of at most this many leave it at most one piece to wait for.
pub const TASK_LEN: usize = 1024;

/// Runs `f` on a worker thread of rayon's current pool and returns what it returns (at
/// once, on the calling thread, when that is a worker already). A time loop that calls
/// parallel loops step after step should run this way: a parallel loop called from
/// outside the pool hands its work to the pool and sleeps until a worker wakes it, at
/// every call, where a loop called from a worker shares the work with the others and
/// takes part in it.
pub fn in_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    rayon::scope(|_| f())
}

/// Calls `f(i, row_i)` for every row `i` of a compressed-row array: row `i` is
/// `data[offsets[i]..offsets[i + 1]]`. With [`Par::Rayon`] the rows are split recursively
/// between tasks; each call sees only its own row, so no locks or atomics are needed.
///
/// `offsets` must be non-decreasing, start at 0 and end at `data.len()`.
pub fn for_each_row_mut<T, F>(offsets: &[usize], data: &mut [T], par: Par, f: &F)
where
    T: Send,
    F: Fn(usize, &mut [T]) + Sync,
{
    // `()` items take no memory.
    let mut none = vec![(); offsets.len().saturating_sub(1)];
    for_each_row_mut_with(offsets, data, &mut none, par, &|i, row: &mut [T], _: &mut ()| f(i, row));
}

/// As [`for_each_row_mut`], with each row's own item of `items` as well:
/// `f(i, row_i, &mut items[i])`.
pub fn for_each_row_mut_with<T, U, F>(offsets: &[usize], data: &mut [T], items: &mut [U], par: Par, f: &F)
where
    T: Send,
    U: Send,
    F: Fn(usize, &mut [T], &mut U) + Sync,
{
    assert!(!offsets.is_empty(), "offsets must hold n + 1 entries");
    let n = offsets.len() - 1;
    assert_eq!(offsets[0], 0, "offsets must start at 0");
    assert_eq!(offsets[n], data.len(), "offsets must end at data.len()");
    assert_eq!(items.len(), n, "one item per row");
    match par {
        Par::Seq => rows_with_seq(offsets, data, items, 0, f),
        Par::Rayon => rows_with_par(offsets, data, items, 0, f),
    }
}

fn rows_with_seq<T, U, F>(offsets: &[usize], data: &mut [T], items: &mut [U], lo: usize, f: &F)
where
    F: Fn(usize, &mut [T], &mut U),
{
    let base = offsets[lo];
    for (k, item) in items.iter_mut().enumerate() {
        let i = lo + k;
        f(i, &mut data[offsets[i] - base..offsets[i + 1] - base], item);
    }
}

fn rows_with_par<T, U, F>(offsets: &[usize], data: &mut [T], items: &mut [U], lo: usize, f: &F)
where
    T: Send,
    U: Send,
    F: Fn(usize, &mut [T], &mut U) + Sync,
{
    if items.len() <= GRAIN {
        return rows_with_seq(offsets, data, items, lo, f);
    }
    let mid = lo + items.len() / 2;
    let (left, right) = data.split_at_mut(offsets[mid] - offsets[lo]);
    let (il, ir) = items.split_at_mut(mid - lo);
    join(|| rows_with_par(offsets, left, il, lo, f), || rows_with_par(offsets, right, ir, mid, f));
}

/// Calls `f(i, &mut out[i])` for every `i`, in parallel with [`Par::Rayon`].
pub fn for_each_mut<T, F>(out: &mut [T], par: Par, f: F)
where
    T: Send,
    F: Fn(usize, &mut T) + Sync + Send,
{
    match par {
        Par::Seq => out.iter_mut().enumerate().for_each(|(i, o)| f(i, o)),
        Par::Rayon => {
            out.par_iter_mut().with_min_len(GRAIN).with_max_len(TASK_LEN).enumerate().for_each(|(i, o)| f(i, o))
        }
    }
}

/// Indices summed in order by one task of [`fixed_sum`].
const SUM_CHUNK: usize = 2048;

/// Σ_{i < n} f(i), for K sums at once, over a summation tree fixed by `n` alone: ranges of
/// at most 2048 indices are summed in order and halves are added pairwise. The result
/// is the same to the bit for both values of `par` and any number of threads.
pub fn fixed_sum<const K: usize, F>(n: usize, par: Par, f: F) -> [f64; K]
where
    F: Fn(usize) -> [f64; K] + Sync,
{
    // `()` items take no memory.
    let mut none = vec![(); n];
    sum_range_mut(0, &mut none, par, &|i, _: &mut ()| f(i))
}

/// As [`fixed_sum`], with each index's own element of `out` to write: returns
/// `Σ_i f(i, &mut out[i])` over the same tree as `fixed_sum(out.len(), …)`, so the same bits,
/// while `f` also fills `out` (a pass that writes a per-particle result and sums a total).
pub fn fixed_sum_mut<const K: usize, T, F>(out: &mut [T], par: Par, f: F) -> [f64; K]
where
    T: Send,
    F: Fn(usize, &mut T) -> [f64; K] + Sync,
{
    sum_range_mut(0, out, par, &f)
}

fn sum_range_mut<const K: usize, T, F>(lo: usize, out: &mut [T], par: Par, f: &F) -> [f64; K]
where
    T: Send,
    F: Fn(usize, &mut T) -> [f64; K] + Sync,
{
    if out.len() <= SUM_CHUNK {
        let mut acc = [0.0; K];
        for (k, o) in out.iter_mut().enumerate() {
            let v = f(lo + k, o);
            for c in 0..K {
                acc[c] += v[c];
            }
        }
        return acc;
    }
    // A split point on a chunk boundary, from the length alone.
    let half = out.len().div_ceil(SUM_CHUNK) / 2 * SUM_CHUNK;
    let (left, right) = out.split_at_mut(half);
    let (a, b) = match par {
        Par::Seq => (sum_range_mut(lo, left, par, f), sum_range_mut(lo + half, right, par, f)),
        Par::Rayon => join(|| sum_range_mut(lo, left, par, f), || sum_range_mut(lo + half, right, par, f)),
    };
    std::array::from_fn(|k| a[k] + b[k])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn in_pool_runs_on_a_worker_and_returns_its_value() {
        // From outside the pool: on one of its workers.
        assert_eq!(rayon::current_thread_index(), None);
        let (index, sum) = in_pool(|| (rayon::current_thread_index(), fixed_sum(10_000, Par::Rayon, |i| [i as f64])));
        assert!(index.is_some_and(|k| k < rayon::current_num_threads()), "ran on {index:?}");
        assert_eq!(sum, [49_995_000.0]);
        // From a worker: in place.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("a pool");
        let (outer, inner) = pool.install(|| (rayon::current_thread_index(), in_pool(rayon::current_thread_index)));
        assert_eq!(outer, inner);
    }

    #[test]
    fn fixed_sum_mut_has_the_bits_of_fixed_sum_and_writes_every_element() {
        let f = |i: usize| [1.0 / (1.0 + i as f64), (i as f64).sin() * 1e-3];
        for n in [0, 1, 2047, 2048, 2049, 100_003] {
            let reference = fixed_sum(n, Par::Seq, f);
            for par in [Par::Seq, Par::Rayon] {
                let mut out = vec![usize::MAX; n];
                let sum = fixed_sum_mut(&mut out, par, |i, o| {
                    *o = i;
                    f(i)
                });
                assert_eq!(sum.map(f64::to_bits), reference.map(f64::to_bits), "n = {n}, {par:?}");
                assert!(out.iter().enumerate().all(|(i, &o)| o == i), "n = {n}, {par:?}");
            }
        }
    }

    #[test]
    fn every_row_is_visited_once_with_its_own_slice() {
        let n = 3000;
        let mut offsets = vec![0usize];
        for i in 0..n {
            offsets.push(offsets[i] + (i * 7919) % 13);
        }
        for par in [Par::Seq, Par::Rayon] {
            let mut data = vec![usize::MAX; offsets[n]];
            for_each_row_mut(&offsets, &mut data, par, &|i, row| {
                for v in row.iter_mut() {
                    assert_eq!(*v, usize::MAX);
                    *v = i;
                }
            });
            for i in 0..n {
                assert!(data[offsets[i]..offsets[i + 1]].iter().all(|&v| v == i));
            }
        }
    }

    #[test]
    fn fixed_sum_is_the_same_on_any_thread_count() {
        let f = |i: usize| [1.0 / (1.0 + i as f64), (i as f64).sin() * 1e-3, 1.0];
        let n = 100_003;
        let seq = fixed_sum(n, Par::Seq, f);
        for threads in [1, 2, 3, 7] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let par = pool.install(|| fixed_sum(n, Par::Rayon, f));
            assert_eq!(seq.map(f64::to_bits), par.map(f64::to_bits), "{threads} threads");
        }
        assert_eq!(seq[2], n as f64);
        let serial: f64 = (0..n).map(|i| f(i)[0]).sum();
        assert!((seq[0] - serial).abs() < 1e-12 * serial, "{} against {serial}", seq[0]);
        assert_eq!(fixed_sum::<1, _>(0, Par::Rayon, |_| [1.0]), [0.0]);
    }
}
