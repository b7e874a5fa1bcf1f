//! The Johnson–Cook (1983) flow stress.
//!
//! σ_y = [A + B ε_p^n] · [1 + C ln(ε̇_p / ε̇_0)] · [1 − θ^m],  θ = (T − T_r)/(T_m − T_r).
//!
//! Choices (documented in `docs/model.md`): the rate factor is 1 for
//! ε̇_p ≤ ε̇_0 (no softening below the reference rate: ln is clipped at 0), and θ is clamped
//! to [0, 1], so the material carries no deviatoric stress at or above T_m and is not
//! strengthened below T_r.

/// Johnson–Cook parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JohnsonCook {
    /// Initial yield stress A \[Pa\].
    pub a: f64,
    /// Hardening modulus B \[Pa\].
    pub b: f64,
    /// Strain-rate sensitivity C [–].
    pub c: f64,
    /// Thermal-softening exponent m [–].
    pub m: f64,
    /// Hardening exponent n [–].
    pub n: f64,
    /// Reference strain rate ε̇_0 [s⁻¹].
    pub eps_dot_0: f64,
    /// Reference (room) temperature T_r \[K\].
    pub t_ref: f64,
    /// Melting temperature T_m \[K\].
    pub t_melt: f64,
}

/// The flow stress and its partial derivatives at one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowStress {
    /// σ_y \[Pa\].
    pub sigma: f64,
    /// ∂σ_y/∂ε_p \[Pa\]; +∞ at ε_p = 0 when n < 1.
    pub d_eps: f64,
    /// ∂σ_y/∂ε̇_p [Pa s].
    pub d_rate: f64,
    /// ∂σ_y/∂T [Pa K⁻¹].
    pub d_temp: f64,
}

/// d(B ε^n)/dε at ε = 0 \[Pa\]: +∞ for n < 1, B for n = 1, 0 for n > 1.
#[inline]
pub(crate) fn power_slope_at_zero(b: f64, n: f64) -> f64 {
    if n < 1.0 {
        f64::INFINITY
    } else if n == 1.0 {
        b
    } else {
        0.0
    }
}

impl JohnsonCook {
    /// Strain-hardening factor A + B ε_p^n \[Pa\] and its derivative.
    #[inline]
    fn hardening(&self, eps: f64) -> (f64, f64) {
        let eps = eps.max(0.0);
        let power = eps.powf(self.n);
        let value = self.a + self.b * power;
        // ε^(n−1) as ε^n / ε: one power for both.
        let slope = if eps > 0.0 { self.b * self.n * (power / eps) } else { power_slope_at_zero(self.b, self.n) };
        (value, slope)
    }

    /// Rate factor 1 + C ln(ε̇/ε̇_0) for ε̇ > ε̇_0, else 1, and its derivative.
    #[inline]
    fn rate(&self, eps_dot: f64) -> (f64, f64) {
        if eps_dot > self.eps_dot_0 {
            (1.0 + self.c * (eps_dot / self.eps_dot_0).ln(), self.c / eps_dot)
        } else {
            (1.0, 0.0)
        }
    }

    /// The homologous temperature θ clamped to [0, 1].
    #[inline]
    pub fn homologous(&self, t: f64) -> f64 {
        ((t - self.t_ref) / (self.t_melt - self.t_ref)).clamp(0.0, 1.0)
    }

    /// Thermal factor 1 − θ^m and its derivative in T.
    #[inline]
    fn thermal(&self, t: f64) -> (f64, f64) {
        let theta = self.homologous(t);
        let value = 1.0 - theta.powf(self.m);
        let slope = if theta > 0.0 && theta < 1.0 {
            -self.m * theta.powf(self.m - 1.0) / (self.t_melt - self.t_ref)
        } else {
            0.0
        };
        (value, slope)
    }

    /// The rate factor and its derivative, for models built on this one.
    #[inline]
    pub(crate) fn rate_factor(&self, eps_dot: f64) -> (f64, f64) {
        self.rate(eps_dot)
    }

    /// The thermal factor and its derivative in T, for models built on this one.
    #[inline]
    pub(crate) fn thermal_with_slope(&self, t: f64) -> (f64, f64) {
        self.thermal(t)
    }

    /// The hardening factor A + B ε_p^n alone \[Pa\].
    #[inline]
    pub fn hardening_factor(&self, eps: f64) -> f64 {
        self.hardening(eps).0
    }

    /// The thermal factor 1 − θ^m alone, for [`evaluate_at`](Self::evaluate_at).
    #[inline]
    pub fn thermal_factor(&self, t: f64) -> f64 {
        self.thermal(t).0
    }

