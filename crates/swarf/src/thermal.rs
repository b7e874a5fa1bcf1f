//! The heat equation coupled to the solid: temperatures advanced in the same
//! predictor–corrector step as the mechanics, the surface flags recomputed every step from
//! λ, plastic and frictional heat as sources, the boundary conditions of the chosen
//! thermal model, and the energy audit of `thermal.md`.

use swarf_kernel::{NeighbourList, Par};
use swarf_thermal::{
    Conduction, Convection, Dirichlet, Radiation, STEFAN_BOLTZMANN, SurfaceSum, ThermalModel, add_surface_loss,
};

use crate::particles::{Particles, flags};

/// What a thermal run does at its boundaries; physical values from the case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThermalSetup {
    /// The Laplacian and boundary treatment.
    pub model: ThermalModel,
    /// Clamped particles held at the ambient temperature (Dirichlet).
    pub dirichlet_clamped: bool,
    /// Open surfaces lose heat by convection and radiation.
    pub surface_losses: bool,
    /// Ambient temperature T∞ [K].
    pub ambient: f64,
    /// Convection coefficient h_c [W m⁻² K⁻¹].
    pub convection: f64,
    /// Emissivity ε [–].
    pub emissivity: f64,
    /// Surface threshold λ_s [–].
    pub lambda_s: f64,
}

impl ThermalSetup {
    /// The model of `thermal.md` with the constants of `cases.md`: the reference model
    /// is insulated (no Dirichlet, no losses), the enhanced one holds clamped layers at T∞
    /// and loses heat by convection (h_c = 50 W m⁻² K⁻¹) and radiation (ε = 0.3).
    pub fn standard(model: ThermalModel, ambient: f64) -> Self {
        let enhanced = model == ThermalModel::Enhanced;
        Self {
            model,
            dirichlet_clamped: enhanced,
            surface_losses: enhanced,
            ambient,
            convection: 50.0,
            emissivity: 0.3,
            lambda_s: 0.75,
        }
    }
}

/// Cumulative heat flows since t = 0 [J per metre of depth].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ThermalAudit {
    /// Plastic work turned into heat, ∫ Σ V χ σ_y ε̇_p dt.
    pub plastic_heat: f64,
    /// Frictional work turned into heat.
    pub frictional_heat: f64,
    /// Heat lost through open surfaces.
    pub surface_loss: f64,
    /// Heat removed by Dirichlet layers.
    pub dirichlet_removed: f64,
    /// Σ m c_p T at t = 0.
    pub initial_thermal: f64,
    /// Σ m c_p T now.
    pub thermal: f64,
}

impl ThermalAudit {
    /// Heat generated (plastic + frictional).
    pub fn generated(&self) -> f64 {
        self.plastic_heat + self.frictional_heat
    }
    /// (ΔΣ m c_p T − generated + lost + removed) / generated; 0 before any heat.
    pub fn imbalance_rel(&self) -> f64 {
        let residual =
            self.thermal - self.initial_thermal - self.generated() + self.surface_loss + self.dirichlet_removed;
        let scale = self.generated().abs().max(self.surface_loss.abs()).max(self.dirichlet_removed.abs());
        if scale > 0.0 { residual / scale } else { 0.0 }
    }
}

/// The thermal state and work arrays of one body coupled to the solid solver.
pub struct Thermal {
    /// Boundary treatment and constants.
    pub setup: ThermalSetup,
    /// Heat flows so far.
    pub audit: ThermalAudit,
    conductivity: f64,
    specific_heat: f64,
    k: Vec<f64>,
    cond: Conduction<2>,
    held: Vec<bool>,
    open: Vec<bool>,
    area: Vec<f64>,
    rho_cp: Vec<f64>,
    /// dT/dt of the last step [K s⁻¹].
    pub(crate) rate: Vec<f64>,
    /// Temperatures at the half step [K].
    pub(crate) t_half: Vec<f64>,
    dx: f64,
}

