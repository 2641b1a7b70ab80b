//! # jounce-case — one case type for every front end
//!
//! A case is "this car, in this layout, carrying this load, on this road, run with this
//! solver and these settings to this end time, recording these channels". The CLI's
//! flags, a study file's `[case]` and Python's keyword arguments all become one
//! [`CaseSpec`] (a study file and Python read it by serde, so a field added to it is an
//! option of both at once; the CLI names each flag in one line), and
//! [`CaseSpec::case`] turns it and a car into a checked [`Case`]. A [`Case`] builds its
//! model and, through [`Case::start`], its [`Run`]: the solver's settings checked,
//! the run refused before a step is taken if it cannot finish, fit or mean anything (a
//! step below the time's resolution, the one cost guard of `jounce_solvers::cost`, a
//! road too short for the run, an RK4 step beyond its stability bound), and the
//! right-hand side compiled where the run is long enough for it to pay (feature `jit`).
//!
//! The CLI adds only what is its own (the size of a CSV on disk, progress bars,
//! statistics on stderr); every other rule lives here, once, with one error type whose
//! keys are the case's field names, so that the CLI (`--dt`), a study (`case.dt`) and
//! Python (`dt`) refuse the same run with the same reason.

mod settings;
mod spec;

pub use settings::{
    rk4_beyond_bound, rk4_stable_step, Allow, Run, SolverKind, SolverSettings, MIN_STEP_FRACTION, SOLVER_NAMES,
};
pub use spec::{write_csv_header, write_csv_row, CaseSpec, Record};

use jounce_mbd::Model;
use jounce_solvers::SolverError;
use jounce_vehicles::{CarModel, ConfigError, Layout, VehicleSpec};
use thiserror::Error;

/// Why a case cannot run.
#[derive(Debug, Error)]
pub enum CaseError {
    /// A case value out of range or unknown: `key` is the case's field name (`model`,
    /// `record`, …; [`CaseError::keyed`] spells it as a front end does).
    #[error(transparent)]
    Invalid(jounce_mbd::ParamError),
    /// A solver setting out of range (`what` is the setting's name: `dt`, `rtol`, …).
    #[error(transparent)]
    Setting(#[from] SolverError),
    /// The car's own error (its config, its load case, its statics).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A run that would not finish, fit, or mean anything: the reason with the estimate.
    #[error("{0}")]
    Refused(String),
    /// RK4 beyond its stability bound at static equilibrium (each front end says how to
    /// insist: `--allow-unstable`, `allow_unstable=True`; a study design cannot).
    #[error("{0}")]
    Unstable(String),
}

impl CaseError {
    /// The error in the one parameter-error shape, where it is about a value: a case
    /// field's, a solver setting's, or the car config's.
    pub fn fields(&self) -> Option<jounce_mbd::ParamError> {
        match self {
            CaseError::Invalid(e) | CaseError::Setting(SolverError::Settings(e)) => Some(e.clone()),
            CaseError::Config(c) => c.fields(),
            _ => None,
        }
    }

    /// The error with its field's key spelled by `spell` (the CLI's `--every`, a study's
    /// `case.every`); a solver setting's error becomes a keyed one too.
    pub fn keyed(self, spell: impl Fn(&str) -> String) -> CaseError {
        match self {
            CaseError::Invalid(e) | CaseError::Setting(SolverError::Settings(e)) => {
                CaseError::Invalid(e.spelled(spell))
            }
            other => other,
        }
    }
}

/// A case ready to run: checked by [`CaseSpec::case`].
#[derive(Clone, Debug)]
pub struct Case {
    /// The car, with its load case selected (and the case's speed and road, if it sets them).
    pub car: VehicleSpec,
    /// Quarter, bicycle or full car.
    pub layout: Layout,
    /// The solver and its settings.
    pub settings: SolverSettings,
    /// End time \[s\].
    pub t_end: f64,
    /// The start the metrics leave out \[s\].
    pub skip: f64,
    /// What the run records.
    pub record: Record,
}

impl Case {
    /// The car's model, with the handles of its parts.
    pub fn model(&self) -> Result<CarModel, CaseError> {
        Ok(jounce_vehicles::build(&self.car, self.layout)?)
    }

    /// The solver of a run of `model` (this case's), once the guards let it start
    /// (`keep_trace`: the rows are kept in memory, which the cost guard counts), with
    /// the right-hand side compiled where it pays; and the warnings a front end prints
    /// (RK4 beyond its bound with `allow.unstable`).
    pub fn start(&self, model: &Model, keep_trace: bool, allow: Allow) -> Result<(Run, Vec<String>), CaseError> {
        self.start_with(model, keep_trace, allow, None)
    }

    /// [`Case::start`] for one of `designs` designs of one structure (a study's): where
    /// it compiles, the code is the structure's, compiled once per process and shared by
    /// every design (`jounce_jit::compile_shared_for`, its RK4 step in line where the
    /// designs together pay for it). Bitwise the same results.
    pub fn start_design(
        &self,
        model: &Model,
        keep_trace: bool,
        allow: Allow,
        designs: u64,
    ) -> Result<(Run, Vec<String>), CaseError> {
        self.start_with(model, keep_trace, allow, Some(designs))
    }