    /// σ_y with the thermal factor `th` of [`thermal_factor`](Self::thermal_factor) given
    /// (it stays fixed while a return map iterates on ε_p and ε̇_p), and ∂σ_y/∂ε_p,
    /// ∂σ_y/∂ε̇_p: the bits of [`evaluate`](Self::evaluate) (`d_temp` is not formed, 0).
    #[inline]
    pub fn evaluate_at(&self, eps: f64, eps_dot: f64, th: f64) -> FlowStress {
        let (h, dh) = self.hardening(eps);
        let (r, dr) = self.rate(eps_dot);
        let d_eps = if h * r * th == 0.0 && dh.is_infinite() { 0.0 } else { dh * r * th };
        FlowStress { sigma: h * r * th, d_eps, d_rate: h * dr * th, d_temp: 0.0 }
    }

    /// σ_y(ε_p, ε̇_p, T) \[Pa\].
    #[inline]
    pub fn sigma(&self, eps: f64, eps_dot: f64, t: f64) -> f64 {
        self.hardening(eps).0 * self.rate(eps_dot).0 * self.thermal(t).0
    }

    /// σ_y and its three partial derivatives.
    #[inline]
    pub fn evaluate(&self, eps: f64, eps_dot: f64, t: f64) -> FlowStress {
        let (h, dh) = self.hardening(eps);
        let (r, dr) = self.rate(eps_dot);
        let (th, dth) = self.thermal(t);
        let d_eps = if h * r * th == 0.0 && dh.is_infinite() { 0.0 } else { dh * r * th };
        FlowStress { sigma: h * r * th, d_eps, d_rate: h * dr * th, d_temp: h * r * dth }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::presets;

    fn jc() -> JohnsonCook {
        *presets::ti6al4v().flow.johnson_cook()
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let jc = jc();
        for &eps in &[1e-4, 0.01, 0.3, 1.0, 3.0] {
            for &rate in &[10.0, 1e3, 1e5, 1e7] {
                for &t in &[350.0, 700.0, 1200.0, 1800.0] {
                    let f = jc.evaluate(eps, rate, t);
                    let fd = |g: &dyn Fn(f64) -> f64, x: f64, h: f64| (g(x + h) - g(x - h)) / (2.0 * h);
                    let de = fd(&|e| jc.sigma(e, rate, t), eps, 1e-6 * eps);
                    let dr = fd(&|r| jc.sigma(eps, r, t), rate, 1e-6 * rate);
                    let dt = fd(&|tt| jc.sigma(eps, rate, tt), t, 1e-3);
                    assert!(
                        (f.d_eps - de).abs() < 1e-6 * de.abs().max(1.0),
                        "dε at {eps},{rate},{t}: {} vs {de}",
                        f.d_eps
                    );
                    assert!((f.d_rate - dr).abs() < 1e-6 * dr.abs().max(1e-3), "dε̇: {} vs {dr}", f.d_rate);
                    assert!((f.d_temp - dt).abs() < 1e-6 * dt.abs().max(1.0), "dT: {} vs {dt}", f.d_temp);
                }
            }
        }
    }

    #[test]
    fn the_thermal_factor_given_gives_the_same_bits() {
        let m = jc();
        for &(e, r, t) in &[(0.0, 0.0, 300.0), (0.3, 1e4, 900.0), (1e-9, 0.5, 1800.0), (2.0, 1e6, 2000.0)] {
            let (a, b) = (m.evaluate(e, r, t), m.evaluate_at(e, r, m.thermal_factor(t)));
            assert_eq!(
                (a.sigma.to_bits(), a.d_eps.to_bits(), a.d_rate.to_bits()),
                (b.sigma.to_bits(), b.d_eps.to_bits(), b.d_rate.to_bits())
            );
        }
    }

    #[test]
    fn guards_and_limits() {
        let jc = jc();
        // Reference state: σ_y = A.
        assert_eq!(jc.sigma(0.0, 0.0, jc.t_ref), jc.a);
        assert_eq!(jc.sigma(0.0, jc.eps_dot_0, jc.t_ref), jc.a);
        // Below the reference rate and temperature nothing changes.
        assert_eq!(jc.sigma(0.1, 1e-3, 200.0), jc.sigma(0.1, 1.0, jc.t_ref));
        // At and above melting there is no strength.
        assert_eq!(jc.sigma(0.5, 1e4, jc.t_melt), 0.0);
        assert_eq!(jc.sigma(0.5, 1e4, 3000.0), 0.0);
        // The hardening slope is unbounded at ε_p = 0 for n < 1, but finite where σ = 0.
        assert!(jc.evaluate(0.0, 1.0, 300.0).d_eps.is_infinite());
        assert_eq!(jc.evaluate(0.0, 1.0, 3000.0).d_eps, 0.0);
        // A hand-computed value: ε = 0.5, ε̇ = 1e4, T = 600 K.
        let theta: f64 = 300.0 / 1578.0;
        let expected = (862e6 + 331e6 * 0.5f64.powf(0.35)) * (1.0 + 0.01 * 1e4f64.ln()) * (1.0 - theta.powf(0.8));
        assert!((jc.sigma(0.5, 1e4, 600.0) - expected).abs() < 1e-6);
    }
}
