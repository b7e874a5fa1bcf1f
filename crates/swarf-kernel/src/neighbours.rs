//! Cell-list neighbour search with compressed-row output and per-pair geometry.
//!
//! Particles are binned into a uniform grid of cells no smaller than the search radius and
//! sorted by cell with a counting sort, so each particle's candidates lie in the 3^d cells
//! around its own. Each particle's neighbours are stored in increasing index order: the list
//! is then a pure function of the positions, whether it was rebuilt this step or filtered
//! from a list built earlier with a skin, and whatever the number of threads.

use crate::par::{GRAIN, Par, TASK_LEN, for_each_mut, for_each_row_mut, for_each_row_mut_with};
use rayon::prelude::*;
use wide::f64x4;

use crate::{LaneKernel, Vector};

/// One neighbour j of a particle i, with the kernel values every operator needs. The
/// offset r_ji = x_j − x_i is not stored (24 bytes a pair instead of 40): the list keeps the
/// positions its pairs were formed at, and [`NeighbourList::rji`] recomputes it with the
/// same bits.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pair {
    /// W(r) [m⁻ᵈ].
    pub w: f64,
    /// F(r) = −W'(r)/r ≥ 0 [m⁻ᵈ⁻²], so that ∇W_ij = F r_ji.
    pub f: f64,
    /// Index of the neighbour j.
    pub j: u32,
}

impl Pair {
    /// The neighbour's index as `usize`.
    #[inline]
    pub fn j(&self) -> usize {
        self.j as usize
    }
}

/// The neighbours of one particle without their kernel values: the candidates within the
/// search radius, in order, padded to a whole number of fours with copies of the last (so
/// that every group of four loads whole; the padded lanes are not neighbours). For a pass
/// that forms W and F itself from the r² it computes anyway.
#[derive(Clone, Copy, Debug)]
pub struct Kept<'a> {
    len: usize,
    j: &'a [u32],
}

impl<'a> Kept<'a> {
    /// The number of neighbours (the padding left out).
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }
    /// Whether there is no neighbour.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// The neighbours' indices, padded.
    #[inline]
    pub fn j(&self) -> &'a [u32] {
        self.j
    }
}

/// One particle's row of pairs as three arrays, for passes that take four pairs at a time:
/// pair k is (`kept().j()[k]`, `w()[k]`, `f()[k]`), each array padded as [`Kept`] is.
#[derive(Clone, Copy, Debug)]
pub struct Row<'a> {
    kept: Kept<'a>,
    w: &'a [f64],
    f: &'a [f64],
}

impl<'a> Row<'a> {
    /// The row of the first `len` entries of the arrays, which hold at least `len` rounded
    /// up to a multiple of four.
    #[inline]
    fn new(len: usize, j: &'a [u32], w: &'a [f64], f: &'a [f64]) -> Self {
        let padded = len.next_multiple_of(4);
        Self { kept: Kept { len, j: &j[..padded] }, w: &w[..padded], f: &f[..padded] }
    }
    /// The neighbours' indices and their number.
    #[inline]
    pub fn kept(&self) -> Kept<'a> {
        self.kept
    }
    /// W_ij [m⁻ᵈ], padded.
    #[inline]
    pub fn w(&self) -> &'a [f64] {
        self.w
    }
    /// F_ij [m⁻ᵈ⁻²], padded.
    #[inline]
    pub fn f(&self) -> &'a [f64] {
        self.f
    }
    /// The pairs in order, without the padding.
    pub fn pairs(&self) -> impl Iterator<Item = Pair> + 'a {
        let (j, w, f) = (self.kept.j, self.w, self.f);
        (0..self.kept.len).map(move |k| Pair { w: w[k], f: f[k], j: j[k] })
    }
}

/// The most pairs a row formed in a fixed buffer holds (longer rows take the long path).
const SHORT: usize = 64;

/// A row of at most [`SHORT`] pairs as the three arrays of a [`Row`], aligned to a cache
/// line so that no group of four W or F values straddles two.
#[derive(Clone, Debug)]
#[repr(C, align(64))]
struct ShortRow {
    w: [f64; SHORT],
    f: [f64; SHORT],
    j: [u32; SHORT],
}

impl ShortRow {
    fn new() -> Self {
        Self { j: [0; SHORT], w: [0.0; SHORT], f: [0.0; SHORT] }
    }
}

/// A row of any length as the three arrays of a [`Row`] (grown once, then reused).
#[derive(Clone, Debug, Default)]
struct LongRow {
    j: Vec<u32>,
    w: Vec<f64>,
    f: Vec<f64>,
}

impl LongRow {
    fn clear(&mut self) {
        self.j.clear();
        self.w.clear();
        self.f.clear();
    }
    fn push(&mut self, p: Pair) {
        self.j.push(p.j);
        self.w.push(p.w);
        self.f.push(p.f);
    }
    /// Pads to a whole number of fours and returns the row.
    fn row(&mut self) -> Row<'_> {
        let len = self.j.len();
        if let Some(&last) = self.j.last() {
            let (w, f) = (self.w[len - 1], self.f[len - 1]);
            let padded = len.next_multiple_of(4);
            self.j.resize(padded, last);
            self.w.resize(padded, w);
            self.f.resize(padded, f);
        }
        Row::new(len, &self.j, &self.w, &self.f)
    }
}

/// Every particle's neighbours inside the kernel support, the particle itself excluded, in
/// compressed rows: the neighbours of `i` are `pairs[offsets[i]..offsets[i + 1]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct NeighbourList<const D: usize> {
    offsets: Vec<usize>,
    pairs: Vec<Pair>,
    /// The positions the pairs were formed at \[m\].
    x: Vec<Vector<D>>,
}

impl<const D: usize> Default for NeighbourList<D> {
    /// The empty list of [`new`](Self::new).
    fn default() -> Self {
        Self::new()
    }
}

