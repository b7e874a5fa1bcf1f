//! Thermal suites: conduction problems with analytical answers (`docs/model.md`, "Heat").

use std::f64::consts::PI;

use swarf_kernel::Vector;
use swarf_kernel::lattice::{SplitMix64, lattice};
use swarf_thermal::{Convection, HeatSolver, Radiation, STEFAN_BOLTZMANN, SurfaceLaw, ThermalModel};

use crate::plot::{Series, loglog, particle_map};
use crate::report::observed_order;
use crate::{Options, Report};

type V2 = Vector<2>;

/// A square lattice of `n` × `n` points spanning [0, side]² (points on the edges), with the
/// interior points moved by up to ±`jitter` Δx.
fn plate_cloud(n: usize, side: f64, jitter: f64, seed: u64) -> (Vec<V2>, f64, Vec<bool>) {
    let dx = side / (n - 1) as f64;
    let mut x = lattice([n, n], dx, V2::zeros());
    let edge: Vec<bool> = (0..n * n).map(|k| k % n == 0 || k % n == n - 1 || k / n == 0 || k / n == n - 1).collect();
    let mut rng = SplitMix64::new(seed);
    for (p, &e) in x.iter_mut().zip(&edge) {
        let (a, b) = (rng.symmetric(), rng.symmetric());
        if !e {
            *p += V2::new(a, b) * (jitter * dx);
        }
    }
    (x, dx, edge)
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), e| (s + e * e, n + 1));
    (s / n as f64).sqrt()
}

/// Unit square, α = 1, T0 = sin πx sin πy, T = 0 on the edges, compared at t = 0.05 with
/// exp(−2π² t) sin πx sin πy; on the perturbed clouds (±25 % Δx) the error is the RMS over
/// five seeds.
pub fn heat_plate_dirichlet(opts: &Options, r: &mut Report) {
    let case = "heat_plate_dirichlet";
    // The quick suite fits its orders over coarser spacings (the cost grows as N⁴).
    let sides: [usize; 3] = if opts.quick { [21, 31, 41] } else { [21, 41, 81] };
    let t_end = 0.05;
    let mut curves = Vec::new();
    let mut l2_n41 = [0.0; 2];
    for (m, (model, name)) in
        [(ThermalModel::Enhanced, "fmfs"), (ThermalModel::Reference, "brookshaw")].into_iter().enumerate()
    {
        for (jitter, arr) in [(0.0, "uniform"), (0.25, "perturbed")] {
            let mut errs = Vec::new();
            for &n in &sides {
                let seeds: &[u64] = if jitter > 0.0 { &[0, 1, 2, 3, 4] } else { &[0] };
                let mut sq = 0.0;
                for &seed in seeds {
                    let (x, dx, edge) = plate_cloud(n, 1.0, jitter, 7 + n as u64 + 1000 * seed);
                    let t0: Vec<f64> = x.iter().map(|p| (PI * p.x).sin() * (PI * p.y).sin()).collect();
                    let mut s = HeatSolver::new(x, dx, 1.0, 1.0, t0, model).with_dirichlet(edge.clone(), 0.0);
                    s.run_until(t_end);
                    let decay = (-2.0 * PI * PI * t_end).exp();
                    let err = rms((0..s.t.len()).filter(|&i| !edge[i]).map(|i| {
                        let p = s.x()[i];
                        s.t[i] - decay * (PI * p.x).sin() * (PI * p.y).sin()
                    }));
                    sq += err * err;
                }
                let err = (sq / seeds.len() as f64).sqrt();
                errs.push(err);
                if n == 41 && jitter == 0.0 {
                    r.num(case, &format!("{name}_l2_interior_n41"), err);
                }
                if n == 41 && jitter > 0.0 {
                    r.num(case, &format!("{name}_l2_interior_perturbed_n41"), err);
                    l2_n41[m] = err;
                }
            }
            let dxs: Vec<f64> = sides.iter().map(|&n| 1.0 / (n - 1) as f64).collect();
            let order = observed_order(&dxs, &errs);
            let metric = format!("{name}_order_l2_{arr}");
            match metric.as_str() {
                "fmfs_order_l2_uniform" => r.above(case, &metric, order, 1.8),
                "fmfs_order_l2_perturbed" => r.above(case, &metric, order, 1.25),
                _ => r.num(case, &metric, order),
            }
            curves.push(Series { label: format!("{name} {arr}"), x: dxs, y: errs });
        }
    }
    r.below(case, "fmfs_over_brookshaw_l2_perturbed_n41", l2_n41[0] / l2_n41[1], 0.5);
    if let Some(dir) = &opts.plot_dir {
        let path = dir.join("heat_plate_dirichlet.png");
        if let Err(e) = loglog(&path, "Heat plate, Dirichlet: L2 error at t = 0.05", "Δx", "L2 error", &curves) {
            eprintln!("warning: could not write {}: {e}", path.display());
        }
    }
}

