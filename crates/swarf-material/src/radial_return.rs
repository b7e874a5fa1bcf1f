//! The implicit radial return of J2 plasticity with a rate- and temperature-dependent flow
//! stress (Simo & Hughes 1998, ch. 3), in the plane-strain deviator (xx, yy, zz, xy).
//!
//! With the trial deviator S* and ‖S*‖ = sqrt(S*:S*), find Δλ ≥ 0 with
//!
//! g(Δλ) = ‖S*‖ − 2G Δλ − sqrt(2/3) σ_y(ε_p + sqrt(2/3) Δλ, sqrt(2/3) Δλ / Δt, T) = 0,
//!
//! then S = S* (1 − 2G Δλ / ‖S*‖), Δε_p = sqrt(2/3) Δλ, ε̇_p = Δε_p / Δt. g decreases
//! strictly in Δλ while the flow stress softens slower than 3G per unit strain (true of every
//! model here by orders of magnitude), is positive at 0 for a plastic step and non-positive
//! at ‖S*‖ / 2G, so the root is bracketed; Newton steps that leave the bracket are replaced
//! by bisection. Any [`FlowStressLaw`] serves; [`radial_return_cached`] is Johnson–Cook's
//! fast path and [`radial_return_model`] picks the path for a [`FlowStressModel`].

use crate::{FlowStressLaw, FlowStressModel, JohnsonCook};

const SQRT_2_3: f64 = 0.816_496_580_927_726;

/// A plane-strain stress deviator \[Pa\]: xx, yy, zz (out of plane) and the shear xy.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Deviator {
    /// S_xx \[Pa\].
    pub xx: f64,
    /// S_yy \[Pa\].
    pub yy: f64,
    /// S_zz \[Pa\].
    pub zz: f64,
    /// S_xy \[Pa\].
    pub xy: f64,
}

impl Deviator {
    /// ‖S‖ = sqrt(S:S) = sqrt(S_xx² + S_yy² + S_zz² + 2 S_xy²) \[Pa\].
    #[inline]
    pub fn norm(&self) -> f64 {
        (self.xx * self.xx + self.yy * self.yy + self.zz * self.zz + 2.0 * self.xy * self.xy).sqrt()
    }
    /// The von Mises stress sqrt(3/2) ‖S‖ \[Pa\].
    #[inline]
    pub fn von_mises(&self) -> f64 {
        1.224_744_871_391_589 * self.norm()
    }
    /// Every component times `s`.
    #[inline]
    pub fn scaled(&self, s: f64) -> Self {
        Self { xx: self.xx * s, yy: self.yy * s, zz: self.zz * s, xy: self.xy * s }
    }
    /// `self + k · rate`, component by component.
    #[inline]
    pub fn add_scaled(&self, rate: &Deviator, k: f64) -> Self {
        Self {
            xx: self.xx + k * rate.xx,
            yy: self.yy + k * rate.yy,
            zz: self.zz + k * rate.zz,
            xy: self.xy + k * rate.xy,
        }
    }
    /// Elastic strain energy of the deviator per unit current volume, J S:S / (4G)
    /// [J m⁻³], for shear modulus `g` \[Pa\] and volume ratio `j` = V/V0 = ρ0/ρ [–]:
    /// the potential τ:τ / (4G) of the Kirchhoff deviator τ = J S per unit reference
    /// volume (see [`Deviator::jaumann_rate`]).
    #[inline]
    pub fn energy_density(&self, g: f64, j: f64) -> f64 {
        let n = self.norm();
        j * (n * n) / (4.0 * g)
    }
    /// True when every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.xx.is_finite() && self.yy.is_finite() && self.zz.is_finite() && self.xy.is_finite()
    }

    /// The rate of the Cauchy deviator S in plane strain [Pa s⁻¹] when the Kirchhoff
    /// deviator τ = J S follows the Jaumann (objective) rate τ̊ = 2G D′:
    /// dS/dt = (2G/J) D′ + Ω S − S Ω − (tr D) S, with the velocity gradient
    /// `l[a][b]` = ∂v_a/∂x_b [s⁻¹], D = sym L, D′ = D − ⅓ tr D I, Ω = skew L, D_zz = 0 and
    /// the volume ratio `j` = ρ0/ρ [–]. Then d(τ:τ/4G)/dt = τ:D′ exactly, so the stored
    /// energy [`Deviator::energy_density`] changes by the stress power and nothing else.
    #[inline]
    pub fn jaumann_rate(&self, l: [[f64; 2]; 2], g: f64, j: f64) -> Deviator {
        let tr = l[0][0] + l[1][1];
        let d_xy = 0.5 * (l[0][1] + l[1][0]);
        // Ω_xy = ½ (∂v_x/∂y − ∂v_y/∂x); the only rotation in the plane.
        let w = 0.5 * (l[0][1] - l[1][0]);
        let g2 = 2.0 * g / j;
        Deviator {
            xx: g2 * (l[0][0] - tr / 3.0) + 2.0 * w * self.xy - tr * self.xx,
            yy: g2 * (l[1][1] - tr / 3.0) - 2.0 * w * self.xy - tr * self.yy,
            zz: g2 * (-tr / 3.0) - tr * self.zz,
            xy: g2 * d_xy + w * (self.yy - self.xx) - tr * self.xy,
        }
    }
}

