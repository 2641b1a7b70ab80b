//! Generated ISO 8608 roads have their class's PSD and their band's mean-square height.
//!
//! The PSD is checked the way a measured road would be: Welch's estimate (Hann
//! segments of 2048 samples, 102.4 m, half overlapping) averaged over 50 seeds of a
//! 1-km road, against its expected value, within ±4 standard errors of the 50-seed
//! mean at every frequency of the checked band (the standard error from the seeds'
//! spread). The expected value is exact: each harmonic `A·cos(2πnx + φ)` with a uniform
//! phase puts `A²/4·(|W(f−n)|² + |W(f+n)|²)` into the windowed periodogram at `f`
//! (`W` the Hann window's transform, cross terms vanish on average over the phases), so
//! the check sees the generator, not the estimator's leakage. That expectation is
//! itself within 3 % of `Gd(n)` over the checked band, which is the claim ISO 8608
//! makes of a class-X road.

use jounce_roads::spectrum::welch;
use jounce_roads::{Iso8608, RoadClass};

const SEGMENT: usize = 2048;
const SEEDS: u64 = 50;

/// `|W(ν)|²` of the Hann window of `SEGMENT` samples spaced `dx`, at frequency `ν`.
fn hann_power(nu: f64, dx: f64) -> f64 {
    use std::f64::consts::PI;
    let l = SEGMENT as f64;
    // Σ_j w_j e^{−2πiνj dx}, w_j = ½ − ½cos(2πj/L): three Dirichlet kernels.
    let dirichlet = |v: f64| -> (f64, f64) {
        let s = (PI * v * dx).sin();
        let mag = if s.abs() < 1e-300 { l } else { (PI * v * l * dx).sin() / s };
        let ph = -PI * v * (l - 1.0) * dx;
        (mag * ph.cos(), mag * ph.sin())
    };
    let df = 1.0 / (l * dx);
    let (a, b, c) = (dirichlet(nu), dirichlet(nu - df), dirichlet(nu + df));
    let re = 0.5 * a.0 - 0.25 * (b.0 + c.0);
    let im = 0.5 * a.1 - 0.25 * (b.1 + c.1);
    re * re + im * im
}

/// The expected Welch PSD of `road`'s generator at each frequency of `freq`.
fn expected(road: &Iso8608, freq: &[f64]) -> Vec<f64> {
    let dx = road.spacing;
    let power: f64 = (0..SEGMENT)
        .map(|j| {
            let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * j as f64 / SEGMENT as f64).cos();
            w * w
        })
        .sum();
    let (n, dn) = road.grid();
    freq.iter()
        .map(|&f| {
            let mut s = 0.0;
            for k in 1..n.div_ceil(2) {
                let a = road.amplitude(k);
                if a == 0.0 {
                    continue;
                }
                let nk = k as f64 * dn;
                // Only harmonics within a few main lobes matter; farther ones add < 1e-9.
                if (nk - f).abs() > 40.0 / (SEGMENT as f64 * dx) {
                    continue;
                }
                s += 0.25 * a * a * (hann_power(f - nk, dx) + hann_power(f + nk, dx));
            }
            2.0 * dx * s / power
        })
        .collect()
}

/// The 50-seed mean Welch PSD, its standard error, and the frequencies.
fn averaged(class: RoadClass) -> (Vec<f64>, Vec<f64>, Vec<f64>, Iso8608) {
    let mut sum: Vec<f64> = vec![];
    let mut sum2: Vec<f64> = vec![];
    let mut freq = vec![];
    let mut road = Iso8608::class(class, 1000.0, 0);
    for seed in 0..SEEDS {
        road.seed = seed;
        let z = road.heights().unwrap();
        let (f, p) = welch(&z, road.spacing, SEGMENT);
        if sum.is_empty() {
            sum = vec![0.0; p.len()];
            sum2 = vec![0.0; p.len()];
            freq = f;
        }
        for ((s, s2), v) in sum.iter_mut().zip(sum2.iter_mut()).zip(&p) {
            *s += v;
            *s2 += v * v;
        }
    }
    let m = SEEDS as f64;
    let mean: Vec<f64> = sum.iter().map(|s| s / m).collect();
    let se: Vec<f64> =
        sum2.iter().zip(&mean).map(|(s2, mu)| ((s2 / m - mu * mu).max(0.0) / (m - 1.0)).sqrt()).collect();
    (freq, mean, se, road)
}

