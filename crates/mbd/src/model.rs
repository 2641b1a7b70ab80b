//! The model: flat, build-time lists that the one evaluation (`eval.rs`) walks, in the
//! way MuJoCo's `mjModel` is arrays that `mj_forward` walks. Immutable after the build
//! (`build.rs`); everything derived from a state lives in a [`Workspace`].
//!
//! State layout: `x = [q, q̇]`, with `q` the bodies' generalized coordinates in
//! the order the bodies were added (each body's coordinates in its
//! [`Body::dof_names`] order). The integrated coordinates are absolute — zero is
//! the free configuration where every `Origin::Free` element is at its free
//! length — and outputs subtract the static equilibrium.
//!
//! The lists, in the order an evaluation walks them:
//! - *anchor slots*, one `[z, ż]` each: every generalized coordinate, every point off
//!   its body's origin ([`PointDef`]; a point at a body's origin — every wheel — is its
//!   body's first coordinate and costs nothing), every road contact;
//! - *Jacobian slots*: the angle entries ∂z/∂q of the points off an origin (slot 0
//!   holds 1, slot 1 holds 0);
//! - *groups*: the elements that share one measure (a strut's spring, damper and bump
//!   stops), each measured once from its [`Term`]s, its members' forces summed and the
//!   sum scattered into the generalized forces ([`Scatter`]) once;
//! - *elements*: their [`Law`], scale, origin and offset.

use std::sync::OnceLock;

use crate::body::Body;
use crate::control::{Command, Controller};
use crate::element::{Anchor, ElementOptions, Origin};
use crate::ids::{BodyId, CommandId, ElementId};
use crate::law::Law;
use crate::road::Track;
use crate::workspace::Workspace;

/// A body of the model.
#[derive(Debug)]
pub struct BodyDef {
    /// Name (its coordinates are channels `<name>.<dof>`).
    pub name: String,
    /// Kind and inertia.
    pub body: Body,
    /// Offset of the body's first coordinate in `q`.
    pub offset: usize,
    /// Where the body's datum lies in its centre-of-mass frame `(x, y)` \[m\]: the
    /// fixed point of the body that positions given by a user are measured from (a car
    /// body's empty CG, which stays put when a payload moves the combined CG).
    pub datum: [f64; 2],
}

/// A body-fixed point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointDef {
    /// Its body.
    pub body: BodyId,
    /// Position from the body's centre of mass, forward \[m\].
    pub x: f64,
    /// Position from the body's centre of mass, left \[m\].
    pub y: f64,
    /// The body's first coordinate in `q`.
    pub offset: usize,
    /// Its anchor slot.
    pub anchor: usize,
    /// The Jacobian slots of ∂z/∂q for its body's coordinates (slot 0 for the first,
    /// slot 1 — zero — where the point does not move with the coordinate).
    pub slots: [usize; 3],
}

/// A road contact.
#[derive(Clone, Debug)]
pub struct ContactDef {
    /// Name (channels `road.<name>.z`, `.z_dot`).
    pub name: String,
    /// Index into [`Model::tracks`].
    pub track: usize,
    /// Station at t = 0 \[m\].
    pub x0: f64,
    /// Its anchor slot.
    pub anchor: usize,
}

/// A force element.
#[derive(Debug)]
pub struct ElementDef {
    /// Name (channels `<name>.deflection`, `.rate`, `.force`).
    pub name: String,
    /// Origin, load channel and scale.
    pub options: ElementOptions,
    /// The group whose measure it reads.
    pub group: usize,
    /// Its entry in the model's member list (its law, as the evaluation reads it).
    pub member: usize,
}

/// An element as its group's evaluation reads it: the members of a group lie side by
/// side, in element order.
#[derive(Debug)]
pub struct Member {
    /// Index of the element.
    pub element: usize,
    /// Its law.
    pub law: Law,
    /// Its scale ([`ElementOptions::scale`]).
    pub scale: f64,
    /// Subtracted from the measure before the law sees it \[m\] (see
    /// [`Model::extension_offset`]).
    pub e_ref: f64,
    /// Measured from static ([`Origin::Static`]): left out of the static solve.
    pub from_static: bool,
    /// Its command, for a commanded element: the law's force is multiplied by the
    /// command's actual value ([`crate::control`]).
    pub command: Option<usize>,
}

