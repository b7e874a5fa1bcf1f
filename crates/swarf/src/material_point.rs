//! A single homogeneous material point driven by a prescribed velocity gradient: the
//! constitutive update of the solver (Jaumann rate, midpoint rule, radial return,
//! adiabatic heating) without any neighbours, for verification.

use swarf_material::presets::Material;
use swarf_material::{Deviator, ReturnError, radial_return};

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
    /// Flow stress of the last step \[Pa\].
    pub flow_stress: f64,
    ds_prev: Deviator,
}

impl MaterialPoint {
    /// A stress-free point at temperature `temp` and the material's reference density.
    pub fn new(material: &Material, temp: f64) -> Self {
        Self {
            s: Deviator::default(),
            eps_p: 0.0,
            eps_dot: 0.0,
            temp,
            rho: material.elastic.density,
            flow_stress: 0.0,
            ds_prev: Deviator::default(),
        }
    }

    /// One step of length `dt` \[s\] under the constant velocity gradient `l` [s⁻¹]
    /// (`l[a][b]` = ∂v_a/∂x_b): predictor with the last rate, rate at the half step,
    /// corrector, then (if `plastic`) the radial return and adiabatic heating
    /// ρ c_p ΔT = χ σ_y Δε_p.
    pub fn step(&mut self, material: &Material, l: [[f64; 2]; 2], dt: f64, plastic: bool) -> Result<(), ReturnError> {
        let g = material.elastic.shear_modulus();
        let half = self.s.add_scaled(&self.ds_prev, 0.5 * dt);
        let ds = half.jaumann_rate(l, g);
        let tr = l[0][0] + l[1][1];
        let rho_half = self.rho * (1.0 - 0.5 * dt * tr);
        self.rho -= dt * rho_half * tr;
        self.s = self.s.add_scaled(&ds, dt);
        self.ds_prev = ds;
        if plastic {
            let r = radial_return(self.s, self.eps_p, self.temp, dt, g, &material.johnson_cook)?;
            self.s = self.s.scaled(r.scale);
            self.eps_p += r.d_eps_p;
            self.eps_dot = r.eps_dot;
            self.flow_stress = r.flow_stress;
            self.temp += material.taylor_quinney * r.flow_stress * r.d_eps_p / (self.rho * material.specific_heat);
        }
        Ok(())
    }
}
