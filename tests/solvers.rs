//! One generic test: every solver on every vehicle, on the reference case and on a
//! linear case with an exact solution, each checked within a bound tied to its
//! tolerance (adaptive) or to its own step-halving error estimate (fixed step).

use crate::common;

use jounce::mbd::Model;
use jounce::solvers::{Adaptive, Atol, Method, ModelSystem, Rk4, Solver, SolverStats, Trapezoid};
use jounce::vehicles::spec::{DamperSpec, KinematicsSpec, ProfileSpec};
use jounce::vehicles::{reference_case, Axle, Layout, VehicleSpec};
use nalgebra::DMatrix;

/// Global error bound, in local tolerances (see `check`).
const K_TOL: f64 = 2000.0;

/// Output grid of every comparison \[s\].
const GRID: f64 = 1e-2;

#[derive(Clone, Copy, Debug)]
enum Kind {
    Rk4(f64),
    Trapezoid(f64),
    Adaptive(Method, f64),
}

fn solvers() -> Vec<Kind> {
    let mut v = vec![Kind::Rk4(1e-3), Kind::Trapezoid(1e-3)];
    for m in [Method::Tsit45, Method::Bdf, Method::Esdirk34, Method::TrBdf2] {
        for rtol in [1e-6, 1e-9] {
            v.push(Kind::Adaptive(m, rtol));
        }
    }
    v
}

/// States on the grid, integrating from `x0` over `[0, t_end]`.
fn run(model: &Model, kind: Kind, x0: &[f64], t_end: f64) -> (Vec<Vec<f64>>, SolverStats) {
    let mut x = x0.to_vec();
    let mut sys = ModelSystem::new(model);
    let mut rows = vec![];
    let mut obs = |_t: f64, x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        rows.push(x.to_vec());
        Ok(())
    };
    let stats = match kind {
        Kind::Rk4(dt) => {
            Rk4::new(dt).with_every((GRID / dt).round() as usize).solve(&mut sys, 0.0, t_end, &mut x, &mut obs)
        }
        Kind::Trapezoid(dt) => {
            let mut s = Trapezoid::new(dt);
            s.every = (GRID / dt).round() as usize;
            s.solve(&mut sys, 0.0, t_end, &mut x, &mut obs)
        }
        Kind::Adaptive(m, rtol) => {
            let mut s = Adaptive::new(m);
            s.rtol = rtol;
            s.atol = Atol::Scalar(1e-2 * rtol);
            s.dt_out = GRID;
            s.solve(&mut sys, 0.0, t_end, &mut x, &mut obs)
        }
    }
    .unwrap_or_else(|e| panic!("{kind:?}: {e}"));
    (rows, stats)
}

/// Largest error per state over the run, and the largest |x| per state.
fn errors(a: &[Vec<f64>], reference: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
    assert_eq!(a.len(), reference.len());
    let n = reference[0].len();
    let mut err = vec![0.0f64; n];
    let mut peak = vec![0.0f64; n];
    for (x, r) in a.iter().zip(reference) {
        for i in 0..n {
            err[i] = err[i].max((x[i] - r[i]).abs());
            peak[i] = peak[i].max(r[i].abs());
        }
    }
    (err, peak)
}

/// Checks one solver against a reference solution; returns the figure of merit.
fn check(model: &Model, kind: Kind, x0: &[f64], t_end: f64, reference: &[Vec<f64>], case: &str) -> f64 {
    let (rows, _) = run(model, kind, x0, t_end);
    let (err, peak) = errors(&rows, reference);
    match kind {
        Kind::Adaptive(_, rtol) => {
            // Global error within K local tolerances of each state's scale. The solvers
            // control the error per step; over a 2–5 s run the global error is the sum
            // of thousands of local ones, and the low-order methods (TR-BDF2) are the
            // least tolerance-proportional: measured ratios run from 0.5 (TSIT45) to
            // ~700 (TR-BDF2 at 1e-9). K = 2000 keeps a margin and still fails a solver
            // that misses its tolerance by a decade at 1e-9 (negative control: 1e5).
            let ratio = (0..err.len()).map(|i| err[i] / (rtol * peak[i] + 1e-2 * rtol)).fold(0.0, f64::max);
            assert!(ratio < K_TOL, "{case} {kind:?}: error {ratio:.1} tolerances");
            ratio
        }
        Kind::Rk4(dt) | Kind::Trapezoid(dt) => {
            // Richardson: for a method of order p, err(h) ≈ |x_h − x_{h/2}|·2^p/(2^p − 1),
            // at most 1.33x the step-halving difference; 3x allows pre-asymptotic
            // behaviour at the kinks of the reference case.
            let half = match kind {
                Kind::Rk4(_) => Kind::Rk4(dt / 2.0),
                _ => Kind::Trapezoid(dt / 2.0),
            };
            let (rows_half, _) = run(model, half, x0, t_end);
            let (diff, _) = errors(&rows, &rows_half);
            for i in 0..err.len() {
                assert!(
                    err[i] <= 3.0 * diff[i] + 1e-13,
                    "{case} {kind:?}: state {i}: error {:e}, estimate {:e}",
                    err[i],
                    diff[i]
                );
            }
            err.iter().fold(0.0, |m: f64, e| m.max(*e))
        }
    }
}

