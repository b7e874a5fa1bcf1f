//! The cutting benchmarks of `docs/performance.md`, written to `target/bench/cutting.json`
//! (merged into `target/bench/report.json` by `cargo xtask bench`):
//!
//! - `cutting_step_full`: the main case at 41 particles over the height with the enhanced
//!   model, warmed up until the chip forms, then timed over 1000 steps on all threads, on
//!   one thread, and with the reference model from the same state; memory per particle;
//!   the projected wall time of the whole 2 mm cut; the time per phase and each phase's
//!   two-thread speed-up; and what the machine gives a second core at all, as the
//!   throughput of two independent one-thread copies of the same steps run at once over
//!   one copy alone (`two_copies_speed_up`: the bound of any two-thread speed-up here).
//! - `cutting_step_scaling`: the rate at 21, 41 and 81 particles over the height.
//!
//! `-- --quick` (or SWARF_BENCH_QUICK=1, as `cargo xtask bench --quick` sets) warms up less
//! and times fewer steps.

use std::time::Instant;

use serde_json::{Map, Value, json};
use swarf::case::Case;
use swarf::checkpoint::{Reader, Writer};
use swarf::cutting::build;
use swarf::{PhaseTimes, Solid};
use swarf_thermal::ThermalModel;

fn main_case(n: usize, model: ThermalModel) -> Case {
    let mut c = Case::ti6al4v_318(n);
    c.thermal.model = model;
    c
}

/// The wall time and phase times of some steps, accumulated over blocks.
#[derive(Default)]
struct Timed {
    steps: usize,
    wall: f64,
    phases: PhaseTimes,
}

impl Timed {
    /// Particle-steps per second of `n` particles over all the blocks.
    fn rate(&self, n: f64) -> f64 {
        self.steps as f64 * n / self.wall
    }
}

/// Times `steps` more steps into `acc`; returns this block's wall time [s].
fn time_steps(solid: &mut Solid, contact: &mut swarf::tool::ToolContact, steps: usize, acc: &mut Timed) -> f64 {
    let before = solid.phase_times();
    let t = Instant::now();
    // On a worker of the current pool, as `swarf run` steps.
    swarf_kernel::in_pool(|| {
        for _ in 0..steps {
            solid.step_with(contact).expect("a stable benchmark run");
        }
    });
    let wall = t.elapsed().as_secs_f64();
    let (after, p) = (solid.phase_times(), &mut acc.phases);
    p.predict += after.predict - before.predict;
    p.pairs += after.pairs - before.pairs;
    p.contact += after.contact - before.contact;
    p.thermal += after.thermal - before.thermal;
    p.integrate += after.integrate - before.integrate;
    p.diagnostics += after.diagnostics - before.diagnostics;
    acc.steps += steps;
    acc.wall += wall;
    wall
}

