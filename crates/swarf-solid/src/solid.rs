//! The updated-Lagrangian SPH solver for an elasto-plastic solid in plane strain
//! (`docs/model.md`, "Mechanics").
//!
//! Per particle i, with V_j = m_j/ρ_j and ∇W_ij = F r_ji:
//!
//! - L_i = Σ_j V_j (v_j − v_i) ⊗ ∇W_ij (optionally times M_i⁻¹), dρ_i/dt = −ρ_i tr L_i;
//! - p = c0² (ρ − ρ0), σ = S − p I, dS/dt = 2G (D − ⅓ tr D I) + Ω S − S Ω;
//! - dv_i/dt = Σ_j m_j (σ_i/ρ_i² + σ_j/ρ_j² − Π_ij I + f_ij⁴ (R_i + R_j)) · ∇W_ij + f_i/m_i;
//! - dx_i/dt = v_i + ε_X Σ_j (m_j/ρ̄_ij) (v_j − v_i) W_ij.
//!
//! Time integration: Monaghan's predictor–corrector form of leapfrog (a midpoint rule):
//! the state is predicted to the half step with the rates of the previous step, the rates
//! are evaluated there, and the step is completed from the start-of-step state; then the
//! radial return and the clamped boundary conditions.

use nalgebra::Vector2;
use rayon::prelude::*;
use swarf_kernel::{
    CubicSpline, Kernel, LaneKernel, NeighbourList, NeighbourSearch, Par, TASK_LEN, cell_sort_permutation, fixed_sum,
};
use swarf_material::presets::Material;
use swarf_material::{Deviator, HardeningCache, ReturnError, radial_return_model};
use swarf_ops::{DEFAULT_MIN_RCOND, rl_matrix};
use wide::f64x4;

use crate::particles::{Particles, flags};

/// Numerical parameters of the solid solver; the same for every case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidParams {
    /// Initial particle spacing Δx \[m\].
    pub dx: f64,
    /// How the loops over particles run: [`Par::Rayon`] in the current thread pool, or
    /// [`Par::Seq`] in index order; the bits are the same either way.
    pub par: Par,
    /// Smoothing length over spacing, h/Δx [–].
    pub h_over_dx: f64,
    /// Artificial viscosity α, β and η [–].
    pub av_alpha: f64,
    /// See `av_alpha`.
    pub av_beta: f64,
    /// See `av_alpha`.
    pub av_eta: f64,
    /// Artificial-stress factor ε_A [–]; 0 switches artificial stress off.
    pub artificial_stress: f64,
    /// Exponent n of f_ij = W(r)/W(Δx) [–].
    pub artificial_stress_exponent: i32,
    /// XSPH factor ε_X [–].
    pub xsph: f64,
    /// Hourglass stiffness α_HG [–] (`docs/model.md`, "Stabilisation"); 0 switches it off.
    pub hourglass: f64,
    /// Steps between renewals of the hourglass reference (positions and F = I) [–].
    pub hourglass_renewal: u64,
    /// Courant number C_cfl [–].
    pub cfl: f64,
    /// Largest time step \[s\].
    pub dt_max: f64,
    /// Speed added to c0 in the Courant limit: the cutting speed, or the largest initial
    /// particle speed [m s⁻¹].
    pub speed_ref: f64,
    /// Randles–Libersky correction of the velocity gradient.
    pub corrected_velocity_gradient: bool,
    /// Radial return on (elasto-plastic) or off (elastic).
    pub plasticity: bool,
    /// Neighbour-list skin over Δx [–] (a pure speed-up: the lists are identical).
    pub skin_over_dx: f64,
    /// A particle outside this box is an instability \[m\].
    pub domain_min: Vector2<f64>,
    /// See `domain_min`.
    pub domain_max: Vector2<f64>,
    /// Allowed density range, as fractions of ρ0.
    pub density_bounds: (f64, f64),
    /// Complete along the face the kernels that the external body's face cuts, with the
    /// mirror image of each particle behind the contacts (`docs/model.md`, "Contact and
    /// friction"); on in every case.
    pub contact_completion: bool,
}

impl SolidParams {
    /// The parameters of `docs/model.md` for spacing `dx`: h = 1.5 Δx, α = β = 1,
    /// η = 0.1, no artificial stress (ε_A = 0; n = 4 where it is switched on, with
    /// ε_A = [`ARTIFICIAL_STRESS`]), ε_X = 0.5, no hourglass stiffness (α_HG = 0; renewed
    /// every [`HOURGLASS_RENEWAL`] steps where it is switched on), C_cfl = 0.25,
    /// Δt_max = 5e-10 s for Δx ≤ 8 µm and 1e-9 s above, density within [0.5, 2] ρ0, an
    /// unbounded domain, the contact completion on.
    pub fn standard(dx: f64) -> Self {
        Self {
            dx,
            par: Par::Rayon,
            h_over_dx: 1.5,
            av_alpha: 1.0,
            av_beta: 1.0,
            av_eta: 0.1,
            artificial_stress: 0.0,
            artificial_stress_exponent: 4,
            xsph: 0.5,
            hourglass: 0.0,
            hourglass_renewal: HOURGLASS_RENEWAL,
            cfl: 0.25,
            dt_max: if dx <= 8e-6 { 5e-10 } else { 1e-9 },
            speed_ref: 0.0,
            corrected_velocity_gradient: false,
            plasticity: true,
            skin_over_dx: 0.2,
            domain_min: Vector2::repeat(f64::NEG_INFINITY),
            domain_max: Vector2::repeat(f64::INFINITY),
            density_bounds: (0.5, 2.0),
            contact_completion: true,
        }
    }

    /// Smoothing length h \[m\].
    pub fn h(&self) -> f64 {
        self.h_over_dx * self.dx
    }
}

/// The artificial-stress factor ε_A of Gray, Monaghan & Swift (2001), for elastic problems
/// prone to the tensile instability. The cutting cases run without it: the forces it
/// exerts derive from no energy and, in a cut, do work that heats the chip
/// (`docs/model.md`, "Stabilisation").
pub const ARTIFICIAL_STRESS: f64 = 0.3;

/// An hourglass stiffness α_HG for the pair force −½ α_HG V_i V_j W_ij E δ_ij / |X_ij|²
/// along the pair, δ_ij the pair's shortfall from the length that the mean of the two
/// particles' fitted deformation gradients maps its reference vector X_ij to (after
/// Ganzenmüller 2015). It resists the pairing and the zero-energy modes that the collocated
/// scheme leaves free, which let a sheared layer carry less than its flow stress; it also
/// stiffens the contact and drops energy at each renewal, so no case runs with it yet
/// (`docs/model.md`, "Stabilisation"; `docs/verification.md`, "Shear cap").
pub const HOURGLASS: f64 = 15.0;

/// Steps between renewals of the hourglass reference: the positions become the reference
/// and F = I, so that the stiffness opposes the departure from the affine motion of the
/// last renewal only, not the accumulated plastic flow.
pub const HOURGLASS_RENEWAL: u64 = 300;

crate::checkpointed_struct! {
/// The energy books of the run, per metre of depth [J m⁻¹]: the state energies, and the
/// integrals over the run of every power the scheme exchanges. Powers are evaluated at the
/// half step, where the rates are, and integrated with the step (`docs/model.md`,
/// "Mechanical energy").
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    /// Σ ½ m v².
    pub kinetic: f64,
    /// Σ [V S:S / 4G + m ψ(ρ)], ψ(ρ) = (K/ρ0) (ln(ρ/ρ0) + ρ0/ρ − 1) the potential of the
    /// equation of state (p = ρ² dψ/dρ).
    pub elastic: f64,
    /// ∫ Σ V σ_y dε_p: plastic work at the returned flow stress (the heat source's basis).
    pub plastic_work: f64,
    /// Σ V (S*:S* − S:S) / 4G over the returns: the elastic energy the radial return
    /// removed from the trial states.
    pub plastic_dissipation: f64,
    /// ∫ ½ Σ_ij m_i m_j Π_ij v_ij·∇W_ij dt: dissipated by artificial viscosity.
    pub viscous: f64,
    /// ∫ Σ f_i · v̄_i dt: work of the external forces (contact, friction) on the particles,
    /// at the step's mean velocity v̄ = (v_n + v_{n+1})/2.
    pub external_work: f64,
    /// ∫ ½ Σ_ij (v_i − v_j) · F_ij^AS dt: work of the artificial-stress pair forces, which
    /// derive from no stored energy (Gray, Monaghan & Swift 2001).
    pub artificial_stress_work: f64,
    /// ∫ Σ f_i^HG · v̄_i dt: work of the hourglass forces on the particles, at the step's
    /// mean velocity (what the stiffness stores is dropped at each renewal).
    pub hourglass_work: f64,
    /// ∫ Σ f_i · v_b dt: work of the moving body (the tool) at its velocity v_b.
    pub body_work: f64,
    /// ∫ Σ m_i g · v̄_i dt: work of the uniform body force g.
    pub load_work: f64,
    /// −∫ Σ f_t,i · (v̄_i − v_b) dt: work of friction against the slip.
    pub friction: f64,
    /// −∫ Σ f_N,i · (ẋ_i − v_b + v̄_i − v_i) dt: work of the particles on the penalty
    /// springs, at the transport velocity ẋ that moves them into and out of the body (with
    /// the step's mean velocity v̄ in place of the half-step one v).
    pub contact_spring: f64,
    /// ∫ Σ f_N,i · (ẋ_i − v_i) dt: the difference between the normal contact force's work
    /// at the transport velocity and at the half-step velocity of the momentum equation
    /// (XSPH; zero where the contact pushes, since such a particle moves with v).
    pub xsph: f64,
    /// Σ |f_N|² / 2k at the last contact evaluation: the energy in the penalty springs.
    pub contact_stored: f64,
    /// Kinetic energy at t = 0.
    pub initial_kinetic: f64,
    /// Elastic energy at t = 0.
    pub initial_elastic: f64,
}
}

impl Energies {
    /// kinetic + elastic + plastic dissipation + viscous − external work − load work −
    /// artificial-stress work − hourglass work: constant for an exact integration (clamped
    /// particles do no work, their velocity being held at zero).
    pub fn total(&self) -> f64 {
        self.kinetic + self.elastic + self.plastic_dissipation + self.viscous
            - self.external_work
            - self.load_work
            - self.artificial_stress_work
            - self.hourglass_work
    }
    /// The total at t = 0.
    pub fn initial_total(&self) -> f64 {
        self.initial_kinetic + self.initial_elastic
    }
    /// (total − initial total) / scale, with scale the larger of the initial total and
    /// the work of the external forces and loads.
    pub fn drift_rel(&self) -> f64 {
        let input = self.external_work.abs() + self.load_work.abs();
        let scale = self.initial_total().abs().max(input).max(f64::MIN_POSITIVE);
        (self.total() - self.initial_total()) / scale
    }
    /// The mechanical books: where the work of the body and the loads went.
    pub fn audit(&self) -> MechanicalAudit {
        MechanicalAudit {
            work: self.body_work + self.load_work,
            kinetic: self.kinetic - self.initial_kinetic,
            elastic: self.elastic - self.initial_elastic,
            plastic: self.plastic_dissipation,
            friction: self.friction,
            artificial_viscosity: self.viscous,
            artificial_stress: -(self.artificial_stress_work + self.hourglass_work),
            hourglass: -self.hourglass_work,
            xsph: self.xsph,
            contact_spring: self.contact_spring,
            contact_stored: self.contact_stored,
        }
    }
}

/// The mechanical audit of a run [J m⁻¹]: the work put in, and each line it went to. A
/// line is the energy that went into it; a negative line gave energy to the particles.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct MechanicalAudit {
    /// ∫ F · v_b dt of the body plus the work of the loads.
    pub work: f64,
    /// Kinetic energy now less at t = 0.
    pub kinetic: f64,
    /// Elastic energy now less at t = 0.
    pub elastic: f64,
    /// Dissipated by the radial return.
    pub plastic: f64,
    /// Work against friction.
    pub friction: f64,
    /// Dissipated by artificial viscosity.
    pub artificial_viscosity: f64,
    /// Taken by the stabilising pair forces, the artificial stress and the hourglass
    /// stiffness (negative: they gave energy).
    pub artificial_stress: f64,
    /// Of which taken by the hourglass stiffness.
    pub hourglass: f64,
    /// The contact's work at the momentum velocity less at the transport velocity.
    pub xsph: f64,
    /// Work into the penalty springs.
    pub contact_spring: f64,
    /// Of which still stored in the springs at the end.
    pub contact_stored: f64,
}

