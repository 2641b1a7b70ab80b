//! Dampers: passive laws, stroke-dependent (stepped, tabled) ones, semi-active valves
//! with their control rule, and actuators (`DamperSpec` and its parts).

use super::*;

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
    /// Force \[N\] (push) against extension rate [m/s], monotone, through (0, 0).
    Table {
        /// [m/s], strictly increasing, contains 0.
        rate: Vec<f64>,
        /// \[N\], non-increasing, 0 at rate 0.
        force: Vec<f64>,
    },
    /// Niculescu's self-adjustable damper: the coefficient steps at the edges of a line of
    /// holes along the stroke (the stroke is the extension from the design position,
    /// positive in rebound), a real discontinuity located as a state event.
    PositionStepped {
        /// `linear` [N·s/m] or `quadratic` [N·s²/m²] in rate.
        law: DamperShape,
        /// Hole edges \[m\] along the stroke, strictly increasing.
        holes: Vec<f64>,
        /// Coefficient per zone (one more than the holes, lowest stroke first), in
        /// compression, and in rebound unless `rebound` is given.
        c: Vec<f64>,
        /// Coefficient per zone in rebound, if it differs.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rebound: Option<Vec<f64>>,
        /// Width of each hole's transition \[m\] (its diameter): the coefficient blends
        /// smoothly (C∞) from one zone to the next over `edge ± hole_width/2`, so that
        /// fixed-step RK4 keeps its order; 0 (the default) for ideal steps, located as
        /// events. At most the spacing of the closest two edges.
        #[serde(default, skip_serializing_if = "is_zero")]
        hole_width: f64,
    },
    /// A coefficient that varies smoothly along the stroke (monotone cubic through the
    /// points, held at the end values beyond them).
    PositionTable {
        /// `linear` [N·s/m] or `quadratic` [N·s²/m²] in rate.
        law: DamperShape,
        /// Stroke points \[m\], strictly increasing.
        stroke: Vec<f64>,
        /// Coefficient at each point, in compression, and in rebound unless `rebound` is given.
        c: Vec<f64>,
        /// Coefficient at each point in rebound, if it differs.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        rebound: Option<Vec<f64>>,
    },
    /// Semi-active skyhook: a valve between `c_min` and `c_max` set by a controller
    /// sampling at `sample_hz`, through a lag of `bandwidth_hz`; the damper pushes the
    /// body against its absolute velocity where it can (`v_body·v_rel > 0`).
    Skyhook {
        /// The valve's rate law (`linear`: c in N·s/m; `quadratic`: N·s²/m²).
        law: DamperShape,
        /// `on_off` or `continuous` (needs `c_sky`).
        rule: SwitchRule,
        /// Fully open coefficient.
        c_min: f64,
        /// Fully closed coefficient.
        c_max: f64,
        /// The sky damper [N·s/m] (continuous rule only).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        c_sky: Option<f64>,
        /// Controller sample rate \[Hz\].
        sample_hz: f64,
        /// Valve bandwidth \[Hz\] (`inf`: none).
        bandwidth_hz: f64,
    },
    /// Semi-active groundhook: the damper pushes the wheel against its absolute velocity
    /// where it can (`v_wheel·v_rel < 0`), for road holding.
    Groundhook {
        /// The valve's rate law.
        law: DamperShape,
        /// `on_off` or `continuous` (needs `c_ground`).
        rule: SwitchRule,
        /// Fully open coefficient.
        c_min: f64,
        /// Fully closed coefficient.
        c_max: f64,
        /// The ground damper [N·s/m] (continuous rule only).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        c_ground: Option<f64>,
        /// Controller sample rate \[Hz\].
        sample_hz: f64,
        /// Valve bandwidth \[Hz\] (`inf`: none).
        bandwidth_hz: f64,
    },
    /// Semi-active hybrid: `alpha` of skyhook and `1 − alpha` of groundhook, gain `c_h`.
    Hybrid {
        /// The valve's rate law.
        law: DamperShape,
        /// Fully open coefficient.
        c_min: f64,
        /// Fully closed coefficient.
        c_max: f64,
        /// Gain [N·s/m].
        c_h: f64,
        /// Weight of skyhook in [0, 1].
        alpha: f64,
        /// Controller sample rate \[Hz\].
        sample_hz: f64,
        /// Valve bandwidth \[Hz\] (`inf`: none).
        bandwidth_hz: f64,
    },
}