impl<const D: usize> NeighbourList<D> {
    /// An empty list, to be filled by [`NeighbourSearch::update`].
    pub fn new() -> Self {
        Self { offsets: vec![0], pairs: Vec::new(), x: Vec::new() }
    }
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }
    /// True when the list holds no particle.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Total number of (ordered) pairs.
    pub fn num_pairs(&self) -> usize {
        self.pairs.len()
    }
    /// The neighbours of particle `i`, in increasing index order.
    #[inline]
    pub fn neighbours(&self, i: usize) -> &[Pair] {
        &self.pairs[self.offsets[i]..self.offsets[i + 1]]
    }
    /// The positions the pairs were formed at \[m\], one per particle.
    pub fn positions(&self) -> &[Vector<D>] {
        &self.x
    }
    /// r_ji = x_j − x_i of the pair `p` of particle `i` \[m\].
    #[inline]
    pub fn rji(&self, i: usize, p: &Pair) -> Vector<D> {
        self.x[p.j()] - self.x[i]
    }
    /// r = |r_ji| \[m\]: the distance the kernel was evaluated at, with its bits.
    #[inline]
    pub fn r(&self, i: usize, p: &Pair) -> f64 {
        self.rji(i, p).norm()
    }
    /// ∇W_ij = ∇_{x_i} W(|x_i − x_j|) = F r_ji [m⁻ᵈ⁻¹]; it points from i towards j.
    #[inline]
    pub fn grad_w(&self, i: usize, p: &Pair) -> Vector<D> {
        self.rji(i, p) * p.f
    }
    /// The unit vector e = r_ji / r from i to j; zero for coincident particles.
    #[inline]
    pub fn e(&self, i: usize, p: &Pair) -> Vector<D> {
        let rji = self.rji(i, p);
        let r = rji.norm();
        if r > 0.0 { rji / r } else { Vector::<D>::zeros() }
    }
    /// Row offsets, `len() + 1` entries.
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }
    /// All pairs, row after row.
    pub fn pairs(&self) -> &[Pair] {
        &self.pairs
    }
    /// A list of the particles at `x` with no neighbours.
    pub fn empty(x: &[Vector<D>]) -> Self {
        Self { offsets: vec![0; x.len() + 1], pairs: Vec::new(), x: x.to_vec() }
    }
    /// Builds a list from explicit rows (for tests and for codes with their own search).
    /// The geometry of each pair is computed from `x` and `kernel`.
    pub fn from_rows<K: LaneKernel<D>>(x: &[Vector<D>], rows: &[Vec<usize>], kernel: &K) -> Self {
        assert_eq!(x.len(), rows.len());
        let mut nl = Self::new();
        for (i, row) in rows.iter().enumerate() {
            for &j in row {
                nl.pairs.push(pair_geometry(x, i, j, kernel));
            }
            nl.offsets.push(nl.pairs.len());
        }
        nl.x = x.to_vec();
        nl
    }
    /// Fills `self` with the pairs of `src` that `keep(i, pair)` accepts, in the same order
    /// (for example the pairs within one body of a list over several bodies).
    pub fn retain_from(&mut self, src: &NeighbourList<D>, keep: impl Fn(usize, &Pair) -> bool) {
        self.offsets.clear();
        self.pairs.clear();
        self.x.clone_from(&src.x);
        self.offsets.push(0);
        for i in 0..src.len() {
            self.pairs.extend(src.neighbours(i).iter().filter(|p| keep(i, p)).copied());
            self.offsets.push(self.pairs.len());
        }
    }

    /// Appends the rows of `other` after the last row of `self`, its particles numbered
    /// after those of `self` (every neighbour index raised by `self.len()`; for example a
    /// second body's own pairs after the first body's).
    pub fn append_rows(&mut self, other: &NeighbourList<D>) {
        let shift = u32::try_from(self.len()).expect("indices fit in u32");
        self.x.extend_from_slice(&other.x);
        let base = self.pairs.len();
        reserve_with_headroom(&mut self.pairs, base + other.pairs.len());
        self.offsets.extend(other.offsets[1..].iter().map(|o| base + o));
        self.pairs.extend(other.pairs.iter().map(|p| Pair { j: p.j + shift, ..*p }));
    }

    /// Heap bytes held.
    pub fn heap_bytes(&self) -> usize {
        self.offsets.capacity() * size_of::<usize>()
            + self.pairs.capacity() * size_of::<Pair>()
            + self.x.capacity() * size_of::<Vector<D>>()
    }
}

#[inline]
fn pair_geometry<const D: usize, K: LaneKernel<D>>(x: &[Vector<D>], i: usize, j: usize, kernel: &K) -> Pair {
    let r = (x[j] - x[i]).norm();
    Pair { w: kernel.w(r), f: kernel.f(r), j: j as u32 }
}

thread_local! {
    /// A thread's buffer for the rows of more than 64 candidates that a visit sees (grown
    /// once, then reused).
    static LONG_ROW: std::cell::RefCell<LongRow> = std::cell::RefCell::new(LongRow::default());
    /// A thread's buffer for the short rows a visit of stored rows sees.
    static SHORT_ROW: std::cell::RefCell<ShortRow> = std::cell::RefCell::new(ShortRow::new());
}

/// Of a row of at most 64 candidates `r` of particle i, bit b set when candidate b lies
/// inside r² < `r2` and `keep(i, j)`: r² four candidates at a time, summed over the
/// components in the order of `norm_squared` (the same bits and decisions).
#[inline]
fn kept_mask<const D: usize>(
    x: &[Vector<D>],
    i: usize,
    r: &[u32],
    r2: f64,
    keep: &impl Fn(usize, usize) -> bool,
) -> u64 {
    let xi = x[i];
    let (r2v, xiv) = (f64x4::splat(r2), std::array::from_fn::<f64x4, D, _>(|c| f64x4::splat(xi[c])));
    let mut m = 0u64;
    let mut fours = r.chunks_exact(4);
    for (b, four) in (&mut fours).enumerate() {
        let a = [0, 1, 2, 3].map(|l| &x[four[l] as usize]);
        let d = f64x4::new(a.map(|a| a[0])) - xiv[0];
        let mut d2 = d * d;
        for c in 1..D {
            let d = f64x4::new(a.map(|a| a[c])) - xiv[c];
            d2 += d * d;
        }
        let near = u64::from(d2.simd_lt(r2v).to_bitmask());
        let kept_by = (0..4).fold(0u64, |k, l| k | (u64::from(keep(i, four[l] as usize)) << l));
        m |= (near & kept_by) << (4 * b);
    }
    let base = r.len() - fours.remainder().len();
    for (l, &j) in fours.remainder().iter().enumerate() {
        let inside = (x[j as usize] - xi).norm_squared() < r2 && keep(i, j as usize);
        m |= u64::from(inside) << (base + l);
    }
    m
}

/// How many candidates of a row longer than 64 are inside and kept.
fn count_long<const D: usize>(
    x: &[Vector<D>],
    i: usize,
    r: &[u32],
    r2: f64,
    keep: &impl Fn(usize, usize) -> bool,
) -> usize {
    r.iter().filter(|&&j| (x[j as usize] - x[i]).norm_squared() < r2 && keep(i, j as usize)).count()
}

