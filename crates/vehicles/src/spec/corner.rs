//! A corner: spring, tire, bump stops, strut top mount (`CornerSpec`), and the per-corner
//! overrides of the full car.

use super::*;

/// Per-corner values that replace the axle's (`front` or `rear`); what is left out
/// is the axle's. The anti-roll bar is per axle and stays in `front` / `rear`.
#[derive(Clone, Debug, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CornerOverrideSpec {
    /// Unsprung mass of this wheel \[kg\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unsprung_mass: Option<f64>,
    /// Suspension spring.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spring: Option<SpringSpec>,
    /// Suspension damper.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damper: Option<DamperSpec>,
    /// Tire.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tire: Option<TireSpec>,
    /// Jounce bump stop.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bumper_jounce: Option<BumperSpec>,
    /// Rebound bump stop.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bumper_rebound: Option<BumperSpec>,
    /// Strut top mount.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_mount: Option<TopMountSpec>,
    /// Force actuator.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<ActuatorSpec>,
}

impl CornerOverrideSpec {
    /// `axle` with this override's values in place of its own.
    pub fn apply(&self, axle: &CornerSpec) -> CornerSpec {
        let mut c = axle.clone();
        if let Some(m) = self.unsprung_mass {
            c.unsprung_mass = m;
        }
        if let Some(v) = &self.spring {
            c.spring = v.clone();
        }
        if let Some(v) = &self.damper {
            c.damper = v.clone();
        }
        if let Some(v) = self.tire {
            c.tire = v;
        }
        if let Some(v) = self.bumper_jounce {
            c.bumper_jounce = Some(v);
        }
        if let Some(v) = self.bumper_rebound {
            c.bumper_rebound = Some(v);
        }
        if let Some(v) = self.top_mount {
            c.top_mount = Some(v);
        }
        if let Some(v) = &self.actuator {
            c.actuator = Some(v.clone());
        }
        c
    }
}

/// The four corners of the full car.
pub const CORNER_NAMES: [&str; 4] = ["front_left", "front_right", "rear_left", "rear_right"];

/// One corner: wheel, suspension and tire.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CornerSpec {
    /// Unsprung mass of one wheel \[kg\].
    pub unsprung_mass: f64,
    /// Suspension spring.
    pub spring: SpringSpec,
    /// Suspension damper.
    pub damper: DamperSpec,
    /// Tire.
    pub tire: TireSpec,
    /// Jounce (compression) bump stop, gap beyond static.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bumper_jounce: Option<BumperSpec>,
    /// Rebound (extension) bump stop, gap beyond static.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bumper_rebound: Option<BumperSpec>,
    /// Anti-roll bar rate at the wheels [N/m] (full car only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub antiroll: Option<f64>,
    /// Strut top mount: a small mass on a stiff bushing between the body and the
    /// spring and damper (absent: they attach to the body directly).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top_mount: Option<TopMountSpec>,
    /// A force actuator beside the spring and damper (active suspension).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<ActuatorSpec>,
}

/// A strut top mount.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TopMountSpec {
    /// Mass of the mount and damper rod \[kg\].
    pub mass: f64,
    /// Bushing stiffness [N/m].
    pub stiffness: f64,
    /// Bushing damping [N·s/m].
    pub damping: f64,
}

/// A suspension spring law.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpringSpec {
    /// Linear, `stiffness` [N/m].
    Linear {
        /// [N/m]
        stiffness: f64,
    },
    /// Force \[N\] (push, positive when compressed) against extension from free length \[m\].
    Table {
        /// \[m\], strictly increasing.
        extension: Vec<f64>,
        /// \[N\], non-increasing.
        force: Vec<f64>,
    },
}

/// A tire.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TireSpec {
    /// Vertical stiffness [N/m].
    pub stiffness: f64,
    /// Vertical damping [N·s/m].
    pub damping: f64,
}

/// A bump stop.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BumperSpec {
    /// Travel beyond static before contact \[m\].
    pub gap: f64,
    /// Contact stiffness [N/m].
    pub stiffness: f64,
}

impl CornerSpec {
    pub(super) fn validate(&self, name: &str) -> Result<(), ConfigError> {
        chk(name, positive("unsprung_mass", self.unsprung_mass, "kg"))?;
        at_most_mass(&format!("{name}.unsprung_mass"), self.unsprung_mass)?;
        self.spring.to_law(&format!("{name}.spring"))?;
        self.damper.parts(&format!("{name}.damper"))?;
        if let Some(a) = &self.actuator {
            a.parts(&format!("{name}.actuator"))?;
        }
        self.tire.to_law(&format!("{name}.tire"))?;
        if let Some(b) = &self.bumper_jounce {
            b.to_law(BumperSide::Jounce, &format!("{name}.bumper_jounce"))?;
        }
        if let Some(b) = &self.bumper_rebound {
            b.to_law(BumperSide::Rebound, &format!("{name}.bumper_rebound"))?;
        }
        if let Some(k) = self.antiroll {
            chk(name, non_negative("antiroll", k, "N/m"))?;
        }
        if let Some(m) = &self.top_mount {
            let key = format!("{name}.top_mount");
            chk(&key, positive("mass", m.mass, "kg"))?;
            at_most_mass(&format!("{key}.mass"), m.mass)?;
            chk(&key, positive("stiffness", m.stiffness, "N/m"))?;
            chk(&key, non_negative("damping", m.damping, jounce_mbd::DamperShape::Linear.unit()))?;
        }
        Ok(())
    }
}

impl SpringSpec {
    /// The law; `key` prefixes error keys.
    pub fn to_law(&self, key: &str) -> Result<Law, ConfigError> {
        Ok(match self {
            SpringSpec::Linear { stiffness } => {
                chk(key, positive("stiffness", *stiffness, "N/m"))?;
                LinearSpring::new(*stiffness).map_err(|e| ConfigError::at(key, e))?.into()
            }
            SpringSpec::Table { extension, force } => {
                TableSpring::new(extension.clone(), force.clone()).map_err(|e| ConfigError::at(key, e))?.into()
            }
        })
    }
}

impl TireSpec {
    /// The law.
    pub fn to_law(&self, key: &str) -> Result<Law, ConfigError> {
        Ok(Tire::new(self.stiffness, self.damping).map_err(|e| ConfigError::at(key, e))?.into())
    }
}

impl BumperSpec {
    /// The law.
    pub fn to_law(&self, side: BumperSide, key: &str) -> Result<Law, ConfigError> {
        Ok(Bumper::new(side, self.gap, self.stiffness).map_err(|e| ConfigError::at(key, e))?.into())
    }
}