impl MechanicalAudit {
    /// The lines, as (name, J m⁻¹), in the order of `summary.json`.
    pub fn parts(&self) -> [(&'static str, f64); 8] {
        [
            ("kinetic", self.kinetic),
            ("elastic", self.elastic),
            ("plastic", self.plastic),
            ("friction", self.friction),
            ("artificial_viscosity", self.artificial_viscosity),
            ("artificial_stress", self.artificial_stress),
            ("xsph", self.xsph),
            ("contact_spring", self.contact_spring),
        ]
    }
    /// Work less the sum of the lines.
    pub fn residual(&self) -> f64 {
        self.work - self.parts().iter().map(|p| p.1).sum::<f64>()
    }
    /// [`residual`](Self::residual) over the work [–].
    pub fn residual_rel(&self) -> f64 {
        self.residual() / self.work
    }
    /// The energy the numerics made: what the stabilising pair forces (artificial stress
    /// and hourglass stiffness), XSPH and the penalty springs (net of what they still hold)
    /// gave to the particles.
    pub fn nonphysical(&self) -> f64 {
        -(self.artificial_stress + self.xsph + (self.contact_spring - self.contact_stored))
    }
    /// [`nonphysical`](Self::nonphysical) over the work [–].
    pub fn nonphysical_rel(&self) -> f64 {
        self.nonphysical() / self.work
    }
}

/// Wall time spent per phase of the step since the solver was made \[s\]: where the time
/// goes (`docs/performance.md`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Predictor (positions, velocities, densities, stresses, temperatures at the half step,
    /// and the momentum equation's per-particle stress terms).
    pub predict: f64,
    /// Neighbour search and per-pair kernel geometry, fused with the pair pass: each row
    /// is followed at once by the particle's velocity gradient, continuity, stress rate,
    /// XSPH and momentum equation (stress divergence, artificial viscosity and stress).
    pub pairs: f64,
    /// External forces (tool contact and friction).
    pub contact: f64,
    /// Heat equation: surface detection, conduction, boundary fluxes, sources.
    pub thermal: f64,
    /// Corrector, radial return and clamps.
    pub integrate: f64,
    /// Energies and the watchdog.
    pub diagnostics: f64,
}

impl PhaseTimes {
    /// The phases as (name, seconds).
    pub fn named(&self) -> [(&'static str, f64); 6] {
        [
            ("predict", self.predict),
            ("pairs", self.pairs),
            ("contact", self.contact),
            ("thermal", self.thermal),
            ("integrate", self.integrate),
            ("diagnostics", self.diagnostics),
        ]
    }
    /// The sum of all phases \[s\].
    pub fn total(&self) -> f64 {
        self.named().iter().map(|p| p.1).sum()
    }
}

/// Adds the time since `*t` to `acc` and restarts the clock.
#[inline]
fn lap(t: &mut std::time::Instant, acc: &mut f64) {
    let now = std::time::Instant::now();
    *acc += (now - *t).as_secs_f64();
    *t = now;
}

/// What went wrong in a step.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepError {
    /// The watchdog saw a non-finite value, a density out of bounds or a particle outside
    /// the domain.
    #[error("unstable at step {step}, t = {time:.6e} s: particle {particle} {reason}")]
    Unstable {
        /// Step number.
        step: u64,
        /// Simulated time \[s\].
        time: f64,
        /// The particle's id (its index at creation).
        particle: u32,
        /// What was seen.
        reason: String,
    },
    /// The radial return failed for a particle.
    #[error("radial return failed at step {step}, t = {time:.6e} s, particle {particle}: {source}")]
    RadialReturn {
        /// Step number.
        step: u64,
        /// Simulated time \[s\].
        time: f64,
        /// The particle's id.
        particle: u32,
        /// The failure.
        source: ReturnError,
    },
}

/// What a completed step reports.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// Step number after the step.
    pub step: u64,
    /// Simulated time after the step \[s\].
    pub time: f64,
    /// The step taken \[s\].
    pub dt: f64,
    /// True when the neighbour candidates were rebuilt.
    pub rebuilt: bool,
}

/// Forces from outside the SPH body (a moving rigid body in contact), evaluated at the
/// half step.
pub trait ExternalForces {
    /// Writes the force on every particle into `state.f_ext` [N m⁻¹], and its tangential
    /// (friction) part into `state.f_fric`, from the half-step positions and velocities at
    /// time `t` \[s\] with step `dt` \[s\]; `state` gives access to the particle arrays
    /// (friction memory, masses); its loops over particles run as `par`.
    fn apply(&mut self, t: f64, dt: f64, x: &[Vector2<f64>], v: &[Vector2<f64>], state: &mut Particles, par: Par);
    /// The velocity of the body that exerts the forces [m s⁻¹], for the work it does.
    fn body_velocity(&self) -> Vector2<f64> {
        Vector2::zeros()
    }
    /// The energy stored in the contact's penalty springs at the last evaluation [J m⁻¹].
    fn stored_energy(&self) -> f64 {
        0.0
    }
}

/// No external forces.
pub struct NoForces;

impl ExternalForces for NoForces {
    fn apply(&mut self, _: f64, _: f64, _: &[Vector2<f64>], _: &[Vector2<f64>], state: &mut Particles, _: Par) {
        state.f_ext.iter_mut().for_each(|f| *f = Vector2::zeros());
        state.f_fric.iter_mut().for_each(|f| *f = Vector2::zeros());
    }
}

/// No external forces, from a body moving at this velocity [m s⁻¹]: the wall particles
/// (`flags::WALL`) move with it.
pub struct MovingBody(pub Vector2<f64>);

impl ExternalForces for MovingBody {
    fn apply(&mut self, t: f64, dt: f64, x: &[Vector2<f64>], v: &[Vector2<f64>], state: &mut Particles, par: Par) {
        NoForces.apply(t, dt, x, v, state, par);
    }
    fn body_velocity(&self) -> Vector2<f64> {
        self.0
    }
}

/// The rates of one particle, from the one pass over its neighbours.
#[derive(Clone, Copy, Debug, Default)]
struct Rates {
    drho: f64,
    ds: Deviator,
    dx: Vector2<f64>,
    dv: Vector2<f64>,
    /// This particle's half of the artificial-viscosity dissipation rate [W m⁻¹].
    av_power: f64,
    /// This particle's half of the power of the artificial-stress forces [W m⁻¹].
    as_power: f64,
    /// The hourglass force over the mass, part of `dv` [m s⁻²].
    hg: Vector2<f64>,
    /// The hourglass F for the next step's half step, fitted to the neighbours' pair
    /// vectors there [–].
    f_next: [[f64; 2]; 2],
}

/// The part of [`Rates`] a checkpoint keeps: what the next step's predictor reads.
#[derive(Clone, Copy)]
struct RestartRates {
    drho: f64,
    ds: Deviator,
    dx: Vector2<f64>,
    dv: Vector2<f64>,
}

impl Rates {
    /// The restart part; every field named, so that a new one must be placed.
    fn restart(&self) -> RestartRates {
        let Rates { drho, ds, dx, dv, av_power: _, as_power: _, hg: _, f_next: _ } = *self;
        RestartRates { drho, ds, dx, dv }
    }
    /// Sets the restart part; the powers are formed anew by the next step.
    fn set_restart(&mut self, k: RestartRates) {
        let RestartRates { drho, ds, dx, dv } = k;
        (self.drho, self.ds, self.dx, self.dv) = (drho, ds, dx, dv);
    }
}

/// Whether the external forces push particle `i` (a normal force f_ext − f_fric ≠ 0; a
/// particle apart keeps its friction force as memory with f_ext = 0), wall and clamped
/// particles aside.
#[inline]
fn is_pushed(p: &Particles, i: usize) -> bool {
    p.f_ext[i] != Vector2::zeros() && p.f_ext[i] != p.f_fric[i] && p.flags[i] & (flags::WALL | flags::CLAMPED) == 0
}

/// The weight of the contact completion for a particle `depth` particle widths behind
/// the mean of its contacts (along their normal), the kernel reaching `reach` widths: 0 in
/// the contacts' own layer (depth ≤ ¼), 1 from the second layer (depth ≥ ¾) to the
/// farthest whose kernel the face cuts (depth ≤ reach − ½, the face lying half a width
/// beyond the contacts), 0 a width beyond, linear in between.
#[inline]
fn behind_contacts(depth: f64, reach: f64) -> f64 {
    let inner = (2.0 * (depth - 0.25)).clamp(0.0, 1.0);
    let outer = (reach + 0.5 - depth).clamp(0.0, 1.0);
    inner.min(outer)
}

/// What the pair pass reads of a neighbour at the half step, in one record of 96 bytes
/// aligned to 32, so that each of its three rows of four lies within one cache line: the
/// terms of the momentum equation, formed by the predictor, and copies of the half-step
/// state. The pair pass loads the rows whole, four neighbours at a time, and transposes
/// them into its lanes.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(32))]
struct StressTerms {
    /// [a_xx, a_yy, a_xy, R_xx], [R_yy, R_xy, c, ρ], [x, y, v_x, v_y]: a = σ/ρ² and the
    /// artificial stress R over ρ² [m⁵ kg⁻¹ s⁻²], the sound speed c = sqrt(K/ρ) [m s⁻¹],
    /// the density ρ [kg m⁻³], the position [m] and the velocity [m s⁻¹].
    rows: [[f64; 4]; 3],
}

impl StressTerms {
    /// The record of a particle at half-step position `x`, velocity `v`, density `rho`
    /// and deviatoric stress `s`; `eps_a` is the artificial-stress coefficient ε_A.
    #[inline]
    fn of(el: &swarf_material::Elastic, eps_a: f64, x: Vector2<f64>, v: Vector2<f64>, rho: f64, s: &Deviator) -> Self {
        let pressure = el.pressure(rho);
        let inv_r2 = 1.0 / (rho * rho);
        let sig = [s.xx - pressure, s.yy - pressure, s.xy];
        let a = [sig[0] * inv_r2, sig[1] * inv_r2, sig[2] * inv_r2];
        let r = artificial_stress(sig, eps_a * inv_r2);
        let c = (el.bulk_modulus() / rho).sqrt();
        Self { rows: [[a[0], a[1], a[2], r[0]], [r[1], r[2], c, rho], [x.x, x.y, v.x, v.y]] }
    }
    /// σ/ρ² as (xx, yy, xy).
    fn a(&self) -> [f64; 3] {
        let r = &self.rows;
        [r[0][0], r[0][1], r[0][2]]
    }
    /// R/ρ² as (xx, yy, xy).
    fn r(&self) -> [f64; 3] {
        let r = &self.rows;
        [r[0][3], r[1][0], r[1][1]]
    }
    /// The sound speed.
    fn c(&self) -> f64 {
        self.rows[1][2]
    }
    /// The density.
    fn rho(&self) -> f64 {
        self.rows[1][3]
    }
    /// The position.
    fn x(&self) -> Vector2<f64> {
        Vector2::new(self.rows[2][0], self.rows[2][1])
    }
    /// The velocity.
    fn v(&self) -> Vector2<f64> {
        Vector2::new(self.rows[2][2], self.rows[2][3])
    }
}

/// A particle's hourglass reference, in the two rows of four that the pair pass loads for
/// a neighbour: [X_x, X_y, F_xx, F_xy], [F_yx, F_yy, 0, 0], the reference position X \[m\]
/// and the deformation gradient F = ∂x/∂X since it at the coming half step [–].
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
struct HourglassRef {
    rows: [[f64; 4]; 2],
}

impl HourglassRef {
    /// The reference at `x`, F = I.
    fn at(x: Vector2<f64>) -> Self {
        Self { rows: [[x.x, x.y, 1.0, 0.0], [0.0, 1.0, 0.0, 0.0]] }
    }
    /// X \[m\].
    fn x(&self) -> Vector2<f64> {
        Vector2::new(self.rows[0][0], self.rows[0][1])
    }
    /// F.
    fn f(&self) -> [[f64; 2]; 2] {
        let [[_, _, f00, f01], [f10, f11, _, _]] = self.rows;
        [[f00, f01], [f10, f11]]
    }
    /// Sets F.
    fn set_f(&mut self, f: &[[f64; 2]; 2]) {
        (self.rows[0][2], self.rows[0][3], self.rows[1][0], self.rows[1][1]) = (f[0][0], f[0][1], f[1][0], f[1][1]);
    }
}