/// The pairs of the candidates of `r` (at most 64) selected by the mask `m`, in order,
/// into the first `m.count_ones()` entries of `dst`'s arrays, padded to a whole number of
/// fours (a short last group repeats its last candidate in the lanes it does not fill), with
/// the indices shifted by `shift`: the kernel four at a time, in four lanes, with the bits
/// of one pair at a time. Returns the row.
#[inline]
fn form_masked<'a, const D: usize, K: LaneKernel<D>>(
    x: &[Vector<D>],
    i: usize,
    r: &[u32],
    mut m: u64,
    kernel: &K,
    shift: u32,
    dst: &'a mut ShortRow,
) -> Row<'a> {
    let len = m.count_ones() as usize;
    let mut next = || {
        let b = m.trailing_zeros() as usize;
        m &= m - 1;
        r[b]
    };
    let xi = x[i];
    let mut four_pairs = |g: usize, js: [u32; 4]| {
        let r2 = f64x4::new(js.map(|j| (x[j as usize] - xi).norm_squared()));
        let (w, f) = kernel.w_f_x4(r2.sqrt());
        let k = 4 * g;
        dst.j[k..k + 4].copy_from_slice(&js.map(|j| j + shift));
        dst.w[k..k + 4].copy_from_slice(&w.to_array());
        dst.f[k..k + 4].copy_from_slice(&f.to_array());
    };
    let full = len / 4;
    for g in 0..full {
        four_pairs(g, [next(), next(), next(), next()]);
    }
    let rest = len % 4;
    if rest > 0 {
        let mut js = [0; 4];
        for j in &mut js[..rest] {
            *j = next();
        }
        let pad = js[rest - 1];
        js[rest..].fill(pad);
        four_pairs(full, js);
    }
    Row::new(len, &dst.j, &dst.w, &dst.f)
}

/// The pairs of a row longer than 64 candidates, in order, each passed to `push`.
#[allow(clippy::too_many_arguments)]
fn form_long<const D: usize, K: LaneKernel<D>>(
    x: &[Vector<D>],
    i: usize,
    r: &[u32],
    r2: f64,
    keep: &impl Fn(usize, usize) -> bool,
    kernel: &K,
    shift: u32,
    mut push: impl FnMut(Pair),
) {
    let xi = x[i];
    for &j in r {
        if (x[j as usize] - xi).norm_squared() < r2 && keep(i, j as usize) {
            let mut p = pair_geometry(x, i, j as usize, kernel);
            p.j += shift;
            push(p);
        }
    }
}

/// Calls `one(buffer, i, &mut items[i])` for every `i`, each thread (each task with
/// [`Par::Rayon`]) with a scratch buffer of its own made by `init`.
fn for_each_with_buffer<B, U: Send>(
    items: &mut [U],
    par: Par,
    init: impl Fn() -> B + Sync + Send,
    one: impl Fn(&mut B, usize, &mut U) + Sync + Send,
) {
    match par {
        Par::Seq => {
            let mut buf = init();
            items.iter_mut().enumerate().for_each(|(i, item)| one(&mut buf, i, item));
        }
        Par::Rayon => items
            .par_iter_mut()
            .with_min_len(GRAIN)
            .with_max_len(TASK_LEN)
            .enumerate()
            .for_each_init(init, |buf, (i, item)| one(buf, i, item)),
    }
}

/// A uniform grid of cells with the particles sorted by cell.
#[derive(Clone, Debug)]
struct CellGrid<const D: usize> {
    origin: Vector<D>,
    inv_cell: f64,
    dims: [usize; D],
    /// Particles of cell c: `order[cell_start[c]..cell_start[c + 1]]`, in increasing index.
    cell_start: Vec<usize>,
    order: Vec<u32>,
    cell_of: Vec<usize>,
}

impl<const D: usize> CellGrid<D> {
    fn new() -> Self {
        Self {
            origin: Vector::<D>::zeros(),
            inv_cell: 1.0,
            dims: [1; D],
            cell_start: vec![0],
            order: Vec::new(),
            cell_of: Vec::new(),
        }
    }

    /// Bins `x` into cells of side at least `cell` (larger when the cloud is sparse, to keep
    /// the number of cells near the number of particles).
    fn build(&mut self, x: &[Vector<D>], cell: f64) {
        let n = x.len();
        assert!(n < u32::MAX as usize, "at most 2^32 − 1 particles");
        assert!(cell > 0.0 && cell.is_finite(), "cell size must be positive, got {cell}");
        let mut lo = Vector::<D>::repeat(f64::INFINITY);
        let mut hi = Vector::<D>::repeat(f64::NEG_INFINITY);
        for (i, p) in x.iter().enumerate() {
            assert!(p.iter().all(|c| c.is_finite()), "particle {i} has a non-finite position {p:?}");
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        if n == 0 {
            lo = Vector::<D>::zeros();
            hi = lo;
        }
        let mut size = cell;
        let max_cells = 4 * n + 64;
        let dims = loop {
            let mut dims = [1usize; D];
            let mut total = 1usize;
            for c in 0..D {
                dims[c] = ((hi[c] - lo[c]) / size).floor() as usize + 1;
                total = total.saturating_mul(dims[c]);
            }
            if total <= max_cells {
                break dims;
            }
            size *= 2.0;
        };
        self.origin = lo;
        self.inv_cell = 1.0 / size;
        self.dims = dims;
        let ncells: usize = dims.iter().product();
        self.cell_of.resize(n, 0);
        for (i, p) in x.iter().enumerate() {
            self.cell_of[i] = self.linear(&self.coords(p));
        }
        // Counting sort, stable in the particle index.
        self.cell_start.clear();
        self.cell_start.resize(ncells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c + 1] += 1;
        }
        for c in 0..ncells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.order.resize(n, 0);
        // Reuse cell_start as a cursor, then shift it back.
        for (i, &c) in self.cell_of.iter().enumerate() {
            self.order[self.cell_start[c]] = i as u32;
            self.cell_start[c] += 1;
        }
        for c in (1..=ncells).rev() {
            self.cell_start[c] = self.cell_start[c - 1];
        }
        self.cell_start[0] = 0;
    }

    #[inline]
    fn coords(&self, p: &Vector<D>) -> [usize; D] {
        let mut ic = [0usize; D];
        for c in 0..D {
            let k = ((p[c] - self.origin[c]) * self.inv_cell).floor();
            ic[c] = (k.max(0.0) as usize).min(self.dims[c] - 1);
        }
        ic
    }

    #[inline]
    fn linear(&self, ic: &[usize; D]) -> usize {
        let mut l = 0;
        for c in (0..D).rev() {
            l = l * self.dims[c] + ic[c];
        }
        l
    }

