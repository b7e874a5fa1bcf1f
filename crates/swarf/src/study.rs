//! Studies: the variants of a case over the full-factorial grid of `--vary` values, each a
//! plain `swarf run` process in its own folder (several at once, the cores shared between
//! them), resumable, and collected into one comparison table.
//!
//! A study folder holds `study.json` (what was asked for: the case, the varied keys and
//! their values, the fixed settings, the variants' folder names), one folder per variant
//! (its `case.toml`, outputs, `log.txt`, and while it runs its checkpoint), and
//! `comparison.csv` with the charts.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::case::Case;

/// The study's description, as `study.json` stores it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyFile {
    /// The case file, or `"default"` for the built-in default.
    pub case: String,
    /// The varied keys, in order, each with its values.
    pub vary: Vec<(String, Vec<String>)>,
    /// Settings applied to every variant (`KEY=VALUE`).
    pub set: Vec<String>,
    /// The variants: folder name and the value of each varied key, in grid order (the last
    /// key varies fastest).
    pub variants: Vec<(String, Vec<String>)>,
}

/// One variant to run: its folder, its case and the settings that make it.
#[derive(Clone, Debug)]
pub struct Variant {
    /// Folder name inside the study folder (`k1=v1,k2=v2`; may hold a `/`).
    pub name: String,
    /// The case file; `None`: the built-in default.
    pub case: Option<PathBuf>,
    /// The settings that make this variant (`--set` arguments: the study's, then its own).
    pub sets: Vec<String>,
    /// The resolved case, as `swarf run` writes it to the variant's `case.toml`.
    pub text: String,
}

/// Parses one `--vary KEY=V1,V2,...`.
pub fn parse_vary(spec: &str) -> Result<(String, Vec<String>), String> {
    let Some((key, values)) = spec.split_once('=') else {
        return Err(format!("--vary '{spec}': expected KEY=V1,V2,..."));
    };
    let key = key.trim();
    let values: Vec<String> = values.split(',').map(str::trim).filter(|v| !v.is_empty()).map(String::from).collect();
    if key.is_empty() || values.is_empty() {
        return Err(format!("--vary '{spec}': expected KEY=V1,V2,... with at least one value"));
    }
    Ok((key.to_string(), values))
}

/// The full-factorial grid of `vary` (the last key fastest): for each variant its folder
/// name and values.
pub fn grid(vary: &[(String, Vec<String>)]) -> Vec<(String, Vec<String>)> {
    let mut cells: Vec<Vec<String>> = vec![Vec::new()];
    for (_, values) in vary {
        cells = cells.iter().flat_map(|c| values.iter().map(move |v| [c.clone(), vec![v.clone()]].concat())).collect();
    }
    cells
        .into_iter()
        .map(|values| {
            let name = vary.iter().zip(&values).map(|((k, _), v)| format!("{k}={v}")).collect::<Vec<_>>().join(",");
            (name, values)
        })
        .collect()
}

/// Where a variant's folder stands.
#[derive(Clone, Debug, PartialEq)]
pub enum State {
    /// Finished: its `summary.json` is there.
    Done,
    /// Interrupted with a checkpoint to resume from.
    Resumable,
    /// Failed last time, with the reason.
    Failed(String),
    /// Not started, or interrupted before its first checkpoint.
    Fresh,
}

/// The state of the variant folder `dir`; with `text`, an error if the folder holds a run
/// of another case.
pub fn state(dir: &Path, text: Option<&str>) -> Result<State, String> {
    let case = dir.join("case.toml");
    if let (Some(text), Ok(found)) = (text, std::fs::read_to_string(&case)) {
        if found != text {
            return Err(format!(
                "{}: a run of another case (the study folder belongs to another study; use a new --out)",
                case.display()
            ));
        }
    }
    // A run that stops unstable writes its summary too: the failure mark comes first.
    if let Ok(reason) = std::fs::read_to_string(dir.join(FAILED)) {
        return Ok(State::Failed(reason.trim().to_string()));
    }
    if dir.join("summary.json").is_file() && !dir.join("checkpoint.bin").exists() {
        return Ok(State::Done);
    }
    if dir.join("checkpoint.bin").is_file() {
        return Ok(State::Resumable);
    }
    Ok(State::Fresh)
}

/// The file a failed variant's folder holds its reason in.
const FAILED: &str = "failed.txt";

