//! A solver and its settings as every front end names them ([`SolverSettings`]), the
//! guards a run passes before it starts, and the configured solver of one run
//! ([`Run`]), whose run methods are compiled here once: their observers are
//! `dyn`, so that no front end instantiates the solvers again.

use crate::CaseError;
use jounce_mbd::Model;
use jounce_solvers::cost::{Plan, RunCost};
use jounce_solvers::{Adaptive, Atol, Backend, Event, Method, Rk4, Solver, SolverError, SolverStats, Trace, Trapezoid};

/// The solvers by the names every front end uses.
pub const SOLVER_NAMES: [&str; 6] = ["rk4", "trapezoid", "tsit45", "bdf", "esdirk34", "trbdf2"];

/// A step below this fraction of the end time is below the time's resolution.
pub const MIN_STEP_FRACTION: f64 = 1e-12;

/// Which solver.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolverKind {
    /// Classical fixed-step RK4, stepping onto road breakpoints.
    Rk4,
    /// The fixed-step implicit trapezoid.
    Trapezoid,
    /// One of diffsol's adaptive methods, output on a grid.
    Adaptive(Method),
}

impl SolverKind {
    /// The solver of a name of [`SOLVER_NAMES`].
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "rk4" => Some(SolverKind::Rk4),
            "trapezoid" => Some(SolverKind::Trapezoid),
            s => Method::ALL.into_iter().find(|m| m.name() == s).map(SolverKind::Adaptive),
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Rk4 => "rk4",
            SolverKind::Trapezoid => "trapezoid",
            SolverKind::Adaptive(m) => m.name(),
        }
    }

    /// Whether it steps on a fixed grid.
    pub fn fixed(self) -> bool {
        !matches!(self, SolverKind::Adaptive(_))
    }
}

/// A solver and its settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    /// The solver.
    pub kind: SolverKind,
    /// Step of the fixed-step solvers; the adaptive ones' output grid is `dt·every` \[s\].
    pub dt: f64,
    /// Output every `every`-th step (grid point).
    pub every: usize,
    /// Relative tolerance of the adaptive solvers (default 1e-6).
    pub rtol: Option<f64>,
    /// Absolute tolerance of the adaptive solvers (default rtol/100) [m, rad, m/s, rad/s].
    pub atol: Option<f64>,
    /// Initial step of the adaptive solvers \[s\] (default: diffsol's estimate).
    pub h0: Option<f64>,
    /// Most steps of an adaptive run (default 1e7).
    pub max_steps: Option<usize>,
    /// Locate state events and restart on them (adaptive solvers only).
    pub events: bool,
    /// Linear algebra of the adaptive implicit solvers (default nalgebra).
    pub backend: Option<Backend>,
}

impl Default for SolverSettings {
    /// RK4 at 1 ms, every step written.
    fn default() -> Self {
        SolverSettings {
            kind: SolverKind::Rk4,
            dt: 1e-3,
            every: 1,
            rtol: None,
            atol: None,
            h0: None,
            max_steps: None,
            events: false,
            backend: None,
        }
    }
}

/// What a front end allows beyond the guards.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Allow {
    /// A run beyond the cost guard's limits.
    pub large: bool,
    /// RK4 beyond its stability bound at static equilibrium (a warning instead).
    pub unstable: bool,
}

fn setting(what: &'static str, value: impl ToString, reason: &str) -> CaseError {
    CaseError::Setting(SolverError::Settings(jounce_mbd::ParamError::new(what, value.to_string(), reason)))
}

impl SolverSettings {
    /// The relative tolerance of an adaptive run.
    pub fn rtol(&self) -> f64 {
        self.rtol.unwrap_or(1e-6)
    }

    /// The absolute tolerance of an adaptive run.
    pub fn atol(&self) -> f64 {
        self.atol.unwrap_or(1e-2 * self.rtol())
    }

    /// The output grid spacing \[s\].
    pub fn dt_out(&self) -> f64 {
        self.dt * self.every as f64
    }

