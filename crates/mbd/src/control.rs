//! Commanded elements and the controllers that command them: semi-active dampers
//! (a valve sets the coefficient) and force actuators, driven by a [`Controller`]
//! that samples channels at its own rate and holds its commands in between.
//!
//! A commanded element's force is its command's *actual* value `u(t)` times a unit
//! law: a damper of coefficient 1 for a valve ([`Actuation::Valve`]), a unit push
//! force for an actuator ([`Actuation::Force`]). The actual value follows the held
//! command through a first-order lag of time constant `τ`, in closed form over each
//! hold interval:
//!
//! `u(t) = u_cmd + (u(t_k) − u_cmd)·e^{−(t − t_k)/τ}` for `t_k ≤ t < t_{k+1}`,
//!
//! so it needs no state of its own and is smooth within the interval. The sample times
//! `k·T` are known before the run, so they are breakpoints for the solvers, which ask
//! the model to sample ([`Model::sample`](crate::Model::sample)) when they stop there.
//!
//! Energy: a valve's coefficient is never negative (its bounds are checked at the
//! build), so a semi-active damper only dissipates, `D = u·D₁ ≥ 0`; an actuator's
//! power `f·v` is booked as [`Energy::actuator_power`](crate::Energy::actuator_power).

use std::fmt;

use crate::error::{finite, non_negative, ParamError};
use crate::law::DamperShape;

/// How a commanded element turns its command into force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Actuation {
    /// A damper valve: `f = −u·v` (linear, `u` in N·s/m) or `f = −u·v·|v|` (quadratic,
    /// `u` in N·s²/m²), with `0 ≤ u_min ≤ u ≤ u_max`.
    Valve(DamperShape),
    /// A force actuator: `f = u` \[N\], positive pushing its anchors apart.
    Force,
}

impl Actuation {
    /// The command's unit.
    pub fn unit(self) -> &'static str {
        match self {
            Actuation::Valve(shape) => shape.unit(),
            Actuation::Force => "N",
        }
    }
}

/// A command's range and dynamics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// What the command drives.
    pub actuation: Actuation,
    /// Lower bound of the command (a valve's fully open coefficient; an actuator's
    /// largest pull, negative).
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// The held value before the first sample (and the static solve's) \[unit\].
    pub initial: f64,
    /// Time constant of the first-order lag from command to actual value \[s\]
    /// (`1/(2π·bandwidth)`); 0 for none.
    pub lag: f64,
}

impl Command {
    /// A command within `[min, max]` starting at `initial`, with a lag of bandwidth
    /// `bandwidth_hz` (∞ for none). Checked: finite bounds in order, `initial` within
    /// them, a positive bandwidth, and a valve's lower bound not negative (a damper
    /// that only dissipates).
    pub fn new(actuation: Actuation, min: f64, max: f64, initial: f64, bandwidth_hz: f64) -> Result<Self, ParamError> {
        let unit = actuation.unit();
        finite("min", min)?;
        finite("max", max)?;
        finite("initial", initial)?;
        if let Actuation::Valve(_) = actuation {
            non_negative("min", min, unit)?;
        }
        if max < min {
            return Err(ParamError::new("max", max, format!("must not be below min = {min} [{unit}]")));
        }
        if !(min..=max).contains(&initial) {
            return Err(ParamError::new("initial", initial, format!("must lie in [{min}, {max}] [{unit}]")));
        }
        if bandwidth_hz.is_nan() || bandwidth_hz <= 0.0 {
            return Err(ParamError::new("bandwidth_hz", bandwidth_hz, "must be positive [Hz] (inf: no lag)"));
        }
        let lag = if bandwidth_hz.is_infinite() { 0.0 } else { 1.0 / (2.0 * std::f64::consts::PI * bandwidth_hz) };
        Ok(Command { actuation, min, max, initial, lag })
    }

    /// The actual value at `t` \[s\] of a command held at `target` since `t0`, where it
    /// started from `start`.
    #[inline(always)]
    pub fn actual(&self, start: f64, target: f64, t0: f64, t: f64) -> f64 {
        if self.lag > 0.0 {
            target + (start - target) * (-(t - t0) / self.lag).exp()
        } else {
            target
        }
    }
}

