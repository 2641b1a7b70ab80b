//! The ride metrics of a run against independent computations.

use jounce_ride::{ride_metrics, RideError, Seat};
use jounce_solvers::{Rk4, Trace};
use jounce_vehicles::{build, reference_case, Layout, VehicleSpec};

fn seat(name: &str, x: f64, y: f64) -> Seat {
    Seat::floor(name, x, y)
}

/// The seat's vertical acceleration from the body's kinematics (`J·q̈ + q̇ᵀHq̇`) against
/// the second central difference of the seat's height along the trajectory (its own
/// `Body::point` heights at each output state): the r.m.s. of the two agree to the
/// difference's truncation, O(dt²·z⁗) ≈ 1e-5 relative at dt = 1 ms on the 3-Hz road.
/// A seat 0.5 m further forward differs by far more (negative control).
#[test]
fn seat_acceleration_includes_pitch_and_roll() {
    let model = build(&reference_case(), Layout::Full).unwrap();
    let trace = Trace::record(&model, &mut Rk4::new(1e-3), 3.0).unwrap();
    let s = seat("driver", 0.6, 0.4);
    let m = ride_metrics(&model, &trace, std::slice::from_ref(&s), 1.0).unwrap();
    let id = model.body_by_name("body").unwrap();
    let body = model.body(id);
    let (o, nb, n) = (model.body_offset(id), body.ndof(), model.ndof());
    let z: Vec<f64> =
        trace.states.iter().map(|x| body.point(s.x, s.y, &x[o..o + nb], &x[n + o..n + o + nb]).z).collect();
    let t = trace.column("t");
    let dt = t[1] - t[0];
    let first = t.partition_point(|&ti| ti < 1.0);
    let fd: Vec<f64> = (first..z.len() - 1).map(|k| (z[k + 1] - 2.0 * z[k] + z[k - 1]) / (dt * dt)).collect();
    let fd_rms = jounce_ride::rms(&fd);
    let got = m.seats[0].unweighted_rms;
    assert!((got / fd_rms - 1.0).abs() < 1e-3, "{got} vs {fd_rms}");
    let other = ride_metrics(&model, &trace, &[seat("ahead", 1.1, 0.4)], 1.0).unwrap();
    assert!((other.seats[0].unweighted_rms / got - 1.0).abs() > 0.05);
}

/// The symmetric full car on one road is the bicycle (`docs/validation.md`), so each of
/// its tires has the bicycle's (lumped) tire's dynamic-to-static ratio, and its seat on
/// the centreline the bicycle's comfort; to the runs' round-off.
#[test]
fn the_symmetric_full_car_rides_as_the_bicycle() {
    let run = |layout| {
        let model = build(&reference_case(), layout).unwrap();
        let trace = Trace::record(&model, &mut Rk4::new(1e-3), 4.0).unwrap();
        ride_metrics(&model, &trace, &[seat("s", 0.4, 0.0)], 1.0).unwrap()
    };
    let (full, bicycle) = (run(Layout::Full), run(Layout::Bicycle));
    let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-8;
    assert!(
        close(full.seats[0].wk_rms, bicycle.seats[0].wk_rms),
        "{} vs {}",
        full.seats[0].wk_rms,
        bicycle.seats[0].wk_rms
    );
    let ratio =
        |m: &jounce_ride::RideMetrics, name: &str| m.tires.iter().find(|t| t.name == name).unwrap().tire_dynamic;
    assert!(close(ratio(&full, "front_left"), ratio(&bicycle, "front")));
    assert!(close(ratio(&full, "rear_right"), ratio(&bicycle, "rear")));
    assert!(!close(ratio(&full, "front_left"), ratio(&bicycle, "rear")), "front and rear differ");
    let travel = |m: &jounce_ride::RideMetrics, name: &str| m.struts.iter().find(|s| s.name == name).unwrap().strut_rms;
    assert!(close(travel(&full, "rear_left"), travel(&bicycle, "rear")));
}

