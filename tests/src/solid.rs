//! Solid-solver suites: problems with known answers (`docs/model.md`, "Mechanics").

use nalgebra::Vector2;
use swarf::material_point::MaterialPoint;
use swarf::particles::flags;
use swarf::vtk::VtuSeries;
use swarf::{Particles, Solid, SolidParams};
use swarf_material::presets::{self, Material};
use swarf_material::{Elastic, JohnsonCook};

use crate::plot::{Series, lines};
use crate::{Options, Report};

/// A material with the given elastic constants and no plasticity worth the name.
fn elastic_material(name: &'static str, elastic: Elastic) -> Material {
    let jc = JohnsonCook { a: 1e30, b: 0.0, c: 0.0, m: 1.0, n: 1.0, eps_dot_0: 1.0, t_ref: 300.0, t_melt: 1e9 };
    Material { name, elastic, flow: jc.into(), conductivity: 0.0, specific_heat: 1.0, taylor_quinney: 0.0 }
}

/// One elastic material point in simple shear v_x = γ̇ y: the Jaumann rate gives
/// S_xy = G sin γ and S_xx = −S_yy = G (1 − cos γ) (Dienes 1979).
pub fn jaumann_simple_shear(_: &Options, r: &mut Report) {
    let case = "jaumann_simple_shear";
    let mat = presets::ti6al4v();
    let g = mat.elastic.shear_modulus();
    let gamma_dot = 1e4;
    let steps_per_unit = 20_000;
    let dt = 1.0 / (gamma_dot * steps_per_unit as f64);
    let mut pt = MaterialPoint::new(&mat, 300.0);
    let l = [[0.0, gamma_dot], [0.0, 0.0]];
    let at = |pt: &mut MaterialPoint, from: usize, to: usize| {
        for _ in from..to {
            pt.step(&mat, l, dt, false).expect("elastic steps cannot fail");
        }
    };
    at(&mut pt, 0, steps_per_unit / 2);
    let (s12_half, s11_half, s22_half) = (pt.s.xy / g, pt.s.xx / g, pt.s.yy / g);
    at(&mut pt, steps_per_unit / 2, steps_per_unit);
    let s12_one = pt.s.xy / g;
    r.num(case, "s12_over_g_at_gamma_0_5", s12_half);
    r.num(case, "s11_over_g_at_gamma_0_5", s11_half);
    r.num(case, "s12_over_g_at_gamma_1", s12_one);
    // Second order in time: with Δγ = 5e-5 the errors are ~1e-9.
    r.below(case, "s12_error_at_gamma_0_5", (s12_half - 0.5f64.sin()).abs(), 1e-7);
    r.below(case, "s11_error_at_gamma_0_5", (s11_half - (1.0 - 0.5f64.cos())).abs(), 1e-7);
    r.below(case, "s22_plus_s11_at_gamma_0_5", (s22_half + s11_half).abs(), 1e-12);
    r.below(case, "s12_error_at_gamma_1", (s12_one - 1.0f64.sin()).abs(), 1e-7);
}

/// The rigid-plastic adiabatic limit: dT/dε_p = χ σ_y(ε_p, ε̇, T) / (ρ c_p), integrated by
/// classical Runge–Kutta with `n` steps from (0, T0) to ε_end. Returns T(ε_end).
pub fn adiabatic_reference(mat: &Material, rate: f64, t0: f64, eps_end: f64, n: usize) -> f64 {
    let jc = mat.flow.johnson_cook();
    let k = mat.taylor_quinney / (mat.elastic.density * mat.specific_heat);
    let f = |e: f64, t: f64| k * jc.sigma(e, rate, t);
    let h = eps_end / n as f64;
    let (mut e, mut t) = (0.0, t0);
    for _ in 0..n {
        let k1 = f(e, t);
        let k2 = f(e + 0.5 * h, t + 0.5 * h * k1);
        let k3 = f(e + 0.5 * h, t + 0.5 * h * k2);
        let k4 = f(e + h, t + h * k3);
        t += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        e += h;
    }
    t
}

