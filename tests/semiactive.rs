//! Semi-active dampers and force actuators: the commands follow their rules at every
//! controller sample and are held (through the valve's lag) in between, skyhook
//! improves comfort over the passive damper it brackets while a sign error in its rule
//! ruins it, the controlled damper only dissipates and the energy books close, with an
//! actuator's work booked as such.

use crate::common;

use jounce::mbd::{Actuation, Command, Controller, DamperShape, ElementOptions, Measure, Model};
use jounce::ride::{ride_metrics, Seat};
use jounce::solvers::{Adaptive, Method, Rk4, Trace};
use jounce::vehicles::{assemble, Layout, VehicleSpec, PRESETS};
use jounce_testkit::edit::with;

const C_MIN: f64 = 300.0; // [N s/m] the valve fully open
const C_MAX: f64 = 3500.0; // [N s/m] fully closed
const C_SKY: f64 = 2500.0; // [N s/m]
const PASSIVE: f64 = 1200.0; // [N s/m] the passive linear damper skyhook is compared with
const SAMPLE_HZ: f64 = 500.0;
const BANDWIDTH_HZ: f64 = 40.0;

/// The reference preset with `damper` (a TOML inline table) on both axles and, with
/// `class_c`, at 80 km/h on an ISO 8608 class-C road.
fn car(damper: &str, class_c: bool) -> VehicleSpec {
    let mut text =
        ["front", "rear"].iter().fold(PRESETS[0].1.to_string(), |t, a| with(&t, &format!("{a}.damper"), damper));
    if class_c {
        text = with(&text, "speed_kmh", "80.0");
        text = with(&text, "road", "{ left = { type = \"iso8608\", class = \"C\", length = 500.0, seed = 1 } }");
    }
    VehicleSpec::from_toml(&text, "test car").unwrap()
}

fn skyhook(rule: &str) -> String {
    let gain = if rule == "continuous" { format!(", c_sky = {C_SKY}") } else { String::new() };
    format!(
        "{{ type = \"skyhook\", law = \"linear\", rule = \"{rule}\", c_min = {C_MIN}, c_max = {C_MAX}{gain}, \
         sample_hz = {SAMPLE_HZ}, bandwidth_hz = {BANDWIDTH_HZ} }}"
    )
}

/// Skyhook's coefficient written out from its definition (not the library's): closed
/// where the damper can push the body against its absolute velocity.
fn skyhook_rule(continuous: bool, v_body: f64, v_rel: f64) -> f64 {
    if v_body * v_rel <= 0.0 {
        return C_MIN;
    }
    if continuous {
        (C_SKY * v_body / v_rel).clamp(C_MIN, C_MAX)
    } else {
        C_MAX
    }
}

#[test]
fn skyhook_commands_follow_the_rule_at_every_sample_and_hold_between() {
    let period = 1.0 / SAMPLE_HZ;
    let tau = 1.0 / (2.0 * std::f64::consts::PI * BANDWIDTH_HZ);
    for rule in ["on_off", "continuous"] {
        let m = jounce::vehicles::build(&car(&skyhook(rule), false), Layout::Bicycle).unwrap();
        let mut tsit = Adaptive::new(Method::Tsit45);
        tsit.rtol = 1e-8;
        tsit.dt_out = 5e-4;
        for (name, tr) in [
            ("rk4", Trace::record(&m, &mut Rk4::new(5e-4), 2.0).unwrap()),
            ("tsit45", Trace::record(&m, &mut tsit, 2.0).unwrap()),
        ] {
            let mut samples = 0;
            for corner in ["front", "rear"] {
                let d = format!("damper.{corner}");
                let (v_rel, v_wheel) = (tr.column(&format!("{d}.rate")), tr.column(&format!("wheel.{corner}.z_dot")));
                let (cmd, act) = (tr.column(&format!("{d}.command")), tr.column(&format!("{d}.actual")));
                let (mut held, mut since, mut from) = (f64::NAN, 0.0, f64::NAN);
                for (k, row) in tr.rows.iter().enumerate() {
                    let t = row[0];
                    let at_sample = ((t / period) - (t / period).round()).abs() < 1e-6;
                    if at_sample {
                        // The body's velocity above the axle is the strut's plus the wheel's.
                        let want = skyhook_rule(rule == "continuous", v_rel[k] + v_wheel[k], v_rel[k]);
                        assert_eq!(cmd[k], want, "{rule} {name} {corner} t = {t}");
                        (held, since, from) = (cmd[k], t, act[k]);
                        samples += 1;
                    } else {
                        assert_eq!(cmd[k], held, "{rule} {name} {corner}: the command changed between samples at {t}");
                    }
                    // The actual coefficient: the first-order lag's closed form from the
                    // sample it started at (an independent evaluation, to round-off).
                    let lag = held + (from - held) * (-(t - since) / tau).exp();
                    assert!(
                        (act[k] - lag).abs() <= 1e-9 * C_MAX,
                        "{rule} {name} {corner} t = {t}: {} vs {lag}",
                        act[k]
                    );
                    assert!((C_MIN..=C_MAX).contains(&act[k]));
                }
                // The damper force is the actual coefficient's (bicycle: two dampers an axle).
                let f = tr.column(&format!("{d}.force"));
                for k in 0..f.len() {
                    assert_eq!(f[k], 2.0 * (-act[k] * v_rel[k]), "{name} {corner} force at row {k}");
                }
            }
            // Every sample of both axles was seen (1001 per axle over 2 s at 500 Hz).
            assert_eq!(samples, 2 * 1001, "{rule} {name}");
        }
    }
}

