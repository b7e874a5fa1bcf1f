//! Parameter identification (`swarf fit`): the case parameters that make swarf reproduce
//! measured forces and temperatures, with the uncertainty the measurements leave.
//!
//! The objective is χ² = Σ over the measured conditions and quantities of
//! ((simulated − measured) / sd)². It is minimised over a box of the free parameters by a
//! derivative-free optimiser of the `argmin` crate: Brent's method for one parameter,
//! Nelder–Mead for more. The optimiser works in the box scaled to [0, 1]ⁿ; Nelder–Mead
//! folds its points back into the box (a point beyond a face is mirrored in it).
//! Evaluations are asked for in batches that depend on the optimiser alone (the initial
//! simplex together, then one point at a time), each point one `swarf run` per condition,
//! so the same command gives the same evaluations whatever runs them.

use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use argmin::core::{CostFunction, Executor};
use argmin::solver::brent::BrentOpt;
use argmin::solver::neldermead::NelderMead;
use serde::{Deserialize, Serialize};

/// A measured quantity with its standard deviation, in the unit of its summary key.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quantity {
    /// The measured value.
    pub value: f64,
    /// Its standard deviation (> 0).
    pub sd: f64,
}

/// One measured cutting condition: the case it was cut with and what was measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Condition {
    /// The case file (resolved against the measured file's folder); `None`: the built-in
    /// default.
    pub case: Option<PathBuf>,
    /// `--set` overrides of this condition (`KEY=VALUE`).
    pub set: Vec<String>,
    /// The measured quantities by their `summary.json` key, in key order.
    pub measured: BTreeMap<String, Quantity>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MeasuredFile {
    condition: Vec<ConditionFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConditionFile {
    case: String,
    #[serde(default)]
    set: Vec<String>,
    #[serde(default)]
    measured: BTreeMap<String, Quantity>,
}

/// Reads the measured file `path` (its text `text`): one `[[condition]]` table or more,
/// each with `case` ("default" or a case file, relative to the measured file's folder),
/// optional `set` and a `[condition.measured]` table of `key = { value, sd }` with `key`
/// one of `known`. Errors name the file and the field.
pub fn parse_measured(path: &Path, text: &str, known: &[String]) -> Result<Vec<Condition>, String> {
    let file = path.display();
    let parsed: MeasuredFile = toml::from_str(text).map_err(|e| format!("{file}: {}", e.to_string().trim()))?;
    if parsed.condition.is_empty() {
        return Err(format!("{file}: no [[condition]]: at least one measured condition is needed"));
    }
    let folder = path.parent().unwrap_or(Path::new(""));
    let mut out = Vec::new();
    for (k, c) in parsed.condition.into_iter().enumerate() {
        let at = format!("{file}: condition {}", k + 1);
        if c.measured.is_empty() {
            return Err(format!(
                "{at}: [condition.measured] lists no quantity; give at least one, e.g. fc_mean_n_per_mm = {{ value = 170.0, sd = 3.4 }}"
            ));
        }
        for (key, q) in &c.measured {
            if !known.iter().any(|k| k == key) {
                // The shortest key it begins, or the most alike by Jaro–Winkler.
                let near = known
                    .iter()
                    .filter(|k| k.starts_with(key.as_str()))
                    .min_by_key(|k| k.len())
                    .or_else(|| {
                        known
                            .iter()
                            .max_by(|a, b| strsim::jaro_winkler(a, key).total_cmp(&strsim::jaro_winkler(b, key)))
                    })
                    .cloned()
                    .unwrap_or_default();
                return Err(format!("{at}: measured.{key}: not a summary.json quantity (did you mean {near}?)"));
            }
            if !q.value.is_finite() {
                return Err(format!("{at}: measured.{key}.value = {}: must be a finite number", q.value));
            }
            if !(q.sd.is_finite() && q.sd > 0.0) {
                return Err(format!("{at}: measured.{key}.sd = {}: the standard deviation must be a number > 0", q.sd));
            }
        }
        let case = (c.case != "default").then(|| folder.join(&c.case));
        out.push(Condition { case, set: c.set, measured: c.measured });
    }
    Ok(out)
}

/// A free parameter: a case key and the box it is sought in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Free {
    /// The case key, e.g. `contact.friction`.
    pub key: String,
    /// Lower end of its range, in the key's unit.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Free {
    /// The value at `z` ∈ [0, 1] of the range.
    pub fn at(&self, z: f64) -> f64 {
        self.lo + z * (self.hi - self.lo)
    }
}

/// Parses one `--free KEY=LO..HI`.
pub fn parse_free(spec: &str) -> Result<Free, String> {
    let bad = || format!("--free '{spec}': expected KEY=LO..HI with LO < HI, e.g. contact.friction=0.1..1.0");
    let (key, range) = spec.split_once('=').ok_or_else(bad)?;
    let (lo, hi) = range.split_once("..").ok_or_else(bad)?;
    let (lo, hi): (f64, f64) = match (lo.trim().parse(), hi.trim().parse()) {
        (Ok(lo), Ok(hi)) => (lo, hi),
        _ => return Err(bad()),
    };
    let key = key.trim();
    if key.is_empty() || !lo.is_finite() || !hi.is_finite() {
        return Err(bad());
    }
    if lo >= hi {
        return Err(format!("--free {key}={lo}..{hi}: an empty or inverted range; LO must be below HI"));
    }
    Ok(Free { key: key.to_string(), lo, hi })
}

/// The value at the dotted `key` of a case's TOML text, if it is a real number; an error
/// saying what it is otherwise.
pub fn number_field(case_toml: &str, key: &str) -> Result<f64, String> {
    let table: toml::Table = toml::from_str(case_toml).map_err(|e| e.to_string())?;
    let mut at: Option<&toml::Value> = None;
    let mut current = &table;
    let parts: Vec<&str> = key.split('.').collect();
    for (k, part) in parts.iter().enumerate() {
        match current.get(*part) {
            Some(toml::Value::Table(t)) if k + 1 < parts.len() => current = t,
            Some(v) if k + 1 == parts.len() => at = Some(v),
            _ => return Err(format!("--free {key}: no such field in the case")),
        }
    }
    match at {
        Some(toml::Value::Float(x)) => Ok(*x),
        Some(toml::Value::Integer(_)) => {
            Err(format!("--free {key}: a whole-number field; a free parameter must be a real-valued field"))
        }
        Some(v) => Err(format!(
            "--free {key}: a {} field, not a number; a free parameter must be a real-valued field",
            v.type_str()
        )),
        None => Err(format!("--free {key}: no such field in the case")),
    }
}

