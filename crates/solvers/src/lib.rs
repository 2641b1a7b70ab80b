//! # jounce-solvers — interchangeable ODE solvers behind one trait
//!
//! Every solver integrates an [`OdeSystem`] and reports the state to an
//! [`Observer`] on its output grid; [`simulate`] turns those states into rows of
//! a model's output channels. The fixed-step classical [`Rk4`] is the paper's
//! method, written here: it lands exactly on every road breakpoint (the rear
//! road starts with a kink at t = A/v) and allocates nothing per step.

mod adaptive;
pub mod balance;
pub mod cost;
mod dense;
mod realtime;
mod rk4;
mod system;
mod trapezoid;

use std::error::Error as StdError;
use std::time::Duration;

use thiserror::Error;

pub use adaptive::{start_step, Adaptive, Atol, Backend, Event, Method, ATOL_RANGE, RTOL_RANGE};
pub use realtime::{RealTime, Snapshot};
pub use rk4::{sound, Rk4, Rk4Stepper, BLOW_UP};
pub use system::{simulate, simulate_states, simulate_states_of, ModelSystem, Trace};
pub use trapezoid::{StepFailure, Trapezoid, TrapezoidStepper};

/// A first-order system `ẋ = f(t, x)`.
pub trait OdeSystem {
    /// Length of the state.
    fn dim(&self) -> usize;
    /// Evaluates `dx = f(t, x)`. Must not allocate or fail.
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]);
    /// The Jacobian ∂f/∂x at `(t, x)`, column-major (`jac[i + j·dim] = ∂fᵢ/∂xⱼ`).
    /// Must not allocate or fail.
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]);
    /// Number of switching functions (state events; see [`OdeSystem::switches`]).
    fn n_switches(&self) -> usize {
        0
    }
    /// Switching functions at `(t, x)`: each changes sign where `f` switches branch
    /// (a bump stop engaging, a tire leaving the road).
    fn switches(&mut self, _t: f64, _x: &[f64], _out: &mut [f64]) {}
    /// A name for switching function `k`, for event reports.
    fn switch_name(&self, _k: usize) -> String {
        String::new()
    }
    /// Tells the system that the solver integrates the interval `[t0, t1]`, on
    /// which it is smooth (so piecewise inputs use that interval's piece even
    /// at its ends), or `None` for pointwise evaluation.
    fn set_segment(&mut self, _segment: Option<(f64, f64)>) {}
    /// Times where `f` is not smooth, ascending.
    fn breakpoints(&self) -> &[f64] {
        &[]
    }
    /// Sample periods of the system's discrete part \[s\] (controllers that sample and
    /// hold): every `k·period` from t = 0 is a breakpoint too, where the solver stops
    /// and calls [`OdeSystem::sample`].
    fn sample_periods(&self) -> &[f64] {
        &[]
    }
    /// Called wherever the solver stops — the start, each breakpoint and sample time,
    /// each step's end — with the state there: updates the discrete part if a sample is
    /// due at `t`, and says whether it did. Must not allocate or fail.
    fn sample(&mut self, _t: f64, _x: &[f64]) -> bool {
        false
    }
    /// The discrete part's values (held commands), which an observer evaluating
    /// outputs on its own needs ([`Observer::held`]).
    fn held(&self) -> &[f64] {
        &[]
    }
    /// What the system's evaluations keep of values that depend on the time only, keyed
    /// by the times (a model's road memo, [`jounce_mbd::Model::road_memo`]): an observer
    /// evaluating the same system may start from it ([`Observer::memo`]), which changes
    /// what it computes again, never a result.
    fn memo(&self) -> &[f64] {
        &[]
    }
    /// One classical RK4 step from `(t, x)` in place by the system's own code, bitwise
    /// what [`Rk4Stepper`] computes from [`OdeSystem::rhs`] (a model's compiled step:
    /// [`jounce_mbd::Model::rk4_step`]). `c` is the stepper's `[½h, h, h/6, t, t + ½h,
    /// t + h]`; `k` holds its `k1`, `k2`, `k3`, `k4` and stage state, `dim` each, with
    /// `k1` in place when `k1_given`. Returns whether it stepped; the default has no such
    /// code, and the stepper runs the stages. Must not allocate or fail.
    fn rk4_step(&mut self, _c: &[f64; 6], _x: &mut [f64], _k1_given: bool, _k: &mut [f64]) -> bool {
        false
    }
}

