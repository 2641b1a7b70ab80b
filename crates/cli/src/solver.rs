//! One type for "a configured solver of any kind", and the runs the commands make with
//! it: record a trace, stream CSV, report statistics.

use std::io::{self, Write};

use anyhow::{Context, Result};
use jounce_mbd::Model;
use jounce_solvers::{simulate, Adaptive, Rk4, Solver, SolverError, SolverStats, Trace, Trapezoid};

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

/// A configured solver of any kind.
pub(crate) enum AnySolver {
    Rk4(Rk4),
    Trapezoid(Trapezoid),
    Adaptive(Adaptive),
}

pub(crate) fn setting(what: &'static str, value: impl ToString, reason: &str) -> anyhow::Error {
    SolverError::Settings { what, value: value.to_string(), reason: reason.into() }.into()
}

/// Something a command does with the configured solver, whatever its kind: the one
/// place the solver kinds are told apart is [`AnySolver::with`].
pub(crate) trait WithSolver {
    type Out;
    fn apply<S: Solver>(self, solver: &mut S) -> Self::Out;
}

struct Check(f64);
impl WithSolver for Check {
    type Out = Result<(), SolverError>;
    fn apply<S: Solver>(self, s: &mut S) -> Self::Out {
        s.check_settings(0, 0.0, self.0)
    }
}

struct Name;
impl WithSolver for Name {
    type Out = &'static str;
    fn apply<S: Solver>(self, s: &mut S) -> Self::Out {
        s.name()
    }
}

struct Record<'a, F: FnMut(f64)>(&'a Model, f64, F);
impl<F: FnMut(f64)> WithSolver for Record<'_, F> {
    type Out = Result<Trace, SolverError>;
    fn apply<S: Solver>(self, s: &mut S) -> Self::Out {
        Trace::record_with(self.0, s, self.1, self.2)
    }
}

struct Csv<'a, W: Write + ?Sized>(&'a Model, f64, &'a mut W);
impl<W: Write + ?Sized> WithSolver for Csv<'_, W> {
    type Out = Result<SolverStats>;
    fn apply<S: Solver>(self, s: &mut S) -> Self::Out {
        write_csv(self.0, s, self.1, self.2)
    }
}

impl AnySolver {
    /// Runs `w` on the solver of whichever kind this is.
    pub(crate) fn with<W: WithSolver>(&mut self, w: W) -> W::Out {
        match self {
            AnySolver::Rk4(s) => w.apply(s),
            AnySolver::Trapezoid(s) => w.apply(s),
            AnySolver::Adaptive(s) => w.apply(s),
        }
    }

    /// The solver, if its settings are valid for a run to `t_end` (any state length:
    /// the CLI gives scalar tolerances).
    pub(crate) fn checked(mut self, t_end: f64) -> Result<Self> {
        self.with(Check(t_end))?;
        Ok(self)
    }

    /// Runs `model` and keeps the whole trace (figures, report), showing progress.
    pub(crate) fn record(&mut self, model: &Model, t_end: f64) -> Result<Trace> {
        let pb = progress(t_end);
        let r = self.with(Record(model, t_end, |t: f64| pb.set_position((t * 1e3) as u64)));
        pb.finish_and_clear();
        r.context("simulation failed")
    }

    /// Streams the run's channels as CSV into `w`.
    pub(crate) fn write_csv<W: Write + ?Sized>(&mut self, model: &Model, t_end: f64, w: &mut W) -> Result<SolverStats> {
        self.with(Csv(model, t_end, w))
    }

    /// The statistics (and located events) as one JSON object (serde_json, so that an
    /// element name with a quote in it stays valid JSON).
    pub(crate) fn stats_json(&mut self, st: &SolverStats) -> String {
        let name = self.with(Name);
        let events: Vec<serde_json::Value> = match self {
            AnySolver::Adaptive(s) => {
                s.found.iter().map(|e| serde_json::json!({ "t": e.t, "element": e.name })).collect()
            }
            _ => vec![],
        };
        serde_json::json!({
            "solver": name,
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
}

pub(crate) fn write_csv<S: Solver, W: Write + ?Sized>(
    model: &Model,
    solver: &mut S,
    t_end: f64,
    w: &mut W,
) -> Result<SolverStats> {
    let names: Vec<&str> = model.channels().iter().map(|c| c.name.as_str()).collect();
    writeln!(w, "{}", names.join(","))?;
    let pb = progress(t_end);
    let stats = simulate(model, solver, t_end, |row| {
        pb.set_position((row[0] * 1e3) as u64);
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                w.write_all(b",")?;
            }
            write!(w, "{v:e}")?;
        }
        w.write_all(b"\n")?;
        Ok(())
    })
    .context("simulation failed");
    pb.finish_and_clear();
    stats
}