/// Ti6Al4V driven in pure shear at an equivalent rate of 1e4 s⁻¹, adiabatic with χ = 0.9:
/// von Mises stress and temperature at ε_p = 0.5 and 1, against the rigid-plastic ODE.
pub fn jc_adiabatic_material_point(_: &Options, r: &mut Report) {
    let case = "jc_adiabatic_material_point";
    let mat = presets::ti6al4v();
    let rate = 1e4;
    // Pure shear D_xy = γ̇/2 has equivalent rate sqrt(2/3 D:D) = γ̇/√3.
    let gamma_dot = 3f64.sqrt() * rate;
    let l = [[0.0, 0.5 * gamma_dot], [0.5 * gamma_dot, 0.0]];
    let dt = 5e-10;
    let mut pt = MaterialPoint::new(&mat, mat.flow.t_ref());
    let mut results = Vec::new();
    for target in [0.5, 1.0] {
        let mut prev = pt;
        while pt.eps_p < target {
            prev = pt;
            pt.step(&mat, l, dt, true).expect("the radial return converges");
        }
        // Linear interpolation to ε_p = target between the last two steps.
        let w = (target - prev.eps_p) / (pt.eps_p - prev.eps_p);
        let vm = prev.s.von_mises() + w * (pt.s.von_mises() - prev.s.von_mises());
        let t = prev.temp + w * (pt.temp - prev.temp);
        results.push((target, vm, t));
    }
    for (target, vm, t) in results {
        let tag = if target == 0.5 { "0_5" } else { "1" };
        let t_ref = adiabatic_reference(&mat, rate, mat.flow.t_ref(), target, 100_000);
        let vm_ref = mat.flow.sigma(target, rate, t_ref);
        r.num(case, &format!("von_mises_mpa_at_eps_p_{tag}"), vm * 1e-6);
        r.num(case, &format!("temperature_k_at_eps_p_{tag}"), t);
        r.num(case, &format!("reference_von_mises_mpa_at_eps_p_{tag}"), vm_ref * 1e-6);
        r.num(case, &format!("reference_temperature_k_at_eps_p_{tag}"), t_ref);
        // The elastic transient and the rate lag of the elasto-plastic point are small:
        // observed 1.5e-5 in stress and 5e-6 in the temperature rise.
        r.below(case, &format!("von_mises_rel_diff_at_eps_p_{tag}"), (vm / vm_ref - 1.0).abs(), 1e-4);
        r.below(
            case,
            &format!("temperature_rise_rel_diff_at_eps_p_{tag}"),
            ((t - 300.0) / (t_ref - 300.0) - 1.0).abs(),
            1e-4,
        );
    }
}

/// A block of Ti6Al4V (elastic) whose left end is struck: the front along the centre line
/// travels at the plane-strain P-wave speed sqrt((K + 4G/3)/ρ).
pub fn elastic_wave_2d(opts: &Options, r: &mut Report) {
    let case = "elastic_wave_2d";
    let mat = elastic_material("Ti6Al4V elastic", presets::ti6al4v().elastic);
    let dx = if opts.quick { 0.5e-3 } else { 0.25e-3 };
    let (lx, ly): (f64, f64) = (0.06, 0.04);
    let count = [(lx / dx).round() as usize + 1, (ly / dx).round() as usize + 1];
    let mut p = Particles::default();
    p.add_lattice(Vector2::zeros(), count, dx, mat.elastic.density, 300.0, |_| true);
    let v0 = 1.0;
    let struck = 10.0 * dx;
    for i in 0..p.len() {
        if p.x[i].x < struck - 0.5 * dx {
            p.v[i].x = v0;
        }
    }
    let mut params = SolidParams::standard(dx);
    params.plasticity = false;
    // The Courant limit alone: the cap Δt_max of docs/model.md is for the cutting cases.
    params.dt_max = f64::INFINITY;
    params.speed_ref = v0;
    let cp = mat.elastic.p_wave_speed();
    let mut solid = Solid::new(p, mat, params);
    // Probes on the centre line; arrival = first time v_x > v0/4 (half the pulse amplitude).
    let probes: Vec<f64> = (0..7).map(|k| 0.015 + 0.005 * k as f64).collect();
    let idx: Vec<usize> = probes.iter().map(|&px| nearest(&solid.p.x, Vector2::new(px, ly / 2.0))).collect();
    let mut arrival = vec![f64::NAN; probes.len()];
    let t_end = (probes[probes.len() - 1] + 5.0 * dx) / cp;
    while solid.time < t_end {
        if let Err(e) = solid.step() {
            eprintln!("{case}: {e}");
            break;
        }
        for (k, &i) in idx.iter().enumerate() {
            if arrival[k].is_nan() && solid.p.v[i].x > 0.25 * v0 {
                arrival[k] = solid.time;
            }
        }
    }
    let xs: Vec<f64> = idx.iter().map(|&i| solid.p.x0[i].x).collect();
    let speed = 1.0 / fit_slope(&xs, &arrival);
    r.num(case, "p_wave_speed_m_s", speed);
    r.num(case, "p_wave_speed_theory_m_s", cp);
    r.below(case, "p_wave_speed_rel_error", (speed / cp - 1.0).abs(), 0.02);
}

