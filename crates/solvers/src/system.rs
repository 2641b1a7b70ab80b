//! The bridge between a [`Model`] and the solvers, and the output rows.

use std::error::Error as StdError;

use jounce_mbd::{Model, Workspace};

use crate::{OdeSystem, Solver, SolverError, SolverStats};

/// A model and its workspace, seen as an [`OdeSystem`].
#[derive(Debug)]
pub struct ModelSystem<'m> {
    /// The model.
    pub model: &'m Model,
    /// Its workspace.
    pub ws: Workspace,
}

impl<'m> ModelSystem<'m> {
    /// A system with a fresh workspace.
    pub fn new(model: &'m Model) -> Self {
        ModelSystem { model, ws: model.workspace() }
    }
}

impl OdeSystem for ModelSystem<'_> {
    fn dim(&self) -> usize {
        self.model.nstates()
    }
    #[inline]
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.model.rhs(&mut self.ws, t, x, dx);
    }
    #[inline]
    fn rk4_step(&mut self, c: &[f64; 6], x: &mut [f64], k1_given: bool, k: &mut [f64]) -> bool {
        self.model.rk4_step(&mut self.ws, c, x, k1_given, k)
    }
    #[inline]
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) {
        self.model.jacobian(&mut self.ws, t, x, jac);
    }
    fn n_switches(&self) -> usize {
        self.model.n_switches()
    }
    fn switches(&mut self, t: f64, x: &[f64], out: &mut [f64]) {
        self.model.switches(&mut self.ws, t, x, out);
    }
    fn switch_name(&self, k: usize) -> String {
        let id = self.model.switch_owner(k);
        id.map(|id| self.model.element_name(id).to_string()).unwrap_or_default()
    }
    fn set_segment(&mut self, segment: Option<(f64, f64)>) {
        match segment {
            Some((a, b)) => self.model.set_segment(&mut self.ws, a, b),
            None => self.model.clear_segment(&mut self.ws),
        }
    }
    fn breakpoints(&self) -> &[f64] {
        self.model.breakpoint_times()
    }
    fn sample_periods(&self) -> &[f64] {
        self.model.sample_periods()
    }
    #[inline]
    fn sample(&mut self, t: f64, x: &[f64]) -> bool {
        self.model.sample(&mut self.ws, t, x)
    }
    fn held(&self) -> &[f64] {
        self.model.held(&self.ws)
    }
    fn memo(&self) -> &[f64] {
        self.model.road_memo(&self.ws)
    }
}

/// The observer of [`simulate_states`]: a row of outputs per state, evaluated with a
/// workspace of its own that follows the system's held commands.
struct Rows<'m, 'c, F> {
    model: &'m Model,
    ws: Workspace,
    buf: Vec<f64>,
    /// The channels a row holds, or all of them.
    cols: Option<&'c [usize]>,
    row: F,
    /// Every channel's index, for a row of all of them.
    all: Vec<usize>,
    /// The derivative at the last row, and its time.
    dx: Vec<f64>,
    t: f64,
}

impl<F> crate::Observer for Rows<'_, '_, F>
where
    F: FnMut(&[f64], &[f64]) -> Result<(), Box<dyn StdError + Send + Sync>>,
{
    fn observe(&mut self, t: f64, x: &[f64]) -> Result<(), Box<dyn StdError + Send + Sync>> {
        // Outputs at a grid time are evaluated pointwise: at a breakpoint the
        // accelerations are those of the piece that starts there.
        let cols = self.cols.unwrap_or(&self.all);
        self.model.outputs_and_derivative(&mut self.ws, t, x, cols, &mut self.buf, &mut self.dx);
        self.t = t;
        (self.row)(&self.buf, x)
    }
    fn held(&mut self, held: &[f64]) {
        self.model.set_held(&mut self.ws, held);
    }
    fn memo(&mut self, memo: &[f64]) {
        self.model.adopt_memo(&mut self.ws, memo);
    }
    fn derivative(&self) -> Option<(f64, &[f64])> {
        Some((self.t, &self.dx))
    }
}

