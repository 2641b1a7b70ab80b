//! The trace-based and multi-model checks.

use jounce_mbd::{ElementChannel, Model, Quantity};
use jounce_solvers::balance::Balance;
use jounce_solvers::{Adaptive, Atol, Method, ModelSystem, OdeSystem, Rk4, Solver, Trace, Trapezoid};
use jounce_vehicles::spec::KinematicsSpec;
use jounce_vehicles::CarModel;
use jounce_vehicles::{build, Axle, Layout, VehicleSpec};

use crate::report::{CheckResult, Comparison};
use crate::runs::{run_failed, ValidationError};
pub use crate::variants::{conservative, smooth};

/// Check 1 — force balance per body coordinate, the paper's Figs. 7–8: `M·q̈ + h + m·g`
/// against the sum of recorded element forces along their directions, from the
/// recorded channels of `trace`; the residual relative to the peak generalized force.
pub fn force_balance(model: &Model, trace: &Trace) -> CheckResult {
    let b = Balance::of(model, trace);
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for (lhs, sum) in b.inertial.iter().zip(&b.applied) {
        for k in 0..lhs.len() {
            worst = worst.max((lhs[k] + b.weight[k] - sum[k]).abs());
            scale = scale.max(sum[k].abs());
        }
    }
    CheckResult::at_most(
        "force-balance",
        "every body's inertial force equals the sum of the recorded element forces acting on it",
        worst / scale,
        1e-10,
        "round-off: sums of ~10 recorded forces of 1e2–1e4 N, each exact to ~1e-16 relative; a 1 % mass error gives ~1e-2",
        "rel",
    )
}

/// Check 2 — damping-law consistency, the paper's Fig. 11: every recorded damper
/// (rate, force) point lies on the configured law; one result per damper.
pub fn damping_law(car: &CarModel, trace: &Trace) -> Vec<CheckResult> {
    let model = &car.model;
    let mut out = vec![];
    for corner in &car.handles.corners {
        let id = corner.damper;
        let name = model.element_name(id);
        let ch = |q| model.element_channel(id, q).expect("every element records its deflection, rate and force");
        let (ci, cd, cf) = (ch(ElementChannel::Rate), ch(ElementChannel::Deflection), ch(ElementChannel::Force));
        let (mut worst, mut peak) = (0.0f64, 0.0f64);
        let (mut compression, mut rebound) = (0, 0);
        let mut fastest = 0.0f64;
        for row in &trace.rows {
            let v = row[ci];
            let e = row[cd] + model.static_extension(id);
            let f = row[cf] + model.static_force(id);
            worst = worst.max((f - model.law_eval(id, e, v).force).abs());
            peak = peak.max(f.abs());
            compression += usize::from(v < 0.0);
            rebound += usize::from(v > 0.0);
            fastest = fastest.max(v.abs());
        }
        let claim =
            "every recorded damper force equals the configured law at the recorded rate, in compression and rebound";
        if fastest <= jounce_mbd::control::REST_VELOCITY {
            out.push(CheckResult::not_applicable(
                &format!("damping-law/{name}"),
                claim,
                &format!("the damper never strokes in the reference run (|rate| ≤ {fastest:.1e} m/s, round-off): the road does not move the car in 0-5 s"),
            ));
            continue;
        }
        let mut r = CheckResult::at_most(
            &format!("damping-law/{name}"),
            claim,
            worst / peak.max(1e-300),
            1e-12,
            "the recorded force and rate are printed at full precision; any law difference (damping ×1.1) gives ~0.1",
            "rel",
        );
        // A law check on one side only proves nothing about the other.
        if compression == 0 || rebound == 0 {
            r = r.fail();
            r.note = "the run did not visit both compression and rebound".into();
        }
        out.push(r);
    }
    out
}

/// Largest difference between matching channels of two traces, each relative to
/// the peak of the reference channel; `pairs` maps (a name, b name, factor on a).
pub fn trace_residual(a: &Trace, b: &Trace, pairs: &[(String, String, f64)]) -> f64 {
    let mut worst = 0.0f64;
    for (na, nb, fac) in pairs {
        let ca = a.column(na);
        let cb = b.column(nb);
        let scale = peak(&cb).max(1e-300);
        let d = ca.iter().zip(&cb).fold(0.0f64, |m, (x, y)| m.max((fac * x - y).abs()));
        worst = worst.max(d / scale);
    }
    worst
}