/// How the variants run.
pub struct Execution {
    /// The swarf program that runs each variant.
    pub exe: PathBuf,
    /// Variants at once.
    pub jobs: usize,
    /// Threads of each variant.
    pub threads: usize,
    /// `--checkpoint-every` of each variant \[s\].
    pub checkpoint_every: f64,
    /// `--log-every` of each variant \[s\].
    pub log_every: f64,
    /// Set on SIGTERM: the running variants get it too (and checkpoint), no more start.
    pub interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl Execution {
    /// Whether a SIGTERM has come.
    pub fn interrupted(&self) -> bool {
        self.interrupt.as_ref().is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
    }
}

/// The threads of each of `jobs` variants run at once on `cores` cores: the cores shared
/// evenly, at least one each.
pub fn threads_per_job(cores: usize, jobs: usize) -> usize {
    (cores / jobs.max(1)).max(1)
}

/// Runs every variant not yet done, `jobs` at a time: resumes interrupted ones from their
/// checkpoints, runs the rest afresh; reports on stdout as variants start and end. A
/// variant that fails leaves its reason in its folder (`failed.txt`), where [`collect`]
/// finds it. On SIGTERM ([`Execution::interrupt`]) the running variants get the signal
/// and write their checkpoints, none starts, and the result is an error saying so.
pub fn execute(study: &Path, variants: &[Variant], exec: &Execution) -> Result<(), String> {
    let mut queue = Vec::new();
    for v in variants {
        let dir = study.join(&v.name);
        match state(&dir, Some(&v.text))? {
            State::Done => crate::say!("== {}: done, skipped", v.name),
            s => queue.push((v, s == State::Resumable)),
        }
    }
    let mut queue = queue.into_iter();
    let mut running: Vec<(&Variant, Child, Instant)> = Vec::new();
    let mut forwarded = false;
    loop {
        if exec.interrupted() && !forwarded {
            forwarded = true;
            for (_, child, _) in &running {
                let pid = rustix::process::Pid::from_child(child);
                let _ = rustix::process::kill_process(pid, rustix::process::Signal::TERM);
            }
            crate::say!("== SIGTERM: passed to the {} running variant(s), none starts", running.len());
        }
        while !forwarded && running.len() < exec.jobs {
            let Some((v, resume)) = queue.next() else { break };
            let dir = study.join(&v.name);
            std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            let _ = std::fs::remove_file(dir.join(FAILED));
            let log = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(dir.join("log.txt"))
                .map_err(|e| format!("{}: {e}", dir.join("log.txt").display()))?;
            let err = log.try_clone().map_err(|e| format!("{}: {e}", dir.join("log.txt").display()))?;
            let mut cmd = Command::new(&exec.exe);
            if resume {
                cmd.arg("resume").arg(&dir);
            } else {
                cmd.arg("run");
                if let Some(case) = &v.case {
                    cmd.arg(case);
                }
                for s in &v.sets {
                    cmd.arg("--set").arg(s);
                }
                cmd.arg("--out").arg(&dir);
            }
            cmd.arg("--threads").arg(exec.threads.to_string());
            cmd.arg("--checkpoint-every").arg(exec.checkpoint_every.to_string());
            cmd.arg("--log-every").arg(exec.log_every.to_string());
            let child = cmd
                .stdin(Stdio::null())
                .stdout(Stdio::from(log))
                .stderr(Stdio::from(err))
                .spawn()
                .map_err(|e| format!("cannot start {}: {e}", exec.exe.display()))?;
            crate::say!(
                "== {}: {} on {} thread{} → {}",
                v.name,
                if resume { "resumed from its checkpoint" } else { "started" },
                exec.threads,
                if exec.threads == 1 { "" } else { "s" },
                dir.display()
            );
            running.push((v, child, Instant::now()));
        }
        if running.is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
        let mut k = 0;
        while k < running.len() {
            let status = running[k].1.try_wait().map_err(|e| format!("waiting for {}: {e}", running[k].0.name))?;
            let Some(status) = status else {
                k += 1;
                continue;
            };
            let (v, _, started) = running.swap_remove(k);
            let dir = study.join(&v.name);
            let wall = started.elapsed().as_secs_f64();
            if status.success() {
                crate::say!("== {}: done in {wall:.0} s", v.name);
            } else if status.code() == Some(4) {
                crate::say!("== {}: interrupted after {wall:.0} s, its checkpoint written", v.name);
            } else if forwarded {
                // Stopped by the signal before it could act on it: it starts again next time.
                crate::say!("== {}: stopped ({status}) before its first checkpoint", v.name);
            } else {
                let reason = format!("{status}: {}", last_error(&dir.join("log.txt")));
                let _ = std::fs::write(dir.join(FAILED), format!("{reason}\n"));
                eprintln!("error: {}: {reason}", v.name);
            }
        }
    }
    if forwarded {
        return Err("interrupted by SIGTERM: the same command goes on from the checkpoints".into());
    }
    Ok(())
}

/// The last line of a log that starts with "error", or its last line.
fn last_error(log: &Path) -> String {
    let text = std::fs::read_to_string(log).unwrap_or_default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines
        .iter()
        .rev()
        .find(|l| l.starts_with("error"))
        .or(lines.last())
        .map_or_else(|| "no output".to_string(), |l| l.trim().to_string())
}

/// The comparison table of the variants that finished: one column per varied key, then
/// `columns` from each `summary.json` (a number, a string, or empty where the key is
/// absent or null); failed variants have `failed` in the first column after the keys.
/// Returns the table and, by name, the variants missing from it (not finished) or failed,
/// with the reason.
pub fn collect(study: &Path, file: &StudyFile, columns: &[String]) -> (String, Vec<(String, String)>) {
    let keys: Vec<&str> = file.vary.iter().map(|(k, _)| k.as_str()).collect();
    let header: Vec<&str> = keys.iter().copied().chain(columns.iter().map(String::as_str)).collect();
    let mut rows = vec![header.join(",")];
    let mut absent = Vec::new();
    for (name, values) in &file.variants {
        let dir = study.join(name);
        match state(&dir, None) {
            Ok(State::Done) => {
                let path = dir.join("summary.json");
                let json = std::fs::read_to_string(&path)
                    .map_err(|e| e.to_string())
                    .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).map_err(|e| e.to_string()));
                match json {
                    Ok(json) => {
                        let cells = columns.iter().map(|k| match &json[k.as_str()] {
                            serde_json::Value::Number(x) => format!("{}", x.as_f64().unwrap_or(f64::NAN)),
                            serde_json::Value::String(s) => s.clone(),
                            serde_json::Value::Bool(b) => b.to_string(),
                            _ => String::new(),
                        });
                        rows.push(values.iter().cloned().chain(cells).collect::<Vec<_>>().join(","));
                    }
                    Err(e) => absent.push((name.clone(), format!("{}: damaged ({e})", path.display()))),
                }
            }
            Ok(State::Failed(reason)) => {
                let tail =
                    std::iter::once("failed".to_string()).chain(std::iter::repeat_n(String::new(), columns.len() - 1));
                rows.push(values.iter().cloned().chain(tail).collect::<Vec<_>>().join(","));
                absent.push((name.clone(), format!("failed: {reason}")));
            }
            Ok(State::Resumable) => absent.push((name.clone(), "not finished (interrupted or running)".into())),
            Ok(State::Fresh) => absent.push((name.clone(), "not started".into())),
            Err(e) => absent.push((name.clone(), e)),
        }
    }
    (rows.join("\n") + "\n", absent)
}

