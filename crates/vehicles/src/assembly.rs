//! The three cars, assembled from generic parts by one corner builder.
//!
//! No equation of motion is written here: a car is a body, four (or two, or one)
//! corners — wheel, spring, damper, bump stops, tire — and road contacts. The
//! bicycle is the model *equivalent to the symmetric full car*: each axle lumps
//! its two corners (2·m', and every law scaled by 2), with the whole body's M
//! and I_yy (fact 1 of `reference-case.md`).

use jounce_mbd::{
    Body, BodyId, BumperSide, ContactId, ElementId, ElementOptions, Measure, Model, ModelBuilder, Origin, ParamError,
    PointId, TrackId,
};

use crate::spec::{AttitudeSpec, ConfigError, CornerSpec, DamperParts, VehicleSpec, CORNER_NAMES};

/// Which axle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axle {
    /// Front.
    Front,
    /// Rear.
    Rear,
}

impl Axle {
    /// `front` or `rear`.
    pub fn name(self) -> &'static str {
        match self {
            Axle::Front => "front",
            Axle::Rear => "rear",
        }
    }
}

/// Which model of the vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// One corner with its share of the sprung mass (2 DOF).
    Quarter(Axle),
    /// Bounce, pitch and two lumped wheel hops (4 DOF).
    Bicycle,
    /// Bounce, pitch, roll and four wheel hops (7 DOF).
    Full,
}

impl std::fmt::Display for Layout {
    /// In the CLI's words: `quarter car (front)`, `bicycle`, `full car`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Layout::Quarter(axle) => write!(f, "quarter car ({})", axle.name()),
            Layout::Bicycle => f.write_str("bicycle"),
            Layout::Full => f.write_str("full car"),
        }
    }
}

/// The handles of one assembled corner.
#[derive(Clone, Debug)]
pub struct CornerHandles {
    /// `front`, `rear_left`, …
    pub name: String,
    /// The wheel body.
    pub wheel: BodyId,
    /// The wheel's centre.
    pub wheel_point: PointId,
    /// Where the strut attaches on the body.
    pub body_point: PointId,
    /// The road contact.
    pub contact: ContactId,
    /// Spring, damper, tire and (where configured) bump stops.
    pub spring: ElementId,
    /// Damper.
    pub damper: ElementId,
    /// Tire.
    pub tire: ElementId,
    /// The jounce (compression) bump stop, where configured.
    pub bumper_jounce: Option<ElementId>,
    /// The rebound stop, where configured.
    pub bumper_rebound: Option<ElementId>,
    /// The config key its values come from (`front`, or `front_left` when overridden).
    pub key: String,
}

impl CornerHandles {
    /// The bump stops it has (jounce first).
    pub fn stops(&self) -> impl Iterator<Item = ElementId> + '_ {
        self.bumper_jounce.iter().chain(self.bumper_rebound.iter()).copied()
    }
}

/// The handles of one seat on its cushion (a `[[seat]]` of the config).
#[derive(Clone, Debug)]
pub struct SeatHandles {
    /// Its name (`driver`, …).
    pub name: String,
    /// The seat mass.
    pub seat: BodyId,
    /// The point of the body under it, where the cushion is joined.
    pub floor: PointId,
    /// The occupant's mass on the seat, where configured.
    pub occupant: Option<BodyId>,
}

/// The typed handles of a built car's parts: what every consumer (metrics, the
/// spectral prediction, study outputs, figures, validation) finds them by. Names are
/// made once, by the assembly, for people and files; nothing finds a part by its name.
#[derive(Clone, Debug)]
pub struct Handles {
    /// The sprung body.
    pub body: BodyId,
    /// The corners, in the order they were assembled (front before rear, left before right).
    pub corners: Vec<CornerHandles>,
    /// The seats on their cushions.
    pub seats: Vec<SeatHandles>,
}

impl Handles {
    /// The corner named `name` (`front`, `rear_left`, …).
    pub fn corner(&self, name: &str) -> Option<&CornerHandles> {
        self.corners.iter().find(|c| c.name == name)
    }

    /// The seat named `name`.
    pub fn seat(&self, name: &str) -> Option<&SeatHandles> {
        self.seats.iter().find(|s| s.name == name)
    }
}

