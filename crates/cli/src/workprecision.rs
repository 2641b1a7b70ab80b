//! `jounce bench work-precision`: for each solver a ladder of tolerances (or steps),
//! the error against a tight reference, the wall time (median of 3 runs) and the RHS
//! evaluations; CSV and a log–log diagram (error against time), SVG or PNG.

use std::fmt::Write as _;
use std::time::Duration;

use jounce_case::{Allow, SolverKind, SolverSettings};
use jounce_mbd::Model;
use jounce_solvers::{Method, SolverError, Trace};

/// One point of the diagram.
#[derive(Clone, Debug)]
pub struct Point {
    /// Solver name.
    pub solver: &'static str,
    /// `rtol 1e-6` or `dt 1e-3`.
    pub setting: String,
    /// Largest position error against the reference on a 10 ms grid [m or rad]; NaN if the run failed.
    pub error: f64,
    /// Median wall time of 3 runs \[s\].
    pub wall: f64,
    /// RHS evaluations.
    pub rhs: u64,
    /// Why the run has no error and time (empty when it ran).
    pub failure: String,
}

/// The grid every run of the ladder is compared on \[s\].
pub const GRID: f64 = 1e-2;
/// The reference's step: RK4 at 1/64 ms \[s\].
pub const REFERENCE_DT: f64 = 1e-3 / 64.0;

fn positions(model: &Model, tr: &Trace) -> Vec<Vec<f64>> {
    tr.states.iter().map(|s| s[..model.ndof()].to_vec()).collect()
}

/// A rung of a ladder: the case's solver with these settings, guarded as any run is (an
/// RK4 step beyond its stability bound has no point, and says so), run three times.
fn timed(model: &Model, settings: &SolverSettings, t_end: f64) -> Result<(Trace, Duration), String> {
    settings.guard(model, t_end, true, Allow::default()).map_err(|e| e.to_string())?;
    let mut times = vec![];
    let mut last = None;
    for _ in 0..3 {
        let mut s = settings.build(t_end).map_err(|e| e.to_string())?;
        let start = std::time::Instant::now();
        let tr = s.record(model, t_end, |_| {}).map_err(|e| e.to_string())?;
        times.push(start.elapsed());
        last = Some(tr);
    }
    times.sort();
    Ok((last.expect("three runs"), times[1]))
}

/// The ladders' reference: RK4 at 1/64 ms (stable even for the stiff preset, whose limit
/// is 0.145 ms), reported on the same 10 ms grid as every run.
pub fn reference() -> SolverSettings {
    SolverSettings { kind: SolverKind::Rk4, dt: REFERENCE_DT, every: 640, ..SolverSettings::default() }
}

/// Runs the ladders on `model` over `[0, t_end]`, each rung a case's solver.
pub fn run(model: &Model, t_end: f64) -> Result<Vec<Point>, SolverError> {
    // A model too stiff for the reference gets the solver's error, not an empty diagram.
    let reference = reference().build(t_end).map_err(setting_error)?.record(model, t_end, |_| {})?;
    let ref_pos = positions(model, &reference);
    let err = |tr: &Trace| -> f64 {
        let p = positions(model, tr);
        p.iter().zip(&ref_pos).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max)
    };
    let mut out = vec![];
    let mut push = |solver: &'static str, setting: String, r: Result<(Trace, Duration), String>| {
        let (error, wall, rhs, failure) = match r {
            Ok((tr, t)) => (err(&tr), t.as_secs_f64(), tr.stats.rhs_evals, String::new()),
            Err(why) => {
                // Said where it happens, not only as NaN in a table.
                crate::warn(&format!("{solver} {setting}: no point ({why})"));
                (f64::NAN, f64::NAN, 0, why)
            }
        };
        out.push(Point { solver, setting, error, wall, rhs, failure });
    };
    for dt in [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4] {
        let every = (GRID / dt).round() as usize;
        for kind in [SolverKind::Rk4, SolverKind::Trapezoid] {
            let settings = SolverSettings { kind, dt, every, ..SolverSettings::default() };
            push(kind.name(), format!("dt {dt:e}"), timed(model, &settings, t_end));
        }
    }
    for method in Method::ALL {
        for k in 3..=10 {
            let rtol = 10f64.powi(-k);
            let settings = SolverSettings {
                kind: SolverKind::Adaptive(method),
                dt: GRID,
                rtol: Some(rtol),
                ..SolverSettings::default()
            };
            push(method.name(), format!("rtol {rtol:e}"), timed(model, &settings, t_end));
        }
    }
    Ok(out)
}

fn setting_error(e: jounce_case::CaseError) -> SolverError {
    match e {
        jounce_case::CaseError::Setting(s) => s,
        other => SolverError::Failed { t: 0.0, state: vec![], message: other.to_string() },
    }
}

/// The points as CSV.
pub fn csv(points: &[Point]) -> String {
    let mut s = String::from("solver,setting,error,wall_time_s,rhs_evals,failure\n");
    for p in points {
        let why = p.failure.replace('"', "'");
        let why = if why.is_empty() { why } else { format!("\"{}\"", why.chars().take(200).collect::<String>()) };
        let _ = writeln!(s, "{},{},{:e},{:e},{},{why}", p.solver, p.setting, p.error, p.wall, p.rhs);
    }
    s
}

/// The log–log work-precision diagram: error (x) against wall time (y), one line per
/// solver (failed runs left out).
pub fn diagram(points: &[Point], title: &str) -> jounce_figures::LogLog {
    let mut lines: Vec<(String, Vec<(f64, f64)>)> = vec![];
    for p in points {
        let i = lines.iter().position(|(n, _)| n == p.solver).unwrap_or_else(|| {
            lines.push((p.solver.to_string(), vec![]));
            lines.len() - 1
        });
        if p.error.is_finite() && p.error > 0.0 && p.wall > 0.0 {
            lines[i].1.push((p.error, p.wall));
        }
    }
    jounce_figures::LogLog {
        title: title.to_string(),
        x_label: "max position error against the reference [m, rad]".into(),
        y_label: "wall time, median of 3 [s]".into(),
        lines,
    }
}
