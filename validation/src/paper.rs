//! Check 5 — the paper's equations as printed, kept only as an exhibit and as the
//! cross-check of hand-typed equations against the generic core.
//!
//! The bicycle equations are typed out here, once, exactly in the paper's form:
//! bounce `M·z̈ = F₁ + F₂ − M·g`, pitch `I·α̈ = s·(a·F₁ − b·F₂)·cos α`, wheels
//! `m·z̈ᵢ = Tᵢ − Fᵢ − m·g`, with `z₁ = z + a·sin α`, `z₂ = z − b·sin α`. As printed,
//! the pitch equation has the opposite sign on every term (`s = −1`), which turns
//! the springs into an instability; and it uses one corner's values per axle. With
//! `s = +1` and the axles lumped (2·m', 2·k, …) it must match the generic assembly
//! to round-off. This is the only place in jounce where an equation of motion is
//! typed per model, and it exists to be compared.

use jounce_mbd::Profile;
use jounce_solvers::{ModelSystem, OdeSystem, Rk4, Solver, Trace};
use jounce_vehicles::spec::{AttitudeSpec, DamperSpec, SpringSpec};
use jounce_vehicles::{build, Layout, VehicleSpec};

use crate::runs::{run_failed, ValidationError};

use crate::report::{CheckResult, Comparison};

/// The paper's bicycle, typed out.
#[derive(Clone, Debug)]
pub struct PaperBicycle {
    /// +1 corrected, −1 as printed.
    pub pitch_sign: f64,
    /// Static pitch at the design position \[rad\]; `None`: the attitude from gravity.
    design_pitch: Option<f64>,
    m: f64,
    i: f64,
    a: f64,
    b: f64,
    g: f64,
    v: f64,
    wheelbase: f64,
    /// Per axle (front, rear): unsprung mass, spring, quadratic damper, tire k, tire c,
    /// jounce (gap, k), rebound (gap, k), static spring extension.
    axle: [Axle; 2],
    road: Profile,
    breakpoints: Vec<f64>,
    segment: Option<(f64, f64)>,
    work: jounce_solvers::DifferenceWork,
}

#[derive(Clone, Copy, Debug)]
struct Axle {
    m: f64,
    k: f64,
    c: f64,
    kt: f64,
    ct: f64,
    jounce: Option<(f64, f64)>,
    rebound: Option<(f64, f64)>,
    /// Strut extension `z_point − z_wheel` at static \[m\] (the bump stops' origin).
    e_static: f64,
    /// Strut extension at which the spring is at its free length \[m\].
    e_free: f64,
    /// Wheel height at static \[m\].
    z_wheel: f64,
}

impl PaperBicycle {
    /// From a spec with linear springs and quadratic dampers; `lumped` doubles every
    /// corner value per axle (the equivalent model), else one corner per axle (as printed).
    pub fn new(spec: &VehicleSpec, pitch_sign: f64, lumped: bool) -> Option<Self> {
        let (a, b) = spec.body.geometry().ok()?;
        let wb = a + b;
        let f = if lumped { 2.0 } else { 1.0 };
        let g = spec.gravity;
        // The static state in closed form. Design position (the default): the body
        // stands at its design pitch θ with its CG at zero, each spring carries its
        // lever-rule load (exact for the pitched rigid body: both moments scale with
        // cos θ) and its free length follows. Attitude from gravity: every spring is at
        // its free length at zero and the body sinks and pitches by the load over the
        // rate.
        let given = spec.design.attitude == AttitudeSpec::Given;
        let theta = if given { spec.design.pitch_deg.to_radians() } else { 0.0 };
        // The road's height under each contact at t = 0 [m] (a measured or random road
        // need not start at zero): the wheel stands on it, the body at its design
        // position regardless, as the generic build solves it.
        let speed = spec.speed();
        let road = spec.road.left.to_profile(speed, "road.left").ok()?;
        let ground = |x0: f64| road.eval(x0, x0).0;
        let mk = |c: &jounce_vehicles::spec::CornerSpec, share: f64, arm: f64, x0: f64| -> Option<Axle> {
            let SpringSpec::Linear { stiffness } = c.spring else { return None };
            let DamperSpec::Quadratic { c: cd } = c.damper else { return None };
            let (k, kt) = (f * stiffness, f * c.tire.stiffness);
            let load = spec.body.mass * g * share;
            let z_wheel = ground(x0) - (load + f * c.unsprung_mass * g) / kt;
            let (e_static, e_free) = if given {
                let e = arm * theta.sin() - z_wheel;
                (e, e + load / k)
            } else {
                (-load / k, 0.0)
            };
            Some(Axle {
                m: f * c.unsprung_mass,
                k,
                c: f * cd,
                kt,
                ct: f * c.tire.damping,
                jounce: c.bumper_jounce.map(|b| (b.gap, f * b.stiffness)),
                rebound: c.bumper_rebound.map(|b| (b.gap, f * b.stiffness)),
                e_static,
                e_free,
                z_wheel,
            })
        };
        if !spec.payload.is_empty() {
            return None; // not the paper's car
        }
        if c_has_top_mount(spec) {
            return None;
        }
        let mut breakpoints: Vec<f64> = [0.0, -wb]
            .iter()
            .flat_map(|x0| road.breakpoints().into_iter().map(move |s| (s - x0) / speed))
            .filter(|t| *t > 0.0)
            .collect();
        breakpoints.sort_by(f64::total_cmp);
        Some(PaperBicycle {
            pitch_sign,
            design_pitch: given.then_some(theta),
            m: spec.body.mass,
            i: spec.body.i_yy,
            a,
            b,
            g,
            v: speed,
            wheelbase: wb,
            axle: [mk(&spec.front, b / wb, a, 0.0)?, mk(&spec.rear, a / wb, -b, -wb)?],
            road,
            breakpoints,
            segment: None,
            work: jounce_solvers::DifferenceWork::new(8),
        })
    }
}