/// A built car: its model and the handles of its parts. It reads as the [`Model`] it
/// holds (`Deref`), so whatever takes a model takes a car.
#[derive(Debug)]
pub struct CarModel {
    /// The model.
    pub model: Model,
    /// Its parts.
    pub handles: Handles,
    /// The layout it was built as.
    pub layout: Layout,
}

impl CarModel {
    /// Each road contact's side, in the model's contact order: 0 left (and the one track
    /// of the bicycle and the quarter car), 1 right — what a two-track road input (a
    /// frequency response's anti-phase) drives, whether or not the two sides read one
    /// road profile.
    pub fn contact_sides(&self) -> Vec<usize> {
        let mut sides = vec![0; self.model.ncontacts()];
        for c in &self.handles.corners {
            if c.name.ends_with("_right") {
                sides[c.contact.index()] = 1;
            }
        }
        sides
    }
}

impl std::ops::Deref for CarModel {
    type Target = Model;
    fn deref(&self) -> &Model {
        &self.model
    }
}

/// A vehicle being assembled: add your own bodies and elements to `builder`
/// (a seat, an engine on mounts), then [`Assembly::build`].
#[derive(Debug)]
pub struct Assembly {
    /// The generic builder holding the vehicle so far.
    pub builder: ModelBuilder,
    /// The sprung body.
    pub body: BodyId,
    /// The corners.
    pub corners: Vec<CornerHandles>,
    /// The seats.
    pub seats: Vec<SeatHandles>,
    /// The layout.
    pub layout: Layout,
    /// The design attitude as given (`None`: the attitude from gravity), for errors.
    design: Option<String>,
    /// The load case this assembly carries (index and name), for errors.
    load_case: Option<(usize, String)>,
}

impl Assembly {
    /// Validates and solves the static equilibrium. At the design position, a car whose
    /// springs or tires would have to pull to hold it there is refused, naming the
    /// design and the element.
    pub fn build(self) -> Result<CarModel, ConfigError> {
        let Assembly { builder, body, corners, seats, layout, design, load_case } = self;
        let unreachable = |design: &str, reason: String| {
            ConfigError::Invalid(jounce_mbd::ParamError::new(
                "design.attitude",
                design.to_string(),
                format!("the springs cannot hold the body at this design position: {reason}"),
            ))
        };
        let model = builder.build().map_err(|e| match (&design, e) {
            (Some(d), jounce_mbd::BuildError::Equilibrium { reason }) => unreachable(d, reason),
            (_, other) => ConfigError::Build(other),
        })?;
        // Coil springs and tires push; one that must pull (or carry nothing) at rest
        // means the load lies outside what the corners support. At a design position
        // the springs cannot hold the attitude; in a load case (the design load's
        // hardware) the wheel lifts off or the spring unseats.
        let refuse = |what: &str, corner: &str, f: f64| match (&design, &load_case) {
            (Some(d), _) => Some(unreachable(
                d,
                format!(
                    "the {what} of corner {corner} would have to carry {f:.3} N (it can only push); move the CG or \
                     payload inside the wheels"
                ),
            )),
            (None, Some((i, name))) => Some(ConfigError::Invalid(jounce_mbd::ParamError::new(
                format!("load_case[{i}].payload"),
                name.clone(),
                format!(
                    "at the static equilibrium of this load case the {what} of corner {corner} would carry {f:.3} N \
                     (it can only push): the wheel lifts off; move the masses inside the wheels"
                ),
            ))),
            (None, None) => None,
        };
        for c in &corners {
            for (id, what) in [(c.spring, "spring"), (c.tire, "tire")] {
                let f = model.static_force(id);
                if f <= 0.0 {
                    if let Some(e) = refuse(what, &c.name, f) {
                        return Err(e);
                    }
                }
            }
        }
        static_state_is_a_car(&model, body, &corners)?;
        Ok(CarModel { model, handles: Handles { body, corners, seats }, layout })
    }
}

/// Builds a layout of `spec` at static equilibrium, carrying the load `spec.load`
/// selects (the design load unless a load case is named).
pub fn build(spec: &VehicleSpec, layout: Layout) -> Result<CarModel, ConfigError> {
    assemble(spec, layout)?.build()
}

/// Builds the car of `spec` at its design load, whatever `spec.load` selects: the car
/// whose static state is the design position, against which a load case's sag is told.
pub fn build_design(spec: &VehicleSpec, layout: Layout) -> Result<CarModel, ConfigError> {
    assemble_design(spec, layout)?.build()
}

