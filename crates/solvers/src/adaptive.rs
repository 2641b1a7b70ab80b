//! diffsol's adaptive solvers — BDF, ESDIRK34, TR-BDF2 (SDIRK family) and TSIT45 —
//! behind jounce's [`Solver`] trait.
//!
//! The run is cut into smooth segments at the system's breakpoints (road kinks)
//! and, with `events`, at located state events (a bump stop engaging, a tire
//! leaving or touching the road). Each segment starts a *fresh* diffsol problem
//! from the state where the last one stopped: a multistep method must not carry
//! history across a kink, and building a new problem (not a solver on a
//! moved-back state) is the restart that diffsol 0.19 gets right. Output goes to
//! a uniform grid by diffsol's dense interpolation (`interpolate_inplace`), with
//! no allocation per output point.
//!
//! Each segment's first step is jounce's, not diffsol's: diffsol 0.19 ignores a given
//! `h0` (its builder keeps only the sign) and runs the Hairer–Nørsett–Wanner starting
//! step estimate, whose probe evaluates `f` at `t + 0.01·‖x‖/‖ẋ‖`. A car starting at rest
//! has `ẋ` of round-off size, so that probe lands 10¹⁰ s away, far off the segment's
//! road piece (a spline's end cubic extrapolated to 10¹¹ m), and the estimate came back
//! as 4e-20 s: BDF then failed "step size too small" at t ≈ 1e-19 on sampled roads with
//! atol ≤ 1e-10. [`start_step`] is the same estimate with its probe kept on the segment.
//!
//! The Jacobian is the system's analytic one, handed to diffsol as J·v; it is
//! computed once per (t, x) and cached, since diffsol assembles the dense matrix
//! column by column.

use std::cell::{Cell, RefCell};
use std::time::Instant;

use diffsol::{
    BdfState, DiffsolError, FaerLU, FaerMat, NalgebraLU, NalgebraMat, OdeBuilder, OdeEquations, OdeSolverMethod,
    OdeSolverState, OdeSolverStopReason, RkState, Vector,
};

use crate::{Observer, OdeSystem, Solver, SolverError, SolverStats};

/// Which diffsol method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Variable-order BDF (NDF), for stiff problems.
    Bdf,
    /// ESDIRK34: L-stable singly diagonally implicit RK of order 3(4).
    Esdirk34,
    /// TR-BDF2: an L-stable SDIRK of order 2(3).
    TrBdf2,
    /// Tsitouras 5(4): explicit, for non-stiff problems.
    Tsit45,
}

impl Method {
    /// Every method, in the order the CLI and the work-precision diagrams list them.
    pub const ALL: [Method; 4] = [Method::Tsit45, Method::Bdf, Method::Esdirk34, Method::TrBdf2];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Bdf => "bdf",
            Method::Esdirk34 => "esdirk34",
            Method::TrBdf2 => "trbdf2",
            Method::Tsit45 => "tsit45",
        }
    }
}

/// Dense linear algebra backend.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Backend {
    /// nalgebra: measured faster at the 2–14 states of the vehicles here.
    #[default]
    Nalgebra,
    /// faer: pays off for larger models (see docs/solvers.md).
    Faer,
}

/// Absolute tolerance.
#[derive(Clone, Debug, PartialEq)]
pub enum Atol {
    /// One value for every state.
    Scalar(f64),
    /// One value per state.
    PerState(Vec<f64>),
}

/// A state event found during a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// Time \[s\].
    pub t: f64,
    /// Index of the switching function.
    pub switch: usize,
    /// Name of what switched (the element).
    pub name: String,
}

/// An adaptive diffsol solver.
#[derive(Clone, Debug)]
pub struct Adaptive {
    /// Method.
    pub method: Method,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: Atol,
    /// Initial step \[s\] of the run's first segment (clamped to it); when `None`, and
    /// for every later segment, the starting-step estimate of [`start_step`].
    pub h0: Option<f64>,
    /// Maximum number of steps per run (diffsol's own default, 5000, is far too low
    /// for 5 s of a stiff car).
    pub max_steps: usize,
    /// Output grid spacing \[s\].
    pub dt_out: f64,
    /// Locate state events (and restart on them).
    pub events: bool,
    /// Linear algebra.
    pub backend: Backend,
    /// Events found by the last run.
    pub found: Vec<Event>,
}

