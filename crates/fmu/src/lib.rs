//! # jounce-fmu — a jounce case as an FMI 3.0 (or 2.0) co-simulation FMU
//!
//! An FMU is a zip archive: `modelDescription.xml` (the variables an importer sees),
//! `binaries/x86_64-linux/jounce.so` (FMI 2.0: `binaries/linux64/`; this crate built as a
//! `cdylib`, which exports both standards' functions) and
//! `resources/jounce-fmu.toml` (the case: the car's config, the layout, the load case,
//! the internal step, the road mode, the outputs). The shared library reads the resource
//! file when instantiated and builds the model with the same code as every other front
//! end (`jounce_vehicles::build`, `jounce_case`), so an FMU's run is `jounce simulate`'s
//! run: with the road carried inside, bit for bit ([`RealTime::on_tracks`]).
//!
//! - [`FmuSpec`]: the resource file, written by `jounce fmu` and read back by the library.
//! - [`Variables`]: the FMU's variables, in value-reference order, from the spec and its
//!   model — the one list both the description and the library's get/set use.
//! - [`model_description`]: `modelDescription.xml` from that list.
//! - [`package`]: the archive.
//! - [`Instance`]: the FMU's state machine in safe Rust (instantiated → initialization →
//!   step mode), the model rebuilt from the parameters at the end of initialization,
//!   stepped by [`RealTime`] at the fixed internal step, substepping each communication
//!   step, without allocating in [`Instance::do_step`].
//! - `ffi`, `ffi2` (private): the FMI 3.0 and 2.0 C functions, each a thin shell around
//!   [`Instance`] that never lets a panic cross the boundary and reports every error
//!   through the status and the logger.
//!
//! Why no FMI crate: `fmi-export` (rust-fmi) defines an FMU's variables at compile time
//! by a derive macro on a Rust struct, whereas a jounce FMU's variables come from a
//! config at export time; `fmi-sys` generates its bindings with bindgen at build time
//! (a libclang install on every machine) for the thirty-odd C types this crate writes
//! out from the standard's headers.
//!
//! [`RealTime`]: jounce_solvers::RealTime
//! [`RealTime::on_tracks`]: jounce_solvers::RealTime::on_tracks

mod ffi;
mod ffi2;
mod instance;

pub use instance::{Instance, Mode, StepState};

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use jounce_case::CaseSpec;
use jounce_mbd::Model;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The FMI model identifier: the shared library's name in the archive.
pub const MODEL_IDENTIFIER: &str = "jounce";
/// The resource file's name under `resources/`.
pub const RESOURCE_FILE: &str = "jounce-fmu.toml";
/// The platform folder of the binary: FMI 3.0's `<arch>-<os>` tuple, FMI 2.0's name.
pub fn platform(version: FmiVersion) -> &'static str {
    match version {
        FmiVersion::V3 => "x86_64-linux",
        FmiVersion::V2 => "linux64",
    }
}

/// An error of the FMU: what was refused, in words naming the variable, key or value.
#[derive(Debug, Error)]
#[error("{0}")]
pub struct FmuError(pub String);

impl FmuError {
    fn new(message: impl Into<String>) -> FmuError {
        FmuError(message.into())
    }
}

/// Which FMI standard an archive follows (one library serves both: their functions
/// are named apart).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    /// FMI 2.0, for the tools that still need it.
    V2,
    /// FMI 3.0.
    V3,
}

/// Where the road heights come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RoadMode {
    /// The config's road, carried inside the FMU (its profiles evaluated at each
    /// contact's station, as `jounce simulate` does).
    Inside,
    /// Inputs: a height \[m\] and a rate \[m/s\] under each contact, set at each
    /// communication point; the road over the step is the line they give.
    Inputs,
}

/// The resource file `resources/jounce-fmu.toml`: everything the library needs to build
/// the FMU's model again.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FmuSpec {
    /// Road carried inside or given as inputs.
    pub road: RoadMode,
    /// The channels the FMU outputs (`jounce channels` names).
    pub outputs: Vec<String>,
    /// The case (`model`, `corner`, `load_case`, `dt`, `t_end` as a study file's
    /// `[case]`); its solver must be `rk4`.
    pub case: toml::Table,
    /// The car's config, as its file writes it (road files named relative to the
    /// resources folder); its numbers are the FMU's parameters.
    pub car: toml::Table,
}