/// Runs `model` from static equilibrium at t = 0 to `t_end` \[s\] and hands each output
/// row (the model's channels, `t` first) to `row`. Rows are streamed, never buffered.
pub fn simulate<S, F>(model: &Model, solver: &mut S, t_end: f64, mut row: F) -> Result<SolverStats, SolverError>
where
    S: Solver,
    F: FnMut(&[f64]) -> Result<(), Box<dyn StdError + Send + Sync>>,
{
    simulate_states(model, solver, t_end, |r, _x| row(r))
}

/// As [`simulate`], handing each output row together with the integrated state.
pub fn simulate_states<S, F>(model: &Model, solver: &mut S, t_end: f64, row: F) -> Result<SolverStats, SolverError>
where
    S: Solver,
    F: FnMut(&[f64], &[f64]) -> Result<(), Box<dyn StdError + Send + Sync>>,
{
    run_rows(model, solver, t_end, None, row)
}

/// As [`simulate_states`], each row holding only the channels `cols` (indices into
/// [`Model::channels`], in their order; [`Model::outputs_of`]): for a consumer that
/// reads a few channels of every row. Panics if a column is not a channel.
pub fn simulate_states_of<S, F>(
    model: &Model,
    solver: &mut S,
    t_end: f64,
    cols: &[usize],
    row: F,
) -> Result<SolverStats, SolverError>
where
    S: Solver,
    F: FnMut(&[f64], &[f64]) -> Result<(), Box<dyn StdError + Send + Sync>>,
{
    assert!(cols.iter().all(|&c| c < model.channels().len()), "a column that is not a channel");
    run_rows(model, solver, t_end, Some(cols), row)
}

fn run_rows<S, F>(
    model: &Model,
    solver: &mut S,
    t_end: f64,
    cols: Option<&[usize]>,
    row: F,
) -> Result<SolverStats, SolverError>
where
    S: Solver,
    F: FnMut(&[f64], &[f64]) -> Result<(), Box<dyn StdError + Send + Sync>>,
{
    let mut x = model.static_state();
    let mut sys = ModelSystem::new(model);
    let width = cols.map_or(model.channels().len(), <[usize]>::len);
    let all = (0..model.channels().len()).collect();
    let dx = vec![0.0; model.nstates()];
    let mut obs = Rows { model, ws: model.workspace(), buf: vec![0.0; width], cols, row, all, dx, t: f64::NAN };
    solver.solve(&mut sys, 0.0, t_end, &mut x, &mut obs)
}

/// A whole run held in memory (for tests and small studies; the CLI streams instead).
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    /// Channel names, `t` first.
    pub names: Vec<String>,
    /// One row per output time.
    pub rows: Vec<Vec<f64>>,
    /// The integrated state `[q, q̇]` (absolute coordinates) at each output time.
    pub states: Vec<Vec<f64>>,
    /// State events located during the run (adaptive solvers with events on).
    pub events: Vec<crate::Event>,
    /// Cost of the run.
    pub stats: SolverStats,
}

impl Trace {
    /// Runs `model` and keeps every row.
    pub fn record<S: Solver>(model: &Model, solver: &mut S, t_end: f64) -> Result<Trace, SolverError> {
        Self::record_with(model, solver, t_end, |_| {})
    }

    /// As [`Trace::record`], calling `progress` with the time \[s\] of every output row
    /// (a progress bar's hook).
    pub fn record_with<S: Solver>(
        model: &Model,
        solver: &mut S,
        t_end: f64,
        mut progress: impl FnMut(f64),
    ) -> Result<Trace, SolverError> {
        let (mut rows, mut states) = (vec![], vec![]);
        let stats = simulate_states(model, solver, t_end, |r, x| {
            progress(r[0]);
            rows.push(r.to_vec());
            states.push(x.to_vec());
            Ok(())
        })?;
        Ok(Trace {
            names: model.channels().iter().map(|c| c.name.clone()).collect(),
            rows,
            states,
            events: solver.events().to_vec(),
            stats,
        })
    }

    /// A channel's values over time; panics on an unknown name (a test helper).
    pub fn column(&self, name: &str) -> Vec<f64> {
        let i = self.names.iter().position(|n| n == name).unwrap_or_else(|| panic!("no channel `{name}`"));
        self.rows.iter().map(|r| r[i]).collect()
    }
}
