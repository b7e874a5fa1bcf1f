//! `swarf fit`: the command around [`swarf::fit`]: its input checked, the fit folder
//! planned and resumed, the outputs written.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use serde::{Deserialize, Serialize};
use swarf::case::Case;
use swarf::fit::{self, Condition, Free, Method};

/// What `swarf fit` was asked to do.
pub struct FitArgs {
    pub measured: PathBuf,
    pub free: Vec<String>,
    pub budget: usize,
    pub method: Option<Method>,
    pub out: PathBuf,
    pub jobs: usize,
    pub control: super::RunControl,
    /// With Slurm: the sbatch options.
    pub slurm: Option<Vec<String>>,
}

/// What a fit folder was made for (`fit-plan.json`): a folder is resumed only by the same
/// fit (the budget may grow).
#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Plan {
    /// The measured file, as given.
    measured_file: String,
    /// Its text.
    measured: String,
    free: Vec<Free>,
    method: Method,
}

/// A case from its file (`None`: the built-in default) with `sets`.
fn case(path: Option<&Path>, sets: &[String]) -> Result<Case, String> {
    match path {
        Some(p) => Case::load(p, sets),
        None => Case::parse("<built-in default>", &Case::builtin_default().to_toml(), sets),
    }
    .map_err(|e| e.to_string())
}

