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

/// Counts over seeds of a perturbed cube: interior particles flagged (those whose lattice
/// site lies at least h = 1.5 Δx inside the boundary), outer-layer particles missed, and
/// second-layer particles flagged; `refined` selects the scan-region test.
fn surface_counts<const D: usize>(n: usize, jitter: f64, seeds: &[u64], refined: bool) -> [usize; 3] {
    let mut counts = [0; 3];
    for &seed in seeds {
        let c = Cloud::<D>::square(n, jitter, seed);
        // The production test (`swarf_thermal::Conduction`), or λ < 0.75 alone.
        let mut cond = swarf_thermal::Conduction::<D>::new(0.75, 1.5 * c.dx);
        if !refined {
            cond.refine_with_h = None;
        }
        cond.update_geometry(&c.vol, &c.nl, false, Par::Rayon);
        for (k, &flag) in cond.surface().iter().enumerate() {
            // The lattice site's layer: its index distance to the nearest face.
            let mut rest = k;
            let mut layer = usize::MAX;
            for _ in 0..D {
                let ix = rest % n;
                rest /= n;
                layer = layer.min(ix.min(n - 1 - ix));
            }
            match layer {
                0 => counts[1] += usize::from(!flag),
                1 => counts[2] += usize::from(flag),
                _ => counts[0] += usize::from(flag),
            }
        }
    }
    counts
}

/// Surface detection on squares (2D, 25²) and cubes (3D, 13³) with every particle moved
/// by up to ±25 % Δx, five seeds: the scan-region test of `docs/model.md` flags exactly the
/// outer layer; λ < 0.75 alone is reported beside it.
pub fn surface_detection(_: &Options, r: &mut Report) {
    let case = "surface_detection";
    let seeds = [SEED, SEED + 1, SEED + 2, SEED + 3, SEED + 4];
    for (d, n) in [(2usize, 25usize), (3, 13)] {
        for refined in [true, false] {
            let [inner, missed, second] = if d == 2 {
                surface_counts::<2>(n, 0.25, &seeds, refined)
            } else {
                surface_counts::<3>(n, 0.25, &seeds, refined)
            };
            let tag = if refined { String::new() } else { "lambda_only_".to_string() };
            let (inner, missed, second) = (inner as f64, missed as f64, second as f64);
            if refined {
                r.below(case, &format!("misflagged_interior_{d}d"), inner, 0.5);
                r.below(case, &format!("missed_surface_{d}d"), missed, 0.5);
            } else {
                r.num(case, &format!("{tag}misflagged_interior_{d}d"), inner);
                r.num(case, &format!("{tag}missed_surface_{d}d"), missed);
            }
            r.num(case, &format!("{tag}flagged_second_layer_{d}d"), second);
        }
    }
}

/// The workpiece particles of a frame of a real cut, cropped to the chip and what lies
/// within 10 Δx of it (`tests/data/README.md`): the 21-particle main case (Δx = 15 µm,
/// uncut surface at H = 0.3 mm) after 0.5 mm of cut.
const CHIP_FRAME: &str = include_str!("../data/chip_21.vtu");
const CHIP_DX: f64 = 0.3e-3 / 20.0;
const CHIP_H: f64 = 0.3e-3;

/// RMS and largest absolute value of `e` over the particles `keep`.
fn rms_max(e: &[f64], keep: &[usize]) -> (f64, f64) {
    let s: f64 = keep.iter().map(|&i| e[i] * e[i]).sum();
    ((s / keep.len().max(1) as f64).sqrt(), keep.iter().map(|&i| e[i].abs()).fold(0.0, f64::max))
}