/// A commanded element's command.
#[derive(Clone, Debug, PartialEq)]
pub struct CommandDef {
    /// The element's name (channels `<name>.command`, `<name>.actual`).
    pub name: String,
    /// Index of the element.
    pub element: usize,
    /// Range, lag and what it drives.
    pub command: Command,
    /// The controller that sets it, if any (else it is set from outside:
    /// [`Model::set_command`]).
    pub controller: Option<usize>,
}

/// A controller as the model holds it.
#[derive(Debug)]
pub struct ControllerDef {
    /// Name, for reports and errors.
    pub name: String,
    /// Its rule.
    pub law: Box<dyn Controller>,
    /// Sample period \[s\]: it samples at `k·period`, `k = 0, 1, …`.
    pub period: f64,
    /// Its inputs: each `Σ coefficient·channel`, channels by index.
    pub inputs: Vec<Vec<(usize, f64)>>,
    /// The commands it sets, in the order its `update` writes them.
    pub commands: Vec<usize>,
    /// Its range of the workspace's controller memory.
    pub memory: (usize, usize),
}

/// A body-fixed point off its body's origin, as the evaluation reads it: the `k`-th
/// has anchor slot `ndof + k`.
#[derive(Clone, Debug, PartialEq)]
pub struct MovingPoint {
    /// Index of the point.
    pub point: usize,
    /// Index of its body, and a copy of it.
    pub body: usize,
    /// The body (its kind and kinematics).
    pub kind: Body,
    /// The body's first coordinate in `q`.
    pub offset: usize,
    /// Position from the body's centre of mass, forward and left \[m\].
    pub x: f64,
    /// Position from the body's centre of mass, left \[m\].
    pub y: f64,
    /// The Jacobian slots of ∂z/∂q for the body's second and third coordinates.
    pub slots: [usize; 2],
}

/// One term `c·z(anchor)` of a group's measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Term {
    /// Anchor slot.
    pub anchor: usize,
    /// Coefficient \[-\].
    pub coeff: f64,
    /// What the slot is (a body point or a road contact; never the ground, whose
    /// terms are dropped at the build).
    pub at: Anchor,
}

/// `gen[dof] += f_group · c · jac[slot]`: one entry of a group's generalized force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scatter {
    /// Index into `q`.
    pub dof: usize,
    /// Jacobian slot.
    pub slot: usize,
    /// The term's coefficient.
    pub coeff: f64,
}

/// Elements sharing one measure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Group {
    /// Range into the model's terms.
    pub terms: (usize, usize),
    /// Range into the model's member list.
    pub members: (usize, usize),
    /// Range into the model's scatter entries.
    pub scatter: (usize, usize),
    /// A measure of two terms (every strut and tire), `(anchor, coeff)` each, kept
    /// inline: the evaluation reads them without walking the term list.
    pub pair: Option<[(usize, f64); 2]>,
}

/// A generalized coordinate held at a given value by the static solve (the design
/// position), with the `Origin::Installed` elements' offsets solved instead.
#[derive(Clone, Debug, PartialEq)]
pub struct Pin {
    /// Index into `q`.
    pub coord: usize,
    /// `<body>.<dof>`.
    pub name: String,
    /// The coordinate's static value [m or rad].
    pub value: f64,
}

/// A linear condition on static element forces, `Σ cᵢ·F_static(elementᵢ) = value`
/// \[N\], that closes a design-position solve whose pins leave installed lengths free
/// (four corner springs hold three body coordinates; the fourth condition is a tie).
#[derive(Clone, Debug, PartialEq)]
pub struct Tie {
    /// Name, for reports and errors.
    pub name: String,
    /// `(element, coefficient)`.
    pub terms: Vec<(ElementId, f64)>,
    /// Right-hand side \[N\].
    pub value: f64,
}

/// Which of an element's channels ([`Model::element_channel`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ElementChannel {
    /// Extension from static \[m\].
    Deflection,
    /// Extension rate \[m/s\].
    Rate,
    /// Force change from static \[N\].
    Force,
    /// Total force \[N\] (elements with a load channel: tires).
    Load,
}