fn c_has_top_mount(spec: &VehicleSpec) -> bool {
    spec.front.top_mount.is_some() || spec.rear.top_mount.is_some()
}

impl PaperBicycle {
    /// Its own static equilibrium, in closed form: each spring carries its lever-rule
    /// load, each tire that plus its wheel's weight. At the design position the body
    /// stands at its design pitch with its CG at zero; with the attitude from gravity
    /// it follows from the two body-point heights (z = (b·z₁ + a·z₂)/A,
    /// sin α = (z₁ − z₂)/A).
    pub fn static_state(&self) -> Vec<f64> {
        let [f, r] = &self.axle;
        let (z, alpha) = match self.design_pitch {
            Some(theta) => (0.0, theta),
            None => {
                let (z1, z2) = (f.z_wheel + f.e_static, r.z_wheel + r.e_static);
                ((self.b * z1 + self.a * z2) / self.wheelbase, ((z1 - z2) / self.wheelbase).asin())
            }
        };
        vec![z, alpha, f.z_wheel, r.z_wheel, 0.0, 0.0, 0.0, 0.0]
    }
}

impl OdeSystem for PaperBicycle {
    fn dim(&self) -> usize {
        8
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        let (z, al, z3, z4) = (x[0], x[1], x[2], x[3]);
        let (zd, ald, z3d, z4d) = (x[4], x[5], x[6], x[7]);
        let (s, c) = al.sin_cos();
        let z1 = z + self.a * s;
        let z2 = z - self.b * s;
        let z1d = zd + self.a * c * ald;
        let z2d = zd - self.b * c * ald;
        let tb = self.segment.map_or(t, |(p, q)| 0.5 * (p + q));
        let mut f = [0.0; 2];
        let mut tire = [0.0; 2];
        for (k, (zp, zpd, zw, zwd, x0)) in
            [(z1, z1d, z3, z3d, 0.0), (z2, z2d, z4, z4d, -self.wheelbase)].into_iter().enumerate()
        {
            let ax = &self.axle[k];
            let e = zp - zw;
            let v = zpd - zwd;
            let mut push = -ax.k * (e - ax.e_free) - ax.c * v * v.abs();
            let d = e - ax.e_static;
            if let Some((gap, kb)) = ax.jounce {
                push += kb * (-d - gap).max(0.0);
            }
            if let Some((gap, kb)) = ax.rebound {
                push -= kb * (d - gap).max(0.0);
            }
            f[k] = push;
            let (zr, slope) = self.road.eval(x0 + self.v * t, x0 + self.v * tb);
            let et = zw - zr;
            let vt = zwd - slope * self.v;
            let ft = -ax.kt * et - ax.ct * vt;
            tire[k] = if et < 0.0 && ft > 0.0 { ft } else { 0.0 };
        }
        dx[..4].copy_from_slice(&x[4..]);
        dx[4] = (f[0] + f[1]) / self.m - self.g;
        dx[5] = self.pitch_sign * (self.a * f[0] - self.b * f[1]) * c / self.i;
        dx[6] = (tire[0] - f[0]) / self.axle[0].m - self.g;
        dx[7] = (tire[1] - f[1]) / self.axle[1].m - self.g;
    }
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) {
        // Central differences, step 1e-7 (the exhibit only needs its eigenvalues).
        let mut work = std::mem::take(&mut self.work);
        jounce_solvers::difference_jacobian(self, t, x, 1e-7, jac, &mut work);
        self.work = work;
    }
    fn set_segment(&mut self, segment: Option<(f64, f64)>) {
        self.segment = segment;
    }
    fn breakpoints(&self) -> &[f64] {
        &self.breakpoints
    }
}

