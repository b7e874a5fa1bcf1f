//! The cutting tool: a rigid convex polygon with a circular cutting edge, moving at constant
//! velocity, with penalty contact and Coulomb friction against the workpiece particles
//! (`docs/model.md`, "Contact and friction").
//!
//! Geometry, in the workpiece frame at t = 0: the rake face leads (it faces +x, the
//! cutting direction) and is tilted back by the rake angle γ; the flank face rises
//! backwards from the cutting edge at the clearance angle α; the two are joined by an arc
//! of radius r_β whose lowest point is at height `edge_y`.

use nalgebra::Vector2;
use rayon::prelude::*;
use swarf_kernel::Par;
use swarf_material::{ContactState, FlowStressModel, Friction, FrictionLaw, stick_slip};
use swarf_thermal::frictional_heat;

use crate::particles::Particles;
use crate::particles::flags::WALL;
use crate::solid::ExternalForces;

/// The shape of the tool.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolGeometry {
    /// Rake angle γ \[rad\].
    pub rake: f64,
    /// Clearance angle α \[rad\].
    pub clearance: f64,
    /// Cutting-edge radius r_β \[m\].
    pub edge_radius: f64,
    /// Length of the rake and flank faces from the edge \[m\] (the tool's size).
    pub size: f64,
    /// Position of the lowest point of the edge arc at t = 0 \[m\].
    pub edge: Vector2<f64>,
}

/// A feature of the tool outline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Feature {
    /// The rake face.
    Rake = 1,
    /// The edge arc between rake and flank.
    Edge = 2,
    /// The flank face.
    Flank = 3,
    /// The face closing the rake face at the top of the tool.
    Top = 4,
    /// The face closing the flank face at the back of the tool.
    Back = 5,
}

impl Feature {
    /// The faces of [`ToolGeometry::faces`], in order.
    const FACES: [Feature; 4] = [Feature::Rake, Feature::Flank, Feature::Top, Feature::Back];

    /// The feature of a [`Particles::contact`] code (0: not in contact).
    pub fn of_code(code: u8) -> Option<Feature> {
        match code & CONTACT_FEATURE {
            1 => Some(Feature::Rake),
            2 => Some(Feature::Edge),
            3 => Some(Feature::Flank),
            4 => Some(Feature::Top),
            5 => Some(Feature::Back),
            _ => None,
        }
    }
}

/// The bits of [`Particles::contact`] that hold the [`Feature`] touched (0: none).
pub const CONTACT_FEATURE: u8 = 0x0f;
/// The bit of [`Particles::contact`] set while the contact slips (friction on the cone).
pub const CONTACT_SLIPPING: u8 = 0x80;

/// The nearest feature of the tool outline to a point inside it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penetration {
    /// Signed distance to the outline, negative inside \[m\].
    pub gap: f64,
    /// Outward unit normal of the nearest feature.
    pub normal: Vector2<f64>,
    /// Which feature.
    pub feature: Feature,
}

/// A tool outline ready for point tests (see [`ToolGeometry::outline`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outline {
    faces: [(Vector2<f64>, Vector2<f64>); 4],
    arc_centre: Vector2<f64>,
    edge_radius: f64,
    rake_tangent: Vector2<f64>,
    rake_direction: Vector2<f64>,
    flank_tangent: Vector2<f64>,
    flank_direction: Vector2<f64>,
    corner_normal: Vector2<f64>,
}

impl Outline {
    /// As [`ToolGeometry::penetration`].
    #[inline]
    pub fn penetration(&self, p: Vector2<f64>) -> Option<Penetration> {
        let mut worst = (f64::NEG_INFINITY, Vector2::zeros(), Feature::Rake);
        for ((q, n), feature) in self.faces.into_iter().zip(Feature::FACES) {
            let s = (p - q).dot(&n);
            if s >= 0.0 {
                return None;
            }
            if s > worst.0 {
                worst = (s, n, feature);
            }
        }
        // Below the rake tangent point and before the flank tangent point, the rounded edge
        // replaces the corner of the two faces.
        let below_rake = (p - self.rake_tangent).dot(&self.rake_direction) < 0.0;
        let before_flank = (p - self.flank_tangent).dot(&self.flank_direction) < 0.0;
        if below_rake && before_flank {
            let d = p - self.arc_centre;
            let r = d.norm();
            let gap = r - self.edge_radius;
            if gap >= 0.0 {
                return None;
            }
            let normal = if r > 0.0 { d / r } else { self.corner_normal };
            return Some(Penetration { gap, normal, feature: Feature::Edge });
        }
        Some(Penetration { gap: worst.0, normal: worst.1, feature: worst.2 })
    }
}

