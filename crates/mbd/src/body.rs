//! Bodies: sets of generalized coordinates with inertia.
//!
//! Every body gives the vertical position, vertical velocity and Jacobian row
//! (∂z/∂q) of any body-fixed point, its generalized accelerations from the
//! generalized forces (mass matrix and velocity terms included), its kinetic
//! energy and its gravitational potential energy. The model never writes an
//! equation of motion for a vehicle: it sums element forces through these rows.
//!
//! Coordinates (see `docs/conventions.md`): `z` is the height of the centre of
//! mass \[m\], `pitch` α \[rad\] is positive nose-up, `roll` φ \[rad\] is positive
//! left side up. A body-fixed point `(x, y)` (x forward, y left, in the plane
//! of the centre of mass) sits at height
//! `z + x·sin α + y·cos α·sin φ` with exact kinematics (the body pitches
//! first, then rolls about its pitched x axis) and `z + x·α + y·φ` with
//! small-angle kinematics.

use crate::error::{positive, ParamError};
use crate::trig::sin_cos;

/// How rotations map to point heights.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Kinematics {
    /// Exact rotation kinematics, with the configuration-dependent mass matrix
    /// and velocity terms that go with them.
    #[default]
    Exact,
    /// Linearised: `sin α ≈ α`, `cos α ≈ 1`; constant mass matrix, no velocity terms.
    SmallAngle,
}

/// The inertia and degrees of freedom of a body.
#[derive(Clone, Debug, PartialEq)]
pub enum Body {
    /// A point mass that moves vertically: 1 DOF (`z`). A wheel, a seat.
    PointMass {
        /// Mass \[kg\].
        mass: f64,
    },
    /// A rigid body that heaves and pitches: 2 DOF (`z`, `pitch`).
    Planar {
        /// Mass \[kg\].
        mass: f64,
        /// Pitch inertia about the centre of mass [kg·m²].
        i_yy: f64,
        /// Rotation kinematics.
        kinematics: Kinematics,
    },
    /// A rigid body that heaves, pitches and rolls (no yaw): 3 DOF (`z`, `pitch`, `roll`).
    Rigid {
        /// Mass \[kg\].
        mass: f64,
        /// Roll inertia about the centre of mass [kg·m²].
        i_xx: f64,
        /// Pitch inertia about the centre of mass [kg·m²].
        i_yy: f64,
        /// Yaw inertia about the centre of mass [kg·m²]; enters through roll–pitch coupling.
        i_zz: f64,
        /// Rotation kinematics.
        kinematics: Kinematics,
    },
}

/// Height, vertical velocity and Jacobian row of a body-fixed point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointState {
    /// Height \[m\].
    pub z: f64,
    /// Vertical velocity [m/s].
    pub z_dot: f64,
    /// ∂z/∂q for the body's coordinates (unused entries are zero).
    pub jac: [f64; 3],
}

/// A body's diagonal mass matrix and velocity terms with their partials (unused
/// entries zero): `m[i]` = M_ii, `h[i]`, `dm_dq[i][k]` = ∂M_ii/∂q_k,
/// `dh_dq[i][k]` = ∂h_i/∂q_k, `dh_dqd[i][k]` = ∂h_i/∂q̇_k.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inertia {
    /// Diagonal of the mass matrix [kg or kg·m²].
    pub m: [f64; 3],
    /// Velocity terms [N or N·m].
    pub h: [f64; 3],
    /// ∂M_ii/∂q_k.
    pub dm_dq: [[f64; 3]; 3],
    /// ∂h_i/∂q_k.
    pub dh_dq: [[f64; 3]; 3],
    /// ∂h_i/∂q̇_k.
    pub dh_dqd: [[f64; 3]; 3],
}

/// A body's `[sin α, cos α, sin φ, cos φ]` (see [`Body::trig`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trig(pub [f64; 4]);

impl Default for Trig {
    fn default() -> Self {
        Trig([0.0, 1.0, 0.0, 1.0])
    }
}

const NAMES_1: [&str; 1] = ["z"];
const NAMES_2: [&str; 2] = ["z", "pitch"];
const NAMES_3: [&str; 3] = ["z", "pitch", "roll"];

impl Body {
    /// Checks every parameter; called when the body is added to a model.
    pub fn validate(&self) -> Result<(), ParamError> {
        match *self {
            Body::PointMass { mass } => {
                positive("mass", mass, "kg")?;
            }
            Body::Planar { mass, i_yy, .. } => {
                positive("mass", mass, "kg")?;
                positive("i_yy", i_yy, "kg·m²")?;
            }
            Body::Rigid { mass, i_xx, i_yy, i_zz, .. } => {
                positive("mass", mass, "kg")?;
                positive("i_xx", i_xx, "kg·m²")?;
                positive("i_yy", i_yy, "kg·m²")?;
                positive("i_zz", i_zz, "kg·m²")?;
            }
        }
        Ok(())
    }