/// The outcome of a radial return.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReturnMapping {
    /// Factor that maps the trial deviator onto the returned one, S = scale · S*, in (0, 1].
    pub scale: f64,
    /// Plastic strain increment Δε_p = sqrt(2/3) Δλ [–].
    pub d_eps_p: f64,
    /// Plastic strain rate ε̇_p = Δε_p / Δt [s⁻¹].
    pub eps_dot: f64,
    /// The flow stress at the returned state \[Pa\] (at the old strain and zero rate for an
    /// elastic step).
    pub flow_stress: f64,
    /// Newton or bisection iterations taken (0 for an elastic step).
    pub iterations: u32,
}

impl ReturnMapping {
    /// True when the step yielded.
    pub fn is_plastic(&self) -> bool {
        self.d_eps_p > 0.0
    }
}

/// Why a radial return failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ReturnError {
    /// The bracketed iteration did not meet its tolerance.
    #[error("radial return did not converge: residual {residual:e} Pa after {iterations} iterations")]
    NoConvergence {
        /// |g(Δλ)| at the last iterate \[Pa\].
        residual: f64,
        /// Iterations taken.
        iterations: u32,
    },
    /// A non-finite input (trial stress, strain, temperature or time step).
    #[error("radial return got a non-finite or invalid input: {what} = {value}")]
    InvalidInput {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

/// Largest number of iterations before [`ReturnError::NoConvergence`].
pub const MAX_ITERATIONS: u32 = 200;

/// Returns the trial deviator `s` to the yield surface of `law` at plastic strain `eps_p`,
/// temperature `t` \[K\], time step `dt` \[s\] and shear modulus `g` \[Pa\].
pub fn radial_return<L: FlowStressLaw>(
    s: Deviator,
    eps_p: f64,
    t: f64,
    dt: f64,
    g: f64,
    law: &L,
) -> Result<ReturnMapping, ReturnError> {
    radial_return_from(s, eps_p, t, dt, g, law, 0.0)
}

/// As [`radial_return`], with the Newton iteration started from the plastic strain rate
/// `eps_dot_start` \[s⁻¹\], a particle's rate of its last step: Δλ₀ = sqrt(3/2) ε̇ Δt, kept
/// under the perfectly plastic estimate (ΔΛ at a flow stress frozen at σ_y(ε_p, 0, T), an
/// upper bound of the root for a hardening law). A particle in steady flow then stops after
/// four evaluations of σ_y instead of 9–16. 0 (or any rate outside the bracket) starts from
/// the perfectly plastic estimate itself.
pub fn radial_return_from<L: FlowStressLaw>(
    s: Deviator,
    eps_p: f64,
    t: f64,
    dt: f64,
    g: f64,
    law: &L,
    eps_dot_start: f64,
) -> Result<ReturnMapping, ReturnError> {
    let norm = validated_norm(&s, eps_p, t, dt)?;
    // T is fixed during the return: its factors are formed once.
    let at = law.at_temperature(t);
    let sigma0 = law.evaluate_at(eps_p, 0.0, &at).sigma;
    exact_return(norm, eps_p, dt, g, law, &at, sigma0, eps_dot_start)
}

/// The return for a [`FlowStressModel`]: Johnson–Cook through [`radial_return_cached`] with
/// the particle's `cache`, any other model through [`radial_return_from`] (its σ_y need not
/// be monotone in ε_p, so the cache's floor does not hold for it; `cache` is left alone).
/// An empty cache (`HardeningCache::default()`) gives the exact return of either model.
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn radial_return_model(
    s: Deviator,
    eps_p: f64,
    t: f64,
    dt: f64,
    g: f64,
    model: &FlowStressModel,
    eps_dot_start: f64,
    cache: &mut HardeningCache,
) -> Result<ReturnMapping, ReturnError> {
    match model {
        FlowStressModel::JohnsonCook(jc) => radial_return_cached(s, eps_p, t, dt, g, jc, eps_dot_start, cache),
        FlowStressModel::Tanh(m) => radial_return_from(s, eps_p, t, dt, g, m, eps_dot_start),
    }
}

/// What a particle's last returns leave for its next trial test: the hardening factor
/// A + B ε_p^n at the last ε_p it was evaluated at, and the thermal factor 1 − θ^m at a
/// temperature a little above the particle's, a floor for the factor while the particle
/// stays below it.
///
/// Both factors are monotone (ε_p never falls, 1 − θ^m falls with T), so together they
/// bound σ_y(ε_p, 0, T) from below; a trial deviator under that bound is elastic without a
/// power. Only a trial near the yield surface, or a plastic step, needs the exact factors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HardeningCache {
    eps_p: f64,
    value: f64,
    /// The temperature up to which `floor` holds \[K\].
    t_cap: f64,
    /// 1 − θ^m at `t_cap`, less [`FLOOR_SLACK`].
    floor: f64,
}