/// The deformation gradient F = B A⁻¹ that maps a particle's reference vectors X_ij to its
/// pair vectors x_ij best in the weighted least-squares sense, from A = Σ_j V_j W_ij X_ij ⊗
/// X_ij and B = Σ_j V_j W_ij x_ij ⊗ X_ij (exact for an affine map, at a free surface too);
/// `None` where A is near singular (fewer than two neighbours off one line).
fn fitted_gradient(a: [f64; 3], b: [[f64; 2]; 2]) -> Option<[[f64; 2]; 2]> {
    let [a00, a01, a11] = a;
    let det = a00 * a11 - a01 * a01;
    let tr = a00 + a11;
    if !(det > 1e-6 * tr * tr) {
        return None;
    }
    let inv = [[a11 / det, -a01 / det], [-a01 / det, a00 / det]];
    Some([0, 1].map(|r| [0, 1].map(|c| b[r][0] * inv[0][c] + b[r][1] * inv[1][c])))
}

/// The constitutive step of one particle, after its rates: the corrector of density and
/// deviator, the temperature with the heat rate of the step, and the return to the yield
/// surface with the plastic heat and work it releases. The solid's integration applies it
/// to every particle; [`MaterialPoint`](crate::material_point::MaterialPoint) to its one.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PointStep<'a> {
    /// Δt \[s\].
    pub dt: f64,
    /// Return to the yield surface (false: elastic).
    pub plastic: bool,
    /// Shear modulus G \[Pa\].
    pub g: f64,
    /// The flow stress.
    pub flow: &'a swarf_material::FlowStressModel,
    /// Taylor–Quinney χ [–].
    pub chi: f64,
    /// χ / c_p where the plastic work heats the particle in place (adiabatic), else 0
    /// \[K kg J⁻¹\].
    pub heat_scale: f64,
    /// Reference density ρ0 \[kg m⁻³\] (the volume ratio J = ρ0/ρ of the stored energy).
    pub rho0: f64,
}

impl PointStep<'_> {
    /// ρ += ρ̇ Δt, S += Ṡ Δt, T += Ṫ Δt (with `heat_rate`), then the return: S scaled to
    /// the yield surface, ε_p and ε̇_p updated, `q` the plastic heat χ σ_y ε̇_p [W m⁻³],
    /// `power` the plastic work and the return's dissipation per unit mass [W kg⁻¹].
    /// Returns the flow stress of a plastic return; `Err` if the return failed (the trial
    /// state is then kept).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn apply(
        &self,
        d_rho: f64,
        d_s: &Deviator,
        heat_rate: Option<f64>,
        rho: &mut f64,
        s: &mut Deviator,
        eps: &mut f64,
        rate: &mut f64,
        temp: &mut f64,
        q: &mut f64,
        power: &mut [f64; 2],
        cache: &mut HardeningCache,
    ) -> Result<Option<f64>, ()> {
        let dt = self.dt;
        *rho += d_rho * dt;
        *s = s.add_scaled(d_s, dt);
        if let Some(r) = heat_rate {
            *temp += dt * r;
        }
        if !self.plastic {
            return Ok(None);
        }
        let trial = *s;
        let r = radial_return_model(*s, *eps, *temp, dt, self.g, self.flow, *rate, cache).map_err(|_| ())?;
        *s = s.scaled(r.scale);
        *eps += r.d_eps_p;
        *rate = r.eps_dot;
        // Plastic work per unit volume and time, σ_y ε̇_p [W m⁻³].
        let w = r.flow_stress * r.eps_dot;
        *q = swarf_thermal::plastic_heat(self.chi, r.flow_stress, r.eps_dot);
        // The energy the return took from the trial deviator S*: J (S*:S* − S:S) / 4G, per
        // unit volume.
        let removed = trial.energy_density(self.g, self.rho0 / *rho) * (1.0 - r.scale * r.scale);
        *power = [w / *rho, removed / (dt * *rho)];
        *temp += self.heat_scale * r.flow_stress * r.d_eps_p / *rho;
        Ok(Some(r.flow_stress))
    }
}

/// The solid solver: particles, parameters, material, and the work arrays of a step.
pub struct Solid {
    /// The particle state at the current time.
    pub p: Particles,
    /// Numerical parameters.
    pub params: SolidParams,
    /// The material of every particle.
    pub material: Material,
    /// Simulated time \[s\].
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// The time step \[s\].
    pub dt: f64,
    /// The energy integrals so far (kinetic and elastic are formed on demand by
    /// [`energies`](Self::energies)).
    energy: Energies,
    /// Adiabatic heating (ρ c_p dT = χ σ_y dε_p) when no thermal model is coupled.
    pub adiabatic: bool,
    /// A uniform body force per unit mass g [m s⁻²] on every particle (zero by default).
    pub body_force: Vector2<f64>,
    /// The coupled heat equation, if any (see [`Solid::with_thermal`]).
    pub thermal: Option<crate::thermal::Thermal>,
    thermal_flows: (f64, f64),
    conduction_every: u64,
    times: PhaseTimes,
    kernel: CubicSpline<2>,
    search: NeighbourSearch<2>,
    /// The pairs of the last rate evaluation, when `nl_fresh`: stored on the steps whose
    /// thermal refresh reads them, on every step with `keep_neighbours`.
    nl: NeighbourList<2>,
    nl_fresh: bool,
    keep_neighbours: bool,
    vol: Vec<f64>,
    xh: Vec<Vector2<f64>>,
    vh: Vec<Vector2<f64>>,
    rhoh: Vec<f64>,
    rates: Vec<Rates>,
    terms: Vec<StressTerms>,
    /// Per particle, the plastic power per unit mass σ_y ε̇_p / ρ and the return's
    /// dissipation rate per unit mass [W kg⁻¹] of the last step.
    plastic_power: Vec<[f64; 2]>,
    /// Per particle after the integration: 0, [`RETURN_FAILED`] or [`UNSTABLE`].
    failed: Vec<u8>,
    /// Each particle's hardening factor and thermal floor (a cache: it changes no result).
    hardening: Vec<HardeningCache>,
    /// Each particle's hourglass reference and deformation gradient since it.
    hourglass: Vec<HourglassRef>,
    w_dx: f64,
    /// Some particle is a wall particle (`flags::WALL`).
    has_wall: bool,
    /// The velocity of the external body over the current step [m s⁻¹], which the wall
    /// particles move with.
    wall_velocity: Vector2<f64>,
    /// The contacts of the current step (particles with a normal external force), for
    /// the contact completion.
    contacts: Vec<u32>,
    /// Per particle, whether it lies behind a contact (in `near_list`), for the contact
    /// completion.
    near: Vec<bool>,
    /// The particles behind the contacts, for the contact completion.
    near_list: Vec<u32>,
}

impl Solid {
    /// A solver over `p` (re-sorted by cell for locality), with the time step of
    /// `docs/model.md` and the rates at t = 0 evaluated for the first predictor.
    pub fn new(mut p: Particles, material: Material, params: SolidParams) -> Self {
        p.check_lengths();
        let kernel = CubicSpline::<2>::new(params.h());
        let perm = cell_sort_permutation(&p.x, kernel.support_radius());
        p.permute(&perm);
        let n = p.len();
        let c0 = material.elastic.sound_speed();
        let dt = params.dt_max.min(params.cfl * params.h() / (c0 + params.speed_ref));
        let mut s = Self {
            search: NeighbourSearch::new(kernel.support_radius(), params.skin_over_dx * params.dx),
            w_dx: kernel.w(params.dx),
            has_wall: p.flags.iter().any(|f| f & flags::WALL != 0),
            wall_velocity: Vector2::zeros(),
            contacts: Vec::with_capacity(n),
            near: vec![false; n],
            near_list: Vec::with_capacity(n),
            kernel,
            nl: NeighbourList::new(),
            nl_fresh: false,
            keep_neighbours: false,
            vol: p.mass.iter().zip(&p.rho).map(|(m, rho)| m / rho).collect(),
            xh: p.x.clone(),
            vh: p.v.clone(),
            rhoh: p.rho.clone(),
            rates: vec![Rates::default(); n],
            terms: vec![StressTerms::default(); n],
            plastic_power: vec![[0.0; 2]; n],
            failed: vec![0; n],
            hardening: vec![HardeningCache::default(); n],
            hourglass: p.x.iter().map(|&x| HourglassRef::at(x)).collect(),
            p,
            params,
            material,
            time: 0.0,
            step: 0,
            dt,
            energy: Energies::default(),
            adiabatic: true,
            body_force: Vector2::zeros(),
            thermal: None,
            thermal_flows: (0.0, 0.0),
            conduction_every: 1,
            times: PhaseTimes::default(),
        };
        let (el, eps_a) = (&s.material.elastic, s.params.artificial_stress);
        let p = &s.p;
        s.terms = (0..n).map(|i| StressTerms::of(el, eps_a, p.x[i], p.v[i], p.rho[i], &p.s[i])).collect();
        // The pairs are stored: a thermal model coupled next starts from them.
        s.rates(&mut NoForces, 0.0, &mut std::time::Instant::now(), true);
        let e = s.energies();
        (s.energy.initial_kinetic, s.energy.initial_elastic) = (e.kinetic, e.elastic);
        s
    }

    /// Couples the heat equation with `setup`: conduction, plastic and frictional sources,
    /// the model's boundary conditions; no more adiabatic heating; the time step is also
    /// limited by the conduction step's Δt_th = 0.1 ρ c_p h² / k.
    pub fn with_thermal(self, setup: crate::thermal::ThermalSetup) -> Self {
        self.with_thermal_and_tool(setup, None)
    }

    /// Runs the loops over particles of the solid and its heat as `par` from the next step
    /// on (the results are the same bits either way).
    pub fn set_par(&mut self, par: Par) {
        self.params.par = par;
        if let Some(th) = self.thermal.as_mut() {
            th.par = par;
        }
    }

    /// As [`with_thermal`](Self::with_thermal), with a rigid heat-conducting `tool` that
    /// exchanges heat with the workpiece where they touch.
    pub fn with_thermal_and_tool(
        mut self,
        setup: crate::thermal::ThermalSetup,
        tool: Option<crate::thermal::RigidBody>,
    ) -> Self {
        let m = &self.material;
        let prm = &self.params;
        let mut th =
            crate::thermal::Thermal::new(setup, &mut self.p, m.conductivity, m.specific_heat, prm.dx, prm.h(), prm.par);
        if let Some(tool) = tool {
            th = th.with_tool(&self.p, tool, prm.skin_over_dx * prm.dx);
        }
        self.dt = self.dt.min(th.step_limit(m.elastic.density));
        self.conduction_every = th.conduction_interval(m.elastic.density, self.dt);
        // Rates at t = 0 for the first predictor, from the neighbours of `new`.
        self.thermal_flows = th.rates(&self.p, &self.xh, &self.vol, &self.rhoh, &mut self.nl, 0.0, true);
        self.thermal = Some(th);
        self.adiabatic = false;
        self
    }

    /// Writes the state a step needs (particles, time, step, rates of the last step,
    /// energies, thermal state) into a checkpoint.
    pub fn save_state(&self, w: &mut crate::checkpoint::Writer) {
        // Every field is named, so that a field added to `Solid` does not compile until it
        // is saved here and restored in `restore_state`, or marked as configuration (set
        // again when the case is built) or as a work array (formed anew by each step).
        let Solid {
            p,
            time,
            step,
            dt,
            energy: _,
            thermal,
            thermal_flows,
            conduction_every,
            rates,
            params: _,
            material: _,
            adiabatic: _,
            body_force: _,
            times: _,
            kernel: _,
            search: _,
            nl: _,
            nl_fresh: _,
            keep_neighbours: _,
            vol: _,
            xh: _,
            vh: _,
            rhoh: _,
            terms: _,
            plastic_power: _,
            failed: _,
            hardening: _,
            hourglass,
            w_dx: _,
            // Derived from the particles' flags, and set from the body at each step.
            has_wall: _,
            wall_velocity: _,
            contacts: _,
            near: _,
            near_list: _,
        } = self;
        w.u64(p.len() as u64);
        p.save(w);
        w.f64(*time);
        w.u64(*step);
        w.f64(*dt);
        self.energies().save_fields(w);
        w.f64(thermal_flows.0);
        w.f64(thermal_flows.1);
        w.u64(*conduction_every);
        // The rates of the last step, which the next predictor reads; the powers are
        // the step's own.
        let kept: Vec<RestartRates> = rates.iter().map(Rates::restart).collect();
        w.slice(&kept.iter().map(|k| k.drho).collect::<Vec<_>>());
        w.slice(&kept.iter().map(|k| k.ds).collect::<Vec<_>>());
        w.slice(&kept.iter().map(|k| k.dx).collect::<Vec<_>>());
        w.slice(&kept.iter().map(|k| k.dv).collect::<Vec<_>>());
        w.slice(&hourglass.iter().map(|h| h.rows).collect::<Vec<_>>());
        if let Some(th) = thermal {
            th.save_state(p, w);
        }
    }

