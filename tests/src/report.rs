//! Verification results as data: metrics per case, and checks with the bound each must meet.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

/// One reported value.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Metric {
    /// A number.
    Num(f64),
    /// A yes/no outcome.
    Bool(bool),
}

/// A metric checked against a bound.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// Case name.
    pub case: String,
    /// Metric name.
    pub metric: String,
    /// The bound, as text (`< 1e-10`, `in [0.22, 0.26]`, `== true`).
    pub bound: String,
    /// Whether the value meets it.
    pub pass: bool,
}

/// The metrics and checks of a verification run.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Report {
    /// `{case: {metric: value}}`.
    pub cases: BTreeMap<String, BTreeMap<String, Metric>>,
    /// Every check made, in order.
    pub checks: Vec<Check>,
    /// Wall time per suite \[s\].
    pub seconds: BTreeMap<String, f64>,
}

impl Report {
    /// Records a number.
    pub fn num(&mut self, case: &str, metric: &str, v: f64) {
        self.cases.entry(case.into()).or_default().insert(metric.into(), Metric::Num(v));
    }
    /// Records a yes/no outcome.
    pub fn flag(&mut self, case: &str, metric: &str, v: bool) {
        self.cases.entry(case.into()).or_default().insert(metric.into(), Metric::Bool(v));
    }
    fn check(&mut self, case: &str, metric: &str, bound: String, pass: bool) {
        self.checks.push(Check { case: case.into(), metric: metric.into(), bound, pass });
    }
    /// Records `v` and checks `v < bound` (a NaN fails).
    pub fn below(&mut self, case: &str, metric: &str, v: f64, bound: f64) {
        self.num(case, metric, v);
        self.check(case, metric, format!("< {bound:e}"), v < bound);
    }
    /// Records `v` and checks `v > bound` (a NaN fails).
    pub fn above(&mut self, case: &str, metric: &str, v: f64, bound: f64) {
        self.num(case, metric, v);
        self.check(case, metric, format!("> {bound}"), v > bound);
    }
    /// Records `v` and checks `lo ≤ v ≤ hi` (a NaN fails).
    pub fn within(&mut self, case: &str, metric: &str, v: f64, lo: f64, hi: f64) {
        self.num(case, metric, v);
        self.check(case, metric, format!("in [{lo}, {hi}]"), (lo..=hi).contains(&v));
    }
    /// Records a flag and checks that it equals `expected`.
    pub fn expect(&mut self, case: &str, metric: &str, v: bool, expected: bool) {
        self.flag(case, metric, v);
        self.check(case, metric, format!("== {expected}"), v == expected);
    }
    /// Records a suite's wall time.
    pub fn timing(&mut self, suite: &str, seconds: f64) {
        self.seconds.insert(suite.into(), seconds);
    }
    /// Adds another report's metrics, checks (after this one's) and times.
    pub fn merge(&mut self, other: Self) {
        for (case, metrics) in other.cases {
            self.cases.entry(case).or_default().extend(metrics);
        }
        self.checks.extend(other.checks);
        self.seconds.extend(other.seconds);
    }
    /// The checks that failed.
    pub fn failures(&self) -> impl Iterator<Item = &Check> {
        self.checks.iter().filter(|c| !c.pass)
    }
    /// A metric's value, if recorded.
    pub fn get(&self, case: &str, metric: &str) -> Option<Metric> {
        self.cases.get(case)?.get(metric).copied()
    }
    /// A numeric metric's value; panics when absent (for tests).
    pub fn value(&self, case: &str, metric: &str) -> f64 {
        match self.get(case, metric) {
            Some(Metric::Num(v)) => v,
            other => panic!("{case}.{metric} is {other:?}, not a number"),
        }
    }
    /// `{"cases": {CASE: {METRIC: value}}}`.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&serde_json::json!({ "cases": self.cases })).expect("metrics serialise")
    }
    /// A readable table: every metric, with its bound and verdict where it was checked.
    pub fn table(&self) -> String {
        let mut s = String::new();
        for (case, metrics) in &self.cases {
            let secs = self.seconds.get(case).map(|t| format!("  ({t:.2} s)")).unwrap_or_default();
            let _ = writeln!(s, "{case}{secs}");
            for (name, v) in metrics {
                let value = match v {
                    Metric::Num(x) => format!("{x:.6e}"),
                    Metric::Bool(b) => b.to_string(),
                };
                let verdict = self
                    .checks
                    .iter()
                    .filter(|c| &c.case == case && &c.metric == name)
                    .map(|c| format!("{} {}", if c.pass { "ok  " } else { "FAIL" }, c.bound))
                    .collect::<Vec<_>>()
                    .join("; ");
                let _ = writeln!(s, "  {name:<44} {value:>14}  {verdict}");
            }
        }
        let failed = self.failures().count();
        let _ = writeln!(s, "{} passed, {} failed", self.checks.len() - failed, failed);
        s
    }
}

/// The least-squares slope of log(err) against log(dx): the observed order of convergence.
pub fn observed_order(dx: &[f64], err: &[f64]) -> f64 {
    assert_eq!(dx.len(), err.len());
    let n = dx.len() as f64;
    let lx: Vec<f64> = dx.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = err.iter().map(|v| v.ln()).collect();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_of_a_power_law() {
        let dx = [0.1, 0.05, 0.025];
        let err: Vec<f64> = dx.iter().map(|h: &f64| 3.0 * h.powf(1.7)).collect();
        assert!((observed_order(&dx, &err) - 1.7).abs() < 1e-12);
    }

    #[test]
    fn checks_fail_on_nan_and_table_counts() {
        let mut r = Report::default();
        r.below("c", "a", f64::NAN, 1.0);
        r.above("c", "b", 2.0, 1.0);
        r.expect("c", "d", true, true);
        assert_eq!(r.failures().count(), 1);
        assert!(r.table().ends_with("2 passed, 1 failed\n"));
        let v: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
        assert_eq!(v["cases"]["c"]["b"], 2.0);
        assert_eq!(v["cases"]["c"]["d"], true);
    }
}
