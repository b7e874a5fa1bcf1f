//! The second-order FMFS Laplacian of Fatehi & Manzari (2011).
//!
//! With the corrected gradient g_i = ⟨∇φ⟩_i,
//!
//! S_i = Σ_j 2 V_j [ (φ_j − φ_i)/r − e·g_i ] e ⊗ ∇W_ij,   ⟨∇²φ⟩_i = G_i : S_i,
//!
//! where the symmetric correction G_i makes the result exact for every quadratic φ,
//! including the error that the quadratic part leaves in g_i. Inserting
//! φ_j − φ_i = r_ji·∇φ + ½ r_jiᵀ H r_ji gives S_cd = Σ_ab T_cdab H_ab with
//!
//! T_cdab = Σ_j V_j r e_a e_b e_c ∇W_d − 2 Σ_j V_j (M^{−1} e)_k Q_kab e_c ∇W_d,
//! Q_kab = ½ Σ_j V_j r_a r_b ∇W_k,
//!
//! and G : T : H = tr H for every symmetric H is a d(d+1)/2 system per particle. With a
//! radial kernel ∇W_ij = F r_ji, so every tensor here is symmetric in all its indices.
//!
//! Coincident pairs (r = 0) carry no gradient and are skipped.

use swarf_kernel::{Matrix, NeighbourList, Par, Vector, for_each_mut};

use crate::dense::{NMAX, SmallLu};
use crate::randles_libersky::{Renormalisation, check_lengths};

/// Below this reciprocal condition number the G system counts as singular.
pub const DEFAULT_MIN_RCOND: f64 = 1e-8;

/// The FMFS correction of one particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FmfsEntry<const D: usize> {
    /// The symmetric correction tensor G_i; the identity where the system is ill
    /// conditioned (or M_i is), which is its value for a full regular support.
    pub g: Matrix<D>,
    /// Reciprocal condition number (1-norm) of the G system; 0 where it, or M_i, is
    /// singular.
    pub rcond: f64,
}

impl<const D: usize> Default for FmfsEntry<D> {
    fn default() -> Self {
        Self { g: Matrix::<D>::identity(), rcond: 0.0 }
    }
}

/// The FMFS correction tensors of every particle: computed once per particle arrangement,
/// then applied to any number of fields by [`fmfs_laplacian`].
#[derive(Clone, Debug)]
pub struct FmfsCorrection<const D: usize> {
    entries: Vec<FmfsEntry<D>>,
    min_rcond: f64,
}

impl<const D: usize> Default for FmfsCorrection<D> {
    fn default() -> Self {
        Self::new()
    }
}

/// The symmetric index pairs (a, b), a ≤ b: diagonal first.
const fn sym_pairs(d: usize) -> &'static [(usize, usize)] {
    match d {
        1 => &[(0, 0)],
        2 => &[(0, 0), (1, 1), (0, 1)],
        3 => &[(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)],
        _ => panic!("FMFS is defined for 1, 2 and 3 dimensions only"),
    }
}

impl<const D: usize> FmfsCorrection<D> {
    const PAIRS: &'static [(usize, usize)] = sym_pairs(D);

    /// Empty, with the default singularity threshold [`DEFAULT_MIN_RCOND`](crate::DEFAULT_MIN_RCOND).
    pub fn new() -> Self {
        Self::with_min_rcond(DEFAULT_MIN_RCOND)
    }

    /// Empty, with the G system treated as singular below `min_rcond`.
    pub fn with_min_rcond(min_rcond: f64) -> Self {
        Self { entries: Vec::new(), min_rcond }
    }

    /// Computes G_i for every particle from the volumes, the neighbour list and the
    /// Randles–Libersky matrices of the same arrangement.
    pub fn compute(&mut self, vol: &[f64], nl: &NeighbourList<D>, rl: &Renormalisation<D>, par: Par) {
        assert_eq!(vol.len(), nl.len(), "one volume per particle");
        assert_eq!(rl.len(), nl.len(), "renormalisation of another particle set");
        self.entries.resize(nl.len(), FmfsEntry::default());
        let min_rcond = self.min_rcond;
        for_each_mut(&mut self.entries, par, |i, e| {
            *e = if rl.is_well_conditioned(i) {
                correction(vol, nl, rl.get(i).m_inv_t.transpose(), i, min_rcond)
            } else {
                FmfsEntry::default()
            };
        });
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.entries.len()
    }
    /// True when no particle is held.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
    /// Particle `i`'s correction.
    #[inline]
    pub fn get(&self, i: usize) -> &FmfsEntry<D> {
        &self.entries[i]
    }
    /// True where G_i solves the exactness system; false where it was reported singular.
    pub fn is_well_conditioned(&self, i: usize) -> bool {
        self.entries[i].rcond >= self.min_rcond
    }
    /// The particles whose G system (or M_i) is ill conditioned.
    pub fn ill_conditioned(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(|&i| !self.is_well_conditioned(i))
    }
}