    /// Restores what [`save_state`](Self::save_state) wrote into a solver built for the
    /// same case.
    pub fn restore_state(
        &mut self,
        r: &mut crate::checkpoint::Reader,
    ) -> Result<(), crate::checkpoint::CheckpointError> {
        let n = self.p.len();
        if r.u64()? as usize != n {
            return Err(r.error("the particle count differs from the case's"));
        }
        self.p.restore(r)?;
        // The stored pairs are of the state replaced.
        self.nl_fresh = false;
        self.time = r.f64()?;
        self.step = r.u64()?;
        self.dt = r.f64()?;
        // The kinetic and elastic energy are read back for the format's sake; `energies`
        // forms them from the restored state.
        self.energy.load_fields(r)?;
        self.thermal_flows = (r.f64()?, r.f64()?);
        self.conduction_every = r.u64()?.max(1);
        let mut drho = vec![0.0; n];
        let mut ds = vec![Deviator::default(); n];
        let mut dx = vec![Vector2::zeros(); n];
        let mut dv = vec![Vector2::zeros(); n];
        r.slice_into(&mut drho, "drho")?;
        r.slice_into(&mut ds, "ds")?;
        r.slice_into(&mut dx, "dx")?;
        r.slice_into(&mut dv, "dv")?;
        for i in 0..n {
            self.rates[i].set_restart(RestartRates { drho: drho[i], ds: ds[i], dx: dx[i], dv: dv[i] });
        }
        let mut hg = vec![[[0.0; 4]; 2]; n];
        r.slice_into(&mut hg, "hourglass reference")?;
        for (h, rows) in self.hourglass.iter_mut().zip(hg) {
            h.rows = rows;
        }
        if let Some(th) = self.thermal.as_mut() {
            th.restore_state(r)?;
        }
        Ok(())
    }

    /// Wall time per phase of every step so far.
    pub fn phase_times(&self) -> PhaseTimes {
        self.times
    }

    /// The conduction interval in steps (1 without a thermal model).
    pub fn conduction_every(&self) -> u64 {
        self.conduction_every
    }

    /// The kernel in use.
    pub fn kernel(&self) -> &CubicSpline<2> {
        &self.kernel
    }

    /// The neighbour list of the last rate evaluation (half-step positions), if that step
    /// stored it: every step after [`keep_neighbours`](Self::keep_neighbours), otherwise
    /// only the steps of a thermal refresh. Rows beyond the workpiece's, if any, are the
    /// tool's (the thermal model appends them).
    pub fn neighbours(&self) -> Option<&NeighbourList<2>> {
        self.nl_fresh.then_some(&self.nl)
    }

    /// Whether every step keeps its pairs for [`neighbours`](Self::neighbours) (by
    /// default only the steps whose thermal refresh reads them do; the others form each
    /// row, use it and drop it, which saves writing the list to memory). Changes no result.
    pub fn keep_neighbours(&mut self, on: bool) {
        self.keep_neighbours = on;
    }