/// Channel pairs full car → bicycle: body channels directly, each corner against its
/// axle (forces ×2: the bicycle lumps two corners).
pub fn full_to_bicycle_pairs(bicycle: &Model) -> Vec<(String, String, f64)> {
    let mut pairs = vec![];
    for c in bicycle.channels() {
        let name = &c.name;
        if name == "t" || name.starts_with("road.") {
            continue;
        }
        if name.starts_with("body.") {
            pairs.push((name.clone(), name.clone(), 1.0));
            continue;
        }
        for side in ["left", "right"] {
            let full =
                name.replacen(".front", &format!(".front_{side}"), 1).replacen(".rear", &format!(".rear_{side}"), 1);
            let factor = if matches!(c.quantity, Quantity::Force(_) | Quantity::Load(_)) { 2.0 } else { 1.0 };
            pairs.push((full, name.clone(), factor));
        }
    }
    pairs
}

/// A run of a model to a time, by some solver.
type Run = Box<dyn Fn(&Model, f64) -> Result<Trace, ValidationError>>;
/// A run at a given step.
type RunAt = Box<dyn FnMut(&Model, f64) -> Result<Trace, ValidationError>>;

fn solver_runs() -> Vec<(&'static str, Run)> {
    let adaptive = |m: Method| {
        move |model: &Model, t: f64| {
            let mut s = Adaptive::new(m);
            s.rtol = 1e-8;
            s.atol = Atol::Scalar(1e-10);
            Trace::record(model, &mut s, t).map_err(run_failed("adaptive run"))
        }
    };
    vec![
        ("rk4", Box::new(|m: &Model, t: f64| Ok(crate::runs::stable_rk4(m, 1e-3, t)?.0))),
        (
            "trapezoid",
            Box::new(|m: &Model, t: f64| {
                Trace::record(m, &mut Trapezoid::new(1e-3), t).map_err(run_failed("trapezoid run"))
            }),
        ),
        ("tsit45", Box::new(adaptive(Method::Tsit45))),
        ("bdf", Box::new(adaptive(Method::Bdf))),
        ("esdirk34", Box::new(adaptive(Method::Esdirk34))),
        ("trbdf2", Box::new(adaptive(Method::TrBdf2))),
    ]
}

/// Check 3 — equivalences. For the full car and the bicycle: the symmetric full car
/// reproduces the bicycle, for every solver. For the quarter car: with dynamic index 1
/// (I_yy = M·a·b) the bicycle is two independent quarter cars, to round-off with
/// small-angle kinematics and to O(α²) with exact ones.
pub fn equivalence(spec: &VehicleSpec, layout: Layout) -> Result<Vec<CheckResult>, ValidationError> {
    let mut out = vec![];
    match layout {
        Layout::Full | Layout::Bicycle => {
            let mut sym = spec.clone();
            sym.road.right = None;
            let full = build(&sym, Layout::Full)?;
            let bike = build(&sym, Layout::Bicycle)?;
            let pairs = full_to_bicycle_pairs(&bike);
            for (name, run) in solver_runs() {
                let r = trace_residual(&run(&full, 2.0)?, &run(&bike, 2.0)?, &pairs);
                let (tol, reason) = if matches!(name, "rk4" | "trapezoid") {
                    (1e-6, "same steps on both models: round-off only, relative to each channel's peak (6e-15 on the reference case; up to 1.6e-8 on the stiff preset with tables and bars, where round-off of ~0.1 m absolute positions is read against bushing deflections of ~1e-6 m); an asymmetry gives O(1)")
                } else {
                    (1e-3, "adaptive steps differ (the full car has more states in the error norm); relative to each channel's peak at rtol 1e-8: 2e-6 on the reference case, 5e-5 on the stiff preset and 1.7e-4 with tables and bars, largest in the tiny bushing channels; an asymmetry gives O(1)")
                };
                out.push(CheckResult::at_most(
                    &format!("equivalence/full-bicycle/{name}"),
                    "the left–right symmetric full car reproduces the bicycle (body, every wheel, forces per corner ×2)",
                    r,
                    tol,
                    reason,
                    "rel",
                ));
            }
        }
        Layout::Quarter(_) => {
            // The static pitch a load case gives the body adds to the run's ~0.02 rad.
            let ps = build(spec, Layout::Bicycle)?.q_static()[1].abs();
            let alpha = 0.02 + ps;
            let exact = format!(
                "exact kinematics couple at O(α²): α ≤ 0.02 rad in the run{}, α² = {:.1e}, with a factor 5 of margin",
                if ps > 0.0 { format!(" plus {ps:.4} rad static") } else { String::new() },
                alpha * alpha
            );
            for (kin, tol, reason) in [
                (
                    KinematicsSpec::SmallAngle,
                    1e-8,
                    "small-angle kinematics decouple exactly; round-off, amplified where dampers and tires switch branch (measured 8e-10)".to_string(),
                ),
                (KinematicsSpec::Exact, 5.0 * alpha * alpha, exact),
            ] {
                let r = index_one_residual(spec, kin, 1.0)?;
                out.push(CheckResult::at_most(
                    &format!("equivalence/index-one/{kin:?}").to_lowercase(),
                    "with I_yy = M·a·b the bicycle is two independent quarter cars (body points and wheels)",
                    r,
                    tol,
                    &reason,
                    "rel",
                ));
            }
        }
    }
    Ok(out)
}

