//! `swarf`: orthogonal metal cutting with SPH.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use swarf::case::Case;
use swarf::cutting::{RunError, RunOptions, Summary, run_with};

#[path = "cli/fit.rs"]
mod fit;

#[derive(Parser)]
#[command(name = "swarf", version, about = "Orthogonal metal cutting with smoothed particle hydrodynamics")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case (the built-in default without CASE).
    Run {
        /// A case file (TOML).
        case: Option<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Change a field: KEY=VALUE, e.g. contact.friction=0.5 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        #[command(flatten)]
        control: RunControl,
        /// Multiply the stable time step by F (diagnostic: F > 1 makes the run unstable on
        /// purpose, to see the watchdog stop it).
        #[arg(long, value_name = "F", default_value_t = 1.0, hide = true)]
        unsafe_time_step_factor: f64,
    },
    /// Continue a run from its checkpoint, appending to its outputs.
    Resume {
        /// The output directory of the run.
        dir: PathBuf,
        #[command(flatten)]
        control: RunControl,
    },
    /// A study: the variants of a case over every combination of the --vary values, each
    /// run as its own `swarf run`, and a comparison table. Run again on the same --out, it
    /// skips finished variants, resumes interrupted ones from their checkpoints and runs
    /// the rest.
    Sweep {
        /// A case file (TOML); "default" for the built-in default.
        case: Option<String>,
        /// KEY=V1,V2,... e.g. contact.friction=0.35,0.5,0.65 (repeatable: the full-factorial
        /// grid of all of them).
        #[arg(long)]
        vary: Vec<String>,
        /// Change a field in every variant (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Study folder; each variant in a subfolder KEY=VALUE[,KEY2=VALUE2...].
        #[arg(long, default_value = "sweep")]
        out: PathBuf,
        #[command(flatten)]
        runs: Runs,
        /// The summary keys the comparison table carries (default: forces, their split,
        /// contact statistics, temperatures, audits, wall time).
        #[arg(long, value_delimiter = ',')]
        columns: Vec<String>,
        /// Only write the comparison table of the study folder DIR from the variants that
        /// have finished; list the missing and failed ones.
        #[arg(long, value_name = "DIR", conflicts_with_all = ["case", "vary", "sets", "status"])]
        collect: Option<PathBuf>,
        /// Only report which variants of the study folder DIR are done, interrupted, failed
        /// or not started.
        #[arg(long, value_name = "DIR", conflicts_with_all = ["case", "vary", "sets"])]
        status: Option<PathBuf>,
        /// Run the variants not yet done as a Slurm job array instead: write
        /// DIR/study.sbatch (one task per variant) and submit it with sbatch.
        #[arg(long)]
        slurm: bool,
        /// An option for sbatch, written into the script (repeatable), e.g.
        /// --slurm-arg=--partition=short --slurm-arg=--time=02:00:00
        /// --slurm-arg=--cpus-per-task=4 (each task runs on its CPUs per task).
        #[arg(long = "slurm-arg", value_name = "ARG", allow_hyphen_values = true, requires = "slurm")]
        slurm_args: Vec<String>,
        /// With --slurm: write the script, do not submit it.
        #[arg(long, requires = "slurm")]
        dry_run: bool,
    },
    /// Identify case parameters from measured forces and temperatures: minimise χ² over
    /// the box of the --free parameters, each evaluation one `swarf run` per measured
    /// condition. Run again on the same --out, it resumes (and with a larger --budget,
    /// goes on).
    Fit {
        /// The measured conditions (TOML): [[condition]] tables with case, set and
        /// [condition.measured] key = { value, sd } (summary.json keys and units).
        #[arg(long)]
        measured: PathBuf,
        /// KEY=LO..HI: a real-valued case field to identify and its range (repeatable).
        #[arg(long = "free", value_name = "KEY=LO..HI")]
        free: Vec<String>,
        /// At most this many evaluations.
        #[arg(long, default_value_t = 30)]
        budget: usize,
        /// The optimiser (default: brent for one free parameter, nelder-mead for more).
        #[arg(long, value_enum)]
        method: Option<swarf::fit::Method>,
        /// Fit folder: fit.csv, fit.json, fit.png, case.toml, and eNNNN/cK per run.
        #[arg(long, default_value = "fit")]
        out: PathBuf,
        #[command(flatten)]
        runs: Runs,
        /// Run each batch of evaluations as a Slurm job array (sbatch --wait) instead.
        #[arg(long, conflicts_with = "jobs")]
        slurm: bool,
        /// An option for sbatch (repeatable), as for swarf sweep.
        #[arg(long = "slurm-arg", value_name = "ARG", allow_hyphen_values = true, requires = "slurm")]
        slurm_args: Vec<String>,
    },
    /// (Re)make the PNG plots of a run from the files in its output directory, or lay the
    /// chip outlines of several runs over each other (--chip).
    Plot {
        /// The output directory of a run (or of a sweep: its comparison.csv); with --chip,
        /// one or more run directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The chip and tool outlines of the last frame of each run, over each other.
        #[arg(long)]
        chip: bool,
        /// With --chip: the PNG to write [default: chip-overlay.png in the current directory].
        #[arg(long, requires = "chip")]
        out: Option<PathBuf>,
    },
    /// List the shipped cases, or print one to start from.
    Cases {
        /// "default" or a shipped case name.
        name: Option<String>,
    },
}