pub fn fit(a: FitArgs) -> ExitCode {
    match checked(&a) {
        Ok((conditions, free, method)) => execute(&a, &conditions, &free, method),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// The input checked: the conditions, the free parameters and the method.
fn checked(a: &FitArgs) -> Result<(Vec<Condition>, Vec<Free>, Method), String> {
    super::check_runs(a.jobs, &a.control)?;
    if a.out.exists() && !a.out.is_dir() {
        return Err(format!("--out {}: exists and is not a folder", a.out.display()));
    }
    if a.free.is_empty() {
        return Err("swarf fit needs at least one --free KEY=LO..HI".into());
    }
    let mut free: Vec<Free> = Vec::new();
    for spec in &a.free {
        let f = fit::parse_free(spec)?;
        if free.iter().any(|g| g.key == f.key) {
            return Err(format!("--free {}: given twice", f.key));
        }
        free.push(f);
    }
    let method = a.method.unwrap_or(Method::default_for(free.len()));
    if method == Method::Brent && free.len() != 1 {
        return Err(format!("--method brent fits one free parameter, not {}; use nelder-mead", free.len()));
    }
    let min = method.min_budget(free.len());
    if a.budget < min {
        return Err(format!(
            "--budget {}: {} needs at least {min} evaluations for {} free parameter{}",
            a.budget,
            match method {
                Method::Brent => "brent",
                Method::NelderMead => "nelder-mead",
            },
            free.len(),
            if free.len() == 1 { "" } else { "s" }
        ));
    }
    let text = std::fs::read_to_string(&a.measured).map_err(|e| format!("--measured {}: {e}", a.measured.display()))?;
    let conditions = fit::parse_measured(&a.measured, &text, &swarf::cutting::numeric_summary_keys())?;
    for (k, c) in conditions.iter().enumerate() {
        let at = format!("{}: condition {}", a.measured.display(), k + 1);
        let base = case(c.case.as_deref(), &c.set).map_err(|e| format!("{at}: {e}"))?;
        for f in &free {
            if c.set.iter().any(|s| s.split_once('=').is_some_and(|(key, _)| key.trim() == f.key)) {
                return Err(format!("{at}: its set fixes {}, which --free fits; remove one of them", f.key));
            }
            fit::number_field(&base.to_toml(), &f.key)?;
            for end in [f.lo, f.hi] {
                let sets: Vec<String> = c.set.iter().cloned().chain([fit::set_value(&f.key, end)]).collect();
                case(c.case.as_deref(), &sets)
                    .map_err(|e| format!("--free {}={}..{}: at {end}: {e}", f.key, f.lo, f.hi))?;
            }
        }
    }
    Ok((conditions, free, method))
}

fn execute(a: &FitArgs, conditions: &[Condition], free: &[Free], method: Method) -> ExitCode {
    let fail = |msg: String, code: u8| {
        eprintln!("error: {msg}");
        ExitCode::from(code)
    };
    let _lock = match super::hold(&a.out, swarf::lock::FIT) {
        Ok(l) => l,
        Err(code) => return code,
    };
    let plan = Plan {
        measured_file: a.measured.display().to_string(),
        measured: std::fs::read_to_string(&a.measured).unwrap_or_default(),
        free: free.to_vec(),
        method,
    };
    let plan_path = a.out.join("fit-plan.json");
    if let Ok(text) = std::fs::read_to_string(&plan_path) {
        match serde_json::from_str::<Plan>(&text) {
            Ok(old) if old == plan => swarf::say!("resuming the fit in {}", a.out.display()),
            Ok(old) => {
                let free: Vec<String> =
                    old.free.iter().map(|f| format!("--free {}={}..{}", f.key, f.lo, f.hi)).collect();
                return fail(
                    format!(
                        "{}: the folder of another fit (--measured {} {} --method {:?}); use a new --out",
                        a.out.display(),
                        old.measured_file,
                        free.join(" "),
                        old.method
                    ),
                    2,
                );
            }
            Err(e) => return fail(format!("{}: damaged ({e}); use a new --out", plan_path.display()), 2),
        }
    }
    let json = serde_json::to_string_pretty(&plan).expect("a plan serialises");
    if let Err(e) = std::fs::create_dir_all(&a.out).and_then(|()| swarf::vtk::write_atomic(&plan_path, json.as_bytes()))
    {
        return fail(format!("cannot write {}: {e}", plan_path.display()), 1);
    }
    let exe = match std::env::current_exe() {
        Ok(p) => p,
        Err(e) => return fail(format!("cannot find the swarf program: {e}"), 1),
    };
    let slurm = match &a.slurm {
        None => None,
        Some(args) => match super::which("sbatch") {
            Some(sbatch) => Some(fit::SlurmBatches { exe: exe.clone(), sbatch_args: args.clone(), sbatch }),
            None => return fail("--slurm: sbatch is not on PATH (is this a Slurm login node?)".into(), 2),
        },
    };
    let cores = a.control.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let exec = swarf::study::Execution {
        exe,
        jobs: a.jobs,
        threads: swarf::study::threads_per_job(cores, a.jobs),
        checkpoint_every: a.control.checkpoint_every,
        log_every: a.control.log_every,
        interrupt: super::sigterm_flag(),
    };
    let load = |p: Option<&Path>, sets: &[String]| case(p, sets);
    let mut runs = fit::Runs { dir: a.out.clone(), conditions, free, exec, slurm, load: &load, done: Vec::new() };
    swarf::say!(
        "fit of {} by {:?}: at most {} evaluations, {} run{} each",
        free.iter().map(|f| f.key.as_str()).collect::<Vec<_>>().join(", "),
        method,
        a.budget,
        conditions.len(),
        if conditions.len() == 1 { "" } else { "s" }
    );
    let evaluations = match fit::minimise(method, free, conditions, a.budget, &mut runs) {
        Ok(e) => e,
        Err(e) if runs.exec.interrupted() => {
            eprintln!("stopped: {e}");
            return ExitCode::from(4);
        }
        Err(e) => return fail(e, 1),
    };
    let resolution = conditions
        .iter()
        .map(|c| {
            let case = case(c.case.as_deref(), &c.set).expect("checked before the fit");
            fit::Resolution { particles_over_height: case.workpiece.particles_over_height, dx_m: case.dx() }
        })
        .collect();
    let Some(mut report) = fit::report(method, free, conditions, &evaluations, a.budget, resolution) else {
        return fail(format!("every evaluation failed; see {}", a.out.join("fit.csv").display()), 1);
    };
    // The best point's runs: their own standard errors of the measured quantities.
    let best = evaluations
        .iter()
        .position(|e| e.objective == Some(report.objective))
        .expect("the best is one of the evaluations");
    for (k, c) in conditions.iter().enumerate() {
        let path = a.out.join(format!("e{:04}/c{}/summary.json", best + 1, k + 1));
        let json: serde_json::Value =
            std::fs::read_to_string(&path).ok().and_then(|t| serde_json::from_str(&t).ok()).unwrap_or_default();
        let mut se = std::collections::BTreeMap::new();
        for (key, q) in &c.measured {
            let Some(v) = fit::simulation_se_key(key).and_then(|s| json[s].as_f64()) else { continue };
            if v > q.sd {
                swarf::say!(
                    "note: condition {}: the run's own standard error of {key}, {v:.4}, exceeds the measured sd {}: \
                     the simulation's scatter limits the fit (a finer resolution or a longer steady window reduces it)",
                    k + 1,
                    q.sd
                );
            }
            se.insert(key.clone(), v);
        }
        report.simulation_se_at_best.push(se);
    }
    let json = serde_json::to_string_pretty(&report).expect("a report serialises");
    let fit_json = a.out.join("fit.json");
    if let Err(e) = swarf::vtk::write_atomic(&fit_json, json.as_bytes()) {
        return fail(format!("cannot write {}: {e}", fit_json.display()), 1);
    }
    // The best point's case, for each condition (case.toml for the first).
    for (k, c) in conditions.iter().enumerate() {
        let mut sets = c.set.clone();
        sets.extend(free.iter().map(|f| fit::set_value(&f.key, report.best[&f.key])));
        let text = case(c.case.as_deref(), &sets).expect("a point of the box is a valid case").to_toml();
        let name = if k == 0 { "case.toml".to_string() } else { format!("case-{}.toml", k + 1) };
        if let Err(e) = swarf::vtk::write_atomic(&a.out.join(&name), text.as_bytes()) {
            return fail(format!("cannot write {}: {e}", a.out.join(&name).display()), 1);
        }
    }
    let objective: Vec<f64> = evaluations.iter().map(|e| e.objective.unwrap_or(f64::NAN)).collect();
    let params: Vec<Vec<f64>> = (0..free.len()).map(|i| evaluations.iter().map(|e| e.params[i]).collect()).collect();
    let names: Vec<String> = free.iter().map(|f| f.key.clone()).collect();
    let png = a.out.join("fit.png");
    if let Err(e) = swarf::plot::fit_panels(&png, &objective, &params, &names) {
        eprintln!("warning: {}: {e}", png.display());
    }
    swarf::say!(
        "best of {} evaluations ({} failed): χ² = {:.4} over {} measured quantities",
        report.evaluations,
        report.failed,
        report.objective,
        report.measurements
    );
    for f in free {
        let iv = report.interval.as_ref().map(|m| m[&f.key]);
        match iv {
            Some(iv) => swarf::say!("  {} = {} (Δχ² = 1: {} .. {})", f.key, report.best[&f.key], iv.lo, iv.hi),
            None => swarf::say!(
                "  {} = {} (no interval: too few evaluations near the best point, or the measurements do not see it)",
                f.key,
                report.best[&f.key]
            ),
        }
    }
    swarf::say!("fit: {} (every evaluation: {})", fit_json.display(), a.out.join("fit.csv").display());
    ExitCode::SUCCESS
}