/// Residual between the index-one bicycle (I_yy = factor·M·a·b) and the two quarter cars.
pub fn index_one_residual(spec: &VehicleSpec, kin: KinematicsSpec, factor: f64) -> Result<f64, ValidationError> {
    let (a0, b0) = spec.body.geometry()?;
    let mut s = spec.clone();
    s.road.right = None;
    s.body.kinematics = kin;
    // About the combined CG of what the body carries (a load case moves it): arms a, b
    // from there, and the body's own I_yy set so that the total is factor·M·a·b.
    let mp = s.loaded_mass_properties()?;
    let (a, b) = (a0 - mp.cx, b0 + mp.cx);
    let carried = mp.i_yy - s.body.i_yy;
    s.body.i_yy = factor * mp.mass * a * b - carried;
    let bike = build(&s, Layout::Bicycle)?;
    let (tb, dt) = crate::runs::stable_rk4(&bike, 1e-3, 5.0)?;
    let z = tb.column("body.z");
    let p = tb.column("body.pitch");
    let ps = bike.q_static()[1];
    let mut worst = 0.0f64;
    for (axle, arm) in [(Axle::Front, a), (Axle::Rear, -b)] {
        let q = build(&s, Layout::Quarter(axle))?;
        let tq = Trace::record(&q, &mut Rk4::new(dt).with_every((1e-3 / dt).round() as usize), 5.0)
            .map_err(run_failed("quarter run"))?;
        let zq = tq.column("body.z");
        // Body point deviation from static: z + x·sin α (exact) or z + x·α (small angle).
        let point: Vec<f64> = z
            .iter()
            .zip(&p)
            .map(|(z, p)| match kin {
                KinematicsSpec::Exact => z + arm * ((p + ps).sin() - ps.sin()),
                KinematicsSpec::SmallAngle => z + arm * p,
            })
            .collect();
        let scale = peak(&zq);
        let d = point.iter().zip(&zq).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        worst = worst.max(d / scale);
        // The axle's wheel in each model, by its handle.
        let wheel = |car: &CarModel| {
            let c = car.handles.corner(axle.name()).expect("the bicycle and the quarter car have this axle");
            car.channels()[car.body_channel(c.wheel, 0, 0).expect("a wheel records its z")].name.clone()
        };
        let (wb, wq) = (tb.column(&wheel(&bike)), tq.column(&wheel(&q)));
        let scale = peak(&wq);
        worst = worst.max(wb.iter().zip(&wq).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale);
    }
    Ok(worst)
}

/// The static state kicked by velocities small enough that no tire leaves the road:
/// heave 0.05 m/s, pitch 0.2 rad/s, roll 0.5 rad/s (where the body has them).
pub fn kicked(model: &Model) -> Vec<f64> {
    let mut x = model.static_state();
    let n = model.ndof();
    if let Some((id, _, body)) = model.bodies().next() {
        let o = model.body_offset(id);
        for (k, v) in [0.05, 0.2, 0.5].iter().enumerate().take(body.ndof()) {
            x[n + o + k] = *v;
        }
    }
    x
}

/// Largest |E(t) − E(0)| over 2 s relative to the initial kinetic energy, integrating
/// `sys` (the model itself, or a perturbed system for a negative control) with RK4
/// at 0.1 ms and booking the energy with `model`.
pub fn energy_drift<S: OdeSystem>(model: &Model, sys: &mut S) -> Result<f64, ValidationError> {
    let x0 = kicked(model);
    let mut ws = model.workspace();
    let e0 = model.energy(&mut ws, 0.0, &x0);
    let mut worst = 0.0f64;
    let mut x = x0;
    let mut obs = |t: f64, x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        worst = worst.max((model.energy(&mut ws, t, x).total() - e0.total()).abs());
        Ok(())
    };
    Rk4::new(conservative_dt(model)).solve(sys, 0.0, 2.0, &mut x, &mut obs).map_err(run_failed("conservative run"))?;
    Ok(worst / e0.kinetic)
}

