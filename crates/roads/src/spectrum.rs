//! Spectra of sampled signals: Welch's averaged, Hann-windowed periodogram.

use rustfft::num_complex::Complex64;

/// Welch's estimate of the one-sided PSD of `x` sampled every `dx` (seconds or
/// metres): segments of `segment` samples overlapping by half, each Hann-windowed and
/// detrended by its mean. Returns the frequencies `k/(segment·dx)`, `k = 1 ..
/// segment/2 − 1` \[1/unit of dx\] and the PSD there \[unit of x² · unit of dx\]: for
/// heights in m on stations in m, m³ against cycles/m. An empty result if `x` is
/// shorter than one segment.
pub fn welch(x: &[f64], dx: f64, segment: usize) -> (Vec<f64>, Vec<f64>) {
    let (freq, s) = spectra(&[x], dx, segment);
    (freq, s.into_iter().map(|v| v[0].re).collect())
}

/// Welch's estimates of the PSDs of `x` and `y` and of their cross-spectrum (the
/// one-sided `2·dx·E[X·Ȳ]/Σw²`), on the frequencies of [`welch`]: `(freq, Sxx, Syy,
/// Sxy)`. `x` and `y` have the same length.
pub fn welch_cross(x: &[f64], y: &[f64], dx: f64, segment: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<Complex64>) {
    assert_eq!(x.len(), y.len(), "two signals of one length");
    let (freq, s) = spectra(&[x, y], dx, segment);
    let sxx = s.iter().map(|v| v[0].re).collect();
    let syy = s.iter().map(|v| v[1].re).collect();
    let sxy = s.iter().map(|v| v[2]).collect();
    (freq, sxx, syy, sxy)
}

/// The averaged, scaled periodograms of each signal (and, for two, their cross term
/// last), per frequency.
fn spectra(signals: &[&[f64]], dx: f64, segment: usize) -> (Vec<f64>, Vec<Vec<Complex64>>) {
    let len = signals[0].len();
    if segment < 4 || len < segment {
        return (vec![], vec![]);
    }
    let window: Vec<f64> =
        (0..segment).map(|j| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * j as f64 / segment as f64).cos()).collect();
    let power: f64 = window.iter().map(|w| w * w).sum();
    let fft = rustfft::FftPlannerScalar::new().plan_fft_forward(segment);
    let bins = segment / 2;
    let terms = if signals.len() == 2 { 3 } else { 1 };
    let mut acc = vec![vec![Complex64::new(0.0, 0.0); terms]; bins - 1];
    let mut bufs = vec![vec![Complex64::new(0.0, 0.0); segment]; signals.len()];
    let (mut count, mut start) = (0usize, 0);
    while start + segment <= len {
        for (buf, x) in bufs.iter_mut().zip(signals) {
            let seg = &x[start..start + segment];
            let mean = seg.iter().sum::<f64>() / segment as f64;
            for ((b, &v), &w) in buf.iter_mut().zip(seg).zip(&window) {
                *b = Complex64::new((v - mean) * w, 0.0);
            }
            fft.process(buf);
        }
        for (k, a) in acc.iter_mut().enumerate() {
            let x = bufs[0][k + 1];
            a[0] += x.norm_sqr();
            if let [_, y] = &bufs[..] {
                let y = y[k + 1];
                a[1] += y.norm_sqr();
                a[2] += x * y.conj();
            }
        }
        count += 1;
        start += segment / 2;
    }
    // One-sided: twice the two-sided density dx·X·Ȳ/Σw².
    let scale = 2.0 * dx / (power * count as f64);
    acc.iter_mut().flatten().for_each(|v| *v *= scale);
    let freq = (1..bins).map(|k| k as f64 / (segment as f64 * dx)).collect();
    (freq, acc)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sine of amplitude a carries a²/2 of power; Welch spreads it over the window's
    /// main lobe, whose integral (Σ PSD·Δf) is that power to the window's leakage.
    #[test]
    fn a_sine_carries_its_power() {
        let (dx, n, seg) = (0.01, 100_000, 1024);
        let (a, f) = (0.3, 7.0);
        let x: Vec<f64> = (0..n).map(|j| a * (2.0 * std::f64::consts::PI * f * j as f64 * dx).sin()).collect();
        let (freq, psd) = welch(&x, dx, seg);
        let df = freq[1] - freq[0];
        let power: f64 = psd.iter().map(|p| p * df).sum();
        assert!((power - a * a / 2.0).abs() < 1e-3 * a * a, "{power}");
        let peak = freq[psd.iter().enumerate().fold(0, |m, (i, p)| if *p > psd[m] { i } else { m })];
        assert!((peak - f).abs() <= df, "{peak}");
        // Negative control: half the amplitude carries a quarter of the power.
        let x2: Vec<f64> = x.iter().map(|v| 0.5 * v).collect();
        let p2: f64 = welch(&x2, dx, seg).1.iter().map(|p| p * df).sum();
        assert!((p2 - power / 4.0).abs() < 1e-12 * power);
    }
}