/// [`assemble`] at the design load, whatever `spec.load` selects.
pub fn assemble_design(spec: &VehicleSpec, layout: Layout) -> Result<Assembly, ConfigError> {
    assemble_at(spec, layout, None)
}

/// Assembles a layout of `spec` without building it, carrying the load `spec.load`
/// selects. A load case is the design-load car (built first, for its hardware: every
/// element's installed length, gap and hole positions) with the load case's masses
/// aboard, its body free to settle under gravity: nothing is pinned, nothing re-solved.
pub fn assemble(spec: &VehicleSpec, layout: Layout) -> Result<Assembly, ConfigError> {
    match spec.selected_load_case()? {
        None => assemble_design(spec, layout),
        Some(_) => assemble_loaded(spec, layout, &build_design(spec, layout)?.model),
    }
}

/// [`assemble`] of the load case `spec.load` selects (the design load if none) with the
/// hardware of `design`, the design-load car already built: for callers that need both.
pub(crate) fn assemble_loaded(spec: &VehicleSpec, layout: Layout, design: &Model) -> Result<Assembly, ConfigError> {
    let hardware =
        spec.selected_load_case()?.map(|(index, lc)| Hardware { design, index, payload: &lc.payload, name: &lc.name });
    assemble_at(spec, layout, hardware)
}

/// The design-load car whose hardware a load case keeps, and the load case.
#[derive(Clone, Copy)]
struct Hardware<'a> {
    design: &'a Model,
    index: usize,
    payload: &'a [crate::spec::PayloadSpec],
    name: &'a str,
}