    /// Calls `visit(j)` for every particle j in the 3^d cells around the cell of `p`.
    #[inline]
    fn for_each_near(&self, p: &Vector<D>, mut visit: impl FnMut(usize)) {
        let ic = self.coords(p);
        let combos = 3usize.pow(D as u32);
        'outer: for k in 0..combos {
            let mut nc = [0usize; D];
            let mut rest = k;
            for c in 0..D {
                let off = (rest % 3) as isize - 1;
                rest /= 3;
                let v = ic[c] as isize + off;
                if v < 0 || v >= self.dims[c] as isize {
                    continue 'outer;
                }
                nc[c] = v as usize;
            }
            let l = self.linear(&nc);
            for &j in &self.order[self.cell_start[l]..self.cell_start[l + 1]] {
                visit(j as usize);
            }
        }
    }
}

/// The neighbour search: a cell list, and a candidate list built with radius `radius + skin`
/// that is reused until some particle has moved more than `skin / 2` since it was built.
/// Every call to [`update`](Self::update) then keeps the candidates within `radius`: the
/// result is the same as a fresh search, bit for bit, for any skin.
#[derive(Clone, Debug)]
pub struct NeighbourSearch<const D: usize> {
    radius: f64,
    skin: f64,
    grid: CellGrid<D>,
    cand_offsets: Vec<usize>,
    cand: Vec<u32>,
    /// Per particle, of the last filter: which candidates it kept (bit b: the b-th) for
    /// rows of at most 64 candidates, how many for longer rows.
    kept: Vec<u64>,
    /// Row offsets of rows appended to another list.
    row_offsets: Vec<usize>,
    x_ref: Vec<Vector<D>>,
    builds: usize,
}

impl<const D: usize> NeighbourSearch<D> {
    /// A search for neighbours closer than `radius` \[m\] (pairs with r² < radius²), with a
    /// skin ≥ 0 \[m\] for reusing candidate lists between calls (0: rebuild on every call).
    pub fn new(radius: f64, skin: f64) -> Self {
        assert!(radius > 0.0 && radius.is_finite(), "search radius must be positive, got {radius}");
        assert!(skin >= 0.0 && skin.is_finite(), "skin must be ≥ 0, got {skin}");
        Self {
            radius,
            skin,
            grid: CellGrid::new(),
            cand_offsets: vec![0],
            cand: Vec::new(),
            kept: Vec::new(),
            row_offsets: Vec::new(),
            x_ref: Vec::new(),
            builds: 0,
        }
    }

    /// The search radius \[m\].
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// How many times the candidate list has been rebuilt.
    pub fn builds(&self) -> usize {
        self.builds
    }

    /// Fills `out` with the neighbours of every particle at positions `x` and their
    /// geometry under `kernel`. Returns true when the candidate list was rebuilt.
    pub fn update<K: LaneKernel<D>>(
        &mut self,
        x: &[Vector<D>],
        kernel: &K,
        par: Par,
        out: &mut NeighbourList<D>,
    ) -> bool {
        let rebuilt = self.prepare(x, par);
        self.fill_where(x, kernel, par, &|_, _| true, out);
        rebuilt
    }

    /// Makes the candidates valid for positions `x`, rebuilding them when some particle
    /// has moved half the skin. Returns true when they were rebuilt.
    pub fn prepare(&mut self, x: &[Vector<D>], par: Par) -> bool {
        self.prepare_where(x, par, &|_, _| true)
    }

    /// As [`prepare`](Self::prepare), keeping as candidates only the pairs for which
    /// `keep(i, j)` holds. `keep` must depend on the indices alone (for example on which
    /// body each particle belongs to), and [`fill_where`](Self::fill_where) must then be
    /// called with a `keep` that accepts no more: the pairs between two bodies, searched
    /// this way, hold no candidates within either body.
    pub fn prepare_where(&mut self, x: &[Vector<D>], par: Par, keep: &(impl Fn(usize, usize) -> bool + Sync)) -> bool {
        let rebuilt = self.needs_rebuild(x, par);
        if rebuilt {
            self.build_candidates(x, par, keep);
        }
        rebuilt
    }

