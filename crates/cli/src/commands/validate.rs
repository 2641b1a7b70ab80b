//! The `validate` command(s).

use std::io::{self, Write};
use std::path::PathBuf;

use anyhow::Result;

use crate::args::*;
use crate::{output, ValidationFailed};

/// `jounce validate`: every check; the table on stdout, validation.json and .md written.
pub(crate) fn validate(case: CaseArgs, out_dir: PathBuf) -> Result<()> {
    let report = jounce_validation::validate(&case.spec()?, case.layout(), &case.case_name())?;
    io::stdout().lock().write_all(report.table().as_bytes())?;
    output::write_output(&out_dir.join("validation.json"), |w| Ok(w.write_all(report.json().as_bytes())?))?;
    output::write_output(&out_dir.join("validation.md"), |w| Ok(w.write_all(report.markdown().as_bytes())?))?;
    if report.passed() {
        Ok(())
    } else {
        Err(ValidationFailed.into())
    }
}