/// Comfort (Wk r.m.s. at a driver's seat 0.5 m ahead of the CG) and road holding (the
/// worse axle's dynamic tire load over static) of a model on its road, 20 s with the
/// first second left out.
fn judge(m: &jounce::vehicles::CarModel) -> (f64, f64) {
    let tr = Trace::record(m, &mut Rk4::new(1e-3), 20.0).unwrap();
    let seats = [Seat::floor("driver", 0.5, 0.0)];
    let r = ride_metrics(m, &tr, &seats, 1.0).unwrap();
    (r.seats[0].wk_rms, r.tires.iter().map(|t| t.tire_dynamic).fold(0.0, f64::max))
}

/// Skyhook with the sign of its condition flipped: a user controller (through the
/// trait) that closes the valve exactly where skyhook opens it.
#[derive(Debug)]
struct WrongSkyhook;

impl Controller for WrongSkyhook {
    fn update(&self, _t: f64, inputs: &[f64], _memory: &mut [f64], commands: &mut [f64]) {
        let (v_body, v_rel) = (inputs[0], inputs[1]);
        commands[0] = if v_body * v_rel < 0.0 { C_MAX } else { C_MIN };
    }
}

#[derive(Debug)]
struct RightSkyhook;

impl Controller for RightSkyhook {
    fn update(&self, _t: f64, inputs: &[f64], _memory: &mut [f64], commands: &mut [f64]) {
        commands[0] = skyhook_rule(false, inputs[0], inputs[1]);
    }
}

/// The class-C car with no passive damper and a valve of one's own at each axle,
/// commanded by `rule`.
fn with_valves(rule: fn() -> Box<dyn Controller>) -> jounce::vehicles::CarModel {
    let spec = car("{ type = \"linear\", c = 0.0 }", true);
    let mut a = assemble(&spec, Layout::Bicycle).unwrap();
    for c in a.corners.clone() {
        let name = format!("valve.{}", c.name);
        let command = Command::new(Actuation::Valve(DamperShape::Linear), C_MIN, C_MAX, C_MIN, BANDWIDTH_HZ).unwrap();
        let options = ElementOptions { scale: 2.0, ..ElementOptions::default() };
        let measure = Measure::between(c.body_point, c.wheel_point);
        let (_, cmd) = a.builder.commanded(&name, measure, command, options).unwrap();
        let v_body = vec![(format!("{name}.rate"), 1.0), (format!("wheel.{}.z_dot", c.name), 1.0)];
        let inputs = vec![v_body, vec![(format!("{name}.rate"), 1.0)]];
        a.builder.controller(&name, rule(), 1.0 / SAMPLE_HZ, inputs, &[cmd]).unwrap();
    }
    a.build().unwrap()
}