/// How a run's process runs: its threads, checkpoints and progress lines (of a run, a
/// resumed run, and each run of a study or a fit).
#[derive(clap::Args, Clone, Copy, Debug)]
struct RunControl {
    /// Worker threads (default: all cores); a study or a fit shares them between its jobs.
    #[arg(long)]
    threads: Option<usize>,
    /// Write a checkpoint (checkpoint.bin in the run's folder) every this many seconds of
    /// wall time; 0: never.
    #[arg(long, value_name = "SECONDS", default_value_t = 600.0)]
    checkpoint_every: f64,
    /// Print a progress line every this many seconds: on stderr when it is not a terminal,
    /// into log.txt for the runs of a study or a fit.
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0)]
    log_every: f64,
}

impl RunControl {
    /// The first value out of range, in words.
    fn check(&self) -> Result<(), String> {
        let RunControl { threads, checkpoint_every, log_every } = *self;
        if threads == Some(0) {
            return Err("--threads 0: must be a whole number ≥ 1".into());
        }
        if !(checkpoint_every.is_finite() && checkpoint_every >= 0.0) {
            return Err(format!("--checkpoint-every {checkpoint_every}: must be a number of seconds ≥ 0 (0: never)"));
        }
        if !(log_every.is_finite() && log_every > 0.0) {
            return Err(format!("--log-every {log_every}: must be a number of seconds > 0"));
        }
        Ok(())
    }
}

/// How the runs of a study or a fit are run: each one `swarf run` process.
#[derive(clap::Args)]
struct Runs {
    /// Runs at once.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    #[command(flatten)]
    control: RunControl,
}

/// The run options of a study or a fit checked: the first value out of range, in words.
fn check_runs(jobs: usize, control: &RunControl) -> Result<(), String> {
    if jobs == 0 {
        return Err("--jobs 0: must be a whole number ≥ 1".into());
    }
    control.check()
}

/// Sets the worker threads: `n`, or under Slurm (no `--threads`) the task's
/// `SLURM_CPUS_PER_TASK`; otherwise all cores.
fn threads(n: Option<usize>) -> Result<(), ExitCode> {
    let n = n.or_else(|| std::env::var("SLURM_CPUS_PER_TASK").ok().and_then(|v| v.trim().parse().ok()));
    if let Some(n) = n {
        if n == 0 || rayon::ThreadPoolBuilder::new().num_threads(n).build_global().is_err() {
            eprintln!("error: --threads {n}: must be a whole number ≥ 1");
            return Err(ExitCode::from(2));
        }
    }
    Ok(())
}

fn load(case: Option<&std::path::Path>, sets: &[String]) -> Result<Case, ExitCode> {
    let loaded = match case {
        Some(path) => Case::load(path, sets),
        None => Case::parse("<built-in default>", &Case::builtin_default().to_toml(), sets),
    };
    let case = loaded.map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    })?;
    for k in case.unused_keys() {
        eprintln!("note: not used: {k}");
    }
    Ok(case)
}

/// What `swarf sweep` was asked to do.
struct SweepArgs {
    case: Option<String>,
    vary: Vec<String>,
    sets: Vec<String>,
    out: PathBuf,
    jobs: usize,
    control: RunControl,
    columns: Vec<String>,
    slurm: Option<(Vec<String>, bool)>,
}