#[test]
fn seats_the_body_cannot_carry_are_refused() {
    let model = build(&reference_case(), Layout::Bicycle).unwrap();
    let trace = Trace::record(&model, &mut Rk4::new(1e-3), 0.1).unwrap();
    let e = ride_metrics(&model, &trace, &[seat("a", 0.0, 0.3)], 0.0).unwrap_err();
    assert!(matches!(e, RideError::Seat { .. }) && e.to_string().contains("does not roll"), "{e}");
    assert!(matches!(ride_metrics(&model, &trace, &[], 0.2), Err(RideError::Invalid(e)) if e.key == "skip"));
    // A seat on a cushion the car does not have.
    let ghost = Seat { cushion: true, ..seat("ghost", 0.0, 0.0) };
    let e = ride_metrics(&model, &trace, &[ghost], 0.0).unwrap_err();
    assert!(
        matches!(&e, RideError::Seat { seat, .. } if seat == "ghost") && e.to_string().contains("no seat mass"),
        "{e}"
    );
}

/// The metrics find the car's parts by the handles its assembly made, not by name: a
/// user's own parts named like the car's (an element `tire.spare`, a body `seat.ghost`)
/// neither join the metrics nor stand in for a missing part (before, a `tire.` prefix
/// made any element a tire, and a missing name became NaN).
#[test]
fn parts_are_found_by_handle_not_by_name() {
    use jounce_mbd::{Body, ElementOptions, Measure};
    let mut asm = jounce_vehicles::assemble(&reference_case(), Layout::Bicycle).unwrap();
    let b = &mut asm.builder;
    let ghost = b.body("seat.ghost", Body::PointMass { mass: 10.0 }).unwrap();
    let (gp, floor) = (b.center(ghost).unwrap(), b.point(asm.body, 0.5, 0.0).unwrap());
    let law = jounce_mbd::LinearSpring::new(2e4).unwrap();
    b.element("tire.spare", Measure::between(gp, floor), law, ElementOptions::default()).unwrap();
    let car = asm.build().unwrap();
    let trace = Trace::record(&car, &mut Rk4::new(1e-3), 2.0).unwrap();
    let m = ride_metrics(&car, &trace, &[seat("cg", 0.0, 0.0)], 0.5).unwrap();
    let names: Vec<&str> = m.tires.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["front", "rear"], "only the car's corners are tires");
    assert!(m.tires.iter().all(|t| t.tire_dynamic.is_finite() && t.static_load > 0.0));
    // The body named like a seat mass is not a seat: the car has no [[seat]] `ghost`.
    let e = ride_metrics(&car, &trace, &[Seat { cushion: true, ..seat("ghost", 0.5, 0.0) }], 0.5).unwrap_err();
    assert!(e.to_string().contains("no seat mass `ghost`"), "{e}");
    // The negative control: the same name as the car's own [[seat]] is found by handle.
    let mut spec = reference_case();
    let (mass, stiffness, damping) = (10.0, 2e4, 300.0);
    spec.seat = vec![jounce_vehicles::seat::SeatSpec {
        name: "ghost".into(),
        x: 0.5,
        y: 0.0,
        mass,
        stiffness,
        damping,
        occupant: None,
    }];
    let car = build(&spec, Layout::Bicycle).unwrap();
    let trace = Trace::record(&car, &mut Rk4::new(1e-3), 2.0).unwrap();
    let seats = jounce_ride::Seat::of_config(&spec);
    let m = ride_metrics(&car, &trace, &seats, 0.5).unwrap();
    assert!(m.seats[0].seat_value.is_some_and(f64::is_finite));
}