#[test]
fn skyhook_improves_comfort_and_a_sign_error_makes_it_worse_than_passive() {
    let build = |damper: &str| jounce::vehicles::build(&car(damper, true), Layout::Bicycle).unwrap();
    let passive = judge(&build(&format!("{{ type = \"linear\", c = {PASSIVE} }}")));
    let continuous = judge(&build(&skyhook("continuous")));
    let on_off = judge(&build(&skyhook("on_off")));
    // Measured (comfort [m/s²], road holding [-]): passive (0.930, 0.323), continuous
    // skyhook (0.691, 0.427), on-off (0.979, 0.318), the sign error (2.12, 0.520).
    // Continuous skyhook between 300 and 3500 N·s/m rides 26 % better than the passive
    // 1200 N·s/m and holds the road worse: the classic trade-off. 10 % is the margin.
    assert!(continuous.0 < 0.9 * passive.0, "skyhook {continuous:?} against passive {passive:?}");
    assert!(continuous.1 > passive.1, "skyhook gives up road holding: {continuous:?} against {passive:?}");
    // A controller of one's own through the trait, on valves added to the assembly, is the
    // built-in on-off rule bit for bit (the same rule, the same sums).
    let own = judge(&with_valves(|| Box::new(RightSkyhook)));
    assert_eq!(own, on_off);
    // Negative control: the condition's sign flipped closes the valve exactly when it
    // pushes the body along its velocity. Comfort is then worse than passive (by 2.3×),
    // so the first assertion above would fail for it.
    let wrong = judge(&with_valves(|| Box::new(WrongSkyhook)));
    assert!(wrong.0 > 1.5 * passive.0, "the sign error {wrong:?} against passive {passive:?}");
}

#[test]
fn the_controlled_damper_only_dissipates_and_the_books_close() {
    use jounce::validation::checks::{energy_balance_residual, energy_balance_residual_located};
    for rule in ["on_off", "continuous"] {
        let m = jounce::vehicles::build(&car(&skyhook(rule), false), Layout::Bicycle).unwrap();
        // Dissipation at every recorded state: the valve's coefficient is ≥ c_min ≥ 0.
        let tr = Trace::record(&m, &mut Rk4::new(5e-4), 2.0).unwrap();
        let mut ws = m.workspace();
        // The trace's states with the commands they were held at: replay the samples.
        let mut sys = jounce::solvers::ModelSystem::new(&m);
        use jounce::solvers::OdeSystem;
        let mut worst = f64::INFINITY;
        for (row, x) in tr.rows.iter().zip(&tr.states) {
            sys.sample(row[0], x);
            m.set_held(&mut ws, sys.held());
            let e = m.energy(&mut ws, row[0], x);
            // The valve alone: its power −f·v over its coefficient is v² ≥ 0.
            worst = worst.min(e.dissipation);
            assert_eq!(e.actuator_power, 0.0);
        }
        assert!(worst >= 0.0, "{rule}: dissipation {worst}");
        // The books: with every sample time a restart (TSIT45 at rtol 1e-11), the energy
        // change equals the road's work minus the dissipation to the tolerance; RK4 at
        // 0.1 ms lands on every sample too (0.1 ms divides 2 ms).
        let located = energy_balance_residual_located(&m, 2.0, 1.0).unwrap();
        let rk4 = energy_balance_residual(&m, 2.0, 1.0).unwrap();
        eprintln!("{rule} skyhook: books residual {located:.3e} (TSIT45), {rk4:.3e} (RK4)");
        // Measured 1.2e-12 and 1.3e-12 (TSIT45), 5.3e-11 and 1.2e-11 (RK4).
        assert!(located < 1e-10, "{rule}: {located:e}");
        assert!(rk4 < 1e-9, "{rule}: {rk4:e}");
        // Negative control: the dissipation booked 10 % high misses by about 0.1.
        let wrong = energy_balance_residual_located(&m, 2.0, 1.1).unwrap();
        assert!(wrong > 0.05, "{rule}: {wrong:e}");
    }
}

const ACTIVE: &str = "{ type = \"skyhook\", c_sky = 2000.0, f_max = 1500.0, sample_hz = 500.0, bandwidth_hz = 30.0 }";

