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
    /// Verdict: the check ran and its figure is within tolerance (`status` is `pass`).
    pub passed: bool,
    /// Pass, fail, not applicable to this car or road, or could not run.
    pub status: Status,
    /// Why a check does not apply, or the error that stopped it (empty otherwise).
    pub note: String,
}

/// What became of a check.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Status {
    /// It ran, and its figure is within tolerance.
    #[serde(rename = "pass")]
    Pass,
    /// It ran, and its figure is not within tolerance.
    #[serde(rename = "fail")]
    Fail,
    /// It does not apply to this car or road; the note says why. Not a failure: a claim
    /// about the paper's car says nothing about a car that is not the paper's.
    #[serde(rename = "n/a")]
    NotApplicable,
    /// It could not run (a run it needs failed); the note has the error. Counts as not
    /// passed: a check that cannot run has verified nothing.
    #[serde(rename = "error")]
    Error,
}

impl Status {
    /// The verdict column's word.
    pub fn word(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "FAIL",
            Status::NotApplicable => "n/a",
            Status::Error => "ERROR",
        }
    }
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

impl Comparison {
    /// Its name as the JSON report writes it (`near`, `at_most`, `above`).
    pub fn name(self) -> &'static str {
        match self {
            Comparison::Near => "near",
            Comparison::AtMost => "at_most",
            Comparison::Above => "above",
        }
    }
}

impl Status {
    /// Its name as the JSON report writes it (`pass`, `fail`, `n/a`, `error`).
    pub fn name(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "fail",
            Status::NotApplicable => "n/a",
            Status::Error => "error",
        }
    }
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
            status: if passed { Status::Pass } else { Status::Fail },
            note: String::new(),
        }
    }

    /// A check that does not apply, with the reason (no figures: NaN, `null` in JSON).
    pub fn not_applicable(id: &str, claim: &str, reason: &str) -> Self {
        Self::without_figures(id, claim, Status::NotApplicable, reason)
    }

    /// A check that could not run, with the error that stopped it.
    pub fn error(id: &str, claim: &str, error: &str) -> Self {
        Self::without_figures(id, claim, Status::Error, error)
    }

    fn without_figures(id: &str, claim: &str, status: Status, note: &str) -> Self {
        CheckResult {
            id: id.into(),
            claim: claim.into(),
            measured: f64::NAN,
            reference: f64::NAN,
            tolerance: f64::NAN,
            tolerance_reason: String::new(),
            unit: String::new(),
            comparison: Comparison::AtMost,
            passed: false,
            status,
            note: note.into(),
        }
    }

    /// Marks a result that ran as failed (a check whose figure is fine but whose
    /// premise is not, e.g. a run that was not at rest).
    pub fn fail(mut self) -> Self {
        self.passed = false;
        self.status = Status::Fail;
        self
    }

    /// The figure columns as text: blank for a check without figures.
    fn figures(&self) -> [String; 3] {
        if matches!(self.status, Status::NotApplicable | Status::Error) {
            return [String::new(), String::new(), String::new()];
        }
        [format!("{:.4e}", self.measured), format!("{:.4e}", self.reference), self.tolerance_text()]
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
    /// Whether every check passed or does not apply (none failed, none could not run).
    pub fn passed(&self) -> bool {
        self.results.iter().all(|r| matches!(r.status, Status::Pass | Status::NotApplicable))
    }

    /// How many results have `status`.
    pub fn count(&self, status: Status) -> usize {
        self.results.iter().filter(|r| r.status == status).count()
    }

    /// The closing line: how many passed, failed, could not run and do not apply.
    pub fn summary(&self) -> String {
        format!(
            "{} checks: {} passed, {} failed, {} could not run, {} not applicable",
            self.results.len(),
            self.count(Status::Pass),
            self.count(Status::Fail),
            self.count(Status::Error),
            self.count(Status::NotApplicable)
        )
    }

    /// A fixed-width table for the terminal; a check that does not apply or could not
    /// run has its reason or error on the line below it.
    pub fn table(&self) -> String {
        let mut s = format!("validation of {} ({})\n", self.case, self.layout);
        s += &format!(
            "{:<34} {:>12} {:>12} {:>13}  {:<8} verdict\n",
            "check", "measured", "reference", "tolerance", "unit"
        );
        for r in &self.results {
            let [m, rf, tol] = r.figures();
            s += &format!("{:<34} {:>12} {:>12} {:>13}  {:<8} {}\n", r.id, m, rf, tol, r.unit, r.status.word());
            if !r.note.is_empty() {
                s += &format!("    {}\n", r.note);
            }
        }
        s += &self.summary();
        s.push('\n');
        s
    }

    /// Markdown: the table plus each claim and tolerance reason, and the reason or
    /// error of each check that does not apply or could not run.
    pub fn markdown(&self) -> String {
        let mut s = format!("# Validation of {} ({})\n\n", self.case, self.layout);
        s +=
            "| check | claim | measured | reference | tolerance | unit | verdict |\n|---|---|---:|---:|---:|---|---|\n";
        for r in &self.results {
            let [m, rf, tol] = r.figures();
            let verdict = match r.status {
                Status::Pass | Status::NotApplicable => r.status.word().to_string(),
                Status::Fail | Status::Error => format!("**{}**", r.status.word()),
            };
            s += &format!("| `{}` | {} | {} | {} | {} | {} | {} |\n", r.id, r.claim, m, rf, tol, r.unit, verdict);
        }
        s += &format!("\n{}.\n", self.summary());
        s += "\n## Tolerances\n\n";
        for r in self.results.iter().filter(|r| !r.tolerance_reason.is_empty()) {
            s += &format!("- `{}`: {}\n", r.id, r.tolerance_reason);
        }
        let notes: Vec<_> = self.results.iter().filter(|r| !r.note.is_empty()).collect();
        if !notes.is_empty() {
            s += "\n## Not applicable, or could not run\n\n";
            for r in notes {
                s += &format!("- `{}` ({}): {}\n", r.id, r.status.word(), r.note);
            }
        }
        s
    }

    /// JSON (pretty-printed).
    pub fn json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a report serializes")
    }
}