fn nearest(x: &[Vector2<f64>], p: Vector2<f64>) -> usize {
    (0..x.len()).min_by(|&a, &b| (x[a] - p).norm().total_cmp(&(x[b] - p).norm())).expect("particles")
}

/// Least-squares slope of y against x.
fn fit_slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// What a plate run measured.
struct PlateRun {
    t: Vec<f64>,
    tip: Vec<f64>,
    period: f64,
    drift: f64,
    /// Artificial-stress work and viscous dissipation over the initial energy.
    as_work: f64,
    viscous: f64,
    min_pair_over_dx: f64,
    failed: Option<String>,
}

fn plate_run(periods: f64, artificial_stress: bool, frames: Option<&std::path::Path>) -> PlateRun {
    // Gray, Monaghan & Swift (2001), as set up in PySPH's example: L = 0.2 m, H = 0.02 m,
    // clamped over L/4, ρ = 1000 kg/m³, E = 2 MPa, ν = 0.3975, first cantilever mode.
    let (l, hgt, dx): (f64, f64, f64) = (0.2, 0.02, 0.002);
    let elastic = Elastic { young: 2e6, poisson: 0.3975, density: 1000.0 };
    let mat = elastic_material("plate", elastic);
    let mut p = Particles::default();
    let nx = ((1.25 * l) / dx).round() as usize + 1;
    let ny = (hgt / dx).round() as usize + 1;
    p.add_lattice(Vector2::new(-0.25 * l, -0.5 * hgt), [nx, ny], dx, elastic.density, 300.0, |_| true);
    let kl: f64 = 1.875;
    let k = kl / l;
    let (m, n) = (kl.sin() + kl.sinh(), kl.cos() + kl.cosh());
    let q = 2.0 * (kl.cos() * kl.sinh() - kl.sin() * kl.cosh());
    let vf = 0.01;
    let c0 = elastic.sound_speed();
    let shape = |x: f64| (m * ((k * x).cos() - (k * x).cosh()) - n * ((k * x).sin() - (k * x).sinh())) / q;
    for i in 0..p.len() {
        let x = p.x[i].x;
        if x < -0.5 * dx {
            p.flags[i] |= flags::CLAMPED;
        } else {
            p.v[i].y = vf * c0 * shape(x);
        }
    }
    let mut params = SolidParams::standard(dx);
    // The suite's two plates run side by side, each on one thread (the same bits).
    params.par = swarf_kernel::Par::Seq;
    params.plasticity = false;
    // The Courant limit alone: the cap Δt_max of docs/model.md is for the cutting cases.
    params.dt_max = f64::INFINITY;
    params.speed_ref = vf * c0;
    // PySPH's set-up: h = 1.3 Δx. With swarf's h = 1.5 Δx the nearest neighbour sits at
    // q = 2/3, where W'' of the cubic spline vanishes: the lattice is then only marginally
    // prone to the tensile instability, and the comparison would show nothing.
    params.h_over_dx = 1.3;
    params.artificial_stress = if artificial_stress { swarf::solid::ARTIFICIAL_STRESS } else { 0.0 };
    let omega =
        (elastic.young * hgt * hgt * k.powi(4) / (12.0 * elastic.density * (1.0 - elastic.poisson.powi(2)))).sqrt();
    let period_theory = 2.0 * std::f64::consts::PI / omega;
    let mut solid = Solid::new(p, mat, params);
    // The pairs of every step, for the smallest pair distance.
    solid.keep_neighbours(true);
    let tip = nearest(&solid.p.x, Vector2::new(l, 0.0));
    let y0 = solid.p.x[tip].y;
    let mut series = frames.map(|d| VtuSeries::new(d, "plate"));
    let frame_every = period_theory / 8.0;
    let mut next_frame = 0.0;
    let (mut t, mut y) = (vec![0.0], vec![0.0]);
    let mut min_pair = f64::INFINITY;
    let mut failed = None;
    while solid.time < periods * period_theory {
        if let Some(s) = series.as_mut()
            && solid.time >= next_frame
        {
            let _ = swarf::vtk::write_solid(s, &solid);
            next_frame += frame_every;
        }
        if let Err(e) = solid.step() {
            failed = Some(e.to_string());
            break;
        }
        if solid.step.is_multiple_of(10) {
            t.push(solid.time);
            y.push(solid.p.x[tip].y - y0);
        }
        min_pair = min_pair.min(solid.min_pair_distance().expect("the pairs are kept"));
    }
    // Period from the zero crossings of the tip displacement after t = 0 (half a period
    // apart).
    let mut cross = Vec::new();
    for w in 2..y.len() {
        if (y[w - 1] < 0.0) != (y[w] < 0.0) {
            let f = -y[w - 1] / (y[w] - y[w - 1]);
            cross.push(t[w - 1] + f * (t[w] - t[w - 1]));
        }
    }
    let period =
        if cross.len() >= 2 { 2.0 * (cross[cross.len() - 1] - cross[0]) / (cross.len() - 1) as f64 } else { f64::NAN };
    let e = solid.energies();
    PlateRun {
        t,
        tip: y,
        period,
        drift: e.drift_rel(),
        as_work: e.artificial_stress_work / e.initial_total(),
        viscous: e.viscous / e.initial_total(),
        min_pair_over_dx: min_pair / dx,
        failed,
    }
}

