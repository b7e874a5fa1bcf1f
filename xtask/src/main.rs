//! `cargo xtask verify [--quick] [--only NAME]`, `cargo xtask bench [--quick]` and
//! `cargo xtask deps` (the workspace's crates depend on each other in one direction).
//!
//! Bench throughputs are pair interactions per second for the neighbour search and the
//! operators, particle-steps per second for the solver step.
//!
//! Thin drivers over cargo: the verification suites live in the `swarf-tests` crate (so
//! every check also runs under `cargo test`), the benchmarks in the `swarf-bench` crate
//! (`benches/`).

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use serde_json::{Map, Value, json};

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = workspace_root();
    match args.first().map(String::as_str) {
        Some("verify") => verify(&root, &args[1..]),
        Some("bench") => bench(&root, &args[1..]),
        Some("deps") => deps(&root),
        _ => {
            eprintln!(
                "usage:\n  cargo xtask verify [--quick] [--only NAME]   verification suites → target/verify/\n  cargo xtask bench [--quick]                  criterion benchmarks → target/bench/report.json\n  cargo xtask deps                             check that the crates depend on each other one way"
            );
            ExitCode::from(2)
        }
    }
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace").to_path_buf()
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

fn status_code(status: std::io::Result<std::process::ExitStatus>, what: &str) -> Result<(), ExitCode> {
    match status {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => Err(ExitCode::from(s.code().unwrap_or(1).clamp(1, 255) as u8)),
        Err(e) => {
            eprintln!("xtask: could not run {what}: {e}");
            Err(ExitCode::from(2))
        }
    }
}

/// The workspace's crates by layer (docs/ARCHITECTURE.md): a crate may depend only on
/// crates of lower layers.
const LAYERS: &[(&str, u32)] = &[
    ("swarf-kernel", 0),
    ("swarf-material", 0),
    ("swarf-chip", 0),
    ("swarf-ops", 1),
    ("swarf-thermal", 2),
    ("swarf-solid", 3),
    ("swarf", 4),
    ("swarf-tests", 5),
    ("swarf-bench", 6),
    ("xtask", 5),
];

fn deps(root: &Path) -> ExitCode {
    let out = cargo().current_dir(root).args(["metadata", "--format-version", "1", "--no-deps", "--locked"]).output();
    let meta: Value = match out {
        Ok(o) if o.status.success() => match serde_json::from_slice(&o.stdout) {
            Ok(v) => v,
            Err(e) => {
                eprintln!("xtask: cargo metadata gave no JSON: {e}");
                return ExitCode::from(2);
            }
        },
        _ => {
            eprintln!("xtask: could not run cargo metadata");
            return ExitCode::from(2);
        }
    };
    let layer = |name: &str| LAYERS.iter().find(|(n, _)| *n == name).map(|&(_, l)| l);
    let mut bad = Vec::new();
    for pkg in meta["packages"].as_array().into_iter().flatten() {
        let name = pkg["name"].as_str().unwrap_or_default();
        let Some(own) = layer(name) else {
            bad.push(format!("{name}: not in xtask's LAYERS; give it a layer"));
            continue;
        };
        for dep in pkg["dependencies"].as_array().into_iter().flatten() {
            let d = dep["name"].as_str().unwrap_or_default();
            if let Some(l) = layer(d)
                && l >= own
            {
                bad.push(format!("{name} (layer {own}) depends on {d} (layer {l})"));
            }
        }
    }
    if bad.is_empty() {
        println!("deps: every workspace crate depends only on lower layers");
        ExitCode::SUCCESS
    } else {
        bad.iter().for_each(|b| eprintln!("deps: {b}"));
        ExitCode::FAILURE
    }
}

fn verify(root: &Path, rest: &[String]) -> ExitCode {
    let out = root.join("target/verify");
    let status = cargo()
        .current_dir(root)
        .args(["run", "--release", "--quiet", "-p", "swarf-tests", "--bin", "verify", "--", "--out"])
        .arg(&out)
        .args(rest)
        .status();
    match status_code(status, "the verify binary") {
        Ok(()) => ExitCode::SUCCESS,
        Err(code) => code,
    }
}