/// The optimiser.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Brent's method (golden section and parabolic steps): one free parameter.
    Brent,
    /// Nelder–Mead's simplex: any number of free parameters.
    NelderMead,
}

impl Method {
    /// The default for `n` free parameters.
    pub fn default_for(n: usize) -> Self {
        if n == 1 { Method::Brent } else { Method::NelderMead }
    }

    /// The smallest budget (evaluations) that lets the method take a step for `n` free
    /// parameters: Brent's first point and two steps; Nelder–Mead's starting design, the
    /// n other vertices of its simplex and a reflection.
    pub fn min_budget(self, n: usize) -> usize {
        match self {
            Method::Brent => 3,
            Method::NelderMead => starting_design(n).len() + n + 1,
        }
    }
}

/// What one evaluation gave: per condition, the simulated value of each measured quantity
/// (in the condition's key order), or why it failed.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// The simulated quantities.
    Done(Vec<Vec<f64>>),
    /// The evaluation failed (a run unstable, a quantity missing): the reason.
    Failed(String),
}

/// Runs batches of evaluations: for each point (the free parameters' values, in order)
/// its outcome.
pub trait Evaluator {
    /// Evaluates every point of `batch`, whose first evaluation has index `first`
    /// (0-based, the order of the fit).
    fn evaluate(&mut self, first: usize, batch: &[Vec<f64>]) -> Result<Vec<Outcome>, String>;
}

/// One evaluation of the fit.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The free parameters' values.
    pub params: Vec<f64>,
    /// What it gave.
    pub outcome: Outcome,
    /// χ², `None` when it failed.
    pub objective: Option<f64>,
}

/// The objective a failed evaluation counts as for the optimiser: far above any fit.
pub const FAILED_OBJECTIVE: f64 = 1e30;

/// χ² of `outcome` against `conditions`.
pub fn chi2(conditions: &[Condition], outcome: &Outcome) -> Option<f64> {
    let Outcome::Done(sim) = outcome else { return None };
    let mut sum = 0.0;
    for (c, s) in conditions.iter().zip(sim) {
        for (q, x) in c.measured.values().zip(s) {
            sum += ((x - q.value) / q.sd).powi(2);
        }
    }
    Some(sum)
}

/// The fit's state shared with the optimiser's cost function.
struct Book<'a> {
    free: &'a [Free],
    conditions: &'a [Condition],
    budget: usize,
    evaluator: &'a mut dyn Evaluator,
    evaluations: Vec<Evaluation>,
    known: HashMap<Vec<u64>, f64>,
    exhausted: bool,
    error: Option<String>,
}

impl Book<'_> {
    /// The parameters at `z`, each coordinate first rounded to a multiple of 10⁻⁹: points
    /// the optimiser reaches by different arithmetic (0.91 and 0.91 − 1 ulp) are one
    /// evaluation, not two.
    fn params(&self, z: &[f64]) -> Vec<f64> {
        self.free.iter().zip(z).map(|(f, z)| f.at((z * 1e9).round() / 1e9)).collect()
    }

    /// Evaluates the points of `zs` not evaluated yet, as one batch (within the budget),
    /// and records them.
    fn run(&mut self, zs: &[Vec<f64>]) -> Result<(), String> {
        let mut batch = Vec::new();
        for z in zs {
            let p = self.params(z);
            let bits: Vec<u64> = p.iter().map(|x| x.to_bits()).collect();
            if !self.known.contains_key(&bits) && !batch.contains(&p) {
                batch.push(p);
            }
        }
        let room = self.budget.saturating_sub(self.evaluations.len());
        if batch.len() > room {
            batch.truncate(room);
            self.exhausted = true;
        }
        if batch.is_empty() {
            return Ok(());
        }
        let outcomes = self.evaluator.evaluate(self.evaluations.len(), &batch)?;
        for (p, outcome) in batch.into_iter().zip(outcomes) {
            let objective = chi2(self.conditions, &outcome);
            self.known.insert(p.iter().map(|x| x.to_bits()).collect(), objective.unwrap_or(FAILED_OBJECTIVE));
            self.evaluations.push(Evaluation { params: p, outcome, objective });
        }
        Ok(())
    }

    fn cost(&mut self, z: &[f64]) -> Result<f64, argmin::core::Error> {
        let p = self.params(z);
        let bits: Vec<u64> = p.iter().map(|x| x.to_bits()).collect();
        if let Some(c) = self.known.get(&bits) {
            return Ok(*c);
        }
        if self.evaluations.len() >= self.budget {
            self.exhausted = true;
            return Err(argmin::core::Error::msg("budget reached"));
        }
        if let Err(e) = self.run(&[z.to_vec()]) {
            self.error = Some(e.clone());
            return Err(argmin::core::Error::msg(e));
        }
        Ok(self.known[&bits])
    }
}

/// Folds a coordinate into [0, 1], mirroring it at the faces (period 2).
pub fn fold(z: f64) -> f64 {
    let r = z.rem_euclid(2.0);
    if r <= 1.0 { r } else { 2.0 - r }
}

struct Cost<'b, 'a>(&'b RefCell<Book<'a>>);

impl CostFunction for Cost<'_, '_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, z: &f64) -> Result<f64, argmin::core::Error> {
        self.0.borrow_mut().cost(&[*z])
    }
}

struct SimplexCost<'b, 'a>(&'b RefCell<Book<'a>>);

impl CostFunction for SimplexCost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, z: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        let folded: Vec<f64> = z.iter().map(|z| fold(*z)).collect();
        self.0.borrow_mut().cost(&folded)
    }
}

