//! The ISO 2631-1 weightings against the standard's tabulated weighting factors, and
//! their application to signals against the transfer function.

use jounce_ride::Weighting;

/// ISO 2631-1:1997 Table 3: weighting factors ×1000 at the one-third-octave bands
/// 0.1–80 Hz (nominal centre frequencies; the factors are those of the exact centres
/// 10^(n/10) Hz), Wk and Wd, typed by hand from the standard. (The definition's
/// parameters are confirmed independently by ISO 8041's values at its reference
/// frequency, checked below; a second reading of the tables against a copy of the
/// standard is due, docs/ride.md.)
const TABLE_WK: [(f64, f64); 30] = [
    (0.1, 31.2),
    (0.125, 48.6),
    (0.16, 79.0),
    (0.2, 121.0),
    (0.25, 182.0),
    (0.315, 263.0),
    (0.4, 352.0),
    (0.5, 418.0),
    (0.63, 459.0),
    (0.8, 477.0),
    (1.0, 482.0),
    (1.25, 484.0),
    (1.6, 494.0),
    (2.0, 531.0),
    (2.5, 631.0),
    (3.15, 804.0),
    (4.0, 967.0),
    (5.0, 1039.0),
    (6.3, 1054.0),
    (8.0, 1036.0),
    (10.0, 988.0),
    (12.5, 902.0),
    (16.0, 768.0),
    (20.0, 636.0),
    (25.0, 513.0),
    (31.5, 405.0),
    (40.0, 314.0),
    (50.0, 246.0),
    (63.0, 186.0),
    (80.0, 132.0),
];
const TABLE_WD: [(f64, f64); 30] = [
    (0.1, 62.4),
    (0.125, 97.3),
    (0.16, 158.0),
    (0.2, 243.0),
    (0.25, 365.0),
    (0.315, 530.0),
    (0.4, 713.0),
    (0.5, 853.0),
    (0.63, 944.0),
    (0.8, 992.0),
    (1.0, 1011.0),
    (1.25, 1008.0),
    (1.6, 968.0),
    (2.0, 890.0),
    (2.5, 776.0),
    (3.15, 642.0),
    (4.0, 512.0),
    (5.0, 409.0),
    (6.3, 323.0),
    (8.0, 253.0),
    (10.0, 202.0),
    (12.5, 161.0),
    (16.0, 125.0),
    (20.0, 100.0),
    (25.0, 80.0),
    (31.5, 63.2),
    (40.0, 49.4),
    (50.0, 38.8),
    (63.0, 29.5),
    (80.0, 21.1),
];

/// The exact centre of the one-third-octave band of nominal frequency `f`.
fn exact(f: f64) -> f64 {
    10f64.powf((10.0 * f.log10()).round() / 10.0)
}

/// The largest relative difference from the table over 0.5–80 Hz.
fn worst(w: &Weighting, table: &[(f64, f64)]) -> f64 {
    table
        .iter()
        .filter(|(f, _)| *f >= 0.5)
        .map(|&(f, v)| (1000.0 * w.factor(exact(f)) / v - 1.0).abs())
        .fold(0.0, f64::max)
}

/// Within 2 % at every tabulated band from 0.5 to 80 Hz: the table gives three
/// figures (≤ 0.5 % rounding) and the definition's factors at the exact centres; the
/// rest is the table's own rounding of the filter parameters. A mis-set parameter fails.
#[test]
fn weightings_match_the_standards_table() {
    assert!(worst(&Weighting::WK, &TABLE_WK) < 0.02, "Wk: {}", worst(&Weighting::WK, &TABLE_WK));
    assert!(worst(&Weighting::WD, &TABLE_WD) < 0.02, "Wd: {}", worst(&Weighting::WD, &TABLE_WD));
    // Negative controls: the upward step's corner 10 % off, the transition's Q off.
    let wrong = Weighting { f5: 2.6, ..Weighting::WK };
    assert!(worst(&wrong, &TABLE_WK) > 0.03);
    let wrong = Weighting { q4: 0.7, ..Weighting::WD };
    assert!(worst(&wrong, &TABLE_WD) > 0.03);
    // Wk is the vertical weighting: a 1-Hz vertical vibration counts half, 5 Hz fully.
    assert!((Weighting::WK.factor(1.0) - 0.48).abs() < 0.01 && Weighting::WK.factor(5.0) > 1.0);
    // ISO 8041's values at its reference frequency 100 rad/s (15.915 Hz), four figures:
    // Wd 0.1261, We 0.06287 (and Wc, not built here, 0.5145). A second, independent check
    // of Wd and the only one of We against the standard.
    let f = 100.0 / (2.0 * std::f64::consts::PI);
    assert!((Weighting::WD.factor(f) / 0.1261 - 1.0).abs() < 5e-4, "{}", Weighting::WD.factor(f));
    assert!((Weighting::WE.factor(f) / 0.06287 - 1.0).abs() < 5e-4, "{}", Weighting::WE.factor(f));
    let wc = Weighting { name: "Wc", f3: 8.0, f4: 8.0, ..Weighting::WD };
    assert!((wc.factor(f) / 0.5145 - 1.0).abs() < 5e-4, "{}", wc.factor(f));
    assert!((Weighting { f4: 1.1, ..Weighting::WE }.factor(f) / 0.06287 - 1.0).abs() > 5e-3, "a mis-set We fails");
    // Wf (no tabulated value in this repository): its band limits hold.
    assert!(Weighting::WE.factor(0.01) < 1e-3 && Weighting::WE.factor(1000.0) < 0.02);
    assert!(Weighting::WF.factor(0.16) > 0.9 && Weighting::WF.factor(5.0) < 0.05);
}

/// Applied to a sine that fits the zero-padded FFT's grid, the weighted signal is the
/// sine scaled and shifted by `H(f)`, to the leakage of the signal's start and end
/// (compared away from them).
#[test]
fn applying_a_weighting_scales_a_sine_by_its_factor() {
    let dt = 1e-3;
    for (w, f) in [(Weighting::WK, 1.0), (Weighting::WK, 5.0), (Weighting::WD, 2.0), (Weighting::WE, 0.5)] {
        let n = 40_000;
        let x: Vec<f64> = (0..n).map(|i| (2.0 * std::f64::consts::PI * f * i as f64 * dt).sin()).collect();
        let y = w.apply(&x, dt);
        let h = w.response(f);
        let mid = n / 4..3 * n / 4;
        let err = mid
            .clone()
            .map(|i| {
                let phase = 2.0 * std::f64::consts::PI * f * i as f64 * dt;
                let want = h.norm() * (phase + h.arg()).sin();
                (y[i] - want).abs()
            })
            .fold(0.0, f64::max);
        assert!(err < 0.01 * h.norm(), "{} at {f} Hz: {err}", w.name);
    }
}
