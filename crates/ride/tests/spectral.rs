//! The two paths agree: on a linear car (the reference bicycle with linear 1500 N·s/m
//! dampers, no bump stops, small angles) and a 2-km class-C road at 80 km/h, the
//! time-domain metrics averaged over 12 seeds equal the frequency-domain prediction
//! within 3 standard errors of the seeds' mean (measured: seat Wk r.m.s. 0.956 ± 0.002
//! against 0.960 m/s², tire dynamic/static 0.2073 ± 0.0003 against 0.2076, strut 11.57 ±
//! 0.05 against 11.68 mm). The negative control is the same comparison on another
//! class, which fails.

use jounce_ride::spectral::predict;
use jounce_ride::{ride_metrics, RideMetrics, Seat};
use jounce_roads::{Iso8608, RoadClass};
use jounce_solvers::{Rk4, Trace};
use jounce_vehicles::spec::ProfileSpec;
use jounce_vehicles::{build, reference_case, Layout, VehicleSpec};

const SEEDS: u64 = 12;
const SKIP: f64 = 5.0;

fn road(seed: u64) -> Iso8608 {
    Iso8608::class(RoadClass::C, 2000.0, seed)
}

fn spec(seed: u64, linear: bool) -> VehicleSpec {
    let mut s = if linear { reference_case().linear_variant() } else { reference_case() };
    s.speed_kmh = 80.0;
    let r = road(seed);
    s.road.left = ProfileSpec::iso8608_class("C", r.length, seed);
    s
}

fn seats() -> Vec<Seat> {
    vec![Seat::floor("driver", 0.5, 0.0), Seat::floor("rear", -0.9, 0.0)]
}

fn time_domain(seed: u64, linear: bool) -> RideMetrics {
    let model = build(&spec(seed, linear), Layout::Bicycle).unwrap();
    // 85 s at 22.2 m/s: 1890 m of the 2000-m road.
    let trace = Trace::record(&model, &mut Rk4::new(1e-3), 85.0).unwrap();
    ride_metrics(&model, &trace, &seats(), SKIP).unwrap()
}

/// Mean and standard error over the seeds of each metric `pick` returns.
fn stats(runs: &[RideMetrics], pick: impl Fn(&RideMetrics) -> Vec<f64>) -> Vec<(f64, f64)> {
    let values: Vec<Vec<f64>> = runs.iter().map(&pick).collect();
    let m = values.len() as f64;
    (0..values[0].len())
        .map(|i| {
            let mean = values.iter().map(|v| v[i]).sum::<f64>() / m;
            let var = values.iter().map(|v| (v[i] - mean).powi(2)).sum::<f64>() / (m - 1.0);
            (mean, (var / m).sqrt())
        })
        .collect()
}

#[test]
fn time_and_frequency_domain_agree_on_a_linear_car() {
    let model = build(&spec(0, true), Layout::Bicycle).unwrap();
    let r = road(0);
    let predicted = predict(&model, |n| r.psd(n), |_| 1.0, (r.n_min, r.n_max), &seats(), 20_000, &[]).unwrap();
    let runs: Vec<RideMetrics> = (0..SEEDS).map(|s| time_domain(s, true)).collect();
    let seat = stats(&runs, |m| m.seats.iter().map(|s| s.wk_rms).collect());
    let tire = stats(&runs, |m| m.tires.iter().map(|t| t.tire_dynamic).collect());
    let strut = stats(&runs, |m| m.struts.iter().map(|s| s.strut_rms).collect());
    compare(&[
        ("seat Wk rms", &seat, predicted.seats.iter().map(|s| s.1).collect()),
        ("tire dynamic/static", &tire, predicted.tires.iter().map(|t| t.1).collect()),
        ("strut rms", &strut, predicted.struts.iter().map(|s| s.1).collect()),
    ]);
}

/// A metric's name, its (mean, standard error) per output, and its predictions.
type Row<'a> = (&'a str, &'a Vec<(f64, f64)>, Vec<f64>);

/// Each metric's seed mean against its prediction: within three standard errors, plus
/// 0.5 % for what the prediction leaves out (the time path's road is the spline through
/// 5-cm samples, which softens the band's top octave a little; its tires may lift off;
/// its window is 80 s of one road rather than the ensemble). Returns the report.
fn compare(rows: &[Row]) -> String {
    let mut report = String::new();
    let mut failed = vec![];
    for (what, td, fd) in rows {
        for ((mean, se), p) in td.iter().zip(fd) {
            report += &format!("{what}: time {mean:.5} ± {se:.5} (se, {SEEDS} seeds), frequency {p:.5}\n");
            if (mean - p).abs() > 3.0 * se + 0.005 * p {
                failed.push(*what);
            }
        }
    }
    eprintln!("{report}");
    assert!(failed.is_empty(), "{failed:?}\n{report}");
    report
}

/// Negative control: the prediction for a class-D road (4× the PSD, 2× the r.m.s.) is
/// far from the class-C runs.
#[test]
fn a_prediction_for_another_class_fails() {
    let model = build(&spec(0, true), Layout::Bicycle).unwrap();
    let r = Iso8608 { gd_n0: RoadClass::D.gd_n0(), ..road(0) };
    let predicted = predict(&model, |n| r.psd(n), |_| 1.0, (r.n_min, r.n_max), &seats(), 4_000, &[]).unwrap();
    let run = time_domain(0, true);
    let ratio = predicted.seats[0].1 / run.seats[0].wk_rms;
    assert!((ratio - 2.0).abs() < 0.05, "{ratio}");
}

