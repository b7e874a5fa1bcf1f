//! A single homogeneous material point driven by a prescribed velocity gradient, for
//! verification: the rates a uniform gradient gives (the Jaumann rate of the predicted
//! deviator, the continuity equation), then the very constitutive step the solid applies
//! to each of its particles (`solid::PointStep`: corrector, radial return, heating).

use swarf_material::presets::Material;
use swarf_material::{Deviator, HardeningCache, ReturnError, radial_return_model};

use crate::solid::PointStep;

/// The state of one material point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaterialPoint {
    /// Stress deviator \[Pa\].
    pub s: Deviator,
    /// Equivalent plastic strain [–].
    pub eps_p: f64,
    /// Plastic strain rate of the last step [s⁻¹].
    pub eps_dot: f64,
    /// Temperature \[K\].
    pub temp: f64,
    /// Density [kg m⁻³].
    pub rho: f64,
    /// Flow stress of the last plastic step \[Pa\].
    pub flow_stress: f64,
    /// The rates of the last step, which the predictor of the next one uses.
    ds_prev: Deviator,
    drho_prev: f64,
    cache: HardeningCache,
}

impl MaterialPoint {
    /// An unstressed point at the material's reference density and temperature `temp`.
    pub fn new(material: &Material, temp: f64) -> Self {
        Self {
            s: Deviator::default(),
            eps_p: 0.0,
            eps_dot: 0.0,
            temp,
            rho: material.elastic.density,
            flow_stress: 0.0,
            ds_prev: Deviator::default(),
            drho_prev: 0.0,
            cache: HardeningCache::default(),
        }
    }

    /// One step of `dt` under the velocity gradient `l` (L_ab = ∂v_a/∂x_b) [s⁻¹]: the rates
    /// at the half step as the solid's pair pass forms them (Ṡ = the Jaumann rate of the
    /// predicted deviator at J = ρ0/ρ_½, ρ̇ = −ρ_½ tr L), then the solid's own constitutive step
    /// (`PointStep`: corrector, return, adiabatic heating), without a return if not
    /// `plastic`.
    pub fn step(&mut self, material: &Material, l: [[f64; 2]; 2], dt: f64, plastic: bool) -> Result<(), ReturnError> {
        let g = material.elastic.shear_modulus();
        let rho_half = self.rho + self.drho_prev * (0.5 * dt);
        let rho0 = material.elastic.density;
        let ds = self.s.add_scaled(&self.ds_prev, 0.5 * dt).jaumann_rate(l, g, rho0 / rho_half);
        let drho = -rho_half * (l[0][0] + l[1][1]);
        let flow = &material.flow;
        let chi = material.taylor_quinney;
        let update = PointStep { dt, plastic, g, flow, chi, heat_scale: chi / material.specific_heat, rho0 };
        let (mut q, mut power) = (0.0, [0.0; 2]);
        let (s, eps, rate, temp) = (&mut self.s, &mut self.eps_p, &mut self.eps_dot, &mut self.temp);
        match update.apply(drho, &ds, None, &mut self.rho, s, eps, rate, temp, &mut q, &mut power, &mut self.cache) {
            Ok(Some(flow_stress)) => self.flow_stress = flow_stress,
            Ok(None) => {}
            Err(()) => {
                let fresh = &mut HardeningCache::default();
                return Err(radial_return_model(self.s, self.eps_p, self.temp, dt, g, flow, self.eps_dot, fresh)
                    .expect_err("the radial return is deterministic: it failed here a moment ago"));
            }
        }
        (self.ds_prev, self.drho_prev) = (ds, drho);
        Ok(())
    }
}
