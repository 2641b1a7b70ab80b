//! The design position: the car stands level (or at its given rake and roll) at static
//! equilibrium, the springs' installed lengths are what the build solves, and the body
//! points move as `z1 = z_CG + a·sin α` with α from static, as reference-case.md says.
//! Every check here has a negative control: the same car with its attitude from gravity
//! (every spring at one free length), which is what jounce built before.

mod common;

use common::{model, run};
use jounce::mbd::Model;
use jounce::validation::checks::corner_loads;
use jounce::vehicles::spec::{AttitudeSpec, CornerOverrideSpec, PayloadSpec, SpringSpec};
use jounce::vehicles::{reference_case, Axle, Layout, VehicleSpec};

const A: f64 = 1.016;
const B: f64 = 2.578 - 1.016;

fn gravity(mut s: VehicleSpec) -> VehicleSpec {
    s.design.attitude = AttitudeSpec::Gravity;
    s
}

fn body_coords(m: &Model) -> Vec<f64> {
    let body = m.body_by_name("body").unwrap();
    let (_, _, b) = m.bodies().nth(body.index()).unwrap();
    let o = m.body_offset(body);
    m.q_static()[o..o + b.ndof()].to_vec()
}

/// Largest |z_point − (z + x·sin α + y·cos α·sin φ)| over a 5-s RK4 run of the
/// reference case, every quantity a recorded deviation from static: the body point's
/// height is the strut's deflection plus its wheel's height.
fn point_kinematics_residual(spec: &VehicleSpec, layout: Layout) -> f64 {
    let m = model(spec, layout);
    let tr = run(&m, 1e-3, 5.0);
    let (z, pitch) = (tr.column("body.z"), tr.column("body.pitch"));
    let roll = if layout == Layout::Full { tr.column("body.roll") } else { vec![0.0; z.len()] };
    let half = 0.5 * spec.body.track_front;
    let corners: Vec<(&str, f64, f64)> = match layout {
        Layout::Full => vec![("front_left", A, half), ("front_right", A, -half), ("rear_left", -B, half)],
        _ => vec![("front", A, 0.0), ("rear", -B, 0.0)],
    };
    let mut worst = 0.0f64;
    for (c, x, y) in corners {
        let defl = tr.column(&format!("spring.{c}.deflection"));
        let wheel = tr.column(&format!("wheel.{c}.z"));
        for i in 0..z.len() {
            let point = defl[i] + wheel[i];
            let expected = z[i] + x * pitch[i].sin() + y * pitch[i].cos() * roll[i].sin();
            worst = worst.max((point - expected).abs());
        }
    }
    worst
}

#[test]
fn at_static_the_body_is_level_and_its_points_move_as_z_plus_a_sin_alpha() {
    for layout in [Layout::Bicycle, Layout::Full] {
        let m = model(&reference_case(), layout);
        // Held by the static solve, not computed: exactly zero.
        assert!(body_coords(&m).iter().all(|q| *q == 0.0), "{layout:?}: {:?}", body_coords(&m));
        // Deflections are differences of absolute heights ~0.1 m: round-off ~1e-17 m per
        // operation; 1e-14 m leaves room for a few of them.
        let r = point_kinematics_residual(&reference_case(), layout);
        assert!(r < 1e-14, "{layout:?}: {r:e} m");
        // Negative control: with the attitude from gravity the body sits 1.09° nose-down
        // and its points move as z + a·(sin(α_s + α) − sin α_s), which differs from
        // z + a·sin α by ~a·α·α_s ~ µm over the run.
        let g = model(&gravity(reference_case()), layout);
        let pitch = body_coords(&g)[1].to_degrees();
        assert!((-1.2..-1.0).contains(&pitch), "{layout:?}: {pitch}°");
        let r = point_kinematics_residual(&gravity(reference_case()), layout);
        assert!(r > 1e-6, "{layout:?}: {r:e} m");
    }
}

