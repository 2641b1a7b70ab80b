//! ISO 8608 random roads: a road class's displacement PSD and profiles drawn from it.
//!
//! ISO 8608 classifies roads by the displacement power spectral density
//! `Gd(n) = Gd(n0)·(n/n0)^(−w)` \[m³\] over the spatial frequency `n` \[cycles/m\], with
//! `n0 = 0.1 cycles/m` and waviness `w = 2`; class A has the geometric mean
//! `Gd(n0) = 16·10⁻⁶ m³`, and each class after it four times that of the one before
//! (B 64, C 256, D 1024, E 4096, F 16384, G 65536, H 262144 ·10⁻⁶ m³).
//!
//! A profile is generated as a sum of harmonics at the spatial frequencies
//! `n_k = k·Δn`, `Δn = 1/(N·Δx)`, each carrying the power of the PSD over its bin
//! `[n_k − Δn/2, n_k + Δn/2]` clipped to the band `[n_min, n_max]`:
//! `A_k²/2 = ∫ Gd dn` over the bin (so the one-sided PSD of the sum is `Gd` at every
//! `n_k`, to `O(Δn²/n²)`), with phases uniform on `[0, 2π)` from a ChaCha8 stream seeded
//! by `seed`. The sum on the grid `x_j = start + j·Δx` is one inverse FFT (rustfft's
//! scalar planner, the same algorithm on every CPU) of the spectrum `A_k·e^{iφ_k}`. Over
//! its N samples (one period) its mean-square height is `Σ A_k²/2`, the PSD's integral
//! over the band exactly (Parseval), up to round-off.

use jounce_mbd::road::Sampled;
use jounce_mbd::ParamError;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rustfft::num_complex::Complex64;

/// The most samples a generated road may have: 1e7 is 500 km at 5 cm (a 45-s run at
/// 120 km/h covers 1.5 km), some 0.6 GB while it is made ([`BYTES_PER_SAMPLE`]). At the
/// old 1e8 a road took 5 GB before any guard of the run could see it.
pub const MAX_SAMPLES: f64 = 1e7;
/// Memory a generated sample takes at its peak \[bytes\]: its complex spectrum line
/// (16), the transform's scratch (16), the height (8) and the spline's coefficients (24).
pub const BYTES_PER_SAMPLE: f64 = 64.0;

/// `n0` of ISO 8608 \[cycles/m\].
pub const N0: f64 = 0.1;

/// An ISO 8608 road class, A (best) to H.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoadClass {
    /// Gd(n0) = 16·10⁻⁶ m³.
    A,
    /// 64·10⁻⁶ m³.
    B,
    /// 256·10⁻⁶ m³.
    C,
    /// 1024·10⁻⁶ m³.
    D,
    /// 4096·10⁻⁶ m³.
    E,
    /// 16384·10⁻⁶ m³.
    F,
    /// 65536·10⁻⁶ m³.
    G,
    /// 262144·10⁻⁶ m³.
    H,
}

impl RoadClass {
    /// Every class, A to H.
    pub const ALL: [RoadClass; 8] = [
        RoadClass::A,
        RoadClass::B,
        RoadClass::C,
        RoadClass::D,
        RoadClass::E,
        RoadClass::F,
        RoadClass::G,
        RoadClass::H,
    ];

    /// The class of a letter `A`–`H`.
    pub fn from_letter(s: &str) -> Option<RoadClass> {
        RoadClass::ALL.into_iter().find(|c| c.letter() == s)
    }

    /// Its letter.
    pub fn letter(self) -> &'static str {
        ["A", "B", "C", "D", "E", "F", "G", "H"][self as usize]
    }

    /// The class's geometric-mean `Gd(n0)` \[m³\]: `16·10⁻⁶·4^k` for the k-th class.
    pub fn gd_n0(self) -> f64 {
        16e-6 * 4f64.powi(self as i32)
    }
}

/// An ISO 8608 road to generate.
#[derive(Clone, Debug, PartialEq)]
pub struct Iso8608 {
    /// `Gd(n0)` \[m³\] (a class's [`RoadClass::gd_n0`], or any value).
    pub gd_n0: f64,
    /// Waviness `w` \[-\] (2 in the standard).
    pub waviness: f64,
    /// The band's lowest spatial frequency \[cycles/m\].
    pub n_min: f64,
    /// The band's highest spatial frequency \[cycles/m\] (at most the grid's Nyquist
    /// frequency `1/(2·spacing)`).
    pub n_max: f64,
    /// Length of the profile \[m\].
    pub length: f64,
    /// Station spacing of the grid \[m\].
    pub spacing: f64,
    /// Station of the first sample \[m\].
    pub start: f64,
    /// Seed of the phases (and of the amplitudes, when they are random).
    pub seed: u64,
    /// How each harmonic's amplitude is drawn.
    pub amplitudes: Amplitudes,
}

