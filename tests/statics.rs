//! Static equilibrium, against closed forms: for linear springs the deflections
//! are load / stiffness, the axle loads follow the lever rule, and every run
//! starts at rest at equilibrium.

mod common;

use common::{model, peak, run};
use jounce::mbd::Model;
use jounce::vehicles::{reference_case, Axle, Layout};

// Reference-case numbers (reference-case.md).
const M: f64 = 1276.0;
const G: f64 = 9.81;
const A: f64 = 1.016;
const WB: f64 = 2.578;
const B: f64 = WB - A;
const K: f64 = 30570.0;
const KT: f64 = 228000.0;
const MF: f64 = 31.5;
const MR: f64 = 30.0;

fn el(model: &Model, name: &str) -> jounce::mbd::ElementId {
    model.element_by_name(name).unwrap_or_else(|| panic!("no element {name}"))
}

/// Relative agreement to 1e-10: Newton stops at updates below 1e-13 m on
/// deflections of ~0.1 m, and the force sums are exact to round-off.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-10 * b.abs()
}

#[test]
fn static_deflections_are_load_over_stiffness() {
    // Per corner: the sprung load of one corner is M·g·b/(2·wheelbase) at the front,
    // M·g·a/(2·wheelbase) at the rear (lever rule; exact for the pitched rigid body).
    let sprung = [("front", M * G * B / (2.0 * WB), MF), ("rear", M * G * A / (2.0 * WB), MR)];
    for (layout, corners, scale) in [
        (Layout::Full, vec!["front_left", "front_right", "rear_left", "rear_right"], 1.0),
        (Layout::Bicycle, vec!["front", "rear"], 2.0),
        (Layout::Quarter(Axle::Front), vec!["front"], 1.0),
        (Layout::Quarter(Axle::Rear), vec!["rear"], 1.0),
    ] {
        let m = model(&reference_case(), layout);
        for c in corners {
            let (_, load, mw) = sprung.iter().find(|(n, ..)| c.starts_with(n)).unwrap();
            let spring = el(&m, &format!("spring.{c}"));
            let tire = el(&m, &format!("tire.{c}"));
            assert!(
                close(m.static_force(spring), scale * load),
                "{layout:?} {c}: {} vs {}",
                m.static_force(spring),
                scale * load
            );
            assert!(close(m.static_extension(spring), -load / K), "{layout:?} {c}");
            let wheel_load = load + mw * G;
            assert!(close(m.static_force(tire), scale * wheel_load), "{layout:?} {c}");
            assert!(close(m.static_extension(tire), -wheel_load / KT), "{layout:?} {c}");
            // Bump stops are measured from static: no force there.
            assert_eq!(m.static_force(el(&m, &format!("bumper_jounce.{c}"))), 0.0);
        }
    }
}

#[test]
fn the_reference_car_sits_nose_down_by_the_spring_difference() {
    // Front springs carry more (b > a) with equal rates, so the body pitches nose-down:
    // sin α = (z_front − z_rear)/wheelbase with each corner sinking by load/k + wheel load/k_t.
    let m = model(&reference_case(), Layout::Bicycle);
    let sink = |load: f64, mw: f64| load / K + (load + mw * G) / KT;
    let zf = -sink(M * G * B / (2.0 * WB), MF);
    let zr = -sink(M * G * A / (2.0 * WB), MR);
    let pitch = ((zf - zr) / WB).asin();
    let q = m.q_static();
    assert!(close(q[1], pitch), "{} vs {pitch}", q[1]);
    assert!(pitch.to_degrees() < -1.0 && pitch.to_degrees() > -1.2, "about one degree: {}", pitch.to_degrees());
}

#[test]
fn runs_start_at_rest_at_equilibrium() {
    for layout in [Layout::Quarter(Axle::Front), Layout::Bicycle, Layout::Full] {
        let m = model(&reference_case(), layout);
        let tr = run(&m, 1e-3, 0.01);
        for (i, name) in tr.names.iter().enumerate() {
            let v = tr.rows[0][i];
            if name == "t" || name.ends_with(".load") || name.starts_with("road.") {
                continue;
            }
            if (name.starts_with("tire.front") && (name.ends_with(".rate") || name.ends_with(".force")))
                || (name.starts_with("wheel.front") && name.ends_with("z_ddot"))
            {
                // The road under a front wheel starts moving at t = 0 (the sine starts with
                // its steepest slope): the tire's rate is the road's, and its damping part
                // c0·|rate| is the only force change, which accelerates the front wheels
                // (checked below).
                continue;
            }
            // Accelerations at equilibrium: round-off of forces ~1e4 N over masses ≥ 30 kg.
            let tol = if name.ends_with("_ddot") { 1e-9 } else { 0.0 };
            assert!(v.abs() <= tol, "{layout:?}: {name} = {v} at t = 0");
        }
        let row = &tr.rows[0];
        let get = |n: &str| row[tr.names.iter().position(|x| x == n).unwrap()];
        let corner = if layout == Layout::Full { "front_left" } else { "front" };
        let scale = if layout == Layout::Bicycle { 2.0 } else { 1.0 };
        // ż0 = 0.03·2π·3 = 0.5655 m/s; the tire extends at −ż0 and pushes c0·ż0 harder.
        let road_rate = 0.03 * 2.0 * std::f64::consts::PI * 3.0;
        assert!((get(&format!("tire.{corner}.rate")) + road_rate).abs() < 1e-12);
        assert!((get(&format!("tire.{corner}.force")) - scale * 100.0 * road_rate).abs() < 1e-9);
        assert!((get(&format!("wheel.{corner}.z_ddot")) - 100.0 * road_rate / MF).abs() < 1e-9);
    }
}

#[test]
fn the_rear_wheel_meets_the_road_a_wheelbase_later() {
    let m = model(&reference_case(), Layout::Bicycle);
    let tr = run(&m, 1e-3, 0.4);
    let t_rear = WB / (60.0 / 3.6); // A/v = 0.15468 s
    assert!((m.breakpoint_times()[0] - t_rear).abs() < 1e-15);
    let t = tr.column("t");
    let road = tr.column("road.rear.z");
    let wheel = tr.column("wheel.rear.z");
    let before: Vec<usize> = (0..t.len()).filter(|&i| t[i] < t_rear).collect();
    let after: Vec<usize> = (0..t.len()).filter(|&i| t[i] > t_rear + 0.05).collect();
    assert!(before.iter().all(|&i| road[i] == 0.0));
    // Before A/v the rear wheel only follows the body through the spring (< 0.5 mm);
    // once on the sine it moves with the road (cm).
    let wheel_before = before.iter().fold(0.0f64, |m, &i| m.max(wheel[i].abs()));
    let wheel_after = after.iter().fold(0.0f64, |m, &i| m.max(wheel[i].abs()));
    assert!(wheel_before < 5e-4, "{wheel_before}");
    assert!(wheel_after > 1e-2, "{wheel_after}");
    // The front starts at once.
    assert!(peak(&tr.column("road.front.z")[..10]) > 0.0);
}