/// What a channel measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Time.
    Time,
    /// Coordinate `dof` of a body: deviation from static (0), velocity (1), acceleration (2).
    Body {
        /// Index into `q`.
        coord: usize,
        /// Derivative order.
        order: u8,
    },
    /// Road height (0) or vertical velocity (1) under a contact.
    Road {
        /// Contact index.
        contact: usize,
        /// Derivative order.
        order: u8,
    },
    /// Element deflection from static \[m\].
    Deflection(usize),
    /// Element rate [m/s].
    Rate(usize),
    /// Element force deviation from static \[N\].
    Force(usize),
    /// Element total force \[N\].
    Load(usize),
    /// A command's held value (what the controller last asked for).
    Command(usize),
    /// A command's actual value (after the valve's or actuator's lag).
    Actual(usize),
}

/// One output channel.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// Name, e.g. `body.pitch_dot`.
    pub name: String,
    /// SI unit.
    pub unit: &'static str,
    /// Meaning and sign convention.
    pub description: String,
    /// What is measured.
    pub quantity: Quantity,
}

/// The right-hand side as code generated for one model (`jounce-jit`), which
/// [`Model::rhs`] runs once installed ([`Model::install_compiled`]).
///
/// An implementation computes exactly what the model's evaluation computes — `ẋ` into
/// `dx` and the generalized element forces into `gen` — bitwise, and must not
/// allocate or panic on the sizes of the model it was made from. It is called with
/// the model it was installed in; it must check that this is the model it was made
/// from (by [`Model::id`]) before it runs code that relies on it.
pub trait CompiledRhs: Send + Sync + std::fmt::Debug {
    /// `ẋ = f(t, x)` at time `t` \[s\], road pieces chosen at `t_branch` \[s\].
    ///
    /// `memo` is the workspace's scratch for values that depend on the times only (the
    /// roads'), [`road_memo_len`] long; the code may keep them there and read them back
    /// at the same times, so a workspace must be its model's ([`Model::rhs`] checks).
    #[allow(clippy::too_many_arguments)]
    fn rhs(&self, model: &Model, t: f64, t_branch: f64, x: &[f64], dx: &mut [f64], gen: &mut [f64], memo: &mut [f64]);

    /// Which machine code runs: models whose parameters differ but whose structure is
    /// the same share one compiled function (`jounce-jit` compiles once per structure),
    /// and give the same id here.
    fn code_id(&self) -> usize;

    /// What [`Model::outputs`] reads of an evaluation at `(t, x)`: `ẋ` into `dx`, the
    /// generalized forces into `gen`, each element's `[extension, rate, force]` (as the
    /// evaluation's records hold them) into `fields`, each contact's `[height, rate]`
    /// into `roads`; bitwise the evaluation's, under the same rules as [`CompiledRhs::rhs`].
    #[allow(clippy::too_many_arguments)]
    fn outputs(
        &self,
        model: &Model,
        t: f64,
        t_branch: f64,
        x: &[f64],
        dx: &mut [f64],
        gen: &mut [f64],
        memo: &mut [f64],
        fields: &mut [[f64; 3]],
        roads: &mut [[f64; 2]],
    );

    /// One classical RK4 step in place, by code of its own, bitwise the stages
    /// `jounce_solvers::Rk4Stepper` runs with [`CompiledRhs::rhs`] (the same right-hand
    /// sides, the same sums in the same order): `times` is `[½h, h, h/6, t, t + ½h, t + h]` and the
    /// three stage times' branch times, as the stepper computes them; `k` holds `k1`,
    /// `k2`, `k3`, `k4` and the stage state, `x.len()` each, `k1` already there when
    /// `k1_given`. Returns whether it stepped: code without a step of its own (the
    /// default) leaves everything untouched and the stepper runs the stages.
    #[allow(clippy::too_many_arguments)]
    fn rk4_step(
        &self,
        _model: &Model,
        _times: &[f64; RK4_TIMES],
        _k1_given: bool,
        _x: &mut [f64],
        _k: &mut [f64],
        _gen: &mut [f64],
        _memo: &mut [f64],
    ) -> bool {
        false
    }
}

