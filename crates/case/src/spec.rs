//! A case as every front end writes it: [`CaseSpec`], the `[case]` table of a study file,
//! the keyword arguments of Python's calls, and what the CLI's flags fill in. One field
//! here is one option in all three (a study file and Python read it by serde, the CLI
//! names it in one line); its checks and its errors are [`CaseSpec::case`]'s, keyed by the
//! field's name, which each front end spells its own way (`--dt`, `case.dt`, `dt`).

use jounce_mbd::Model;
use jounce_vehicles::{Axle, ConfigError, Layout, VehicleSpec};
use serde::Deserialize;

use crate::{Case, CaseError, SolverKind, SolverSettings, SOLVER_NAMES};
use std::io::{self, Write};

fn invalid(key: &str, value: impl ToString, reason: impl Into<String>) -> CaseError {
    CaseError::Invalid(jounce_mbd::ParamError::new(key, value.to_string(), reason))
}

/// What a run records, of the model's output channels (`jounce channels` lists them).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum Record {
    /// Every channel, `t` first (the default of `simulate`).
    #[default]
    All,
    /// `t` and these channels, in this order.
    Channels(Vec<String>),
    /// No rows: the run's statistics (and, in a study, its metrics) only.
    Nothing,
}

impl Record {
    /// `all`, `none`, or channel names separated by commas (`body.z,body.pitch`).
    pub fn parse(s: &str) -> Result<Record, String> {
        match s.trim() {
            "all" => Ok(Record::All),
            "none" => Ok(Record::Nothing),
            list => {
                let names: Vec<String> = list.split(',').map(|c| c.trim().to_string()).collect();
                if names.iter().any(String::is_empty) {
                    return Err(format!(
                        "`{s}`: name channels separated by commas (body.z,body.pitch), or `all` or `none`"
                    ));
                }
                Ok(Record::Channels(names))
            }
        }
    }

    /// The words [`Record::parse`] reads back.
    pub fn describe(&self) -> String {
        match self {
            Record::All => "all".into(),
            Record::Nothing => "none".into(),
            Record::Channels(c) => c.join(","),
        }
    }

    /// The columns of `model`'s output row that are recorded, `t` (column 0) first, or
    /// none; a name that is not one of the model's channels, or named twice, is refused
    /// (key `record`). `t` may be named; it is always the first column.
    pub fn columns(&self, model: &Model) -> Result<Vec<usize>, CaseError> {
        match self {
            Record::All => Ok((0..model.channels().len()).collect()),
            Record::Nothing => Ok(vec![]),
            Record::Channels(names) => {
                let mut cols = vec![0];
                for n in names.iter().filter(|n| n.as_str() != "t") {
                    let i = model.channel_index(n).ok_or_else(|| {
                        invalid("record", n, "not a channel of this model (`jounce channels` lists them)")
                    })?;
                    if cols.contains(&i) {
                        return Err(invalid("record", n, "named twice"));
                    }
                    cols.push(i);
                }
                Ok(cols)
            }
        }
    }
}

impl<'de> Deserialize<'de> for Record {
    /// `"all"`, `"none"`, `"body.z,body.pitch"` or `["body.z", "body.pitch"]`.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Form {
            Words(String),
            List(Vec<String>),
        }
        match Form::deserialize(d)
            .map_err(|_| serde::de::Error::custom("record is \"all\", \"none\", or a list of channel names"))?
        {
            Form::Words(s) => Record::parse(&s).map_err(serde::de::Error::custom),
            Form::List(l) => Record::parse(&l.join(",")).map_err(serde::de::Error::custom),
        }
    }
}

