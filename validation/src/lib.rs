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
mod runs;
pub mod snapshot;
mod variants;

pub use report::{CheckResult, Comparison, Report};
pub use runs::{largest_stable, reference_trace, stable_rk4, ValidationError};

use jounce_vehicles::{Layout, VehicleSpec};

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
    // A load case is a load on that car: the equivalences hold for it as for any
    // symmetric car, but the paper's equations and the closed-form modes are of the car
    // at its design position (a load pitches it).
    let symmetric = spec.left_right_symmetric() && spec.payload.is_empty();
    let papers_car = symmetric && spec.selected_load_case()?.is_none();
    if symmetric {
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