/// The step of the energy runs: 0.1 ms, or 0.05/|λ|max for a model with a faster mode
/// (the stiff preset's top mounts), so that every mode is resolved (|λ|·dt ≤ 0.05).
pub fn conservative_dt(model: &Model) -> f64 {
    let fastest =
        jounce_linear::modes(model).iter().map(|m| 2.0 * std::f64::consts::PI * m.frequency_hz).fold(0.0, f64::max);
    if fastest > 0.0 {
        (0.05 / fastest).min(1e-4)
    } else {
        1e-4
    }
}

/// Check 4a — undamped and unforced, the energy is conserved to the integrator's accuracy.
pub fn energy_conservation(spec: &VehicleSpec, layout: Layout) -> Result<CheckResult, ValidationError> {
    let model = build(&conservative(spec), layout)?;
    let d = energy_drift(&model, &mut ModelSystem::new(&model))?;
    // RK4 loses 1 − |R(iθ)|² ≈ θ⁶/72 of a mode's energy per step (θ = ω·dt); over N steps
    // of the fastest mode that bounds the drift. Ten times that bound (and at least 1e-9):
    // 1e-9 on the reference case (measured 3e-13), where a missing velocity term gives 1e-4.
    let dt = conservative_dt(&model);
    let fastest =
        jounce_linear::modes(&model).iter().map(|m| 2.0 * std::f64::consts::PI * m.frequency_hz).fold(0.0, f64::max);
    let theta = fastest * dt;
    let bound = (10.0 * (2.0 / dt) * theta.powi(6) / 72.0).max(1e-9);
    Ok(CheckResult::at_most(
        "energy/conservation",
        "without damping and road input, kinetic + gravitational + elastic energy stays constant",
        d,
        bound,
        "10× RK4's energy loss over the run, N·θ⁶/72 with θ = ω_max·dt (dt = min(0.1 ms, 0.05/ω_max)), at least 1e-9; a missing velocity term gives ~1e-4 on the reference case",
        "rel",
    ))
}

/// A model with its energy books as two extra states: the net power into it
/// (road power − k·dissipation + the actuators' power) and the dissipation alone, integrated by the same
/// solver as the motion, so the books share the integrator's accuracy even across
/// the kinks of bump stops and tire lift-off.
struct Books<'m> {
    inner: ModelSystem<'m>,
    ws: jounce_mbd::Workspace,
    factor: f64,
    /// What the actuators' work is booked at (1: as it is).
    actuator_factor: f64,
}

impl OdeSystem for Books<'_> {
    fn dim(&self) -> usize {
        self.inner.dim() + 2
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        let n = self.inner.dim();
        self.inner.rhs(t, &x[..n], &mut dx[..n]);
        self.ws.clone_from(&self.inner.ws);
        let e = self.inner.model.energy(&mut self.ws, t, &x[..n]);
        dx[n] = e.road_power - self.factor * e.dissipation + self.actuator_factor * e.actuator_power;
        dx[n + 1] = e.dissipation;
    }
    fn jacobian(&mut self, _t: f64, _x: &[f64], jac: &mut [f64]) {
        jac.iter_mut().for_each(|v| *v = f64::NAN); // RK4 only
    }
    fn set_segment(&mut self, segment: Option<(f64, f64)>) {
        self.inner.set_segment(segment);
    }
    fn breakpoints(&self) -> &[f64] {
        self.inner.breakpoints()
    }
    // The controllers sample the motion's state; the books are not an input of theirs.
    fn sample_periods(&self) -> &[f64] {
        self.inner.sample_periods()
    }
    fn sample(&mut self, t: f64, x: &[f64]) -> bool {
        let n = self.inner.dim();
        self.inner.sample(t, &x[..n])
    }
    fn held(&self) -> &[f64] {
        self.inner.held()
    }
    // The motion's switches, so that an event-locating solver restarts the books there too.
    fn n_switches(&self) -> usize {
        self.inner.n_switches()
    }
    fn switches(&mut self, t: f64, x: &[f64], out: &mut [f64]) {
        let n = self.inner.dim();
        self.inner.switches(t, &x[..n], out);
    }
    fn switch_name(&self, k: usize) -> String {
        self.inner.switch_name(k)
    }
}

/// |ΔE − ∫ net power| over ∫ dissipation at the end of a run whose books are `x[n..]`.
fn books_residual(model: &Model, t_end: f64, x: &[f64]) -> f64 {
    let n = model.nstates();
    let mut ws = model.workspace();
    let e0 = model.energy(&mut ws, 0.0, &model.static_state()).total();
    let e1 = model.energy(&mut ws, t_end, &x[..n]).total();
    (e1 - e0 - x[n]).abs() / x[n + 1]
}