/// The starting design of Nelder–Mead in the unit box, one batch: for up to three
/// parameters the grid of 1/6, 1/2 and 5/6 on every axis (3ⁿ points), for more the
/// centre and the points 1/3 from it along each axis (2n + 1).
pub fn starting_design(n: usize) -> Vec<Vec<f64>> {
    if n <= 3 {
        let mut pts: Vec<Vec<f64>> = vec![Vec::new()];
        for _ in 0..n {
            pts = pts.iter().flat_map(|p| [1.0 / 6.0, 0.5, 5.0 / 6.0].map(|z| [p.clone(), vec![z]].concat())).collect();
        }
        pts
    } else {
        let centre = vec![0.5; n];
        std::iter::once(centre.clone())
            .chain((0..n).flat_map(|i| {
                [-1.0 / 3.0, 1.0 / 3.0].map(|d| {
                    let mut v = centre.clone();
                    v[i] += d;
                    v
                })
            }))
            .collect()
    }
}

/// The simplex Nelder–Mead starts from: the design's point `best` and, for each axis, the
/// point 1/3 of the box from it towards the centre (so inside the box; on the grid of
/// [`starting_design`] a point of the grid).
pub fn initial_simplex(best: &[f64]) -> Vec<Vec<f64>> {
    std::iter::once(best.to_vec())
        .chain((0..best.len()).map(|i| {
            let mut v = best.to_vec();
            v[i] += if v[i] <= 0.5 { 1.0 / 3.0 } else { -1.0 / 3.0 };
            v
        }))
        .collect()
}

/// Minimises χ² over the box of `free` with `method` in at most `budget` evaluations.
/// Returns every evaluation in the order the optimiser asked for it; the optimiser stops
/// when it has converged (Brent: the bracket within 10⁻³ of the range; Nelder–Mead,
/// started from the best point of [`starting_design`]: the standard deviation of χ² over
/// the simplex below 10⁻²) or the budget is spent.
pub fn minimise(
    method: Method,
    free: &[Free],
    conditions: &[Condition],
    budget: usize,
    evaluator: &mut dyn Evaluator,
) -> Result<Vec<Evaluation>, String> {
    let book = RefCell::new(Book {
        free,
        conditions,
        budget,
        evaluator,
        evaluations: Vec::new(),
        known: HashMap::new(),
        exhausted: false,
        error: None,
    });
    let iters = budget as u64 * 4;
    let result = match method {
        Method::Brent => {
            if free.len() != 1 {
                return Err(format!("--method brent fits one free parameter, not {}", free.len()));
            }
            let solver = BrentOpt::new(0.0, 1.0).set_tolerance(f64::EPSILON.sqrt(), 1e-3);
            Executor::new(Cost(&book), solver).configure(|s| s.max_iters(iters)).timer(false).run().map(|_| ())
        }
        Method::NelderMead => {
            // The starting design as one batch; the simplex from its best point (the first
            // of equals), its other vertices a second batch.
            let design = starting_design(free.len());
            book.borrow_mut().run(&design)?;
            let best = {
                let b = book.borrow();
                let cost =
                    |z: &Vec<f64>| b.known.get(&b.params(z).iter().map(|x| x.to_bits()).collect::<Vec<_>>()).copied();
                design.iter().filter_map(|z| cost(z).map(|c| (z.clone(), c))).min_by(|a, b| a.1.total_cmp(&b.1))
            };
            let Some((best, _)) = best else { return Ok(book.into_inner().evaluations) };
            let simplex = initial_simplex(&best);
            book.borrow_mut().run(&simplex)?;
            let solver = NelderMead::new(simplex).with_sd_tolerance(1e-2).map_err(|e| e.to_string())?;
            Executor::new(SimplexCost(&book), solver).configure(|s| s.max_iters(iters)).timer(false).run().map(|_| ())
        }
    };
    let book = book.into_inner();
    if let Some(e) = book.error {
        return Err(e);
    }
    if let Err(e) = result {
        if !book.exhausted {
            return Err(format!("the optimiser stopped: {e}"));
        }
    }
    Ok(book.evaluations)
}

/// A parameter's uncertainty interval: where χ² stays within Δχ² of its minimum.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// The normalised residuals (simulated − measured)/sd of `outcome`, conditions and
/// quantities in order.
pub fn residuals(conditions: &[Condition], outcome: &Outcome) -> Option<Vec<f64>> {
    let Outcome::Done(sim) = outcome else { return None };
    Some(
        conditions
            .iter()
            .zip(sim)
            .flat_map(|(c, s)| c.measured.values().zip(s).map(|(q, x)| (x - q.value) / q.sd))
            .collect(),
    )
}

/// The uncertainty of a fit from the residuals linearised about the best evaluation: each
/// normalised residual r_j(z) ≈ a_j + J_j·(z − z_b) in the scaled box, fitted by least
/// squares to the best evaluation and its nearest successful neighbours (2(n + 1) in all,
/// or all there are), so that χ² ≈ |a + J δ|² with its minimum at δ* = −(JᵀJ)⁻¹Jᵀa. Per
/// parameter, the interval where the profile of χ² (minimised over the others) stays within
/// `delta` of that minimum: z* ± sqrt(Δ (JᵀJ)⁻¹_ii), the linearised least-squares
/// interval. `None` with fewer than n + 2 successful evaluations or JᵀJ singular (a
/// parameter the measurements do not see).
pub fn linearised_intervals(
    free: &[Free],
    conditions: &[Condition],
    evaluations: &[Evaluation],
    delta: f64,
) -> Option<Vec<Interval>> {
    let n = free.len();
    let scaled =
        |e: &Evaluation| -> Vec<f64> { e.params.iter().zip(free).map(|(p, f)| (p - f.lo) / (f.hi - f.lo)).collect() };
    let b = best(evaluations)?;
    let zb = scaled(b);
    let mut near: Vec<(f64, Vec<f64>, Vec<f64>)> = evaluations
        .iter()
        .filter_map(|e| {
            let r = residuals(conditions, &e.outcome)?;
            let z = scaled(e);
            let d: f64 = z.iter().zip(&zb).map(|(a, b)| (a - b).powi(2)).sum();
            Some((d, z.iter().zip(&zb).map(|(a, b)| a - b).collect(), r))
        })
        .collect();
    if near.len() < n + 2 {
        return None;
    }
    near.sort_by(|a, b| a.0.total_cmp(&b.0));
    near.truncate((2 * (n + 1)).max(n + 2));
    // The design [1, δ] and, per residual, its least-squares coefficients.
    let design = nalgebra::DMatrix::from_fn(near.len(), n + 1, |r, c| if c == 0 { 1.0 } else { near[r].1[c - 1] });
    let m = near[0].2.len();
    let svd = design.svd(true, true);
    let mut a = nalgebra::DVector::zeros(m);
    let mut jac = nalgebra::DMatrix::zeros(m, n);
    for j in 0..m {
        let y = nalgebra::DVector::from_iterator(near.len(), near.iter().map(|e| e.2[j]));
        let coef = svd.solve(&y, 1e-12).ok()?;
        a[j] = coef[0];
        for i in 0..n {
            jac[(j, i)] = coef[1 + i];
        }
    }
    let inv = nalgebra::Cholesky::new(jac.transpose() * &jac)?.inverse();
    let shift = -(&inv * jac.transpose() * a);
    Some(
        (0..n)
            .map(|i| {
                let half = (delta * inv[(i, i)]).sqrt();
                let z = zb[i] + shift[i];
                Interval { lo: free[i].at(z - half), hi: free[i].at(z + half) }
            })
            .collect(),
    )
}