impl FmuSpec {
    /// Reads the resource file's text.
    pub fn from_text(text: &str) -> Result<FmuSpec, FmuError> {
        toml::from_str(text).map_err(|e| FmuError::new(format!("{RESOURCE_FILE}: {}", e.message())))
    }

    /// The resource file's text.
    pub fn to_text(&self) -> String {
        toml::to_string(self).expect("a spec of TOML tables serialises")
    }

    /// The instantiation token: a digest of the resource text, so that a library run
    /// with another FMU's resources refuses to start.
    pub fn token(&self) -> String {
        // FNV-1a 64: a fingerprint, not a security measure.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in self.to_text().bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        format!("{{jounce-{h:016x}}}")
    }

    /// The case, checked; `car` is the car's table (the parameters set).
    fn case(&self, car: toml::Table, dir: &Path) -> Result<(jounce_case::Case, jounce_vehicles::CarModel), FmuError> {
        let spec = CaseSpec::from_table(self.case.clone()).map_err(|e| FmuError::new(format!("case: {e}")))?;
        if spec.solver != "rk4" {
            return Err(FmuError::new(format!(
                "case.solver = {:?}: an FMU steps with RK4 at a fixed internal step",
                spec.solver
            )));
        }
        let car = jounce_vehicles::VehicleSpec::from_table(car, "the FMU's car", dir)
            .map_err(|e| FmuError::new(e.to_string()))?;
        let case = spec.case(car, jounce_case::Record::Nothing).map_err(|e| FmuError::new(e.to_string()))?;
        let model = case.model().map_err(|e| FmuError::new(e.to_string()))?;
        Ok((case, model))
    }
}

/// What a variable is.
#[derive(Clone, Debug, PartialEq)]
pub enum Role {
    /// The independent variable.
    Time,
    /// A channel of the model (its index).
    Output(usize),
    /// The road height \[m\] under contact `i` (inputs mode).
    RoadHeight(usize),
    /// The road's rate \[m/s\] under contact `i` (inputs mode).
    RoadRate(usize),
    /// An external actuator's command (its index in `Model::commands`).
    Command(usize),
    /// A number of the car's config, by its dotted key (Float64).
    Real(String),
    /// An integer of the car's config (Int64), by its dotted key.
    Integer(String),
}

/// One FMU variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// Its name.
    pub name: String,
    /// Its value reference.
    pub vr: u32,
    /// What it is.
    pub role: Role,
    /// Its unit (an empty string for none).
    pub unit: &'static str,
    /// Meaning.
    pub description: String,
    /// Start value (inputs and parameters).
    pub start: Option<f64>,
}

/// The FMU's variables in value-reference order (vr = index).
#[derive(Clone, Debug, PartialEq)]
pub struct Variables {
    /// Every variable.
    pub list: Vec<Variable>,
}

/// The outputs when the user names none: body, wheels, tire loads and strut travel.
pub fn default_outputs(model: &Model) -> Vec<String> {
    model
        .channels()
        .iter()
        .map(|c| c.name.as_str())
        .filter(|n| {
            n.starts_with("body.")
                || n.starts_with("wheel.")
                || (n.starts_with("tire.") && n.ends_with(".load"))
                || (n.starts_with("damper.") && n.ends_with(".deflection"))
        })
        .map(String::from)
        .collect()
}

/// The numeric leaves of `table` by dotted key, in document order (a number in a key
/// indexes an array).
pub fn numeric_keys(table: &toml::Table) -> Vec<(String, toml::Value)> {
    fn walk(prefix: &str, v: &toml::Value, out: &mut Vec<(String, toml::Value)>) {
        match v {
            toml::Value::Float(_) | toml::Value::Integer(_) => out.push((prefix.to_string(), v.clone())),
            toml::Value::Table(t) => {
                for (k, v) in t {
                    walk(&format!("{prefix}.{k}"), v, out);
                }
            }
            toml::Value::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    walk(&format!("{prefix}.{i}"), v, out);
                }
            }
            _ => {}
        }
    }
    let mut out = vec![];
    for (k, v) in table {
        walk(k, v, &mut out);
    }
    out
}

