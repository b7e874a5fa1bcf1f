//! Exactness, conservation and determinism of the operators of `swarf-ops`.

use proptest::prelude::*;
use swarf_kernel::{CubicSpline, Kernel, Matrix, NeighbourList, NeighbourSearch, Par, Vector};
use swarf_ops::*;
use swarf_tests::cloud::Cloud;

fn cloud<const D: usize>(n: usize, jitter: f64, seed: u64) -> Cloud<D> {
    Cloud::square(n, jitter, seed)
}

/// A random quadratic φ = c + b·x + ½ xᵀ H x and its Laplacian tr H.
fn quadratic<const D: usize>(coef: &[f64]) -> (impl Fn(&Vector<D>) -> f64, f64) {
    let c = coef[0];
    let b = Vector::<D>::from_fn(|k, _| coef[1 + k]);
    let h = Matrix::<D>::from_fn(|r, s| coef[1 + D + r.min(s) * D + r.max(s)]);
    let tr = h.trace();
    (move |x: &Vector<D>| c + b.dot(x) + 0.5 * x.dot(&(h * x)), tr)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn fmfs_is_exact_for_random_quadratics_2d(
        coef in prop::collection::vec(-3.0f64..3.0, 8),
        n in 8usize..20,
        jitter in 0.0f64..0.3,
        seed in 0u64..1000,
    ) {
        let c = cloud::<2>(n, jitter, seed);
        let (phi, tr) = quadratic::<2>(&coef);
        let f: Vec<f64> = c.x.iter().map(&phi).collect();
        let lap = c.fmfs(&f, Par::Rayon);
        prop_assert_eq!(c.fm.ill_conditioned().count(), 0);
        let scale = 1.0 + coef.iter().map(|v| v.abs()).sum::<f64>();
        for (i, l) in lap.iter().enumerate() {
            prop_assert!((l - tr).abs() < 1e-11 * scale * (n * n) as f64, "particle {} at {:?}: {} vs {}", i, c.x[i], l, tr);
        }
    }

    #[test]
    fn fmfs_is_exact_for_random_quadratics_3d(
        coef in prop::collection::vec(-3.0f64..3.0, 13),
        n in 5usize..9,
        jitter in 0.0f64..0.3,
        seed in 0u64..1000,
    ) {
        fmfs_exact_3d(&coef, n, jitter, seed)?;
    }

    #[test]
    fn corrected_gradient_is_exact_for_linear_fields(
        coef in prop::collection::vec(-5.0f64..5.0, 4),
        jitter in 0.0f64..0.4,
        seed in 0u64..1000,
    ) {
        let c = cloud::<3>(6, jitter, seed);
        let b = Vector::<3>::new(coef[1], coef[2], coef[3]);
        let f: Vec<f64> = c.x.iter().map(|p| coef[0] + b.dot(p)).collect();
        let mut g = vec![Vector::<3>::zeros(); f.len()];
        corrected_gradient(&f, &c.vol, &c.nl, &c.rl, Par::Rayon, &mut g);
        for gi in &g {
            prop_assert!((gi - b).norm() < 1e-12 * (1.0 + b.norm()) * 10.0);
        }
        // The vector form: v = A x + v0 has L = A.
        let a = Matrix::<3>::from_fn(|r, s| coef[(r + 2 * s) % 4] - 0.5 * r as f64);
        let v: Vec<Vector<3>> = c.x.iter().map(|p| a * p + b).collect();
        let mut l = vec![Matrix::<3>::zeros(); v.len()];
        corrected_vector_gradient(&v, &c.vol, &c.nl, &c.rl, Par::Rayon, &mut l);
        for li in &l {
            prop_assert!((li - a).abs().max() < 1e-11 * (1.0 + a.abs().max()));
        }
    }
}

#[test]
fn corrected_gradient_2d_at_corners_but_plain_gradient_is_not() {
    let c = cloud::<2>(21, 0.2, 5);
    let f: Vec<f64> = c.x.iter().map(|p| 2.0 * p.x - 3.0 * p.y + 1.0).collect();
    let mut g = vec![Vector::<2>::zeros(); f.len()];
    corrected_gradient(&f, &c.vol, &c.nl, &c.rl, Par::Seq, &mut g);
    let err = g.iter().map(|gi| (gi - Vector::<2>::new(2.0, -3.0)).norm()).fold(0.0, f64::max);
    assert!(err < 1e-12, "corrected gradient error {err}");
    gradient(&f, &c.vol, &c.nl, Par::Seq, &mut g);
    let corner = (g[0] - Vector::<2>::new(2.0, -3.0)).norm();
    assert!(corner > 0.5, "the plain gradient should be inconsistent at a corner, error {corner}");
}

