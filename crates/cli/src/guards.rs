//! What the CLI checks before a run starts beyond the case's own guards
//! (`jounce_case::SolverSettings::guard`: the time's resolution, the one cost guard of
//! `jounce_solvers::cost`, the road's length, RK4's stability bound — the same in every
//! front end): the **output size** of a CSV on disk. An estimate of its bytes (rows ×
//! channels × [`BYTES_PER_VALUE`]) above [`MAX_BYTES`] needs `--allow-large`; one above
//! the free space of the output's file system is refused whatever the flag.

use anyhow::Result;
use jounce_mbd::Model;
use jounce_solvers::cost::{Plan as CostPlan, RunCost};

use crate::BadInput;

/// Output bytes above which a run needs `--allow-large` [B] (2 GiB).
pub(crate) const MAX_BYTES: f64 = 2.0 * 1024.0 * 1024.0 * 1024.0;
/// Bytes a CSV value takes at most, with its separator (`-1.2345678901234567e-123,`).
pub(crate) const BYTES_PER_VALUE: f64 = 25.0;

/// How a run will step and write.
pub(crate) struct Plan {
    /// Fixed step \[s\], or `None` for an adaptive run.
    pub fixed_dt: Option<f64>,
    /// Output grid spacing \[s\].
    pub dt_out: f64,
    pub t_end: f64,
    /// Where the CSV goes (`None`: stdout or memory).
    pub output: Option<std::path::PathBuf>,
    /// Whether the rows are kept in memory (figures, report) rather than streamed.
    pub in_memory: bool,
    pub allow_large: bool,
    /// Columns of each row written.
    pub columns: usize,
}

/// Checks the size of a run's output (see the module docs; the case has checked its
/// cost, whose estimate the message repeats).
pub(crate) fn check_size(model: &Model, plan: &Plan) -> Result<()> {
    let cost = RunCost::of(
        model,
        &CostPlan { fixed_dt: plan.fixed_dt, dt_out: plan.dt_out, t_end: plan.t_end, keep_trace: plan.in_memory },
    );
    let rows = cost.rows;
    let bytes = rows * plan.columns as f64 * BYTES_PER_VALUE;
    let estimate = format!("{}, ~{} of CSV", cost.describe(), human(bytes));
    if let Some(path) = &plan.output {
        let dir = crate::output::directory_of(path);
        if !crate::output::is_special(path) {
            if let Ok(free) = fs4::available_space(dir) {
                if bytes > free as f64 {
                    return Err(BadInput(format!(
                        "the run would write {estimate}, more than the {} free in {}",
                        human(free as f64),
                        dir.display()
                    ))
                    .into());
                }
            }
        }
    }
    if !plan.allow_large && !plan.in_memory && bytes > MAX_BYTES {
        return Err(BadInput(format!(
            "the run would write {estimate}, more than {} without --allow-large: raise dt or --every, shorten \
             --t-end, or pass --allow-large",
            human(MAX_BYTES)
        ))
        .into());
    }
    Ok(())
}

fn human(bytes: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut v = bytes;
    let mut i = 0;
    while v >= 1000.0 && i + 1 < units.len() {
        v /= 1000.0;
        i += 1;
    }
    format!("{v:.1} {}", units[i])
}
