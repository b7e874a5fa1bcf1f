//! Crashes and restarts lose nothing: a run killed with SIGKILL and resumed gives the same
//! bits as one never interrupted; an unstable run stops with exit 3, a diagnosis and its
//! files; the thread count does not change the results.

use std::path::{Path, PathBuf};
use std::process::Command;

use std::time::{Duration, Instant};
use swarf_tests::binary::{SMALL_CUT, swarf_binary};

/// A small cut: 8 particles over the height, 0.1 mm.
const SMALL: &[&str] = SMALL_CUT;

fn fresh(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swarf-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(exe: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(exe).arg("run").args(SMALL).arg("--out").arg(out).args(extra).output().expect("the binary runs")
}

/// The small cut started in `out`, checkpointing every 0.05 s, its output discarded.
fn start_small_with_checkpoints(exe: &Path, out: &Path) -> std::process::Child {
    Command::new(exe)
        .arg("run")
        .args(SMALL)
        .arg("--out")
        .arg(out)
        .args(["--checkpoint-every", "0.05"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("the binary starts")
}

/// [`start_small_with_checkpoints`], returned once the run has written its first
/// checkpoint (and is still running).
fn running_with_a_checkpoint(exe: &Path, out: &Path) -> std::process::Child {
    let mut child = start_small_with_checkpoints(exe, out);
    let start = Instant::now();
    while !out.join("checkpoint.bin").exists() {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it wrote a checkpoint");
        assert!(start.elapsed() < Duration::from_secs(600), "no checkpoint after 10 minutes");
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

/// The runs in `a` and `b` wrote the same forces.csv, rake.csv and chip.csv, to the byte,
/// and the same summary.json but for its timings.
fn assert_same_results(a: &Path, b: &Path) {
    for file in ["forces.csv", "rake.csv", "chip.csv"] {
        assert_eq!(std::fs::read(a.join(file)).unwrap(), std::fs::read(b.join(file)).unwrap(), "{file}");
    }
    assert_eq!(summary_without_timings(a), summary_without_timings(b));
}

fn summary_without_timings(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary.json")).unwrap();
    let m = v.as_object_mut().unwrap();
    for k in ["wall_seconds", "particle_steps_per_second", "threads"] {
        m.remove(k);
    }
    v
}

fn frames(dir: &Path) -> Vec<PathBuf> {
    let mut f: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vtu"))
        .collect();
    f.sort();
    f
}

#[test]
fn killed_and_resumed_equals_uninterrupted() {
    let exe = swarf_binary();
    let (a, b) = (fresh("whole"), fresh("killed"));
    let out = run(&exe, &a, &["--checkpoint-every", "0"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows_total = std::fs::read_to_string(a.join("forces.csv")).unwrap().lines().count();

    // The same run, checkpointing often, killed once a checkpoint exists and part of the
    // forces are written.
    let mut child = start_small_with_checkpoints(&exe, &b);
    let start = Instant::now();
    let killed_at = loop {
        let rows = std::fs::read_to_string(b.join("forces.csv")).map(|t| t.lines().count()).unwrap_or(0);
        if b.join("checkpoint.bin").exists() && rows > rows_total / 3 {
            child.kill().expect("SIGKILL");
            break rows;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it could be killed; make it longer");
        }
        assert!(start.elapsed() < Duration::from_secs(600), "no checkpoint after 10 minutes");
        std::thread::sleep(Duration::from_millis(20));
    };
    let _ = child.wait();
    assert!(killed_at < rows_total, "killed after the end");
    assert!(!b.join("summary.json").exists(), "the killed run had already finished");

    let out = Command::new(&exe).arg("resume").arg(&b).output().expect("resume runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_same_results(&a, &b);
    let (fa, fb) = (frames(&a), frames(&b));
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(&fb) {
        assert!(std::fs::read(x).unwrap() == std::fs::read(y).unwrap(), "{} differs", y.display());
    }
    assert_eq!(std::fs::read(a.join("cut.pvd")).unwrap(), std::fs::read(b.join("cut.pvd")).unwrap());
    assert!(!b.join("checkpoint.bin").exists(), "a finished run leaves no checkpoint");
    let _ = (std::fs::remove_dir_all(&a), std::fs::remove_dir_all(&b));
}

#[test]
fn resume_of_a_directory_without_checkpoint_is_a_clear_error() {
    let exe = swarf_binary();
    let d = fresh("nockpt");
    std::fs::create_dir_all(&d).unwrap();
    let out = Command::new(&exe).arg("resume").arg(&d).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("case.toml"));
    // A case and no checkpoint (a run that finished): refused, naming the checkpoint.
    std::fs::write(d.join("case.toml"), swarf::case::Case::builtin_default().to_toml()).unwrap();
    let out = Command::new(&exe).arg("resume").arg(&d).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("cannot read") && err.contains("checkpoint.bin") && err.contains("not finished"), "{err}");
    // A checkpoint of garbage is refused, naming the file.
    std::fs::write(d.join("checkpoint.bin"), b"not a checkpoint at all").unwrap();
    let out = Command::new(&exe).arg("resume").arg(&d).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("checkpoint.bin") && err.contains("not a usable checkpoint"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_unstable_run_stops_with_exit_3_and_keeps_its_files() {
    let exe = swarf_binary();
    let d = fresh("unstable");
    let out = run(&exe, &d, &["--unsafe-time-step-factor", "10", "--checkpoint-every", "0"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("unstable at step") && err.contains("particle") && err.contains("t = "), "{err}");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    assert!(s["stopped"].as_str().is_some_and(|m| m.contains("unstable at step")), "{s}");
    assert!(s["steps"].as_u64().is_some_and(|n| n > 0));
    assert!(!frames(&d).is_empty(), "no frame left");
    let pvd = std::fs::read_to_string(d.join("cut.pvd")).unwrap();
    assert!(pvd.contains("</VTKFile>"), "the series is not valid: {pvd}");
    // Every force row is complete: time, cut length, the two totals and the ten parts.
    for line in std::fs::read_to_string(d.join("forces.csv")).unwrap().lines().skip(1) {
        assert_eq!(line.split(',').filter(|v| v.parse::<f64>().is_ok()).count(), 14, "{line}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn one_and_two_threads_write_the_same_forces() {
    let exe = swarf_binary();
    let (a, b) = (fresh("t1"), fresh("t2"));
    for (d, n) in [(&a, "1"), (&b, "2")] {
        let out = run(&exe, d, &["--threads", n, "--checkpoint-every", "0"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    }
    assert_same_results(&a, &b);
    let _ = (std::fs::remove_dir_all(&a), std::fs::remove_dir_all(&b));
}

#[test]
fn a_checkpoint_with_any_byte_changed_is_refused() {
    let exe = swarf_binary();
    let d = fresh("flipped");
    // A run that leaves its checkpoint: killed as soon as one exists.
    let mut child = running_with_a_checkpoint(&exe, &d);
    let ck = d.join("checkpoint.bin");
    std::thread::sleep(Duration::from_millis(50));
    child.kill().expect("SIGKILL");
    let _ = child.wait();
    let good = std::fs::read(&ck).unwrap();
    // Bytes across the whole file, the first and the last included, each flipped in turn.
    let n = good.len();
    let mut at: Vec<usize> = (0..64).map(|k| k * (n - 1) / 63).collect();
    at.extend([8, 16, n - 9, n - 8]);
    for k in at {
        let mut bad = good.clone();
        bad[k] ^= 0x10;
        std::fs::write(&ck, &bad).unwrap();
        let out = Command::new(&exe).arg("resume").arg(&d).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "byte {k} of {n} flipped: {err}");
        assert!(err.contains("checkpoint.bin") && err.contains("not a usable checkpoint"), "byte {k}: {err}");
    }
    // Truncated: refused too.
    std::fs::write(&ck, &good[..n / 2]).unwrap();
    let out = Command::new(&exe).arg("resume").arg(&d).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sigterm_writes_a_checkpoint_stops_with_exit_4_and_the_resumed_run_is_unchanged() {
    let exe = swarf_binary();
    let (a, b) = (fresh("whole-term"), fresh("term"));
    let out = run(&exe, &a, &["--checkpoint-every", "0"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows_total = std::fs::read_to_string(a.join("forces.csv")).unwrap().lines().count();
    // No periodic checkpoints: the one there is written on SIGTERM.
    let child = Command::new(&exe)
        .arg("run")
        .args(SMALL)
        .arg("--out")
        .arg(&b)
        .args(["--checkpoint-every", "0"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let start = Instant::now();
    loop {
        let rows = std::fs::read_to_string(b.join("forces.csv")).map(|t| t.lines().count()).unwrap_or(0);
        if rows > rows_total / 3 {
            let sent = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
            assert!(sent.success());
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(600), "no forces after 10 minutes");
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(4), "{err}");
    assert!(err.contains("checkpoint is written") && err.contains("swarf resume"), "{err}");
    assert!(b.join("checkpoint.bin").exists() && !b.join("summary.json").exists());
    let out = Command::new(&exe).arg("resume").arg(&b).output().expect("resume runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_same_results(&a, &b);
    let _ = (std::fs::remove_dir_all(&a), std::fs::remove_dir_all(&b));
}

/// A second `swarf run` or `swarf resume` on the folder of a run in progress is refused
/// (the folder's lock is held) and leaves the run's files alone; once the first run is
/// killed, its lock is gone and the folder resumes.
#[test]
fn a_folder_in_use_is_refused_to_a_second_run_or_resume() {
    let exe = swarf_binary();
    let d = fresh("busy");
    let mut child = running_with_a_checkpoint(&exe, &d);
    let resume = Command::new(&exe).arg("resume").arg(&d).output().unwrap();
    let again = run(&exe, &d, &[]);
    let first_still_runs = child.try_wait().unwrap().is_none();
    child.kill().unwrap();
    let _ = child.wait();
    assert!(first_still_runs, "the first run ended during the test; make the cut longer");
    for (what, out) in [("resume", &resume), ("run", &again)] {
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{what}: {err}");
        assert!(err.contains("is in use by another swarf run") && err.contains("run.lock"), "{what}: {err}");
    }
    // The killed run's lock went with it: the folder resumes to the end.
    let out = Command::new(&exe).arg("resume").arg(&d).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(d.join("summary.json").exists());
    let _ = std::fs::remove_dir_all(&d);
}
