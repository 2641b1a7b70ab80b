//! The design position: the car stands level (or at its given rake and roll) at static
//! equilibrium, the springs' installed lengths are what the build solves, and the body
//! points move as `z1 = z_CG + a·sin α` with α from static, as reference-case.md says.
//! Every check here has a negative control: the same car with its attitude from gravity
//! (every spring at one free length), which is what jounce built before.

use crate::common;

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
    let b = m.body(body);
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

// --- Load cases: the built car carries added masses with its hardware fixed. ---

const G: f64 = 9.81;
const K_SPRING: f64 = 30570.0; // [N/m] one corner (reference-case.md)
const K_TIRE: f64 = 228000.0; // [N/m] one corner

/// The reference bicycle with a 75-kg driver at its design load (x = 0.3 m from the
/// empty body's CG) and a load case `boot` of `mass` at `x` (from the same point):
/// `small_angle` kinematics if asked, bump stops removed where `stops` is false.
fn laden(mass: f64, x: f64, small_angle: bool, stops: bool) -> VehicleSpec {
    use jounce::vehicles::spec::{KinematicsSpec, LoadCaseSpec};
    let mut s = reference_case();
    s.payload = vec![PayloadSpec { mass: 75.0, x: 0.3, y: 0.0 }];
    if small_angle {
        s.body.kinematics = KinematicsSpec::SmallAngle;
    }
    if !stops {
        for c in [&mut s.front, &mut s.rear] {
            c.bumper_jounce = None;
            c.bumper_rebound = None;
        }
    }
    s.load_case = vec![LoadCaseSpec { name: "boot".into(), payload: vec![PayloadSpec { mass, x, y: 0.0 }] }];
    s.load = Some("boot".into());
    s
}

/// The load case's static state in closed form (linear springs and tires, statics):
/// the added weight `W` at `x` from the empty body's CG shares out over the axles by the
/// lever rule about the other axle (exact for a rigid body: every arm is `x·cos α`),
/// each corner sinks by its share over spring and tire in series, and the body datum
/// follows from the two axle points: `z = z_f − a·sin α`, `sin α = (z_f − z_r)/L`.
/// Returns `(z, α, [strut sag f, r], [tire-load change f, r])` (tire loads per axle).
fn closed_form(mass: f64, x: f64, small_angle: bool) -> (f64, f64, [f64; 2], [f64; 2]) {
    let (a, b) = (A, B);
    let l = a + b;
    let w = mass * G;
    let axle = [w * (x + b) / l, w * (a - x) / l];
    let series = K_SPRING * K_TIRE / (K_SPRING + K_TIRE);
    // Per corner: half the axle's load change.
    let sink = axle.map(|f| 0.5 * f / series);
    let strut = axle.map(|f| -0.5 * f / K_SPRING);
    let (zf, zr) = (-sink[0], -sink[1]);
    let s = (zf - zr) / l;
    let alpha = if small_angle { s } else { s.asin() };
    (zf - a * s, alpha, strut, axle)
}

