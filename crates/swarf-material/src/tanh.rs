//! The hyperbolic-tangent (TANH) modification of Johnson–Cook for strain softening
//! (Calamaz, Coupard & Girot 2008; Sima & Özel 2010):
//!
//! σ_y = [A + B ε^n exp(−ε^a)] · [1 + C ln(ε̇/ε̇_0)] · [1 − θ^m] · [D + (1 − D) tanh(1/(ε + S)^c)],
//!
//! D = 1 − τ^d, S = τ^b, τ = T/T_m clamped to [0, 1] (absolute temperatures), and θ, the rate
//! factor and their clipping exactly as in [`JohnsonCook`]. Above a temperature-dependent
//! strain the last factor falls from 1 towards D, and exp(−ε^a) takes back the hardening:
//! the material softens with strain, the mechanism of adiabatic shear bands in this model.
//!
//! The limit at small strain and low temperature is Johnson–Cook, but not exactly:
//! σ_TANH / σ_JC = [1 − B ε^n (1 − e^(−ε^a)) / (A + B ε^n)] · [1 − (1 − D)(1 − tanh((ε + S)^(−c)))],
//! so the relative departure is at most B ε^(n+a)/A + τ^d (1 − tanh(S^(−c) (1 + ε/S)^(−c))).
//! For the Ti6Al4V values at T = T_r = 300 K and ε ≤ 10⁻³ that is under 10⁻⁶.

use crate::{FlowStress, JohnsonCook};

/// TANH parameters: the Johnson–Cook part and the four softening constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tanh {
    /// The Johnson–Cook constants A, B, C, m, n, ε̇_0, T_r, T_m.
    pub jc: JohnsonCook,
    /// a [–]: exp(−ε^a) on the hardening term.
    pub a: f64,
    /// b [–]: S = (T/T_m)^b, the strain shift of the softening.
    pub b: f64,
    /// c [–]: the steepness of tanh(1/(ε + S)^c).
    pub c: f64,
    /// d [–]: D = 1 − (T/T_m)^d, the floor the softening factor falls to.
    pub d: f64,
}

/// The temperature's part of a TANH flow stress, formed once per return map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TanhAtTemperature {
    /// 1 − θ^m [–].
    pub thermal: f64,
    /// D = 1 − τ^d [–].
    pub floor: f64,
    /// S = τ^b [–].
    pub shift: f64,
}

impl Tanh {
    /// τ = T/T_m clamped to [0, 1].
    #[inline]
    fn ratio(&self, t: f64) -> f64 {
        (t / self.jc.t_melt).clamp(0.0, 1.0)
    }

    /// The factors of temperature T \[K\].
    #[inline]
    pub fn at_temperature(&self, t: f64) -> TanhAtTemperature {
        let tau = self.ratio(t);
        TanhAtTemperature { thermal: self.jc.thermal_factor(t), floor: 1.0 - tau.powf(self.d), shift: tau.powf(self.b) }
    }

    /// A + B ε^n exp(−ε^a) [Pa] and its derivative in ε (+∞ at ε = 0 for n < 1).
    #[inline]
    fn hardening(&self, eps: f64) -> (f64, f64) {
        let jc = &self.jc;
        let eps = eps.max(0.0);
        let power = eps.powf(jc.n);
        let decay = (-eps.powf(self.a)).exp();
        let value = jc.a + jc.b * power * decay;
        // d/dε [ε^n e^(−ε^a)] = ε^n e^(−ε^a) (n/ε − a ε^(a−1)).
        // At ε = 0 the decay is 1 with zero slope: the slope of B ε^n alone.
        let slope = if eps > 0.0 {
            jc.b * power * decay * (jc.n / eps - self.a * eps.powf(self.a - 1.0))
        } else {
            crate::johnson_cook::power_slope_at_zero(jc.b, jc.n)
        };
        (value, slope)
    }