impl ToolGeometry {
    /// Outward normal of the rake face, (cos γ, sin γ).
    pub fn rake_normal(&self) -> Vector2<f64> {
        Vector2::new(self.rake.cos(), self.rake.sin())
    }
    /// Outward normal of the flank face, (−sin α, −cos α).
    pub fn flank_normal(&self) -> Vector2<f64> {
        Vector2::new(-self.clearance.sin(), -self.clearance.cos())
    }
    /// Direction up the rake face, (−sin γ, cos γ).
    pub fn rake_direction(&self) -> Vector2<f64> {
        Vector2::new(-self.rake.sin(), self.rake.cos())
    }
    /// Direction back along the flank face, (−cos α, sin α).
    pub fn flank_direction(&self) -> Vector2<f64> {
        Vector2::new(-self.clearance.cos(), self.clearance.sin())
    }
    /// Centre of the edge arc at t = 0.
    pub fn arc_centre(&self) -> Vector2<f64> {
        self.edge + Vector2::new(0.0, self.edge_radius)
    }
    /// Where the arc meets the rake face (t = 0).
    pub fn rake_tangent(&self) -> Vector2<f64> {
        self.arc_centre() + self.rake_normal() * self.edge_radius
    }
    /// Where the arc meets the flank face (t = 0).
    pub fn flank_tangent(&self) -> Vector2<f64> {
        self.arc_centre() + self.flank_normal() * self.edge_radius
    }

    /// The outline's faces as (point on the face, outward normal): rake, flank, top
    /// (closing the rake face) and back (closing the flank face).
    fn faces(&self) -> [(Vector2<f64>, Vector2<f64>); 4] {
        let top = self.rake_tangent() + self.rake_direction() * self.size;
        let back = self.flank_tangent() + self.flank_direction() * self.size;
        [
            (self.rake_tangent(), self.rake_normal()),
            (self.flank_tangent(), self.flank_normal()),
            (top, Vector2::new(0.0, 1.0)),
            (back, Vector2::new(-1.0, 0.0)),
        ]
    }

    /// The penetration of point `p` (in the tool's frame at t = 0) if it lies inside the
    /// outline, with the outward normal of the nearest feature (face or edge arc).
    pub fn penetration(&self, p: Vector2<f64>) -> Option<Penetration> {
        self.outline().penetration(p)
    }

    /// The outline with its faces and the edge arc evaluated once, for testing many points.
    pub fn outline(&self) -> Outline {
        Outline {
            faces: self.faces(),
            arc_centre: self.arc_centre(),
            edge_radius: self.edge_radius,
            rake_tangent: self.rake_tangent(),
            rake_direction: self.rake_direction(),
            flank_tangent: self.flank_tangent(),
            flank_direction: self.flank_direction(),
            corner_normal: (self.rake_normal() + self.flank_normal()).normalize(),
        }
    }

    /// Points on a square lattice of spacing `dx` inside the outline at t = 0 (the tool's
    /// thermal particles), the lattice aligned with the workpiece's at `origin`.
    pub fn sample(&self, dx: f64, origin: Vector2<f64>) -> Vec<Vector2<f64>> {
        let faces = self.faces();
        let corners = [self.rake_tangent(), self.flank_tangent(), faces[2].0, faces[3].0, self.edge];
        let lo = corners.iter().fold(Vector2::repeat(f64::INFINITY), |a, c| a.inf(c)) - Vector2::repeat(dx);
        let hi = corners.iter().fold(Vector2::repeat(f64::NEG_INFINITY), |a, c| a.sup(c)) + Vector2::repeat(dx);
        let i0 = ((lo - origin) / dx).map(|v| v.floor() as i64);
        let i1 = ((hi - origin) / dx).map(|v| v.ceil() as i64);
        let outline = self.outline();
        let mut out = Vec::new();
        for iy in i0.y..=i1.y {
            for ix in i0.x..=i1.x {
                let p = origin + Vector2::new(ix as f64, iy as f64) * dx;
                if outline.penetration(p).is_some() {
                    out.push(p);
                }
            }
        }
        out
    }
}

