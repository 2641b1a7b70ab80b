//! The right-hand side compiled to a tape: the model's evaluation with every
//! decision that depends only on the model taken once, when it is built.
//!
//! [`Model::evaluate`](crate::Model::evaluate) walks bodies, points, contacts, element
//! groups and laws through the model's own data: each point asks its body's kind, each
//! term whether it is a point or a road, each element whether its law is built in and
//! scaled. Those answers never change after the build, yet the walk pays for them at
//! every call; for the bicycle that walk cost three times a hand-written right-hand
//! side (docs/performance.md). The tape asks them once and keeps flat lists of the
//! work that is left:
//!
//! - *anchors*: one `(z, ż)` slot per generalized coordinate, per point that is not a
//!   body's reference point, and per road contact. A point at a body's origin (every
//!   wheel) needs no work at all: its slot is its coordinate's.
//! - *terms*: `(anchor, coefficient)`, so a measure reads points and roads alike.
//! - *laws* with their constants unpacked (no `Box`, no nested `match`); laws other
//!   than jounce's own, and tables, go through the element as before.
//! - *scatter* entries `(dof, Jacobian slot, coefficient)`: the generalized force of a
//!   group is `f·c·∂z/∂q` for each coordinate its points move.
//!
//! Every floating-point operation is the one the general evaluation makes, in the
//! same order, so the two agree bitwise (up to the sign of a zero, where a point at a
//! body's origin skips adding `0·sin α`); `Model::rhs_reference` keeps the general
//! evaluation as the tape's oracle and a test compares them on every layout.
//!
//! On request (`Model::compile_rhs`) the tape is translated to machine code
//! (`tape_jit.rs`); the interpreted tape (`Model::rhs_interpreted`) is then that code's
//! oracle, with the same bitwise test.

use std::f64::consts::PI;

#[path = "tape_jit.rs"]
mod jit;

use crate::body::{Body, Kinematics};
use crate::element::Term;
use crate::law::{BuiltinLaw, DamperShape};
use crate::model::{Kernel, Model};
use crate::road::Profile;

/// Jacobian slot 0 always holds 1.0 (`∂z/∂z` of every point).
const ONE: usize = 0;

#[derive(Clone, Copy, Debug)]
enum Angles {
    /// Exact pitch from coordinate `dof`.
    Pitch { body: usize, dof: usize },
    /// Exact pitch and roll from `dof`, `dof + 1`.
    PitchRoll { body: usize, dof: usize },
    /// Small angles: the "sines" are the angles, the "cosines" 1.
    Small { body: usize, dof: usize, ndof: usize },
}

#[derive(Clone, Copy, Debug)]
enum Point {
    /// On a planar body: `z = q₀ + x·sin α`, `∂z/∂α = x·cos α`.
    Planar { anchor: usize, body: usize, dof: usize, x: f64, j1: usize },
    /// On a rigid body (exact or small-angle kinematics).
    Rigid { anchor: usize, body: usize, dof: usize, x: f64, y: f64, exact: bool, j1: usize, j2: usize },
}

#[derive(Clone, Copy, Debug)]
enum Road {
    Flat,
    /// `k = 2π/λ` and `a·k` as `Profile::eval` computes them.
    Sine {
        amplitude: f64,
        k: f64,
        ak: f64,
        start: f64,
    },
    /// Any other profile, evaluated by the profile itself.
    Other(usize),
}

#[derive(Clone, Copy, Debug)]
struct Contact {
    x0: f64,
    road: Road,
    anchor: usize,
}

#[derive(Clone, Copy, Debug)]
enum Law {
    Linear {
        k: f64,
    },
    DamperLinear {
        compression: f64,
        rebound: f64,
    },
    DamperQuadratic {
        compression: f64,
        rebound: f64,
    },
    /// `k·max(−e − gap, 0)`.
    BumperJounce {
        gap: f64,
        k: f64,
    },
    /// `−k·max(e − gap, 0)`.
    BumperRebound {
        gap: f64,
        k: f64,
    },
    Tire {
        k: f64,
        c: f64,
    },
    /// Through the element (tables, laws of your own).
    Element(usize),
}