/// The band checked: inside `[n_min, n_max]` by more than a few main lobes (0.05 m⁻¹
/// ≈ 5 bins above n_min, 2.5 below n_max), where leakage from outside the band is
/// negligible against the standard error.
fn checked(f: f64) -> bool {
    (0.06..=2.5).contains(&f)
}

fn check_class(class: RoadClass, gd_n0: f64) -> Result<(), String> {
    let (freq, mean, se, road) = averaged(class);
    let reference = Iso8608 { gd_n0, ..road.clone() };
    let exp = expected(&reference, &freq);
    for (((f, m), s), e) in freq.iter().zip(&mean).zip(&se).zip(&exp) {
        if !checked(*f) {
            continue;
        }
        if (m - e).abs() > 4.0 * s {
            return Err(format!(
                "class {}: at n = {f:.4} cycles/m, {m:.4e} against {e:.4e} ± 4·{s:.2e}",
                class.letter()
            ));
        }
        // The expectation is the class's Gd(n) to the estimator's leakage (3 %).
        let gd = reference.psd(*f);
        if (e / gd - 1.0).abs() > 0.03 {
            return Err(format!("expected PSD {e:.4e} against Gd(n) = {gd:.4e} at n = {f}"));
        }
    }
    Ok(())
}

#[test]
fn generated_roads_have_their_class_psd() {
    for class in [RoadClass::A, RoadClass::C, RoadClass::E] {
        check_class(class, class.gd_n0()).unwrap();
    }
}

/// Negative controls: a class-C road is not a class-B or a class-D road, nor one with
/// a PSD 10 % higher (the check resolves that: its band is ±4 standard errors, a few
/// per cent of the PSD).
#[test]
fn a_class_off_by_one_fails() {
    assert!(check_class(RoadClass::C, RoadClass::B.gd_n0()).is_err());
    assert!(check_class(RoadClass::C, RoadClass::D.gd_n0()).is_err());
    assert!(check_class(RoadClass::C, 1.1 * RoadClass::C.gd_n0()).is_err());
}

/// The mean-square height over the generated period is the PSD's integral over the band
/// (Parseval, with each harmonic carrying its bin's power): to round-off, far inside
/// the 2 % ISO 8608 asks of a measurement.
#[test]
fn the_rms_height_is_the_psd_integral() {
    for class in [RoadClass::A, RoadClass::C, RoadClass::E] {
        let road = Iso8608::class(class, 1000.0, 7);
        let z = road.heights().unwrap();
        let ms = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
        let var = road.variance();
        assert!((ms / var - 1.0).abs() < 1e-9, "class {}: {ms} vs {var}", class.letter());
        // Class C: the band's r.m.s. from the closed form, Gd(n0)·n0²·(1/n_min − 1/n_max).
        if class == RoadClass::C {
            let closed = 256e-6 * 0.01 * (1.0 / 0.011 - 1.0 / 2.83);
            assert!((var / closed - 1.0).abs() < 1e-12, "{var} vs {closed}");
        }
    }
}

/// Deterministic per seed; different seeds, different roads; the band's edges hold.
#[test]
fn seeds_and_parameters() {
    let a = Iso8608::class(RoadClass::C, 200.0, 3);
    assert_eq!(a.heights().unwrap(), a.heights().unwrap());
    assert_ne!(a.heights().unwrap(), Iso8608 { seed: 4, ..a.clone() }.heights().unwrap());
    let e = Iso8608 { n_max: 20.0, ..a.clone() }.validate().unwrap_err();
    assert!(e.key == "n_max" && e.reason.contains("Nyquist"), "{e}");
    let e = Iso8608 { length: 50.0, ..a.clone() }.validate().unwrap_err();
    assert!(e.key == "length" && e.reason.contains("1/n_min"), "{e}");
    assert!(Iso8608 { gd_n0: -1.0, ..a.clone() }.validate().is_err());
    assert!(Iso8608 { n_min: 3.0, ..a }.validate().is_err());
    assert_eq!(RoadClass::from_letter("C"), Some(RoadClass::C));
    assert_eq!(RoadClass::H.gd_n0(), 262144e-6);
}