/// As [`energy_balance_residual`], with the books and the motion integrated by
/// TSIT45 at rtol 1e-11 with state events located, so every switch (a bump stop, a
/// tire leaving the road, a stroke-stepped damper's hole edge) is a restart rather
/// than a kink inside a step: the books then close to the tolerance, where RK4 across
/// a force step loses its order.
pub fn energy_balance_residual_located(
    model: &Model,
    t_end: f64,
    dissipation_factor: f64,
) -> Result<f64, ValidationError> {
    energy_balance_residual_located_with(model, t_end, dissipation_factor, 1.0)
}

/// As [`energy_balance_residual_located`], the actuators' work booked at
/// `actuator_factor` times its value (1 in the check; another value is the negative
/// control of a model with actuators).
pub fn energy_balance_residual_located_with(
    model: &Model,
    t_end: f64,
    dissipation_factor: f64,
    actuator_factor: f64,
) -> Result<f64, ValidationError> {
    let mut books =
        Books { inner: ModelSystem::new(model), ws: model.workspace(), factor: dissipation_factor, actuator_factor };
    let mut s = Adaptive::new(Method::Tsit45);
    s.events = true;
    s.rtol = 1e-11;
    s.atol = Atol::Scalar(1e-13);
    s.dt_out = t_end;
    let mut obs = |_t: f64, _x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> { Ok(()) };
    let mut x = model.static_state();
    x.extend([0.0, 0.0]);
    s.solve(&mut books, 0.0, t_end, &mut x, &mut obs).map_err(run_failed("books run with events"))?;
    Ok(books_residual(model, t_end, &x))
}

/// Energy-balance residual of `model` over `[0, t_end]` with RK4 at 0.1 ms (or the
/// largest step 0.1 ms / 2ⁿ that is stable for a stiff model):
/// |ΔE − ∫(road power − k·dissipation) dt| relative to ∫ dissipation dt, the
/// integrals carried as extra states of the same RK4 run.
pub fn energy_balance_residual(model: &Model, t_end: f64, dissipation_factor: f64) -> Result<f64, ValidationError> {
    let mut books = Books {
        inner: ModelSystem::new(model),
        ws: model.workspace(),
        factor: dissipation_factor,
        actuator_factor: 1.0,
    };
    let mut obs = |_t: f64, _x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> { Ok(()) };
    let (x, _) = crate::runs::largest_stable(1e-4, |dt, _| {
        let mut x = model.static_state();
        x.extend([0.0, 0.0]);
        Rk4::new(dt).with_every(usize::MAX).solve(&mut books, 0.0, t_end, &mut x, &mut obs).map(|_| x)
    })?;
    Ok(books_residual(model, t_end, &x))
}

/// Check 4b — damped and forced, energy change = road work − dissipation.
pub fn energy_balance(model: &Model, t_end: f64) -> Result<CheckResult, ValidationError> {
    Ok(CheckResult::at_most(
        "energy/balance",
        "the change of kinetic + potential energy equals the road's work minus the dissipated energy",
        energy_balance_residual(model, t_end, 1.0)?,
        1e-6,
        "the books are integrated with the motion by RK4 at 0.1 ms, so their error is the integrator's: 1.7e-12 on the reference case; bump stops or lift-off inside a step cost RK4 its order (up to 1.2e-7 measured over random cars); booking damping ×1.1 gives 0.1",
        "rel",
    ))
}