    /// The settings given that the solver does not use (the adaptive solvers' options
    /// with a fixed-step one), by their names: what a front end warns about.
    pub fn ignored(&self) -> Vec<&'static str> {
        if !self.kind.fixed() {
            return vec![];
        }
        [
            ("rtol", self.rtol.is_some()),
            ("atol", self.atol.is_some()),
            ("h0", self.h0.is_some()),
            ("max_steps", self.max_steps.is_some()),
            ("backend", self.backend.is_some()),
        ]
        .into_iter()
        .filter_map(|(n, g)| g.then_some(n))
        .collect()
    }

    /// The solver and the settings that matter for it, in one line.
    pub fn describe(&self) -> String {
        let name = self.kind.name();
        if self.kind.fixed() {
            format!("{name}, dt {} ms, output every {} step(s)", self.dt * 1e3, self.every)
        } else {
            format!(
                "{name}, rtol {:e}, atol {:e}, output every {} ms{}",
                self.rtol(),
                self.atol(),
                self.dt_out() * 1e3,
                if self.events { ", state events located" } else { "" }
            )
        }
    }

    /// The solver, its settings checked for a run to `t_end` \[s\] (any state length: the
    /// tolerances are scalars). `dt` and `every` are checked here as the options they
    /// are (for the adaptive solvers they only set the output grid); the rest is each
    /// solver's own `check_settings`.
    pub fn build(&self, t_end: f64) -> Result<Run, CaseError> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(setting("dt", self.dt, "must be a positive, finite number of seconds"));
        }
        if self.every == 0 {
            return Err(setting("every", 0, "must be at least 1"));
        }
        if self.events && self.kind.fixed() {
            return Err(setting(
                "events",
                true,
                "state events need an adaptive solver (tsit45, bdf, esdirk34, trbdf2)",
            ));
        }
        let s = match self.kind {
            SolverKind::Rk4 => Run::Rk4(Rk4::new(self.dt).with_every(self.every)),
            SolverKind::Trapezoid => {
                let mut t = Trapezoid::new(self.dt);
                t.every = self.every;
                Run::Trapezoid(t)
            }
            SolverKind::Adaptive(method) => {
                let mut a = Adaptive::new(method);
                a.rtol = self.rtol();
                a.atol = Atol::Scalar(self.atol());
                a.dt_out = self.dt_out();
                if let Some(m) = self.max_steps {
                    a.max_steps = m;
                }
                a.h0 = self.h0;
                a.events = self.events;
                a.backend = self.backend.unwrap_or(Backend::Nalgebra);
                Run::Adaptive(Box::new(a))
            }
        };
        s.check(t_end)?;
        Ok(s)
    }

    /// How a run to `t_end` steps and records, for the cost guard (`keep_trace`: the rows
    /// are kept in memory rather than streamed).
    pub fn plan(&self, t_end: f64, keep_trace: bool) -> Plan {
        Plan { fixed_dt: self.kind.fixed().then_some(self.dt), dt_out: self.dt_out(), t_end, keep_trace }
    }

    /// Refuses a run of `model` to `t_end` \[s\] that cannot finish, fit or mean anything:
    /// a step below the time's resolution ([`MIN_STEP_FRACTION`] of `t_end`), the cost
    /// guard's limits (unless `allow.large`), a sampled road the run would drive past or
    /// never reach, and an RK4 step beyond its stability bound at static equilibrium
    /// (|R(h·λ)| > 1 for an eigenvalue with Re λ ≤ 0; with `allow.unstable` that is the
    /// returned warning instead). Returns the warnings a front end should print.
    pub fn guard(&self, model: &Model, t_end: f64, keep_trace: bool, allow: Allow) -> Result<Vec<String>, CaseError> {
        let step = if self.kind.fixed() { self.dt } else { self.dt_out() };
        if step < MIN_STEP_FRACTION * t_end {
            return Err(CaseError::Refused(format!(
                "dt = {step:e} s is below the time's resolution for t_end = {t_end} s (a step must be at least {:e} \
                 s, 1e-12 of the end time): the run could never finish",
                MIN_STEP_FRACTION * t_end
            )));
        }
        RunCost::of(model, &self.plan(t_end, keep_trace))
            .check(allow.large)
            .map_err(|e| CaseError::Refused(e.to_string()))?;
        model.check_road(t_end).map_err(CaseError::Refused)?;
        let mut warnings = vec![];
        if self.kind == SolverKind::Rk4 {
            if let Some(msg) = rk4_beyond_bound(model, self.dt) {
                if !allow.unstable {
                    return Err(CaseError::Unstable(msg));
                }
                warnings.push(msg);
            }
        }
        Ok(warnings)
    }

    /// Readies `model` for a run to `t_end` \[s\]: with the `jit` feature, compiles its
    /// right-hand side where a fixed-step run makes enough evaluations to pay for it
    /// (`jounce_jit::COMPILE_BREAK_EVEN`; four a step for RK4, about as many for the
    /// trapezoid's Newton; bitwise the same results), its RK4 step with the right-hand
    /// sides in line from `jounce_jit::STEP_IN_LINE_BREAK_EVEN` on. An adaptive run does
    /// not know its count and stays interpreted. `designs`: the model is one of that
    /// many designs of its structure (a study's), and runs the structure's code, shared
    /// with every model of it (`jounce_jit::compile_shared_for`: the designs share its
    /// compile, so their total count of evaluations decides the step in line).
    pub fn prepare(&self, model: &Model, t_end: f64, designs: Option<u64>) {
        #[cfg(feature = "jit")]
        if self.kind.fixed() {
            let evaluations = (4.0 * t_end / self.dt) as u64;
            match designs {
                Some(n) => jounce_jit::compile_shared_for(model, evaluations, n),
                None => jounce_jit::compile_for(model, evaluations),
            };
        }
        #[cfg(not(feature = "jit"))]
        let _ = (model, t_end, designs);
    }
}