impl Default for HardeningCache {
    /// An empty cache (it matches no ε_p and no temperature).
    fn default() -> Self {
        Self { eps_p: f64::NAN, value: f64::NAN, t_cap: f64::NAN, floor: f64::NAN }
    }
}

/// How far above a particle's temperature its cached thermal floor is taken \[K\]: the floor
/// is refreshed once per this much warming. For Ti6Al4V it lies within 0.5 % of the exact
/// factor at T_r, where θ^m is steepest ((2 K / 1578 K)^0.8 = 0.0048), and within 0.1 %
/// above 400 K.
pub const FLOOR_HEADROOM_K: f64 = 2.0;

/// Slack taken off both cached factors so that the rounding of the powers (under one unit in
/// the last place, not guaranteed monotone) cannot lift the bound above the exact σ_y.
const FLOOR_SLACK: f64 = 1e-12;

impl HardeningCache {
    /// A lower bound of σ_y(ε_p, 0, T) \[Pa\] from the cached factors, refreshing the
    /// thermal floor (one power) when T has risen above it; `None` before the first exact
    /// evaluation or if ε_p fell below the cached strain.
    #[inline]
    fn yield_floor(&mut self, eps_p: f64, t: f64, jc: &JohnsonCook) -> Option<f64> {
        // Empty (NaN) or ahead of ε_p: no bound.
        if self.eps_p.is_nan() || self.eps_p > eps_p {
            return None;
        }
        if self.t_cap.is_nan() || t > self.t_cap {
            self.t_cap = t + FLOOR_HEADROOM_K;
            self.floor = jc.thermal_factor(self.t_cap) - FLOOR_SLACK;
        }
        Some(self.value * (1.0 - FLOOR_SLACK) * self.floor)
    }
}