/// ISO 2631-1 weights the signal as it is, not from the window's start: the seat's
/// Wk-weighted acceleration is filtered over the whole run (which starts at rest, the
/// filter's own state) and its metrics taken over the window after `skip`. Against that
/// definition, computed here from the seat's whole-run acceleration and the public
/// weighting and metric functions, `ride_metrics` agrees to round-off (1e-12); weighting
/// the window alone (the old way, the filter started from rest on a moving signal) is
/// off by its start-up transient: MTVV by 0.70 % on the reference car's 9-s window on
/// the sine (the issue measured +4.5 % on class C at 80 km/h), far beyond the 1e-4 the
/// two must agree to (negative control, asserted above 1e-3).
#[test]
fn the_weighting_runs_over_the_whole_run() {
    use jounce_ride::{crest_factor, mtvv, rms, vdv, Weighting};
    let model = build(&reference_case(), Layout::Bicycle).unwrap();
    let trace = Trace::record(&model, &mut Rk4::new(1e-3), 10.0).unwrap();
    let s = seat("driver", 0.5, 0.0);
    let skip = 1.0;
    let m = ride_metrics(&model, &trace, std::slice::from_ref(&s), skip).unwrap();
    let (whole, dt) = jounce_ride::run::seat_signal(&model, &trace, &s, 0.0).unwrap();
    let first = trace.column("t").partition_point(|&t| t < skip);
    let weighted = Weighting::WK.apply(&whole, dt);
    let w = &weighted[first..];
    let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-12;
    let got = &m.seats[0];
    assert!(close(got.wk_rms, rms(w)), "{} vs {}", got.wk_rms, rms(w));
    assert!(close(got.mtvv, mtvv(w, dt, 1.0)) && close(got.crest, crest_factor(w)) && close(got.vdv, vdv(w, dt)));
    let window_only = Weighting::WK.apply(&whole[first..], dt);
    let biased = mtvv(&window_only, dt, 1.0);
    assert!((biased / got.mtvv - 1.0).abs() > 1e-3, "the window-only weighting: {biased} vs {}", got.mtvv);
}

/// ISO 2631-1's combined and estimated values against their definitions, on the linear
/// full car (`VehicleSpec::linear_variant`: linear dampers, no stops) on class C: the vibration total value
/// at a seat is the root sum of squares of its Wk r.m.s. and the body's We-weighted roll
/// and pitch times 0.63 and 0.40 m/rad; the estimated VDV is `1.4·a_w·T^¼`. For a
/// stationary Gaussian signal the true VDV is `3^¼·a_w·T^¼` (E a⁴ = 3σ⁴), so VDV/eVDV =
/// 3^¼/1.4 = 0.940: a linear car's response to a random road is Gaussian, and the run's
/// ratio is within 3 % of it. The reference car (quadratic dampers, stops) is not a
/// linear filter: its seat's kurtosis is 3.7 (VDV/eVDV 0.99 on this road: the soft
/// small-rate damping lets shocks through), and the sine (kurtosis 1.5) is farther
/// still — both fail the Gaussian ratio (negative controls).
#[test]
fn combined_and_estimated_values_are_their_definitions() {
    let mut spec = reference_case().linear_variant();
    spec.speed_kmh = 80.0;
    spec.road.left = jounce_vehicles::spec::ProfileSpec::iso8608_class("C", 1000.0, 4);
    spec.road.right = Some(jounce_vehicles::spec::ProfileSpec::Iso8608Parallel { track_width: None });
    let model = build(&spec, Layout::Full).unwrap();
    let trace = Trace::record(&model, &mut Rk4::new(1e-3), 40.0).unwrap();
    let m = ride_metrics(&model, &trace, &[seat("driver", 0.5, 0.35)], 2.0).unwrap();
    let s = &m.seats[0];
    let we = |d: &str| m.rotations.iter().find(|r| r.name == d).unwrap().we_rms;
    let vtv = (s.wk_rms.powi(2) + (0.63 * we("roll")).powi(2) + (0.40 * we("pitch")).powi(2)).sqrt();
    assert!((s.vtv / vtv - 1.0).abs() < 1e-12 && s.vtv > s.wk_rms, "{} vs {vtv}", s.vtv);
    let t: f64 = 38.0 + 1e-3; // the window's samples: 38 001 of them at 1 ms
    assert!((s.evdv / (1.4 * s.wk_rms * t.powf(0.25)) - 1.0).abs() < 1e-12);
    let gaussian = 3f64.powf(0.25) / 1.4;
    assert!((s.vdv / s.evdv / gaussian - 1.0).abs() < 0.03, "VDV/eVDV {} against {gaussian}", s.vdv / s.evdv);
    let quadratic = jounce_vehicles::VehicleSpec { road: spec.road.clone(), ..reference_case() };
    let quadratic = VehicleSpec { speed_kmh: 80.0, ..quadratic };
    for (what, car, t_end) in [("quadratic", quadratic, 40.0), ("sine", reference_case(), 10.0)] {
        let model = build(&car, Layout::Full).unwrap();
        let trace = Trace::record(&model, &mut Rk4::new(1e-3), t_end).unwrap();
        let m = ride_metrics(&model, &trace, &[seat("driver", 0.5, 0.35)], 2.0).unwrap();
        let r = m.seats[0].vdv / m.seats[0].evdv;
        assert!((r / gaussian - 1.0).abs() > 0.04, "{what} is not Gaussian: VDV/eVDV {r}");
    }
}