impl Thermal {
    /// Coupling for the particles `p` of one material with conductivity `k`
    /// [W m⁻¹ K⁻¹] and specific heat `cp` [J kg⁻¹ K⁻¹] at spacing `dx` [m].
    pub fn new(setup: ThermalSetup, p: &Particles, k: f64, cp: f64, dx: f64) -> Self {
        let n = p.len();
        let held: Vec<bool> = (0..n).map(|i| setup.dirichlet_clamped && p.flags[i] & flags::CLAMPED != 0).collect();
        let mut cond = Conduction::new(setup.lambda_s);
        cond.set_held(&held);
        let mut s = Self {
            setup,
            audit: ThermalAudit::default(),
            conductivity: k,
            specific_heat: cp,
            k: vec![k; n],
            cond,
            held,
            open: vec![false; n],
            area: vec![dx; n],
            rho_cp: vec![0.0; n],
            rate: vec![0.0; n],
            t_half: p.temp.clone(),
            dx,
        };
        s.audit.initial_thermal = s.thermal_energy(p);
        s.audit.thermal = s.audit.initial_thermal;
        s
    }

    /// Δt_th = 0.2 Δx² / α with α = k / (ρ0 c_p) (`mechanics.md`) [s].
    pub fn step_limit(&self, rho0: f64) -> f64 {
        0.2 * self.dx * self.dx * rho0 * self.specific_heat / self.conductivity
    }

    /// Σ m c_p T [J m⁻¹].
    pub fn thermal_energy(&self, p: &Particles) -> f64 {
        (0..p.len()).map(|i| p.mass[i] * self.specific_heat * p.temp[i]).sum()
    }

    /// The surface flags of the last step (λ < λ_s).
    pub fn surface(&self) -> &[bool] {
        self.cond.surface()
    }

    /// λ of the last step.
    pub fn lambda(&self) -> &[f64] {
        self.cond.lambda()
    }

    /// Predicts the half-step temperatures.
    pub(crate) fn predict(&mut self, p: &Particles, half: f64) {
        for i in 0..p.len() {
            self.t_half[i] = p.temp[i] + half * self.rate[i];
        }
    }

    /// dT/dt at the half step from the half-step volumes `vol`, densities `rho` and the
    /// body's neighbour list; returns (surface power, held power) [W m⁻¹].
    pub(crate) fn rates(&mut self, p: &Particles, vol: &[f64], rho: &[f64], nl: &NeighbourList<2>) -> (f64, f64) {
        let model = self.setup.model;
        self.cond.update_geometry(vol, nl, model == ThermalModel::Enhanced, Par::Rayon);
        self.cond.div_k_grad(model, &self.t_half, &self.k, vol, nl, Par::Rayon, &mut self.rate);
        for i in 0..p.len() {
            self.rho_cp[i] = rho[i] * self.specific_heat;
            self.rate[i] = (self.rate[i] + p.q_plastic[i] + p.q_fric[i]) / self.rho_cp[i];
            // Open: a surface particle that is neither held nor touching the tool.
            self.open[i] = self.cond.surface()[i] && !self.held[i] && p.f_ext[i] == nalgebra::Vector2::zeros();
        }
        let mut loss = 0.0;
        if self.setup.surface_losses {
            let flux = SurfaceSum(
                Convection { h: self.setup.convection, ambient: self.setup.ambient },
                Radiation { emissivity: self.setup.emissivity, sigma: STEFAN_BOLTZMANN, ambient: self.setup.ambient },
            );
            loss = add_surface_loss(&flux, &self.open, &self.area, vol, &self.rho_cp, &self.t_half, &mut self.rate);
        }
        let mut held = 0.0;
        for i in 0..p.len() {
            if self.held[i] {
                held += self.rate[i] * p.mass[i] * self.specific_heat;
            }
        }
        Dirichlet { value: self.setup.ambient }.hold_rate(&self.held, &mut self.rate);
        (loss, held)
    }

    /// Advances the temperatures by `dt` and the audit by the step's flows.
    pub(crate) fn correct(&mut self, p: &mut Particles, vol: &[f64], dt: f64, flows: (f64, f64)) {
        let mut plastic = 0.0;
        let mut friction = 0.0;
        for i in 0..p.len() {
            p.temp[i] += dt * self.rate[i];
            plastic += vol[i] * p.q_plastic[i];
            friction += vol[i] * p.q_fric[i];
        }
        self.audit.plastic_heat += plastic * dt;
        self.audit.frictional_heat += friction * dt;
        self.audit.surface_loss += flows.0 * dt;
        self.audit.dirichlet_removed += flows.1 * dt;
        self.audit.thermal = self.thermal_energy(p);
    }
}