/// Largest real part of the eigenvalues of a system's Jacobian at `x` [1/s].
pub fn growth_rate<S: OdeSystem>(sys: &mut S, x: &[f64]) -> f64 {
    let n = x.len();
    let mut j = vec![0.0; n * n];
    sys.jacobian(0.0, x, &mut j);
    let m = faer::Mat::<f64>::from_fn(n, n, |r, c| j[r + c * n]);
    m.eigenvalues().expect("eigenvalues").iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)
}

/// The exhibit: the printed sign is unstable (growth rate reported); corrected and
/// lumped, the typed-out equations match the generic bicycle to round-off; and taken
/// literally (one corner per axle) the body frequencies drop by about √2.
pub fn exhibit(spec: &VehicleSpec) -> Result<Vec<CheckResult>, ValidationError> {
    let mut sym = spec.clone();
    sym.road.right = None;
    let model = build(&sym, Layout::Bicycle)?;
    let (Some(mut printed), Some(mut corrected)) =
        (PaperBicycle::new(&sym, -1.0, true), PaperBicycle::new(&sym, 1.0, true))
    else {
        return Ok(vec![]); // not the paper's laws: nothing to exhibit
    };
    let x0 = model.static_state();
    let rate = growth_rate(&mut printed, &x0);
    let mut out = vec![CheckResult::new(
        "paper/printed-sign-unstable",
        "with the pitch equation's sign as printed, the static state is unstable (largest Re λ > 0)",
        rate,
        0.0,
        0.0,
        "any positive growth rate is an instability; the corrected sign gives Re λ ≤ 0 (passive damping only)",
        "1/s",
        Comparison::Above,
    )];
    out.push(CheckResult::at_most(
        "paper/corrected-stable",
        "with the sign corrected, no eigenvalue grows",
        growth_rate(&mut corrected, &x0),
        1e-6,
        "passive elements only: Re λ ≤ 0; the central-difference Jacobian errs by ~1e-7",
        "1/s",
    ));
    out.push(CheckResult::at_most(
        "paper/matches-generic",
        "the typed-out equations, sign corrected and axles lumped, reproduce the generic bicycle",
        typed_vs_generic(&model, &mut corrected, 5.0)?,
        1e-10,
        "the same RK4 steps on the same arithmetic up to the order of additions: round-off (measured ~1e-14)",
        "rel",
    ));
    if let Some(mut literal) = PaperBicycle::new(&sym, 1.0, false) {
        let body = |sys: &mut PaperBicycle| -> f64 {
            let n = 8;
            let mut j = vec![0.0; n * n];
            sys.jacobian(0.0, &sys.static_state(), &mut j);
            let m = faer::Mat::<f64>::from_fn(n, n, |r, c| j[r + c * n]);
            let mut f: Vec<f64> = m.eigenvalues().expect("eigenvalues").iter().map(|l| l.norm()).collect();
            f.sort_by(f64::total_cmp);
            f[0] // lowest |λ|: the bounce or pitch mode
        };
        let ratio = body(&mut corrected) / body(&mut literal);
        out.push(CheckResult::new(
            "paper/literal-frequencies",
            "taken literally (one corner per axle), the body's lowest natural frequency is lower by about √2",
            ratio,
            std::f64::consts::SQRT_2,
            0.05,
            "doubling every stiffness under the same body scales its modes by √2 exactly but for the wheel masses, which shift it by ~1 %",
            "ratio",
            Comparison::Near,
        ));
    }
    Ok(out)
}

/// Largest difference of every state between the typed-out system and the model
/// (same RK4 at 1 ms), relative to each state's peak deviation from static.
pub fn typed_vs_generic<S: OdeSystem>(
    model: &jounce_mbd::Model,
    typed: &mut S,
    t_end: f64,
) -> Result<f64, ValidationError> {
    let generic = Trace::record(model, &mut Rk4::new(1e-3), t_end).map_err(run_failed("generic run"))?;
    let mut x = model.static_state();
    let mut states = vec![];
    let mut obs = |_t: f64, x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        states.push(x.to_vec());
        Ok(())
    };
    Rk4::new(1e-3).solve(typed, 0.0, t_end, &mut x, &mut obs).map_err(run_failed("typed-out run"))?;
    let xs = model.static_state();
    let n = xs.len();
    let mut worst = 0.0f64;
    for i in 0..n {
        let peak = generic.states.iter().map(|s| (s[i] - xs[i]).abs()).fold(0.0, f64::max).max(1e-300);
        let d = generic.states.iter().zip(&states).map(|(a, b)| (a[i] - b[i]).abs()).fold(0.0, f64::max);
        worst = worst.max(d / peak);
    }
    let _ = ModelSystem::new(model);
    Ok(worst)
}