fn layouts() -> [Layout; 3] {
    [Layout::Quarter(Axle::Front), Layout::Bicycle, Layout::Full]
}

/// A linear car: small-angle kinematics, linear dampers, no bump stops, a flat road.
fn linear_spec() -> VehicleSpec {
    let mut s = reference_case();
    s.body.kinematics = KinematicsSpec::SmallAngle;
    for c in [&mut s.front, &mut s.rear] {
        c.damper = DamperSpec::Linear { c: 1500.0 };
        c.bumper_jounce = None;
        c.bumper_rebound = None;
        c.antiroll = Some(5000.0);
    }
    s.road.left = ProfileSpec::Flat {};
    s
}

#[test]
fn every_solver_on_every_vehicle_against_the_exact_linear_solution() {
    for layout in layouts() {
        let m = common::model(&linear_spec(), layout);
        let n = m.nstates();
        let xs = m.static_state();
        // A kick: 1 cm heave, 10 mrad pitch and roll, 0.2 m/s wheel velocities. Small
        // enough that no tire leaves the road (the tire is linear while in contact).
        let mut d0 = vec![0.0; n];
        d0[0] = 0.01;
        for i in 1..m.ndof() {
            d0[i] = if i < 3 && layout != Layout::Quarter(Axle::Front) { 0.01 } else { 0.0 };
            d0[m.ndof() + i] = 0.2;
        }
        if layout == Layout::Bicycle {
            d0[2] = 0.0; // the bicycle has no roll: coordinate 2 is the front wheel
        }
        let x0: Vec<f64> = xs.iter().zip(&d0).map(|(a, b)| a + b).collect();
        // Exact: ẋ = A·(x − x_s) for the linear model, A its (constant) Jacobian.
        let mut jac = vec![0.0; n * n];
        m.jacobian(&mut m.workspace(), 0.0, &x0, &mut jac);
        let a = DMatrix::from_column_slice(n, n, &jac);
        let t_end = 2.0;
        let steps = (t_end / GRID).round() as usize;
        let reference: Vec<Vec<f64>> = (0..=steps)
            .map(|k| {
                let e = (&a * (k as f64 * GRID)).exp() * DMatrix::from_column_slice(n, 1, &d0);
                (0..n).map(|i| xs[i] + e[i]).collect()
            })
            .collect();
        for kind in solvers() {
            let merit = check(&m, kind, &x0, t_end, &reference, "linear");
            eprintln!("linear {layout:?} {kind:?}: {merit:.3e}");
        }
    }
}

#[test]
fn every_solver_on_every_vehicle_on_the_reference_case() {
    for layout in layouts() {
        let m = common::model(&reference_case(), layout);
        let x0 = m.static_state();
        let t_end = 5.0;
        // Tight solution: RK4 at 1/64 ms on the breakpoints; its error, extrapolated from
        // the measured convergence (9e-9 m at 1 ms, order ≥ 2.4), is below 5e-13 m.
        let (reference, _) = run(&m, Kind::Rk4(1e-3 / 64.0), &x0, t_end);
        for kind in solvers() {
            let merit = check(&m, kind, &x0, t_end, &reference, "reference");
            eprintln!("reference {layout:?} {kind:?}: {merit:.3e}");
        }
    }
}

#[test]
fn negative_control_a_loose_solver_fails_the_tight_bound() {
    // BDF run at rtol 1e-6 but judged as if asked for 1e-9: the check must refuse it.
    let m = common::model(&reference_case(), Layout::Bicycle);
    let x0 = m.static_state();
    let (reference, _) = run(&m, Kind::Rk4(1e-3 / 64.0), &x0, 2.0);
    let (rows, _) = run(&m, Kind::Adaptive(Method::Bdf, 1e-6), &x0, 2.0);
    let (err, peak) = errors(&rows, &reference);
    let rtol = 1e-9;
    let ratio = (0..err.len()).map(|i| err[i] / (rtol * peak[i] + 1e-2 * rtol)).fold(0.0, f64::max);
    assert!(ratio > K_TOL, "{ratio}");
}

