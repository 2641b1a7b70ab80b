//! The FMU's state machine in safe Rust: what each FMI call does, checked, with every
//! refusal an [`FmuError`] the C shell turns into a status and a log message.

use std::path::{Path, PathBuf};

use jounce_mbd::CommandId;
use jounce_solvers::{RealTime, Snapshot};
use jounce_vehicles::CarModel;
use self_cell::self_cell;

use crate::{describe, FmuError, FmuSpec, RoadMode, Role, Variables, RESOURCE_FILE};

type Stepper<'a> = RealTime<'a>;

self_cell!(
    /// A model and its stepper, which borrows it.
    struct Sim {
        owner: CarModel,
        #[covariant]
        dependent: Stepper,
    }
);

/// Where an instance is in FMI 3.0's co-simulation state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Instantiated: parameters and inputs may be set.
    Instantiated,
    /// Initialization mode: parameters may still be set; outputs may be read.
    Initialization,
    /// Step mode: `doStep`, inputs set, outputs read.
    Step,
    /// Terminated: outputs may be read; only reset or free.
    Terminated,
    /// A step failed (a state that blew up): reset or free.
    Failed,
}

/// An instance's state in step mode (FMI's `fmi3FMUState`): the stepper's snapshot and
/// the inputs' values.
#[derive(Clone, Debug, PartialEq)]
pub struct StepState {
    snapshot: Snapshot,
    values: Vec<f64>,
    commands: Vec<f64>,
}

/// One FMU instance.
pub struct Instance {
    dir: PathBuf,
    spec: FmuSpec,
    vars: Variables,
    /// Each variable's value where it is held here (inputs, parameters), by vr.
    values: Vec<f64>,
    /// The start values, for a reset.
    starts: Vec<f64>,
    mode: Mode,
    /// Communication time of the stepper's t = 0 \[s\].
    start: f64,
    stop: Option<f64>,
    dt: f64,
    sim: Option<Sim>,
    /// Parameters set since the model was built.
    dirty: bool,
    /// The vrs of the road heights and rates per contact (inputs mode), and of the
    /// commands with their ids.
    heights: Vec<usize>,
    rates: Vec<usize>,
    commands: Vec<(usize, CommandId)>,
    /// The commands as last given to the stepper.
    applied: Vec<f64>,
}

/// RK4 at the case's step refused where it is beyond its stability bound (the case's own
/// check, without the road checks an inputs-mode FMU does not need).
pub(crate) fn check_stable(case: &jounce_case::Case, model: &jounce_mbd::Model) -> Result<(), FmuError> {
    match jounce_case::rk4_beyond_bound(model, case.settings.dt) {
        Some(msg) => Err(FmuError::new(msg)),
        None => Ok(()),
    }
}