/// Both Laplacians on the particles of a real chip (`CHIP_FRAME`), applied to a quadratic
/// (exact for FMFS) and to a sine product, over the chip's interior and its surface (the
/// production surface test). Three operators: Brookshaw (the reference model), FMFS alone,
/// and the enhanced model as the cut evaluates it (FMFS inside its Brookshaw band, the
/// seam correction). Errors are relative to the size of the exact Laplacian.
pub fn laplacian_on_a_chip(_: &Options, r: &mut Report) {
    use swarf_thermal::{Conduction, ThermalModel};
    let case = "laplacian_on_a_chip";
    let (points, _) = swarf::vtk::read_vtu(CHIP_FRAME).expect("the committed chip frame reads");
    let x: Vec<Vector<2>> = points.iter().map(|p| Vector::<2>::new(p[0], p[1])).collect();
    let c = Cloud::new(x, CHIP_DX);
    let h = 1.5 * CHIP_DX;
    let mut cond = Conduction::<2>::new(0.75, h);
    cond.update_geometry(&c.vol, &c.nl, true, Par::Rayon);
    let chip: Vec<usize> = (0..c.x.len()).filter(|&i| c.x[i].y > CHIP_H + 0.5 * CHIP_DX).collect();
    let inner: Vec<usize> = chip.iter().copied().filter(|&i| !cond.surface()[i]).collect();
    let outer: Vec<usize> = chip.iter().copied().filter(|&i| cond.surface()[i]).collect();
    let good: Vec<usize> = chip.iter().copied().filter(|&i| c.fm.is_well_conditioned(i)).collect();
    r.num(case, "chip_particles", chip.len() as f64);
    r.num(case, "chip_surface_particles", outer.len() as f64);
    r.num(case, "chip_fmfs_well_conditioned_share", good.len() as f64 / chip.len() as f64);
    // The fields, centred on the chip, over its thickness scale L = 0.1 mm.
    let centre = chip.iter().map(|&i| c.x[i]).sum::<Vector<2>>() / chip.len() as f64;
    let l = 0.1e-3;
    let k = 2.0 * PI / (20.0 * CHIP_DX);
    let fields: [(&str, Box<dyn Fn(&Vector<2>) -> f64>, Box<dyn Fn(&Vector<2>) -> f64>, f64); 2] = [
        (
            "quadratic",
            Box::new(move |p: &Vector<2>| {
                let (a, b) = ((p.x - centre.x) / l, (p.y - centre.y) / l);
                a * a + 3.0 * a * b + 2.0 * b * b
            }),
            Box::new(move |_: &Vector<2>| 6.0 / (l * l)),
            6.0 / (l * l),
        ),
        (
            "sine",
            Box::new(move |p: &Vector<2>| (k * p.x).sin() * (k * p.y).sin()),
            Box::new(move |p: &Vector<2>| -2.0 * k * k * (k * p.x).sin() * (k * p.y).sin()),
            2.0 * k * k,
        ),
    ];
    let ones = vec![1.0; c.x.len()];
    for (name, f, lap, scale) in &fields {
        let phi = c.sample(|p| f(p));
        let exact = c.sample(|p| lap(p));
        let fmfs = c.fmfs(&phi, Par::Rayon);
        let mut brookshaw = vec![0.0; c.x.len()];
        cond.div_k_grad(ThermalModel::Reference, &phi, &ones, &c.vol, &c.nl, Par::Rayon, &mut brookshaw);
        let mut enhanced = vec![0.0; c.x.len()];
        cond.div_k_grad(ThermalModel::Enhanced, &phi, &ones, &c.vol, &c.nl, Par::Rayon, &mut enhanced);
        let err = |v: &[f64]| -> Vec<f64> { (0..v.len()).map(|i| (v[i] - exact[i]) / scale).collect() };
        let (eb, ef, ee) = (err(&brookshaw), err(&fmfs), err(&enhanced));
        for (region, set) in [("interior", &inner), ("surface", &outer)] {
            let (b_rms, _) = rms_max(&eb, set);
            let (e_rms, _) = rms_max(&ee, set);
            r.num(case, &format!("brookshaw_{name}_rms_rel_error_{region}"), b_rms);
            r.num(case, &format!("enhanced_{name}_rms_rel_error_{region}"), e_rms);
            let set_good: Vec<usize> = set.iter().copied().filter(|&i| c.fm.is_well_conditioned(i)).collect();
            let (f_rms, f_max) = rms_max(&ef, &set_good);
            if *name == "quadratic" {
                r.below(case, &format!("fmfs_quadratic_max_rel_error_{region}"), f_max, 1e-8);
            } else {
                r.num(case, &format!("fmfs_{name}_rms_rel_error_{region}"), f_rms);
                r.num(case, &format!("fmfs_{name}_max_rel_error_{region}"), f_max);
            }
        }
        if *name == "quadratic" {
            let used = chip.iter().filter(|&&i| cond.uses_fmfs(i)).count();
            r.num(case, "enhanced_fmfs_share_chip", used as f64 / chip.len() as f64);
        }
    }
}