/// A study's designs take their metrics as the run goes (`RideAccumulator`, no trace
/// stored, rows of the channels it reads alone): bitwise the stored trace's
/// (`ride_metrics`), and a channel's peak and r.m.s. over the window are
/// `metrics::peak` and `rms` of its stored column there.
#[test]
fn metrics_taken_as_the_run_goes_are_the_stored_traces() {
    use jounce_ride::RideAccumulator;
    let model = build(&reference_case(), Layout::Full).unwrap();
    let seats = [seat("driver", 0.6, 0.4), seat("rear", -0.5, -0.3)];
    let trace = Trace::record(&model, &mut Rk4::new(1e-3), 3.0).unwrap();
    let stored = ride_metrics(&model, &trace, &seats, 1.0).unwrap();
    let channels = [model.channel_index("body.z").unwrap(), model.channel_index("tire.front_left.load").unwrap()];
    let mut acc = RideAccumulator::new(&model, &seats, 1.0, &channels).unwrap();
    // The rows of the channels it reads alone (`Model::outputs_of`), as a study runs.
    // The full car's metrics read 20 of its 95 channels (t, 3 body accelerations, 4 tire
    // loads, 4 spring deflections, 8 stop forces), and these two asked for: well under half.
    let columns = acc.columns().to_vec();
    assert!(columns.len() < model.channels().len() / 2, "{} of {}", columns.len(), model.channels().len());
    jounce_solvers::simulate_states_of(&model, &mut Rk4::new(1e-3), 3.0, &columns, |row, x| {
        acc.push(row, x);
        Ok(())
    })
    .unwrap();
    let (online, stats) = acc.finish().unwrap();
    assert_eq!(online, stored);
    for (c, s) in channels.iter().zip(&stats) {
        let column: Vec<f64> = trace.rows[stored.first..].iter().map(|r| r[*c]).collect();
        assert_eq!(s.peak.to_bits(), jounce_ride::metrics::peak(&column).to_bits());
        assert_eq!(s.rms.to_bits(), jounce_ride::rms(&column).to_bits());
    }
    // Negative control: the window starts at `skip`, so another skip is another r.m.s.
    let mut later = RideAccumulator::new(&model, &seats, 1.5, &channels).unwrap();
    trace.rows.iter().zip(&trace.states).for_each(|(r, x)| later.push_channels(r, x));
    assert_ne!(later.finish().unwrap().1, stats);
}