/// Per parameter, the range of the evaluated values whose χ² lies within `delta` of the
/// lowest: what the evaluations themselves show (a lower bound on the interval's width).
pub fn evaluated_intervals(free: &[Free], evaluations: &[Evaluation], delta: f64) -> Option<Vec<Interval>> {
    let best = evaluations.iter().filter_map(|e| e.objective).min_by(f64::total_cmp)?;
    Some(
        (0..free.len())
            .map(|i| {
                let inside = evaluations.iter().filter(|e| e.objective.is_some_and(|c| c <= best + delta));
                let (lo, hi) = inside
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), e| (lo.min(e.params[i]), hi.max(e.params[i])));
                Interval { lo, hi }
            })
            .collect(),
    )
}

/// The evaluation with the lowest χ² (the first of equals).
pub fn best(evaluations: &[Evaluation]) -> Option<&Evaluation> {
    evaluations
        .iter()
        .filter(|e| e.objective.is_some())
        .min_by(|a, b| a.objective.unwrap().total_cmp(&b.objective.unwrap()))
}

/// `fit.csv`: one row per evaluation: its index, the free parameters, for each condition
/// and quantity the simulated value and the normalised residual (simulated − measured)/sd,
/// χ², and the status (`ok`, or `failed: reason`).
pub fn csv(free: &[Free], conditions: &[Condition], evaluations: &[Evaluation]) -> String {
    let mut head: Vec<String> = vec!["evaluation".into()];
    head.extend(free.iter().map(|f| f.key.clone()));
    for (k, c) in conditions.iter().enumerate() {
        for key in c.measured.keys() {
            head.push(format!("c{}.{key}", k + 1));
            head.push(format!("c{}.{key}.residual", k + 1));
        }
    }
    head.push("objective".into());
    head.push("status".into());
    let mut out = head.join(",") + "\n";
    for (i, e) in evaluations.iter().enumerate() {
        let mut row: Vec<String> = vec![(i + 1).to_string()];
        row.extend(e.params.iter().map(|p| p.to_string()));
        for (k, c) in conditions.iter().enumerate() {
            for (j, q) in c.measured.values().enumerate() {
                match &e.outcome {
                    Outcome::Done(sim) => {
                        row.push(sim[k][j].to_string());
                        row.push(((sim[k][j] - q.value) / q.sd).to_string());
                    }
                    Outcome::Failed(_) => row.extend([String::new(), String::new()]),
                }
            }
        }
        row.push(e.objective.map(|c| c.to_string()).unwrap_or_default());
        row.push(match &e.outcome {
            Outcome::Done(_) => "ok".into(),
            Outcome::Failed(reason) => format!("\"failed: {}\"", reason.replace('"', "'")),
        });
        out += &(row.join(",") + "\n");
    }
    out
}

/// The `summary.json` key of the run's own standard error of a measurable quantity, where
/// the run gives one: the steady means of the forces (batch means) and of the rake-face
/// probe.
pub fn simulation_se_key(key: &str) -> Option<&'static str> {
    match key {
        "fc_mean_n_per_mm" => Some("fc_mean_se_n_per_mm"),
        "ft_mean_n_per_mm" => Some("ft_mean_se_n_per_mm"),
        "rake_face_temperature_chip_mean_k" => Some("rake_face_temperature_chip_se_k"),
        "rake_face_temperature_tool_mean_k" => Some("rake_face_temperature_tool_se_k"),
        _ => None,
    }
}

/// The numbers `fit.json` gives.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The best point's parameters by case key.
    pub best: BTreeMap<String, f64>,
    /// Its χ².
    pub objective: f64,
    /// The measured quantities in all: χ²'s degrees of freedom before the fit.
    pub measurements: usize,
    /// Per parameter, the Δχ² = 1 interval of the residuals linearised about the best
    /// point (see [`linearised_intervals`]); absent when they do not determine it.
    pub interval: Option<BTreeMap<String, Interval>>,
    /// With two or more free parameters: the box of the joint Δχ² region (2.30 for two,
    /// the 68 % region of a χ² with two degrees of freedom).
    pub interval_joint: Option<BTreeMap<String, Interval>>,
    /// Per parameter, the evaluated values within Δχ² = 1 of the best.
    pub interval_evaluated: Option<BTreeMap<String, Interval>>,
    /// The optimiser.
    pub method: Method,
    /// Evaluations run, and how many failed.
    pub evaluations: usize,
    /// Of which failed.
    pub failed: usize,
    /// The budget.
    pub budget: usize,
    /// Per condition: the particles over the workpiece height and the spacing Δx \[m\] the
    /// fit ran at (identified parameters depend on the resolution).
    pub resolution: Vec<Resolution>,
    /// Per condition, the best point's own standard error of each measured quantity that
    /// has one ([`simulation_se_key`]), in its unit: where it exceeds the measured sd, the
    /// simulation's scatter, not the measurement, limits the fit.
    pub simulation_se_at_best: Vec<BTreeMap<String, f64>>,
}

/// The resolution of a condition.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Resolution {
    /// Particles over the workpiece height.
    pub particles_over_height: usize,
    /// Particle spacing Δx \[m\].
    pub dx_m: f64,
}

