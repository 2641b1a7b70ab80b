//! The self-adjustable (stroke-stepped) damper of the seed authors (Niculescu): its
//! force is its schedule at every recorded point, its hole edges are state events
//! located to a nanosecond, and the energy books close across its switches.

use crate::common;

use jounce::solvers::{Adaptive, Atol, Method, Rk4, Trace};
use jounce::vehicles::spec::{DamperShape, DamperSpec};
use jounce::vehicles::{reference_case, Layout, VehicleSpec};

const HOLES: [f64; 3] = [-0.008, 0.002, 0.009];
/// Compression: the deeper the stroke, the more holes covered, the harder the damper.
const COMPRESSION: [f64; 4] = [4500.0, 3000.0, 2200.0, 1800.0];
const REBOUND: [f64; 4] = [6000.0, 4200.0, 3200.0, 2600.0];

fn stepped() -> DamperSpec {
    DamperSpec::PositionStepped {
        law: DamperShape::Quadratic,
        holes: HOLES.to_vec(),
        c: COMPRESSION.to_vec(),
        rebound: Some(REBOUND.to_vec()),
        hole_width: 0.0,
    }
}

fn spec() -> VehicleSpec {
    let mut s = reference_case();
    s.front.damper = stepped();
    s.rear.damper = stepped();
    s
}

/// The schedule, written out independently of the law: the zone is the number of hole
/// edges at or below the stroke.
fn schedule(stroke: f64, rate: f64) -> f64 {
    let zone = HOLES.iter().filter(|&&h| h <= stroke).count();
    let c = if rate < 0.0 { COMPRESSION[zone] } else { REBOUND[zone] };
    -c * rate * rate.abs()
}

#[test]
fn the_force_is_the_schedule_at_every_recorded_point() {
    let m = common::model(&spec(), Layout::Bicycle);
    let tr = Trace::record(&m, &mut Rk4::new(1e-3), 5.0).unwrap();
    for corner in ["front", "rear"] {
        let (s, v, f) = (
            tr.column(&format!("damper.{corner}.deflection")),
            tr.column(&format!("damper.{corner}.rate")),
            tr.column(&format!("damper.{corner}.force")),
        );
        let mut visited = [0usize; 4];
        for k in 0..s.len() {
            // The bicycle's damper stands for the axle's two (scale 2, exact in binary).
            assert_eq!(
                f[k],
                2.0 * schedule(s[k], v[k]),
                "{corner} at t = {}: stroke {}, rate {}",
                tr.rows[k][0],
                s[k],
                v[k]
            );
            visited[HOLES.iter().filter(|&&h| h <= s[k]).count()] += 1;
        }
        assert!(visited.iter().all(|&n| n > 50), "{corner}: every zone is run through: {visited:?}");
    }
    // Negative control: the plain quadratic damper of the middle zone is not the schedule.
    let mut plain = reference_case();
    plain.front.damper = DamperSpec::AsymmetricQuadratic { compression: COMPRESSION[1], rebound: REBOUND[1] };
    let tr = Trace::record(&common::model(&plain, Layout::Bicycle), &mut Rk4::new(1e-3), 5.0).unwrap();
    let (s, v, f) =
        (tr.column("damper.front.deflection"), tr.column("damper.front.rate"), tr.column("damper.front.force"));
    assert!((0..s.len()).any(|k| f[k] != 2.0 * schedule(s[k], v[k])));
}

/// Where the stroke crosses `edge` within output interval `k` of a dense trace: the
/// root of the cubic Hermite interpolant of (stroke, rate), by bisection. With a 10 µs
/// grid its error is ~h⁴·s''''/384 ≈ 1e-19 m, far below the solver's own.
fn crossing(t: &[f64], s: &[f64], v: &[f64], k: usize, edge: f64) -> f64 {
    let h = t[k + 1] - t[k];
    let p = |u: f64| {
        let (u2, u3) = (u * u, u * u * u);
        (2.0 * u3 - 3.0 * u2 + 1.0) * s[k]
            + (u3 - 2.0 * u2 + u) * h * v[k]
            + (-2.0 * u3 + 3.0 * u2) * s[k + 1]
            + (u3 - u2) * h * v[k + 1]
            - edge
    };
    let (mut a, mut b) = (0.0, 1.0);
    for _ in 0..60 {
        let c = 0.5 * (a + b);
        if (p(a) <= 0.0) == (p(c) <= 0.0) {
            a = c;
        } else {
            b = c;
        }
    }
    t[k] + 0.5 * (a + b) * h
}

#[test]
fn hole_edges_are_state_events_located_to_a_nanosecond() {
    let m = common::model(&spec(), Layout::Bicycle);
    let mut solver = Adaptive::new(Method::Tsit45);
    solver.events = true;
    solver.rtol = 1e-10;
    solver.atol = Atol::Scalar(1e-12);
    solver.dt_out = 1e-5;
    let tr = Trace::record(&m, &mut solver, 1.0).unwrap();
    let t = tr.column("t");
    let mut checked = 0;
    for corner in ["front", "rear"] {
        let (s, v) = (tr.column(&format!("damper.{corner}.deflection")), tr.column(&format!("damper.{corner}.rate")));
        let name = format!("damper.{corner}");
        let events: Vec<f64> = solver.found.iter().filter(|e| e.name == name).map(|e| e.t).collect();
        // Every crossing of every edge on the dense output, located independently.
        let mut crossings = vec![];
        for edge in HOLES {
            for k in 0..s.len() - 1 {
                if (s[k] < edge) != (s[k + 1] < edge) && t[k + 1] > t[k] {
                    crossings.push(crossing(&t, &s, &v, k, edge));
                }
            }
        }
        crossings.sort_by(f64::total_cmp);
        crossings.dedup_by(|a, b| (*a - *b).abs() < 1e-7); // an event time is an output row: one crossing, two intervals
        assert_eq!(events.len(), crossings.len(), "{corner}: events {events:?}, crossings {crossings:?}");
        for (e, c) in events.iter().zip(&crossings) {
            assert!((e - c).abs() < 1e-9, "{corner}: event at {e:.12} s, crossing at {c:.12} s");
            checked += 1;
        }
    }
    assert!(checked >= 8, "{checked} crossings checked");
}

