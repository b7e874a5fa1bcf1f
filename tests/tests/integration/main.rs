//! The integration tests, one module a subject, in one test binary: it links the
//! workspace once, and the harness runs the tests of every module side by side.

mod cli;
mod fit;
mod operators;
mod robustness;
mod solid;
mod study;
mod thermal;
mod validation;
mod verify_operators;

use swarf_tests::{Options, Report};

/// Runs `suites` in their quick variant, without plots, into one report, and fails the test
/// with every failed check named.
fn quick_suites_pass(suites: &[fn(&Options, &mut Report)]) -> Report {
    let opts = Options { quick: true, plot_dir: None };
    let mut report = Report::default();
    for suite in suites {
        suite(&opts, &mut report);
    }
    let failed: Vec<_> = report.failures().map(|c| format!("{}.{} {}", c.case, c.metric, c.bound)).collect();
    assert!(failed.is_empty(), "failed checks: {failed:?}");
    report
}