/// All edges free and insulated, T0 = 1 + cos πx: FMFS at the surface too is unstable,
/// the hybrid is not; energy is conserved by Brookshaw and (not exactly) by the hybrid.
pub fn heat_free_surface_insulated(_: &Options, r: &mut Report) {
    let case = "heat_free_surface_insulated";
    let n = 31;
    let (x, dx, _) = plate_cloud(n, 1.0, 0.0, 0);
    let t0: Vec<f64> = x.iter().map(|p| 1.0 + (PI * p.x).cos()).collect();
    let t_end = 0.2;
    let run = |model, everywhere: bool| {
        let mut s = HeatSolver::new(x.clone(), dx, 1.0, 1.0, t0.clone(), model);
        if everywhere {
            s.fmfs_everywhere();
        }
        let spread0 = 1.0;
        let mut growth: f64 = 0.0;
        while s.time < t_end && s.is_finite() {
            s.step();
            let mean = s.thermal_energy() / (n * n) as f64 / (dx * dx);
            let spread = s.t.iter().map(|t| (t - mean).abs()).fold(0.0, f64::max);
            growth = growth.max(spread / spread0);
            if growth > 1e6 {
                break;
            }
        }
        let drift = (s.thermal_energy() - s.audit.initial_thermal) / s.audit.initial_thermal;
        (growth, drift)
    };
    let (g_all, _) = run(ThermalModel::Enhanced, true);
    let (g_hyb, d_hyb) = run(ThermalModel::Enhanced, false);
    let (_, d_b) = run(ThermalModel::Reference, false);
    // A NaN (the run blew up) counts as unstable.
    r.expect(case, "fmfs_everywhere_unstable", g_all.is_nan() || g_all >= 10.0, true);
    r.num(case, "fmfs_everywhere_max_growth", g_all);
    r.below(case, "hybrid_max_growth", g_hyb, 1.0 + 1e-9);
    r.below(case, "brookshaw_energy_drift_rel", d_b.abs(), 1e-12);
    r.num(case, "hybrid_energy_drift_rel", d_hyb);
}

/// ζ_n of ζ tan ζ = Bi, n = 0, 1, …
fn robin_roots(bi: f64, count: usize) -> Vec<f64> {
    (0..count)
        .map(|n| {
            let (mut lo, mut hi) = (n as f64 * PI, n as f64 * PI + 0.5 * PI - 1e-15);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if mid * mid.tan() - bi > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            0.5 * (lo + hi)
        })
        .collect()
}

/// θ/θ0 of a plane wall of half-width L with h on both faces, at x/L and Fo.
fn plane_wall(roots: &[f64], xi: f64, fo: f64) -> f64 {
    roots.iter().map(|&z| 4.0 * z.sin() / (2.0 * z + (2.0 * z).sin()) * (-z * z * fo).exp() * (z * xi).cos()).sum()
}