/// Reads `DIR/study.json`.
pub fn read_study(study: &Path) -> Result<StudyFile, String> {
    let path = study.join("study.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("{}: {e} (is {} a study folder made by swarf sweep?)", path.display(), study.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: damaged ({e})", path.display()))
}

/// Forms the variants of a study: every cell of the grid applied over `set` to the case
/// at `case_arg` (`"default"`: the built-in one), each checked; `load` resolves a case
/// from its path and settings.
pub fn plan(
    case_arg: &str,
    vary: &[(String, Vec<String>)],
    set: &[String],
    load: impl Fn(Option<&Path>, &[String]) -> Result<Case, String>,
) -> Result<(StudyFile, Vec<Variant>), String> {
    let path = (case_arg != "default").then(|| PathBuf::from(case_arg));
    for (i, (k, _)) in vary.iter().enumerate() {
        if vary[..i].iter().any(|(o, _)| o == k) {
            return Err(format!("--vary {k}: given twice"));
        }
    }
    let cells = grid(vary);
    let mut variants = Vec::with_capacity(cells.len());
    for (name, values) in &cells {
        let mut sets = set.to_vec();
        sets.extend(vary.iter().zip(values).map(|((k, _), v)| format!("{k}={v}")));
        let case = load(path.as_deref(), &sets)?;
        variants.push(Variant { name: name.clone(), case: path.clone(), sets, text: case.to_toml() });
    }
    let file = StudyFile { case: case_arg.to_string(), vary: vary.to_vec(), set: set.to_vec(), variants: cells };
    Ok((file, variants))
}

/// What a Slurm job array of a study runs.
pub struct SlurmJob {
    /// The swarf program (an absolute path: the tasks run wherever Slurm puts them).
    pub exe: PathBuf,
    /// The study folder (absolute).
    pub study: PathBuf,
    /// Options for sbatch, one `#SBATCH` line each.
    pub sbatch_args: Vec<String>,
    /// `--checkpoint-every` of each task \[s\].
    pub checkpoint_every: f64,
    /// `--log-every` of each task \[s\].
    pub log_every: f64,
}

