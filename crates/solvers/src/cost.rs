//! One estimate of what a run costs, and one guard over it, called by every entry point
//! before a run starts: the CLI's commands (`jounce simulate`, `ride`, `plot`, …), a
//! study for each design and in total, and Python through the study crate. A run that
//! cannot finish, or cannot fit, is refused with the estimate in the message instead of
//! running for hours or allocating until the machine stops; `--allow-large`
//! (`allow_large`) runs it anyway.
//!
//! What is estimated, from the model and the plan alone (nothing is allocated):
//! - **steps**: `t_end / dt` for a fixed-step solver (an adaptive one's are unknown
//!   before it runs; its output rows bound its work from below);
//! - **rows**: output rows, `t_end / dt_out + 1`;
//! - **stops**: the times the solver must stop at — each controller's samples
//!   (`t_end / period + 1` apiece) and the model's breakpoints. Each is a restart for an
//!   adaptive solver and an entry of a list made before the run: a 1 GHz controller
//!   over 16 s is 1.6e10 stops, 128 GB of times;
//! - **trace bytes**: a kept trace's memory, rows × (time, channels and states) × 8.

use jounce_mbd::Model;

/// Fixed steps above which a run needs `allow_large` (~minutes of CPU for the full car
/// at ~1 µs a step).
pub const MAX_STEPS: f64 = 1e8;
/// Output rows above which a run needs `allow_large`.
pub const MAX_ROWS: f64 = 1e7;
/// Solver stops (controller samples, breakpoints) above which a run needs `allow_large`:
/// 1e7 is a 1 kHz controller for 2.8 hours of simulated time, 80 MB of stop times.
pub const MAX_STOPS: f64 = 1e7;
/// Memory of one kept trace \[bytes\] above which a run needs `allow_large` (2 GiB).
pub const MAX_TRACE_BYTES: f64 = 2.0 * (1u64 << 30) as f64;

/// How a run will step and record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plan {
    /// Fixed step \[s\], or `None` for an adaptive solver.
    pub fixed_dt: Option<f64>,
    /// Output grid spacing \[s\].
    pub dt_out: f64,
    /// End time \[s\].
    pub t_end: f64,
    /// Whether every row is kept in memory (metrics, figures) rather than streamed.
    pub keep_trace: bool,
}

/// A run's cost, estimated before it runs (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunCost {
    /// Fixed steps, `None` for an adaptive solver.
    pub steps: Option<f64>,
    /// Output rows.
    pub rows: f64,
    /// Solver stops: controller samples and breakpoints.
    pub stops: f64,
    /// Bytes of one trace row (time, channels, states; 8 each).
    pub row_bytes: f64,
    /// Whether the trace is kept.
    pub keep_trace: bool,
}

/// A run refused by [`RunCost::check`]: the estimate, and what limits it broke.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the run would take {estimate}, beyond the limits without --allow-large ({limits}): raise dt or --every, shorten t_end, lower a controller's sample_hz, or pass --allow-large")]
pub struct CostError {
    /// The estimate, in words.
    pub estimate: String,
    /// The limits broken.
    pub limits: String,
}

impl RunCost {
    /// The cost of running `model` as `plan` says.
    pub fn of(model: &Model, plan: &Plan) -> Self {
        let t_end = plan.t_end.max(0.0);
        let stops = model.sample_periods().iter().map(|p| (t_end / p).ceil() + 1.0).sum::<f64>()
            + model.breakpoint_times().iter().filter(|&&b| b > 0.0 && b < t_end).count() as f64;
        RunCost {
            steps: plan.fixed_dt.map(|dt| t_end / dt),
            rows: (t_end / plan.dt_out).ceil() + 1.0,
            stops,
            row_bytes: 8.0 * (1 + model.channels().len() + model.nstates()) as f64,
            keep_trace: plan.keep_trace,
        }
    }

    /// The kept trace's memory \[bytes\] (0 for a streamed run).
    pub fn trace_bytes(&self) -> f64 {
        if self.keep_trace {
            self.rows * self.row_bytes
        } else {
            0.0
        }
    }

    /// The estimate in words: `1.000e9 steps, 1.000e6 rows, 3 stops, ~8.0 GB of trace`.
    pub fn describe(&self) -> String {
        let mut parts = vec![];
        if let Some(s) = self.steps {
            parts.push(format!("{s:.3e} steps"));
        }
        parts.push(format!("{:.3e} rows", self.rows));
        if self.stops > 0.0 {
            parts.push(format!("{:.3e} stops for controller samples and breakpoints", self.stops));
        }
        if self.keep_trace {
            parts.push(format!("~{:.2} GB of trace", self.trace_bytes() / 1e9));
        }
        parts.join(", ")
    }

    /// Refuses a cost beyond [`MAX_STEPS`], [`MAX_ROWS`], [`MAX_STOPS`] or
    /// [`MAX_TRACE_BYTES`], unless `allow_large`.
    pub fn check(&self, allow_large: bool) -> Result<(), CostError> {
        let broken: Vec<String> = [
            (self.steps.is_some_and(|s| s > MAX_STEPS), format!("{MAX_STEPS:e} steps")),
            (self.rows > MAX_ROWS, format!("{MAX_ROWS:e} rows")),
            (self.stops > MAX_STOPS, format!("{MAX_STOPS:e} stops")),
            (self.trace_bytes() > MAX_TRACE_BYTES, format!("{:.2} GB of trace", MAX_TRACE_BYTES / 1e9)),
        ]
        .into_iter()
        .filter_map(|(over, limit)| over.then_some(limit))
        .collect();
        if broken.is_empty() || allow_large {
            return Ok(());
        }
        Err(CostError { estimate: self.describe(), limits: broken.join(", ") })
    }
}
