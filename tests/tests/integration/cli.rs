//! End to end: the `swarf` binary on a tiny case, and the shipped case files.

use std::process::Command;

use swarf_tests::binary::{root, swarf_binary};

use swarf::case::Case;

#[test]
fn shipped_cases_parse() {
    for name in ["ti6al4v-318", "ti6al4v-20", "ti6al4v-241", "ti6al4v-241-tanh"] {
        let path = root().join("cases").join(format!("{name}.toml"));
        let case = Case::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
        assert!(case.workpiece.particles_over_height >= 21);
        // `swarf cases NAME` prints the file as shipped.
        let out = Command::new(swarf_binary()).args(["cases", name]).output().expect("the binary runs");
        assert!(out.status.success(), "{name}");
        assert_eq!(String::from_utf8_lossy(&out.stdout), std::fs::read_to_string(&path).unwrap(), "{name}");
    }
    let list = Command::new(swarf_binary()).arg("cases").output().expect("the binary runs");
    let list = String::from_utf8_lossy(&list.stdout);
    assert_eq!(list.lines().count(), 5, "{list}");
    let missing = Command::new(swarf_binary()).args(["cases", "ti6al4v-999"]).output().expect("the binary runs");
    assert_eq!(missing.status.code(), Some(2));
}

/// A reader that stops early (`swarf cases default | head -1`): the closed pipe ends the
/// printing, not the program with a panic.
#[test]
fn a_closed_stdout_is_no_panic() {
    let mut child = Command::new(swarf_binary())
        .args(["cases", "default"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the binary runs");
    // The read end closes before the program has printed.
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("the binary ends");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && !err.contains("panicked"), "{:?}: {err}", out.status);
}

#[test]
fn a_tiny_cut_through_the_binary_writes_every_output() {
    let out = std::env::temp_dir().join(format!("swarf-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let output = Command::new(swarf_binary())
        .args(["run", "--out"])
        .arg(&out)
        .args([
            "--set",
            "workpiece.particles_over_height=6",
            "--set",
            "workpiece.length=0.6e-3",
            "--set",
            "cut.distance=0.06e-3",
            "--set",
            "output.frames=3",
            "--threads",
            "2",
            "--log-every",
            "0.05",
        ])
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    // stderr is a pipe here, not a terminal: progress comes as plain lines.
    let line = stderr.lines().find(|l| l.contains("% step")).unwrap_or_else(|| panic!("no progress line in {stderr}"));
    for part in ["cut ", "particle-steps/s", "left"] {
        assert!(line.contains(part), "progress line without '{part}': {line}");
    }
    for f in [
        "case.toml",
        "forces.csv",
        "summary.json",
        "cut.pvd",
        "cut_000000.vtu",
        "forces.png",
        "temperature.png",
        "plastic_strain.png",
        "chip.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "fc_mean_n_per_mm",
        "ft_mean_n_per_mm",
        "steady_window_mm",
        "rake_face_temperature_chip_k",
        "rake_face_temperature_tool_k",
        "rake_face_temperature_chip_mean_k",
        "rake_face_temperature_tool_mean_k",
        "max_temperature_k",
        "max_plastic_strain",
        "chip_thickness_mm",
        "energy_imbalance_rel",
        "max_tool_penetration_over_dx",
        "particles",
        "steps",
        "wall_seconds",
        "particle_steps_per_second",
        "threads",
        "thermal_model",
        "friction",
        "contact_length_mm",
        "chip_height_mm",
        "mechanical_work_j_per_m",
        "mechanical_parts_j_per_m",
        "hourglass_j_per_m",
        "mechanical_residual_rel",
        "mechanical_nonphysical_rel",
        "fc_rake_normal_mean_n_per_mm",
        "ft_other_mean_n_per_mm",
        "fc_drift_n_per_mm",
        "fc_drift_se_n_per_mm",
        "ft_drift_n_per_mm",
        "ft_drift_se_n_per_mm",
        "rake_friction_ratio",
        "rake_slip_fraction",
        "mean_contact_episode_steps",
        "rake_stick_tangential_speed_m_per_s",
        "rake_friction_bound_n_per_mm",
        "sticking_length_mm",
        "friction_law",
        "flow_stress_model",
        "fmfs_share_chip",
        "fmfs_share_workpiece",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    // The PNGs are real images: the PNG signature, and more than a header.
    for f in ["forces.png", "temperature.png", "plastic_strain.png", "chip.png"] {
        let bytes = std::fs::read(out.join(f)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 5000, "{f}: {} bytes", bytes.len());
    }
    // The outlines of several runs over each other (the same run twice will do), and the
    // refusals: several directories without --chip, a directory that is no run.
    let overlay = out.join("overlay.png");
    let plot = Command::new(swarf_binary())
        .args(["plot", "--chip"])
        .args([&out, &out])
        .arg("--out")
        .arg(&overlay)
        .output()
        .expect("the binary runs");
    assert!(plot.status.success(), "{}", String::from_utf8_lossy(&plot.stderr));
    let bytes = std::fs::read(&overlay).unwrap();
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n") && bytes.len() > 5000, "overlay: {} bytes", bytes.len());
    let two = Command::new(swarf_binary()).arg("plot").args([&out, &out]).output().expect("the binary runs");
    assert_eq!(two.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&two.stderr).contains("--chip"));
    let none = Command::new(swarf_binary()).args(["plot", "--chip"]).arg(out.join("no-such-run")).output().unwrap();
    assert_eq!(none.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&none.stderr).contains("no-such-run"));
    assert!(summary["energy_imbalance_rel"].as_f64().unwrap().abs() < 0.02);
    // A share (this block, six particles high, lies within the Brookshaw band of its
    // surfaces, so FMFS is used nowhere in it).
    let share = summary["fmfs_share_workpiece"].as_f64().expect("a share");
    assert!((0.0..=1.0).contains(&share), "FMFS share of the workpiece {share}");
    let frame = std::fs::read_to_string(out.join("cut_000001.vtu")).unwrap();
    assert!(frame.contains("Name=\"laplacian_operator\""), "frames carry the operator field");
    // The mechanical books: exactly the eight lines, which with the residual make up the
    // tool's work.
    let parts = summary["mechanical_parts_j_per_m"].as_object().expect("an object");
    let mut names: Vec<&str> = parts.keys().map(|k| k.as_str()).collect();
    names.sort_unstable();
    let expected = [
        "artificial_stress",
        "artificial_viscosity",
        "contact_spring",
        "elastic",
        "friction",
        "kinetic",
        "plastic",
        "xsph",
    ];
    assert_eq!(names, expected);
    let work = summary["mechanical_work_j_per_m"].as_f64().unwrap();
    let sum: f64 = parts.values().map(|v| v.as_f64().unwrap()).sum();
    let residual = summary["mechanical_residual_rel"].as_f64().unwrap();
    assert!(work > 0.0 && ((work - sum) / work - residual).abs() < 1e-9, "work {work}, parts {sum}, {residual}");
    assert!(residual.abs() < 0.02, "the books are off by {residual} of the work");
    let fc = summary["fc_mean_n_per_mm"].as_f64().unwrap();
    let ft = summary["ft_mean_n_per_mm"].as_f64().unwrap();
    assert!(fc.is_finite() && fc > 0.0 && ft.is_finite() && ft > 0.0, "Fc {fc}, Ft {ft}");
    // The steady means of the rake-face probe lie between the ambient and the hottest particle.
    let t_max = summary["max_temperature_k"].as_f64().unwrap();
    for key in ["rake_face_temperature_chip_mean_k", "rake_face_temperature_tool_mean_k"] {
        let t = summary[key].as_f64().unwrap_or_else(|| panic!("{key} is {}", summary[key]));
        assert!((300.0..=t_max).contains(&t), "{key} = {t} K, maximum {t_max} K");
    }
    // Their spread: the standard error is the deviation over the square root of the frame
    // intervals in the steady window (at least one), so never above the deviation.
    for side in ["chip", "tool"] {
        let sd = summary[format!("rake_face_temperature_{side}_sd_k")].as_f64().unwrap();
        let se = summary[format!("rake_face_temperature_{side}_se_k")].as_f64().unwrap();
        assert!(sd.is_finite() && sd > 0.0 && se > 0.0 && se <= sd, "{side}: sd {sd} K, se {se} K");
    }
    let csv = std::fs::read_to_string(out.join("forces.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "time_s,cut_length_mm,fc_n_per_mm,ft_n_per_mm,fc_rake_normal,fc_rake_friction,fc_edge,fc_flank,\
             fc_other,ft_rake_normal,ft_rake_friction,ft_edge,ft_flank,ft_other"
        )
    );
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert!(rows.len() > 10 && rows.iter().all(|r| r.len() == 14 && r.iter().all(|v| v.is_finite())));
    // The split by feature adds up to the totals, row by row and in the steady means.
    for r in &rows {
        let scale = r[2].abs().max(r[3].abs()).max(1e-300);
        assert!((r[4..9].iter().sum::<f64>() - r[2]).abs() < 1e-5 * scale, "Fc split {r:?}");
        assert!((r[9..14].iter().sum::<f64>() - r[3]).abs() < 1e-5 * scale, "Ft split {r:?}");
    }
    for f in ["fc", "ft"] {
        let parts: f64 = ["rake_normal", "rake_friction", "edge", "flank", "other"]
            .iter()
            .map(|k| summary[format!("{f}_{k}_mean_n_per_mm")].as_f64().unwrap())
            .sum();
        let total = summary[format!("{f}_mean_n_per_mm")].as_f64().unwrap();
        assert!((parts - total).abs() < 1e-9 * total.abs(), "{f}: parts {parts}, total {total}");
    }
    // The rake-face statistics are numbers in their ranges.
    let ratio = summary["rake_friction_ratio"].as_f64().unwrap();
    let mu = summary["friction"].as_f64().unwrap();
    assert!(ratio > 0.0 && ratio <= mu * (1.0 + 1e-12), "friction/normal {ratio} at μ = {mu}");
    let slip = summary["rake_slip_fraction"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&slip), "slip fraction {slip}");
    assert!(summary["mean_contact_episode_steps"].as_f64().unwrap() >= 1.0);
    assert!(summary["rake_friction_bound_n_per_mm"].as_f64().unwrap() > 0.0);
    assert!(summary["rake_stick_tangential_speed_m_per_s"].as_f64().unwrap() >= 0.0);
    assert!(summary["sticking_length_mm"].as_f64().unwrap() >= 0.0);
    let rake = std::fs::read_to_string(out.join("rake.csv")).unwrap();
    let mut lines = rake.lines();
    assert_eq!(lines.next(), Some("time_s,s_mm,normal_traction_mpa,shear_traction_mpa,contacts,slip_fraction"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    assert!(!rows.is_empty() && rows.iter().all(|r| r.len() == 6 && r[2] > 0.0 && r[3] >= 0.0));
    // chip.csv has its header, and the chip's keys are in the summary (numbers, or null
    // for a chip too coarse to measure).
    let chip = std::fs::read_to_string(out.join("chip.csv")).unwrap();
    assert!(chip.starts_with(swarf::chip::CSV_HEADER), "{chip}");
    for key in ["chip_thickness_mean_mm", "chip_segmentation_degree", "shear_angle_deg", "serration_frequency_hz"] {
        assert!(summary[key].is_number() || summary[key].is_null(), "{key}: {}", summary[key]);
    }
    assert!(summary["chip_segmented"].is_boolean());
    let back = Case::load(&out.join("case.toml"), &[]).unwrap();
    assert_eq!(back.workpiece.particles_over_height, 6);
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_input_exits_2_naming_the_key() {
    let output = Command::new(swarf_binary())
        .args(["run", "--out", "/nonexistent/never", "--set", "contact.friction=-0.2"])
        .output()
        .expect("the binary runs");
    assert_eq!(output.status.code(), Some(2));
    let err = String::from_utf8_lossy(&output.stderr);
    assert!(err.contains("contact.friction"), "{err}");
}

#[test]
fn a_sweep_with_a_bad_value_exits_2_before_running_anything() {
    let out = std::env::temp_dir().join(format!("swarf-sweep-{}", std::process::id()));
    let output = Command::new(swarf_binary())
        .args(["sweep", "default", "--vary", "contact.friction=0.35,-1", "--out"])
        .arg(&out)
        .output()
        .expect("the binary runs");
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("contact.friction = -1"));
    assert!(!out.join("comparison.csv").exists());
}

#[test]
fn a_bad_friction_law_flow_model_or_parameter_exits_2_naming_the_key() {
    for (sets, expected) in [
        (&["contact.law=sticky"][..], "contact.law"),
        (&["contact.law=coulomb_shear_cap"][..], "contact.shear_factor"),
        (&["contact.law=coulomb_shear_cap", "contact.shear_factor=0"][..], "contact.shear_factor"),
        // Another law's parameter is only reported as not used, but checked like every value.
        (&["contact.temperature_exponent=0"][..], "contact.temperature_exponent"),
        // The flow-stress model: an unknown name, a missing and an out-of-range parameter.
        (&["workpiece.material.model=zerilli"][..], "workpiece.material.model"),
        (&["workpiece.material.model=tanh"][..], "workpiece.material.tanh_a"),
        (
            &[
                "workpiece.material.model=tanh",
                "workpiece.material.tanh_a=1.6",
                "workpiece.material.tanh_b=-0.4",
                "workpiece.material.tanh_c=6",
                "workpiece.material.tanh_d=1",
            ][..],
            "workpiece.material.tanh_b",
        ),
    ] {
        let mut cmd = Command::new(swarf_binary());
        cmd.args(["run", "--out", "/nonexistent/never"]);
        for s in sets {
            cmd.args(["--set", s]);
        }
        let output = cmd.output().expect("the binary runs");
        let err = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{sets:?}: {err}");
        assert!(err.contains(expected), "{sets:?}: {err}");
    }
}