    /// Fills `out` with the neighbours j of each particle i at positions `x` for which
    /// `keep(i, j)` holds (for example the pairs within one body, or those between two),
    /// in the order and with the bits of [`update`](Self::update). Call
    /// [`prepare`](Self::prepare) with the same `x` first.
    pub fn fill_where<K: LaneKernel<D>>(
        &mut self,
        x: &[Vector<D>],
        kernel: &K,
        par: Par,
        keep: &(impl Fn(usize, usize) -> bool + Sync),
        out: &mut NeighbourList<D>,
    ) {
        // `()` items take no memory.
        let mut none = vec![(); x.len()];
        self.fill_rows(x, kernel, par, keep, false, out, &mut none, &|_, _: Row<'_>, _| {});
    }

    /// Appends to `out` the rows of the particles at `x`, numbered after the rows `out`
    /// holds (a second body searched alone): the same pairs and bits as the rows of a
    /// search over both bodies that finds no pair between them. Call
    /// [`prepare`](Self::prepare) with the same `x` first.
    pub fn append_to<K: LaneKernel<D>>(&mut self, x: &[Vector<D>], kernel: &K, par: Par, out: &mut NeighbourList<D>) {
        let mut none = vec![(); x.len()];
        self.fill_rows(x, kernel, par, &|_, _| true, true, out, &mut none, &|_, _: Row<'_>, _| {});
    }

    /// [`update`](Self::update) fused with a pass over the rows: `visit(i, row_i, &mut
    /// items[i])` is called as soon as row i is formed, while it is in cache (a pass that
    /// needs only its own row and data known before the search saves reading the list
    /// back from memory). Returns true when the candidates were rebuilt.
    pub fn update_with<K, U, F>(
        &mut self,
        x: &[Vector<D>],
        kernel: &K,
        par: Par,
        out: &mut NeighbourList<D>,
        items: &mut [U],
        visit: &F,
    ) -> bool
    where
        K: LaneKernel<D>,
        U: Send,
        F: Fn(usize, Row<'_>, &mut U) + Sync,
    {
        let rebuilt = self.prepare(x, par);
        self.fill_rows(x, kernel, par, &|_, _| true, false, out, items, visit);
        rebuilt
    }

    /// The rows of [`update_with`](Self::update_with) visited without being stored:
    /// `visit(i, row_i, &mut items[i])` sees the pairs, in the order and with the bits
    /// that `update` would store as row i, formed in a buffer of the thread's (a pass that
    /// needs each row once saves writing the list to memory). Call
    /// [`prepare`](Self::prepare) with the same `x` first.
    pub fn visit_rows<K, U, F>(&self, x: &[Vector<D>], kernel: &K, par: Par, items: &mut [U], visit: &F)
    where
        K: LaneKernel<D>,
        U: Send,
        F: Fn(usize, Row<'_>, &mut U) + Sync,
    {
        let n = x.len();
        assert_eq!(n, self.x_ref.len(), "positions of another particle set than the candidates'");
        assert_eq!(items.len(), n, "one item per particle");
        let one =
            |buf: &mut ShortRow, i: usize, item: &mut U| self.form_row(x, kernel, i, buf, |row| visit(i, row, item));
        for_each_with_buffer(items, par, ShortRow::new, one);
    }

    /// `f` of row i as [`visit_rows`](Self::visit_rows) passes it, formed in a buffer of
    /// its own: for a pass over a few particles. Call [`prepare`](Self::prepare) with the
    /// same `x` first.
    pub fn with_row<K: LaneKernel<D>, R>(
        &self,
        x: &[Vector<D>],
        kernel: &K,
        i: usize,
        f: impl FnOnce(Row<'_>) -> R,
    ) -> R {
        assert_eq!(x.len(), self.x_ref.len(), "positions of another particle set than the candidates'");
        self.form_row(x, kernel, i, &mut ShortRow::new(), f)
    }

    /// `f` of row i formed from the candidates: in `buf` when the row is short, in the
    /// thread's long buffer otherwise.
    #[inline]
    fn form_row<K: LaneKernel<D>, R>(
        &self,
        x: &[Vector<D>],
        kernel: &K,
        i: usize,
        buf: &mut ShortRow,
        f: impl FnOnce(Row<'_>) -> R,
    ) -> R {
        let r2 = self.radius * self.radius;
        let r = &self.cand[self.cand_offsets[i]..self.cand_offsets[i + 1]];
        let keep = |_: usize, _: usize| true;
        if r.len() <= SHORT {
            let m = kept_mask(x, i, r, r2, &keep);
            f(form_masked(x, i, r, m, kernel, 0, buf))
        } else {
            LONG_ROW.with_borrow_mut(|long| {
                long.clear();
                form_long(x, i, r, r2, &keep, kernel, 0, |p| long.push(p));
                f(long.row())
            })
        }
    }

    /// As [`visit_rows`](Self::visit_rows) without the kernel: `visit(i, kept_i, &mut
    /// items[i])` sees the indices of the pairs that `visit_rows` would pass as row i, in
    /// the same order and padded the same way. Call [`prepare`](Self::prepare) with the
    /// same `x` first.
    pub fn visit_kept<U, F>(&self, x: &[Vector<D>], par: Par, items: &mut [U], visit: &F)
    where
        U: Send,
        F: Fn(usize, Kept<'_>, &mut U) + Sync,
    {
        let n = x.len();
        assert_eq!(n, self.x_ref.len(), "positions of another particle set than the candidates'");
        assert_eq!(items.len(), n, "one item per particle");
        let r2 = self.radius * self.radius;
        let (cand, offs) = (&self.cand, &self.cand_offsets);
        let keep = |_: usize, _: usize| true;
        let one = |buf: &mut [u32; SHORT], i: usize, item: &mut U| {
            let r = &cand[offs[i]..offs[i + 1]];
            if r.len() <= SHORT {
                let mut m = kept_mask(x, i, r, r2, &keep);
                let len = m.count_ones() as usize;
                for j in &mut buf[..len] {
                    *j = r[m.trailing_zeros() as usize];
                    m &= m - 1;
                }
                let padded = len.next_multiple_of(4);
                if len < padded {
                    let last = buf[len - 1];
                    buf[len..padded].fill(last);
                }
                visit(i, Kept { len, j: &buf[..padded] }, item);
            } else {
                LONG_ROW.with_borrow_mut(|long| {
                    long.clear();
                    let xi = x[i];
                    long.j.extend(r.iter().filter(|&&j| (x[j as usize] - xi).norm_squared() < r2));
                    let len = long.j.len();
                    if let Some(&last) = long.j.last() {
                        long.j.resize(len.next_multiple_of(4), last);
                    }
                    visit(i, Kept { len, j: &long.j }, item);
                });
            }
        };
        for_each_with_buffer(items, par, || [0u32; SHORT], one);
    }

    #[allow(clippy::too_many_arguments)]
    fn fill_rows<K, U, F>(
        &mut self,
        x: &[Vector<D>],
        kernel: &K,
        par: Par,
        keep: &(impl Fn(usize, usize) -> bool + Sync),
        append: bool,
        out: &mut NeighbourList<D>,
        items: &mut [U],
        visit: &F,
    ) where
        K: LaneKernel<D>,
        U: Send,
        F: Fn(usize, Row<'_>, &mut U) + Sync,
    {
        let n = x.len();
        assert_eq!(n, self.x_ref.len(), "positions of another particle set than the candidates'");
        let r2 = self.radius * self.radius;
        let (cand, offs) = (&self.cand, &self.cand_offsets);
        let row = |i: usize| &cand[offs[i]..offs[i + 1]];
        // Pass one: which candidates are kept, as a bit mask for rows of at most 64
        // candidates (nearly all), so that pass two forms the pairs without testing again.
        self.kept.resize(n, 0);
        for_each_mut(&mut self.kept, par, |i, kept| {
            let r = row(i);
            *kept = if r.len() <= 64 { kept_mask(x, i, r, r2, keep) } else { count_long(x, i, r, r2, keep) as u64 };
        });
        // Appended rows: their own offsets, from 0, then shifted onto the list's.
        let (base_rows, base_pairs) = if append { (out.len(), out.pairs.len()) } else { (0, 0) };
        let shift = u32::try_from(base_rows).expect("indices fit in u32");
        let kept_counts = self
            .kept
            .iter()
            .enumerate()
            .map(|(i, &k)| if row(i).len() <= 64 { k.count_ones() as usize } else { k as usize });
        if append {
            prefix_sum(kept_counts, &mut self.row_offsets);
            reserve_with_headroom(&mut out.offsets, base_rows + n + 1);
            reserve_with_headroom(&mut out.x, base_rows + n);
            out.offsets.extend(self.row_offsets[1..].iter().map(|o| base_pairs + o));
        } else {
            prefix_sum(kept_counts, &mut out.offsets);
            out.x.clear();
        }
        let total = out.offsets[base_rows + n] - base_pairs;
        out.x.extend_from_slice(x);
        reserve_with_headroom(&mut out.pairs, base_pairs + total);
        out.pairs.resize(base_pairs + total, Pair::default());
        let offsets: &[usize] = if append { &self.row_offsets } else { &out.offsets };
        let kept = &self.kept;
        assert_eq!(items.len(), n, "one item per particle");
        let dst_pairs = &mut out.pairs[base_pairs..];
        for_each_row_mut_with(offsets, dst_pairs, items, par, &|i, dst: &mut [Pair], item: &mut U| {
            let r = row(i);
            if r.len() <= SHORT {
                SHORT_ROW.with_borrow_mut(|buf| {
                    let row = form_masked(x, i, r, kept[i], kernel, shift, buf);
                    dst.iter_mut().zip(row.pairs()).for_each(|(d, p)| *d = p);
                    visit(i, row, item);
                });
            } else {
                LONG_ROW.with_borrow_mut(|long| {
                    long.clear();
                    form_long(x, i, r, r2, keep, kernel, shift, |p| long.push(p));
                    let row = long.row();
                    dst.iter_mut().zip(row.pairs()).for_each(|(d, p)| *d = p);
                    visit(i, row, item);
                });
            }
        });
    }

    /// The cell order of the last build: particles sorted by cell, each cell in index order.
    pub fn cell_order(&self) -> &[u32] {
        &self.grid.order
    }

    fn needs_rebuild(&self, x: &[Vector<D>], par: Par) -> bool {
        if self.builds == 0 || self.skin == 0.0 || x.len() != self.x_ref.len() {
            return true;
        }
        let limit = 0.5 * self.skin;
        let limit2 = limit * limit;
        let far = |i: usize| (x[i] - self.x_ref[i]).norm_squared() >= limit2;
        match par {
            Par::Seq => (0..x.len()).any(far),
            Par::Rayon => {
                use rayon::prelude::*;
                (0..x.len()).into_par_iter().with_min_len(4096).any(far)
            }
        }
    }

    fn build_candidates(&mut self, x: &[Vector<D>], par: Par, keep: &(impl Fn(usize, usize) -> bool + Sync)) {
        let n = x.len();
        let rc = self.radius + self.skin;
        let rc2 = rc * rc;
        self.grid.build(x, rc);
        let grid = &self.grid;
        // The filter's scratch holds the counts.
        self.kept.resize(n, 0);
        for_each_mut(&mut self.kept, par, |i, count| {
            let xi = x[i];
            let mut c = 0;
            grid.for_each_near(&xi, |j| {
                if j != i && (x[j] - xi).norm_squared() < rc2 && keep(i, j) {
                    c += 1;
                }
            });
            *count = c;
        });
        prefix_sum(self.kept.iter().map(|&c| c as usize), &mut self.cand_offsets);
        self.cand.resize(self.cand_offsets[n], 0);
        for_each_row_mut(&self.cand_offsets, &mut self.cand, par, &|i, row: &mut [u32]| {
            let xi = x[i];
            let mut k = 0;
            grid.for_each_near(&xi, |j| {
                if j != i && (x[j] - xi).norm_squared() < rc2 && keep(i, j) {
                    row[k] = j as u32;
                    k += 1;
                }
            });
            row.sort_unstable();
        });
        self.x_ref.clear();
        self.x_ref.extend_from_slice(x);
        self.builds += 1;
    }
}

/// Makes room for `needed` elements in `v`. A list that outgrows its capacity gets 1/16
/// more than it needs, not the doubling of `Vec`'s own growth: the pair list is the largest
/// array of a run (appending the tool's rows doubled the solid's list, 16 MB of address
/// space at 41 particles over the height, untouched and so not resident, but reserved),
/// and a list that grows a little every step then reallocates only every few percent.
fn reserve_with_headroom<T>(v: &mut Vec<T>, needed: usize) {
    if needed > v.capacity() {
        v.reserve_exact(needed + needed / 16 - v.len());
    }
}

fn prefix_sum(counts: impl ExactSizeIterator<Item = usize>, offsets: &mut Vec<usize>) {
    offsets.clear();
    offsets.reserve(counts.len() + 1);
    offsets.push(0);
    let mut acc = 0;
    for c in counts {
        acc += c;
        offsets.push(acc);
    }
}

/// The permutation that sorts particles by cell of side `cell` \[m\] (each cell in index
/// order): `perm[k]` is the old index of the particle that goes to place `k`. Reordering
/// particle arrays by it keeps neighbours close in memory.
pub fn cell_sort_permutation<const D: usize>(x: &[Vector<D>], cell: f64) -> Vec<usize> {
    let mut grid = CellGrid::<D>::new();
    grid.build(x, cell);
    grid.order.iter().map(|&i| i as usize).collect()
}

/// The O(N²) reference search: for every i, the j ≠ i with |x_j − x_i|² < radius², in
/// increasing order. For tests.
pub fn brute_force_neighbours<const D: usize>(x: &[Vector<D>], radius: f64) -> Vec<Vec<usize>> {
    let r2 = radius * radius;
    (0..x.len()).map(|i| (0..x.len()).filter(|&j| j != i && (x[j] - x[i]).norm_squared() < r2).collect()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CubicSpline, Kernel};
    use proptest::prelude::*;

    fn rows<const D: usize>(nl: &NeighbourList<D>) -> Vec<Vec<usize>> {
        (0..nl.len()).map(|i| nl.neighbours(i).iter().map(|p| p.j()).collect()).collect()
    }

    fn cloud<const D: usize>(pts: &[[f64; 3]]) -> Vec<Vector<D>> {
        pts.iter().map(|p| Vector::<D>::from_fn(|c, _| p[c])).collect()
    }

    fn check_against_brute_force<const D: usize>(x: &[Vector<D>], h: f64, skin: f64) {
        let kernel = CubicSpline::<D>::new(h);
        let mut search = NeighbourSearch::new(kernel.support_radius(), skin);
        let mut nl = NeighbourList::new();
        search.update(x, &kernel, Par::Rayon, &mut nl);
        let expected = brute_force_neighbours(x, kernel.support_radius());
        assert_eq!(rows(&nl), expected);
        for i in 0..x.len() {
            for p in nl.neighbours(i) {
                assert_eq!(nl.rji(i, p), x[p.j()] - x[i]);
                assert_eq!(p.w, kernel.w(nl.r(i, p)));
                assert_eq!(p.f, kernel.f(nl.r(i, p)));
            }
        }
    }

    /// Random clouds on a lattice of spacing `s`, with separations equal to the search
    /// radius exactly (and a hair either side) included on purpose.
    fn lattice_cloud(d: usize) -> impl Strategy<Value = (Vec<[f64; 3]>, f64)> {
        (prop::collection::vec(prop::array::uniform3(0i32..12), 1..200), 1usize..5, 0usize..3).prop_map(
            move |(pts, k, nudge)| {
                let s = 0.25;
                let eps = [0.0, 1e-12, -1e-12][nudge];
                let pts = pts
                    .into_iter()
                    .map(|p| {
                        let mut q = [0.0; 3];
                        for c in 0..d {
                            q[c] = p[c] as f64 * s;
                        }
                        q
                    })
                    .collect();
                // radius = 2h = k·s (+/- a hair): lattice separations hit it exactly.
                let h = 0.5 * (k as f64 * s + eps);
                (pts, h)
            },
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn matches_brute_force_on_random_clouds_2d(
            pts in prop::collection::vec(prop::array::uniform3(-1.0f64..1.0), 0..300),
            h in 0.01f64..0.5,
            skin in prop::sample::select(vec![0.0, 0.05]),
        ) {
            check_against_brute_force::<2>(&cloud::<2>(&pts), h, skin);
        }

        #[test]
        fn matches_brute_force_on_random_clouds_3d(
            pts in prop::collection::vec(prop::array::uniform3(-1.0f64..1.0), 0..300),
            h in 0.02f64..0.6,
        ) {
            check_against_brute_force::<3>(&cloud::<3>(&pts), h, 0.0);
        }

        #[test]
        fn matches_brute_force_at_the_support_edge_2d((pts, h) in lattice_cloud(2)) {
            check_against_brute_force::<2>(&cloud::<2>(&pts), h, 0.0);
        }

        #[test]
        fn matches_brute_force_at_the_support_edge_3d((pts, h) in lattice_cloud(3)) {
            check_against_brute_force::<3>(&cloud::<3>(&pts), h, 0.0);
        }

        #[test]
        fn matches_brute_force_1d(
            pts in prop::collection::vec(prop::array::uniform3(-1.0f64..1.0), 0..200),
            h in 0.005f64..0.3,
        ) {
            check_against_brute_force::<1>(&cloud::<1>(&pts), h, 0.0);
        }
    }

    #[test]
    fn rows_longer_than_a_mask_match_brute_force() {
        // h = 3 Δx: about 110 neighbours per particle, beyond the 64-bit mask of the filter.
        let x: Vec<Vector<2>> =
            (0..30 * 30).map(|k| Vector::<2>::new((k % 30) as f64, (k / 30) as f64) * 0.01).collect();
        check_against_brute_force::<2>(&x, 0.03, 0.002);
        check_against_brute_force::<2>(&x, 0.012, 0.002);
    }

    #[test]
    fn appended_rows_equal_a_search_over_both_sets() {
        // Two separated clusters: searching both at once gives the first cluster's rows,
        // then the second's with its indices shifted.
        let a: Vec<Vector<2>> = (0..30).map(|k| Vector::<2>::new((k % 6) as f64, (k / 6) as f64) * 0.1).collect();
        let b: Vec<Vector<2>> =
            (0..20).map(|k| Vector::<2>::new(5.0 + (k % 5) as f64 * 0.1, (k / 5) as f64 * 0.1)).collect();
        let kernel = CubicSpline::<2>::new(0.15);
        let both: Vec<Vector<2>> = a.iter().chain(&b).copied().collect();
        let (mut whole, mut first, mut second) = (NeighbourList::new(), NeighbourList::new(), NeighbourList::new());
        NeighbourSearch::new(kernel.support_radius(), 0.0).update(&both, &kernel, Par::Seq, &mut whole);
        NeighbourSearch::new(kernel.support_radius(), 0.0).update(&a, &kernel, Par::Seq, &mut first);
        NeighbourSearch::new(kernel.support_radius(), 0.0).update(&b, &kernel, Par::Seq, &mut second);
        let mut appended = first.clone();
        first.append_rows(&second);
        assert_eq!(first, whole);
        assert!(whole.num_pairs() > 0);
        // The second body searched straight onto the end of the first's list, twice (the
        // second time over the rows of the first call, as a thermal refresh does).
        let mut s = NeighbourSearch::new(kernel.support_radius(), 0.01);
        let base = appended.clone();
        for _ in 0..2 {
            appended.clone_from(&base);
            s.prepare(&b, Par::Rayon);
            s.append_to(&b, &kernel, Par::Rayon, &mut appended);
            assert_eq!(appended, whole);
        }
    }

    #[test]
    fn candidates_kept_by_body_give_the_pairs_between_bodies() {
        let dx = 0.01;
        let mut x: Vec<Vector<2>> =
            (0..30 * 20).map(|k| Vector::<2>::new((k % 30) as f64 * dx, (k / 30) as f64 * dx)).collect();
        let n = x.len();
        // A second body overlapping the first's corner.
        x.extend((0..10 * 10).map(|k| Vector::<2>::new(0.25 + (k % 10) as f64 * dx, 0.15 + (k / 10) as f64 * dx)));
        let kernel = CubicSpline::<2>::new(1.3 * dx);
        let between = |i: usize, j: usize| (i < n) != (j < n);
        let (mut all, mut only) = (NeighbourSearch::new(kernel.support_radius(), 0.2 * dx), NeighbourList::new());
        all.prepare(&x, Par::Rayon);
        let mut expected = NeighbourList::new();
        all.fill_where(&x, &kernel, Par::Rayon, &between, &mut expected);
        let mut s = NeighbourSearch::new(kernel.support_radius(), 0.2 * dx);
        for step in 0..5 {
            for p in &mut x[n..] {
                p.x -= 0.02 * dx;
            }
            all.prepare(&x, Par::Rayon);
            all.fill_where(&x, &kernel, Par::Rayon, &between, &mut expected);
            s.prepare_where(&x, Par::Rayon, &between);
            s.fill_where(&x, &kernel, Par::Rayon, &between, &mut only);
            assert_eq!(only, expected, "step {step}");
        }
        assert!(expected.num_pairs() > 0);
        assert!(s.cand.len() < all.cand.len() / 10, "{} candidates against {}", s.cand.len(), all.cand.len());
    }

    #[test]
    fn a_fused_pass_sees_each_row_as_the_list_holds_it() {
        let dx = 0.01;
        let x: Vec<Vector<2>> = (0..37 * 29)
            .map(|k| Vector::<2>::new((k % 37) as f64 * dx + 2e-4 * (k as f64).cos(), (k / 37) as f64 * dx))
            .collect();
        let kernel = CubicSpline::<2>::new(1.3 * dx);
        let (mut plain, mut fused) = (NeighbourList::new(), NeighbourList::new());
        NeighbourSearch::new(kernel.support_radius(), 0.1 * dx).update(&x, &kernel, Par::Seq, &mut plain);
        let mut sums = vec![(0usize, 0.0f64); x.len()];
        let visit = |i: usize, row: Row<'_>, out: &mut (usize, f64)| {
            *out = (i, row.pairs().map(|p| p.w).sum());
        };
        NeighbourSearch::new(kernel.support_radius(), 0.1 * dx).update_with(
            &x,
            &kernel,
            Par::Rayon,
            &mut fused,
            &mut sums,
            &visit,
        );
        assert_eq!(plain, fused);
        for (i, &(owner, sum)) in sums.iter().enumerate() {
            let expected: f64 = plain.neighbours(i).iter().map(|p| p.w).sum();
            assert_eq!((owner, sum.to_bits()), (i, expected.to_bits()));
        }
    }

    #[test]
    fn visited_rows_are_the_rows_the_list_would_hold() {
        // Short rows (h = 1.3 Δx, the bit-mask path) and long ones (h = 3 Δx, about 110
        // candidates), after moving the particles less than half the skin, sequential and
        // parallel: the pairs visited equal the stored rows, bit for bit.
        let dx = 0.01;
        let jitter = |t: f64| {
            (0..37 * 29)
                .map(|k| {
                    let k = k as f64;
                    Vector::<2>::new((k % 37.0).floor() * dx + 2e-4 * (k + t).cos(), (k / 37.0).floor() * dx)
                })
                .collect::<Vec<Vector<2>>>()
        };
        for h in [1.3 * dx, 3.0 * dx] {
            let kernel = CubicSpline::<2>::new(h);
            for par in [Par::Seq, Par::Rayon] {
                let mut search = NeighbourSearch::new(kernel.support_radius(), 0.1 * dx);
                let mut stored = NeighbourList::new();
                for t in [0.0, 0.3] {
                    let x = jitter(t);
                    search.update(&x, &kernel, par, &mut stored);
                    let mut rows = vec![Vec::new(); x.len()];
                    search.visit_rows(&x, &kernel, par, &mut rows, &|_, row: Row<'_>, out: &mut Vec<Pair>| {
                        *out = row.pairs().collect();
                        let (len, j) = (row.kept().len(), row.kept().j());
                        assert_eq!(j.len(), len.next_multiple_of(4));
                        let last = len.saturating_sub(1);
                        for k in len..j.len() {
                            assert_eq!((j[k], row.w()[k], row.f()[k]), (j[last], row.w()[last], row.f()[last]));
                        }
                    });
                    let mut kept = vec![Vec::new(); x.len()];
                    search.visit_kept(&x, par, &mut kept, &|_, k: Kept<'_>, out: &mut Vec<u32>| {
                        assert_eq!(k.j().len(), k.len().next_multiple_of(4));
                        assert!(k.j()[k.len()..].iter().all(|&j| j == k.j()[k.len() - 1]), "padded with the last");
                        *out = k.j()[..k.len()].to_vec();
                    });
                    let mut long = 0;
                    for (i, row) in rows.iter().enumerate() {
                        assert_eq!(row.as_slice(), stored.neighbours(i), "row {i}, h = {h}, {par:?}");
                        let js: Vec<u32> = row.iter().map(|p| p.j).collect();
                        assert_eq!(kept[i], js, "kept neighbours of {i}, h = {h}, {par:?}");
                        long += usize::from(row.len() > 64);
                    }
                    assert_eq!(long > 0, h > 2.0 * dx, "long rows present for h = {h}");
                }
                assert_eq!(search.builds(), 1, "the second positions reuse the candidates");
            }
        }
    }

    #[test]
    fn skin_reuse_gives_the_same_list_as_rebuilding() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let dx = 0.01;
        let mut x: Vec<Vector<2>> =
            (0..40 * 30).map(|k| Vector::<2>::new((k % 40) as f64 * dx, (k / 40) as f64 * dx)).collect();
        let v: Vec<Vector<2>> =
            x.iter().map(|_| Vector::<2>::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0))).collect();
        let kernel = CubicSpline::<2>::new(1.5 * dx);
        let mut with_skin = NeighbourSearch::new(kernel.support_radius(), 0.2 * dx);
        let mut every_step = NeighbourSearch::new(kernel.support_radius(), 0.0);
        let (mut a, mut b) = (NeighbourList::new(), NeighbourList::new());
        for _ in 0..200 {
            for (p, u) in x.iter_mut().zip(&v) {
                *p += u * 0.003 * dx;
            }
            with_skin.update(&x, &kernel, Par::Rayon, &mut a);
            every_step.update(&x, &kernel, Par::Seq, &mut b);
            assert_eq!(a, b);
        }
        assert_eq!(every_step.builds(), 200);
        assert!(with_skin.builds() < 20, "{} rebuilds", with_skin.builds());
    }

    #[test]
    fn retain_from_keeps_the_accepted_pairs_in_order() {
        let x: Vec<Vector<2>> = (0..30).map(|k| Vector::<2>::new(k as f64 * 0.1, 0.0)).collect();
        let kernel = CubicSpline::<2>::new(0.1);
        let mut s = NeighbourSearch::new(kernel.support_radius(), 0.0);
        let mut all = NeighbourList::new();
        s.update(&x, &kernel, Par::Seq, &mut all);
        let body = |i: usize| i < 15;
        let mut same = NeighbourList::new();
        same.retain_from(&all, |i, p| body(i) == body(p.j()));
        let expected: Vec<Vec<usize>> = rows(&all)
            .into_iter()
            .enumerate()
            .map(|(i, r)| r.into_iter().filter(|&j| body(i) == body(j)).collect())
            .collect();
        assert_eq!(rows(&same), expected);
        assert!(same.num_pairs() < all.num_pairs());
    }

    #[test]
    fn parallel_equals_sequential() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let x: Vec<Vector<3>> = (0..5000).map(|_| Vector::<3>::from_fn(|_, _| rng.random_range(0.0..1.0))).collect();
        let kernel = CubicSpline::<3>::new(0.06);
        let build = |par| {
            let mut s = NeighbourSearch::new(kernel.support_radius(), 0.0);
            let mut nl = NeighbourList::new();
            s.update(&x, &kernel, par, &mut nl);
            nl
        };
        let seq = build(Par::Seq);
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(|| build(Par::Rayon));
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap().install(|| build(Par::Rayon));
        assert!(seq.num_pairs() > 10 * x.len());
        assert_eq!(seq, one);
        assert_eq!(seq, two);
    }

    #[test]
    fn sparse_cloud_does_not_blow_up_the_grid() {
        let x = vec![Vector::<2>::new(0.0, 0.0), Vector::<2>::new(1e9, -1e9), Vector::<2>::new(1e-3, 0.0)];
        check_against_brute_force(&x, 1e-3, 0.0);
        let perm = cell_sort_permutation(&x, 2e-3);
        let mut sorted = perm.clone();
        sorted.sort();
        assert_eq!(sorted, vec![0, 1, 2]);
    }

    #[test]
    fn cell_sort_permutation_groups_cells() {
        let x: Vec<Vector<2>> = (0..100).map(|k| Vector::<2>::new(((k * 37) % 100) as f64, 0.0)).collect();
        let perm = cell_sort_permutation(&x, 10.0);
        let cells: Vec<usize> = perm.iter().map(|&i| (x[i][0] / 10.0) as usize).collect();
        assert!(cells.windows(2).all(|w| w[0] <= w[1]));
    }
}