/// How a generated road's harmonic amplitudes are drawn (its phases are always uniform
/// at random).
///
/// The road is one period of a periodic signal: its `N = ⌈length/spacing⌉ + 1` samples
/// repeat with period `N·spacing` (the length plus one spacing). A run stays within the
/// road (a run past its end is refused), so a window covers at most one period.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Amplitudes {
    /// Each harmonic at exactly the PSD's amplitude `A_k = √(2·∫Gd dn)` over its bin:
    /// the road's mean square over a whole period is the band's variance whatever the
    /// seed, and seed-to-seed scatter comes from the phases alone — so a window covering
    /// the whole road has a deterministic mean square, and the scatter of a metric over
    /// seeds depends on how much of the road a window covers.
    #[default]
    Deterministic,
    /// Each harmonic complex Gaussian (a Rayleigh amplitude `A_k·√(−ln u)` with a
    /// uniform phase): the road a real random surface is, each bin's power an
    /// exponential variable of mean `A_k²` (χ² with two degrees of freedom), so the
    /// mean square itself varies from seed to seed.
    Random,
}

/// The lowest spatial frequency of ISO 8608's band for vehicle response \[cycles/m\]
/// (a 90 m wavelength).
pub const N_MIN: f64 = 0.011;
/// The highest spatial frequency of that band \[cycles/m\] (a 0.35 m wavelength).
pub const N_MAX: f64 = 2.83;

impl Iso8608 {
    /// A class's road with the standard's waviness, the band [`N_MIN`]–[`N_MAX`] cycles/m
    /// (wavelengths 0.35–90 m, ISO 8608's range for vehicle response), 5 cm spacing.
    pub fn class(class: RoadClass, length: f64, seed: u64) -> Iso8608 {
        Iso8608 {
            gd_n0: class.gd_n0(),
            waviness: 2.0,
            n_min: N_MIN,
            n_max: N_MAX,
            length,
            spacing: 0.05,
            start: 0.0,
            seed,
            amplitudes: Amplitudes::Deterministic,
        }
    }

    /// `Gd(n)` \[m³\] at spatial frequency `n` \[cycles/m\] (inside the band; 0 outside).
    pub fn psd(&self, n: f64) -> f64 {
        if n < self.n_min || n > self.n_max {
            0.0
        } else {
            self.gd_n0 * (n / N0).powf(-self.waviness)
        }
    }

    /// The PSD's integral over the band \[m²\]: the road's mean-square height.
    pub fn variance(&self) -> f64 {
        self.band_power(self.n_min, self.n_max)
    }

    /// `∫ Gd dn` over `[a, b]` clipped to the band \[m²\].
    pub fn band_power(&self, a: f64, b: f64) -> f64 {
        let (a, b, w) = (a.max(self.n_min), b.min(self.n_max), self.waviness);
        if b <= a {
            return 0.0;
        }
        let c = self.gd_n0 * N0.powf(w);
        if (w - 1.0).abs() < 1e-12 {
            c * (b / a).ln()
        } else {
            c * (b.powf(1.0 - w) - a.powf(1.0 - w)) / (1.0 - w)
        }
    }

