//! The model: bodies + points + road contacts + force elements, built once,
//! validated, and put at static equilibrium. Immutable afterwards.
//!
//! State layout: `x = [q, q̇]`, with `q` the bodies' generalized coordinates in
//! the order the bodies were added (each body's coordinates in its
//! [`Body::dof_names`] order). The integrated coordinates are absolute — zero is
//! the free configuration where every `Origin::Free` element is at its free
//! length — and outputs subtract the static equilibrium.

use std::collections::HashSet;

use crate::body::{Body, PointState};
use crate::element::{Anchor, ElementOptions, Measure, Origin, PointDef, Term};
use crate::error::{finite, BuildError};
use crate::ids::{BodyId, ContactId, ElementId, PointId, TrackId};
use crate::law::ForceLaw;
use crate::road::{check_speed, Profile};

#[derive(Debug)]
pub(crate) struct BodyDef {
    pub name: String,
    pub body: Body,
    /// Offset of the body's first coordinate in `q`.
    pub offset: usize,
}

#[derive(Debug)]
pub(crate) struct ContactDef {
    pub name: String,
    pub track: usize,
    /// Station at t = 0 \[m\].
    pub x0: f64,
}

#[derive(Debug)]
pub(crate) struct ElementDef {
    pub name: String,
    pub law: Box<dyn ForceLaw>,
    /// The law as the hot path evaluates it.
    pub kernel: Kernel,
    pub options: ElementOptions,
    /// Range into `Model::terms`.
    pub terms: (usize, usize),
    /// Subtracted from the raw extension before the law sees it \[m\].
    pub e_ref: f64,
}

impl ElementDef {
    /// The element's law at extension `e` \[m\] (raw minus `e_ref`) and rate `v` [m/s].
    #[inline(always)]
    pub(crate) fn eval(&self, e: f64, v: f64) -> crate::LawEval {
        match &self.kernel {
            Kernel::Builtin(f, law) if *f == 1.0 => law.eval(e, v),
            Kernel::Builtin(f, law) => {
                let l = law.eval(e, v);
                crate::LawEval { force: f * l.force, d_extension: f * l.d_extension, d_rate: f * l.d_rate }
            }
            Kernel::Dyn => self.law.eval(e, v),
        }
    }
}

/// How the right-hand side evaluates an element's law: a built-in law by `match`
/// (times its factor), any other through the trait object.
#[derive(Debug)]
pub(crate) enum Kernel {
    Builtin(f64, crate::law::BuiltinLaw),
    Dyn,
}

/// Collects bodies, points, tracks, contacts and elements, then builds a [`Model`].
#[derive(Debug)]
pub struct ModelBuilder {
    gravity: f64,
    speed: f64,
    bodies: Vec<BodyDef>,
    points: Vec<PointDef>,
    tracks: Vec<Profile>,
    contacts: Vec<ContactDef>,
    elements: Vec<(String, Measure, Box<dyn ForceLaw>, ElementOptions)>,
    names: HashSet<String>,
    ndof: usize,
    pins: Vec<Pin>,
    ties: Vec<Tie>,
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

impl ModelBuilder {
    /// A builder with gravity `g` [m/s²] and road speed `v` [m/s] (the speed at which
    /// every contact travels along its track).
    pub fn new(gravity: f64, speed: f64) -> Result<Self, BuildError> {
        let param = |source| BuildError::Param { owner: "model".into(), source };
        crate::error::non_negative("gravity", gravity, "m/s²").map_err(param)?;
        check_speed(speed).map_err(param)?;
        Ok(ModelBuilder {
            gravity,
            speed,
            bodies: vec![],
            points: vec![],
            tracks: vec![],
            contacts: vec![],
            elements: vec![],
            names: HashSet::new(),
            ndof: 0,
            pins: vec![],
            ties: vec![],
        })
    }

