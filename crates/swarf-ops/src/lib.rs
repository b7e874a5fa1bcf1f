//! Meshless operators on point clouds, in 2D and 3D.
//!
//! Plain functions over slices and a [`NeighbourList`](swarf_kernel::NeighbourList): the
//! caller owns every output slice, each particle reads its neighbours and writes only its
//! own entry, and the results are the same bit for bit on any number of threads. Nothing
//! here knows of materials, time steps or boundary conditions.
//!
//! | operator | function | exact for |
//! | --- | --- | --- |
//! | Randles–Libersky matrices M_i | [`Renormalisation::compute`] | — |
//! | plain gradient | [`gradient`] | constants |
//! | corrected gradient | [`corrected_gradient`], [`corrected_vector_gradient`] | linear fields |
//! | surface indicator λ_i | [`surface_indicator`] | — |
//! | Brookshaw Laplacian | [`brookshaw_laplacian`], [`brookshaw_div_k_grad`] | quadratics, inside a regular lattice only |
//! | FMFS Laplacian | [`FmfsCorrection::compute`], [`fmfs_laplacian`] | quadratics, on any well-conditioned cloud |
//!
//! Where M_i or the FMFS system is ill conditioned, the particle is reported
//! ([`Renormalisation::ill_conditioned`], [`FmfsCorrection::ill_conditioned`]) and the
//! uncorrected form is used for it; nothing turns into NaN.
//!
//! # Example: the FMFS Laplacian on your own point cloud
//!
//! ```
//! use swarf_kernel::{CubicSpline, Kernel, NeighbourList, NeighbourSearch, Par, Vector};
//! use swarf_ops::{FmfsCorrection, Renormalisation, corrected_gradient, fmfs_laplacian};
//!
//! // Any cloud will do; here a jittered 30 × 30 lattice on [0, 1]² with volumes Δx².
//! let n = 30;
//! let dx = 1.0 / (n - 1) as f64;
//! let mut x = swarf_kernel::lattice::lattice([n, n], dx, Vector::<2>::zeros());
//! swarf_kernel::lattice::perturb(&mut x, 0.2 * dx, 42);
//! let vol = vec![dx * dx; x.len()];
//! let phi: Vec<f64> = x.iter().map(|p| 3.0 * p.x * p.x - p.x * p.y + 2.0 * p.y * p.y).collect();
//!
//! // Neighbours and their geometry, once per arrangement.
//! let kernel = CubicSpline::<2>::new(1.5 * dx);
//! let mut search = NeighbourSearch::new(kernel.support_radius(), 0.0);
//! let mut nl = NeighbourList::new();
//! search.update(&x, &kernel, Par::Rayon, &mut nl);
//!
//! // Phase 1: Randles–Libersky matrices; phase 2: FMFS corrections.
//! let mut rl = Renormalisation::new();
//! rl.compute(&vol, &nl, Par::Rayon);
//! let mut fm = FmfsCorrection::new();
//! fm.compute(&vol, &nl, &rl, Par::Rayon);
//!
//! // Per field: corrected gradient, then the Laplacian.
//! let mut grad = vec![Vector::<2>::zeros(); x.len()];
//! corrected_gradient(&phi, &vol, &nl, &rl, Par::Rayon, &mut grad);
//! let mut lap = vec![0.0; x.len()];
//! fmfs_laplacian(&phi, &grad, &vol, &nl, &fm, Par::Rayon, &mut lap);
//!
//! // ∇²φ = 6 + 4 = 10 everywhere, edges and corners included.
//! assert!(lap.iter().all(|l| (l - 10.0).abs() < 1e-8));
//! assert_eq!(fm.ill_conditioned().count(), 0);
//! ```

mod brookshaw;
mod dense;
mod fatehi_manzari;
mod randles_libersky;

pub use brookshaw::{brookshaw_div_k_grad, brookshaw_div_k_grad_merged, brookshaw_laplacian, harmonic_mean};
pub use fatehi_manzari::{FmfsCorrection, FmfsEntry, fmfs_laplacian};
pub use randles_libersky::{
    DEFAULT_MIN_RCOND, LAMBDA_OPEN, Renormalisation, RlMatrix, corrected_gradient, corrected_vector_gradient, gradient,
    rl_matrix, surface_indicator, surface_refined,
};
pub use swarf_kernel::Par;
