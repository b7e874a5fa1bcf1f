//! Orthogonal cutting: a case turned into a solver run, with its outputs (forces.csv,
//! case.toml, summary.json, a ParaView series) written as the run goes.

use std::io::{Seek as _, Write as _};
use std::path::{Path, PathBuf};

use nalgebra::Vector2;
use swarf_material::Elastic;
use swarf_material::presets::Material;
use swarf_thermal::ThermalModel;

use crate::case::Case;
use crate::particles::{Particles, flags};
use crate::solid::{Solid, SolidParams, StepError};
use crate::thermal::{RigidBody, ThermalSetup};
use crate::tool::{CONTACT_SLIPPING, ContactStep, Feature, ToolContact, ToolGeometry};
use crate::vtk::{Field, VtuSeries, write_atomic};

/// The numbers a run reports.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct Summary {
    /// Mean cutting force over the steady window [N/mm].
    pub fc_mean_n_per_mm: f64,
    /// Mean thrust force over the steady window [N/mm].
    pub ft_mean_n_per_mm: f64,
    /// The standard error of `fc_mean_n_per_mm` from the run itself: the spread of the
    /// means of ten equal batches of forces.csv's samples in the steady window over √10
    /// (null with fewer than twenty samples) [N/mm].
    pub fc_mean_se_n_per_mm: f64,
    /// The same for `ft_mean_n_per_mm` [N/mm].
    pub ft_mean_se_n_per_mm: f64,
    /// The change of F_c over the steady window along the straight line fitted to the ten
    /// batch means (null with fewer than twenty samples) [N/mm]: beyond about three of its
    /// standard errors the window is not steady.
    pub fc_drift_n_per_mm: f64,
    /// The standard error of `fc_drift_n_per_mm`, from the batch means' residuals about
    /// the line [N/mm].
    pub fc_drift_se_n_per_mm: f64,
    /// The same for F_t [N/mm].
    pub ft_drift_n_per_mm: f64,
    /// The standard error of `ft_drift_n_per_mm` [N/mm].
    pub ft_drift_se_n_per_mm: f64,
    /// The steady means of the split by feature, keyed `fc_rake_normal_mean_n_per_mm` …
    /// `ft_other_mean_n_per_mm` [N/mm]: they sum to the totals.
    #[serde(flatten)]
    pub force_split_mean_n_per_mm: std::collections::BTreeMap<String, f64>,
    /// Σ|f_t| / Σ|f_N| over the rake contacts of the steady window [–].
    pub rake_friction_ratio: f64,
    /// The fraction of rake contacts slipping over the steady window [–].
    pub rake_slip_fraction: f64,
    /// The mean length of the contact episodes that ended in the steady window \[steps\].
    pub mean_contact_episode_steps: f64,
    /// The mean slip speed the law saw at the rake contacts it held sticking [m/s].
    pub rake_stick_tangential_speed_m_per_s: f64,
    /// Steady mean of Σ min(μ|f_N|, k w) over the rake contacts, k = σ_y/√3 at each
    /// particle's state and w = sqrt(m/ρ) [N/mm].
    pub rake_friction_bound_n_per_mm: f64,
    /// From the edge, how far along the rake face the contacts stick (at least half of
    /// them in every bin of Δx) over the steady window \[mm\].
    pub sticking_length_mm: f64,
    /// The steady window [mm of cut].
    pub steady_window_mm: [f64; 2],
    /// Mean temperature of the workpiece particles in the rake-face probe (along the rake
    /// face from the edge over t_u, up to 2 Δx from the face) at the end \[K\].
    pub rake_face_temperature_chip_k: f64,
    /// The same for the tool particles on the other side of the face \[K\].
    pub rake_face_temperature_tool_k: f64,
    /// The chip side of the rake-face probe averaged over the force samples in the steady
    /// window (a sample with no particle in the probe left out) \[K\].
    pub rake_face_temperature_chip_mean_k: f64,
    /// The tool side of the probe averaged the same way \[K\].
    pub rake_face_temperature_tool_mean_k: f64,
    /// The standard deviation of the chip side's samples about that mean \[K\].
    pub rake_face_temperature_chip_sd_k: f64,
    /// The same for the tool side \[K\].
    pub rake_face_temperature_tool_sd_k: f64,
    /// The standard error of the chip side's mean, sd / sqrt(n), with n the number of
    /// frame intervals in the steady window (samples a frame apart taken as independent;
    /// the force samples between them are not) \[K\].
    pub rake_face_temperature_chip_se_k: f64,
    /// The same for the tool side \[K\].
    pub rake_face_temperature_tool_se_k: f64,
    /// Chip thickness at the end: the largest distance from the rake face of a chip particle
    /// between t_u and 3 t_u up the face, plus Δx/2 \[mm\].
    pub chip_thickness_mm: f64,
    /// Tool–chip contact length at the end: the farthest workpiece particle in contact
    /// with the rake face, measured along it from the edge \[mm\].
    pub contact_length_mm: f64,
    /// Height of the chip at the end: the highest workpiece particle above the rake face's
    /// lower end, measured along the face \[mm\]. A chip that curls away from the face has
    /// contact_length_mm well below this.
    pub chip_height_mm: f64,
    /// The chip's thickness normal to its mid-line, mean over its stations beyond one
    /// thickness from the root, mean over the frames of the steady window (`chip.csv`;
    /// null without a chip) \[mm\].
    pub chip_thickness_mean_mm: f64,
    /// The largest station thickness, as the mean \[mm\].
    pub chip_thickness_max_mm: f64,
    /// The smallest station thickness, as the mean \[mm\].
    pub chip_thickness_min_mm: f64,
    /// Schulz's degree of segmentation G_s = (h_max − h_min)/h_max over the teeth (0 with
    /// fewer than two), mean over the steady frames [–].
    pub chip_segmentation_degree: f64,
    /// Teeth per frame (thickness peaks of at least 2 Δx), mean over the steady frames.
    pub chip_teeth: f64,
    /// G_s ≥ 0.1 over at least three teeth, on the steady frames' means.
    pub chip_segmented: bool,
    /// Mean tooth spacing along the chip \[mm\]; null without two teeth.
    pub chip_segment_pitch_mm: f64,
    /// Radius of the circle through the mid-line (Kåsa's fit) \[mm\]; null for a straight
    /// chip.
    pub chip_curl_radius_mm: f64,
    /// Mean spacing of the peaks of plastic strain along the chip \[mm\]; null without two.
    pub chip_shear_band_spacing_mm: f64,
    /// The shear angle of the chip's compression, tan φ = r cos γ / (1 − r sin γ) with
    /// r = t_u / `chip_thickness_mean_mm` \[°\].
    pub shear_angle_deg: f64,
    /// `chip_thickness_mean_mm` over the uncut chip thickness t_u [–].
    pub chip_compression_ratio: f64,
    /// The dominant frequency of F_c over the steady window (`forces.csv`) \[Hz\].
    pub serration_frequency_hz: f64,
    /// The share of the chip's particles (workpiece particles above the uncut surface,
    /// y > H + Δx/2) whose Laplacian is FMFS, mean over the force samples of the steady
    /// window [–]; null without chip particles. Zero under the reference model.
    pub fmfs_share_chip: Option<f64>,
    /// The share of all workpiece particles under FMFS, as `fmfs_share_chip` [–].
    pub fmfs_share_workpiece: Option<f64>,
    /// Largest temperature \[K\].
    pub max_temperature_k: f64,
    /// Largest plastic strain [–].
    pub max_plastic_strain: f64,
    /// Energy audit imbalance over the heat generated [–].
    pub energy_imbalance_rel: f64,
    /// Deepest penetration of a workpiece particle into the tool over Δx [–].
    pub max_tool_penetration_over_dx: f64,
    /// Workpiece particles.
    pub particles: usize,
    /// Steps taken.
    pub steps: u64,
    /// Wall time \[s\].
    pub wall_seconds: f64,
    /// Particle-steps per second.
    pub particle_steps_per_second: f64,
    /// Rayon threads.
    pub threads: usize,
    /// "reference" or "enhanced".
    pub thermal_model: String,
    /// The friction coefficient `contact.friction` (μ, μ₀ or a of the law).
    pub friction: f64,
    /// The friction law `contact.law`.
    pub friction_law: String,
    /// The flow-stress model `workpiece.material.model`.
    pub flow_stress_model: String,
    /// Heat generated (plastic, frictional) and lost (surface, Dirichlet) [J/m].
    pub heat_j_per_m: [f64; 4],
    /// The tool's work ∫ F · v_tool dt [J/m].
    pub mechanical_work_j_per_m: f64,
    /// Where the tool's work went [J/m]: kinetic, elastic, plastic, friction,
    /// artificial_viscosity, artificial_stress, xsph, contact_spring (see `docs/model.md`).
    pub mechanical_parts_j_per_m: std::collections::BTreeMap<String, f64>,
    /// Of contact_spring, what the penalty springs still hold at the end [J/m].
    pub contact_spring_stored_j_per_m: f64,
    /// Of artificial_stress, what the hourglass stiffness took [J/m].
    pub hourglass_j_per_m: f64,
    /// (work − Σ parts) / work: the books [–].
    pub mechanical_residual_rel: f64,
    /// Energy the numerics made (artificial stress and hourglass stiffness, XSPH, the
    /// springs net of what they hold) over the work [–].
    pub mechanical_nonphysical_rel: f64,
    /// Set when the run stopped early.
    pub stopped: Option<String>,
}

