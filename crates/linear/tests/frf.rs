//! Frequency responses against closed forms: the linear quarter car's two-degree-of-
//! freedom transfer functions, the full car's roll under an anti-phase road, and a
//! point's acceleration as −ω² times its height.

use faer::c64;
use jounce_linear::frf::{phase_deg, Frf, Output, RoadInput};
use jounce_vehicles::spec::{DamperSpec, ProfileSpec};
use jounce_vehicles::{build, reference_case, Axle, Layout, VehicleSpec};

/// The reference car made linear: linear dampers, no bump stops (their gaps are open at
/// rest, so they add nothing to a linearisation anyway), a flat road.
fn linear_car() -> VehicleSpec {
    let mut s = reference_case();
    for c in [&mut s.front, &mut s.rear] {
        c.damper = DamperSpec::Linear { c: 1500.0 };
        c.bumper_jounce = None;
        c.bumper_rebound = None;
    }
    s.road.left = ProfileSpec::Flat {};
    s
}

/// The quarter car's two degrees of freedom, by hand: sprung mass `ms` on a spring `ks`
/// and damper `cs` to the wheel `mu`, which rides a tire `kt`, `ct` on the road `z`:
/// `[−ω²M + iωC + K]·X = [0, kt + iωct]ᵀ·z` with
/// `K = [[ks, −ks], [−ks, ks + kt]]`, `C` the same with the c's; solved by Cramer's rule.
fn closed_form(ms: f64, mu: f64, ks: f64, cs: f64, kt: f64, ct: f64, w: f64) -> (c64, c64) {
    let iw = c64::new(0.0, w);
    let a11 = c64::new(ks - ms * w * w, 0.0) + iw * cs;
    let a12 = -(c64::new(ks, 0.0) + iw * cs);
    let a22 = c64::new(ks + kt - mu * w * w, 0.0) + iw * (cs + ct);
    let f2 = c64::new(kt, 0.0) + iw * ct;
    let det = a11 * a22 - a12 * a12;
    // Row 1: a11·xs + a12·xu = 0; row 2: a12·xs + a22·xu = f2.
    let xs = (-a12 * f2) * det.inv();
    let xu = (a11 * f2) * det.inv();
    (xs, xu)
}

/// The quarter car's FRF of body and wheel height, in magnitude and phase, is the
/// closed form's to 1e-8 (both are the same linear algebra: what differs is round-off,
/// ~1e-13 of a response near 1, and the model's own assembly, which this checks).
#[test]
fn the_quarter_cars_frf_is_its_closed_form() {
    let spec = linear_car();
    let car = build(&spec, Layout::Quarter(Axle::Front)).unwrap();
    let (a, b) = spec.body.geometry().unwrap();
    let ms = 0.5 * spec.body.mass * b / (a + b);
    let (mu, ks, cs) = (spec.front.unsprung_mass, 30570.0, 1500.0);
    let (kt, ct) = (spec.front.tire.stiffness, spec.front.tire.damping);
    let frf = Frf::new(&car);
    let ch = |n: &str| Output::Channel(car.channel_index(n).unwrap());
    let outputs = [ch("body.z"), ch("wheel.front.z")];
    let freqs: Vec<f64> = (0..60).map(|k| 0.1 * 1.1f64.powi(k)).collect();
    let h = frf.responses(RoadInput::Left, &outputs, &freqs).unwrap();
    let mut worst = 0.0f64;
    for (f, row) in freqs.iter().zip(&h) {
        let (xs, xu) = closed_form(ms, mu, ks, cs, kt, ct, 2.0 * std::f64::consts::PI * f);
        for (got, want) in row.iter().zip([xs, xu]) {
            worst = worst.max((got.norm() / want.norm() - 1.0).abs());
            worst = worst.max((phase_deg(*got) - phase_deg(want)).abs().to_radians());
        }
    }
    assert!(worst < 1e-8, "worst relative magnitude or phase [rad] error {worst:e}");
    // The negative control: a 1 % heavier body in the closed form is far off.
    let (xs, _) = closed_form(1.01 * ms, mu, ks, cs, kt, ct, 2.0 * std::f64::consts::PI * 1.2);
    let got = frf.responses(RoadInput::Left, &outputs[..1], &[1.2]).unwrap()[0][0];
    assert!((got.norm() / xs.norm() - 1.0).abs() > 1e-3);
    // Below the body's bounce the body follows the road; the phase tends to 0.
    let low = frf.responses(RoadInput::Left, &outputs, &[1e-3]).unwrap();
    assert!((low[0][0].norm() - 1.0).abs() < 1e-4 && phase_deg(low[0][0]).abs() < 0.1, "{:?}", low[0]);
}

