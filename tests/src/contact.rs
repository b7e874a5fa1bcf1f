//! Contact suites: a block of workpiece particles pressed onto a tool feature by a known
//! load and dragged along it, through the production contact (`swarf::tool::ToolContact`)
//! and solver. Known answers: sliding friction over normal force is the law's μ; below
//! the limit the block holds; the normal force is steady while it slides; a plastic block
//! whose friction limit exceeds its shear strength transmits its shear yield stress.

use nalgebra::Vector2;
use swarf::Particles;
use swarf::particles::flags;
use swarf::solid::{HOURGLASS, MovingBody, Solid, SolidParams};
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
    /// The tool's force along the face on the part of the block at least the block's height
    /// from its ends (friction on its contacts, and the pair forces of the wall under it),
    /// over that part's length of face, mean over the window: the shear traction away from
    /// the free ends \[Pa\].
    inner_shear_traction: f64,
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

/// A block of particles on a lattice of spacing [`DX`].
#[derive(Clone, Copy, Debug)]
struct Block {
    /// Particles along the face.
    along: usize,
    /// Particles across it, the first layer on the face.
    across: usize,
    /// Perfectly plastic (otherwise elastic).
    plastic: bool,
    /// Layers of wall particles (`flags::WALL`) under the first layer, inside the tool and
    /// moving with it: the tool's own particles, which complete the kernels of the
    /// block's layers next to the face.
    wall: usize,
}

/// The block: particles along the face and across it, elastic.
const BLOCK: Block = Block { along: 8, across: 6, plastic: false, wall: 0 };
/// The sheared block: perfectly plastic, long against its height, so that most of its
/// base lies away from the free ends, where the shear traction falls to zero. Its top
/// [`HELD`] layers are clamped: seven layers shear between them and the tool.
const SHEARED: Block = Block { along: 32, across: 10, plastic: true, wall: 0 };
/// The clamped layers of [`SHEARED`]: as thick as the kernel's reach below them (2h =
/// 3Δx), so that the holder completes the kernels of the layers beside it and only the
/// tool's side is a boundary of the sheared layers.
const HELD: usize = 3;
/// Layers of wall particles under [`SHEARED`] in its welded variant: enough to complete
/// the kernels of the layers next to the face (the layer on the face reaches 2h = 3Δx, its
/// neighbour one layer in 2Δx past the face).
const WALL_LAYERS: usize = 2;
/// A block twice as long as [`BLOCK`].
const LONG_BLOCK: Block = Block { along: 16, ..BLOCK };
/// The mean normal traction the load presses the block with \[Pa\].
const PRESSURE: f64 = 100e6;
/// Steps over which the load comes on, as ½(1 − cos(π k / SETTLE)): slowly and smoothly
/// against the block's bounce period on its springs (about fifty steps), so that it settles
/// without ringing.
const SETTLE: u64 = 1000;
/// Steps measured after the settling.
const WINDOW: u64 = 2000;

/// The steps a slide measures: `steps` of them from step `start` on (at least
/// [`SETTLE`], when the load is on).
#[derive(Clone, Copy, Debug)]
struct Window {
    start: u64,
    steps: u64,
}

/// The suite's window: the [`WINDOW`] steps after the load is on.
const STANDARD: Window = Window { start: SETTLE, steps: WINDOW };
/// A window past the yield transient of the sheared blocks, at a shear of about 0.2.
const LATE: Window = Window { start: 10 * SETTLE, steps: 5 * WINDOW };
/// The holder's damping rate times Δt. The holder damps the block's mean velocity (across
/// the face always, along it while the tool slides) relative to its steady motion: it
/// stills the block's rigid bounce and does no work once the block moves steadily. At ten
/// times this rate it feeds the friction-coupled modes of the block instead (the normal
/// force then swings by 30 % at μ = 1).
const HOLDER_DAMPING: f64 = 0.01;

/// The tool. Its faces are long against the block. The edge radius is large against the
/// block, so that over the slide the block (which rolls about the arc's centre, see
/// [`slide_with`]) turns through about a degree.
fn geometry() -> ToolGeometry {
    ToolGeometry { rake: 0.0, clearance: 7f64.to_radians(), edge_radius: 5e-3, size: 0.1, edge: Vector2::new(0.0, 0.0) }
}

