//! Friction at a rigid surface: the laws that bound the tangential force of a contact, and
//! the elastic stick predictor with its return to that bound (`docs/model.md`, "Contact
//! and friction"):
//!
//! f_t* = f_t,old − κ m v_t / Δt;  f_t = f_t* if |f_t*| ≤ f_max (stick),
//! else f_t = f_max f_t* / |f_t*| (slip),
//!
//! with f_max the law's limit for the contact's state.

/// What a friction law may depend on, for one contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactState {
    /// The magnitude of the normal contact force |f_N| \[N per unit depth in 2D\].
    pub normal_force: f64,
    /// The tangential slip speed |v_t| relative to the surface [m s⁻¹].
    pub slip_speed: f64,
    /// The contacting particle's temperature \[K\].
    pub temperature: f64,
    /// The contacting particle's shear strength times its width, k w with k = σ_y/√3 and
    /// w = sqrt(m/ρ) \[N per unit depth\]: the most a sheared layer of it can carry.
    pub shear_capacity: f64,
}

/// A friction law: the largest tangential force f_max a contact carries before it slips.
pub trait FrictionLaw {
    /// f_max ≥ 0 for the contact's state \[N per unit depth\].
    fn limit(&self, c: &ContactState) -> f64;
}

/// Coulomb: f_max = μ |f_N|.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coulomb {
    /// The friction coefficient μ ≥ 0 [–].
    pub mu: f64,
}

impl FrictionLaw for Coulomb {
    #[inline]
    fn limit(&self, c: &ContactState) -> f64 {
        self.mu * c.normal_force.abs()
    }
}

/// Coulomb with Zorev's shear cap: the friction stress never exceeds a fraction m of the
/// shear flow stress k of the contacting material, f_max = min(μ |f_N|, m k w).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoulombShearCap {
    /// The friction coefficient μ ≥ 0 [–].
    pub mu: f64,
    /// The friction factor m ∈ (0, 1] [–].
    pub shear_factor: f64,
}

impl FrictionLaw for CoulombShearCap {
    #[inline]
    fn limit(&self, c: &ContactState) -> f64 {
        (self.mu * c.normal_force.abs()).min(self.shear_factor * c.shear_capacity)
    }
}

/// Coulomb with a coefficient that falls with temperature,
/// μ(T) = μ₀ (1 − θ^p), θ = (T − T_r) / (T_m − T_r) clamped to [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TemperatureCoulomb {
    /// μ₀ ≥ 0, the coefficient at T_r and below [–].
    pub mu0: f64,
    /// The exponent p > 0 [–].
    pub exponent: f64,
    /// The reference temperature T_r \[K\].
    pub t_ref: f64,
    /// The melting temperature T_m > T_r \[K\].
    pub t_melt: f64,
}

impl TemperatureCoulomb {
    /// μ at temperature `t` \[K\].
    #[inline]
    pub fn mu(&self, t: f64) -> f64 {
        let theta = ((t - self.t_ref) / (self.t_melt - self.t_ref)).clamp(0.0, 1.0);
        self.mu0 * (1.0 - theta.powf(self.exponent))
    }
}

impl FrictionLaw for TemperatureCoulomb {
    #[inline]
    fn limit(&self, c: &ContactState) -> f64 {
        self.mu(c.temperature) * c.normal_force.abs()
    }
}

/// Coulomb with a coefficient that depends on the sliding speed,
/// μ(v) = a (max(v, v_floor) / v_ref)^b.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VelocityCoulomb {
    /// a ≥ 0, the coefficient at v_ref [–].
    pub a: f64,
    /// The exponent b [–] (negative: friction falls with speed).
    pub exponent: f64,
    /// The reference speed v_ref > 0 [m s⁻¹].
    pub reference_speed: f64,
    /// The speed below which μ is held at μ(v_floor), v_floor > 0 [m s⁻¹].
    pub floor_speed: f64,
}

impl VelocityCoulomb {
    /// μ at sliding speed `v` [m s⁻¹].
    #[inline]
    pub fn mu(&self, v: f64) -> f64 {
        self.a * (v.max(self.floor_speed) / self.reference_speed).powf(self.exponent)
    }
}

impl FrictionLaw for VelocityCoulomb {
    #[inline]
    fn limit(&self, c: &ContactState) -> f64 {
        self.mu(c.slip_speed) * c.normal_force.abs()
    }
}

/// The laws a case can choose (`contact.law`), dispatched without indirection in the
/// contact loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Friction {
    /// `"coulomb"`.
    Coulomb(Coulomb),
    /// `"coulomb_shear_cap"`.
    CoulombShearCap(CoulombShearCap),
    /// `"temperature"`.
    Temperature(TemperatureCoulomb),
    /// `"velocity"`.
    Velocity(VelocityCoulomb),
}

