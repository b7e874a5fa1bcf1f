//! Cutting suites: properties of the numerical method of a whole cut that have an exact
//! reference (here: the same cut with conduction evaluated every step).

use swarf::case::Case;
use swarf::cutting::build_with;
use swarf::thermal::CONDUCTION_EVERY;
use swarf::{Solid, StepError};

use crate::{Options, Report};

/// Runs the cut of `case` to its end; returns the solver and the mean cutting force [N/m].
fn cut(case: &Case, every: u32) -> Result<(Solid, f64), StepError> {
    let (mut solid, mut contact) = build_with(case, every);
    let t_end = case.cut.distance / case.tool.speed;
    let (mut fc, mut n) = (0.0, 0usize);
    while solid.time < t_end {
        solid.step_with(&mut contact)?;
        fc -= contact.force.x;
        n += 1;
    }
    Ok((solid, fc / n.max(1) as f64))
}

/// The main case, coarse and short, with conduction every k steps (k = the solver's
/// default) against every step, for both thermal models: the largest difference of
/// temperature anywhere in workpiece and tool over the largest temperature rise, and the
/// relative difference of the mean cutting force; the same over the tool's particles alone,
/// which heat by conduction only. The bound is 0.5 %.
pub fn thermal_subcycling(opts: &Options, r: &mut Report) {
    let name = "thermal_subcycling";
    let (n, distance) = if opts.quick { (11, 0.02e-3) } else { (21, 0.05e-3) };
    let models: &[&str] = if opts.quick { &["enhanced"] } else { &["reference", "enhanced"] };
    for &model in models {
        let sets = [
            format!("workpiece.particles_over_height={n}"),
            format!("cut.distance={distance:e}"),
            format!("thermal.model=\"{model}\""),
        ];
        let case = Case::parse("cases/ti6al4v-318.toml", include_str!("../../cases/ti6al4v-318.toml"), &sets)
            .expect("the shipped case parses");
        let runs = cut(&case, 1).and_then(|a| cut(&case, CONDUCTION_EVERY).map(|b| (a, b)));
        let ((s1, fc1), (sk, fck)) = match runs {
            Ok(v) => v,
            Err(e) => {
                r.expect(name, &format!("{model}_stable"), false, true);
                eprintln!("{name}: {e}");
                continue;
            }
        };
        assert_eq!(sk.conduction_every(), u64::from(CONDUCTION_EVERY), "the interval is not capped here");
        let temps = |s: &Solid| -> Vec<f64> {
            let tool = s.thermal.as_ref().and_then(|t| t.tool.as_ref()).map_or(&[][..], |t| &t.temp[..]);
            s.p.temp.iter().chain(tool).copied().collect()
        };
        let (t1, tk) = (temps(&s1), temps(&sk));
        let ambient = case.thermal.ambient;
        let rise = t1.iter().map(|t| t - ambient).fold(0.0, f64::max);
        let diff = t1.iter().zip(&tk).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        r.num(name, &format!("{model}_max_temperature_rise_k"), rise);
        r.below(name, &format!("{model}_temperature_max_diff_over_rise"), diff / rise, 5e-3);
        // The tool heats by conduction alone: the strictest view of the conduction interval.
        let nw = s1.p.len();
        let tool_rise = t1[nw..].iter().map(|t| t - ambient).fold(0.0, f64::max);
        let tool_diff = t1[nw..].iter().zip(&tk[nw..]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        r.num(name, &format!("{model}_tool_max_temperature_rise_k"), tool_rise);
        let metric = format!("{model}_tool_temperature_max_diff_over_tool_rise");
        if opts.quick {
            // After 0.02 mm the tool has warmed by millikelvins, its heat lags the
            // interval by a few per cent of that; the full suite's cut asserts the bound.
            r.num(name, &metric, tool_diff / tool_rise);
        } else {
            r.below(name, &metric, tool_diff / tool_rise, 5e-3);
        }
        r.below(name, &format!("{model}_fc_rel_diff"), ((fck - fc1) / fc1).abs(), 5e-3);
    }
    r.num(name, "conduction_every", f64::from(CONDUCTION_EVERY));
}