fn assemble_at(spec: &VehicleSpec, layout: Layout, hardware: Option<Hardware>) -> Result<Assembly, ConfigError> {
    // The road's profiles are checked where they are built, below.
    spec.validate_but_road()?;
    let (a, b) = spec.body.geometry()?;
    let wheelbase = a + b;
    let speed = spec.speed();
    let mut mb = ModelBuilder::new(spec.gravity, speed)?;
    let (left, right) = spec.road.tracks(speed, spec.body.track_front)?;
    let left = mb.track(left)?;
    let right = match right {
        Some(profile) => {
            if layout != Layout::Full {
                // The profile as the config writes it, not as Rust prints it.
                let written = spec
                    .road
                    .right
                    .as_ref()
                    .and_then(|r| toml::Value::try_from(r).ok())
                    .map_or_else(String::new, |v| v.to_string());
                return Err(ConfigError::Invalid(ParamError::new(
                    "road.right",
                    written,
                    "differs from road.left, but the bicycle and quarter car see one track; use the full car",
                )));
            }
            mb.track(profile)?
        }
        None => left,
    };
    refuse_unrepresentable(spec, layout)?;
    let kin = spec.body.kinematics();
    let m = spec.body.mass;
    let mp = match hardware {
        Some(h) => spec.mass_properties_with(h.payload),
        None => spec.mass_properties(),
    };
    // A load case pins nothing: its hardware comes from the design build below.
    let given = spec.design.attitude == AttitudeSpec::Given && hardware.is_none();
    // Springs: installed lengths solved for the design position, or one free length.
    let spring_origin = if given { Origin::Installed } else { Origin::Free };
    let mut corners = vec![];
    let body;
    // Axle positions from the combined CG (the payload moves it).
    let (xf, xr) = (a - mp.cx, -b - mp.cx);
    match layout {
        Layout::Quarter(axle) => {
            // The corner's static load: the lever rule holds exactly for the rigid body
            // (moments about the CG balance as F_f·a·cos α = F_r·b·cos α).
            let share = match axle {
                Axle::Front => -xr / wheelbase,
                Axle::Rear => xf / wheelbase,
            };
            body = mb.body("body", Body::PointMass { mass: 0.5 * mp.mass * share })?;
            let p = mb.center(body)?;
            let (corner, x0) = axle_data(spec, axle, wheelbase);
            corners.push(add_corner(&mut mb, axle.name(), corner, axle.name(), p, left, x0, 1.0, spring_origin)?);
            if given {
                mb.pin(body, 0, 0.0)?;
            }
        }
        Layout::Bicycle => {
            body = mb.body("body", Body::Planar { mass: mp.mass, i_yy: mp.i_yy, kinematics: kin })?;
            mb.datum(body, -mp.cx, 0.0)?;
            for (axle, x) in [(Axle::Front, xf), (Axle::Rear, xr)] {
                let p = mb.point(body, x, 0.0)?;
                let (corner, x0) = axle_data(spec, axle, wheelbase);
                corners.push(add_corner(&mut mb, axle.name(), corner, axle.name(), p, left, x0, 2.0, spring_origin)?);
            }
            if given {
                mb.pin(body, 0, 0.0)?;
                mb.pin(body, 1, spec.design.pitch_deg.to_radians())?;
            }
        }
        Layout::Full => {
            body = mb.body(
                "body",
                Body::Rigid { mass: mp.mass, i_xx: mp.i_xx, i_yy: mp.i_yy, i_zz: mp.i_zz, kinematics: kin },
            )?;
            mb.datum(body, -mp.cx, -mp.cy)?;
            // Lateral positions from the combined CG: the centreline lies y_cg + cy to its right.
            let yc = spec.body.y_cg + mp.cy;
            for (axle, x, track) in [(Axle::Front, xf, spec.body.track_front), (Axle::Rear, xr, spec.body.track_rear)] {
                let (axle_spec, x0) = axle_data(spec, axle, wheelbase);
                let mut pair = vec![];
                for (side, y, road) in [("left", 0.5 * track - yc, left), ("right", -0.5 * track - yc, right)] {
                    let p = mb.point(body, x, y)?;
                    let name = format!("{}_{side}", axle.name());
                    let corner = spec.corner(&name);
                    let key = if spec.corner_override(&name).is_some() { name.clone() } else { axle.name().into() };
                    pair.push(add_corner(&mut mb, &name, &corner, &key, p, road, x0, 1.0, spring_origin)?);
                }
                if let Some(k) = axle_spec.antiroll {
                    // The bar twists with the difference of the two suspension deflections.
                    // At the design position its links are set so that it is unloaded there.
                    let (l, r) = (&pair[0], &pair[1]);
                    let measure = Measure::between(l.body_point, l.wheel_point)
                        .minus(&Measure::between(r.body_point, r.wheel_point));
                    let law = jounce_mbd::LinearSpring::new(k).map_err(|e| ConfigError::at(axle.name(), e))?;
                    let origin = if given { Origin::Static } else { Origin::Free };
                    mb.element(
                        &format!("antiroll.{}", axle.name()),
                        measure,
                        law,
                        ElementOptions { origin, ..ElementOptions::default() },
                    )?;
                }
                corners.extend(pair);
            }
            if given {
                mb.pin(body, 0, 0.0)?;
                mb.pin(body, 1, spec.design.pitch_deg.to_radians())?;
                mb.pin(body, 2, spec.design.roll_deg.to_radians())?;
                // Four springs hold three body coordinates: the fourth condition is the
                // diagonal balance a corner-weighting setup aims for, 50 % cross weight
                // on the tire contact patches (front-left + rear-right = front-right +
                // rear-left). A symmetric car meets it by symmetry.
                let tire = |n: &str| corners.iter().find(|c| c.name == n).map(|c| c.tire).expect("four corners");
                let terms = vec![
                    (tire("front_left"), 1.0),
                    (tire("front_right"), -1.0),
                    (tire("rear_left"), -1.0),
                    (tire("rear_right"), 1.0),
                ];
                mb.tie("cross_weight", terms, 0.0)?;
            }
        }
    }
    let seats = add_seats(&mut mb, spec, layout, body, (mp.cx, mp.cy))?;
    let design = given.then(|| {
        let d = &spec.design;
        format!("given (pitch_deg = {}, roll_deg = {}; {} kg of payload)", d.pitch_deg, d.roll_deg, mp.mass - m)
    });
    if let Some(h) = hardware {
        fit_hardware(&mut mb, h.design)?;
    }
    let load_case = hardware.map(|h| (h.index, h.name.to_string()));
    Ok(Assembly { builder: mb, body, corners, seats, layout, design, load_case })
}