fn bench(root: &Path, rest: &[String]) -> ExitCode {
    let quick = rest.iter().any(|a| a == "--quick");
    let mut cmd = cargo();
    cmd.current_dir(root).args(["bench", "-p", "swarf-bench", "--"]);
    if quick {
        cmd.args(["--warm-up-time", "1", "--measurement-time", "2", "--sample-size", "10"]);
        // The cutting benchmark (not criterion) reads this.
        cmd.env("SWARF_BENCH_QUICK", "1");
    }
    let cutting = root.join("target/bench/cutting.json");
    let _ = std::fs::remove_file(&cutting);
    if let Err(code) = status_code(cmd.status(), "cargo bench") {
        return code;
    }
    let mut report = collect_criterion(&root.join("target/criterion"));
    // The cutting cases, written by benches/benches/cutting.rs.
    match std::fs::read_to_string(&cutting).ok().and_then(|t| serde_json::from_str::<Value>(&t).ok()) {
        Some(Value::Object(c)) => {
            if let (Some(Value::Object(src)), Some(dst)) = (c.get("cases"), report["cases"].as_object_mut()) {
                dst.extend(src.clone());
            }
        }
        _ => eprintln!("xtask: warning: {} missing or unreadable; no cutting cases", cutting.display()),
    }
    let dir = root.join("target/bench");
    let path = dir.join("report.json");
    let text = serde_json::to_string_pretty(&report).expect("report serialises");
    if let Err(e) = std::fs::create_dir_all(&dir).and_then(|()| std::fs::write(&path, text)) {
        eprintln!("xtask: cannot write {}: {e}", path.display());
        return ExitCode::from(2);
    }
    print_table(&report);
    println!("report: {}", path.display());
    ExitCode::SUCCESS
}

/// Reads criterion's `<group>/<bench>/new/{benchmark,estimates}.json` into
/// `{"cases": {"<group>/<bench>": {"mean_seconds", "elements", "elements_per_second"}}}`.
fn collect_criterion(dir: &Path) -> Value {
    let mut cases = Map::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                if p.file_name().is_some_and(|n| n == "new") {
                    if let Some((name, metrics)) = read_bench(&p) {
                        cases.insert(name, metrics);
                    }
                } else {
                    stack.push(p);
                }
            }
        }
    }
    json!({ "cases": cases })
}

fn read_bench(new: &Path) -> Option<(String, Value)> {
    let read = |f: &str| -> Option<Value> { serde_json::from_str(&std::fs::read_to_string(new.join(f)).ok()?).ok() };
    let bench = read("benchmark.json")?;
    let est = read("estimates.json")?;
    let name = bench["full_id"].as_str()?.to_string();
    let mean_s = est["mean"]["point_estimate"].as_f64()? * 1e-9;
    let mut m = Map::new();
    m.insert("mean_seconds".into(), json!(mean_s));
    if let Some(n) = bench["throughput"]["Elements"].as_f64() {
        m.insert("elements".into(), json!(n));
        m.insert("elements_per_second".into(), json!(n / mean_s));
    }
    Some((name, Value::Object(m)))
}

fn print_table(report: &Value) {
    println!("{:<48} {:>14} {:>22}", "benchmark", "mean [ms]", "elements/s");
    if let Some(cases) = report["cases"].as_object() {
        for (name, m) in cases {
            let Some(mean) = m["mean_seconds"].as_f64().map(|s| s * 1e3) else {
                // A case with its own metrics (the cutting benchmarks).
                println!("{name}");
                for (k, v) in m.as_object().into_iter().flatten() {
                    println!("  {k:<46} {}", v.as_f64().map_or(v.to_string(), |x| format!("{x:.4e}")));
                }
                continue;
            };
            let rate = m["elements_per_second"].as_f64().map(|r| format!("{r:.3e}")).unwrap_or_default();
            println!("{name:<48} {mean:>14.3} {rate:>22}");
        }
    }
}
