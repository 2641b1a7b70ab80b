//! The builder: collects bodies, points, tracks, contacts and elements, checks each
//! as it is added, and builds the [`Model`]'s flat lists, its static equilibrium and
//! its channels.

use std::collections::HashSet;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::body::Body;
use crate::control::{Actuation, Command, Controller, Input};
use crate::element::{Anchor, ElementOptions, Measure, Origin};
use crate::error::{finite, positive, BuildError};
use crate::ids::{BodyId, CommandId, ContactId, ElementId, PointId, TrackId};
use crate::law::{ConstantForce, Damper, ForceLaw, Law};
use crate::model::{
    BodyDef, CommandDef, ContactDef, ControllerDef, ElementDef, Group, Member, Model, MovingPoint, Pin, PointDef,
    Scatter, Term, Tie,
};
use crate::road::{check_speed, Profile, Track};
use crate::workspace::{ONE, ZERO};

/// A body-fixed point as added.
#[derive(Clone, Copy, Debug)]
struct PointSpec {
    body: BodyId,
    x: f64,
    y: f64,
}

/// A contact as added.
#[derive(Clone, Debug)]
struct ContactSpec {
    name: String,
    track: usize,
    x0: f64,
}

/// Collects bodies, points, tracks, contacts and elements, then builds a [`Model`].
#[derive(Debug)]
pub struct ModelBuilder {
    gravity: f64,
    speed: f64,
    bodies: Vec<BodyDef>,
    points: Vec<PointSpec>,
    tracks: Vec<Profile>,
    contacts: Vec<ContactSpec>,
    elements: Vec<(String, Measure, Law, ElementOptions)>,
    names: HashSet<String>,
    ndof: usize,
    pins: Vec<Pin>,
    ties: Vec<Tie>,
    /// Per command: its element and command.
    commands: Vec<(usize, Command)>,
    /// Controllers as added: inputs by channel name, resolved at the build.
    controllers: Vec<ControllerSpec>,
}