/// As [`radial_return_from`], with the particle's `cache`: the same decision and, for a
/// plastic step, the same result to the bit. An elastic step found under the cached floor is
/// reported with that floor as its `flow_stress` (a lower bound, within 0.5 % of the exact
/// one of [`radial_return`] for Ti6Al4V), and costs no power.
pub fn radial_return_cached(
    s: Deviator,
    eps_p: f64,
    t: f64,
    dt: f64,
    g: f64,
    jc: &JohnsonCook,
    eps_dot_start: f64,
    cache: &mut HardeningCache,
) -> Result<ReturnMapping, ReturnError> {
    let norm = validated_norm(&s, eps_p, t, dt)?;
    // floor ≤ σ_y(ε_p, 0, T) in floating point (both factors and their product round
    // monotonically), so this test never passes where the exact one below fails.
    if let Some(floor) = cache.yield_floor(eps_p, t, jc)
        && norm <= SQRT_2_3 * floor
    {
        return Ok(ReturnMapping { scale: 1.0, d_eps_p: 0.0, eps_dot: 0.0, flow_stress: floor, iterations: 0 });
    }
    if cache.eps_p.to_bits() != eps_p.to_bits() {
        cache.eps_p = eps_p;
        cache.value = jc.hardening_factor(eps_p);
    }
    let th = jc.thermal_factor(t);
    // σ_y(ε_p, 0, T): the rate factor is 1 at ε̇ = 0 (the bits of `evaluate_at`).
    let sigma0 = cache.value * 1.0 * th;
    exact_return(norm, eps_p, dt, g, jc, &th, sigma0, eps_dot_start)
}

/// ‖S*‖, after checking that the inputs are finite and Δt positive.
fn validated_norm(s: &Deviator, eps_p: f64, t: f64, dt: f64) -> Result<f64, ReturnError> {
    let norm = s.norm();
    for (what, value) in [("‖S*‖", norm), ("ε_p", eps_p), ("T", t)] {
        if !value.is_finite() {
            return Err(ReturnError::InvalidInput { what, value });
        }
    }
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(ReturnError::InvalidInput { what: "Δt", value: dt });
    }
    Ok(norm)
}

