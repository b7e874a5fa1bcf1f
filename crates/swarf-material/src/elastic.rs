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
    }
}
