//! The checks of the linearisation about static equilibrium: modes against closed forms
//! (check 6) and the frequency response against a time run (check 7). The
//! linearisation itself is `jounce-linear`'s.

use std::f64::consts::PI;

use faer::c64;
use jounce_linear::{eigenvalues, modes, state_response, state_response_with_delays};
use jounce_mbd::Model;
use jounce_solvers::{Rk4, Trace};
use jounce_vehicles::spec::{KinematicsSpec, ProfileSpec};
use jounce_vehicles::{build, Axle, ConfigError, Layout, VehicleSpec};

use crate::runs::ValidationError;

use crate::report::CheckResult;

/// Undamped quarter-car natural frequencies \[Hz\] (closed form): the roots of
/// `m_s·m_u·ω⁴ − (k·m_u + (k + k_t)·m_s)·ω² + k·k_t = 0`.
pub fn quarter_car_frequencies(m_s: f64, m_u: f64, k: f64, kt: f64) -> [f64; 2] {
    let a = m_s * m_u;
    let b = k * m_u + (k + kt) * m_s;
    let c = k * kt;
    let d = (b * b - 4.0 * a * c).sqrt();
    [((b - d) / (2.0 * a)).sqrt() / (2.0 * PI), ((b + d) / (2.0 * a)).sqrt() / (2.0 * PI)]
}

/// A linear, undamped variant of the spec: small-angle kinematics, no dampers or
/// tire damping, no bump stops or bars, a flat road.
fn undamped_linear(spec: &VehicleSpec) -> VehicleSpec {
    let mut s = crate::variants::conservative(spec);
    s.body.kinematics = KinematicsSpec::SmallAngle;
    for c in [&mut s.front, &mut s.rear] {
        c.antiroll = None;
        c.top_mount = None;
    }
    s
}

fn linear_k(spring: &jounce_vehicles::spec::SpringSpec) -> Option<f64> {
    match spring {
        jounce_vehicles::spec::SpringSpec::Linear { stiffness } => Some(*stiffness),
        _ => None,
    }
}

/// Largest relative difference between each expected frequency and the nearest
/// computed undamped mode.
pub fn frequency_error(model: &Model, expected: &[f64]) -> f64 {
    let f: Vec<f64> = modes(model).iter().map(|m| m.frequency_hz).collect();
    expected.iter().map(|e| f.iter().map(|x| (x - e).abs() / e).fold(f64::INFINITY, f64::min)).fold(0.0, f64::max)
}

/// The closed-form frequencies of the two quarter cars of `spec` (one corner each).
pub fn quarter_frequencies(spec: &VehicleSpec, stiffness_factor: f64) -> Result<Vec<f64>, ConfigError> {
    let (a, b) = spec.body.geometry()?;
    let wb = a + b;
    let mut f = vec![];
    for (axle, share) in [(&spec.front, b / wb), (&spec.rear, a / wb)] {
        let Some(k) = linear_k(&axle.spring) else { return Ok(vec![]) };
        f.extend(quarter_car_frequencies(
            0.5 * spec.body.mass * share,
            axle.unsprung_mass,
            stiffness_factor * k,
            axle.tire.stiffness,
        ));
    }
    Ok(f)
}

/// Check 6 — modes against closed forms: the quarter car's two frequencies; the
/// bicycle with dynamic index 1 has the two quarter cars' four; the symmetric full
/// car contains every mode of the equivalent bicycle.
pub fn modes_check(spec: &VehicleSpec, layout: Layout) -> Result<Vec<CheckResult>, ConfigError> {
    let base = undamped_linear(spec);
    let (a, b) = base.body.geometry()?;
    let (measured, claim) = match layout {
        Layout::Quarter(_) | Layout::Bicycle if quarter_frequencies(&base, 1.0)?.is_empty() => {
            // No closed form without linear springs.
            return Ok(vec![]);
        }
        Layout::Quarter(axle) => {
            let m = build(&base, Layout::Quarter(axle))?;
            let all = quarter_frequencies(&base, 1.0)?;
            let exp = if axle == Axle::Front { &all[..2.min(all.len())] } else { &all[2.min(all.len())..] };
            (
                frequency_error(&m, exp),
                "the quarter car's natural frequencies equal the closed form of its 2-DOF system",
            )
        }
        Layout::Bicycle => {
            let mut s = base.clone();
            s.body.i_yy = s.body.mass * a * b;
            let m = build(&s, Layout::Bicycle)?;
            (
                frequency_error(&m, &quarter_frequencies(&s, 1.0)?),
                "with I_yy = M·a·b the bicycle's four natural frequencies are those of the two quarter cars",
            )
        }
        Layout::Full => {
            let bike = build(&base, Layout::Bicycle)?;
            let full = build(&base, Layout::Full)?;
            let f: Vec<f64> = modes(&bike).iter().map(|m| m.frequency_hz).collect();
            (frequency_error(&full, &f), "the symmetric full car has every natural frequency of the equivalent bicycle")
        }
    };
    if measured.is_nan() {
        return Ok(vec![]);
    }
    Ok(vec![CheckResult::at_most(
        "modes/closed-form",
        claim,
        measured,
        1e-8,
        "a dense eigen-solver on a well-conditioned 4–14 state matrix is accurate to ~1e-13 relative; springs ×1.1 shift frequencies by ~5 %",
        "rel",
    )])
}