/// Δχ² of the joint 68 % region for `n` parameters (1.00, 2.30, 3.53 for 1, 2, 3).
pub fn joint_delta(n: usize) -> f64 {
    match n {
        1 => 1.0,
        2 => 2.30,
        3 => 3.53,
        4 => 4.72,
        _ => n as f64 + 1.0,
    }
}

/// The report of a fit, `None` when no evaluation succeeded.
pub fn report(
    method: Method,
    free: &[Free],
    conditions: &[Condition],
    evaluations: &[Evaluation],
    budget: usize,
    resolution: Vec<Resolution>,
) -> Option<Report> {
    let b = best(evaluations)?;
    let by_key = |v: Vec<Interval>| free.iter().map(|f| f.key.clone()).zip(v).collect::<BTreeMap<_, _>>();
    Some(Report {
        best: free.iter().map(|f| f.key.clone()).zip(b.params.iter().copied()).collect(),
        objective: b.objective.unwrap_or(f64::NAN),
        measurements: conditions.iter().map(|c| c.measured.len()).sum(),
        interval: linearised_intervals(free, conditions, evaluations, 1.0).map(by_key),
        interval_joint: (free.len() > 1)
            .then(|| linearised_intervals(free, conditions, evaluations, joint_delta(free.len())).map(by_key))
            .flatten(),
        interval_evaluated: evaluated_intervals(free, evaluations, 1.0).map(by_key),
        method,
        evaluations: evaluations.len(),
        failed: evaluations.iter().filter(|e| e.objective.is_none()).count(),
        budget,
        resolution,
        simulation_se_at_best: Vec::new(),
    })
}

/// The `--set` value of a free parameter: Rust's shortest round-trip form, always with a
/// decimal point or an exponent, so that TOML reads it back as the same float.
pub fn set_value(key: &str, value: f64) -> String {
    format!("{key}={value:?}")
}

/// Resolves a case from its file (`None`: the built-in default) and `--set` settings.
pub type LoadCase = dyn Fn(Option<&Path>, &[String]) -> Result<crate::case::Case, String>;

/// How [`Runs`] submits a batch to Slurm.
pub struct SlurmBatches {
    /// The swarf program (absolute).
    pub exe: PathBuf,
    /// Options for sbatch, one `#SBATCH` line each.
    pub sbatch_args: Vec<String>,
    /// The sbatch program.
    pub sbatch: PathBuf,
}

/// The evaluator of `swarf fit`: each point of a batch one `swarf run` per condition, in
/// `DIR/eNNNN/cK` (evaluation NNNN, condition K), run through the study machinery
/// (several at once, or as a Slurm job array waited for); runs already finished or failed
/// are read, not repeated, so a fit run again on its folder resumes where it stopped.
pub struct Runs<'a> {
    /// The fit folder.
    pub dir: PathBuf,
    /// The measured conditions.
    pub conditions: &'a [Condition],
    /// The free parameters.
    pub free: &'a [Free],
    /// The local execution (jobs, threads).
    pub exec: crate::study::Execution,
    /// With Slurm: how to submit.
    pub slurm: Option<SlurmBatches>,
    /// Resolves a case from its file (`None`: the built-in default) and settings.
    pub load: &'a LoadCase,
    /// Every evaluation so far, for `fit.csv` after each batch.
    pub done: Vec<Evaluation>,
}

impl Runs<'_> {
    /// The variant of condition `k` at point `p` of evaluation `index` (0-based).
    fn variant(&self, index: usize, k: usize, p: &[f64]) -> Result<crate::study::Variant, String> {
        let c = &self.conditions[k];
        let mut sets = c.set.clone();
        sets.extend(self.free.iter().zip(p).map(|(f, x)| set_value(&f.key, *x)));
        let case = (self.load)(c.case.as_deref(), &sets)?;
        Ok(crate::study::Variant {
            name: format!("e{:04}/c{}", index + 1, k + 1),
            case: c.case.clone(),
            sets,
            text: case.to_toml(),
        })
    }

    /// What the finished runs of one point gave.
    fn outcome(&self, variants: &[crate::study::Variant]) -> Result<Outcome, String> {
        use crate::study::State;
        let mut sim = Vec::new();
        for (k, v) in variants.iter().enumerate() {
            let dir = self.dir.join(&v.name);
            match crate::study::state(&dir, Some(&v.text))? {
                State::Done => {}
                State::Failed(reason) => return Ok(Outcome::Failed(format!("condition {}: {reason}", k + 1))),
                _ => {
                    return Err(format!(
                        "{}: not finished (interrupted); run the same swarf fit again to resume",
                        dir.display()
                    ));
                }
            }
            let path = dir.join("summary.json");
            let json: serde_json::Value = std::fs::read_to_string(&path)
                .map_err(|e| e.to_string())
                .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
                .map_err(|e| format!("{}: damaged ({e})", path.display()))?;
            // A run that stopped (unstable) writes its summary too.
            if let Some(reason) = json["stopped"].as_str() {
                return Ok(Outcome::Failed(format!("condition {}: {reason}", k + 1)));
            }
            let mut values = Vec::new();
            for key in self.conditions[k].measured.keys() {
                match json[key.as_str()].as_f64() {
                    Some(x) if x.is_finite() => values.push(x),
                    _ => {
                        return Ok(Outcome::Failed(format!(
                            "condition {}: summary.json has no value for {key}",
                            k + 1
                        )));
                    }
                }
            }
            sim.push(values);
        }
        Ok(Outcome::Done(sim))
    }
}