#[derive(Clone, Copy, Debug)]
struct LawOp {
    /// The group whose measure the law reads and whose force it adds to.
    group: usize,
    /// The group's first law: it sets the group's force instead of adding (`0 + f` is
    /// `f`).
    first: bool,
    /// Scale of a built-in law (1 when unscaled; `1·f` is `f` exactly).
    factor: f64,
    e_ref: f64,
    law: Law,
}

#[derive(Clone, Copy, Debug)]
enum Accel {
    Point {
        dof: usize,
        m: f64,
    },
    Planar {
        dof: usize,
        m: f64,
        i: f64,
    },
    /// Through the body (its mass matrix depends on roll).
    Body(usize),
}

/// A strut's laws fused into one: a linear spring, a damper and the two bump stops,
/// each optional, in that order (the order a strut is assembled in). An absent law
/// has a zero coefficient and adds ±0, which leaves the sum unchanged; a present
/// one is the same arithmetic as its own [`LawOp`].
#[derive(Clone, Copy, Debug)]
struct Strut {
    group: usize,
    /// Spring: factor, stiffness [N/m], e_ref \[m\].
    spring: [f64; 3],
    /// Damper: factor, compression and rebound coefficients; `quadratic` picks the law.
    damper: [f64; 3],
    quadratic: bool,
    /// Jounce stop: factor, gap \[m\], stiffness [N/m], e_ref \[m\].
    jounce: [f64; 4],
    /// Rebound stop: factor, gap \[m\], stiffness [N/m], e_ref \[m\].
    rebound: [f64; 4],
}

impl Strut {
    /// The fused law of `laws` (one group's, in order), if they fit the pattern and
    /// are more than one (a single law is as fast on its own).
    fn fuse(group: usize, laws: &[LawOp]) -> Option<Strut> {
        let mut st = Strut {
            group,
            spring: [1.0, 0.0, 0.0],
            damper: [1.0, 0.0, 0.0],
            quadratic: false,
            jounce: [1.0, 0.0, 0.0, 0.0],
            rebound: [1.0, 0.0, 0.0, 0.0],
        };
        let mut stage = 0;
        for l in laws {
            let at = match l.law {
                Law::Linear { k } => {
                    st.spring = [l.factor, k, l.e_ref];
                    0
                }
                Law::DamperLinear { compression, rebound } | Law::DamperQuadratic { compression, rebound } => {
                    st.quadratic = matches!(l.law, Law::DamperQuadratic { .. });
                    st.damper = [l.factor, compression, rebound];
                    1
                }
                Law::BumperJounce { gap, k } => {
                    st.jounce = [l.factor, gap, k, l.e_ref];
                    2
                }
                Law::BumperRebound { gap, k } => {
                    st.rebound = [l.factor, gap, k, l.e_ref];
                    3
                }
                _ => return None,
            };
            if at < stage {
                return None;
            }
            stage = at + 1;
        }
        (laws.len() > 1).then_some(st)
    }

    #[inline(always)]
    fn force(&self, raw: f64, v: f64) -> f64 {
        let [fs, k, es] = self.spring;
        let [fd, cc, cr] = self.damper;
        let [fj, gj, kj, ej] = self.jounce;
        let [fr, gr, kr, er] = self.rebound;
        let c = if v < 0.0 { cc } else { cr };
        let damper = if self.quadratic { -c * v * v.abs() } else { -c * v };
        fs * (-k * (raw - es))
            + fd * damper
            + fj * (kj * (-(raw - ej) - gj).max(0.0))
            + fr * (-kr * ((raw - er) - gr).max(0.0))
    }
}

/// A measure of two terms (struts, tires): `c₀·z₀ + c₁·z₁` and the same of `ż`.
#[derive(Clone, Copy, Debug)]
struct Measure2 {
    group: usize,
    a: [usize; 2],
    c: [f64; 2],
}

/// A measure of any number of terms (anti-roll bars), a range into `terms`.
#[derive(Clone, Copy, Debug)]
struct MeasureN {
    group: usize,
    terms: (usize, usize),
}

/// `gen[dof] += f_group · c · jac[slot]`.
#[derive(Clone, Copy, Debug)]
struct Scatter {
    /// The coordinate's first entry: stores instead of adding to 0.
    first: bool,
    dof: usize,
    group: usize,
    slot: usize,
    c: f64,
}

