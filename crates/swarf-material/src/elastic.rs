//! Linear isotropic elasticity and the equation of state.

/// Young's modulus and Poisson's ratio of an isotropic solid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elastic {
    /// Young's modulus E \[Pa\].
    pub young: f64,
    /// Poisson's ratio ν [–], −1 < ν < 0.5.
    pub poisson: f64,
    /// Reference density ρ0 [kg m⁻³].
    pub density: f64,
}

impl Elastic {
    /// Bulk modulus K = E / (3 (1 − 2ν)) \[Pa\].
    pub fn bulk_modulus(&self) -> f64 {
        self.young / (3.0 * (1.0 - 2.0 * self.poisson))
    }
    /// Shear modulus G = E / (2 (1 + ν)) \[Pa\].
    pub fn shear_modulus(&self) -> f64 {
        self.young / (2.0 * (1.0 + self.poisson))
    }
    /// Bulk sound speed c0 = sqrt(K / ρ0) [m s⁻¹], the one in the equation of state.
    pub fn sound_speed(&self) -> f64 {
        (self.bulk_modulus() / self.density).sqrt()
    }
    /// Longitudinal (P-wave) speed sqrt((K + 4G/3) / ρ0) [m s⁻¹].
    pub fn p_wave_speed(&self) -> f64 {
        ((self.bulk_modulus() + 4.0 / 3.0 * self.shear_modulus()) / self.density).sqrt()
    }
    /// Pressure p = c0² (ρ − ρ0) \[Pa\] at density ρ [kg m⁻³].
    #[inline]
    pub fn pressure(&self, rho: f64) -> f64 {
        self.bulk_modulus() / self.density * (rho - self.density)
    }
    /// The potential of the equation of state per unit mass [J kg⁻¹],
    /// ψ(ρ) = (K/ρ0) (ln(ρ/ρ0) + ρ0/ρ − 1), so that p = ρ² dψ/dρ: the work done on a unit
    /// mass compressed from ρ0 to ρ. Near ρ0 it is p² / (2Kρ0) to second order.
    #[inline]
    pub fn pressure_energy(&self, rho: f64) -> f64 {
        // With e = ρ/ρ0 − 1: ln(1 + e) − e/(1 + e), free of cancellation for small e.
        let e = rho / self.density - 1.0;
        self.bulk_modulus() / self.density * (e.ln_1p() - e / (1.0 + e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moduli_of_ti6al4v() {
        let e = Elastic { young: 113.8e9, poisson: 0.35, density: 4430.0 };
        assert!((e.bulk_modulus() - 113.8e9 / 0.9).abs() < 1.0);
        assert!((e.shear_modulus() - 113.8e9 / 2.7).abs() < 1.0);
        // K − 2G/3 = λ and E = 9KG / (3K + G): the textbook identities.
        let (k, g) = (e.bulk_modulus(), e.shear_modulus());
        assert!((9.0 * k * g / (3.0 * k + g) - e.young).abs() < 1e-3);
        assert!(((3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g)) - e.poisson).abs() < 1e-15);
        assert_eq!(e.pressure(4430.0), 0.0);
        assert!((e.pressure(4430.0 * 1.001) - k * 0.001).abs() < 1e-6 * k * 0.001);
        assert!(e.p_wave_speed() > e.sound_speed());
        // The EOS potential: zero at ρ0, p = ρ² dψ/dρ (central difference), and p²/(2Kρ0)
        // for a small compression.
        assert_eq!(e.pressure_energy(4430.0), 0.0);
        for rho in [4300.0, 4430.0 * 1.001, 4600.0] {
            let d = 1e-4;
            let dpsi = (e.pressure_energy(rho + d) - e.pressure_energy(rho - d)) / (2.0 * d);
            assert!((rho * rho * dpsi / e.pressure(rho) - 1.0).abs() < 1e-6, "at {rho}");
        }
        let p = e.pressure(4430.0 * 1.0001);
        let quad = p * p / (2.0 * k * 4430.0);
        assert!((e.pressure_energy(4430.0 * 1.0001) / quad - 1.0).abs() < 1e-3);
    }
}