impl Evaluator for Runs<'_> {
    fn evaluate(&mut self, first: usize, batch: &[Vec<f64>]) -> Result<Vec<Outcome>, String> {
        use crate::study::State;
        let mut points = Vec::new();
        let mut todo = Vec::new();
        for (i, p) in batch.iter().enumerate() {
            let mut vs = Vec::new();
            for k in 0..self.conditions.len() {
                let v = self.variant(first + i, k, p)?;
                match crate::study::state(&self.dir.join(&v.name), Some(&v.text))? {
                    State::Done | State::Failed(_) => vs.push(v),
                    _ => {
                        todo.push(v.clone());
                        vs.push(v);
                    }
                }
            }
            points.push(vs);
        }
        if !todo.is_empty() {
            match &self.slurm {
                None => crate::study::execute(&self.dir, &todo, &self.exec)?,
                Some(s) => {
                    let job = crate::study::SlurmJob {
                        exe: s.exe.clone(),
                        study: std::path::absolute(&self.dir).unwrap_or_else(|_| self.dir.clone()),
                        sbatch_args: s.sbatch_args.clone(),
                        checkpoint_every: self.exec.checkpoint_every,
                        log_every: self.exec.log_every,
                    };
                    let (script, _) = crate::study::slurm_script(&job, &todo)?;
                    let path = self.dir.join(format!("e{:04}.sbatch", first + 1));
                    crate::vtk::write_atomic(&path, script.as_bytes())
                        .map_err(|e| format!("{}: {e}", path.display()))?;
                    let which = match batch.len() {
                        1 => format!("evaluation {}", first + 1),
                        n => format!("evaluations {}–{}", first + 1, first + n),
                    };
                    crate::say!("== {which}: job array {}", path.display());
                    let o = std::process::Command::new(&s.sbatch)
                        .arg("--wait")
                        .arg(&path)
                        .output()
                        .map_err(|e| format!("cannot run sbatch: {e}"))?;
                    // A task that fails makes sbatch --wait fail too; the runs' folders say which.
                    if !o.status.success() && o.stdout.is_empty() {
                        return Err(format!(
                            "sbatch {}: {}",
                            path.display(),
                            String::from_utf8_lossy(&o.stderr).trim()
                        ));
                    }
                    for v in &todo {
                        let dir = self.dir.join(&v.name);
                        if crate::study::state(&dir, Some(&v.text))? == State::Fresh {
                            let reason = "the Slurm task ended without a summary (see its log.txt)";
                            let _ = std::fs::write(dir.join("failed.txt"), format!("{reason}\n"));
                        }
                    }
                }
            }
        }
        let mut outcomes = Vec::new();
        for (p, vs) in batch.iter().zip(&points) {
            let outcome = self.outcome(vs)?;
            let objective = chi2(self.conditions, &outcome);
            self.done.push(Evaluation { params: p.clone(), outcome: outcome.clone(), objective });
            outcomes.push(outcome);
        }
        let table = csv(self.free, self.conditions, &self.done);
        let path = self.dir.join("fit.csv");
        crate::vtk::write_atomic(&path, table.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(outcomes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An analytic stand-in for swarf: "forces" linear in the parameters.
    struct Linear {
        batches: Vec<usize>,
        fail_above: f64,
    }

    impl Evaluator for Linear {
        fn evaluate(&mut self, _first: usize, batch: &[Vec<f64>]) -> Result<Vec<Outcome>, String> {
            self.batches.push(batch.len());
            Ok(batch
                .iter()
                .map(|p| {
                    if p[0] > self.fail_above {
                        return Outcome::Failed("unstable".into());
                    }
                    let y = p.get(1).copied().unwrap_or(1.0);
                    Outcome::Done(vec![vec![100.0 * p[0] + 10.0 * y, 50.0 + 30.0 * p[0] * y]])
                })
                .collect())
        }
    }

    fn measured(mu: f64, y: f64, sd: f64) -> Vec<Condition> {
        let mut m = BTreeMap::new();
        m.insert("a".to_string(), Quantity { value: 100.0 * mu + 10.0 * y, sd });
        m.insert("b".to_string(), Quantity { value: 50.0 + 30.0 * mu * y, sd });
        vec![Condition { case: None, set: vec![], measured: m }]
    }

    fn free(key: &str, lo: f64, hi: f64) -> Free {
        Free { key: key.into(), lo, hi }
    }

    #[test]
    fn free_specs_are_checked() {
        assert_eq!(parse_free("contact.friction=0.1..1.0").unwrap(), free("contact.friction", 0.1, 1.0));
        assert_eq!(parse_free(" k = -2 .. 3e2").unwrap(), free("k", -2.0, 300.0));
        for bad in ["k", "k=1", "k=1..", "=0..1", "k=a..b", "k=0..inf"] {
            assert!(parse_free(bad).unwrap_err().contains("expected KEY=LO..HI"), "{bad}");
        }
        assert!(parse_free("k=1..1").unwrap_err().contains("empty or inverted"));
        assert!(parse_free("k=2..1").unwrap_err().contains("empty or inverted"));
    }

    #[test]
    fn only_real_fields_are_free() {
        let t = "[a]\nx = 1.5\nn = 3\ns = \"on\"\n[a.b]\ny = 2.0\n";
        assert_eq!(number_field(t, "a.x").unwrap(), 1.5);
        assert_eq!(number_field(t, "a.b.y").unwrap(), 2.0);
        assert!(number_field(t, "a.n").unwrap_err().contains("whole-number"));
        assert!(number_field(t, "a.s").unwrap_err().contains("string field"));
        assert!(number_field(t, "a.z").unwrap_err().contains("no such field"));
        assert!(number_field(t, "a.x.q").unwrap_err().contains("no such field"));
        assert!(number_field(t, "a").unwrap_err().contains("table field"));
    }

    #[test]
    fn measured_files_are_checked() {
        let known = vec!["fc_mean_n_per_mm".to_string(), "ft_mean_n_per_mm".to_string()];
        let p = Path::new("data/m.toml");
        let good = "[[condition]]\ncase = \"default\"\nset = [\"cut.distance=0.3e-3\"]\n[condition.measured]\nfc_mean_n_per_mm = { value = 170.0, sd = 3.4 }\n[[condition]]\ncase = \"c.toml\"\n[condition.measured]\nft_mean_n_per_mm = { value = 60.0, sd = 1.2 }\n";
        let c = parse_measured(p, good, &known).unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!(c[0].case, None);
        assert_eq!(c[1].case.as_deref(), Some(Path::new("data/c.toml")));
        assert_eq!(c[0].measured["fc_mean_n_per_mm"], Quantity { value: 170.0, sd: 3.4 });
        let err = |t: &str| parse_measured(p, t, &known).unwrap_err();
        assert!(err("").contains("data/m.toml"));
        assert!(err("condition = []").contains("at least one measured condition"));
        assert!(err("[[condition]]\ncase = \"default\"\n").contains("lists no quantity"));
        let e = err("[[condition]]\ncase = \"default\"\n[condition.measured]\nfc_mean = { value = 1.0, sd = 1.0 }\n");
        assert!(e.contains("measured.fc_mean: not a summary.json quantity (did you mean fc_mean_n_per_mm?)"), "{e}");
        let e = err(
            "[[condition]]\ncase = \"default\"\n[condition.measured]\nfc_mean_n_per_mm = { value = 1.0, sd = -1.0 }\n",
        );
        assert!(e.contains("measured.fc_mean_n_per_mm.sd = -1: the standard deviation must be a number > 0"), "{e}");
        let e = err(
            "[[condition]]\ncase = \"default\"\n[condition.measured]\nfc_mean_n_per_mm = { value = 1.0, sd = 0.0 }\n",
        );
        assert!(e.contains(".sd = 0:"), "{e}");
        assert!(err("[[condition]]\ncase = \"default\"\nspeed = 3\n").contains("speed"));
    }

    #[test]
    fn brent_finds_one_parameter_in_few_evaluations() {
        let conditions = measured(0.5, 1.0, 0.5);
        let mut ev = Linear { batches: vec![], fail_above: f64::INFINITY };
        let e = minimise(Method::Brent, &[free("mu", 0.1, 1.0)], &conditions, 30, &mut ev).unwrap();
        let b = best(&e).unwrap();
        assert!((b.params[0] - 0.5).abs() < 1e-3, "{:?} after {}", b.params, e.len());
        assert!(e.len() <= 30);
        // One point at a time.
        assert!(ev.batches.iter().all(|&n| n == 1));
        // The Δχ² = 1 interval of an exactly quadratic χ²: residuals 200 μ / sd and
        // 60 μ / sd about the truth, so χ² = (200² + 60²)(μ − 0.5)² and the half-width
        // is 1 / sqrt(200² + 60²).
        let f = [free("mu", 0.1, 1.0)];
        let iv = linearised_intervals(&f, &conditions, &e, 1.0).unwrap();
        let half = 1.0 / (200f64.powi(2) + 60f64.powi(2)).sqrt();
        assert!((iv[0].lo - (0.5 - half)).abs() < 1e-6 && (iv[0].hi - (0.5 + half)).abs() < 1e-6, "{iv:?}");
    }

    #[test]
    fn nelder_mead_finds_two_parameters_and_batches_its_simplex() {
        let conditions = measured(0.5, 1.2, 0.5);
        let mut ev = Linear { batches: vec![], fail_above: f64::INFINITY };
        let f = [free("mu", 0.1, 1.0), free("y", 0.5, 1.5)];
        let e = minimise(Method::NelderMead, &f, &conditions, 200, &mut ev).unwrap();
        let b = best(&e).unwrap();
        assert!(
            (b.params[0] - 0.5).abs() < 0.01 && (b.params[1] - 1.2).abs() < 0.02,
            "{:?} after {}",
            b.params,
            e.len()
        );
        // The 3 × 3 design as one batch, then one point at a time (the simplex's other
        // vertices, a third of the box from the best, are points of the design or new).
        assert_eq!(ev.batches[0], 9);
        assert!(ev.batches[1..].iter().all(|&n| n <= 2));
        // Every point lies in the box.
        assert!(e.iter().all(|e| (0.1..=1.0).contains(&e.params[0]) && (0.5..=1.5).contains(&e.params[1])));
        let iv = linearised_intervals(&f, &conditions, &e, 1.0).unwrap();
        assert!(iv[0].lo < 0.5 && iv[0].hi > 0.5 && iv[1].lo < 1.2 && iv[1].hi > 1.2, "{iv:?}");
    }

    #[test]
    fn the_budget_caps_the_evaluations_and_failures_are_kept() {
        let conditions = measured(0.5, 1.0, 0.5);
        let mut ev = Linear { batches: vec![], fail_above: 0.8 };
        let e = minimise(Method::Brent, &[free("mu", 0.1, 1.0)], &conditions, 5, &mut ev).unwrap();
        assert_eq!(e.len(), 5);
        let mut ev = Linear { batches: vec![], fail_above: 0.7 };
        let e = minimise(Method::NelderMead, &[free("mu", 0.1, 1.0)], &conditions, 14, &mut ev).unwrap();
        assert!(e.iter().any(|e| matches!(e.outcome, Outcome::Failed(_)) && e.objective.is_none()));
        assert!(best(&e).is_some());
        let table = csv(&[free("mu", 0.1, 1.0)], &conditions, &e);
        assert!(table.starts_with("evaluation,mu,c1.a,c1.a.residual,c1.b,c1.b.residual,objective,status\n"), "{table}");
        assert!(table.contains(",\"failed: unstable\"\n"), "{table}");
        assert_eq!(table.lines().count(), e.len() + 1);
    }

    /// A smooth stand-in for the built-in case near μ = 0.5: per condition the forces
    /// F = F₀ + J·(p − p₀) [N/mm], with F₀ and J regressed on swarf's own runs of the
    /// synthetic problem (docs/verification.md, "Parameter identification").
    #[derive(Clone)]
    struct Smooth {
        /// Per condition, per quantity: F₀ and its slopes over the parameters.
        rows: Vec<Vec<(f64, Vec<f64>)>>,
        /// The truth p₀.
        truth: Vec<f64>,
    }

    impl Smooth {
        fn at(&self, p: &[f64]) -> Vec<Vec<f64>> {
            let row = |(f0, j): &(f64, Vec<f64>)| {
                f0 + j.iter().zip(p).zip(&self.truth).map(|((j, p), t)| j * (p - t)).sum::<f64>()
            };
            self.rows.iter().map(|c| c.iter().map(row).collect()).collect()
        }

        /// The measured file of a synthetic problem: each F₀ with sd = 2 % of it, moved by
        /// `z` standard deviations (conditions and quantities in order).
        fn measured(&self, z: &[f64]) -> Vec<Condition> {
            let mut z = z.iter();
            self.rows
                .iter()
                .map(|c| {
                    let measured = c
                        .iter()
                        .enumerate()
                        .map(|(k, (f0, _))| {
                            let sd = 0.02 * f0;
                            (format!("q{k}"), Quantity { value: f0 + sd * z.next().unwrap(), sd })
                        })
                        .collect();
                    Condition { case: None, set: vec![], measured }
                })
                .collect()
        }
    }

    impl Evaluator for Smooth {
        fn evaluate(&mut self, _first: usize, batch: &[Vec<f64>]) -> Result<Vec<Outcome>, String> {
            Ok(batch.iter().map(|p| Outcome::Done(self.at(p))).collect())
        }
    }

    /// Standard normal draws: splitmix64 and Box–Muller.
    fn gaussians(seed: u64, n: usize) -> Vec<f64> {
        let mut state = seed;
        let mut uniform = || {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut x = state;
            x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((x ^ (x >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                let (u, v) = (1.0 - uniform(), uniform());
                (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
            })
            .collect()
    }

    /// The noise of `examples/fit/default-mu.toml` (seed 1 of `synthetic.py`), in
    /// standard deviations: F_c, F_t.
    const SEED1_ONE: [f64; 2] = [1.288_104, 1.449_522];

    /// The built-in case at μ = 0.5: F_c = 219.6 + 27.1 (μ − 0.5), F_t = 76.4 + 63.8 (μ − 0.5),
    /// F₀ its run at the truth and the slopes regressed on its runs at μ = 0.44–0.70.
    fn built_in_one() -> Smooth {
        Smooth { rows: vec![vec![(219.6, vec![27.1]), (76.4, vec![63.8])]], truth: vec![0.5] }
    }

    #[test]
    fn a_noiseless_model_meets_three_per_cent_in_half_the_seeds() {
        // With F_c and F_t known to 2 %, μ is known to σ_μ = 1/sqrt(Σ (J/sd)²) = 0.0237,
        // 4.7 % of it: the best point lies within 3 % of the truth with probability
        // erf(0.015 / (σ_μ √2)) = 0.474, and the Δχ² = 1 interval holds the truth with
        // probability 0.683, whatever the optimiser.
        let model = built_in_one();
        let sigma = 1.0 / ((27.1f64 / (0.02 * 219.6)).powi(2) + (63.8f64 / (0.02 * 76.4)).powi(2)).sqrt();
        assert!((sigma - 0.0237).abs() < 5e-4, "{sigma}");
        let f = [free("contact.friction", 0.1, 1.0)];
        let fit = |z: &[f64]| {
            let conditions = model.measured(z);
            let mut ev = model.clone();
            let e = minimise(Method::Brent, &f, &conditions, 30, &mut ev).unwrap();
            let iv = linearised_intervals(&f, &conditions, &e, 1.0).unwrap()[0];
            (best(&e).unwrap().params[0], iv, e.len())
        };
        // Seed 1: the best point 7.7 % above the truth, the interval beside it.
        let (mu, iv, n) = fit(&SEED1_ONE);
        assert!(n <= 30);
        assert!((mu - 0.5384).abs() < 1e-3, "{mu}");
        assert!(iv.lo > 0.5 && (iv.hi - iv.lo - 2.0 * sigma).abs() < 1e-6, "{iv:?}");
        // Over 400 seeds.
        let seeds = 400;
        let (mut within, mut covered) = (0, 0);
        for seed in 0..seeds {
            let (mu, iv, _) = fit(&gaussians(seed, 2));
            within += usize::from((mu / 0.5 - 1.0).abs() <= 0.03);
            covered += usize::from(iv.lo <= 0.5 && 0.5 <= iv.hi);
        }
        let share = |k: usize| k as f64 / seeds as f64;
        // Binomial standard errors over 400 seeds: 0.025 and 0.023; bounds at 2.5 of them.
        assert!((share(within) - 0.474).abs() < 0.063, "within 3 %: {}", share(within));
        assert!((share(covered) - 0.683).abs() < 0.058, "covered: {}", share(covered));
    }

    #[test]
    fn two_parameters_from_two_conditions_fall_outside_three_per_cent_at_seed_one() {
        // The two-parameter problem (μ and A at rake 0° and 10°) with the forces' slopes
        // over μ and ln A regressed on the sixty runs of its fit (N/mm per unit of each):
        // the seed-1 noise of examples/fit/default-mu-jca.toml puts the least-squares point
        // at μ 4.2 % below the truth and A 3.1 % above it, for a model without scatter.
        let a0 = 948.2e6;
        let per_ln_a = |s: f64| s / a0;
        let model = Smooth {
            rows: vec![
                vec![(230.7, vec![40.0, per_ln_a(147.1)]), (81.8, vec![66.5, per_ln_a(48.2)])],
                vec![(204.2, vec![38.0, per_ln_a(116.0)]), (39.5, vec![55.6, per_ln_a(40.0)])],
            ],
            truth: vec![0.5, a0],
        };
        let z = [1.288, 1.449, 0.066, -0.765];
        let f = [free("contact.friction", 0.1, 1.0), free("workpiece.material.jc_a", 0.7 * a0, 1.3 * a0)];
        let conditions = model.measured(&z);
        let mut ev = model.clone();
        let e = minimise(Method::NelderMead, &f, &conditions, 60, &mut ev).unwrap();
        assert!(e.len() <= 60);
        let b = best(&e).unwrap();
        let (mu, a) = (b.params[0] / 0.5 - 1.0, b.params[1] / a0 - 1.0);
        assert!((mu + 0.043).abs() < 0.01 && (a - 0.031).abs() < 0.01, "{mu} {a}");
    }

    #[test]
    fn folding_keeps_points_in_the_box() {
        for (z, f) in [(0.3, 0.3), (1.2, 0.8), (-0.25, 0.25), (2.5, 0.5), (-1.5, 0.5), (1.0, 1.0)] {
            assert!((fold(z) - f).abs() < 1e-15, "{z}");
        }
    }

    #[test]
    fn the_joint_region_is_wider_than_each_parameters_own() {
        assert_eq!(joint_delta(1), 1.0);
        assert_eq!(joint_delta(2), 2.30);
        assert!(Method::Brent.min_budget(1) == 3 && Method::NelderMead.min_budget(2) == 12);
        assert_eq!(Method::NelderMead.min_budget(1), 5);
        assert_eq!(starting_design(2)[4], vec![0.5, 0.5]);
        assert_eq!(starting_design(4).len(), 9);
        assert_eq!(
            initial_simplex(&[5.0 / 6.0, 0.5]),
            vec![vec![5.0 / 6.0, 0.5], vec![0.5, 0.5], vec![5.0 / 6.0, 0.5 + 1.0 / 3.0]]
        );
    }
}