/// A case: which car layout, its load, the solver and its settings, how long, the start
/// the metrics leave out, the road and speed instead of the car's own, what to record.
/// Every field but `t_end` has a default; none is required.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CaseSpec {
    /// `quarter`, `bicycle` (default) or `full`.
    #[serde(default = "bicycle")]
    pub model: String,
    /// The quarter car's corner, `front` (default) or `rear`.
    pub corner: Option<String>,
    /// The load case carried (a `[[load_case]]` of the car by name, or `design`): the car
    /// keeps its hardware and settles under the added masses.
    pub load_case: Option<String>,
    /// `rk4` (default), `trapezoid`, or diffsol's `tsit45`, `bdf`, `esdirk34`, `trbdf2`.
    #[serde(default = "rk4")]
    pub solver: String,
    /// Step of the fixed-step solvers; the adaptive ones' output grid is `dt·every` \[s\].
    #[serde(default = "millisecond")]
    pub dt: f64,
    /// Output every `every`-th step (grid point).
    #[serde(default = "one")]
    pub every: usize,
    /// Relative tolerance of the adaptive solvers (default 1e-6).
    pub rtol: Option<f64>,
    /// Absolute tolerance of the adaptive solvers (default rtol/100) [m, rad, m/s, rad/s].
    pub atol: Option<f64>,
    /// Initial step of the adaptive solvers \[s\] (default: diffsol's estimate).
    pub h0: Option<f64>,
    /// Most steps of an adaptive run (default 1e7).
    pub max_steps: Option<usize>,
    /// Locate state events and restart on them (adaptive solvers only).
    #[serde(default)]
    pub events: bool,
    /// Linear algebra of the adaptive implicit solvers, `nalgebra` (default) or `faer`.
    pub backend: Option<String>,
    /// End time \[s\] (default 5).
    #[serde(default = "five_seconds")]
    pub t_end: f64,
    /// The start left out of every metric (the start from rest) \[s\] (default 1).
    pub skip: Option<f64>,
    /// Speed \[km/h\], instead of the car's.
    pub speed_kmh: Option<f64>,
    /// A road (`left`, `right` as in a car's `[road]`), instead of the car's.
    pub road: Option<toml::Table>,
    /// What to record: `all`, `none` or channel names (default: each front end's; see
    /// [`Record`]).
    pub record: Option<Record>,
}

fn bicycle() -> String {
    "bicycle".into()
}
fn rk4() -> String {
    "rk4".into()
}
fn millisecond() -> f64 {
    1e-3
}
fn one() -> usize {
    1
}
fn five_seconds() -> f64 {
    5.0
}

impl Default for CaseSpec {
    /// The reference run: the bicycle, RK4 at 1 ms, 5 s.
    fn default() -> Self {
        toml::from_str("").expect("every field has a default")
    }
}

impl CaseSpec {
    /// A case from a TOML table (a study's `[case]`, a Python call's keywords): an unknown
    /// key or a value of the wrong type is refused naming the key.
    pub fn from_table(table: toml::Table) -> Result<CaseSpec, CaseError> {
        toml::Value::Table(table.clone()).try_into().map_err(|e: toml::de::Error| {
            // A table has no text for toml to point into, so its message names no key:
            // every field has a default, so the key at fault is the one that fails alone.
            let alone = |k: &String, v: &toml::Value| {
                let one: toml::Table = [(k.clone(), v.clone())].into_iter().collect();
                toml::Value::Table(one).try_into::<CaseSpec>().err().map(|e| (k.clone(), v.to_string(), e))
            };
            match table.iter().find_map(|(k, v)| alone(k, v)) {
                Some((k, v, e)) => invalid(&k, v, e.message().trim()),
                None => invalid("case", "", e.message().trim()),
            }
        })
    }

    /// The start left out of the metrics \[s\].
    pub fn skip(&self) -> f64 {
        self.skip.unwrap_or(1.0)
    }

    /// The vehicle layout.
    pub fn layout(&self) -> Result<Layout, CaseError> {
        let corner = match self.corner.as_deref() {
            None | Some("front") => Axle::Front,
            Some("rear") => Axle::Rear,
            Some(c) => return Err(invalid("corner", c, "`front` or `rear`")),
        };
        match self.model.as_str() {
            "quarter" => Ok(Layout::Quarter(corner)),
            _ if self.corner.is_some() => {
                Err(invalid("corner", self.corner.as_deref().unwrap_or(""), "only the quarter car has a corner"))
            }
            "bicycle" => Ok(Layout::Bicycle),
            "full" => Ok(Layout::Full),
            m => Err(invalid("model", m, "`quarter`, `bicycle` or `full`")),
        }
    }

    /// The solver and its settings.
    pub fn settings(&self) -> Result<SolverSettings, CaseError> {
        let kind = SolverKind::parse(&self.solver)
            .ok_or_else(|| invalid("solver", &self.solver, format!("one of {}", SOLVER_NAMES.join(", "))))?;
        let backend = match self.backend.as_deref() {
            None => None,
            Some("nalgebra") => Some(jounce_solvers::Backend::Nalgebra),
            Some("faer") => Some(jounce_solvers::Backend::Faer),
            Some(b) => return Err(invalid("backend", b, "`nalgebra` or `faer`")),
        };
        Ok(SolverSettings {
            kind,
            dt: self.dt,
            every: self.every,
            rtol: self.rtol,
            atol: self.atol,
            h0: self.h0,
            max_steps: self.max_steps,
            events: self.events,
            backend,
        })
    }

    /// Sets the case's speed and road in a car's table (before the car is read from it,
    /// so that its checks see them).
    pub fn apply_car(&self, car: &mut toml::Table) {
        if let Some(v) = self.speed_kmh {
            car.insert("speed_kmh".into(), toml::Value::Float(v));
        }
        if let Some(r) = &self.road {
            car.insert("road".into(), toml::Value::Table(r.clone()));
        }
    }