/// A damper as the assembly installs it: a passive law, or a valve with its controller.
#[derive(Debug)]
pub enum DamperParts {
    /// A passive law.
    Passive(Law),
    /// A semi-active valve: its command, its rule and the rule's sample period \[s\].
    SemiActive {
        /// The valve's range and lag.
        command: Command,
        /// The rule.
        rule: SemiActive,
        /// Sample period \[s\].
        period: f64,
    },
}

/// Whether a semi-active rule switches between its bounds or asks for a coefficient.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SwitchRule {
    /// `c_max` where the wanted force is reachable, else `c_min`.
    OnOff,
    /// The coefficient that gives the wanted force, clipped to `[c_min, c_max]`.
    Continuous,
}

/// A force actuator between the body (or top mount) and the wheel, beside the spring
/// and damper (channels `actuator.<corner>.command`, `.actual`, `.force`).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ActuatorSpec {
    /// Commanded from outside (your own loop, `RealTime::set_command`); zero otherwise.
    External {
        /// Largest push and pull \[N\].
        f_max: f64,
        /// Bandwidth of the first-order lag \[Hz\] (`inf`: none).
        bandwidth_hz: f64,
    },
    /// Active skyhook: `F = −c_sky·v_body`, clipped to ±`f_max`.
    Skyhook {
        /// [N·s/m]
        c_sky: f64,
        /// Largest push and pull \[N\].
        f_max: f64,
        /// Controller sample rate \[Hz\].
        sample_hz: f64,
        /// Bandwidth of the first-order lag \[Hz\] (`inf`: none).
        bandwidth_hz: f64,
    },
}

/// A controller's sample period from its rate \[Hz\], checked.
pub(super) fn sample_period(key: &str, sample_hz: f64) -> Result<f64, ConfigError> {
    Ok(1.0 / chk(key, positive("sample_hz", sample_hz, "Hz"))?)
}

