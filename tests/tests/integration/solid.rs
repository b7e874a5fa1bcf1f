//! The solid solver: conservation, determinism, the watchdog, and the fast verification
//! suites as tests.

use nalgebra::Vector2;
use swarf::{Particles, Solid, SolidParams, StepError};
use swarf_kernel::Par;
use swarf_kernel::lattice::SplitMix64;
use swarf_material::Deviator;
use swarf_material::presets;

/// A 30 × 20 block of Ti6Al4V on a jittered lattice with random velocities and stresses.
fn block(seed: u64) -> (Particles, f64) {
    let dx = 10e-6;
    let mat = presets::ti6al4v();
    let mut p = Particles::default();
    p.add_lattice(Vector2::zeros(), [30, 20], dx, mat.elastic.density, 300.0, |_| true);
    let mut rng = SplitMix64::new(seed);
    for i in 0..p.len() {
        p.x[i] += Vector2::new(rng.symmetric(), rng.symmetric()) * 0.1 * dx;
        p.v[i] = Vector2::new(rng.symmetric(), rng.symmetric()) * 5.0;
        p.rho[i] *= 1.0 + 1e-3 * rng.symmetric();
        let (a, b, c) = (rng.symmetric(), rng.symmetric(), rng.symmetric());
        p.s[i] = Deviator { xx: 3e8 * a, yy: 3e8 * b, zz: -3e8 * (a + b), xy: 2e8 * c };
    }
    (p, dx)
}

#[test]
fn pair_forces_conserve_momentum_to_round_off() {
    let (p, dx) = block(1);
    let mut solid = Solid::new(p, presets::ti6al4v(), SolidParams::standard(dx));
    let momentum = |s: &Solid| -> Vector2<f64> { (0..s.p.len()).map(|i| s.p.v[i] * s.p.mass[i]).sum() };
    let scale: f64 = (0..solid.p.len()).map(|i| solid.p.v[i].norm() * solid.p.mass[i]).sum();
    let before = momentum(&solid);
    for _ in 0..50 {
        solid.step().unwrap();
    }
    let err = (momentum(&solid) - before).norm() / scale;
    assert!(err < 1e-13, "momentum changed by {err:e} of Σ m|v|");
    assert!(solid.p.eps_p.iter().any(|&e| e > 0.0), "the random stresses should yield somewhere");
}

#[test]
fn results_identical_on_one_and_two_threads() {
    let run = |threads, par| {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| {
            let (p, dx) = block(2);
            let params = SolidParams { par, ..SolidParams::standard(dx) };
            let mut solid = Solid::new(p, presets::ti6al4v(), params);
            for _ in 0..40 {
                solid.step().unwrap();
            }
            (solid.p.clone(), solid.energies())
        })
    };
    let (a, ea) = run(1, Par::Rayon);
    let (b, eb) = run(2, Par::Rayon);
    let (c, ec) = run(2, Par::Seq);
    assert!(a == b, "particle state differs between 1 and 2 threads");
    assert!(a == c, "particle state differs between Par::Seq and Par::Rayon");
    assert_eq!(ea, eb);
    assert_eq!(ea, ec);
}

/// The cut (solid, tool contact, coupled heat with the tool, enhanced model) gives the same
/// bits with its loops in index order and in a pool of two threads.
#[test]
fn the_cut_has_the_same_bits_in_order_and_in_parallel() {
    let mut case = swarf::case::Case::builtin_default();
    case.workpiece.particles_over_height = 7;
    // Fast, so that the tool reaches the workpiece within the steps.
    case.tool.speed = 100.0;
    let run = |par| {
        rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap().install(|| {
            let (mut solid, mut contact) = swarf::cutting::build_with(&case, 3);
            solid.set_par(par);
            for _ in 0..400 {
                solid.step_with(&mut contact).unwrap();
            }
            let temps = solid.thermal.as_ref().map(|t| t.audit(&solid.p));
            (solid.p.clone(), solid.energies(), temps)
        })
    };
    let (a, b) = (run(Par::Seq), run(Par::Rayon));
    assert!(a.0 == b.0, "particle state differs between Par::Seq and Par::Rayon");
    assert_eq!(a.1, b.1);
    assert_eq!(a.2, b.2);
    assert!(a.0.f_ext.iter().any(|f| f.norm() > 0.0), "the tool should touch the workpiece within the steps");
}

#[test]
fn watchdog_stops_an_unstable_run_with_step_and_particle() {
    let (p, dx) = block(3);
    let mut solid = Solid::new(p, presets::ti6al4v(), SolidParams::standard(dx));
    // A time step far above the Courant limit.
    solid.dt *= 160.0;
    let mut err = None;
    for _ in 0..200 {
        if let Err(e) = solid.step() {
            err = Some(e);
            break;
        }
    }
    match err {
        Some(StepError::Unstable { step, particle, ref reason, .. }) => {
            assert!(step < 200 && (particle as usize) < 600, "{reason}");
            let text = err.unwrap().to_string();
            assert!(text.contains("unstable at step") && text.contains("particle"), "{text}");
        }
        other => panic!("expected the watchdog to fire, got {other:?}"),
    }
}

