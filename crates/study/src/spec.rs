//! The study file (TOML): the base config, the case, the factors, the design and the
//! outputs; read, checked against the base car, and turned into design points.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::StudyError;
use crate::output::Output;
use jounce_case::CaseSpec;

/// A study file as written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// The vehicle config every design starts from (TOML, relative to the study file);
    /// absent: the reference case.
    pub base: Option<String>,
    /// What is run: model, solver, duration, and optionally speed and road.
    pub case: CaseSpec,
    /// Seats for the comfort outputs, on the body, forward and left of the empty body's CG (its datum).
    #[serde(default)]
    pub seats: Vec<SeatSpec>,
    /// The factors: config keys and their ranges (`[[factors]]`).
    pub factors: Vec<FactorSpec>,
    /// How the factors' ranges are sampled (`[sampling]`: grid, lhs or sobol).
    pub sampling: Option<SamplingSpec>,
    /// The old name of `[sampling]`, refused with a pointer to it: a car config's
    /// `[design]` is its design position, and one name has one meaning.
    #[serde(default)]
    pub design: Option<toml::Value>,
    /// The columns each design reports (crate::output).
    pub outputs: Vec<String>,
    /// A search instead of a sampling (`[optimizer]`, crate::optimize): run by
    /// `Study::optimize`, never with `[sampling]`.
    pub optimizer: Option<OptimizerSpec>,
    /// Conditions every design runs under (`[scenarios]`: load cases, road seeds), its
    /// outputs aggregated over them (`mean:`, `max:`, `min:`, `q<p>:`).
    pub scenarios: Option<ScenariosSpec>,
}

/// `[scenarios]`: config keys and the values each takes; every combination is a
/// scenario (the last key varying fastest), and each design runs in every one.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenariosSpec {
    /// The keys and their values.
    pub vary: Vec<ScenarioKey>,
    /// Other values for some of `vary`'s keys (fresh road seeds), for the final check of
    /// a search: its front is run again in these scenarios (`<results>.check.csv`).
    pub check: Option<Vec<ScenarioKey>>,
}

/// A config key varied over a design's scenarios.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScenarioKey {
    /// Dotted config key (`load`, `road.left.seed`).
    pub key: String,
    /// Its values: numbers, or names (a load case's).
    pub values: Vec<toml::Value>,
}

/// The most scenarios a design runs in.
pub const MAX_SCENARIOS: usize = 256;

/// A seat for the comfort outputs.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SeatSpec {
    /// Name, used in output names (`wk_rms.driver`).
    pub name: String,
    /// Forward of the empty body's CG \[m\].
    pub x: f64,
    /// Left of the empty body's CG \[m\].
    #[serde(default)]
    pub y: f64,
}

/// A factor: a numeric config key by its dotted name, and what values it takes.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FactorSpec {
    /// Dotted config key, e.g. `front.damper.c`, `body.mass`.
    pub key: String,
    /// `[low, high]`, in the key's unit.
    pub range: Option<Vec<f64>>,
    /// Levels of a grid over `range` (at least 2).
    pub levels: Option<usize>,
    /// Explicit values instead of a range (grid: its levels; sampled designs: equally
    /// likely choices).
    pub values: Option<Vec<f64>>,
    /// Named levels instead of numbers (a categorical factor: `key = "load"`, `names =
    /// ["design", "laden"]` runs each load case): the config's key takes the name, and
    /// the results table holds its index in this list.
    pub names: Option<Vec<String>>,
    /// `linear` (default) or `log` spacing over the range.
    #[serde(default)]
    pub scale: Scale,
}

/// Spacing over a factor's range.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Even steps.
    #[default]
    Linear,
    /// Even ratios (both ends positive).
    Log,
}

/// How the design points are chosen (`[sampling]`).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum SamplingSpec {
    /// Every combination of the factors' levels (the last factor varies fastest). A
    /// struct variant without fields, so that `deny_unknown_fields` refuses `n` or
    /// `seed` on a grid (serde lets any key through a unit variant).
    Grid {},
    /// A Latin hypercube of `n` points: each factor's range cut into `n` equal strata,
    /// one point in each, the strata paired by seeded random permutations.
    Lhs {
        /// Points.
        n: usize,
        /// Seed of the permutations and of the points within strata.
        #[serde(default)]
        seed: u64,
    },
    /// The first `n` points of an Owen-scrambled Sobol sequence (a power of two keeps
    /// its balance).
    Sobol {
        /// Points.
        n: usize,
        /// Seed of the scrambling.
        #[serde(default)]
        seed: u32,
    },
}

/// A factor ready to sample: where its values go and how a unit coordinate maps to one.
#[derive(Clone, Debug, PartialEq)]
pub struct Factor {
    /// Dotted config key.
    pub key: String,
    /// Grid levels or choices, when given or implied.
    pub levels: Option<Vec<f64>>,
    /// Continuous range and spacing, for the sampled designs.
    pub range: Option<([f64; 2], Scale)>,
    /// The key holds an integer in the base config (a seed): values are rounded.
    pub integer: bool,
    /// A categorical factor's names: its values are indices into them.
    pub names: Option<Vec<String>>,
}