/// The times an RK4 step hands [`CompiledRhs::rk4_step`]: `½h, h, h/6`, the three stage
/// times and their branch times.
pub const RK4_TIMES: usize = 9;

/// The length of a workspace's road memo for compiled code ([`CompiledRhs::rhs`]): a
/// head of [`ROAD_MEMO_HEAD`] slots (a flag, two times and the branch stations' classes,
/// which the code keeps; the model's id, which it never writes), and two values a
/// contact.
pub fn road_memo_len(model: &Model) -> usize {
    ROAD_MEMO_HEAD + 2 * model.contacts.len()
}

/// The slots of a road memo before the contacts' values ([`road_memo_len`]).
pub const ROAD_MEMO_HEAD: usize = 5;

/// The memo slot holding its model's id, as the bits of an `f64`: a memo names the
/// model whose roads it holds, so one handed to another model's workspace is refused
/// ([`Model::adopt_memo`]).
const MEMO_OWNER: usize = 4;

/// An immutable, validated model at static equilibrium.
#[derive(Debug)]
pub struct Model {
    pub(crate) id: u64,
    pub(crate) gravity: f64,
    pub(crate) speed: f64,
    pub(crate) ndof: usize,
    pub(crate) bodies: Vec<BodyDef>,
    /// Bodies with angles (their sines are computed once per evaluation).
    pub(crate) rotating: Vec<usize>,
    pub(crate) points: Vec<PointDef>,
    /// The points off their body's origin, the only ones with work to do.
    pub(crate) moving: Vec<MovingPoint>,
    pub(crate) tracks: Vec<Track>,
    pub(crate) contacts: Vec<ContactDef>,
    pub(crate) elements: Vec<ElementDef>,
    pub(crate) groups: Vec<Group>,
    pub(crate) terms: Vec<Term>,
    pub(crate) members: Vec<Member>,
    pub(crate) scatter: Vec<Scatter>,
    pub(crate) n_anchors: usize,
    pub(crate) n_jac: usize,
    pub(crate) q_static: Vec<f64>,
    pub(crate) e_static: Vec<f64>,
    pub(crate) f_static: Vec<f64>,
    pub(crate) breakpoint_times: Vec<f64>,
    pub(crate) channels: Vec<Channel>,
    /// Coordinates held by the static solve (the design position).
    pub(crate) pins: Vec<Pin>,
    /// Conditions on static forces that close the design-position solve.
    pub(crate) ties: Vec<Tie>,
    /// Commands of the commanded elements.
    pub(crate) commands: Vec<CommandDef>,
    /// Controllers.
    pub(crate) controllers: Vec<ControllerDef>,
    /// The controllers' distinct sample periods \[s\], ascending.
    pub(crate) sample_periods: Vec<f64>,
    /// Generated code, once installed.
    pub(crate) compiled: OnceLock<Box<dyn CompiledRhs>>,
}

impl Model {
    /// A number no other model built in this process has: what generated code checks
    /// that it runs on the model it was made from.
    pub fn id(&self) -> u64 {
        self.id
    }

    /// Number of generalized coordinates.
    pub fn ndof(&self) -> usize {
        self.ndof
    }

    /// Length of the state vector `[q, q̇]`.
    pub fn nstates(&self) -> usize {
        2 * self.ndof
    }

    /// Gravity [m/s²].
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// Road speed [m/s].
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// A fresh workspace for this model, its commands held at their initial values
    /// and its controllers' first samples due at t = 0.
    pub fn workspace(&self) -> Workspace {
        let mut ws = Workspace::new(
            self.ndof,
            self.bodies.len(),
            self.points.len(),
            self.n_anchors,
            self.n_jac,
            self.elements.len(),
            self.contacts.len(),
        );
        ws.owner = self.id;
        ws.road_memo = vec![0.0; road_memo_len(self)];
        ws.road_memo[MEMO_OWNER] = f64::from_bits(self.id);
        ws.held = self.commands.iter().map(|c| [c.command.initial, c.command.initial, 0.0]).collect();
        ws.actual = self.commands.iter().map(|c| c.command.initial).collect();
        ws.memory = vec![0.0; self.controllers.last().map_or(0, |c| c.memory.1)];
        ws.next_sample = vec![0; self.controllers.len()];
        if !self.controllers.is_empty() {
            ws.row = vec![0.0; self.channels.len()];
            ws.sensed = vec![0.0; self.controllers.iter().map(|c| c.inputs.len()).max().unwrap_or(0)];
            ws.commanded = vec![0.0; self.controllers.iter().map(|c| c.commands.len()).max().unwrap_or(0)];
        }
        ws
    }