/// A controller: at each of its sample times it reads its inputs (sums of channels,
/// sampled from the state) and sets its commands, which are held until the next sample.
///
/// Implementations must not allocate or panic: `update` runs inside the solvers' loop.
/// A non-finite command is not hidden: it reaches the state, and the run stops there
/// as a blow-up.
pub trait Controller: Send + Sync + fmt::Debug {
    /// Slots of memory kept from one sample to the next (zero at the start of a run).
    fn memory(&self) -> usize {
        0
    }
    /// At sample time `t` \[s\], the new commands from `inputs` (in the order the
    /// controller was added with). `commands` holds the last ones on entry; each is
    /// clamped to its bounds afterwards.
    fn update(&self, t: f64, inputs: &[f64], memory: &mut [f64], commands: &mut [f64]);
}

/// The classical semi-active rules for one damper. Inputs, in this order: the body's
/// absolute vertical velocity above the damper `v_b`, the damper's extension rate
/// `v_r = v_b − v_w` and the wheel's vertical velocity `v_w` \[m/s\], up and extending
/// positive. One command: the valve's coefficient.
///
/// The damper pushes the body with `−c·v_r` (linear valve). Skyhook wants `−c_sky·v_b`
/// on the body, which a damper can give only when `v_b·v_r > 0`; groundhook wants
/// `−c_gnd·v_w` on the wheel (the damper pushes the wheel with `+c·v_r`), possible when
/// `v_w·v_r < 0`. Where the wanted force is out of reach the valve opens (`c_min`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SemiActive {
    /// The rule.
    pub rule: SemiActiveRule,
    /// Fully open and fully closed coefficients (the command's bounds).
    pub c_min: f64,
    /// Fully closed.
    pub c_max: f64,
    /// The valve's rate law (a continuous rule divides by `v_r` or `v_r·|v_r|`).
    pub shape: DamperShape,
}

/// Which semi-active rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SemiActiveRule {
    /// `c_max` where `v_b·v_r > 0`, else `c_min`.
    SkyhookOnOff,
    /// `c_sky·v_b / v_r` (clipped) where `v_b·v_r > 0`, else `c_min`.
    Skyhook {
        /// The sky damper's coefficient [N·s/m].
        c_sky: f64,
    },
    /// `c_max` where `v_w·v_r < 0`, else `c_min`.
    GroundhookOnOff,
    /// `−c_gnd·v_w / v_r` (clipped) where `v_w·v_r < 0`, else `c_min`.
    Groundhook {
        /// The ground damper's coefficient [N·s/m].
        c_ground: f64,
    },
    /// The blend `(α·σ_sky + (1 − α)·σ_gnd)·c_h / v_r` (clipped), with `σ_sky = v_b`
    /// where `v_b·v_r > 0` (else 0) and `σ_gnd = −v_w` where `v_w·v_r < 0` (else 0).
    Hybrid {
        /// Gain [N·s/m].
        c_h: f64,
        /// Weight of skyhook, in [0, 1].
        alpha: f64,
    },
}

impl SemiActive {
    /// Checks the coefficients (`0 ≤ c_min ≤ c_max`, gains not negative, `α` in [0, 1]).
    pub fn new(rule: SemiActiveRule, c_min: f64, c_max: f64, shape: DamperShape) -> Result<Self, ParamError> {
        let unit = Actuation::Valve(shape).unit();
        non_negative("c_min", c_min, unit)?;
        non_negative("c_max", c_max, unit)?;
        if c_max < c_min {
            return Err(ParamError::new("c_max", c_max, format!("must not be below c_min = {c_min} [{unit}]")));
        }
        match rule {
            SemiActiveRule::Skyhook { c_sky } => {
                non_negative("c_sky", c_sky, DamperShape::Linear.unit())?;
            }
            SemiActiveRule::Groundhook { c_ground } => {
                non_negative("c_ground", c_ground, DamperShape::Linear.unit())?;
            }
            SemiActiveRule::Hybrid { c_h, alpha } => {
                non_negative("c_h", c_h, DamperShape::Linear.unit())?;
                if !(0.0..=1.0).contains(&alpha) {
                    return Err(ParamError::new("alpha", alpha, "must lie in [0, 1] (1: skyhook, 0: groundhook)"));
                }
            }
            SemiActiveRule::SkyhookOnOff | SemiActiveRule::GroundhookOnOff => {}
        }
        Ok(SemiActive { rule, c_min, c_max, shape })
    }