impl Scale {
    /// The point a fraction `u` of the way from `lo` to `hi`.
    fn at(self, [lo, hi]: [f64; 2], u: f64) -> f64 {
        match self {
            Scale::Linear => lo + (hi - lo) * u,
            Scale::Log => lo * (hi / lo).powf(u),
        }
    }
}

impl Factor {
    /// The value at unit coordinate `u` in `[0, 1)`.
    pub fn at(&self, u: f64) -> f64 {
        let v = match (&self.levels, &self.range) {
            (_, Some((range, scale))) => scale.at(*range, u),
            (Some(l), None) => l[((u * l.len() as f64) as usize).min(l.len() - 1)],
            (None, None) => unreachable!("a factor has levels or a range (checked in Study::new)"),
        };
        if self.integer {
            v.round()
        } else {
            v
        }
    }
}

/// A study, checked: the base config as a TOML table with the case applied, the
/// factors, the design points and the outputs.
#[derive(Clone, Debug)]
pub struct Study {
    /// The study file's name (for messages), and its folder (relative paths).
    pub origin: String,
    /// Folder the base config's relative road files are read from.
    pub dir: PathBuf,
    /// The base config with the case's speed and road set.
    pub base: toml::Table,
    /// The case.
    pub case: CaseSpec,
    /// Seats.
    pub seats: Vec<jounce_ride::Seat>,
    /// Factors, in column order.
    pub factors: Vec<Factor>,
    /// Design points (one value per factor), in design order.
    pub points: Vec<Vec<f64>>,
    /// Outputs, in column order.
    pub outputs: Vec<Output>,
    /// Each output's axis label: what it is and its unit, from the metric table or the
    /// channel (`driver, Wk-weighted r.m.s. vertical acceleration … [m/s^2]`).
    pub labels: Vec<String>,
    /// The files this study reads (the study file, its base config, their road files): no
    /// output may be one of them.
    pub inputs: Vec<PathBuf>,
    /// The search, for a study with `[optimizer]`: its designs are proposed generation
    /// by generation (`points` then holds only the centre of the factors' box, which the
    /// checks below build).
    pub optimizer: Option<Optimizer>,
    /// The scenarios every design runs in, each the config values it sets; empty: one
    /// run a design, as the base config says.
    pub scenarios: Vec<Vec<(String, toml::Value)>>,
    /// The scenarios of the final check (`[scenarios] check`): `vary` with the check's
    /// values for its keys; empty without a check.
    pub check: Vec<Vec<(String, toml::Value)>>,
}

/// The largest study file or base config read \[bytes\] (a config is a few kB): the
/// bound of every configuration file, [`jounce_io::CONFIG_LIMIT`].
pub const CONFIG_LIMIT: u64 = jounce_io::CONFIG_LIMIT;

/// A study file or base config, read by `jounce_io` (a regular file within
/// [`CONFIG_LIMIT`]; never a FIFO or a device).
fn read_config(path: &Path, kind: &str) -> Result<String, StudyError> {
    jounce_io::read_text(path, CONFIG_LIMIT, kind).map_err(|e| StudyError::Read {
        path: path.display().to_string(),
        source: std::io::Error::other(format!("cannot be read: {}", e.reason)),
    })
}