/// A controller as added.
#[derive(Debug)]
struct ControllerSpec {
    name: String,
    law: Box<dyn Controller>,
    period: f64,
    inputs: Vec<Input>,
    commands: Vec<usize>,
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
            commands: vec![],
            controllers: vec![],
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
        self.bodies.push(BodyDef { name: name.into(), body, offset, datum: [0.0, 0.0] });
        Ok(id)
    }

    /// Places `body`'s datum at `(x, y)` \[m\] in its centre-of-mass frame: the fixed
    /// body point that positions given from outside (a seat) are measured from, when it
    /// is not the centre of mass (a car body whose payload moves its CG). Metadata for
    /// those who measure from it ([`Model::datum`]); the dynamics do not read it.
    pub fn datum(&mut self, body: BodyId, x: f64, y: f64) -> Result<(), BuildError> {
        let def = &mut self.bodies[body.0];
        def.body.check_point(x, y).map_err(|reason| BuildError::BadPoint { body: def.name.clone(), x, y, reason })?;
        def.datum = [x, y];
        Ok(())
    }

    /// Adds a body-fixed point at `(x, y)` \[m\] from the body's centre of mass.
    pub fn point(&mut self, body: BodyId, x: f64, y: f64) -> Result<PointId, BuildError> {
        let def = &self.bodies[body.0];
        def.body.check_point(x, y).map_err(|reason| BuildError::BadPoint { body: def.name.clone(), x, y, reason })?;
        self.points.push(PointSpec { body, x, y });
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
        self.contacts.push(ContactSpec { name: name.into(), track: track.0, x0 });
        Ok(ContactId(self.contacts.len() - 1))
    }

    /// Adds a force element named `name` (channels `<name>.deflection`, `.rate`, `.force`).
    pub fn element(
        &mut self,
        name: &str,
        measure: Measure,
        law: impl Into<Law>,
        options: ElementOptions,
    ) -> Result<ElementId, BuildError> {
        let law = law.into();
        if !measure.terms.iter().any(|(a, c)| matches!(a, Anchor::Point(_)) && *c != 0.0) {
            return Err(BuildError::ElementActsOnNoBody { element: name.into() });
        }
        for (_, c) in &measure.terms {
            finite("coefficient", *c).map_err(|source| BuildError::Param { owner: name.into(), source })?;
        }
        positive("scale", options.scale, "-").map_err(|source| BuildError::Param { owner: name.into(), source })?;
        if options.origin == Origin::Given {
            finite("offset", options.offset).map_err(|source| BuildError::Param { owner: name.into(), source })?;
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

    /// The elements added so far, with their names.
    pub fn elements(&self) -> impl Iterator<Item = (ElementId, &str)> {
        self.elements.iter().enumerate().map(|(i, e)| (ElementId(i), e.0.as_str()))
    }

    /// Fits `element` at a known `offset` \[m\] (the measure's value at which its law
    /// sees zero extension): its origin becomes [`Origin::Given`], whatever it was added
    /// with. A car carrying a load case keeps the hardware of its design build this way.
    pub fn fit(&mut self, element: ElementId, offset: f64) -> Result<(), BuildError> {
        let Some((name, _, _, options)) = self.elements.get_mut(element.0) else {
            return Err(BuildError::Design { reason: "fit names an element not in this model".into() });
        };
        finite("offset", offset).map_err(|source| BuildError::Param { owner: name.clone(), source })?;
        options.origin = Origin::Given;
        options.offset = offset;
        Ok(())
    }

    /// Adds a commanded element named `name` (a semi-active damper or a force actuator,
    /// [`crate::control`]): its force is its command's actual value times a unit law, a
    /// damper of coefficient 1 or a push of 1 N. Besides the element's channels it has
    /// `<name>.command` and `<name>.actual`. Its command is held at `command.initial`
    /// until a controller ([`ModelBuilder::controller`]) or the caller
    /// ([`Model::set_command`]) sets it.
    pub fn commanded(
        &mut self,
        name: &str,
        measure: Measure,
        command: Command,
        options: ElementOptions,
    ) -> Result<(ElementId, CommandId), BuildError> {
        let unit: Law = match command.actuation {
            Actuation::Valve(shape) => Damper::new(shape, 1.0).expect("a unit damper is valid").into(),
            Actuation::Force => ConstantForce { force: 1.0 }.into(),
        };
        if options.origin == Origin::Static {
            return Err(BuildError::Control {
                controller: name.into(),
                reason: "a commanded element does not read its extension: give it Origin::Free".into(),
            });
        }
        let element = self.element(name, measure, unit, options)?;
        self.commands.push((element.0, command));
        Ok((element, CommandId(self.commands.len() - 1)))
    }

    /// Adds a controller named `name` that samples every `period` \[s\] (at `k·period`,
    /// from t = 0), reads `inputs` (each `Σ coefficient·channel`, channels by name,
    /// checked at the build) and sets `commands` (each set by one controller at most).
    pub fn controller(
        &mut self,
        name: &str,
        law: Box<dyn Controller>,
        period: f64,
        inputs: Vec<Input>,
        commands: &[CommandId],
    ) -> Result<(), BuildError> {
        let bad = |reason: String| BuildError::Control { controller: name.into(), reason };
        positive("period", period, "s").map_err(|source| BuildError::Param { owner: name.into(), source })?;
        for c in commands {
            if c.0 >= self.commands.len() {
                return Err(bad("names a command not in this model".into()));
            }
            if let Some(other) = self.controllers.iter().find(|o| o.commands.contains(&c.0)) {
                let element = &self.elements[self.commands[c.0].0].0;
                return Err(bad(format!("`{element}` is already commanded by controller `{}`", other.name)));
            }
        }
        if commands.is_empty() {
            return Err(bad("commands nothing".into()));
        }
        self.claim(&format!("controller {name}"))?;
        self.controllers.push(ControllerSpec {
            name: name.into(),
            law,
            period,
            inputs,
            commands: commands.iter().map(|c| c.0).collect(),
        });
        Ok(())
    }

    /// Number of generalized coordinates so far.
    pub fn ndof(&self) -> usize {
        self.ndof
    }

    /// Validates, lays the model out flat, solves the static equilibrium, and returns
    /// the immutable model.
    pub fn build(self) -> Result<Model, BuildError> {
        if self.bodies.is_empty() {
            return Err(BuildError::Empty);
        }
        let installed = self.elements.iter().filter(|e| e.3.origin == Origin::Installed).count();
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
        let n = self.ndof;
        // Anchor slots: the coordinates, then the points off their body's origin, then
        // the contacts. Jacobian slots: 1, 0, then each such point's angle entries.
        let (mut n_anchors, mut n_jac) = (n, 2);
        let mut points = Vec::with_capacity(self.points.len());
        let mut moving = vec![];
        for (i, p) in self.points.iter().enumerate() {
            let b = &self.bodies[p.body.0];
            let (offset, nb) = (b.offset, b.body.ndof());
            let (anchor, slots) = if p.x == 0.0 && p.y == 0.0 {
                // At the body's origin: z and ż are its first coordinate's, and the angle
                // entries are 0 (what `x·cos α` and `y·cos α·cos φ` give there).
                (offset, [ONE, ZERO, ZERO])
            } else {
                n_anchors += 1;
                let mut slots = [ONE, ZERO, ZERO];
                for s in slots.iter_mut().take(nb).skip(1) {
                    *s = n_jac;
                    n_jac += 1;
                }
                let (body, kind) = (p.body.0, b.body.clone());
                moving.push(MovingPoint { point: i, body, kind, offset, x: p.x, y: p.y, slots: [slots[1], slots[2]] });
                (n_anchors - 1, slots)
            };
            points.push(PointDef { body: p.body, x: p.x, y: p.y, offset, anchor, slots });
        }
        let contacts: Vec<ContactDef> = self
            .contacts
            .into_iter()
            .enumerate()
            .map(|(i, c)| ContactDef { name: c.name, track: c.track, x0: c.x0, anchor: n_anchors + i })
            .collect();
        n_anchors += contacts.len();
        // Groups: elements with the same measure, in the order of their first element;
        // each keeps its members in element order (so a strut's spring, damper and stops
        // sum in the order they were added).
        let mut measures: Vec<Vec<Term>> = vec![];
        let mut member_lists: Vec<Vec<Member>> = vec![];
        let mut elements = Vec::with_capacity(self.elements.len());
        for (i, (name, measure, law, options)) in self.elements.into_iter().enumerate() {
            let terms: Vec<Term> = measure
                .terms
                .iter()
                .filter_map(|&(at, coeff)| match at {
                    Anchor::Point(p) => Some(Term { anchor: points[p.0].anchor, coeff, at }),
                    Anchor::Road(c) => Some(Term { anchor: contacts[c.0].anchor, coeff, at }),
                    Anchor::Ground => None,
                })
                .collect();
            let group = match measures.iter().position(|m| *m == terms) {
                Some(g) => g,
                None => {
                    measures.push(terms);
                    member_lists.push(vec![]);
                    measures.len() - 1
                }
            };
            let from_static = options.origin == Origin::Static;
            let command = self.commands.iter().position(|c| c.0 == i);
            member_lists[group].push(Member {
                element: i,
                law,
                scale: options.scale,
                e_ref: if options.origin == Origin::Given { options.offset } else { 0.0 },
                from_static,
                command,
            });
            elements.push(ElementDef { name, options, group, member: usize::MAX });
        }
        let (mut groups, mut terms, mut members, mut scatter) = (vec![], vec![], vec![], vec![]);
        for (measure, list) in measures.into_iter().zip(member_lists) {
            let (t0, m0, s0) = (terms.len(), members.len(), scatter.len());
            for term in &measure {
                if let Anchor::Point(p) = term.at {
                    let pd = &points[p.0];
                    let nb = self.bodies[pd.body.0].body.ndof();
                    for (k, &slot) in pd.slots.iter().enumerate().take(nb) {
                        // A zero entry adds `f·c·0`: nothing but the sign of a zero.
                        if slot != ZERO {
                            scatter.push(Scatter { dof: pd.offset + k, slot, coeff: term.coeff });
                        }
                    }
                }
            }
            terms.extend(measure);
            for m in list {
                elements[m.element].member = members.len();
                members.push(m);
            }
            let pair = match &terms[t0..] {
                [a, b] => Some([(a.anchor, a.coeff), (b.anchor, b.coeff)]),
                _ => None,
            };
            groups.push(Group {
                terms: (t0, terms.len()),
                members: (m0, members.len()),
                scatter: (s0, scatter.len()),
                pair,
            });
        }
        let breakpoint_times = breakpoint_times(&self.tracks, &contacts, self.speed);
        let rotating = (0..self.bodies.len()).filter(|&b| self.bodies[b].body.ndof() > 1).collect();
        let commands = self
            .commands
            .iter()
            .map(|&(element, command)| CommandDef {
                name: elements[element].name.clone(),
                element,
                command,
                controller: None,
            })
            .collect();
        static NEXT_ID: AtomicU64 = AtomicU64::new(0);
        let mut model = Model {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            gravity: self.gravity,
            speed: self.speed,
            ndof: n,
            bodies: self.bodies,
            rotating,
            points,
            moving,
            tracks: self.tracks.into_iter().map(Track::new).collect(),
            contacts,
            elements,
            groups,
            terms,
            members,
            scatter,
            n_anchors,
            n_jac,
            q_static: vec![],
            e_static: vec![],
            f_static: vec![],
            breakpoint_times,
            channels: vec![],
            pins: self.pins,
            ties: self.ties,
            commands,
            controllers: vec![],
            sample_periods: vec![],
            compiled: Default::default(),
        };
        crate::equilibrium::settle(&mut model)?;
        model.channels = crate::channels::channel_list(&model);
        let mut memory = 0;
        for (j, c) in self.controllers.into_iter().enumerate() {
            let mut inputs = Vec::with_capacity(c.inputs.len());
            for input in &c.inputs {
                let mut resolved = Vec::with_capacity(input.len());
                for (channel, coeff) in input {
                    let Some(i) = model.channel_index(channel) else {
                        return Err(BuildError::Control {
                            controller: c.name,
                            reason: format!("reads `{channel}`, which is not a channel of this model"),
                        });
                    };
                    finite("coefficient", *coeff)
                        .map_err(|source| BuildError::Param { owner: c.name.clone(), source })?;
                    resolved.push((i, *coeff));
                }
                inputs.push(resolved);
            }
            for &k in &c.commands {
                model.commands[k].controller = Some(j);
            }
            let n = c.law.memory();
            model.controllers.push(ControllerDef {
                name: c.name,
                law: c.law,
                period: c.period,
                inputs,
                commands: c.commands,
                memory: (memory, memory + n),
            });
            memory += n;
        }
        let mut periods: Vec<f64> = model.controllers.iter().map(|c| c.period).collect();
        periods.sort_by(f64::total_cmp);
        periods.dedup();
        model.sample_periods = periods;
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
