//! Vehicle descriptions as read from TOML: `...Spec` structs with
//! `deny_unknown_fields`, and their validation into the laws, bodies and
//! profiles of `jounce-mbd`. Every error names the key (as a dotted path), the
//! value and the reason.

mod body;
mod corner;
mod damper;
pub mod dotted;
mod road;

pub use body::*;
pub use corner::*;
pub use damper::*;
pub use road::*;

use jounce_mbd::error::{finite, non_negative, positive};
/// A damper's rate law (`law = "linear" | "quadratic"`): the core's own type.
pub use jounce_mbd::DamperShape;

use jounce_mbd::{
    ActiveSkyhook, Actuation, Bumper, BumperSide, Command, Damper, Kinematics, Law, LinearSpring, ParamError,
    PositionDamper, Profile, SemiActive, SemiActiveRule, TableDamper, TableSpring, Tire,
};

use serde::{Deserialize, Serialize};

/// A whole vehicle on a road.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Gravity [m/s²].
    pub gravity: f64,
    /// Constant forward speed [km/h].
    pub speed_kmh: f64,
    /// The sprung body.
    pub body: BodySpec,
    /// One front corner.
    pub front: CornerSpec,
    /// One rear corner.
    pub rear: CornerSpec,
    /// Per-corner overrides of the axle values (full car only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_left: Option<CornerOverrideSpec>,
    /// See `front_left`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front_right: Option<CornerOverrideSpec>,
    /// See `front_left`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rear_left: Option<CornerOverrideSpec>,
    /// See `front_left`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rear_right: Option<CornerOverrideSpec>,
    /// Point masses carried by the body at its design load (a driver): part of the car
    /// the hardware is fitted for (with `attitude = "given"`, the springs' installed
    /// lengths are solved with them aboard).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub payload: Vec<PayloadSpec>,
    /// Load cases: masses added to the built car without touching its hardware
    /// (`[[load_case]]`, each with a `name` and its own `payload`); the car sinks and
    /// pitches under them. Chosen by `load`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub load_case: Vec<LoadCaseSpec>,
    /// The load the car carries in this run: a load case's `name`, or `"design"` (the
    /// default) for the design load alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<String>,
    /// Seats on their cushions, occupants on them (`[[seat]]`, [`crate::seat`]): bodies
    /// of the model, carried by the car at every load.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub seat: Vec<crate::seat::SeatSpec>,
    /// Where the car stands at static equilibrium.
    #[serde(default, skip_serializing_if = "DesignSpec::is_default")]
    pub design: DesignSpec,
    /// The road.
    pub road: RoadSpec,
}

/// The design position: the body's attitude at static equilibrium.
#[derive(Clone, Copy, Debug, PartialEq, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// How the static attitude is found.
    #[serde(default)]
    pub attitude: AttitudeSpec,
    /// Static pitch, nose-up positive \[deg\] (a rake angle); `attitude = "given"` only.
    #[serde(default)]
    pub pitch_deg: f64,
    /// Static roll, left side up positive \[deg\]; `attitude = "given"`, full car only.
    #[serde(default)]
    pub roll_deg: f64,
}

impl DesignSpec {
    fn is_default(&self) -> bool {
        *self == DesignSpec::default()
    }
}

/// How the static attitude is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AttitudeSpec {
    /// The body stands at the given attitude (`pitch_deg`, `roll_deg`) and its CG at
    /// the coordinates' zero; the build solves each spring's installed length (preload)
    /// so that static equilibrium is exactly there. The default: it is how a real car
    /// is built and how Adams Car and CarSim place one.
    #[default]
    Given,
    /// Every spring at the same free length with the body level and its CG at zero;
    /// gravity sets the static attitude (the reference car then sits nose-down).
    Gravity,
}

/// A point mass carried by the body, in the plane of its CG.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// \[kg\]
    pub mass: f64,
    /// Forward of the empty body's CG \[m\] (the body's datum: positions of payloads,
    /// load cases and seats are all measured from it, docs/conventions.md).
    pub x: f64,
    /// Left of the empty body's CG \[m\].
    #[serde(default)]
    pub y: f64,
}