fn sweep(a: SweepArgs) -> ExitCode {
    let fail = |msg: String| {
        eprintln!("error: {msg}");
        ExitCode::from(2)
    };
    let Some(case_arg) = a.case.as_deref() else {
        return fail("swarf sweep needs a CASE (a case file, or \"default\") and at least one --vary".into());
    };
    if a.vary.is_empty() {
        return fail("swarf sweep needs at least one --vary KEY=V1,V2,...".into());
    }
    if let Err(e) = check_runs(a.jobs, &a.control) {
        return fail(e);
    }
    let log_every = a.control.log_every;
    if let Err(code) = out_folder(&a.out) {
        return code;
    }
    let columns = match sweep_columns(&a.columns) {
        Ok(c) => c,
        Err(e) => return fail(e),
    };
    let mut vary = Vec::new();
    for spec in &a.vary {
        match swarf::study::parse_vary(spec) {
            Ok(v) => vary.push(v),
            Err(e) => return fail(e),
        }
    }
    // Every variant checked before any runs.
    let loader = |path: Option<&std::path::Path>, sets: &[String]| load(path, sets).map_err(|_| String::new());
    let (file, variants) = match swarf::study::plan(case_arg, &vary, &a.sets, loader) {
        Ok(p) => p,
        Err(e) if e.is_empty() => return ExitCode::from(2),
        Err(e) => return fail(e),
    };
    let _lock = match hold(&a.out, swarf::lock::STUDY) {
        Ok(l) => l,
        Err(code) => return code,
    };
    match swarf::study::read_study(&a.out) {
        Ok(old) if old != file => {
            let vary: Vec<String> = old.vary.iter().map(|(k, v)| format!("--vary {k}={}", v.join(","))).collect();
            let set: Vec<String> = old.set.iter().map(|s| format!("--set {s}")).collect();
            return fail(format!(
                "{}: the folder of another study (swarf sweep {} {} {}); use a new --out",
                a.out.display(),
                old.case,
                vary.join(" "),
                set.join(" ")
            ));
        }
        _ => {}
    }
    let json = serde_json::to_string_pretty(&file).expect("a study serialises");
    let study_json = a.out.join("study.json");
    if let Err(e) =
        std::fs::create_dir_all(&a.out).and_then(|()| swarf::vtk::write_atomic(&study_json, json.as_bytes()))
    {
        eprintln!("error: cannot write {}: {e}", study_json.display());
        return ExitCode::from(1);
    }
    if let Some((args, dry_run)) = &a.slurm {
        return sweep_slurm(&a, &variants, args, *dry_run, log_every);
    }
    let cores = a.control.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let exec = swarf::study::Execution {
        exe: match std::env::current_exe() {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: cannot find the swarf program: {e}");
                return ExitCode::from(1);
            }
        },
        jobs: a.jobs,
        threads: swarf::study::threads_per_job(cores, a.jobs),
        checkpoint_every: a.control.checkpoint_every,
        log_every,
        interrupt: sigterm_flag(),
    };
    swarf::say!("{} variants, {} at once, {} thread(s) each", variants.len(), a.jobs.min(variants.len()), exec.threads);
    if let Err(e) = swarf::study::execute(&a.out, &variants, &exec) {
        if exec.interrupted() {
            eprintln!("stopped: {e}");
            return ExitCode::from(4);
        }
        return fail(e);
    }
    write_comparison(&a.out, &file, &columns)
}

/// `swarf sweep ... --slurm`: the job array of the variants not yet done, written and
/// (unless `dry_run`) submitted.
fn sweep_slurm(
    a: &SweepArgs,
    variants: &[swarf::study::Variant],
    args: &[String],
    dry_run: bool,
    log_every: f64,
) -> ExitCode {
    let absolute = |p: &std::path::Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let exe = match std::env::current_exe() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot find the swarf program: {e}");
            return ExitCode::from(1);
        }
    };
    let sbatch = (!dry_run).then(|| which("sbatch"));
    if let Some(None) = sbatch {
        eprintln!(
            "error: --slurm: sbatch is not on PATH (is this a Slurm login node?); --dry-run writes the script without submitting it"
        );
        return ExitCode::from(2);
    }
    let study = absolute(&a.out);
    let job = swarf::study::SlurmJob {
        exe,
        study: study.clone(),
        sbatch_args: args.to_vec(),
        checkpoint_every: a.control.checkpoint_every,
        log_every,
    };
    let (script, tasks) = match swarf::study::slurm_script(&job, variants) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let path = study.join("study.sbatch");
    if let Err(e) = swarf::vtk::write_atomic(&path, script.as_bytes()) {
        eprintln!("error: cannot write {}: {e}", path.display());
        return ExitCode::from(1);
    }
    swarf::say!(
        "job array: {} (tasks {})",
        path.display(),
        if tasks.is_empty() { "none".into() } else { tasks.clone() }
    );
    if tasks.is_empty() {
        swarf::say!("every variant is done: nothing to submit; `swarf sweep --collect {}`", study.display());
        return ExitCode::SUCCESS;
    }
    let Some(Some(sbatch)) = sbatch else {
        swarf::say!("not submitted (--dry-run): sbatch {}", path.display());
        return ExitCode::SUCCESS;
    };
    match std::process::Command::new(sbatch).arg(&path).output() {
        Ok(o) if o.status.success() => {
            swarf::say_part!("{}", String::from_utf8_lossy(&o.stdout));
            swarf::say!("when it has run: swarf sweep --collect {} (progress: swarf sweep --status)", study.display());
            ExitCode::SUCCESS
        }
        Ok(o) => {
            eprintln!("error: sbatch {}: {}", path.display(), String::from_utf8_lossy(&o.stderr).trim());
            ExitCode::from(1)
        }
        Err(e) => {
            eprintln!("error: cannot run sbatch: {e}");
            ExitCode::from(1)
        }
    }
}