    /// Checks every parameter; at most [`MAX_SAMPLES`] samples.
    pub fn validate(&self) -> Result<(), ParamError> {
        jounce_mbd::error::positive("gd_n0", self.gd_n0, "m^3")?;
        jounce_mbd::error::finite("waviness", self.waviness)?;
        jounce_mbd::error::positive("spacing", self.spacing, "m")?;
        jounce_mbd::error::positive("length", self.length, "m")?;
        jounce_mbd::error::finite("start", self.start)?;
        jounce_mbd::error::positive("n_min", self.n_min, "cycles/m")?;
        jounce_mbd::error::positive("n_max", self.n_max, "cycles/m")?;
        if self.n_max <= self.n_min {
            return Err(ParamError::new("n_max", self.n_max, format!("must exceed n_min = {}", self.n_min)));
        }
        let nyquist = 0.5 / self.spacing;
        if self.n_max > nyquist {
            return Err(ParamError::new(
                "n_max",
                self.n_max,
                format!("must not exceed the grid's Nyquist frequency 1/(2·spacing) = {nyquist} cycles/m"),
            ));
        }
        let samples = self.length / self.spacing;
        if samples > MAX_SAMPLES {
            return Err(ParamError::new(
                "length",
                self.length,
                format!(
                    "{samples:.3e} samples at spacing {} m: more than {MAX_SAMPLES:e} (~{:.1} GB to generate and \
                     hold); a shorter road, or a coarser spacing",
                    self.spacing,
                    MAX_SAMPLES * BYTES_PER_SAMPLE / 1e9
                ),
            ));
        }
        if 1.0 / self.length > self.n_min {
            return Err(ParamError::new(
                "length",
                self.length,
                format!("must be at least 1/n_min = {} m, so that the band's longest wave fits", 1.0 / self.n_min),
            ));
        }
        Ok(())
    }

    /// The heights \[m\] on the grid `x_j = start + j·spacing`, `j = 0..N`, `N =
    /// ⌈length/spacing⌉ + 1`; the amplitude of each harmonic `k·Δn` is [`Iso8608::amplitude`].
    pub fn heights(&self) -> Result<Vec<f64>, ParamError> {
        let mut spectrum = self.spectrum()?;
        Ok(inverse_fft(&mut spectrum))
    }

    /// The spectrum `A_k·e^{iφ_k}`, `k = 0..N` (zero at 0 and from Nyquist on).
    fn spectrum(&self) -> Result<Vec<Complex64>, ParamError> {
        self.validate()?;
        let (n, _) = self.grid();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(self.seed);
        // The random amplitudes from a stream of their own, so that the phases are the
        // deterministic road's of the same seed.
        let mut amplitudes = rand_chacha::ChaCha8Rng::seed_from_u64(self.seed);
        amplitudes.set_stream(1);
        let mut spectrum = vec![Complex64::new(0.0, 0.0); n];
        for (k, c) in spectrum.iter_mut().enumerate().take(n.div_ceil(2)).skip(1) {
            // A phase for every harmonic below Nyquist, used or not, so that a band
            // changed at one end leaves the others' phases as they were.
            let phase = 2.0 * std::f64::consts::PI * unit(&mut rng);
            let scale = match self.amplitudes {
                Amplitudes::Deterministic => 1.0,
                // Box–Muller's radius over √2: |c|² = A_k²·(−ln u), exponential of mean
                // A_k² (u in (0, 1]).
                Amplitudes::Random => (-(1.0 - unit(&mut amplitudes)).ln()).sqrt(),
            };
            *c = Complex64::from_polar(scale * self.amplitude(k), phase);
        }
        Ok(spectrum)
    }

    /// The samples of the generated grid, and the spacing of its harmonics `Δn`
    /// \[cycles/m\].
    pub fn grid(&self) -> (usize, f64) {
        let n = (self.length / self.spacing).ceil() as usize + 1;
        (n, 1.0 / (n as f64 * self.spacing))
    }

    /// The amplitude \[m\] of harmonic `k` (spatial frequency `k·Δn`).
    pub fn amplitude(&self, k: usize) -> f64 {
        let dn = self.grid().1;
        let nk = k as f64 * dn;
        (2.0 * self.band_power(nk - 0.5 * dn, nk + 0.5 * dn)).sqrt()
    }

    /// The stations \[m\] of [`Iso8608::heights`].
    pub fn stations(&self, samples: usize) -> Vec<f64> {
        (0..samples).map(|j| self.start + j as f64 * self.spacing).collect()
    }

    /// The generated road as a sampled profile.
    pub fn profile(&self) -> Result<Sampled, ParamError> {
        let z = self.heights()?;
        Sampled::new(self.stations(z.len()), z)
    }
}