    /// The coefficient the rule asks for, clipped to `[c_min, c_max]`. Velocities below
    /// [`REST_VELOCITY`] in magnitude count as zero, so a car at rest gets `c_min`.
    pub fn coefficient(&self, v_b: f64, v_r: f64, v_w: f64) -> f64 {
        let (v_b, v_r, v_w) = (at_rest(v_b), at_rest(v_r), at_rest(v_w));
        let (lo, hi) = (self.c_min, self.c_max);
        // The force a continuous rule wants, turned into a coefficient of this valve.
        let per_rate = |force_over_c: f64| {
            let d = match self.shape {
                DamperShape::Linear => v_r,
                DamperShape::Quadratic => v_r * v_r.abs(),
            };
            if d == 0.0 {
                lo
            } else {
                (force_over_c / d).clamp(lo, hi)
            }
        };
        let sky = v_b * v_r > 0.0;
        let ground = v_w * v_r < 0.0;
        match self.rule {
            SemiActiveRule::SkyhookOnOff => {
                if sky {
                    hi
                } else {
                    lo
                }
            }
            SemiActiveRule::GroundhookOnOff => {
                if ground {
                    hi
                } else {
                    lo
                }
            }
            SemiActiveRule::Skyhook { c_sky } if sky => per_rate(c_sky * v_b),
            SemiActiveRule::Groundhook { c_ground } if ground => per_rate(-c_ground * v_w),
            SemiActiveRule::Hybrid { c_h, alpha } if sky || ground => {
                let s = if sky { v_b } else { 0.0 };
                let g = if ground { -v_w } else { 0.0 };
                per_rate(c_h * (alpha * s + (1.0 - alpha) * g))
            }
            _ => lo,
        }
    }
}

impl Controller for SemiActive {
    fn update(&self, _t: f64, inputs: &[f64], _memory: &mut [f64], commands: &mut [f64]) {
        commands[0] = self.coefficient(inputs[0], inputs[1], inputs[2]);
    }
}

/// An active skyhook: one force actuator pushing the body with `−c_sky·v_b`. Input:
/// the body's vertical velocity above the actuator `v_b` [m/s]; command: the force
/// \[N\] (clipped to the actuator's bounds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActiveSkyhook {
    /// [N·s/m].
    pub c_sky: f64,
}

impl ActiveSkyhook {
    /// Checks `c_sky ≥ 0`.
    pub fn new(c_sky: f64) -> Result<Self, ParamError> {
        Ok(ActiveSkyhook { c_sky: non_negative("c_sky", c_sky, DamperShape::Linear.unit())? })
    }
}

impl Controller for ActiveSkyhook {
    fn update(&self, _t: f64, inputs: &[f64], _memory: &mut [f64], commands: &mut [f64]) {
        commands[0] = -self.c_sky * at_rest(inputs[0]);
    }
}

/// Below this speed \[m/s\] the built-in rules take a velocity for zero: a nanometre per
/// second, a million times below the slowest motion a ride study resolves (mm/s), and
/// far above what round-off leaves of a car at rest (a static state's residual
/// accelerations of ~1e-15 m/s² integrate to ~1e-16 m/s). Without it skyhook and
/// groundhook would command from the ratio or the signs of two round-off values — up to
/// `c_max` while the car stands still — where the documented rule gives `c_min`.
pub const REST_VELOCITY: f64 = 1e-9;

/// `v`, or 0 where `|v| <` [`REST_VELOCITY`].
fn at_rest(v: f64) -> f64 {
    if v.abs() < REST_VELOCITY {
        0.0
    } else {
        v
    }
}

/// A controller's input: `Σ coefficient·channel`, channels by name (`jounce channels`).
pub type Input = Vec<(String, f64)>;

#[cfg(test)]
mod tests {
    use super::*;

    fn sa(rule: SemiActiveRule) -> SemiActive {
        SemiActive::new(rule, 100.0, 4000.0, DamperShape::Linear).unwrap()
    }

