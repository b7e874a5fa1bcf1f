//! The verification suites of swarf.
//!
//! Each suite computes metrics against analytical answers, exactness properties or observed
//! convergence orders, records them in a [`Report`], and checks them against bounds that
//! follow from the theory. `cargo xtask verify [--quick]` runs them all through the
//! `verify` binary; the integration tests in `tests/` run the same suites under
//! `cargo test`.

pub mod binary;
pub mod cloud;
pub mod contact;
pub mod cutting;
pub mod operators;
pub use swarf::plot;
pub mod report;
pub mod solid;
pub mod thermal;

pub use report::{Metric, Report};

/// What a verification run does.
#[derive(Clone, Debug)]
pub struct Options {
    /// The quick suite (what CI runs): coarser resolutions where a suite has them.
    pub quick: bool,
    /// Where plots are written; `None`: no plots.
    pub plot_dir: Option<std::path::PathBuf>,
}

/// A suite: its name and the function that fills a report.
pub type Suite = (&'static str, fn(&Options, &mut Report));

/// Every suite, in the order they run.
pub const SUITES: &[Suite] = &[
    ("laplacian_quadratic_2d", operators::laplacian_quadratic_2d),
    ("laplacian_quadratic_3d", operators::laplacian_quadratic_3d),
    ("gradient_linear_2d", operators::gradient_linear_2d),
    ("laplacian_convergence_2d", operators::laplacian_convergence_2d),
    ("surface_detection", operators::surface_detection),
    ("laplacian_on_a_chip", operators::laplacian_on_a_chip),
    ("jaumann_simple_shear", solid::jaumann_simple_shear),
    ("jc_adiabatic_material_point", solid::jc_adiabatic_material_point),
    ("elastic_wave_2d", solid::elastic_wave_2d),
    ("oscillating_plate", solid::oscillating_plate),
    ("colliding_rings", solid::colliding_rings),
    ("heat_plate_dirichlet", thermal::heat_plate_dirichlet),
    ("heat_free_surface_insulated", thermal::heat_free_surface_insulated),
    ("heat_square_convective", thermal::heat_square_convective),
    ("radiation_lumped", thermal::radiation_lumped),
    ("bimaterial_steady", thermal::bimaterial_steady),
    ("energy_audit_block", thermal::energy_audit_block),
    ("thermal_subcycling", cutting::thermal_subcycling),
    ("contact_sliding", contact::contact_sliding),
];

/// Runs the suites whose names contain `filter` (all with `None`), as many at a time as
/// rayon has threads, each into a report of its own; the reports are merged in the order
/// of [`SUITES`], so the result does not depend on which suite finished first. A suite's
/// time is its own wall time, with the others running beside it.
pub fn run(opts: &Options, filter: Option<&str>) -> Report {
    use rayon::prelude::*;
    let chosen: Vec<&Suite> = SUITES.iter().filter(|(name, _)| filter.is_none_or(|f| name.contains(f))).collect();
    let parts: Vec<Report> = chosen
        .par_iter()
        .with_max_len(1)
        .map(|(name, suite)| {
            let mut part = Report::default();
            let t = std::time::Instant::now();
            suite(opts, &mut part);
            part.timing(name, t.elapsed().as_secs_f64());
            part
        })
        .collect();
    let mut report = Report::default();
    for part in parts {
        report.merge(part);
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Suites run side by side give the report of the same suites run one after another
    /// into one report: the same metrics, and the checks in the order of `SUITES`.
    #[test]
    fn suites_side_by_side_give_the_sequential_report() {
        let opts = Options { quick: true, plot_dir: None };
        let filter = "laplacian_quadratic";
        let parallel = run(&opts, Some(filter));
        let mut sequential = Report::default();
        for (name, suite) in SUITES.iter().filter(|(name, _)| name.contains(filter)) {
            suite(&opts, &mut sequential);
            sequential.timing(name, 0.0);
        }
        assert_eq!(parallel.seconds.len(), 2);
        assert!(!parallel.checks.is_empty());
        assert_eq!(parallel.to_json(), sequential.to_json());
        assert_eq!(format!("{:?}", parallel.checks), format!("{:?}", sequential.checks));
    }
}