/// Check 8 — convergence: RK4 shows order 4 and the trapezoid order 2 on a smooth
/// variant of the case; BDF's error falls in proportion to its tolerance.
pub fn convergence(spec: &VehicleSpec, layout: Layout) -> Result<Vec<CheckResult>, ValidationError> {
    let model = build(&smooth(spec), layout)?;
    let rk4 = |h: f64| -> RunAt {
        Box::new(move |m: &Model, t: f64| Trace::record(m, &mut Rk4::new(h), t).map_err(run_failed("rk4 run")))
    };
    let trap = |h: f64| -> RunAt {
        Box::new(move |m: &Model, t: f64| {
            Trace::record(m, &mut Trapezoid::new(h), t).map_err(run_failed("trapezoid run"))
        })
    };
    // The coarse step: 2 ms; for a stiff model, a quarter of the largest stable
    // 2/2ⁿ ms. There the fast mode's (λ·dt)⁵ term still shows (|λ|·dt ≈ 0.5 on the
    // stiff preset: RK4 "order" 4.4), and a smaller step runs into round-off
    // (differences of 1e-11 on 1e5 steps) before it becomes asymptotic: the stiff
    // window is narrow, so its RK4 tolerance is wider.
    let stable = crate::runs::stable_rk4(&model, 2e-3, 0.5)?.1;
    let stiff = stable < 2e-3;
    let dt = if stiff { stable / 4.0 } else { stable };
    let (rk4_tol, rk4_reason) = if stiff {
        (0.5, "stiff model: at |λ|·dt ≈ 0.5 the fast mode's next term adds ~0.4 (stiff preset: 4.40); a first-order error gives ~1")
    } else {
        (0.2, "halving 2 ms → 1 ms → 0.5 ms is inside the asymptotic range (ω·dt ≤ 0.17); measured 4.01–4.05")
    };
    let p4 = observed_order_simple(&model, &rk4, dt)?;
    let p2 = observed_order_simple(&model, &trap, dt)?;
    let bdf = |rtol: f64| {
        let mut s = Adaptive::new(Method::Bdf);
        s.rtol = rtol;
        s.atol = Atol::Scalar(1e-2 * rtol);
        s.dt_out = 8e-3;
        Trace::record(&model, &mut s, 1.0).map_err(run_failed("bdf run"))
    };
    // RK4 at 1/32 ms (or an eighth of a stiff model's coarse step), output every 8 ms.
    let h_ref = (1e-3 / 32.0f64).min(dt / 8.0);
    let every = (8e-3 / h_ref).round() as usize;
    let reference =
        Trace::record(&model, &mut Rk4::new(h_ref).with_every(every), 1.0).map_err(run_failed("reference run"))?;
    let err = |tr: &Trace| -> f64 {
        tr.states
            .iter()
            .zip(&reference.states)
            .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
            .fold(0.0, f64::max)
    };
    let slope = (err(&bdf(1e-5)?) / err(&bdf(1e-8)?)).log10() / 3.0;
    let mut rows = vec![];
    // On the config's own stroke-stepped dampers: RK4 steps across ideal hole edges
    // (it does not locate them: the adaptive solvers with events do), and pays for each
    // with a first-order error; spread over a hole's width it keeps its fourth order.
    if let Some((stepped, ideal)) = crate::variants::smooth_but_holes(spec) {
        let m = build(&stepped, layout)?;
        let p = observed_order_simple(&m, &rk4, dt)?;
        rows.push(if ideal {
            CheckResult::new(
                "convergence/rk4-order-stepped",
                "RK4 across this config's ideal hole edges converges at first order (a discontinuous force costs it its order; use an event-locating solver, or give the holes a width)",
                p,
                1.0,
                0.8,
                "a jump in the force inside a step leaves an O(dt) error per crossing, so the order is about 1; the Richardson estimate scatters with where the crossings fall in the steps (1.1-1.7 measured); blended holes give 4.00",
                "order",
                Comparison::Near,
            )
        } else {
            CheckResult::new(
                "convergence/rk4-order-stepped",
                "RK4 keeps its fourth order across this config's holes, each blended over its width",
                p,
                4.0,
                0.3,
                "the C-infinity blend makes the force smooth in the stroke; a width of a few mm is crossed in tens of steps at 1-2 ms",
                "order",
                Comparison::Near,
            )
        });
    }
    Ok(rows.into_iter().chain(vec![
        CheckResult::new(
            "convergence/rk4-order",
            "RK4's error falls as dt⁴ on a smooth case",
            p4,
            4.0,
            rk4_tol,
            rk4_reason,
            "order",
            Comparison::Near,
        ),
        CheckResult::new(
            "convergence/trapezoid-order",
            "the implicit trapezoid's error falls as dt²",
            p2,
            2.0,
            0.1,
            "its h²/12 error constant dominates at 2 ms → 1 ms → 0.5 ms; measured 2.00",
            "order",
            Comparison::Near,
        ),
        CheckResult::new(
            "convergence/bdf-tolerance",
            "BDF's global error scales with its tolerance (log-log slope over rtol 1e-5 → 1e-8)",
            slope,
            1.0,
            0.35,
            "variable-order BDF is only roughly tolerance-proportional; a solver ignoring its tolerance gives a slope near 0",
            "slope",
            Comparison::Near,
        ),
    ])
    .collect())
}

/// The observed order from three runs at `dt`, `dt/2`, `dt/4` (Richardson, no
/// reference solution needed): `log2(|y(dt) − y(dt/2)| / |y(dt/2) − y(dt/4)|)`, the
/// differences taken as the largest over all states on every 4th coarse step.
fn observed_order_simple(model: &Model, make: &dyn Fn(f64) -> RunAt, dt: f64) -> Result<f64, ValidationError> {
    let t_end = 1.0;
    let runs = [1.0, 2.0, 4.0].iter().map(|k| make(dt / k)(model, t_end)).collect::<Result<Vec<Trace>, _>>()?;
    let diff = |a: &Trace, fa: usize, b: &Trace, fb: usize| -> f64 {
        let a = a.states.iter().step_by(4 * fa);
        let b = b.states.iter().step_by(4 * fb);
        a.zip(b).flat_map(|(x, y)| x.iter().zip(y.iter()).map(|(p, q)| (p - q).abs())).fold(0.0, f64::max)
    };
    Ok((diff(&runs[0], 1, &runs[1], 2) / diff(&runs[1], 2, &runs[2], 4)).log2())
}

