//! The Brookshaw (1985) Laplacian: ⟨∇²φ⟩_i = 2 Σ_j V_j (φ_j − φ_i) F(r_ij).
//!
//! Pairwise antisymmetric (what i loses j gains, for equal volumes), second order inside a
//! regular arrangement, inconsistent where the support is cut by a boundary.

use swarf_kernel::{NeighbourList, Par, for_each_mut};

use crate::randles_libersky::check_lengths;

/// ⟨∇²φ⟩_i = 2 Σ_j V_j (φ_j − φ_i) F(r) [φ/m²].
pub fn brookshaw_laplacian<const D: usize>(phi: &[f64], vol: &[f64], nl: &NeighbourList<D>, par: Par, out: &mut [f64]) {
    check_lengths(phi.len(), vol.len(), out.len(), nl);
    for_each_mut(out, par, |i, o| {
        let phi_i = phi[i];
        let mut s = 0.0;
        for p in nl.neighbours(i) {
            s += vol[p.j()] * (phi[p.j()] - phi_i) * p.f;
        }
        *o = 2.0 * s;
    });
}

/// Harmonic mean k_ij = 2 k_i k_j / (k_i + k_j), 0 when both vanish.
#[inline]
pub fn harmonic_mean(ki: f64, kj: f64) -> f64 {
    let s = ki + kj;
    if s > 0.0 { 2.0 * ki * kj / s } else { 0.0 }
}

/// The heat-flux form ⟨∇·(k∇φ)⟩_i = 2 Σ_j V_j k_ij (φ_j − φ_i) F(r), with the harmonic
/// mean conductivity k_ij [W m⁻¹ K⁻¹ · φ/m², i.e. W m⁻³ for φ = T in K].
pub fn brookshaw_div_k_grad<const D: usize>(
    phi: &[f64],
    k: &[f64],
    vol: &[f64],
    nl: &NeighbourList<D>,
    par: Par,
    out: &mut [f64],
) {
    check_lengths(phi.len(), vol.len(), out.len(), nl);
    assert_eq!(k.len(), nl.len(), "one conductivity per particle");
    for_each_mut(out, par, |i, o| {
        let (phi_i, k_i) = (phi[i], k[i]);
        let mut s = 0.0;
        for p in nl.neighbours(i) {
            let j = p.j();
            s += vol[j] * harmonic_mean(k_i, k[j]) * (phi[j] - phi_i) * p.f;
        }
        *o = 2.0 * s;
    });
}

/// As [`brookshaw_div_k_grad`] over the union of the rows of `a` and `b` (lists with no pair
/// in common, for example the pairs within each body and those between bodies), summed
/// in increasing neighbour index: the bits of the same sum over one merged list.
#[allow(clippy::too_many_arguments)]
pub fn brookshaw_div_k_grad_merged<const D: usize>(
    phi: &[f64],
    k: &[f64],
    vol: &[f64],
    a: &NeighbourList<D>,
    b: &NeighbourList<D>,
    par: Par,
    out: &mut [f64],
) {
    check_lengths(phi.len(), vol.len(), out.len(), a);
    check_lengths(phi.len(), vol.len(), out.len(), b);
    assert_eq!(k.len(), a.len(), "one conductivity per particle");
    for_each_mut(out, par, |i, o| {
        let (phi_i, k_i) = (phi[i], k[i]);
        let term = |p: &swarf_kernel::Pair| {
            let j = p.j();
            vol[j] * harmonic_mean(k_i, k[j]) * (phi[j] - phi_i) * p.f
        };
        let (ra, rb) = (a.neighbours(i), b.neighbours(i));
        let mut s = 0.0;
        if rb.is_empty() {
            for p in ra {
                s += term(p);
            }
        } else {
            let (mut x, mut y) = (0, 0);
            while x < ra.len() || y < rb.len() {
                let take_a = y == rb.len() || (x < ra.len() && ra[x].j < rb[y].j);
                let p = if take_a { &ra[x] } else { &rb[y] };
                if take_a {
                    x += 1;
                } else {
                    y += 1;
                }
                s += term(p);
            }
        }
        *o = 2.0 * s;
    });
}