impl DamperSpec {
    /// The damper as the assembly installs it; `key` prefixes error keys.
    pub fn parts(&self, key: &str) -> Result<DamperParts, ConfigError> {
        let at = |e| ConfigError::at(key, e);
        let gain = |name: &str, rule: SwitchRule, g: Option<f64>| -> Result<Option<f64>, ConfigError> {
            match (rule, g) {
                (SwitchRule::Continuous, Some(g)) => Ok(Some(g)),
                (SwitchRule::OnOff, None) => Ok(None),
                (SwitchRule::Continuous, None) => Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                    format!("{key}.{name}"),
                    "missing",
                    "the continuous rule needs it [N*s/m]",
                ))),
                (SwitchRule::OnOff, Some(g)) => Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                    format!("{key}.{name}"),
                    g.to_string(),
                    "the on_off rule does not use it (give rule = \"continuous\", or leave it out)",
                ))),
            }
        };
        let (law, c_min, c_max, rule, sample_hz, bandwidth_hz) = match *self {
            DamperSpec::Skyhook { law, rule, c_min, c_max, c_sky, sample_hz, bandwidth_hz } => {
                let r = match gain("c_sky", rule, c_sky)? {
                    Some(c_sky) => SemiActiveRule::Skyhook { c_sky },
                    None => SemiActiveRule::SkyhookOnOff,
                };
                (law, c_min, c_max, r, sample_hz, bandwidth_hz)
            }
            DamperSpec::Groundhook { law, rule, c_min, c_max, c_ground, sample_hz, bandwidth_hz } => {
                let r = match gain("c_ground", rule, c_ground)? {
                    Some(c_ground) => SemiActiveRule::Groundhook { c_ground },
                    None => SemiActiveRule::GroundhookOnOff,
                };
                (law, c_min, c_max, r, sample_hz, bandwidth_hz)
            }
            DamperSpec::Hybrid { law, c_min, c_max, c_h, alpha, sample_hz, bandwidth_hz } => {
                (law, c_min, c_max, SemiActiveRule::Hybrid { c_h, alpha }, sample_hz, bandwidth_hz)
            }
            _ => return Ok(DamperParts::Passive(self.to_law(key)?)),
        };
        let shape = law;
        let rule = SemiActive::new(rule, c_min, c_max, shape).map_err(at)?;
        let command = Command::new(Actuation::Valve(shape), c_min, c_max, c_min, bandwidth_hz).map_err(at)?;
        Ok(DamperParts::SemiActive { command, rule, period: sample_period(key, sample_hz)? })
    }

    /// The law of a passive damper; `key` prefixes error keys. A semi-active damper
    /// has none ([`DamperSpec::parts`]).
    pub fn to_law(&self, key: &str) -> Result<Law, ConfigError> {
        let at = |e| ConfigError::at(key, e);
        Ok(match self {
            DamperSpec::Linear { c } => {
                chk(key, non_negative("c", *c, DamperShape::Linear.unit()))?;
                Damper::new(DamperShape::Linear, *c).map_err(at)?.into()
            }
            DamperSpec::Quadratic { c } => {
                chk(key, non_negative("c", *c, DamperShape::Quadratic.unit()))?;
                Damper::new(DamperShape::Quadratic, *c).map_err(at)?.into()
            }
            DamperSpec::AsymmetricLinear { compression, rebound } => {
                Damper::asymmetric(DamperShape::Linear, *compression, *rebound).map_err(at)?.into()
            }
            DamperSpec::AsymmetricQuadratic { compression, rebound } => {
                Damper::asymmetric(DamperShape::Quadratic, *compression, *rebound).map_err(at)?.into()
            }
            DamperSpec::Table { rate, force } => TableDamper::new(rate.clone(), force.clone()).map_err(at)?.into(),
            DamperSpec::PositionStepped { law, holes, c, rebound, hole_width } => {
                let r = rebound.clone().unwrap_or_else(|| c.clone());
                PositionDamper::stepped(*law, holes.clone(), c.clone(), r)
                    .and_then(|d| d.with_hole_width(*hole_width))
                    .map_err(at)?
                    .into()
            }
            DamperSpec::PositionTable { law, stroke, c, rebound } => {
                let r = rebound.clone().unwrap_or_else(|| c.clone());
                PositionDamper::table(*law, stroke.clone(), c.clone(), r).map_err(at)?.into()
            }
            DamperSpec::Skyhook { .. } | DamperSpec::Groundhook { .. } | DamperSpec::Hybrid { .. } => {
                return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                    format!("{key}.type"),
                    "semi-active",
                    "a semi-active damper is a valve with a controller, not a passive law",
                )))
            }
        })
    }

    /// Whether the force depends on the stroke (then the damper is measured from the
    /// design position).
    pub fn is_position_dependent(&self) -> bool {
        matches!(self, DamperSpec::PositionStepped { .. } | DamperSpec::PositionTable { .. })
    }
}

impl ActuatorSpec {
    /// The actuator's command and, for a built-in controller, its rule and sample
    /// period \[s\]; `key` prefixes error keys.
    pub fn parts(&self, key: &str) -> Result<(Command, Option<(ActiveSkyhook, f64)>), ConfigError> {
        let at = |e| ConfigError::at(key, e);
        let command = |f_max: f64, bandwidth_hz: f64| {
            chk(key, positive("f_max", f_max, "N"))?;
            Command::new(Actuation::Force, -f_max, f_max, 0.0, bandwidth_hz).map_err(at)
        };
        Ok(match *self {
            ActuatorSpec::External { f_max, bandwidth_hz } => (command(f_max, bandwidth_hz)?, None),
            ActuatorSpec::Skyhook { c_sky, f_max, sample_hz, bandwidth_hz } => (
                command(f_max, bandwidth_hz)?,
                Some((ActiveSkyhook::new(c_sky).map_err(at)?, sample_period(key, sample_hz)?)),
            ),
        })
    }
}
