//! Real-time stepping: a model built once, then `step()` at a fixed `dt` with the road
//! heights under each contact (and any actuator commands) given from outside, a sample
//! per step — the core of a road-response simulator driving a haptic device. Each step
//! is one RK4 step (four evaluations), the model's controllers where one is due (their
//! periods are whole numbers of steps, checked), and one output evaluation: a bounded
//! amount of work, no allocation, no error path (every setting is checked in
//! [`RealTime::new`]).

use jounce_mbd::{CommandId, DiscreteState, Model, Workspace};

use crate::{ModelSystem, OdeSystem, Rk4Stepper, SolverError};

/// Everything a [`RealTime`] carries from one step to the next, saved by
/// [`RealTime::save`] and put back by [`RealTime::restore`]: the step count, the state,
/// the road heights (the last step's end and the next step's input), the discrete state
/// (held commands, the controllers' memory and next samples) and the outputs after the
/// last step. Restored, the stepper continues bit for bit as it did from the save.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Steps taken (the time is `steps·dt`).
    pub steps: u64,
    /// The state `[q, q̇]`.
    pub x: Vec<f64>,
    /// Road heights \[m\] per contact at the last step's end.
    pub from: Vec<f64>,
    /// Road heights \[m\] per contact set for the next step's end.
    pub to: Vec<f64>,
    /// Held commands, the controllers' memory and next samples.
    pub discrete: DiscreteState,
    /// Every channel after the last step.
    pub all: Vec<f64>,
}

/// A model stepped in real time.
pub struct RealTime<'m> {
    sys: ModelSystem<'m>,
    stepper: Rk4Stepper,
    x: Vec<f64>,
    dt: f64,
    steps: u64,
    /// Road heights per contact at the start of the next step, and at its end (the input).
    from: Vec<f64>,
    to: Vec<f64>,
    out_ws: Workspace,
    all: Vec<f64>,
    picks: Vec<usize>,
    picked: Vec<f64>,
    /// On its own tracks ([`RealTime::on_tracks`]): the model's road breakpoints, and the
    /// first not yet passed.
    tracks: Option<(Vec<f64>, usize)>,
}