/// The compiled right-hand side of one model.
#[derive(Debug, Default)]
pub(crate) struct Tape {
    angles: Vec<Angles>,
    points: Vec<Point>,
    contacts: Vec<Contact>,
    measures2: Vec<Measure2>,
    measures: Vec<MeasureN>,
    terms: Vec<(usize, f64)>,
    laws: Vec<LawOp>,
    struts: Vec<Strut>,
    scatter: Vec<Scatter>,
    /// Coordinates no element moves: their generalized force is 0.
    untouched: Vec<usize>,
    n_groups: usize,
    accel: Vec<Accel>,
    /// Number of anchor slots.
    pub(crate) n_anchors: usize,
    /// Number of Jacobian slots (slot 0 is the constant 1).
    pub(crate) n_jac: usize,
    /// The tape as machine code, once asked for ([`Tape::compile_machine_code`]) and
    /// where it could be compiled.
    jit: std::sync::OnceLock<Option<jit::Jit>>,
}

/// The tape's scratch, part of the [`Workspace`](crate::Workspace).
#[derive(Clone, Debug, Default)]
pub(crate) struct TapeScratch {
    pub anchors: Vec<[f64; 2]>,
    pub jac: Vec<f64>,
    /// Per group: its measure's `(e, ė)` (before `e_ref`) and its summed force \[N\].
    pub measure: Vec<[f64; 2]>,
    pub force: Vec<f64>,
    /// The compiled code's scratch (results of calls back into Rust).
    pub jit: Vec<f64>,
}

impl TapeScratch {
    pub fn new(tape: &Tape) -> Self {
        // A default (not yet compiled) tape still gets its constant slot.
        let mut jac = vec![0.0; tape.n_jac.max(1)];
        jac[ONE] = 1.0;
        TapeScratch {
            anchors: vec![[0.0; 2]; tape.n_anchors],
            jac,
            measure: vec![[0.0; 2]; tape.n_groups],
            force: vec![0.0; tape.n_groups],
            jit: vec![0.0; jit::SCRATCH],
        }
    }
}