/// A load case: masses the built car carries (passengers, luggage) on top of its design
/// load. Its hardware (springs' installed lengths, bump-stop gaps, a stroke-dependent
/// damper's holes) stays where the design load put it.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LoadCaseSpec {
    /// Its name (`--load-case NAME`, `load = "NAME"`); not `design`.
    pub name: String,
    /// The masses it adds.
    #[serde(default)]
    pub payload: Vec<PayloadSpec>,
}

/// The name of the design load (no load case) in `load` and `--load-case`.
pub const DESIGN_LOAD: &str = "design";

/// Largest mass a config may give \[kg\]: 1000 t, beyond any road vehicle. Beyond it the
/// static solve loses its footing in round-off and would report a singular stiffness
/// instead of the culprit.
pub const MAX_MASS: f64 = 1e6;

/// Largest design pitch or roll \[deg\] (see `DesignSpec`).
pub const MAX_ATTITUDE_DEG: f64 = 10.0;

use crate::error::{error_key, in_config_words};

pub use crate::error::{cut, toml_message, ConfigError, MAX_SHOWN};

fn chk(prefix: &str, r: Result<f64, ParamError>) -> Result<f64, ConfigError> {
    r.map_err(|e| ConfigError::at(prefix, e))
}

impl VehicleSpec {
    /// The car the linearisation about static describes exactly: small-angle
    /// kinematics, linear 1500 N·s/m dampers at both axles, no bump stops (its road
    /// unchanged). The linear car of the frequency-response check and of the ride
    /// crate's agreement tests.
    pub fn linear_variant(&self) -> VehicleSpec {
        let mut s = self.clone();
        s.body.kinematics = KinematicsSpec::SmallAngle;
        for c in [&mut s.front, &mut s.rear] {
            c.damper = DamperSpec::Linear { c: 1500.0 };
            c.bumper_jounce = None;
            c.bumper_rebound = None;
        }
        s
    }