fn invalid(key: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> StudyError {
    StudyError::Invalid(jounce_mbd::ParamError::new(key, value.to_string(), reason))
}

pub use jounce_vehicles::spec::dotted::{get, set};

impl Study {
    /// The runs this study makes, at most: each design in each scenario (a search's
    /// every generation, the initial one included, and its final check's). What the
    /// structure's compiled code is expected to serve, so what decides how it is
    /// compiled (`jounce_case::Case::start_design`); a shard runs fewer, a study resumed
    /// from its results fewer still.
    pub fn runs(&self) -> u64 {
        // The check runs the front, at most a generation, in each of its scenarios.
        let (designs, front) = match &self.optimizer {
            Some(o) => (o.spec.population.saturating_mul(o.spec.generations + 1), o.spec.population),
            None => (self.points.len(), 0),
        };
        let runs =
            designs.saturating_mul(self.scenarios.len().max(1)).saturating_add(front.saturating_mul(self.check.len()));
        u64::try_from(runs).unwrap_or(u64::MAX)
    }

    /// Reads and checks the study file at `path`.
    pub fn from_file(path: &Path) -> Result<Self, StudyError> {
        let text = read_config(path, "a study file")?;
        let mut s = Self::from_toml(&text, &path.display().to_string(), path.parent().unwrap_or(Path::new("")))?;
        s.inputs.insert(0, path.to_path_buf());
        Ok(s)
    }

    /// Parses and checks a study; `dir` is where its relative paths start.
    pub fn from_toml(text: &str, origin: &str, dir: &Path) -> Result<Self, StudyError> {
        let spec: StudySpec = toml::from_str(text).map_err(|e| StudyError::parse(origin, text, &e))?;
        Self::new(spec, origin, dir)
    }

    /// Checks a study spec against its base car.
    pub fn new(spec: StudySpec, origin: &str, dir: &Path) -> Result<Self, StudyError> {
        let (mut base, base_dir) = match &spec.base {
            Some(b) => {
                let p = dir.join(b);
                let text = read_config(&p, "a car config")?;
                let table: toml::Table =
                    toml::from_str(&text).map_err(|e| StudyError::parse(&p.display().to_string(), &text, &e))?;
                (table, p.parent().unwrap_or(Path::new("")).to_path_buf())
            }
            None => {
                let text = jounce_vehicles::REFERENCE_TOML;
                (toml::from_str(text).expect("the preset parses (tested in jounce-vehicles)"), dir.to_path_buf())
            }
        };
        let case = spec.case.clone();
        case.apply_car(&mut base);
        crate::case::check_case(&case)?;
        if spec.design.is_some() {
            return Err(invalid(
                "design",
                "[design]",
                "a study's sampling is `[sampling]` (type = \"grid\" | \"lhs\" | \"sobol\"); `[design]` is a car \
                 config's design position",
            ));
        }
        if spec.optimizer.is_some() && spec.sampling.is_some() {
            return Err(invalid(
                "sampling",
                "[sampling]",
                "a study with [optimizer] searches: its designs are proposed generation by generation, not sampled",
            ));
        }
        // An optimisation's factors are ranges, checked as a sampled design's are.
        let sampling = match (&spec.sampling, &spec.optimizer) {
            (Some(s), _) => s.clone(),
            (None, Some(_)) => SamplingSpec::Lhs { n: 1, seed: 0 },
            (None, None) => {
                return Err(invalid(
                    "sampling",
                    "",
                    "missing: how the factors are sampled, [sampling] type = \"grid\" | \"lhs\" | \"sobol\", or \
                     searched, [optimizer]",
                ))
            }
        };
        if spec.factors.is_empty() {
            return Err(invalid(
                "factors",
                "[]",
                "a study needs at least one factor ([[factors]] key = ..., range = ...)",
            ));
        }
        let mut factors = vec![];
        for (i, f) in spec.factors.iter().enumerate() {
            factors.push(factor(i, f, &sampling, &base)?);
            if spec.factors[..i].iter().any(|g| g.key == f.key) {
                return Err(invalid(format!("factors[{i}].key"), &f.key, "the same key is already a factor"));
            }
        }
        let points = if spec.optimizer.is_some() {
            for (i, f) in factors.iter().enumerate() {
                if f.range.is_none() {
                    return Err(invalid(
                        format!("factors[{i}]"),
                        &f.key,
                        "an optimised factor needs a `range` (values, levels and names are for sampled studies)",
                    ));
                }
            }
            vec![factors.iter().map(|f| f.at(0.5)).collect()]
        } else {
            points(&factors, &sampling)?
        };
        let seats: Vec<jounce_ride::Seat> =
            spec.seats.iter().map(|s| jounce_ride::Seat::floor(&s.name, s.x, s.y)).collect();
        for (i, s) in seats.iter().enumerate() {
            if s.name.is_empty() || s.name.contains(['.', ',']) || seats[..i].iter().any(|t| t.name == s.name) {
                return Err(invalid(
                    format!("seats[{i}].name"),
                    &s.name,
                    "a seat needs a unique name without `.` or `,`",
                ));
            }
        }
        let mut inputs: Vec<PathBuf> = spec.base.iter().map(|b| dir.join(b)).collect();
        // The base car's errors name its own file, not the study's.
        let base_origin = inputs.first().map_or_else(|| origin.to_string(), |p| p.display().to_string());
        for side in ["left", "right"] {
            if let Some(toml::Value::String(f)) = get(&base, &format!("road.{side}.path")) {
                inputs.push(base_dir.join(f));
            }
        }
        let mut study = Study {
            origin: origin.into(),
            dir: base_dir,
            base,
            case,
            seats,
            factors,
            points,
            outputs: vec![],
            labels: vec![],
            inputs,
            optimizer: None,
            scenarios: scenarios(&spec, false)?,
            check: scenarios(&spec, true)?,
        };
        // The factors must be config keys: set at their first design's values, the base
        // car must still parse (an unknown key, a string where a number goes, fail here);
        // a value the car cannot take (a negative mass) fails that design's row instead.
        let first = study.points[0].clone();
        let table = study.table(&first).map_err(|(k, reason)| invalid(k, "", reason))?;
        let model = match jounce_vehicles::VehicleSpec::from_table(table, origin, &study.dir) {
            Err(e @ jounce_vehicles::ConfigError::Parse(_)) => {
                // A typo in the base car is the base car's, not the factors'.
                if let Err(b @ jounce_vehicles::ConfigError::Parse(_)) =
                    jounce_vehicles::VehicleSpec::from_table(study.base.clone(), &base_origin, &study.dir)
                {
                    return Err(StudyError::Base { source: Box::new(b) });
                }
                return Err(StudyError::Factor { keys: study.keys().join(", "), source: Box::new(e) });
            }
            Err(_) => None,
            Ok(s) => jounce_vehicles::build(&s, study.case.layout().map_err(crate::case::study_error)?).ok(),
        };
        // The outputs are checked against the base car as given (its elements, channels
        // and the seats), or the first design's where the base itself is not a car.
        let model = match model {
            Some(m) => m,
            None => {
                let spec = jounce_vehicles::VehicleSpec::from_table(study.base.clone(), &base_origin, &study.dir)
                    .map_err(|e| StudyError::Base { source: Box::new(e) })?;
                jounce_vehicles::build(&spec, study.case.layout().map_err(crate::case::study_error)?)
                    .map_err(|e| StudyError::Base { source: Box::new(e) })?
            }
        };
        // The channels the case records are the model's.
        crate::case::recorded(&study.case).columns(&model).map_err(crate::case::study_error)?;
        // Seats on the body's footprint (a seat 50 m ahead of the CG gave a Wk of 3e6 m/s²).
        let first_spec = study
            .table(&first)
            .map_err(|_| ())
            .and_then(|t| jounce_vehicles::VehicleSpec::from_table(t, origin, &study.dir).map_err(|_| ()));
        // The car's own seats (`[[seat]]`, on their cushions) are outputs' seats too.
        let car_seats = match &first_spec {
            Ok(s) => jounce_ride::Seat::of_config(s),
            Err(()) => jounce_vehicles::VehicleSpec::from_table(study.base.clone(), &base_origin, &study.dir)
                .map(|s| jounce_ride::Seat::of_config(&s))
                .unwrap_or_default(),
        };
        for (i, s) in study.seats.iter().enumerate() {
            if car_seats.iter().any(|c| c.name == s.name) {
                return Err(invalid(
                    format!("seats[{i}].name"),
                    &s.name,
                    "the base car has a [[seat]] of that name: name the study's point otherwise",
                ));
            }
        }
        if let Ok(spec) = first_spec {
            for (i, s) in study.seats.iter().enumerate() {
                spec.point_on_body(&format!("seats[{i}]"), s.x, s.y).map_err(|e| match e {
                    jounce_vehicles::ConfigError::Invalid(jounce_mbd::ParamError { key, value, reason, .. }) => {
                        StudyError::Invalid(jounce_mbd::ParamError::new(key, value, reason))
                    }
                    other => invalid(format!("seats[{i}]"), "", other.to_string()),
                })?;
            }
        }
        let all_seats: Vec<jounce_ride::Seat> = study.seats.iter().cloned().chain(car_seats).collect();
        jounce_ride::run::check_seats(&model, &all_seats).map_err(|e| invalid("seats", "", e.to_string()))?;
        // Each scenario's keys must be config keys: set on the first design, the car parses.
        for sc in study.scenarios.iter().chain(&study.check) {
            let mut t = study.table(&first).map_err(|(k, reason)| invalid(k, "", reason))?;
            for (k, v) in sc {
                set(&mut t, k, v.clone()).map_err(|r| invalid("scenarios.vary", k, r))?;
            }
            if let Err(e @ jounce_vehicles::ConfigError::Parse(_)) =
                jounce_vehicles::VehicleSpec::from_table(t, origin, &study.dir)
            {
                let keys: Vec<&str> = sc.iter().map(|(k, _)| k.as_str()).collect();
                return Err(invalid(
                    "scenarios.vary",
                    keys.join(", "),
                    format!("not all config keys of this car: {e}"),
                ));
            }
        }
        if spec.outputs.is_empty() {
            return Err(invalid("outputs", "[]", "a study needs at least one output (e.g. \"wk_rms.driver\")"));
        }
        for (i, o) in spec.outputs.iter().enumerate() {
            let out = Output::parse(o, &model, &all_seats).map_err(|r| invalid(format!("outputs[{i}]"), o, r))?;
            match (&out, study.scenarios.is_empty()) {
                (Output::Over(..), true) => {
                    return Err(invalid(
                        format!("outputs[{i}]"),
                        o,
                        "an aggregate over scenarios needs [scenarios] (vary = [{ key = ..., values = [...] }])",
                    ))
                }
                (Output::Over(..), false) | (_, true) => {}
                (_, false) => {
                    return Err(invalid(
                        format!("outputs[{i}]"),
                        o,
                        format!(
                        "with [scenarios], say how it is aggregated over them: mean:{o}, max:{o}, min:{o} or q0.9:{o}"
                    ),
                    ))
                }
            }
            if study.outputs.contains(&out) {
                return Err(invalid(format!("outputs[{i}]"), o, "listed twice"));
            }
            let (unit, what) = out.describe(&model);
            study.labels.push(format!("{what} [{unit}]"));
            study.outputs.push(out);
        }
        if let Some(o) = spec.optimizer {
            study.optimizer = Some(Optimizer::new(o, &study.output_names())?);
        }
        Ok(study)
    }

    /// The factors' keys, in column order.
    pub fn keys(&self) -> Vec<String> {
        self.factors.iter().map(|f| f.key.clone()).collect()
    }

    /// The outputs' names, in column order.
    pub fn output_names(&self) -> Vec<String> {
        self.outputs.iter().map(|o| o.to_string()).collect()
    }

    /// The base config with the factors set to `point`; a key whose path runs through
    /// a value gives `(key, reason)`.
    pub fn table(&self, point: &[f64]) -> Result<toml::Table, (String, String)> {
        let mut t = self.base.clone();
        for (f, &v) in self.factors.iter().zip(point) {
            let value = match &f.names {
                Some(names) => toml::Value::String(names[v as usize].clone()),
                None if f.integer => toml::Value::Integer(v as i64),
                None => toml::Value::Float(v),
            };
            set(&mut t, &f.key, value).map_err(|r| (f.key.clone(), r))?;
        }
        Ok(t)
    }
}

/// The scenarios of `[scenarios]`: every combination of its keys' values, the last key
/// fastest; each key a dotted config key that is not a factor, each list non-empty. With
/// `check`, those of the final check: `vary` with the check's values for its keys (each
/// one of `vary`'s), or none without a check.
fn scenarios(spec: &StudySpec, check: bool) -> Result<Vec<Vec<(String, toml::Value)>>, StudyError> {
    let Some(sc) = &spec.scenarios else { return Ok(vec![]) };
    if sc.vary.is_empty() {
        return Err(invalid("scenarios.vary", "[]", "give at least one key and its values"));
    }
    let vary: Vec<ScenarioKey> = match (check, &sc.check) {
        (false, _) => sc.vary.clone(),
        (true, None) => return Ok(vec![]),
        (true, Some(c)) => {
            for (i, k) in c.iter().enumerate() {
                if !sc.vary.iter().any(|v| v.key == k.key) || c[..i].iter().any(|j| j.key == k.key) {
                    return Err(invalid(
                        format!("scenarios.check[{i}].key"),
                        &k.key,
                        "a check gives other values to one of `vary`'s keys, once",
                    ));
                }
                if k.values.is_empty() {
                    return Err(invalid(format!("scenarios.check[{i}].values"), "[]", "an empty list of values"));
                }
            }
            sc.vary.iter().map(|v| c.iter().find(|k| k.key == v.key).unwrap_or(v).clone()).collect()
        }
    };
    let mut all: Vec<Vec<(String, toml::Value)>> = vec![vec![]];
    for (i, k) in vary.iter().enumerate() {
        let at = |what: &str| format!("scenarios.vary[{i}].{what}");
        if k.key.is_empty() || k.key.split('.').any(str::is_empty) {
            return Err(invalid(at("key"), &k.key, "a dotted config key such as `road.left.seed`"));
        }
        if spec.factors.iter().any(|f| f.key == k.key) || vary[..i].iter().any(|j| j.key == k.key) {
            return Err(invalid(at("key"), &k.key, "already a factor or a scenario key"));
        }
        if k.values.is_empty() {
            return Err(invalid(at("values"), "[]", "an empty list of values"));
        }
        if let Some(v) = k.values.iter().find(|v| matches!(v, toml::Value::Float(f) if !f.is_finite())) {
            return Err(invalid(at("values"), v, "must be finite"));
        }
        all = all
            .into_iter()
            .flat_map(|s| {
                k.values.iter().map(move |v| {
                    let mut s = s.clone();
                    s.push((k.key.clone(), v.clone()));
                    s
                })
            })
            .collect();
        if all.len() > MAX_SCENARIOS {
            return Err(invalid("scenarios.vary", all.len(), format!("more than {MAX_SCENARIOS} scenarios a design")));
        }
    }
    Ok(all)
}

/// Checks factor `i` and resolves its levels or range.
fn factor(i: usize, f: &FactorSpec, design: &SamplingSpec, base: &toml::Table) -> Result<Factor, StudyError> {
    let at = |what: &str| format!("factors[{i}].{what}");
    if f.key.is_empty() || f.key.split('.').any(str::is_empty) {
        return Err(invalid(at("key"), &f.key, "a dotted config key such as `front.damper.c`"));
    }
    // An index is written one way, so that one element cannot be two factors
    // (`c.1` and `c.01` would both set the second zone, the last one winning).
    if let Some(p) =
        f.key.split('.').find(|p| p.len() > 1 && p.starts_with('0') && p.bytes().all(|b| b.is_ascii_digit()))
    {
        return Err(invalid(
            at("key"),
            &f.key,
            format!("write the index `{p}` as {}: an index has no leading zeros", p.trim_start_matches('0').max("0")),
        ));
    }
    if let Some(names) = &f.names {
        return categorical(i, f, names, base);
    }
    let integer = match get(base, &f.key) {
        Some(toml::Value::Integer(_)) => true,
        Some(toml::Value::Float(_)) | None => false,
        Some(v) => {
            return Err(invalid(
                at("key"),
                &f.key,
                format!("the base config's `{}` is {}, not a number", f.key, v.type_str()),
            ))
        }
    };
    let finite = |v: f64, what: &str| {
        if v.is_finite() {
            Ok(())
        } else {
            Err(invalid(at(what), v, "must be finite"))
        }
    };
    let range = match f.range.as_deref() {
        Some(r) if r.len() != 2 => {
            return Err(invalid(
                at("range"),
                format!("{r:?}"),
                format!("a range is [low, high]: two numbers, not {}", r.len()),
            ))
        }
        Some(r) => {
            let (lo, hi) = (r[0], r[1]);
            finite(lo, "range")?;
            finite(hi, "range")?;
            if hi <= lo {
                return Err(invalid(
                    at("range"),
                    format!("[{lo}, {hi}]"),
                    "an empty range: the second end must be above the first",
                ));
            }
            if !(hi - lo).is_finite() {
                return Err(invalid(
                    at("range"),
                    format!("[{lo:?}, {hi:?}]"),
                    "its width is beyond a double (more than 1.8e308): the design could not place points in it",
                ));
            }
            if f.scale == Scale::Log && lo <= 0.0 {
                return Err(invalid(at("range"), format!("[{lo}, {hi}]"), "a log scale needs both ends positive"));
            }
            Some(([lo, hi], f.scale))
        }
        None => None,
    };
    let levels = match (&f.values, f.levels, range) {
        (Some(_), _, Some(_)) => return Err(invalid(at("values"), "", "give either `values` or `range`, not both")),
        (Some(v), None, None) => {
            if v.is_empty() {
                return Err(invalid(at("values"), "[]", "an empty list of values"));
            }
            for &x in v {
                finite(x, "values")?;
            }
            Some(v.clone())
        }
        (Some(_), Some(_), None) => {
            return Err(invalid(at("levels"), "", "`levels` counts the points of a `range`; `values` lists them"))
        }
        (None, Some(n), Some(([lo, hi], scale))) => {
            if n < 2 {
                return Err(invalid(at("levels"), n, "a grid over a range needs at least 2 levels"));
            }
            if n > MAX_DESIGNS {
                return Err(invalid(at("levels"), n, format!("more levels than a study's {MAX_DESIGNS} designs")));
            }
            // The last level is the range's end itself, not its rounded approach.
            Some((0..n).map(|k| if k == n - 1 { hi } else { scale.at([lo, hi], k as f64 / (n - 1) as f64) }).collect())
        }
        (None, Some(n), None) => return Err(invalid(at("levels"), n, "levels of what? give a `range`")),
        (None, None, None) => return Err(invalid(at("range"), "", "a factor needs a `range` or `values`")),
        (None, None, Some(_)) => None,
    };
    // An integer key (a seed, a count) takes whole numbers a double holds exactly and
    // an i64 takes: beyond 2^53 the values the table shows are not the ones that ran (a
    // range [1e19, 1e30] saturated at i64::MAX, one seed for every design).
    if integer {
        let ends: Vec<f64> =
            levels.clone().unwrap_or_default().into_iter().chain(range.map(|r| r.0).into_iter().flatten()).collect();
        if let Some(&v) = ends.iter().find(|v| v.abs() > MAX_EXACT_INTEGER) {
            return Err(invalid(
                at(if f.values.is_some() { "values" } else { "range" }),
                v,
                format!("the base config's `{}` is an integer: at most ±2^53 = {MAX_EXACT_INTEGER:e}", f.key),
            ));
        }
        if let Some(v) = f.values.iter().flatten().find(|v| v.fract() != 0.0) {
            return Err(invalid(
                at("values"),
                v,
                format!("the base config's `{}` is an integer: a whole number", f.key),
            ));
        }
    }
    let grid = matches!(design, SamplingSpec::Grid {});
    if grid && levels.is_none() {
        return Err(invalid(at("levels"), "", "a grid needs each factor's `levels` (with its range) or `values`"));
    }
    if !grid && f.levels.is_some() {
        return Err(invalid(
            at("levels"),
            f.levels.unwrap_or(0),
            "levels are a grid's; a sampled design covers the range",
        ));
    }
    // A grid takes its levels; a sampled design its range, or its values as choices.
    let range = if grid { None } else { range };
    Ok(Factor { key: f.key.clone(), levels, range, integer, names: None })
}

/// A categorical factor: its names are its levels (in a grid) or equally likely choices
/// (sampled designs), by index; each must be a value the base car takes at its key (a
/// load case of the base config, for `load`), checked here so that a misspelt name is
/// refused before any design runs.
fn categorical(i: usize, f: &FactorSpec, names: &[String], base: &toml::Table) -> Result<Factor, StudyError> {
    let at = |what: &str| format!("factors[{i}].{what}");
    if f.range.is_some() || f.values.is_some() || f.levels.is_some() || f.scale != Scale::Linear {
        return Err(invalid(at("names"), "", "named levels take no `range`, `values`, `levels` or `scale`"));
    }
    if names.is_empty() {
        return Err(invalid(at("names"), "[]", "an empty list of names"));
    }
    if matches!(get(base, &f.key), Some(v) if !v.is_str()) {
        return Err(invalid(at("key"), &f.key, "the base config's value there is not a name"));
    }
    for (k, n) in names.iter().enumerate() {
        if names[..k].contains(n) {
            return Err(invalid(at("names"), n, "listed twice"));
        }
        let mut t = base.clone();
        set(&mut t, &f.key, toml::Value::String(n.clone())).map_err(|r| invalid(at("key"), &f.key, r))?;
        match jounce_vehicles::VehicleSpec::from_table(t, "the study's base config", Path::new("")) {
            Err(jounce_vehicles::ConfigError::Invalid(jounce_mbd::ParamError { key, reason, .. })) if key == f.key => {
                return Err(invalid(at("names"), n, reason))
            }
            Err(e @ jounce_vehicles::ConfigError::Parse(_)) => return Err(invalid(at("names"), n, e.to_string())),
            _ => {}
        }
    }
    Ok(Factor {
        key: f.key.clone(),
        levels: Some((0..names.len()).map(|k| k as f64).collect()),
        range: None,
        integer: true,
        names: Some(names.to_vec()),
    })
}

/// The largest integer a factor of an integer key may take: 2^53, beyond which doubles
/// (the design's values) skip integers.
pub const MAX_EXACT_INTEGER: f64 = 9_007_199_254_740_992.0;

/// The most designs a study may have: its points are made when it is read (a million
/// designs of ten factors are 80 MB), and a million runs is already days of CPU for any
/// but the shortest case (the cost guard of `Study::run` says how long).
pub const MAX_DESIGNS: usize = 1_000_000;

fn points(factors: &[Factor], design: &SamplingSpec) -> Result<Vec<Vec<f64>>, StudyError> {
    const MAX: usize = MAX_DESIGNS;
    match *design {
        SamplingSpec::Grid {} => {
            let sizes: Vec<usize> = factors.iter().map(|f| f.levels.as_ref().expect("checked").len()).collect();
            let n = sizes.iter().try_fold(1usize, |a, &s| a.checked_mul(s)).filter(|&n| n <= MAX);
            let n = n.ok_or_else(|| invalid("sampling", "grid", format!("more than {MAX} designs")))?;
            Ok((0..n)
                .map(|mut i| {
                    let mut p = vec![0.0; factors.len()];
                    for (j, f) in factors.iter().enumerate().rev() {
                        let l = f.levels.as_ref().expect("checked");
                        p[j] = l[i % l.len()];
                        i /= l.len();
                    }
                    p
                })
                .collect())
        }
        SamplingSpec::Lhs { n, seed } => {
            check_n(n)?;
            Ok(scaled(factors, crate::design::latin_hypercube(n, factors.len(), seed)))
        }
        SamplingSpec::Sobol { n, seed } => {
            check_n(n)?;
            if factors.len() > sobol_burley::NUM_DIMENSIONS as usize {
                return Err(invalid("factors", factors.len(), "a Sobol design takes at most 256 factors"));
            }
            Ok(scaled(factors, crate::design::sobol(n, factors.len(), seed)))
        }
    }
}

/// Unit-cube points as the factors' values.
fn scaled(factors: &[Factor], unit: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
    unit.into_iter().map(|u| factors.iter().zip(u).map(|(f, u)| f.at(u)).collect()).collect()
}

fn check_n(n: usize) -> Result<(), StudyError> {
    if n == 0 {
        return Err(invalid("sampling.n", 0, "a design of 0 points runs nothing"));
    }
    if n > MAX_DESIGNS {
        return Err(invalid("sampling.n", n, format!("more than a study's {MAX_DESIGNS} designs")));
    }
    Ok(())
}

/// `[optimizer]` as written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OptimizerSpec {
    /// The method: `nsga2` (objectives against each other: a front) or `cmaes` (one
    /// objective: the best design).
    #[serde(rename = "type")]
    pub method: Method,
    /// Designs per generation (NSGA-II: even, at least 4; CMA-ES: at least 4).
    pub population: usize,
    /// Generations after the initial one.
    pub generations: usize,
    /// Seed of every generation's stream.
    #[serde(default)]
    pub seed: u64,
    /// Outputs to minimise (names as in `outputs`).
    #[serde(default)]
    pub minimize: Vec<String>,
    /// Outputs to maximise.
    #[serde(default)]
    pub maximize: Vec<String>,
    /// Bounds on outputs.
    #[serde(default)]
    pub constraints: Vec<ConstraintSpec>,
    /// The hypervolume's reference point, one value per objective in its own unit
    /// (`minimize` first, then `maximize`); absent: from the initial generation (each
    /// objective's worst feasible value plus a tenth of its spread). NSGA-II only.
    pub reference: Option<Vec<f64>>,
    /// CMA-ES's initial step, a fraction of each factor's range in its scale (default
    /// 0.3). CMA-ES only.
    pub sigma0: Option<f64>,
}