/// The reference car with an active skyhook actuator beside each axle's damper.
fn active_car(class_c: bool) -> VehicleSpec {
    let mut text = toml::to_string(&car("{ type = \"quadratic\", c = 3000.0 }", class_c)).unwrap();
    for axle in ["front", "rear"] {
        text = with(&text, &format!("{axle}.actuator"), ACTIVE);
    }
    VehicleSpec::from_toml(&text, "active car").unwrap()
}

#[test]
fn an_actuators_work_is_in_the_books() {
    use jounce::validation::checks::energy_balance_residual_located_with;
    let m = jounce::vehicles::build(&active_car(false), Layout::Bicycle).unwrap();
    let tr = Trace::record(&m, &mut Rk4::new(5e-4), 2.0).unwrap();
    // The force is the actual command (±1500 N, a pair per axle), the command skyhook's.
    let (f, act, cmd) =
        (tr.column("actuator.front.force"), tr.column("actuator.front.actual"), tr.column("actuator.front.command"));
    let (v_rel, v_wheel) = (tr.column("damper.front.rate"), tr.column("wheel.front.z_dot"));
    let mut pushed = 0;
    for k in 0..f.len() {
        assert_eq!(f[k], 2.0 * act[k]);
        let t = tr.rows[k][0];
        if ((t * 500.0) - (t * 500.0).round()).abs() < 1e-6 {
            assert_eq!(cmd[k], (-2000.0 * (v_rel[k] + v_wheel[k])).clamp(-1500.0, 1500.0), "t = {t}");
        }
        pushed += (act[k].abs() > 1.0) as usize;
    }
    assert!(pushed > f.len() / 2, "the actuator works most of the time ({pushed} of {})", f.len());
    // The books with the actuator's work: closed to the tolerance; without it (booked at
    // 0) they miss by the work itself.
    let closed = energy_balance_residual_located_with(&m, 2.0, 1.0, 1.0).unwrap();
    let ignored = energy_balance_residual_located_with(&m, 2.0, 1.0, 0.0).unwrap();
    eprintln!("active skyhook: books residual {closed:.3e}, {ignored:.3e} with the actuator's work left out");
    // Measured 5.5e-13 against 0.28.
    assert!(closed < 1e-10, "{closed:e}");
    assert!(ignored > 1e-2, "{ignored:e}");
}

#[test]
fn a_commanded_model_is_not_compiled() {
    let m = jounce::vehicles::build(&car(&skyhook("on_off"), false), Layout::Full).unwrap();
    assert!(!jounce_jit::compile(&m), "the held commands live in the workspace");
    assert!(!m.rhs_is_compiled());
    let passive = jounce::vehicles::build(&car("{ type = \"linear\", c = 1000.0 }", false), Layout::Full).unwrap();
    assert!(jounce_jit::compile(&passive) || cfg!(windows));
}

#[test]
fn channels_name_the_commands() {
    let m = jounce::vehicles::build(&active_car(false), Layout::Full).unwrap();
    for corner in ["front_left", "front_right", "rear_left", "rear_right"] {
        for ch in ["command", "actual", "force"] {
            assert!(m.channel_index(&format!("actuator.{corner}.{ch}")).is_some(), "{corner} {ch}");
        }
    }
    let m = jounce::vehicles::build(&car(&skyhook("on_off"), false), Layout::Full).unwrap();
    let c = &m.channels()[m.channel_index("damper.rear_left.command").unwrap()];
    assert_eq!(c.unit, "N*s/m");
    assert!(c.description.contains("held since the last controller sample"), "{}", c.description);
    assert_eq!(m.controllers().len(), 4);
    assert_eq!(m.sample_periods(), [1.0 / SAMPLE_HZ]);
}

