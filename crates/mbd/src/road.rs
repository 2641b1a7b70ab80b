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

use crate::error::{finite, non_negative, positive, ParamError};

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
                    let (s, c) = (k * (x - start)).sin_cos();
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
        let (s, c) = (k * (x - start)).sin_cos();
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

    fn profiles() -> Vec<Profile> {
        vec![
            Profile::Sine { amplitude: 0.03, wavelength: 50.0 / 9.0, start: 0.0 },
            Profile::Bump { height: 0.05, length: 2.0, start: 3.0 },
            Profile::SmoothStep { height: -0.04, length: 1.5, start: -1.0 },
        ]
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
}