    /// Number of generalized coordinates.
    pub fn ndof(&self) -> usize {
        match self {
            Body::PointMass { .. } => 1,
            Body::Planar { .. } => 2,
            Body::Rigid { .. } => 3,
        }
    }

    /// Names of the generalized coordinates, in state order.
    pub fn dof_names(&self) -> &'static [&'static str] {
        match self {
            Body::PointMass { .. } => &NAMES_1,
            Body::Planar { .. } => &NAMES_2,
            Body::Rigid { .. } => &NAMES_3,
        }
    }

    /// Unit of generalized coordinate `i`.
    pub fn dof_unit(&self, i: usize) -> &'static str {
        if i == 0 {
            "m"
        } else {
            "rad"
        }
    }

    /// Mass \[kg\].
    pub fn mass(&self) -> f64 {
        match *self {
            Body::PointMass { mass } | Body::Planar { mass, .. } | Body::Rigid { mass, .. } => mass,
        }
    }

    /// Whether the body can carry a point at lateral offset `y` and longitudinal offset `x`.
    pub(crate) fn check_point(&self, x: f64, y: f64) -> Result<(), String> {
        if !x.is_finite() || !y.is_finite() {
            return Err("offsets must be finite".into());
        }
        match self {
            Body::PointMass { .. } if x != 0.0 || y != 0.0 => Err("a point mass has one point, at [0, 0]".into()),
            Body::Planar { .. } if y != 0.0 => Err("a planar body does not roll: its points lie at y = 0".into()),
            _ => Ok(()),
        }
    }

    /// Height, velocity and Jacobian row of body point `(x, y)` at coordinates
    /// `q` and velocities `qd` (slices of this body's length).
    #[inline]
    pub fn point(&self, x: f64, y: f64, q: &[f64], qd: &[f64]) -> PointState {
        self.point_with(&self.trig(q), x, y, q, qd)
    }

    /// The sines and cosines of the body's angles, computed once per evaluation and
    /// shared by all its points: `[sin α, cos α, sin φ, cos φ]` (exact kinematics) or
    /// `[α, 1, φ, 1]` (small angles); unused entries 0 and 1.
    #[inline]
    pub fn trig(&self, q: &[f64]) -> Trig {
        match self {
            Body::PointMass { .. } => Trig([0.0, 1.0, 0.0, 1.0]),
            Body::Planar { kinematics, .. } => match kinematics {
                Kinematics::Exact => {
                    let (s, c) = sin_cos(q[1]);
                    Trig([s, c, 0.0, 1.0])
                }
                Kinematics::SmallAngle => Trig([q[1], 1.0, 0.0, 1.0]),
            },
            Body::Rigid { kinematics, .. } => match kinematics {
                Kinematics::Exact => {
                    let (sa, ca) = sin_cos(q[1]);
                    let (sp, cp) = sin_cos(q[2]);
                    Trig([sa, ca, sp, cp])
                }
                Kinematics::SmallAngle => Trig([q[1], 1.0, q[2], 1.0]),
            },
        }
    }

    /// [`Body::point`] with the body's [`Body::trig`] already computed.
    #[inline(always)]
    pub fn point_with(&self, t: &Trig, x: f64, y: f64, q: &[f64], qd: &[f64]) -> PointState {
        let [sa, ca, sp, cp] = t.0;
        match self {
            Body::PointMass { .. } => PointState { z: q[0], z_dot: qd[0], jac: [1.0, 0.0, 0.0] },
            Body::Planar { .. } => {
                let j1 = x * ca;
                PointState { z: q[0] + x * sa, z_dot: qd[0] + j1 * qd[1], jac: [1.0, j1, 0.0] }
            }
            Body::Rigid { kinematics, .. } => {
                let (z, j1, j2) = match kinematics {
                    Kinematics::Exact => (q[0] + x * sa + y * ca * sp, x * ca - y * sa * sp, y * ca * cp),
                    Kinematics::SmallAngle => (q[0] + x * sa + y * sp, x, y),
                };
                PointState { z, z_dot: qd[0] + j1 * qd[1] + j2 * qd[2], jac: [1.0, j1, j2] }
            }
        }
    }

    /// Diagonal mass matrix, velocity terms and their partial derivatives at `(q, q̇)`.
    ///
    /// The exact rigid body has kinetic energy
    /// `½·(m·ż² + (I_yy·cos²φ + I_zz·sin²φ)·α̇² + I_xx·φ̇²)`; Lagrange's equations
    /// give the velocity terms `h_pitch = (I_zz − I_yy)·sin 2φ·φ̇·α̇` and
    /// `h_roll = −½·(I_zz − I_yy)·sin 2φ·α̇²`, so that `M·q̈ + h = Q − m·g·e_z`.
    /// Every body kind here has a diagonal mass matrix (products of inertia are zero).
    #[inline]
    pub fn inertia(&self, q: &[f64], qd: &[f64]) -> Inertia {
        let [_, _, sp, cp] = self.trig(q).0;
        let (m, h, dm) = self.mass_h(sp, cp, qd);
        let mut r = Inertia { m, h, ..Inertia::default() };
        if let Body::Rigid { i_yy, i_zz, kinematics: Kinematics::Exact, .. } = *self {
            let d2m = (i_zz - i_yy) * 2.0 * (cp * cp - sp * sp); // ∂²M_αα/∂φ²
            r.dm_dq[1][2] = dm;
            r.dh_dq[1][2] = d2m * qd[2] * qd[1];
            r.dh_dq[2][2] = -0.5 * d2m * qd[1] * qd[1];
            r.dh_dqd[1][1] = dm * qd[2];
            r.dh_dqd[1][2] = dm * qd[1];
            r.dh_dqd[2][1] = -dm * qd[1];
        }
        r
    }

    /// The mass diagonal, the velocity terms and ∂M_αα/∂φ from the roll angle's sine
    /// and cosine: the one place these formulas are written, shared by
    /// [`Body::inertia`] and the hot path [`Body::accelerations_with`].
    #[inline(always)]
    fn mass_h(&self, sp: f64, cp: f64, qd: &[f64]) -> ([f64; 3], [f64; 3], f64) {
        match *self {
            Body::PointMass { mass } => ([mass, 0.0, 0.0], [0.0; 3], 0.0),
            Body::Planar { mass, i_yy, .. } => ([mass, i_yy, 0.0], [0.0; 3], 0.0),
            Body::Rigid { mass, i_xx, i_yy, i_zz, kinematics } => match kinematics {
                Kinematics::Exact => {
                    let dm = (i_zz - i_yy) * 2.0 * sp * cp; // ∂M_αα/∂φ = (I_zz − I_yy)·sin 2φ
                    (
                        [mass, i_yy * cp * cp + i_zz * sp * sp, i_xx],
                        [0.0, dm * qd[2] * qd[1], -0.5 * dm * qd[1] * qd[1]],
                        dm,
                    )
                }
                Kinematics::SmallAngle => ([mass, i_yy, i_xx], [0.0; 3], 0.0),
            },
        }
    }

    /// Generalized accelerations from the generalized forces `f` (element forces
    /// only; gravity is added here): solves `M(q)·q̈ = f − M·g·e_z − h(q, q̇)`.
    #[inline]
    pub fn accelerations(&self, gravity: f64, q: &[f64], qd: &[f64], f: &[f64], qdd: &mut [f64]) {
        self.accelerations_with(&self.trig(q), gravity, qd, f, qdd);
    }

    /// [`Body::accelerations`] with the body's [`Body::trig`] already computed.
    #[inline(always)]
    pub fn accelerations_with(&self, t: &Trig, gravity: f64, qd: &[f64], f: &[f64], qdd: &mut [f64]) {
        let (m, h, _) = self.mass_h(t.0[2], t.0[3], qd);
        for (i, a) in qdd.iter_mut().enumerate() {
            *a = (f[i] - h[i]) / m[i];
        }
        qdd[0] -= gravity;
    }

    /// Second derivatives ∂²z/∂q∂q of the height of body point `(x, y)`.
    #[inline]
    pub fn point_hessian(&self, x: f64, y: f64, q: &[f64]) -> [[f64; 3]; 3] {
        let mut h = [[0.0; 3]; 3];
        match self {
            Body::Planar { kinematics: Kinematics::Exact, .. } => h[1][1] = -x * sin_cos(q[1]).0,
            Body::Rigid { kinematics: Kinematics::Exact, .. } => {
                let (sa, ca) = sin_cos(q[1]);
                let (sp, cp) = sin_cos(q[2]);
                h[1][1] = -x * sa - y * ca * sp;
                h[1][2] = -y * sa * cp;
                h[2][1] = h[1][2];
                h[2][2] = -y * ca * sp;
            }
            _ => {}
        }
        h
    }

    /// Kinetic energy \[J\]: `½·q̇ᵀ·M(q)·q̇`.
    pub fn kinetic_energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        let m = self.inertia(q, qd).m;
        0.5 * qd.iter().zip(m).map(|(v, m)| m * v * v).sum::<f64>()
    }

    /// Gravitational potential energy \[J\] relative to `z = 0`.
    pub fn gravity_energy(&self, gravity: f64, q: &[f64]) -> f64 {
        self.mass() * gravity * q[0]
    }
}
