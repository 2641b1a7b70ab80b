//! Road profiles: height `z0(x)` \[m\] along the station `x` \[m\].
//!
//! Each profile is piecewise smooth and reports its breakpoints — the stations
//! where it is not smooth — so that solvers can step onto them. Every piece is an
//! analytic function defined everywhere, and evaluation takes a *branch station*
//! that selects the piece: a solver integrating the interval between two
//! breakpoints evaluates every stage on that interval's piece, even at its ends.
//! Without that, an RK4 stage that lands exactly on a kink would mix the two
//! pieces and lose an order of accuracy.

use std::f64::consts::PI;
use std::sync::Arc;

use crate::error::{finite, non_negative, positive, ParamError};
use crate::trig::sin_cos;

/// A road profile.
#[derive(Clone, Debug, PartialEq)]
pub enum Profile {
    /// `z0 = 0` everywhere.
    Flat,
    /// `z0 = amplitude · sin(2π·(x − start)/wavelength)` for `x ≥ start`, flat before.
    Sine {
        /// Amplitude \[m\].
        amplitude: f64,
        /// Wavelength \[m\].
        wavelength: f64,
        /// Station where the sine begins \[m\].
        start: f64,
    },
    /// A raised-cosine bump `z0 = height/2 · (1 − cos(2π·s/length))` for
    /// `0 ≤ s = x − start ≤ length`, flat elsewhere.
    Bump {
        /// Height \[m\] (negative for a pothole).
        height: f64,
        /// Length \[m\].
        length: f64,
        /// Station where the bump begins \[m\].
        start: f64,
    },
    /// A smoothed step `z0 = height · (3σ² − 2σ³)`, `σ = (x − start)/length`, over
    /// `0 ≤ σ ≤ 1`; 0 before and `height` after.
    SmoothStep {
        /// Height \[m\].
        height: f64,
        /// Length of the ramp \[m\].
        length: f64,
        /// Station where the ramp begins \[m\].
        start: f64,
    },
    /// Heights on a station grid (a measured or generated road), see [`Sampled`].
    Sampled(Sampled),
}

/// A road given by its heights at stations, interpolated by a cubic spline that is C²
/// (continuous curvature) through every sample and has zero slope at both ends, where
/// it joins the flat road at its first and last height.
///
/// Why C² and not a monotone cubic: a tire's force reads the road's height and, through
/// its damping, the road's slope, so a road whose slope has a kink at every sample would
/// put a breakpoint at every sample — thousands per run — for the solvers to step on;
/// the C² spline has none inside the profile (its two ends are the only breakpoints).
/// The price is the spline's overshoot between samples of a step-like measurement
/// (a curb), where a monotone cubic would not overshoot; resample such a profile finely.
#[derive(Clone, Debug, PartialEq)]
pub struct Sampled {
    // Shared, not copied, by clones: a study's every design holds its road, built once
    // per thread (the roads crate's cache), and a copy of a 1-km road at 5 cm was
    // 2 MB of memory traffic a design.
    stations: Arc<[f64]>,
    heights: Arc<[f64]>,
    /// The spline's second derivatives at the stations \[1/m\].
    curvature: Arc<[f64]>,
    /// Piece `i`'s constants, side by side ([`Piece`]): what an evaluation reads besides
    /// the search, computed once by the same operations it made at every call.
    pieces: Arc<[Piece]>,
    /// `(first station, 1 / spacing)` when the stations are evenly spaced (to 1e-9 of the
    /// spacing, as generated and resampled roads are): the piece holding `x` is then
    /// guessed in O(1) and confirmed by the same comparisons a search makes
    /// ([`Sampled::piece`]); `None`: a binary search.
    uniform: Option<(f64, f64)>,
}