    /// Parses a TOML document; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let spec: VehicleSpec = toml::from_str(text).map_err(|e| ConfigError::parse(origin, text, &e))?;
        spec.validate()?;
        Ok(spec)
    }

    /// Reads and validates a TOML file; relative road-file paths in it are taken from
    /// the file's folder.
    pub fn from_file(path: &std::path::Path) -> Result<Self, ConfigError> {
        let text = jounce_io::read_text(path, jounce_io::CONFIG_LIMIT, "a car config").map_err(|e| {
            ConfigError::Io { path: path.display().to_string(), source: std::io::Error::other(e.reason) }
        })?;
        let origin = path.display().to_string();
        let mut spec: VehicleSpec = toml::from_str(&text).map_err(|e| ConfigError::parse(&origin, &text, &e))?;
        spec.resolve_road_files(path.parent().unwrap_or(std::path::Path::new("")));
        spec.validate()?;
        Ok(spec)
    }

    /// A config given as a TOML table (a study's base config with its factors set):
    /// parsed and validated as [`VehicleSpec::from_file`] does, relative road-file paths
    /// taken from `dir`; `origin` names it in errors.
    pub fn from_table(table: toml::Table, origin: &str, dir: &std::path::Path) -> Result<Self, ConfigError> {
        // A table has no text for the parser to point into: its own rendering does, so
        // that the error names the dotted key (`body.mas`), not only the last part.
        let mut spec: VehicleSpec = table.clone().try_into().map_err(|e: toml::de::Error| {
            let text = toml::to_string(&table).unwrap_or_default();
            let rendered = toml::from_str::<VehicleSpec>(&text).err();
            let key = rendered.as_ref().and_then(|t| error_key(&text, t));
            let value = rendered.as_ref().and_then(|t| crate::error::quoted_literal(t.message()));
            let message = in_config_words(e.to_string().trim_end().to_string());
            ConfigError::Parse(crate::error::ParseError {
                origin: origin.into(),
                message: match &key {
                    Some(k) if !message.contains(k.as_str()) => format!("{k}: {message}"),
                    _ => message,
                },
                key,
                value: value.unwrap_or_default(),
                // A table has no lines of its own.
                line: None,
            })
        })?;
        spec.resolve_road_files(dir);
        spec.validate()?;
        Ok(spec)
    }

    /// Road and CRG files named relative to the config are read from `dir`.
    fn resolve_road_files(&mut self, dir: &std::path::Path) {
        for track in std::iter::once(&mut self.road.left).chain(self.road.right.as_mut()) {
            if let ProfileSpec::File { path: p, .. } | ProfileSpec::Crg { path: p, .. } = track {
                if std::path::Path::new(p.as_str()).is_relative() {
                    *p = dir.join(&*p).display().to_string();
                }
            }
        }
    }

    /// Speed [m/s].
    pub fn speed(&self) -> f64 {
        self.speed_kmh / 3.6
    }

    /// The override of a full-car corner (`front_left`, …), if any.
    pub fn corner_override(&self, name: &str) -> Option<&CornerOverrideSpec> {
        match name {
            "front_left" => self.front_left.as_ref(),
            "front_right" => self.front_right.as_ref(),
            "rear_left" => self.rear_left.as_ref(),
            "rear_right" => self.rear_right.as_ref(),
            _ => None,
        }
    }

    /// The corner `name` of the full car (`front_left`, …): its axle's values with its
    /// override applied.
    pub fn corner(&self, name: &str) -> CornerSpec {
        let axle = if name.starts_with("front") { &self.front } else { &self.rear };
        self.corner_override(name).map_or_else(|| axle.clone(), |o| o.apply(axle))
    }

    /// Whether the full car of this spec is left–right symmetric, so that the bicycle
    /// (and the quarter car) represent it: no corner overrides, no lateral CG offset or
    /// off-centre payload, no design roll, one road for both tracks.
    pub fn left_right_symmetric(&self) -> bool {
        CORNER_NAMES.iter().all(|n| self.corner_override(n).is_none())
            && self.body.y_cg == 0.0
            && self.payload.iter().all(|p| p.y == 0.0)
            && self.selected_load_case().ok().flatten().is_none_or(|(_, l)| l.payload.iter().all(|p| p.y == 0.0))
            && self.design.roll_deg == 0.0
            && self.road.right.as_ref().is_none_or(|r| *r == self.road.left)
    }

    /// The body with its design payload (parallel-axis terms; no products of inertia).
    pub fn mass_properties(&self) -> MassProperties {
        self.mass_properties_with(&[])
    }

    /// The body with its design payload and the load the spec selects (`load`): what
    /// the run's body carries.
    pub fn loaded_mass_properties(&self) -> Result<MassProperties, ConfigError> {
        Ok(match self.selected_load_case()? {
            Some((_, lc)) => self.mass_properties_with(&lc.payload),
            None => self.mass_properties(),
        })
    }

    /// The load case `load` names, with its index; `None` for the design load. An
    /// unknown name is refused with the known ones.
    pub fn selected_load_case(&self) -> Result<Option<(usize, &LoadCaseSpec)>, ConfigError> {
        match self.load.as_deref() {
            None | Some(DESIGN_LOAD) => Ok(None),
            Some(name) => self.load_case.iter().enumerate().find(|(_, l)| l.name == name).map(Some).ok_or_else(|| {
                let mut known: Vec<&str> = vec![DESIGN_LOAD];
                known.extend(self.load_case.iter().map(|l| l.name.as_str()));
                ConfigError::Invalid(jounce_mbd::ParamError::new(
                    "load",
                    name,
                    format!("no such load case; the config has: {}", known.join(", ")),
                ))
            }),
        }
    }

    /// Selects the load `name` (a load case's name, or `design`) for the runs built from
    /// this spec, refusing an unknown name with the known ones (key `load`): what a
    /// front end's `--load-case` or `with_load_case` does.
    pub fn select_load(&mut self, name: &str) -> Result<(), ConfigError> {
        self.load = Some(name.into());
        self.selected_load_case().map(|_| ())
    }

    /// The body with its design payload and `extra` masses.
    pub(crate) fn mass_properties_with(&self, extra: &[PayloadSpec]) -> MassProperties {
        let b = &self.body;
        let all: Vec<&PayloadSpec> = self.payload.iter().chain(extra).collect();
        let mass = b.mass + all.iter().map(|p| p.mass).sum::<f64>();
        let cx = all.iter().map(|p| p.mass * p.x).sum::<f64>() / mass;
        let cy = all.iter().map(|p| p.mass * p.y).sum::<f64>() / mass;
        let (mut i_xx, mut i_yy, mut i_zz) =
            (b.i_xx + b.mass * cy * cy, b.i_yy + b.mass * cx * cx, b.i_zz + b.mass * (cx * cx + cy * cy));
        for p in all {
            let (dx, dy) = (p.x - cx, p.y - cy);
            i_xx += p.mass * dy * dy;
            i_yy += p.mass * dx * dx;
            i_zz += p.mass * (dx * dx + dy * dy);
        }
        MassProperties { mass, cx, cy, i_xx, i_yy, i_zz }
    }

    /// Checks every value; the laws and profiles are built (and dropped) so that
    /// what is checked is exactly what will run.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_but_road()?;
        self.road.tracks(self.speed(), self.body.track_front)?;
        Ok(())
    }

    /// [`VehicleSpec::validate`] but the road's profiles, which the assembly builds
    /// (reading a road file or generating a random road once, not twice).
    pub(crate) fn validate_but_road(&self) -> Result<(), ConfigError> {
        chk("", positive("gravity", self.gravity, "m/s^2")).map_err(strip_root)?;
        chk("", non_negative("speed_kmh", self.speed_kmh, "km/h")).map_err(strip_root)?;
        let (a, bb) = self.body.geometry()?;
        let b = &self.body;
        chk("body", positive("mass", b.mass, "kg"))?;
        at_most_mass("body.mass", b.mass)?;
        chk("body", positive("i_xx", b.i_xx, "kg m^2"))?;
        chk("body", positive("i_yy", b.i_yy, "kg m^2"))?;
        chk("body", positive("i_zz", b.i_zz, "kg m^2"))?;
        chk("body", positive("track_front", b.track_front, "m"))?;
        chk("body", positive("track_rear", b.track_rear, "m"))?;
        for (name, c) in [("front", &self.front), ("rear", &self.rear)] {
            c.validate(name)?;
        }
        for name in CORNER_NAMES {
            if self.corner_override(name).is_some() {
                self.corner(name).validate(name)?;
            }
        }
        let half = 0.5 * b.track_front.min(b.track_rear);
        chk("body", finite("y_cg", b.y_cg))?;
        if b.y_cg.abs() >= half {
            return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                "body.y_cg",
                b.y_cg.to_string(),
                format!("the CG must lie between the wheels (|y_cg| < {half} m, half the narrower track)"),
            )));
        }
        chk("body", non_negative("overhang_front", b.overhang_front, "m"))?;
        chk("body", non_negative("overhang_rear", b.overhang_rear, "m"))?;
        let payloads = self.payload.iter().enumerate().map(|(i, p)| (format!("payload[{i}]"), p));
        let cases = self.load_case.iter().enumerate().flat_map(|(i, l)| {
            l.payload.iter().enumerate().map(move |(j, p)| (format!("load_case[{i}].payload[{j}]"), p))
        });
        for (key, p) in payloads.chain(cases) {
            self.check_payload(&key, p, a, bb)?;
        }
        for (i, l) in self.load_case.iter().enumerate() {
            let key = format!("load_case[{i}].name");
            if l.name.is_empty() || l.name == DESIGN_LOAD {
                return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                    key,
                    l.name.clone(),
                    format!("a load case needs a name other than `{DESIGN_LOAD}` (the design load's)"),
                )));
            }
            if self.load_case[..i].iter().any(|o| o.name == l.name) {
                return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(key, l.name.clone(), "named twice")));
            }
        }
        for (i, seat) in self.seat.iter().enumerate() {
            let key = format!("seat[{i}]");
            seat.validate(&key, self.gravity)?;
            self.on_body(&key, seat.x, seat.y, a, bb)?;
            if self.seat[..i].iter().any(|o| o.name == seat.name) {
                return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                    format!("{key}.name"),
                    seat.name.clone(),
                    "named twice",
                )));
            }
        }
        self.selected_load_case()?;
        let d = &self.design;
        chk("design", finite("pitch_deg", d.pitch_deg))?;
        chk("design", finite("roll_deg", d.roll_deg))?;
        for (what, v) in [("pitch_deg", d.pitch_deg), ("roll_deg", d.roll_deg)] {
            if d.attitude == AttitudeSpec::Gravity && v != 0.0 {
                return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                    format!("design.{what}"),
                    v.to_string(),
                    "with attitude = \"gravity\" gravity sets the attitude; give it only with \"given\"",
                )));
            }
            // Struts, tires and wheels move vertically (docs/conventions.md): a design
            // attitude beyond a few degrees is outside what a ride model represents.
            if v.abs() > MAX_ATTITUDE_DEG {
                return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                    format!("design.{what}"),
                    v.to_string(),
                    format!(
                        "beyond ±{MAX_ATTITUDE_DEG}°: struts and tires of a ride model act vertically, so a \
                         design attitude is a few degrees at most"
                    ),
                )));
            }
        }
        Ok(())
    }
}