/// The grid check, kept as the smallest and largest step, is the definition's (every
/// step within 1e-6 of the interval): a step off by 2e-6 of it is refused wherever it
/// is — the first, one inside, the last —, one off by 0.5e-6 is not.
#[test]
fn an_uneven_grid_is_refused_wherever_its_step_is() {
    let model = build(&reference_case(), Layout::Bicycle).unwrap();
    let trace = Trace::record(&model, &mut Rk4::new(1e-3), 2.0).unwrap();
    let last = trace.rows.len() - 1;
    for row in [1, 700, last] {
        for (by, refused) in [(2e-6, true), (0.5e-6, false)] {
            let mut t = trace.clone();
            t.rows[row][0] += by * 1e-3;
            let r = ride_metrics(&model, &t, &[seat("s", 0.3, 0.0)], 1.0);
            assert_eq!(
                matches!(&r, Err(RideError::Invalid(e)) if e.key == "every"),
                refused,
                "row {row} moved by {by} of a step: {r:?}"
            );
        }
    }
}

/// A study weights only the signals its outputs read (`finish_weighing`, each metric's
/// `weighs` in the catalog): over every metric of the catalog, finishing with that
/// metric's own `weighs` gives its every item's value bitwise as `finish` does — a full
/// car with a seat of the body and a seat on a cushion (the SEAT value), both rotations
/// (the VTV). Negative control: finishing with nothing weighted leaves every metric that
/// declares a weighted signal NaN, and every other bitwise — so a metric declaring less
/// than it reads fails here.
#[test]
fn a_metric_computed_from_its_declared_signals_alone_is_finishs() {
    use jounce_ride::{RideAccumulator, Weighs, METRICS};
    use jounce_vehicles::seat::{OccupantSpec, SeatSpec};
    let mut spec = reference_case();
    spec.seat = vec![SeatSpec {
        name: "cushion".into(),
        x: 0.5,
        y: 0.3,
        mass: 15.0,
        stiffness: 90_000.0,
        damping: 600.0,
        occupant: Some(OccupantSpec { mass: 45.0, frequency: 5.0, damping_ratio: 0.475 }),
    }];
    let model = build(&spec, Layout::Full).unwrap();
    let seats: Vec<Seat> = Seat::of_config(&spec).into_iter().chain([seat("driver", 0.6, 0.4)]).collect();
    let trace = Trace::record(&model, &mut Rk4::new(1e-3), 3.0).unwrap();
    let finish = |w: Weighs| {
        let mut acc = RideAccumulator::new(&model, &seats, 1.0, &[]).unwrap();
        trace.rows.iter().zip(&trace.states).for_each(|(r, x)| acc.push_channels(r, x));
        acc.finish_weighing(w).unwrap().0
    };
    let all = finish(Weighs::ALL);
    let none = finish(Weighs::NOTHING);
    let values = |m: &jounce_ride::RideMetrics, metric| -> Vec<Option<u64>> {
        m.items()
            .into_iter()
            .flat_map(|i| i.values)
            .filter(|(k, _)| *k == metric)
            .map(|(_, v)| v.map(f64::to_bits))
            .collect()
    };
    let mut weighted = 0;
    for metric in METRICS {
        let own = finish(metric.weighs);
        let expected = values(&all, metric);
        assert!(expected.iter().any(Option::is_some), "{}: no item has it", metric.name);
        assert!(expected.iter().flatten().all(|&b| f64::from_bits(b).is_finite()), "{}", metric.name);
        assert_eq!(values(&own, metric), expected, "{} from its declared signals", metric.name);
        let bare = values(&none, metric);
        if metric.weighs == Weighs::NOTHING {
            assert_eq!(bare, expected, "{}: weighs nothing", metric.name);
        } else {
            weighted += 1;
            assert!(bare.iter().flatten().all(|&b| f64::from_bits(b).is_nan()), "{}: computed unweighted", metric.name);
        }
    }
    // wk_rms, vdv, mtvv, crest, evdv, vtv, seat_value, we_rms.
    assert_eq!(weighted, 8);
}