/// Adds each seat of `spec` ([`crate::seat`]) to `body`, whose datum (the empty CG) lies
/// `datum` \[m\] behind and right of its centre of mass: the seat mass on its cushion's
/// spring and damper at the seat's point, and the occupant on the seat mass. The quarter
/// car's body is a point and the bicycle's has no roll: there a seat sits on the body's
/// one point, or on its centreline.
fn add_seats(
    mb: &mut ModelBuilder,
    spec: &VehicleSpec,
    layout: Layout,
    body: BodyId,
    datum: (f64, f64),
) -> Result<Vec<SeatHandles>, ConfigError> {
    let mut seats = vec![];
    for (i, s) in spec.seat.iter().enumerate() {
        let key = format!("seat[{i}]");
        let floor = match layout {
            Layout::Quarter(_) => mb.center(body)?,
            Layout::Bicycle => mb.point(body, s.x - datum.0, 0.0)?,
            Layout::Full => mb.point(body, s.x - datum.0, s.y - datum.1)?,
        };
        let seat = mb.body(&format!("seat.{}", s.name), Body::PointMass { mass: s.mass })?;
        let seat_point = mb.center(seat)?;
        let cushion = Measure::between(seat_point, floor);
        let k = jounce_mbd::LinearSpring::new(s.stiffness).map_err(|e| ConfigError::at(&key, e))?;
        let c = jounce_mbd::Damper::new(jounce_mbd::DamperShape::Linear, s.damping)
            .map_err(|e| ConfigError::at(&key, e))?;
        mb.element(&format!("cushion.{}", s.name), cushion.clone(), k, ElementOptions::default())?;
        mb.element(&format!("cushion_damper.{}", s.name), cushion, c, ElementOptions::default())?;
        let mut occupant = None;
        if let Some(o) = &s.occupant {
            let key = format!("{key}.occupant");
            let (ko, co) = o.stiffness_damping();
            let person = mb.body(&format!("occupant.{}", s.name), Body::PointMass { mass: o.mass })?;
            let person_point = mb.center(person)?;
            let spring = Measure::between(person_point, seat_point);
            let k = jounce_mbd::LinearSpring::new(ko).map_err(|e| ConfigError::at(&key, e))?;
            let c =
                jounce_mbd::Damper::new(jounce_mbd::DamperShape::Linear, co).map_err(|e| ConfigError::at(&key, e))?;
            mb.element(&format!("occupant_spring.{}", s.name), spring.clone(), k, ElementOptions::default())?;
            mb.element(&format!("occupant_damper.{}", s.name), spring, c, ElementOptions::default())?;
            occupant = Some(person);
        }
        seats.push(SeatHandles { name: s.name.clone(), seat, floor, occupant });
    }
    Ok(seats)
}

/// Fits every element of a load case's car at the offset its namesake has in the
/// design-load car: springs at their installed lengths, bump stops and stroke-dependent
/// dampers measured from the design position (so a load closes the stops' gaps and
/// moves the piston across the holes), the rest from their free length as before. The
/// two cars are assembled by the same code, so their elements match by name.
fn fit_hardware(mb: &mut ModelBuilder, design: &Model) -> Result<(), ConfigError> {
    let fitted: Vec<(ElementId, f64)> = mb
        .elements()
        .map(|(id, name)| {
            design.element_by_name(name).map(|d| (id, design.extension_offset(d))).ok_or_else(|| {
                ConfigError::Build(jounce_mbd::BuildError::Design {
                    reason: format!("element `{name}` of the load case has no namesake in the design-load car"),
                })
            })
        })
        .collect::<Result<_, _>>()?;
    for (id, offset) in fitted {
        mb.fit(id, offset)?;
    }
    Ok(())
}

/// Largest static compression of a suspension spring from its free length \[m\]: no
/// car's coil spring is longer than this, so more means a rate in the wrong unit.
pub const MAX_SPRING_COMPRESSION: f64 = 1.0;
/// Largest static tire deflection \[m\]: a tire's section is 0.1–0.2 m high.
pub const MAX_TIRE_DEFLECTION: f64 = 0.2;

