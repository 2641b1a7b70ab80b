//! Every check passes on the reference case and fails on a deliberately perturbed
//! model: a check that cannot fail proves nothing.

use jounce_solvers::{ModelSystem, OdeSystem, Rk4, Trace};
use jounce_validation::{checks, linear, paper, reference_trace, Status};
use jounce_vehicles::spec::{DamperSpec, KinematicsSpec, ProfileSpec};
use jounce_vehicles::{build, reference_case, Axle, Layout, VehicleSpec};

fn with(f: impl Fn(&mut VehicleSpec)) -> VehicleSpec {
    let mut s = reference_case();
    f(&mut s);
    s
}

fn model(s: &VehicleSpec, l: Layout) -> jounce_vehicles::CarModel {
    build(s, l).unwrap()
}

#[test]
fn force_balance_fails_with_a_wrong_mass() {
    // The trace of the nominal car, judged with a model whose wheels are 10 % heavier.
    for layout in [Layout::Quarter(Axle::Front), Layout::Bicycle, Layout::Full] {
        let nominal = model(&reference_case(), layout);
        let trace = reference_trace(&nominal).unwrap();
        assert!(checks::force_balance(&nominal, &trace).passed, "{layout:?}");
        let heavy = model(&with(|s| s.front.unsprung_mass *= 1.1), layout);
        let r = checks::force_balance(&heavy, &trace);
        assert!(!r.passed, "{layout:?}: {}", r.measured);
    }
}

#[test]
fn damping_law_fails_with_damping_times_1_1() {
    let nominal = model(&reference_case(), Layout::Full);
    let trace = reference_trace(&nominal).unwrap();
    assert!(checks::damping_law(&nominal, &trace).iter().all(|r| r.passed));
    let stiffer = model(&with(|s| s.rear.damper = DamperSpec::Quadratic { c: 3300.0 }), Layout::Full);
    let rs = checks::damping_law(&stiffer, &trace);
    assert!(rs.iter().filter(|r| r.id.contains("rear")).all(|r| !r.passed));
    assert!(rs.iter().filter(|r| r.id.contains("front")).all(|r| r.passed));
}

#[test]
fn equivalence_fails_on_an_asymmetric_road_and_off_index_one() {
    let bump = with(|s| {
        s.road.left = ProfileSpec::Flat {};
        s.road.right = Some(ProfileSpec::Bump { height: 0.02, length: 1.0, start: 5.0 });
    });
    let full = model(&bump, Layout::Full);
    let mut sym = bump.clone();
    sym.road.right = None;
    let bike = model(&sym, Layout::Bicycle);
    let pairs = checks::full_to_bicycle_pairs(&bike);
    let r = checks::trace_residual(
        &Trace::record(&full, &mut Rk4::new(1e-3), 1.0).unwrap(),
        &Trace::record(&bike, &mut Rk4::new(1e-3), 1.0).unwrap(),
        &pairs,
    );
    assert!(r > 1e-3, "{r}");
    // I_yy = 1.2·M·a·b: the bicycle no longer splits into two quarter cars.
    assert!(checks::index_one_residual(&reference_case(), KinematicsSpec::SmallAngle, 1.0).unwrap() < 1e-8);
    assert!(checks::index_one_residual(&reference_case(), KinematicsSpec::SmallAngle, 1.2).unwrap() > 1e-3);
}

/// The exact full-car body without its velocity terms (a missing term).
struct MissingVelocityTerms<'m> {
    inner: ModelSystem<'m>,
    spec: VehicleSpec,
}

impl OdeSystem for MissingVelocityTerms<'_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.inner.rhs(t, x, dx);
        let n = self.inner.model.ndof();
        let f = self.inner.model.generalized_forces(&self.inner.ws);
        let (s, c) = x[2].sin_cos();
        let b = &self.spec.body;
        dx[n + 1] = f[1] / (b.i_yy * c * c + b.i_zz * s * s);
        dx[n + 2] = f[2] / b.i_xx;
    }
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) {
        self.inner.jacobian(t, x, jac);
    }
}

