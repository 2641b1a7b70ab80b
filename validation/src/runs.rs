//! The runs the checks share, and why the validation could not run. Depends on no
//! other module of this crate (the crate root and every check module use it).

use jounce_solvers::{Rk4, SolverError, Trace};
use jounce_vehicles::ConfigError;

/// Why the validation could not run (a check that runs and fails is a result, not this).
#[derive(Debug, thiserror::Error)]
pub enum ValidationError {
    /// The vehicle (or a variant the checks derive from it) is not a valid config.
    /// (Not `transparent`: the config error stays in the source chain, where the CLI
    /// looks for it to choose exit code 2.)
    #[error("{0}")]
    Config(#[from] ConfigError),
    /// A run a check needs failed.
    #[error("{what} failed: {source}")]
    Run {
        /// Which run.
        what: &'static str,
        /// The solver's error.
        #[source]
        source: SolverError,
    },
    /// A check group a test made fail to run ([`crate::validate_with`]).
    #[error("made to fail to run by a test (check group `{id}`)")]
    Broken {
        /// The group's id.
        id: String,
    },
    /// RK4 blows up at every step down to `dt`.
    #[error(
        "RK4 is unstable down to {dt:e} s: the model blows up on its own, or is too stiff for the RK4-based checks"
    )]
    Unstable {
        /// The smallest step tried \[s\].
        dt: f64,
    },
}

/// Tags a solver error with the run it came from.
pub(crate) fn run_failed(what: &'static str) -> impl FnOnce(SolverError) -> ValidationError {
    move |source| ValidationError::Run { what, source }
}

/// The run every trace-based check reads: RK4 at 1 ms over 0–5 s (the paper's
/// setting), or at the largest step 1/2ⁿ ms that is stable for a stiff model.
pub fn reference_trace(model: &jounce_mbd::Model) -> Result<Trace, ValidationError> {
    Ok(stable_rk4(model, 1e-3, 5.0)?.0)
}

/// RK4 from static equilibrium to `t_end` at `dt0`, halving the step (up to 10 times)
/// while the run blows up; returns the trace (output every `dt0`) and the step used.
pub fn stable_rk4(model: &jounce_mbd::Model, dt0: f64, t_end: f64) -> Result<(Trace, f64), ValidationError> {
    largest_stable(dt0, |dt, k| Trace::record(model, &mut Rk4::new(dt).with_every(1 << k), t_end))
}

/// Runs `run(dt0 / 2ᵏ, k)` for k = 0, 1, … 10 until it succeeds (a fixed-step run of a
/// stiff model fails by blowing up); returns its result and the step used, or
/// [`ValidationError::Unstable`] if no step down to dt0/1024 works.
pub fn largest_stable<T, E>(
    dt0: f64,
    mut run: impl FnMut(f64, u32) -> Result<T, E>,
) -> Result<(T, f64), ValidationError> {
    let mut dt = dt0;
    for k in 0..=10 {
        if let Ok(r) = run(dt, k) {
            return Ok((r, dt));
        }
        if k < 10 {
            dt *= 0.5;
        }
    }
    Err(ValidationError::Unstable { dt })
}