/// A point on the feature, its outward normal and the tangent the tool slides along.
fn frame(g: &ToolGeometry, face: Face) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
    let perp = |n: Vector2<f64>| Vector2::new(-n.y, n.x);
    match face {
        Face::Rake => (g.rake_tangent() + g.rake_direction() * 2e-3, g.rake_normal(), g.rake_direction()),
        Face::Flank => (g.flank_tangent() + g.flank_direction() * 2e-3, g.flank_normal(), g.flank_direction()),
        Face::Edge => {
            let n = (g.rake_normal() + g.flank_normal()).normalize();
            (g.arc_centre() + n * g.edge_radius, n, perp(n))
        }
    }
}

/// The block's material: Ti6Al4V, elastic, or perfectly plastic at its initial yield
/// stress at 300 K.
fn material(plastic: bool) -> presets::Material {
    let mut mat = presets::ti6al4v();
    let mut jc = *mat.flow.johnson_cook();
    if plastic {
        jc.a = jc.sigma(0.0, 0.0, 300.0);
        (jc.b, jc.c) = (0.0, 0.0);
        jc.t_ref = 300.0;
    } else {
        jc.a = 1e30;
    }
    mat.flow = jc.into();
    mat
}

/// How the block is loaded along the face.
#[derive(Clone, Copy, Debug)]
enum Hold {
    /// A uniform load of this multiple of μ times the normal load, against the tool's
    /// motion.
    Load(f64),
    /// The block's top layers, this many, held in place (clamped): the block is sheared
    /// between them and the tool, whatever the friction.
    Clamped(usize),
}

/// Presses an elastic Ti6Al4V block onto `face` with the traction [`PRESSURE`], holds it
/// by `hold`, the tool sliding at `speed` along the face under Coulomb friction `mu`;
/// measures over [`WINDOW`] steps after [`SETTLE`].
fn slide(face: Face, mu: f64, speed: f64, hold: Hold) -> Slide {
    slide_with(face, mu, speed, hold, 1, &|_, _| {}, BLOCK, STANDARD)
}

