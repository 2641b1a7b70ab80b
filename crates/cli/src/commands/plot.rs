//! The `plot` command(s).

use std::path::PathBuf;

use anyhow::Result;

use crate::args::*;
use crate::{output, BadInput};

/// `jounce plot`: the paper's figures for a case and solver.
pub(crate) fn plot(
    args: RunArgs,
    fig: Option<i64>,
    all: bool,
    out_dir: PathBuf,
    format: FormatArg,
    data: bool,
) -> Result<()> {
    let case = args.case(None, None)?;
    crate::output::prepare_dir(&out_dir, "--out-dir")?;
    let model = RunArgs::model(&case)?;
    // A figure that does not exist, or not for this model, is refused before the run.
    if let Some(n) = fig {
        jounce_figures::applies(&model, n).map_err(|e| BadInput(e.to_string()))?;
    }
    let mut run = args.start(&case, &model, None, true, model.channels().len())?;
    let trace = crate::solver::record(&mut run, &model, case.t_end)?;
    let numbers: Vec<i64> = match fig {
        Some(n) => vec![n],
        None => jounce_figures::NUMBERS.iter().map(|&n| i64::from(n)).collect(),
    };
    for n in numbers {
        let f = match jounce_figures::figure(&model, &trace, n) {
            Ok(f) => f.with_caption(caption(&args, &case)),
            Err(e @ jounce_figures::FigureError::NotApplicable { .. }) if all => {
                crate::output::note(&format!("skipped: {e}"));
                continue;
            }
            Err(e) => return Err(e.into()),
        };
        let stem = out_dir.join(f.stem());
        if format != FormatArg::Png {
            let svg = jounce_figures::render_svg(&f)?;
            output::write_output(&stem.with_extension("svg"), |w| Ok(w.write_all(svg.as_bytes())?))?;
        }
        if format != FormatArg::Svg {
            let png = jounce_figures::render_png(&f)?;
            output::write_output(&stem.with_extension("png"), |w| Ok(w.write_all(&png)?))?;
        }
        if data {
            output::write_output(&stem.with_extension("csv"), |w| Ok(w.write_all(f.csv().as_bytes())?))?;
        }
        crate::output::note(&format!("wrote {}.*", stem.display()));
    }
    Ok(())
}

/// A figure's caption: the config the case came from, and what it ran.
pub(crate) fn caption(args: &RunArgs, case: &jounce_case::Case) -> String {
    format!("{}: {}", args.case.case_name(), case.describe())
}
