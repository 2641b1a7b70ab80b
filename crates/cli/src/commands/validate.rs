//! The `validate` command(s).

use std::io::{self, Write};
use std::path::PathBuf;

use anyhow::Result;

use crate::args::*;
use crate::{output, ValidationFailed};

/// `jounce validate`: every check; the table on stdout, validation.json and .md written
/// whatever the verdicts (exit 1 when a check failed or could not run).
pub(crate) fn validate(case: CaseArgs, out_dir: PathBuf) -> Result<()> {
    output::prepare_dir(&out_dir, "--out-dir")?;
    // Test-only: check groups the test suite makes fail to run (comma-separated ids),
    // to see an error row end to end — table, both files, exit code. Not a user option.
    let broken = std::env::var("JOUNCE_TEST_BREAK_CHECKS").unwrap_or_default();
    let broken: Vec<&str> = broken.split(',').filter(|s| !s.is_empty()).collect();
    let report = jounce_validation::validate_with(&case.spec()?, case.layout(), &case.case_name(), &broken)?;
    io::stdout().lock().write_all(report.table().as_bytes())?;
    output::write_output(&out_dir.join("validation.json"), |w| Ok(w.write_all(report.json().as_bytes())?))?;
    output::write_output(&out_dir.join("validation.md"), |w| Ok(w.write_all(report.markdown().as_bytes())?))?;
    if report.passed() {
        Ok(())
    } else {
        Err(ValidationFailed.into())
    }
}