/// Check 9 — static equilibrium: the equations of motion vanish there, the tires carry
/// the whole weight, and linear springs sit at load/stiffness with the lever-rule load.
pub fn statics(spec: &VehicleSpec, layout: Layout, car: &CarModel) -> Vec<CheckResult> {
    let model = &car.model;
    let mut out = vec![];
    let weight: f64 = model.bodies().map(|(_, _, b)| b.mass() * model.gravity()).sum();
    let tire: f64 = car.handles.corners.iter().map(|c| model.static_force(c.tire)).sum();
    out.push(CheckResult::at_most(
        "statics/residual",
        "the generalized forces balance at the computed equilibrium (at rest, road frozen)",
        model.equilibrium_residual() / model.weight(),
        1e-12,
        "Newton stops at updates below 1e-13 m; what remains is round-off of the force sums (~1e-16 of the weight per term)",
        "weight",
    ));
    out.push(CheckResult::new(
        "statics/tire-loads",
        "the static tire loads add up to the total weight",
        tire,
        weight,
        1e-9 * weight,
        "exact in theory; round-off of the equilibrium solve",
        "N",
        Comparison::Near,
    ));
    if spec.design.attitude == jounce_vehicles::spec::AttitudeSpec::Given {
        // A load case sinks the car: the design position is the design-load car's.
        match spec.selected_load_case() {
            Ok(Some(_)) => {
                if let Ok(design) = jounce_vehicles::build_design(spec, layout) {
                    out.push(design_attitude(spec, &design));
                }
            }
            _ => out.push(design_attitude(spec, model)),
        }
    }
    out.extend(lever_rule(spec, layout, car));
    out
}

/// The body's static coordinates against the design position of the spec: CG at zero,
/// pitch and roll as given.
fn design_attitude(spec: &VehicleSpec, model: &Model) -> CheckResult {
    let mut worst = f64::INFINITY;
    if let Some(body) = model.body_by_name("body") {
        let o = model.body_offset(body);
        let b = model.body(body);
        let want = [0.0, spec.design.pitch_deg.to_radians(), spec.design.roll_deg.to_radians()];
        worst = (0..b.ndof()).map(|k| (model.q_static()[o + k] - want[k]).abs()).fold(0.0, f64::max);
    }
    CheckResult::at_most(
        "statics/design-position",
        "the body stands at its design position at static equilibrium (CG at zero, pitch and roll as given)",
        worst,
        0.0,
        "the static solve holds these coordinates and solves the springs' installed lengths instead: exact",
        "m|rad",
    )
}

/// One corner's static loads by closed-form statics \[N\].
#[derive(Clone, Debug, PartialEq)]
pub struct CornerLoad {
    /// `front`, `rear_left`, …
    pub corner: String,
    /// Tire normal load.
    pub tire: f64,
    /// Spring preload (anti-roll bars are unloaded at static).
    pub spring: f64,
}