    fn start_with(
        &self,
        model: &Model,
        keep_trace: bool,
        allow: Allow,
        designs: Option<u64>,
    ) -> Result<(Run, Vec<String>), CaseError> {
        let solver = self.settings.build(self.t_end)?;
        let warnings = self.settings.guard(model, self.t_end, keep_trace, allow)?;
        self.settings.prepare(model, self.t_end, designs);
        Ok((solver, warnings))
    }

    /// What this case runs, in one line, for a figure's caption or a report: the layout,
    /// the load, the road as the config writes it, the speed, the solver and the time.
    pub fn describe(&self) -> String {
        let road = |p: &jounce_vehicles::spec::ProfileSpec| {
            toml::Value::try_from(p).map_or_else(|_| "?".to_string(), |v| v.to_string())
        };
        let mut roads = format!("road {}", road(&self.car.road.left));
        if let Some(r) = self.car.road.right.as_ref().filter(|r| **r != self.car.road.left) {
            roads += &format!(", right track {}", road(r));
        }
        let load = self.car.load.as_deref().map_or_else(String::new, |l| format!(", load case {l}"));
        format!(
            "{}{load}; {roads} at {} km/h; {}; 0–{} s",
            self.layout,
            self.car.speed_kmh,
            self.settings.describe(),
            self.t_end
        )
    }

    /// The columns of `model`'s output rows this case records (`t` first, or none).
    pub fn columns(&self, model: &Model) -> Result<Vec<usize>, CaseError> {
        self.record.columns(model)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> Result<CaseSpec, CaseError> {
        CaseSpec::from_table(toml::from_str(text).unwrap())
    }

    #[test]
    fn a_bad_key_or_value_is_named() {
        // An unknown key names itself and its value.
        let e = spec("model = \"bicycle\"\nmoddel = \"full\"").unwrap_err();
        assert!(
            matches!(&e, CaseError::Invalid(jounce_mbd::ParamError { key, value, .. }) if key == "moddel" && value == "\"full\""),
            "{e}"
        );
        // A value of the wrong type: toml's message has no key, the case finds it.
        let e = spec("t_end = 5.0\ndt = \"fast\"").unwrap_err();
        assert!(matches!(&e, CaseError::Invalid(jounce_mbd::ParamError { key, .. }) if key == "dt"), "{e}");
        // The negative control: a good table reads.
        assert_eq!(spec("dt = 2e-3").unwrap().dt, 2e-3);
        // Values out of range, keyed by their field (and spelled as a front end does).
        let car = jounce_vehicles::reference_case();
        let bad = |text: &str| spec(text).unwrap().case(car.clone(), Record::All).unwrap_err();
        for (text, key) in [
            ("model = \"ful\"", "model"),
            ("corner = \"rear\"", "corner"),
            ("solver = \"rk45\"", "solver"),
            ("dt = -1e-3", "dt"),
            ("every = 0", "every"),
            ("t_end = nan", "t_end"),
            ("load_case = \"roof\"", "load_case"),
            ("backend = \"lapack\"", "backend"),
        ] {
            let e = bad(text).keyed(|k| format!("case.{k}"));
            assert!(
                matches!(&e, CaseError::Invalid(jounce_mbd::ParamError { key: k, .. }) if *k == format!("case.{key}")),
                "{text}: {e}"
            );
        }
    }

    #[test]
    fn record_columns_are_the_named_channels_time_first() {
        let car = jounce_vehicles::reference_case();
        let model = jounce_vehicles::build(&car, Layout::Bicycle).unwrap();
        let z = model.channel_index("body.z").unwrap();
        let pitch = model.channel_index("body.pitch").unwrap();
        let r = Record::parse("body.pitch, body.z").unwrap();
        assert_eq!(r.columns(&model).unwrap(), vec![0, pitch, z]);
        assert_eq!(Record::parse("all").unwrap().columns(&model).unwrap().len(), model.channels().len());
        assert!(Record::parse("none").unwrap().columns(&model).unwrap().is_empty());
        // Negative controls: an unknown channel, a channel named twice, an empty name.
        assert!(
            matches!(Record::parse("body.zz").unwrap().columns(&model), Err(CaseError::Invalid(jounce_mbd::ParamError { key, .. })) if key == "record")
        );
        assert!(Record::parse("body.z,body.z").unwrap().columns(&model).is_err());
        assert!(Record::parse("body.z,").is_err());
        // A study file and Python write it as a list or as words.
        assert_eq!(spec("record = [\"body.z\"]").unwrap().record, Some(Record::Channels(vec!["body.z".into()])));
        assert_eq!(spec("record = \"none\"").unwrap().record, Some(Record::Nothing));
        assert!(spec("record = 3").is_err());
    }

    #[test]
    fn the_window_holds_four_samples() {
        assert!(spec("t_end = 2.0\nskip = 1.0\ndt = 0.25").unwrap().check_window().is_ok());
        // Just past a quarter of the window, and a skip at the end.
        assert!(spec("t_end = 2.0\nskip = 1.0\ndt = 0.2500001").unwrap().check_window().is_err());
        assert!(spec("t_end = 2.0\nskip = 2.0").unwrap().check_window().is_err());
        assert!(spec("t_end = 2.0\nskip = 0.5\ndt = 0.25\nevery = 2").unwrap().check_window().is_err());
    }
}