/// A word quoted for bash.
fn quoted(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// The sbatch script of the variants not yet done (one array task each, indexed as in
/// `variants`) and the array's task list (empty: nothing left to run). Each task is a plain
/// `swarf run` into its variant's folder, or `swarf resume` where the folder has a
/// checkpoint, on `SLURM_CPUS_PER_TASK` threads, its output appended to the folder's
/// `log.txt`.
pub fn slurm_script(job: &SlurmJob, variants: &[Variant]) -> Result<(String, String), String> {
    let mut tasks = Vec::new();
    for (k, v) in variants.iter().enumerate() {
        if state(&job.study.join(&v.name), Some(&v.text))? != State::Done {
            tasks.push(k.to_string());
        }
    }
    let tasks = tasks.join(",");
    let mut s = String::from("#!/bin/bash\n");
    s += "#SBATCH --job-name=swarf-study\n";
    s += &format!("#SBATCH --array={}\n", if tasks.is_empty() { "0" } else { &tasks });
    s += &format!("#SBATCH --output={}\n", job.study.join("slurm-%A_%a.out").display());
    for a in &job.sbatch_args {
        s += &format!("#SBATCH {a}\n");
    }
    s += "# Written by `swarf sweep --slurm`: one task per variant of the study, each a plain\n";
    s += "# `swarf run` into its own folder (`swarf resume` where it has a checkpoint), its\n";
    s += "# progress lines appended to the folder's log.txt. On SIGTERM (a time limit,\n";
    s += "# pre-emption, scancel) a task writes its checkpoint and stops; submitting the\n";
    s += "# study again (the same swarf sweep command) resumes it.\n";
    s += "set -eu\n";
    s += "case \"$SLURM_ARRAY_TASK_ID\" in\n";
    for (k, v) in variants.iter().enumerate() {
        // The case file, absolute (the tasks run wherever Slurm puts them), or none.
        let case = v.case.as_deref().map(|c| std::path::absolute(c).unwrap_or_else(|_| c.to_path_buf()));
        let args: Vec<String> = case
            .map(|c| quoted(&c.display().to_string()))
            .into_iter()
            .chain(v.sets.iter().map(|x| format!("--set {}", quoted(x))))
            .collect();
        s += &format!(
            "  {k}) dir={}; args=({}) ;;\n",
            quoted(&job.study.join(&v.name).display().to_string()),
            args.join(" ")
        );
    }
    s += "  *) echo \"no variant $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n";
    s += "threads=\"${SLURM_CPUS_PER_TASK:-1}\"\n";
    s += "mkdir -p \"$dir\"\n";
    let exe = quoted(&job.exe.display().to_string());
    let every = format!("--checkpoint-every {} --log-every {}", job.checkpoint_every, job.log_every);
    s += "if [ -f \"$dir/checkpoint.bin\" ]; then\n";
    s += &format!("  exec {exe} resume \"$dir\" --threads \"$threads\" {every} >> \"$dir/log.txt\" 2>&1\n");
    s += "else\n";
    s += &format!(
        "  exec {exe} run \"${{args[@]}}\" --out \"$dir\" --threads \"$threads\" {every} >> \"$dir/log.txt\" 2>&1\n"
    );
    s += "fi\n";
    Ok((s, tasks))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_is_full_factorial_with_the_last_key_fastest() {
        let vary = vec![
            ("a".to_string(), vec!["1".to_string(), "2".to_string()]),
            ("b".to_string(), vec!["x".to_string(), "y".to_string(), "z".to_string()]),
        ];
        let g = grid(&vary);
        assert_eq!(g.len(), 6);
        assert_eq!(g[0], ("a=1,b=x".to_string(), vec!["1".to_string(), "x".to_string()]));
        assert_eq!(g[2].0, "a=1,b=z");
        assert_eq!(g[3].0, "a=2,b=x");
        assert_eq!(g[5].0, "a=2,b=z");
    }

    #[test]
    fn vary_specs_are_checked() {
        assert_eq!(parse_vary("k=1, 2,").unwrap(), ("k".to_string(), vec!["1".to_string(), "2".to_string()]));
        assert!(parse_vary("k").is_err());
        assert!(parse_vary("k=").is_err());
        assert!(parse_vary("=1").is_err());
    }

    #[test]
    fn words_are_quoted_for_bash() {
        assert_eq!(quoted("a=b,c"), "'a=b,c'");
        assert_eq!(quoted("it's"), "'it'\\''s'");
    }

    #[test]
    fn the_cores_are_shared_between_the_jobs() {
        assert_eq!(threads_per_job(2, 1), 2);
        assert_eq!(threads_per_job(2, 2), 1);
        assert_eq!(threads_per_job(2, 3), 1);
        assert_eq!(threads_per_job(64, 4), 16);
        assert_eq!(threads_per_job(64, 5), 12);
    }
}
