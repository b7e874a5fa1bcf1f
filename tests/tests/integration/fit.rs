//! Parameter identification (`swarf fit`) end to end on small cuts: the same evaluations
//! on one and two jobs, a fit run again resumes and with a larger budget goes on, its
//! outputs, and bad input exits 2 naming the problem.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use swarf_tests::binary::swarf_binary;

/// The small cut of the measured conditions (the settings of `SMALL_CUT`, shorter).
const SETS: &str = r#"set = ["workpiece.particles_over_height=8", "workpiece.length=0.6e-3", "cut.distance=0.05e-3", "output.frames=2"]"#;

fn fresh(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("swarf-fit-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// A measured file of one condition on the built-in case with `measured` lines.
fn measured(dir: &Path, measured: &str) -> PathBuf {
    let p = dir.join("measured.toml");
    std::fs::write(&p, format!("[[condition]]\ncase = \"default\"\n{SETS}\n[condition.measured]\n{measured}\n"))
        .unwrap();
    p
}

fn fit(m: &Path, out: &Path, extra: &[&str]) -> Output {
    Command::new(swarf_binary())
        .arg("fit")
        .arg("--measured")
        .arg(m)
        .args(["--free", "contact.friction=0.1..1.0", "--threads", "2", "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn a_fit_gives_the_same_evaluations_on_one_and_two_jobs_and_resumes() {
    let d = fresh("jobs");
    let m =
        measured(&d, "fc_mean_n_per_mm = { value = 150.0, sd = 3.0 }\nft_mean_n_per_mm = { value = 40.0, sd = 0.8 }");
    // Nelder–Mead's first batch is its starting design: three points, two at a time on
    // two jobs.
    let nm = ["--method", "nelder-mead", "--budget", "5"];
    let one = fit(&m, &d.join("one"), &[&nm[..], &["--jobs", "1"]].concat());
    assert!(one.status.success(), "{}", text(&one));
    let two = fit(&m, &d.join("two"), &[&nm[..], &["--jobs", "2"]].concat());
    assert!(two.status.success(), "{}", text(&two));
    let csv1 = std::fs::read_to_string(d.join("one/fit.csv")).unwrap();
    let csv2 = std::fs::read_to_string(d.join("two/fit.csv")).unwrap();
    assert_eq!(csv1, csv2, "fit.csv differs between one and two jobs");
    let rows: Vec<&str> = csv1.lines().collect();
    assert_eq!(rows.len(), 6, "{csv1}");
    assert_eq!(
        rows[0],
        "evaluation,contact.friction,c1.fc_mean_n_per_mm,c1.fc_mean_n_per_mm.residual,c1.ft_mean_n_per_mm,c1.ft_mean_n_per_mm.residual,objective,status"
    );
    // The design: 1/6, 1/2 and 5/6 of the range (to 10⁻⁹ of it).
    for (k, mu) in [0.25, 0.55, 0.85].into_iter().enumerate() {
        let got: f64 = rows[k + 1].split(',').nth(1).unwrap().parse().unwrap();
        assert!((got - mu).abs() < 1e-8, "{csv1}");
    }
    assert!(rows.iter().skip(1).all(|r| r.ends_with(",ok")), "{csv1}");
    // Each residual is (simulated − measured)/sd, and χ² their sum of squares.
    let cells: Vec<f64> = rows[1].split(',').skip(1).take(6).map(|c| c.parse().unwrap()).collect();
    assert!((cells[2] - (cells[1] - 150.0) / 3.0).abs() < 1e-9 && (cells[4] - (cells[3] - 40.0) / 0.8).abs() < 1e-9);
    assert!((cells[5] - (cells[2].powi(2) + cells[4].powi(2))).abs() < 1e-9 * cells[5]);
    // The report: the best evaluation, by key, and the resolution.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("one/fit.json")).unwrap()).unwrap();
    let best = json["best"]["contact.friction"].as_f64().unwrap();
    let lowest =
        rows[1..].iter().map(|r| r.split(',').nth(6).unwrap().parse::<f64>().unwrap()).fold(f64::INFINITY, f64::min);
    // (serde_json's reading of a float may be one unit in the last place off.)
    assert!((json["objective"].as_f64().unwrap() / lowest - 1.0).abs() < 1e-15);
    assert_eq!(json["evaluations"], 5);
    assert_eq!(json["resolution"][0]["particles_over_height"], 8);
    assert!(d.join("one/fit.png").is_file());
    let case = std::fs::read_to_string(d.join("one/case.toml")).unwrap();
    assert!(case.contains(&format!("friction = {best:?}")), "{case}");
    // Run again with a larger budget: the five evaluations are read, not repeated, and
    // the fit goes on from where it stood.
    let more = fit(&m, &d.join("one"), &[&nm[..3], &["6", "--jobs", "1"]].concat());
    assert!(more.status.success(), "{}", text(&more));
    assert_eq!(text(&more).matches("started").count(), 1, "{}", text(&more));
    let csv3 = std::fs::read_to_string(d.join("one/fit.csv")).unwrap();
    assert!(csv3.starts_with(&csv1) && csv3.lines().count() == 7, "{csv3}");
    // A fit folder is resumed only by the same fit.
    let other = fit(&m, &d.join("one"), &["--budget", "4"]);
    assert_eq!(other.status.code(), Some(2), "{}", text(&other));
    assert!(text(&other).contains("the folder of another fit"), "{}", text(&other));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_fit_input_exits_2_naming_the_problem() {
    let d = fresh("bad");
    let good = measured(&d, "fc_mean_n_per_mm = { value = 150.0, sd = 3.0 }");
    let exe = swarf_binary();
    let run = |args: &[&str]| {
        let o = Command::new(&exe).arg("fit").args(args).arg("--out").arg(d.join("out")).output().unwrap();
        (o.status.code(), text(&o))
    };
    let m = good.to_str().unwrap();
    for (args, expect) in [
        (vec!["--measured", m, "--free", "thermal.model=0..1"], "--free thermal.model: a string field, not a number"),
        (vec!["--measured", m, "--free", "output.force_samples=5..10"], "a whole-number field"),
        (vec!["--measured", m, "--free", "contact.nothing=0..1"], "--free contact.nothing: no such field"),
        (vec!["--measured", m, "--free", "contact.friction=1.0..0.5"], "an empty or inverted range"),
        (vec!["--measured", m, "--free", "contact.friction=0.5..0.5"], "an empty or inverted range"),
        (vec!["--measured", m, "--free", "contact.friction=0.5"], "expected KEY=LO..HI"),
        (vec!["--measured", m, "--free", "contact.friction=-1..0.5"], "--free contact.friction=-1..0.5: at -1"),
        (vec!["--measured", m], "at least one --free"),
        (
            vec!["--measured", m, "--free", "contact.friction=0.1..1", "--budget", "2"],
            "--budget 2: brent needs at least 3",
        ),
        (
            vec![
                "--measured",
                m,
                "--free",
                "contact.friction=0.1..1",
                "--free",
                "tool.speed=1..6",
                "--method",
                "nelder-mead",
                "--budget",
                "3",
            ],
            "--budget 3: nelder-mead needs at least 12 evaluations for 2 free parameters",
        ),
        (vec!["--measured", "/nonexistent.toml", "--free", "contact.friction=0.1..1"], "--measured /nonexistent.toml"),
    ] {
        let (code, out) = run(&args);
        assert_eq!(code, Some(2), "{args:?}: {out}");
        assert!(out.contains(expect), "{args:?}: expected '{expect}' in: {out}");
    }
    for (body, expect) in [
        ("", "lists no quantity"),
        (
            "fc_mean = { value = 1.0, sd = 1.0 }",
            "measured.fc_mean: not a summary.json quantity (did you mean fc_mean_n_per_mm?)",
        ),
        (
            "fc_mean_n_per_mm = { value = 150.0, sd = -3.0 }",
            "measured.fc_mean_n_per_mm.sd = -3: the standard deviation must be a number > 0",
        ),
        ("thermal_model = { value = 1.0, sd = 1.0 }", "not a summary.json quantity"),
    ] {
        let bad = measured(&d, body);
        let (code, out) = run(&["--measured", bad.to_str().unwrap(), "--free", "contact.friction=0.1..1"]);
        assert_eq!(code, Some(2), "{body}: {out}");
        assert!(out.contains(expect) && out.contains("measured.toml"), "{body}: expected '{expect}' in: {out}");
    }
    // A condition that fixes the free parameter itself.
    let p = d.join("fixed.toml");
    std::fs::write(&p, "[[condition]]\ncase = \"default\"\nset = [\"contact.friction=0.3\"]\n[condition.measured]\nfc_mean_n_per_mm = { value = 1.0, sd = 1.0 }\n").unwrap();
    let (code, out) = run(&["--measured", p.to_str().unwrap(), "--free", "contact.friction=0.1..1"]);
    assert_eq!(code, Some(2), "{out}");
    assert!(out.contains("condition 1: its set fixes contact.friction, which --free fits"), "{out}");
    // A condition's case that is not there.
    std::fs::write(
        &p,
        "[[condition]]\ncase = \"nocase.toml\"\n[condition.measured]\nfc_mean_n_per_mm = { value = 1.0, sd = 1.0 }\n",
    )
    .unwrap();
    let (code, out) = run(&["--measured", p.to_str().unwrap(), "--free", "contact.friction=0.1..1"]);
    assert_eq!(code, Some(2), "{out}");
    assert!(out.contains("condition 1") && out.contains("nocase.toml"), "{out}");
    assert!(!d.join("out").exists(), "bad input must not create the fit folder");
    let _ = std::fs::remove_dir_all(&d);
}

/// A fit folder another process holds (here the test, by the folder's lock file) is
/// refused with exit 1 before anything is written there.
#[test]
fn a_fit_folder_in_use_is_refused_to_a_second_fit() {
    let d = fresh("busy");
    let m = measured(&d, "fc_mean_n_per_mm = { value = 150.0, sd = 3.0 }");
    let out_dir = d.join("out");
    std::fs::create_dir_all(&out_dir).unwrap();
    let _held = swarf::lock::FolderLock::take(&out_dir, swarf::lock::FIT).unwrap();
    let out = fit(&m, &out_dir, &["--budget", "3"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(text(&out).contains("is in use by another swarf process") && text(&out).contains("fit.lock"));
    assert!(!out_dir.join("fit-plan.json").exists(), "the refused fit wrote its plan");
    let _ = std::fs::remove_dir_all(&d);
}