    /// D + (1 − D) tanh(u), u = (ε + S)^(−c), with ∂/∂ε and the two partials in D and S.
    #[inline]
    fn softening(&self, eps: f64, floor: f64, shift: f64) -> (f64, f64, f64, f64) {
        let base = eps.max(0.0) + shift;
        if base <= 0.0 {
            // u = +∞: no softening, and none nearby.
            return (1.0, 0.0, 0.0, 0.0);
        }
        let u = base.powf(-self.c);
        let th = u.tanh();
        let sech2 = 1.0 - th * th;
        let value = floor + (1.0 - floor) * th;
        // du/dε = du/dS = −c u / (ε + S).
        let du = -self.c * u / base;
        let d_eps = (1.0 - floor) * sech2 * du;
        (value, d_eps, 1.0 - th, d_eps)
    }

    /// σ_y with the temperature's factors `at` given, and ∂σ_y/∂ε_p, ∂σ_y/∂ε̇_p (`d_temp` 0).
    #[inline]
    pub fn evaluate_at(&self, eps: f64, eps_dot: f64, at: &TanhAtTemperature) -> FlowStress {
        let (h, dh) = self.hardening(eps);
        let (r, dr) = self.jc.rate_factor(eps_dot);
        let (phi, dphi, _, _) = self.softening(eps, at.floor, at.shift);
        let th = at.thermal;
        let sigma = h * r * th * phi;
        let d_eps = if sigma == 0.0 && dh.is_infinite() { 0.0 } else { (dh * phi + h * dphi) * r * th };
        FlowStress { sigma, d_eps, d_rate: h * dr * th * phi, d_temp: 0.0 }
    }