    /// Heap bytes of the solver's arrays.
    pub fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        let n = self.p.len();
        self.p.heap_bytes()
            + self.nl.heap_bytes()
            + self.contacts.capacity() * size_of::<u32>()
            + self.near_list.capacity() * size_of::<u32>()
            + self.near.capacity() * size_of::<bool>()
            + n * (size_of::<f64>() * 3
                + 2 * size_of::<Vector2<f64>>()
                + size_of::<u8>()
                + size_of::<Rates>()
                + size_of::<StressTerms>()
                + size_of::<HardeningCache>()
                + size_of::<HourglassRef>())
    }

    /// One step without external forces.
    pub fn step(&mut self) -> Result<StepInfo, StepError> {
        self.step_with(&mut NoForces)
    }

    /// One step with the external forces of `ext`.
    pub fn step_with(&mut self, ext: &mut dyn ExternalForces) -> Result<StepInfo, StepError> {
        let dt = self.dt;
        let mut clock = std::time::Instant::now();
        self.wall_velocity = ext.body_velocity();
        // 1. Predict the half step with the rates of the last step.
        self.predict(0.5 * dt);
        lap(&mut clock, &mut self.times.predict);
        // 2–3. Neighbours, external forces and rates at the half step.
        let rebuilt = self.rates(ext, self.time + 0.5 * dt, &mut clock, false);
        // 4. Correct from the start-of-step state (temperatures with the heat sources the
        //    rates saw), return to the yield surface, clamp.
        if let Some(th) = self.thermal.as_mut() {
            th.audit_sources(&self.p, &self.vol, dt, self.thermal_flows);
        }
        let plastic = self.integrate(dt);
        if let Some(th) = self.thermal.as_mut() {
            th.finish_correct(dt);
        }
        lap(&mut clock, &mut self.times.integrate);
        plastic?;
        self.step += 1;
        self.time += dt;
        self.advance_hourglass();
        self.energy.contact_stored = ext.stored_energy();
        self.accumulate_energies(dt, ext.body_velocity());
        let watch = self.watchdog();
        lap(&mut clock, &mut self.times.diagnostics);
        watch?;
        Ok(StepInfo { step: self.step, time: self.time, dt, rebuilt })
    }

    /// The hourglass F of the coming half step, formed by the pair pass, and every
    /// [`hourglass_renewal`](SolidParams::hourglass_renewal) steps the reference renewed
    /// (X = x, F = I).
    fn advance_hourglass(&mut self) {
        if self.params.hourglass == 0.0 {
            return;
        }
        let (rates, x) = (&self.rates, &self.p.x);
        let renew = self.step % self.params.hourglass_renewal.max(1) == 0;
        self.hourglass.par_iter_mut().enumerate().with_min_len(self.params.par.min_len(1024)).for_each(|(i, h)| {
            if renew {
                *h = HourglassRef::at(x[i]);
            } else {
                h.set_f(&rates[i].f_next);
            }
        });
    }

    fn predict(&mut self, half: f64) {
        let par = self.params.par;
        if let Some(th) = self.thermal.as_mut() {
            th.predict(&self.p, half);
        }
        let p = &self.p;
        let rates = &self.rates;
        let (el, eps_a) = (&self.material.elastic, self.params.artificial_stress);
        let (vb, has_wall) = (self.wall_velocity, self.has_wall);
        (&mut self.xh[..], &mut self.vh[..], &mut self.rhoh[..], &mut self.vol[..], &mut self.terms[..])
            .into_par_iter()
            .enumerate()
            .with_min_len(par.min_len(1))
            .with_max_len(TASK_LEN)
            .for_each(|(i, (xh, vh, rh, vol, terms))| {
                let r = &rates[i];
                if p.flags[i] & flags::CLAMPED != 0 {
                    *xh = p.x0[i];
                    *vh = Vector2::zeros();
                } else if has_wall && p.flags[i] & flags::WALL != 0 {
                    *xh = p.x[i] + vb * half;
                    *vh = vb;
                } else {
                    *xh = p.x[i] + r.dx * half;
                    *vh = p.v[i] + r.dv * half;
                }
                *rh = p.rho[i] + r.drho * half;
                // The half-step deviator, formed again with the same bits by the pair pass.
                let sh = p.s[i].add_scaled(&r.ds, half);
                // The half-step volume V = m / ρ, for the pair passes and the heat.
                *vol = p.mass[i] / *rh;
                *terms = StressTerms::of(el, eps_a, *xh, *vh, *rh, &sh);
            });
    }

    /// Contact, then the neighbours at the half-step positions fused with the pair pass
    /// (kinematics and momentum), then the heat. The pairs are kept in the neighbour list
    /// when the thermal model refreshes (it reads them there), with `keep_neighbours`, or
    /// when `always_store`. Returns whether the neighbour candidates were rebuilt.
    fn rates(
        &mut self,
        ext: &mut dyn ExternalForces,
        t: f64,
        clock: &mut std::time::Instant,
        always_store: bool,
    ) -> bool {
        let refresh = self.thermal.is_some() && self.step % self.conduction_every == 0;
        let hourglass = self.params.hourglass > 0.0;
        let store = always_store || self.keep_neighbours || refresh || hourglass;
        // The contact forces read no neighbours and write nothing the pair pass reads
        // except the external force, which it adds to the acceleration.
        ext.apply(t, self.dt, &self.xh, &self.vh, &mut self.p, self.params.par);
        if self.has_wall {
            // The wall moves with the body: no contact with it.
            let p = &mut self.p;
            for i in 0..p.len() {
                if p.flags[i] & flags::WALL != 0 {
                    (p.f_ext[i], p.f_fric[i], p.contact[i]) = (Vector2::zeros(), Vector2::zeros(), 0);
                }
            }
        }
        let complete = self.params.contact_completion && self.collect_contacts();
        lap(clock, &mut self.times.contact);
        let rebuilt = self.pair_pass(store);
        if complete {
            self.complete_contact_kernels();
        }
        if hourglass {
            self.hourglass_pass();
        }
        self.nl_fresh = store;
        lap(clock, &mut self.times.pairs);
        if let Some(th) = self.thermal.as_mut() {
            self.thermal_flows = th.rates(&self.p, &self.xh, &self.vol, &self.rhoh, &mut self.nl, t, refresh);
        }
        lap(clock, &mut self.times.thermal);
        rebuilt
    }

    /// The hourglass force over the rows the pair pass stored (half-step positions), added
    /// to each particle's acceleration after the pair terms, and the F of the next half
    /// step fitted to the neighbours' pair vectors a step on, x_ij + Δt (v_j − v_i) (where
    /// the fit fails, F is kept). Each particle sums its own row in order: the same bits on
    /// any number of threads.
    fn hourglass_pass(&mut self) {
        let (nl, xh, vh, vol, refs) = (&self.nl, &self.xh, &self.vh, &self.vol, &self.hourglass);
        let (dt, rhoh) = (self.dt, &self.rhoh);
        let scale = -0.5 * self.params.hourglass * self.material.elastic.young;
        let par = self.params.par;
        self.rates.par_iter_mut().enumerate().with_min_len(par.min_len(256)).with_max_len(TASK_LEN).for_each(
            |(i, out)| {
                let (xi, fi) = (refs[i].x(), refs[i].f());
                let (mut sum, mut a, mut b) = (Vector2::zeros(), [0.0; 3], [[0.0; 2]; 2]);
                for pr in nl.neighbours(i) {
                    let j = pr.j();
                    let fj = refs[j].f();
                    // X_ij = X_j − X_i, its image under F̄ = ½ (F_i + F_j), and δ_ij |x_ij| =
                    // (F̄ X_ij − x_ij) · x_ij: then δ_ij e_ij = δ_ij |x_ij| x_ij / |x_ij|².
                    let q = refs[j].x() - xi;
                    let f = |r: usize, c: usize| 0.5 * (fi[r][c] + fj[r][c]);
                    let pred = Vector2::new(f(0, 0) * q.x + f(0, 1) * q.y, f(1, 0) * q.x + f(1, 1) * q.y);
                    let x = xh[j] - xh[i];
                    let wv = pr.w * vol[j];
                    let dr = (pred.x - x.x) * x.x + (pred.y - x.y) * x.y;
                    sum += x * (dr * wv / (x.norm_squared() * q.norm_squared()));
                    let next = x + (vh[j] - vh[i]) * dt;
                    (a[0], a[1], a[2]) = (a[0] + wv * q.x * q.x, a[1] + wv * q.x * q.y, a[2] + wv * q.y * q.y);
                    for (r, n) in [next.x, next.y].into_iter().enumerate() {
                        b[r][0] += wv * n * q.x;
                        b[r][1] += wv * n * q.y;
                    }
                }
                out.hg = sum * (scale / rhoh[i]);
                out.dv += out.hg;
                out.f_next = fitted_gradient(a, b).unwrap_or(fi);
            },
        );
    }

    /// The contacts of this step into `contacts`, in index order: the particles the
    /// external forces push (f_ext − f_fric ≠ 0). Returns whether there are any.
    fn collect_contacts(&mut self) -> bool {
        let p = &self.p;
        self.contacts.clear();
        for i in 0..p.len() {
            if is_pushed(p, i) {
                self.contacts.push(i as u32);
            }
        }
        !self.contacts.is_empty()
    }

    /// The contact completion, after the pair pass (`docs/model.md`, "Contact and
    /// friction"). A particle k near the face but not touching it has a kernel the face
    /// cuts: the particles missing beyond the face would add, along the face normal n
    /// (the contacts' normals, kernel-weighted), Γ′ = −n (n · Γ_k) to Γ_k = Σ_j m_j ∇W_kj.
    /// They are taken as k's mirror image through the contacts: k's stress, and the
    /// velocity 2 v̄_c − v_k (v̄_c the contacts' velocity, weighted by W_kc). Along the
    /// face, that adds the force F_k = 2 m_k (A_k · Γ′)_t (A = σ/ρ²) to k and takes it
    /// from the contacts in proportion to W_kc, and adds δL_k = (2 n · Γ_k / ρ_k)
    /// (v_k − v̄_c)_t ⊗ n to k's velocity gradient, both times the weight of
    /// [`behind_contacts`]. The forces sum to zero and the stress power of δL_k is minus
    /// the work of F_k, so energy is conserved.
    fn complete_contact_kernels(&mut self) {
        let (p, terms, xh, search, kernel) = (&self.p, &self.terms, &self.xh, &self.search, &self.kernel);
        let (g_mod, rho0) = (self.material.elastic.shear_modulus(), self.material.elastic.density);
        let reach = self.kernel.support_radius();
        let (near, near_list, rates) = (&mut self.near, &mut self.near_list, &mut self.rates);
        // The particles behind the contacts, in the order the contacts' rows meet them.
        // They are few (a layer or two along the contact), so the pass runs in one
        // thread, in that order, and its sums are the same on any number of threads.
        near_list.clear();
        for &c in &self.contacts {
            search.with_row(xh, kernel, c as usize, |row| {
                for pr in row.pairs() {
                    let k = pr.j();
                    if !near[k] && !is_pushed(p, k) && p.flags[k] & (flags::WALL | flags::CLAMPED) == 0 {
                        near[k] = true;
                        near_list.push(k as u32);
                    }
                }
            });
        }
        for &k in near_list.iter() {
            let k = k as usize;
            near[k] = false;
            let tk = &terms[k];
            search.with_row(xh, kernel, k, |row| {
                let (mut gamma, mut nsum, mut vsum, mut xsum, mut wsum) =
                    (Vector2::zeros(), Vector2::zeros(), Vector2::zeros(), Vector2::zeros(), 0.0);
                for pr in row.pairs() {
                    let j = pr.j();
                    gamma += (xh[j] - xh[k]) * (pr.f * p.mass[j]);
                    if is_pushed(p, j) {
                        let f_n = p.f_ext[j] - p.f_fric[j];
                        nsum += f_n * (pr.w / f_n.norm());
                        vsum += terms[j].v() * pr.w;
                        xsum += xh[j] * pr.w;
                        wsum += pr.w;
                    }
                }
                let norm = nsum.norm();
                if wsum == 0.0 || norm == 0.0 {
                    return;
                }
                let n = nsum / norm;
                let g = n.dot(&gamma);
                if g <= 0.0 {
                    return;
                }
                // How far k lies behind its contacts, in particle widths: a particle of the
                // contacts' own layer (one the face has just let go) is not behind them, and
                // beyond the kernel's reach from the face nothing is cut off.
                let width = (p.mass[k] / tk.rho()).sqrt();
                let depth = n.dot(&(xh[k] - xsum / wsum)) / width;
                let s = behind_contacts(depth, reach / width);
                if s == 0.0 {
                    return;
                }
                let g = g * s;
                let a = tk.a();
                // The shear part of the traction: the contact's normal force is the penalty's.
                let an = Vector2::new(a[0] * n.x + a[2] * n.y, a[2] * n.x + a[1] * n.y);
                let force = (an - n * n.dot(&an)) * (-2.0 * p.mass[k] * g);
                let dv = tk.v() - vsum / wsum;
                let dv_t = (dv - n * n.dot(&dv)) * (2.0 * g / tk.rho());
                let dl = [[dv_t.x * n.x, dv_t.x * n.y], [dv_t.y * n.x, dv_t.y * n.y]];
                // The rate is linear in L at the given stress, and δL has no trace: the
                // pressure drops out of the stress rebuilt from A.
                let rho2 = tk.rho() * tk.rho();
                let s = Deviator { xx: a[0] * rho2, yy: a[1] * rho2, zz: 0.0, xy: a[2] * rho2 };
                rates[k].ds = rates[k].ds.add_scaled(&s.jaumann_rate(dl, g_mod, rho0 / tk.rho()), 1.0);
                rates[k].dv += force / p.mass[k];
                for pr in row.pairs() {
                    let c = pr.j();
                    if is_pushed(p, c) {
                        rates[c].dv -= force * (pr.w / (wsum * p.mass[c]));
                    }
                }
            });
        }
    }

    fn pair_pass(&mut self, store: bool) -> bool {
        let n = self.params.artificial_stress_exponent;
        // The usual exponent as a constant, so that its powers unroll (the same products).
        match n {
            4 => self.pair_pass_with(|w| powi(w, 4), store),
            _ if n < 0 => self.pair_pass_with(|w| f64x4::splat(1.0) / powi(w, n.unsigned_abs()), store),
            _ => self.pair_pass_with(|w| powi(w, n.unsigned_abs()), store),
        }
    }

    /// The neighbour search, each row followed at once (while it and the neighbours' data
    /// are in cache) by the particle's rates: velocity gradient (with its Randles–Libersky
    /// matrix if corrected), continuity, Jaumann rate, XSPH, then the momentum equation.
    /// `f_n(w) = (W/W(Δx))^n` is given as a function of W/W(Δx), four lanes at a time.
    /// With `store` the rows are kept in the neighbour list. Otherwise the search passes only
    /// the kept neighbours' indices and the pass forms each pair's W and F from the r² it
    /// computes for the artificial viscosity (the same pairs and bits; with the corrected
    /// gradient, which needs the pairs twice, each row is formed in a buffer and dropped).
    /// Returns whether the candidates were rebuilt.
    fn pair_pass_with(&mut self, f_n: impl Fn(f64x4) -> f64x4 + Sync, store: bool) -> bool {
        let (vol, p, terms) = (&self.vol, &self.p, &self.terms);
        let half_dt = 0.5 * self.dt;
        let g = self.material.elastic.shear_modulus();
        let rho0 = self.material.elastic.density;
        let prm = &self.params;
        let corrected = prm.corrected_velocity_gradient;
        let h = prm.h();
        let eta2h2 = prm.av_eta * prm.av_eta * h * h;
        let inv_wdx = 1.0 / self.w_dx;
        let use_as = prm.artificial_stress > 0.0;
        let has_wall = self.has_wall;
        let (load, loaded) = (self.body_force, self.body_force != Vector2::zeros());
        let xh = &self.xh;
        let kernel = &self.kernel;
        // Particle i's neighbours `js` (`len` of them, padded to fours), with their W and F
        // from `row` if given, otherwise formed here from the r² of the pair terms (the
        // same function of the same bits as the search's).
        let body = |i: usize, js: &[u32], len: usize, row: Option<swarf_kernel::Row<'_>>, out: &mut Rates| {
            // One loop over the row, four pairs at a time in the lanes of an f64x4: each
            // lane computes exactly the scalar pair terms. Each sum has four partial sums,
            // one a lane (pairs 0, 4, 8, … in lane 0), added as (s0 + s1) + (s2 + s3) at the
            // end of the row: an order fixed by the row alone, on any number of threads. A
            // short last group repeats its last pair in the lanes it does not fill, and
            // those lanes add zero.
            let ti = &terms[i];
            let (xi, vi, rho_i) = (ti.x(), ti.v(), ti.rho());
            // L = Σ_j (v_j − v_i) ⊗ r_ji m_j F_ij / ρ_i by entry (each product of the outer
            // product added to its own sum, negated as for XSPH): the weights m_j/ρ_i make
            // it the adjoint of the momentum equation's stress term. Where the
            // Randles–Libersky matrix corrects it, V_j, the weights of that matrix.
            let mut lgv = [[f64x4::splat(0.0); 2]; 2];
            // The momentum equation (a_x, a_y, the viscous and the artificial-stress power),
            // and XSPH, Σ_j (v_j − v_i) m_j / ρ̄_ij W_ij (v_j − v_i is the negated v_ij,
            // exactly, so the terms are subtracted).
            let [mut accx, mut accy, mut pwv, mut asv, mut xsx, mut xsy] = [f64x4::splat(0.0); 6];
            let splat = f64x4::splat;
            let (ai, ri) = (ti.a().map(splat), ti.r().map(splat));
            let (vix, viy, xix, xiy) = (splat(vi.x), splat(vi.y), splat(xi.x), splat(xi.y));
            let (rho_i2, ci2, h2, eta2, half) = (splat(rho_i), splat(ti.c()), splat(h), splat(eta2h2), splat(0.5));
            let (alpha, beta, zero) = (splat(-prm.av_alpha), splat(prm.av_beta), splat(0.0));
            for (g, js) in js.chunks_exact(4).enumerate() {
                let jl: [usize; 4] = std::array::from_fn(|l| js[l] as usize);
                let k = jl.map(|j| &terms[j]);
                // The records' rows, transposed: lane l of field c is neighbour l's value.
                let [t0, t1, t2] = [0, 1, 2].map(|row| f64x4::transpose(k.map(|k| f64x4::new(k.rows[row]))));
                let (aj, rj, cj, rho_j) = ([t0[0], t0[1], t0[2]], [t0[3], t1[0], t1[1]], t1[2], t1[3]);
                let mut t = [0, 1, 2].map(|c| ai[c] + aj[c]);
                let (vx_, vy_) = (vix - t2[2], viy - t2[3]);
                let (rx, ry) = (t2[0] - xix, t2[1] - xiy);
                let r2 = rx * rx + ry * ry;
                let (w, f) = match row {
                    Some(row) => {
                        let k = 4 * g;
                        (
                            f64x4::new(row.w()[k..k + 4].try_into().unwrap()),
                            f64x4::new(row.f()[k..k + 4].try_into().unwrap()),
                        )
                    }
                    None => kernel.w_f_x4(r2.sqrt()),
                };
                let (gx, gy) = (rx * f, ry * f);
                let mj = f64x4::new(jl.map(|j| p.mass[j]));
                let vf = if corrected { f64x4::new(jl.map(|j| vol[j])) } else { mj } * f;
                let (gvx, gvy) = (rx * vf, ry * vf);
                let live = f64x4::new([0.0, 1.0, 2.0, 3.0]).simd_lt(splat((len - 4 * g) as f64));
                let lv = [[vx_ * gvx, vx_ * gvy], [vy_ * gvx, vy_ * gvy]];
                let mut as_term = zero;
                if use_as {
                    let fn_ = f_n(w * splat(inv_wdx));
                    let r = [0, 1, 2].map(|c| fn_ * (ri[c] + rj[c]));
                    for c in 0..3 {
                        t[c] += r[c];
                    }
                    let (fx, fy) = (r[0] * gx + r[2] * gy, r[2] * gx + r[1] * gy);
                    as_term = half * mj * (vx_ * fx + vy_ * fy);
                }
                // Artificial viscosity where the pair approaches: v_ij · x_ij < 0. Without a
                // branch: a receding pair has μ = 0 and so Π = 0 exactly.
                let vx = (-(vx_ * rx + vy_ * ry)).fast_min(zero);
                let mu = h2 * vx / (r2 + eta2);
                let cbar = half * (ci2 + cj);
                let rbar = half * (rho_i2 + rho_j);
                let sx = mj / rbar * w;
                let (xx, xy) = (vx_ * sx, vy_ * sx);
                let pi = (alpha * cbar * mu + beta * mu * mu) / rbar;
                t[0] -= pi;
                t[1] -= pi;
                let (ax, ay) = ((t[0] * gx + t[2] * gy) * mj, (t[2] * gx + t[1] * gy) * mj);
                let pw = half * mj * pi * (vx_ * gx + vy_ * gy);
                accx += live.bitselect(ax, zero);
                accy += live.bitselect(ay, zero);
                pwv += live.bitselect(pw, zero);
                asv += live.bitselect(as_term, zero);
                xsx -= live.bitselect(xx, zero);
                xsy -= live.bitselect(xy, zero);
                for a in 0..2 {
                    for b in 0..2 {
                        lgv[a][b] -= live.bitselect(lv[a][b], zero);
                    }
                }
            }
            let hs = |v: f64x4| {
                let [s0, s1, s2, s3] = v.to_array();
                (s0 + s1) + (s2 + s3)
            };
            let acc = Vector2::new(hs(accx), hs(accy));
            let xsph = Vector2::new(hs(xsx), hs(xsy));
            let (power, as_power) = (hs(pwv), hs(asv));
            let lg = lgv.map(|r| r.map(hs));
            let mut l = nalgebra::Matrix2::new(lg[0][0], lg[0][1], lg[1][0], lg[1][1]);
            if corrected {
                let row = row.expect("the corrected gradient is formed from the rows with their kernel values");
                l *= rl_matrix(xh, vol, i, row.pairs(), DEFAULT_MIN_RCOND).m_inv_t.transpose();
            } else {
                l /= rho_i;
            }
            let la = [[l[(0, 0)], l[(0, 1)]], [l[(1, 0)], l[(1, 1)]]];
            out.drho = -rho_i * (la[0][0] + la[1][1]);
            // The half-step deviator of the predictor, from the last step's rate (still in
            // `out`), before the new rate replaces it.
            let sh = p.s[i].add_scaled(&out.ds, half_dt);
            out.ds = sh.jaumann_rate(la, g, rho0 / rho_i);

            // A particle the contact pushes moves with its own velocity: the penalty force
            // then does the same work on its momentum as its spring stores (XSPH there
            // would carry it into the tool with no work done).
            out.dx = if p.flags[i] & flags::CLAMPED != 0 {
                Vector2::zeros()
            } else if has_wall && p.flags[i] & flags::WALL != 0 {
                vi
            } else if p.f_ext[i] != Vector2::zeros() {
                vi
            } else {
                vi + xsph * prm.xsph
            };
            out.dv = acc + p.f_ext[i] / p.mass[i];
            if loaded {
                out.dv += load;
            }
            out.av_power = power * p.mass[i];
            out.as_power = as_power * p.mass[i];
        };
        let row_pass = |i: usize, row: swarf_kernel::Row<'_>, out: &mut Rates| {
            body(i, row.kept().j(), row.kept().len(), Some(row), out)
        };
        if store {
            self.search.update_with(xh, kernel, prm.par, &mut self.nl, &mut self.rates, &row_pass)
        } else {
            let rebuilt = self.search.prepare(xh, prm.par);
            if corrected {
                self.search.visit_rows(xh, kernel, prm.par, &mut self.rates, &row_pass);
            } else {
                let kept_pass =
                    |i: usize, kept: swarf_kernel::Kept<'_>, out: &mut Rates| body(i, kept.j(), kept.len(), None, out);
                self.search.visit_kept(xh, prm.par, &mut self.rates, &kept_pass);
            }
            rebuilt
        }
    }

    /// The corrector, the workpiece's temperatures, the return to the yield surface and the
    /// clamps, in one pass over the particles (each particle's own state only).
    fn integrate(&mut self, dt: f64) -> Result<(), StepError> {
        let rates_of = &self.rates;
        let mat = &self.material;
        let g = mat.elastic.shear_modulus();
        let flow = mat.flow;
        let plastic = self.params.plasticity;
        let heat_scale = if self.adiabatic { mat.taylor_quinney / mat.specific_heat } else { 0.0 };
        let chi = mat.taylor_quinney;
        let rates = self.thermal.as_ref().map(|th| th.work_rates());
        let bounds = Bounds::of(&self.params, mat.elastic.density);
        let update = PointStep { dt, plastic, g, flow: &flow, chi, heat_scale, rho0: mat.elastic.density };
        let p = &mut self.p;
        let (x0, fl) = (&p.x0, &p.flags);
        let (vb, has_wall) = (self.wall_velocity, self.has_wall);
        (
            &mut p.x[..],
            &mut p.v[..],
            &mut p.rho[..],
            &mut p.s[..],
            &mut p.eps_p[..],
            &mut p.eps_dot[..],
            &mut p.temp[..],
            &mut p.q_plastic[..],
            &mut self.plastic_power[..],
            &mut self.failed[..],
            &mut self.hardening[..],
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(self.params.par.min_len(256))
            .with_max_len(TASK_LEN)
            .for_each(|(i, (x, v, rho, s, eps, rate, temp, q, power, failed, cache))| {
                let d = &rates_of[i];
                *x += d.dx * dt;
                *v += d.dv * dt;
                let heat_rate = rates.map(|r| r[i]);
                *failed = match update.apply(d.drho, &d.ds, heat_rate, rho, s, eps, rate, temp, q, power, cache) {
                    Ok(_) => 0,
                    // The trial state is kept, so the error can be reproduced below.
                    Err(()) => RETURN_FAILED,
                };
                if fl[i] & flags::CLAMPED != 0 {
                    *x = x0[i];
                    *v = Vector2::zeros();
                } else if has_wall && fl[i] & flags::WALL != 0 {
                    // Moved by Δt v_b through `dx`; its velocity stays the body's.
                    *v = vb;
                }
                // The watchdog's test, on the state just written (read by `watchdog`).
                if *failed == 0 && bounds.violated(*x, *v, *rho, s) {
                    *failed = UNSTABLE;
                }
            });
        // Report the first failing particle, whatever the thread count.
        if let Some(i) = self.failed.iter().position(|&f| f == RETURN_FAILED) {
            let p = &self.p;
            let fresh = &mut HardeningCache::default();
            let source = radial_return_model(p.s[i], p.eps_p[i], p.temp[i], dt, g, &flow, p.eps_dot[i], fresh)
                .expect_err("the radial return is deterministic: it failed here a moment ago");
            return Err(StepError::RadialReturn { step: self.step, time: self.time, particle: p.id[i], source });
        }
        Ok(())
    }

    /// The force the other particles exert on particle `i` at the last half step, the sum of
    /// its pair terms (stress, artificial viscosity and stress, hourglass) [N m⁻¹]:
    /// m_i (a_i − f_ext,i / m_i − g). On a wall particle it is a force on the external
    /// body; its pairs with other wall particles cancel over the wall.
    pub fn pair_force(&self, i: usize) -> Vector2<f64> {
        (self.rates[i].dv - self.body_force) * self.p.mass[i] - self.p.f_ext[i]
    }

    /// The energies now: the kinetic and elastic energy of the current state, summed over
    /// a tree fixed by the particle count, and the integrals of the run so far.
    pub fn energies(&self) -> Energies {
        let el = self.material.elastic;
        let g = el.shear_modulus();
        let (p, has_wall) = (&self.p, self.has_wall);
        // A wall particle's motion is the external body's, and so is its kinetic energy.
        let energy = |i: usize, wall: bool| {
            [
                if wall { 0.0 } else { 0.5 * p.mass[i] * p.v[i].norm_squared() },
                p.mass[i] / p.rho[i] * p.s[i].energy_density(g, el.density / p.rho[i])
                    + p.mass[i] * el.pressure_energy(p.rho[i]),
            ]
        };
        // Without wall particles the pass is the one without the test (`wall` folds away).
        let [kinetic, elastic] = if has_wall {
            fixed_sum(p.len(), self.params.par, |i| energy(i, p.flags[i] & flags::WALL != 0))
        } else {
            fixed_sum(p.len(), self.params.par, |i| energy(i, false))
        };
        Energies { kinetic, elastic, ..self.energy }
    }

    /// Adds the step's dissipation and work to the energy integrals; `vb` is the velocity
    /// of the body that exerts the external forces.
    fn accumulate_energies(&mut self, dt: f64, vb: Vector2<f64>) {
        let (p, rates, pp, vh, g) = (&self.p, &self.rates, &self.plastic_power, &self.vh, self.body_force);
        let has_wall = self.has_wall;
        // One pass, summed over a tree fixed by the particle count (the same bits on any
        // number of threads). The forces from outside the body do work at the step's mean
        // velocity (v_n + v_{n+1})/2, which makes the change of kinetic energy exactly the
        // work of all forces: what the penalty springs do differently from a continuous
        // spring then shows in their own line, not in the residual.
        let powers = |i: usize, wall: bool| {
            // Friction acts where a contact force does (a particle apart from the body may
            // keep its friction force as the memory of its next contact).
            let f = p.f_ext[i];
            let f_t = if f != Vector2::zeros() { p.f_fric[i] } else { Vector2::zeros() };
            let f_n = f - f_t;
            let clamped = p.flags[i] & flags::CLAMPED != 0;
            let v = if clamped {
                Vector2::zeros()
            } else if wall {
                vb
            } else {
                p.v[i] - rates[i].dv * (0.5 * dt)
            };
            let xdot = rates[i].dx;
            // A wall particle keeps the body's velocity against the pair forces F_w on it:
            // the body does −F_w · v_b on the particles through it (it feels no load).
            let (f_body, load) = if wall {
                let f_w = (rates[i].dv - g) * p.mass[i];
                (-f_w.dot(&vb), 0.0)
            } else {
                (f.dot(&vb), p.mass[i] * g.dot(&v))
            };
            [
                rates[i].av_power,
                pp[i][0] * p.mass[i],
                pp[i][1] * p.mass[i],
                if wall { f_body } else { f.dot(&v) },
                rates[i].as_power,
                f_body,
                load,
                -f_t.dot(&(v - vb)),
                -f_n.dot(&(xdot - vb)) - f_n.dot(&(v - vh[i])),
                f_n.dot(&(xdot - vh[i])),
                p.mass[i] * rates[i].hg.dot(&v),
            ]
        };
        // Without wall particles the pass is the one without the test (`wall` folds away).
        let sums = if has_wall {
            fixed_sum(p.len(), self.params.par, |i| powers(i, p.flags[i] & flags::WALL != 0))
        } else {
            fixed_sum(p.len(), self.params.par, |i| powers(i, false))
        };
        let e = &mut self.energy;
        let lines = [
            &mut e.viscous,
            &mut e.plastic_work,
            &mut e.plastic_dissipation,
            &mut e.external_work,
            &mut e.artificial_stress_work,
            &mut e.body_work,
            &mut e.load_work,
            &mut e.friction,
            &mut e.contact_spring,
            &mut e.xsph,
            &mut e.hourglass_work,
        ];
        for (line, power) in lines.into_iter().zip(sums) {
            *line += power * dt;
        }
    }

    /// The first particle the integration found non-finite, too dense or too light, or
    /// outside the domain, as an error with the reason.
    fn watchdog(&self) -> Result<(), StepError> {
        let p = &self.p;
        // The bounds the integration tested, for the message.
        let b = Bounds::of(&self.params, self.material.elastic.density);
        let (lo, hi) = b.rho;
        let reason = |i: usize| -> Option<String> {
            if !(p.x[i].iter().all(|c| c.is_finite()) && p.v[i].iter().all(|c| c.is_finite())) {
                Some(format!("has a non-finite position {:?} or velocity {:?}", p.x[i].as_slice(), p.v[i].as_slice()))
            } else if !(p.rho[i].is_finite() && p.s[i].is_finite()) {
                Some(format!("has a non-finite density {} or stress {:?}", p.rho[i], p.s[i]))
            } else if p.rho[i] < lo || p.rho[i] > hi {
                Some(format!("has density {:.6e} kg/m³, outside [{lo:.6e}, {hi:.6e}]", p.rho[i]))
            } else if (0..2).any(|c| p.x[i][c] < b.min[c] || p.x[i][c] > b.max[c]) {
                Some(format!("left the domain at {:?}", p.x[i].as_slice()))
            } else {
                None
            }
        };
        // The first bad particle by index, whatever the thread count: the integration
        // flagged every particle that fails `Bounds::violated`.
        match self.failed.iter().position(|&f| f == UNSTABLE) {
            Some(i) => {
                let reason = reason(i).unwrap_or_else(|| "failed the watchdog".into());
                Err(StepError::Unstable { step: self.step, time: self.time, particle: p.id[i], reason })
            }
            None => Ok(()),
        }
    }

    /// The smallest distance between two neighbouring particles of the last step \[m\], if
    /// it stored its [`neighbours`](Self::neighbours).
    pub fn min_pair_distance(&self) -> Option<f64> {
        // The workpiece's rows (after a thermal refresh the tool's follow them).
        let nl = self.neighbours()?;
        Some(
            (0..self.p.len())
                .flat_map(|i| nl.neighbours(i).iter().map(move |p| nl.r(i, p)))
                .fold(f64::INFINITY, f64::min),
        )
    }
}

