//! Metrics of a (weighted) acceleration signal sampled every `dt` \[s\], ISO 2631-1 §6.

/// Root mean square.
pub fn rms(a: &[f64]) -> f64 {
    a.iter().fold(Running::default(), |r, &v| r.push(v)).rms()
}

/// The r.m.s. and the peak of samples taken one at a time: what [`rms`] and [`peak`] are
/// made of, so that a metric kept as a run goes (no column stored) is bitwise the one
/// taken over the stored column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Running {
    /// Σ v², in the order the samples came (from −0.0, as `Iterator::sum` starts).
    sum_sq: f64,
    /// max |v| (from 0).
    peak: f64,
    /// Samples.
    n: usize,
}

impl Default for Running {
    fn default() -> Self {
        Running { sum_sq: -0.0, peak: 0.0, n: 0 }
    }
}

impl Running {
    /// With one more sample.
    #[must_use]
    pub fn push(self, v: f64) -> Self {
        Running { sum_sq: self.sum_sq + v * v, peak: self.peak.max(v.abs()), n: self.n + 1 }
    }
    /// The r.m.s. of the samples (0 for none).
    pub fn rms(&self) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        (self.sum_sq / self.n as f64).sqrt()
    }
    /// The largest magnitude (0 for none).
    pub fn peak(&self) -> f64 {
        self.peak
    }
}

/// Vibration dose value `(∫ a⁴ dt)^{1/4}` \[m/s^1.75 for a in m/s²\] (rectangle rule).
pub fn vdv(a: &[f64], dt: f64) -> f64 {
    (a.iter().map(|v| v.powi(4)).sum::<f64>() * dt).powf(0.25)
}

/// Maximum transient vibration value: the largest running r.m.s. over a window of
/// `window` \[s\] (ISO 2631-1 uses 1 s), the window sliding sample by sample; the r.m.s.
/// of the whole signal if it is shorter than the window.
pub fn mtvv(a: &[f64], dt: f64, window: f64) -> f64 {
    let w = ((window / dt).round() as usize).max(1);
    if a.len() <= w {
        return rms(a);
    }
    let mut sum: f64 = a[..w].iter().map(|v| v * v).sum();
    let mut best = sum;
    for i in w..a.len() {
        sum += a[i] * a[i] - a[i - w] * a[i - w];
        best = best.max(sum);
    }
    (best.max(0.0) / w as f64).sqrt()
}

/// The largest magnitude, `max |a|` (0 for no samples).
pub fn peak(a: &[f64]) -> f64 {
    a.iter().fold(Running::default(), |r, &v| r.push(v)).peak()
}

/// Crest factor: the peak magnitude over the r.m.s. (ISO 2631-1: above 9 the r.m.s. method
/// underestimates the effect of shocks; use VDV).
pub fn crest_factor(a: &[f64]) -> f64 {
    peak(a) / rms(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sine of amplitude A: r.m.s. A/√2, crest factor √2, VDV⁴ = 3A⁴T/8 over whole
    /// periods, MTVV = the r.m.s.
    #[test]
    fn a_sine_has_its_closed_forms() {
        let (dt, a0, f) = (1e-3, 2.0, 5.0);
        let x: Vec<f64> = (0..10_000).map(|i| a0 * (2.0 * std::f64::consts::PI * f * i as f64 * dt).sin()).collect();
        let t = x.len() as f64 * dt;
        assert!((rms(&x) - a0 / 2f64.sqrt()).abs() < 1e-12);
        assert!((crest_factor(&x) - 2f64.sqrt()).abs() < 1e-6);
        assert!((vdv(&x, dt) - (3.0 * a0.powi(4) * t / 8.0).powf(0.25)).abs() < 1e-9);
        assert!((mtvv(&x, dt, 1.0) - a0 / 2f64.sqrt()).abs() < 1e-9);
        // A 0.5-s burst of twice the amplitude raises MTVV (the worst second holds it
        // for half its length: √((4·½ + 1·½)·A²/2) = √(5/2)·A/√2) but hardly the r.m.s.
        let mut y = x.clone();
        for v in &mut y[3000..3500] {
            *v *= 2.0;
        }
        assert!((mtvv(&y, dt, 1.0) - 2.5f64.sqrt() * a0 / 2f64.sqrt()).abs() < 1e-3);
        assert!(rms(&y) < 1.1 * rms(&x));
    }
}