/// A square of half-width L = 1 with Bi = 1 on all sides, from T = 1 into T∞ = 0:
/// the product of two plane-wall series, at Fo = 0.2 and 0.5.
pub fn heat_square_convective(opts: &Options, r: &mut Report) {
    let case = "heat_square_convective";
    let roots = robin_roots(1.0, 60);
    let counts = [20usize, 40, 80];
    let mut curves = Vec::new();
    let mut final_l2 = [[0.0; 3]; 2];
    // L2 at N = 40 and Fo = 0.2, per model.
    let mut early_l2 = [0.0; 2];
    for (m, (model, name)) in
        [(ThermalModel::Reference, "reference"), (ThermalModel::Enhanced, "enhanced")].into_iter().enumerate()
    {
        for (k, &n) in counts.iter().enumerate() {
            // Particles at the centres of n × n cells of [−1, 1]².
            let dx = 2.0 / n as f64;
            let x = lattice([n, n], dx, V2::repeat(-1.0 + 0.5 * dx));
            let t0 = vec![1.0; x.len()];
            let mut s = HeatSolver::new(x, dx, 1.0, 1.0, t0, model)
                .with_surfaces(vec![SurfaceLaw::Convection(Convection { h: 1.0, ambient: 0.0 })]);
            let mut l2 = 0.0;
            for fo in [0.2, 0.5] {
                s.run_until(fo);
                l2 = rms((0..s.t.len()).map(|i| {
                    let p = s.x()[i];
                    s.t[i] - plane_wall(&roots, p.x, fo) * plane_wall(&roots, p.y, fo)
                }));
                if n == 40 {
                    let tag = if fo == 0.2 { "fo0_2" } else { "fo0_5" };
                    if fo == 0.2 {
                        early_l2[m] = l2;
                    }
                    r.num(case, &format!("{name}_l2_n40_{tag}"), l2);
                }
            }
            final_l2[m][k] = l2;
            if n == 40
                && model == ThermalModel::Enhanced
                && let Some(dir) = &opts.plot_dir
            {
                let path = dir.join("heat_square_convective_map.png");
                let xs: Vec<[f64; 2]> = s.x().iter().map(|p| [p.x, p.y]).collect();
                let title = "Convective square, enhanced model, N = 40: T/T0 at Fo = 0.5";
                if let Err(e) = particle_map(&path, title, &xs, &s.t, dx, "T / T0") {
                    eprintln!("warning: could not write {}: {e}", path.display());
                }
            }
            if n == 40 {
                r.num(case, &format!("{name}_l2_n40"), l2);
            }
            if n == 80 {
                let c = (0..s.t.len()).min_by(|&a, &b| s.x()[a].norm().total_cmp(&s.x()[b].norm())).expect("particles");
                let p = s.x()[c];
                let exact = plane_wall(&roots, p.x, 0.5) * plane_wall(&roots, p.y, 0.5);
                r.num(case, &format!("{name}_centre_rel_error_n80"), (s.t[c] - exact).abs() / exact);
            }
        }
        let dxs: Vec<f64> = counts.iter().map(|&n| 2.0 / n as f64).collect();
        let order = observed_order(&dxs, &final_l2[m]);
        if model == ThermalModel::Enhanced {
            r.above(case, "enhanced_order", order, 1.0);
        } else {
            r.num(case, "reference_order", order);
        }
        curves.push(Series { label: name.into(), x: dxs, y: final_l2[m].to_vec() });
    }
    // The enhanced model is at least as accurate as the reference one at both times and
    // both finer resolutions (the seam design in docs/verification.md).
    r.expect(case, "enhanced_at_least_as_accurate", final_l2[1][1] <= final_l2[0][1], true);
    r.below(case, "enhanced_over_reference_l2_n40", final_l2[1][1] / final_l2[0][1], 1.0);
    r.below(case, "enhanced_over_reference_l2_n40_fo0_2", early_l2[1] / early_l2[0], 1.0);
    r.below(case, "enhanced_over_reference_l2_n80", final_l2[1][2] / final_l2[0][2], 1.0);
    if let Some(dir) = &opts.plot_dir {
        let path = dir.join("heat_square_convective.png");
        if let Err(e) = loglog(&path, "Convective square, Bi = 1: L2 error at Fo = 0.5", "Δx", "L2 error", &curves) {
            eprintln!("warning: could not write {}: {e}", path.display());
        }
    }
}

