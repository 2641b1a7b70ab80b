//! Results and their renderings: a terminal table, Markdown and JSON.

use serde::Serialize;

/// The outcome of one check.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CheckResult {
    /// Stable id, e.g. `force-balance`.
    pub id: String,
    /// The claim, in one sentence.
    pub claim: String,
    /// The measured figure.
    pub measured: f64,
    /// What it is compared with.
    pub reference: f64,
    /// Largest accepted |measured − reference| (or bound, see `comparison`).
    pub tolerance: f64,
    /// Why the tolerance is what it is.
    pub tolerance_reason: String,
    /// Unit or meaning of the figures.
    pub unit: String,
    /// `|m − r| ≤ tol`, `m ≤ tol`, or `m > tol`.
    pub comparison: Comparison,
    /// Verdict.
    pub passed: bool,
}

/// How a figure is judged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Comparison {
    /// `|measured − reference| ≤ tolerance`.
    Near,
    /// `measured ≤ tolerance` (a residual; the reference is 0).
    AtMost,
    /// `measured > tolerance` (e.g. the printed sign must be unstable).
    Above,
}

impl CheckResult {
    /// A result judged by `comparison`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        id: &str,
        claim: &str,
        measured: f64,
        reference: f64,
        tolerance: f64,
        tolerance_reason: &str,
        unit: &str,
        comparison: Comparison,
    ) -> Self {
        let passed = match comparison {
            Comparison::Near => (measured - reference).abs() <= tolerance,
            Comparison::AtMost => measured <= tolerance,
            Comparison::Above => measured > tolerance,
        };
        CheckResult {
            id: id.into(),
            claim: claim.into(),
            measured,
            reference,
            tolerance,
            tolerance_reason: tolerance_reason.into(),
            unit: unit.into(),
            comparison,
            passed,
        }
    }

    /// A residual that must not exceed `tolerance`.
    pub fn at_most(id: &str, claim: &str, measured: f64, tolerance: f64, reason: &str, unit: &str) -> Self {
        Self::new(id, claim, measured, 0.0, tolerance, reason, unit, Comparison::AtMost)
    }

    fn tolerance_text(&self) -> String {
        match self.comparison {
            Comparison::Near => format!("±{:.3e}", self.tolerance),
            Comparison::AtMost => format!("≤ {:.3e}", self.tolerance),
            Comparison::Above => format!("> {:.3e}", self.tolerance),
        }
    }
}

/// All results of one validation run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Case name (preset or config path).
    pub case: String,
    /// Vehicle layout.
    pub layout: String,
    /// Results, in check order.
    pub results: Vec<CheckResult>,
}

impl Report {
    /// Whether every check passed.
    pub fn passed(&self) -> bool {
        self.results.iter().all(|r| r.passed)
    }

    /// A fixed-width table for the terminal.
    pub fn table(&self) -> String {
        let mut s = format!("validation of {} ({})\n", self.case, self.layout);
        s += &format!(
            "{:<34} {:>12} {:>12} {:>13}  {:<8} verdict\n",
            "check", "measured", "reference", "tolerance", "unit"
        );
        for r in &self.results {
            s += &format!(
                "{:<34} {:>12.4e} {:>12.4e} {:>13}  {:<8} {}\n",
                r.id,
                r.measured,
                r.reference,
                r.tolerance_text(),
                r.unit,
                if r.passed { "pass" } else { "FAIL" }
            );
        }
        let failed = self.results.iter().filter(|r| !r.passed).count();
        s += &format!("{} checks, {} failed\n", self.results.len(), failed);
        s
    }

    /// Markdown: the table plus each claim and tolerance reason.
    pub fn markdown(&self) -> String {
        let mut s = format!("# Validation of {} ({})\n\n", self.case, self.layout);
        s +=
            "| check | claim | measured | reference | tolerance | unit | verdict |\n|---|---|---:|---:|---:|---|---|\n";
        for r in &self.results {
            s += &format!(
                "| `{}` | {} | {:.4e} | {:.4e} | {} | {} | {} |\n",
                r.id,
                r.claim,
                r.measured,
                r.reference,
                r.tolerance_text(),
                r.unit,
                if r.passed { "pass" } else { "**FAIL**" }
            );
        }
        s += "\n## Tolerances\n\n";
        for r in &self.results {
            s += &format!("- `{}`: {}\n", r.id, r.tolerance_reason);
        }
        s
    }

    /// JSON (pretty-printed).
    pub fn json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report serializes")
    }
}