    /// The commands of the commanded elements.
    pub fn commands(&self) -> &[CommandDef] {
        &self.commands
    }

    /// Looks a command up by its element's name.
    pub fn command_by_name(&self, name: &str) -> Option<CommandId> {
        self.commands.iter().position(|c| c.name == name).map(CommandId)
    }

    /// The controllers.
    pub fn controllers(&self) -> &[ControllerDef] {
        &self.controllers
    }

    /// The controllers' distinct sample periods \[s\]: every `k·period` is a breakpoint
    /// of a run, where the solver stops and asks the model to sample
    /// ([`Model::sample`](Model::sample)).
    pub fn sample_periods(&self) -> &[f64] {
        &self.sample_periods
    }

    /// The static-equilibrium state (at rest), absolute coordinates.
    pub fn static_state(&self) -> Vec<f64> {
        let mut x = self.q_static.clone();
        x.resize(2 * self.ndof, 0.0);
        x
    }

    /// Static generalized coordinates (absolute).
    pub fn q_static(&self) -> &[f64] {
        &self.q_static
    }

    /// Times \[s\] after 0 when some contact crosses a road breakpoint, ascending.
    pub fn breakpoint_times(&self) -> &[f64] {
        &self.breakpoint_times
    }

    /// Bodies with their names.
    pub fn bodies(&self) -> impl Iterator<Item = (BodyId, &str, &Body)> {
        self.bodies.iter().enumerate().map(|(i, b)| (BodyId(i), b.name.as_str(), &b.body))
    }

    /// The body of an id this model gave out (`body_by_name`, a builder's handle).
    pub fn body(&self, body: BodyId) -> &Body {
        &self.bodies[body.0].body
    }

    /// Offset of `body`'s first coordinate in `q`.
    pub fn body_offset(&self, body: BodyId) -> usize {
        self.bodies[body.0].offset
    }

    /// Where `body`'s datum lies in its centre-of-mass frame `(x, y)` \[m\]
    /// ([`ModelBuilder::datum`](crate::ModelBuilder::datum); the origin unless set): a point
    /// given from the datum at `(x, y)` is the body point `(x + datum[0], y + datum[1])`.
    pub fn datum(&self, body: BodyId) -> [f64; 2] {
        self.bodies[body.0].datum
    }

    /// The name of a body this model gave out.
    pub fn body_name(&self, body: BodyId) -> &str {
        &self.bodies[body.0].name
    }

    /// The name of an element this model gave out.
    pub fn element_name(&self, element: ElementId) -> &str {
        &self.elements[element.0].name
    }

    /// Looks a body up by name.
    pub fn body_by_name(&self, name: &str) -> Option<BodyId> {
        self.bodies.iter().position(|b| b.name == name).map(BodyId)
    }

    /// Element names, in order.
    pub fn element_names(&self) -> impl Iterator<Item = (ElementId, &str)> {
        self.elements.iter().enumerate().map(|(i, e)| (ElementId(i), e.name.as_str()))
    }

    /// Looks an element up by name.
    pub fn element_by_name(&self, name: &str) -> Option<ElementId> {
        self.elements.iter().position(|e| e.name == name).map(ElementId)
    }

    /// The law of an element (without its scale: see [`Model::law_eval`]).
    pub fn law(&self, element: ElementId) -> &Law {
        &self.members[self.elements[element.0].member].law
    }

    /// Extension of an element at static equilibrium, as its law sees it \[m\]
    /// (for a spring: from its free length, negative when compressed).
    pub fn static_extension(&self, element: ElementId) -> f64 {
        self.e_static[element.0]
    }

    /// Force of an element at static equilibrium \[N\] (its preload).
    pub fn static_force(&self, element: ElementId) -> f64 {
        self.f_static[element.0]
    }