impl Sampled {
    /// A profile through `heights` \[m\] at `stations` \[m\] (strictly increasing, at least
    /// two, all finite).
    pub fn new(stations: Vec<f64>, heights: Vec<f64>) -> Result<Self, ParamError> {
        if stations.len() != heights.len() {
            return Err(ParamError::new(
                "heights",
                heights.len(),
                format!("must be as many as the stations ({})", stations.len()),
            ));
        }
        if stations.len() < 2 {
            return Err(ParamError::new("stations", stations.len(), "a sampled road needs at least two stations"));
        }
        for (i, (&x, &z)) in stations.iter().zip(&heights).enumerate() {
            finite(&format!("stations[{i}]"), x)?;
            finite(&format!("heights[{i}]"), z)?;
            if i > 0 && x <= stations[i - 1] {
                return Err(ParamError::new(
                    format!("stations[{i}]"),
                    x,
                    format!("must be greater than the station before it ({})", stations[i - 1]),
                ));
            }
        }
        let curvature = clamped_spline(&stations, &heights);
        let n = stations.len();
        let dx = (stations[n - 1] - stations[0]) / (n - 1) as f64;
        let even = stations.windows(2).all(|w| ((w[1] - w[0]) / dx - 1.0).abs() < 1e-9);
        let uniform = even.then(|| (stations[0], 1.0 / dx));
        let pieces = (0..n - 1)
            .map(|i| {
                let h = stations[i + 1] - stations[i];
                Piece {
                    x: [stations[i], stations[i + 1]],
                    y: [heights[i], heights[i + 1]],
                    m: [curvature[i], curvature[i + 1]],
                    h,
                    h2_6: h * h / 6.0,
                    h_6: h / 6.0,
                    chord: (heights[i + 1] - heights[i]) / h,
                }
            })
            .collect();
        Ok(Sampled { stations: stations.into(), heights: heights.into(), curvature: curvature.into(), pieces, uniform })
    }

    /// The piece `i` (between stations `i` and `i + 1`) that holds `x`: the largest
    /// `i ≤ n − 2` with `stations[i] ≤ x`, or 0 — the binary search's answer
    /// (`partition_point(|s| s ≤ x)`, clamped). On evenly spaced stations the guess from
    /// the spacing is off by at most one piece (round-off), and stepping to where the same
    /// two comparisons hold gives the same `i`, so every result is bitwise the search's.
    #[inline]
    fn piece(&self, x: f64) -> usize {
        let xs = &self.stations;
        let last = xs.len() - 1;
        match self.uniform {
            Some((x0, inv)) => {
                // A NaN or far-off x saturates to 0, below 0 or beyond the end, then
                // clamps. The cast truncates, which is the floor's integer for every value
                // it does not saturate (a negative one clamps to 0 either way), without the
                // libm `floor` call the baseline x86-64 target makes; to `i64`, which x86-64
                // converts in one instruction (to `usize` it takes a second conversion
                // for the upper half of the range), then clamped: the same guess.
                let mut i = (((x - x0) * inv) as i64).clamp(0, (last - 1) as i64) as usize;
                while i + 1 < last && xs[i + 1] <= x {
                    i += 1;
                }
                while i > 0 && xs[i] > x {
                    i -= 1;
                }
                i
            }
            None => xs.partition_point(|&s| s <= x).clamp(1, last) - 1,
        }
    }

    /// The stations \[m\].
    pub fn stations(&self) -> &[f64] {
        &self.stations
    }

    /// The heights \[m\].
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }

    /// Height and slope at station `x`, on the piece that contains `branch`: flat before
    /// the first station and after the last, the spline between.
    #[inline]
    fn eval(&self, x: f64, branch: f64) -> (f64, f64) {
        let (xs, ys) = (&self.stations, &self.heights);
        let last = xs.len() - 1;
        if branch < xs[0] {
            return (ys[0], 0.0);
        }
        if branch >= xs[last] {
            return (ys[last], 0.0);
        }
        let Piece { x: [x0, x1], y: [y0, y1], m: [m0, m1], h, h2_6, h_6, chord } = self.pieces[self.piece(x)];
        let (a, b) = ((x1 - x) / h, (x - x0) / h);
        let z = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h2_6;
        let slope = chord + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * h_6;
        (z, slope)
    }
}

/// One piece of a sampled road's spline, between stations `i` and `i + 1`: its ends and
/// the constants of its evaluation — the spacing `h`, `h²/6`, `h/6` and the chord's slope
/// `(y₁ − y₀)/h` — so an evaluation makes two divisions, not five, and one bounds check.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Piece {
    /// The stations at its ends \[m\].
    x: [f64; 2],
    /// The heights there \[m\].
    y: [f64; 2],
    /// The spline's second derivatives there \[1/m\].
    m: [f64; 2],
    /// `x₁ − x₀` \[m\].
    h: f64,
    /// `h·h/6` \[m²\].
    h2_6: f64,
    /// `h/6` \[m\].
    h_6: f64,
    /// `(y₁ − y₀)/h` \[-\].
    chord: f64,
}

