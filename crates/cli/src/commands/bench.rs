//! The `bench` command(s).

use std::io::{self, Write};
use std::path::PathBuf;

use anyhow::{Context, Result};

use crate::args::*;
use crate::solver::setting;
use crate::{output, workprecision};

/// `jounce bench work-precision`: the ladders, their CSV and the diagram.
pub(crate) fn work_precision(
    case: CaseArgs,
    t_end: f64,
    allow_large: bool,
    output: PathBuf,
    plot: Vec<PathBuf>,
) -> Result<()> {
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(setting("t_end", t_end, "must be a positive, finite number of seconds"));
    }
    let model = case.model()?;
    // The costliest run of the ladder is its reference, RK4 at 1/64 ms kept in memory.
    let reference = workprecision::reference();
    reference
        .guard(&model, t_end, true, jounce_case::Allow { large: allow_large, unstable: false })
        .map_err(|e| crate::BadInput(e.to_string()))?;
    let points = workprecision::run(&model, t_end)
        .context("the work-precision reference (RK4 at 1/64 ms) failed: the model is too stiff for it")?;
    let table = workprecision::csv(&points);
    io::stdout().lock().write_all(table.as_bytes())?;
    output::write_output(&output, |w| Ok(w.write_all(table.as_bytes())?))?;
    let title = format!("work-precision, {} ({}), {t_end} s", case.case_name(), case.layout());
    let diagram = workprecision::diagram(&points, &title);
    for path in &plot {
        let bytes = match path.extension().and_then(|e| e.to_str()) {
            Some("png") => diagram.png()?,
            _ => diagram.svg()?.into_bytes(),
        };
        output::write_output(path, |w| Ok(w.write_all(&bytes)?))?;
    }
    Ok(())
}