/// The oscillating plate: period against thin-plate theory, energy, and the tensile
/// instability that artificial stress removes.
pub fn oscillating_plate(opts: &Options, r: &mut Report) {
    let case = "oscillating_plate";
    let (l, hgt) = (0.2f64, 0.02f64);
    let elastic = Elastic { young: 2e6, poisson: 0.3975, density: 1000.0 };
    let k = 1.875 / l;
    let omega =
        (elastic.young * hgt * hgt * k.powi(4) / (12.0 * elastic.density * (1.0 - elastic.poisson.powi(2)))).sqrt();
    let period_theory = 2.0 * std::f64::consts::PI / omega;
    let periods = if opts.quick { 1.6 } else { 3.05 };
    let frames = opts.plot_dir.as_ref().map(|d| d.join("plate"));
    if let Some(d) = &frames {
        let _ = std::fs::create_dir_all(d);
    }
    let (on, off) = rayon::join(|| plate_run(periods, true, frames.as_deref()), || plate_run(periods, false, None));
    r.num(case, "period_theory_s", period_theory);
    r.num(case, "period_s", on.period);
    // Thin-plate theory ignores shear and rotary inertia, and the clamp is not a perfect
    // built-in end: 10 % is the agreement Gray et al. report.
    r.below(case, "period_rel_error", (on.period / period_theory - 1.0).abs(), 0.10);
    // The balance counts the work of the artificial-stress forces (reported apart): it
    // then closes to the time-integration error.
    r.below(case, "energy_drift_rel", on.drift.abs(), 1e-3);
    r.num(case, "artificial_stress_work_rel", on.as_work);
    r.num(case, "viscous_dissipation_rel", on.viscous);
    r.num(case, "viscous_dissipation_rel_without_artificial_stress", off.viscous);
    r.below(case, "energy_drift_rel_without_artificial_stress", off.drift.abs(), 1e-3);
    r.above(case, "min_pair_distance_over_dx", on.min_pair_over_dx, 0.6);
    r.expect(case, "stable_with_artificial_stress", on.failed.is_none(), true);
    r.num(case, "min_pair_distance_over_dx_without_artificial_stress", off.min_pair_over_dx);
    // The instability shows as particle noise that artificial viscosity eats, as clumping,
    // or as a blow-up.
    let unstable_off = off.failed.is_some()
        || off.min_pair_over_dx < 0.5 * on.min_pair_over_dx
        || off.viscous > 1.5 * on.viscous.max(0.01);
    if let Some(e) = &off.failed {
        eprintln!("{case} without artificial stress: {e}");
    }
    r.expect(case, "tensile_instability_without_artificial_stress", unstable_off, true);
    if let Some(dir) = &opts.plot_dir {
        let path = dir.join("oscillating_plate_tip.png");
        let s = [
            Series { label: "artificial stress on".into(), x: on.t.clone(), y: on.tip.clone() },
            Series { label: "artificial stress off".into(), x: off.t, y: off.tip },
        ];
        if let Err(e) = lines(&path, "Oscillating plate: tip displacement", "t [s]", "y_tip − y_0 [m]", &s) {
            eprintln!("warning: could not write {}: {e}", path.display());
        }
    }
}