/// Second derivatives of the cubic spline through `(x, y)` with zero end slopes: the
/// tridiagonal system of the spline's continuity of slope, by the Thomas algorithm
/// (diagonally dominant, so stable without pivoting).
fn clamped_spline(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let (mut lower, mut diag, mut upper, mut rhs) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        let hl = if i > 0 { x[i] - x[i - 1] } else { 0.0 };
        let hr = if i + 1 < n { x[i + 1] - x[i] } else { 0.0 };
        let sl = if i > 0 { (y[i] - y[i - 1]) / hl } else { 0.0 };
        let sr = if i + 1 < n { (y[i + 1] - y[i]) / hr } else { 0.0 };
        lower[i] = hl;
        diag[i] = 2.0 * (hl + hr);
        upper[i] = hr;
        rhs[i] = 6.0 * (sr - sl);
    }
    for i in 1..n {
        let w = lower[i] / diag[i - 1];
        diag[i] -= w * upper[i - 1];
        rhs[i] -= w * rhs[i - 1];
    }
    let mut m = vec![0.0; n];
    m[n - 1] = rhs[n - 1] / diag[n - 1];
    for i in (0..n - 1).rev() {
        m[i] = (rhs[i] - upper[i] * m[i + 1]) / diag[i];
    }
    m
}

impl Profile {
    /// A sine given by its frequency \[Hz\] at speed `speed` [m/s]: wavelength = speed / frequency.
    pub fn sine_at_speed(amplitude: f64, frequency: f64, speed: f64, start: f64) -> Result<Self, ParamError> {
        positive("frequency", frequency, "Hz")?;
        positive("speed", speed, "m/s")?;
        let p = Profile::Sine { amplitude, wavelength: speed / frequency, start };
        p.validate()?;
        Ok(p)
    }

    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        match *self {
            Profile::Flat => Ok(()),
            Profile::Sine { amplitude, wavelength, start } => {
                finite("amplitude", amplitude)?;
                positive("wavelength", wavelength, "m")?;
                finite("start", start)?;
                Ok(())
            }
            Profile::Bump { height, length, start } | Profile::SmoothStep { height, length, start } => {
                finite("height", height)?;
                positive("length", length, "m")?;
                finite("start", start)?;
                Ok(())
            }
            // Checked when it was made.
            Profile::Sampled(_) => Ok(()),
        }
    }

    /// The stations \[m\] between which the profile is given by data, for a sampled
    /// road (outside them it is flat): what a run must stay within.
    pub fn extent(&self) -> Option<(f64, f64)> {
        match self {
            Profile::Sampled(s) => Some((s.stations[0], s.stations[s.stations.len() - 1])),
            _ => None,
        }
    }

    /// What kind of profile it is, in a config's words (`sine`, `bump`, ...).
    pub fn kind(&self) -> &'static str {
        match self {
            Profile::Flat => "flat",
            Profile::Sine { .. } => "sine",
            Profile::Bump { .. } => "bump",
            Profile::SmoothStep { .. } => "smooth_step",
            Profile::Sampled(_) => "sampled",
        }
    }

    /// The stations \[m\] outside which the profile is level (`None` for a flat road):
    /// where a run must go for the road to move the car.
    pub fn uneven(&self) -> Option<(f64, f64)> {
        match *self {
            Profile::Flat => None,
            Profile::Sine { start, .. } => Some((start, f64::INFINITY)),
            Profile::Bump { length, start, .. } | Profile::SmoothStep { length, start, .. } => {
                Some((start, start + length))
            }
            Profile::Sampled(_) => self.extent(),
        }
    }

    /// Stations where the profile is not smooth \[m\], ascending.
    pub fn breakpoints(&self) -> Vec<f64> {
        match *self {
            Profile::Flat => vec![],
            Profile::Sine { start, .. } => vec![start],
            Profile::Bump { length, start, .. } | Profile::SmoothStep { length, start, .. } => {
                vec![start, start + length]
            }
            Profile::Sampled(ref s) => vec![s.stations[0], s.stations[s.stations.len() - 1]],
        }
    }

    /// Height \[m\] and slope dz0/dx [-] at station `x`, on the piece that contains
    /// `branch` (pass `branch = x` outside a solver step; a station exactly on a
    /// breakpoint then takes the piece that starts there).
    #[inline]
    pub fn eval(&self, x: f64, branch: f64) -> (f64, f64) {
        match *self {
            Profile::Flat => (0.0, 0.0),
            Profile::Sine { amplitude, wavelength, start } => {
                let k = 2.0 * PI / wavelength;
                sine(amplitude, k, amplitude * k, start, x, branch)
            }
            Profile::Bump { height, length, start } => {
                if branch < start || branch >= start + length {
                    (0.0, 0.0)
                } else {
                    let k = 2.0 * PI / length;
                    let (s, c) = sin_cos(k * (x - start));
                    (0.5 * height * (1.0 - c), 0.5 * height * k * s)
                }
            }
            Profile::SmoothStep { height, length, start } => {
                if branch < start {
                    (0.0, 0.0)
                } else if branch >= start + length {
                    (height, 0.0)
                } else {
                    let s = (x - start) / length;
                    (height * s * s * (3.0 - 2.0 * s), height * 6.0 * s * (1.0 - s) / length)
                }
            }
            Profile::Sampled(ref s) => s.eval(x, branch),
        }
    }
}