#[test]
fn surface_indicator_on_a_square_lattice() {
    let c = cloud::<2>(21, 0.0, 0);
    let mut lambda = vec![0.0; c.x.len()];
    surface_indicator(&c.rl, Par::Rayon, &mut lambda);
    let at = |ix: usize, iy: usize| lambda[iy * 21 + ix];
    assert!((at(20, 20) - 0.24).abs() < 0.02, "corner {}", at(20, 20));
    assert!((at(10, 20) - 0.50).abs() < 0.02, "edge {}", at(10, 20));
    assert!((at(10, 10) - 1.0).abs() < 0.02, "centre {}", at(10, 10));
}

#[test]
fn brookshaw_conserves_and_is_exact_inside_a_lattice() {
    let c = cloud::<2>(21, 0.0, 0);
    let f: Vec<f64> = c.x.iter().map(|p| p.x * p.x + p.y * p.y).collect();
    let mut lap = vec![0.0; f.len()];
    brookshaw_laplacian(&f, &c.vol, &c.nl, Par::Rayon, &mut lap);
    // Σ V_i ⟨∇²φ⟩_i = 0 for equal volumes: pairwise antisymmetry.
    let total: f64 = lap.iter().zip(&c.vol).map(|(l, v)| l * v).sum();
    let scale: f64 = lap.iter().zip(&c.vol).map(|(l, v)| (l * v).abs()).sum();
    assert!(total.abs() < 1e-13 * scale);
    // Deep inside the lattice the second moment is nearly exact (kernel sums are not
    // integrals: a few per cent for h = 1.5 Δx).
    assert!((lap[10 * 21 + 10] - 4.0).abs() < 0.1, "centre {}", lap[10 * 21 + 10]);
    // With the harmonic-mean conductivity the heat flux is conservative too.
    let k: Vec<f64> = c.x.iter().map(|p| if p.x < 0.0 { 88.0 } else { 7.3 }).collect();
    let mut div = vec![0.0; f.len()];
    brookshaw_div_k_grad(&f, &k, &c.vol, &c.nl, Par::Rayon, &mut div);
    let total: f64 = div.iter().zip(&c.vol).map(|(l, v)| l * v).sum();
    let scale: f64 = div.iter().zip(&c.vol).map(|(l, v)| (l * v).abs()).sum();
    assert!(total.abs() < 1e-13 * scale);
    assert_eq!(harmonic_mean(0.0, 0.0), 0.0);
    assert!((harmonic_mean(88.0, 7.3) - 2.0 * 88.0 * 7.3 / 95.3).abs() < 1e-12);
}

#[test]
fn isolated_and_collinear_particles_are_reported_not_nan() {
    // Three particles on a line and one far away: M is singular for all of them.
    let x = vec![
        Vector::<2>::new(0.0, 0.0),
        Vector::<2>::new(0.1, 0.0),
        Vector::<2>::new(0.2, 0.0),
        Vector::<2>::new(5.0, 5.0),
    ];
    let vol = vec![0.01; 4];
    let kernel = CubicSpline::<2>::new(0.15);
    let mut search = NeighbourSearch::new(kernel.support_radius(), 0.0);
    let mut nl = NeighbourList::new();
    search.update(&x, &kernel, Par::Seq, &mut nl);
    let mut rl = Renormalisation::new();
    rl.compute(&vol, &nl, Par::Seq);
    assert_eq!(rl.ill_conditioned().collect::<Vec<_>>(), vec![0, 1, 2, 3]);
    let mut fm = FmfsCorrection::new();
    fm.compute(&vol, &nl, &rl, Par::Seq);
    assert_eq!(fm.ill_conditioned().count(), 4);
    let f: Vec<f64> = x.iter().map(|p| p.x * p.x).collect();
    let mut g = vec![Vector::<2>::zeros(); 4];
    corrected_gradient(&f, &vol, &nl, &rl, Par::Seq, &mut g);
    let mut lap = vec![0.0; 4];
    fmfs_laplacian(&f, &g, &vol, &nl, &fm, Par::Seq, &mut lap);
    assert!(lap.iter().chain(g.iter().flat_map(|v| v.iter())).all(|v| v.is_finite()));
    let mut lambda = vec![0.0; 4];
    surface_indicator(&rl, Par::Seq, &mut lambda);
    assert!(lambda.iter().all(|l| l.abs() < 1e-12));
}

