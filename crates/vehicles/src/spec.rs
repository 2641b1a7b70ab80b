//! Vehicle descriptions as read from TOML: `...Spec` structs with
//! `deny_unknown_fields`, and their validation into the laws, bodies and
//! profiles of `jounce-mbd`. Every error names the key (as a dotted path), the
//! value and the reason.

use jounce_mbd::error::{non_negative, positive};
use jounce_mbd::{
    Bumper, BumperSide, Damper, DamperShape, ForceLaw, Kinematics, LinearSpring, ParamError, Profile, TableDamper,
    TableSpring, Tire,
};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A whole vehicle on a road.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Gravity [m/s²].
    pub gravity: f64,
    /// Constant forward speed [km/h].
    pub speed_kmh: f64,
    /// The sprung body.
    pub body: BodySpec,
    /// One front corner.
    pub front: CornerSpec,
    /// One rear corner.
    pub rear: CornerSpec,
    /// The road.
    pub road: RoadSpec,
}

/// The sprung body.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Mass [kg].
    pub mass: f64,
    /// Roll inertia about the CG [kg·m²].
    pub i_xx: f64,
    /// Pitch inertia about the CG [kg·m²].
    pub i_yy: f64,
    /// Yaw inertia about the CG [kg·m²].
    pub i_zz: f64,
    /// CG to front axle [m].
    pub a: f64,
    /// CG to rear axle [m]; give it or `wheelbase` (or both, if they add up).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b: Option<f64>,
    /// Wheelbase [m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheelbase: Option<f64>,
    /// Front track width [m].
    pub track_front: f64,
    /// Rear track width [m].
    pub track_rear: f64,
    /// Rotation kinematics.
    #[serde(default)]
    pub kinematics: KinematicsSpec,
}

/// Rotation kinematics of the body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum KinematicsSpec {
    /// Exact rotations.
    #[default]
    Exact,
    /// Small-angle approximation.
    SmallAngle,
}

/// One corner: wheel, suspension and tire.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CornerSpec {
    /// Unsprung mass of one wheel [kg].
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
}

/// A strut top mount.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TopMountSpec {
    /// Mass of the mount and damper rod [kg].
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
    /// Force [N] (push, positive when compressed) against extension from free length [m].
    Table {
        /// [m], strictly increasing.
        extension: Vec<f64>,
        /// [N], non-increasing.
        force: Vec<f64>,
    },
}

/// A damper law.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum DamperSpec {
    /// `F = c·v` [N·s/m].
    Linear {
        /// [N·s/m]
        c: f64,
    },
    /// `F = c·v·|v|` [N·s²/m²].
    Quadratic {
        /// [N·s²/m²]
        c: f64,
    },
    /// Linear with separate coefficients [N·s/m].
    AsymmetricLinear {
        /// In compression.
        compression: f64,
        /// In rebound.
        rebound: f64,
    },
    /// Quadratic with separate coefficients [N·s²/m²].
    AsymmetricQuadratic {
        /// In compression.
        compression: f64,
        /// In rebound.
        rebound: f64,
    },
    /// Force [N] (push) against extension rate [m/s], monotone, through (0, 0).
    Table {
        /// [m/s], strictly increasing, contains 0.
        rate: Vec<f64>,
        /// [N], non-increasing, 0 at rate 0.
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
    /// Travel beyond static before contact [m].
    pub gap: f64,
    /// Contact stiffness [N/m].
    pub stiffness: f64,
}

/// The road: one profile per track.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RoadSpec {
    /// Left track.
    pub left: ProfileSpec,
    /// Right track; the left one when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub right: Option<ProfileSpec>,
}

/// A road profile.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProfileSpec {
    /// Flat.
    Flat,
    /// A sine from `start` on; give `frequency` [Hz at the vehicle speed] or `wavelength` [m].
    Sine {
        /// [m]
        amplitude: f64,
        /// [Hz]
        #[serde(default, skip_serializing_if = "Option::is_none")]
        frequency: Option<f64>,
        /// [m]
        #[serde(default, skip_serializing_if = "Option::is_none")]
        wavelength: Option<f64>,
        /// [m], default 0.
        #[serde(default)]
        start: f64,
    },
    /// A raised-cosine bump.
    Bump {
        /// [m]
        height: f64,
        /// [m]
        length: f64,
        /// [m]
        start: f64,
    },
    /// A cubic ramp.
    SmoothStep {
        /// [m]
        height: f64,
        /// [m]
        length: f64,
        /// [m]
        start: f64,
    },
}

