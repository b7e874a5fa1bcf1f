//! Smoothing kernels and the neighbour search of swarf.
//!
//! Everything here is generic over the space dimension `D` (1, 2 or 3) and knows nothing of
//! physics: a [`Kernel`] gives `W(r)` and its derivative, a [`NeighbourSearch`] turns a point
//! cloud into a [`NeighbourList`] in compressed rows with the per-pair kernel values
//! (`W`, `F = −W'(r)/r`) computed once, so that every operator that follows reads them
//! instead of recomputing them; the list keeps the positions, from which `r_ji = x_j − x_i`
//! is recomputed where it is needed (two subtractions cost less than storing it).
//!
//! ```
//! use swarf_kernel::{CubicSpline, Kernel, NeighbourSearch, NeighbourList, Par};
//! use nalgebra::Vector2;
//!
//! // A 10 × 10 lattice of spacing 1/8 and the usual smoothing length h = 1.5 Δx.
//! let dx = 0.125;
//! let x: Vec<Vector2<f64>> = (0..100)
//!     .map(|k| Vector2::new((k % 10) as f64 * dx, (k / 10) as f64 * dx))
//!     .collect();
//! let kernel = CubicSpline::<2>::new(1.5 * dx);
//! let mut search = NeighbourSearch::new(kernel.support_radius(), 0.0);
//! let mut nl = NeighbourList::new();
//! search.update(&x, &kernel, Par::Rayon, &mut nl);
//! // A particle in the middle sees the 24 lattice points with r < 2h = 3 Δx.
//! assert_eq!(nl.neighbours(55).len(), 24);
//! let p = nl.neighbours(55)[0];
//! // ∇W_ij = ∇W(x_i − x_j) = F r_ji
//! assert_eq!(nl.grad_w(55, &p), kernel.gradient(-nl.rji(55, &p)));
//! ```

pub mod kernel;
pub mod lattice;
pub mod neighbours;
mod par;

pub use kernel::{CubicSpline, Kernel, LaneKernel, WendlandC2};
pub use nalgebra;
pub use neighbours::{Kept, NeighbourList, NeighbourSearch, Pair, Row, brute_force_neighbours, cell_sort_permutation};
pub use par::{
    Par, TASK_LEN, fixed_sum, fixed_sum_mut, for_each_mut, for_each_row_mut, for_each_row_mut_with, in_pool,
};

/// A point (or vector) in `D` dimensions.
pub type Vector<const D: usize> = nalgebra::SVector<f64, D>;
/// A `D × D` matrix.
pub type Matrix<const D: usize> = nalgebra::SMatrix<f64, D, D>;