/// As [`slide`], with the time step divided by `refine` (and `refine` times the steps),
/// the standard numerical parameters and the contact changed by `numerics`, the block
/// `block`, measured over `window`.
fn slide_with(
    face: Face,
    mu: f64,
    speed: f64,
    hold: Hold,
    refine: u64,
    numerics: &dyn Fn(&mut SolidParams, &mut ToolContact),
    block: Block,
    window: Window,
) -> Slide {
    let Block { along, across, plastic, wall } = block;
    let mat = material(plastic);
    let g = geometry();
    let (p0, n0, t0) = frame(&g, face);
    let mut p = Particles::default();
    let rho = mat.elastic.density;
    for a in 0..along {
        for layer in 0..wall + across {
            // Layer b = 0 is the first on the feature; the wall's layers lie at b < 0.
            let b = layer as f64 - wall as f64;
            // The first layer on the feature: the load presses it in from the start. On
            // the arc the block's base follows the arc (its layers on circles about the
            // arc's centre, their spacing along the arc Δx at the base).
            let s = (a as f64 - 0.5 * (along - 1) as f64) * DX;
            let i = if face == Face::Edge {
                let r = g.edge_radius + b * DX;
                let phi = s / g.edge_radius;
                let x = g.arc_centre() + (n0 * phi.cos() + t0 * phi.sin()) * r;
                p.push(x, rho, rho * DX * DX * r / g.edge_radius, 300.0)
            } else {
                p.push(p0 + t0 * s + n0 * (b * DX), rho, rho * DX * DX, 300.0)
            };
            if layer < wall {
                p.flags[i] |= flags::WALL;
            }
            if let Hold::Clamped(rows) = hold
                && layer + rows >= wall + across
            {
                p.flags[i] |= flags::CLAMPED;
            }
        }
    }
    let mass: f64 = (0..p.len()).filter(|&i| p.flags[i] & flags::WALL == 0).map(|i| p.mass[i]).sum();
    let g_n = PRESSURE * along as f64 * DX / mass;
    let mut params = SolidParams::standard(DX);
    params.plasticity = plastic;
    params.speed_ref = speed;
    let mut contact = ToolContact::new(g, t0 * speed, 0.1, Friction::Coulomb(Coulomb { mu }), 1.0, mat.flow);
    numerics(&mut params, &mut contact);
    let mut solid = Solid::new(p, mat, params);
    solid.dt /= refine as f64;
    let dt = solid.dt;
    let (settle, start, steps) = (SETTLE * refine, window.start * refine, (window.start + window.steps) * refine);
    // The block is held while the tool slides under it. On a face it rests; on the arc it
    // rolls about the arc's moving centre c + v τ t at ω = −v/R, which keeps its base on
    // the arc and its centre in place: its steady velocity is v t + ω ẑ × (x − c − v τ t).
    let omega = if face == Face::Edge { -speed / g.edge_radius } else { 0.0 };
    let steady = |x: Vector2<f64>, tau: f64| {
        let r = x - g.arc_centre() - t0 * (speed * tau);
        if face == Face::Edge { t0 * speed + Vector2::new(-r.y, r.x) * omega } else { Vector2::zeros() }
    };
    for i in 0..solid.p.len() {
        solid.p.v[i] = steady(solid.p.x[i], 0.0);
    }
    // The block's centre and mean velocity (the wall moves with the tool).
    let body = (0..solid.p.len()).filter(|&i| solid.p.flags[i] & flags::WALL == 0).count() as f64;
    let mean_of = |s: &Solid, f: &dyn Fn(usize) -> Vector2<f64>| {
        (0..s.p.len()).filter(|&i| s.p.flags[i] & flags::WALL == 0).map(f).sum::<Vector2<f64>>() / body
    };
    let centre = |s: &Solid| mean_of(s, &|i| s.p.x[i]);
    let velocity = |s: &Solid| mean_of(s, &|i| s.p.v[i]);
    let (mut sum_t, mut sum_n) = (0.0, 0.0);
    let mut normals = Vec::new();
    let at_rest = centre(&solid);
    let mut at_start = at_rest;
    let mut slip = 0.0;
    let mut failed = None;
    // The tool's force along the face on the part of the block at least its height from
    // its ends, summed over the window, and the length of face under that part: the
    // lattice columns within `band` of the middle, Δx each.
    let mut inner_sum = 0.0;
    let band = inner_band(along, across);
    let mut window_steps = 0usize;
    for k in 0..steps {
        let ramp = 0.5 - 0.5 * (std::f64::consts::PI * (k as f64 / settle as f64).min(1.0)).cos();
        // On the arc the load turns with the block, by θ = ω τ.
        let theta = omega * solid.time;
        let (n, t) = (n0 * theta.cos() + t0 * theta.sin(), t0 * theta.cos() - n0 * theta.sin());
        let dv = velocity(&solid) - steady(centre(&solid), solid.time);
        let damper = HOLDER_DAMPING / refine as f64 / dt;
        let along = match hold {
            Hold::Load(h) => {
                let damped = if speed > 0.0 { damper * dv.dot(&t) } else { 0.0 };
                -(h * mu * g_n * ramp) - damped
            }
            Hold::Clamped(_) => 0.0,
        };
        solid.body_force = -n * (g_n * ramp + damper * dv.dot(&n)) + t * along;
        if let Err(e) = solid.step_with(&mut contact) {
            failed = Some(e.to_string());
            break;
        }
        if k == start {
            at_start = centre(&solid);
        }
        if k > start {
            window_steps += 1;
            let (mut ft, mut fn_) = (0.0, 0.0);
            for i in 0..solid.p.len() {
                let in_band = (solid.p.x[i] - at_rest).dot(&t).abs() < band;
                if solid.p.flags[i] & flags::WALL != 0 {
                    // What the block exerts on the wall, reversed, is the tool's force.
                    if in_band {
                        inner_sum -= solid.pair_force(i).dot(&t);
                    }
                } else if solid.p.contact[i] != 0 {
                    let f_t = solid.p.f_fric[i];
                    ft += f_t.norm();
                    fn_ += (solid.p.f_ext[i] - f_t).norm();
                    if in_band {
                        inner_sum += f_t.dot(&t);
                    }
                }
            }
            sum_t += ft;
            sum_n += fn_;
            normals.push(fn_);
            slip += (t0 * speed - velocity(&solid)).dot(&t);
        }
    }
    let m = normals.len().max(1) as f64;
    let mean = normals.iter().sum::<f64>() / m;
    let var = normals.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / m;
    Slide {
        friction_ratio: sum_t / sum_n,
        inner_shear_traction: inner_sum / (window_steps.max(1) as f64 * 2.0 * band),
        normal_fluctuation: var.sqrt() / mean,
        tangential_travel_over_dx: (centre(&solid) - at_start).dot(&t0) / DX,
        slip_speed: slip / m,
        books: solid.energies().audit(),
        failed,
    }
}

