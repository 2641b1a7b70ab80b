//! The classical fixed-step Runge–Kutta method of order 4, with breakpoint stepping.

use std::time::Instant;

use crate::{Observer, OdeSystem, Solver, SolverError, SolverStats};

/// The work buffers of one RK4 step; [`Rk4Stepper::step`] does not allocate.
#[derive(Clone, Debug)]
pub struct Rk4Stepper {
    /// `k1, k2, k3, k4` and the stage state, `dim` each, in one buffer: what a system's
    /// own step ([`OdeSystem::rk4_step`]) is handed.
    k: Vec<f64>,
    dim: usize,
}

impl Rk4Stepper {
    /// Buffers for a state of length `dim`.
    pub fn new(dim: usize) -> Self {
        Rk4Stepper { k: vec![0.0; 5 * dim], dim }
    }

    /// One step of size `h` from `(t, x)`, in place. Does not allocate.
    #[inline]
    pub fn step<S: OdeSystem>(&mut self, sys: &mut S, t: f64, h: f64, x: &mut [f64]) {
        self.step_from(sys, t, h, x, None);
    }

    /// [`Rk4Stepper::step`], its first stage `k1` given where the caller has the
    /// right-hand side at `(t, x)` already (bitwise the system's there).
    ///
    /// A system with a step of its own ([`OdeSystem::rk4_step`]: a compiled model's) runs
    /// it, bitwise these stages in one call; otherwise the stages run here.
    #[inline]
    pub fn step_from<S: OdeSystem>(&mut self, sys: &mut S, t: f64, h: f64, x: &mut [f64], k1: Option<&[f64]>) {
        assert_eq!(x.len(), self.dim, "state length");
        let n = self.dim;
        let given = k1.is_some();
        if let Some(k1) = k1 {
            self.k[..n].copy_from_slice(k1);
        }
        // The step's weights and stage times, computed here once for both the stages
        // below and a system's own step.
        let c = [0.5 * h, h, h / 6.0, t, t + 0.5 * h, t + h];
        if sys.rk4_step(&c, x, given, &mut self.k) {
            return;
        }
        let [half, h, w, t, t_mid, t_end] = c;
        let (k1, rest) = self.k.split_at_mut(n);
        let (k2, rest) = rest.split_at_mut(n);
        let (k3, rest) = rest.split_at_mut(n);
        let (k4, tmp) = rest.split_at_mut(n);
        if !given {
            sys.rhs(t, x, k1);
        }
        stage(tmp, x, half, k1);
        sys.rhs(t_mid, tmp, k2);
        stage(tmp, x, half, k2);
        sys.rhs(t_mid, tmp, k3);
        stage(tmp, x, h, k3);
        sys.rhs(t_end, tmp, k4);
        update(x, w, k1, k2, k3, k4);
    }
}

/// The stage loops run over chunks of this many entries, each a fixed-length loop the
/// compiler turns into straight vector code; the remainder (`len % LANES`) runs scalar.
/// Indexed loops over run-time lengths stayed scalar; lanes of two were the fastest of
/// one, two and four (examples/rk4_loop.rs, alternated runs), by a few per cent.
const LANES: usize = 2;

/// `out = x + a·k`, entry by entry (the same operations in every lane).
#[inline]
fn stage(out: &mut [f64], x: &[f64], a: f64, k: &[f64]) {
    let n = out.len();
    let (oc, or) = out.as_chunks_mut::<LANES>();
    let (xc, xr) = x[..n].as_chunks::<LANES>();
    let (kc, kr) = k[..n].as_chunks::<LANES>();
    for ((o, x), k) in oc.iter_mut().zip(xc).zip(kc) {
        for j in 0..LANES {
            o[j] = x[j] + a * k[j];
        }
    }
    for ((o, x), k) in or.iter_mut().zip(xr).zip(kr) {
        *o = x + a * k;
    }
}

/// `x += w·(k1 + 2·(k2 + k3) + k4)`, entry by entry.
#[inline]
fn update(x: &mut [f64], w: f64, k1: &[f64], k2: &[f64], k3: &[f64], k4: &[f64]) {
    let n = x.len();
    let (xc, xr) = x.as_chunks_mut::<LANES>();
    let (c1, r1) = k1[..n].as_chunks::<LANES>();
    let (c2, r2) = k2[..n].as_chunks::<LANES>();
    let (c3, r3) = k3[..n].as_chunks::<LANES>();
    let (c4, r4) = k4[..n].as_chunks::<LANES>();
    for ((((x, k1), k2), k3), k4) in xc.iter_mut().zip(c1).zip(c2).zip(c3).zip(c4) {
        for j in 0..LANES {
            x[j] += w * (k1[j] + 2.0 * (k2[j] + k3[j]) + k4[j]);
        }
    }
    for ((((x, k1), k2), k3), k4) in xr.iter_mut().zip(r1).zip(r2).zip(r3).zip(r4) {
        *x += w * (k1 + 2.0 * (k2 + k3) + k4);
    }
}