/// `Solid::failed`: the radial return failed for the particle.
const RETURN_FAILED: u8 = 1;
/// `Solid::failed`: the particle fails the watchdog's bounds.
const UNSTABLE: u8 = 2;

/// What the watchdog accepts of a particle: a finite state, ρ within the density bounds
/// \[kg m⁻³\], a position inside the domain \[m\].
#[derive(Clone, Copy)]
struct Bounds {
    rho: (f64, f64),
    min: Vector2<f64>,
    max: Vector2<f64>,
}

impl Bounds {
    fn of(prm: &SolidParams, rho0: f64) -> Self {
        Self {
            rho: (prm.density_bounds.0 * rho0, prm.density_bounds.1 * rho0),
            min: prm.domain_min,
            max: prm.domain_max,
        }
    }

    #[inline]
    fn violated(&self, x: Vector2<f64>, v: Vector2<f64>, rho: f64, s: &Deviator) -> bool {
        let finite = x.iter().chain(v.iter()).all(|c| c.is_finite()) && rho.is_finite() && s.is_finite();
        !finite || rho < self.rho.0 || rho > self.rho.1 || (0..2).any(|c| x[c] < self.min[c] || x[c] > self.max[c])
    }
}

/// x to the power n by binary powering: the products of the library's f64::powi in the
/// same order (so the same bits), inlined where powi is a call; on an `f64x4`, the same
/// products lane by lane.
#[inline(always)]
fn powi<T: Copy + std::ops::MulAssign + From<f64>>(mut x: T, mut n: u32) -> T {
    let mut r = T::from(1.0);
    loop {
        if n & 1 == 1 {
            r *= x;
        }
        n >>= 1;
        if n == 0 {
            return r;
        }
        x *= x;
    }
}