#[test]
fn parallel_equals_sequential_bit_for_bit() {
    let c = cloud::<2>(120, 0.25, 9);
    let f: Vec<f64> = c.x.iter().map(|p| (3.0 * p.x).sin() * (2.0 * p.y).exp()).collect();
    let run = |par: Par| {
        let mut rl = Renormalisation::new();
        rl.compute(&c.vol, &c.nl, par);
        let mut fm = FmfsCorrection::new();
        fm.compute(&c.vol, &c.nl, &rl, par);
        let mut g = vec![Vector::<2>::zeros(); f.len()];
        corrected_gradient(&f, &c.vol, &c.nl, &rl, par, &mut g);
        let mut lap = vec![0.0; f.len()];
        fmfs_laplacian(&f, &g, &c.vol, &c.nl, &fm, par, &mut lap);
        let mut b = vec![0.0; f.len()];
        brookshaw_laplacian(&f, &c.vol, &c.nl, par, &mut b);
        let mut lambda = vec![0.0; f.len()];
        surface_indicator(&rl, par, &mut lambda);
        (g, lap, b, lambda)
    };
    let seq = run(Par::Seq);
    let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap().install(|| run(Par::Rayon));
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(|| run(Par::Rayon));
    assert_eq!(seq, two);
    assert_eq!(seq, one);
}

#[test]
fn split_lists_give_the_bits_of_the_whole_list() {
    // Two "bodies": the left and the right half of a jittered square, with different k.
    let c = cloud::<2>(17, 0.2, 5);
    let kernel = CubicSpline::<2>::new(1.5 * c.dx);
    let body = |i: usize| c.x[i].x < 0.1;
    let mut search = NeighbourSearch::new(kernel.support_radius(), 0.3 * c.dx);
    let (mut all, mut within, mut across) = (NeighbourList::new(), NeighbourList::new(), NeighbourList::new());
    search.update(&c.x, &kernel, Par::Rayon, &mut all);
    search.fill_where(&c.x, &kernel, Par::Rayon, &|i, j| body(i) == body(j), &mut within);
    search.fill_where(&c.x, &kernel, Par::Seq, &|i, j| body(i) != body(j), &mut across);
    assert_eq!(within.num_pairs() + across.num_pairs(), all.num_pairs());
    assert!(across.num_pairs() > 0 && within.num_pairs() > 0);
    for i in 0..c.x.len() {
        assert!(within.neighbours(i).iter().all(|p| body(p.j()) == body(i)));
        assert!(across.neighbours(i).iter().all(|p| body(p.j()) != body(i)));
    }
    let f: Vec<f64> = c.x.iter().map(|p| (2.0 * p.x).sin() + p.y * p.y).collect();
    let k: Vec<f64> = c.x.iter().map(|p| if p.x < 0.1 { 88.0 } else { 7.3 }).collect();
    let (mut whole, mut merged) = (vec![0.0; f.len()], vec![0.0; f.len()]);
    brookshaw_div_k_grad(&f, &k, &c.vol, &all, Par::Rayon, &mut whole);
    brookshaw_div_k_grad_merged(&f, &k, &c.vol, &within, &across, Par::Rayon, &mut merged);
    assert_eq!(
        whole.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        merged.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    // With an empty second list the merged form is the plain one.
    brookshaw_div_k_grad_merged(&f, &k, &c.vol, &all, &NeighbourList::empty(all.positions()), Par::Seq, &mut merged);
    assert_eq!(whole, merged);
}

/// FMFS of a quadratic on a jittered 3D cloud: exact up to round-off amplified by the
/// G system's condition.
fn fmfs_exact_3d(coef: &[f64], n: usize, jitter: f64, seed: u64) -> Result<(), TestCaseError> {
    let c = cloud::<3>(n, jitter, seed);
    let (phi, tr) = quadratic::<3>(coef);
    let f: Vec<f64> = c.x.iter().map(&phi).collect();
    let lap = c.fmfs(&f, Par::Rayon);
    prop_assert_eq!(c.fm.ill_conditioned().count(), 0);
    let scale = 1.0 + coef.iter().map(|v| v.abs()).sum::<f64>();
    for (i, l) in lap.iter().enumerate() {
        // Exact up to round-off amplified by the G system's condition (a jittered 3D
        // cloud can leave it near 10⁻⁶: seed 177, n = 8, jitter 0.25 lost 5·10⁻⁸).
        let amplification = (1e-3 / c.fm.get(i).rcond).max(1.0);
        prop_assert!(
            (l - tr).abs() < 1e-11 * amplification * scale * (n * n) as f64,
            "particle {}: {} vs {} (rcond {:e})",
            i,
            l,
            tr,
            c.fm.get(i).rcond
        );
    }
    Ok(())
}

#[test]
fn fmfs_is_exact_on_a_poorly_conditioned_3d_cloud() {
    // A case proptest found: one particle's G system has a condition near 10⁶.
    let mut coef = [0.0; 13];
    coef[3] = 0.8406847486930308;
    coef[8] = -2.9997035829852257;
    fmfs_exact_3d(&coef, 8, 0.2519387401022714, 177).unwrap();
}