/// The trial test and the bracketed Newton iteration at the temperature factors `at`, with
/// `sigma0` = σ_y(ε_p, 0, T) at the old strain given, started from `eps_dot_start`.
#[allow(clippy::too_many_arguments)]
#[inline]
fn exact_return<L: FlowStressLaw>(
    norm: f64,
    eps_p: f64,
    dt: f64,
    g: f64,
    law: &L,
    at: &L::AtTemperature,
    sigma0: f64,
    eps_dot_start: f64,
) -> Result<ReturnMapping, ReturnError> {
    if norm <= SQRT_2_3 * sigma0 {
        return Ok(ReturnMapping { scale: 1.0, d_eps_p: 0.0, eps_dot: 0.0, flow_stress: sigma0, iterations: 0 });
    }
    let residual = |dl: f64| {
        let de = SQRT_2_3 * dl;
        let f = law.evaluate_at(eps_p + de, de / dt, at);
        let value = norm - 2.0 * g * dl - SQRT_2_3 * f.sigma;
        let slope = -2.0 * g - 2.0 / 3.0 * (f.d_eps + f.d_rate / dt);
        (value, slope, f.sigma)
    };
    let (mut lo, mut hi) = (0.0, norm / (2.0 * g));
    // The perfectly plastic estimate bounds the root from above where σ_y only grows with
    // Δλ (a softening law may put the root above it: the bracket then moves up); the last
    // step's rate, where it lies below, is the closer start.
    let frozen = (norm - SQRT_2_3 * sigma0) / (2.0 * g);
    let warm = eps_dot_start * dt / SQRT_2_3;
    let mut x = if warm > 0.0 && warm < frozen { warm } else { frozen };
    let tol = 1e-14 * norm;
    let mut last = f64::INFINITY;
    for it in 1..=MAX_ITERATIONS {
        let (r, slope, sigma) = residual(x);
        last = r.abs();
        if r.abs() <= tol || hi - lo <= 4.0 * f64::EPSILON * hi {
            let scale = 1.0 - 2.0 * g * x / norm;
            let de = SQRT_2_3 * x;
            return Ok(ReturnMapping { scale, d_eps_p: de, eps_dot: de / dt, flow_stress: sigma, iterations: it });
        }
        if r > 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - r / slope;
        x = if slope.is_finite() && slope < 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
    }
    Err(ReturnError::NoConvergence { residual: last, iterations: MAX_ITERATIONS })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets;
    use proptest::prelude::*;

    /// A return of trial (xx, yy, xy) under `law` lands on its yield surface, consistently
    /// (the deviator shrinks by exactly 2G Δλ), or is elastic inside it.
    fn lands_on_its_surface<L: FlowStressLaw>(
        law: &L,
        s: Deviator,
        eps: f64,
        t: f64,
        dt: f64,
    ) -> Result<ReturnMapping, TestCaseError> {
        let g = presets::ti6al4v().elastic.shear_modulus();
        let r = radial_return(s, eps, t, dt, g, law).unwrap();
        let back = s.scaled(r.scale);
        if r.is_plastic() {
            let sy = law.sigma(eps + r.d_eps_p, r.eps_dot, t);
            prop_assert!((back.von_mises() - sy).abs() < 1e-10 * sy, "σ_vM {} σ_y {}", back.von_mises(), sy);
            prop_assert!((r.flow_stress - sy).abs() <= 1e-12 * sy);
            let dl = r.d_eps_p / SQRT_2_3;
            prop_assert!((s.norm() - back.norm() - 2.0 * g * dl).abs() < 1e-9 * s.norm());
            prop_assert!(r.scale > 0.0 && r.scale < 1.0);
        } else {
            prop_assert!(s.von_mises() <= law.sigma(eps, 0.0, t) * (1.0 + 1e-15));
            prop_assert_eq!(r.scale, 1.0);
        }
        Ok(r)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        #[test]
        fn lands_on_the_yield_surface(
            xx in -5e9f64..5e9, yy in -5e9f64..5e9, xy in -3e9f64..3e9,
            eps in 0.0f64..4.0, t in 250.0f64..1850.0, log_dt in -11.0f64..-6.0,
        ) {
            // A traceless trial deviator.
            let s = Deviator { xx, yy, zz: -(xx + yy), xy };
            lands_on_its_surface(presets::ti6al4v().flow.johnson_cook(), s, eps, t, 10f64.powf(log_dt))?;
        }

        /// The softening TANH law through the same return; the model's dispatch gives the
        /// same bits (TANH has no cached path) and leaves the cache alone.
        #[test]
        fn a_softening_law_lands_on_its_yield_surface(
            xx in -5e9f64..5e9, yy in -5e9f64..5e9, xy in -3e9f64..3e9,
            eps in 0.0f64..4.0, t in 250.0f64..1850.0, log_dt in -11.0f64..-6.0,
        ) {
            let mat = presets::ti6al4v();
            let [a, b, c, d] = presets::TI6AL4V_TANH;
            let law = crate::Tanh { jc: *mat.flow.johnson_cook(), a, b, c, d };
            let s = Deviator { xx, yy, zz: -(xx + yy), xy };
            let dt = 10f64.powf(log_dt);
            let r = lands_on_its_surface(&law, s, eps, t, dt)?;
            let mut cache = HardeningCache::default();
            let g = mat.elastic.shear_modulus();
            prop_assert_eq!(radial_return_model(s, eps, t, dt, g, &FlowStressModel::Tanh(law), 0.0, &mut cache).unwrap(), r);
            prop_assert!(cache.eps_p.is_nan() && cache.value.is_nan(), "the cache is left alone");
        }
    }

    /// The parts of a return the cache must leave untouched: the decision, the returned
    /// deviator's scale, Δε_p, ε̇_p and the iterations, and the flow stress of a plastic step.
    fn same_bits(plain: &ReturnMapping, cached: &ReturnMapping) -> bool {
        plain.scale.to_bits() == cached.scale.to_bits()
            && plain.d_eps_p.to_bits() == cached.d_eps_p.to_bits()
            && plain.eps_dot.to_bits() == cached.eps_dot.to_bits()
            && plain.iterations == cached.iterations
            && (!plain.is_plastic() || plain.flow_stress.to_bits() == cached.flow_stress.to_bits())
    }

    #[test]
    fn a_cached_particle_returns_the_same_bits() {
        // One particle loaded in steps: elastic, plastic, elastic again at a new ε_p, hot,
        // warming by less and by more than the floor's headroom.
        let mat = presets::ti6al4v();
        let (jc, g) = (*mat.flow.johnson_cook(), mat.elastic.shear_modulus());
        let mut cache = HardeningCache::default();
        let mut eps = 0.0;
        let (mut floored, mut cached_eps, mut rate) = (0, 0.0, 0.0);
        for (k, (amp, t)) in [
            (1e8, 300.0),
            (1e8, 310.0),
            (2e9, 320.0),
            (1e8, 700.0),
            (1e8, 701.0),
            (3e9, 900.0),
            (2e8, 900.0),
            (2e8, 903.0),
            (2e8, 950.0),
        ]
        .into_iter()
        .enumerate()
        {
            let s = Deviator { xx: amp, yy: -0.5 * amp, zz: -0.5 * amp, xy: 0.3 * amp };
            let plain = radial_return_from(s, eps, t, 1e-9, g, &jc, rate).unwrap();
            let cached = radial_return_cached(s, eps, t, 1e-9, g, &jc, rate, &mut cache).unwrap();
            assert!(same_bits(&plain, &cached), "step {k}: {plain:?} {cached:?}");
            if !plain.is_plastic() && cached.flow_stress != plain.flow_stress {
                floored += 1;
                // The floor: below σ_y, by at most the headroom's worth of softening of σ_y
                // at the strain the cache last saw.
                assert!(cached.flow_stress < plain.flow_stress, "step {k}");
                let seen = jc.sigma(cached_eps, 0.0, t);
                assert!(cached.flow_stress > 0.995 * seen, "step {k}: {cached:?}, σ_y {seen:e}");
            } else {
                cached_eps = eps;
            }
            eps += plain.d_eps_p;
            rate = plain.eps_dot;
        }
        assert!(eps > 0.0, "the sequence must include plastic steps");
        assert!(floored >= 4, "the floor must decide some elastic steps, it decided {floored}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]
        /// Trials within a few parts in 10¹² of the yield surface, after a cache filled at a
        /// lower strain and temperature: the cached test decides as the exact one.
        #[test]
        fn the_floor_never_passes_a_plastic_trial(
            eps in 0.0f64..4.0, d_eps in prop_oneof![Just(0.0), 0.0f64..1e-3], t in 250.0f64..1900.0,
            warm in prop_oneof![Just(FLOOR_HEADROOM_K), 0.0f64..6.0], rel in -5e-12f64..5e-12,
            mix in -1.0f64..1.0,
        ) {
            prop_assert!(same_decision(eps, d_eps, t, warm, rel, mix).0);
        }
    }

    /// Fills a cache at (ε_p, T − warm), then tests a trial on the yield surface of
    /// (ε_p + dε, T) scaled by 1 + rel, with the cache and without: (the same bits, the
    /// cached floor decided).
    fn same_decision(eps: f64, d_eps: f64, t: f64, warm: f64, rel: f64, mix: f64) -> (bool, bool) {
        let mat = presets::ti6al4v();
        let (jc, g) = (*mat.flow.johnson_cook(), mat.elastic.shear_modulus());
        let mut cache = HardeningCache::default();
        // Fill the cache exactly at (ε_p, T − warm), with a trial that stays elastic: the
        // first call sets the hardening factor, the second the thermal floor.
        let tiny = Deviator { xx: 1.0, yy: -1.0, zz: 0.0, xy: 0.0 };
        radial_return_cached(tiny, eps, t - warm, 1e-9, g, &jc, 0.0, &mut cache).unwrap();
        radial_return_cached(tiny, eps, t - warm, 1e-9, g, &jc, 0.0, &mut cache).unwrap();
        // A trial on the yield surface at (ε_p + dε, T), nudged by `rel`.
        let sy = jc.sigma(eps + d_eps, 0.0, t);
        let dir = Deviator { xx: 1.0, yy: mix, zz: -1.0 - mix, xy: 0.5 * mix };
        let s = dir.scaled(SQRT_2_3 * sy * (1.0 + rel) / dir.norm());
        let plain = radial_return(s, eps + d_eps, t, 1e-9, g, &jc).unwrap();
        let cached = radial_return_cached(s, eps + d_eps, t, 1e-9, g, &jc, 0.0, &mut cache).unwrap();
        (same_bits(&plain, &cached), cached.flow_stress != plain.flow_stress)
    }

    #[test]
    fn the_floor_is_tight() {
        // At the cap's temperature and the cached strain, the floor lies a few parts in 10¹²
        // under σ_y: a trial 1e-11 under the surface is decided by it, one 1e-13 under is not.
        for t in [300.0, 800.0, 1500.0] {
            assert_eq!(same_decision(0.5, 0.0, t, FLOOR_HEADROOM_K, -1e-11, 0.3), (true, true), "T = {t}");
            assert_eq!(same_decision(0.5, 0.0, t, FLOOR_HEADROOM_K, -1e-13, 0.3), (true, false), "T = {t}");
        }
    }

    #[test]
    fn a_warm_start_finds_the_same_root_in_fewer_iterates() {
        // Trials built on the yield surface of a known rate, as a particle in steady flow
        // sees them; started 1 % off that rate, and cold.
        let mat = presets::ti6al4v();
        let (jc, g) = (*mat.flow.johnson_cook(), mat.elastic.shear_modulus());
        let (eps, dt) = (1.0, 5e-10);
        for rate in [1e3, 1e5, 1e7] {
            for t in [400.0, 900.0, 1300.0] {
                let de = rate * dt;
                let norm = SQRT_2_3 * jc.sigma(eps + de, rate, t) + 2.0 * g * de / SQRT_2_3;
                let dir = Deviator { xx: 1.0, yy: -0.4, zz: -0.6, xy: 0.2 };
                let s = dir.scaled(norm / dir.norm());
                let cold = radial_return(s, eps, t, dt, g, &jc).unwrap();
                for start in [0.99 * rate, 1.01 * rate] {
                    let warm = radial_return_from(s, eps, t, dt, g, &jc, start).unwrap();
                    assert!(warm.iterations <= 4, "ε̇ {rate:e}, T {t}: {} iterates", warm.iterations);
                    assert!(warm.iterations <= cold.iterations);
                    assert!((warm.eps_dot - rate).abs() <= 1e-12 * rate, "{warm:?}");
                    assert!((warm.eps_dot - cold.eps_dot).abs() <= 1e-12 * rate);
                }
                // A start above the perfectly plastic estimate falls back to it.
                let high = radial_return_from(s, eps, t, dt, g, &jc, 1e6 * rate).unwrap();
                assert_eq!(high, cold);
            }
        }
    }

    #[test]
    fn jaumann_rate_is_traceless_and_objective_under_spin() {
        let s = Deviator { xx: 3.0, yy: -1.0, zz: -2.0, xy: 0.5 };
        // A rigid spin (L skew) only rotates S: the rate leaves ‖S‖ unchanged.
        let spin = s.jaumann_rate([[0.0, 0.7], [-0.7, 0.0]], 10.0, 1.1);
        let d = 2.0 * (s.xx * spin.xx + s.yy * spin.yy + s.zz * spin.zz + 2.0 * s.xy * spin.xy);
        assert!(d.abs() < 1e-12);
        assert_eq!(spin.zz, 0.0);
        // A volumetric rate (in-plane, so D′ ≠ 0 in plane strain) on S = 0 at J = 1:
        // 2G D′ alone; any rate keeps the trace at zero.
        let r = Deviator::default().jaumann_rate([[1.0, 0.0], [0.0, 1.0]], 10.0, 1.0);
        assert!((r.xx - 20.0 / 3.0).abs() < 1e-12 && (r.zz + 40.0 / 3.0).abs() < 1e-12);
        let r = s.jaumann_rate([[0.3, -1.2], [0.4, -0.9]], 10.0, 0.97);
        assert!((r.xx + r.yy + r.zz).abs() < 1e-12);
    }

    /// A particle's stored energy V J S:S/4G (V = J V0) changes by exactly its
    /// deviatoric stress power V S:D′, whatever L: the identity that closes the books.
    /// Per unit current volume, d(V J S:S)/dt / V = J (2 tr D S:S + 2 S:Ṡ) with J̇ = J tr D.
    #[test]
    fn the_stored_energy_changes_by_the_stress_power() {
        let (g, j) = (40e9, 0.98);
        let s = Deviator { xx: 3e8, yy: -1e8, zz: -2e8, xy: 5e7 };
        for l in [[[0.3, -1.2], [0.4, -0.9]], [[2.0, 0.5], [0.1, 1.5]], [[0.0, 1.0], [0.0, 0.0]]] {
            let r = s.jaumann_rate(l, g, j);
            let tr = l[0][0] + l[1][1];
            let ss = s.xx * s.xx + s.yy * s.yy + s.zz * s.zz + 2.0 * s.xy * s.xy;
            let s_rate = s.xx * r.xx + s.yy * r.yy + s.zz * r.zz + 2.0 * s.xy * r.xy;
            let de = j * (2.0 * tr * ss + 2.0 * s_rate) / (4.0 * g);
            let d_xy = 0.5 * (l[0][1] + l[1][0]);
            let power = s.xx * l[0][0] + s.yy * l[1][1] + 2.0 * s.xy * d_xy;
            assert!((de - power).abs() <= 1e-12 * power.abs().max(1.0), "L {l:?}: {de:e} against {power:e}");
        }
        // At J = 1 the energy is S:S/4G.
        assert!((s.energy_density(g, 1.0) - (9e16 + 1e16 + 4e16 + 2.0 * 2.5e15) / (4.0 * g)).abs() < 1e-6);
    }

    #[test]
    fn melted_material_loses_its_deviator() {
        let mat = presets::ti6al4v();
        let s = Deviator { xx: 1e8, yy: -1e8, zz: 0.0, xy: 5e7 };
        let r = radial_return(s, 0.2, 2000.0, 1e-9, mat.elastic.shear_modulus(), mat.flow.johnson_cook()).unwrap();
        assert!(r.scale.abs() < 1e-12);
        assert_eq!(r.flow_stress, 0.0);
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let mat = presets::ti6al4v();
        let s = Deviator { xx: f64::NAN, ..Default::default() };
        let g = mat.elastic.shear_modulus();
        assert!(matches!(
            radial_return(s, 0.0, 300.0, 1e-9, g, mat.flow.johnson_cook()),
            Err(ReturnError::InvalidInput { .. })
        ));
        let s = Deviator { xx: 1e9, ..Default::default() };
        assert!(matches!(
            radial_return(s, 0.0, 300.0, 0.0, g, mat.flow.johnson_cook()),
            Err(ReturnError::InvalidInput { .. })
        ));
    }
}
