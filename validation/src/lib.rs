//! # jounce-validation — the checks that make jounce a verification workbench
//!
//! Each check tests one claim about a model and returns [`CheckResult`]s: an id,
//! the claim in one sentence, the measured figure, the reference figure, the
//! tolerance with its reason, and the verdict. [`validate`] runs all of them for a
//! vehicle and layout; the test suite and `jounce validate` share it. Every check
//! function takes its inputs explicitly (model, trace, spec), so the tests can hand
//! it a deliberately perturbed model — a flipped sign, damping ×1.1, a missing
//! term — that it must fail (`validation/tests/negative_controls.rs`).
//!
//! See `docs/validation.md` for each check and its tolerance.

pub mod checks;
pub mod linear;
pub mod paper;
mod report;
pub mod snapshot;

pub use report::{CheckResult, Comparison, Report};

use jounce_solvers::{Rk4, SolverError, Trace};
use jounce_vehicles::{ConfigError, Layout, VehicleSpec};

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
    /// RK4 blows up at every step down to `dt`.
    #[error(
        "RK4 is unstable down to {dt:e} s: the model blows up on its own, or is too stiff for the RK4-based checks"
    )]
    Unstable {
        /// The smallest step tried [s].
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

/// Runs every check for `spec` built as `layout`.
pub fn validate(spec: &VehicleSpec, layout: Layout, case: &str) -> Result<Report, ValidationError> {
    let model = jounce_vehicles::build(spec, layout)?;
    let trace = reference_trace(&model)?;
    let mut results = vec![];
    results.push(checks::force_balance(&model, &trace));
    results.extend(checks::damping_law(&model, &trace));
    // The equivalences, the paper's exhibit and the modes' closed forms are about the
    // paper's car: a left–right symmetric car without payload (the bicycle and the
    // quarter cars it reduces to). An asymmetric full car is checked by what holds for
    // any car: force balance, damping law, energy, convergence, and statics against
    // closed-form corner loads at its design position.
    let papers_car = spec.left_right_symmetric() && spec.payload.is_empty();
    if papers_car {
        results.extend(checks::equivalence(spec, layout)?);
    }
    results.push(checks::energy_conservation(spec, layout)?);
    results.push(checks::energy_balance(&model, 5.0)?);
    if papers_car {
        results.extend(paper::exhibit(spec)?);
        results.extend(linear::modes_check(spec, layout)?);
        results.extend(linear::frf_check(spec, layout)?);
    }
    results.extend(checks::convergence(spec, layout)?);
    results.extend(checks::statics(spec, layout, &model));
    Ok(Report { case: case.to_string(), layout: layout.to_string(), results })
}