impl Tape {
    /// Compiles `model` (after its static solve: the elements' `e_ref` are final).
    pub(crate) fn compile(model: &Model) -> Tape {
        let mut tape = Tape { n_jac: 1, ..Tape::default() };
        let n = model.ndof;
        tape.n_anchors = n;
        for (i, b) in model.bodies.iter().enumerate() {
            let dof = b.offset + 1;
            match b.body {
                Body::PointMass { .. } => {}
                Body::Planar { kinematics: Kinematics::Exact, .. } => tape.angles.push(Angles::Pitch { body: i, dof }),
                Body::Rigid { kinematics: Kinematics::Exact, .. } => {
                    tape.angles.push(Angles::PitchRoll { body: i, dof })
                }
                Body::Planar { kinematics: Kinematics::SmallAngle, .. }
                | Body::Rigid { kinematics: Kinematics::SmallAngle, .. } => {
                    tape.angles.push(Angles::Small { body: i, dof, ndof: b.body.ndof() - 1 })
                }
            }
            tape.accel.push(match b.body {
                Body::PointMass { mass } => Accel::Point { dof: b.offset, m: mass },
                Body::Planar { mass, i_yy, .. } => Accel::Planar { dof: b.offset, m: mass, i: i_yy },
                Body::Rigid { .. } => Accel::Body(i),
            });
        }
        // Per model point: its anchor slot and the Jacobian slots of its coordinates.
        let mut point_slots: Vec<(usize, [usize; 3])> = Vec::with_capacity(model.points.len());
        for p in &model.points {
            let b = &model.bodies[p.body.0];
            if p.x == 0.0 && p.y == 0.0 {
                // At the body's origin: z and ż are its first coordinate's; the angle
                // rows are 0 (the general evaluation adds 0·sin α and 0·ω, exactly 0).
                point_slots.push((b.offset, [ONE, usize::MAX, usize::MAX]));
                continue;
            }
            let anchor = tape.n_anchors;
            tape.n_anchors += 1;
            let (j1, j2) = (tape.n_jac, tape.n_jac + 1);
            match b.body {
                Body::PointMass { .. } => unreachable!("a point mass has only its origin (checked when added)"),
                Body::Planar { .. } => {
                    tape.n_jac += 1;
                    tape.points.push(Point::Planar { anchor, body: p.body.0, dof: p.offset, x: p.x, j1 });
                    point_slots.push((anchor, [ONE, j1, usize::MAX]));
                }
                Body::Rigid { kinematics, .. } => {
                    tape.n_jac += 2;
                    let exact = kinematics == Kinematics::Exact;
                    tape.points.push(Point::Rigid {
                        anchor,
                        body: p.body.0,
                        dof: p.offset,
                        x: p.x,
                        y: p.y,
                        exact,
                        j1,
                        j2,
                    });
                    point_slots.push((anchor, [ONE, j1, j2]));
                }
            }
        }
        for (i, c) in model.contacts.iter().enumerate() {
            let road = match model.tracks[c.track] {
                Profile::Flat => Road::Flat,
                Profile::Sine { amplitude, wavelength, start } => {
                    let k = 2.0 * PI / wavelength;
                    Road::Sine { amplitude, k, ak: amplitude * k, start }
                }
                _ => Road::Other(c.track),
            };
            tape.contacts.push(Contact { x0: c.x0, road, anchor: tape.n_anchors + i });
        }
        tape.n_anchors += model.contacts.len();
        tape.n_groups = model.groups.len();
        for (group, &(first, end)) in model.groups.iter().enumerate() {
            let span = model.elements[first].terms;
            let mut terms = vec![];
            for term in &model.terms[span.0..span.1] {
                match *term {
                    Term::Point { point, coeff, offset, ndof } => {
                        let (anchor, jac) = point_slots[point];
                        terms.push((anchor, coeff));
                        for (k, &slot) in jac.iter().enumerate().take(ndof) {
                            if slot != usize::MAX {
                                tape.scatter.push(Scatter { first: false, dof: offset + k, group, slot, c: coeff });
                            }
                        }
                    }
                    Term::Road { contact, coeff } => terms.push((tape.contacts[contact].anchor, coeff)),
                }
            }
            if let [(a0, c0), (a1, c1)] = terms[..] {
                tape.measures2.push(Measure2 { group, a: [a0, a1], c: [c0, c1] });
            } else {
                let t0 = tape.terms.len();
                tape.terms.extend(terms);
                tape.measures.push(MeasureN { group, terms: (t0, tape.terms.len()) });
            }
            let laws: Vec<LawOp> = model.elements[first..end]
                .iter()
                .enumerate()
                .map(|(i, el)| {
                    let (factor, law) = match &el.kernel {
                        Kernel::Builtin(f, law) => (*f, builtin(law).unwrap_or(Law::Element(first + i))),
                        Kernel::Dyn => (1.0, Law::Element(first + i)),
                    };
                    let factor = if matches!(law, Law::Element(_)) { 1.0 } else { factor };
                    LawOp { group, first: i == 0, factor, e_ref: el.e_ref, law }
                })
                .collect();
            match Strut::fuse(group, &laws) {
                Some(strut) => tape.struts.push(strut),
                None => tape.laws.extend(laws),
            }
        }
        let mut touched = vec![false; n];
        for s in &mut tape.scatter {
            s.first = !touched[s.dof];
            touched[s.dof] = true;
        }
        tape.untouched = (0..n).filter(|&i| !touched[i]).collect();
        tape.check(model);
        tape
    }
}

/// A built-in law with its constants unpacked; `None` for tables (left to the element).
fn builtin(law: &BuiltinLaw) -> Option<Law> {
    Some(match *law {
        BuiltinLaw::Linear(l) => Law::Linear { k: l.stiffness },
        BuiltinLaw::Damper(d) => match d.shape {
            DamperShape::Linear => Law::DamperLinear { compression: d.compression, rebound: d.rebound },
            DamperShape::Quadratic => Law::DamperQuadratic { compression: d.compression, rebound: d.rebound },
        },
        BuiltinLaw::Bumper(b) => match b.side {
            crate::law::BumperSide::Jounce => Law::BumperJounce { gap: b.gap, k: b.stiffness },
            crate::law::BumperSide::Rebound => Law::BumperRebound { gap: b.gap, k: b.stiffness },
        },
        BuiltinLaw::Tire(t) => Law::Tire { k: t.stiffness, c: t.damping },
        BuiltinLaw::TableSpring(_) | BuiltinLaw::TableDamper(_) => return None,
    })
}

