//! The elasto-plastic SPH solid of swarf, without the cutting program: the particle state
//! ([`particles`]), the solid step with its external-force trait and energy books
//! ([`solid`]), the constitutive step on one homogeneous point for verification
//! ([`material_point`]), the heat equation coupled to the solid ([`thermal`]), and the
//! binary checkpoint format of its state ([`checkpoint`]). No file I/O: callers own it.

pub mod checkpoint;
pub mod material_point;
pub mod particles;
pub mod solid;
pub mod thermal;

pub use particles::Particles;
pub use solid::{
    Energies, ExternalForces, MechanicalAudit, MovingBody, NoForces, PhaseTimes, Solid, SolidParams, StepError,
    StepInfo,
};
pub use thermal::{RigidBody, Thermal, ThermalAudit, ThermalSetup};
