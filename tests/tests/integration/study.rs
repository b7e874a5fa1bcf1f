//! Studies (`swarf sweep`): the full-factorial grid run several variants at once, a study
//! killed part-way and run again resumes and ends with the table of an uninterrupted one,
//! `--collect` and `--status` read a study folder, and bad input exits 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use swarf_tests::binary::{SMALL_CUT, swarf_binary};

/// A small cut: 8 particles over the height, 0.1 mm.
const SMALL: &[&str] = SMALL_CUT;
/// Table columns that do not depend on timing.
const COLUMNS: &str =
    "fc_mean_n_per_mm,ft_mean_n_per_mm,rake_face_temperature_chip_mean_k,mechanical_residual_rel,steps";

fn fresh(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swarf-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sweep(out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(swarf_binary());
    c.args(["sweep", "default", "--vary", "contact.friction=0.3,0.6"])
        .args(SMALL)
        .args(["--threads", "2", "--columns", COLUMNS, "--out"])
        .arg(out)
        .args(extra);
    c
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn a_two_key_study_runs_every_combination_two_at_a_time() {
    let d = fresh("grid");
    let out = Command::new(swarf_binary())
        .args(["sweep", "default", "--vary", "contact.friction=0.3,0.6", "--vary", "thermal.model=reference,enhanced"])
        .args(["--set", "cut.distance=0.02e-3", "--jobs", "2", "--threads", "2", "--out"])
        .arg(&d)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out));
    let table = std::fs::read_to_string(d.join("comparison.csv")).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert!(lines[0].starts_with("contact.friction,thermal.model,fc_mean_n_per_mm,"), "{}", lines[0]);
    assert_eq!(lines.len(), 5, "{table}");
    for (k, cell) in ["0.3,reference", "0.3,enhanced", "0.6,reference", "0.6,enhanced"].iter().enumerate() {
        assert!(lines[k + 1].starts_with(cell), "{}", lines[k + 1]);
        let dir = d.join(format!("contact.friction={},thermal.model={}", &cell[..3], &cell[4..]));
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
        // Two cores shared by two jobs: one thread each, recorded.
        assert_eq!(s["threads"], 1, "{}", dir.display());
        assert_eq!(s["thermal_model"], &cell[4..]);
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_killed_study_resumes_and_ends_with_the_table_of_an_uninterrupted_one() {
    let (a, b) = (fresh("whole"), fresh("killed"));
    let out = sweep(&a, &["--jobs", "2", "--checkpoint-every", "0"]).output().unwrap();
    assert!(out.status.success(), "{}", text(&out));
    let whole = std::fs::read_to_string(a.join("comparison.csv")).unwrap();

    // The same study, checkpointing often, killed (the sweep and its runs, by their
    // process group) once a variant has a checkpoint.
    use std::os::unix::process::CommandExt;
    let mut child = sweep(&b, &["--jobs", "2", "--checkpoint-every", "0.05"])
        .process_group(0)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let variants = ["contact.friction=0.3", "contact.friction=0.6"];
    loop {
        let ck = variants.iter().any(|v| b.join(v).join("checkpoint.bin").exists());
        if ck {
            let pg = format!("-{}", child.id());
            let killed = Command::new("kill").args(["-KILL", "--", &pg]).status().unwrap();
            assert!(killed.success());
            break;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the study ended ({status}) before it could be killed; make the cut longer");
        }
        assert!(start.elapsed() < Duration::from_secs(600), "no checkpoint after 10 minutes");
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.wait();
    std::thread::sleep(Duration::from_millis(200));
    assert!(!b.join("comparison.csv").exists(), "the study had already finished");

    // What a study folder says part-way.
    let status = Command::new(swarf_binary()).args(["sweep", "--status"]).arg(&b).output().unwrap();
    assert!(status.status.success(), "{}", text(&status));
    assert!(text(&status).contains("2 variants:"), "{}", text(&status));
    let collect = Command::new(swarf_binary()).args(["sweep", "--collect"]).arg(&b).output().unwrap();
    assert!(collect.status.success(), "{}", text(&collect));
    assert!(text(&collect).contains("missing from the table: contact.friction="), "{}", text(&collect));

    let out = sweep(&b, &["--jobs", "2", "--checkpoint-every", "0.05"]).output().unwrap();
    let log = text(&out);
    assert!(out.status.success(), "{log}");
    assert!(log.contains("resumed from its checkpoint"), "no variant resumed:\n{log}");
    assert_eq!(std::fs::read_to_string(b.join("comparison.csv")).unwrap(), whole);
    // Run once more, it has nothing left to do.
    let out = sweep(&b, &["--jobs", "2"]).output().unwrap();
    assert!(out.status.success() && text(&out).matches("done, skipped").count() == 2, "{}", text(&out));
    assert_eq!(std::fs::read_to_string(b.join("comparison.csv")).unwrap(), whole);
    let _ = (std::fs::remove_dir_all(&a), std::fs::remove_dir_all(&b));
}

/// SIGTERM to the study alone (as Slurm or `kill` sends it): its running variants get it
/// too and write their checkpoints, the study stops with exit 4, and the same command
/// goes on from there.
#[test]
fn a_terminated_study_passes_the_signal_to_its_runs() {
    let c = fresh("terminated");
    // No periodic checkpoints: a checkpoint can only come from the signal.
    let flags = ["--jobs", "2", "--checkpoint-every", "0", "--log-every", "0.05"];
    let child = sweep(&c, &flags).stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped()).spawn();
    let child = child.unwrap();
    let start = Instant::now();
    let variants = ["contact.friction=0.3", "contact.friction=0.6"];
    // Both runs are in their time loop once each has logged progress.
    let logged = |v: &str| std::fs::read_to_string(c.join(v).join("log.txt")).is_ok_and(|t| t.contains("step"));
    while !variants.iter().all(|v| logged(v)) {
        assert!(start.elapsed() < Duration::from_secs(600), "the runs logged nothing in 10 minutes");
        std::thread::sleep(Duration::from_millis(20));
    }
    let sent = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(4), "{}", text(&out));
    for v in variants {
        let dir = c.join(v);
        assert!(dir.join("checkpoint.bin").is_file(), "{v}: no checkpoint\n{}", text(&out));
        assert!(!dir.join("failed.txt").exists() && !dir.join("summary.json").exists(), "{v}");
    }
    let out = sweep(&c, &["--jobs", "2"]).output().unwrap();
    assert!(out.status.success(), "{}", text(&out));
    assert_eq!(text(&out).matches("resumed from its checkpoint").count(), 2, "{}", text(&out));
    assert!(c.join("comparison.csv").is_file());
    let _ = std::fs::remove_dir_all(&c);
}

#[test]
fn bad_study_input_exits_2_naming_the_problem() {
    let d = fresh("bad");
    let file = std::env::temp_dir().join(format!("swarf-study-file-{}", std::process::id()));
    std::fs::write(&file, "not a folder").unwrap();
    let run = |args: &[&str], out: &Path| {
        let o = Command::new(swarf_binary()).args(args).arg("--out").arg(out).output().unwrap();
        (o.status.code(), text(&o))
    };
    let cases: [(&[&str], &Path, &str); 5] = [
        (&["sweep", "default", "--vary", "contact.friction=0.3", "--jobs", "0"], &d, "--jobs 0"),
        (&["sweep", "default", "--vary", "contact.frictio=0.3"], &d, "contact.frictio"),
        (&["sweep", "default", "--vary", "contact.friction=0.3", "--columns", "fc_mean"], &d, "--columns fc_mean"),
        (&["sweep", "default", "--vary", "contact.friction=0.3"], &file, "is not a folder"),
        (&["run"], &file, "is not a folder"),
    ];
    for (args, out, says) in cases {
        let (code, msg) = run(args, out);
        assert_eq!(code, Some(2), "{args:?}: {msg}");
        assert!(msg.contains(says), "{args:?}: {msg}");
    }
    // A study folder of another study, and a variant folder of another case.
    let (code, msg) = run(&["sweep", "default", "--vary", "contact.friction=0.3", "--set", "cut.distance=0.01e-3"], &d);
    assert_eq!(code, Some(0), "{msg}");
    let (code, msg) =
        run(&["sweep", "default", "--vary", "contact.friction=0.3,0.4", "--set", "cut.distance=0.01e-3"], &d);
    assert_eq!(code, Some(2), "{msg}");
    assert!(msg.contains("the folder of another study"), "{msg}");
    std::fs::remove_file(d.join("study.json")).unwrap();
    let (code, msg) = run(&["sweep", "default", "--vary", "contact.friction=0.3", "--set", "cut.distance=0.02e-3"], &d);
    assert_eq!(code, Some(2), "{msg}");
    assert!(msg.contains("a run of another case"), "{msg}");
    // --slurm where there is no sbatch: the hint is --dry-run.
    let o = Command::new(swarf_binary())
        .args(["sweep", "default", "--vary", "contact.friction=0.3", "--slurm", "--out"])
        .arg(fresh("nosbatch"))
        .env("PATH", "/nonexistent")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("sbatch is not on PATH") && text(&o).contains("--dry-run"), "{}", text(&o));
    // --collect and --status on a folder that is no study.
    for flag in ["--collect", "--status"] {
        let o = Command::new(swarf_binary()).args(["sweep", flag]).arg(&file).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{flag}: {}", text(&o));
        assert!(text(&o).contains("study.json"), "{}", text(&o));
    }
    let _ = (std::fs::remove_dir_all(&d), std::fs::remove_file(&file));
}

/// A study folder another process holds (here the test, by the folder's lock file) is
/// refused with exit 1 before anything is written there.
#[test]
fn a_study_folder_in_use_is_refused_to_a_second_sweep() {
    let d = fresh("busy");
    std::fs::create_dir_all(&d).unwrap();
    let held = swarf::lock::FolderLock::take(&d, swarf::lock::STUDY).unwrap();
    let out = sweep(&d, &[]).output().unwrap();
    drop(held);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(text(&out).contains("is in use by another swarf process") && text(&out).contains("study.lock"));
    assert!(!d.join("study.json").exists(), "the refused sweep wrote its study.json");
    let _ = std::fs::remove_dir_all(&d);
}