impl LawOp {
    /// The law's force \[N\], the same operations as the law's own `eval`.
    #[inline(always)]
    fn force(&self, model: &Model, e: f64, v: f64) -> f64 {
        match self.law {
            Law::Linear { k } => -k * e,
            Law::DamperLinear { compression, rebound } => {
                let c = if v < 0.0 { compression } else { rebound };
                -c * v
            }
            Law::DamperQuadratic { compression, rebound } => {
                let c = if v < 0.0 { compression } else { rebound };
                -c * v * v.abs()
            }
            // The law's `sign·k·p` with sign ±1: `(±1·k)·p` is `(±k)·p` exactly.
            Law::BumperJounce { gap, k } => k * (-e - gap).max(0.0),
            Law::BumperRebound { gap, k } => -k * (e - gap).max(0.0),
            Law::Tire { k, c } => {
                let f = -k * e - c * v;
                if e < 0.0 && f > 0.0 {
                    f
                } else {
                    0.0
                }
            }
            Law::Element(i) => model.elements[i].eval(e, v).force,
        }
    }
}

impl Tape {
    /// Checks every index of the tape against the lengths of what it indexes: the
    /// invariant that lets [`Tape::rhs`] index without bounds checks. A failure is a
    /// bug of `compile`, never a property of the user's model.
    fn check(&self, model: &Model) {
        let (n, nb, ng) = (model.ndof, model.bodies.len(), self.n_groups);
        let anchor = |a: usize| assert!(a < self.n_anchors, "tape: anchor {a}");
        let jac = |j: usize| assert!(j < self.n_jac.max(1), "tape: Jacobian slot {j}");
        for a in &self.angles {
            let (body, last) = match *a {
                Angles::Pitch { body, dof } => (body, dof),
                Angles::PitchRoll { body, dof } => (body, dof + 1),
                Angles::Small { body, dof, ndof } => (body, dof + ndof - 1),
            };
            assert!(body < nb && last < n, "tape: angles {a:?}");
        }
        for p in &self.points {
            match *p {
                Point::Planar { anchor: a, body, dof, j1, .. } => {
                    assert!(body < nb && dof + 1 < n, "tape: point {p:?}");
                    anchor(a);
                    jac(j1);
                }
                Point::Rigid { anchor: a, body, dof, j1, j2, .. } => {
                    assert!(body < nb && dof + 2 < n, "tape: point {p:?}");
                    anchor(a);
                    jac(j1);
                    jac(j2);
                }
            }
        }
        for c in &self.contacts {
            anchor(c.anchor);
            if let Road::Other(t) = c.road {
                assert!(t < model.tracks.len(), "tape: track {t}");
            }
        }
        for m in &self.measures2 {
            assert!(m.group < ng, "tape: group {}", m.group);
            m.a.iter().for_each(|&a| anchor(a));
        }
        for m in &self.measures {
            assert!(m.group < ng && m.terms.0 <= m.terms.1 && m.terms.1 <= self.terms.len(), "tape: {m:?}");
        }
        self.terms.iter().for_each(|&(a, _)| anchor(a));
        for l in &self.laws {
            assert!(l.group < ng, "tape: group {}", l.group);
            if let Law::Element(i) = l.law {
                assert!(i < model.elements.len(), "tape: element {i}");
            }
        }
        for s in &self.struts {
            assert!(s.group < ng, "tape: group {}", s.group);
        }
        for s in &self.scatter {
            assert!(s.dof < n && s.group < ng, "tape: {s:?}");
            jac(s.slot);
        }
        for z in &self.untouched {
            assert!(*z < n, "tape: dof {z}");
        }
        for a in &self.accel {
            match *a {
                Accel::Point { dof, .. } => assert!(dof < n, "tape: {a:?}"),
                Accel::Planar { dof, .. } => assert!(dof + 1 < n, "tape: {a:?}"),
                Accel::Body(b) => assert!(b < nb, "tape: {a:?}"),
            }
        }
    }