/// The static corner loads of a layout by statics alone, independent of the model:
/// the whole car (body with payload at its combined CG, wheels and strut mounts at the
/// corners) stands on its tires. Two axles give the fore–aft split (moments about the
/// CG); the full car's left–right split per axle needs a fourth condition, the 50 %
/// cross weight of the design position (front-left + rear-right = front-right +
/// rear-left). Each spring then carries its tire's load less its wheel's weight.
/// `None` where statics alone does not fix the loads: an asymmetric full car with its
/// attitude from gravity (the split then follows the roll stiffnesses).
pub fn corner_loads(spec: &VehicleSpec, layout: Layout) -> Option<Vec<CornerLoad>> {
    let (a, b) = spec.body.geometry().ok()?;
    let wb = a + b;
    let g = spec.gravity;
    // With the load the spec selects: a load case's masses share out by statics too.
    let mp = spec.loaded_mass_properties().ok()?;
    let loaded = spec.selected_load_case().ok()?.is_some();
    let given = spec.design.attitude == jounce_vehicles::spec::AttitudeSpec::Given;
    // The cross weight is the design build's condition: a load case on an asymmetric
    // full car shares its load out by the corners' stiffnesses, not by statics.
    if layout == Layout::Full && (!given || loaded) && !spec.left_right_symmetric() {
        return None;
    }
    let corner_mass = |c: &jounce_vehicles::spec::CornerSpec| c.unsprung_mass + c.top_mount.map_or(0.0, |m| m.mass);
    match layout {
        Layout::Full => {
            let names = jounce_vehicles::spec::CORNER_NAMES;
            let corners: Vec<_> = names.iter().map(|n| spec.corner(n)).collect();
            let xs = [a, a, -b, -b];
            let (tf, tr) = (spec.body.track_front, spec.body.track_rear);
            let ys = [0.5 * tf, -0.5 * tf, 0.5 * tr, -0.5 * tr].map(|y| y - spec.body.y_cg);
            let mut w = mp.mass * g;
            let (mut mx, mut my) = (w * mp.cx, w * mp.cy);
            for (i, c) in corners.iter().enumerate() {
                let wi = corner_mass(c) * g;
                w += wi;
                mx += wi * xs[i];
                my += wi * ys[i];
            }
            // Fore–aft: F + R = W, a·F − b·R = Mx. Left–right: the same difference d on
            // both axles (cross weight), with (t_f + t_r)/2·d − y_cg·W = My.
            let front = (mx + b * w) / wb;
            let rear = w - front;
            let d = 2.0 * (my + spec.body.y_cg * w) / (tf + tr);
            let tires = [0.5 * (front + d), 0.5 * (front - d), 0.5 * (rear + d), 0.5 * (rear - d)];
            Some(
                names
                    .iter()
                    .zip(corners.iter().zip(tires))
                    .map(|(n, (c, t))| CornerLoad { corner: n.to_string(), tire: t, spring: t - c.unsprung_mass * g })
                    .collect(),
            )
        }
        Layout::Bicycle | Layout::Quarter(_) => {
            // Sprung loads by the lever rule about the combined CG; the bicycle lumps
            // two corners per axle, the quarter car carries one.
            let scale = if layout == Layout::Bicycle { 2.0 } else { 1.0 };
            let sprung = [mp.mass * g * (b + mp.cx) / wb, mp.mass * g * (a - mp.cx) / wb];
            let axles = [(Axle::Front, &spec.front, sprung[0]), (Axle::Rear, &spec.rear, sprung[1])];
            Some(
                axles
                    .into_iter()
                    .filter(|(axle, ..)| layout == Layout::Bicycle || layout == Layout::Quarter(*axle))
                    .map(|(axle, c, load)| {
                        let spring = 0.5 * scale * load + scale * c.top_mount.map_or(0.0, |m| m.mass) * g;
                        CornerLoad { corner: axle.name().into(), tire: spring + scale * c.unsprung_mass * g, spring }
                    })
                    .collect(),
            )
        }
    }
}

fn lever_rule(spec: &VehicleSpec, layout: Layout, car: &CarModel) -> Vec<CheckResult> {
    let model = &car.model;
    let Some(loads) = corner_loads(spec, layout) else { return vec![] };
    let mut out = vec![];
    let (mut worst, mut worst_defl, mut any_linear) = (0.0f64, 0.0f64, false);
    let scale = if layout == Layout::Bicycle { 2.0 } else { 1.0 };
    for l in &loads {
        let Some(c) = car.handles.corner(&l.corner) else {
            return vec![];
        };
        let (spring, tire) = (c.spring, c.tire);
        worst = worst.max((model.static_force(tire) - l.tire).abs().max((model.static_force(spring) - l.spring).abs()));
        let corner = if layout == Layout::Full {
            spec.corner(&l.corner)
        } else if l.corner == "front" {
            spec.front.clone()
        } else {
            spec.rear.clone()
        };
        if let jounce_vehicles::spec::SpringSpec::Linear { stiffness } = corner.spring {
            let expected = -l.spring / (scale * stiffness);
            worst_defl = worst_defl.max((model.static_extension(spring) - expected).abs() / expected.abs());
            any_linear = true;
        }
    }
    out.push(CheckResult::at_most(
        "statics/corner-loads",
        "each tire and spring carries its corner load by closed-form statics (fore-aft moments; 50 % cross weight)",
        worst,
        1e-9,
        "statics is exact: the loads differ by round-off of the equilibrium solve (~1e-12 N on kN loads)",
        "N",
    ));
    if any_linear {
        out.push(CheckResult::at_most(
            "statics/spring-deflection",
            "each linear spring's static deflection is its corner load over its stiffness",
            worst_defl,
            1e-9,
            "load over rate is exact for a linear law; Newton converges to round-off",
            "rel",
        ));
    }
    out
}

/// The largest magnitude of `a` (0 for none): the scale a check's difference is told against.
fn peak(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}