/// RK4's amplification factor |R(z)| at z = h·λ.
fn rk4_gain(re: f64, im: f64) -> f64 {
    // R(z) = 1 + z + z²/2 + z³/6 + z⁴/24, by Horner in complex arithmetic.
    let (mut a, mut b) = (1.0 / 24.0, 0.0);
    for c in [1.0 / 6.0, 0.5, 1.0, 1.0] {
        let (na, nb) = (a * re - b * im + c, a * im + b * re);
        a = na;
        b = nb;
    }
    (a * a + b * b).sqrt()
}

/// The largest step \[s\] at which RK4 is stable for every decaying or oscillating mode
/// of `eigenvalues` (those with Re λ > 0 grow whatever the step and are left out), by
/// bisection along each eigenvalue's ray; `None` if nothing bounds the step.
pub fn rk4_stable_step(eigenvalues: &[(f64, f64)]) -> Option<f64> {
    // |R| ≤ 1 + 1e-12: a purely imaginary λ keeps |R(iy)| = 1 − y⁶/72 + … ≤ 1 inside the
    // region; the slack absorbs round-off of the eigenvalues' real parts (~1e-15·|λ|).
    let stable = |h: f64, re: f64, im: f64| rk4_gain(h * re, h * im) <= 1.0 + 1e-12;
    let mut bound: Option<f64> = None;
    for &(re, im) in eigenvalues {
        let mag = (re * re + im * im).sqrt();
        if re > 0.0 || mag == 0.0 {
            continue;
        }
        // RK4's stability region reaches |z| ≤ 2.83 on the imaginary axis and 2.79 on the
        // real one: start beyond it and bisect.
        let (mut lo, mut hi) = (0.0, 3.0 / mag);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if stable(mid, re, im) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        bound = Some(bound.map_or(lo, |b: f64| b.min(lo)));
    }
    bound
}

/// Why RK4 at `dt` is beyond its stability bound for `model` at static equilibrium, if
/// it is (the guard's check, also for a stepper that is not a run: an FMU's).
pub fn rk4_beyond_bound(model: &Model, dt: f64) -> Option<String> {
    let eig = jounce_linear::eigenvalues(model);
    let h_max = rk4_stable_step(&eig)?;
    if dt <= h_max {
        return None;
    }
    let fastest = eig.iter().filter(|l| l.0 <= 0.0).map(|l| (l.0 * l.0 + l.1 * l.1).sqrt()).fold(0.0, f64::max);
    Some(format!(
        "RK4 at dt = {dt:e} s is beyond its stability bound for this model: the fastest mode at static \
         equilibrium has |λ| = {fastest:.4e} 1/s, and RK4 is stable for dt <= {h_max:.4e} s; use a smaller dt \
         or an implicit solver (trapezoid or bdf)"
    ))
}

/// An observer of a run's rows: an error from it stops the run.
type RowFn<'a> = dyn FnMut(&[f64]) -> Result<(), Box<dyn std::error::Error + Send + Sync>> + 'a;
type StateRowFn<'a> = dyn FnMut(&[f64], &[f64]) -> Result<(), Box<dyn std::error::Error + Send + Sync>> + 'a;

/// A case's run: its solver of any kind, configured, one per run (a solver keeps its
/// workspace between steps); [`crate::Case::start`] makes it.
pub enum Run {
    /// Classical RK4.
    Rk4(Rk4),
    /// The implicit trapezoid.
    Trapezoid(Trapezoid),
    /// One of diffsol's adaptive methods.
    Adaptive(Box<Adaptive>),
}

impl Run {
    /// Checks its settings for a run to `t_end` \[s\].
    pub fn check(&self, t_end: f64) -> Result<(), SolverError> {
        match self {
            Run::Rk4(s) => s.check_settings(0, 0.0, t_end),
            Run::Trapezoid(s) => s.check_settings(0, 0.0, t_end),
            Run::Adaptive(s) => s.check_settings(0, 0.0, t_end),
        }
    }

