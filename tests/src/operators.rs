//! Operator suites: the reference problem of `docs/model.md` and the convergence study.

use std::f64::consts::PI;

use swarf_kernel::{Par, Vector};

use crate::cloud::Cloud;
use crate::plot::{Series, loglog};
use crate::report::observed_order;
use crate::{Options, Report};

/// Seed of every perturbed arrangement here.
const SEED: u64 = 20_260_101;

fn max_abs_error(values: &[f64], exact: impl Fn(usize) -> f64, keep: impl Fn(usize) -> bool) -> f64 {
    (0..values.len()).filter(|&i| keep(i)).map(|i| (values[i] - exact(i)).abs()).fold(0.0, f64::max)
}

fn interior<const D: usize>(x: &Vector<D>) -> bool {
    x.abs().max() <= 0.8 + 1e-12
}

/// f = x² + y² on [−1, 1]², 21 × 21, h = 1.5 Δx: ∇²f = 4.
pub fn laplacian_quadratic_2d(_: &Options, r: &mut Report) {
    let case = "laplacian_quadratic_2d";
    let c = Cloud::<2>::square(21, 0.0, 0);
    let f = c.sample(|p| p.x * p.x + p.y * p.y);
    let b = c.brookshaw(&f, Par::Rayon);
    let fm = c.fmfs(&f, Par::Rayon);
    let inner: Vec<usize> = (0..c.x.len()).filter(|&i| interior(&c.x[i])).collect();
    let mean = inner.iter().map(|&i| b[i]).sum::<f64>() / inner.len() as f64;
    let corner = c.nearest(Vector::<2>::new(1.0, 1.0));
    let edge = c.nearest(Vector::<2>::new(0.0, 1.0));
    let centre = c.nearest(Vector::<2>::new(0.0, 0.0));
    // Inside, Brookshaw gives H : M_i = 4 M_xx for this field: the lattice sum of the
    // second moment, a fraction of a per cent from 1 at h = 1.5 Δx.
    r.within(case, "brookshaw_interior_mean", mean, 3.96, 4.04);
    // At the corner the support is a quarter full: Brookshaw is badly inconsistent there.
    r.num(case, "brookshaw_corner", b[corner]);
    r.above(case, "brookshaw_max_abs_error", max_abs_error(&b, |_| 4.0, |_| true), 1.0);
    r.below(case, "fmfs_max_abs_error", max_abs_error(&fm, |_| 4.0, |_| true), 1e-10);
    let cp = Cloud::<2>::square(21, 0.2, SEED);
    let fp = cp.fmfs(&cp.sample(|p| p.x * p.x + p.y * p.y), Par::Rayon);
    r.below(case, "fmfs_perturbed_max_abs_error", max_abs_error(&fp, |_| 4.0, |_| true), 1e-10);
    let lambda = c.lambda(Par::Rayon);
    r.within(case, "lambda_corner", lambda[corner], 0.22, 0.26);
    r.within(case, "lambda_edge", lambda[edge], 0.48, 0.52);
    r.within(case, "lambda_centre", lambda[centre], 0.98, 1.02);
}

/// f = x² + y² + z² on [−1, 1]³, 11³ particles: ∇²f = 6, uniform and perturbed.
pub fn laplacian_quadratic_3d(_: &Options, r: &mut Report) {
    let case = "laplacian_quadratic_3d";
    let quad = |p: &Vector<3>| p.norm_squared();
    let c = Cloud::<3>::square(11, 0.0, 0);
    let fm = c.fmfs(&c.sample(quad), Par::Rayon);
    r.below(case, "fmfs_max_abs_error", max_abs_error(&fm, |_| 6.0, |_| true), 1e-10);
    let cp = Cloud::<3>::square(11, 0.2, SEED);
    let fp = cp.fmfs(&cp.sample(quad), Par::Rayon);
    r.below(case, "fmfs_perturbed_max_abs_error", max_abs_error(&fp, |_| 6.0, |_| true), 1e-10);
    let lambda = c.lambda(Par::Rayon);
    r.within(case, "lambda_corner", lambda[c.nearest(Vector::<3>::repeat(1.0))], 0.0, 0.2);
    r.within(case, "lambda_centre", lambda[c.nearest(Vector::<3>::zeros())], 0.97, 1.03);
}

