//! The PNG plots of a run, made from the files in its output directory (so `swarf plot
//! DIR` can redo them for any run, finished or not): the forces against cut length with the
//! steady means, and maps of temperature and plastic strain around the cutting edge (the
//! tool behind it, the chip climbing its rake face) at the last frame.

use std::path::{Path, PathBuf};

use crate::case::Case;
use crate::plot::{Series, lines, particle_map};
use crate::vtk::read_vtu;

/// Makes `forces.png`, `temperature.png` and `plastic_strain.png` in `out`; returns the
/// files written. Errors name the file that could not be read or written.
pub fn plot_run(out: &Path) -> Result<Vec<PathBuf>, String> {
    let read = |name: &str| {
        let p = out.join(name);
        std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))
    };
    let case_file = out.join("case.toml");
    let case = Case::parse(&case_file.display().to_string(), &read("case.toml")?, &[]).map_err(|e| e.to_string())?;
    let mut written = Vec::new();

    // Forces, with the steady means over the steady window when the summary exists.
    let (mut l, mut fc, mut ft) = (Vec::new(), Vec::new(), Vec::new());
    let text = read("forces.csv")?;
    let columns = text.lines().next().map_or(0, |h| h.split(',').count());
    for (k, line) in text.lines().enumerate().skip(1) {
        let v: Vec<f64> = line.split(',').filter_map(|s| s.parse().ok()).collect();
        if v.len() != columns || columns < 4 {
            return Err(format!(
                "{}: row {} is not {columns} numbers, one for each column of the header",
                out.join("forces.csv").display(),
                k + 1
            ));
        }
        l.push(v[1]);
        fc.push(v[2]);
        ft.push(v[3]);
    }
    if !l.is_empty() {
        let mut series = vec![
            Series { label: "cutting force Fc".into(), x: l.clone(), y: fc },
            Series { label: "thrust force Ft".into(), x: l, y: ft },
        ];
        if let Ok(text) = read("summary.json") {
            let s: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| format!("{}: {e}", out.join("summary.json").display()))?;
            let window =
                s["steady_window_mm"].as_array().and_then(|w| Some((w.first()?.as_f64()?, w.get(1)?.as_f64()?)));
            if let Some((a, b)) = window {
                for (key, name) in [("fc_mean_n_per_mm", "Fc"), ("ft_mean_n_per_mm", "Ft")] {
                    if let Some(m) = s[key].as_f64() {
                        series.push(Series {
                            label: format!("steady mean {name} = {m:.1} N/mm"),
                            x: vec![a, b],
                            y: vec![m, m],
                        });
                    }
                }
            }
        }
        let path = out.join("forces.png");
        let title = format!(
            "Forces on the tool, {} model, μ = {}, Δx = {:.2} µm",
            model_name(&case),
            case.contact.friction,
            case.dx() * 1e6
        );
        lines(&path, &title, "cut length [mm]", "force per unit width [N/mm]", &series)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
    }

    // The last frame of the series, cropped around the cutting edge.
    let pvd = read("cut.pvd")?;
    let Some(last) = pvd.rsplit("file=\"").next().and_then(|s| s.split('"').next()).filter(|_| pvd.contains("file=\""))
    else {
        return Ok(written);
    };
    let frame = out.join(last);
    let text = std::fs::read_to_string(&frame).map_err(|e| format!("{}: {e}", frame.display()))?;
    let (x, fields) = read_vtu(&text).map_err(|e| format!("{}: {e}", frame.display()))?;
    let field = |name: &str| fields.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_slice());
    let (Some(body), Some(temp)) = (field("body"), field("temperature")) else {
        return Err(format!("{}: no body or temperature field", frame.display()));
    };
    // The tool's tip: its lowest particle.
    let tip = x
        .iter()
        .zip(body)
        .filter(|(_, b)| **b == 1.0)
        .map(|(p, _)| *p)
        .fold([0.0, f64::INFINITY], |a, p| if p[1] < a[1] { p } else { a });
    let tu = case.workpiece.uncut_chip_thickness;
    let inside = |p: &[f64; 2]| {
        p[0] > tip[0] - 3.0 * tu && p[0] < tip[0] + 3.5 * tu && p[1] > tip[1] - 1.5 * tu && p[1] < tip[1] + 4.0 * tu
    };
    let keep: Vec<usize> = (0..x.len()).filter(|&i| inside(&x[i])).collect();
    let xs: Vec<[f64; 2]> = keep.iter().map(|&i| [x[i][0] * 1e3, x[i][1] * 1e3]).collect();
    let dx_mm = case.dx() * 1e3;
    let time = pvd
        .rsplit("timestep=\"")
        .next()
        .and_then(|s| s.split('"').next())
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(f64::NAN);
    let cut = time * case.tool.speed * 1e3;
    let t: Vec<f64> = keep.iter().map(|&i| temp[i]).collect();
    let path = out.join("temperature.png");
    let title = format!("Temperature at {cut:.3} mm of cut [K] (x, y in mm), {} model", model_name(&case));
    particle_map(&path, &title, &xs, &t, dx_mm, "K").map_err(|e| format!("{}: {e}", path.display()))?;
    written.push(path);
    if let Some(eps) = field("plastic_strain") {
        let e: Vec<f64> = keep.iter().map(|&i| eps[i]).collect();
        let path = out.join("plastic_strain.png");
        let title = format!("Equivalent plastic strain at {cut:.3} mm of cut (x, y in mm)");
        particle_map(&path, &title, &xs, &e, dx_mm, "–").map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

fn model_name(case: &Case) -> &'static str {
    case.thermal.model.name()
}
