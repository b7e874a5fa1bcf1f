//! The chip of a cut: which particles are chip (one definition for every measure that
//! needs it), where it is rooted, its morphology at a frame (`chip.csv`) and over the
//! steady window (`summary.json`), through `swarf-chip`.

use nalgebra::Vector2;
use swarf_chip::Station;

use crate::Solid;
use crate::case::Case;

/// A chip particle: a workpiece particle above the uncut surface, y > H + Δx/2.
pub fn is_chip(case: &Case, x: Vector2<f64>) -> bool {
    x.y > case.workpiece.height + 0.5 * case.dx()
}

/// The stations along the chip at the solver's current time: the chip particles, rooted
/// at the lowest row of them (y ≤ H + 1.5 Δx, where the chip leaves the workpiece).
pub fn stations(case: &Case, solid: &Solid) -> Vec<Station> {
    let dx = case.dx();
    let (mut x, mut eps, mut root) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..solid.p.len() {
        let p = solid.p.x[i];
        if is_chip(case, p) {
            if p.y <= case.workpiece.height + 1.5 * dx {
                root.push(x.len());
            }
            x.push(p);
            eps.push(solid.p.eps_p[i]);
        }
    }
    if root.is_empty() {
        return Vec::new();
    }
    swarf_chip::stations(&x, &eps, &root, dx)
}

/// The header of `chip.csv`.
pub const CSV_HEADER: &str =
    "time_s,cut_length_mm,s_mm,mid_x_mm,mid_y_mm,thickness_mm,outer_x_mm,outer_y_mm,plastic_strain\n";

/// The rows of `chip.csv` of one frame: one per station.
pub fn csv_rows(time: f64, cut_mm: f64, stations: &[Station]) -> String {
    let mut out = String::new();
    for s in stations {
        out += &format!(
            "{time:.6e},{cut_mm:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}\n",
            s.s * 1e3,
            s.mid.x * 1e3,
            s.mid.y * 1e3,
            s.thickness * 1e3,
            s.outer.x * 1e3,
            s.outer.y * 1e3,
            s.strain
        );
    }
    out
}

/// The chip's morphology over the steady window, each measure the mean over the frames of
/// the window (NaN where no frame has it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Morphology {
    /// Mean thickness normal to the mid-line \[m\].
    pub thickness_mean: f64,
    /// Largest thickness \[m\].
    pub thickness_max: f64,
    /// Smallest thickness \[m\].
    pub thickness_min: f64,
    /// Schulz's degree of segmentation G_s [–].
    pub segmentation_degree: f64,
    /// Teeth per frame.
    pub teeth: f64,
    /// Mean tooth spacing along the chip \[m\].
    pub segment_pitch: f64,
    /// Curl radius of the mid-line \[m\].
    pub curl_radius: f64,
    /// Mean spacing of the peaks of plastic strain along the chip \[m\].
    pub shear_band_spacing: f64,
    /// Frames measured.
    pub frames: usize,
}

/// The measures of one frame's stations, leaving out one mean thickness at the root (the
/// primary shear zone, where the chip is still forming) and one at the free end (where
/// it thins to its first particles).
fn frame_measures(stations: &[Station], dx: f64) -> Option<[f64; 8]> {
    if stations.len() < 3 {
        return None;
    }
    let h0 = stations.iter().map(|s| s.thickness).sum::<f64>() / stations.len() as f64;
    let end = stations[stations.len() - 1].s;
    let body: Vec<Station> = stations.iter().copied().filter(|s| s.s >= h0 && s.s <= end - h0).collect();
    if body.len() < 3 {
        return None;
    }
    let h: Vec<f64> = body.iter().map(|s| s.thickness).collect();
    let mean = h.iter().sum::<f64>() / h.len() as f64;
    let (lo, hi) = h.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    let seg = swarf_chip::segmentation(&body, dx);
    let mids: Vec<Vector2<f64>> = body.iter().map(|s| s.mid).collect();
    let curl = swarf_chip::curl_radius(&mids, 0.5 * dx).unwrap_or(f64::NAN);
    // A shear band: a peak of the strain profile that stands a fifth of the mean strain
    // above its surroundings.
    let strain: Vec<f64> = body.iter().map(|s| s.strain).collect();
    let mean_strain = strain.iter().sum::<f64>() / strain.len() as f64;
    let bands = swarf_chip::peaks(&strain, 0.2 * mean_strain);
    let band_spacing = if bands.len() >= 2 {
        (body[bands[bands.len() - 1]].s - body[bands[0]].s) / (bands.len() - 1) as f64
    } else {
        f64::NAN
    };
    Some([mean, hi, lo, seg.degree, seg.teeth as f64, seg.pitch.unwrap_or(f64::NAN), curl, band_spacing])
}