/// The program `name` on PATH.
fn which(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH")?.to_str()?.split(':').map(|d| std::path::Path::new(d).join(name)).find(|p| p.is_file())
}

/// Refuses an --out that exists and is not a folder.
fn out_folder(out: &std::path::Path) -> Result<(), ExitCode> {
    if out.exists() && !out.is_dir() {
        eprintln!("error: --out {}: exists and is not a folder", out.display());
        return Err(ExitCode::from(2));
    }
    Ok(())
}

/// The folder `out` made if need be and held for this process by its lock file `name`
/// ([`swarf::lock`]); a folder another process holds is refused, exit 1.
fn hold(out: &std::path::Path, name: &str) -> Result<swarf::lock::FolderLock, ExitCode> {
    if let Err(e) = std::fs::create_dir_all(out) {
        eprintln!("error: cannot make {}: {e}", out.display());
        return Err(ExitCode::from(1));
    }
    swarf::lock::FolderLock::take(out, name).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(1)
    })
}

/// The columns asked for, or the default ones.
fn sweep_columns(asked: &[String]) -> Result<Vec<String>, String> {
    if asked.is_empty() {
        return Ok(SWEEP_COLUMNS.iter().map(|c| c.to_string()).collect());
    }
    let known = swarf::cutting::summary_keys();
    for c in asked {
        if !known.iter().any(|k| k == c) {
            return Err(format!("--columns {c}: not a key of summary.json (they are: {})", known.join(", ")));
        }
    }
    Ok(asked.to_vec())
}

/// Writes `comparison.csv` and its charts from the variants of `study` that have finished;
/// lists the missing and failed ones.
fn write_comparison(study: &std::path::Path, file: &swarf::study::StudyFile, columns: &[String]) -> ExitCode {
    let (table, absent) = swarf::study::collect(study, file, columns);
    let path = study.join("comparison.csv");
    if let Err(e) = swarf::vtk::write_atomic(&path, table.as_bytes()) {
        eprintln!("error: cannot write {}: {e}", path.display());
        return ExitCode::from(1);
    }
    swarf::say_part!("{table}");
    swarf::say!("comparison: {}", path.display());
    for (name, why) in &absent {
        swarf::say!("missing from the table: {name}: {why}");
    }
    match sweep_plot(study) {
        Ok(p) => p.iter().for_each(|p| swarf::say!("chart: {}", p.display())),
        Err(e) => eprintln!("warning: chart not made: {e}"),
    }
    if absent.iter().any(|(_, why)| why.starts_with("failed")) { ExitCode::from(1) } else { ExitCode::SUCCESS }
}