    /// The case of `car` (read with [`CaseSpec::apply_car`] applied, if the case sets a
    /// speed or a road): its layout, settings, times and recording checked, its load case
    /// selected. `record` is the front end's default for a case that names none.
    pub fn case(&self, mut car: VehicleSpec, record: Record) -> Result<Case, CaseError> {
        let (layout, settings) = self.check()?;
        if let Some(name) = &self.load_case {
            car.select_load(name).map_err(|e| match e {
                ConfigError::Invalid(jounce_mbd::ParamError { value, reason, .. }) => {
                    CaseError::Invalid(jounce_mbd::ParamError::new("load_case", value, reason))
                }
                other => CaseError::Config(other),
            })?;
        }
        Ok(Case {
            car,
            layout,
            settings,
            t_end: self.t_end,
            skip: self.skip(),
            record: self.record.clone().unwrap_or(record),
        })
    }

    /// Checks what the case says without a car (its layout, solver and settings, times),
    /// as a study does before its designs exist; [`CaseSpec::case`] starts with it.
    pub fn check(&self) -> Result<(Layout, SolverSettings), CaseError> {
        let layout = self.layout()?;
        let settings = self.settings()?;
        if !(self.t_end.is_finite() && self.t_end > 0.0) {
            return Err(invalid("t_end", self.t_end, "a positive, finite time in seconds"));
        }
        if let Some(s) = self.skip {
            if !(s.is_finite() && s >= 0.0) {
                return Err(invalid("skip", s, "at least 0 s"));
            }
        }
        settings.build(self.t_end)?;
        Ok((layout, settings))
    }

    /// Checks the metrics' window `[skip, t_end]`, for a front end that measures the run:
    /// it starts before the end and holds at least four output samples (keys `skip`, `dt`).
    pub fn check_window(&self) -> Result<(), CaseError> {
        let skip = self.skip();
        if skip.is_nan() || skip >= self.t_end {
            return Err(invalid("skip", skip, format!("at least 0 and below t_end = {} s", self.t_end)));
        }
        let spacing = self.dt * self.every as f64;
        if spacing.is_nan() || spacing > (self.t_end - skip) / 4.0 {
            return Err(invalid(
                "dt",
                self.dt,
                "a positive step whose output spacing is at most a quarter of the window t_end − skip",
            ));
        }
        Ok(())
    }

    /// The case as its identity lists it (a study's `.identity`): every field, the ones
    /// added after the first studies only where they differ from their default, so that
    /// the identity of a study written before them is unchanged.
    pub fn identity(&self) -> Vec<(&'static str, String)> {
        let opt = |x: Option<f64>| x.map_or("-".to_string(), |v| v.to_string());
        let mut out = vec![
            ("model", self.model.clone()),
            ("corner", self.corner.clone().unwrap_or_else(|| "-".into())),
            ("solver", self.solver.clone()),
            ("dt", self.dt.to_string()),
            ("rtol", opt(self.rtol)),
            ("atol", opt(self.atol)),
            ("t_end", self.t_end.to_string()),
            ("skip", self.skip().to_string()),
        ];
        let later = [
            ("load_case", self.load_case.clone()),
            ("every", (self.every != 1).then(|| self.every.to_string())),
            ("h0", self.h0.map(|v| v.to_string())),
            ("max_steps", self.max_steps.map(|v| v.to_string())),
            ("events", self.events.then(|| "true".into())),
            ("backend", self.backend.clone()),
            ("record", self.record.as_ref().map(Record::describe)),
        ];
        out.extend(later.into_iter().filter_map(|(k, v)| v.map(|v| (k, v))));
        out
    }
}

/// The header line of a run's recorded `cols` (CSV, channel names): what `jounce simulate`
/// and a study's traces write.
pub fn write_csv_header<W: Write + ?Sized>(model: &Model, cols: &[usize], w: &mut W) -> io::Result<()> {
    for (k, &c) in cols.iter().enumerate() {
        if k > 0 {
            w.write_all(b",")?;
        }
        w.write_all(model.channels()[c].name.as_bytes())?;
    }
    w.write_all(b"\n")
}

/// One row's recorded `cols` as a CSV line, each value the shortest text that reads back
/// to the same `f64` (`{:e}`).
pub fn write_csv_row<W: Write + ?Sized>(row: &[f64], cols: &[usize], w: &mut W) -> io::Result<()> {
    for (k, &c) in cols.iter().enumerate() {
        if k > 0 {
            w.write_all(b",")?;
        }
        write!(w, "{:e}", row[c])?;
    }
    w.write_all(b"\n")
}