impl FrictionLaw for Friction {
    #[inline]
    fn limit(&self, c: &ContactState) -> f64 {
        match self {
            Friction::Coulomb(l) => l.limit(c),
            Friction::CoulombShearCap(l) => l.limit(c),
            Friction::Temperature(l) => l.limit(c),
            Friction::Velocity(l) => l.limit(c),
        }
    }
}

/// The friction force on a particle after one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionState<const D: usize> {
    /// The tangential force [N per unit depth in 2D].
    pub force: [f64; D],
    /// True when the limit was reached (the particle slips and friction heats).
    pub slipping: bool,
}

/// One step of the contact's friction. `f_old`: the particle's friction force of the
/// previous step (zero on first contact) \[N\]; `v_t`: the tangential slip velocity
/// relative to the surface [m s⁻¹]; `limit` ≥ 0: the law's f_max \[N\]; `kappa`: the
/// penalty factor of the tangential spring κ m / Δt² [–]; `mass` \[kg\]; `dt` \[s\];
/// `sliding`: the contact slipped at the previous step.
///
/// A contact that slipped and still slides the same way (v_t · f_old < 0) keeps sliding:
/// f_t = −limit v_t / |v_t|, on the limit whatever the normal force did since. Otherwise
/// the stick predictor f* = f_old − (κ m / Δt) v_t, returned to the limit where |f*| > limit.
/// A sliding contact so leaves the limit only when its slip reverses, as in Coulomb's law;
/// without the first rule it would lag below the limit whenever its normal force grows by
/// more than κ m |v_t| / Δt in a step, and read as sticking while it slides.
#[inline]
pub fn stick_slip<const D: usize>(
    f_old: [f64; D],
    v_t: [f64; D],
    limit: f64,
    kappa: f64,
    mass: f64,
    dt: f64,
    sliding: bool,
) -> FrictionState<D> {
    let norm = |a: &[f64; D]| a.iter().map(|v| v * v).sum::<f64>().sqrt();
    let along: f64 = (0..D).map(|c| v_t[c] * f_old[c]).sum();
    if sliding && along < 0.0 {
        let s = limit / norm(&v_t);
        return FrictionState { force: std::array::from_fn(|c| -v_t[c] * s), slipping: true };
    }
    let k = kappa * mass / dt;
    let trial: [f64; D] = std::array::from_fn(|c| f_old[c] - k * v_t[c]);
    let mag = norm(&trial);
    if mag > limit {
        let s = if mag > 0.0 { limit / mag } else { 0.0 };
        FrictionState { force: std::array::from_fn(|c| trial[c] * s), slipping: true }
    } else {
        FrictionState { force: trial, slipping: false }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stick predictor under Coulomb's law μ for a normal force `f_n`, with κ = 0.1,
    /// m = 10⁻⁶ kg and Δt = 10⁻⁹ s.
    fn coulomb_friction(f_old: [f64; 2], v_t: [f64; 2], f_n: f64, mu: f64) -> FrictionState<2> {
        let limit = Coulomb { mu }.limit(&state(f_n, 0.0, 300.0, f64::INFINITY));
        stick_slip(f_old, v_t, limit, 0.1, 1e-6, 1e-9, false)
    }

    #[test]
    fn stick_then_slip() {
        // Small slip velocity: the predictor stays inside the cone and opposes the slip.
        let s = coulomb_friction([0.0, 0.0], [1e-3, 0.0], 10.0, 0.5);
        assert!(!s.slipping);
        assert!((s.force[0] + 0.1 * 1e-6 / 1e-9 * 1e-3).abs() < 1e-12);
        // Large slip: the force sits on the cone |f_t| = μ |f_N|, against the slip.
        let s = coulomb_friction([0.0, 0.0], [10.0, 0.0], -10.0, 0.5);
        assert!(s.slipping);
        assert!((s.force[0] + 5.0).abs() < 1e-12 && s.force[1] == 0.0);
        // Frictionless contact carries no tangential force.
        let s = coulomb_friction([1.0, 2.0], [0.0, 0.0], 10.0, 0.0);
        assert_eq!(s.force, [0.0, 0.0]);
        // Memory: the old force is kept when the particle stops slipping.
        let s = coulomb_friction([0.3, 0.0], [0.0, 0.0], 10.0, 0.5);
        assert_eq!(s.force, [0.3, 0.0]);
        assert!(!s.slipping);
    }

    fn state(normal_force: f64, slip_speed: f64, temperature: f64, shear_capacity: f64) -> ContactState {
        ContactState { normal_force, slip_speed, temperature, shear_capacity }
    }

    /// Each law at points worked out by hand.
    #[test]
    fn laws_at_hand_computed_points() {
        let c = state(-2000.0, 3.0, 900.0, 500.0);
        assert_eq!(Coulomb { mu: 0.35 }.limit(&c), 700.0);
        // 0.5 × 2000 = 1000 against 0.8 × 500 = 400: the cap binds; at μ = 0.1 it does not.
        let cap = CoulombShearCap { mu: 0.5, shear_factor: 0.8 };
        assert_eq!(cap.limit(&c), 400.0);
        assert_eq!(CoulombShearCap { mu: 0.1, shear_factor: 0.8 }.limit(&c), 200.0);
        // θ = (900 − 300) / (1800 − 300) = 0.4; with p = 2, μ = 0.5 (1 − 0.16) = 0.42.
        let tl = TemperatureCoulomb { mu0: 0.5, exponent: 2.0, t_ref: 300.0, t_melt: 1800.0 };
        assert!((tl.mu(900.0) - 0.42).abs() < 1e-15);
        assert!((tl.limit(&c) - 840.0).abs() < 1e-12);
        // Clamped: full μ₀ below T_r, none at or above T_m.
        assert_eq!(tl.mu(250.0), 0.5);
        assert_eq!(tl.mu(1800.0), 0.0);
        assert_eq!(tl.mu(2500.0), 0.0);
        // μ(v) = 0.6 (v / 2)^−0.5: 0.6 / sqrt(1.5) at 3 m/s; held at v_floor = 0.5 m/s below it.
        let vl = VelocityCoulomb { a: 0.6, exponent: -0.5, reference_speed: 2.0, floor_speed: 0.5 };
        assert!((vl.mu(3.0) - 0.6 / 1.5f64.sqrt()).abs() < 1e-15);
        assert!((vl.limit(&c) - 2000.0 * 0.6 / 1.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(vl.mu(0.1), vl.mu(0.5));
        assert!((vl.mu(0.5) - 1.2).abs() < 1e-15);
        // The enum dispatches to each.
        for (law, expected) in [
            (Friction::Coulomb(Coulomb { mu: 0.35 }), 700.0),
            (Friction::CoulombShearCap(cap), 400.0),
            (Friction::Temperature(tl), tl.limit(&c)),
            (Friction::Velocity(vl), vl.limit(&c)),
        ] {
            assert_eq!(law.limit(&c), expected, "{law:?}");
        }
    }

    /// The return puts the force on the law's limit, whatever the law.
    #[test]
    fn stick_slip_returns_to_the_limit() {
        let s = stick_slip([0.0, 0.0], [3.0, 4.0], 400.0, 0.1, 1e-6, 1e-9, false);
        assert!(s.slipping);
        let mag = (s.force[0] * s.force[0] + s.force[1] * s.force[1]).sqrt();
        assert!((mag - 400.0).abs() < 1e-12);
        // Against the slip, along it.
        assert!((s.force[0] / s.force[1] - 0.75).abs() < 1e-12 && s.force[0] < 0.0);
    }

    /// A sliding contact stays on the limit while its slip keeps its direction, however its
    /// normal force (so its limit) grew, and leaves it when the slip reverses.
    #[test]
    fn sliding_stays_on_the_limit_until_the_slip_reverses() {
        // Last step on the limit of 500 against a slip along +x; the limit is now 600.
        let s = stick_slip([-500.0, 0.0], [0.2, 0.0], 600.0, 0.1, 1e-6, 1e-9, true);
        assert!(s.slipping);
        assert!((s.force[0] + 600.0).abs() < 1e-12 && s.force[1] == 0.0);
        // Without the sliding state the predictor lags: −500 − 100 · 0.2 = −520, stuck.
        let s = stick_slip([-500.0, 0.0], [0.2, 0.0], 600.0, 0.1, 1e-6, 1e-9, false);
        assert!(!s.slipping && (s.force[0] + 520.0).abs() < 1e-12);
        // The slip turned: the spring unloads, −500 + 100 · 0.2.
        let s = stick_slip([-500.0, 0.0], [-0.2, 0.0], 600.0, 0.1, 1e-6, 1e-9, true);
        assert!(!s.slipping && (s.force[0] + 480.0).abs() < 1e-12);
        // It slides along a direction that turned by 90°: the force follows the slip.
        let s = stick_slip([-500.0, 0.0], [3.0, -4.0], 600.0, 0.1, 1e-6, 1e-9, true);
        assert!(s.slipping && (s.force[0] + 360.0).abs() < 1e-12 && (s.force[1] - 480.0).abs() < 1e-12);
    }
}
