//! swarf: orthogonal metal cutting with smoothed particle hydrodynamics.
//!
//! This crate holds the solver and, later, the `swarf` program: the particle state
//! ([`particles`]), the elasto-plastic solid ([`solid`]), a homogeneous material point for
//! verification ([`material_point`]), and ParaView output ([`vtk`]).

pub mod case;
pub mod checkpoint;
pub mod cutting;
pub mod material_point;
pub mod particles;
pub mod plot;
pub mod run_plots;
pub mod solid;
pub mod thermal;
pub mod tool;
pub mod vtk;

pub use particles::Particles;
pub use solid::{
    Energies, ExternalForces, MechanicalAudit, NoForces, PhaseTimes, Solid, SolidParams, StepError, StepInfo,
};
pub use thermal::{RigidBody, Thermal, ThermalAudit, ThermalSetup};