impl Instance {
    /// An instance of the FMU whose resources are in `dir`; `token`, the importer's
    /// instantiation token, must be the resources' own.
    pub fn new(dir: &Path, token: Option<&str>) -> Result<Instance, FmuError> {
        let path = dir.join(RESOURCE_FILE);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| FmuError::new(format!("reading the FMU's resource {}: {e}", path.display())))?;
        let spec = FmuSpec::from_text(&text)?;
        if let Some(t) = token {
            if t != spec.token() {
                return Err(FmuError::new(format!(
                    "instantiationToken {t:?} is not this FMU's ({:?}): the description and the resources are of \
                     different exports",
                    spec.token()
                )));
            }
        }
        Instance::from_spec(spec, dir)
    }

    /// An instance of `spec`, its road files read from `dir`.
    pub fn from_spec(spec: FmuSpec, dir: &Path) -> Result<Instance, FmuError> {
        let d = describe(spec, dir)?;
        let starts: Vec<f64> = d.variables.list.iter().map(|v| v.start.unwrap_or(0.0)).collect();
        let role_vrs = |f: &dyn Fn(&Role) -> bool| -> Vec<usize> {
            d.variables.list.iter().filter(|v| f(&v.role)).map(|v| v.vr as usize).collect()
        };
        let heights = role_vrs(&|r| matches!(r, Role::RoadHeight(_)));
        let rates = role_vrs(&|r| matches!(r, Role::RoadRate(_)));
        let commands: Vec<(usize, CommandId)> = d
            .variables
            .list
            .iter()
            .filter_map(|v| match v.role {
                Role::Command(i) => {
                    let id = d.model.model.command_by_name(&d.model.model.commands()[i].name);
                    Some((v.vr as usize, id.expect("a command is found by its own name")))
                }
                _ => None,
            })
            .collect();
        Ok(Instance {
            dir: dir.to_path_buf(),
            values: starts.clone(),
            applied: commands.iter().map(|&(vr, _)| starts[vr]).collect(),
            starts,
            vars: d.variables,
            spec: d.spec,
            mode: Mode::Instantiated,
            start: 0.0,
            stop: None,
            dt: d.dt,
            sim: None,
            dirty: true,
            heights,
            rates,
            commands,
        })
    }

    /// The variables.
    pub fn variables(&self) -> &Variables {
        &self.vars
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The internal step \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    fn refuse(&self, what: &str) -> FmuError {
        FmuError::new(format!("{what} is not allowed in {:?} mode", self.mode))
    }

    /// `fmi3EnterInitializationMode`: the experiment's start and (optional) stop time.
    pub fn enter_initialization(&mut self, start: f64, stop: Option<f64>) -> Result<(), FmuError> {
        if self.mode != Mode::Instantiated {
            return Err(self.refuse("fmi3EnterInitializationMode"));
        }
        if !start.is_finite() || stop.is_some_and(|s| !(s.is_finite() && s >= start)) {
            return Err(FmuError::new(format!(
                "startTime = {start}, stopTime = {stop:?}: the times must be finite, the stop not before the start"
            )));
        }
        if self.spec.road == RoadMode::Inside && start != 0.0 {
            return Err(FmuError::new(format!(
                "startTime = {start} s: an FMU with its road inside starts at 0 s, where its road and \
                 `jounce simulate` start (export with road inputs to start elsewhere)"
            )));
        }
        self.start = start;
        self.stop = stop;
        self.mode = Mode::Initialization;
        Ok(())
    }

    /// `fmi3ExitInitializationMode`: the model built from the parameters, checked.
    pub fn exit_initialization(&mut self) -> Result<(), FmuError> {
        if self.mode != Mode::Initialization {
            return Err(self.refuse("fmi3ExitInitializationMode"));
        }
        self.build()?;
        self.mode = Mode::Step;
        Ok(())
    }

    /// The car's table with the parameters' values.
    fn car(&self) -> Result<toml::Table, FmuError> {
        let mut car = self.spec.car.clone();
        for v in &self.vars.list {
            let value = match &v.role {
                Role::Real(key) => Some((key, toml::Value::Float(self.values[v.vr as usize]))),
                Role::Integer(key) => Some((key, toml::Value::Integer(self.values[v.vr as usize] as i64))),
                _ => None,
            };
            if let Some((key, value)) = value {
                jounce_vehicles::spec::dotted::set(&mut car, key, value)
                    .map_err(|e| FmuError::new(format!("{key}: {e}")))?;
            }
        }
        Ok(car)
    }

    /// Builds the model from the parameters where they changed.
    fn build(&mut self) -> Result<(), FmuError> {
        if !self.dirty && self.sim.is_some() {
            return Ok(());
        }
        let car = self.car()?;
        let (case, model) = self.spec.case(car.clone(), &self.dir)?;
        let spec = FmuSpec { car, ..self.spec.clone() };
        let vars = Variables::new(&spec, &model.model)?;
        let shape = |v: &Variables| v.list.iter().map(|v| (v.name.clone(), v.role.clone())).collect::<Vec<_>>();
        if shape(&vars) != shape(&self.vars) {
            return Err(FmuError::new(
                "the parameters changed the model's structure (its channels, contacts or commands): an FMU keeps \
                 the variables it was exported with",
            ));
        }
        match self.spec.road {
            RoadMode::Inside => {
                let t_end = self.stop.unwrap_or(case.t_end);
                case.settings
                    .guard(&model.model, t_end, false, jounce_case::Allow::default())
                    .map_err(|e| FmuError::new(e.to_string()))?;
            }
            RoadMode::Inputs => check_stable(&case, &model.model)?,
        }
        let dt = case.settings.dt;
        let inside = self.spec.road == RoadMode::Inside;
        let sim = Sim::try_new(model, |m| {
            if inside {
                RealTime::on_tracks(&m.model, dt, &[])
            } else {
                RealTime::new(&m.model, dt, &[])
            }
        })
        .map_err(|e| FmuError::new(e.to_string()))?;
        self.sim = Some(sim);
        self.dirty = false;
        self.applied = self.commands.iter().map(|&(vr, _)| self.starts[vr]).collect();
        self.apply_commands();
        Ok(())
    }

    /// The commands that changed since the stepper last had them, from now on.
    fn apply_commands(&mut self) {
        let Some(sim) = self.sim.as_mut() else { return };
        for (k, &(vr, id)) in self.commands.iter().enumerate() {
            let v = self.values[vr];
            if v.to_bits() != self.applied[k].to_bits() {
                sim.with_dependent_mut(|_, rt| rt.set_command(id, v));
                self.applied[k] = v;
            }
        }
    }

    /// The communication time now \[s\].
    pub fn time(&self) -> f64 {
        self.start + self.sim.as_ref().map_or(0.0, |s| s.borrow_dependent().time())
    }

    fn variable(&self, vr: u32) -> Result<&crate::Variable, FmuError> {
        self.vars.get(vr).ok_or_else(|| FmuError::new(format!("no variable has value reference {vr}")))
    }

    /// `fmi3GetFloat64` of one variable. Allocates nothing in step mode.
    pub fn get_f64(&mut self, vr: u32) -> Result<f64, FmuError> {
        let i = vr as usize;
        match self.variable(vr)?.role {
            Role::Time => Ok(self.time()),
            Role::Output(c) => {
                if matches!(self.mode, Mode::Instantiated) {
                    return Err(FmuError::new(format!(
                        "output {:?} is computed from initialization mode on",
                        self.vars.list[i].name
                    )));
                }
                if self.mode == Mode::Initialization {
                    self.build()?;
                }
                Ok(self.sim.as_ref().map_or(f64::NAN, |s| s.borrow_dependent().channels()[c]))
            }
            Role::Integer(_) => {
                Err(FmuError::new(format!("{:?} is an Int64 parameter (fmi3GetInt64)", self.vars.list[i].name)))
            }
            _ => Ok(self.values[i]),
        }
    }

    /// `fmi3SetFloat64` of one variable: inputs at any time before termination,
    /// parameters before the end of initialization; a value that is not finite refused.
    /// Allocates nothing unless it refuses.
    pub fn set_f64(&mut self, vr: u32, value: f64) -> Result<(), FmuError> {
        let i = vr as usize;
        let v = self.variable(vr)?;
        let parameter = match v.role {
            Role::Time | Role::Output(_) => {
                return Err(FmuError::new(format!("{:?} is not an input or a parameter", v.name)))
            }
            Role::Integer(_) => {
                return Err(FmuError::new(format!("{:?} is an Int64 parameter (fmi3SetInt64)", v.name)))
            }
            Role::Real(_) => true,
            _ => false,
        };
        // An input must be a number the step can use; a parameter may be infinite where
        // the config allows it (a lag's `inf` bandwidth: none), its checks made when the
        // car is built.
        if value.is_nan() || (!parameter && value.is_infinite()) {
            return Err(FmuError::new(format!(
                "{} = {value}: must be a {}number",
                v.name,
                if parameter { "" } else { "finite " }
            )));
        }
        if parameter && !matches!(self.mode, Mode::Instantiated | Mode::Initialization) {
            return Err(FmuError::new(format!(
                "{} is a fixed parameter: set it before fmi3ExitInitializationMode (or reset)",
                v.name
            )));
        }
        if !parameter && matches!(self.mode, Mode::Terminated | Mode::Failed) {
            return Err(self.refuse("setting an input"));
        }
        self.values[i] = value;
        self.dirty |= parameter;
        Ok(())
    }

    /// `fmi3GetInt64` of one variable.
    pub fn get_i64(&self, vr: u32) -> Result<i64, FmuError> {
        let v = self.variable(vr)?;
        match v.role {
            Role::Integer(_) => Ok(self.values[vr as usize] as i64),
            _ => Err(FmuError::new(format!("{:?} is not an Int64 variable", v.name))),
        }
    }

    /// `fmi3SetInt64` of one variable (an integer parameter).
    pub fn set_i64(&mut self, vr: u32, value: i64) -> Result<(), FmuError> {
        let v = self.variable(vr)?;
        let name = v.name.clone();
        if !matches!(v.role, Role::Integer(_)) {
            return Err(FmuError::new(format!("{name:?} is not an Int64 variable")));
        }
        if !matches!(self.mode, Mode::Instantiated | Mode::Initialization) {
            return Err(FmuError::new(format!(
                "{name} is a fixed parameter: set it before fmi3ExitInitializationMode (or reset)"
            )));
        }
        self.values[vr as usize] = value as f64;
        self.dirty = true;
        Ok(())
    }

    /// `fmi3DoStep`: from `t` (the time now) by `h`, a whole number of internal steps.
    /// Allocates nothing.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuError> {
        if self.mode != Mode::Step {
            return Err(self.refuse("fmi3DoStep"));
        }
        let now = self.time();
        if !t.is_finite() || (t - now).abs() > 1e-9 * now.abs().max(1.0) {
            return Err(FmuError::new(format!(
                "currentCommunicationPoint = {t} s is not the FMU's time, {now} s (restore a saved state to go back)"
            )));
        }
        // A step past the experiment's end is refused (FMI's stop time), so that one
        // call cannot run unbounded: the run to the stop time is what was guarded.
        if let Some(stop) = self.stop {
            if t + h > stop + 1e-9 * stop.abs().max(1.0) {
                return Err(FmuError::new(format!(
                    "a step from {t} s by {h} s passes stopTime = {stop} s (set at fmi3EnterInitializationMode)"
                )));
            }
        }
        let n = (h / self.dt).round();
        if !(h.is_finite() && n >= 1.0 && (n * self.dt - h).abs() <= 1e-9 * h) {
            return Err(FmuError::new(format!(
                "communicationStepSize = {h} s is not a whole number of the internal step {} s",
                self.dt
            )));
        }
        self.apply_commands();
        let dt = self.dt;
        let Instance { sim, values, heights, rates, .. } = self;
        let sim = sim.as_mut().expect("step mode has a model");
        let finite = sim.with_dependent_mut(|_, rt| {
            for j in 0..n as u64 {
                if !heights.is_empty() {
                    let (from, to) = rt.road_segment_mut();
                    let (a, b) = (j as f64 * dt, (j + 1) as f64 * dt);
                    for (k, (&hz, &hr)) in heights.iter().zip(rates.iter()).enumerate() {
                        from[k] = values[hz] + values[hr] * a;
                        to[k] = values[hz] + values[hr] * b;
                    }
                }
                rt.step();
            }
            rt.state().iter().all(|&x| jounce_solvers::sound(x))
        });
        if !finite {
            self.mode = Mode::Failed;
            return Err(FmuError::new(format!(
                "the state blew up (non-finite, or beyond {:e} in SI units) by t = {} s: the motion left what RK4 at \
                 dt = {} s can follow (an input too violent, or a parameter past the stability bound); reset the FMU",
                jounce_solvers::BLOW_UP,
                self.time(),
                self.dt
            )));
        }
        Ok(())
    }

    /// `fmi3Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        if !matches!(self.mode, Mode::Step | Mode::Initialization | Mode::Failed) {
            return Err(self.refuse("fmi3Terminate"));
        }
        self.mode = Mode::Terminated;
        Ok(())
    }

    /// `fmi3Reset`: back to just after instantiation, every variable at its start value.
    pub fn reset(&mut self) {
        self.values.copy_from_slice(&self.starts);
        self.sim = None;
        self.dirty = true;
        self.mode = Mode::Instantiated;
        self.start = 0.0;
        self.stop = None;
    }

    /// `fmi3GetFMUState` (step mode).
    pub fn save(&self) -> Result<StepState, FmuError> {
        match (&self.sim, self.mode) {
            (Some(sim), Mode::Step) => Ok(StepState {
                snapshot: sim.borrow_dependent().save(),
                values: self.values.clone(),
                commands: self.applied.clone(),
            }),
            _ => Err(self.refuse("fmi3GetFMUState")),
        }
    }

    /// `fmi3SetFMUState` (step mode, a state of this instance's model).
    pub fn restore(&mut self, state: &StepState) -> Result<(), FmuError> {
        if self.mode != Mode::Step || state.values.len() != self.values.len() {
            return Err(self.refuse("fmi3SetFMUState"));
        }
        let sim = self.sim.as_mut().expect("step mode has a model");
        sim.with_dependent_mut(|_, rt| rt.restore(&state.snapshot)).map_err(|e| FmuError::new(e.to_string()))?;
        self.values.copy_from_slice(&state.values);
        self.applied.copy_from_slice(&state.commands);
        Ok(())
    }
}