#[test]
fn energy_conservation_fails_with_a_missing_velocity_term() {
    let spec = checks::conservative(&reference_case());
    let m = model(&spec, Layout::Full);
    assert!(checks::energy_drift(&m, &mut ModelSystem::new(&m)).unwrap() < 1e-9);
    let d = checks::energy_drift(&m, &mut MissingVelocityTerms { inner: ModelSystem::new(&m), spec: spec.clone() })
        .unwrap();
    assert!(d > 1e-6, "{d}");
}

#[test]
fn energy_balance_fails_with_misbooked_damping() {
    for layout in [Layout::Quarter(Axle::Rear), Layout::Bicycle, Layout::Full] {
        let m = model(&reference_case(), layout);
        assert!(checks::energy_balance_residual(&m, 2.0, 1.0).unwrap() < 1e-6, "{layout:?}");
        assert!(checks::energy_balance_residual(&m, 2.0, 1.1).unwrap() > 1e-2, "{layout:?}");
    }
}

#[test]
fn the_paper_checks_fail_the_wrong_way_round() {
    let spec = reference_case();
    let bike = model(&spec, Layout::Bicycle);
    let x0 = bike.static_state();
    // The corrected sign does not grow, the printed one does (the check's two sides).
    assert!(paper::growth_rate(&mut paper::PaperBicycle::new(&spec, 1.0, true).unwrap(), &x0) <= 1e-6);
    assert!(paper::growth_rate(&mut paper::PaperBicycle::new(&spec, -1.0, true).unwrap(), &x0) > 1.0);
    // Typed out literally (one corner per axle) it is not the generic bicycle.
    let mut literal = paper::PaperBicycle::new(&spec, 1.0, false).unwrap();
    assert!(paper::typed_vs_generic(&bike, &mut literal, 1.0).unwrap() > 1e-2);
}

#[test]
fn modes_fail_against_the_wrong_closed_form() {
    let spec = checks::conservative(&reference_case());
    let mut s = spec.clone();
    s.body.kinematics = KinematicsSpec::SmallAngle;
    let q = model(&s, Layout::Quarter(Axle::Front));
    let right = linear::quarter_frequencies(&s, 1.0).unwrap();
    let wrong = linear::quarter_frequencies(&s, 1.1).unwrap();
    assert!(linear::frequency_error(&q, &right[..2]) < 1e-8);
    assert!(linear::frequency_error(&q, &wrong[..2]) > 1e-2);
}

#[test]
fn the_frf_check_fails_without_the_rear_delay() {
    // The complex solve with every contact at the front station (no delay) disagrees
    // with the time-domain tail: the rear wheel's phase matters.
    for layout in [Layout::Bicycle, Layout::Full, Layout::Quarter(Axle::Rear)] {
        assert!(linear::frf_residual(&reference_case(), layout, false).unwrap() < 1e-6);
        let r = linear::frf_residual(&reference_case(), layout, true).unwrap();
        assert!(r > 1e-2, "{layout:?}: {r}");
    }
}

#[test]
fn convergence_fails_across_an_unresolved_kink() {
    // The order-4 claim is refuted on the reference road with breakpoint stepping off.
    let m = model(
        &with(|s| {
            for c in [&mut s.front, &mut s.rear] {
                c.damper = DamperSpec::Linear { c: 1500.0 };
            }
        }),
        Layout::Bicycle,
    );
    let run = |dt: f64| {
        let mut s = Rk4::new(dt);
        s.step_onto_breakpoints = false;
        s.every = (8e-3 / dt).round() as usize;
        Trace::record(&m, &mut s, 0.5).unwrap()
    };
    let reference = Trace::record(&m, &mut Rk4::new(1e-3 / 64.0).with_every(512), 0.5).unwrap();
    let err = |tr: &Trace| {
        tr.states
            .iter()
            .zip(&reference.states)
            .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
            .fold(0.0, f64::max)
    };
    let p = (err(&run(2e-3)) / err(&run(1e-3))).log2();
    assert!((p - 4.0).abs() > 0.2, "{p}");
}