    /// σ_y and its three partial derivatives.
    pub fn evaluate(&self, eps: f64, eps_dot: f64, t: f64) -> FlowStress {
        let at = self.at_temperature(t);
        let mut f = self.evaluate_at(eps, eps_dot, &at);
        let (h, _) = self.hardening(eps);
        let (r, _) = self.jc.rate_factor(eps_dot);
        let (phi, _, d_floor, d_shift) = self.softening(eps, at.floor, at.shift);
        let (_, d_thermal) = self.jc.thermal_with_slope(t);
        let tau = self.ratio(t);
        let t_m = self.jc.t_melt;
        // dD/dT = −d τ^(d−1)/T_m, dS/dT = b τ^(b−1)/T_m inside (0, 1), else 0.
        let (dd, ds) = if tau > 0.0 && tau < 1.0 {
            (-self.d * tau.powf(self.d - 1.0) / t_m, self.b * tau.powf(self.b - 1.0) / t_m)
        } else {
            (0.0, 0.0)
        };
        let d_phi = d_floor * dd + d_shift * ds;
        f.d_temp = h * r * (d_thermal * phi + at.thermal * d_phi);
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{FlowStressLaw, presets};

    /// The published Ti6Al4V softening constants on the Johnson–Cook part of the presets.
    fn law() -> Tanh {
        Tanh { jc: *presets::ti6al4v().flow.johnson_cook(), a: 1.6, b: 0.4, c: 6.0, d: 1.0 }
    }

    #[test]
    fn hand_computed_points() {
        let m = law();
        let jc = m.jc;
        for &(eps, rate, t) in &[(0.5, 1e4, 600.0), (1.5, 1e5, 900.0), (3.0, 10.0, 1200.0), (0.05, 0.5, 300.0)] {
            let theta: f64 = ((t - 300.0) / 1578.0_f64).clamp(0.0, 1.0);
            let tau: f64 = t / 1878.0;
            let d = 1.0 - tau;
            let s = tau.powf(0.4);
            let rate_factor = if rate > 1.0 { 1.0 + 0.01 * f64::ln(rate) } else { 1.0 };
            let expected = (862e6 + 331e6 * f64::powf(eps, 0.35) * f64::exp(-f64::powf(eps, 1.6)))
                * rate_factor
                * (1.0 - theta.powf(0.8))
                * (d + (1.0 - d) * f64::tanh(1.0 / (eps + s).powi(6)));
            let got = m.sigma(eps, rate, t);
            assert!((got - expected).abs() <= 1e-12 * expected, "{eps},{rate},{t}: {got} vs {expected}");
            // The softening is real: below Johnson–Cook at large strain and high temperature.
            if eps >= 1.5 {
                assert!(got < 0.9 * jc.sigma(eps, rate, t), "{eps},{t}: {got} vs {}", jc.sigma(eps, rate, t));
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let m = law();
        for &eps in &[1e-3, 0.05, 0.3, 1.0, 2.0, 4.0] {
            for &rate in &[10.0, 1e3, 1e5, 1e7] {
                for &t in &[350.0, 700.0, 1200.0, 1800.0] {
                    let f = m.evaluate(eps, rate, t);
                    let fd = |g: &dyn Fn(f64) -> f64, x: f64, h: f64| (g(x + h) - g(x - h)) / (2.0 * h);
                    let de = fd(&|e| m.sigma(e, rate, t), eps, 1e-6 * eps);
                    let dr = fd(&|r| m.sigma(eps, r, t), rate, 1e-6 * rate);
                    let dt = fd(&|tt| m.sigma(eps, rate, tt), t, 1e-3);
                    let scale = m.sigma(eps, rate, t);
                    assert!(
                        (f.d_eps - de).abs() < 1e-6 * de.abs().max(1e-3 * scale),
                        "dε at {eps},{rate},{t}: {} vs {de}",
                        f.d_eps
                    );
                    assert!(
                        (f.d_rate - dr).abs() < 1e-6 * dr.abs().max(1e-3),
                        "dε̇ at {eps},{rate},{t}: {} vs {dr}",
                        f.d_rate
                    );
                    assert!(
                        (f.d_temp - dt).abs() < 1e-5 * dt.abs().max(1e3),
                        "dT at {eps},{rate},{t}: {} vs {dt}",
                        f.d_temp
                    );
                    let at = m.evaluate_at(eps, rate, &m.at_temperature(t));
                    assert_eq!((at.sigma, at.d_eps, at.d_rate), (f.sigma, f.d_eps, f.d_rate));
                }
            }
        }
    }

    /// Johnson–Cook is the limit at small strain and low temperature, within the bound of
    /// the module's documentation; at ε = 0 and T_r it is exact in floating point.
    #[test]
    fn johnson_cook_at_small_strain_and_low_temperature() {
        let m = law();
        let jc = m.jc;
        assert_eq!(m.sigma(0.0, 0.0, 300.0), jc.sigma(0.0, 0.0, 300.0));
        for &eps in &[1e-6, 1e-4, 1e-3] {
            for &t in &[300.0, 350.0, 400.0] {
                for &rate in &[0.1, 1e3, 1e6] {
                    let rel = (m.sigma(eps, rate, t) / jc.sigma(eps, rate, t) - 1.0).abs();
                    let tau: f64 = t / jc.t_melt;
                    let s = tau.powf(m.b);
                    let bound = jc.b * eps.powf(jc.n + m.a) / jc.a
                        + tau.powf(m.d) * (1.0 - ((eps + s).powf(-m.c)).tanh())
                        + 1e-15;
                    assert!(rel <= bound && rel < 1e-6, "{eps},{t},{rate}: {rel:e} > {bound:e}");
                }
            }
        }
        // Not the limit far from it: at ε = 2, 900 K the softening has taken a third or more.
        assert!(m.sigma(2.0, 1e4, 900.0) < 0.67 * jc.sigma(2.0, 1e4, 900.0));
    }

    #[test]
    fn guards() {
        let m = law();
        assert_eq!(m.sigma(0.5, 1e4, m.jc.t_melt), 0.0);
        assert_eq!(m.sigma(0.5, 1e4, 3000.0), 0.0);
        assert!(m.evaluate(0.0, 1.0, 300.0).d_eps.is_infinite());
        assert_eq!(m.evaluate(0.0, 1.0, 3000.0).d_eps, 0.0);
        assert!(m.sigma(0.3, 1e4, 0.0).is_finite());
    }
}