    /// Its name (`rk4`, `bdf`, …).
    pub fn name(&self) -> &'static str {
        match self {
            Run::Rk4(s) => s.name(),
            Run::Trapezoid(s) => s.name(),
            Run::Adaptive(s) => s.name(),
        }
    }

    /// The state events an adaptive run located (none for the fixed-step solvers).
    pub fn events(&self) -> &[Event] {
        match self {
            Run::Adaptive(s) => &s.found,
            _ => &[],
        }
    }

    /// Runs `model` from static to `t_end` \[s\] and keeps every row, calling `progress`
    /// with the time reached.
    pub fn record(&mut self, model: &Model, t_end: f64, mut progress: impl FnMut(f64)) -> Result<Trace, SolverError> {
        self.record_dyn(model, t_end, &mut progress)
    }

    fn record_dyn(&mut self, model: &Model, t_end: f64, progress: &mut dyn FnMut(f64)) -> Result<Trace, SolverError> {
        match self {
            Run::Rk4(s) => Trace::record_with(model, s, t_end, progress),
            Run::Trapezoid(s) => Trace::record_with(model, s, t_end, progress),
            Run::Adaptive(s) => Trace::record_with(model, s.as_mut(), t_end, progress),
        }
    }

    /// Runs `model` from static to `t_end` \[s\], handing each output row to `row` (an
    /// error from it stops the run: a closed pipe, a caller's interrupt).
    pub fn simulate<F>(&mut self, model: &Model, t_end: f64, mut row: F) -> Result<SolverStats, SolverError>
    where
        F: FnMut(&[f64]) -> Result<(), Box<dyn std::error::Error + Send + Sync>>,
    {
        self.simulate_dyn(model, t_end, &mut row)
    }

    fn simulate_dyn(&mut self, model: &Model, t_end: f64, row: &mut RowFn<'_>) -> Result<SolverStats, SolverError> {
        self.simulate_states_dyn(model, t_end, None, &mut |r, _| row(r))
    }

    /// As [`Run::simulate`], handing each output row with the state it was evaluated at
    /// (`jounce_solvers::simulate_states`; what a ride-metrics accumulator reads).
    pub fn simulate_states<F>(&mut self, model: &Model, t_end: f64, mut row: F) -> Result<SolverStats, SolverError>
    where
        F: FnMut(&[f64], &[f64]) -> Result<(), Box<dyn std::error::Error + Send + Sync>>,
    {
        self.simulate_states_dyn(model, t_end, None, &mut row)
    }

    /// As [`Run::simulate_states`], each row holding only the channels `cols`
    /// (`jounce_solvers::simulate_states_of`).
    pub fn simulate_states_of<F>(
        &mut self,
        model: &Model,
        t_end: f64,
        cols: &[usize],
        mut row: F,
    ) -> Result<SolverStats, SolverError>
    where
        F: FnMut(&[f64], &[f64]) -> Result<(), Box<dyn std::error::Error + Send + Sync>>,
    {
        self.simulate_states_dyn(model, t_end, Some(cols), &mut row)
    }

    /// The one dispatch over the solver kinds: rows of every channel, or of `cols`.
    fn simulate_states_dyn(
        &mut self,
        model: &Model,
        t_end: f64,
        cols: Option<&[usize]>,
        row: &mut StateRowFn<'_>,
    ) -> Result<SolverStats, SolverError> {
        fn rows<S: jounce_solvers::Solver>(
            model: &Model,
            solver: &mut S,
            t_end: f64,
            cols: Option<&[usize]>,
            row: &mut StateRowFn<'_>,
        ) -> Result<SolverStats, SolverError> {
            match cols {
                Some(cols) => jounce_solvers::simulate_states_of(model, solver, t_end, cols, row),
                None => jounce_solvers::simulate_states(model, solver, t_end, row),
            }
        }
        match self {
            Run::Rk4(s) => rows(model, s, t_end, cols, row),
            Run::Trapezoid(s) => rows(model, s, t_end, cols, row),
            Run::Adaptive(s) => rows(model, s.as_mut(), t_end, cols, row),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_bounds_are_the_classical_ones() {
        // On the negative real axis RK4 is stable to h·|λ| = 2.7853 (root of |R| = 1),
        // on the imaginary axis to 2√2 = 2.8284.
        let h = rk4_stable_step(&[(-1.0, 0.0)]).unwrap();
        assert!((h - 2.785293563).abs() < 1e-8, "{h}");
        let h = rk4_stable_step(&[(0.0, 1.0)]).unwrap();
        assert!((h - 2.0 * std::f64::consts::SQRT_2).abs() < 1e-6, "{h}");
        // The bound is the tightest mode's; growing modes are left out.
        let h = rk4_stable_step(&[(-1.0, 0.0), (0.0, 100.0), (0.5, 0.0)]).unwrap();
        assert!((h - 0.028284).abs() < 1e-5, "{h}");
        assert!(rk4_stable_step(&[(0.5, 0.0)]).is_none());
    }

    #[test]
    fn solver_names_round_trip() {
        for n in SOLVER_NAMES {
            assert_eq!(SolverKind::parse(n).unwrap().name(), n);
        }
        assert!(SolverKind::parse("rk45").is_none());
    }
}