/// `amplitude·sin(k·(x − start))` and its slope `ak·cos(…)` (`ak = amplitude·k`), flat
/// before `start`: the one sine of [`Profile::eval`] and [`Track::eval`].
#[inline(always)]
fn sine(amplitude: f64, k: f64, ak: f64, start: f64, x: f64, branch: f64) -> (f64, f64) {
    if branch < start {
        (0.0, 0.0)
    } else {
        let (s, c) = sin_cos(k * (x - start));
        (amplitude * s, ak * c)
    }
}

/// A profile as a model holds it, with the constants its evaluation needs computed
/// once (a sine's wavenumber `k = 2π/λ` and `amplitude·k`): the same values, bitwise,
/// as [`Profile::eval`] at every call.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    profile: Profile,
    /// `[k, amplitude·k]` of a sine; unused otherwise.
    constants: [f64; 2],
}

impl Track {
    /// Prepares `profile` (already validated).
    pub fn new(profile: Profile) -> Track {
        let constants = match profile {
            Profile::Sine { amplitude, wavelength, .. } => {
                let k = 2.0 * PI / wavelength;
                [k, amplitude * k]
            }
            _ => [0.0; 2],
        };
        Track { profile, constants }
    }

    /// The profile.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// A sine's `[k, amplitude·k]` as the evaluation uses them (for code generators).
    pub fn sine_constants(&self) -> [f64; 2] {
        self.constants
    }

    /// [`Profile::eval`], with the constants computed once.
    #[inline(always)]
    pub fn eval(&self, x: f64, branch: f64) -> (f64, f64) {
        match self.profile {
            Profile::Flat => (0.0, 0.0),
            Profile::Sine { amplitude, start, .. } => {
                let [k, ak] = self.constants;
                sine(amplitude, k, ak, start, x, branch)
            }
            // Directly, not through `Profile::eval`'s second match.
            Profile::Sampled(ref s) => s.eval(x, branch),
            _ => self.profile.eval(x, branch),
        }
    }
}

