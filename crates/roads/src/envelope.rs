//! Tire enveloping: a tire does not follow the road at a point but over its footprint,
//! so a bump shorter than the footprint is felt flattened. The simplest model — the
//! contact reads the road through a moving average over the footprint length — is the
//! one here; on a sine of wavelength λ it is a gain of `sin(πL/λ)/(π L/λ)` (in the
//! limit of fine samples), so waves shorter than the footprint are filtered as a real
//! tire filters them.

use jounce_mbd::road::Sampled;
use jounce_mbd::ParamError;

/// `road` seen through a centred moving average over `footprint` \[m\]: the mean of the
/// `2m + 1` samples around each one, `m = round(footprint/(2·spacing))`, the window
/// shortened symmetrically at the ends. The stations must be evenly spaced (to 1e-9 of
/// the spacing), as generated roads and most measured ones are.
pub fn envelope(road: &Sampled, footprint: f64) -> Result<Sampled, ParamError> {
    jounce_mbd::error::positive("footprint", footprint, "m")?;
    let (xs, zs) = (road.stations(), road.heights());
    let dx = (xs[xs.len() - 1] - xs[0]) / (xs.len() - 1) as f64;
    if let Some(i) = xs.windows(2).position(|w| ((w[1] - w[0]) / dx - 1.0).abs() > 1e-9) {
        return Err(ParamError::new(
            "footprint",
            footprint,
            format!("enveloping needs evenly spaced stations; they are not at station {} m", xs[i + 1]),
        ));
    }
    let m = (footprint / (2.0 * dx)).round() as usize;
    if m == 0 {
        // The window would be the sample itself: a footprint that envelops nothing,
        // accepted before without a word.
        return Err(ParamError::new(
            "footprint",
            footprint,
            format!(
                "shorter than the road's spacing {dx} m, the moving average would be one sample and envelop \
                 nothing: give a footprint of at least {dx} m, or a finer road"
            ),
        ));
    }
    let n = zs.len();
    // Prefix sums make each window's mean O(1).
    let mut prefix = vec![0.0; n + 1];
    for (i, z) in zs.iter().enumerate() {
        prefix[i + 1] = prefix[i] + z;
    }
    let out: Vec<f64> = (0..n)
        .map(|i| {
            let h = m.min(i).min(n - 1 - i);
            (prefix[i + h + 1] - prefix[i - h]) / (2 * h + 1) as f64
        })
        .collect();
    Sampled::new(xs.to_vec(), out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A footprint shorter than the spacing (a window of one sample) is refused; one
    /// of exactly the spacing averages three samples.
    #[test]
    fn a_footprint_shorter_than_the_spacing_is_refused() {
        let xs: Vec<f64> = (0..10).map(|i| i as f64 * 0.05).collect();
        let zs: Vec<f64> = (0..10).map(|i| if i == 5 { 1.0 } else { 0.0 }).collect();
        let road = Sampled::new(xs, zs).unwrap();
        let e = envelope(&road, 0.04).unwrap_err().to_string();
        assert!(e.contains("footprint") && e.contains("shorter than the road's spacing 0.05"), "{e}");
        let r = envelope(&road, 0.05).unwrap();
        assert!((r.heights()[5] - 1.0 / 3.0).abs() < 1e-15 && (r.heights()[4] - 1.0 / 3.0).abs() < 1e-15);
    }

    /// On a sine the moving average of 2m + 1 samples spaced dx is the sine times
    /// `sin((2m+1)·πdx/λ) / ((2m+1)·sin(πdx/λ))` (the discrete boxcar's gain), exactly:
    /// a 0.3-m wave through a 0.2-m footprint keeps ~0.42 of its height, a 10-m wave
    /// ~0.99.
    #[test]
    fn a_sine_is_scaled_by_the_boxcar_gain() {
        let dx = 0.01;
        for lambda in [0.3, 1.0, 10.0] {
            let xs: Vec<f64> = (0..5000).map(|i| i as f64 * dx).collect();
            let k = 2.0 * std::f64::consts::PI / lambda;
            let zs: Vec<f64> = xs.iter().map(|x| (k * x).sin()).collect();
            let r = envelope(&Sampled::new(xs.clone(), zs).unwrap(), 0.2).unwrap();
            let n = 21.0; // 2·round(0.2/0.02) + 1
            let a = std::f64::consts::PI * dx / lambda;
            let gain = (n * a).sin() / (n * a.sin());
            for (x, z) in xs.iter().zip(r.heights()).take(4900).skip(100) {
                assert!((z - gain * (k * x).sin()).abs() < 1e-12, "λ = {lambda} at {x}");
            }
        }
        // Uneven stations are refused.
        let s = Sampled::new(vec![0.0, 1.0, 3.0], vec![0.0; 3]).unwrap();
        assert!(envelope(&s, 0.5).unwrap_err().reason.contains("evenly"));
    }
}