/// Why a config was refused.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// File path.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Not valid TOML, an unknown key, a missing field or a value of the wrong type.
    #[error("{origin}: {message}")]
    Parse {
        /// File path or `config`.
        origin: String,
        /// The parser's message (it names the key and the line).
        message: String,
    },
    /// A value that is not physical.
    #[error("{key} = {value}: {reason}")]
    Invalid {
        /// Dotted key path, e.g. `front.spring.stiffness`.
        key: String,
        /// The value as given.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// The model could not be assembled (e.g. no static equilibrium).
    #[error("model: {0}")]
    Build(#[from] jounce_mbd::BuildError),
}

impl ConfigError {
    pub(crate) fn at(prefix: &str, e: ParamError) -> Self {
        ConfigError::Invalid { key: format!("{prefix}.{}", e.what), value: e.value, reason: e.reason }
    }
}

fn chk(prefix: &str, r: Result<f64, ParamError>) -> Result<f64, ConfigError> {
    r.map_err(|e| ConfigError::at(prefix, e))
}

impl VehicleSpec {
    /// Parses a TOML document; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let spec: VehicleSpec = toml::from_str(text)
            .map_err(|e| ConfigError::Parse { origin: origin.into(), message: e.to_string().trim_end().to_string() })?;
        spec.validate()?;
        Ok(spec)
    }

    /// Reads and validates a TOML file.
    pub fn from_file(path: &std::path::Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| ConfigError::Io { path: path.display().to_string(), source })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Speed [m/s].
    pub fn speed(&self) -> f64 {
        self.speed_kmh / 3.6
    }

    /// Checks every value; the laws and profiles are built (and dropped) so that
    /// what is checked is exactly what will run.
    pub fn validate(&self) -> Result<(), ConfigError> {
        chk("", positive("gravity", self.gravity, "m/s^2")).map_err(strip_root)?;
        chk("", non_negative("speed_kmh", self.speed_kmh, "km/h")).map_err(strip_root)?;
        self.body.geometry()?;
        let b = &self.body;
        chk("body", positive("mass", b.mass, "kg"))?;
        chk("body", positive("i_xx", b.i_xx, "kg m^2"))?;
        chk("body", positive("i_yy", b.i_yy, "kg m^2"))?;
        chk("body", positive("i_zz", b.i_zz, "kg m^2"))?;
        chk("body", positive("track_front", b.track_front, "m"))?;
        chk("body", positive("track_rear", b.track_rear, "m"))?;
        for (name, c) in [("front", &self.front), ("rear", &self.rear)] {
            c.validate(name)?;
        }
        self.road.left.to_profile(self.speed(), "road.left")?;
        if let Some(r) = &self.road.right {
            r.to_profile(self.speed(), "road.right")?;
        }
        Ok(())
    }
}

fn strip_root(e: ConfigError) -> ConfigError {
    match e {
        ConfigError::Invalid { key, value, reason } => {
            ConfigError::Invalid { key: key.trim_start_matches('.').to_string(), value, reason }
        }
        other => other,
    }
}

impl BodySpec {
    /// `(a, b)` [m], checking that the geometry adds up.
    pub fn geometry(&self) -> Result<(f64, f64), ConfigError> {
        let a = chk("body", positive("a", self.a, "m"))?;
        match (self.b, self.wheelbase) {
            (None, None) => Err(ConfigError::Invalid {
                key: "body.b".into(),
                value: "(missing)".into(),
                reason: "give `b` (CG to rear axle) or `wheelbase`".into(),
            }),
            (Some(b), None) => Ok((a, chk("body", positive("b", b, "m"))?)),
            (None, Some(w)) => {
                let w = chk("body", positive("wheelbase", w, "m"))?;
                if w <= a {
                    return Err(ConfigError::Invalid {
                        key: "body.wheelbase".into(),
                        value: w.to_string(),
                        reason: format!("must exceed a = {a} m (the CG lies between the axles)"),
                    });
                }
                Ok((a, w - a))
            }
            (Some(b), Some(w)) => {
                let b = chk("body", positive("b", b, "m"))?;
                let w = chk("body", positive("wheelbase", w, "m"))?;
                // 1 µm: far below any measured wheelbase, far above round-off of a + b.
                if (a + b - w).abs() > 1e-6 {
                    return Err(ConfigError::Invalid {
                        key: "body.wheelbase".into(),
                        value: w.to_string(),
                        reason: format!("does not add up: a + b = {a} + {b} = {} m", a + b),
                    });
                }
                Ok((a, b))
            }
        }
    }

    /// Kinematics for the mbd bodies.
    pub fn kinematics(&self) -> Kinematics {
        match self.kinematics {
            KinematicsSpec::Exact => Kinematics::Exact,
            KinematicsSpec::SmallAngle => Kinematics::SmallAngle,
        }
    }
}