impl Adaptive {
    /// `method` with rtol 1e-6, atol 1e-8, output every 1 ms.
    pub fn new(method: Method) -> Self {
        Adaptive {
            method,
            rtol: 1e-6,
            atol: Atol::Scalar(1e-8),
            h0: None,
            max_steps: 10_000_000,
            dt_out: 1e-3,
            events: false,
            backend: Backend::Nalgebra,
            found: vec![],
        }
    }
}

/// Where a segment stopped.
enum Stop {
    /// At the requested end.
    End,
    /// At a state event at this time.
    Event(f64, usize),
}

/// The relative tolerances an adaptive run accepts (see `Adaptive::check_settings`).
pub const RTOL_RANGE: (f64, f64) = (1e-12, 1e-2);
/// The absolute tolerances an adaptive run accepts [m, rad, m/s, rad/s].
pub const ATOL_RANGE: (f64, f64) = (1e-15, 1e-2);

/// The output grid: `t0 + k·dt`, the last point clamped to `t_end`.
struct Grid {
    t0: f64,
    dt: f64,
    t_end: f64,
    n: u64,
    next: u64,
}

impl Grid {
    fn new(t0: f64, t_end: f64, dt: f64) -> Self {
        let n = (((t_end - t0) / dt) - 1e-9).ceil().max(1.0) as u64;
        Grid { t0, dt, t_end, n, next: 1 }
    }
    fn time(&self, k: u64) -> f64 {
        if k >= self.n {
            self.t_end
        } else {
            self.t0 + k as f64 * self.dt
        }
    }
    /// The next grid time not yet emitted, if any.
    fn peek(&self) -> Option<f64> {
        (self.next <= self.n).then(|| self.time(self.next))
    }
}

struct Shared<'s, S: ?Sized> {
    sys: RefCell<&'s mut S>,
    /// Cached Jacobian: (t, x) it belongs to, and the column-major matrix.
    jac: RefCell<(f64, Vec<f64>, Vec<f64>)>,
    rhs_evals: Cell<u64>,
    jac_evals: Cell<u64>,
}

impl Solver for Adaptive {
    fn name(&self) -> &'static str {
        self.method.name()
    }
    fn events(&self) -> &[Event] {
        &self.found
    }

    fn check_settings(&self, dim: usize, t0: f64, t_end: f64) -> Result<(), SolverError> {
        self.check(dim, t0, t_end)
    }

    fn solve<S: OdeSystem, O: Observer>(
        &mut self,
        sys: &mut S,
        t0: f64,
        t_end: f64,
        x: &mut [f64],
        observer: &mut O,
    ) -> Result<SolverStats, SolverError> {
        self.solve_erased(sys, t0, t_end, x, observer)
    }
}