#[test]
fn statics_fail_with_the_axles_swapped() {
    // The lever rule with a and b exchanged does not describe the computed equilibrium.
    let m = model(&reference_case(), Layout::Bicycle);
    let mut swapped = reference_case();
    swapped.body.a = 1.562;
    let rs = checks::statics(&swapped, Layout::Bicycle, &m);
    assert!(rs.iter().any(|r| r.id == "statics/spring-deflection" && !r.passed));
    assert!(checks::statics(&reference_case(), Layout::Bicycle, &m).iter().all(|r| r.passed));
}

#[test]
fn the_design_position_check_fails_on_a_car_whose_attitude_gravity_set() {
    // The same car built with every spring at one free length sits 1.09° nose-down.
    let gravity = with(|s| s.design.attitude = jounce_vehicles::spec::AttitudeSpec::Gravity);
    let m = model(&gravity, Layout::Bicycle);
    let rs = checks::statics(&reference_case(), Layout::Bicycle, &m);
    let r = rs.iter().find(|r| r.id == "statics/design-position").unwrap();
    assert!(!r.passed && r.measured > 0.018, "{}", r.measured);
    // A rake asked for and not built fails too.
    let raked = with(|s| s.design.pitch_deg = 0.5);
    let m = model(&reference_case(), Layout::Bicycle);
    assert!(checks::statics(&raked, Layout::Bicycle, &m)
        .iter()
        .any(|r| r.id == "statics/design-position" && !r.passed));
}

/// An asymmetric full car: lateral CG offset, a driver, a stiffer corner, a bar.
fn asymmetric() -> VehicleSpec {
    with(|s| {
        s.body.y_cg = 0.04;
        s.payload = vec![jounce_vehicles::spec::PayloadSpec { mass: 90.0, x: 0.25, y: 0.37 }];
        s.front.antiroll = Some(15000.0);
        s.rear_left = Some(jounce_vehicles::spec::CornerOverrideSpec {
            spring: Some(jounce_vehicles::spec::SpringSpec::Linear { stiffness: 36000.0 }),
            ..Default::default()
        });
    })
}

#[test]
fn corner_loads_fail_with_the_driver_on_the_other_side() {
    let s = asymmetric();
    let m = model(&s, Layout::Full);
    assert!(checks::statics(&s, Layout::Full, &m).iter().all(|r| r.passed));
    // The driver moved to the right: the corner loads by statics are ~60 N apart from
    // the model's; the residual and the total load still pass.
    let mirrored = with(|t| {
        *t = s.clone();
        t.payload[0].y = -0.37;
    });
    let rs = checks::statics(&mirrored, Layout::Full, &m);
    let r = rs.iter().find(|r| r.id == "statics/corner-loads").unwrap();
    assert!(!r.passed && r.measured > 10.0, "{}", r.measured);
    assert!(rs.iter().find(|r| r.id == "statics/tire-loads").unwrap().passed);
}

#[test]
fn an_asymmetric_full_car_passes_the_checks_that_hold_for_any_car() {
    let r = jounce_validation::validate(&asymmetric(), Layout::Full, "asymmetric").unwrap();
    assert!(r.passed(), "{}", r.table());
    let ids: Vec<&str> = r.results.iter().map(|c| c.id.as_str()).collect();
    for id in
        ["force-balance", "energy/conservation", "energy/balance", "statics/design-position", "statics/corner-loads"]
    {
        assert!(ids.contains(&id), "no {id}: {ids:?}");
    }
    // The bicycle-based families do not apply, and say why: the bicycle cannot be built.
    for c in r.results.iter().filter(|c| ["equivalence", "paper", "modes", "frf"].contains(&c.id.as_str())) {
        assert!(c.status == Status::NotApplicable && c.note.contains("not left–right symmetric"), "{c:?}");
    }
    assert_eq!(r.count(Status::NotApplicable), 4, "{}", r.table());
}

#[test]
fn the_whole_validation_passes_on_the_reference_case_for_every_vehicle() {
    for layout in [Layout::Quarter(Axle::Front), Layout::Quarter(Axle::Rear), Layout::Bicycle, Layout::Full] {
        let r = jounce_validation::validate(&reference_case(), layout, "reference").unwrap();
        assert!(r.passed(), "{}", r.table());
        let ids: Vec<&str> = r.results.iter().map(|c| c.id.split('/').next().unwrap()).collect();
        for family in
            ["force-balance", "damping-law", "equivalence", "energy", "paper", "modes", "frf", "convergence", "statics"]
        {
            assert!(ids.contains(&family), "{layout:?}: no {family} check");
        }
    }
}