/// The coherence between two parallel tracks `track_width` \[m\] apart on an isotropic
/// road surface whose longitudinal PSD has waviness 2, at spatial frequency `n`
/// \[cycles/m\]: `γ(n) = u·K₁(u)`, `u = 2π·n·track_width`.
///
/// An isotropic surface has a two-dimensional spectrum that depends on the wavenumber's
/// magnitude only, `S(κ) ∝ κ^{−(w+1)}` for a longitudinal PSD `∝ n^{−w}`; integrated
/// across, it gives the cross-spectrum of two tracks, and for `w = 2`
/// `∫ cos(2πmB)/(n² + m²)^{3/2} dm / ∫ dm/(n² + m²)^{3/2} = u·K₁(u)` (Dodds and Robson,
/// "The description of road surface roughness", J. Sound Vib. 31(2), 1973). It is 1 for
/// waves long against the track width and falls to 0.5 at `u ≈ 1.6` (n ≈ 0.17 cycles/m
/// for a 1.5 m track). Measured roads are somewhat less coherent at long waves than
/// isotropic ones (Kropáč and Múčka fit Ammon and Bormann's model better); the
/// isotropic model is the one that follows from the PSD alone.
pub fn isotropic_coherence(n: f64, track_width: f64) -> f64 {
    let u = 2.0 * std::f64::consts::PI * n * track_width;
    if u <= 0.0 {
        1.0
    } else {
        u * bessel_k1(u)
    }
}

/// The modified Bessel function `K₁(x)`, `x > 0` (Abramowitz and Stegun 9.8.3, 9.8.7 and
/// 9.8.8: polynomial approximations with relative error below 1e-7).
fn bessel_k1(x: f64) -> f64 {
    if x <= 2.0 {
        let t = x / 3.75;
        let t2 = t * t;
        let i1 = x
            * (0.5
                + t2 * (0.87890594
                    + t2 * (0.51498869 + t2 * (0.15084934 + t2 * (0.02658733 + t2 * (0.00301532 + t2 * 0.00032411))))));
        let y = x * x / 4.0;
        let poly = 1.0
            + y * (0.15443144
                + y * (-0.67278579 + y * (-0.18156897 + y * (-0.01919402 + y * (-0.00110404 + y * (-0.00004686))))));
        ((x / 2.0).ln() * i1) + poly / x
    } else {
        let y = 2.0 / x;
        let poly = 1.25331414
            + y * (0.23498619
                + y * (-0.03655620 + y * (0.01504268 + y * (-0.00780353 + y * (0.00325614 + y * (-0.00068245))))));
        (-x).exp() / x.sqrt() * poly
    }
}

impl Iso8608 {
    /// The left track (this road, [`Iso8608::heights`]) and a right track `track_width`
    /// \[m\] beside it on the same isotropic surface: each harmonic of the right track is
    /// `γ·Z_left + √(1 − γ²)·Z_other`, `Z_other` of the same amplitude with an independent
    /// phase (a second ChaCha8 stream of the same seed), `γ` the
    /// [`isotropic_coherence`] at its frequency. Both tracks have the class's PSD; their
    /// coherence is `γ(n)`. Only for waviness 2 (what the coherence model is derived for).
    pub fn parallel_tracks(&self, track_width: f64) -> Result<(Vec<f64>, Vec<f64>), ParamError> {
        self.validate()?;
        jounce_mbd::error::positive("track_width", track_width, "m")?;
        if self.waviness != 2.0 {
            return Err(ParamError::new(
                "waviness",
                self.waviness,
                "parallel tracks of an isotropic surface are modelled for waviness 2 only",
            ));
        }
        let (n, dn) = self.grid();
        let mut left = self.spectrum()?;
        let mut other_rng = rand_chacha::ChaCha8Rng::seed_from_u64(self.seed);
        other_rng.set_stream(1);
        let mut right = vec![Complex64::new(0.0, 0.0); n];
        for k in 1..n.div_ceil(2) {
            let g = isotropic_coherence(k as f64 * dn, track_width);
            let zo = Complex64::from_polar(self.amplitude(k), 2.0 * std::f64::consts::PI * unit(&mut other_rng));
            right[k] = left[k] * g + zo * (1.0 - g * g).max(0.0).sqrt();
        }
        Ok((inverse_fft(&mut left), inverse_fft(&mut right)))
    }
}

/// A uniform number on [0, 1) from the stream's next 53 bits.
fn unit(rng: &mut rand_chacha::ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The real part of the unnormalised inverse FFT (rustfft's scalar planner: the same
/// algorithm on every CPU).
fn inverse_fft(spectrum: &mut [Complex64]) -> Vec<f64> {
    rustfft::FftPlannerScalar::new().plan_fft_inverse(spectrum.len()).process(spectrum);
    spectrum.iter().map(|c| c.re).collect()
}