/// A small, well-conducting body cooling by radiation only, from 1000 K into 300 K,
/// against the lumped ODE dT/dt = −ε σ A (T⁴ − T∞⁴) / (ρ c_p V) integrated by RK4.
pub fn radiation_lumped(_: &Options, r: &mut Report) {
    let case = "radiation_lumped";
    let n = 12;
    let dx = 1e-4;
    let (k, rho_cp, eps) = (10.0, 15_250.0 * 292.0, 0.3);
    let x = lattice([n, n], dx, V2::zeros());
    let rad = Radiation { emissivity: eps, sigma: STEFAN_BOLTZMANN, ambient: 300.0 };
    let mut s = HeatSolver::new(x, dx, k, rho_cp, vec![1000.0; n * n], ThermalModel::Enhanced)
        .with_surfaces(vec![SurfaceLaw::Radiation(rad)]);
    let open = s.open().iter().filter(|&&o| o).count();
    r.within(case, "open_particles_over_perimeter", open as f64 / (4 * (n - 1)) as f64, 1.0, 1.0);
    let t_end = 10.0;
    s.run_until(t_end);
    let mean = s.t.iter().sum::<f64>() / s.t.len() as f64;
    // The lumped body as the particles represent it: V = n² Δx², A = (open particles) Δx.
    let (area, vol) = (open as f64 * dx, (n * n) as f64 * dx * dx);
    let f = |t: f64| -eps * STEFAN_BOLTZMANN * area * (t.powi(4) - 300f64.powi(4)) / (rho_cp * vol);
    let steps = 100_000;
    let h = t_end / steps as f64;
    let mut t = 1000.0;
    for _ in 0..steps {
        let k1 = f(t);
        let k2 = f(t + 0.5 * h * k1);
        let k3 = f(t + 0.5 * h * k2);
        let k4 = f(t + h * k3);
        t += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    r.num(case, "temperature_k", mean);
    r.num(case, "lumped_temperature_k", t);
    // Biot number ~ 4 ε σ T³ L / k ≈ 8e-3: the body is uniform to that order.
    r.below(case, "temperature_rel_error", ((mean - t) / (1000.0 - t)).abs(), 1e-2);
}

/// A bar of tool material (k = 88 W/m/K) against a bar of Ti6Al4V (k = 7.3 W/m/K), ends
/// held at 1000 K and 300 K, sides insulated: the steady profile is piecewise linear with
/// the flux k dT/dx continuous at the interface.
pub fn bimaterial_steady(_: &Options, r: &mut Report) {
    let case = "bimaterial_steady";
    let (nx, ny) = (40usize, 8usize);
    let dx = 1.0 / nx as f64;
    let (k1, k2, t1, t2) = (88.0, 7.3, 1000.0, 300.0);
    let x = lattice([nx, ny], dx, V2::repeat(0.5 * dx));
    let k: Vec<f64> = x.iter().map(|p| if p.x < 0.5 { k1 } else { k2 }).collect();
    // The steady state does not depend on ρ c_p: take α = 1 in both bars.
    let rho_cp = k.clone();
    let (xa, xb) = (0.5 * dx, 1.0 - 0.5 * dx);
    let fixed: Vec<bool> = x.iter().map(|p| p.x < dx || p.x > 1.0 - dx).collect();
    let values: Vec<f64> = x.iter().map(|p| if p.x < 0.5 { t1 } else { t2 }).collect();
    let (l1, l2) = (0.5 - xa, xb - 0.5);
    let ti = (k1 * t1 / l1 + k2 * t2 / l2) / (k1 / l1 + k2 / l2);
    let exact = |px: f64| if px < 0.5 { t1 + (ti - t1) * (px - xa) / l1 } else { ti + (t2 - ti) * (px - 0.5) / l2 };
    for (model, name) in [(ThermalModel::Reference, "reference"), (ThermalModel::Enhanced, "enhanced")] {
        let mut s = HeatSolver::new(x.clone(), dx, 1.0, 1.0, vec![300.0; x.len()], model)
            .with_materials(k.clone(), rho_cp.clone())
            .with_dirichlet_values(fixed.clone(), values.clone());
        s.run_until(6.0);
        // Interface temperature: the straight line through each bar's free particles,
        // extrapolated to x = 0.5 from both sides, averaged.
        let line = |left: bool| {
            let pts: Vec<(f64, f64)> =
                (0..x.len()).filter(|&i| !fixed[i] && (x[i].x < 0.5) == left).map(|i| (x[i].x, s.t[i])).collect();
            let n = pts.len() as f64;
            let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
            let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
                / pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum::<f64>();
            my + slope * (0.5 - mx)
        };
        let t_int = 0.5 * (line(true) + line(false));
        let linf = (0..x.len()).map(|i| (s.t[i] - exact(x[i].x)).abs()).fold(0.0, f64::max) / (t1 - t2);
        let pre = if name == "reference" { String::new() } else { format!("{name}_") };
        r.num(case, &format!("{pre}interface_temperature_k"), t_int);
        r.below(case, &format!("{pre}interface_temperature_rel_error"), ((t_int - ti) / (t1 - t2)).abs(), 0.02);
        r.below(case, &format!("{pre}profile_linf_rel_error"), linf, 0.03);
    }
    r.num(case, "interface_temperature_exact_k", ti);
}

/// A Ti6Al4V block heated by a prescribed source in its middle while it loses heat by
/// convection and radiation from its open surface: thermal energy change = generated −
/// lost. A second variant also holds the bottom row at T∞ (Dirichlet).
pub fn energy_audit_block(_: &Options, r: &mut Report) {
    let case = "energy_audit_block";
    let n = 20;
    let dx = 1e-3;
    let (k, rho_cp) = (7.3, 4430.0 * 580.0);
    let x = lattice([n, n], dx, V2::zeros());
    let bottom: Vec<bool> = x.iter().map(|p| p.y < 0.5 * dx).collect();
    for (model, name) in [(ThermalModel::Reference, "reference"), (ThermalModel::Enhanced, "enhanced")] {
        for held in [false, true] {
            let flux = vec![
                SurfaceLaw::Convection(Convection { h: 500.0, ambient: 300.0 }),
                SurfaceLaw::Radiation(Radiation { emissivity: 0.3, sigma: STEFAN_BOLTZMANN, ambient: 300.0 }),
            ];
            let mut s = HeatSolver::new(x.clone(), dx, k, rho_cp, vec![300.0; x.len()], model).with_surfaces(flux);
            if held {
                s = s.with_dirichlet(bottom.clone(), 300.0);
            }
            let c = (n as f64 - 1.0) * dx / 2.0;
            for (i, p) in x.iter().enumerate() {
                if (p.x - c).abs() < 0.25 * n as f64 * dx && (p.y - c).abs() < 0.25 * n as f64 * dx {
                    s.source[i] = 1e8;
                }
            }
            s.run_until(10.0);
            let a = s.audit;
            let mut pre = if name == "reference" { String::new() } else { format!("{name}_") };
            if held {
                pre.push_str("dirichlet_");
            }
            r.num(case, &format!("{pre}generated_j_per_m"), a.generated);
            r.num(case, &format!("{pre}surface_loss_j_per_m"), a.surface_loss);
            if held {
                r.num(case, &format!("{pre}removed_j_per_m"), a.dirichlet_removed);
            }
            r.below(case, &format!("{pre}imbalance_rel"), a.imbalance_rel().abs(), 0.01);
        }
    }
}