    /// Where an element's extension is measured from \[m\]: the value of its measure
    /// (e.g. strut top minus wheel centre, in absolute coordinates) at which its law
    /// sees zero extension — a spring's free length, in the measure's coordinates. Zero
    /// for [`Origin::Free`]; the static measure for [`Origin::Static`]; solved by the
    /// design-position solve for [`Origin::Installed`].
    pub fn extension_offset(&self, element: ElementId) -> f64 {
        self.members[self.elements[element.0].member].e_ref
    }

    /// How an element's extension is measured.
    pub fn origin(&self, element: ElementId) -> Origin {
        self.elements[element.0].options.origin
    }

    /// The coordinates held at static equilibrium (the design position); empty when
    /// gravity alone sets the static state.
    pub fn pins(&self) -> &[Pin] {
        &self.pins
    }

    /// The conditions on static forces of the design-position solve.
    pub fn ties(&self) -> &[Tie] {
        &self.ties
    }

    /// Every output channel, in row order (the first is `t`).
    pub fn channels(&self) -> &[Channel] {
        &self.channels
    }

    /// Index of a channel by name.
    pub fn channel_index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c.name == name)
    }

    /// The output column of `quantity`, or `None` where the model does not record it
    /// (an element's total force without a load channel).
    pub fn channel_of(&self, quantity: Quantity) -> Option<usize> {
        self.channels.iter().position(|c| c.quantity == quantity)
    }

    /// The output column of element `element`'s `what`: the typed way to a channel for
    /// a consumer holding the element's handle (names are for people and files).
    pub fn element_channel(&self, element: ElementId, what: ElementChannel) -> Option<usize> {
        let i = element.0;
        self.channel_of(match what {
            ElementChannel::Deflection => Quantity::Deflection(i),
            ElementChannel::Rate => Quantity::Rate(i),
            ElementChannel::Force => Quantity::Force(i),
            ElementChannel::Load => Quantity::Load(i),
        })
    }

    /// The output column of body `body`'s coordinate `dof` (0 = z, then pitch, roll as the
    /// body has them), derivative `order` (0 deviation from static, 1 velocity,
    /// 2 acceleration); `None` for a coordinate the body does not have.
    pub fn body_channel(&self, body: BodyId, dof: usize, order: u8) -> Option<usize> {
        if dof >= self.body(body).ndof() || order > 2 {
            return None;
        }
        self.channel_of(Quantity::Body { coord: self.body_offset(body) + dof, order })
    }

    /// Total weight of all bodies \[N\].
    pub fn weight(&self) -> f64 {
        self.bodies.iter().map(|b| b.body.mass() * self.gravity).sum()
    }

    /// Number of road contacts.
    pub fn ncontacts(&self) -> usize {
        self.contacts.len()
    }

    /// Delay of each contact behind the first station \[s\]: contact `c` sees at time `t`
    /// the road the station x = 0 saw at `t − delay` (`−x0 / speed`).
    pub fn contact_delays(&self) -> Vec<f64> {
        self.contacts.iter().map(|c| if self.speed > 0.0 { -c.x0 / self.speed } else { 0.0 }).collect()
    }

    /// Sets the solver interval `[t0, t1]`: road pieces are then chosen by the
    /// interval's midpoint, so stages on a breakpoint see the interval's own piece.
    #[inline]
    pub fn set_segment(&self, ws: &mut Workspace, t0: f64, t1: f64) {
        ws.branch_mid = 0.5 * (t0 + t1);
        ws.in_segment = true;
    }

    /// What compiled code keeps in `ws` of the roads at the last times it evaluated
    /// ([`CompiledRhs::rhs`]'s memo, keyed by the times): a second workspace of this
    /// model evaluating at one of those times may start from it ([`Model::adopt_memo`]).
    pub fn road_memo<'w>(&self, ws: &'w Workspace) -> &'w [f64] {
        &ws.road_memo
    }

    /// Starts `ws`'s road memo from another workspace's ([`Model::road_memo`]): an output
    /// row's workspace reading what the solver's last stage computed at the row's time.
    /// The memo is keyed by the times' bits, so this changes no result, only what is
    /// computed again. A memo that is not this model's (it names its model) is ignored:
    /// another design of the same structure has other roads at the same times.
    pub fn adopt_memo(&self, ws: &mut Workspace, from: &[f64]) {
        let ours = from.len() == ws.road_memo.len() && from.get(MEMO_OWNER).map(|v| v.to_bits()) == Some(self.id);
        if ws.owner == self.id && ours {
            ws.road_memo.copy_from_slice(from);
        }
    }

    /// Clears the solver interval.
    pub fn clear_segment(&self, ws: &mut Workspace) {
        ws.branch_mid = 0.0;
        ws.in_segment = false;
    }

    /// Generalized accelerations of the last [`Model::evaluate`](Model::evaluate).
    pub fn accelerations<'w>(&self, ws: &'w Workspace) -> &'w [f64] {
        &ws.qdd
    }

    /// Generalized element forces (gravity excluded) of the last evaluation.
    pub fn generalized_forces<'w>(&self, ws: &'w Workspace) -> &'w [f64] {
        &ws.gen_force
    }

    /// Installs generated code for [`Model::rhs`](Model::rhs) (once; `jounce-jit` does it);
    /// whether it was installed (`false` if code is installed already).
    pub fn install_compiled(&self, code: Box<dyn CompiledRhs>) -> bool {
        self.compiled.set(code).is_ok()
    }

    /// The installed generated code, if any.
    pub fn compiled_rhs(&self) -> Option<&dyn CompiledRhs> {
        self.compiled.get().map(|c| c.as_ref())
    }

    /// Whether [`Model::rhs`](Model::rhs) runs generated code.
    pub fn rhs_is_compiled(&self) -> bool {
        self.compiled.get().is_some()
    }

    // The flat lists, for code generators (`jounce-jit`) and audits.

    /// Every body.
    pub fn body_defs(&self) -> &[BodyDef] {
        &self.bodies
    }

    /// Every body-fixed point.
    pub fn points(&self) -> &[PointDef] {
        &self.points
    }

    /// The points off their body's origin.
    pub fn moving_points(&self) -> &[MovingPoint] {
        &self.moving
    }

    /// Every road track.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// Every road contact.
    pub fn contacts(&self) -> &[ContactDef] {
        &self.contacts
    }

    /// Refuses a run to `t_end` \[s\] that leaves a sampled road ([`Model::road_gap`]) or
    /// never meets an uneven part of a road that has one (the car would stand or roll on
    /// a level road, and every metric would be zero): the message every command gives.
    pub fn check_road(&self, t_end: f64) -> Result<(), String> {
        if let Some(gap) = self.road_gap(t_end) {
            return Err(gap.to_string());
        }
        let mut met = false;
        let mut unmet = vec![];
        for c in &self.contacts {
            if let Some((a, b)) = self.tracks[c.track].profile().uneven() {
                let (from, to) = (c.x0, c.x0 + self.speed * t_end);
                if to >= a && from <= b {
                    met = true;
                } else {
                    unmet.push(format!(
                        "`{}` covers {from:.3} to {to:.3} m, its road is uneven from {a} to {b} m",
                        c.name
                    ));
                }
            }
        }
        if !met && !unmet.is_empty() {
            return Err(format!(
                "no contact meets the uneven part of its road by t_end = {t_end} s at {:.1} km/h ({}): the car would \
                 run on a level road and every metric would be zero; move the road's start, or run longer or faster",
                self.speed * 3.6,
                unmet.join("; ")
            ));
        }
        Ok(())
    }

    /// The first contact that leaves its sampled road during a run to `t_end` \[s\]: the
    /// track's front contact is not on the road at t = 0 (the others, behind it, may
    /// start on the level lead-in before the first station and come onto the road as
    /// the car moves, as the rear axle does on a road that starts under the front one),
    /// or a contact reaches past its last station (beyond it the profile is flat, which
    /// no run should silently be).
    pub fn road_gap<'a>(&'a self, t_end: f64) -> Option<RoadGap<'a>> {
        self.contacts.iter().find_map(|c| {
            let (first, last) = self.tracks[c.track].profile().extent()?;
            let front = self
                .contacts
                .iter()
                .filter(|o| o.track == c.track)
                .max_by(|a, b| a.x0.total_cmp(&b.x0))
                .expect("the contact itself is on its track");
            let (from, to) = (c.x0, c.x0 + self.speed * t_end);
            let gap = |contact: &'a ContactDef, from| RoadGap {
                contact: &contact.name,
                first,
                last,
                from,
                to,
                t_end,
                speed: self.speed,
            };
            if front.x0 < first {
                Some(gap(front, front.x0))
            } else if to > last {
                // The speed is never negative, so a contact that starts past the end
                // (from > last) reaches past it too.
                Some(gap(c, from))
            } else {
                None
            }
        })
    }

    /// Every element.
    pub fn elements(&self) -> &[ElementDef] {
        &self.elements
    }

    /// Every group of elements sharing a measure, in evaluation order.
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }

    /// The terms of a group's measure.
    pub fn group_terms(&self, g: &Group) -> &[Term] {
        &self.terms[g.terms.0..g.terms.1]
    }

    /// The elements of a group, in element order.
    pub fn group_members(&self, g: &Group) -> &[Member] {
        &self.members[g.members.0..g.members.1]
    }

    /// The law of entry `i` of the member list (what [`Model::group_members`] slices).
    pub fn law_of_member(&self, i: usize) -> &Law {
        &self.members[i].law
    }

    /// The scatter entries of a group.
    pub fn group_scatter(&self, g: &Group) -> &[Scatter] {
        &self.scatter[g.scatter.0..g.scatter.1]
    }

    /// Number of anchor slots (coordinates, points off an origin, contacts).
    pub fn n_anchors(&self) -> usize {
        self.n_anchors
    }

    /// Number of Jacobian slots (slot 0 holds 1, slot 1 holds 0).
    pub fn n_jacobian_slots(&self) -> usize {
        self.n_jac
    }
}