/// `K₁` as its integral, `K₁(x) = ∫₀^∞ e^{−x·cosh t}·cosh t dt` (trapezoid, step 1e-4
/// over [0, 12]: the integrand is smooth and below 1e-300 beyond), an independent check
/// of the polynomial approximation inside `isotropic_coherence`.
fn k1_by_quadrature(x: f64) -> f64 {
    let h = 1e-4;
    let f = |t: f64| (-x * t.cosh()).exp() * t.cosh();
    let n = (12.0 / h) as usize;
    h * (0.5 * f(0.0) + (1..n).map(|i| f(i as f64 * h)).sum::<f64>() + 0.5 * f(n as f64 * h))
}

#[test]
fn the_isotropic_coherence_is_u_k1_u() {
    use jounce_roads::iso8608::isotropic_coherence;
    let b = 1.5;
    for n in [0.005, 0.02, 0.1, 0.2, 0.5, 1.0] {
        let u = 2.0 * std::f64::consts::PI * n * b;
        let exact = u * k1_by_quadrature(u);
        let g = isotropic_coherence(n, b);
        // A&S's approximations: relative error below 1e-7 (2.2e-7 for x ≥ 2).
        assert!((g / exact - 1.0).abs() < 3e-7, "n = {n}: {g} vs {exact}");
    }
    assert_eq!(isotropic_coherence(0.0, b), 1.0);
}

/// The two tracks of `parallel_tracks` have, averaged over 50 seeds, the isotropic
/// coherence: the real part of the cross-spectrum over the geometric mean of the two
/// PSDs within ±4 standard errors of `γ(n)` (plus 0.02 for the window's averaging of γ
/// over its main lobe, 2 bins: γ changes by < 0.02 across it above 0.06 cycles/m).
/// Negative controls: twice the track width, and independent tracks, fail.
#[test]
fn parallel_tracks_have_the_isotropic_coherence() {
    use jounce_roads::iso8608::isotropic_coherence;
    use jounce_roads::spectrum::welch_cross;
    let estimate = |width: f64| {
        let mut road = Iso8608::class(RoadClass::C, 1000.0, 0);
        let (mut freq, mut values) = (vec![], vec![]);
        for seed in 0..SEEDS {
            road.seed = seed;
            let (l, r) = road.parallel_tracks(width).unwrap();
            if seed == 0 {
                let h = road.heights().unwrap();
                let d = l.iter().zip(&h).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                assert!(d == 0.0, "the left track is the road itself: {d:e}, {} vs {}", l[0], h[0]);
            }
            let (f, sll, srr, slr) = welch_cross(&l, &r, road.spacing, SEGMENT);
            freq = f;
            values.push(sll.iter().zip(&srr).zip(&slr).map(|((a, b), c)| c.re / (a * b).sqrt()).collect::<Vec<f64>>());
        }
        (freq, values)
    };
    let check = |values: &[Vec<f64>], freq: &[f64], width: f64| -> Result<(), String> {
        let m = values.len() as f64;
        for (k, f) in freq.iter().enumerate() {
            if !checked(*f) {
                continue;
            }
            let mean = values.iter().map(|v| v[k]).sum::<f64>() / m;
            let var = values.iter().map(|v| (v[k] - mean).powi(2)).sum::<f64>() / (m - 1.0);
            let se = (var / m).sqrt();
            let g = isotropic_coherence(*f, width);
            if (mean - g).abs() > 4.0 * se + 0.02 {
                return Err(format!("n = {f:.4}: coherence {mean:.4} against {g:.4} ± {:.4}", 4.0 * se + 0.02));
            }
        }
        Ok(())
    };
    let (freq, values) = estimate(1.5);
    check(&values, &freq, 1.5).unwrap();
    assert!(check(&values, &freq, 3.0).is_err(), "twice the track width must fail");
    assert!(check(&values, &freq, 1e-9).is_err(), "identical tracks (coherence 1) must fail");
}