/// The half-width of the part of a block of `along` columns and `layers` layers at least
/// its height from its ends, rounded to the nearest edge between columns [m]: a particle
/// that moves along the face crosses it at a time, and the columns within it, Δx apart,
/// fill its width 2 × this.
fn inner_band(along: usize, layers: usize) -> f64 {
    let half = 0.5 * (along - 1) as f64 - layers as f64;
    // The columns lie at half-integer offsets from the middle (`along` is even).
    (half + 0.5).round() * DX
}

/// A perfectly plastic block of [`SHEARED`]'s length sheared between `driven` layers of
/// wall particles moving along it at 1 m/s and `held` clamped layers, [`SHEAR_LAYERS`]
/// free layers between, with no tool face: the shear traction [Pa] on the driven layers
/// and on the held ones away from the free ends, mean over `window`.
fn sheared_between(driven: usize, held: usize, window: Window) -> (f64, f64) {
    let mat = material(true);
    let rho = mat.elastic.density;
    let (along, layers) = (SHEARED.along, driven + SHEAR_LAYERS + held);
    let mut p = Particles::default();
    for a in 0..along {
        for b in 0..layers {
            let i = p.push(Vector2::new(a as f64 * DX, b as f64 * DX), rho, rho * DX * DX, 300.0);
            if b < driven {
                p.flags[i] |= flags::WALL;
            } else if b >= driven + SHEAR_LAYERS {
                p.flags[i] |= flags::CLAMPED;
            }
        }
    }
    let mut params = SolidParams::standard(DX);
    params.plasticity = true;
    params.speed_ref = 1.0;
    let mut solid = Solid::new(p, mat, params);
    let mut drive = MovingBody(Vector2::new(1.0, 0.0));
    let middle = 0.5 * (along - 1) as f64 * DX;
    let band = inner_band(along, layers);
    let (mut on_driven, mut on_held) = (0.0, 0.0);
    for k in 0..window.start + window.steps {
        if solid.step_with(&mut drive).is_err() {
            return (f64::NAN, f64::NAN);
        }
        if k >= window.start {
            for i in 0..solid.p.len() {
                if (solid.p.x[i].x - middle).abs() < band {
                    let f = solid.pair_force(i).x;
                    if solid.p.flags[i] & flags::WALL != 0 {
                        on_driven -= f;
                    } else if solid.p.flags[i] & flags::CLAMPED != 0 {
                        on_held += f;
                    }
                }
            }
        }
    }
    let length = window.steps as f64 * 2.0 * band;
    (on_driven / length, on_held / length)
}

/// Free layers of the block of [`sheared_between`], as many as [`SHEARED`] has.
const SHEAR_LAYERS: usize = SHEARED.across - HELD;