impl Adaptive {
    /// [`Solver::solve`] with the system and the observer behind `dyn`: diffsol's four
    /// methods on two backends are then compiled once, in this crate, rather than once
    /// per (system, observer) pair in every crate that runs an adaptive solver (that
    /// monomorphisation cost the CLI, the study and the validation crates half a minute
    /// of release build each). A virtual call per right-hand side is nothing beside
    /// diffsol's own work per step.
    fn solve_erased(
        &mut self,
        sys: &mut dyn OdeSystem,
        t0: f64,
        t_end: f64,
        x: &mut [f64],
        observer: &mut dyn Observer,
    ) -> Result<SolverStats, SolverError> {
        self.check(x.len(), t0, t_end)?;
        let start = Instant::now();
        self.found.clear();
        let n = x.len();
        let bps = crate::stops(&*sys, t0, t_end);
        // With a discrete part, the row at a segment's end is seen after it samples there.
        let defer_end = !sys.sample_periods().is_empty();
        if sys.sample(t0, x) {
            observer.held(sys.held());
        }
        let names: Vec<String> = (0..sys.n_switches()).map(|k| sys.switch_name(k)).collect();
        let shared = Shared {
            sys: RefCell::new(sys),
            jac: RefCell::new((f64::NAN, vec![f64::NAN; n], vec![0.0; n * n])),
            rhs_evals: Cell::new(0),
            jac_evals: Cell::new(0),
        };
        let mut grid = Grid::new(t0, t_end, self.dt_out);
        observer.observe(t0, x).map_err(|source| SolverError::Observer { t: t0, source })?;
        let mut stats = SolverStats::default();
        let mut t = t0;
        // The given initial step is the first segment's; each later segment starts past a
        // kink or an event, where the last step says nothing, and estimates its own.
        let mut h = self.h0;
        let mut bp = 0;
        // Segment starts closer than this to the previous stop are the same instant.
        let tiny = 1e-12 * (t_end - t0).abs().max(1.0);
        while t < t_end - tiny {
            while bp < bps.len() && bps[bp] <= t + tiny {
                bp += 1;
            }
            let seg_end = if bp < bps.len() { bps[bp] } else { t_end };
            shared.sys.borrow_mut().set_segment(Some((t, seg_end)));
            let remaining = self.max_steps.saturating_sub(stats.steps as usize);
            let (stop, t_reached) = match self.backend {
                Backend::Nalgebra => self.segment_nalgebra(
                    &shared, t, seg_end, h, remaining, x, &mut grid, observer, &mut stats, defer_end,
                )?,
                Backend::Faer => {
                    self.segment_faer(&shared, t, seg_end, h, remaining, x, &mut grid, observer, &mut stats, defer_end)?
                }
            };
            let mut sys = shared.sys.borrow_mut();
            if sys.sample(t_reached, x) {
                observer.held(sys.held());
                // The next segment starts at this (t, x) with new commands: the cached
                // Jacobian belongs to the old ones.
                shared.jac.borrow_mut().0 = f64::NAN;
            }
            drop(sys);
            if defer_end && matches!(stop, Stop::End) {
                if let Some(tg) = grid.peek() {
                    if tg <= t_reached + 1e-12 * t_reached.abs().max(1.0) {
                        observer.observe(tg, x).map_err(|source| SolverError::Observer { t: tg, source })?;
                        grid.next += 1;
                    }
                }
            }
            if let Stop::Event(te, k) = stop {
                stats.events += 1;
                self.found.push(Event { t: te, switch: k, name: names.get(k).cloned().unwrap_or_default() });
            }
            t = t_reached;
            h = None;
        }
        shared.sys.borrow_mut().set_segment(None);
        stats.rhs_evals = shared.rhs_evals.get();
        stats.jac_evals = shared.jac_evals.get();
        stats.wall_time = start.elapsed();
        Ok(stats)
    }
}

impl Adaptive {
    fn check(&self, n: usize, t0: f64, t_end: f64) -> Result<(), SolverError> {
        let bad = |what, value: String, reason: &str| {
            Err(SolverError::Settings(jounce_mbd::ParamError::new(what, value, reason)))
        };
        if !(self.rtol.is_finite() && self.rtol > 0.0) {
            return bad("rtol", self.rtol.to_string(), "must be a positive number");
        }
        if !(RTOL_RANGE.0..=RTOL_RANGE.1).contains(&self.rtol) {
            return bad(
                "rtol",
                self.rtol.to_string(),
                &format!(
                    "must lie in [{:e}, {:e}]: above, the error control no longer resolves the run (a \
                     tolerance of 1 lets a 3 cm road give metres); below, it asks for less than the \
                     round-off of the states' sums",
                    RTOL_RANGE.0, RTOL_RANGE.1
                ),
            );
        }
        let atol_ok = |a: f64| a.is_finite() && (ATOL_RANGE.0..=ATOL_RANGE.1).contains(&a);
        let atol_reason = format!(
            "must lie in [{:e}, {:e}] [m, rad, m/s, rad/s]: a centimetre is as coarse as a ride answer can be, \
             and below 1e-15 the absolute floor is round-off",
            ATOL_RANGE.0, ATOL_RANGE.1
        );
        match &self.atol {
            Atol::Scalar(a) if !(a.is_finite() && *a > 0.0) => {
                return bad("atol", a.to_string(), "must be a positive number")
            }
            Atol::Scalar(a) if !atol_ok(*a) => return bad("atol", a.to_string(), &atol_reason),
            Atol::PerState(v) if v.iter().any(|a| a.is_finite() && *a > 0.0 && !atol_ok(*a)) => {
                let a = v.iter().find(|a| !atol_ok(**a)).copied().unwrap_or(f64::NAN);
                return bad("atol", a.to_string(), &atol_reason);
            }
            Atol::PerState(v) if v.len() != n => {
                return bad("atol", format!("{} values", v.len()), &format!("needs one value per state ({n})"))
            }
            Atol::PerState(v) if v.iter().any(|a| !(a.is_finite() && *a > 0.0)) => {
                return bad("atol", format!("{v:?}"), "every value must be a positive number")
            }
            _ => {}
        }
        if !(self.dt_out.is_finite() && self.dt_out > 0.0) {
            return bad("dt_out", self.dt_out.to_string(), "must be a positive number of seconds");
        }
        if let Some(h) = self.h0 {
            if !(h.is_finite() && h > 0.0) {
                return bad("h0", h.to_string(), "must be a positive number of seconds");
            }
        }
        if self.max_steps == 0 {
            return bad("max_steps", "0".into(), "must be at least 1");
        }
        if !(t_end.is_finite() && t0.is_finite() && t_end > t0) {
            return bad("t_end", t_end.to_string(), "must be a finite time after t0");
        }
        Ok(())
    }
}

