//! The `simulate` command(s).

use std::io::{self, BufWriter, Write};
use std::path::PathBuf;

use anyhow::Result;
use jounce_case::Record;
use jounce_solvers::SolverStats;

use crate::args::*;
use crate::{output, BadInput};

/// `jounce simulate`: a run's recorded channels as CSV, to stdout or a file.
pub(crate) fn simulate(args: RunArgs, output: Option<PathBuf>, record: Option<Record>) -> Result<()> {
    // The case is checked (its settings, its channels) before any output file is created.
    let case = args.case(record, None)?;
    let model = RunArgs::model(&case)?;
    let cols = case.columns(&model).map_err(cli_error)?;
    if cols.is_empty() && output.is_some() {
        return Err(
            BadInput("--record none writes no rows: drop -o (--stats prints the run's statistics)".into()).into()
        );
    }
    let mut run = args.start(&case, &model, output.as_deref(), false, cols.len())?;
    let t_end = case.t_end;
    let stats = match output {
        None => {
            let stdout = io::stdout();
            let mut w = BufWriter::new(stdout.lock());
            let stats = crate::solver::write_csv(&model, &mut run, t_end, &cols, &mut w)?;
            w.flush()?;
            stats
        }
        Some(path) => {
            let mut stats = SolverStats::default();
            output::write_output(&path, |w| {
                stats = crate::solver::write_csv(&model, &mut run, t_end, &cols, w)?;
                Ok(())
            })?;
            stats
        }
    };
    if args.solver.stats {
        crate::output::note(&crate::solver::stats_json(&run, &stats).to_string());
    }
    Ok(())
}