/// The times in `(t0, t_end)` where a solver must stop: the system's breakpoints and
/// the sample times `k·period` of its discrete part, ascending, without repeats.
pub(crate) fn stops<S: OdeSystem + ?Sized>(sys: &S, t0: f64, t_end: f64) -> Vec<f64> {
    // Room for them all, made once (and always: a run's allocations do not depend on
    // how many stops fall inside it).
    let samples: f64 = sys.sample_periods().iter().map(|p| ((t_end - t0) / p).ceil() + 1.0).sum();
    let mut t = Vec::with_capacity(sys.breakpoints().len() + samples as usize + 1);
    t.extend(sys.breakpoints().iter().copied().filter(|&b| b > t0 && b < t_end));
    for &p in sys.sample_periods() {
        // `k·p` computed afresh each time (no running sum), as the model's due test does.
        let mut k = (t0 / p).floor().max(0.0) as u64;
        loop {
            let s = k as f64 * p;
            if s >= t_end {
                break;
            }
            if s > t0 {
                t.push(s);
            }
            k += 1;
        }
    }
    // In place: a stable sort would take a buffer that grows with the run.
    t.sort_unstable_by(f64::total_cmp);
    t.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs().max(1.0));
    t
}

/// Receives the state at each output time.
pub trait Observer {
    /// Called with the time \[s\] and state; an error stops the run.
    fn observe(&mut self, t: f64, x: &[f64]) -> Result<(), Box<dyn StdError + Send + Sync>>;
    /// The system's discrete part changed ([`OdeSystem::sample`]) to `held`, before
    /// the next [`Observer::observe`]; an observer with a workspace of its own copies it.
    fn held(&mut self, _held: &[f64]) {}
    /// The system's memo ([`OdeSystem::memo`]) before an [`Observer::observe`] at the end
    /// of a step: an observer with a workspace of the same model may adopt it, reading
    /// the roads the step's last stage computed at that time instead of computing them
    /// again.
    fn memo(&mut self, _memo: &[f64]) {}
    /// The state's derivative at the last observed point, `(t, ẋ)`, where observing it
    /// computed one (an output row evaluates the right-hand side): a fixed-step driver
    /// starts its next step from it instead of evaluating it again. It must be bitwise
    /// the system's right-hand side at that point.
    fn derivative(&self) -> Option<(f64, &[f64])> {
        None
    }
}

impl<F> Observer for F
where
    F: FnMut(f64, &[f64]) -> Result<(), Box<dyn StdError + Send + Sync>>,
{
    fn observe(&mut self, t: f64, x: &[f64]) -> Result<(), Box<dyn StdError + Send + Sync>> {
        self(t, x)
    }
}

/// Buffers for [`difference_jacobian`]: three vectors of the state's length.
#[derive(Clone, Debug, Default)]
pub struct DifferenceWork {
    x: Vec<f64>,
    fp: Vec<f64>,
    fm: Vec<f64>,
}

impl DifferenceWork {
    /// Buffers for a state of length `n`.
    pub fn new(n: usize) -> Self {
        DifferenceWork { x: vec![0.0; n], fp: vec![0.0; n], fm: vec![0.0; n] }
    }
}

/// ∂f/∂x by central differences of step `h`, column-major into `jac`, for systems
/// without an analytic Jacobian (the typed-out baselines and exhibits); allocation-free
/// given `work`. Truncation error O(h²·f'''), round-off O(ε·|f|/h).
pub fn difference_jacobian<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    x: &[f64],
    h: f64,
    jac: &mut [f64],
    work: &mut DifferenceWork,
) {
    let n = x.len();
    work.x.copy_from_slice(x);
    for j in 0..n {
        work.x[j] = x[j] + h;
        sys.rhs(t, &work.x, &mut work.fp);
        work.x[j] = x[j] - h;
        sys.rhs(t, &work.x, &mut work.fm);
        work.x[j] = x[j];
        for (i, (p, m)) in work.fp.iter().zip(&work.fm).enumerate() {
            jac[i + j * n] = (p - m) / (2.0 * h);
        }
    }
}