#[test]
fn bad_semi_active_configs_name_the_key() {
    let bad = |damper: &str, key: &str| {
        let text = with(PRESETS[0].1, "front.damper", damper);
        let err = VehicleSpec::from_toml(&text, "test").map(|_| ()).unwrap_err().to_string();
        assert!(err.contains(key), "{damper}: `{err}` should name {key}");
    };
    let sky = |rest: &str| format!("{{ type = \"skyhook\", law = \"linear\", rule = \"on_off\", {rest} }}");
    bad(&sky("c_min = 300.0, c_max = 3000.0, sample_hz = 500.0"), "bandwidth_hz");
    bad(&sky("c_min = 300.0, c_max = 200.0, sample_hz = 500.0, bandwidth_hz = 40.0"), "front.damper.c_max");
    bad(&sky("c_min = -1.0, c_max = 200.0, sample_hz = 500.0, bandwidth_hz = 40.0"), "front.damper.c_min");
    bad(&sky("c_min = 300.0, c_max = 3000.0, sample_hz = 0.0, bandwidth_hz = 40.0"), "front.damper.sample_hz");
    bad(&sky("c_min = 300.0, c_max = 3000.0, sample_hz = 500.0, bandwidth_hz = -4.0"), "front.damper.bandwidth_hz");
    bad(&sky("c_min = 300.0, c_max = 3000.0, sample_hz = 500.0, bandwidth_hz = nan"), "front.damper.bandwidth_hz");
    bad(
        &sky("c_min = 300.0, c_max = 3000.0, c_sky = 10.0, sample_hz = 500.0, bandwidth_hz = 40.0"),
        "front.damper.c_sky",
    );
    bad(&sky("c_min = 300.0, c_max = 3000.0, sample_hz = 500.0, bandwidth_hz = 40.0, gain = 2.0"), "gain");
    bad(
        "{ type = \"skyhook\", law = \"linear\", rule = \"continuous\", c_min = 300.0, c_max = 3000.0, sample_hz = 500.0, bandwidth_hz = 40.0 }",
        "front.damper.c_sky",
    );
    bad(
        "{ type = \"hybrid\", law = \"linear\", c_min = 300.0, c_max = 3000.0, c_h = 1000.0, alpha = 2.0, sample_hz = 500.0, bandwidth_hz = 40.0 }",
        "front.damper.alpha",
    );
    let with_actuator = |a: &str| {
        let text = with(PRESETS[0].1, "front.actuator", a);
        VehicleSpec::from_toml(&text, "test").map(|_| ()).unwrap_err().to_string()
    };
    assert!(with_actuator("{ type = \"external\", f_max = 0.0, bandwidth_hz = 10.0 }").contains("front.actuator.f_max"));
    assert!(with_actuator(
        "{ type = \"skyhook\", c_sky = -1.0, f_max = 10.0, sample_hz = 100.0, bandwidth_hz = 10.0 }"
    )
    .contains("front.actuator.c_sky"));
    // Every on-off and continuous semi-active type, and both actuators, parse and build.
    for damper in [
        skyhook("on_off"),
        skyhook("continuous"),
        "{ type = \"groundhook\", law = \"linear\", rule = \"continuous\", c_min = 300.0, c_max = 3000.0, c_ground = 2000.0, sample_hz = 500.0, bandwidth_hz = inf }".into(),
        "{ type = \"hybrid\", law = \"quadratic\", c_min = 300.0, c_max = 3000.0, c_h = 1000.0, alpha = 0.5, sample_hz = 200.0, bandwidth_hz = 40.0 }".into(),
    ] {
        let m = jounce::vehicles::build(&car(&damper, false), Layout::Full).unwrap();
        assert_eq!(m.commands().len(), 4, "{damper}");
    }
}

#[test]
fn the_symmetric_full_car_with_skyhook_is_the_bicycle() {
    // Left and right see the same road, so each full-car corner's controller sees what
    // the bicycle's axle controller sees: the same commands and motion, to round-off
    // (the equivalence the passive cars are held to in tests/equivalence.rs). Measured:
    // 1.6e-17 m and 1.2e-17 rad; the coefficients 6e-11 N·s/m of ~10³ (c_sky·v_b/v_r
    // amplifies the states' round-off where v_r is small).
    let spec = car(&skyhook("continuous"), false);
    let full = Trace::record(&jounce::vehicles::build(&spec, Layout::Full).unwrap(), &mut Rk4::new(1e-3), 2.0).unwrap();
    let bike =
        Trace::record(&jounce::vehicles::build(&spec, Layout::Bicycle).unwrap(), &mut Rk4::new(1e-3), 2.0).unwrap();
    for (f, b, tol) in [
        ("body.z", "body.z", 1e-14),
        ("body.pitch", "body.pitch", 1e-14),
        ("damper.front_left.command", "damper.front.command", 1e-8),
        ("damper.rear_right.actual", "damper.rear.actual", 1e-8),
    ] {
        let d = common::max_diff(&full.column(f), &bike.column(b));
        assert!(d < tol, "{f} against {b}: {d:e}");
    }
    // Negative control: the bicycle's rear valve is not its front one.
    assert!(common::max_diff(&bike.column("damper.front.command"), &bike.column("damper.rear.command")) > 100.0);
}