impl VehicleSpec {
    /// A payload (of the design load or of a load case) on the body: a positive mass
    /// anywhere on the body's footprint — between the bumpers (the axles and their
    /// overhangs) and within half the wider track of the centreline.
    fn check_payload(&self, key: &str, p: &PayloadSpec, a: f64, b: f64) -> Result<(), ConfigError> {
        chk(key, positive("mass", p.mass, "kg"))?;
        at_most_mass(&format!("{key}.mass"), p.mass)?;
        self.on_body(key, p.x, p.y, a, b)
    }

    /// A point `(x, y)` \[m\] of the body, forward and left of the empty body's CG (a
    /// payload, a seat): finite and on the body's footprint — between the bumpers (the
    /// axles and their overhangs) and within half the wider track of the centreline.
    /// `key` prefixes the errors' keys (`key.x`, `key.y`).
    pub fn point_on_body(&self, key: &str, x: f64, y: f64) -> Result<(), ConfigError> {
        let (a, b) = self.body.geometry()?;
        self.on_body(key, x, y, a, b)
    }

    fn on_body(&self, key: &str, x: f64, y: f64, a: f64, b: f64) -> Result<(), ConfigError> {
        let body = &self.body;
        chk(key, finite("x", x))?;
        chk(key, finite("y", y))?;
        let p = PayloadSpec { mass: 0.0, x, y };
        let (front, rear) = (a + body.overhang_front, -(b + body.overhang_rear));
        if p.x > front || p.x < rear {
            return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                format!("{key}.x"),
                p.x.to_string(),
                format!(
                    "outside the body: it runs from {rear} m (rear axle + body.overhang_rear) to {front} m (front axle \
                     + body.overhang_front) from the empty body's CG"
                ),
            )));
        }
        let half_wide = 0.5 * body.track_front.max(body.track_rear);
        if (p.y + body.y_cg).abs() > half_wide {
            return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
                format!("{key}.y"),
                p.y.to_string(),
                format!(
                    "outside the body: {} m from the centreline, beyond half the wider track ({half_wide} m)",
                    p.y + body.y_cg
                ),
            )));
        }
        Ok(())
    }
}