impl CornerSpec {
    fn validate(&self, name: &str) -> Result<(), ConfigError> {
        chk(name, positive("unsprung_mass", self.unsprung_mass, "kg"))?;
        self.spring.to_law(&format!("{name}.spring"))?;
        self.damper.to_law(&format!("{name}.damper"))?;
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
            chk(&key, positive("stiffness", m.stiffness, "N/m"))?;
            chk(&key, non_negative("damping", m.damping, "N s/m"))?;
        }
        Ok(())
    }
}

impl SpringSpec {
    /// The law; `key` prefixes error keys.
    pub fn to_law(&self, key: &str) -> Result<Box<dyn ForceLaw>, ConfigError> {
        Ok(match self {
            SpringSpec::Linear { stiffness } => {
                chk(key, positive("stiffness", *stiffness, "N/m"))?;
                Box::new(LinearSpring::new(*stiffness).map_err(|e| ConfigError::at(key, e))?)
            }
            SpringSpec::Table { extension, force } => {
                Box::new(TableSpring::new(extension.clone(), force.clone()).map_err(|e| ConfigError::at(key, e))?)
            }
        })
    }
}

impl DamperSpec {
    /// The law; `key` prefixes error keys.
    pub fn to_law(&self, key: &str) -> Result<Box<dyn ForceLaw>, ConfigError> {
        let at = |e| ConfigError::at(key, e);
        Ok(match self {
            DamperSpec::Linear { c } => {
                chk(key, non_negative("c", *c, "N s/m"))?;
                Box::new(Damper::new(DamperShape::Linear, *c).map_err(at)?)
            }
            DamperSpec::Quadratic { c } => {
                chk(key, non_negative("c", *c, "N s^2/m^2"))?;
                Box::new(Damper::new(DamperShape::Quadratic, *c).map_err(at)?)
            }
            DamperSpec::AsymmetricLinear { compression, rebound } => {
                Box::new(Damper::asymmetric(DamperShape::Linear, *compression, *rebound).map_err(at)?)
            }
            DamperSpec::AsymmetricQuadratic { compression, rebound } => {
                Box::new(Damper::asymmetric(DamperShape::Quadratic, *compression, *rebound).map_err(at)?)
            }
            DamperSpec::Table { rate, force } => Box::new(TableDamper::new(rate.clone(), force.clone()).map_err(at)?),
        })
    }
}

impl TireSpec {
    /// The law.
    pub fn to_law(&self, key: &str) -> Result<Box<dyn ForceLaw>, ConfigError> {
        Ok(Box::new(Tire::new(self.stiffness, self.damping).map_err(|e| ConfigError::at(key, e))?))
    }
}

impl BumperSpec {
    /// The law.
    pub fn to_law(&self, side: BumperSide, key: &str) -> Result<Box<dyn ForceLaw>, ConfigError> {
        Ok(Box::new(Bumper::new(side, self.gap, self.stiffness).map_err(|e| ConfigError::at(key, e))?))
    }
}

impl ProfileSpec {
    /// The profile at vehicle speed `speed` [m/s].
    pub fn to_profile(&self, speed: f64, key: &str) -> Result<Profile, ConfigError> {
        let at = |e| ConfigError::at(key, e);
        let p = match *self {
            ProfileSpec::Flat => Profile::Flat,
            ProfileSpec::Sine { amplitude, frequency, wavelength, start } => match (frequency, wavelength) {
                (Some(f), None) => {
                    chk(key, positive("frequency", f, "Hz"))?;
                    if speed <= 0.0 {
                        return Err(ConfigError::Invalid {
                            key: format!("{key}.frequency"),
                            value: f.to_string(),
                            reason: "a frequency needs a positive speed_kmh; give `wavelength` instead".into(),
                        });
                    }
                    Profile::sine_at_speed(amplitude, f, speed, start).map_err(at)?
                }
                (None, Some(w)) => Profile::Sine { amplitude, wavelength: w, start },
                _ => {
                    return Err(ConfigError::Invalid {
                        key: format!("{key}.frequency"),
                        value: format!("{frequency:?} / wavelength {wavelength:?}"),
                        reason: "give exactly one of `frequency` [Hz] and `wavelength` [m]".into(),
                    })
                }
            },
            ProfileSpec::Bump { height, length, start } => Profile::Bump { height, length, start },
            ProfileSpec::SmoothStep { height, length, start } => Profile::SmoothStep { height, length, start },
        };
        p.validate().map_err(at)?;
        Ok(p)
    }
}
