//! Contact suites: a block of workpiece particles pressed onto a tool feature by a known
//! load and dragged along it, through the production contact (`swarf::tool::ToolContact`)
//! and solver. Known answers: sliding friction over normal force is the law's μ; below
//! the limit the block holds; the normal force is steady while it slides.

use nalgebra::Vector2;
use swarf::Particles;
use swarf::solid::{Solid, SolidParams};
use swarf::tool::{ToolContact, ToolGeometry};
use swarf_material::{Coulomb, Friction, presets};

use crate::{Options, Report};

/// The tool feature the block is pressed onto.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Face {
    /// The rake face at rake angle 0 (its normal along +x).
    Rake,
    /// The flank face at clearance angle 7°.
    Flank,
    /// The edge arc, at the middle of its arc.
    Edge,
}

impl Face {
    fn name(self) -> &'static str {
        match self {
            Face::Rake => "rake",
            Face::Flank => "flank",
            Face::Edge => "edge",
        }
    }
}

/// What one slide measured over its window.
struct Slide {
    /// Σ|f_t| / Σ|f_N| over the contacts and the steps of the window.
    friction_ratio: f64,
    /// The standard deviation of the total normal force over its mean, step by step.
    normal_fluctuation: f64,
    /// The block's mean displacement along the face over the window, over Δx.
    tangential_travel_over_dx: f64,
    /// Mean slip speed of the block against the tool over the window [m s⁻¹].
    slip_speed: f64,
    /// The mechanical books at the end.
    books: swarf::MechanicalAudit,
    /// The run stopped.
    failed: Option<String>,
}

const DX: f64 = 7.5e-6;
/// The block: particles along the face and across it.
const ALONG: usize = 8;
const ACROSS: usize = 6;
/// The mean normal traction the load presses the block with \[Pa\].
const PRESSURE: f64 = 100e6;

/// A tool whose faces are long against the block and whose edge arc is wide enough that
/// the block sees it nearly flat over the window.
fn geometry() -> ToolGeometry {
    ToolGeometry {
        rake: 0.0,
        clearance: 7f64.to_radians(),
        edge_radius: 1e-3,
        size: 3e-3,
        edge: Vector2::new(0.0, 0.0),
    }
}

/// A point on the feature, its outward normal and the tangent the tool slides along.
fn frame(g: &ToolGeometry, face: Face) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
    let perp = |n: Vector2<f64>| Vector2::new(-n.y, n.x);
    match face {
        Face::Rake => (g.rake_tangent() + g.rake_direction() * (0.5 * g.size), g.rake_normal(), g.rake_direction()),
        Face::Flank => {
            (g.flank_tangent() + g.flank_direction() * (0.5 * g.size), g.flank_normal(), g.flank_direction())
        }
        Face::Edge => {
            let n = (g.rake_normal() + g.flank_normal()).normalize();
            (g.arc_centre() + n * g.edge_radius, n, perp(n))
        }
    }
}

/// Presses an elastic Ti6Al4V block onto `face` with the traction [`PRESSURE`] and a
/// tangential load `hold` × the normal load against the tool's motion, the tool sliding at
/// `speed` along the face under Coulomb friction `mu`; measures over the steps after
/// `settle` up to `steps`.
fn slide(face: Face, mu: f64, speed: f64, hold: f64, steps: u64, settle: u64) -> Slide {
    slide_with(face, mu, speed, hold, steps, settle, 1, SolidParams::standard(DX).xsph, 0.0)
}

/// As [`slide`], with the time step divided by `refine` (and `refine` times the steps),
/// XSPH factor `xsph` and the contact's normal damping `damping`.
#[allow(clippy::too_many_arguments)]
fn slide_with(
    face: Face,
    mu: f64,
    speed: f64,
    hold: f64,
    steps: u64,
    settle: u64,
    refine: u64,
    xsph: f64,
    damping: f64,
) -> Slide {
    let (steps, settle) = (steps * refine, settle * refine);
    let mut mat = presets::ti6al4v();
    mat.johnson_cook.a = 1e30;
    let g = geometry();
    let (p0, n, t) = frame(&g, face);
    let mut p = Particles::default();
    let rho = mat.elastic.density;
    for a in 0..ALONG {
        for b in 0..ACROSS {
            // The first layer on the feature: the load presses it in from the start.
            let x = p0 + t * ((a as f64 - 0.5 * (ALONG - 1) as f64) * DX) + n * (b as f64 * DX);
            p.push(x, rho, rho * DX * DX, 300.0);
        }
    }
    let mass = rho * DX * DX * (ALONG * ACROSS) as f64;
    let normal_load = PRESSURE * ALONG as f64 * DX;
    let g_n = normal_load / mass;
    let mut params = SolidParams::standard(DX);
    params.plasticity = false;
    params.speed_ref = speed;
    params.xsph = xsph;
    let mut solid = Solid::new(p, mat, params);
    solid.dt /= refine as f64;
    let mut contact = ToolContact::new(g, t * speed, 0.1, Friction::Coulomb(Coulomb { mu }), 1.0, mat.johnson_cook);
    contact.damping = damping;
    let centre = |s: &Solid| s.p.x.iter().sum::<Vector2<f64>>() / s.p.len() as f64;
    let velocity = |s: &Solid| s.p.v.iter().sum::<Vector2<f64>>() / s.p.len() as f64;
    let (mut sum_t, mut sum_n) = (0.0, 0.0);
    let mut normals = Vec::new();
    let mut start = Vector2::zeros();
    let mut slip = 0.0;
    let mut failed = None;
    for k in 0..steps {
        // The load comes on over the settling steps, slowly against the bounce period of
        // the block on its springs (about 50 steps), so that it settles without bouncing.
        let ramp = (k as f64 / settle as f64).min(1.0);
        solid.body_force = (-n * g_n - t * (hold * mu * g_n)) * ramp;
        if let Err(e) = solid.step_with(&mut contact) {
            failed = Some(e.to_string());
            break;
        }
        if k == settle {
            start = centre(&solid);
        }
        if k > settle {
            let (mut ft, mut fn_) = (0.0, 0.0);
            for i in 0..solid.p.len() {
                if solid.p.contact[i] != 0 {
                    let f_t = solid.p.f_fric[i];
                    ft += f_t.norm();
                    fn_ += (solid.p.f_ext[i] - f_t).norm();
                }
            }
            sum_t += ft;
            sum_n += fn_;
            normals.push(fn_);
            slip += (t * speed - velocity(&solid)).dot(&t);
        }
    }
    let m = normals.len().max(1) as f64;
    let mean = normals.iter().sum::<f64>() / m;
    let var = normals.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / m;
    Slide {
        friction_ratio: sum_t / sum_n,
        normal_fluctuation: var.sqrt() / mean,
        tangential_travel_over_dx: (centre(&solid) - start).dot(&t) / DX,
        slip_speed: slip / m,
        books: solid.energies().audit(),
        failed,
    }
}