/// Every built-in semi-active rule on a car that stands still for 0.5 s before a bump:
/// the rule's inputs are round-off there (~1e-16 m/s), which every rule takes for rest
/// (below `REST_VELOCITY`), so the command is `c_min` until the bump arrives — on every
/// solver.
#[test]
fn controllers_command_c_min_while_the_car_is_at_rest() {
    use jounce::mbd::control::REST_VELOCITY;
    use jounce::vehicles::spec::ProfileSpec;
    assert_eq!(REST_VELOCITY, 1e-9);
    let rules = [
        skyhook("on_off"),
        skyhook("continuous"),
        format!(
            "{{ type = \"groundhook\", law = \"linear\", rule = \"on_off\", c_min = {C_MIN}, c_max = {C_MAX}, \
             sample_hz = {SAMPLE_HZ}, bandwidth_hz = {BANDWIDTH_HZ} }}"
        ),
        format!(
            "{{ type = \"groundhook\", law = \"linear\", rule = \"continuous\", c_min = {C_MIN}, c_max = {C_MAX}, \
             c_ground = 2000.0, sample_hz = {SAMPLE_HZ}, bandwidth_hz = {BANDWIDTH_HZ} }}"
        ),
        format!(
            "{{ type = \"hybrid\", law = \"linear\", c_min = {C_MIN}, c_max = {C_MAX}, c_h = 2000.0, alpha = 0.5, \
             sample_hz = {SAMPLE_HZ}, bandwidth_hz = {BANDWIDTH_HZ} }}"
        ),
    ];
    let solvers = ["rk4", "trapezoid", "tsit45", "bdf", "esdirk34", "trbdf2"];
    let t_bump = 0.5; // [s] when the front wheel reaches the bump
    for (start, at_rest) in [(60.0 / 3.6 * t_bump, true), (0.0, false)] {
        for rule in &rules {
            let mut spec = car(rule, false);
            spec.road.left = ProfileSpec::Bump { height: 0.02, length: 1.0, start };
            let m = common::model(&spec, Layout::Bicycle);
            for name in solvers {
                let tr = record(&m, name, 0.7);
                let t = tr.column("t");
                let mut moved = false;
                for corner in ["front", "rear"] {
                    let cmd = tr.column(&format!("damper.{corner}.command"));
                    for k in (0..t.len()).filter(|&k| t[k] < t_bump) {
                        if at_rest {
                            assert_eq!(cmd[k], C_MIN, "{name}, {rule}: {corner} at t = {} at rest", t[k]);
                        }
                        moved |= cmd[k] != C_MIN;
                    }
                }
                // Negative control: with the bump at the start, the rule works before 0.5 s.
                assert!(at_rest || moved, "{name}, {rule}: the commands move on the road");
            }
        }
    }
}

/// A run of `m` to `t_end` by the solver `name`, every 1 ms.
fn record(m: &Model, name: &str, t_end: f64) -> Trace {
    let adaptive = |method| {
        let mut s = Adaptive::new(method);
        s.rtol = 1e-8;
        s.atol = jounce::solvers::Atol::Scalar(1e-10);
        s.dt_out = 1e-3;
        s
    };
    match name {
        "rk4" => Trace::record(m, &mut Rk4::new(1e-3), t_end),
        "trapezoid" => Trace::record(m, &mut jounce::solvers::Trapezoid::new(1e-3), t_end),
        "tsit45" => Trace::record(m, &mut adaptive(Method::Tsit45), t_end),
        "bdf" => Trace::record(m, &mut adaptive(Method::Bdf), t_end),
        "esdirk34" => Trace::record(m, &mut adaptive(Method::Esdirk34), t_end),
        _ => Trace::record(m, &mut adaptive(Method::TrBdf2), t_end),
    }
    .unwrap()
}
