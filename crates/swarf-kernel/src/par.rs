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

/// Rows handed to one task at the least; below this the work runs sequentially.
const GRAIN: usize = 512;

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
    assert!(!offsets.is_empty(), "offsets must hold n + 1 entries");
    let n = offsets.len() - 1;
    assert_eq!(offsets[0], 0, "offsets must start at 0");
    assert_eq!(offsets[n], data.len(), "offsets must end at data.len()");
    match par {
        Par::Seq => rows_seq(offsets, data, 0, n, f),
        Par::Rayon => rows_par(offsets, data, 0, n, f),
    }
}

fn rows_seq<T, F>(offsets: &[usize], data: &mut [T], lo: usize, hi: usize, f: &F)
where
    F: Fn(usize, &mut [T]),
{
    let base = offsets[lo];
    for i in lo..hi {
        f(i, &mut data[offsets[i] - base..offsets[i + 1] - base]);
    }
}

fn rows_par<T, F>(offsets: &[usize], data: &mut [T], lo: usize, hi: usize, f: &F)
where
    T: Send,
    F: Fn(usize, &mut [T]) + Sync,
{
    if hi - lo <= GRAIN {
        return rows_seq(offsets, data, lo, hi, f);
    }
    let mid = lo + (hi - lo) / 2;
    let (left, right) = data.split_at_mut(offsets[mid] - offsets[lo]);
    join(|| rows_par(offsets, left, lo, mid, f), || rows_par(offsets, right, mid, hi, f));
}

/// Calls `f(i, &mut out[i])` for every `i`, in parallel with [`Par::Rayon`].
pub fn for_each_mut<T, F>(out: &mut [T], par: Par, f: F)
where
    T: Send,
    F: Fn(usize, &mut T) + Sync + Send,
{
    match par {
        Par::Seq => out.iter_mut().enumerate().for_each(|(i, o)| f(i, o)),
        Par::Rayon => out.par_iter_mut().with_min_len(GRAIN).enumerate().for_each(|(i, o)| f(i, o)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