    /// Holds coordinate `dof` (index into [`Body::dof_names`]) of `body` at `value`
    /// [m or rad] at static equilibrium: the design position. The static solve then
    /// finds the installed lengths of the [`Origin::Installed`] elements instead of
    /// this coordinate; `build` refuses a model whose installed elements do not number
    /// its pins plus its ties.
    pub fn pin(&mut self, body: BodyId, dof: usize, value: f64) -> Result<(), BuildError> {
        let def = &self.bodies[body.0];
        let names = def.body.dof_names();
        let Some(d) = names.get(dof) else {
            return Err(BuildError::Design {
                reason: format!("body `{}` has no coordinate {dof} (it has {})", def.name, names.join(", ")),
            });
        };
        let name = format!("{}.{d}", def.name);
        finite(d, value).map_err(|source| BuildError::Param { owner: name.clone(), source })?;
        let coord = def.offset + dof;
        if self.pins.iter().any(|p| p.coord == coord) {
            return Err(BuildError::Design { reason: format!("`{name}` is pinned twice") });
        }
        self.pins.push(Pin { coord, name, value });
        Ok(())
    }

    /// Adds a condition `Σ cᵢ·F_static(elementᵢ) = value` \[N\] to the design-position
    /// solve (see [`Tie`]).
    pub fn tie(&mut self, name: &str, terms: Vec<(ElementId, f64)>, value: f64) -> Result<(), BuildError> {
        let param = |source| BuildError::Param { owner: format!("tie {name}"), source };
        finite("value", value).map_err(param)?;
        for (e, c) in &terms {
            finite("coefficient", *c).map_err(param)?;
            if e.0 >= self.elements.len() {
                return Err(BuildError::Design { reason: format!("tie `{name}` names an element not in this model") });
            }
        }
        if terms.iter().all(|(_, c)| *c == 0.0) {
            return Err(BuildError::Design { reason: format!("tie `{name}` has no non-zero coefficient") });
        }
        self.ties.push(Tie { name: name.into(), terms, value });
        Ok(())
    }

    fn claim(&mut self, name: &str) -> Result<(), BuildError> {
        if !self.names.insert(name.to_string()) {
            return Err(BuildError::DuplicateName { name: name.into() });
        }
        Ok(())
    }

    /// Adds a body named `name` (its coordinates become channels `<name>.<dof>`).
    pub fn body(&mut self, name: &str, body: Body) -> Result<BodyId, BuildError> {
        body.validate().map_err(|source| BuildError::Param { owner: name.into(), source })?;
        self.claim(name)?;
        let id = BodyId(self.bodies.len());
        let offset = self.ndof;
        self.ndof += body.ndof();
        self.bodies.push(BodyDef { name: name.into(), body, offset });
        Ok(id)
    }

    /// Adds a body-fixed point at `(x, y)` \[m\] from the body's centre of mass.
    pub fn point(&mut self, body: BodyId, x: f64, y: f64) -> Result<PointId, BuildError> {
        let def = &self.bodies[body.0];
        def.body.check_point(x, y).map_err(|reason| BuildError::BadPoint { body: def.name.clone(), x, y, reason })?;
        self.points.push(PointDef { body, x, y, offset: def.offset });
        Ok(PointId(self.points.len() - 1))
    }

    /// The centre of mass of `body` as an anchor point.
    pub fn center(&mut self, body: BodyId) -> Result<PointId, BuildError> {
        self.point(body, 0.0, 0.0)
    }

    /// Adds a road track.
    pub fn track(&mut self, profile: Profile) -> Result<TrackId, BuildError> {
        profile
            .validate()
            .map_err(|source| BuildError::Param { owner: format!("track {}", self.tracks.len()), source })?;
        self.tracks.push(profile);
        Ok(TrackId(self.tracks.len() - 1))
    }

