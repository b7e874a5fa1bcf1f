//! The implicit radial return of J2 plasticity with a rate- and temperature-dependent flow
//! stress (Simo & Hughes 1998, ch. 3), in the plane-strain deviator (xx, yy, zz, xy).
//!
//! With the trial deviator S* and ‖S*‖ = sqrt(S*:S*), find Δλ ≥ 0 with
//!
//! g(Δλ) = ‖S*‖ − 2G Δλ − sqrt(2/3) σ_y(ε_p + sqrt(2/3) Δλ, sqrt(2/3) Δλ / Δt, T) = 0,
//!
//! then S = S* (1 − 2G Δλ / ‖S*‖), Δε_p = sqrt(2/3) Δλ, ε̇_p = Δε_p / Δt. g decreases
//! strictly in Δλ, is positive at 0 for a plastic step and non-positive at ‖S*‖ / 2G, so the
//! root is bracketed; Newton steps that leave the bracket are replaced by bisection.

use crate::JohnsonCook;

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
    /// Elastic strain energy density S:S / (4G) [J m⁻³] for shear modulus `g` \[Pa\].
    #[inline]
    pub fn energy_density(&self, g: f64) -> f64 {
        let n = self.norm();
        n * n / (4.0 * g)
    }
    /// True when every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.xx.is_finite() && self.yy.is_finite() && self.zz.is_finite() && self.xy.is_finite()
    }

    /// The Jaumann (objective) rate of the deviator in plane strain [Pa s⁻¹]:
    /// dS/dt = 2G (D − ⅓ tr D I) + Ω S − S Ω, with the velocity gradient
    /// `l[a][b]` = ∂v_a/∂x_b [s⁻¹], D = sym L, Ω = skew L and D_zz = 0.
    #[inline]
    pub fn jaumann_rate(&self, l: [[f64; 2]; 2], g: f64) -> Deviator {
        let tr = l[0][0] + l[1][1];
        let d_xy = 0.5 * (l[0][1] + l[1][0]);
        // Ω_xy = ½ (∂v_x/∂y − ∂v_y/∂x); the only rotation in the plane.
        let w = 0.5 * (l[0][1] - l[1][0]);
        Deviator {
            xx: 2.0 * g * (l[0][0] - tr / 3.0) + 2.0 * w * self.xy,
            yy: 2.0 * g * (l[1][1] - tr / 3.0) - 2.0 * w * self.xy,
            zz: 2.0 * g * (-tr / 3.0),
            xy: 2.0 * g * d_xy + w * (self.yy - self.xx),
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

/// Returns the trial deviator `s` to the yield surface of `jc` at plastic strain `eps_p`,
/// temperature `t` \[K\], time step `dt` \[s\] and shear modulus `g` \[Pa\].
pub fn radial_return(
    s: Deviator,
    eps_p: f64,
    t: f64,
    dt: f64,
    g: f64,
    jc: &JohnsonCook,
) -> Result<ReturnMapping, ReturnError> {
    radial_return_cached(s, eps_p, t, dt, g, jc, &mut HardeningCache::default())
}

/// The hardening factor A + B ε_p^n at the last ε_p a particle returned from: while a
/// particle stays elastic its ε_p does not change, and its trial test needs no power.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HardeningCache {
    eps_p: f64,
    value: f64,
}

impl Default for HardeningCache {
    /// An empty cache (it matches no ε_p).
    fn default() -> Self {
        Self { eps_p: f64::NAN, value: f64::NAN }
    }
}

/// As [`radial_return`], with the particle's `cache` of its hardening factor: the same
/// result to the bit, with one power fewer while ε_p is unchanged.
pub fn radial_return_cached(
    s: Deviator,
    eps_p: f64,
    t: f64,
    dt: f64,
    g: f64,
    jc: &JohnsonCook,
    cache: &mut HardeningCache,
) -> Result<ReturnMapping, ReturnError> {
    let norm = s.norm();
    for (what, value) in [("‖S*‖", norm), ("ε_p", eps_p), ("T", t)] {
        if !value.is_finite() {
            return Err(ReturnError::InvalidInput { what, value });
        }
    }
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(ReturnError::InvalidInput { what: "Δt", value: dt });
    }
    // T is fixed during the return: its factor is formed once.
    let th = jc.thermal_factor(t);
    if cache.eps_p.to_bits() != eps_p.to_bits() {
        *cache = HardeningCache { eps_p, value: jc.hardening_factor(eps_p) };
    }
    // σ_y(ε_p, 0, T): the rate factor is 1 at ε̇ = 0.
    let sigma0 = cache.value * 1.0 * th;
    if norm <= SQRT_2_3 * sigma0 {
        return Ok(ReturnMapping { scale: 1.0, d_eps_p: 0.0, eps_dot: 0.0, flow_stress: sigma0, iterations: 0 });
    }
    let residual = |dl: f64| {
        let de = SQRT_2_3 * dl;
        let f = jc.evaluate_at(eps_p + de, de / dt, th);
        let value = norm - 2.0 * g * dl - SQRT_2_3 * f.sigma;
        let slope = -2.0 * g - 2.0 / 3.0 * (f.d_eps + f.d_rate / dt);
        (value, slope, f.sigma)
    };
    let (mut lo, mut hi) = (0.0, norm / (2.0 * g));
    // Start from the perfectly plastic estimate.
    let mut x = (norm - SQRT_2_3 * sigma0) / (2.0 * g);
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

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]
        #[test]
        fn lands_on_the_yield_surface(
            xx in -5e9f64..5e9, yy in -5e9f64..5e9, xy in -3e9f64..3e9,
            eps in 0.0f64..4.0, t in 250.0f64..1850.0, log_dt in -11.0f64..-6.0,
        ) {
            let mat = presets::ti6al4v();
            let jc = mat.johnson_cook;
            let g = mat.elastic.shear_modulus();
            // A traceless trial deviator.
            let s = Deviator { xx, yy, zz: -(xx + yy), xy };
            let dt = 10f64.powf(log_dt);
            let r = radial_return(s, eps, t, dt, g, &jc).unwrap();
            let back = s.scaled(r.scale);
            if r.is_plastic() {
                let sy = jc.sigma(eps + r.d_eps_p, r.eps_dot, t);
                prop_assert!((back.von_mises() - sy).abs() < 1e-10 * sy, "σ_vM {} σ_y {}", back.von_mises(), sy);
                prop_assert!((r.flow_stress - sy).abs() <= 1e-12 * sy);
                // Consistency: the deviator shrank by exactly 2G Δλ.
                let dl = r.d_eps_p / SQRT_2_3;
                prop_assert!((s.norm() - back.norm() - 2.0 * g * dl).abs() < 1e-9 * s.norm());
                prop_assert!(r.scale > 0.0 && r.scale < 1.0);
            } else {
                prop_assert!(s.von_mises() <= jc.sigma(eps, 0.0, t) * (1.0 + 1e-15));
                prop_assert_eq!(r.scale, 1.0);
            }
        }
    }

    #[test]
    fn a_cached_hardening_changes_no_bit() {
        // One particle loaded in steps: elastic, plastic, elastic again at a new ε_p, hot.
        let mat = presets::ti6al4v();
        let (jc, g) = (mat.johnson_cook, mat.elastic.shear_modulus());
        let mut cache = HardeningCache::default();
        let mut eps = 0.0;
        for (k, (amp, t)) in
            [(1e8, 300.0), (1e8, 310.0), (2e9, 320.0), (1e8, 700.0), (3e9, 900.0), (2e8, 900.0)].into_iter().enumerate()
        {
            let s = Deviator { xx: amp, yy: -0.5 * amp, zz: -0.5 * amp, xy: 0.3 * amp };
            let plain = radial_return(s, eps, t, 1e-9, g, &jc).unwrap();
            let cached = radial_return_cached(s, eps, t, 1e-9, g, &jc, &mut cache).unwrap();
            assert_eq!(format!("{plain:?}"), format!("{cached:?}"), "step {k}");
            assert_eq!(plain.flow_stress.to_bits(), cached.flow_stress.to_bits());
            eps += plain.d_eps_p;
        }
        assert!(eps > 0.0, "the sequence must include plastic steps");
    }

    #[test]
    fn jaumann_rate_is_traceless_and_objective_under_spin() {
        let s = Deviator { xx: 3.0, yy: -1.0, zz: -2.0, xy: 0.5 };
        // A rigid spin (L skew) only rotates S: the rate leaves ‖S‖ unchanged.
        let spin = s.jaumann_rate([[0.0, 0.7], [-0.7, 0.0]], 10.0);
        let d = 2.0 * (s.xx * spin.xx + s.yy * spin.yy + s.zz * spin.zz + 2.0 * s.xy * spin.xy);
        assert!(d.abs() < 1e-12);
        assert_eq!(spin.zz, 0.0);
        // A volumetric rate produces no deviator; any rate keeps the trace at zero.
        let r = Deviator::default().jaumann_rate([[1.0, 0.0], [0.0, 1.0]], 10.0);
        assert!((r.xx - 20.0 / 3.0).abs() < 1e-12 && (r.zz + 40.0 / 3.0).abs() < 1e-12);
        let r = s.jaumann_rate([[0.3, -1.2], [0.4, -0.9]], 10.0);
        assert!((r.xx + r.yy + r.zz).abs() < 1e-12);
    }

    #[test]
    fn melted_material_loses_its_deviator() {
        let mat = presets::ti6al4v();
        let s = Deviator { xx: 1e8, yy: -1e8, zz: 0.0, xy: 5e7 };
        let r = radial_return(s, 0.2, 2000.0, 1e-9, mat.elastic.shear_modulus(), &mat.johnson_cook).unwrap();
        assert!(r.scale.abs() < 1e-12);
        assert_eq!(r.flow_stress, 0.0);
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        let mat = presets::ti6al4v();
        let s = Deviator { xx: f64::NAN, ..Default::default() };
        let g = mat.elastic.shear_modulus();
        assert!(matches!(
            radial_return(s, 0.0, 300.0, 1e-9, g, &mat.johnson_cook),
            Err(ReturnError::InvalidInput { .. })
        ));
        let s = Deviator { xx: 1e9, ..Default::default() };
        assert!(matches!(
            radial_return(s, 0.0, 300.0, 0.0, g, &mat.johnson_cook),
            Err(ReturnError::InvalidInput { .. })
        ));
    }
}
