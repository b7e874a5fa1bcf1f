//! `verify [--quick] [--only NAME] [--out DIR]`: runs the verification suites, prints a
//! table, writes `DIR/report.json` and the plots, and exits 1 when a check fails.

use std::path::PathBuf;
use std::process::ExitCode;

use swarf_tests::{Options, run};

fn main() -> ExitCode {
    let mut quick = false;
    let mut only = None;
    let mut out = PathBuf::from("target/verify");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--quick" => quick = true,
            "--only" => only = args.next(),
            "--out" => match args.next() {
                Some(d) => out = PathBuf::from(d),
                None => return usage("--out needs a directory"),
            },
            "-h" | "--help" => {
                println!("verify [--quick] [--only NAME] [--out DIR]");
                return ExitCode::SUCCESS;
            }
            other => return usage(&format!("unknown argument '{other}'")),
        }
    }
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("error: cannot create {}: {e}", out.display());
        return ExitCode::from(2);
    }
    let opts = Options { quick, plot_dir: Some(out.clone()) };
    let report = run(&opts, only.as_deref());
    print!("{}", report.table());
    let path = out.join("report.json");
    if let Err(e) = std::fs::write(&path, report.to_json()) {
        eprintln!("error: cannot write {}: {e}", path.display());
        return ExitCode::from(2);
    }
    println!("report: {}", path.display());
    let failed: Vec<_> = report.failures().collect();
    if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        for c in failed {
            eprintln!("FAILED: {}.{} (expected {})", c.case, c.metric, c.bound);
        }
        ExitCode::from(1)
    }
}

fn usage(msg: &str) -> ExitCode {
    eprintln!("error: {msg}\nusage: verify [--quick] [--only NAME] [--out DIR]");
    ExitCode::from(2)
}