/// The morphology over the frames of `chip_csv` (the text of `chip.csv`) at or after
/// `steady_from` \[s\]; `None` when no frame of the window has a chip.
pub fn summarise(chip_csv: &str, steady_from: f64, dx: f64) -> Option<Morphology> {
    let mut frames: Vec<(f64, Vec<Station>)> = Vec::new();
    for line in chip_csv.lines().skip(1) {
        let v: Vec<f64> = line.split(',').filter_map(|c| c.parse().ok()).collect();
        if v.len() != 9 || v[0] < steady_from {
            continue;
        }
        let st = Station {
            s: v[2] * 1e-3,
            mid: Vector2::new(v[3], v[4]) * 1e-3,
            normal: Vector2::zeros(),
            thickness: v[5] * 1e-3,
            outer: Vector2::new(v[6], v[7]) * 1e-3,
            strain: v[8],
        };
        match frames.last_mut() {
            Some((t, list)) if *t == v[0] => list.push(st),
            _ => frames.push((v[0], vec![st])),
        }
    }
    let measured: Vec<[f64; 8]> = frames.iter().filter_map(|(_, s)| frame_measures(s, dx)).collect();
    if measured.is_empty() {
        return None;
    }
    let mean = |k: usize| {
        let v: Vec<f64> = measured.iter().map(|m| m[k]).filter(|x| x.is_finite()).collect();
        if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 }
    };
    Some(Morphology {
        thickness_mean: mean(0),
        thickness_max: mean(1),
        thickness_min: mean(2),
        segmentation_degree: mean(3),
        teeth: mean(4),
        segment_pitch: mean(5),
        curl_radius: mean(6),
        shear_band_spacing: mean(7),
        frames: measured.len(),
    })
}

/// The dominant frequency of F_c over the steady window of `forces_csv` (the text of
/// `forces.csv`: time in its first column, F_c in its third) \[Hz\]; NaN when it has too
/// few samples.
pub fn serration_frequency(forces_csv: &str, steady_from: f64) -> f64 {
    let (mut t, mut fc) = (Vec::new(), Vec::new());
    for line in forces_csv.lines().skip(1) {
        let v: Vec<f64> = line.split(',').take(3).filter_map(|c| c.parse().ok()).collect();
        if v.len() == 3 && v[0] >= steady_from {
            t.push(v[0]);
            fc.push(v[2]);
        }
    }
    if t.len() < 8 {
        return f64::NAN;
    }
    let dt = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    swarf_chip::dominant_frequency(&fc, dt).unwrap_or(f64::NAN)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_csv_reads_back_into_the_same_morphology() {
        // A straight strip along +y of 6 × 40 particles, written as two frames.
        let dx = 10e-6;
        let mut x = Vec::new();
        let mut root = Vec::new();
        for k in 0..40 {
            for j in 0..6 {
                if k == 0 {
                    root.push(x.len());
                }
                x.push(Vector2::new(-(j as f64) * dx, k as f64 * dx));
            }
        }
        let st = swarf_chip::stations(&x, &vec![0.1; x.len()], &root, dx);
        let text = format!("{CSV_HEADER}{}{}", csv_rows(1e-6, 0.1, &st), csv_rows(2e-6, 0.2, &st));
        let m = summarise(&text, 0.0, dx).unwrap();
        assert_eq!(m.frames, 2);
        assert!((m.thickness_mean - 6.0 * dx).abs() < 1e-9 && (m.thickness_min - 6.0 * dx).abs() < 1e-9);
        assert_eq!(m.segmentation_degree, 0.0);
        assert!(m.segment_pitch.is_nan() && m.curl_radius.is_nan() && m.shear_band_spacing.is_nan());
        // Only the frames of the window count.
        assert_eq!(summarise(&text, 1.5e-6, dx).unwrap().frames, 1);
        assert!(summarise(&text, 3e-6, dx).is_none());
    }

    #[test]
    fn the_serration_frequency_of_a_force_record() {
        let mut text = String::from("time_s,cut_length_mm,fc,ft\n");
        for k in 0..400 {
            let t = k as f64 * 1e-8;
            text += &format!("{t},{},{},0\n", t * 5.0, 200.0 + 10.0 * (2.0 * std::f64::consts::PI * 2e6 * t).sin());
        }
        let f = serration_frequency(&text, 0.0);
        assert!((f / 2e6 - 1.0).abs() < 0.01, "{f}");
        assert!(serration_frequency(&text, 1.0).is_nan());
    }
}
