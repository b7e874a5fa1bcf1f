//! Thermal boundary conditions. Each adds into the dT/dt array of the particles it acts on.

/// The Stefan–Boltzmann constant as `cases/` gives it [W m⁻² K⁻⁴].
pub const STEFAN_BOLTZMANN: f64 = 5.67e-8;

/// A heat flux leaving an open surface, q(T_s) [W m⁻²].
pub trait SurfaceFlux: Sync {
    /// q at surface temperature `t` \[K\].
    fn flux(&self, t: f64) -> f64;
}

/// Newton cooling q = h_c (T_s − T∞).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Convection {
    /// Convection coefficient h_c [W m⁻² K⁻¹].
    pub h: f64,
    /// Ambient temperature T∞ \[K\].
    pub ambient: f64,
}

impl SurfaceFlux for Convection {
    #[inline]
    fn flux(&self, t: f64) -> f64 {
        self.h * (t - self.ambient)
    }
}

/// Grey-body radiation q = ε σ_SB (T_s⁴ − T∞⁴).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radiation {
    /// Emissivity ε [–].
    pub emissivity: f64,
    /// Stefan–Boltzmann constant [W m⁻² K⁻⁴].
    pub sigma: f64,
    /// Ambient temperature T∞ \[K\].
    pub ambient: f64,
}

impl SurfaceFlux for Radiation {
    #[inline]
    fn flux(&self, t: f64) -> f64 {
        self.emissivity * self.sigma * (t.powi(4) - self.ambient.powi(4))
    }
}

/// One law of heat loss at an open surface, as a value: a body's boundary conditions are
/// a list of these, and the list's flux is the sum of its laws' in list order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SurfaceLaw {
    /// Newton cooling.
    Convection(Convection),
    /// Grey-body radiation.
    Radiation(Radiation),
}

impl SurfaceFlux for SurfaceLaw {
    #[inline]
    fn flux(&self, t: f64) -> f64 {
        match self {
            SurfaceLaw::Convection(c) => c.flux(t),
            SurfaceLaw::Radiation(r) => r.flux(t),
        }
    }
}

impl SurfaceFlux for [SurfaceLaw] {
    /// q_1(T) + q_2(T) + …, summed in list order; an empty list loses nothing.
    #[inline]
    fn flux(&self, t: f64) -> f64 {
        match self.split_first() {
            None => 0.0,
            Some((first, rest)) => rest.iter().fold(first.flux(t), |q, law| q + law.flux(t)),
        }
    }
}

/// The surface area a particle of a 2D body represents, per metre of depth \[m\]: its
/// spacing Δx (the rule of `docs/model.md`, Δx^(d−1)).
#[inline]
pub fn surface_area_2d(dx: f64) -> f64 {
    dx
}

/// Adds −q(T_i) A_i / (V_i ρ_i c_p,i) to `rate[i]` for every particle with `open[i]`,
/// and returns the total power lost, Σ q A_i [W m⁻¹].
pub fn add_surface_loss(
    flux: &(impl SurfaceFlux + ?Sized),
    open: &[bool],
    area: &[f64],
    vol: &[f64],
    rho_cp: &[f64],
    t: &[f64],
    rate: &mut [f64],
) -> f64 {
    let mut total = 0.0;
    for i in 0..rate.len() {
        if open[i] {
            let loss = flux.flux(t[i]) * area[i];
            rate[i] -= loss / (vol[i] * rho_cp[i]);
            total += loss;
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A list of laws gives the sum of its laws, in list order.
    #[test]
    fn a_list_of_laws_sums_them() {
        let c = Convection { h: 50.0, ambient: 300.0 };
        let r = Radiation { emissivity: 0.3, sigma: STEFAN_BOLTZMANN, ambient: 300.0 };
        let list = [SurfaceLaw::Convection(c), SurfaceLaw::Radiation(r)];
        for t in [250.0, 300.0, 812.5, 1600.0] {
            assert_eq!(list[..].flux(t).to_bits(), (c.flux(t) + r.flux(t)).to_bits());
            assert_eq!(list[..1].flux(t), c.flux(t));
        }
        assert_eq!(list[..0].flux(900.0), 0.0);
        // 50 (900 − 300) + 0.3 σ (900⁴ − 300⁴).
        let expected = 50.0 * 600.0 + 0.3 * 5.67e-8 * (900f64.powi(4) - 300f64.powi(4));
        assert!((list[..].flux(900.0) - expected).abs() < 1e-9 * expected);
    }

    #[test]
    fn fluxes_and_their_sum() {
        let c = Convection { h: 50.0, ambient: 300.0 };
        let r = Radiation { emissivity: 0.3, sigma: STEFAN_BOLTZMANN, ambient: 300.0 };
        assert_eq!(c.flux(400.0), 5000.0);
        assert!((r.flux(1000.0) - 0.3 * 5.67e-8 * (1e12 - 8.1e9)).abs() < 1e-6);
        assert_eq!(c.flux(300.0) + r.flux(300.0), 0.0);
        let mut rate = vec![0.0; 3];
        let lost =
            add_surface_loss(&c, &[true, false, true], &[1e-3; 3], &[1e-6; 3], &[2.0; 3], &[400.0; 3], &mut rate);
        assert_eq!(lost, 10.0);
        assert_eq!(rate, vec![-5000.0 * 1e-3 / 2e-6, 0.0, -5000.0 * 1e-3 / 2e-6]);
    }
}
