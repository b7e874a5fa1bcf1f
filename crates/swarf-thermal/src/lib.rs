//! Heat conduction on particles (`docs/model.md`, "Heat"):
//!
//! ρ c_p dT/dt = ∇·(k ∇T) + Q_plast + Q_fric + Q_surf.
//!
//! - [`ThermalModel`]: the reference model (Brookshaw everywhere, open surfaces insulated)
//!   and the enhanced model (FMFS at interior particles, λ ≥ λ_s; Brookshaw at surface
//!   particles; convection and radiation from open surface particles);
//! - open-surface losses as distinct types that add into the same dT/dt array
//!   ([`Convection`], [`Radiation`]), and [`SurfaceLaw`], one of them as a value: a list of
//!   these is an open surface's condition; Dirichlet layers are the held particles of
//!   [`HeatStep`];
//! - heat sources ([`plastic_heat`], [`frictional_heat`]);
//! - [`Conduction`]: the conduction rate of a particle set, for either model;
//! - [`HeatStep`]: the heat step over one or more bodies (prediction, conduction, open
//!   surfaces, Dirichlet layers, sources, the held power), which the cut couples to the
//!   solid's step;
//! - [`HeatSolver`]: [`HeatStep`] driven on a fixed cloud, for the verification problems.

mod boundary;
mod conduction;
mod solver;
mod sources;
mod step;

pub use boundary::{
    Convection, Radiation, STEFAN_BOLTZMANN, SurfaceFlux, SurfaceLaw, add_surface_loss, surface_area_2d,
};
pub use conduction::{Conduction, ThermalModel, thermal_step_limit};
pub use solver::{HeatAudit, HeatSolver};
pub use sources::{frictional_heat, plastic_heat};
pub use step::HeatStep;