/// An optimisation method.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// NSGA-II (`jounce_optimize::Nsga2`) with Deb's operators and their defaults.
    Nsga2,
    /// CMA-ES (`jounce_optimize::Cmaes`) with Hansen's defaults: one objective.
    Cmaes,
}

/// A bound on an output.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSpec {
    /// The output (a name in `outputs`).
    pub output: String,
    /// Its largest allowed value, in its unit.
    pub max: Option<f64>,
    /// Its smallest allowed value.
    pub min: Option<f64>,
}

/// `[optimizer]`, checked against the study's factors and outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Optimizer {
    /// As written.
    pub spec: OptimizerSpec,
    /// Each objective's output column and sign (+1 minimised, −1 maximised).
    pub objectives: Vec<(usize, f64)>,
    /// Each constraint's output column, bound and side (+1: at most, −1: at least).
    pub constraints: Vec<(usize, f64, f64)>,
}

impl Optimizer {
    /// Checks `spec` against the outputs' names.
    pub fn new(spec: OptimizerSpec, outputs: &[String]) -> Result<Optimizer, StudyError> {
        let column = |key: String, name: &str| {
            outputs
                .iter()
                .position(|o| o == name)
                .ok_or_else(|| invalid(key, name, format!("not one of the study's outputs ({})", outputs.join(", "))))
        };
        let mut objectives = vec![];
        for (list, sign, key) in [(&spec.minimize, 1.0, "minimize"), (&spec.maximize, -1.0, "maximize")] {
            for (i, name) in list.iter().enumerate() {
                let c = column(format!("optimizer.{key}[{i}]"), name)?;
                if objectives.iter().any(|&(d, _)| d == c) {
                    return Err(invalid(format!("optimizer.{key}[{i}]"), name, "already an objective"));
                }
                objectives.push((c, sign));
            }
        }
        if objectives.is_empty() {
            return Err(invalid(
                "optimizer.minimize",
                "[]",
                "an optimisation needs at least one objective (`minimize` or `maximize`, outputs by name)",
            ));
        }
        let mut constraints = vec![];
        for (i, c) in spec.constraints.iter().enumerate() {
            let col = column(format!("optimizer.constraints[{i}].output"), &c.output)?;
            if c.max.is_none() && c.min.is_none() {
                return Err(invalid(format!("optimizer.constraints[{i}]"), &c.output, "give `max`, `min` or both"));
            }
            for (bound, side, key) in [(c.max, 1.0, "max"), (c.min, -1.0, "min")] {
                if let Some(b) = bound {
                    if !b.is_finite() {
                        return Err(invalid(format!("optimizer.constraints[{i}].{key}"), b, "must be finite"));
                    }
                    constraints.push((col, b, side));
                }
            }
        }
        if let Some(r) = &spec.reference {
            if r.len() != objectives.len() || r.iter().any(|v| !v.is_finite()) {
                return Err(invalid(
                    "optimizer.reference",
                    format!("{r:?}"),
                    format!("one finite value per objective ({})", objectives.len()),
                ));
            }
        }
        let only = |key: &str, what: &str| invalid(format!("optimizer.{key}"), "", format!("a setting of {what} only"));
        // The method's own checks (population, ...), on a box of the right size.
        let checked = match spec.method {
            Method::Nsga2 => {
                if spec.sigma0.is_some() {
                    return Err(only("sigma0", "cmaes"));
                }
                jounce_optimize::Nsga2::new(vec![(0.0, 1.0)], spec.settings()).map(|_| ())
            }
            Method::Cmaes => {
                if objectives.len() != 1 {
                    return Err(invalid(
                        "optimizer.minimize",
                        objectives.len(),
                        "cmaes searches for the best of one objective: give one (nsga2 weighs several)",
                    ));
                }
                if spec.reference.is_some() {
                    return Err(only("reference", "nsga2"));
                }
                jounce_optimize::Cmaes::new(vec![(0.0, 1.0)], spec.cmaes_settings()).map(|_| ())
            }
        };
        checked.map_err(|e| match e {
            jounce_optimize::OptimizeError::Setting { key, value, reason } => {
                invalid(format!("optimizer.{key}"), value, reason)
            }
            other => invalid("optimizer", "", other.to_string()),
        })?;
        Ok(Optimizer { spec, objectives, constraints })
    }