/// Each harmonic of a road, recovered from its heights: the forward DFT of the `N`
/// samples gives `Z_k = (N/2)·c_k` below Nyquist (the heights are the real part of the
/// inverse transform), so `|c_k|² = 4|Z_k|²/N²` — computed here without the generator's
/// own spectrum.
fn harmonics(road: &Iso8608) -> Vec<rustfft::num_complex::Complex64> {
    let z = road.heights().unwrap();
    let n = z.len();
    let mut buf: Vec<rustfft::num_complex::Complex64> =
        z.iter().map(|&v| rustfft::num_complex::Complex64::new(v, 0.0)).collect();
    rustfft::FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    buf.iter().take(n.div_ceil(2)).map(|c| c * (2.0 / n as f64)).collect()
}

/// Random amplitudes (complex Gaussian per harmonic): over 50 seeds each in-band bin's
/// power `|c_k|²/A_k²` averages 1 (its PSD is Gd(n)) within 4 standard errors (an
/// exponential variable's is 1/√50), and pooled over bins and seeds it is χ² with two
/// degrees of freedom over 2 — variance 1 (within 4 of its standard errors, √(8/m) for m
/// samples) and median ln 2 (half the samples below it, within 4·√(0.25/m)). The
/// deterministic road of the same seeds has each power exactly 1 (variance 0: the
/// negative control fails the χ² check) and the same phases.
#[test]
fn random_amplitudes_are_chi_squared_per_bin() {
    use jounce_roads::Amplitudes;
    let road = |seed, amplitudes| Iso8608 { amplitudes, ..Iso8608::class(RoadClass::C, 100.0, seed) };
    let seeds = 50;
    let base = road(0, Amplitudes::Random);
    let bins: Vec<usize> = (1..base.grid().0.div_ceil(2)).filter(|&k| base.amplitude(k) > 0.0).collect();
    assert!(bins.len() > 200, "{} bins in the band", bins.len());
    let power = |amplitudes| -> Vec<Vec<f64>> {
        (0..seeds)
            .map(|s| {
                let r = road(s, amplitudes);
                let c = harmonics(&r);
                bins.iter().map(|&k| c[k].norm_sqr() / r.amplitude(k).powi(2)).collect()
            })
            .collect()
    };
    let random = power(Amplitudes::Random);
    let se = 1.0 / (seeds as f64).sqrt();
    for (j, &k) in bins.iter().enumerate() {
        let mean = random.iter().map(|p| p[j]).sum::<f64>() / seeds as f64;
        assert!(
            (mean - 1.0).abs() < 4.0 * se,
            "bin {k}: mean power {mean} of A_k², {} standard errors",
            (mean - 1.0) / se
        );
    }
    let chi2 = |p: &[Vec<f64>]| {
        let all: Vec<f64> = p.iter().flatten().copied().collect();
        let m = all.len() as f64;
        let mean = all.iter().sum::<f64>() / m;
        let var = all.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (m - 1.0);
        let below = all.iter().filter(|&&v| v < std::f64::consts::LN_2).count() as f64 / m;
        (m, var, below)
    };
    let (m, var, below) = chi2(&random);
    assert!((var - 1.0).abs() < 4.0 * (8.0 / m).sqrt(), "variance {var} of the bin powers, χ²₂/2 has 1");
    assert!((below - 0.5).abs() < 4.0 * (0.25 / m).sqrt(), "{below} of the powers below ln 2, χ²₂/2 has half");
    let fixed = power(Amplitudes::Deterministic);
    assert!(fixed.iter().flatten().all(|p| (p - 1.0).abs() < 1e-9), "deterministic powers are A_k²");
    let (_, var, _) = chi2(&fixed);
    assert!((var - 1.0).abs() > 4.0 * (8.0 / m).sqrt(), "the negative control passes the χ² check: {var}");
    // The phases are the deterministic road's.
    let (a, b) = (harmonics(&road(7, Amplitudes::Random)), harmonics(&road(7, Amplitudes::Deterministic)));
    for &k in &bins {
        let d = (a[k] / b[k]).arg();
        assert!(d.abs() < 1e-9, "bin {k}: phase differs by {d}");
    }
}
