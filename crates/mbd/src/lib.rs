//! # jounce-mbd — the generic vertical multibody core
//!
//! Bodies ([`Body`]) carry generalized coordinates and inertia; force elements
//! join anchors (body points, road contacts, the ground) through a [`Measure`]
//! and compute their force with a [`ForceLaw`]; road contacts read a [`Profile`]
//! at a station that moves at constant speed. A [`ModelBuilder`] validates all
//! of it, solves the static equilibrium under gravity and returns an immutable
//! [`Model`]. The state holds only integrated variables; a [`Workspace`] holds
//! everything derived, so [`Model::rhs`] neither allocates nor fails.
//!
//! No vehicle appears here: the quarter, half and full car are assembled from
//! these parts in `jounce-vehicles`.

pub mod body;
mod build;
pub mod channels;
pub mod control;
pub mod element;
mod equilibrium;
pub mod error;
mod eval;
pub mod ids;
mod jacobian;
pub mod law;
pub mod model;
pub mod pchip;
pub mod road;
mod sampling;
pub mod trig;
mod workspace;

pub use body::{Body, Inertia, Kinematics, PointState, Trig};
pub use build::ModelBuilder;
pub use control::{ActiveSkyhook, Actuation, Command, Controller, SemiActive, SemiActiveRule};
pub use element::{Anchor, ElementOptions, Measure, Origin};
pub use error::{BuildError, ParamError};
pub use ids::{BodyId, CommandId, ContactId, ElementId, PointId, TrackId};
pub use law::{
    Bumper, BumperSide, ConstantForce, Damper, DamperShape, ForceLaw, Law, LawEval, LinearSpring, PositionDamper,
    Schedule, TableDamper, TableSpring, Tire,
};
pub use model::{
    road_memo_len, BodyDef, Channel, CommandDef, CompiledRhs, ContactDef, ControllerDef, ElementChannel, ElementDef,
    Energy, Group, Model, Pin, PointDef, Quantity, RoadGap, Scatter, Term, Tie, RK4_TIMES, ROAD_MEMO_HEAD,
};
pub use road::{Profile, Track};
pub use sampling::DiscreteState;
pub use workspace::Workspace;