/// The full car on the two parallel tracks of an isotropic class-C surface: the seats
/// off the centreline feel the roll the tracks' partial coherence excites, and the
/// two-track prediction (`|H_L|² + |H_R|² + 2γ·Re(H_L·H̄_R)`) matches the runs as the
/// one-track one does. Negative control: predicting with identical tracks (γ = 1, no
/// roll input) misses the side seat's comfort by far more than the runs' spread.
#[test]
fn two_tracks_through_their_coherence() {
    use jounce_roads::iso8608::isotropic_coherence;
    let seats = vec![Seat::floor("driver", 0.5, 0.4), Seat::floor("centre", 0.0, 0.0)];
    let full = |seed: u64| {
        let mut s = spec(seed, true);
        s.road.right = Some(ProfileSpec::Iso8608Parallel { track_width: None });
        s
    };
    let model = build(&full(0), Layout::Full).unwrap();
    let r = road(0);
    let width = full(0).body.track_front;
    let gamma = |n: f64| isotropic_coherence(n, width);
    let predicted = predict(&model, |n| r.psd(n), gamma, (r.n_min, r.n_max), &seats, 20_000, &[]).unwrap();
    let identical = predict(&model, |n| r.psd(n), |_| 1.0, (r.n_min, r.n_max), &seats, 20_000, &[]).unwrap();
    let runs: Vec<RideMetrics> = (0..SEEDS)
        .map(|seed| {
            let model = build(&full(seed), Layout::Full).unwrap();
            let trace = Trace::record(&model, &mut Rk4::new(1e-3), 85.0).unwrap();
            ride_metrics(&model, &trace, &seats, SKIP).unwrap()
        })
        .collect();
    let seat = stats(&runs, |m| m.seats.iter().map(|s| s.wk_rms).collect());
    let tire = stats(&runs, |m| m.tires.iter().map(|t| t.tire_dynamic).collect());
    let report = compare(&[
        ("seat Wk rms", &seat, predicted.seats.iter().map(|s| s.1).collect()),
        ("tire dynamic/static", &tire, predicted.tires.iter().map(|t| t.1).collect()),
    ]);
    let (side_mean, side_se) = seat[0];
    assert!((identical.seats[0].1 - side_mean).abs() > 10.0 * side_se + 0.01 * side_mean, "{report}");
}

/// The seats' PSDs are the prediction's own: over the prediction's trapezoid grid,
/// `∫ Wk²·PSD df` is its Wk mean square to round-off (one equivalent linearisation for
/// both), with two tracks of partial coherence too (the PSD combines the tracks as the
/// metrics do). Negative control: the PSD predicted for identical tracks integrates to
/// that prediction, not to this one (the side seat's roll is missing from it).
#[test]
fn the_seat_psd_is_the_prediction_s_own() {
    use jounce_ride::weighting::Weighting;
    use jounce_roads::iso8608::isotropic_coherence;
    let seats = vec![Seat::floor("driver", 0.5, 0.4), Seat::floor("centre", 0.0, 0.0)];
    let mut car = spec(0, true);
    car.road.right = Some(ProfileSpec::Iso8608Parallel { track_width: None });
    let width = car.body.track_front;
    let model = build(&car, Layout::Full).unwrap();
    let r = road(0);
    let v = model.speed();
    let points = 4_000;
    let (f0, f1) = (r.n_min * v, r.n_max * v);
    let freqs: Vec<f64> = (0..points).map(|k| f0 + k as f64 * (f1 - f0) / (points - 1) as f64).collect();
    let mean_square = |psd: &[f64]| -> f64 {
        let df = (f1 - f0) / (points - 1) as f64;
        let end = |k: usize| if k == 0 || k == points - 1 { 0.5 } else { 1.0 };
        (0..points).map(|k| end(k) * df * Weighting::WK.factor(freqs[k]).powi(2) * psd[k]).sum()
    };
    let gamma = |n: f64| isotropic_coherence(n, width);
    let p = predict(&model, |n| r.psd(n), gamma, (r.n_min, r.n_max), &seats, points, &freqs).unwrap();
    let same = predict(&model, |n| r.psd(n), |_| 1.0, (r.n_min, r.n_max), &seats, points, &freqs).unwrap();
    for (i, (name, wk)) in p.seats.iter().enumerate() {
        let ms = mean_square(&p.seat_psd[i]);
        assert!((ms.sqrt() / wk - 1.0).abs() < 1e-9, "{name}: {} vs {wk}", ms.sqrt());
        let ms = mean_square(&same.seat_psd[i]);
        assert!((ms.sqrt() / same.seats[i].1 - 1.0).abs() < 1e-9, "{name}");
    }
    let (side, side_same) = (mean_square(&p.seat_psd[0]).sqrt(), mean_square(&same.seat_psd[0]).sqrt());
    assert!((side / side_same - 1.0).abs() > 0.05, "{side} vs {side_same}: the tracks' coherence must show");
}