/// What one contact evaluation transmitted, summed over the particles in index order (the
/// same bits on any number of threads). Forces are those of the workpiece on the tool
/// [N m⁻¹]; the rake face's are split into the normal and the friction part.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactStep {
    /// Normal force on the rake face.
    pub rake_normal: Vector2<f64>,
    /// Friction force on the rake face.
    pub rake_friction: Vector2<f64>,
    /// Force on the edge arc.
    pub edge: Vector2<f64>,
    /// Force on the flank face.
    pub flank: Vector2<f64>,
    /// Force on the rest of the outline (top and back faces).
    pub other: Vector2<f64>,
    /// Rake-face contacts.
    pub rake_contacts: u64,
    /// Of which slipping (the friction on the cone).
    pub rake_slipping: u64,
    /// Σ |f_N| over the rake contacts \[N m⁻¹\].
    pub rake_normal_sum: f64,
    /// Σ |f_t| over the rake contacts \[N m⁻¹\].
    pub rake_friction_sum: f64,
    /// Σ min(μ |f_N|, k w) over the rake contacts, k = σ_y/√3 at the particle's state and
    /// w = sqrt(m/ρ) its width: the friction the law and the chip's shear strength
    /// allow \[N m⁻¹\].
    pub rake_bound_sum: f64,
    /// Σ |v_t| over the sticking rake contacts, the slip speed the law saw \[m s⁻¹\].
    pub rake_stick_speed_sum: f64,
    /// Contact episodes (unbroken runs of steps in contact) that ended at this evaluation.
    pub episodes_ended: u64,
    /// Their total length in steps.
    pub episode_steps_ended: u64,
}

impl ContactStep {
    /// The sum of the parts: the total force on the tool.
    pub fn total(&self) -> Vector2<f64> {
        self.rake_normal + self.rake_friction + self.edge + self.flank + self.other
    }
}

/// Contact and friction between the tool and the workpiece particles.
#[derive(Clone, Debug)]
pub struct ToolContact {
    /// Shape at t = 0.
    pub geometry: ToolGeometry,
    /// Tool velocity [m s⁻¹].
    pub velocity: Vector2<f64>,
    /// Penalty factor κ [–] (0.1 in `docs/model.md`).
    pub kappa: f64,
    /// Normal damping ζ [–]: a dashpot on the normal approach speed at this fraction of the
    /// critical damping 2 sqrt(k m) of a particle on its spring (0: none).
    pub damping: f64,
    /// Steps out of contact that a particle's friction force survives, to be the stick
    /// predictor's start when it touches again (0: reset on leaving).
    pub keep_history: u16,
    /// The friction law.
    pub friction: Friction,
    /// Fraction of frictional work turned into heat η [–].
    pub heat_fraction: f64,
    /// The workpiece's flow stress, for the shear strength k = σ_y/√3 of a contact.
    pub flow: FlowStressModel,
    /// The force of the workpiece on the tool of the last evaluation [N m⁻¹].
    pub force: Vector2<f64>,
    /// The deepest penetration of the last evaluation \[m\] (≥ 0).
    pub max_penetration: f64,
    /// Particles in contact at the last evaluation.
    pub in_contact: usize,
    /// Energy in the penalty springs at the last evaluation [J m⁻¹].
    pub stored: f64,
    /// The force split by feature and the contact statistics of the last evaluation.
    pub last: ContactStep,
}

