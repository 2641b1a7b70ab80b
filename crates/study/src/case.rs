//! What each design runs: the case (`jounce_case::CaseSpec`, a study file's `[case]` —
//! the same type the CLI and Python fill in), and the rules a study adds to it.

use jounce_case::{CaseError, CaseSpec, Record};

use crate::error::StudyError;

/// A case's error as a study names its keys (`case.dt`).
pub(crate) fn study_error(e: CaseError) -> StudyError {
    match e.keyed(|k| format!("case.{k}")) {
        CaseError::Invalid(jounce_mbd::ParamError { key, value, reason, .. }) => {
            StudyError::Invalid(jounce_mbd::ParamError::new(key, value, reason))
        }
        other => StudyError::Invalid(jounce_mbd::ParamError::new("case", String::new(), other.to_string())),
    }
}

/// Checks the case before any design runs: the case's own checks and its metrics'
/// window (a study measures every run), and a study's rule that a setting the solver
/// would ignore (a tolerance given to a fixed-step solver) is an error, not a warning
/// nobody reads.
pub fn check_case(case: &CaseSpec) -> Result<(), StudyError> {
    let (_, settings) = case.check().map_err(study_error)?;
    case.check_window().map_err(study_error)?;
    if let Some(first) = settings.ignored().first() {
        return Err(StudyError::Invalid(jounce_mbd::ParamError::new(
            format!("case.{first}"),
            String::new(),
            format!("a setting of the adaptive solvers; {} takes dt", settings.kind.name()),
        )));
    }
    Ok(())
}

/// The channels each design's trace keeps on disk (`case.record`; none by default: a
/// study's results are its metrics).
pub(crate) fn recorded(case: &CaseSpec) -> Record {
    case.record.clone().unwrap_or(Record::Nothing)
}