/// Cost of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolverStats {
    /// Accepted steps (a step split at a breakpoint counts as two).
    pub steps: u64,
    /// Rejected steps (adaptive solvers).
    pub rejected_steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Jacobian evaluations.
    pub jac_evals: u64,
    /// LU factorisations.
    pub lu_factorizations: u64,
    /// State events located.
    pub events: u64,
    /// Wall-clock time of the integration.
    pub wall_time: Duration,
}

/// Why a run stopped.
#[derive(Debug, Error)]
pub enum SolverError {
    /// A setting is out of range (its key the setting's name: `dt`, `rtol`, …).
    #[error(transparent)]
    Settings(jounce_mbd::ParamError),
    /// The state became NaN or infinite: the method is unstable at this step, or the model blew up.
    #[error("the state blew up (non-finite, or beyond 1e6 in SI units) between t = {t_last_good} s and t = {t_failed} s: an unstable step or model; last good state {state:?}")]
    NonFinite {
        /// Last time with a finite state \[s\].
        t_last_good: f64,
        /// End of the step that failed \[s\].
        t_failed: f64,
        /// The last finite state.
        state: Vec<f64>,
    },
    /// The solver failed (step size too small, Newton divergence, too many steps).
    #[error("the solver failed at t = {t} s: {message}; last good state {state:?}")]
    Failed {
        /// Time of the last good state \[s\].
        t: f64,
        /// The last good state.
        state: Vec<f64>,
        /// The solver's message.
        message: String,
    },
    /// The observer (e.g. a file writer) failed.
    #[error("output failed at t = {t} s")]
    Observer {
        /// Time of the failed output \[s\].
        t: f64,
        /// The underlying error.
        source: Box<dyn StdError + Send + Sync>,
    },
}

/// A solver: integrates a system from `t0` to `t_end`, calling the observer on its grid.
pub trait Solver {
    /// Short name (`rk4`).
    fn name(&self) -> &'static str;
    /// Checks the settings for a run of a `dim`-state system over `[t0, t_end]`, the
    /// same check [`Solver::solve`] starts with, so a caller can refuse bad settings
    /// before it writes anything.
    fn check_settings(&self, dim: usize, t0: f64, t_end: f64) -> Result<(), SolverError>;
    /// State events located by the last run (none for solvers that do not look).
    fn events(&self) -> &[Event] {
        &[]
    }
    /// Integrates `sys` from `(t0, x)` to `t_end`; `x` holds the final state afterwards
    /// (or the last good state on error).
    fn solve<S: OdeSystem, O: Observer>(
        &mut self,
        sys: &mut S,
        t0: f64,
        t_end: f64,
        x: &mut [f64],
        observer: &mut O,
    ) -> Result<SolverStats, SolverError>;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẋ₀ = x₀·x₁, ẋ₁ = sin x₀: J = [[x₁, x₀], [cos x₀, 0]].
    struct Nonlinear;
    impl OdeSystem for Nonlinear {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
            dx[0] = x[0] * x[1];
            dx[1] = x[0].sin();
        }
        fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) {
            difference_jacobian(self, t, x, 1e-6, jac, &mut DifferenceWork::new(2));
        }
    }

    #[test]
    fn difference_jacobian_matches_the_analytic_one() {
        let x = [0.7, -1.3];
        let mut j = [0.0; 4];
        Nonlinear.jacobian(0.0, &x, &mut j);
        // Step 1e-6: truncation ~1e-12·|f'''| ≈ 1e-12, round-off ~1e-16/1e-6 = 1e-10.
        let exact = [x[1], x[0].cos(), x[0], 0.0];
        for (a, b) in j.iter().zip(exact) {
            assert!((a - b).abs() < 1e-8, "{a} vs {b}");
        }
        // Negative control: the same comparison catches a wrong entry.
        assert!((j[2] - x[1]).abs() > 1e-3);
    }
}