    /// `ẋ = f(t, x)` for `model` (outside the static solve) by the compiled code, if the
    /// tape is compiled: whether it ran. Does not allocate.
    #[inline(always)]
    pub(crate) fn run_compiled(
        &self,
        model: &Model,
        ws: &mut crate::Workspace,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
    ) -> bool {
        let Some(Some(jit)) = self.jit.get() else { return false };
        let n = model.ndof;
        assert!(
            x.len() == 2 * n && dx.len() == 2 * n && ws.gen_force.len() == n && ws.tape.jit.len() == jit::SCRATCH,
            "state, derivative or workspace of another model"
        );
        // SAFETY: the lengths are the ones the code was compiled for (just checked),
        // and `model` is the model it was compiled from (the tape is its field).
        unsafe { jit.call(model, ws, t, x, dx) };
        true
    }

    /// Whether the tape runs as machine code.
    pub(crate) fn is_compiled(&self) -> bool {
        matches!(self.jit.get(), Some(Some(_)))
    }

    /// Compiles the tape to machine code (once; later calls return at once). Whether
    /// it now runs compiled.
    pub(crate) fn compile_machine_code(&self, model: &Model) -> bool {
        self.jit.get_or_init(|| jit::Jit::compile(self, model)).is_some()
    }

    /// The tape interpreted (also where it could not be compiled). Does not allocate.
    ///
    /// Indexing is unchecked (`get`, `get_mut`): [`Tape::check`] proved every index in
    /// range of a scratch of this tape's sizes when the tape was compiled, and the
    /// asserts below make sure the scratch and the state have those sizes (a workspace
    /// of another model fails them).
    #[inline(always)]
    pub(crate) fn interpret(&self, model: &Model, ws: &mut crate::Workspace, t: f64, x: &[f64], dx: &mut [f64]) {
        let n = model.ndof;
        let sc = &mut ws.tape;
        assert!(
            x.len() == 2 * n
                && dx.len() == 2 * n
                && sc.anchors.len() == self.n_anchors
                && sc.jac.len() == self.n_jac.max(1)
                && sc.measure.len() == self.n_groups
                && sc.force.len() == self.n_groups
                && ws.gen_force.len() == n
                && ws.trig.len() == model.bodies.len(),
            "state, derivative or workspace of another model"
        );
        let (q, qd) = x.split_at(n);
        let anchors = &mut sc.anchors[..];
        let jac = &mut sc.jac[..];
        let trig = &mut ws.trig[..];
        for ((a, &z), &zd) in anchors[..n].iter_mut().zip(q).zip(qd) {
            *a = [z, zd];
        }
        for op in &self.angles {
            match *op {
                Angles::Pitch { body, dof } => {
                    let (s, c) = get(q, dof).sin_cos();
                    *get_mut(trig, body) = crate::body::Trig([s, c, 0.0, 1.0]);
                }
                Angles::PitchRoll { body, dof } => {
                    let (sa, ca) = get(q, dof).sin_cos();
                    let (sp, cp) = get(q, dof + 1).sin_cos();
                    *get_mut(trig, body) = crate::body::Trig([sa, ca, sp, cp]);
                }
                Angles::Small { body, dof, ndof } => {
                    let roll = if ndof == 2 { *get(q, dof + 1) } else { 0.0 };
                    *get_mut(trig, body) = crate::body::Trig([*get(q, dof), 1.0, roll, 1.0]);
                }
            }
        }
        for p in &self.points {
            match *p {
                Point::Planar { anchor, body, dof, x, j1 } => {
                    let [sa, ca, _, _] = get(trig, body).0;
                    let j = x * ca;
                    *get_mut(anchors, anchor) = [get(q, dof) + x * sa, get(qd, dof) + j * get(qd, dof + 1)];
                    *get_mut(jac, j1) = j;
                }
                Point::Rigid { anchor, body, dof, x, y, exact, j1, j2 } => {
                    let [sa, ca, sp, cp] = get(trig, body).0;
                    let (z, a, b) = if exact {
                        (get(q, dof) + x * sa + y * ca * sp, x * ca - y * sa * sp, y * ca * cp)
                    } else {
                        (get(q, dof) + x * sa + y * sp, x, y)
                    };
                    *get_mut(anchors, anchor) = [z, get(qd, dof) + a * get(qd, dof + 1) + b * get(qd, dof + 2)];
                    *get_mut(jac, j1) = a;
                    *get_mut(jac, j2) = b;
                }
            }
        }
        let speed = model.speed;
        let t_branch = ws.segment.map_or(t, |(a, b)| 0.5 * (a + b));
        for c in &self.contacts {
            let xs = c.x0 + speed * t;
            let xb = c.x0 + speed * t_branch;
            let (z, slope) = match c.road {
                Road::Flat => (0.0, 0.0),
                Road::Sine { amplitude, k, ak, start } => {
                    if xb < start {
                        (0.0, 0.0)
                    } else {
                        let (s, co) = (k * (xs - start)).sin_cos();
                        (amplitude * s, ak * co)
                    }
                }
                Road::Other(track) => get(&model.tracks, track).eval(xs, xb),
            };
            *get_mut(anchors, c.anchor) = [z, slope * speed];
        }
        // The general evaluation sums from 0: `0 + c₀·z₀` is `c₀·z₀` (up to a zero's sign).
        let measure = &mut sc.measure[..];
        for m in &self.measures2 {
            let ([z0, zd0], [z1, zd1]) = (*get(anchors, m.a[0]), *get(anchors, m.a[1]));
            *get_mut(measure, m.group) = [m.c[0] * z0 + m.c[1] * z1, m.c[0] * zd0 + m.c[1] * zd1];
        }
        for m in &self.measures {
            let (mut raw, mut v) = (0.0, 0.0);
            for &(a, c) in &self.terms[m.terms.0..m.terms.1] {
                let [z, zd] = *get(anchors, a);
                raw += c * z;
                v += c * zd;
            }
            *get_mut(measure, m.group) = [raw, v];
        }
        let force = &mut sc.force[..];
        for s in &self.struts {
            let [raw, v] = *get(measure, s.group);
            *get_mut(force, s.group) = s.force(raw, v);
        }
        for l in &self.laws {
            let [raw, v] = *get(measure, l.group);
            let f = l.factor * l.force(model, raw - l.e_ref, v);
            let fg = get_mut(force, l.group);
            if l.first {
                *fg = f;
            } else {
                *fg += f;
            }
        }
        // Each coordinate's first contribution is stored, not added to 0.
        let gen = &mut ws.gen_force[..];
        for &z in &self.untouched {
            *get_mut(gen, z) = 0.0;
        }
        for s in &self.scatter {
            let df = *get(force, s.group) * s.c * *get(jac, s.slot);
            let g = get_mut(gen, s.dof);
            if s.first {
                *g = df;
            } else {
                *g += df;
            }
        }
        let (dq, dqd) = dx.split_at_mut(n);
        dq.copy_from_slice(qd);
        let gravity = model.gravity;
        for a in &self.accel {
            match *a {
                Accel::Point { dof, m } => *get_mut(dqd, dof) = get(gen, dof) / m - gravity,
                Accel::Planar { dof, m, i } => {
                    *get_mut(dqd, dof) = get(gen, dof) / m - gravity;
                    *get_mut(dqd, dof + 1) = get(gen, dof + 1) / i;
                }
                Accel::Body(b) => {
                    let def = &model.bodies[b];
                    let r = def.offset..def.offset + def.body.ndof();
                    def.body.accelerations_with(&trig[b], gravity, &qd[r.clone()], &gen[r.clone()], &mut dqd[r]);
                }
            }
        }
    }
}

/// `s[i]` without the bounds check. Sound because every index in a tape was checked
/// against the lengths of the scratch it indexes when the tape was compiled
/// ([`Tape::check`]), and [`Tape::rhs`] checks that the scratch has those lengths.
#[inline(always)]
fn get<T>(s: &[T], i: usize) -> &T {
    debug_assert!(i < s.len());
    // SAFETY: see above; `i < s.len()`.
    unsafe { s.get_unchecked(i) }
}

/// `&mut s[i]` without the bounds check; see [`get`].
#[inline(always)]
fn get_mut<T>(s: &mut [T], i: usize) -> &mut T {
    debug_assert!(i < s.len());
    // SAFETY: as for `get`.
    unsafe { s.get_unchecked_mut(i) }
}