#[test]
fn fast_solid_suites_pass() {
    use swarf_tests::solid::{elastic_wave_2d, jaumann_simple_shear, jc_adiabatic_material_point};
    let r = crate::quick_suites_pass(&[jaumann_simple_shear, jc_adiabatic_material_point, elastic_wave_2d]);
    for m in ["s12_over_g_at_gamma_0_5", "s11_over_g_at_gamma_0_5", "s12_over_g_at_gamma_1"] {
        assert!(r.value("jaumann_simple_shear", m).is_finite());
    }
    for m in [
        "von_mises_mpa_at_eps_p_0_5",
        "temperature_k_at_eps_p_0_5",
        "von_mises_mpa_at_eps_p_1",
        "temperature_k_at_eps_p_1",
    ] {
        assert!(r.value("jc_adiabatic_material_point", m).is_finite());
    }
    assert!(r.value("elastic_wave_2d", "p_wave_speed_rel_error") < 0.02);
}

/// A block sheared between its bottom row (clamped) and its top row (moving), with the heat
/// equation coupled: plastic heat appears, conducts, and the audit closes.
fn sheared_block(model: swarf_thermal::ThermalModel, threads: usize) -> (swarf::ThermalAudit, Vec<f64>, f64) {
    use swarf::particles::flags;
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| {
        let dx = 10e-6;
        let mat = presets::ti6al4v();
        let mut p = Particles::default();
        p.add_lattice(Vector2::zeros(), [40, 16], dx, mat.elastic.density, 300.0, |_| true);
        let top = 15.0 * dx;
        for i in 0..p.len() {
            let y = p.x[i].y;
            p.v[i].x = 40.0 * y / top;
            if y < 0.5 * dx {
                p.flags[i] |= flags::CLAMPED;
            }
        }
        let mut params = SolidParams::standard(dx);
        params.speed_ref = 40.0;
        let setup = swarf::ThermalSetup::standard(model, 300.0);
        let mut solid = Solid::new(p, mat, params).with_thermal(setup);
        for _ in 0..800 {
            solid.step().unwrap();
        }
        let th = solid.thermal.as_ref().unwrap();
        (th.audit(&solid.p), solid.p.temp.clone(), solid.p.eps_p.iter().cloned().fold(0.0, f64::max))
    })
}

#[test]
fn coupled_heat_audit_closes_and_is_thread_independent() {
    use swarf_thermal::ThermalModel;
    let (audit, temp, eps) = sheared_block(ThermalModel::Reference, 2);
    eprintln!("reference: {audit:?}, imbalance {:e}", audit.imbalance_rel());
    assert!(eps > 0.0 && audit.plastic_heat > 0.0, "the block should yield and heat");
    assert!(temp.iter().cloned().fold(0.0, f64::max) > 300.0);
    assert!(audit.imbalance_rel().abs() < 1e-9, "reference audit {:?}: {:e}", audit, audit.imbalance_rel());
    let (audit_e, temp_e, _) = sheared_block(ThermalModel::Enhanced, 2);
    assert!(audit_e.dirichlet_removed != 0.0 || audit_e.surface_loss != 0.0);
    assert!(audit_e.imbalance_rel().abs() < 1e-8, "enhanced audit {:?}: {:e}", audit_e, audit_e.imbalance_rel());
    eprintln!("enhanced: {audit_e:?}, imbalance {:e}", audit_e.imbalance_rel());
    let (_, temp_1, _) = sheared_block(ThermalModel::Enhanced, 1);
    assert!(temp_e == temp_1, "temperatures differ between 1 and 2 threads");
}

/// A hot tool block beside a cold workpiece block, at rest: heat crosses between the two
/// materials and the audit, which counts the tool's thermal energy, closes.
#[test]
fn heat_crosses_from_a_tool_body_into_the_workpiece_and_the_audit_closes() {
    use swarf::RigidBody;
    use swarf_thermal::ThermalModel;
    let dx = 10e-6;
    let mat = presets::ti6al4v();
    let wc = presets::tungsten_carbide();
    let mut p = Particles::default();
    p.add_lattice(Vector2::zeros(), [20, 10], dx, mat.elastic.density, 300.0, |_| true);
    let tool_x: Vec<Vector2<f64>> =
        (0..100).map(|k| Vector2::new((20 + k % 10) as f64 * dx, (k / 10) as f64 * dx)).collect();
    for model in [ThermalModel::Reference, ThermalModel::Enhanced] {
        let tool = RigidBody {
            x0: tool_x.clone(),
            velocity: Vector2::zeros(),
            temp: vec![1000.0; tool_x.len()],
            held: tool_x.iter().map(|x| x.x > 28.5 * dx).collect(),
            density: wc.density,
            conductivity: wc.conductivity,
            specific_heat: wc.specific_heat,
        };
        let setup = swarf::ThermalSetup::standard(model, 300.0);
        let mut solid = Solid::new(p.clone(), mat, SolidParams::standard(dx)).with_thermal_and_tool(setup, Some(tool));
        for _ in 0..500 {
            solid.step().unwrap();
        }
        let th = solid.thermal.as_ref().unwrap();
        let hottest = solid.p.temp.iter().cloned().fold(0.0, f64::max);
        assert!(hottest > 305.0, "{model:?}: the workpiece next to the tool should warm, max {hottest}");
        let a = th.audit(&solid.p);
        let residual = a.thermal - a.initial_thermal + a.surface_loss + a.dirichlet_removed - a.generated();
        let moved: f64 = {
            let tool = th.tool.as_ref().unwrap();
            let start = |k: usize| if model == ThermalModel::Enhanced && tool.held[k] { 300.0 } else { 1000.0 };
            tool.temp.iter().enumerate().map(|(k, t)| (start(k) - t) * wc.density * dx * dx * wc.specific_heat).sum()
        };
        eprintln!("{model:?}: {a:?}, heat out of the tool {moved:e}, residual {residual:e}");
        let tol = 1e-9;
        assert!(residual.abs() < tol * moved, "{model:?}: residual {residual:e} of {moved:e}");
    }
}