/// Two elastic rings colliding at ±180 m/s (Gray, Monaghan & Swift 2001): momentum,
/// energy, no clumping, and the rebound.
pub fn colliding_rings(opts: &Options, r: &mut Report) {
    let case = "colliding_rings";
    let elastic = Elastic { young: 1e7, poisson: 0.4, density: 1.0 };
    let mat = elastic_material("rubber-like", elastic);
    let (ri, ro): (f64, f64) = (0.03, 0.04);
    // Ten particles across the ring wall, as in Gray et al.; the quick and full suites
    // agree. At Δx = 0.5 mm the sheared contact zone brings pairs of one ring to 0.29 Δx
    // at unchanged density (disorder, not clumping): see docs/verification.md.
    let _ = opts.quick;
    let dx = 1e-3;
    let v0 = 180.0;
    let gap = 4.0 * dx;
    let cx = ro + 0.5 * gap;
    let mut p = Particles::default();
    let n = (2.0 * ro / dx).round() as usize + 1;
    let mut ring_of = Vec::new();
    for (side, sign) in [(0u8, -1.0f64), (1, 1.0)] {
        let centre = Vector2::new(sign * cx, 0.0);
        let range = p.add_lattice(centre - Vector2::repeat(ro), [n, n], dx, elastic.density, 300.0, |x| {
            let d = (x - centre).norm();
            d >= ri && d <= ro
        });
        for i in range {
            p.v[i].x = -sign * v0;
            ring_of.push(side);
        }
    }
    let mut params = SolidParams::standard(dx);
    params.plasticity = false;
    // Elastic rings in tension after the impact: the problem artificial stress is for.
    params.artificial_stress = swarf::solid::ARTIFICIAL_STRESS;
    // The Courant limit alone: the cap Δt_max of docs/model.md is for the cutting cases.
    params.dt_max = f64::INFINITY;
    params.speed_ref = v0;
    let total_mass: f64 = p.mass.iter().sum();
    let momentum_scale = total_mass * v0;
    let mut solid = Solid::new(p, mat, params);
    // The pairs of every step, for the distances within and between the rings.
    solid.keep_neighbours(true);
    let ring = |solid: &Solid, i: usize| ring_of[solid.p.id[i] as usize];
    let mut series = opts.plot_dir.as_ref().map(|d| {
        let dir = d.join("rings");
        let _ = std::fs::create_dir_all(&dir);
        VtuSeries::new(&dir, "rings")
    });
    let t_end = 4.0e-4;
    let mut min_pair = f64::INFINITY;
    let mut min_cross = f64::INFINITY;
    let mut max_momentum_err: f64 = 0.0;
    let mut failed = None;
    while solid.time < t_end {
        if let Some(s) = series.as_mut()
            && solid.step.is_multiple_of(200)
        {
            let _ = swarf::vtk::write_solid(s, &solid);
        }
        if let Err(e) = solid.step() {
            failed = Some(e.to_string());
            break;
        }
        // Clumping shows as pairs of one ring closing up; the impact front is compressed
        // by design and reported apart.
        for i in 0..solid.p.len() {
            let nl = solid.neighbours().expect("the pairs are kept");
            for pr in nl.neighbours(i) {
                if ring(&solid, i) == ring(&solid, pr.j()) {
                    min_pair = min_pair.min(nl.r(i, pr));
                } else {
                    min_cross = min_cross.min(nl.r(i, pr));
                }
            }
        }
        let mom: Vector2<f64> = (0..solid.p.len()).map(|i| solid.p.v[i] * solid.p.mass[i]).sum();
        max_momentum_err = max_momentum_err.max(mom.norm() / momentum_scale);
    }
    // After the rebound each ring moves away from the other, and no pair crosses between them.
    let mut vel = [Vector2::zeros(); 2];
    let mut mass = [0.0; 2];
    for i in 0..solid.p.len() {
        let k = ring(&solid, i) as usize;
        vel[k] += solid.p.v[i] * solid.p.mass[i];
        mass[k] += solid.p.mass[i];
    }
    let (v_left, v_right) = (vel[0].x / mass[0], vel[1].x / mass[1]);
    let touching = (0..solid.p.len()).any(|i| {
        solid
            .neighbours()
            .expect("the pairs are kept")
            .neighbours(i)
            .iter()
            .any(|pr| ring(&solid, i) != ring(&solid, pr.j()))
    });
    let separate = failed.is_none() && v_left < 0.0 && v_right > 0.0 && !touching;
    if let Some(e) = &failed {
        eprintln!("{case}: {e}");
    }
    r.below(case, "momentum_error_rel", max_momentum_err, 1e-10);
    // XSPH moves particles with a smoothed velocity, which the energy balance does not
    // see: a few per cent through a collision this violent.
    r.below(case, "energy_drift_rel", solid.energies().drift_rel().abs(), 0.05);
    r.above(case, "min_pair_distance_over_dx", min_pair / dx, 0.5);
    r.num(case, "min_distance_between_rings_over_dx", min_cross / dx);
    r.num(case, "rebound_speed_left_m_s", v_left);
    r.num(case, "rebound_speed_right_m_s", v_right);
    r.expect(case, "rings_separate", separate, true);
}