/// Resident memory of this process [bytes], from /proc (0 where there is none).
fn resident_bytes() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("VmRSS:")).map(str::to_string))
        .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse::<f64>().ok()))
        .map_or(0.0, |kb| kb * 1024.0)
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick") || std::env::var_os("SWARF_BENCH_QUICK").is_some();
    // Criterion-style arguments (`--bench`) are accepted and ignored.
    let (warm_cut, steps) = if quick { (0.005e-3, 200) } else { (0.025e-3, 1000) };
    let threads = rayon::current_num_threads();
    let mut cases = Map::new();

    // cutting_step_full.
    let case = main_case(41, ThermalModel::Enhanced);
    let (mut solid, mut contact) = build(&case);
    let t_warm = warm_cut / case.tool.speed;
    let t0 = Instant::now();
    while solid.time < t_warm {
        solid.step_with(&mut contact).expect("a stable warm-up");
    }
    eprintln!(
        "warm-up: {} steps to {:.3} mm of cut in {:.0} s",
        solid.step,
        warm_cut * 1e3,
        t0.elapsed().as_secs_f64()
    );
    let rss = resident_bytes();
    let mut state = Writer::new();
    solid.save_state(&mut state);
    let state = state.into_bytes();
    // A solver of `c` (the main case with either model) at the saved state.
    let restored = |c: &Case| {
        let (mut s, contact) = build(c);
        s.restore_state(&mut Reader::new("state", &state).expect("our own state")).expect("the same case");
        (s, contact)
    };
    let (mut reference, mut ref_contact) = restored(&main_case(41, ThermalModel::Reference));
    // The twin of the two-copy timing.
    let (mut twin, mut twin_contact) = restored(&case);
    // The timings interleaved in blocks of 100 steps, so that a slow spell of the machine
    // (a shared virtual machine's speed drifts by tens of percent over minutes) falls on
    // all of them alike and the ratios stay fair.
    let one_thread = || rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a one-thread pool");
    let one = one_thread();
    let (mut all, mut single, mut refr, mut copy_a, mut copy_b) =
        (Timed::default(), Timed::default(), Timed::default(), Timed::default(), Timed::default());
    let n = solid.p.len() as f64;
    let block = 100;
    let mut block_rates = Vec::new();
    for _ in 0..steps / block {
        let wall = time_steps(&mut solid, &mut contact, block, &mut all);
        block_rates.push(block as f64 * n / wall);
        one.install(|| time_steps(&mut solid, &mut contact, block, &mut single));
        time_steps(&mut reference, &mut ref_contact, block, &mut refr);
    }
    // Two copies at once, one thread each, after the interleaved timings: the block after
    // such a one ran about 10 % slower when it was interleaved, whatever came next.
    let copy_pools = [one_thread(), one_thread()];
    std::thread::scope(|sc| {
        let (pa, pb) = (&copy_pools[0], &copy_pools[1]);
        let (sa, ca, ta) = (&mut solid, &mut contact, &mut copy_a);
        let a = sc.spawn(move || pa.install(|| time_steps(sa, ca, steps, ta)));
        pb.install(|| time_steps(&mut twin, &mut twin_contact, steps, &mut copy_b));
        a.join().expect("the first copy");
    });
    let (rate, rate_1, rate_ref) = (all.rate(n), single.rate(n), refr.rate(n));
    let (phases, phases_1, phases_ref) = (all.phases, single.phases, refr.phases);
    let (lo, hi) = block_rates.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &r| (lo.min(r), hi.max(r)));
    let full_steps = case.cut.distance / case.tool.speed / solid.dt;
    let mut m = Map::new();
    m.insert("particles".into(), json!(n));
    m.insert("threads".into(), json!(threads));
    m.insert("timed_steps".into(), json!(steps));
    m.insert("warm_up_cut_mm".into(), json!(warm_cut * 1e3));
    m.insert("particle_steps_per_second".into(), json!(rate));
    m.insert("particle_steps_per_second_1_thread".into(), json!(rate_1));
    m.insert("speed_up".into(), json!(rate / rate_1));
    m.insert("block_rate_min".into(), json!(lo));
    m.insert("block_rate_max".into(), json!(hi));
    m.insert("two_copies_speed_up".into(), json!((copy_a.rate(n) + copy_b.rate(n)) / rate_1));
    m.insert("reference_model_particle_steps_per_second".into(), json!(rate_ref));
    m.insert("enhanced_cost_over_reference".into(), json!(rate_ref / rate));
    m.insert("bytes_per_particle".into(), json!(rss / n));
    m.insert("full_cut_steps".into(), json!(full_steps));
    m.insert("projected_full_cut_hours".into(), json!(full_steps * n / rate / 3600.0));
    let total = phases.total();
    // Each phase's two-thread speed-up (over different steps of the same cut, so a
    // guide, not an exact figure): where the scaling is lost.
    for ((name, t), (_, t1)) in phases.named().into_iter().zip(phases_1.named()) {
        m.insert(format!("phase_{name}_fraction"), json!(t / total));
        m.insert(format!("phase_{name}_speed_up"), json!(if t > 0.0 { t1 / t } else { 0.0 }));
    }
    let total_ref = phases_ref.total();
    m.insert("reference_phase_thermal_fraction".into(), json!(phases_ref.thermal / total_ref));
    cases.insert("cutting_step_full".into(), Value::Object(m));

    // cutting_step_scaling: early in the cut (a short warm-up), the same number of steps.
    let mut m = Map::new();
    let mut rates = Vec::new();
    for n in [21usize, 41, 81] {
        let (mut s, mut c) = build(&main_case(n, ThermalModel::Enhanced));
        for _ in 0..steps / 2 {
            s.step_with(&mut c).expect("a stable warm-up");
        }
        let mut t = Timed::default();
        time_steps(&mut s, &mut c, steps / 2, &mut t);
        let rate = t.rate(s.p.len() as f64);
        m.insert(format!("particle_steps_per_second_n{n}"), json!(rate));
        m.insert(format!("particles_n{n}"), json!(s.p.len()));
        rates.push(rate);
    }
    m.insert("rate_drop_21_to_81".into(), json!(1.0 - rates[2] / rates[0]));
    cases.insert("cutting_step_scaling".into(), Value::Object(m));

    let report = json!({ "cases": cases });
    for (case, metrics) in report["cases"].as_object().expect("an object") {
        println!("{case}");
        for (k, v) in metrics.as_object().expect("an object") {
            println!("  {k:<44} {}", v.as_f64().map_or(v.to_string(), |x| format!("{x:.4e}")));
        }
    }
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench");
    let path = dir.join("cutting.json");
    std::fs::create_dir_all(&dir)
        .and_then(|()| std::fs::write(&path, serde_json::to_string_pretty(&report).expect("json")))
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
    println!("written: {}", path.display());
}