impl ToolContact {
    /// A contact that has not been evaluated yet.
    pub fn new(
        geometry: ToolGeometry,
        velocity: Vector2<f64>,
        kappa: f64,
        friction: Friction,
        heat_fraction: f64,
        flow: FlowStressModel,
    ) -> Self {
        Self {
            geometry,
            velocity,
            kappa,
            damping: 0.0,
            keep_history: 0,
            friction,
            heat_fraction,
            flow,
            force: Vector2::zeros(),
            max_penetration: 0.0,
            in_contact: 0,
            stored: 0.0,
            last: ContactStep::default(),
        }
    }

    /// The tool's displacement at time `t` \[m\].
    pub fn displacement(&self, t: f64) -> Vector2<f64> {
        self.velocity * t
    }
}

impl ExternalForces for ToolContact {
    fn apply(&mut self, t: f64, dt: f64, x: &[Vector2<f64>], v: &[Vector2<f64>], state: &mut Particles, par: Par) {
        let shift = self.displacement(t);
        let (geo, vt, kappa, law, eta) =
            (self.geometry.outline(), self.velocity, self.kappa, self.friction, self.heat_fraction);
        let (flow, zeta, keep) = (self.flow, self.damping, self.keep_history);
        let (mass, rho, eps_p, eps_dot, temp) = (&state.mass, &state.rho, &state.eps_p, &state.eps_dot, &state.temp);
        // How deep particle i is in the tool; the tool's own wall particles are not in
        // contact with it.
        let flags = &state.flags;
        let penetration = |i: usize| geo.penetration(x[i] - shift).filter(|_| flags[i] & WALL == 0);
        // k w = σ_y/√3 · sqrt(m/ρ) of particle i: what a sheared layer of it carries.
        let shear_capacity =
            |i: usize| flow.sigma(eps_p[i], eps_dot[i], temp[i]) / 3f64.sqrt() * (mass[i] / rho[i]).sqrt();
        // Each particle writes its own entries and returns its penetration depth; the max
        // is the same whatever the split.
        let deepest = (
            &mut state.f_ext[..],
            &mut state.f_fric[..],
            &mut state.q_fric[..],
            &mut state.contact[..],
            &mut state.contact_steps[..],
            &mut state.apart_steps[..],
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(par.min_len(512))
            .map(|(i, (f_ext, f_fric, q_fric, code, steps, apart))| match penetration(i) {
                None => {
                    *f_ext = Vector2::zeros();
                    *apart = apart.saturating_add(1);
                    if *apart > keep {
                        *f_fric = Vector2::zeros();
                    }
                    *q_fric = 0.0;
                    *code = 0;
                    // An episode that ends here is marked by its negated length until the
                    // sums below have counted it.
                    *steps = if *steps > 0 { -*steps } else { 0 };
                    0.0
                }
                Some(pen) => {
                    *apart = 0;
                    let m = mass[i];
                    let n = pen.normal;
                    let v_rel = v[i] - vt;
                    // f_N = −κ m g_N n / Δt² − c (v_rel·n) n along the outward normal, with
                    // the dashpot c = 2ζ m sqrt(κ) / Δt; never pulling.
                    let push = -kappa * m * pen.gap / (dt * dt) - zeta * 2.0 * m * kappa.sqrt() / dt * v_rel.dot(&n);
                    let f_n = n * push.max(0.0);
                    let v_slip = v_rel - n * v_rel.dot(&n);
                    // The old friction force, without its normal part (the normal may turn).
                    let old = *f_fric - n * f_fric.dot(&n);
                    let needs_capacity = matches!(law, Friction::CoulombShearCap(_));
                    let c = ContactState {
                        normal_force: f_n.norm(),
                        slip_speed: v_slip.norm(),
                        temperature: temp[i],
                        shear_capacity: if needs_capacity { shear_capacity(i) } else { f64::INFINITY },
                    };
                    let sliding = *code & CONTACT_SLIPPING != 0;
                    let s = stick_slip([old.x, old.y], [v_slip.x, v_slip.y], law.limit(&c), kappa, m, dt, sliding);
                    let f_t = Vector2::new(s.force[0], s.force[1]);
                    *f_ext = f_n + f_t;
                    *f_fric = f_t;
                    *q_fric = if s.slipping { frictional_heat(eta, rho[i], f_t.norm(), v_slip.norm(), m) } else { 0.0 };
                    *code = pen.feature as u8 | if s.slipping { CONTACT_SLIPPING } else { 0 };
                    *steps = if *steps > 0 { *steps + 1 } else { 1 };
                    -pen.gap
                }
            })
            .reduce(|| 0.0, f64::max);
        // Sums in index order: the same bits on any number of threads.
        let mut force = Vector2::zeros();
        let mut count = 0;
        let mut stored = 0.0;
        let mut step = ContactStep::default();
        for i in 0..state.len() {
            let steps = &mut state.contact_steps[i];
            if *steps < 0 {
                step.episodes_ended += 1;
                step.episode_steps_ended += u64::from(steps.unsigned_abs());
                *steps = 0;
            }
            let code = state.contact[i];
            let Some(feature) = Feature::of_code(code) else { continue };
            let (f, f_t) = (state.f_ext[i], state.f_fric[i]);
            let f_n = f - f_t;
            force -= f;
            count += 1;
            // The spring's energy ½ k g² with k = κ m / Δt² (its dashpot holds none).
            if let Some(pen) = geo.penetration(x[i] - shift) {
                stored += 0.5 * kappa * mass[i] * pen.gap * pen.gap / (dt * dt);
            }
            match feature {
                Feature::Rake => {
                    step.rake_normal -= f_n;
                    step.rake_friction -= f_t;
                    step.rake_contacts += 1;
                    let (fn_abs, ft_abs) = (f_n.norm(), f_t.norm());
                    step.rake_normal_sum += fn_abs;
                    step.rake_friction_sum += ft_abs;
                    let n = if fn_abs > 0.0 { f_n / fn_abs } else { Vector2::zeros() };
                    let v_rel = v[i] - vt;
                    let slip_speed = (v_rel - n * v_rel.dot(&n)).norm();
                    // The law's limit without a cap, against the particle's shear capacity.
                    let c = ContactState {
                        normal_force: fn_abs,
                        slip_speed,
                        temperature: temp[i],
                        shear_capacity: f64::INFINITY,
                    };
                    step.rake_bound_sum += law.limit(&c).min(shear_capacity(i));
                    if code & CONTACT_SLIPPING != 0 {
                        step.rake_slipping += 1;
                    } else {
                        step.rake_stick_speed_sum += slip_speed;
                    }
                }
                Feature::Edge => step.edge -= f,
                Feature::Flank => step.flank -= f,
                Feature::Top | Feature::Back => step.other -= f,
            }
        }
        self.force = force;
        self.max_penetration = deepest;
        self.in_contact = count;
        self.stored = stored;
        self.last = step;
    }

    fn body_velocity(&self) -> Vector2<f64> {
        self.velocity
    }

    fn stored_energy(&self) -> f64 {
        self.stored
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tool() -> ToolGeometry {
        ToolGeometry {
            rake: 0.0,
            clearance: 7f64.to_radians(),
            edge_radius: 2.8e-6,
            size: 0.4e-3,
            edge: Vector2::new(0.0, 0.2e-3),
        }
    }

    #[test]
    fn outline_features_and_normals() {
        let g = tool();
        // The arc meets the faces where they are tangent to it.
        assert!((g.rake_tangent() - Vector2::new(2.8e-6, 0.2e-3 + 2.8e-6)).norm() < 1e-15);
        assert!((g.rake_normal().dot(&g.rake_direction())).abs() < 1e-15);
        assert!((g.flank_normal().dot(&g.flank_direction())).abs() < 1e-15);
        // A point just behind the rake face, well above the edge: pushed out along +x.
        let p = g.penetration(Vector2::new(2.0e-6, 0.25e-3)).unwrap();
        assert!((p.gap + 0.8e-6).abs() < 1e-12 && (p.normal - Vector2::new(1.0, 0.0)).norm() < 1e-12);
        // Just above the flank face: pushed out along the flank normal, down and back.
        let q = g.flank_tangent() + g.flank_direction() * 50e-6 + Vector2::new(0.0, 0.5e-6);
        let pq = g.penetration(q).unwrap();
        assert!((pq.normal - g.flank_normal()).norm() < 1e-12);
        assert!((pq.gap + 0.5e-6 * g.clearance.cos()).abs() < 1e-12);
        // Inside the rounded edge: the normal is radial.
        let c = g.arc_centre();
        let r = g.penetration(c + Vector2::new(1.0, -1.0).normalize() * 2.0e-6).unwrap();
        assert!((r.gap + 0.8e-6).abs() < 1e-12);
        assert!((r.normal - Vector2::new(1.0, -1.0).normalize()).norm() < 1e-12);
        // Outside: in front of the rake face, below the edge, in the corner region.
        assert!(g.penetration(Vector2::new(5e-6, 0.25e-3)).is_none());
        assert!(g.penetration(Vector2::new(0.0, 0.2e-3 - 1e-9)).is_none());
        assert!(g.penetration(c + Vector2::new(1.0, -1.0).normalize() * 2.9e-6).is_none());
    }

    #[test]
    fn sampled_particles_lie_inside() {
        let g = tool();
        let dx = 7.5e-6;
        let pts = g.sample(dx, Vector2::zeros());
        assert!(!pts.is_empty());
        assert!(pts.iter().all(|p| g.penetration(*p).is_some()));
        // About the area of the outline (≈ size² for small angles) over Δx².
        let expected = g.size * g.size / (dx * dx);
        assert!((pts.len() as f64 / expected - 1.0).abs() < 0.15, "{} against {expected}", pts.len());
    }

    fn coulomb(mu: f64) -> Friction {
        Friction::Coulomb(swarf_material::Coulomb { mu })
    }

    #[test]
    fn contact_pushes_out_and_friction_opposes_slip() {
        let g = tool();
        let mut c = ToolContact::new(
            g,
            Vector2::new(5.0, 0.0),
            0.1,
            coulomb(0.35),
            1.0,
            swarf_material::presets::ti6al4v().flow,
        );
        let mut p = Particles::default();
        let dx = 7.5e-6;
        // A shallow penetration of 1 nm, so that the Coulomb limit μ f_N is below the stick
        // predictor κ m |v_t| / Δt.
        p.push(Vector2::new(2.8e-6 - 1e-9, 0.25e-3), 4430.0, 4430.0 * dx * dx, 300.0);
        p.push(Vector2::new(50e-6, 0.25e-3), 4430.0, 4430.0 * dx * dx, 300.0);
        // The first particle slides up the rake face (the chip), the second is free.
        let v = vec![Vector2::new(5.0, 3.0), Vector2::zeros()];
        let x = p.x.clone();
        let dt = 5e-10;
        c.apply(0.0, dt, &x, &v, &mut p, Par::Seq);
        let f = p.f_ext[0];
        let m = p.mass[0];
        let f_n = 0.1 * m * 1e-9 / (dt * dt);
        assert!(0.35 * f_n < 0.1 * m * 3.0 / dt);
        assert!((f.x - f_n).abs() < 1e-9 * f_n, "normal force {}", f.x);
        // Slip of 3 m/s upwards: the stick predictor exceeds μ f_N, so the force sits on the
        // cone, pointing down.
        assert!((f.y + 0.35 * f_n).abs() < 1e-9 * f_n, "friction {} normal {} expected normal {f_n}", f.y, f.x);
        assert!(p.q_fric[0] > 0.0);
        assert_eq!(p.f_ext[1], Vector2::zeros());
        assert_eq!(c.in_contact, 1);
        assert!((c.force + f).norm() < 1e-15 * f.norm());
        // The split by feature adds up to the total: here all of it on the rake face.
        assert!((c.last.total() - c.force).norm() < 1e-15 * f.norm());
        assert_eq!(c.last.rake_contacts, 1);
        assert!((c.max_penetration - 1e-9).abs() < 1e-15);
        // The tool moves in +x: later the same point is deeper inside.
        c.apply(2e-7, dt, &x, &v, &mut p, Par::Seq);
        assert_eq!(c.in_contact, 1);
        assert!((c.max_penetration - (1e-9 + 5.0 * 2e-7)).abs() < 1e-12);
    }
}
