//! Thermal model: surface detection, conservation, the step limit, and the fast suites.

use swarf_kernel::lattice::{SplitMix64, lattice};
use swarf_kernel::{CubicSpline, Kernel, NeighbourList, NeighbourSearch, Par, Vector};
use swarf_thermal::{Conduction, HeatSolver, ThermalModel, thermal_step_limit};

type V2 = Vector<2>;

fn conduction(x: &[V2], dx: f64) -> (NeighbourList<2>, Vec<f64>, Conduction<2>) {
    conduction_with(x, dx, true)
}

fn conduction_with(x: &[V2], dx: f64, refined: bool) -> (NeighbourList<2>, Vec<f64>, Conduction<2>) {
    let kernel = CubicSpline::<2>::new(1.5 * dx);
    let mut search = NeighbourSearch::new(kernel.support_radius(), 0.0);
    let mut nl = NeighbourList::new();
    search.update(x, &kernel, Par::Rayon, &mut nl);
    let vol = vec![dx * dx; x.len()];
    let mut c = Conduction::new(0.75, kernel.h());
    if !refined {
        c.refine_with_h = None;
    }
    c.update_geometry(&vol, &nl, true, Par::Rayon);
    (nl, vol, c)
}

/// An n × n square lattice on [0, 1]², each point moved by up to ±`jitter` Δx per axis.
fn perturbed_square(n: usize, jitter: f64, seed: u64) -> (Vec<V2>, f64) {
    let dx = 1.0 / (n - 1) as f64;
    let mut x = lattice([n, n], dx, V2::zeros());
    let mut rng = SplitMix64::new(seed);
    for p in x.iter_mut() {
        *p += V2::new(rng.symmetric(), rng.symmetric()) * (jitter * dx);
    }
    (x, dx)
}

#[test]
fn the_lambda_test_alone_finds_exactly_the_outer_layer_of_a_uniform_square() {
    // Uniform only: on a perturbed square the λ test alone flags some second-layer
    // particles (λ = 0.744 seen at ±10 % Δx), which the scan region removes (below).
    for jitter in [0.0] {
        let n = 25;
        let (x, dx) = perturbed_square(n, jitter, 3);
        let (_, _, c) = conduction_with(&x, dx, false);
        for k in 0..n * n {
            let (ix, iy) = (k % n, k / n);
            let outer = ix == 0 || iy == 0 || ix == n - 1 || iy == n - 1;
            assert_eq!(c.surface()[k], outer, "jitter {jitter}: particle ({ix}, {iy}) λ = {}", c.lambda()[k]);
        }
    }
}

#[test]
fn refined_surface_detection_finds_exactly_the_outer_layer_of_a_perturbed_square() {
    for (jitter, seed) in [(0.0, 1), (0.1, 3), (0.2, 4), (0.25, 5)] {
        let n = 25;
        let (x, dx) = perturbed_square(n, jitter, seed);
        let (_, _, c) = conduction_with(&x, dx, true);
        for k in 0..n * n {
            let (ix, iy) = (k % n, k / n);
            let outer = ix == 0 || iy == 0 || ix == n - 1 || iy == n - 1;
            assert_eq!(c.surface()[k], outer, "jitter {jitter}: particle ({ix}, {iy}) λ = {}", c.lambda()[k]);
        }
    }
}

#[test]
fn the_lambda_test_alone_misses_no_outer_particle_of_a_perturbed_square() {
    let n = 25;
    let (x, dx) = perturbed_square(n, 0.1, 3);
    let (_, _, c) = conduction_with(&x, dx, false);
    for k in 0..n * n {
        let (ix, iy) = (k % n, k / n);
        let layer = ix.min(iy).min(n - 1 - ix).min(n - 1 - iy);
        if layer == 0 {
            assert!(c.surface()[k], "outer particle ({ix}, {iy}) missed, λ = {}", c.lambda()[k]);
        } else if layer >= 2 {
            assert!(!c.surface()[k], "particle ({ix}, {iy}) in layer {layer} flagged, λ = {}", c.lambda()[k]);
        }
    }
}

#[test]
fn surface_detection_finds_every_exposed_particle_of_a_disc_with_a_hole() {
    let dx = 0.02;
    let (ri, ro) = (0.3, 1.0);
    let n = (2.0 * ro / dx) as usize + 1;
    let inside = |p: V2| (ri..=ro).contains(&p.norm());
    let x: Vec<V2> = lattice([n, n], dx, V2::repeat(-ro)).into_iter().filter(|p| inside(*p)).collect();
    let mut extra = [0usize; 2];
    for (k, refined) in [false, true].into_iter().enumerate() {
        let (_, _, c) = conduction_with(&x, dx, refined);
        // Exposed: a lattice neighbour (±Δx along an axis) is missing.
        let mut exposed = 0;
        for (i, p) in x.iter().enumerate() {
            let open = [V2::new(dx, 0.0), V2::new(-dx, 0.0), V2::new(0.0, dx), V2::new(0.0, -dx)]
                .iter()
                .any(|d| !inside(p + d));
            if open {
                exposed += 1;
                assert!(
                    c.surface()[i],
                    "refined {refined}: exposed particle at {p:?} not flagged, λ = {}",
                    c.lambda()[i]
                );
            } else if c.surface()[i] {
                extra[k] += 1;
                // A curved lattice boundary has a ragged second layer, part of which the λ
                // test flags too; nothing deeper.
                let depth = (ro - p.norm()).min(p.norm() - ri);
                assert!(depth < 2.0 * dx, "particle at {p:?}, {depth:.3} from the boundary, flagged");
            }
        }
        assert!(exposed > 100 && extra[k] < exposed);
        eprintln!("refined {refined}: {exposed} exposed, {} more flagged", extra[k]);
    }
    // The scan-region test removes most of the second-layer flags.
    assert!(extra[1] * 4 < extra[0], "{extra:?}");
}