/// `swarf sweep --collect DIR`.
fn sweep_collect(dir: &std::path::Path, columns: &[String]) -> ExitCode {
    let columns = match sweep_columns(columns) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    match swarf::study::read_study(dir) {
        Ok(file) => write_comparison(dir, &file, &columns),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// `swarf sweep --status DIR`: each variant's state, with the last progress line of the
/// unfinished ones.
fn sweep_status(dir: &std::path::Path) -> ExitCode {
    use swarf::study::State;
    let file = match swarf::study::read_study(dir) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut counts = [0usize; 4];
    // Run time left: the running ones' own estimates, and for those not started the mean
    // wall time of the finished ones.
    let (mut left, mut walls) = (0.0, Vec::new());
    let left_of = |line: &str| -> Option<f64> {
        let hms = line.rsplit(", ").next()?.strip_suffix(" left")?;
        let p: Vec<f64> = hms.split(':').map(|x| x.parse().ok()).collect::<Option<_>>()?;
        (p.len() == 3).then(|| p[0] * 3600.0 + p[1] * 60.0 + p[2])
    };
    for (name, _) in &file.variants {
        let vdir = dir.join(name);
        let last = std::fs::read_to_string(vdir.join("log.txt"))
            .ok()
            .and_then(|t| t.lines().rev().find(|l| l.contains("% step")).map(|l| l.trim().to_string()));
        if let Some(l) = last.as_deref().and_then(left_of) {
            left += l;
        }
        let (k, what) = match swarf::study::state(&vdir, None) {
            Ok(State::Done) => {
                let wall = std::fs::read_to_string(vdir.join("summary.json"))
                    .ok()
                    .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
                    .and_then(|j| j["wall_seconds"].as_f64());
                walls.extend(wall);
                (0, "done".to_string())
            }
            Ok(State::Resumable) => (1, format!("running or interrupted: {}", last.unwrap_or_default())),
            Ok(State::Failed(r)) => (2, format!("failed: {r}")),
            Ok(State::Fresh) if vdir.join("log.txt").is_file() => {
                (1, format!("running (no checkpoint yet): {}", last.unwrap_or_default()))
            }
            Ok(State::Fresh) => (3, "not started".to_string()),
            Err(e) => (2, e),
        };
        counts[k] += 1;
        swarf::say!("{name}: {what}");
    }
    swarf::say!(
        "{} variants: {} done, {} running or interrupted, {} failed, {} not started",
        file.variants.len(),
        counts[0],
        counts[1],
        counts[2],
        counts[3]
    );
    if counts[1] + counts[3] > 0 {
        let per = if walls.is_empty() { f64::NAN } else { walls.iter().sum::<f64>() / walls.len() as f64 };
        let total = left + counts[3] as f64 * per;
        swarf::say!(
            "time left: about {} of run time in all (the running variants' estimates{}), to divide by the variants run at once",
            hms(total),
            if counts[3] > 0 { " and the finished ones' mean for those not started" } else { "" }
        );
    }
    ExitCode::SUCCESS
}

/// The summary keys a sweep's comparison.csv has a column for, after the varied key.
const SWEEP_COLUMNS: [&str; 28] = [
    "fc_mean_n_per_mm",
    "ft_mean_n_per_mm",
    "fc_rake_normal_mean_n_per_mm",
    "fc_rake_friction_mean_n_per_mm",
    "fc_edge_mean_n_per_mm",
    "fc_flank_mean_n_per_mm",
    "fc_other_mean_n_per_mm",
    "ft_rake_normal_mean_n_per_mm",
    "ft_rake_friction_mean_n_per_mm",
    "ft_edge_mean_n_per_mm",
    "ft_flank_mean_n_per_mm",
    "ft_other_mean_n_per_mm",
    "rake_friction_ratio",
    "rake_friction_bound_n_per_mm",
    "rake_slip_fraction",
    "rake_stick_tangential_speed_m_per_s",
    "mean_contact_episode_steps",
    "sticking_length_mm",
    "rake_face_temperature_chip_mean_k",
    "rake_face_temperature_tool_mean_k",
    "rake_face_temperature_chip_k",
    "rake_face_temperature_tool_k",
    "max_temperature_k",
    "chip_thickness_mm",
    "energy_imbalance_rel",
    "mechanical_residual_rel",
    "mechanical_nonphysical_rel",
    "wall_seconds",
];

/// The bar chart of a sweep's comparison.csv: mean forces and rake-face temperatures per
/// variant.
fn sweep_plot(out: &std::path::Path) -> Result<Vec<PathBuf>, String> {
    let csv = out.join("comparison.csv");
    let text = std::fs::read_to_string(&csv).map_err(|e| format!("{}: {e}", csv.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or_else(|| format!("{}: empty", csv.display()))?.split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    // The varied keys come first, up to the first column that is a summary key.
    let known = swarf::cutting::summary_keys();
    let nkeys = header.iter().position(|h| known.iter().any(|k| k == h)).unwrap_or(1).max(1);
    let wanted = [
        ("fc_mean_n_per_mm", "Fc [N/mm]"),
        ("ft_mean_n_per_mm", "Ft [N/mm]"),
        ("rake_face_temperature_chip_mean_k", "rake face, chip [K]"),
        ("rake_face_temperature_tool_mean_k", "rake face, tool [K]"),
    ];
    let mut cats = Vec::new();
    let mut forces: Vec<(String, Vec<f64>)> = wanted[..2].iter().map(|w| (w.1.to_string(), Vec::new())).collect();
    let mut temps: Vec<(String, Vec<f64>)> = wanted[2..].iter().map(|w| (w.1.to_string(), Vec::new())).collect();
    for line in lines {
        let v: Vec<&str> = line.split(',').collect();
        cats.push(
            header[..nkeys]
                .iter()
                .enumerate()
                .map(|(c, k)| format!("{k} = {}", v.get(c).copied().unwrap_or("?")))
                .collect::<Vec<_>>()
                .join(", "),
        );
        for (k, (name, _)) in wanted.iter().enumerate() {
            let x = col(name).and_then(|c| v.get(c)).and_then(|s| s.parse::<f64>().ok()).unwrap_or(f64::NAN);
            if k < 2 { forces[k].1.push(x) } else { temps[k - 2].1.push(x) }
        }
    }
    let path = out.join("comparison_temperatures.png");
    let fp = out.join("comparison_forces.png");
    swarf::plot::bars(&fp, "Mean forces over the steady window", &cats, "N/mm", &forces)
        .map_err(|e| format!("{}: {e}", fp.display()))?;
    swarf::plot::bars(&path, "Rake-face temperatures over the steady window", &cats, "K", &temps)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(vec![fp, path])
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Cases { name } => cases(name.as_deref()),
        Command::Plot { dirs, chip: true, out } => {
            let path = out.unwrap_or_else(|| PathBuf::from("chip-overlay.png"));
            match swarf::run_plots::plot_chips(&dirs, &path) {
                Ok(()) => {
                    swarf::say!("{}", path.display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Plot { dirs, chip: false, .. } => {
            let [dir] = &dirs[..] else {
                eprintln!(
                    "error: swarf plot takes one directory ({} given); --chip lays several runs over each other",
                    dirs.len()
                );
                return ExitCode::from(2);
            };
            let result =
                if dir.join("comparison.csv").is_file() { sweep_plot(dir) } else { swarf::run_plots::plot_run(dir) };
            match result {
                Ok(files) => {
                    files.iter().for_each(|f| swarf::say!("{}", f.display()));
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Sweep {
            case,
            vary,
            sets,
            out,
            runs: Runs { jobs, control },
            columns,
            collect,
            status,
            slurm,
            slurm_args,
            dry_run,
        } => {
            if let Some(dir) = status {
                return sweep_status(&dir);
            }
            if let Some(dir) = collect {
                return sweep_collect(&dir, &columns);
            }
            let slurm = slurm.then_some((slurm_args, dry_run));
            sweep(SweepArgs { case, vary, sets, out, jobs, control, columns, slurm })
        }
        Command::Fit { measured, free, budget, method, out, runs: Runs { jobs, control }, slurm, slurm_args } => {
            fit::fit(fit::FitArgs {
                measured,
                free,
                budget,
                method,
                out,
                jobs,
                control,
                slurm: slurm.then_some(slurm_args),
            })
        }
        Command::Run { case, out, sets, control, unsafe_time_step_factor } => {
            let Some(mut opts) = run_options(&control) else { return ExitCode::from(2) };
            if let Err(code) = threads(control.threads).and_then(|()| out_folder(&out)) {
                return code;
            }
            if !(unsafe_time_step_factor.is_finite() && unsafe_time_step_factor > 0.0) {
                eprintln!("error: --unsafe-time-step-factor {unsafe_time_step_factor}: must be a number > 0");
                return ExitCode::from(2);
            }
            opts.time_step_factor = unsafe_time_step_factor;
            let case = match load(case.as_deref(), &sets) {
                Ok(c) => c,
                Err(code) => return code,
            };
            let bar = progress_bar();
            let result = run_with(&case, &out, &opts, progress(&bar, &case, control.log_every));
            bar.finish_and_clear();
            report(result, &out)
        }
        Command::Resume { dir, control } => {
            let Some(opts) = run_options(&control) else { return ExitCode::from(2) };
            if let Err(code) = threads(control.threads) {
                return code;
            }
            let bar = progress_bar();
            let result =
                swarf::cutting::resume(&dir, &opts, |case| progress(&bar, case, control.log_every)).map(|(_, s)| s);
            bar.finish_and_clear();
            report(result, &dir)
        }
    }
}

/// The options of a run, `control` checked: checkpoints every `checkpoint_every` seconds,
/// and on SIGTERM (what Slurm sends before a time limit or pre-emption) a checkpoint and a
/// clean stop.
fn run_options(control: &RunControl) -> Option<RunOptions> {
    if let Err(e) = control.check() {
        eprintln!("error: {e}");
        return None;
    }
    let checkpoint_every = control.checkpoint_every;
    Some(RunOptions {
        checkpoint_every: (checkpoint_every > 0.0).then_some(checkpoint_every),
        interrupt: sigterm_flag(),
        ..RunOptions::default()
    })
}

/// A flag that SIGTERM sets (what Slurm sends before a time limit or pre-emption, and
/// `kill` by default), if the handler could be installed.
fn sigterm_flag() -> Option<std::sync::Arc<std::sync::atomic::AtomicBool>> {
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    signal_hook::flag::register(signal_hook::consts::SIGTERM, flag.clone()).ok().map(|_| flag)
}

fn progress_bar() -> ProgressBar {
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {percent:>3}% {msg} [{elapsed_precise}, {eta} left]")
            .expect("a valid template"),
    );
    bar
}

/// Progress: step, simulated time, cut length and the rate since this process started, on
/// the bar; when stderr is not a terminal, a plain line every `log_every` seconds instead,
/// with the fraction done, and the rate and time left over the last interval.
fn progress<'a>(bar: &'a ProgressBar, case: &Case, log_every: f64) -> impl FnMut(&swarf::Solid, f64) + use<'a> {
    let vc = case.tool.speed;
    let started = std::time::Instant::now();
    let mut first = None;
    // The last plain line: when, at which step and fraction.
    let mut last_line = None;
    move |solid, fraction| {
        bar.set_position((fraction * 1000.0) as u64);
        let (first_step, first_fraction) = *first.get_or_insert((solid.step, fraction));
        if !bar.is_hidden() {
            let rate = (solid.step - first_step) as f64 * solid.p.len() as f64 / started.elapsed().as_secs_f64();
            bar.set_message(format!(
                "step {} t {:.3e} s cut {:.4} mm {:.2e} particle-steps/s",
                solid.step,
                solid.time,
                solid.time * vc * 1e3,
                rate
            ));
            return;
        }
        let (since, step0, fraction0) = last_line.unwrap_or((started, first_step, first_fraction));
        let wall = since.elapsed().as_secs_f64();
        if wall < log_every {
            return;
        }
        // Rate and time left over the interval since the last line: the machine's load and
        // the cost of a step both change during a cut.
        let rate = (solid.step - step0) as f64 * solid.p.len() as f64 / wall;
        let done = fraction - fraction0;
        let left = if done > 0.0 { wall / done * (1.0 - fraction) } else { f64::NAN };
        eprintln!(
            "{:5.1}% step {} t {:.3e} s cut {:.4} mm {:.2e} particle-steps/s, {} left",
            100.0 * fraction,
            solid.step,
            solid.time,
            solid.time * vc * 1e3,
            rate,
            hms(left)
        );
        last_line = Some((std::time::Instant::now(), solid.step, fraction));
    }
}

/// A duration in seconds as h:mm:ss ("?" when unknown).
fn hms(seconds: f64) -> String {
    if !seconds.is_finite() || seconds < 0.0 {
        return "?".into();
    }
    let s = seconds.round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

fn report(result: Result<Summary, RunError>, out: &std::path::Path) -> ExitCode {
    match result {
        Ok(s) => {
            swarf::say!(
                "Fc {:.1} N/mm, Ft {:.1} N/mm (steady {:.3}–{:.3} mm); Tmax {:.0} K; audit imbalance {:.2e}; {} steps in {:.1} s",
                s.fc_mean_n_per_mm,
                s.ft_mean_n_per_mm,
                s.steady_window_mm[0],
                s.steady_window_mm[1],
                s.max_temperature_k,
                s.energy_imbalance_rel,
                s.steps,
                s.wall_seconds
            );
            swarf::say!(
                "steady window: Fc drifts by {:+.1} ± {:.1} N/mm along it, Ft by {:+.1} ± {:.1} N/mm",
                s.fc_drift_n_per_mm,
                s.fc_drift_se_n_per_mm,
                s.ft_drift_n_per_mm,
                s.ft_drift_se_n_per_mm
            );
            let drifting = |d: f64, se: f64| d.abs() > 3.0 * se;
            if drifting(s.fc_drift_n_per_mm, s.fc_drift_se_n_per_mm)
                || drifting(s.ft_drift_n_per_mm, s.ft_drift_se_n_per_mm)
            {
                eprintln!(
                    "warning: the forces drift along the steady window by more than three standard errors: the \
                     window is not steady, and its means depend on where it ends (cut further, or start it later \
                     with cut.steady_from)"
                );
            }
            swarf::say!(
                "rake face: chip {:.0} K, tool {:.0} K over the steady window ({:.0} K, {:.0} K at the end); \
                 chip thickness {:.3} mm; deepest penetration {:.3} Δx",
                s.rake_face_temperature_chip_mean_k,
                s.rake_face_temperature_tool_mean_k,
                s.rake_face_temperature_chip_k,
                s.rake_face_temperature_tool_k,
                s.chip_thickness_mm,
                s.max_tool_penetration_over_dx
            );
            let pct = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{:.0} %", 100.0 * v));
            swarf::say!(
                "Laplacian: FMFS at {} of the chip's particles and {} of the workpiece's over the steady window",
                pct(s.fmfs_share_chip),
                pct(s.fmfs_share_workpiece)
            );
            let [plastic, friction, surface, held] = s.heat_j_per_m;
            swarf::say!(
                "energy audit [J/m]: plastic {plastic:.4e} + friction {friction:.4e} in, surface {surface:.4e} + \
                 Dirichlet {held:.4e} out, imbalance {:.2e}",
                s.energy_imbalance_rel
            );
            let split = |f: &str| {
                let m = &s.force_split_mean_n_per_mm;
                let v = |k: &str| m.get(&format!("{f}_{k}_mean_n_per_mm")).copied().unwrap_or(f64::NAN);
                format!(
                    "rake {:.1} normal + {:.1} friction, edge {:.1}, flank {:.1}, other {:.1}",
                    v("rake_normal"),
                    v("rake_friction"),
                    v("edge"),
                    v("flank"),
                    v("other")
                )
            };
            swarf::say!("Fc by feature [N/mm]: {}", split("fc"));
            swarf::say!("Ft by feature [N/mm]: {}", split("ft"));
            // No episode may end in the window (a chip that never leaves the face).
            let episodes = if s.mean_contact_episode_steps.is_finite() {
                format!("{:.1} steps", s.mean_contact_episode_steps)
            } else {
                "none ended in the steady window".into()
            };
            swarf::say!(
                "rake contacts: friction/normal {:.3} (bound {:.1} N/mm), slipping {:.1} %, stick slip speed {:.3} m/s, \
                 sticking length {:.3} mm; contact episodes {episodes}",
                s.rake_friction_ratio,
                s.rake_friction_bound_n_per_mm,
                100.0 * s.rake_slip_fraction,
                s.rake_stick_tangential_speed_m_per_s,
                s.sticking_length_mm,
            );
            let parts: Vec<String> = s.mechanical_parts_j_per_m.iter().map(|(k, v)| format!("{k} {v:.4e}")).collect();
            swarf::say!(
                "mechanical audit [J/m]: tool work {:.4e} = {}; residual {:.2e}, made by the numerics {:.2e} of the work",
                s.mechanical_work_j_per_m,
                parts.join(" + "),
                s.mechanical_residual_rel,
                s.mechanical_nonphysical_rel
            );
            swarf::say!("outputs in {}", out.display());
            ExitCode::SUCCESS
        }
        Err(RunError::Solver(e, _)) => {
            eprintln!("error: {e}\nthe outputs written so far (last frame, summary.json) are in {}", out.display());
            ExitCode::from(3)
        }
        Err(e @ RunError::Interrupted { .. }) => {
            eprintln!("stopped: {e}; continue with `swarf resume {}`", out.display());
            ExitCode::from(4)
        }
        Err(e @ (RunError::Case(_) | RunError::Checkpoint(_) | RunError::NotResumable { .. })) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// The case files of `cases/`, as shipped: name, what it is, its text.
const SHIPPED: [(&str, &str, &str); 4] = [
    (
        "ti6al4v-318",
        "the main case (41 particles over the height, 2 mm of cut at 318.5 m/min)",
        include_str!("../../../cases/ti6al4v-318.toml"),
    ),
    ("ti6al4v-20", "the main case at 20 m/min", include_str!("../../../cases/ti6al4v-20.toml")),
    (
        "ti6al4v-241",
        "chip shape at 241 m/min, r_β = 5 µm, 61 particles over the height",
        include_str!("../../../cases/ti6al4v-241.toml"),
    ),
    (
        "ti6al4v-241-tanh",
        "ti6al4v-241 with the TANH strain-softening flow stress",
        include_str!("../../../cases/ti6al4v-241-tanh.toml"),
    ),
];

fn cases(name: Option<&str>) -> ExitCode {
    match name {
        None => {
            swarf::say!(
                "{:<18} the built-in default: ti6al4v-318, coarse (11 particles over the height, 0.3 mm of cut)",
                "default"
            );
            for (n, what, _) in SHIPPED {
                swarf::say!("{n:<18} {what}");
            }
            ExitCode::SUCCESS
        }
        Some("default") => {
            swarf::say_part!("{}", Case::builtin_default().to_toml());
            ExitCode::SUCCESS
        }
        Some(other) => match SHIPPED.iter().find(|(n, _, _)| *n == other) {
            Some((_, _, text)) => {
                swarf::say_part!("{text}");
                ExitCode::SUCCESS
            }
            None => {
                eprintln!("error: no shipped case '{other}'; `swarf cases` lists them");
                ExitCode::from(2)
            }
        },
    }
}