#[test]
fn validation_runs_on_tables_bars_and_top_mounts() {
    // A car that is not the paper's: table spring and damper, anti-roll bars, and the
    // stiff preset's top mounts. Every check that applies passes; the linear-only ones
    // (frequency response, closed-form modes) and the paper's exhibit step aside.
    use jounce_vehicles::spec::SpringSpec;
    let mut s = jounce_vehicles::preset("stiff").unwrap();
    s.front.spring =
        SpringSpec::Table { extension: vec![-0.3, -0.15, 0.0, 0.1], force: vec![11000.0, 4400.0, 0.0, -3000.0] };
    s.front.damper =
        DamperSpec::Table { rate: vec![-1.0, -0.2, 0.0, 0.3, 1.0], force: vec![2500.0, 900.0, 0.0, -1100.0, -3000.0] };
    s.front.antiroll = Some(12000.0);
    for layout in [Layout::Quarter(Axle::Front), Layout::Full] {
        let r = jounce_validation::validate(&s, layout, "tables").unwrap();
        assert!(r.passed(), "{}", r.table());
        // The paper's exhibit and the frequency response do not apply (not the paper's
        // laws; a table spring), and say so; nothing else is set aside.
        for c in r.results.iter().filter(|c| c.id.starts_with("frf") || c.id.starts_with("paper")) {
            assert!(c.status == Status::NotApplicable && !c.note.is_empty(), "{c:?}");
        }
        assert!(r.count(Status::Pass) + r.count(Status::NotApplicable) == r.results.len());
    }
}

#[test]
fn tire_loads_fail_when_something_else_carries_weight() {
    // A 50 kg mass hung from the ground (not from the car): the tires no longer carry
    // the whole weight of the model's bodies.
    use jounce_mbd::{Anchor, Body, ElementOptions, LinearSpring, Measure};
    let spec = reference_case();
    let mut asm = jounce_vehicles::assemble(&spec, Layout::Bicycle).unwrap();
    let b = &mut asm.builder;
    let hanger = b.body("hanger", Body::PointMass { mass: 50.0 }).unwrap();
    let p = b.center(hanger).unwrap();
    b.element(
        "hook",
        Measure::between(p, Anchor::Ground),
        Box::new(LinearSpring::new(1e4).unwrap()),
        ElementOptions::default(),
    )
    .unwrap();
    let m = asm.build().unwrap();
    let loads = checks::statics(&spec, Layout::Bicycle, &m);
    let r = loads.iter().find(|r| r.id == "statics/tire-loads").unwrap();
    assert!(!r.passed, "{} vs {}", r.measured, r.reference);
    assert!(loads.iter().find(|r| r.id == "statics/residual").unwrap().passed);
}

#[test]
fn a_model_rk4_cannot_carry_is_an_error_not_a_panic() {
    // Every step fails: after dt0 … dt0/1024 the helper gives up with the smallest step tried.
    let r = jounce_validation::largest_stable(1e-3, |_, _| Err::<(), _>("blew up"));
    match r {
        Err(jounce_validation::ValidationError::Unstable { dt }) => assert_eq!(dt, 1e-3 / 1024.0),
        other => panic!("expected Unstable, got {other:?}"),
    }
    // The k-th attempt runs at dt0/2ᵏ: the first success is returned with its step.
    let (k, dt) = jounce_validation::largest_stable(1e-3, |dt, k| if dt < 3e-4 { Ok(k) } else { Err(()) }).unwrap();
    assert_eq!((k, dt), (2, 2.5e-4));
}

#[test]
fn a_config_error_stays_in_the_source_chain() {
    // The CLI picks exit code 2 by finding a ConfigError among the causes.
    let cfg = jounce_vehicles::VehicleSpec::from_toml("gravity = ", "t.toml").unwrap_err();
    let e = jounce_validation::ValidationError::from(cfg);
    let source = std::error::Error::source(&e).expect("the config error is the source");
    assert!(source.downcast_ref::<jounce_vehicles::ConfigError>().is_some());
}