/// Gray, Monaghan & Swift (2001): for each positive principal stress σ' of the in-plane
/// stress `sig` = (xx, yy, xy), R' = −k σ' with k = ε_A / ρ², rotated back to x, y.
#[inline]
fn artificial_stress(sig: [f64; 3], k: f64) -> [f64; 3] {
    if k == 0.0 {
        return [0.0; 3];
    }
    let mean = 0.5 * (sig[0] + sig[1]);
    let half_diff = 0.5 * (sig[0] - sig[1]);
    let rad = (half_diff * half_diff + sig[2] * sig[2]).sqrt();
    let (s1, s2) = (mean + rad, mean - rad);
    let r1 = if s1 > 0.0 { -k * s1 } else { 0.0 };
    let r2 = if s2 > 0.0 { -k * s2 } else { 0.0 };
    // Principal direction of s1 at angle φ with cos 2φ = (σ_xx − σ_yy)/2 / rad and
    // sin 2φ = σ_xy / rad; R = r1 e1⊗e1 + r2 e2⊗e2 in terms of 2φ. Isotropic stress:
    // r1 = r2 and R = r1 I.
    let (cos2, sin2) = if rad > 0.0 { (half_diff / rad, sig[2] / rad) } else { (1.0, 0.0) };
    let (mean_r, half_r) = (0.5 * (r1 + r2), 0.5 * (r1 - r2));
    [mean_r + half_r * cos2, mean_r - half_r * cos2, half_r * sin2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powi_matches_the_library() {
        for x in [0.0f64, 0.37, 1.0, 1.9, 1e-3, 123.4] {
            for n in 0..9 {
                let (xb, nb) = (std::hint::black_box(x), std::hint::black_box(n as i32));
                assert_eq!(powi(x, n).to_bits(), xb.powi(nb).to_bits(), "{x}^{n}");
                // The lanes of the pair pass: the scalar's bits in each.
                let lanes = powi(f64x4::new([x, 0.5 * x, x, 2.0 * x]), n).to_array();
                assert_eq!(lanes.map(f64::to_bits), [x, 0.5 * x, x, 2.0 * x].map(|y| powi(y, n).to_bits()));
            }
        }
    }

    /// The rates of `new` (for the first predictor) see the initial state: a uniform
    /// expansion v = ε̇ x gives dρ/dt = −2 ρ ε̇ inside the block, and the initial pressure
    /// of a compressed block accelerates its edge outwards.
    #[test]
    fn the_first_rates_see_the_initial_state() {
        let mat = swarf_material::presets::ti6al4v();
        let dx = 7.5e-6;
        let n = 16;
        let mut p = Particles::default();
        p.add_lattice(Vector2::zeros(), [n, n], dx, mat.elastic.density, 300.0, |_| true);
        let rate = 1e3;
        let centre = Vector2::repeat(0.5 * (n - 1) as f64 * dx);
        for i in 0..p.len() {
            p.v[i] = (p.x[i] - centre) * rate;
            p.rho[i] *= 1.001;
        }
        let s = Solid::new(p, mat, SolidParams::standard(dx));
        let rho0 = mat.elastic.density * 1.001;
        let mut inside = 0;
        for i in 0..s.p.len() {
            let d = s.p.x[i] - centre;
            if d.abs().max() < 3.0 * dx {
                inside += 1;
                let expected = -2.0 * rho0 * rate;
                let got = s.rates[i].drho;
                assert!((got - expected).abs() < 1e-2 * expected.abs(), "dρ/dt at {i}: {got} against {expected}");
            }
            if d.x > (0.5 * (n - 1) as f64 - 0.5) * dx {
                assert!(s.rates[i].dv.x > 0.0, "the right edge at {i} is pushed out: {}", s.rates[i].dv.x);
            }
        }
        assert!(inside > 10);
    }

    /// The pair pass (four pairs per lane operation) against the momentum equation, XSPH,
    /// the velocity gradient, continuity and the Jaumann rate of `docs/model.md`, each
    /// evaluated one pair at a time and summed in the pass's four parts, to the bit: a
    /// block sheared and squeezed for a few steps, so that stresses, artificial stress and
    /// approaching and receding pairs all occur.
    #[test]
    fn pair_pass_has_the_bits_of_the_pair_by_pair_sums_in_four_parts() {
        // Without the hourglass stiffness (the rows formed and dropped) and with it (the
        // rows stored for its own pass).
        for hourglass in [0.0, HOURGLASS] {
            pair_pass_bits(hourglass);
        }
    }

    fn pair_pass_bits(hourglass: f64) {
        let mat = swarf_material::presets::ti6al4v();
        let dx = 7.5e-6;
        let (nx, ny) = (15, 12);
        let mut p = Particles::default();
        p.add_lattice(Vector2::zeros(), [nx, ny], dx, mat.elastic.density, 300.0, |_| true);
        for i in 0..p.len() {
            let (sx, sy) = (p.x[i].x / (nx as f64 * dx), p.x[i].y / (ny as f64 * dx));
            p.v[i] = Vector2::new(3.0 * sy - 1.5, 0.7 - 2.0 * sx);
        }
        let params = SolidParams { artificial_stress: ARTIFICIAL_STRESS, hourglass, ..SolidParams::standard(dx) };
        let mut s = Solid::new(p, mat, params);
        for _ in 0..29 {
            s.step().expect("a stable step");
        }
        // The deviator and its rate that the last pass starts from.
        let (s_before, ds_before): (Vec<Deviator>, Vec<Deviator>) =
            (s.p.s.clone(), s.rates.iter().map(|r| r.ds).collect());
        let hg_before = s.hourglass.clone();
        // The last step takes the path of most steps (the rows not stored, the kernel formed
        // in the pass); the reference takes its pairs from a fresh search at the same
        // half-step positions.
        s.step().expect("a stable step");
        assert_eq!(s.nl_fresh, hourglass > 0.0, "the last pass stored its rows only for the hourglass pass");
        let mut nl = NeighbourList::new();
        NeighbourSearch::new(s.kernel.support_radius(), 0.0).update(&s.xh, &s.kernel, Par::Seq, &mut nl);
        // The inputs of the last pair pass are still in place: recompute it.
        let (nl, vh, rhoh, kin, p, prm, vol) = (&nl, &s.vh, &s.rhoh, &s.terms, &s.p, &s.params, &s.vol);
        let g = s.material.elastic.shear_modulus();
        let (h, inv_wdx) = (prm.h(), 1.0 / s.w_dx);
        let eta2h2 = prm.av_eta * prm.av_eta * h * h;
        let x = nl.positions();
        let (mut viscous_pairs, mut stressed_pairs) = (0, 0);
        let hg_scale = -0.5 * prm.hourglass * s.material.elastic.young;
        let fbar = |i: usize, j: usize| {
            let (a, b) = (hg_before[i].f(), hg_before[j].f());
            nalgebra::Matrix2::from_fn(|r, c| 0.5 * (a[r][c] + b[r][c]))
        };
        let reference = |i: usize| hg_before[i].x();
        let mut hourglass_max = 0.0f64;
        for i in 0..p.len() {
            let ki = &kin[i];
            let (xi, vi, rho_i) = (x[i], vh[i], rhoh[i]);
            // Pair n of the row goes into partial sum n mod 4; the four are added as
            // (s0 + s1) + (s2 + s3), the order of the pass's lanes.
            let (mut acc, mut power, mut as_power) = ([Vector2::zeros(); 4], [0.0; 4], [0.0; 4]);
            // XSPH's Σ_j (v_j − v_i) m_j/ρ̄_ij W_ij and L = Σ_j (v_j − v_i) ⊗ r_ji m_j F_ij / ρ_i.
            let (mut xsph, mut lg) = ([Vector2::zeros(); 4], [nalgebra::Matrix2::zeros(); 4]);
            // The hourglass sum Σ_j V_j W_ij δ_ij |x_ij| x_ij / (|x_ij|² |X_ij|²), in row
            // order (a pass of its own).
            let mut hg = Vector2::zeros();
            for (n, pr) in nl.neighbours(i).iter().enumerate() {
                let n = n % 4;
                let j = pr.j();
                let kj = &kin[j];
                let (ka, ja, kr, jr) = (ki.a(), kj.a(), ki.r(), kj.r());
                let mut t = [ka[0] + ja[0], ka[1] + ja[1], ka[2] + ja[2]];
                let vij = vi - vh[j];
                let rji = x[j] - xi;
                let gw = rji * pr.f;
                let fn_ = powi(pr.w * inv_wdx, 4);
                let r = [fn_ * (kr[0] + jr[0]), fn_ * (kr[1] + jr[1]), fn_ * (kr[2] + jr[2])];
                for c in 0..3 {
                    t[c] += r[c];
                }
                let f = Vector2::new(r[0] * gw.x + r[2] * gw.y, r[2] * gw.x + r[1] * gw.y);
                as_power[n] += 0.5 * p.mass[j] * vij.dot(&f);
                let vx = (-vij.dot(&rji)).min(0.0);
                let mu = h * vx / (rji.norm_squared() + eta2h2);
                let cbar = 0.5 * (ki.c() + kj.c());
                let rbar = 0.5 * (rho_i + rhoh[j]);
                let pi = (-prm.av_alpha * cbar * mu + prm.av_beta * mu * mu) / rbar;
                t[0] -= pi;
                t[1] -= pi;
                let mj = p.mass[j];
                acc[n] += Vector2::new(t[0] * gw.x + t[2] * gw.y, t[2] * gw.x + t[1] * gw.y) * mj;
                xsph[n] -= vij * (mj / rbar * pr.w);
                let gv = rji * (p.mass[j] * pr.f);
                lg[n] -= nalgebra::Matrix2::new(vij.x * gv.x, vij.x * gv.y, vij.y * gv.x, vij.y * gv.y);
                power[n] += 0.5 * mj * pi * vij.dot(&gw);
                let q = reference(j) - reference(i);
                let fq = fbar(i, j);
                let pred = Vector2::new(fq[(0, 0)] * q.x + fq[(0, 1)] * q.y, fq[(1, 0)] * q.x + fq[(1, 1)] * q.y);
                let dr = (pred.x - rji.x) * rji.x + (pred.y - rji.y) * rji.y;
                hg += rji * (dr * (pr.w * vol[j]) / (rji.norm_squared() * q.norm_squared()));
                viscous_pairs += usize::from(pi != 0.0);
                stressed_pairs += usize::from(r.iter().any(|&c| c != 0.0));
            }
            let (acc, power, as_power) = (
                (acc[0] + acc[1]) + (acc[2] + acc[3]),
                (power[0] + power[1]) + (power[2] + power[3]),
                (as_power[0] + as_power[1]) + (as_power[2] + as_power[3]),
            );
            let (xsph, l) = ((xsph[0] + xsph[1]) + (xsph[2] + xsph[3]), ((lg[0] + lg[1]) + (lg[2] + lg[3])) / rho_i);
            let hg = hg * (hg_scale / rho_i);
            hourglass_max = hourglass_max.max(hg.norm() / acc.norm());
            let dv = acc + p.f_ext[i] / p.mass[i] + hg;
            let m = &s.rates[i];
            assert_eq!(p.flags[i] & flags::CLAMPED, 0, "no clamps in the block");
            let dx = vi + xsph * prm.xsph;
            assert_eq!([m.dx.x, m.dx.y].map(f64::to_bits), [dx.x, dx.y].map(f64::to_bits), "dx of particle {i}");
            let drho = -rho_i * (l[(0, 0)] + l[(1, 1)]);
            assert_eq!(m.drho.to_bits(), drho.to_bits(), "continuity of particle {i}");
            let la = [[l[(0, 0)], l[(0, 1)]], [l[(1, 0)], l[(1, 1)]]];
            let j_i = s.material.elastic.density / rho_i;
            let ds = s_before[i].add_scaled(&ds_before[i], 0.5 * s.dt).jaumann_rate(la, g, j_i);
            let bits = |d: &Deviator| [d.xx, d.yy, d.zz, d.xy].map(f64::to_bits);
            assert_eq!(bits(&m.ds), bits(&ds), "Jaumann rate of particle {i}");
            assert_eq!([m.dv.x, m.dv.y].map(f64::to_bits), [dv.x, dv.y].map(f64::to_bits), "dv of particle {i}");
            assert_eq!(m.av_power.to_bits(), (power * p.mass[i]).to_bits(), "viscous power of particle {i}");
            assert_eq!(m.as_power.to_bits(), (as_power * p.mass[i]).to_bits(), "stress power of particle {i}");
        }
        if hourglass > 0.0 {
            assert!(
                hourglass_max > 1e-6,
                "the hourglass force acts: at most {hourglass_max:e} of the stress divergence"
            );
        }
        assert_eq!(prm.artificial_stress_exponent, 4, "the reference above uses n = 4");
        let pairs = nl.num_pairs();
        assert!(viscous_pairs > pairs / 10 && viscous_pairs < pairs, "{viscous_pairs} of {pairs} pairs approach");
        assert!(stressed_pairs > pairs / 10, "{stressed_pairs} of {pairs} pairs carry artificial stress");
    }

    /// The hourglass force: none under an affine map with F its gradient; a particle moved
    /// off the map is pushed back; the forces of every pair cancel (momentum), and so do
    /// their moments (they act along the pair).
    #[test]
    fn hourglass_force_vanishes_on_affine_maps_and_restores_a_displaced_particle() {
        let mat = swarf_material::presets::ti6al4v();
        let dx = 7.5e-6;
        let a = nalgebra::Matrix2::new(1.02, 0.15, -0.05, 0.97);
        let b = Vector2::new(3e-6, -1e-6);
        let block = |moved: Option<usize>| {
            let mut p = Particles::default();
            p.add_lattice(Vector2::zeros(), [12, 10], dx, mat.elastic.density, 300.0, |_| true);
            let reference = p.x.clone();
            for x in p.x.iter_mut() {
                *x = a * *x + b;
            }
            if let Some(k) = moved {
                p.x[k] += Vector2::new(0.2 * dx, -0.1 * dx);
            }
            let ids = p.id.clone();
            let mut s = Solid::new(p, mat, SolidParams { hourglass: HOURGLASS, ..SolidParams::standard(dx) });
            for (i, h) in s.hourglass.iter_mut().enumerate() {
                // The sort moved the particles; X from each one's own id.
                let id = s.p.id[i] as usize;
                let x = reference[ids.iter().position(|&d| d as usize == id).expect("the id")];
                *h = HourglassRef::at(x);
                (h.rows[0][2], h.rows[0][3], h.rows[1][0], h.rows[1][1]) = (a[(0, 0)], a[(0, 1)], a[(1, 0)], a[(1, 1)]);
            }
            s.pair_pass(true);
            s.hourglass_pass();
            s
        };
        let s = block(None);
        let scale = 0.5 * HOURGLASS * mat.elastic.young / mat.elastic.density / dx;
        let worst = s.rates.iter().map(|r| r.hg.norm()).fold(0.0, f64::max) / scale;
        assert!(worst < 1e-12, "affine: hourglass acceleration {worst:e} of E α / (2 ρ Δx)");
        // At rest, the next F is the fitted one: the map, at the surface as inside.
        for r in &s.rates {
            let e = (0..4).map(|k| (r.f_next[k / 2][k % 2] - a[(k / 2, k % 2)]).abs()).fold(0.0, f64::max);
            assert!(e < 1e-12, "fitted F {:?} against {a}", r.f_next);
        }
        let k = 5 * 12 + 6;
        let s = block(Some(k));
        let i = s.p.id.iter().position(|&d| d as usize == k).expect("the moved particle");
        let push = s.rates[i].hg;
        let off = Vector2::new(0.2 * dx, -0.1 * dx);
        assert!(push.dot(&off) < -0.5 * push.norm() * off.norm(), "pushed back: {push:?} against {off:?}");
        let (mut momentum, mut moment, mut size) = (Vector2::zeros(), 0.0, 0.0);
        for j in 0..s.p.len() {
            let f = s.rates[j].hg * s.p.mass[j];
            momentum += f;
            moment += s.xh[j].perp(&f);
            size += f.norm();
        }
        assert!(momentum.norm() < 1e-12 * size, "Σ f = {momentum:?} against Σ|f| = {size:e}");
        assert!(moment.abs() < 1e-12 * size * 1e-4, "Σ x × f = {moment:e}");
    }

    #[test]
    fn fitted_gradient_is_b_a_inverse_and_refuses_a_line() {
        let a = nalgebra::Matrix2::new(2.0, 0.5, 0.5, 1.0);
        let b = nalgebra::Matrix2::new(1.0, -3.0, 0.25, 4.0);
        let f = fitted_gradient([2.0, 0.5, 1.0], [[1.0, -3.0], [0.25, 4.0]]).expect("invertible");
        let e = b * a.try_inverse().unwrap();
        for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            assert!((f[r][c] - e[(r, c)]).abs() < 1e-14, "{f:?} against {e}");
        }
        // Neighbours on one line: A = X X^T has rank one.
        assert_eq!(fitted_gradient([1.0, 2.0, 4.0], [[1.0, 0.0], [0.0, 1.0]]), None);
    }

    #[test]
    fn artificial_stress_in_principal_axes() {
        // Uniaxial tension along x: R_xx = −k σ, nothing else.
        let r = artificial_stress([2.0, 0.0, 0.0], 0.5);
        assert!((r[0] + 1.0).abs() < 1e-15 && r[1].abs() < 1e-15 && r[2].abs() < 1e-15);
        // Compression only: no artificial stress.
        assert_eq!(artificial_stress([-2.0, -1.0, 0.3], 0.5), [0.0, 0.0, 0.0]);
        // Pure shear τ: principal stresses ±τ at 45°; R = −k τ e1 ⊗ e1 with e1 = (1, 1)/√2.
        let r = artificial_stress([0.0, 0.0, 1.0], 1.0);
        for v in r {
            assert!((v + 0.5).abs() < 1e-15, "{r:?}");
        }
    }

    /// An elastic block sheared between three layers of wall particles moving along it and
    /// three clamped layers: the walls keep the body's motion, the pair forces still sum
    /// to zero over all particles (what the walls feel is what the block feels, reversed),
    /// and the books close with the walls' work as the body's.
    #[test]
    fn wall_particles_move_with_the_body_and_the_books_close() {
        let mat = swarf_material::presets::ti6al4v();
        let dx = 7.5e-6;
        let (along, layers, walls, held) = (24, 13, 3, 3);
        let mut p = Particles::default();
        p.add_lattice(Vector2::zeros(), [along, layers], dx, mat.elastic.density, 300.0, |_| true);
        for i in 0..p.len() {
            let b = (p.x[i].y / dx).round() as usize;
            if b < walls {
                p.flags[i] |= flags::WALL;
            } else if b >= layers - held {
                p.flags[i] |= flags::CLAMPED;
            }
        }
        let mut params = SolidParams::standard(dx);
        params.plasticity = false;
        let mut solid = Solid::new(p, mat, params);
        let v = Vector2::new(1.0, 0.0);
        let mut drive = MovingBody(v);
        for _ in 0..1000 {
            solid.step_with(&mut drive).unwrap();
        }
        let (mut sum, mut scale, mut on_walls) = (Vector2::zeros(), 0.0, Vector2::zeros());
        for i in 0..solid.p.len() {
            let f = solid.pair_force(i);
            sum += f;
            scale += f.norm();
            if solid.p.flags[i] & flags::WALL != 0 {
                on_walls += f;
                assert_eq!(solid.p.v[i], v);
                let moved = solid.p.x[i] - solid.p.x0[i] - v * solid.time;
                assert!(moved.norm() < 1e-9 * dx, "wall particle {i} is {moved:?} off the body's motion");
            }
        }
        assert!(sum.norm() < 1e-12 * scale, "the pair forces sum to {sum:?} against {scale:e} N/m");
        // The block holds the walls back.
        assert!(on_walls.x < -1e-3 * scale, "{on_walls:?}");
        let books = solid.energies().audit();
        assert!(books.work > 0.0);
        let rel = books.residual_rel();
        assert!(rel.abs() < 1e-5, "residual {rel:e} of the work {:e} J/m", books.work);
    }

    /// A face pushing the first layer of particles (y < Δx/2) along +y.
    struct Face(f64);

    impl ExternalForces for Face {
        fn apply(&mut self, _: f64, _: f64, x: &[Vector2<f64>], _: &[Vector2<f64>], p: &mut Particles, _: Par) {
            for i in 0..p.len() {
                p.f_ext[i] = if x[i].y < 0.5 * self.0 { Vector2::new(0.0, 1.0) } else { Vector2::zeros() };
                p.f_fric[i] = Vector2::zeros();
            }
        }
    }

    /// The completion's weight at hand-computed depths, for a kernel reaching three widths
    /// (h = 1.5 Δx): nothing in the contacts' own layer, all of it from the second layer to
    /// the third, nothing a width past the face's reach.
    #[test]
    fn the_completion_weight_by_depth() {
        let reach = 3.0;
        for (depth, s) in [
            (-1.0, 0.0),
            (0.0, 0.0),
            (0.25, 0.0),
            (0.4, 0.3),
            (0.5, 0.5),
            (0.75, 1.0),
            (1.0, 1.0),
            (2.5, 1.0),
            (3.0, 0.5),
            (3.5, 0.0),
            (5.0, 0.0),
        ] {
            assert!(
                (behind_contacts(depth, reach) - s).abs() < 1e-12,
                "depth {depth}: {} against {s}",
                behind_contacts(depth, reach)
            );
        }
    }

    /// A block at rest under a uniform shear stress on a face: the pair forces on the
    /// second layer have a boundary term along the face that the completion removes, and
    /// the first layer carries it instead; the forces sum to the same.
    #[test]
    fn contact_completion_removes_the_boundary_term_of_the_second_layer() {
        let mat = swarf_material::presets::ti6al4v();
        let dx = 7.5e-6;
        let (along, layers, shear) = (24, 8, 100e6);
        let forces = |complete: bool| {
            let mut p = Particles::default();
            p.add_lattice(Vector2::zeros(), [along, layers], dx, mat.elastic.density, 300.0, |_| true);
            for s in p.s.iter_mut() {
                s.xy = shear;
            }
            let mut params = SolidParams::standard(dx);
            (params.plasticity, params.contact_completion, params.xsph) = (false, complete, 0.0);
            // A step so short that the half-step stress is the initial one.
            params.dt_max = 1e-15;
            let mut solid = Solid::new(p, mat, params);
            solid.step_with(&mut Face(dx)).unwrap();
            // Mean force along the face per particle of each of the first three layers,
            // away from the block's ends.
            let mut per_layer = [0.0; 3];
            for i in 0..solid.p.len() {
                let (a, b) = ((solid.p.x[i].x / dx).round() as usize, (solid.p.x[i].y / dx).round() as usize);
                if b < 3 && (4..along - 4).contains(&a) {
                    per_layer[b] += solid.pair_force(i).x / (along - 8) as f64;
                }
            }
            per_layer
        };
        let (cut, completed) = (forces(false), forces(true));
        // The traction on a column, σ_xy Δx (one particle of each layer per column).
        let traction = shear * dx;
        assert!(cut[1].abs() > 0.1 * traction, "{cut:?} against {traction:e}");
        assert!(completed[1].abs() < 1e-6 * traction, "{completed:?} against {traction:e}");
        // The first layer carries σ_xy Δx to within the lattice's kernel sums (0.7 %).
        assert!((completed[0] / traction - 1.0).abs() < 0.01, "{completed:?} against {traction:e}");
        let (sum_cut, sum_completed) = (cut.iter().sum::<f64>(), completed.iter().sum::<f64>());
        assert!((sum_cut - sum_completed).abs() < 1e-9 * traction, "{sum_cut:e} against {sum_completed:e}");
    }
}