#[test]
fn conduction_between_two_materials_conserves_heat_to_round_off() {
    let n = 30;
    let dx = 1.0 / (n - 1) as f64;
    let x = lattice([n, n], dx, V2::zeros());
    let (nl, vol, mut c) = conduction(&x, dx);
    let k: Vec<f64> = x.iter().map(|p| if p.x < 0.5 { 88.0 } else { 7.3 }).collect();
    let t: Vec<f64> = x.iter().map(|p| 300.0 + 500.0 * (3.0 * p.x).sin() * p.y * p.y).collect();
    for model in [ThermalModel::Reference, ThermalModel::Enhanced] {
        let mut out = vec![0.0; x.len()];
        c.div_k_grad(model, &t, &k, &vol, &nl, Par::Rayon, &mut out);
        let total: f64 = out.iter().zip(&vol).map(|(o, v)| o * v).sum();
        let scale: f64 = out.iter().zip(&vol).map(|(o, v)| (o * v).abs()).sum();
        assert!(total.abs() < 1e-13 * scale, "{model:?}: Σ V ∇·(k∇T) = {total:e} of {scale:e}");
    }
}

/// The step limit the heat solver and the cut both use is a stability limit: the
/// explicit conduction step damps the shortest wave (a checkerboard, the fastest mode of
/// the discrete operator) at the limit and at 1.5 times it, and amplifies it at 2.5 times
/// the limit (from ±1 K to ±7·10⁶ K in 40 steps): the operator's stability bound lies
/// between 1.5 and 2 times the limit, and a limit raised past it fails here.
#[test]
fn the_thermal_step_limit_is_a_stability_limit() {
    let (dx, n) = (1e-5, 24);
    let (k, rho_cp) = (7.3, 4430.0 * 580.0);
    let limit = thermal_step_limit(&[rho_cp, 1e9], &[k, 1.0], 1.5 * dx);
    assert_eq!(limit, thermal_step_limit(&[rho_cp], &[k], 1.5 * dx), "the smallest over the materials");
    let x = lattice([n, n], dx, V2::zeros());
    let t0: Vec<f64> = (0..n * n).map(|i| 300.0 + if (i % n + i / n) % 2 == 0 { 1.0 } else { -1.0 }).collect();
    // The checkerboard's amplitude in the interior, after `steps` steps of `dt`.
    let amplitude = |dt: f64, steps: usize| {
        let mut s = HeatSolver::new(x.clone(), dx, k, rho_cp, t0.clone(), ThermalModel::Reference);
        assert_eq!(s.dt, limit, "the solver steps at the limit");
        s.dt = dt;
        for _ in 0..steps {
            s.step();
        }
        (0..n * n)
            .filter(|&i| (4..n - 4).contains(&(i % n)) && (4..n - 4).contains(&(i / n)))
            .map(|i| (s.t[i] - 300.0).abs())
            .fold(0.0, f64::max)
    };
    let at_limit = amplitude(limit, 40);
    assert!(at_limit < 0.5, "at the limit the checkerboard decays: {at_limit}");
    let margin = amplitude(1.5 * limit, 40);
    assert!(margin < 0.5, "at 1.5 times the limit it still decays: {margin}");
    let above = amplitude(2.5 * limit, 40);
    assert!(above > 100.0, "at 2.5 times the limit it grows: {above}");
}

#[test]
fn fast_thermal_suites_pass() {
    use swarf_tests::thermal::{heat_free_surface_insulated, radiation_lumped};
    crate::quick_suites_pass(&[
        heat_free_surface_insulated,
        radiation_lumped,
        swarf_tests::operators::surface_detection,
    ]);
}

#[test]
fn the_enhanced_models_brookshaw_band_is_two_supports_deep() {
    // h = 1.5 Δx: the support reaches two layers in, so the band is the surface layer, the
    // two layers with a surface neighbour, and the two layers beside those: five in all.
    let n = 24;
    let (x, dx) = perturbed_square(n, 0.0, 0);
    let (nl, vol, mut c) = conduction(&x, dx);
    let t: Vec<f64> = x.iter().map(|p| 1.0 + p.x * p.y).collect();
    let k = vec![1.0; x.len()];
    let mut out = vec![0.0; x.len()];
    c.div_k_grad(ThermalModel::Enhanced, &t, &k, &vol, &nl, Par::Rayon, &mut out);
    for i in 0..x.len() {
        let (ix, iy) = (i % n, i / n);
        let depth = ix.min(iy).min(n - 1 - ix).min(n - 1 - iy);
        assert_eq!(c.uses_fmfs(i), depth >= 5, "particle ({ix}, {iy}) at depth {depth}");
    }
}