/// The symmetric full car rolls under an anti-phase road and does not under an in-phase
/// one; its bounce is the other way round. Its roll under one track alone is half the
/// anti-phase roll (the responses superpose).
#[test]
fn the_full_car_rolls_under_an_anti_phase_road() {
    let mut spec = linear_car();
    // Two tracks: the right one its own (flat) profile, so that each side has its input.
    spec.road.right = Some(ProfileSpec::Sine { amplitude: 0.0, frequency: Some(1.0), wavelength: None, start: 0.0 });
    let car = build(&spec, Layout::Full).unwrap();
    let frf = Frf::new(&car);
    assert_eq!(frf.tracks(), 2);
    let ch = |n: &str| Output::Channel(car.channel_index(n).unwrap());
    let outputs = [ch("body.z"), ch("body.roll")];
    let freqs = [0.5, 1.0, 1.5, 3.0, 8.0];
    let anti = frf.responses(RoadInput::AntiPhase, &outputs, &freqs).unwrap();
    let same = frf.responses(RoadInput::InPhase, &outputs, &freqs).unwrap();
    let left = frf.responses(RoadInput::Left, &outputs, &freqs).unwrap();
    for k in 0..freqs.len() {
        assert!(anti[k][1].norm() > 1e-2, "roll under anti-phase at {} Hz: {}", freqs[k], anti[k][1]);
        assert!(same[k][1].norm() < 1e-12 * anti[k][1].norm(), "in phase, no roll: {}", same[k][1]);
        assert!(anti[k][0].norm() < 1e-12 * same[k][0].norm(), "anti-phase, no bounce: {}", anti[k][0]);
        assert!((left[k][1] * 2.0 - anti[k][1]).norm() < 1e-12 * anti[k][1].norm());
    }
    // One track: no anti-phase input.
    let bicycle = build(&linear_car(), Layout::Bicycle).unwrap();
    assert!(Frf::new(&bicycle).responses(RoadInput::AntiPhase, &[], &[1.0]).is_err());
}

/// A seat's acceleration FRF is −ω² times its height FRF (the point's order 2 against 0),
/// and a point of the body is the body's coordinates combined by the point's kinematics:
/// at the CG its height is `body.z`, at x = 0.5 m ahead `body.z + 0.5·pitch` to first order
/// (the linearisation's Jacobian, exact at the static attitude).
#[test]
fn a_seats_acceleration_is_minus_omega_squared_times_its_height() {
    let car = build(&linear_car(), Layout::Bicycle).unwrap();
    let body = car.handles.body;
    let frf = Frf::new(&car);
    let at = |x: f64, order: u8| Output::Point { body, x, y: 0.0, order };
    let ch = |n: &str| Output::Channel(car.channel_index(n).unwrap());
    let outputs = [at(0.5, 0), at(0.5, 2), at(0.0, 0), ch("body.z"), ch("body.pitch"), ch("body.z_ddot")];
    let freqs = [0.3, 1.2, 4.0, 11.0];
    let pitch0 = car.q_static()[car.body_offset(body) + 1];
    for (f, r) in freqs.iter().zip(frf.responses(RoadInput::Left, &outputs, &freqs).unwrap()) {
        let w = 2.0 * std::f64::consts::PI * f;
        assert!((r[1] + r[0] * (w * w)).norm() < 1e-12 * r[1].norm(), "{f} Hz");
        assert!((r[2] - r[3]).norm() < 1e-14 * r[3].norm().max(1.0), "the CG is body.z at {f} Hz");
        assert!((r[0] - (r[3] + r[4] * (0.5 * pitch0.cos()))).norm() < 1e-12 * r[0].norm(), "{f} Hz");
        assert!((r[5] + r[3] * (w * w)).norm() < 1e-12 * r[5].norm(), "body.z_ddot is −ω² body.z");
    }
}