#[test]
fn ride_height_and_attitude_stay_put_when_springs_masses_and_payload_change() {
    for layout in [Layout::Bicycle, Layout::Full, Layout::Quarter(Axle::Rear)] {
        for (what, change) in [
            ("front springs +50 %", 1.5f64),
            ("front springs -50 %", 0.5),
            ("rear springs +50 %", -1.5),
            ("rear springs -50 %", -0.5),
            ("body 20 % heavier", 0.0),
        ] {
            let mut s = reference_case();
            let f = change.abs();
            if change == 0.0 {
                s.body.mass *= 1.2;
                s.payload.push(PayloadSpec { mass: 80.0, x: 0.3, y: 0.0 });
            } else {
                let c = if change > 0.0 { &mut s.front } else { &mut s.rear };
                c.spring = SpringSpec::Linear { stiffness: f * 30570.0 };
            }
            let m = model(&s, layout);
            let q = body_coords(&m);
            // The attitude and the CG height are held: exactly zero, far inside 1e-12.
            assert!(q.iter().all(|v| v.abs() <= 1e-12), "{layout:?}, {what}: {q:?}");
            // ... and the car is really at rest there: the residual is round-off of
            // the force sums (the solve's bound is 1e-10 of the weight).
            assert!(m.equilibrium_residual() < 1e-10 * m.weight(), "{layout:?}, {what}");
            // Negative control: the same change with the attitude from gravity moves the
            // body (sag ~ load/k changes by mm; pitch by a fraction of a degree) — where
            // the layout has the changed spring (the rear quarter car has no front one).
            if layout == Layout::Quarter(Axle::Rear) && change > 0.0 {
                continue;
            }
            let g = model(&gravity(s.clone()), layout);
            let base = model(&gravity(reference_case()), layout);
            let moved = body_coords(&g).iter().zip(body_coords(&base)).fold(0.0f64, |w, (a, b)| w.max((a - b).abs()));
            assert!(moved > 1e-3, "{layout:?}, {what}: moved {moved:e}");
        }
    }
}

/// An asymmetric full car: CG 4 cm left of the centreline, a 90 kg driver forward left,
/// 20 kg of luggage behind, a stiffer front-left spring, a heavier rear-right wheel, a
/// front anti-roll bar.
pub fn asymmetric() -> VehicleSpec {
    let mut s = reference_case();
    s.body.y_cg = 0.04;
    s.body.track_rear = 1.52;
    s.payload = vec![PayloadSpec { mass: 90.0, x: 0.25, y: 0.37 }, PayloadSpec { mass: 20.0, x: -1.3, y: -0.1 }];
    s.front.antiroll = Some(15000.0);
    s.front_left =
        Some(CornerOverrideSpec { spring: Some(SpringSpec::Linear { stiffness: 36000.0 }), ..Default::default() });
    s.rear_right = Some(CornerOverrideSpec { unsprung_mass: Some(34.0), ..Default::default() });
    s
}

#[test]
fn an_asymmetric_full_car_stands_level_on_its_closed_form_corner_loads() {
    let s = asymmetric();
    let m = model(&s, Layout::Full);
    assert!(body_coords(&m).iter().all(|q| *q == 0.0), "{:?}", body_coords(&m));
    let loads = corner_loads(&s, Layout::Full).expect("determinate at the design position");
    let mut spread = 0.0f64;
    for l in &loads {
        let tire = m.static_force(m.element_by_name(&format!("tire.{}", l.corner)).unwrap());
        let spring = m.static_force(m.element_by_name(&format!("spring.{}", l.corner)).unwrap());
        // Statics is exact; the solve leaves round-off of kN force sums (~1e-12 N).
        assert!((tire - l.tire).abs() < 1e-9, "{}: tire {tire} vs {}", l.corner, l.tire);
        assert!((spring - l.spring).abs() < 1e-9, "{}: spring {spring} vs {}", l.corner, l.spring);
        spread = spread.max((l.tire - loads[0].tire).abs());
    }
    // The corners really differ (hundreds of N), so the check above is not the symmetric one.
    assert!(spread > 100.0, "{spread}");
    // The anti-roll bar is unloaded at the design position.
    assert_eq!(m.static_force(m.element_by_name("antiroll.front").unwrap()), 0.0);
    // Negative control: built with its attitude from gravity, the same car rolls and
    // pitches, and its corner loads are no longer the design position's.
    let g = model(&gravity(s.clone()), Layout::Full);
    let q = body_coords(&g);
    assert!(q[2].abs() > 1e-4 && q[1].abs() > 1e-3, "{q:?}");
}

