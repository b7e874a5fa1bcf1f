//! Randles & Libersky (1996) kernel-gradient renormalisation, corrected gradients, and the
//! free-surface indicator of Marrone et al. (2010).
//!
//! M_i = Σ_j V_j r_ji ⊗ ∇W_ij (dimensionless, ≈ I inside a full support), and
//! ⟨∇φ⟩_i = M_i^{−T} Σ_j V_j (φ_j − φ_i) ∇W_ij, exact for every linear φ wherever M_i is
//! invertible.

use swarf_kernel::{Matrix, NeighbourList, Pair, Par, Vector, for_each_mut};

use crate::dense::{NMAX, SmallLu, min_eigenvalue_sym};

/// Below this reciprocal condition number (1-norm) M_i counts as singular.
pub const DEFAULT_MIN_RCOND: f64 = 1e-8;

/// The renormalisation of one particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RlMatrix<const D: usize> {
    /// M_i = Σ_j V_j r_ji ⊗ ∇W_ij.
    pub m: Matrix<D>,
    /// M_i^{−T}, or the identity where M_i is ill conditioned (the gradient is then the
    /// uncorrected one).
    pub m_inv_t: Matrix<D>,
    /// Reciprocal condition number of M_i in the 1-norm (0 when singular).
    pub rcond: f64,
}

impl<const D: usize> Default for RlMatrix<D> {
    fn default() -> Self {
        Self { m: Matrix::<D>::zeros(), m_inv_t: Matrix::<D>::identity(), rcond: 0.0 }
    }
}

/// Randles–Libersky matrices of every particle: the first phase of every corrected operator.
#[derive(Clone, Debug)]
pub struct Renormalisation<const D: usize> {
    entries: Vec<RlMatrix<D>>,
    min_rcond: f64,
}

impl<const D: usize> Default for Renormalisation<D> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const D: usize> Renormalisation<D> {
    /// Empty, with the default singularity threshold [`DEFAULT_MIN_RCOND`].
    pub fn new() -> Self {
        Self::with_min_rcond(DEFAULT_MIN_RCOND)
    }

    /// Empty, with M_i treated as singular where its reciprocal condition number is below
    /// `min_rcond`.
    pub fn with_min_rcond(min_rcond: f64) -> Self {
        Self { entries: Vec::new(), min_rcond }
    }