/// One smooth segment `[t, seg_end]` with a fresh diffsol problem, for one
/// matrix type and linear solver (a macro, since diffsol's solver constructors
/// carry trait bounds that are simplest to meet with concrete types).
macro_rules! segment_impl {
    ($name:ident, $M:ty, $LS:ty) => {
        impl Adaptive {
            /// Integrates one smooth segment `[t, seg_end]` with a fresh diffsol problem.
            #[allow(clippy::too_many_arguments)]
            fn $name<S, O>(
                &self,
                shared: &Shared<'_, S>,
                t: f64,
                seg_end: f64,
                h0: Option<f64>,
                max_steps: usize,
                x: &mut [f64],
                grid: &mut Grid,
                observer: &mut O,
                stats: &mut SolverStats,
                defer_end: bool,
            ) -> Result<(Stop, f64), SolverError>
            where
                S: OdeSystem + ?Sized,
                O: Observer + ?Sized,
            {
                let n = x.len();
                let x0 = x.to_vec();
                let order = match self.method {
                    Method::Bdf => 1, // BDF starts at order 1
                    Method::TrBdf2 => 2,
                    Method::Esdirk34 => 3,
                    Method::Tsit45 => 4,
                };
                let h_start = match h0 {
                    Some(h) => h.min(seg_end - t),
                    None => {
                        // The estimate's two evaluations of f count as the run's.
                        shared.rhs_evals.set(shared.rhs_evals.get() + 2);
                        start_step(&mut **shared.sys.borrow_mut(), t, seg_end, x, &self.atol, self.rtol, order)
                    }
                };
                let fail = |t: f64, x: &[f64], e: DiffsolError| SolverError::Failed {
                    t,
                    state: x.to_vec(),
                    message: e.to_string(),
                };
                let rhs = |y: &[f64], _p: &[f64], t: f64, dy: &mut [f64]| {
                    shared.rhs_evals.set(shared.rhs_evals.get() + 1);
                    shared.sys.borrow_mut().rhs(t, y, dy);
                };
                let jac = |y: &[f64], _p: &[f64], t: f64, v: &[f64], out: &mut [f64]| {
                    let mut cache = shared.jac.borrow_mut();
                    let (ct, cx, cj) = &mut *cache;
                    if *ct != t || cx.as_slice() != y {
                        shared.jac_evals.set(shared.jac_evals.get() + 1);
                        shared.sys.borrow_mut().jacobian(t, y, cj);
                        *ct = t;
                        cx.copy_from_slice(y);
                    }
                    for (i, o) in out.iter_mut().enumerate() {
                        *o = (0..n).map(|j| cj[i + j * n] * v[j]).sum();
                    }
                };
                let nroots = if self.events { shared.sys.borrow().n_switches() } else { 0 };
                let root = |y: &[f64], _p: &[f64], t: f64, g: &mut [f64]| {
                    if nroots > 0 {
                        shared.sys.borrow_mut().switches(t, y, g);
                    } else {
                        g[0] = 1.0; // diffsol needs one root function: this one never crosses zero
                    }
                };
                let mut builder = OdeBuilder::<$M>::new()
                    .t0(t)
                    .rtol(self.rtol)
                    .rhs_implicit(rhs, jac)
                    .init(|_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&x0), n)
                    .root(root, nroots.max(1));
                builder = match &self.atol {
                    Atol::Scalar(a) => builder.atol([*a]),
                    Atol::PerState(v) => builder.atol(v.clone()),
                };
                let mut problem = builder.build().map_err(|e| fail(t, x, e))?;
                problem.ode_options.max_number_timesteps = max_steps;
                // A state without diffsol's own starting-step estimate (there is no mass
                // matrix, so no consistent initialisation is needed either), given ours
                // before a solver is made from it: the solver reads `h` when it is built.
                let result = match self.method {
                    Method::Bdf => {
                        let mut state = BdfState::new_without_initialise(&problem).map_err(|e| fail(t, x, e))?;
                        *state.as_mut().h = h_start;
                        let s = problem.bdf_solver::<$LS>(state).map_err(|e| fail(t, x, e))?;
                        drive(s, t, seg_end, x, grid, observer, stats, self.events, defer_end)
                    }
                    Method::Esdirk34 => {
                        let mut state = RkState::new_without_initialise(&problem).map_err(|e| fail(t, x, e))?;
                        *state.as_mut().h = h_start;
                        let s = problem.esdirk34_solver::<$LS>(state).map_err(|e| fail(t, x, e))?;
                        drive(s, t, seg_end, x, grid, observer, stats, self.events, defer_end)
                    }
                    Method::TrBdf2 => {
                        let mut state = RkState::new_without_initialise(&problem).map_err(|e| fail(t, x, e))?;
                        *state.as_mut().h = h_start;
                        let s = problem.tr_bdf2_solver::<$LS>(state).map_err(|e| fail(t, x, e))?;
                        drive(s, t, seg_end, x, grid, observer, stats, self.events, defer_end)
                    }
                    Method::Tsit45 => {
                        let mut state = RkState::new_without_initialise(&problem).map_err(|e| fail(t, x, e))?;
                        *state.as_mut().h = h_start;
                        let s = problem.tsit45_solver(state).map_err(|e| fail(t, x, e))?;
                        drive(s, t, seg_end, x, grid, observer, stats, self.events, defer_end)
                    }
                };
                result
            }
        }
    };
}

