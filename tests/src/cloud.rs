//! A particle arrangement with its neighbours and operator corrections, built in one call:
//! the setup shared by the operator suites and tests.

use swarf_kernel::lattice::{lattice, perturb};
use swarf_kernel::{CubicSpline, Kernel, NeighbourList, NeighbourSearch, Par, Vector};
use swarf_ops::{
    FmfsCorrection, Renormalisation, brookshaw_laplacian, corrected_gradient, fmfs_laplacian, surface_indicator,
};

/// Points, volumes, neighbours (cubic spline, h = 1.5 Δx) and the corrections of one cloud.
pub struct Cloud<const D: usize> {
    /// Positions.
    pub x: Vec<Vector<D>>,
    /// Volumes Δx^d.
    pub vol: Vec<f64>,
    /// Lattice spacing Δx.
    pub dx: f64,
    /// Neighbours with their geometry.
    pub nl: NeighbourList<D>,
    /// Randles–Libersky matrices.
    pub rl: Renormalisation<D>,
    /// FMFS corrections.
    pub fm: FmfsCorrection<D>,
}

impl<const D: usize> Cloud<D> {
    /// `n` points per side on [−1, 1]^d, each moved by up to ±`jitter` Δx per axis.
    pub fn square(n: usize, jitter: f64, seed: u64) -> Self {
        let dx = 2.0 / (n - 1) as f64;
        let mut x = lattice([n; D], dx, Vector::<D>::repeat(-1.0));
        if jitter > 0.0 {
            perturb(&mut x, jitter * dx, seed);
        }
        Self::new(x, dx)
    }

    /// Any cloud with spacing `dx` (volumes Δx^d, h = 1.5 Δx).
    pub fn new(x: Vec<Vector<D>>, dx: f64) -> Self {
        let vol = vec![dx.powi(D as i32); x.len()];
        let kernel = CubicSpline::<D>::new(1.5 * dx);
        let mut search = NeighbourSearch::new(kernel.support_radius(), 0.0);
        let mut nl = NeighbourList::new();
        search.update(&x, &kernel, Par::Rayon, &mut nl);
        let mut rl = Renormalisation::new();
        rl.compute(&vol, &nl, Par::Rayon);
        let mut fm = FmfsCorrection::new();
        fm.compute(&vol, &nl, &rl, Par::Rayon);
        Self { x, vol, dx, nl, rl, fm }
    }

    /// The field f sampled at the points.
    pub fn sample(&self, f: impl Fn(&Vector<D>) -> f64) -> Vec<f64> {
        self.x.iter().map(f).collect()
    }

    /// The FMFS Laplacian of `phi`.
    pub fn fmfs(&self, phi: &[f64], par: Par) -> Vec<f64> {
        let mut g = vec![Vector::<D>::zeros(); phi.len()];
        corrected_gradient(phi, &self.vol, &self.nl, &self.rl, par, &mut g);
        let mut lap = vec![0.0; phi.len()];
        fmfs_laplacian(phi, &g, &self.vol, &self.nl, &self.fm, par, &mut lap);
        lap
    }

    /// The Brookshaw Laplacian of `phi`.
    pub fn brookshaw(&self, phi: &[f64], par: Par) -> Vec<f64> {
        let mut lap = vec![0.0; phi.len()];
        brookshaw_laplacian(phi, &self.vol, &self.nl, par, &mut lap);
        lap
    }

    /// The corrected gradient of `phi`.
    pub fn gradient(&self, phi: &[f64], par: Par) -> Vec<Vector<D>> {
        let mut g = vec![Vector::<D>::zeros(); phi.len()];
        corrected_gradient(phi, &self.vol, &self.nl, &self.rl, par, &mut g);
        g
    }

    /// The surface indicator λ of every point.
    pub fn lambda(&self, par: Par) -> Vec<f64> {
        let mut l = vec![0.0; self.x.len()];
        surface_indicator(&self.rl, par, &mut l);
        l
    }

    /// The index of the point nearest to `p`.
    pub fn nearest(&self, p: Vector<D>) -> usize {
        let d = |i: usize| (self.x[i] - p).norm_squared();
        (0..self.x.len()).min_by(|&a, &b| d(a).total_cmp(&d(b))).expect("a non-empty cloud")
    }
}