/// A fixed-step run whose observer hands back the right-hand side it evaluated for an
/// output row (`Observer::derivative`, what `Trace::record`'s rows do) starts the next
/// step from it instead of evaluating it again: the states are bit for bit those of the
/// same run with an observer that hands back nothing, for RK4 and the trapezoid, with
/// rows every step and every third, on cars with breakpoints (the rear axle's sine
/// start), controllers (skyhook valves sampled at 500 Hz), every law kind, a sampled
/// ISO 8608 road, compiled and evaluated; and the evaluations saved are counted.
#[test]
fn a_rows_derivative_starts_the_next_step_bit_for_bit() {
    let mut iso = reference_case();
    iso.road.left = ProfileSpec::iso8608_class("C", 200.0, 5);
    iso.road.right = Some(ProfileSpec::Iso8608Parallel { track_width: None });
    let cars = [
        ("bicycle", reference_case(), Layout::Bicycle, true),
        ("bicycle, evaluated", reference_case(), Layout::Bicycle, false),
        ("full car, skyhook", common::skyhook_car(500.0), Layout::Full, true),
        ("every law", common::every_law_spec(KinematicsSpec::Exact), Layout::Full, false),
        ("full car, ISO 8608 C", iso, Layout::Full, true),
    ];
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for (label, spec, layout, compiled) in cars {
        let model = common::model(&spec, layout).model;
        if compiled {
            jounce_jit::compile(&model);
        }
        for every in [1, 3] {
            for trapezoid in [false, true] {
                let t_end = 2.0;
                let mut rk4 = Rk4::new(1e-3).with_every(every);
                let mut tr = Trapezoid::new(1e-3);
                tr.every = every;
                let trace = if trapezoid {
                    jounce::solvers::Trace::record(&model, &mut tr, t_end).unwrap()
                } else {
                    jounce::solvers::Trace::record(&model, &mut rk4, t_end).unwrap()
                };
                // The same run, its observer a closure keeping the states (no derivative).
                let mut states = vec![];
                let mut x = model.static_state();
                let mut sys = ModelSystem::new(&model);
                let mut keep = |_t: f64, x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
                    states.push(x.to_vec());
                    Ok(())
                };
                let plain = if trapezoid {
                    tr.solve(&mut sys, 0.0, t_end, &mut x, &mut keep).unwrap()
                } else {
                    rk4.solve(&mut sys, 0.0, t_end, &mut x, &mut keep).unwrap()
                };
                let what = format!("{label}, every {every}, {}", if trapezoid { "trapezoid" } else { "rk4" });
                assert_eq!(states.len(), trace.states.len(), "{what}");
                for (k, (a, b)) in states.iter().zip(&trace.states).enumerate() {
                    assert_eq!(bits(a), bits(b), "{what}: row {k}");
                }
                // A row's derivative saves one evaluation of the step it starts: every
                // row but the last, less the steps that start at a breakpoint (the rear
                // axle's sine start; the skyhook's samples, every other millisecond,
                // are breakpoints too: half of its rows).
                let saved = plain.rhs_evals - trace.stats.rhs_evals;
                let rows = (trace.states.len() - 1) as u64;
                let least = if label.contains("skyhook") { rows / 2 - 1 } else { rows - 2 };
                assert!(saved >= least && saved <= rows, "{what}: saved {saved} for {rows} rows");
            }
        }
    }
}

/// The negative control of the test above: an observer that hands back a derivative a
/// part in 1e12 off moves the run (the driver uses what it is given), and one that hands
/// back another time's is not used.
#[test]
fn a_derivative_handed_back_is_used_only_at_its_time() {
    struct Off {
        model: Model,
        ws: jounce::mbd::Workspace,
        dx: Vec<f64>,
        t: f64,
        shift: f64,
        scale: f64,
        last: Vec<f64>,
    }
    impl jounce::solvers::Observer for Off {
        fn observe(&mut self, t: f64, x: &[f64]) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
            self.model.rhs(&mut self.ws, t, x, &mut self.dx);
            self.dx.iter_mut().for_each(|d| *d *= self.scale);
            self.t = t + self.shift;
            self.last = x.to_vec();
            Ok(())
        }
        fn derivative(&self) -> Option<(f64, &[f64])> {
            Some((self.t, &self.dx))
        }
    }
    let run = |shift: f64, scale: f64| {
        let model = common::model(&reference_case(), Layout::Bicycle).model;
        let ws = model.workspace();
        let n = model.nstates();
        let mut obs = Off { model, ws, dx: vec![0.0; n], t: 0.0, shift, scale, last: vec![] };
        let model = common::model(&reference_case(), Layout::Bicycle).model;
        let mut sys = ModelSystem::new(&model);
        let mut x = model.static_state();
        Rk4::new(1e-3).solve(&mut sys, 0.0, 1.0, &mut x, &mut obs).unwrap();
        x
    };
    let exact = run(0.0, 1.0);
    assert_ne!(run(0.0, 1.0 + 1e-12), exact, "a wrong derivative at the row's time is used");
    assert_eq!(run(1e-3, 1.0 + 1e-12), exact, "a derivative of another time is not");
}