    /// Computes M_i for every particle from the volumes `vol` [m^d] and the neighbour list.
    pub fn compute(&mut self, vol: &[f64], nl: &NeighbourList<D>, par: Par) {
        assert_eq!(vol.len(), nl.len(), "one volume per particle");
        self.entries.resize(nl.len(), RlMatrix::default());
        let min_rcond = self.min_rcond;
        let x = nl.positions();
        for_each_mut(&mut self.entries, par, |i, e| {
            *e = rl_matrix(x, vol, i, nl.neighbours(i).iter().copied(), min_rcond)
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
    /// Particle `i`'s matrices.
    #[inline]
    pub fn get(&self, i: usize) -> &RlMatrix<D> {
        &self.entries[i]
    }
    /// All particles' matrices.
    pub fn entries(&self) -> &[RlMatrix<D>] {
        &self.entries
    }
    /// True where M_i was inverted; false where it was reported singular.
    pub fn is_well_conditioned(&self, i: usize) -> bool {
        self.entries[i].rcond >= self.min_rcond
    }
    /// The particles whose M_i is ill conditioned.
    pub fn ill_conditioned(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(|&i| !self.is_well_conditioned(i))
    }
}

/// Particle `i`'s M_i = Σ_j V_j r_ji ⊗ ∇W_ij from its row of neighbours, the positions `x`
/// \[m\] the row was formed at and the volumes `vol` [m^d], inverted as in
/// [`Renormalisation::compute`] (for a pass that forms the rows itself, for example fused
/// with the neighbour search).
pub fn rl_matrix<const D: usize>(
    x: &[Vector<D>],
    vol: &[f64],
    i: usize,
    row: impl IntoIterator<Item = Pair>,
    min_rcond: f64,
) -> RlMatrix<D> {
    let mut m = Matrix::<D>::zeros();
    let xi = x[i];
    for p in row {
        let rji = x[p.j()] - xi;
        m += (rji * (vol[p.j()] * p.f)) * rji.transpose();
    }
    invert(m, min_rcond)
}

fn invert<const D: usize>(m: Matrix<D>, min_rcond: f64) -> RlMatrix<D> {
    let mut a = [[0.0; NMAX]; NMAX];
    for r in 0..D {
        for c in 0..D {
            a[r][c] = m[(r, c)];
        }
    }
    let (inv, rcond) = SmallLu::new(&a, D).inverse_and_rcond();
    let m_inv_t = if rcond >= min_rcond { Matrix::<D>::from_fn(|r, c| inv[c][r]) } else { Matrix::<D>::identity() };
    RlMatrix { m, m_inv_t, rcond }
}

/// The free-surface indicator λ_i: the smallest eigenvalue of sym(M_i) (Marrone et al.
/// 2010). About 1 inside a body, ≈ 0.5 at a flat edge and ≈ 0.24 at a right-angled corner
/// of a square lattice with h = 1.5 Δx.
pub fn surface_indicator<const D: usize>(rl: &Renormalisation<D>, par: Par, out: &mut [f64]) {
    assert_eq!(out.len(), rl.len(), "one output per particle");
    for_each_mut(out, par, |i, o| {
        let m = rl.get(i).m;
        let a: [[f64; D]; D] = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
        *o = min_eigenvalue_sym(&a);
    });
}

/// λ below which a particle is on the surface without the scan region: a flat face of a
/// lattice has λ ≈ 0.5, and a particle one layer in keeps λ above 0.55 in clouds perturbed
/// by ±25 % Δx. On such clouds in 3D the scan region alone misses a few face particles
/// (0.06 % of them, λ ≈ 0.3–0.52): a face neighbour displaced outwards enters their 45°
/// cone. Marrone et al. take 0.2.
pub const LAMBDA_OPEN: f64 = 0.55;

/// Marrone et al. (2010), second step: refines the flags `lambda < lambda_s` with the
/// normal n_i = ν/|ν|, ν = −M_i⁻¹ Σ_j V_j ∇W_ij, and the scan region ("umbrella") of a
/// candidate: a particle stays a surface particle only if no neighbour j lies in it, that is
/// neither |r_ji| < √2 h with the angle between r_ji and n below 45°, nor |r_ji| ≥ √2 h with
/// |x_j − (x_i + h n)| < h. Particles with λ < [`LAMBDA_OPEN`] are surface particles
/// without the test. `h` is the smoothing length \[m\]; `out[i]` is true for surface
/// particles.
pub fn surface_refined<const D: usize>(
    rl: &Renormalisation<D>,
    lambda: &[f64],
    lambda_s: f64,
    vol: &[f64],
    nl: &NeighbourList<D>,
    h: f64,
    par: Par,
    out: &mut [bool],
) {
    assert_eq!(lambda.len(), nl.len(), "one λ per particle");
    assert_eq!(out.len(), nl.len(), "one output per particle");
    let sqrt2h2 = 2.0 * h * h;
    for_each_mut(out, par, |i, o| {
        let l = lambda[i];
        if l >= lambda_s {
            *o = false;
            return;
        }
        if l < LAMBDA_OPEN {
            *o = true;
            return;
        }
        let mut nu = Vector::<D>::zeros();
        for p in nl.neighbours(i) {
            nu -= nl.rji(i, p) * (vol[p.j()] * p.f);
        }
        let nu = rl.get(i).m_inv_t.transpose() * nu;
        let norm = nu.norm();
        // A zero or NaN normal (an isolated particle): keep the flag.
        if norm.is_nan() || norm == 0.0 {
            *o = true;
            return;
        }
        let n = nu / norm;
        let blocked = nl.neighbours(i).iter().any(|p| {
            let rji = nl.rji(i, p);
            let r = rji.norm();
            let r2 = r * r;
            if r2 < sqrt2h2 {
                let along = rji.dot(&n);
                // Angle below 45°: the along-normal part exceeds the across part.
                along > 0.0 && 2.0 * along * along > r2
            } else {
                (rji - n * h).norm_squared() < h * h
            }
        });
        *o = !blocked;
    });
}

/// The plain SPH gradient Σ_j V_j (φ_j − φ_i) ∇W_ij [φ/m]; first order inside a full
/// support, inconsistent at a boundary.
pub fn gradient<const D: usize>(phi: &[f64], vol: &[f64], nl: &NeighbourList<D>, par: Par, out: &mut [Vector<D>]) {
    check_lengths(phi.len(), vol.len(), out.len(), nl);
    for_each_mut(out, par, |i, o| *o = raw_gradient(phi, vol, nl, i));
}

/// The corrected gradient ⟨∇φ⟩_i = M_i^{−T} Σ_j V_j (φ_j − φ_i) ∇W_ij [φ/m], exact for
/// linear φ where M_i is well conditioned (elsewhere it is the plain gradient).
pub fn corrected_gradient<const D: usize>(
    phi: &[f64],
    vol: &[f64],
    nl: &NeighbourList<D>,
    rl: &Renormalisation<D>,
    par: Par,
    out: &mut [Vector<D>],
) {
    check_lengths(phi.len(), vol.len(), out.len(), nl);
    assert_eq!(rl.len(), nl.len(), "renormalisation of another particle set");
    for_each_mut(out, par, |i, o| *o = rl.get(i).m_inv_t * raw_gradient(phi, vol, nl, i));
}

#[inline]
fn raw_gradient<const D: usize>(phi: &[f64], vol: &[f64], nl: &NeighbourList<D>, i: usize) -> Vector<D> {
    let mut g = Vector::<D>::zeros();
    let phi_i = phi[i];
    for p in nl.neighbours(i) {
        g += nl.rji(i, p) * (vol[p.j()] * (phi[p.j()] - phi_i) * p.f);
    }
    g
}

/// The corrected gradient of a vector field, L_i = [Σ_j V_j (v_j − v_i) ⊗ ∇W_ij] M_i^{−1},
/// with L_ab = ∂v_a/∂x_b; exact for linear v where M_i is well conditioned.
pub fn corrected_vector_gradient<const D: usize>(
    v: &[Vector<D>],
    vol: &[f64],
    nl: &NeighbourList<D>,
    rl: &Renormalisation<D>,
    par: Par,
    out: &mut [Matrix<D>],
) {
    check_lengths(v.len(), vol.len(), out.len(), nl);
    assert_eq!(rl.len(), nl.len(), "renormalisation of another particle set");
    for_each_mut(out, par, |i, o| {
        let mut l = Matrix::<D>::zeros();
        let v_i = v[i];
        for p in nl.neighbours(i) {
            l += (v[p.j()] - v_i) * (nl.rji(i, p) * (vol[p.j()] * p.f)).transpose();
        }
        *o = l * rl.get(i).m_inv_t.transpose();
    });
}

pub(crate) fn check_lengths<const D: usize>(field: usize, vol: usize, out: usize, nl: &NeighbourList<D>) {
    assert_eq!(field, nl.len(), "one field value per particle");
    assert_eq!(vol, nl.len(), "one volume per particle");
    assert_eq!(out, nl.len(), "one output per particle");
}