impl<'m> RealTime<'m> {
    /// `model` at its static state at t = 0, stepped every `dt` \[s\], reporting the
    /// channels `outputs` (by name, `jounce channels`) after each step. The road
    /// heights start at the tracks' heights at t = 0.
    pub fn new(model: &'m Model, dt: f64, outputs: &[&str]) -> Result<Self, SolverError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SolverError::Settings(jounce_mbd::ParamError::new(
                "dt",
                dt.to_string(),
                "must be a positive number of seconds",
            )));
        }
        let picks = outputs
            .iter()
            .map(|name| {
                model.channel_index(name).ok_or_else(|| {
                    SolverError::Settings(jounce_mbd::ParamError::new(
                        "outputs",
                        name.to_string(),
                        "not a channel of this model (`jounce channels` lists them)",
                    ))
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        for &p in model.sample_periods() {
            let steps = p / dt;
            if (steps - steps.round()).abs() > 1e-9 * steps.max(1.0) || steps.round() < 1.0 {
                return Err(SolverError::Settings(jounce_mbd::ParamError::new(
                    "dt",
                    dt.to_string(),
                    format!(
                        "a controller samples every {p} s, which must be a whole number of steps (a real-time \
                         step is not split)"
                    ),
                )));
            }
        }
        let from: Vec<f64> = model.contacts().iter().map(|c| model.tracks()[c.track].eval(c.x0, c.x0).0).collect();
        let x = model.static_state();
        let mut rt = RealTime {
            sys: ModelSystem::new(model),
            stepper: Rk4Stepper::new(x.len()),
            x,
            dt,
            steps: 0,
            to: from.clone(),
            from,
            out_ws: model.workspace(),
            all: vec![0.0; model.channels().len()],
            picked: vec![0.0; picks.len()],
            picks,
            tracks: None,
        };
        rt.sample(0.0);
        rt.output(0.0, 0.0);
        Ok(rt)
    }

    /// The same stepper on the model's own tracks (its config's road, carried inside)
    /// instead of heights fed in: each step is the batch RK4 run's step on the same grid,
    /// split at the road's breakpoints as that run splits it, so the outputs are `Rk4`'s
    /// rows bit for bit. [`RealTime::road_heights_mut`] is then not read.
    pub fn on_tracks(model: &'m Model, dt: f64, outputs: &[&str]) -> Result<Self, SolverError> {
        let mut rt = RealTime::new(model, dt, outputs)?;
        let mut bps: Vec<f64> = model.breakpoint_times().iter().copied().filter(|&b| b > 0.0).collect();
        bps.sort_unstable_by(f64::total_cmp);
        rt.tracks = Some((bps, 0));
        Ok(rt)
    }

    /// The road heights \[m\] under each contact (`Model::contacts` order) at the end of
    /// the next step: set them, then [`RealTime::step`].
    pub fn road_heights_mut(&mut self) -> &mut [f64] {
        &mut self.to
    }

    /// The road heights \[m\] under each contact at the start and at the end of the next
    /// step, both set from outside: an importer that gives a height and a rate at each
    /// communication point (an FMU's inputs) sets a line per step, which need not start
    /// where the last step's ended. ([`RealTime::road_heights_mut`] sets the end alone,
    /// the start being the last step's end.)
    pub fn road_segment_mut(&mut self) -> (&mut [f64], &mut [f64]) {
        (&mut self.from, &mut self.to)
    }

    /// One step of `dt`: the roads go linearly from the last heights to the ones set,
    /// RK4 advances the state, and the outputs are evaluated at the step's end.
    pub fn step(&mut self) -> &[f64] {
        let model = self.sys.model;
        // Step k spans [k·dt, (k+1)·dt], the times a batch run's grid uses, computed the
        // same way (no accumulated sum), so a batch run with the same inputs is the same
        // arithmetic.
        let a = self.steps as f64 * self.dt;
        let b = (self.steps + 1) as f64 * self.dt;
        if let Some((bps, next)) = self.tracks.as_mut() {
            // The batch grid's stepping (crate::rk4): a breakpoint inside the step splits
            // it, one within round-off of a grid point is that point.
            let tol = crate::rk4::BREAKPOINT_TOL * self.dt;
            let mut s = a;
            while *next < bps.len() && bps[*next] < b - tol {
                let tb = bps[*next];
                *next += 1;
                if tb <= s + tol {
                    continue;
                }
                self.sys.set_segment(Some((s, tb)));
                self.stepper.step(&mut self.sys, s, tb - s, &mut self.x);
                s = tb;
                if model.sample(&mut self.sys.ws, tb, &self.x) {
                    model.set_held(&mut self.out_ws, model.held(&self.sys.ws));
                }
            }
            self.sys.set_segment(Some((s, b)));
            self.stepper.step(&mut self.sys, s, b - s, &mut self.x);
            self.sys.set_segment(None);
        } else {
            model.drive_roads(&mut self.sys.ws, a, b - a, &self.from, &self.to);
            self.stepper.step(&mut self.sys, a, b - a, &mut self.x);
        }
        self.sample(b);
        self.output(a, b);
        self.steps += 1;
        self.from.copy_from_slice(&self.to);
        &self.picked
    }

    /// The controllers due at `t`, and the outputs' workspace told of new commands.
    fn sample(&mut self, t: f64) {
        let model = self.sys.model;
        if model.sample(&mut self.sys.ws, t, &self.x) {
            model.set_held(&mut self.out_ws, model.held(&self.sys.ws));
        }
    }

    /// Sets a command from outside (an actuator of your own loop; [`Model::set_command`])
    /// from the start of the next step: held at `value`, clamped to its bounds, through
    /// its lag.
    pub fn set_command(&mut self, command: CommandId, value: f64) {
        let model = self.sys.model;
        let t = self.time();
        model.set_command(&mut self.sys.ws, command, t, value);
        model.set_held(&mut self.out_ws, model.held(&self.sys.ws));
    }

    fn output(&mut self, a: f64, b: f64) {
        let model = self.sys.model;
        if b > a && self.tracks.is_none() {
            model.drive_roads(&mut self.out_ws, a, b - a, &self.from, &self.to);
        }
        model.outputs(&mut self.out_ws, b, &self.x, &mut self.all);
        for (p, &i) in self.picked.iter_mut().zip(&self.picks) {
            *p = self.all[i];
        }
    }

    /// The chosen outputs after the last step.
    pub fn outputs(&self) -> &[f64] {
        &self.picked
    }

    /// Every channel after the last step (`Model::channels` order).
    pub fn channels(&self) -> &[f64] {
        &self.all
    }

    /// The time \[s\] after the last step.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// The state `[q, q̇]` after the last step.
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// The whole stepper's state now (allocates: not for the step loop).
    pub fn save(&self) -> Snapshot {
        Snapshot {
            steps: self.steps,
            x: self.x.clone(),
            from: self.from.clone(),
            to: self.to.clone(),
            discrete: self.sys.model.discrete_state(&self.sys.ws),
            all: self.all.clone(),
        }
    }

    /// Puts the stepper back where [`RealTime::save`] was called; refused (the stepper
    /// untouched) for a snapshot of another model.
    pub fn restore(&mut self, snapshot: &Snapshot) -> Result<(), SolverError> {
        let model = self.sys.model;
        let sizes = [
            ("x", snapshot.x.len(), self.x.len()),
            ("road heights", snapshot.from.len(), self.from.len()),
            ("channels", snapshot.all.len(), self.all.len()),
        ];
        if let Some((key, got, want)) = sizes.into_iter().find(|(_, got, want)| got != want) {
            return Err(SolverError::Settings(jounce_mbd::ParamError::new(
                key,
                got,
                format!("this stepper has {want}: a snapshot of another model"),
            )));
        }
        model.set_discrete_state(&mut self.sys.ws, &snapshot.discrete).map_err(SolverError::Settings)?;
        model.set_held(&mut self.out_ws, model.held(&self.sys.ws));
        self.steps = snapshot.steps;
        self.x.copy_from_slice(&snapshot.x);
        self.from.copy_from_slice(&snapshot.from);
        self.to.copy_from_slice(&snapshot.to);
        self.all.copy_from_slice(&snapshot.all);
        let t = self.time();
        let tol = crate::rk4::BREAKPOINT_TOL * self.dt;
        if let Some((bps, next)) = self.tracks.as_mut() {
            *next = bps.partition_point(|&b| b < t - tol);
        }
        for (p, &i) in self.picked.iter_mut().zip(&self.picks) {
            *p = self.all[i];
        }
        Ok(())
    }
}