/// Refuses a static state that no car has — a spring compressed further than any
/// spring is long, a wheel sunk into the road, a body tipped beyond the design range —
/// naming the element, the number and the key (a 1 N/m spring sags a body by
/// kilometres and pitches it by −90°, which would otherwise simulate with exit 0).
fn static_state_is_a_car(model: &Model, body: BodyId, corners: &[CornerHandles]) -> Result<(), ConfigError> {
    for c in corners {
        let compression = -model.static_extension(c.spring);
        if compression > MAX_SPRING_COMPRESSION {
            return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                format!("{}.spring", c.key),
                format!("static compression {compression:.4e} m"),
                format!(
                    "the spring of corner {} is compressed by more than any suspension spring is long \
                     ({MAX_SPRING_COMPRESSION} m) to carry its {:.1} N: is its rate in N/m?",
                    c.name,
                    model.static_force(c.spring)
                ),
            )));
        }
        let deflection = -model.static_extension(c.tire);
        if deflection > MAX_TIRE_DEFLECTION {
            return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                format!("{}.tire.stiffness", c.key),
                format!("static deflection {deflection:.4e} m"),
                format!(
                    "the wheel of corner {} sinks into the road by more than a tire is high \
                     ({MAX_TIRE_DEFLECTION} m): is the stiffness in N/m?",
                    c.name
                ),
            )));
        }
    }
    let o = model.body_offset(body);
    let b = model.body(body);
    for (k, dof) in b.dof_names().iter().enumerate().skip(1) {
        let deg = model.q_static()[o + k].to_degrees();
        if deg.abs() > crate::spec::MAX_ATTITUDE_DEG {
            return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                "design.attitude",
                format!("static {dof} {deg:.3}°"),
                format!(
                    "the body settles beyond ±{}° (struts and tires of a ride model act vertically): check the \
                     springs' rates, or build it at its design position",
                    crate::spec::MAX_ATTITUDE_DEG
                ),
            )));
        }
    }
    Ok(())
}

/// Refuses what a layout cannot represent, naming the key: the bicycle and the quarter
/// car have one corner per axle and no roll, the quarter car no attitude at all.
fn refuse_unrepresentable(spec: &VehicleSpec, layout: Layout) -> Result<(), ConfigError> {
    if layout == Layout::Full {
        return Ok(());
    }
    let what = match layout {
        Layout::Bicycle => "the bicycle model",
        _ => "the quarter car",
    };
    let refuse = |key: String, value: String, why: &str| {
        Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
            key,
            value,
            format!("{what} cannot represent {why}; use the full car"),
        )))
    };
    for name in CORNER_NAMES {
        if let Some(o) = spec.corner_override(name) {
            let keys = toml::to_string(o).unwrap_or_default().replace('\n', "; ");
            return refuse(
                name.into(),
                format!("{{ {} }}", keys.trim_end_matches("; ")),
                "a corner that differs from its axle",
            );
        }
    }
    if spec.body.y_cg != 0.0 {
        return refuse("body.y_cg".into(), spec.body.y_cg.to_string(), "a lateral CG offset");
    }
    // The design payload and the selected load case's, each by its own key.
    let design = spec.payload.iter().enumerate().map(|(i, p)| (format!("payload[{i}].y"), p));
    let case = spec.selected_load_case()?.into_iter().flat_map(|(i, lc)| {
        lc.payload.iter().enumerate().map(move |(j, p)| (format!("load_case[{i}].payload[{j}].y"), p))
    });
    for (key, p) in design.chain(case) {
        if p.y != 0.0 {
            return refuse(key, p.y.to_string(), "a payload off the centreline");
        }
    }
    if spec.design.roll_deg != 0.0 {
        return refuse("design.roll_deg".into(), spec.design.roll_deg.to_string(), "a roll angle");
    }
    if matches!(layout, Layout::Quarter(_)) && spec.design.pitch_deg != 0.0 {
        return refuse("design.pitch_deg".into(), spec.design.pitch_deg.to_string(), "a pitch angle");
    }
    Ok(())
}

fn axle_data(spec: &VehicleSpec, axle: Axle, wheelbase: f64) -> (&CornerSpec, f64) {
    // Stations at t = 0: the front axle at 0, the rear a wheelbase behind.
    match axle {
        Axle::Front => (&spec.front, 0.0),
        Axle::Rear => (&spec.rear, -wheelbase),
    }
}

