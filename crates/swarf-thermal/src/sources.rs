//! Volumetric heat sources [W m⁻³].

/// Plastic heating Q_plast = χ σ_y ε̇_p [W m⁻³]: `chi` the fraction of plastic work turned
/// into heat, `sigma_y` \[Pa\], `eps_dot` [s⁻¹].
#[inline]
pub fn plastic_heat(chi: f64, sigma_y: f64, eps_dot: f64) -> f64 {
    chi * (sigma_y * eps_dot)
}

/// Frictional heating Q_fric = η ρ |f_fric| |v_slip| / m [W m⁻³] of a particle of density
/// `rho` [kg m⁻³] and mass `mass` [kg m⁻¹ in 2D] carrying friction force `f_fric` [N m⁻¹]
/// while slipping at `v_slip` [m s⁻¹]; `eta` the fraction of frictional work turned into
/// heat.
#[inline]
pub fn frictional_heat(eta: f64, rho: f64, f_fric: f64, v_slip: f64, mass: f64) -> f64 {
    eta * rho * f_fric.abs() * v_slip.abs() / mass
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sources_in_their_units() {
        assert!((plastic_heat(0.9, 1e9, 1e4) - 9e12).abs() < 1e-3);
        // Slip power |f||v| spread over the particle's volume m/ρ.
        let (rho, m) = (4430.0, 4430.0 * 1e-10);
        assert!((frictional_heat(1.0, rho, 2.0, 5.0, m) - 10.0 / 1e-10).abs() < 1e-3);
    }
}
