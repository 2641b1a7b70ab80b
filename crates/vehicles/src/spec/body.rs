//! The sprung body: mass, inertias, geometry (`BodySpec`), the combined mass properties
//! with payload (`MassProperties`), and the kinematics.

use super::*;

/// The body with its payload: mass, CG and inertias about the combined CG. Products of
/// inertia are left out (see docs/conventions.md).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// \[kg\]
    pub mass: f64,
    /// Combined CG forward of the empty body's CG \[m\].
    pub cx: f64,
    /// Combined CG left of the empty body's CG \[m\].
    pub cy: f64,
    /// Roll inertia about the combined CG [kg·m²].
    pub i_xx: f64,
    /// Pitch inertia about the combined CG [kg·m²].
    pub i_yy: f64,
    /// Yaw inertia about the combined CG [kg·m²].
    pub i_zz: f64,
}

/// The sprung body.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Mass \[kg\].
    pub mass: f64,
    /// Roll inertia about the CG [kg·m²].
    pub i_xx: f64,
    /// Pitch inertia about the CG [kg·m²].
    pub i_yy: f64,
    /// Yaw inertia about the CG [kg·m²].
    pub i_zz: f64,
    /// CG to front axle \[m\].
    pub a: f64,
    /// CG to rear axle \[m\]; give it or `wheelbase` (or both, if they add up).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b: Option<f64>,
    /// Wheelbase \[m\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheelbase: Option<f64>,
    /// Front track width \[m\].
    pub track_front: f64,
    /// Rear track width \[m\].
    pub track_rear: f64,
    /// Lateral CG offset, left of the centreline between the wheels positive \[m\] (full
    /// car only).
    #[serde(default)]
    pub y_cg: f64,
    /// Rotation kinematics.
    #[serde(default)]
    pub kinematics: KinematicsSpec,
    /// Body ahead of the front axle \[m\] (where a payload may sit; 1 m unless given).
    #[serde(default = "default_overhang", skip_serializing_if = "is_default_overhang")]
    pub overhang_front: f64,
    /// Body behind the rear axle \[m\] (the boot; 1 m unless given).
    #[serde(default = "default_overhang", skip_serializing_if = "is_default_overhang")]
    pub overhang_rear: f64,
}

/// The overhang a body has unless its config says otherwise \[m\]: a C-class car's
/// are 0.8–0.9 m, so 1 m admits every payload such a car can carry.
pub const DEFAULT_OVERHANG: f64 = 1.0;

pub(super) fn default_overhang() -> f64 {
    DEFAULT_OVERHANG
}

pub(super) fn is_default_overhang(v: &f64) -> bool {
    *v == DEFAULT_OVERHANG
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

impl BodySpec {
    /// `(a, b)` \[m\], checking that the geometry adds up.
    pub fn geometry(&self) -> Result<(f64, f64), ConfigError> {
        let a = chk("body", positive("a", self.a, "m"))?;
        match (self.b, self.wheelbase) {
            (None, None) => Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                "body.b",
                "(missing)",
                "give `b` (CG to rear axle) or `wheelbase`",
            ))),
            (Some(b), None) => Ok((a, chk("body", positive("b", b, "m"))?)),
            (None, Some(w)) => {
                let w = chk("body", positive("wheelbase", w, "m"))?;
                if w <= a {
                    return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                        "body.wheelbase",
                        w.to_string(),
                        format!("must exceed a = {a} m (the CG lies between the axles)"),
                    )));
                }
                Ok((a, w - a))
            }
            (Some(b), Some(w)) => {
                let b = chk("body", positive("b", b, "m"))?;
                let w = chk("body", positive("wheelbase", w, "m"))?;
                // 1 µm: far below any measured wheelbase, far above round-off of a + b.
                if (a + b - w).abs() > 1e-6 {
                    return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                        "body.wheelbase",
                        w.to_string(),
                        format!("does not add up: a + b = {a} + {b} = {} m", a + b),
                    )));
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
