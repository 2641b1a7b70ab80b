//! The equivalent linearisation of a nonlinear car, and seats on their cushions.
//!
//! - (The gains themselves, and how they enter the linear model: crates/linear/tests.)
//! - The reference bicycle (quadratic dampers, bump stops, exact kinematics) on a 2-km
//!   class-C road at 80 km/h: the prediction against the 12-seed time-domain mean.
//! - A seat's transmissibility through the full car equals its closed form; a softer
//!   cushion lowers the seat's Wk r.m.s. and its SEAT value.

use jounce_ride::spectral::{predict, seat_transmissibility};
use jounce_ride::{ride_metrics, RideMetrics, Seat};
use jounce_roads::{Iso8608, RoadClass};
use jounce_solvers::{Rk4, Trace};
use jounce_vehicles::seat::{OccupantSpec, SeatSpec};
use jounce_vehicles::spec::{DamperSpec, ProfileSpec};
use jounce_vehicles::{build, reference_case, Layout, VehicleSpec};

const SEEDS: u64 = 12;
const SKIP: f64 = 5.0;

fn road(seed: u64) -> Iso8608 {
    Iso8608::class(RoadClass::C, 2000.0, seed)
}

/// The reference car at 80 km/h on class C (seed `seed`).
fn on_class_c(mut s: VehicleSpec, seed: u64) -> VehicleSpec {
    s.speed_kmh = 80.0;
    s.road.left = ProfileSpec::iso8608_class("C", 2000.0, seed);
    s
}

fn driver() -> Vec<Seat> {
    vec![Seat::floor("driver", 0.5, 0.0)]
}

/// Mean and standard error over the runs.
fn mean_se(v: &[f64]) -> (f64, f64) {
    let m = v.len() as f64;
    let mean = v.iter().sum::<f64>() / m;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (m - 1.0);
    (mean, (var / m).sqrt())
}

fn runs(make: impl Fn(u64) -> VehicleSpec, seats: &[Seat]) -> Vec<RideMetrics> {
    (0..SEEDS)
        .map(|seed| {
            let model = build(&make(seed), Layout::Bicycle).unwrap();
            // 85 s at 22.2 m/s: 1890 m of the 2000-m road.
            let trace = Trace::record(&model, &mut Rk4::new(1e-3), 85.0).unwrap();
            ride_metrics(&model, &trace, seats, SKIP).unwrap()
        })
        .collect()
}

/// The reference car: quadratic dampers (no damping at rest), stops, exact kinematics.
/// Its equivalent linearisation predicts the 12-seed means of the seat's Wk r.m.s., the
/// tires' dynamic load ratios and the struts' r.m.s. within 4 % each (measured: seat
/// +0.04 %, tires −2.9 %, struts −2.6 % and −3.4 %: docs/ride.md). 4 % is what the
/// method honestly gives here, not a sampling margin — the seeds' standard errors are
/// 0.2–0.5 % — and its error is a bias: the car's response is not Gaussian (seat
/// kurtosis ≈ 3.7), a quadratic damper's equivalent gain is exact only for a Gaussian
/// rate, and the prediction's tires never lift off. Negative control: the same
/// prediction for the dampers' coefficient doubled fails the same 4 %.
#[test]
fn equivalent_linearisation_predicts_the_quadratic_car() {
    let seats = driver();
    let r = road(0);
    let band = (r.n_min, r.n_max);
    let runs = runs(|seed| on_class_c(reference_case(), seed), &seats);
    let worst = |spec: VehicleSpec| {
        let model = build(&spec, Layout::Bicycle).unwrap();
        let p = predict(&model, |n| r.psd(n), |_| 1.0, band, &seats, 20_000, &[]).unwrap();
        let mut report = String::new();
        let mut check = |what: &str, values: Vec<f64>, predicted: f64| {
            let (mean, se) = mean_se(&values);
            let err = predicted / mean - 1.0;
            report += &format!("{what}: time {mean:.5} ± {se:.5}, equivalent {predicted:.5} ({:+.2} %)\n", 100.0 * err);
            err.abs()
        };
        let mut worst = check("seat Wk rms", runs.iter().map(|m| m.seats[0].wk_rms).collect(), p.seats[0].1);
        for (i, t) in p.tires.iter().enumerate() {
            worst = worst.max(check(&t.0, runs.iter().map(|m| m.tires[i].tire_dynamic).collect(), t.1));
        }
        for (i, s) in p.struts.iter().enumerate() {
            worst = worst.max(check(&s.0, runs.iter().map(|m| m.struts[i].strut_rms).collect(), s.1));
        }
        eprintln!("{report}");
        worst
    };
    let w = worst(on_class_c(reference_case(), 0));
    assert!(w < 0.04, "{w}");
    let mut strong = on_class_c(reference_case(), 0);
    for corner in [&mut strong.front, &mut strong.rear] {
        if let DamperSpec::Quadratic { c } = &mut corner.damper {
            *c *= 2.0;
        }
    }
    let w = worst(strong);
    assert!(w > 0.04, "the negative control passes: {w}");
}

