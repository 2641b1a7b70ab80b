//! Seats as parts of the car: a seat mass on its cushion (or seat suspension), and
//! optionally an occupant on the seat, so that comfort is judged where the person sits
//! rather than at a point of the floor.
//!
//! A seat is two elements and one body added to the car by the same builder as every
//! other part: a point mass `seat.NAME` joined to the body's point `(x, y)` by a linear
//! spring `cushion.NAME` and a linear damper `cushion_damper.NAME`. An occupant is a
//! further point mass `occupant.NAME` on the seat mass, joined by `occupant_spring.NAME`
//! and `occupant_damper.NAME`: the one-degree-of-freedom apparent-mass model of the
//! seated body, whose resonance Fairley and Griffin (1989, *The apparent mass of the
//! seated human body: vertical vibration*, J. Biomech. 22(2) 81–94) put at 5 Hz with a
//! damping ratio of 0.475 (the defaults here). Its non-vibrating part — the legs and
//! pelvis that move with the seat surface, the model's `m0` — belongs in the seat's
//! `mass`.
//!
//! The masses are carried by the car (a seated occupant is part of its load: leave the
//! driver out of `payload` when they sit on a modelled seat). The quarter car carries a
//! seat on its one point and the bicycle on its centreline: those models see a seat's
//! `x` (bicycle) and neither coordinate (quarter car), as they see no roll.

use jounce_mbd::error::{non_negative, positive};
use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

/// Fairley and Griffin's (1989) seated-body resonance \[Hz\].
pub const OCCUPANT_FREQUENCY_HZ: f64 = 5.0;
/// Fairley and Griffin's (1989) seated-body damping ratio \[-\].
pub const OCCUPANT_DAMPING_RATIO: f64 = 0.475;
/// Largest static compression of a seat cushion or suspension \[m\]: more is a stiffness
/// in the wrong unit.
pub const MAX_CUSHION_COMPRESSION: f64 = 0.3;

/// A seat on its cushion (`[[seat]]`).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SeatSpec {
    /// Its name (comfort outputs are named by it: `wk_rms.NAME`).
    pub name: String,
    /// Forward of the empty body's CG (the datum) \[m\].
    pub x: f64,
    /// Left of the empty body's CG \[m\].
    #[serde(default)]
    pub y: f64,
    /// The mass moving with the seat surface \[kg\]: the seat pan above the cushion and
    /// the occupant's part that moves with it.
    pub mass: f64,
    /// Cushion (or seat suspension) stiffness \[N/m\].
    pub stiffness: f64,
    /// Cushion damping \[N·s/m\].
    pub damping: f64,
    /// The seated body on it, if modelled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub occupant: Option<OccupantSpec>,
}

/// A one-degree-of-freedom seated body: a vibrating mass on a spring and damper set by
/// its resonance and damping ratio on a rigid seat.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OccupantSpec {
    /// The vibrating mass \[kg\] (the upper body).
    pub mass: f64,
    /// Its natural frequency on a rigid seat \[Hz\] (default 5, Fairley and Griffin 1989).
    #[serde(default = "default_frequency")]
    pub frequency: f64,
    /// Its damping ratio \[-\] (default 0.475, Fairley and Griffin 1989).
    #[serde(default = "default_damping_ratio")]
    pub damping_ratio: f64,
}

fn default_frequency() -> f64 {
    OCCUPANT_FREQUENCY_HZ
}

fn default_damping_ratio() -> f64 {
    OCCUPANT_DAMPING_RATIO
}

impl OccupantSpec {
    /// Its spring \[N/m\] and damper \[N·s/m\]: `k = m·ω²`, `c = 2ζ·m·ω`.
    pub fn stiffness_damping(&self) -> (f64, f64) {
        let w = 2.0 * std::f64::consts::PI * self.frequency;
        (self.mass * w * w, 2.0 * self.damping_ratio * self.mass * w)
    }
}

impl SeatSpec {
    /// The seat's and the occupant's mass \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.mass + self.occupant.map_or(0.0, |o| o.mass)
    }

    /// Checks its values (`key` is `seat[i]`); the position is checked on the body by
    /// the caller.
    pub(crate) fn validate(&self, key: &str, gravity: f64) -> Result<(), ConfigError> {
        let chk = |r: Result<f64, jounce_mbd::ParamError>| -> Result<f64, ConfigError> {
            r.map_err(|e| ConfigError::at(key, e))
        };
        if self.name.is_empty() || self.name.contains(['.', ',', '=']) || self.name == "cg" {
            return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                format!("{key}.name"),
                self.name.clone(),
                "a seat needs a name without `.`, `,` or `=`, other than `cg`",
            )));
        }
        chk(positive("mass", self.mass, "kg"))?;
        chk(positive("stiffness", self.stiffness, "N/m"))?;
        chk(non_negative("damping", self.damping, jounce_mbd::DamperShape::Linear.unit()))?;
        if let Some(o) = &self.occupant {
            let key = format!("{key}.occupant");
            let chk = |r: Result<f64, jounce_mbd::ParamError>| -> Result<f64, ConfigError> {
                r.map_err(|e| ConfigError::at(&key, e))
            };
            chk(positive("mass", o.mass, "kg"))?;
            chk(positive("frequency", o.frequency, "Hz"))?;
            chk(non_negative("damping_ratio", o.damping_ratio, "-"))?;
        }
        let sag = self.total_mass() * gravity / self.stiffness;
        if sag > MAX_CUSHION_COMPRESSION {
            return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                format!("{key}.stiffness"),
                self.stiffness.to_string(),
                format!(
                    "the cushion would sag {sag:.3} m under the {:.1} kg it carries, more than any seat travels \
                     ({MAX_CUSHION_COMPRESSION} m): is it in N/m?",
                    self.total_mass()
                ),
            )));
        }
        Ok(())
    }
}
