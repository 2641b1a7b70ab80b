//! The implicit trapezoidal rule at a fixed step, for real-time stepping of stiff
//! variants: A-stable and second order, Newton on the analytic Jacobian with a
//! fixed iteration cap, no allocation per step, and the same breakpoint stepping
//! and output grid as [`crate::Rk4`].
//!
//! Newton iterates on `G(y) = y − x − h/2·(f(t, x) + f(t + h, y))` with the matrix
//! `I − h/2·J` factorized once per step at the start of the step (modified
//! Newton); if that does not converge within the cap, the Jacobian is refreshed
//! at the current iterate and Newton tries once more before the step fails.
//! Being A-stable but not L-stable, the trapezoid lets the stiffest modes ring
//! (its amplification tends to −1); use BDF or TR-BDF2 where that matters.

// Index loops mirror the formulas over the state's components.
#![allow(clippy::needless_range_loop)]

use std::time::Instant;

use crate::dense::{lu_factor, lu_solve};
use crate::{Observer, OdeSystem, Solver, SolverError, SolverStats};

/// Why a step failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepFailure {
    /// `I − h/2·J` is singular.
    Singular,
    /// Newton did not converge within the cap, even with a fresh Jacobian.
    NoConvergence,
}

/// The buffers of one trapezoidal step; [`TrapezoidStepper::step`] does not allocate.
#[derive(Clone, Debug)]
pub struct TrapezoidStepper {
    n: usize,
    f0: Vec<f64>,
    f1: Vec<f64>,
    y: Vec<f64>,
    r: Vec<f64>,
    a: Vec<f64>,
    piv: Vec<usize>,
    /// Newton iteration cap per attempt.
    pub max_iter: usize,
    /// Newton converges when every update is below `tol·(1 + |yᵢ|)`.
    pub tol: f64,
    /// Counters: right-hand sides, Jacobians, factorizations, Newton iterations.
    pub counts: [u64; 4],
}

impl TrapezoidStepper {
    /// Buffers for a state of length `n`; cap 8 iterations, tolerance 1e-10.
    pub fn new(n: usize) -> Self {
        TrapezoidStepper {
            n,
            f0: vec![0.0; n],
            f1: vec![0.0; n],
            y: vec![0.0; n],
            r: vec![0.0; n],
            a: vec![0.0; n * n],
            piv: vec![0; n],
            max_iter: 8,
            tol: 1e-10,
            counts: [0; 4],
        }
    }

    fn factor<S: OdeSystem>(&mut self, sys: &mut S, t: f64, h: f64, at: &[f64]) -> bool {
        let n = self.n;
        sys.jacobian(t, at, &mut self.a);
        self.counts[1] += 1;
        for v in self.a.iter_mut() {
            *v *= -0.5 * h;
        }
        for i in 0..n {
            self.a[i + i * n] += 1.0;
        }
        self.counts[2] += 1;
        lu_factor(&mut self.a, n, &mut self.piv)
    }

    fn newton<S: OdeSystem>(&mut self, sys: &mut S, t1: f64, h: f64, x: &[f64]) -> bool {
        for _ in 0..self.max_iter {
            sys.rhs(t1, &self.y, &mut self.f1);
            self.counts[0] += 1;
            self.counts[3] += 1;
            for i in 0..self.n {
                self.r[i] = self.y[i] - x[i] - 0.5 * h * (self.f0[i] + self.f1[i]);
            }
            lu_solve(&self.a, self.n, &self.piv, &mut self.r);
            let mut converged = true;
            for i in 0..self.n {
                self.y[i] -= self.r[i];
                if self.r[i].is_nan() || self.r[i].abs() > self.tol * (1.0 + self.y[i].abs()) {
                    converged = false;
                }
            }
            if converged {
                return true;
            }
        }
        false
    }

    /// One step of size `h` from `(t, x)`, in place; on failure `x` is unchanged.
    pub fn step<S: OdeSystem>(&mut self, sys: &mut S, t: f64, h: f64, x: &mut [f64]) -> Result<(), StepFailure> {
        self.step_from(sys, t, h, x, None)
    }

    /// [`TrapezoidStepper::step`], the right-hand side at `(t, x)` given where the caller
    /// has it already (bitwise the system's there).
    pub fn step_from<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
        x: &mut [f64],
        f0: Option<&[f64]>,
    ) -> Result<(), StepFailure> {
        assert_eq!(x.len(), self.n, "state length");
        match f0 {
            Some(f0) => self.f0.copy_from_slice(f0),
            None => {
                sys.rhs(t, x, &mut self.f0);
                self.counts[0] += 1;
            }
        }
        // Predictor: explicit Euler.
        for i in 0..self.n {
            self.y[i] = x[i] + h * self.f0[i];
        }
        if !self.factor(sys, t, h, x) {
            return Err(StepFailure::Singular);
        }
        if !self.newton(sys, t + h, h, x) {
            // Fresh Jacobian at the current iterate, one more attempt.
            let y = std::mem::take(&mut self.y);
            let ok = self.factor(sys, t + h, h, &y);
            self.y = y;
            if !ok {
                return Err(StepFailure::Singular);
            }
            if !self.newton(sys, t + h, h, x) {
                return Err(StepFailure::NoConvergence);
            }
        }
        x.copy_from_slice(&self.y);
        Ok(())
    }
}

/// The fixed-step implicit trapezoidal rule on the grid `t0 + k·dt`.
#[derive(Clone, Debug)]
pub struct Trapezoid {
    /// Step \[s\].
    pub dt: f64,
    /// Output every `every` steps.
    pub every: usize,
    /// Split steps at breakpoints.
    pub step_onto_breakpoints: bool,
    /// Newton iteration cap per attempt.
    pub max_iter: usize,
}

impl Trapezoid {
    /// Step `dt` \[s\], output every step, cap 8 Newton iterations.
    pub fn new(dt: f64) -> Self {
        Trapezoid { dt, every: 1, step_onto_breakpoints: true, max_iter: 8 }
    }
}

impl Solver for Trapezoid {
    fn name(&self) -> &'static str {
        "trapezoid"
    }

    fn check_settings(&self, _dim: usize, t0: f64, t_end: f64) -> Result<(), SolverError> {
        crate::rk4::FixedGrid::new(self.dt, self.every, t0, t_end).map(|_| ())
    }

    fn solve<S: OdeSystem, O: Observer>(
        &mut self,
        sys: &mut S,
        t0: f64,
        t_end: f64,
        x: &mut [f64],
        observer: &mut O,
    ) -> Result<SolverStats, SolverError> {
        let start = Instant::now();
        let mut stepper = TrapezoidStepper::new(x.len());
        stepper.max_iter = self.max_iter;
        let mut steps = 0u64;
        let grid = crate::rk4::FixedGrid::new(self.dt, self.every, t0, t_end)?;
        let result = grid.run(sys, x, observer, self.step_onto_breakpoints, |sys, s, h, x, f0| {
            steps += 1;
            stepper.step_from(sys, s, h, x, f0).map_err(|f| {
                let why = match f {
                    StepFailure::Singular => "the Newton matrix I − h/2·J is singular",
                    StepFailure::NoConvergence => "Newton did not converge (step too large for this nonlinearity?)",
                };
                why.to_string()
            })
        });
        result?;
        sys.set_segment(None);
        Ok(SolverStats {
            steps,
            rhs_evals: stepper.counts[0],
            jac_evals: stepper.counts[1],
            lu_factorizations: stepper.counts[2],
            wall_time: start.elapsed(),
            ..SolverStats::default()
        })
    }
}