impl Variables {
    /// The variables of `spec` whose model is `model`: time, the outputs, the inputs
    /// (road heights and rates in inputs mode; every command no controller sets), and
    /// the car's numbers as parameters. Refused: an output that is not a channel, a name
    /// used twice.
    pub fn new(spec: &FmuSpec, model: &Model) -> Result<Variables, FmuError> {
        let mut list = vec![Variable {
            name: "time".into(),
            vr: 0,
            role: Role::Time,
            unit: "s",
            description: "simulation time".into(),
            start: None,
        }];
        let mut push = |name: String, role: Role, unit: &'static str, description: String, start: Option<f64>| {
            let vr = list.len() as u32;
            list.push(Variable { name, vr, role, unit, description, start });
        };
        for name in &spec.outputs {
            let i = model.channel_index(name).ok_or_else(|| {
                FmuError::new(format!(
                    "outputs: {name:?} is not a channel of this model (`jounce channels` lists them)"
                ))
            })?;
            let c = &model.channels()[i];
            push(c.name.clone(), Role::Output(i), c.unit, c.description.clone(), None);
        }
        if spec.road == RoadMode::Inputs {
            for (i, c) in model.contacts().iter().enumerate() {
                push(
                    format!("input.road.{}.z", c.name),
                    Role::RoadHeight(i),
                    "m",
                    format!("road height under contact {} at the communication point (up positive)", c.name),
                    Some(0.0),
                );
            }
            for (i, c) in model.contacts().iter().enumerate() {
                push(
                    format!("input.road.{}.z_dot", c.name),
                    Role::RoadRate(i),
                    "m/s",
                    format!(
                        "road vertical velocity under contact {} over the communication step (the road is the line \
                         from the height at this rate)",
                        c.name
                    ),
                    Some(0.0),
                );
            }
        }
        for (i, c) in model.commands().iter().enumerate().filter(|(_, c)| c.controller.is_none()) {
            push(
                format!("input.{}", c.name),
                Role::Command(i),
                c.command.actuation.unit(),
                format!("command of {} from the next step on (held, clamped to its bounds, through its lag)", c.name),
                Some(c.command.initial),
            );
        }
        for (key, value) in numeric_keys(&spec.car) {
            let (role, start) = match value {
                toml::Value::Integer(i) => (Role::Integer(key.clone()), i as f64),
                toml::Value::Float(f) => (Role::Real(key.clone()), f),
                _ => unreachable!("numeric_keys yields numbers"),
            };
            push(key.clone(), role, "", format!("car config key `{key}` (units as the config documents)"), Some(start));
        }
        let mut names: Vec<&str> = list.iter().map(|v| v.name.as_str()).collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(FmuError::new(format!("two FMU variables would be named {:?}", w[0])));
        }
        Ok(Variables { list })
    }

    /// The variable at value reference `vr`.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        self.list.get(vr as usize)
    }
}

/// An FMU's spec with its model and variables: what `jounce fmu` exports and what the
/// library checks it is running.
pub struct Described {
    /// The spec.
    pub spec: FmuSpec,
    /// The variables.
    pub variables: Variables,
    /// The model at the spec's start values.
    pub model: jounce_vehicles::CarModel,
    /// The internal step \[s\].
    pub dt: f64,
    /// The case's end time, the default experiment's stop time \[s\].
    pub t_end: f64,
    /// The case in one line.
    pub describe: String,
}

/// Builds `spec`'s model (road files read from `dir`) and its variables, refusing what
/// the library would refuse at its start: the case's own checks (a step beyond RK4's
/// stability bound, a road too short) included.
pub fn describe(spec: FmuSpec, dir: &Path) -> Result<Described, FmuError> {
    let (case, model) = spec.case(spec.car.clone(), dir)?;
    if spec.road == RoadMode::Inside {
        case.settings
            .guard(&model.model, case.t_end, false, jounce_case::Allow::default())
            .map_err(|e| FmuError::new(e.to_string()))?;
    } else {
        instance::check_stable(&case, &model.model)?;
    }
    let variables = Variables::new(&spec, &model.model)?;
    Ok(Described { variables, dt: case.settings.dt, t_end: case.t_end, describe: case.describe(), model, spec })
}

/// A double as XML Schema writes it (`INF`, `-INF`, `NaN` for the specials: a config's
/// `inf` bandwidth is a parameter's start value).
fn xml_double(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "INF" } else { "-INF" }.into()
    } else {
        format!("{v:e}")
    }
}

fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// A unit's SI base-unit exponents (kg, m, s, rad) where jounce knows them.
fn base_unit(unit: &str) -> Option<[i32; 4]> {
    Some(match unit {
        "s" => [0, 0, 1, 0],
        "m" => [0, 1, 0, 0],
        "m/s" => [0, 1, -1, 0],
        "m/s^2" => [0, 1, -2, 0],
        "rad" => [0, 0, 0, 1],
        "rad/s" => [0, 0, -1, 1],
        "rad/s^2" => [0, 0, -2, 1],
        "N" => [1, 1, -2, 0],
        "N/m" => [1, 0, -2, 0],
        "N·s/m" => [1, 0, -1, 0],
        "N·s²/m²" => [1, -1, 0, 0],
        _ => return None,
    })
}

/// `modelDescription.xml` of a described FMU, co-simulation, in `version`'s schema.
pub fn model_description(d: &Described, version: FmiVersion) -> String {
    match version {
        FmiVersion::V3 => model_description_3(d),
        FmiVersion::V2 => model_description_2(d),
    }
}

/// `<UnitDefinitions>` of every unit the variables use, each with its SI base units
/// where jounce knows them (the same element in FMI 2.0 and 3.0).
fn unit_definitions(x: &mut String, d: &Described) {
    let e = xml_escape;
    let mut units: Vec<&str> = d.variables.list.iter().map(|v| v.unit).filter(|u| !u.is_empty()).collect();
    units.sort_unstable();
    units.dedup();
    let _ = writeln!(x, "  <UnitDefinitions>");
    for u in &units {
        match base_unit(u) {
            Some([kg, m, s, rad]) => {
                let mut attrs = String::new();
                for (name, p) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
                    if p != 0 {
                        let _ = write!(attrs, r#" {name}="{p}""#);
                    }
                }
                let _ = writeln!(x, r#"    <Unit name="{}"><BaseUnit{attrs}/></Unit>"#, e(u));
            }
            None => {
                let _ = writeln!(x, r#"    <Unit name="{}"/>"#, e(u));
            }
        }
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
}

fn model_description_3(d: &Described) -> String {
    let mut x = String::new();
    let e = xml_escape;
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="jounce {layout}" instantiationToken="{token}" description="{desc}" generationTool="jounce {version}" variableNamingConvention="flat">"#,
        layout = e(&d.model.layout.to_string()),
        token = e(&d.spec.token()),
        desc = e(&d.describe),
        version = env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" fixedInternalStepSize="{dt:e}" canGetAndSetFMUState="true" canSerializeFMUState="false" providesIntermediateUpdate="false" hasEventMode="false" canReturnEarlyAfterIntermediateUpdate="false"/>"#,
        dt = d.dt
    );
    unit_definitions(&mut x, d);
    let _ = writeln!(x, r#"  <DefaultExperiment startTime="0" stopTime="{}" stepSize="{:e}"/>"#, d.t_end, d.dt);
    let _ = writeln!(x, "  <ModelVariables>");
    for v in &d.variables.list {
        let unit = if v.unit.is_empty() { String::new() } else { format!(r#" unit="{}""#, e(v.unit)) };
        let (tag, attrs) = match &v.role {
            Role::Time => ("Float64", r#" causality="independent" variability="continuous""#.to_string()),
            Role::Output(_) => ("Float64", r#" causality="output" variability="continuous""#.to_string()),
            Role::RoadHeight(_) | Role::RoadRate(_) | Role::Command(_) => (
                "Float64",
                format!(
                    r#" causality="input" variability="continuous" start="{}""#,
                    xml_double(v.start.unwrap_or(0.0))
                ),
            ),
            Role::Real(_) => (
                "Float64",
                format!(r#" causality="parameter" variability="fixed" start="{}""#, xml_double(v.start.unwrap_or(0.0))),
            ),
            Role::Integer(_) => (
                "Int64",
                format!(r#" causality="parameter" variability="fixed" start="{}""#, v.start.unwrap_or(0.0) as i64),
            ),
        };
        let _ = writeln!(
            x,
            r#"    <{tag} name="{}" valueReference="{}" description="{}"{attrs}{unit}/>"#,
            e(&v.name),
            v.vr,
            e(&v.description)
        );
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let outputs: Vec<u32> =
        d.variables.list.iter().filter(|v| matches!(v.role, Role::Output(_))).map(|v| v.vr).collect();
    for vr in &outputs {
        let _ = writeln!(x, r#"    <Output valueReference="{vr}"/>"#);
    }
    for vr in &outputs {
        let _ = writeln!(x, r#"    <InitialUnknown valueReference="{vr}"/>"#);
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

fn model_description_2(d: &Described) -> String {
    let mut x = String::new();
    let e = xml_escape;
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="jounce {layout}" guid="{token}" description="{desc}" generationTool="jounce {version}" variableNamingConvention="flat" numberOfEventIndicators="0">"#,
        layout = e(&d.model.layout.to_string()),
        token = e(&d.spec.token()),
        desc = e(&d.describe),
        version = env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canGetAndSetFMUstate="true" canSerializeFMUstate="false" canNotUseMemoryManagementFunctions="true"/>"#
    );
    unit_definitions(&mut x, d);
    let _ = writeln!(x, r#"  <DefaultExperiment startTime="0" stopTime="{}" stepSize="{:e}"/>"#, d.t_end, d.dt);
    let _ = writeln!(x, "  <ModelVariables>");
    for v in &d.variables.list {
        let unit = if v.unit.is_empty() { String::new() } else { format!(r#" unit="{}""#, e(v.unit)) };
        let start = v.start.unwrap_or(0.0);
        let (attrs, element) = match &v.role {
            Role::Time => {
                (r#" causality="independent" variability="continuous""#.to_string(), format!("<Real{unit}/>"))
            }
            Role::Output(_) => (
                r#" causality="output" variability="continuous" initial="calculated""#.to_string(),
                format!("<Real{unit}/>"),
            ),
            Role::RoadHeight(_) | Role::RoadRate(_) | Role::Command(_) => (
                r#" causality="input" variability="continuous""#.to_string(),
                format!(r#"<Real start="{}"{unit}/>"#, xml_double(start)),
            ),
            Role::Real(_) => (
                r#" causality="parameter" variability="fixed" initial="exact""#.to_string(),
                format!(r#"<Real start="{}"{unit}/>"#, xml_double(start)),
            ),
            Role::Integer(_) => (
                r#" causality="parameter" variability="fixed" initial="exact""#.to_string(),
                format!(r#"<Integer start="{}"/>"#, start as i64),
            ),
        };
        let _ = writeln!(
            x,
            r#"    <ScalarVariable name="{}" valueReference="{}" description="{}"{attrs}>{element}</ScalarVariable>"#,
            e(&v.name),
            v.vr,
            e(&v.description)
        );
    }
    let _ = writeln!(x, "  </ModelVariables>");
    // FMI 2.0 names variables in the structure by their 1-based place in the list.
    let outputs: Vec<usize> = d
        .variables
        .list
        .iter()
        .enumerate()
        .filter(|(_, v)| matches!(v.role, Role::Output(_)))
        .map(|(i, _)| i + 1)
        .collect();
    let _ = writeln!(x, "  <ModelStructure>");
    for tag in ["Outputs", "InitialUnknowns"] {
        let _ = writeln!(x, "    <{tag}>");
        for i in &outputs {
            let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
        }
        let _ = writeln!(x, "    </{tag}>");
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

/// The `.fmu` archive of a described FMU in `version`'s schema: its description, the shared library `library`
/// (this crate's cdylib) as the platform's binary, the resource file and the road files
/// `files` (name under `resources/`, bytes) the car's config names.
pub fn package(
    d: &Described,
    version: FmiVersion,
    library: &[u8],
    files: &[(String, Vec<u8>)],
) -> Result<Vec<u8>, FmuError> {
    if version == FmiVersion::V2 {
        if let Some(v) = d
            .variables
            .list
            .iter()
            .find(|v| matches!(v.role, Role::Integer(_)) && i32::try_from(v.start.unwrap_or(0.0) as i64).is_err())
        {
            return Err(FmuError::new(format!(
                "{} = {}: beyond FMI 2.0's 32-bit Integer (export FMI 3.0, whose Int64 holds it)",
                v.name,
                v.start.unwrap_or(0.0)
            )));
        }
    }
    let zip_err = |e: zip::result::ZipError| FmuError::new(format!("writing the archive: {e}"));
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let mut put = |name: &str, bytes: &[u8]| -> Result<(), FmuError> {
        w.start_file(name, opts).map_err(zip_err)?;
        w.write_all(bytes).map_err(|e| FmuError::new(format!("writing the archive: {e}")))
    };
    put("modelDescription.xml", model_description(d, version).as_bytes())?;
    put(&format!("binaries/{}/{MODEL_IDENTIFIER}.so", platform(version)), library)?;
    put(&format!("resources/{RESOURCE_FILE}"), d.spec.to_text().as_bytes())?;
    for (name, bytes) in files {
        put(&format!("resources/{name}"), bytes)?;
    }
    Ok(w.finish().map_err(zip_err)?.into_inner())
}