/// a += b, entry by entry.
/// The top-level keys of `summary.json`.
pub fn summary_keys() -> Vec<String> {
    let mut s = Summary::default();
    for k in &FORCE_COLUMNS[2..] {
        s.force_split_mean_n_per_mm.insert(format!("{k}_mean_n_per_mm"), 0.0);
    }
    match serde_json::to_value(&s) {
        Ok(serde_json::Value::Object(m)) => m.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

/// The keys of `summary.json` that hold one number: the quantities a measurement can be
/// compared with (`swarf fit`).
pub fn numeric_summary_keys() -> Vec<String> {
    let mut s = Summary { fmfs_share_chip: Some(0.0), fmfs_share_workpiece: Some(0.0), ..Summary::default() };
    for k in &FORCE_COLUMNS[2..] {
        s.force_split_mean_n_per_mm.insert(format!("{k}_mean_n_per_mm"), 0.0);
    }
    match serde_json::to_value(&s) {
        Ok(serde_json::Value::Object(m)) => m.into_iter().filter(|(_, v)| v.is_number()).map(|(k, _)| k).collect(),
        _ => Vec::new(),
    }
}

fn add<const N: usize>(a: &mut [f64; N], b: &[f64; N]) {
    for (x, y) in a.iter_mut().zip(b) {
        *x += y;
    }
}

/// The material of the case's workpiece.
pub fn material(case: &Case) -> Material {
    let m = &case.workpiece.material;
    Material {
        name: "workpiece",
        elastic: Elastic { young: m.young, poisson: m.poisson, density: m.density },
        flow: m.flow(),
        conductivity: m.conductivity,
        specific_heat: m.specific_heat,
        taylor_quinney: m.taylor_quinney,
    }
}

/// The solver, the tool contact, and the tool's particles for `case`. The tool moves in +x
/// at the cutting speed; the workpiece stays; its bottom row and right column are clamped.
pub fn build(case: &Case) -> (Solid, ToolContact) {
    build_with(case, crate::thermal::CONDUCTION_EVERY)
}

/// As [`build`], with conduction evaluated every `conduction_every` steps (the
/// verification of the conduction interval compares against 1).
pub fn build_with(case: &Case, conduction_every: u32) -> (Solid, ToolContact) {
    let w = &case.workpiece;
    let dx = case.dx();
    let ambient = case.thermal.ambient;
    let mat = material(case);
    let mut p = Particles::default();
    let nx = (w.length / dx).round() as usize + 1;
    p.add_lattice(Vector2::zeros(), [nx, w.particles_over_height], dx, w.material.density, ambient, |_| true);
    let right = (nx - 1) as f64 * dx;
    for i in 0..p.len() {
        if p.x[i].y < 0.5 * dx || p.x[i].x > right - 0.5 * dx {
            p.flags[i] |= flags::CLAMPED;
        }
    }
    let t = &case.tool;
    let geometry = ToolGeometry {
        rake: t.rake_angle_deg.to_radians(),
        clearance: t.clearance_angle_deg.to_radians(),
        edge_radius: t.edge_radius,
        size: t.size,
        edge: Vector2::new(0.0, w.height - w.uncut_chip_thickness),
    };
    // The rake face just clear of the left face, half a spacing away at the edge height.
    let shift = -0.5 * dx - geometry.rake_tangent().x;
    let geometry = ToolGeometry { edge: geometry.edge + Vector2::new(shift, 0.0), ..geometry };
    let velocity = Vector2::new(t.speed, 0.0);
    let contact =
        ToolContact::new(geometry, velocity, 0.1, case.contact.law(&w.material), case.contact.heat_fraction, mat.flow);
    let tool_x = geometry.sample(dx, Vector2::zeros());
    let top = tool_x.iter().map(|x| x.y).fold(f64::NEG_INFINITY, f64::max);
    let back = tool_x.iter().map(|x| x.x).fold(f64::INFINITY, f64::min);
    let tool = RigidBody {
        held: tool_x.iter().map(|x| x.y > top - 0.5 * dx || x.x < back + 0.5 * dx).collect(),
        temp: vec![ambient; tool_x.len()],
        x0: tool_x,
        velocity,
        density: t.density,
        conductivity: t.conductivity,
        specific_heat: t.specific_heat,
    };
    let mut params = SolidParams::standard(dx);
    params.speed_ref = t.speed;
    // The watchdog's box: the workpiece with a margin, and room above and behind the tool
    // for a chip as long as the cut (its thickness is at least t_u, so it is no longer).
    let margin = 2.0 * w.height;
    let reach = t.size.max(case.cut.distance);
    params.domain_min = Vector2::new(-margin - reach, -margin);
    params.domain_max = Vector2::new(w.length + margin, w.height + margin + reach);
    let model = case.thermal.model;
    // The case's own constants for the open surfaces (present whenever the model uses
    // them, `Case::check`).
    let surfaces = match (case.thermal.model, case.thermal.convection, case.thermal.emissivity) {
        (ThermalModel::Enhanced, Some(h), Some(e)) => ThermalSetup::open_surfaces(h, e, ambient),
        _ => Vec::new(),
    };
    let setup = ThermalSetup { conduction_every, ..ThermalSetup::new(model, ambient, surfaces) };
    let solid = Solid::new(p, mat, params).with_thermal_and_tool(setup, Some(tool));
    (solid, contact)
}

/// How a run ended badly.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// An output could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A folder to resume lacks a file a resume needs (its case, its checkpoint).
    #[error("cannot read {}: {source} (is {} the folder of a run that has not finished?)", .path.display(), .dir.display())]
    NotResumable {
        /// The folder.
        dir: PathBuf,
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The solver stopped.
    #[error("{0}")]
    Solver(StepError, Box<Summary>),
    /// The case of a run to resume is not valid.
    #[error("{0}")]
    Case(crate::case::CaseError),
    /// The checkpoint of a run to resume cannot be used.
    #[error("{0}")]
    Checkpoint(crate::checkpoint::CheckpointError),
    /// Another process runs in the folder (it holds the folder's lock).
    #[error("{} is in use by another swarf run or resume (it holds {}); wait for it to end, or stop it", .0.display(), .0.join(crate::lock::RUN).display())]
    Busy(PathBuf),
    /// Asked to stop ([`RunOptions::interrupt`]): the checkpoint of this point is written.
    #[error("interrupted at step {step}, t = {time:.6e} s; its checkpoint is written")]
    Interrupted {
        /// The last step taken.
        step: u64,
        /// The simulated time \[s\].
        time: f64,
    },
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io { path: path.to_path_buf(), source }
}

/// Writes one ParaView frame of workpiece (body 0) and tool (body 1) particles.
fn frame(series: &mut VtuSeries, solid: &Solid, contact: &ToolContact) -> std::io::Result<PathBuf> {
    let p = &solid.p;
    let th = solid.thermal.as_ref().expect("cutting runs are thermal");
    let tool = th.tool.as_ref().expect("cutting runs have a tool");
    let shift = contact.displacement(solid.time);
    let mut x: Vec<[f64; 2]> = p.x.iter().map(|v| [v.x, v.y]).collect();
    x.extend(tool.x0.iter().map(|v| [v.x + shift.x, v.y + shift.y]));
    let nt = tool.x0.len();
    let mut temp = p.temp.clone();
    temp.extend_from_slice(&tool.temp);
    let ext = |v: Vec<f64>| -> Vec<f64> { v.into_iter().chain(std::iter::repeat_n(0.0, nt)).collect() };
    let eps = ext(p.eps_p.clone());
    let vm = ext(p.s.iter().map(|s| s.von_mises()).collect());
    let mut vel: Vec<[f64; 2]> = p.v.iter().map(|v| [v.x, v.y]).collect();
    vel.extend(std::iter::repeat_n([contact.velocity.x, contact.velocity.y], nt));
    let mut surface: Vec<i32> = th.surface().iter().map(|&s| s as i32).collect();
    surface.resize(x.len(), 0);
    let operator: Vec<i32> = (0..x.len()).map(|i| i32::from(th.uses_fmfs(i))).collect();
    let body: Vec<i32> = (0..x.len()).map(|i| (i >= p.len()) as i32).collect();
    series.write(
        solid.time,
        &x,
        &[
            Field::Scalar("temperature", &temp),
            Field::Scalar("plastic_strain", &eps),
            Field::Scalar("von_mises", &vm),
            Field::Vector("velocity", &vel),
            Field::Int("surface", &surface),
            Field::Int("laplacian_operator", &operator),
            Field::Int("body", &body),
        ],
    )
}

/// The rake-face probe of `cases/` and the chip's shape, at the solver's current time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Probe {
    /// Mean temperature of the chip particles in the probe \[K\].
    pub chip_temperature: f64,
    /// Mean temperature of the tool particles in the probe \[K\].
    pub tool_temperature: f64,
    /// Chip thickness \[m\].
    pub chip_thickness: f64,
    /// Contact length along the rake face \[m\].
    pub contact_length: f64,
    /// Chip height along the rake face \[m\].
    pub chip_height: f64,
}

/// The rake-face probe of `cases/`, the chip thickness, the contact length and the chip
/// height at the solver's current time.
pub fn rake_face_probe(case: &Case, solid: &Solid, contact: &ToolContact) -> Probe {
    let dx = case.dx();
    let tu = case.workpiece.uncut_chip_thickness;
    let g = &contact.geometry;
    let origin = g.rake_tangent() + contact.displacement(solid.time);
    let (d_r, n_r) = (g.rake_direction(), g.rake_normal());
    let coords = |p: Vector2<f64>| ((p - origin).dot(&d_r), (p - origin).dot(&n_r));
    let mean = |v: &[f64]| if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
    let mut chip = Vec::new();
    let mut thickness: f64 = 0.0;
    let (mut contact_length, mut chip_height): (f64, f64) = (0.0, 0.0);
    for i in 0..solid.p.len() {
        let (s, d) = coords(solid.p.x[i]);
        if d > 0.0 && d <= 3.0 * tu {
            chip_height = chip_height.max(s);
        }
        // Particles in contact sit on the face or a little inside it.
        if d > -dx && d <= dx && solid.p.f_ext[i] != Vector2::zeros() {
            contact_length = contact_length.max(s);
        }
        if (0.0..=tu).contains(&s) && d > 0.0 && d <= 2.0 * dx {
            chip.push(solid.p.temp[i]);
        }
        if (tu..=3.0 * tu).contains(&s) && d > 0.0 && crate::chip::is_chip(case, solid.p.x[i]) {
            thickness = thickness.max(d + 0.5 * dx);
        }
    }
    let mut tool = Vec::new();
    if let Some(t) = solid.thermal.as_ref().and_then(|th| th.tool.as_ref()) {
        for k in 0..t.x0.len() {
            let (s, d) = coords(t.position(k, solid.time));
            if (0.0..=tu).contains(&s) && d < 0.0 && d >= -2.0 * dx {
                tool.push(t.temp[k]);
            }
        }
    }
    Probe {
        chip_temperature: mean(&chip),
        tool_temperature: mean(&tool),
        chip_thickness: thickness,
        contact_length,
        chip_height,
    }
}

/// The shares of the chip's particles and of all workpiece particles whose Laplacian is
/// FMFS at the last conduction evaluation: [chip, workpiece], NaN where a set is empty. The
/// chip: [`crate::chip::is_chip`].
pub fn fmfs_shares(case: &Case, solid: &Solid) -> [f64; 2] {
    let Some(th) = solid.thermal.as_ref() else { return [f64::NAN; 2] };
    let (mut chip, mut chip_fmfs, mut fmfs) = (0usize, 0usize, 0usize);
    for i in 0..solid.p.len() {
        let used = th.uses_fmfs(i);
        fmfs += usize::from(used);
        if crate::chip::is_chip(case, solid.p.x[i]) {
            chip += 1;
            chip_fmfs += usize::from(used);
        }
    }
    let share = |k: usize, n: usize| if n == 0 { f64::NAN } else { k as f64 / n as f64 };
    [share(chip_fmfs, chip), share(fmfs, solid.p.len())]
}

/// The means of F_c and F_t over ten batches of equal count of forces.csv's samples at or
/// after `steady_from` \[s\] (the first ones one sample longer where it does not divide)
/// [N/mm]; `None` with fewer than twenty samples. Batches of a tenth of the window are
/// longer than the force's correlation time in the cuts of `cases/`, so that their means
/// are close to independent.
pub fn batch_means(forces_csv: &str, steady_from: f64) -> Option<[[f64; BATCHES]; 2]> {
    let rows: Vec<[f64; 2]> = forces_csv
        .lines()
        .skip(1)
        .filter_map(|l| {
            let v: Vec<f64> = l.split(',').take(4).filter_map(|c| c.parse().ok()).collect();
            (v.len() == 4 && v[0] >= steady_from).then(|| [v[2], v[3]])
        })
        .collect();
    let n = rows.len();
    (n >= 2 * BATCHES).then(|| {
        [0, 1].map(|k| {
            std::array::from_fn(|b| {
                let (lo, hi) = (b * n / BATCHES, (b + 1) * n / BATCHES);
                rows[lo..hi].iter().map(|r| r[k]).sum::<f64>() / (hi - lo) as f64
            })
        })
    })
}

/// The batches of [`batch_means`].
pub const BATCHES: usize = 10;

/// The standard errors of the steady means of F_c and F_t from their [`batch_means`]:
/// the sample standard deviation of the batch means over √10 [N/mm]; NaN without batches.
pub fn batch_standard_errors(means: Option<&[[f64; BATCHES]; 2]>) -> [f64; 2] {
    let Some(means) = means else { return [f64::NAN; 2] };
    means.map(|means| {
        let m = means.iter().sum::<f64>() / BATCHES as f64;
        let var = means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (BATCHES - 1) as f64;
        (var / BATCHES as f64).sqrt()
    })
}

/// The drift of F_c and F_t over the steady window: their [`batch_means`] fitted by a
/// straight line in the batch index, least squares; per force, its change over the window
/// (ten times its slope per batch) and the standard error of that change from the
/// residuals about the line (eight degrees of freedom) [N/mm]; NaN without batches. A
/// window whose drift exceeds about three of its standard errors is not steady.
pub fn steady_drift(means: Option<&[[f64; BATCHES]; 2]>) -> [[f64; 2]; 2] {
    let Some(means) = means else { return [[f64::NAN; 2]; 2] };
    means.map(|means| {
        let kc = |b: usize| b as f64 - 0.5 * (BATCHES - 1) as f64;
        let sxx: f64 = (0..BATCHES).map(|b| kc(b).powi(2)).sum();
        let m = means.iter().sum::<f64>() / BATCHES as f64;
        let slope = (0..BATCHES).map(|b| kc(b) * (means[b] - m)).sum::<f64>() / sxx;
        let res: f64 = (0..BATCHES).map(|b| (means[b] - m - slope * kc(b)).powi(2)).sum();
        let slope_se = (res / (BATCHES - 2) as f64 / sxx).sqrt();
        [BATCHES as f64 * slope, BATCHES as f64 * slope_se]
    })
}

/// How a run is driven, beyond its case.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Write a checkpoint after this many seconds of wall time since the last one;
    /// `None`: never.
    pub checkpoint_every: Option<f64>,
    /// The time step times this factor: 1 for every real run; above 1 only to see the
    /// stability watchdog at work (tests, demonstrations).
    pub time_step_factor: f64,
    /// When this flag is set (by a signal handler: SIGTERM), the run writes a checkpoint
    /// at its next force sample and stops with [`RunError::Interrupted`].
    pub interrupt: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl Default for RunOptions {
    /// A checkpoint every ten minutes.
    fn default() -> Self {
        Self { checkpoint_every: Some(600.0), time_step_factor: 1.0, interrupt: None }
    }
}

/// The checkpoint file of a run in `out`.
pub fn checkpoint_path(out: &Path) -> PathBuf {
    out.join("checkpoint.bin")
}

/// The columns of forces.csv after time and cut length, in N/mm: the totals, then the
/// split by feature (cutting force, then thrust).
pub const FORCE_COLUMNS: [&str; 12] = [
    "fc_n_per_mm",
    "ft_n_per_mm",
    "fc_rake_normal",
    "fc_rake_friction",
    "fc_edge",
    "fc_flank",
    "fc_other",
    "ft_rake_normal",
    "ft_rake_friction",
    "ft_edge",
    "ft_flank",
    "ft_other",
];

/// The forces of one step in the order of [`FORCE_COLUMNS`] [N/mm]: F_c = −F_x and
/// F_t = F_y of the force F of the workpiece on the tool.
fn force_row(contact: &ToolContact) -> [f64; 12] {
    let c = &contact.last;
    let parts = [c.rake_normal, c.rake_friction, c.edge, c.flank, c.other];
    let mut row = [0.0; 12];
    row[0] = -contact.force.x * 1e-3;
    row[1] = contact.force.y * 1e-3;
    for (k, f) in parts.iter().enumerate() {
        row[2 + k] = -f.x * 1e-3;
        row[7 + k] = f.y * 1e-3;
    }
    row
}

/// The contact statistics of one step, summed over the steady window: rake contacts,
/// slipping ones, Σ|f_N|, Σ|f_t|, Σ min(μ|f_N|, k w), Σ|v_t| of the sticking ones, ended
/// episodes and their steps.
fn contact_stats(c: &ContactStep) -> [f64; 8] {
    [
        c.rake_contacts as f64,
        c.rake_slipping as f64,
        c.rake_normal_sum,
        c.rake_friction_sum,
        c.rake_bound_sum,
        c.rake_stick_speed_sum,
        c.episodes_ended as f64,
        c.episode_steps_ended as f64,
    ]
}

/// Per bin of the rake face (width Δx from the edge): Σ|f_N|, Σ|f_t| [N m⁻¹], contacts and
/// slipping contacts, summed over steps.
type RakeBin = [f64; 4];

swarf_solid::checkpointed_struct! {
/// The driver's own state between steps: sampling clocks and running sums (each field in
/// the checkpoint, in this order).
#[derive(Clone, Debug, Default, PartialEq)]
struct Driver {
    next_frame: f64,
    next_sample: f64,
    /// Steady-window sums of the force row.
    force_sum: [f64; 12],
    n_avg: u64,
    /// Sums of the force row since the last sample.
    force_acc: [f64; 12],
    n_acc: u64,
    deepest: f64,
    wall_before: f64,
    forces_bytes: u64,
    rake_bytes: u64,
    chip_bytes: u64,
    /// Sums of the rake-face probe (chip side, tool side) over the steady samples.
    probe_sum: [f64; 2],
    /// Their squares.
    probe_sq: [f64; 2],
    probe_n: [u64; 2],
    /// Sums of the FMFS shares (chip, workpiece) over the steady samples, and their counts.
    fmfs_sum: [f64; 2],
    fmfs_n: [u64; 2],
    /// Steady-window sums of [`contact_stats`].
    stats_sum: [f64; 8],
    /// The rake-face profile since the last frame, and over the steady window.
    rake_frame: Vec<RakeBin>,
    rake_steady: Vec<RakeBin>,
    rake_steps: [u64; 2],
}
}

impl Driver {
    fn new(bins: usize) -> Self {
        Self { rake_frame: vec![[0.0; 4]; bins], rake_steady: vec![[0.0; 4]; bins], ..Self::default() }
    }
    fn restore(r: &mut crate::checkpoint::Reader, bins: usize) -> Result<Self, crate::checkpoint::CheckpointError> {
        let mut d = Self::new(bins);
        d.load_fields(r)?;
        Ok(d)
    }

    /// Adds the rake contacts of the step to both profiles.
    fn add_rake_profile(&mut self, solid: &Solid, contact: &ToolContact, dx: f64, steady: bool) {
        let g = &contact.geometry;
        let origin = g.rake_tangent() + contact.displacement(solid.time);
        let d_r = g.rake_direction();
        let p = &solid.p;
        for i in 0..p.len() {
            if Feature::of_code(p.contact[i]) != Some(Feature::Rake) {
                continue;
            }
            let s = (p.x[i] - origin).dot(&d_r);
            let bin = ((s / dx).floor().max(0.0) as usize).min(self.rake_frame.len() - 1);
            let f_t = p.f_fric[i];
            let add =
                [(p.f_ext[i] - f_t).norm(), f_t.norm(), 1.0, f64::from(u8::from(p.contact[i] & CONTACT_SLIPPING != 0))];
            for (k, a) in add.iter().enumerate() {
                self.rake_frame[bin][k] += a;
                if steady {
                    self.rake_steady[bin][k] += a;
                }
            }
        }
        self.rake_steps[0] += 1;
        if steady {
            self.rake_steps[1] += 1;
        }
    }
}

/// The rows of rake.csv for a profile summed over `steps` steps at time `t`: the bin's
/// centre along the rake face from the edge, the mean normal and shear traction, the mean
/// number of contacts and the fraction of them slipping.
fn rake_rows(t: f64, bins: &[RakeBin], steps: u64, dx: f64) -> String {
    let n = steps.max(1) as f64;
    let mut out = String::new();
    for (k, b) in bins.iter().enumerate() {
        if b[2] == 0.0 {
            continue;
        }
        // Force per unit depth over the bin's length: a traction [Pa].
        let (sigma, tau) = (b[0] / n / dx, b[1] / n / dx);
        out.push_str(&format!(
            "{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}\n",
            t,
            (k as f64 + 0.5) * dx * 1e3,
            sigma * 1e-6,
            tau * 1e-6,
            b[2] / n,
            b[3] / b[2]
        ));
    }
    out
}

/// The sticking length of a profile [m]: from the edge, the end of the last bin up to
/// which every bin with contacts has at least half of them sticking.
fn sticking_length(bins: &[RakeBin], dx: f64) -> f64 {
    let mut end = 0.0;
    for (k, b) in bins.iter().enumerate() {
        if b[2] == 0.0 {
            continue;
        }
        if b[3] / b[2] > 0.5 {
            break;
        }
        end = (k + 1) as f64 * dx;
    }
    end
}

/// Runs `case`, writing into `out`; `progress(solver, fraction)` is called now and then.
/// The time loop runs on a worker of rayon's current pool (see [`swarf_kernel::in_pool`]).
pub fn run(case: &Case, out: &Path, progress: impl FnMut(&Solid, f64) + Send) -> Result<Summary, RunError> {
    run_with(case, out, &RunOptions { checkpoint_every: None, ..RunOptions::default() }, progress)
}

/// As [`run`], with checkpoints as `opts` says.
pub fn run_with(
    case: &Case,
    out: &Path,
    opts: &RunOptions,
    progress: impl FnMut(&Solid, f64) + Send,
) -> Result<Summary, RunError> {
    std::fs::create_dir_all(out).map_err(io(out))?;
    let _lock = lock_run_folder(out)?;
    let case_path = out.join("case.toml");
    let text = case.to_toml();
    write_atomic(&case_path, text.as_bytes()).map_err(io(&case_path))?;
    let _ = std::fs::remove_file(checkpoint_path(out));
    let (mut solid, contact) = build(case);
    solid.dt *= opts.time_step_factor;
    let mut logs = Logs::create(out)?;
    let t_end = case.cut.distance / case.tool.speed;
    let driver = Driver {
        next_sample: t_end / case.output.force_samples as f64,
        forces_bytes: logs.write_header(out, Logs::FORCES)?,
        rake_bytes: logs.write_header(out, Logs::RAKE)?,
        chip_bytes: logs.write_header(out, Logs::CHIP)?,
        ..Driver::new(rake_bins(case))
    };
    let series = VtuSeries::new(out, "cut");
    drive(case, &text, out, opts, solid, contact, driver, series, logs, progress)
}

/// Continues the run in `out` from its checkpoint, appending to its outputs; the case is
/// the `case.toml` the run wrote. The result is the same, bit for bit, as a run that was
/// never interrupted.
/// `progress` is made from that case once it is read.
pub fn resume<P: FnMut(&Solid, f64) + Send>(
    out: &Path,
    opts: &RunOptions,
    progress: impl FnOnce(&Case) -> P,
) -> Result<(Case, Summary), RunError> {
    let read = |path: PathBuf| move |source| RunError::NotResumable { dir: out.to_path_buf(), path, source };
    let case_path = out.join("case.toml");
    let text = std::fs::read_to_string(&case_path).map_err(read(case_path.clone()))?;
    let case = Case::parse(&case_path.display().to_string(), &text, &[]).map_err(RunError::Case)?;
    let _lock = lock_run_folder(out)?;
    let ck_path = checkpoint_path(out);
    let bytes = std::fs::read(&ck_path).map_err(read(ck_path.clone()))?;
    let file = ck_path.display().to_string();
    let mut r = crate::checkpoint::Reader::new(&file, &bytes).map_err(RunError::Checkpoint)?;
    let restored = (|| {
        if r.u64()? != crate::checkpoint::fingerprint(text.as_bytes()) {
            return Err(r.error("it was written for another case.toml"));
        }
        let driver = Driver::restore(&mut r, rake_bins(&case))?;
        let n = r.u64()? as usize;
        let mut frames = Vec::with_capacity(n.min(1 << 20));
        for _ in 0..n {
            frames.push((r.f64()?, r.str()?));
        }
        let (mut solid, contact) = build(&case);
        solid.restore_state(&mut r)?;
        r.finish()?;
        Ok((driver, frames, solid, contact))
    })();
    let (driver, frames, solid, contact) = restored.map_err(RunError::Checkpoint)?;
    let logs = Logs::reopen(out, [driver.forces_bytes, driver.rake_bytes, driver.chip_bytes])?;
    let series = VtuSeries::resume(out, "cut", frames);
    let summary = drive(&case, &text, out, opts, solid, contact, driver, series, logs, progress(&case))?;
    Ok((case, summary))
}

/// Holds the run folder `dir` for this process ([`crate::lock`]).
fn lock_run_folder(dir: &Path) -> Result<crate::lock::FolderLock, RunError> {
    crate::lock::FolderLock::take(dir, crate::lock::RUN).map_err(|e| match e {
        crate::lock::LockError::Busy { dir, .. } => RunError::Busy(dir),
        crate::lock::LockError::Io { file, source } => RunError::Io { path: file, source },
    })
}

/// Bins of the rake-face profile: Δx wide, over the rake face.
fn rake_bins(case: &Case) -> usize {
    (case.tool.size / case.dx()).ceil() as usize + 1
}

/// The files a run appends rows to as it goes: forces.csv, rake.csv and chip.csv.
struct Logs {
    files: [std::fs::File; 3],
}

impl Logs {
    const FORCES: usize = 0;
    const RAKE: usize = 1;
    const CHIP: usize = 2;
    const NAMES: [&str; 3] = ["forces.csv", "rake.csv", "chip.csv"];

    fn create(out: &Path) -> Result<Self, RunError> {
        let open = |name: &str| {
            let path = out.join(name);
            std::fs::File::create(&path).map_err(io(&path))
        };
        Ok(Self { files: [open(Self::NAMES[0])?, open(Self::NAMES[1])?, open(Self::NAMES[2])?] })
    }

    /// Opens the files of a run to resume, cut back to the lengths its checkpoint
    /// recorded: rows written after the checkpoint are written again.
    fn reopen(out: &Path, lengths: [u64; 3]) -> Result<Self, RunError> {
        let open = |k: usize| {
            let path = out.join(Self::NAMES[k]);
            let mut f = std::fs::OpenOptions::new().write(true).open(&path).map_err(io(&path))?;
            f.set_len(lengths[k]).and_then(|()| f.seek(std::io::SeekFrom::End(0)).map(|_| ())).map_err(io(&path))?;
            Ok::<_, RunError>(f)
        };
        Ok(Self { files: [open(0)?, open(1)?, open(2)?] })
    }

    fn header(k: usize) -> String {
        match k {
            Self::FORCES => format!("time_s,cut_length_mm,{}\n", FORCE_COLUMNS.join(",")),
            Self::CHIP => crate::chip::CSV_HEADER.to_string(),
            _ => "time_s,s_mm,normal_traction_mpa,shear_traction_mpa,contacts,slip_fraction\n".into(),
        }
    }

    /// Writes the header of file `k`; returns its length in bytes.
    fn write_header(&mut self, out: &Path, k: usize) -> Result<u64, RunError> {
        let h = Self::header(k);
        self.write(out, k, &h)?;
        Ok(h.len() as u64)
    }

    /// Appends `text` to file `k` and flushes it.
    fn write(&mut self, out: &Path, k: usize, text: &str) -> Result<(), RunError> {
        let f = &mut self.files[k];
        f.write_all(text.as_bytes()).and_then(|()| f.flush()).map_err(io(&out.join(Self::NAMES[k])))
    }
}

/// Writes the checkpoint of the state between two steps, atomically.
fn write_checkpoint(
    out: &Path,
    text: &str,
    driver: &Driver,
    series: &VtuSeries,
    solid: &Solid,
) -> Result<(), RunError> {
    let mut w = crate::checkpoint::Writer::new();
    w.u64(crate::checkpoint::fingerprint(text.as_bytes()));
    driver.save_fields(&mut w);
    w.u64(series.frames().len() as u64);
    for (t, name) in series.frames() {
        w.f64(*t);
        w.str(name);
    }
    solid.save_state(&mut w);
    let path = checkpoint_path(out);
    write_atomic(&path, &w.into_bytes()).map_err(io(&path))
}

/// The time loop from the state given to the end of the cut, then the summary.
#[allow(clippy::too_many_arguments)]
fn drive(
    case: &Case,
    text: &str,
    out: &Path,
    opts: &RunOptions,
    solid: Solid,
    contact: ToolContact,
    d: Driver,
    series: VtuSeries,
    logs: Logs,
    progress: impl FnMut(&Solid, f64) + Send,
) -> Result<Summary, RunError> {
    // The time loop on a worker of the pool: its parallel loops then start without handing
    // their work over and waking this thread at the end of each (the same bits).
    swarf_kernel::in_pool(move || drive_in_pool(case, text, out, opts, solid, contact, d, series, logs, progress))
}

#[allow(clippy::too_many_arguments)]
fn drive_in_pool(
    case: &Case,
    text: &str,
    out: &Path,
    opts: &RunOptions,
    mut solid: Solid,
    mut contact: ToolContact,
    mut d: Driver,
    mut series: VtuSeries,
    mut logs: Logs,
    mut progress: impl FnMut(&Solid, f64),
) -> Result<Summary, RunError> {
    let dx = case.dx();
    let vc = case.tool.speed;
    let t_end = case.cut.distance / vc;
    let frame_dt = t_end / case.output.frames as f64;
    let sample_dt = t_end / case.output.force_samples as f64;
    let steady_from = case.cut.steady_from * t_end;
    let start = std::time::Instant::now();
    let mut last_checkpoint = std::time::Instant::now();
    let mut stopped = None;
    while solid.time < t_end {
        if solid.time >= d.next_frame {
            let path = out.join("cut.pvd");
            frame(&mut series, &solid, &contact).map_err(io(&path))?;
            d.next_frame += frame_dt;
            let rows = crate::chip::csv_rows(solid.time, solid.time * vc * 1e3, &crate::chip::stations(case, &solid));
            logs.write(out, Logs::CHIP, &rows)?;
            d.chip_bytes += rows.len() as u64;
            if d.rake_steps[0] > 0 {
                let rows = rake_rows(solid.time, &d.rake_frame, d.rake_steps[0], dx);
                logs.write(out, Logs::RAKE, &rows)?;
                d.rake_bytes += rows.len() as u64;
                d.rake_frame.iter_mut().for_each(|b| *b = [0.0; 4]);
                d.rake_steps[0] = 0;
            }
        }
        if let Err(e) = solid.step_with(&mut contact) {
            stopped = Some(e);
            break;
        }
        let row = force_row(&contact);
        let steady = solid.time >= steady_from;
        d.deepest = d.deepest.max(contact.max_penetration);
        add(&mut d.force_acc, &row);
        d.n_acc += 1;
        if steady {
            add(&mut d.force_sum, &row);
            d.n_avg += 1;
            add(&mut d.stats_sum, &contact_stats(&contact.last));
        }
        d.add_rake_profile(&solid, &contact, dx, steady);
        if solid.time >= d.next_sample {
            // The mean over the steps since the last sample: the raw penalty force is noisy.
            let mut line = format!("{:.6e},{:.6e}", solid.time, solid.time * vc * 1e3);
            for v in d.force_acc {
                line.push_str(&format!(",{:.6e}", v / d.n_acc as f64));
            }
            line.push('\n');
            logs.write(out, Logs::FORCES, &line)?;
            d.forces_bytes += line.len() as u64;
            (d.force_acc, d.n_acc) = ([0.0; 12], 0);
            d.next_sample += sample_dt;
            if solid.time >= steady_from {
                // The probe at one instant moves with the particles that cross it: its
                // steady mean is the figure to compare between runs.
                let probe = rake_face_probe(case, &solid, &contact);
                for (k, t) in [probe.chip_temperature, probe.tool_temperature].into_iter().enumerate() {
                    if t.is_finite() {
                        d.probe_sum[k] += t;
                        d.probe_sq[k] += t * t;
                        d.probe_n[k] += 1;
                    }
                }
                for (k, share) in fmfs_shares(case, &solid).into_iter().enumerate() {
                    if share.is_finite() {
                        d.fmfs_sum[k] += share;
                        d.fmfs_n[k] += 1;
                    }
                }
            }
            progress(&solid, solid.time / t_end);
            let interrupted = opts.interrupt.as_ref().is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed));
            if interrupted
                || opts.checkpoint_every.is_some_and(|every| last_checkpoint.elapsed().as_secs_f64() >= every)
            {
                let wall = d.wall_before;
                d.wall_before += start.elapsed().as_secs_f64();
                write_checkpoint(out, text, &d, &series, &solid)?;
                d.wall_before = wall;
                last_checkpoint = std::time::Instant::now();
            }
            if interrupted {
                return Err(RunError::Interrupted { step: solid.step, time: solid.time });
            }
        }
    }
    let _ = frame(&mut series, &solid, &contact);
    if d.rake_steps[0] > 0 {
        let rows = rake_rows(solid.time, &d.rake_frame, d.rake_steps[0], dx);
        logs.write(out, Logs::RAKE, &rows)?;
    }
    let rows = crate::chip::csv_rows(solid.time, solid.time * vc * 1e3, &crate::chip::stations(case, &solid));
    logs.write(out, Logs::CHIP, &rows)?;
    // The chip's morphology and the serration frequency from the files as written: the
    // same whether the run was resumed or not.
    let read = |name: &str| std::fs::read_to_string(out.join(name)).map_err(io(&out.join(name)));
    let morph = crate::chip::summarise(&read("chip.csv")?, steady_from, dx);
    let m = |f: fn(&crate::chip::Morphology) -> f64| morph.as_ref().map_or(f64::NAN, f);
    let tu = case.workpiece.uncut_chip_thickness;
    let t_c = m(|x| x.thickness_mean);
    let forces_csv = read("forces.csv")?;
    let batches = batch_means(&forces_csv, steady_from);
    let se = batch_standard_errors(batches.as_ref());
    let drift = steady_drift(batches.as_ref());
    let wall = d.wall_before + start.elapsed().as_secs_f64();
    let probe = rake_face_probe(case, &solid, &contact);
    let th = solid.thermal.as_ref().expect("thermal");
    let a = th.audit(&solid.p);
    let books = solid.energies().audit();
    let mean = d.force_sum.map(|v| v / d.n_avg.max(1) as f64);
    let st = &d.stats_sum;
    // The probe's spread over the steady samples, and the number of frame intervals they
    // span (force samples per frame: force_samples / frames).
    let probe_sd = |k: usize| {
        let n = d.probe_n[k] as f64;
        let m = d.probe_sum[k] / n;
        (d.probe_sq[k] / n - m * m).max(0.0).sqrt()
    };
    let per_frame = case.output.force_samples as f64 / case.output.frames.max(1) as f64;
    let independent = |k: usize| (d.probe_n[k] as f64 / per_frame).max(1.0);
    let summary = Summary {
        fc_mean_n_per_mm: mean[0],
        ft_mean_n_per_mm: mean[1],
        fc_mean_se_n_per_mm: se[0],
        ft_mean_se_n_per_mm: se[1],
        fc_drift_n_per_mm: drift[0][0],
        fc_drift_se_n_per_mm: drift[0][1],
        ft_drift_n_per_mm: drift[1][0],
        ft_drift_se_n_per_mm: drift[1][1],
        force_split_mean_n_per_mm: FORCE_COLUMNS[2..]
            .iter()
            .zip(&mean[2..])
            .map(|(k, v)| (format!("{k}_mean_n_per_mm"), *v))
            .collect(),
        rake_friction_ratio: st[3] / st[2],
        rake_slip_fraction: st[1] / st[0],
        mean_contact_episode_steps: st[7] / st[6],
        rake_stick_tangential_speed_m_per_s: st[5] / (st[0] - st[1]),
        rake_friction_bound_n_per_mm: st[4] / d.n_avg.max(1) as f64 * 1e-3,
        sticking_length_mm: sticking_length(&d.rake_steady, dx) * 1e3,
        steady_window_mm: [steady_from * vc * 1e3, solid.time * vc * 1e3],
        rake_face_temperature_chip_k: probe.chip_temperature,
        rake_face_temperature_tool_k: probe.tool_temperature,
        rake_face_temperature_chip_mean_k: d.probe_sum[0] / d.probe_n[0] as f64,
        rake_face_temperature_tool_mean_k: d.probe_sum[1] / d.probe_n[1] as f64,
        rake_face_temperature_chip_sd_k: probe_sd(0),
        rake_face_temperature_tool_sd_k: probe_sd(1),
        rake_face_temperature_chip_se_k: probe_sd(0) / independent(0).sqrt(),
        rake_face_temperature_tool_se_k: probe_sd(1) / independent(1).sqrt(),
        chip_thickness_mm: probe.chip_thickness * 1e3,
        contact_length_mm: probe.contact_length * 1e3,
        chip_height_mm: probe.chip_height * 1e3,
        chip_thickness_mean_mm: t_c * 1e3,
        chip_thickness_max_mm: m(|x| x.thickness_max) * 1e3,
        chip_thickness_min_mm: m(|x| x.thickness_min) * 1e3,
        chip_segmentation_degree: m(|x| x.segmentation_degree),
        chip_teeth: m(|x| x.teeth),
        chip_segmented: morph.is_some_and(|x| x.segmentation_degree >= 0.1 && x.teeth >= 3.0),
        chip_segment_pitch_mm: m(|x| x.segment_pitch) * 1e3,
        chip_curl_radius_mm: m(|x| x.curl_radius) * 1e3,
        chip_shear_band_spacing_mm: m(|x| x.shear_band_spacing) * 1e3,
        shear_angle_deg: swarf_chip::shear_angle(tu, t_c, case.tool.rake_angle_deg.to_radians()).to_degrees(),
        chip_compression_ratio: t_c / tu,
        serration_frequency_hz: crate::chip::serration_frequency(&forces_csv, steady_from),
        fmfs_share_chip: (d.fmfs_n[0] > 0).then(|| d.fmfs_sum[0] / d.fmfs_n[0] as f64),
        fmfs_share_workpiece: (d.fmfs_n[1] > 0).then(|| d.fmfs_sum[1] / d.fmfs_n[1] as f64),
        max_temperature_k: solid.p.temp.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        max_plastic_strain: solid.p.eps_p.iter().cloned().fold(0.0, f64::max),
        energy_imbalance_rel: a.imbalance_rel(),
        max_tool_penetration_over_dx: d.deepest / dx,
        particles: solid.p.len(),
        steps: solid.step,
        wall_seconds: wall,
        particle_steps_per_second: solid.step as f64 * solid.p.len() as f64 / wall,
        threads: rayon::current_num_threads(),
        thermal_model: case.thermal.model.name().into(),
        friction: case.contact.friction,
        friction_law: case.contact.law.as_str().into(),
        flow_stress_model: case.workpiece.material.model.as_str().into(),
        heat_j_per_m: [a.plastic_heat, a.frictional_heat, a.surface_loss, a.dirichlet_removed],
        mechanical_work_j_per_m: books.work,
        mechanical_parts_j_per_m: books.parts().iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        contact_spring_stored_j_per_m: books.contact_stored,
        hourglass_j_per_m: books.hourglass,
        mechanical_residual_rel: books.residual_rel(),
        mechanical_nonphysical_rel: books.nonphysical_rel(),
        stopped: stopped.as_ref().map(|e| e.to_string()),
    };
    let path = out.join("summary.json");
    let text = serde_json::to_string_pretty(&summary).expect("summary serialises");
    write_atomic(&path, text.as_bytes()).map_err(io(&path))?;
    // A plot that cannot be made is worth a warning, not the loss of the run.
    if let Err(e) = crate::run_plots::plot_run(out) {
        eprintln!("warning: plots not made: {e}");
    }
    match stopped {
        Some(e) => Err(RunError::Solver(e, Box::new(summary))),
        None => {
            let _ = std::fs::remove_file(checkpoint_path(out));
            Ok(summary)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What summary.json says is what a study, a fit or a plot reads back, to the bit
    /// (serde_json's exact float parsing; its default parser is off by an ulp for about a
    /// quarter of all doubles).
    #[test]
    fn summary_numbers_read_back_to_the_bit() {
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            // Magnitudes from 1e-77 to 1e+77, both signs.
            let v = f64::from_bits((x >> 2) | 0x3000_0000_0000_0000) * if x & 1 == 0 { 1.0 } else { -1.0 };
            let text = serde_json::to_string(&serde_json::json!({ "fc_mean_n_per_mm": v })).unwrap();
            let back: serde_json::Value = serde_json::from_str(&text).unwrap();
            assert_eq!(back["fc_mean_n_per_mm"].as_f64().map(f64::to_bits), Some(v.to_bits()), "{text}");
        }
    }

    /// A checkpoint holds where the last conduction evaluation used FMFS, which the frames
    /// and the summary report until the next evaluation: a resumed run reports the same.
    #[test]
    fn a_checkpoint_keeps_where_conduction_used_fmfs() {
        let case = Case::builtin_default();
        let (mut solid, mut contact) = build(&case);
        let used = |s: &Solid| (0..s.p.len()).map(|i| s.thermal.as_ref().unwrap().uses_fmfs(i)).collect::<Vec<_>>();
        // On until the flags differ from those a solid just built for the case has, then
        // a step past the last evaluation.
        let initial = used(&build(&case).0);
        let mut steps = 0;
        while used(&solid) == initial {
            solid.step_with(&mut contact).unwrap();
            steps += 1;
            assert!(steps < 20_000, "the flags stay as built");
        }
        solid.step_with(&mut contact).unwrap();
        let before = used(&solid);
        let n_fmfs = before.iter().filter(|&&u| u).count();
        assert!(n_fmfs > 0 && n_fmfs < solid.p.len(), "{n_fmfs} of {}", solid.p.len());
        let mut w = crate::checkpoint::Writer::new();
        solid.save_state(&mut w);
        let bytes = w.into_bytes();
        let mut r = crate::checkpoint::Reader::new("test", &bytes).unwrap();
        let (mut back, _) = build(&case);
        back.restore_state(&mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(used(&back), before);
    }

    #[test]
    fn the_standard_error_of_the_steady_means_from_batches() {
        // Ten batches of two samples, F_c = b and F_t = 2b in batch b, after a transient
        // before t = 1 that is left out: batch means 0..9, their sample variance 55/6.
        let mut text = String::from("time_s,cut_length_mm,fc_n_per_mm,ft_n_per_mm\n0.5,0,1000,1000\n");
        for k in 0..20 {
            let b = (k / 2) as f64;
            text += &format!("{},0,{b},{}\n", 1.0 + k as f64, 2.0 * b);
        }
        let se = batch_standard_errors(batch_means(&text, 1.0).as_ref());
        let expected = (55.0 / 6.0 / 10.0f64).sqrt();
        assert!((se[0] - expected).abs() < 1e-12 && (se[1] - 2.0 * expected).abs() < 1e-12, "{se:?}");
        // Fewer than twenty samples: no estimate.
        assert!(batch_means(&text, 2.0).is_none());
        assert!(batch_standard_errors(None)[0].is_nan());
    }

    #[test]
    fn the_drift_of_the_steady_window_is_the_line_through_its_batch_means() {
        // Ten batches of two samples after a transient that is left out. F_c rises by 1 a
        // batch (its samples b ± 0.5): the line is exact, a drift of 10 with no error.
        // F_t's batch means alternate, 40 ± 1: the slope is −5/82.5 a batch (Σ (b − 4.5)
        // (−1)^b = −5 over Σ (b − 4.5)² = 82.5), a drift of −20/33, and the residuals'
        // variance (10 − 10/16.5 + 25/82.5)/8 over 82.5, times 100, gives the error 40/33.
        let mut text = String::from("time_s,cut_length_mm,fc_n_per_mm,ft_n_per_mm\n0.5,0,1000,1000\n");
        for k in 0..20 {
            let b = (k / 2) as f64;
            let fc = b + if k % 2 == 0 { 0.5 } else { -0.5 };
            let ft = 40.0 + if (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
            text += &format!("{},0,{fc},{ft}\n", 1.0 + k as f64);
        }
        let [fc, ft] = steady_drift(batch_means(&text, 1.0).as_ref());
        assert!((fc[0] - 10.0).abs() < 1e-12 && fc[1].abs() < 1e-12, "{fc:?}");
        assert!((ft[0] + 20.0 / 33.0).abs() < 1e-12 && (ft[1] - 40.0 / 33.0).abs() < 1e-12, "{ft:?}");
        assert!(steady_drift(None)[0][0].is_nan(), "fewer than twenty samples");
    }
}