    #[test]
    fn the_rules_pick_their_coefficients() {
        // Body up, damper extending: skyhook's force −c_sky·v_b is reachable.
        let on = sa(SemiActiveRule::SkyhookOnOff);
        assert_eq!(on.coefficient(0.2, 0.1, 0.1), 4000.0);
        assert_eq!(on.coefficient(0.2, -0.1, 0.3), 100.0);
        // Continuous: c = c_sky·v_b/v_r = 1000·0.2/0.1 = 2000, inside the bounds.
        let sky = sa(SemiActiveRule::Skyhook { c_sky: 1000.0 });
        assert_eq!(sky.coefficient(0.2, 0.1, 0.1), 2000.0);
        // 1000·0.2/0.01 = 20 000, clipped to c_max.
        assert_eq!(sky.coefficient(0.2, 0.01, 0.19), 4000.0);
        assert_eq!(sky.coefficient(-0.2, 0.1, -0.3), 100.0);
        assert_eq!(sky.coefficient(0.2, 0.0, 0.2), 100.0);
        // Groundhook: wheel down while extending (v_w·v_r < 0): −1500·(−0.2)/0.1 = 3000.
        let gnd = sa(SemiActiveRule::Groundhook { c_ground: 1500.0 });
        assert_eq!(gnd.coefficient(-0.1, 0.1, -0.2), 3000.0);
        assert_eq!(gnd.coefficient(0.3, 0.1, 0.2), 100.0);
        assert_eq!(sa(SemiActiveRule::GroundhookOnOff).coefficient(-0.1, 0.1, -0.2), 4000.0);
        // Hybrid with α = 1 is skyhook, with α = 0 groundhook (same gain).
        let h1 = sa(SemiActiveRule::Hybrid { c_h: 1000.0, alpha: 1.0 });
        let h0 = sa(SemiActiveRule::Hybrid { c_h: 1500.0, alpha: 0.0 });
        for (vb, vr, vw) in [(0.2, 0.1, 0.1), (-0.1, 0.1, -0.2), (0.3, -0.2, 0.5), (0.05, 0.1, -0.05)] {
            assert_eq!(h1.coefficient(vb, vr, vw), sky.coefficient(vb, vr, vw));
            assert_eq!(h0.coefficient(vb, vr, vw), gnd.coefficient(vb, vr, vw));
        }
        // Both reachable: (0.5·0.05 + 0.5·0.05)·1000/0.1 = 500.
        let h = sa(SemiActiveRule::Hybrid { c_h: 1000.0, alpha: 0.5 });
        assert!((h.coefficient(0.05, 0.1, -0.05) - 500.0).abs() < 1e-12);
        // A quadratic valve divides by v_r·|v_r|: 1000·0.2/(0.1·0.1) = 20 000 → clipped;
        // 10·0.2/0.01 = 200.
        let q = SemiActive::new(SemiActiveRule::Skyhook { c_sky: 10.0 }, 0.0, 4000.0, DamperShape::Quadratic).unwrap();
        assert!((q.coefficient(0.2, 0.1, 0.1) - 200.0).abs() < 1e-9);
    }

    #[test]
    fn the_lag_is_first_order() {
        let c = Command::new(Actuation::Force, -100.0, 100.0, 0.0, 10.0).unwrap();
        let tau = 1.0 / (2.0 * std::f64::consts::PI * 10.0);
        assert_eq!(c.lag, tau);
        // After one time constant 1 − 1/e of the step is reached.
        let u = c.actual(0.0, 50.0, 1.0, 1.0 + tau);
        assert!((u - 50.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-12);
        assert_eq!(c.actual(0.0, 50.0, 1.0, 1.0), 0.0);
        let none = Command::new(Actuation::Force, -100.0, 100.0, 0.0, f64::INFINITY).unwrap();
        assert_eq!(none.actual(0.0, 50.0, 1.0, 1.0), 50.0);
    }

    #[test]
    fn bad_commands_and_rules_name_the_parameter() {
        let valve = Actuation::Valve(DamperShape::Linear);
        assert_eq!(Command::new(valve, -1.0, 10.0, 0.0, 10.0).unwrap_err().key, "min");
        assert_eq!(Command::new(valve, 5.0, 1.0, 1.0, 10.0).unwrap_err().key, "max");
        assert_eq!(Command::new(valve, 0.0, 10.0, 20.0, 10.0).unwrap_err().key, "initial");
        assert_eq!(Command::new(valve, 0.0, 10.0, 0.0, 0.0).unwrap_err().key, "bandwidth_hz");
        assert_eq!(Command::new(valve, 0.0, 10.0, 0.0, f64::NAN).unwrap_err().key, "bandwidth_hz");
        assert_eq!(Command::new(valve, f64::NAN, 10.0, 0.0, 1.0).unwrap_err().key, "min");
        // An actuator may pull (a negative bound).
        assert!(Command::new(Actuation::Force, -10.0, 10.0, 0.0, 1.0).is_ok());
        let l = DamperShape::Linear;
        assert_eq!(SemiActive::new(SemiActiveRule::SkyhookOnOff, 10.0, 5.0, l).unwrap_err().key, "c_max");
        assert_eq!(SemiActive::new(SemiActiveRule::SkyhookOnOff, -1.0, 5.0, l).unwrap_err().key, "c_min");
        let h = SemiActiveRule::Hybrid { c_h: 1.0, alpha: 1.5 };
        assert_eq!(SemiActive::new(h, 0.0, 5.0, l).unwrap_err().key, "alpha");
        assert_eq!(ActiveSkyhook::new(-1.0).unwrap_err().key, "c_sky");
    }
}