/// Refuses a mass beyond [`MAX_MASS`], naming its key: one check for the body, every
/// corner (axle or override) and every payload.
fn at_most_mass(key: &str, m: f64) -> Result<(), ConfigError> {
    if m > MAX_MASS {
        return Err(ConfigError::Invalid(jounce_mbd::ParamError::new(
            key,
            format!("{m:e}"),
            format!("heavier than any road vehicle (at most {MAX_MASS:e} kg): is it in kg?"),
        )));
    }
    Ok(())
}

/// Whether a defaulted length is left at 0 (serde's `skip_serializing_if`).
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn strip_root(e: ConfigError) -> ConfigError {
    match e {
        ConfigError::Invalid(jounce_mbd::ParamError { key, value, reason, .. }) => {
            ConfigError::Invalid(jounce_mbd::ParamError::new(key.trim_start_matches('.').to_string(), value, reason))
        }
        other => other,
    }
}

#[cfg(test)]
mod message_tests {
    use super::*;

    /// The reference config with `from` replaced by `to` once: these tests are of the
    /// parser's messages at a place in the text, so they edit the text, and the edit must
    /// find its place (`jounce_testkit::edit::replaced`, which this crate cannot depend on).
    fn edited(from: &str, to: &str) -> String {
        assert!(crate::REFERENCE_TOML.contains(from), "the reference config has no `{from}`");
        crate::REFERENCE_TOML.replacen(from, to, 1)
    }