    /// How a row fared, as the optimiser is told it.
    pub fn outcome(&self, row: &Result<Vec<f64>, String>) -> jounce_optimize::Outcome {
        let Ok(v) = row else { return jounce_optimize::Outcome::Failed };
        let objectives = self.objectives.iter().map(|&(c, sign)| sign * v[c]).collect();
        let violation = self
            .constraints
            .iter()
            .map(|&(c, bound, side)| {
                let scale = if bound == 0.0 { 1.0 } else { bound.abs() };
                (side * (v[c] - bound) / scale).max(0.0)
            })
            .sum();
        jounce_optimize::Outcome::Evaluated { objectives, violation }
    }
}

impl OptimizerSpec {
    /// CMA-ES's settings: this section's, Hansen's defaults for the rest.
    pub fn cmaes_settings(&self) -> jounce_optimize::CmaesSettings {
        jounce_optimize::CmaesSettings {
            population: Some(self.population),
            generations: self.generations,
            seed: self.seed,
            sigma0: self.sigma0.unwrap_or(0.3),
            adapt_step: true,
        }
    }

    /// NSGA-II's settings: this section's, Deb's defaults for the rest.
    pub fn settings(&self) -> jounce_optimize::Nsga2Settings {
        jounce_optimize::Nsga2Settings {
            population: self.population,
            generations: self.generations,
            seed: self.seed,
            ..Default::default()
        }
    }
}
