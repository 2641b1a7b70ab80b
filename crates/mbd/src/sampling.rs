//! Sample and hold: the controllers read their inputs from the channels at their
//! sample times and set the commands the evaluation then holds (`crate::control`).
//! The solvers call [`Model::sample`] wherever they stop (each sample time is a
//! breakpoint); it does nothing where no controller is due.

use crate::error::ParamError;
use crate::ids::CommandId;
use crate::model::Model;
use crate::workspace::Workspace;

/// What a run carries from one step to the next besides the continuous state `[q, q̇]`:
/// every command's hold (`[start, target, t0]`), the controllers' memory and each
/// controller's next sample (`k` of `k·period`). Saved and restored with the state, it
/// puts a run back exactly where it was (an FMU's `GetFMUstate`/`SetFMUstate`, a rollback
/// of a co-simulation step).
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteState {
    /// Per command: `[start, target, t0]` \[command unit, command unit, s\].
    pub held: Vec<[f64; 3]>,
    /// The controllers' memory, in their order.
    pub memory: Vec<f64>,
    /// Per controller: `k` of its next sample time `k·period`.
    pub next_sample: Vec<u64>,
}

/// A sample time `k·period` counts as reached within this fraction of the period
/// (the solvers land on it up to round-off of `k·period` against their own grid).
const DUE: f64 = 1e-9;

impl Model {
    /// At time `t` \[s\] and state `x`, runs every controller whose next sample is due
    /// (its sample time `k·period ≤ t` up to round-off): its inputs from the channels
    /// at `(t, x)`, evaluated pointwise, its `update`, and its commands, clamped to their
    /// bounds, held from `t` on (each starting from its actual value at `t`, so the lag
    /// is continuous). Returns whether any controller ran. Allocation-free; a model
    /// without controllers returns at once.
    #[inline]
    pub fn sample(&self, ws: &mut Workspace, t: f64, x: &[f64]) -> bool {
        if self.controllers.is_empty() {
            return false;
        }
        self.sample_due(ws, t, x)
    }

    fn sample_due(&self, ws: &mut Workspace, t: f64, x: &[f64]) -> bool {
        let due = |ws: &Workspace, j: usize| {
            let p = self.controllers[j].period;
            t >= ws.next_sample[j] as f64 * p - DUE * p
        };
        if !(0..self.controllers.len()).any(|j| due(ws, j)) {
            return false;
        }
        // The channels at (t, x) as an output row sees them: pointwise, not on the
        // solver's interval (which may have ended here on a road breakpoint).
        let segment = (ws.branch_mid, ws.in_segment);
        ws.in_segment = false;
        let mut row = std::mem::take(&mut ws.row);
        self.outputs(ws, t, x, &mut row);
        (ws.branch_mid, ws.in_segment) = segment;
        let (mut sensed, mut commanded) = (std::mem::take(&mut ws.sensed), std::mem::take(&mut ws.commanded));
        for (j, c) in self.controllers.iter().enumerate() {
            if !due(ws, j) {
                continue;
            }
            for (s, input) in sensed.iter_mut().zip(&c.inputs) {
                *s = input.iter().fold(-0.0, |acc, &(ch, coeff)| acc + coeff * row[ch]);
            }
            let cmds = &mut commanded[..c.commands.len()];
            for (u, &k) in cmds.iter_mut().zip(&c.commands) {
                *u = ws.held[k][1];
            }
            c.law.update(t, &sensed[..c.inputs.len()], &mut ws.memory[c.memory.0..c.memory.1], cmds);
            for (&u, &k) in cmds.iter().zip(&c.commands) {
                self.hold(ws, k, t, u);
            }
            // The next sample after t (t may lie a round-off before k·period).
            ws.next_sample[j] = ((t / c.period) + DUE).floor() as u64 + 1;
        }
        ws.row = row;
        ws.sensed = sensed;
        ws.commanded = commanded;
        true
    }

    /// Holds command `k` at `value` (clamped to its bounds) from `t` on, starting from
    /// its actual value at `t`.
    fn hold(&self, ws: &mut Workspace, k: usize, t: f64, value: f64) {
        let c = &self.commands[k].command;
        let [start, target, t0] = ws.held[k];
        let now = c.actual(start, target, t0, t);
        ws.held[k] = [now, value.clamp(c.min, c.max), t];
    }

    /// Sets a command from outside (an actuator driven by your own loop, a valve without
    /// a controller): held at `value` (clamped to its bounds) from `t` \[s\] on, through its
    /// lag. A command that a controller also sets is overwritten at its next sample.
    pub fn set_command(&self, ws: &mut Workspace, command: CommandId, t: f64, value: f64) {
        self.hold(ws, command.0, t, value);
    }

    /// The held commands, `[start, target, t0]` per command, flat: the discrete state
    /// an observer's workspace needs to evaluate outputs as the solver's does.
    pub fn held<'w>(&self, ws: &'w Workspace) -> &'w [f64] {
        ws.held.as_flattened()
    }

    /// Copies held commands (as [`Model::held`] gives them) into `ws`. Panics if `held`
    /// is not three values per command.
    pub fn set_held(&self, ws: &mut Workspace, held: &[f64]) {
        ws.held.as_flattened_mut().copy_from_slice(held);
    }

    /// The controllers' memory in `ws`, in their order.
    pub fn memory<'w>(&self, ws: &'w Workspace) -> &'w [f64] {
        &ws.memory
    }

    /// Per controller, `k` of its next sample time `k·period` in `ws`.
    pub fn next_samples<'w>(&self, ws: &'w Workspace) -> &'w [u64] {
        &ws.next_sample
    }

    /// The whole discrete state of `ws` (allocates: a snapshot, not a step).
    pub fn discrete_state(&self, ws: &Workspace) -> DiscreteState {
        DiscreteState { held: ws.held.clone(), memory: ws.memory.clone(), next_sample: ws.next_sample.clone() }
    }

    /// Puts a discrete state (as [`Model::discrete_state`] gave it, for this model) into
    /// `ws`; refused, `ws` untouched, if its sizes are another model's.
    pub fn set_discrete_state(&self, ws: &mut Workspace, state: &DiscreteState) -> Result<(), ParamError> {
        let sizes = [
            ("held", state.held.len(), ws.held.len()),
            ("memory", state.memory.len(), ws.memory.len()),
            ("next_sample", state.next_sample.len(), ws.next_sample.len()),
        ];
        if let Some((key, got, want)) = sizes.into_iter().find(|(_, got, want)| got != want) {
            return Err(ParamError::new(key, got, format!("this model's discrete state has {want}: another model's")));
        }
        ws.held.copy_from_slice(&state.held);
        ws.memory.copy_from_slice(&state.memory);
        ws.next_sample.copy_from_slice(&state.next_sample);
        Ok(())
    }
}