segment_impl!(segment_nalgebra, NalgebraMat<f64>, NalgebraLU<f64>);
segment_impl!(segment_faer, FaerMat<f64>, FaerLU<f64>);

/// Steps one solver to `seg_end` (or to the first state event), emitting grid points.
#[allow(clippy::too_many_arguments)]
fn drive<'a, Eqn, M, O>(
    mut solver: M,
    t_start: f64,
    seg_end: f64,
    x: &mut [f64],
    grid: &mut Grid,
    observer: &mut O,
    stats: &mut SolverStats,
    events: bool,
    defer_end: bool,
) -> Result<(Stop, f64), SolverError>
where
    Eqn: OdeEquations<T = f64> + 'a,
    M: OdeSolverMethod<'a, Eqn>,
    O: Observer + ?Sized,
{
    let n = x.len();
    let mut buf = solver.state().y.clone();
    let last_good = |solver: &M, x: &mut [f64]| {
        let y = solver.state().y;
        for (i, xi) in x.iter_mut().enumerate() {
            *xi = y.get_index(i);
        }
    };
    let fail =
        |t: f64, x: &[f64], e: DiffsolError| SolverError::Failed { t, state: x.to_vec(), message: e.to_string() };
    solver.set_stop_time(seg_end).map_err(|e| fail(t_start, x, e))?;
    let tol = 1e-12 * seg_end.abs().max(1.0);
    let emit_until = |solver: &M,
                      upto: f64,
                      inclusive: bool,
                      grid: &mut Grid,
                      obs: &mut O,
                      buf: &mut Eqn::V,
                      row: &mut Vec<f64>|
     -> Result<(), SolverError> {
        while let Some(tg) = grid.peek() {
            let ok = if inclusive { tg <= upto + tol } else { tg < upto - tol };
            if !ok {
                break;
            }
            let tg_c = tg.min(solver.state().t);
            solver.interpolate_inplace(tg_c, buf).map_err(|e| fail(tg, row, e))?;
            for (i, r) in row.iter_mut().enumerate() {
                *r = buf.get_index(i);
            }
            obs.observe(tg, row).map_err(|source| SolverError::Observer { t: tg, source })?;
            grid.next += 1;
        }
        Ok(())
    };
    let mut row = vec![0.0; n];
    let result = loop {
        let before = solver.get_statistics().number_of_steps;
        let step = solver.step();
        let reason = match step {
            Ok(r) => r,
            Err(e) => {
                last_good(&solver, x);
                let t = solver.state().t;
                accumulate(stats, solver.get_statistics());
                return Err(fail(t, x, e));
            }
        };
        let _ = before;
        let st = solver.state();
        // The same blow-up rule as the fixed-step methods: NaN, infinite, or beyond
        // `BLOW_UP` in SI units (no car moves a kilometre or spins at 1e6 rad/s).
        if (0..n).any(|i| {
            let v = st.y.get_index(i);
            !v.is_finite() || v.abs() > crate::rk4::BLOW_UP
        }) {
            let t = st.t;
            accumulate(stats, solver.get_statistics());
            return Err(SolverError::NonFinite { t_last_good: t_start, t_failed: t, state: x.to_vec() });
        }
        match reason {
            OdeSolverStopReason::InternalTimestep => {
                let tnow = solver.state().t;
                emit_until(&solver, tnow, true, grid, observer, &mut buf, &mut row)?;
            }
            OdeSolverStopReason::TstopReached => {
                // A grid point at the end waits for the sample there (`defer_end`).
                emit_until(&solver, seg_end, !defer_end, grid, observer, &mut buf, &mut row)?;
                last_good(&solver, x);
                break (Stop::End, seg_end);
            }
            OdeSolverStopReason::RootFound(tr, k) => {
                if !events || tr <= t_start + tol {
                    // A switching function that is zero where the segment starts.
                    let tnow = solver.state().t;
                    emit_until(&solver, tnow, true, grid, observer, &mut buf, &mut row)?;
                    continue;
                }
                emit_until(&solver, tr, false, grid, observer, &mut buf, &mut row)?;
                solver.state_mut_back(tr).map_err(|e| fail(tr, x, e))?;
                last_good(&solver, x);
                break (Stop::Event(tr, k), tr);
            }
        }
    };
    accumulate(stats, solver.get_statistics());
    Ok(result)
}

