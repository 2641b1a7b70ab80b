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

use jounce_solvers::{Rk4, Trace};
use jounce_vehicles::{ConfigError, Layout, VehicleSpec};

/// The run every trace-based check reads: RK4 at 1 ms over 0–5 s (the paper's
/// setting), or at the largest step 1/2ⁿ ms that is stable for a stiff model.
pub fn reference_trace(model: &jounce_mbd::Model) -> Trace {
    stable_rk4(model, 1e-3, 5.0).0
}

/// RK4 from static equilibrium to `t_end` at `dt0`, halving the step (up to 10 times)
/// while the run blows up; returns the trace (output every `dt0`) and the step used.
pub fn stable_rk4(model: &jounce_mbd::Model, dt0: f64, t_end: f64) -> (Trace, f64) {
    largest_stable(dt0, |dt, k| Trace::record(model, &mut Rk4::new(dt).with_every(1 << k), t_end))
}

/// Runs `run(dt0 / 2ᵏ, k)` for k = 0, 1, … 10 until it succeeds (a fixed-step run of a
/// stiff model fails by blowing up); returns its result and the step used. Panics if
/// no step down to dt0/1024 works: then the model blows up on its own.
pub fn largest_stable<T, E>(dt0: f64, mut run: impl FnMut(f64, u32) -> Result<T, E>) -> (T, f64) {
    let mut dt = dt0;
    for k in 0..=10 {
        if let Ok(r) = run(dt, k) {
            return (r, dt);
        }
        dt *= 0.5;
    }
    panic!("RK4 is unstable down to {dt} s: the model blows up on its own")
}

/// Runs every check for `spec` built as `layout`.
pub fn validate(spec: &VehicleSpec, layout: Layout, case: &str) -> Result<Report, ConfigError> {
    let model = jounce_vehicles::build(spec, layout)?;
    let trace = reference_trace(&model);
    let mut results = vec![];
    results.push(checks::force_balance(&model, &trace));
    results.extend(checks::damping_law(&model, &trace));
    results.extend(checks::equivalence(spec, layout)?);
    results.push(checks::energy_conservation(spec, layout)?);
    results.push(checks::energy_balance(&model, 5.0));
    results.extend(paper::exhibit(spec)?);
    results.extend(linear::modes_check(spec, layout)?);
    results.extend(linear::frf_check(spec, layout)?);
    results.extend(checks::convergence(spec, layout)?);
    results.extend(checks::statics(spec, layout, &model));
    Ok(Report { case: case.to_string(), layout: format!("{layout:?}"), results })
}