/// Friction against its law on the rake face, the flank face and the edge arc; a block
/// held below the limit; the normal force while sliding; a plastic block whose friction
/// the chip's shear strength caps; the books of a frictionless slide.
pub fn contact_sliding(opts: &Options, r: &mut Report) {
    let case = "contact_sliding";
    let (mus, speeds, faces): (&[f64], &[f64], &[Face]) = if opts.quick {
        (&[0.35, 1.0], &[10.0], &[Face::Rake, Face::Edge])
    } else {
        (&[0.1, 0.35, 0.65, 1.0], &[1.0, 10.0, 50.0], &[Face::Rake, Face::Flank, Face::Edge])
    };
    let (mut worst_ratio, mut worst_fluct): (f64, f64) = (0.0, 0.0);
    let mut stable = true;
    let mut check = |tag: &str, s: &Slide| {
        if let Some(e) = &s.failed {
            eprintln!("{case} {tag}: {e}");
            stable = false;
        }
    };
    for &face in faces {
        for &mu in mus {
            for &v in speeds {
                // Loaded along the face by μ times the normal load: the block rests while
                // the tool slides under it.
                let s = slide(face, mu, v, Hold::Load(1.0));
                let tag = format!("{}_mu{mu}_v{v}", face.name());
                check(&tag, &s);
                r.num(case, &format!("friction_ratio_{tag}"), s.friction_ratio);
                r.num(case, &format!("normal_force_fluctuation_{tag}"), s.normal_fluctuation);
                r.num(case, &format!("slip_speed_m_s_{tag}"), s.slip_speed);
                worst_ratio = worst_ratio.max((s.friction_ratio / mu - 1.0).abs());
                worst_fluct = worst_fluct.max(s.normal_fluctuation);
            }
        }
    }
    r.below(case, "friction_ratio_rel_error_max", worst_ratio, 0.02);
    r.below(case, "normal_force_fluctuation_rel", worst_fluct, 0.05);
    // A tangential load of 0.9 μ N with the tool at rest: the block stays where it is.
    let mut hold: f64 = 0.0;
    for &face in faces {
        for &mu in mus {
            let s = slide(face, mu, 0.0, Hold::Load(0.9));
            check(&format!("hold_{}_mu{mu}", face.name()), &s);
            hold = hold.max(s.tangential_travel_over_dx.abs());
        }
    }
    r.below(case, "stick_slip_over_dx", hold, 0.01);
    // A perfectly plastic block, its top layers held, the tool sliding under it at 1 m/s
    // with μ σ_n ten times the shear yield stress k = σ_y/√3: the block shears, and away
    // from its free ends the contact transmits k per unit length of contact.
    let k = material(true).flow.johnson_cook().a / 3f64.sqrt();
    let capped = |numerics: &dyn Fn(&mut SolidParams, &mut ToolContact), block: Block, window: Window| {
        slide_with(Face::Rake, 10.0 * k / PRESSURE, 1.0, Hold::Clamped(HELD), 1, numerics, block, window)
    };
    let s = capped(&|_, _| {}, SHEARED, STANDARD);
    check("shear_cap", &s);
    r.num(case, "shear_cap_traction_pa", s.inner_shear_traction);
    r.num(case, "shear_cap_k_pa", k);
    // The tool's face cuts the kernels of the layers next to it; the contact completion
    // completes them along the face (docs/model.md, "Contact and friction").
    r.below(case, "shear_cap_rel_error", (s.inner_shear_traction / k - 1.0).abs(), 0.05);
    r.num(case, "shear_cap_mechanical_residual_rel", s.books.residual_rel());
    // Without the completion the pair forces of the cut kernels drive the block's odd
    // and even layers to slide through each other unseen by the SPH velocity gradient (a
    // zero-energy mode), and the face carries well below k (docs/verification.md, "Shear
    // cap").
    let uncompleted = |p: &mut SolidParams, _: &mut ToolContact| p.contact_completion = false;
    let s = capped(&uncompleted, SHEARED, STANDARD);
    check("shear_cap_uncompleted", &s);
    r.num(case, "shear_cap_rel_error_uncompleted", (s.inner_shear_traction / k - 1.0).abs());
    r.num(case, "shear_cap_mechanical_residual_rel_uncompleted", s.books.residual_rel());
    // The same block with the kernels completed across the face by wall particles welded
    // to the tool.
    let welded = Block { wall: WALL_LAYERS, ..SHEARED };
    let s = capped(&|_, _| {}, welded, STANDARD);
    check("shear_cap_wall", &s);
    r.num(case, "shear_cap_traction_pa_wall", s.inner_shear_traction);
    r.num(case, "shear_cap_rel_error_wall", (s.inner_shear_traction / k - 1.0).abs());
    // No tool face: the block sheared between wall layers that move and clamped layers,
    // three of each (every kernel complete) or one of each (cut as the face cuts them).
    // The full suite measures past the yield transient, at a shear of about 0.2, and the
    // two blocks on the tool there too.
    let window = if opts.quick { STANDARD } else { LATE };
    for (tag, layers) in [("complete", HELD), ("cut", 1)] {
        let (driven, held) = sheared_between(layers, layers, window);
        let name = format!("shear_between_{tag}_rel_error");
        if tag == "complete" && !opts.quick {
            // Past the transient the bulk carries its flow stress.
            r.below(case, &name, (driven / k - 1.0).abs(), 0.05);
        } else {
            r.num(case, &name, (driven / k - 1.0).abs());
        }
        r.num(case, &format!("shear_between_{tag}_held_rel_error"), (held / k - 1.0).abs());
    }
    if !opts.quick {
        let production = |_: &mut SolidParams, _: &mut ToolContact| {};
        for (tag, block, numerics) in [
            ("", SHEARED, &production as &dyn Fn(&mut SolidParams, &mut ToolContact)),
            ("_uncompleted", SHEARED, &uncompleted),
            ("_wall", welded, &production),
        ] {
            let s = capped(numerics, block, LATE);
            check(&format!("shear_cap{tag}_late"), &s);
            r.num(case, &format!("shear_cap_rel_error{tag}_late"), (s.inner_shear_traction / k - 1.0).abs());
            r.num(case, &format!("shear_cap_traction_over_k{tag}_late"), s.inner_shear_traction / k);
        }
    }
    // The same with the hourglass stiffness, which resists that mode, and what the
    // stiffness does to the normal force of the worst slide above and to the books.
    let with_hourglass = |p: &mut SolidParams, _: &mut ToolContact| p.hourglass = HOURGLASS;
    let s = capped(&with_hourglass, SHEARED, STANDARD);
    check("shear_cap_hourglass", &s);
    r.num(case, "shear_cap_rel_error_hourglass", (s.inner_shear_traction / k - 1.0).abs());
    let (face, mu, v) = (Face::Edge, mus[mus.len() - 1], speeds[speeds.len() - 1]);
    let s = slide_with(face, mu, v, Hold::Load(1.0), 1, &with_hourglass, BLOCK, STANDARD);
    check("fluctuation_hourglass", &s);
    r.num(case, "normal_force_fluctuation_hourglass", s.normal_fluctuation);
    r.num(case, "friction_ratio_rel_error_hourglass", (s.friction_ratio / mu - 1.0).abs());
    r.expect(case, "stable", stable, true);
    // The books of a frictionless slide without XSPH: the tool and the load's work against
    // the kinetic, elastic, viscous and spring lines, at Δt and Δt/2.
    let books = |refine| {
        slide_with(Face::Rake, 0.0, 10.0, Hold::Load(0.0), refine, &|p, _| p.xsph = 0.0, BLOCK, STANDARD).books
    };
    let (coarse, fine) = (books(1), books(2));
    r.num(case, "books_work_j_per_m", coarse.work);
    r.num(case, "books_contact_spring_j_per_m", coarse.contact_spring);
    r.below(case, "mechanical_residual_rel", coarse.residual_rel().abs(), 1e-3);
    r.num(case, "mechanical_residual_rel_half_dt", fine.residual_rel());
    let ratio = coarse.residual_rel() / fine.residual_rel();
    r.num(case, "mechanical_residual_ratio_dt_over_half_dt", ratio);
    // The books close but for the time integration's error, of second order in Δt.
    r.above(case, "mechanical_residual_order_in_dt", ratio.abs().log2(), 1.5);
    let hourglass = |p: &mut SolidParams, _: &mut ToolContact| (p.xsph, p.hourglass) = (0.0, HOURGLASS);
    let books = slide_with(Face::Rake, 0.0, 10.0, Hold::Load(0.0), 1, &hourglass, BLOCK, STANDARD).books;
    r.num(case, "mechanical_residual_rel_hourglass", books.residual_rel());
    r.num(case, "books_hourglass_rel", books.hourglass / books.work);
    if !opts.quick {
        // A block twice as long: without normal damping its contact chatters under
        // friction (the bounds above hold for the short block); with a dashpot at the
        // critical damping of each spring (ζ = 1) it is reported beside.
        for (tag, zeta) in [("", 0.0), ("_damped", 1.0)] {
            for mu in [0.35, 1.0] {
                let damped = |_: &mut SolidParams, c: &mut ToolContact| c.damping = zeta;
                let s = slide_with(Face::Rake, mu, 10.0, Hold::Load(1.0), 1, &damped, LONG_BLOCK, STANDARD);
                if let Some(e) = &s.failed {
                    eprintln!("{case} long{tag}_mu{mu}: {e}");
                }
                r.num(case, &format!("normal_force_fluctuation_long{tag}_mu{mu}"), s.normal_fluctuation);
                r.num(case, &format!("friction_ratio_long{tag}_mu{mu}"), s.friction_ratio);
            }
        }
    }
}