/// Energy bookkeeping of a state:
/// `d/dt (kinetic + gravity + elastic) = road_power − dissipation + actuator_power`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// Kinetic energy of all bodies \[J\].
    pub kinetic: f64,
    /// Gravitational potential energy relative to `q = 0` \[J\].
    pub gravity: f64,
    /// Potential energy stored in all elements \[J\].
    pub elastic: f64,
    /// Power dissipated by all elements \[W\] (≥ 0).
    pub dissipation: f64,
    /// Power the road does on the vehicle \[W\].
    pub road_power: f64,
    /// Power the force actuators put in, `Σ f·v` \[W\] (either sign).
    pub actuator_power: f64,
}

impl Energy {
    /// Kinetic + gravitational + elastic \[J\].
    pub fn total(&self) -> f64 {
        self.kinetic + self.gravity + self.elastic
    }
}

/// A contact that leaves its sampled road during a run ([`Model::road_gap`]); its
/// `Display` is the refusal every command gives, saying how to mend it.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadGap<'a> {
    /// The contact.
    pub contact: &'a str,
    /// The road's first and last stations \[m\].
    pub first: f64,
    /// See `first` \[m\].
    pub last: f64,
    /// The contact's station at t = 0 and at `t_end` \[m\].
    pub from: f64,
    /// See `from` \[m\].
    pub to: f64,
    /// The run's end \[s\].
    pub t_end: f64,
    /// The car's speed \[m/s\].
    pub speed: f64,
}

impl std::fmt::Display for RoadGap<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let RoadGap { contact, first, last, from, to, t_end, speed } = *self;
        let road = format!("the sampled road under contact `{contact}` runs from station {first} m to {last} m");
        if from < first {
            return write!(
                f,
                "{road}, but the contact, the car's front one on it, starts at {from:.3} m: the car would run on a \
                 level road until it reached the road; give stations from {from:.3} m or less (the front axle \
                 stands at x = 0 at t = 0)"
            );
        }
        if from > last {
            return write!(
                f,
                "{road}, but the contact starts at {from:.3} m, past its end: the car never runs on it; give \
                 stations that cover the car (the front axle stands at x = 0 at t = 0)"
            );
        }
        write!(
            f,
            "{road}, but the run reaches {to:.3} m by t_end = {t_end} s ({:.1} km/h): give a longer road or a \
             shorter t_end (at most {:.4} s)",
            speed * 3.6,
            t_end + (last - to) / speed
        )
    }
}