/// Checks a speed [m/s]: finite and not negative.
pub fn check_speed(speed: f64) -> Result<f64, ParamError> {
    non_negative("speed", speed, "m/s")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rough sampled road: uneven stations, heights of a few centimetres.
    fn sampled() -> Sampled {
        let xs: Vec<f64> = (0..40).map(|i| -1.5 + 0.2 * i as f64 + 0.03 * ((i * 7) % 5) as f64).collect();
        let zs: Vec<f64> = (0..40).map(|i| 0.02 * ((i * 37 % 11) as f64 / 11.0 - 0.5)).collect();
        Sampled::new(xs, zs).unwrap()
    }

    fn profiles() -> Vec<Profile> {
        vec![
            Profile::Sine { amplitude: 0.03, wavelength: 50.0 / 9.0, start: 0.0 },
            Profile::Bump { height: 0.05, length: 2.0, start: 3.0 },
            Profile::SmoothStep { height: -0.04, length: 1.5, start: -1.0 },
            Profile::Sampled(sampled()),
        ]
    }

    /// One-sided second difference quotients of `p`'s height at `x`, left and right
    /// (step 1e-5 m: O(h) truncation, ~1e-5 of the third derivative).
    fn curvatures(p: &Profile, x: f64) -> (f64, f64) {
        let d2 = |side: f64| {
            let h = 1e-5 * side;
            // On the piece of that side.
            let b = x + 0.5 * h;
            (p.eval(x + 2.0 * h, b).0 - 2.0 * p.eval(x + h, b).0 + p.eval(x, b).0) / (h * h)
        };
        (d2(-1.0), d2(1.0))
    }

    #[test]
    fn the_sampled_road_passes_through_its_samples_with_continuous_curvature() {
        let s = sampled();
        let p = Profile::Sampled(s.clone());
        // Through every sample (a = 1, b = 0 there: exact up to round-off).
        for (&x, &z) in s.stations().iter().zip(s.heights()) {
            assert!((p.eval(x, x).0 - z).abs() < 1e-15, "at {x}");
        }
        // C²: the curvature agrees on both sides of every inner station (to 1e-2 of
        // its size; curvatures here are ~1–10 1/m, the quotients' error ~1e-4 1/m).
        let xs = s.stations();
        for &x in &xs[1..xs.len() - 1] {
            let (l, r) = curvatures(&p, x);
            assert!((l - r).abs() < 1e-2 * (1.0 + l.abs()), "curvature jumps at {x}: {l} vs {r}");
        }
        // Negative control: the same test sees the curvature jump of a road that is only
        // C¹ at a point (the smoothed step's start: 0 before, 6·height/length² after).
        let step = Profile::SmoothStep { height: 0.04, length: 1.5, start: 0.0 };
        let (l, r) = curvatures(&step, 0.0);
        assert!((l - r).abs() > 0.1, "{l} vs {r}");
        // Flat and continuous before and after, with zero slope where it joins them.
        let (first, last) = (xs[0], xs[xs.len() - 1]);
        assert_eq!(p.eval(first - 1.0, first - 1.0), (s.heights()[0], 0.0));
        assert_eq!(p.eval(last + 1.0, last + 1.0), (s.heights()[39], 0.0));
        assert!(p.eval(first, first).1.abs() < 1e-12 && p.eval(last, last - 1e-9).1.abs() < 1e-12);
        assert_eq!(p.breakpoints(), vec![first, last]);
        assert_eq!(p.extent(), Some((first, last)));
    }

    #[test]
    fn bad_samples_are_refused_with_the_index() {
        let e = Sampled::new(vec![0.0, 1.0, 1.0], vec![0.0; 3]).unwrap_err();
        assert!(e.key == "stations[2]" && e.reason.contains("greater"), "{e}");
        let e = Sampled::new(vec![0.0, 1.0], vec![0.0, f64::NAN]).unwrap_err();
        assert_eq!(e.key, "heights[1]");
        assert!(Sampled::new(vec![0.0], vec![0.0]).is_err());
        assert!(Sampled::new(vec![0.0, 1.0], vec![0.0]).is_err());
    }

    #[test]
    fn pieces_are_continuous_at_breakpoints() {
        // Every profile is at least C0 (the sine) and the bump and step are C1.
        for p in profiles() {
            for b in p.breakpoints() {
                let (zl, _) = p.eval(b, b - 1e-9);
                let (zr, _) = p.eval(b, b + 1e-9);
                assert!((zl - zr).abs() < 1e-15, "{p:?} jumps at {b}");
            }
        }
    }

    #[test]
    fn slope_is_the_derivative_of_height() {
        // Central difference on one piece; step 1e-6 m → truncation ~1e-12·z''', tolerance 1e-7.
        for p in profiles() {
            for i in 0..200 {
                let x = -2.0 + i as f64 * 0.0537;
                let (_, s) = p.eval(x, x);
                let fd = (p.eval(x + 1e-6, x).0 - p.eval(x - 1e-6, x).0) / 2e-6;
                assert!((s - fd).abs() < 1e-7, "{p:?} at {x}");
            }
        }
    }

    #[test]
    fn reference_sine_has_three_hertz_at_sixty_kmh() {
        let v = 60.0 / 3.6;
        let p = Profile::sine_at_speed(0.03, 3.0, v, 0.0).unwrap();
        // A quarter period later (1/12 s) the wheel is at the crest.
        let x = v / 12.0;
        assert!((p.eval(x, x).0 - 0.03).abs() < 1e-15);
        assert_eq!(p.eval(-0.1, -0.1), (0.0, 0.0));
        // On the breakpoint: the right piece by default, the left piece when asked.
        assert!(p.eval(0.0, 0.0).1 > 0.0);
        assert_eq!(p.eval(0.0, -1e-3).1, 0.0);
    }

    /// The O(1) guess on evenly spaced stations finds the binary search's piece for every
    /// x: on the stations, halfway, a hair either side of each (where round-off of the
    /// guess matters), beyond both ends and NaN; the negative control is a profile whose one
    /// nudged station makes it uneven, which takes the search.
    #[test]
    fn the_even_spacing_guess_is_the_search() {
        let n = 2001;
        let xs: Vec<f64> = (0..n).map(|k| -3.7 + 0.05 * k as f64).collect();
        let zs: Vec<f64> = (0..n).map(|k| (k as f64 * 0.37).sin() * 1e-3).collect();
        let s = Sampled::new(xs.clone(), zs.clone()).unwrap();
        assert!(s.uniform.is_some());
        let search = |x: f64| xs.partition_point(|&v| v <= x).clamp(1, n - 1) - 1;
        let mut probes = vec![f64::NAN, -1e300, 1e300, xs[0] - 1.0, xs[n - 1] + 1.0];
        for &x in &xs {
            probes.extend([x, x + 0.025, x * (1.0 + f64::EPSILON), x * (1.0 - f64::EPSILON), x + 1e-300]);
        }
        for x in probes {
            assert_eq!(s.piece(x), search(x), "at {x}");
            assert_eq!(s.eval(x, x).0.to_bits(), {
                let mut t = s.clone();
                t.uniform = None;
                t.eval(x, x).0.to_bits()
            });
        }
        let mut uneven = xs;
        uneven[1000] += 0.01;
        assert!(Sampled::new(uneven, zs).unwrap().uniform.is_none());
    }

    /// The pieces' constants are the formula's own operations done once: the evaluation
    /// is bit for bit the spline written out from the stations, heights and curvatures
    /// (every station, between stations, beyond both ends, on an even and an uneven
    /// profile). Negative control: the same check sees `h·(h/6)` for `h·h/6`, a
    /// reordering that rounds differently.
    #[test]
    fn the_pieces_constants_are_the_formulas_own() {
        let formula = |s: &Sampled, x: f64, h2_6: fn(f64) -> f64| -> (f64, f64) {
            let (xs, ys, m) = (&s.stations, &s.heights, &s.curvature);
            let i = s.piece(x);
            let h = xs[i + 1] - xs[i];
            let (a, b) = ((xs[i + 1] - x) / h, (x - xs[i]) / h);
            let z = a * ys[i] + b * ys[i + 1] + ((a * a * a - a) * m[i] + (b * b * b - b) * m[i + 1]) * h2_6(h);
            let slope =
                (ys[i + 1] - ys[i]) / h + ((1.0 - 3.0 * a * a) * m[i] + (3.0 * b * b - 1.0) * m[i + 1]) * (h / 6.0);
            (z, slope)
        };
        let even = {
            let xs: Vec<f64> = (0..400).map(|k| 0.3 + 0.05 * k as f64).collect();
            let zs: Vec<f64> = (0..400).map(|k| (k as f64 * 0.61).sin() * 7e-3).collect();
            Sampled::new(xs, zs).unwrap()
        };
        let mut moved = 0;
        for s in [sampled(), even] {
            let xs = s.stations().to_vec();
            let inside = xs.windows(2).flat_map(|w| [w[0], w[0] + 0.37 * (w[1] - w[0]), w[0] + 0.9 * (w[1] - w[0])]);
            for x in inside.chain([xs[xs.len() - 1]]) {
                let (z, slope) = s.eval(x, x);
                let (zf, sf) = formula(&s, x, |h| h * h / 6.0);
                if x < xs[xs.len() - 1] {
                    assert_eq!((z.to_bits(), slope.to_bits()), (zf.to_bits(), sf.to_bits()), "at {x}");
                    moved += usize::from(formula(&s, x, |h| h * (h / 6.0)).0.to_bits() != z.to_bits());
                }
            }
            assert_eq!(s.eval(xs[0] - 1.0, xs[0] - 1.0), (s.heights()[0], 0.0));
            assert_eq!(s.eval(xs[xs.len() - 1] + 1.0, xs[xs.len() - 1] + 1.0), (s.heights()[xs.len() - 1], 0.0));
        }
        assert!(moved > 0, "the negative control must move some heights");
    }
}
