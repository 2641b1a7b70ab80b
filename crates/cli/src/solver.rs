//! The CLI's observers of a case's run (`jounce_case::Run`): progress bars, a
//! recorded trace, CSV streamed as rows come, statistics as JSON.

use std::io::{self, Write};

use anyhow::{Context, Result};
use jounce_case::Run;
use jounce_mbd::Model;
use jounce_solvers::{SolverError, SolverStats, Trace};

/// A progress bar over simulated time on stderr, drawn only when stderr is a
/// terminal: piped or redirected output (and CSV on stdout) never sees it.
pub(crate) fn progress(t_end: f64) -> indicatif::ProgressBar {
    progress_bar((t_end * 1e3).ceil() as u64, "{spinner} simulated {pos}/{len} ms [{bar:40}] {elapsed} (eta {eta})")
}

/// A progress bar of `len` steps drawn with `template` on stderr, only when stderr is a
/// terminal (hidden otherwise).
pub(crate) fn progress_bar(len: u64, template: &'static str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::with_draw_target(Some(len), indicatif::ProgressDrawTarget::stderr());
    pb.set_style(indicatif::ProgressStyle::with_template(template).expect("constant template").progress_chars("=> "));
    pb
}

pub(crate) fn setting(what: &'static str, value: impl ToString, reason: &str) -> anyhow::Error {
    SolverError::Settings(jounce_mbd::ParamError::new(what, value.to_string(), reason)).into()
}

/// Runs `model` with `solver` and keeps the whole trace (figures, report), showing progress.
pub(crate) fn record(solver: &mut Run, model: &Model, t_end: f64) -> Result<Trace> {
    let pb = progress(t_end);
    let r = solver.record(model, t_end, |t: f64| pb.set_position((t * 1e3) as u64));
    pb.finish_and_clear();
    r.context("simulation failed")
}

/// The statistics (and located events) of a run of `solver` as one JSON object
/// (serde_json, so that an element name with a quote in it stays valid JSON).
pub(crate) fn stats_json(solver: &Run, st: &SolverStats) -> String {
    let events: Vec<serde_json::Value> =
        solver.events().iter().map(|e| serde_json::json!({ "t": e.t, "element": e.name })).collect();
    serde_json::json!({
        "solver": solver.name(),
        "steps": st.steps,
        "rejected_steps": st.rejected_steps,
        "rhs_evals": st.rhs_evals,
        "jac_evals": st.jac_evals,
        "lu_factorizations": st.lu_factorizations,
        "events": st.events,
        "wall_time_s": st.wall_time.as_secs_f64(),
        "event_list": events,
    })
    .to_string()
}

/// Streams the run's recorded `cols` as CSV into `w` (nothing at all for none): an
/// observer of the case's run.
pub(crate) fn write_csv<W: Write + ?Sized>(
    model: &Model,
    solver: &mut Run,
    t_end: f64,
    cols: &[usize],
    w: &mut W,
) -> Result<SolverStats> {
    if !cols.is_empty() {
        jounce_case::write_csv_header(model, cols, w)?;
    }
    let pb = progress(t_end);
    let stats = solver
        .simulate(model, t_end, |row| {
            pb.set_position((row[0] * 1e3) as u64);
            if !cols.is_empty() {
                jounce_case::write_csv_row(row, cols, &mut *w)?;
            }
            Ok(())
        })
        .context("simulation failed");
    pb.finish_and_clear();
    stats
}