    /// Adds a road contact named `name` on `track`, at station `x0` \[m\] at t = 0
    /// (channels `road.<name>.z`, `road.<name>.z_dot`).
    pub fn contact(&mut self, name: &str, track: TrackId, x0: f64) -> Result<ContactId, BuildError> {
        finite("x0", x0).map_err(|source| BuildError::Param { owner: format!("contact {name}"), source })?;
        self.claim(&format!("road.{name}"))?;
        self.contacts.push(ContactDef { name: name.into(), track: track.0, x0 });
        Ok(ContactId(self.contacts.len() - 1))
    }

    /// Adds a force element named `name` (channels `<name>.deflection`, `.rate`, `.force`).
    pub fn element(
        &mut self,
        name: &str,
        measure: Measure,
        law: Box<dyn ForceLaw>,
        options: ElementOptions,
    ) -> Result<ElementId, BuildError> {
        if !measure.terms.iter().any(|(a, c)| matches!(a, Anchor::Point(_)) && *c != 0.0) {
            return Err(BuildError::ElementActsOnNoBody { element: name.into() });
        }
        for (_, c) in &measure.terms {
            finite("coefficient", *c).map_err(|source| BuildError::Param { owner: name.into(), source })?;
        }
        let l = law.eval(0.0, 0.0);
        if !(l.force.is_finite() && l.d_extension.is_finite() && l.d_rate.is_finite()) {
            return Err(BuildError::NonFiniteLaw { element: name.into() });
        }
        if options.origin == Origin::Static && l.force != 0.0 {
            return Err(BuildError::StaticOriginPreload { element: name.into(), force: l.force });
        }
        self.claim(name)?;
        self.elements.push((name.into(), measure, law, options));
        Ok(ElementId(self.elements.len() - 1))
    }

    /// Number of generalized coordinates so far.
    pub fn ndof(&self) -> usize {
        self.ndof
    }