#[test]
fn a_load_case_sinks_and_pitches_the_car_as_statics_says() {
    use jounce::vehicles::{build_design, load_case_statics};
    // 300 kg in the boot, 0.44 m behind the rear axle (the payload check once refused
    // it: "a payload sits between the axles"), and 120 kg on the front seats.
    for (mass, x) in [(300.0, -2.0), (120.0, 0.4)] {
        for small_angle in [true, false] {
            let spec = laden(mass, x, small_angle, false);
            let l = load_case_statics(&spec, Layout::Bicycle).unwrap().expect("a load case is selected");
            let (z, alpha, strut, axle) = closed_form(mass, x, small_angle);
            let what = format!("{mass} kg at x = {x}, small angle {small_angle}");
            // Newton stops at 1e-13 m; the closed form's round-off is ~1e-16 m.
            assert!((l.z - z).abs() < 1e-9, "{what}: z {} vs {z}", l.z);
            assert!((l.pitch - alpha).abs() < 1e-9, "{what}: pitch {} vs {alpha}", l.pitch);
            assert!(l.pitch.abs() > 1e-3, "{what}: the laden body is no longer level");
            for k in 0..2 {
                let c = &l.corners[k];
                assert!((c.strut - strut[k]).abs() < 1e-9, "{what}: {} strut {} vs {}", c.name, c.strut, strut[k]);
                let change = c.tire_load - c.design_tire_load;
                assert!((change - axle[k]).abs() < 1e-9 * axle[k].abs().max(1.0), "{what}: {} tire {change}", c.name);
            }
            // The design load's car still stands exactly at its design position.
            let design = build_design(&spec, Layout::Bicycle).unwrap();
            assert_eq!(body_coords(&design)[1], 0.0, "{what}");
            assert_eq!(body_coords(&design)[0], 0.0, "{what}");
        }
    }
    // Negative control: the same masses as design payload are a design change, so the
    // springs are re-fitted and the car stays level: no sag.
    let mut refit = laden(300.0, -2.0, false, false);
    refit.payload.push(refit.load_case[0].payload[0]);
    refit.load = None;
    assert_eq!(body_coords(&model(&refit, Layout::Bicycle))[1], 0.0);
}