/// A linear field on a perturbed lattice: the corrected gradient is exact everywhere.
pub fn gradient_linear_2d(_: &Options, r: &mut Report) {
    let case = "gradient_linear_2d";
    let c = Cloud::<2>::square(21, 0.2, SEED);
    let a = Vector::<2>::new(1.7, -0.6);
    let g = c.gradient(&c.sample(|p| 0.3 + a.dot(p)), Par::Rayon);
    let err = g.iter().map(|gi| (gi - a).abs().max()).fold(0.0, f64::max);
    r.below(case, "rl_perturbed_max_abs_error", err, 1e-12);
}

/// Errors of one Laplacian on one arrangement at one spacing.
#[derive(Clone, Copy, Debug)]
struct Errors {
    linf_interior: f64,
    linf_bulk: f64,
    linf_all: f64,
    linf_boundary: f64,
    l2_interior: f64,
    l2_all: f64,
}

/// A named error measure.
type Measure = (&'static str, fn(&Errors) -> f64);

/// The surface threshold λ_s of the thermal model: FMFS is used where λ ≥ λ_s.
const LAMBDA_S: f64 = 0.75;

fn errors(c: &Cloud<2>, lambda: &[f64], lap: &[f64], exact: &[f64]) -> Errors {
    let (mut li, mut lk, mut la, mut lb, mut si, mut sa, mut ni) = (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0, 0.0, 0usize);
    for i in 0..lap.len() {
        let e = (lap[i] - exact[i]).abs();
        la = la.max(e);
        if lambda[i] >= LAMBDA_S {
            lk = lk.max(e);
        }
        sa += e * e;
        if interior(&c.x[i]) {
            li = li.max(e);
            si += e * e;
            ni += 1;
        } else {
            lb = lb.max(e);
        }
    }
    Errors {
        linf_interior: li,
        linf_bulk: lk,
        linf_all: la,
        linf_boundary: lb,
        l2_interior: (si / ni as f64).sqrt(),
        l2_all: (sa / lap.len() as f64).sqrt(),
    }
}

/// f = sin(πx) cos(πy) on [−1, 1]², Δx = 0.1 … 0.0125, uniform and perturbed ±20 % Δx:
/// observed orders of the L∞ and L2 errors, inside (max(|x|, |y|) ≤ 0.8) and overall.
pub fn laplacian_convergence_2d(opts: &Options, r: &mut Report) {
    let case = "laplacian_convergence_2d";
    let f = |p: &Vector<2>| (PI * p.x).sin() * (PI * p.y).cos();
    let lap_exact = |p: &Vector<2>| -2.0 * PI * PI * f(p);
    let sides = [21usize, 41, 81, 161];
    let dx: Vec<f64> = sides.iter().map(|&n| 2.0 / (n - 1) as f64).collect();
    // [method][arrangement] → errors per spacing; method 0 = FMFS, 1 = Brookshaw.
    let mut errs = [[Vec::new(), Vec::new()], [Vec::new(), Vec::new()]];
    for &n in &sides {
        for (arr, jitter) in [0.0, 0.2].into_iter().enumerate() {
            let c = Cloud::<2>::square(n, jitter, SEED + n as u64);
            let phi = c.sample(f);
            let exact = c.sample(lap_exact);
            let lambda = c.lambda(Par::Rayon);
            errs[0][arr].push(errors(&c, &lambda, &c.fmfs(&phi, Par::Rayon), &exact));
            errs[1][arr].push(errors(&c, &lambda, &c.brookshaw(&phi, Par::Rayon), &exact));
        }
    }
    let order = |m: usize, a: usize, sel: fn(&Errors) -> f64| {
        observed_order(&dx, &errs[m][a].iter().map(sel).collect::<Vec<_>>())
    };
    let names = ["fmfs", "brookshaw"];
    let arrangement = ["uniform", "perturbed"];
    let measures: [Measure; 6] = [
        ("linf_interior", |e| e.linf_interior),
        ("linf_bulk", |e| e.linf_bulk),
        ("linf_all", |e| e.linf_all),
        ("linf_boundary", |e| e.linf_boundary),
        ("l2_interior", |e| e.l2_interior),
        ("l2_all", |e| e.l2_all),
    ];
    for (m, method) in names.iter().enumerate() {
        for (a, arr) in arrangement.iter().enumerate() {
            for (measure, sel) in measures {
                let metric = format!("{method}_order_{measure}_{arr}");
                let o = order(m, a, sel);
                // The bounds that the theory gives; the rest is reported only.
                match metric.as_str() {
                    // Exact for quadratics, symmetric stencil: second order inside.
                    "fmfs_order_linf_interior_uniform" => r.above(case, &metric, o, 1.8),
                    // Exact for quadratics, one-sided at the boundary: at least first order.
                    "fmfs_order_linf_all_uniform" => r.above(case, &metric, o, 0.9),
                    // Exact for quadratics on any cloud: the cubic remainder gives first order,
                    // wherever the particle is not a surface particle (λ ≥ λ_s). At the
                    // surface of a perturbed cloud the G system is nearly singular in the
                    // normal direction (rcond ~ 1e-3), the error is amplified and does not
                    // converge: the reason the thermal model uses Brookshaw there. Reported.
                    "fmfs_order_linf_interior_perturbed" | "fmfs_order_linf_bulk_perturbed" => {
                        r.above(case, &metric, o, 0.9)
                    }
                    "fmfs_order_linf_bulk_uniform" => r.above(case, &metric, o, 0.9),
                    // Inconsistent where the support is cut: no convergence at the boundary.
                    "brookshaw_order_linf_all_uniform" => r.below(case, &metric, o, 0.5),
                    // At a fixed h/Δx the lattice sum M_i differs from I by a constant, so
                    // Brookshaw stalls at (M_xx − 1)|∇²f| (checked below), far from order 2.
                    "brookshaw_order_linf_interior_uniform" => r.below(case, &metric, o, 1.5),
                    _ => r.num(case, &metric, o),
                }
            }
            let finest = errs[m][a].last().expect("four spacings");
            r.num(case, &format!("{method}_linf_interior_{arr}_dx0.0125"), finest.linf_interior);
            r.num(case, &format!("{method}_linf_all_{arr}_dx0.0125"), finest.linf_all);
        }
    }
    // Brookshaw's floor inside the uniform lattice: 2 Σ V F Δf → M : H = M_xx ∇²f, so the
    // error tends to (M_xx − 1) max|∇²f| with M_xx = λ at the centre, max|∇²f| = 2π².
    let c = Cloud::<2>::square(*sides.last().expect("spacings"), 0.0, 0);
    let m_xx = c.rl.get(c.nearest(Vector::<2>::zeros())).m[(0, 0)];
    let predicted = (m_xx - 1.0).abs() * 2.0 * PI * PI;
    let measured = errs[1][0].last().expect("spacings").linf_interior;
    r.num(case, "brookshaw_lattice_floor_predicted", predicted);
    r.within(case, "brookshaw_floor_ratio_dx0.0125", measured / predicted, 0.85, 1.15);
    if let Some(dir) = &opts.plot_dir {
        let mut series = Vec::new();
        for (m, method) in names.iter().enumerate() {
            for (a, arr) in arrangement.iter().enumerate() {
                for (measure, sel) in [measures[0], measures[1]] {
                    series.push(Series {
                        label: format!("{method} {arr} {}", measure.replace('_', " ")),
                        x: dx.clone(),
                        y: errs[m][a].iter().map(sel).collect(),
                    });
                }
            }
        }
        let path = dir.join("laplacian_convergence_2d.png");
        if let Err(e) = loglog(&path, "Laplacian of sin(πx)cos(πy): L∞ error against Δx", "Δx", "L∞ error", &series)
        {
            eprintln!("warning: could not write {}: {e}", path.display());
        }
    }
}