/// A seat on its cushion with an occupant, on the full car: the transmissibility from
/// its floor to the seat mass equals the closed form of the two-mass seat on a moving
/// base, `(k_s + iωc_s)/(k_s + iωc_s − m_s·ω² + D_o)` with the occupant's dynamic
/// stiffness `D_o = −m_o·ω²·(k_o + iωc_o)/(k_o + iωc_o − m_o·ω²)` — whatever drives the
/// floor, since the seat sees only its floor's motion. To round-off (1e-9: the response
/// is a 16-state complex solve). Negative control: the closed form without the occupant
/// differs by more than 10 % near its 5-Hz resonance.
#[test]
fn a_seat_transmits_as_its_closed_form() {
    let mut spec = reference_case().linear_variant();
    let seat = SeatSpec {
        name: "driver".into(),
        x: 0.5,
        y: 0.35,
        mass: 15.0,
        stiffness: 45_000.0,
        damping: 700.0,
        occupant: Some(OccupantSpec { mass: 45.0, frequency: 5.0, damping_ratio: 0.475 }),
    };
    spec.seat = vec![seat.clone()];
    let model = build(&spec, Layout::Full).unwrap();
    let seats = Seat::of_config(&spec);
    let freqs: Vec<f64> = (0..60).map(|k| 0.2 * 1.1f64.powi(k)).collect();
    let t = seat_transmissibility(&model, &seats[0], &freqs).unwrap();
    let (ko, co) = seat.occupant.unwrap().stiffness_damping();
    let (mut worst, mut control) = (0.0f64, 0.0f64);
    for (f, t) in freqs.iter().zip(&t) {
        let w = 2.0 * std::f64::consts::PI * f;
        let c64 = faer::c64::new;
        let zo = c64(ko, w * co);
        let d_o = c64(-45.0 * w * w, 0.0) * zo / (zo - c64(45.0 * w * w, 0.0));
        let zs = c64(seat.stiffness, w * seat.damping);
        let closed = zs / (zs - c64(15.0 * w * w, 0.0) + d_o);
        let bare = zs / (zs - c64(15.0 * w * w, 0.0));
        worst = worst.max((t - closed).norm() / closed.norm());
        control = control.max((bare - closed).norm() / closed.norm());
    }
    assert!(worst < 1e-9, "{worst:e}");
    assert!(control > 0.1, "{control}");
    // A point of the body has no transmissibility.
    assert!(seat_transmissibility(&model, &Seat::floor("p", 0.5, 0.35), &freqs).is_err());
}

/// A softer cushion isolates more on class C: the seat's Wk r.m.s. and SEAT value fall
/// from the stiff (6.2 Hz with the occupant's mass) to the soft cushion (3.1 Hz), while
/// the floor under it is the same car's to 1 % (the seat's reaction on the 1276-kg body
/// is small) — so the change is the seat's. Measured and predicted SEAT agree within
/// 3 % (a linear car: the prediction is exact up to the seeds' scatter and the road's
/// spline). The seat masses are carried by the car in both.
#[test]
fn a_softer_cushion_lowers_the_seat_value() {
    let with_seat = |k: f64, seed: u64| {
        let mut s = on_class_c(reference_case().linear_variant(), seed);
        s.seat = vec![SeatSpec {
            name: "driver_seat".into(),
            x: 0.5,
            y: 0.0,
            mass: 15.0,
            stiffness: k,
            damping: 600.0,
            occupant: Some(OccupantSpec { mass: 45.0, frequency: 5.0, damping_ratio: 0.475 }),
        }];
        s
    };
    let metrics = |k: f64| {
        let spec = with_seat(k, 3);
        let seats: Vec<Seat> = Seat::of_config(&spec).into_iter().chain(driver()).collect();
        let model = build(&spec, Layout::Bicycle).unwrap();
        let trace = Trace::record(&model, &mut Rk4::new(1e-3), 45.0).unwrap();
        let m = ride_metrics(&model, &trace, &seats, SKIP).unwrap();
        let r = road(3);
        let p = predict(&model, |n| r.psd(n), |_| 1.0, (r.n_min, r.n_max), &seats, 8_000, &[]).unwrap();
        (m, p)
    };
    let (stiff, stiff_p) = metrics(90_000.0);
    let (soft, soft_p) = metrics(22_500.0);
    let (s0, s1) = (stiff.seats[0].seat_value.unwrap(), soft.seats[0].seat_value.unwrap());
    eprintln!(
        "stiff: seat {:.4} floor {:.4} SEAT {s0:.4} (predicted {:.4}); soft: seat {:.4} floor {:.4} SEAT {s1:.4} \
         (predicted {:.4})",
        stiff.seats[0].wk_rms,
        stiff.seats[1].wk_rms,
        stiff_p.seat_values[0].1,
        soft.seats[0].wk_rms,
        soft.seats[1].wk_rms,
        soft_p.seat_values[0].1
    );
    assert!(soft.seats[0].wk_rms < 0.9 * stiff.seats[0].wk_rms);
    assert!(s1 < 0.9 * s0 && s1 < 1.0, "{s0} {s1}");
    assert!((soft.seats[1].wk_rms / stiff.seats[1].wk_rms - 1.0).abs() < 0.01);
    for (m, p) in [(s0, stiff_p.seat_values[0].1), (s1, soft_p.seat_values[0].1)] {
        assert!((m / p - 1.0).abs() < 0.03, "{m} against {p}");
    }
    // A floor point has no SEAT value.
    assert!(stiff.seats[1].seat_value.is_none());
}