/// A linear variant with damping, for the frequency response: small-angle
/// kinematics, linear dampers, no bump stops, a sine road of 5 mm.
pub fn frf_spec(spec: &VehicleSpec, f: f64) -> VehicleSpec {
    let mut s = spec.linear_variant();
    s.road.left = ProfileSpec::Sine { amplitude: 0.005, frequency: Some(f), wavelength: None, start: -1000.0 };
    s.road.right = None;
    s
}

/// Check 7 — the steady-state harmonic response of a long run (its last two periods,
/// projected on sin and cos) equals the complex solve, in amplitude and phase, for
/// body heave and every wheel, the rear wheels' delay included.
pub fn frf_check(spec: &VehicleSpec, layout: Layout) -> Result<Vec<CheckResult>, ValidationError> {
    // The frequency response is a property of linear laws: with a table spring the
    // time-domain run is nonlinear and the comparison would be meaningless.
    if linear_k(&spec.front.spring).is_none() || linear_k(&spec.rear.spring).is_none() {
        return Ok(vec![]);
    }
    let worst = frf_residual(spec, layout, false)?;
    Ok(vec![CheckResult::at_most(
        "frf/time-domain",
        "the tail of a long sine run equals the complex frequency response (amplitude and phase, rear delay included)",
        worst,
        1e-6,
        "measured 3e-11. RK4 at 0.25 ms (error ~1e-10); the run lasts until every transient has decayed to e^-25 (at least 20 periods); the projection sums exactly two periods of samples (discrete orthogonality), leaving the O(dt) endpoint weighting, ~1e-5",
        "rel",
    )])
}

/// Largest relative difference (per excited coordinate) between the complex solve and
/// the steady-state tail of a time-domain run; `ignore_delays` drops the contacts'
/// delays from the solve (a negative control).
pub fn frf_residual(spec: &VehicleSpec, layout: Layout, ignore_delays: bool) -> Result<f64, ValidationError> {
    // [Hz] between the body modes and the wheel hop; its period, 0.625 s, is a whole
    // number of 0.25 ms steps, so the projection below sums over whole periods.
    let f = 1.6;
    let s = frf_spec(spec, f);
    let model = build(&s, layout)?;
    let x = if ignore_delays {
        state_response_with_delays(&model, f, &vec![0.0; model.ncontacts()])
    } else {
        state_response(&model, f)
    };
    let period = 1.0 / f;
    // Long enough for every transient to decay to e^-25 (~1e-11) of its start: the
    // slowest mode's decay rate σ = −max Re λ sets it, and 20 periods are the least
    // (a soft tire's slow, lightly damped body modes need more; capped at 400 periods).
    let sigma = eigenvalues(&model).iter().map(|l| -l.0).filter(|s| *s > 0.0).fold(f64::INFINITY, f64::min);
    let periods = if sigma.is_finite() { (25.0 / (sigma * period)).ceil().clamp(20.0, 400.0) } else { 20.0 };
    let t_end = periods * period;
    // RK4 at 0.25 ms, or at the largest stable 0.25/2ⁿ ms with rows still every 0.25 ms.
    let (tr, _) = crate::runs::largest_stable(1e-3 / 4.0, |dt, k| {
        Trace::record(&model, &mut Rk4::new(dt).with_every(1 << k), t_end)
    })?;
    // Road at the front station: 0.005·sin(2π·f·(t − t₀)) with the sine's phase at t:
    // station x = v·t − (−1000 m) ⇒ phase offset 2π·f·1000/v.
    let v = s.speed();
    let phase0 = 2.0 * PI * f * 1000.0 / v;
    let w = 2.0 * PI * f;
    let mut worst = 0.0f64;
    let n = model.ndof();
    // Coordinates the road does not excite (the symmetric full car's roll) are left out:
    // their response is round-off and has no phase to compare.
    let biggest = x[..n].iter().map(|v| v.norm()).fold(0.0, f64::max);
    for i in (0..n).filter(|&i| x[i].norm() > 1e-6 * biggest) {
        // Projection over the last two periods: X ≈ (2/T)∫ x·e^{-i(ωt+φ0)} dt · (i) for sin input.
        let (mut re, mut im, mut cnt) = (0.0, 0.0, 0usize);
        let q_s = model.q_static()[i];
        for (row, st) in tr.rows.iter().zip(&tr.states) {
            let t = row[0];
            if t < t_end - 2.0 * period - 1e-12 || t >= t_end - 1e-12 {
                continue;
            }
            let th = w * t + phase0;
            re += (st[i] - q_s) * th.sin();
            im += (st[i] - q_s) * th.cos();
            cnt += 1;
        }
        // x(t) = A·|X|·sin(θ + arg X) ⇒ mean(x·sin θ) = A|X|cos(arg)/2, mean(x·cos θ) = A|X|sin(arg)/2.
        let amp = 0.005;
        let sim = c64::new(2.0 * re / cnt as f64 / amp, 2.0 * im / cnt as f64 / amp);
        let d = (sim - x[i]).norm() / x[i].norm().max(1e-12);
        worst = worst.max(d);
    }
    Ok(worst)
}