/// The one corner builder: wheel, spring, damper, bump stops and tire between
/// `body_point` and a contact on `track` at station `x0`, every mass and force
/// multiplied by `scale` (2 to lump an axle).
#[allow(clippy::too_many_arguments)]
fn add_corner(
    mb: &mut ModelBuilder,
    name: &str,
    spec: &CornerSpec,
    key: &str,
    body_point: PointId,
    track: TrackId,
    x0: f64,
    scale: f64,
    spring_origin: Origin,
) -> Result<CornerHandles, ConfigError> {
    // The bicycle's element stands for the two corners of its axle (fact 1).
    let options = |origin, load_channel| ElementOptions { origin, load_channel, scale, ..ElementOptions::default() };
    let wheel = mb.body(&format!("wheel.{name}"), Body::PointMass { mass: scale * spec.unsprung_mass })?;
    let wheel_point = mb.center(wheel)?;
    let contact = mb.contact(name, track, x0)?;
    // The strut's upper end: the body, or a top mount on its bushing.
    let upper = match &spec.top_mount {
        None => body_point,
        Some(m) => {
            let mount = mb.body(&format!("mount.{name}"), Body::PointMass { mass: scale * m.mass })?;
            let mount_point = mb.center(mount)?;
            let bushing = Measure::between(body_point, mount_point);
            let key = format!("{key}.top_mount");
            let k = jounce_mbd::LinearSpring::new(m.stiffness).map_err(|e| ConfigError::at(&key, e))?;
            let c = jounce_mbd::Damper::new(jounce_mbd::DamperShape::Linear, m.damping)
                .map_err(|e| ConfigError::at(&key, e))?;
            mb.element(&format!("bushing.{name}"), bushing.clone(), k, options(Origin::Free, false))?;
            mb.element(&format!("bushing_damper.{name}"), bushing, c, options(Origin::Free, false))?;
            mount_point
        }
    };
    let strut = Measure::between(upper, wheel_point);
    let spring = mb.element(
        &format!("spring.{name}"),
        strut.clone(),
        spec.spring.to_law(&format!("{key}.spring"))?,
        options(spring_origin, false),
    )?;
    let damper_name = format!("damper.{name}");
    let wheel_z_dot = format!("wheel.{name}.z_dot");
    // The body's vertical velocity above the corner: the strut's rate plus the wheel's,
    // plus the top-mount bushing's where there is one (every measure is upper − lower).
    let mut body_velocity: Vec<(String, f64)> = vec![(format!("{damper_name}.rate"), 1.0), (wheel_z_dot.clone(), 1.0)];
    if spec.top_mount.is_some() {
        body_velocity.push((format!("bushing.{name}.rate"), 1.0));
    }
    let damper = match spec.damper.parts(&format!("{key}.damper"))? {
        DamperParts::Passive(law) => mb.element(
            &damper_name,
            strut.clone(),
            law,
            // A stroke-dependent damper's holes are placed along the stroke from the design
            // position; the others do not read the extension.
            options(if spec.damper.is_position_dependent() { Origin::Static } else { Origin::Free }, false),
        )?,
        DamperParts::SemiActive { command, rule, period } => {
            let (element, cmd) = mb.commanded(&damper_name, strut.clone(), command, options(Origin::Free, false))?;
            let inputs = vec![
                body_velocity.clone(),
                vec![(format!("{damper_name}.rate"), 1.0)],
                vec![(wheel_z_dot.clone(), 1.0)],
            ];
            mb.controller(&damper_name, Box::new(rule), period, inputs, &[cmd])?;
            element
        }
    };
    if let Some(a) = &spec.actuator {
        let actuator_name = format!("actuator.{name}");
        let (command, controller) = a.parts(&format!("{key}.actuator"))?;
        let (_, cmd) = mb.commanded(&actuator_name, strut.clone(), command, options(Origin::Free, false))?;
        if let Some((rule, period)) = controller {
            mb.controller(&actuator_name, Box::new(rule), period, vec![body_velocity], &[cmd])?;
        }
    }
    let stop = options(Origin::Static, false);
    let mut stops = [None, None];
    for (slot, (side, b, kind)) in stops.iter_mut().zip([
        (BumperSide::Jounce, &spec.bumper_jounce, "bumper_jounce"),
        (BumperSide::Rebound, &spec.bumper_rebound, "bumper_rebound"),
    ]) {
        if let Some(b) = b {
            let law = b.to_law(side, &format!("{key}.{kind}"))?;
            *slot = Some(mb.element(&format!("{kind}.{name}"), strut.clone(), law, stop)?);
        }
    }
    let tire = mb.element(
        &format!("tire.{name}"),
        Measure::between(wheel_point, contact),
        spec.tire.to_law(&format!("{key}.tire"))?,
        options(Origin::Free, true),
    )?;
    Ok(CornerHandles {
        name: name.into(),
        wheel,
        wheel_point,
        body_point,
        contact,
        spring,
        damper,
        tire,
        bumper_jounce: stops[0],
        bumper_rebound: stops[1],
        key: key.into(),
    })
}