#[test]
fn a_rake_angle_is_held_and_the_springs_carry_the_same_loads() {
    let mut s = reference_case();
    s.design.pitch_deg = -0.8; // nose-down rake
    let m = model(&s, Layout::Bicycle);
    assert_eq!(body_coords(&m), vec![0.0, (-0.8f64).to_radians()]);
    // The lever rule is exact for the pitched body (both moments scale with cos θ), so
    // the springs carry the level car's loads.
    let level = model(&reference_case(), Layout::Bicycle);
    for c in ["spring.front", "spring.rear", "tire.front", "tire.rear"] {
        let (a, b) =
            (m.static_force(m.element_by_name(c).unwrap()), level.static_force(level.element_by_name(c).unwrap()));
        assert!((a - b).abs() < 1e-9 * b, "{c}: {a} vs {b}");
    }
    // The installed lengths differ: the front strut is shorter by a·sin θ.
    let offset = |m: &Model, c: &str| m.extension_offset(m.element_by_name(c).unwrap());
    let d = offset(&m, "spring.front") - offset(&level, "spring.front");
    assert!((d - A * (-0.8f64).to_radians().sin()).abs() < 1e-12, "{d}");
}

#[test]
fn symmetric_full_car_and_bicycle_agree_at_the_design_position() {
    // Installed lengths of the lumped axle equal the per-corner ones (both carry their
    // share at the same strut geometry); preloads double.
    let full = model(&reference_case(), Layout::Full);
    let bike = model(&reference_case(), Layout::Bicycle);
    for (f, b) in [("front_left", "front"), ("rear_right", "rear")] {
        let of = full.extension_offset(full.element_by_name(&format!("spring.{f}")).unwrap());
        let ob = bike.extension_offset(bike.element_by_name(&format!("spring.{b}")).unwrap());
        assert!((of - ob).abs() < 1e-14, "{f}: {of} vs {ob}");
        let pf = full.static_force(full.element_by_name(&format!("spring.{f}")).unwrap());
        let pb = bike.static_force(bike.element_by_name(&format!("spring.{b}")).unwrap());
        assert!((2.0 * pf - pb).abs() < 1e-9, "{f}: {pf} vs {pb}");
    }
}

/// The core's design-position solve without any vehicle: a 10 kg mass on an installed
/// spring to the ground, held at z = 0.25 m. Statics: the spring carries m·g, so its
/// free length sits m·g/k above the held height.
#[test]
fn the_core_solves_installed_lengths_for_pinned_coordinates_and_refuses_a_mismatch() {
    use jounce::mbd::{Anchor, Body, BuildError, ElementOptions, LinearSpring, Measure, ModelBuilder, Origin};
    let (m, k, g) = (10.0, 2000.0, 9.81);
    let make = |pin: bool, origin: Origin| -> Result<Model, BuildError> {
        let mut b = ModelBuilder::new(g, 0.0)?;
        let body = b.body("mass", Body::PointMass { mass: m })?;
        let p = b.center(body)?;
        let opts = ElementOptions { origin, load_channel: false, ..ElementOptions::default() };
        b.element("spring", Measure::between(p, Anchor::Ground), Box::new(LinearSpring::new(k).unwrap()), opts)?;
        if pin {
            b.pin(body, 0, 0.25)?;
        }
        b.build()
    };
    let model = make(true, Origin::Installed).unwrap();
    let s = model.element_by_name("spring").unwrap();
    assert_eq!(model.q_static(), &[0.25]);
    assert!((model.static_force(s) - m * g).abs() < 1e-12, "{}", model.static_force(s));
    assert!((model.extension_offset(s) - (0.25 + m * g / k)).abs() < 1e-15, "{}", model.extension_offset(s));
    // Negative control: free, the same spring sags the mass to −m·g/k.
    let free = make(false, Origin::Free).unwrap();
    assert!((free.q_static()[0] + m * g / k).abs() < 1e-15);
    // A pin without an installed element (or the reverse) is not a square problem.
    for (pin, origin) in [(true, Origin::Free), (false, Origin::Installed)] {
        let e = make(pin, origin).unwrap_err();
        assert!(matches!(e, BuildError::Design { .. }) && e.to_string().contains("installed element"), "{e}");
    }
}