/// Whether a state entry is sound: not NaN, and within [`BLOW_UP`] in magnitude (a NaN
/// compares false): the one test of a blown-up state, the fixed-step runs' and an FMU's.
#[inline]
pub fn sound(v: f64) -> bool {
    v.abs() <= BLOW_UP
}

/// Copies `x` into `save` and says whether every entry is [`sound`]. One pass without
/// early exit, in lanes, so it runs as vector code and is no `memcpy`.
#[inline]
fn keep(x: &[f64], save: &mut [f64]) -> bool {
    let n = x.len();
    let (xc, xr) = x.as_chunks::<LANES>();
    let (sc, sr) = save[..n].as_chunks_mut::<LANES>();
    let mut bad = [false; LANES];
    for (x, s) in xc.iter().zip(sc) {
        *s = *x;
        for j in 0..LANES {
            bad[j] |= !sound(x[j]);
        }
    }
    let mut tail = false;
    for (x, s) in xr.iter().zip(sr) {
        *s = *x;
        tail |= !sound(*x);
    }
    !(tail || bad.iter().any(|&b| b))
}

/// Fixed-step RK4 on the grid `t0 + k·dt`, reporting every `every` steps.
///
/// With `step_onto_breakpoints` (the default) a grid step that contains a
/// breakpoint of the system is split there, and each piece is integrated on its
/// own smooth interval: the output grid stays uniform and the method keeps its
/// order across the kink.
#[derive(Clone, Debug)]
pub struct Rk4 {
    /// Step \[s\].
    pub dt: f64,
    /// Output every `every` steps (the last state is always reported).
    pub every: usize,
    /// Split steps at breakpoints.
    pub step_onto_breakpoints: bool,
}

impl Rk4 {
    /// RK4 with step `dt` \[s\], output every step, breakpoint stepping on.
    pub fn new(dt: f64) -> Self {
        Rk4 { dt, every: 1, step_onto_breakpoints: true }
    }

    /// The same, reporting every `every`-th step.
    pub fn with_every(mut self, every: usize) -> Self {
        self.every = every;
        self
    }
}

impl Solver for Rk4 {
    fn name(&self) -> &'static str {
        "rk4"
    }

    fn check_settings(&self, _dim: usize, t0: f64, t_end: f64) -> Result<(), SolverError> {
        FixedGrid::new(self.dt, self.every, t0, t_end).map(|_| ())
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
        let grid = FixedGrid::new(self.dt, self.every, t0, t_end)?;
        let mut stepper = Rk4Stepper::new(x.len());
        let mut steps = 0u64;
        let mut reused = 0u64;
        grid.run(sys, x, observer, self.step_onto_breakpoints, |sys, s, h, x, k1| {
            reused += u64::from(k1.is_some());
            stepper.step_from(sys, s, h, x, k1);
            steps += 1;
            Ok(())
        })?;
        Ok(SolverStats { steps, rhs_evals: 4 * steps - reused, wall_time: start.elapsed(), ..SolverStats::default() })
    }
}

/// A state entry beyond this magnitude (in the model's SI units: m, rad, m/s)
/// counts as blown up, like a NaN: an unstable fixed step grows without bound and
/// would otherwise run on for many steps before overflowing.
pub const BLOW_UP: f64 = 1e6;

/// Breakpoints within this fraction of a step of a grid point coincide with it: the
/// fixed-step grid's and the real-time stepper's (`RealTime::on_tracks`) one rule.
pub(crate) const BREAKPOINT_TOL: f64 = 1e-9;

/// The uniform grid `t0 + k·dt` of the fixed-step methods, with breakpoint stepping:
/// a grid step that contains a breakpoint of the system is split there, and each
/// piece is integrated on its own smooth interval, so the output grid stays uniform
/// and the method keeps its order across the kink.
pub(crate) struct FixedGrid {
    dt: f64,
    every: usize,
    t0: f64,
    t_end: f64,
    n_steps: u64,
}