    /// Validates, solves the static equilibrium, and returns the immutable model.
    pub fn build(self) -> Result<Model, BuildError> {
        if self.bodies.is_empty() {
            return Err(BuildError::Empty);
        }
        let mut terms = vec![];
        let mut elements = vec![];
        for (name, measure, law, options) in self.elements {
            let start = terms.len();
            for (anchor, coeff) in measure.terms {
                match anchor {
                    Anchor::Point(p) => {
                        let b = &self.bodies[self.points[p.0].body.0];
                        terms.push(Term::Point { point: p.0, coeff, offset: b.offset, ndof: b.body.ndof() })
                    }
                    Anchor::Road(c) => terms.push(Term::Road { contact: c.0, coeff }),
                    Anchor::Ground => {}
                }
            }
            let kernel = match law.builtin() {
                Some((f, b)) => Kernel::Builtin(f, b),
                None => Kernel::Dyn,
            };
            elements.push(ElementDef { name, law, kernel, options, terms: (start, terms.len()), e_ref: 0.0 });
        }
        let mut groups: Vec<(usize, usize)> = vec![];
        for (i, el) in elements.iter().enumerate() {
            let same = groups.last().is_some_and(|&(first, _)| {
                let f: &ElementDef = &elements[first];
                terms[f.terms.0..f.terms.1] == terms[el.terms.0..el.terms.1]
            });
            match groups.last_mut() {
                Some(g) if same => g.1 = i + 1,
                _ => groups.push((i, i + 1)),
            }
        }
        let installed = elements.iter().filter(|e| e.options.origin == Origin::Installed).count();
        if installed != self.pins.len() + self.ties.len() {
            let names: Vec<&str> = self.pins.iter().map(|p| p.name.as_str()).collect();
            return Err(BuildError::Design {
                reason: format!(
                    "{installed} installed element(s) for {} pinned coordinate(s) [{}] and {} tie(s): \
                     the static solve needs one installed length per condition",
                    self.pins.len(),
                    names.join(", "),
                    self.ties.len()
                ),
            });
        }
        let breakpoint_times = breakpoint_times(&self.tracks, &self.contacts, self.speed);
        let mut model = Model {
            gravity: self.gravity,
            speed: self.speed,
            bodies: self.bodies,
            points: self.points,
            tracks: self.tracks,
            contacts: self.contacts,
            elements,
            terms,
            groups,
            ndof: self.ndof,
            q_static: vec![],
            e_static: vec![],
            f_static: vec![],
            breakpoint_times,
            channels: vec![],
            tape: crate::tape::Tape::default(),
            pins: self.pins,
            ties: self.ties,
        };
        crate::equilibrium::settle(&mut model)?;
        model.channels = crate::channels::channel_list(&model);
        model.tape = crate::tape::Tape::compile(&model);
        Ok(model)
    }
}

fn breakpoint_times(tracks: &[Profile], contacts: &[ContactDef], speed: f64) -> Vec<f64> {
    if speed <= 0.0 {
        return vec![];
    }
    let mut t: Vec<f64> = contacts
        .iter()
        .flat_map(|c| tracks[c.track].breakpoints().into_iter().map(move |s| (s - c.x0) / speed))
        .filter(|t| *t > 0.0)
        .collect();
    t.sort_by(f64::total_cmp);
    t.dedup();
    t
}

/// Right-hand side evaluations beyond which compiling the model's pays for itself
/// (`Model::compile_rhs`: ~0.75–1.5 ms of compiling against ~22–40 ns saved per
/// evaluation, docs/performance.md).
pub const COMPILE_BREAK_EVEN: u64 = 40_000;

/// An immutable, validated model at static equilibrium.
#[derive(Debug)]
pub struct Model {
    pub(crate) gravity: f64,
    pub(crate) speed: f64,
    pub(crate) bodies: Vec<BodyDef>,
    pub(crate) points: Vec<PointDef>,
    pub(crate) tracks: Vec<Profile>,
    pub(crate) contacts: Vec<ContactDef>,
    pub(crate) elements: Vec<ElementDef>,
    pub(crate) terms: Vec<Term>,
    /// Runs of consecutive elements with the same measure (a corner's spring, damper
    /// and bump stops share the strut): the measure is evaluated once per run and the
    /// summed force applied once.
    pub(crate) groups: Vec<(usize, usize)>,
    pub(crate) ndof: usize,
    pub(crate) q_static: Vec<f64>,
    pub(crate) e_static: Vec<f64>,
    pub(crate) f_static: Vec<f64>,
    pub(crate) breakpoint_times: Vec<f64>,
    pub(crate) channels: Vec<crate::channels::Channel>,
    /// The right-hand side compiled after the static solve.
    pub(crate) tape: crate::tape::Tape,
    /// Coordinates held by the static solve (the design position).
    pub(crate) pins: Vec<Pin>,
    /// Conditions on static forces that close the design-position solve.
    pub(crate) ties: Vec<Tie>,
}

/// What one element's law saw and gave in the last evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct ElementState {
    /// Extension as the law sees it (raw minus `e_ref`) \[m\].
    pub ext: f64,
    /// Rate [m/s].
    pub rate: f64,
    /// Force \[N\].
    pub force: f64,
    /// ∂f/∂e [N/m].
    pub d_ext: f64,
    /// ∂f/∂v [N·s/m].
    pub d_rate: f64,
}

/// Everything derived from a state, preallocated once per model.
#[derive(Clone, Debug)]
pub struct Workspace {
    pub(crate) points: Vec<PointState>,
    /// Per body: the sines and cosines of its angles.
    pub(crate) trig: Vec<crate::body::Trig>,
    pub(crate) road: Vec<(f64, f64)>,
    /// Per element: what its law saw and gave.
    pub(crate) el: Vec<ElementState>,
    pub(crate) gen_force: Vec<f64>,
    pub(crate) qdd: Vec<f64>,
    pub(crate) jac: crate::jacobian::JacobianScratch,
    /// Current solver interval, used to pick road pieces at breakpoints.
    pub(crate) segment: Option<(f64, f64)>,
    /// Equilibrium mode (the static solve only): `Origin::Static` elements are left
    /// out and the road is frozen at its t = 0 height (no road velocity).
    pub(crate) equilibrium: bool,
    /// The compiled right-hand side's anchors and Jacobian entries.
    pub(crate) tape: crate::tape::TapeScratch,
}