/// Solves the exactness system of particle i; `m_inv` is M_i^{−1}.
fn correction<const D: usize>(
    vol: &[f64],
    nl: &NeighbourList<D>,
    m_inv: Matrix<D>,
    i: usize,
    min_rcond: f64,
) -> FmfsEntry<D> {
    let pairs = FmfsCorrection::<D>::PAIRS;
    let n = pairs.len();
    // Moments over the neighbours, with ∇W = F r_ji and e = r_ji / r:
    //   a[p][q] = Σ V F r_a r_b r_c r_d / r²   (p = (a,b), q = (c,d))   = Σ V r e_a e_b e_c ∇W_d
    //   nn[f][q] = Σ V F r_f r_c r_d / r²      = Σ V e_f e_c ∇W_d
    //   qq[k][p] = ½ Σ V F r_a r_b r_k         = Q_kab
    let mut a = [[0.0; NMAX]; NMAX];
    let mut nn = [[0.0; NMAX]; 3];
    let mut qq = [[0.0; NMAX]; 3];
    for pr in nl.neighbours(i) {
        let x = nl.rji(i, pr);
        let r = x.norm();
        if r == 0.0 {
            continue;
        }
        let vf = vol[pr.j()] * pr.f;
        let mut xx = [0.0; NMAX];
        for (p, &(s, t)) in pairs.iter().enumerate() {
            xx[p] = x[s] * x[t];
        }
        let inv_r = 1.0 / r;
        for p in 0..n {
            let w = vf * xx[p];
            for q in p..n {
                a[p][q] += w * xx[q] * inv_r * inv_r;
            }
            for f in 0..D {
                nn[f][p] += w * x[f] * inv_r * inv_r;
                qq[f][p] += 0.5 * w * x[f];
            }
        }
    }
    for p in 0..n {
        for q in 0..p {
            a[p][q] = a[q][p];
        }
    }
    // T[p][q] = A[p][q] − 2 Σ_k P[k][p] Q[k][q],  P = M^{−1} N.
    let mut sys = [[0.0; NMAX]; NMAX];
    for p in 0..n {
        let mut pk = [0.0; 3];
        for k in 0..D {
            pk[k] = (0..D).map(|f| m_inv[(k, f)] * nn[f][p]).sum();
        }
        let mult = if pairs[p].0 == pairs[p].1 { 1.0 } else { 2.0 };
        for q in 0..n {
            let t = a[p][q] - 2.0 * (0..D).map(|k| pk[k] * qq[k][q]).sum::<f64>();
            // Row q: the equation for the basis Hessian of pair q; column p: G_p.
            sys[q][p] = mult * t;
        }
    }
    let lu = SmallLu::new(&sys, n);
    let (_, rcond) = lu.inverse_and_rcond();
    if rcond < min_rcond {
        return FmfsEntry { g: Matrix::<D>::identity(), rcond };
    }
    let mut rhs = [0.0; NMAX];
    for (q, &(s, t)) in pairs.iter().enumerate() {
        rhs[q] = if s == t { 1.0 } else { 0.0 };
    }
    lu.solve(&mut rhs);
    let mut g = Matrix::<D>::zeros();
    for (p, &(s, t)) in pairs.iter().enumerate() {
        g[(s, t)] = rhs[p];
        g[(t, s)] = rhs[p];
    }
    FmfsEntry { g, rcond }
}

/// ⟨∇²φ⟩_i = G_i : S_i = Σ_j 2 V_j F [ (φ_j − φ_i) − r_ji·g_i ] (r_jiᵀ G_i r_ji) / r²
/// [φ/m²], where `grad` holds the corrected gradient g of φ (from
/// [`corrected_gradient`](crate::corrected_gradient) with the same renormalisation that
/// built `fm`). Exact for quadratic φ wherever the particle is well conditioned.
pub fn fmfs_laplacian<const D: usize>(
    phi: &[f64],
    grad: &[Vector<D>],
    vol: &[f64],
    nl: &NeighbourList<D>,
    fm: &FmfsCorrection<D>,
    par: Par,
    out: &mut [f64],
) {
    check_lengths(phi.len(), vol.len(), out.len(), nl);
    assert_eq!(grad.len(), nl.len(), "one gradient per particle");
    assert_eq!(fm.len(), nl.len(), "FMFS correction of another particle set");
    for_each_mut(out, par, |i, o| {
        let (phi_i, g_i, gg) = (phi[i], grad[i], fm.get(i).g);
        let mut s = 0.0;
        for p in nl.neighbours(i) {
            let x = nl.rji(i, p);
            let r = x.norm();
            if r == 0.0 {
                continue;
            }
            let proj = x.dot(&(gg * x)) / (r * r);
            s += vol[p.j()] * p.f * (phi[p.j()] - phi_i - x.dot(&g_i)) * proj;
        }
        *o = 2.0 * s;
    });
}