    /// A wrong value inside an inline tagged table, or under a header, is named by its
    /// dotted key; a value found at two keys, or a message that quotes none, is left as
    /// the parser gave it.
    #[test]
    fn a_value_in_a_tagged_table_is_named_by_its_key() {
        let car = edited("amplitude = 0.03", "amplitude = \"big\"");
        let e = VehicleSpec::from_toml(&car, "car.toml").unwrap_err().to_string();
        assert!(e.contains("road.left.amplitude = \"big\": TOML parse error at line"), "{e}");
        let car =
            edited("damper = { type = \"quadratic\", c = 3000.0 }", "damper = { type = \"quadratic\", c = true }");
        let e = VehicleSpec::from_toml(&car, "car.toml").unwrap_err().to_string();
        assert!(e.contains("front.damper.c = true"), "{e}");
    }

    fn key(e: ConfigError) -> Option<String> {
        match e {
            ConfigError::Parse(p) => p.key,
            other => panic!("not a parse error: {other}"),
        }
    }

    /// An unknown or a missing key is named by its whole dotted path, from a file and
    /// from a table (a Python dict, a study's design), which has no text of its own.
    #[test]
    fn an_unknown_or_missing_key_is_named_by_its_path() {
        let table = |text: &str| -> toml::Table { toml::from_str(text).unwrap() };
        let typo = edited("mass = 1276.0", "mas = 1276.0");
        assert_eq!(key(VehicleSpec::from_toml(&typo, "car.toml").unwrap_err()).as_deref(), Some("body.mas"));
        let e = VehicleSpec::from_table(table(&typo), "dict", std::path::Path::new("")).unwrap_err();
        assert!(e.to_string().starts_with("dict: body.mas: unknown field `mas`"), "{e}");
        assert_eq!(key(e).as_deref(), Some("body.mas"));
        // In an inline table, and a missing one.
        let typo = edited("type = \"quadratic\", c = 3000.0", "type = \"quadratic\", cc = 3000.0");
        let e = VehicleSpec::from_table(table(&typo), "dict", std::path::Path::new("")).unwrap_err();
        let k = key(e);
        assert_eq!(k.as_deref(), Some("front.damper.cc"));
        let mut t = table(crate::REFERENCE_TOML);
        t["body"].as_table_mut().unwrap().remove("mass");
        let e = VehicleSpec::from_table(t, "dict", std::path::Path::new("")).unwrap_err();
        assert_eq!(key(e).as_deref(), Some("body.mass"));
        // The negative control: the reference itself has no error to name.
        assert!(VehicleSpec::from_table(table(crate::REFERENCE_TOML), "dict", std::path::Path::new("")).is_ok());
    }
}