impl FixedGrid {
    pub(crate) fn new(dt: f64, every: usize, t0: f64, t_end: f64) -> Result<Self, SolverError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SolverError::Settings(jounce_mbd::ParamError::new(
                "dt",
                dt.to_string(),
                "must be a positive number of seconds",
            )));
        }
        if every == 0 {
            return Err(SolverError::Settings(jounce_mbd::ParamError::new("every", "0", "must be at least 1")));
        }
        if !(t_end.is_finite() && t0.is_finite() && t_end > t0) {
            return Err(SolverError::Settings(jounce_mbd::ParamError::new(
                "t_end",
                t_end.to_string(),
                format!("must be a finite time after t0 = {t0} s"),
            )));
        }
        // A span within 1e-9 steps of a whole number of steps is that number.
        let n_steps = (((t_end - t0) / dt) - 1e-9).ceil().max(1.0) as u64;
        Ok(FixedGrid { dt, every, t0, t_end, n_steps })
    }

    /// Steps `x` over the grid with `step(sys, t, h, x)`, reporting to `observer`.
    /// A step that fails or leaves a non-finite state ends the run with the last
    /// good state in `x`.
    pub(crate) fn run<S, O, F>(
        &self,
        sys: &mut S,
        x: &mut [f64],
        observer: &mut O,
        breakpoints: bool,
        mut step: F,
    ) -> Result<(), SolverError>
    where
        S: OdeSystem,
        O: Observer,
        F: FnMut(&mut S, f64, f64, &mut [f64], Option<&[f64]>) -> Result<(), String>,
    {
        // The state at the start of the current grid step, kept in two buffers used in
        // turn: `keep` below checks a new state and saves it into the spare one in a
        // single pass. A `copy_from_slice` each step cost more than its work: the copy of
        // a short run-time length goes through `memcpy`, whose wide loads cannot take the
        // state from the step's narrow stores still in flight, and glibc's picks AVX-512
        // on machines that have it (docs/performance.md).
        let mut good = [x.to_vec(), x.to_vec()];
        let mut cur = 0;
        let bps = if breakpoints { crate::stops(sys, self.t0, self.t_end) } else { vec![] };
        let mut bp = 0;
        let emit =
            |obs: &mut O, t: f64, x: &[f64]| obs.observe(t, x).map_err(|source| SolverError::Observer { t, source });
        // The discrete part samples where the run stops, before the row there is seen.
        let sample = |sys: &mut S, obs: &mut O, t: f64, x: &[f64]| {
            if sys.sample(t, x) {
                obs.held(sys.held());
            }
        };
        sample(sys, observer, self.t0, x);
        emit(observer, self.t0, x)?;
        let tol = BREAKPOINT_TOL * self.dt;
        // The last row's derivative, copied out of the observer (which the breakpoints'
        // samples borrow again within the step).
        let mut hint = vec![0.0; x.len()];
        let mut to_output = self.every;
        for k in 0..self.n_steps {
            let a = self.t0 + k as f64 * self.dt;
            let b = if k + 1 == self.n_steps { self.t_end } else { self.t0 + (k + 1) as f64 * self.dt };
            let mut s = a;
            let mut outcome = Ok(());
            // The row at `a` evaluated the right-hand side there: the step's first stage,
            // where it is the same evaluation — the same time, and no breakpoint within
            // round-off of it (where the row's pointwise piece and the step's interval
            // could be told apart).
            let near = |t: f64| (t - a).abs() <= tol;
            let at_break = breakpoints
                && (bps.get(bp).is_some_and(|&t| near(t)) || bp.checked_sub(1).is_some_and(|i| near(bps[i])));
            let mut first = match observer.derivative() {
                Some((t, dx)) if t.to_bits() == a.to_bits() && !at_break => {
                    hint.copy_from_slice(dx);
                    Some(&hint[..])
                }
                _ => None,
            };
            if breakpoints {
                while bp < bps.len() && bps[bp] < b - tol && outcome.is_ok() {
                    let tb = bps[bp];
                    bp += 1;
                    if tb <= s + tol {
                        continue;
                    }
                    sys.set_segment(Some((s, tb)));
                    outcome = step(sys, s, tb - s, x, first.take());
                    s = tb;
                    if outcome.is_ok() {
                        sample(sys, observer, tb, x);
                    }
                }
                sys.set_segment(Some((s, b)));
            } else {
                sys.set_segment(None);
            }
            if outcome.is_ok() {
                outcome = step(sys, s, b - s, x, first.take());
            }
            if let Err(message) = outcome {
                let last_good = std::mem::take(&mut good[cur]);
                x.copy_from_slice(&last_good);
                sys.set_segment(None);
                return Err(SolverError::Failed { t: a, state: last_good, message });
            }
            if !keep(x, &mut good[cur ^ 1]) {
                let last_good = std::mem::take(&mut good[cur]);
                x.copy_from_slice(&last_good);
                sys.set_segment(None);
                return Err(SolverError::NonFinite { t_last_good: a, t_failed: b, state: last_good });
            }
            cur ^= 1;
            sample(sys, observer, b, x);
            // A countdown, not `(k + 1) % every`: a 64-bit division every step.
            to_output -= 1;
            if to_output == 0 || k + 1 == self.n_steps {
                observer.memo(sys.memo());
                emit(observer, b, x)?;
                to_output = self.every;
            }
        }
        sys.set_segment(None);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẋ = λx: one RK4 step multiplies by the degree-4 Taylor polynomial of e^{λh}.
    struct Exp(f64);
    impl OdeSystem for Exp {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
            dx[0] = self.0 * x[0];
        }
        fn jacobian(&mut self, _t: f64, _x: &[f64], jac: &mut [f64]) {
            jac[0] = self.0;
        }
    }

    /// ẋ = λx entry by entry, for states of any length.
    struct ExpN(f64, usize);
    impl OdeSystem for ExpN {
        fn dim(&self) -> usize {
            self.1
        }
        fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
            for (d, v) in dx.iter_mut().zip(x) {
                *d = self.0 * v;
            }
        }
        fn jacobian(&mut self, _t: f64, _x: &[f64], jac: &mut [f64]) {
            jac.fill(0.0);
            for i in 0..self.1 {
                jac[i * self.1 + i] = self.0;
            }
        }
    }

    #[test]
    fn one_step_is_the_fourth_order_taylor_polynomial() {
        let (l, h) = (-3.0, 0.1);
        let mut x = [1.0];
        Rk4Stepper::new(1).step(&mut Exp(l), 0.0, h, &mut x);
        let z: f64 = l * h;
        let p = 1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0;
        assert!((x[0] - p).abs() < 1e-15);
    }

    #[test]
    fn grid_output_and_bad_settings() {
        let mut times = vec![];
        let mut obs = |t: f64, _x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
            times.push(t);
            Ok(())
        };
        let mut solver = Rk4 { dt: 0.1, every: 2, step_onto_breakpoints: true };
        let mut x = [1.0];
        let stats = solver.solve(&mut Exp(-1.0), 0.0, 1.0, &mut x, &mut obs).unwrap();
        assert!(Rk4::new(-1.0).solve(&mut Exp(-1.0), 0.0, 1.0, &mut [1.0], &mut obs).is_err());
        assert!(Rk4::new(0.1).solve(&mut Exp(-1.0), 0.0, f64::NAN, &mut [1.0], &mut obs).is_err());
        assert_eq!(stats.steps, 10);
        assert_eq!(times.len(), 6);
        assert!((times[5] - 1.0).abs() < 1e-15);
        assert!((x[0] - (-1.0f64).exp()).abs() < 1e-6, "10 steps of 0.1: error ~ h^4/120 · 10");
    }

    #[test]
    fn instability_is_reported_not_returned_as_nan() {
        // λh = −300·0.1 = −30 is far outside RK4's stability interval (≈ −2.79).
        let mut x = [1.0];
        let mut obs = |_t: f64, _x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> { Ok(()) };
        let err = Rk4::new(0.1).solve(&mut Exp(-300.0), 0.0, 100.0, &mut x, &mut obs).unwrap_err();
        assert!(matches!(err, SolverError::NonFinite { .. }), "{err}");
        assert!(x[0].is_finite());
    }

    #[test]
    fn a_blow_up_hands_back_the_state_of_the_last_good_step() {
        // One step multiplies by R(−30) = 1 − 30 + 450 − 4500 + 33 750 = 29 671: the
        // state passes BLOW_UP = 1e6 at the second step (8.8e8), so t_last_good = 0.1 and
        // the state is that of a run that stops there, bitwise (the same operations).
        let mut obs = |_t: f64, _x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> { Ok(()) };
        // Three entries: whole lanes and a remainder in the stage loops and the check.
        let mut x = [1.0, -2.0, 0.5];
        let err = Rk4::new(0.1).solve(&mut ExpN(-300.0, 3), 0.0, 10.0, &mut x, &mut obs).unwrap_err();
        let SolverError::NonFinite { t_last_good, t_failed, state } = err else { panic!("{err}") };
        assert_eq!((t_last_good, t_failed), (0.1, 0.2));
        let mut one = [1.0, -2.0, 0.5];
        Rk4::new(0.1).solve(&mut ExpN(-300.0, 3), 0.0, 0.1, &mut one, &mut obs).unwrap();
        assert_eq!(state, one);
        assert_eq!(x, one, "the caller's state is the last good one too");
        assert!((one[0] / 29_671.0 - 1.0).abs() < 1e-12, "{}", one[0]);
    }
}
