//! swarf: orthogonal metal cutting with smoothed particle hydrodynamics.
//!
//! This crate is the cutting program on top of the solid of `swarf-solid`: case files
//! ([`case`]), the tool and its contact ([`tool`]), the driver with its outputs and
//! checkpoints ([`cutting`]), ParaView output ([`vtk`]), plots ([`plot`], [`run_plots`]),
//! studies ([`study`]), parameter identification ([`fit`]), and the `swarf` command. The solid's modules are re-exported under their own names.

pub mod case;
pub mod chip;
pub mod cutting;
pub mod fit;
pub mod plot;
pub mod run_plots;
pub mod study;
pub mod tool;
pub mod vtk;

pub use swarf_solid::{
    Energies, ExternalForces, MechanicalAudit, NoForces, Particles, PhaseTimes, RigidBody, Solid, SolidParams,
    StepError, StepInfo, Thermal, ThermalAudit, ThermalSetup,
};
pub use swarf_solid::{checkpoint, material_point, particles, solid, thermal};