#[test]
fn jounce_info_prints_the_load_case_statics() {
    let spec = laden(300.0, -2.0, false, false);
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("car.toml");
    std::fs::write(&cfg, toml::to_string(&spec).unwrap()).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(["info", "--config", cfg.to_str().unwrap(), "--load-case", "boot"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let info = String::from_utf8(o.stdout).unwrap();
    let line = info.lines().find(|l| l.contains("body datum")).expect(&info);
    let num =
        |after: &str| -> f64 { line.split(after).nth(1).unwrap().split_whitespace().next().unwrap().parse().unwrap() };
    let (z, alpha, strut, _) = closed_form(300.0, -2.0, false);
    // Printed with 13 significant digits.
    assert!((num(" z ") - z).abs() < 1e-12 + 1e-9 * z.abs(), "{line}");
    assert!((num("pitch ") - alpha).abs() < 1e-12 + 1e-9 * alpha.abs(), "{line}");
    for (corner, sag) in [("front", strut[0]), ("rear", strut[1])] {
        let section = info.split("strut sag").nth(1).expect(&info);
        let row = section.lines().find(|l| l.trim_start().starts_with(corner)).unwrap();
        let printed: f64 = row.split_whitespace().nth(1).unwrap().parse().unwrap();
        assert!((printed - sag).abs() < 1e-12, "{row}");
    }
}

/// The laden reference bicycle with a *linear* stepped damper at the rear whose one hole
/// edge lies `edge` along the stroke, on a 1-mm, 3-Hz sine: the coefficient the damper
/// shows, `−force/rate` from its channels (the axle's, so ÷2), over the run's samples
/// that move. Each such sample must be one zone's.
fn rear_coefficients(edge: f64) -> Vec<f64> {
    use jounce::vehicles::spec::{DamperShape, DamperSpec, ProfileSpec};
    let mut spec = laden(300.0, -2.0, false, true);
    spec.rear.damper = DamperSpec::PositionStepped {
        law: DamperShape::Linear,
        holes: vec![edge],
        c: vec![4000.0, 1500.0],
        rebound: None,
        hole_width: 0.0,
    };
    spec.road.left = ProfileSpec::Sine { amplitude: 0.001, frequency: Some(3.0), wavelength: None, start: 0.0 };
    let tr = run(&model(&spec, Layout::Bicycle), 1e-3, 2.0);
    let (f, v) = (tr.column("damper.rear.force"), tr.column("damper.rear.rate"));
    f.iter().zip(&v).filter(|(_, v)| v.abs() > 1e-4).map(|(f, v)| -f / (2.0 * v)).collect()
}

#[test]
fn the_self_adjustable_dampers_holes_stay_in_the_cylinder() {
    // The laden rear strut sits 56.3 mm deeper than at the design position (the closed
    // form above); a hole edge 30 mm into compression lies between the two.
    let (_, _, strut, _) = closed_form(300.0, -2.0, false);
    let sag = strut[1];
    assert!(sag < -0.05, "{sag}");
    // The stroke stays within ±2 mm of the static point on the 1-mm road, so every
    // moving sample is in the zone of the static point: the deeper (harder) one.
    let c = rear_coefficients(-0.03);
    assert!(c.len() > 500);
    for x in &c {
        assert!((x - 4000.0).abs() < 1e-9 * 4000.0, "the laden car rests in the deeper zone: c = {x}");
    }
    // Negative control: the stroke re-zeroed at the load case's static state is the
    // same damper with its hole moved down by the sag; the car is then in the soft zone
    // and the check above fails.
    let moved = rear_coefficients(-0.03 + sag);
    assert!(moved.iter().all(|x| (x - 1500.0).abs() < 1e-9 * 1500.0), "{:?}", &moved[..3]);
}

#[test]
fn a_laden_cars_jounce_stop_engages_on_a_bump_the_design_load_clears() {
    use jounce::vehicles::spec::ProfileSpec;
    // A 25-mm, 1-m raised-cosine bump 5 m ahead, at 60 km/h.
    let bumpy = |mut s: VehicleSpec| {
        s.road.left = ProfileSpec::Bump { height: 0.025, length: 1.0, start: 5.0 };
        s
    };
    let stop_force = |s: &VehicleSpec| {
        let tr = run(&model(s, Layout::Bicycle), 1e-3, 1.5);
        common::peak(&tr.column("bumper_jounce.rear.force"))
    };
    let spec = bumpy(laden(300.0, -2.0, false, true));
    let mut design = spec.clone();
    design.load = None;
    assert_eq!(stop_force(&design), 0.0, "the design-load car clears the 60-mm gap");
    // 56 mm of the gap are gone at rest: the bump closes the remaining 4 mm. 100 N is
    // 0.17 mm into the axle's 2 × 300 kN/m stop: any real contact, not round-off.
    let f = stop_force(&spec);
    assert!(f > 100.0, "the laden car hits its jounce stop: {f} N");
}

#[test]
fn bad_load_cases_are_refused_naming_the_key() {
    use jounce::vehicles::build;
    let err = |s: &VehicleSpec| build(s, Layout::Bicycle).map(|_| ()).unwrap_err().to_string();
    let mut s = laden(300.0, -2.0, false, true);
    s.load = Some("boat".into());
    let e = err(&s);
    assert!(e.contains("load = boat") && e.contains("design, boot"), "{e}");
    // Outside the body: 1 m behind the rear axle is the bumper (body.overhang_rear).
    let mut s = laden(300.0, -B - 1.2, false, true);
    let e = err(&s);
    assert!(e.contains("load_case[0].payload[0].x") && e.contains("outside the body"), "{e}");
    s.body.overhang_rear = 1.5;
    assert!(build(&s, Layout::Bicycle).is_ok(), "a longer body carries it");
    // 3 t at the rear bumper lifts the front wheels at rest (the front axle's 8.2 kN
    // less 3000·g·0.9/2.578 = 10.3 kN by the lever rule).
    let s = laden(3000.0, -B - 0.9, false, true);
    let e = err(&s);
    assert!(e.contains("load_case[0].payload") && e.contains("tire of corner front") && e.contains("lifts off"), "{e}");
    // A name that is the design load's, or given twice.
    let mut s = laden(100.0, 0.0, false, true);
    s.load_case[0].name = "design".into();
    s.load = None;
    assert!(err(&s).contains("load_case[0].name"), "{}", err(&s));
    let mut s = laden(100.0, 0.0, false, true);
    s.load_case.push(s.load_case[0].clone());
    assert!(err(&s).contains("load_case[1].name = boot: named twice"), "{}", err(&s));
    // The bicycle cannot carry a load off the centreline.
    let mut s = laden(100.0, 0.0, false, true);
    s.load_case[0].payload[0].y = 0.3;
    assert!(err(&s).contains("load_case[0].payload[0].y"), "{}", err(&s));
}

#[test]
fn seats_and_payloads_are_measured_from_the_empty_bodys_cg() {
    use jounce::ride::{run::seat_signal, Seat};
    // A seat at the empty body's CG of the laden car moves as the body datum does:
    // its acceleration is body.z_ddot + (datum arm)·pitch terms; checked through the
    // datum's height, which a 0.5-m seat offset must change by 0.5·sin α at rest.
    let spec = laden(300.0, -2.0, false, false);
    let m = model(&spec, Layout::Bicycle);
    let body = m.body_by_name("body").unwrap();
    let mp = spec.loaded_mass_properties().unwrap();
    assert_eq!(m.datum(body), [-mp.cx, 0.0], "the datum is the empty body's CG in the combined CG's frame");
    assert!(mp.cx < -0.1, "the boot load moves the combined CG back: {}", mp.cx);
    let tr = run(&m, 1e-3, 1.0);
    // At the datum, the seat's acceleration is the point's: z̈ + x_d·(cos α·α̈ − sin α·α̇²).
    let seat = Seat::floor("datum", 0.0, 0.0);
    let (a, _) = seat_signal(&m, &tr, &seat, 0.0).unwrap();
    let (zdd, p, pd, pdd) =
        (tr.column("body.z_ddot"), tr.column("body.pitch"), tr.column("body.pitch_dot"), tr.column("body.pitch_ddot"));
    let alpha0 = body_coords(&m)[1];
    let xd = -mp.cx;
    for k in 0..a.len() {
        let al = alpha0 + p[k];
        let want = zdd[k] + xd * (al.cos() * pdd[k] - al.sin() * pd[k] * pd[k]);
        assert!((a[k] - want).abs() < 1e-9 * (1.0 + want.abs()), "t = {}: {} vs {want}", tr.rows[k][0], a[k]);
    }
    // Negative control: a seat at the combined CG (x = cx from the datum) is not it.
    let cg = Seat::floor("cg", mp.cx, 0.0);
    let (b, _) = seat_signal(&m, &tr, &cg, 0.0).unwrap();
    assert!(common::max_diff(&b, &zdd) < 1e-12, "the combined CG's acceleration is body.z_ddot");
    assert!(common::max_diff(&a, &b) > 1e-3);
}

/// A laden car at exact rest on a flat road stays there, and its channels, measured from
/// its own static state (docs/conventions.md), read zero: body, struts, stops, tires.
/// Negative control: started from the design load's static state instead, the same car
/// falls by its sag.
#[test]
fn a_laden_car_at_rest_reads_zero_on_every_channel() {
    use jounce::solvers::{ModelSystem, Rk4, Solver};
    use jounce::vehicles::spec::ProfileSpec;
    let mut spec = laden(300.0, -2.0, false, true);
    spec.road.left = ProfileSpec::Flat {};
    let m = model(&spec, Layout::Bicycle);
    let tr = run(&m, 1e-3, 1.0);
    // Every channel but t and the loads is a deviation from the static state, which
    // holds to round-off: forces of ~1e4 N to 1e-14 of the car's weight (measured 1.8e-11
    // N, ~20 ulps of the tire load), motions to 1e-12 in SI units (measured 3.7e-13 m/s²
    // at the wheels: a few ulps of the 1e2-m/s² terms that cancel there).
    let weight = m.weight();
    for (k, c) in m.channels().iter().enumerate() {
        if c.name == "t" || c.name.ends_with(".load") {
            continue;
        }
        let worst = tr.rows.iter().fold(0.0f64, |a, r| a.max(r[k].abs()));
        let bound = if c.unit == "N" { 1e-14 * weight } else { 1e-12 };
        assert!(worst < bound, "{}: {worst:e} (bound {bound:e})", c.name);
    }
    let design = jounce::vehicles::build_design(&spec, Layout::Bicycle).unwrap();
    let mut x = design.static_state();
    let mut sys = ModelSystem::new(&m);
    Rk4::new(1e-3).solve(&mut sys, 0.0, 0.2, &mut x, &mut |_t: f64, _x: &[f64]| Ok(())).unwrap();
    let moved = (x[1] - design.static_state()[1]).abs();
    assert!(moved > 1e-3, "from the design load's static state the laden body pitches: {moved:e} rad");
}
