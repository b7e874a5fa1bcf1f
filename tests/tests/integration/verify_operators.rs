//! The operator verification suites, run as tests: every check of `cargo xtask verify`
//! holds, and every metric the operator issue names is reported.

use swarf_tests::operators;

#[test]
fn operator_suites_pass_and_report_every_metric() {
    let report = crate::quick_suites_pass(&[
        operators::laplacian_quadratic_2d,
        operators::laplacian_quadratic_3d,
        operators::gradient_linear_2d,
        operators::laplacian_convergence_2d,
    ]);
    let required: &[(&str, &[&str])] = &[
        (
            "laplacian_quadratic_2d",
            &[
                "brookshaw_interior_mean",
                "brookshaw_corner",
                "brookshaw_max_abs_error",
                "fmfs_max_abs_error",
                "fmfs_perturbed_max_abs_error",
                "lambda_corner",
                "lambda_edge",
                "lambda_centre",
            ],
        ),
        ("laplacian_quadratic_3d", &["fmfs_max_abs_error"]),
        ("gradient_linear_2d", &["rl_perturbed_max_abs_error"]),
        (
            "laplacian_convergence_2d",
            &[
                "fmfs_order_linf_interior_uniform",
                "fmfs_order_linf_all_uniform",
                "fmfs_order_linf_interior_perturbed",
                "brookshaw_order_linf_interior_uniform",
                "brookshaw_order_linf_all_uniform",
            ],
        ),
    ];
    for (case, metrics) in required {
        for m in *metrics {
            assert!(report.value(case, m).is_finite(), "{case}.{m}");
        }
    }
    // The numbers the spec quotes for the reference problem.
    assert!((report.value("laplacian_quadratic_2d", "lambda_corner") - 0.24).abs() < 0.01);
    assert!((report.value("laplacian_quadratic_2d", "lambda_edge") - 0.50).abs() < 0.01);
}
