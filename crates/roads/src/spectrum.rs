//! Spectra of sampled signals: Welch's averaged, Hann-windowed periodogram.

use rustfft::num_complex::Complex64;

/// Welch's estimate of the one-sided PSD of `x` sampled every `dx` (seconds or
/// metres): segments of `segment` samples overlapping by half, each Hann-windowed and
/// detrended by its mean. Returns the frequencies `k/(segment·dx)`, `k = 1 ..
/// segment/2 − 1` \[1/unit of dx\] and the PSD there \[unit of x² · unit of dx\]: for
/// heights in m on stations in m, m³ against cycles/m. An empty result if `x` is
/// shorter than one segment.
pub fn welch(x: &[f64], dx: f64, segment: usize) -> (Vec<f64>, Vec<f64>) {
    if segment < 4 || x.len() < segment {
        return (vec![], vec![]);
    }
    let window: Vec<f64> =
        (0..segment).map(|j| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * j as f64 / segment as f64).cos()).collect();
    let power: f64 = window.iter().map(|w| w * w).sum();
    let fft = rustfft::FftPlannerScalar::new().plan_fft_forward(segment);
    let bins = segment / 2;
    let mut psd = vec![0.0; bins - 1];
    let mut buf = vec![Complex64::new(0.0, 0.0); segment];
    let mut count = 0usize;
    let mut start = 0;
    while start + segment <= x.len() {
        let seg = &x[start..start + segment];
        let mean = seg.iter().sum::<f64>() / segment as f64;
        for ((b, &v), &w) in buf.iter_mut().zip(seg).zip(&window) {
            *b = Complex64::new((v - mean) * w, 0.0);
        }
        fft.process(&mut buf);
        for (p, b) in psd.iter_mut().zip(&buf[1..bins]) {
            *p += b.norm_sqr();
        }
        count += 1;
        start += segment / 2;
    }
    // One-sided: twice the two-sided density dx·|X|²/Σw².
    let scale = 2.0 * dx / (power * count as f64);
    psd.iter_mut().for_each(|p| *p *= scale);
    let freq = (1..bins).map(|k| k as f64 / (segment as f64 * dx)).collect();
    (freq, psd)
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