impl Model {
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

    /// A fresh workspace for this model.
    pub fn workspace(&self) -> Workspace {
        Workspace {
            points: vec![PointState::default(); self.points.len()],
            trig: vec![crate::body::Trig::default(); self.bodies.len()],
            road: vec![(0.0, 0.0); self.contacts.len()],
            el: vec![ElementState::default(); self.elements.len()],
            jac: crate::jacobian::JacobianScratch::new(self.ndof, self.points.len()),
            gen_force: vec![0.0; self.ndof],
            qdd: vec![0.0; self.ndof],
            segment: None,
            equilibrium: false,
            tape: crate::tape::TapeScratch::new(&self.tape),
        }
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

    /// Offset of `body`'s first coordinate in `q`.
    pub fn body_offset(&self, body: BodyId) -> usize {
        self.bodies[body.0].offset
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

    /// The law of an element.
    pub fn law(&self, element: ElementId) -> &dyn ForceLaw {
        self.elements[element.0].law.as_ref()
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
        self.elements[element.0].e_ref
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

    /// Sets the solver interval `[t0, t1]`: road pieces are then chosen by the
    /// interval's midpoint, so stages on a breakpoint see the interval's own piece.
    #[inline]
    pub fn set_segment(&self, ws: &mut Workspace, t0: f64, t1: f64) {
        ws.segment = Some((t0, t1));
    }

    /// Clears the solver interval.
    pub fn clear_segment(&self, ws: &mut Workspace) {
        ws.segment = None;
    }

    /// Computes every derived quantity at time `t` \[s\] and state `x` into `ws`.
    /// Does not allocate.
    pub fn evaluate(&self, ws: &mut Workspace, t: f64, x: &[f64]) {
        self.evaluate_impl::<true>(ws, t, x);
    }

    /// The one evaluation of the model. With `RECORD` it keeps what every element's
    /// law saw and gave (outputs, Jacobian, energy, switches read those records); the
    /// right-hand side runs it without: it needs only the summed forces, and the laws'
    /// tangents (inlined `eval`s whose unused results the compiler drops) and the
    /// per-element stores are then dead work.
    #[inline(always)]
    fn evaluate_impl<const RECORD: bool>(&self, ws: &mut Workspace, t: f64, x: &[f64]) {
        assert_eq!(x.len(), 2 * self.ndof, "state length");
        let (q, qd) = x.split_at(self.ndof);
        for (t, b) in ws.trig.iter_mut().zip(&self.bodies) {
            *t = b.body.trig(&q[b.offset..b.offset + b.body.ndof()]);
        }
        for (ps, p) in ws.points.iter_mut().zip(&self.points) {
            let (b, o) = (&self.bodies[p.body.0].body, p.offset);
            *ps = b.point_with(&ws.trig[p.body.0], p.x, p.y, &q[o..], &qd[o..]);
        }
        let t_branch = ws.segment.map_or(t, |(a, b)| 0.5 * (a + b));
        for (r, c) in ws.road.iter_mut().zip(&self.contacts) {
            let x = c.x0 + self.speed * t;
            let xb = c.x0 + self.speed * t_branch;
            let (z, slope) = self.tracks[c.track].eval(x, xb);
            let rate = if ws.equilibrium { 0.0 } else { slope * self.speed };
            *r = (z, rate);
        }
        ws.gen_force.iter_mut().for_each(|f| *f = 0.0);
        for &(first, end) in &self.groups {
            let span = self.elements[first].terms;
            let terms = &self.terms[span.0..span.1];
            let (mut raw, mut v) = (0.0, 0.0);
            for term in terms {
                match *term {
                    Term::Point { point, coeff, .. } => {
                        let p = &ws.points[point];
                        raw += coeff * p.z;
                        v += coeff * p.z_dot;
                    }
                    Term::Road { contact, coeff } => {
                        raw += coeff * ws.road[contact].0;
                        v += coeff * ws.road[contact].1;
                    }
                }
            }
            let mut f_sum = 0.0;
            for (st, el) in ws.el[first..end].iter_mut().zip(&self.elements[first..end]) {
                let e = raw - el.e_ref;
                // Only the recording evaluation serves the static solve (`rhs` sends it
                // there), so the run's hot path pays nothing for this test (measured
                // +50 instructions per bicycle RHS when it is made in both).
                let l = if RECORD && ws.equilibrium && el.options.origin == Origin::Static {
                    crate::LawEval::default()
                } else {
                    el.eval(e, v)
                };
                if RECORD {
                    *st = ElementState { ext: e, rate: v, force: l.force, d_ext: l.d_extension, d_rate: l.d_rate };
                }
                f_sum += l.force;
            }
            for term in terms {
                if let Term::Point { point, coeff, offset, ndof } = *term {
                    let fc = f_sum * coeff;
                    for (g, j) in ws.gen_force[offset..offset + ndof].iter_mut().zip(&ws.points[point].jac) {
                        *g += fc * j;
                    }
                }
            }
        }
        for (b, t) in self.bodies.iter().zip(&ws.trig) {
            let r = b.offset..b.offset + b.body.ndof();
            b.body.accelerations_with(t, self.gravity, &qd[r.clone()], &ws.gen_force[r.clone()], &mut ws.qdd[r]);
        }
    }

    /// The right-hand side `ẋ = f(t, x)`. Does not allocate, cannot fail. It leaves
    /// the workspace's per-element records, point rows and [`Model::accelerations`] as
    /// they were: read those after [`Model::evaluate`] (the outputs, the Jacobian and
    /// the energy call it themselves). It panics if `x`, `dx` or `ws` belong to a model
    /// of other sizes.
    ///
    /// It runs the model's tape (`tape.rs`, compiled when the model is built): the same arithmetic as
    /// [`Model::rhs_reference`], with the model's structure resolved at build time.
    #[inline]
    pub fn rhs(&self, ws: &mut Workspace, t: f64, x: &[f64], dx: &mut [f64]) {
        // The compiled path is the only one inlined into callers: with the others
        // inlined too, every caller (a solver's `OdeSystem::rhs`) set up their frame —
        // six saved registers and ~450 bytes of stack, ~28 instructions a call — to run
        // only this one (callgrind, examples/rk4_loop.rs).
        if !ws.equilibrium && self.tape.run_compiled(self, ws, t, x, dx) {
            return;
        }
        self.rhs_uncompiled(ws, t, x, dx);
    }

    /// [`Model::rhs`] where it does not run compiled: the static solve's evaluation, or
    /// the interpreted tape. Both check the lengths they index with.
    #[inline(never)]
    fn rhs_uncompiled(&self, ws: &mut Workspace, t: f64, x: &[f64], dx: &mut [f64]) {
        if ws.equilibrium {
            self.evaluate_impl::<true>(ws, t, x);
            let n = self.ndof;
            dx[..n].copy_from_slice(&x[n..]);
            dx[n..].copy_from_slice(&ws.qdd);
        } else {
            self.tape.interpret(self, ws, t, x, dx);
        }
    }

    /// The right-hand side by the interpreted tape, also where [`Model::rhs`] runs it as
    /// machine code: the compiled code's oracle in tests, bitwise equal to it.
    pub fn rhs_interpreted(&self, ws: &mut Workspace, t: f64, x: &[f64], dx: &mut [f64]) {
        assert!(!ws.equilibrium, "the static solve has its own evaluation");
        self.tape.interpret(self, ws, t, x, dx);
    }

    /// Compiles the right-hand side to machine code (Cranelift), once; returns whether
    /// [`Model::rhs`] now runs it. Results are bitwise those of the interpreted tape.
    ///
    /// It pays for long runs only: compiling costs ~0.75 ms for the bicycle and
    /// ~1.5 ms for the full car (15–20× the model's build), and saves ~22 and ~40 ns per
    /// evaluation (docs/performance.md), so it breaks even near 35 000 evaluations —
    /// 9 simulated seconds of RK4 at 1 ms ([`COMPILE_BREAK_EVEN`],
    /// [`Model::compile_rhs_for`]). The caller decides: the CLI compiles fixed-step runs
    /// beyond the break-even; call it before a long adaptive run (whose count is not
    /// known in advance) and before a real-time loop starts. `false` (and the interpreted tape runs) for a model with a law
    /// of your own, whose panics could not unwind through generated code, or on a host
    /// Cranelift does not support.
    pub fn compile_rhs(&self) -> bool {
        self.tape.compile_machine_code(self)
    }

    /// Compiles the right-hand side ([`Model::compile_rhs`]) if a run is expected to
    /// make at least [`COMPILE_BREAK_EVEN`] evaluations, where compiling pays for
    /// itself; returns whether [`Model::rhs`] runs compiled. The caller that knows the
    /// run's length decides (the CLI for fixed-step runs); solvers know nothing of it.
    pub fn compile_rhs_for(&self, evaluations: u64) -> bool {
        if evaluations >= COMPILE_BREAK_EVEN {
            self.compile_rhs()
        } else {
            self.rhs_is_compiled()
        }
    }

    /// Whether [`Model::rhs`] runs as machine code ([`Model::compile_rhs`]).
    pub fn rhs_is_compiled(&self) -> bool {
        self.tape.is_compiled()
    }

    /// The right-hand side by the general evaluation (what [`Model::evaluate`] does,
    /// without per-element records): the oracle of the compiled [`Model::rhs`], equal
    /// to it bitwise up to the sign of zeros. Slower; for tests and audits.
    pub fn rhs_reference(&self, ws: &mut Workspace, t: f64, x: &[f64], dx: &mut [f64]) {
        self.evaluate_impl::<false>(ws, t, x);
        let n = self.ndof;
        dx[..n].copy_from_slice(&x[n..]);
        dx[n..].copy_from_slice(&ws.qdd);
    }

    /// Generalized accelerations of the last [`Model::evaluate`].
    pub fn accelerations<'w>(&self, ws: &'w Workspace) -> &'w [f64] {
        &ws.qdd
    }

    /// Generalized element forces (gravity excluded) of the last evaluation.
    pub fn generalized_forces<'w>(&self, ws: &'w Workspace) -> &'w [f64] {
        &ws.gen_force
    }

    /// The generalized direction `∂e/∂q` of `element` at state `x` into `out`
    /// (length `ndof`): its force contributes `f·∂e/∂q` to the generalized forces.
    /// Call after [`Model::evaluate`] at the same state (it reads the point rows).
    pub fn element_direction(&self, ws: &Workspace, element: ElementId, out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        let el = &self.elements[element.0];
        for term in &self.terms[el.terms.0..el.terms.1] {
            if let Term::Point { point, coeff, .. } = *term {
                let b = &self.bodies[self.points[point].body.0];
                for j in 0..b.body.ndof() {
                    out[b.offset + j] += coeff * ws.points[point].jac[j];
                }
            }
        }
    }

    /// Largest unbalanced generalized force |M_ii·q̈_i| [N or N·m] at the static state,
    /// at rest on the road frozen at its t = 0 heights: the residual of the equilibrium
    /// solve, in force units so that a light, stiffly mounted body does not dominate.
    pub fn equilibrium_residual(&self) -> f64 {
        let mut ws = self.workspace();
        ws.equilibrium = true;
        let mut r = vec![0.0; self.ndof];
        self.unbalanced_forces(&mut ws, &self.static_state(), &mut r);
        r.iter().fold(0.0f64, |m, v| m.max(v.abs()))
    }

    /// The unbalanced generalized forces `M_ii·q̈_i` [N or N·m] at `(t = 0, x)` into
    /// `out`: the residual of the static solve (with `ws.equilibrium` set), in force
    /// units so that a light, stiffly mounted body does not dominate it.
    pub(crate) fn unbalanced_forces(&self, ws: &mut Workspace, x: &[f64], out: &mut [f64]) {
        self.evaluate(ws, 0.0, x);
        let (q, qd) = x.split_at(self.ndof);
        for b in &self.bodies {
            let r = b.offset..b.offset + b.body.ndof();
            let m = b.body.inertia(&q[r.clone()], &qd[r.clone()]).m;
            for (k, i) in r.enumerate() {
                out[i] = m[k] * ws.qdd[i];
            }
        }
    }

    /// Total weight of all bodies \[N\].
    pub fn weight(&self) -> f64 {
        self.bodies.iter().map(|b| b.body.mass() * self.gravity).sum()
    }

    /// Number of switching functions of all elements (see [`ForceLaw::switches`]).
    pub fn n_switches(&self) -> usize {
        self.elements.iter().map(|e| e.law.n_switches()).sum()
    }

    /// The element that owns switching function `k`.
    pub fn switch_owner(&self, mut k: usize) -> Option<ElementId> {
        for (i, e) in self.elements.iter().enumerate() {
            let n = e.law.n_switches();
            if k < n {
                return Some(ElementId(i));
            }
            k -= n;
        }
        None
    }

    /// All switching functions at `(t, x)` into `out` (length [`Model::n_switches`]).
    /// Does not allocate.
    pub fn switches(&self, ws: &mut Workspace, t: f64, x: &[f64], out: &mut [f64]) {
        self.evaluate(ws, t, x);
        let mut k = 0;
        for (i, el) in self.elements.iter().enumerate() {
            let n = el.law.n_switches();
            el.law.switches(ws.el[i].ext, ws.el[i].rate, &mut out[k..k + n]);
            k += n;
        }
    }

    /// Energy bookkeeping at `(t, x)`; see [`Energy`].
    pub fn energy(&self, ws: &mut Workspace, t: f64, x: &[f64]) -> Energy {
        self.evaluate(ws, t, x);
        let (q, qd) = x.split_at(self.ndof);
        let mut en = Energy::default();
        for b in &self.bodies {
            let r = b.offset..b.offset + b.body.ndof();
            en.kinetic += b.body.kinetic_energy(&q[r.clone()], &qd[r.clone()]);
            en.gravity += b.body.gravity_energy(self.gravity, &q[r]);
        }
        for (i, el) in self.elements.iter().enumerate() {
            let st = ws.el[i];
            en.elastic += el.law.potential(st.ext);
            en.dissipation += el.law.dissipation(st.ext, st.rate);
            // Power the road puts in: −f·(∂e/∂t from the road terms).
            for term in &self.terms[el.terms.0..el.terms.1] {
                if let Term::Road { contact, coeff } = *term {
                    en.road_power -= st.force * coeff * ws.road[contact].1;
                }
            }
        }
        en
    }
}

/// Energy bookkeeping of a state: `d/dt (kinetic + gravity + elastic) = road_power − dissipation`.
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
}

impl Energy {
    /// Kinetic + gravitational + elastic \[J\].
    pub fn total(&self) -> f64 {
        self.kinetic + self.gravity + self.elastic
    }
}
