//! swarf: orthogonal metal cutting with smoothed particle hydrodynamics.
//!
//! This crate is the cutting program on top of the solid of `swarf-solid`: case files
//! ([`case`]), the tool and its contact ([`tool`]), the driver with its outputs and
//! checkpoints ([`cutting`]), ParaView output ([`vtk`]), plots ([`plot`], [`run_plots`]),
//! studies ([`study`]), parameter identification ([`fit`]), folders held by one process ([`lock`]), and the `swarf` command. The solid's modules are re-exported under their own names.

pub mod case;
pub mod chip;
pub mod cutting;
pub mod fit;
pub mod lock;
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

/// `println!` to stdout that gives up quietly when stdout is gone (a closed pipe, as in
/// `swarf cases | head`): what swarf prints is a report, its results are in its files.
#[macro_export]
macro_rules! say {
    ($($t:tt)*) => {{
        use ::std::io::Write as _;
        let _ = ::std::writeln!(::std::io::stdout(), $($t)*);
    }};
}

/// `print!` with the behaviour of [`say!`].
#[macro_export]
macro_rules! say_part {
    ($($t:tt)*) => {{
        use ::std::io::Write as _;
        let _ = ::std::write!(::std::io::stdout(), $($t)*);
    }};
}
