//! The ISO 2631-1 weightings against the standard's tabulated weighting factors, and
//! their application to signals against the transfer function.

use jounce_ride::Weighting;

/// ISO 2631-1:1997 Tables 3 (Wk, Wd, Wf) and 4 (Wc, We, Wj): the weighting factors ×1000
/// at the nominal one-third-octave frequencies, as printed (strings: the number of
/// printed digits is the table's precision).
///
/// Two readings: a first typed by hand, a second from an independent transcription of
/// both tables. They differ at two entries, Wd at 10 Hz (202 against 212) and Wj at 4 Hz
/// (628 against 528); in both the first reading is what the definition gives (202.4,
/// 628.1) and fits its neighbours, and the second's is a one-digit slip.
const TABLES: [(Weighting, &str); 6] = [
    (
        Weighting::WK,
        "0.1:31.2 0.125:48.6 0.16:79.0 0.2:121 0.25:182 0.315:263 0.4:352 0.5:418 0.63:459 \
         0.8:477 1:482 1.25:484 1.6:494 2:531 2.5:631 3.15:804 4:967 5:1039 6.3:1054 8:1036 \
         10:988 12.5:902 16:768 20:636 25:513 31.5:405 40:314 50:246 63:186 80:132",
    ),
    (
        Weighting::WD,
        "0.1:62.4 0.125:97.3 0.16:158 0.2:243 0.25:365 0.315:530 0.4:713 0.5:853 0.63:944 \
         0.8:992 1:1011 1.25:1008 1.6:968 2:890 2.5:776 3.15:642 4:512 5:409 6.3:323 8:253 \
         10:202 12.5:161 16:125 20:100 25:80.0 31.5:63.2 40:49.4 50:38.8 63:29.5 80:21.1",
    ),
    (
        Weighting::WF,
        "0.02:24.2 0.025:37.7 0.0315:59.7 0.04:97.1 0.05:157 0.063:267 0.08:461 0.1:695 \
         0.125:895 0.16:1006 0.2:992 0.25:854 0.315:619 0.4:384 0.5:224 0.63:116 0.8:53.0 \
         1:23.5 1.25:9.98 1.6:3.77 2:1.55 2.5:0.64 3.15:0.25 4:0.097",
    ),
    (
        Weighting::WC,
        "0.1:62.4 0.125:97.2 0.16:158 0.2:243 0.25:364 0.315:527 0.4:708 0.5:843 0.63:929 \
         0.8:972 1:991 1.25:1000 1.6:1007 2:1012 2.5:1017 3.15:1022 4:1024 5:1013 6.3:974 \
         8:891 10:776 12.5:647 16:512 20:409 25:325 31.5:256 40:199 50:156 63:118 80:84.4",
    ),
    (
        Weighting::WE,
        "0.1:62.5 0.125:97.5 0.16:159 0.2:245 0.25:368 0.315:536 0.4:723 0.5:862 0.63:939 \
         0.8:941 1:880 1.25:772 1.6:632 2:512 2.5:409 3.15:323 4:253 5:202 6.3:160 8:125 \
         10:100 12.5:80.1 16:62.5 20:50.0 25:39.9 31.5:31.6 40:24.7 50:19.4 63:14.8 80:10.5",
    ),
    (
        Weighting::WJ,
        "0.1:31.0 0.125:48.3 0.16:78.5 0.2:120 0.25:181 0.315:262 0.4:351 0.5:417 0.63:458 \
         0.8:478 1:484 1.25:485 1.6:483 2:482 2.5:489 3.15:524 4:628 5:793 6.3:946 8:1017 \
         10:1030 12.5:1026 16:1018 20:1012 25:1007 31.5:1001 40:991 50:972 63:931 80:843",
    ),
];

/// A parameter of a weighting, by reference.
type Field = fn(&mut Weighting) -> &mut f64;

/// Each entry: nominal frequency \[Hz\], printed factor ×1000, half a unit of its last
/// printed digit.
fn entries(table: &str) -> Vec<(f64, f64, f64)> {
    table
        .split_whitespace()
        .map(|e| {
            let (f, v) = e.split_once(':').unwrap();
            let decimals = v.split_once('.').map_or(0, |(_, d)| d.len());
            (f.parse().unwrap(), v.parse().unwrap(), 0.5 * 10f64.powi(-(decimals as i32)))
        })
        .collect()
}

/// The largest difference from the table over `band` \[Hz\], in half-units of each
/// entry's last printed digit (1 = exactly the table's rounding).
fn worst(w: &Weighting, table: &str, band: std::ops::RangeInclusive<f64>) -> f64 {
    entries(table)
        .into_iter()
        .filter(|(f, _, _)| band.contains(f))
        .map(|(f, v, half)| (1000.0 * w.factor(f) - v).abs() / half)
        .fold(0.0, f64::max)
}

/// The tables are the definition's factors at the *nominal* frequencies, rounded: every
/// entry of all six is within its rounding (one half-unit of its last digit) except two
/// of Wk, 1.25 Hz (1.10) and 16 Hz (1.40), where the standard's own arithmetic rounded the
/// other way, 0.07 % and 0.09 % off. So the tolerance is 1.5 half-units: 0.15 % on a
/// three-figure entry, far tighter than ISO 8041's ±1 dB for instruments, and a 1 %
/// change in any corner frequency or Q of any weighting fails it (checked below, for
/// every parameter). Every tabulated frequency is checked, 0.1–80 Hz (Wf: 0.02–4 Hz).
#[test]
fn weightings_match_the_standards_tables() {
    for (w, table) in TABLES {
        assert_eq!(entries(table).len(), if w.name == "Wf" { 24 } else { 30 }, "{}", w.name);
        let e = worst(&w, table, 0.0..=100.0);
        assert!(e < 1.5, "{}: {e} half-units", w.name);
    }
    // Negative controls: each finite parameter of each weighting 1 % off fails its table.
    let mut perturbed = 0;
    for (w, table) in TABLES {
        let params: [(&str, Field); 9] = [
            ("f1", |w| &mut w.f1),
            ("f2", |w| &mut w.f2),
            ("f3", |w| &mut w.f3),
            ("f4", |w| &mut w.f4),
            ("q4", |w| &mut w.q4),
            ("f5", |w| &mut w.f5),
            ("q5", |w| &mut w.q5),
            ("f6", |w| &mut w.f6),
            ("q6", |w| &mut w.q6),
        ];
        for (name, field) in params {
            let term = match name {
                "q4" => w.f4,
                "q5" | "q6" => w.f5,
                _ => 0.0,
            };
            let mut wrong = w;
            let p = field(&mut wrong);
            if !p.is_finite() || !term.is_finite() {
                continue; // no such term in this weighting
            }
            *p *= 1.01;
            let e = worst(&wrong, table, 0.0..=100.0);
            assert!(e > 1.5, "{} with {name} 1 % off still matches: {e}", w.name);
            perturbed += 1;
        }
    }
    // Wk 9 parameters, Wd, Wc, We 5 each, Wf 8 (no f3), Wj 6 (no transition).
    assert_eq!(perturbed, 38);
    // ISO 8041's values at its reference frequency 100 rad/s (15.915 Hz), four figures:
    // Wd 0.1261, We 0.06287, Wc 0.5145. An independent check of the same definitions.
    let f = 100.0 / (2.0 * std::f64::consts::PI);
    for (w, want) in [(Weighting::WD, 0.1261), (Weighting::WE, 0.06287), (Weighting::WC, 0.5145)] {
        assert!((w.factor(f) / want - 1.0).abs() < 5e-4, "{}: {}", w.name, w.factor(f));
    }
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