/// The starting step \[s\] for the segment `[t, seg_end]` from state `x`: the estimate of
/// Hairer, Nørsett and Wanner (Solving ODEs I, §II.4, "starting step size"), as diffsol
/// makes it, with one change: the probe step `h0 = 0.01·‖x‖/‖ẋ‖` is at most 1 % of the
/// segment, so `f` is never evaluated off the segment's road piece, and a feature that
/// fills the segment is seen. (At rest `ẋ` is round-off and the unbounded probe lands
/// 10¹⁰ s away.) The step is at most the segment. Norms are diffsol's, r.m.s. of `v_i / (atol_i +
/// rtol·|x_i|)`; `order` is the method's starting order.
pub fn start_step<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    seg_end: f64,
    x: &[f64],
    atol: &Atol,
    rtol: f64,
    order: usize,
) -> f64 {
    let n = x.len();
    let span = seg_end - t;
    let w = |i: usize| {
        let a = match atol {
            Atol::Scalar(a) => *a,
            Atol::PerState(v) => v[i],
        };
        a + rtol * x[i].abs()
    };
    let rms = |v: &dyn Fn(usize) -> f64| ((0..n).map(|i| (v(i) / w(i)).powi(2)).sum::<f64>() / n as f64).sqrt();
    let mut f0 = vec![0.0; n];
    sys.rhs(t, x, &mut f0);
    let (d0, d1) = (rms(&|i| x[i]), rms(&|i| f0[i]));
    // The probe resolves the segment: a feature as long as the segment (a bump between
    // two breakpoints, a ramp) is sampled 1 % into it, where its curvature already
    // shows; probing at its far end, where a bump is flat again, would let the first
    // step span it unseen.
    let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 }.min(0.01 * span);
    let x1: Vec<f64> = (0..n).map(|i| x[i] + h0 * f0[i]).collect();
    let mut f1 = vec![0.0; n];
    sys.rhs(t + h0, &x1, &mut f1);
    let d2 = rms(&|i| f1[i] - f0[i]) / h0;
    let dmax = d1.max(d2);
    let h1 = if dmax <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / dmax).powf(1.0 / (order as f64 + 1.0)) };
    (100.0 * h0).min(h1).min(span)
}

fn accumulate(stats: &mut SolverStats, s: &diffsol::ode_solver::OdeSolverStatistics) {
    stats.steps += s.number_of_steps as u64;
    stats.rejected_steps += s.number_of_error_test_failures as u64;
    stats.lu_factorizations += s.number_of_linear_solver_setups as u64;
}