#[test]
fn the_energy_books_close_across_the_switches() {
    use jounce::validation::checks::{energy_balance_residual, energy_balance_residual_located};
    let m = common::model(&spec(), Layout::Bicycle);
    // With the hole edges located as events (TSIT45, rtol 1e-11), every switch is a
    // restart: the books close to the tolerance's level.
    let located = energy_balance_residual_located(&m, 2.0, 1.0).unwrap();
    // RK4 at 0.1 ms steps across the force steps, and pays for each with its order.
    let rk4 = energy_balance_residual(&m, 2.0, 1.0).unwrap();
    eprintln!("energy balance residual of the stepped damper: {located:.3e} located, {rk4:.3e} RK4 across the steps");
    assert!(located < 1e-9, "{located:e}");
    assert!(rk4 < 1e-6, "the validation check's own bound: {rk4:e}");
    // Negative control: the dissipation booked ×1.1 misses by ~10 % of it.
    let wrong = energy_balance_residual_located(&m, 2.0, 1.1).unwrap();
    assert!(wrong > 0.05, "{wrong:e}");
}

#[test]
fn the_toml_form_and_its_errors() {
    let base = jounce::vehicles::PRESETS.iter().find(|(n, _)| *n == "reference").unwrap().1;
    // `damper = { ... }` of the front axle.
    let with = |damper: &str| {
        let value = damper.strip_prefix("damper = ").unwrap_or_else(|| panic!("`{damper}` is a damper line"));
        jounce_testkit::edit::with(base, "front.damper", value)
    };
    let ok = with(
        r#"damper = { type = "position_stepped", law = "quadratic", holes = [-0.008, 0.002, 0.009], c = [4500.0, 3000.0, 2200.0, 1800.0], rebound = [6000.0, 4200.0, 3200.0, 2600.0] }"#,
    );
    assert_ne!(ok, base, "the preset's front damper line was replaced");
    let s = VehicleSpec::from_toml(&ok, "t").unwrap();
    assert_eq!(s.front.damper, stepped());
    let table = with(
        r#"damper = { type = "position_table", law = "linear", stroke = [-0.02, 0.0, 0.02], c = [2500.0, 1500.0, 1200.0] }"#,
    );
    assert!(VehicleSpec::from_toml(&table, "t").is_ok());
    for (damper, want) in [
        (
            r#"damper = { type = "position_stepped", law = "quadratic", holes = [0.0, -0.01], c = [1.0, 2.0, 3.0] }"#,
            "front.damper.holes",
        ),
        (r#"damper = { type = "position_stepped", law = "quadratic", holes = [0.0], c = [1.0] }"#, "front.damper.c"),
        (
            r#"damper = { type = "position_stepped", law = "quadratic", holes = [0.0], c = [1.0, -2.0] }"#,
            "front.damper.c = -2",
        ),
        (r#"damper = { type = "position_stepped", law = "cubic", holes = [0.0], c = [1.0, 2.0] }"#, "cubic"),
        (r#"damper = { type = "position_stepped", holes = [0.0], c = [1.0, 2.0] }"#, "missing field `law`"),
    ] {
        let e = VehicleSpec::from_toml(&with(damper), "t").map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(want), "{want}: {e}");
    }
}

/// `jounce validate`'s convergence row on a config's own stepped dampers: RK4 stepping
/// across ideal hole edges converges at first order, and at fourth with each hole
/// blended over its width (the same holes, zones and road).
#[test]
fn rk4_keeps_its_order_across_holes_with_a_width_and_loses_it_at_ideal_steps() {
    let row = |width: f64| {
        let mut s = spec();
        for c in [&mut s.front, &mut s.rear] {
            if let DamperSpec::PositionStepped { hole_width, .. } = &mut c.damper {
                *hole_width = width;
            }
        }
        let rows = jounce::validation::checks::convergence(&s, Layout::Bicycle).unwrap();
        rows.into_iter().find(|r| r.id == "convergence/rk4-order-stepped").expect("the stepped row")
    };
    let ideal = row(0.0);
    let wide = row(0.004);
    eprintln!(
        "RK4's observed order across the holes: {:.3} ideal, {:.3} with 4-mm holes",
        ideal.measured, wide.measured
    );
    assert!(ideal.passed && (ideal.measured - 1.0).abs() < 0.8, "{ideal:?}");
    assert!(wide.passed && (wide.measured - 4.0).abs() < 0.3, "{wide:?}");
    // Without a stepped damper there is no such row.
    let rows = jounce::validation::checks::convergence(&reference_case(), Layout::Bicycle).unwrap();
    assert!(rows.iter().all(|r| r.id != "convergence/rk4-order-stepped"));
}