/// Friction against its law on the rake face, the flank face and the edge arc; a block
/// held below the limit; the normal force while sliding.
pub fn contact_sliding(opts: &Options, r: &mut Report) {
    let case = "contact_sliding";
    let (mus, speeds, faces): (&[f64], &[f64], &[Face]) = if opts.quick {
        (&[0.35, 1.0], &[10.0], &[Face::Rake, Face::Edge])
    } else {
        (&[0.1, 0.35, 0.65, 1.0], &[1.0, 10.0, 50.0], &[Face::Rake, Face::Flank, Face::Edge])
    };
    let (steps, settle) = (2500, 500);
    let (mut worst_ratio, mut worst_fluct): (f64, f64) = (0.0, 0.0);
    let mut stable = true;
    for &face in faces {
        for &mu in mus {
            for &v in speeds {
                let s = slide(face, mu, v, 1.0, steps, settle);
                let tag = format!("{}_mu{mu}_v{v}", face.name());
                if let Some(e) = &s.failed {
                    eprintln!("{case} {tag}: {e}");
                    stable = false;
                    continue;
                }
                let err = (s.friction_ratio / mu - 1.0).abs();
                r.num(case, &format!("friction_ratio_{tag}"), s.friction_ratio);
                r.num(case, &format!("slip_speed_m_s_{tag}"), s.slip_speed);
                worst_ratio = worst_ratio.max(err);
                worst_fluct = worst_fluct.max(s.normal_fluctuation);
            }
        }
    }
    r.expect(case, "stable", stable, true);
    r.below(case, "friction_ratio_rel_error_max", worst_ratio, 0.02);
    // The normal force rings with the block's elastic modes and its bounce on the penalty
    // springs; the target is 5 %, not met yet, so reported (docs/verification.md). With
    // a critically damped dashpot on each spring (ζ = 1), for comparison.
    r.num(case, "normal_force_fluctuation_rel", worst_fluct);
    let damped = slide_with(Face::Rake, 0.35, 10.0, 1.0, steps, settle, 1, SolidParams::standard(DX).xsph, 1.0);
    r.num(case, "normal_force_fluctuation_rel_damped_rake_mu0.35_v10", damped.normal_fluctuation);
    // A tangential load of 0.9 μ N with the tool at rest: the block should stay where it
    // is (target 0.01 Δx, not met yet, so reported).
    let mut hold: f64 = 0.0;
    for &face in faces {
        for &mu in mus {
            let s = slide(face, mu, 0.0, 0.9, steps, settle);
            hold = hold.max(s.tangential_travel_over_dx.abs());
        }
    }
    r.num(case, "stick_slip_over_dx", hold);
    let damped = slide_with(Face::Rake, 0.35, 0.0, 0.9, steps, settle, 1, SolidParams::standard(DX).xsph, 1.0);
    r.num(case, "stick_slip_over_dx_damped_rake_mu0.35", damped.tangential_travel_over_dx.abs());
    // The books of a frictionless slide without XSPH: the tool and the load's work against
    // the kinetic, elastic, viscous and spring lines, at Δt and Δt/2.
    let books = |refine| slide_with(Face::Rake, 0.0, 10.0, 0.0, steps, settle, refine, 0.0, 0.0).books;
    let (coarse, fine) = (books(1), books(2));
    r.num(case, "books_work_j_per_m", coarse.work);
    r.num(case, "books_contact_spring_j_per_m", coarse.contact_spring);
    r.below(case, "mechanical_residual_rel", coarse.residual_rel().abs(), 1e-3);
    r.num(case, "mechanical_residual_rel_half_dt", fine.residual_rel());
    r.num(case, "mechanical_residual_ratio_dt_over_half_dt", coarse.residual_rel() / fine.residual_rel());
}
