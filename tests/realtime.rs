//! Real-time stepping (`jounce::solvers::RealTime`): the step API with road heights fed
//! from outside is, bit for bit, the batch RK4 run with the same inputs; fed with the
//! road's own heights it follows the batch run on that road to the interpolation's
//! error; bad settings are refused when it is built.

use crate::common;

use jounce::mbd::Model;
use jounce::solvers::{ModelSystem, Observer, OdeSystem, RealTime, Rk4, Solver};
use jounce::vehicles::{reference_case, Layout};

const DT: f64 = 1e-3;
const STEPS: usize = 2000;

/// The heights under each contact at the end of every step: the model's own tracks
/// (a haptic loop would read them from its road model), sample 0 at t = 0.
fn heights(model: &Model) -> Vec<Vec<f64>> {
    (0..=STEPS)
        .map(|k| {
            let t = k as f64 * DT;
            model
                .contacts()
                .iter()
                .map(|c| model.tracks()[c.track].eval(c.x0 + model.speed() * t, c.x0 + model.speed() * t).0)
                .collect()
        })
        .collect()
}

/// The batch run with recorded inputs: RK4 over its uniform grid, the roads of step k
/// driven from sample k to sample k + 1 (the grid calls `set_segment` for every step).
struct Playback<'m> {
    inner: ModelSystem<'m>,
    table: &'m [Vec<f64>],
}

impl OdeSystem for Playback<'_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.inner.rhs(t, x, dx)
    }
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) {
        self.inner.jacobian(t, x, jac)
    }
    fn set_segment(&mut self, segment: Option<(f64, f64)>) {
        if let Some((a, b)) = segment {
            let k = (a / DT).round() as usize;
            self.inner.model.drive_roads(&mut self.inner.ws, a, b - a, &self.table[k], &self.table[k + 1]);
        }
    }
    // The controllers (a wrapper forwards the discrete part, or it is lost).
    fn sample_periods(&self) -> &[f64] {
        self.inner.sample_periods()
    }
    fn sample(&mut self, t: f64, x: &[f64]) -> bool {
        self.inner.sample(t, x)
    }
    fn held(&self) -> &[f64] {
        self.inner.held()
    }
}

/// The batch run's rows, its outputs' workspace told of every new command.
struct Rows<'m> {
    model: &'m Model,
    table: &'m [Vec<f64>],
    ws: jounce::mbd::Workspace,
    buf: Vec<f64>,
    rows: Vec<Vec<f64>>,
    states: Vec<Vec<f64>>,
}

impl Observer for Rows<'_> {
    fn observe(&mut self, t: f64, x: &[f64]) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let k = (t / DT).round() as usize;
        if k > 0 {
            let (a, b) = ((k - 1) as f64 * DT, k as f64 * DT);
            self.model.drive_roads(&mut self.ws, a, b - a, &self.table[k - 1], &self.table[k]);
            self.model.outputs(&mut self.ws, t, x, &mut self.buf);
            self.rows.push(self.buf.clone());
            self.states.push(x.to_vec());
        }
        Ok(())
    }
    fn held(&mut self, held: &[f64]) {
        self.model.set_held(&mut self.ws, held);
    }
}

fn batch(model: &Model, table: &[Vec<f64>]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let mut sys = Playback { inner: ModelSystem::new(model), table };
    let mut obs = Rows {
        model,
        table,
        ws: model.workspace(),
        buf: vec![0.0; model.channels().len()],
        rows: vec![],
        states: vec![],
    };
    let mut x = model.static_state();
    Rk4::new(DT).solve(&mut sys, 0.0, STEPS as f64 * DT, &mut x, &mut obs).unwrap();
    (obs.rows, obs.states)
}

fn stepped(model: &Model, table: &[Vec<f64>]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let mut rt = RealTime::new(model, DT, &["body.z"]).unwrap();
    assert_eq!(rt.channels()[0], 0.0);
    let (mut rows, mut states) = (vec![], vec![]);
    for h in &table[1..] {
        rt.road_heights_mut().copy_from_slice(h);
        rt.step();
        rows.push(rt.channels().to_vec());
        states.push(rt.state().to_vec());
    }
    (rows, states)
}

fn bits(rows: &[Vec<f64>]) -> Vec<Vec<u64>> {
    rows.iter().map(|r| r.iter().map(|v| v.to_bits()).collect()).collect()
}

#[test]
fn stepping_is_the_batch_run_with_the_same_inputs_bit_for_bit() {
    for layout in [Layout::Bicycle, Layout::Full] {
        let model = common::model(&reference_case(), layout);
        let table = heights(&model);
        let (rows, states) = stepped(&model, &table);
        let (brows, bstates) = batch(&model, &table);
        assert_eq!(rows.len(), STEPS);
        assert!(bits(&rows) == bits(&brows), "{layout:?}: outputs differ");
        assert!(bits(&states) == bits(&bstates), "{layout:?}: states differ");
        // Negative control: one input 1 mm off changes the trace from there on.
        let mut other = table.clone();
        other[1000][0] += 1e-3;
        let (orows, _) = batch(&model, &other);
        assert!(bits(&orows[..999]) == bits(&rows[..999]) && bits(&orows) != bits(&rows), "{layout:?}");
    }
    // The full car with skyhook at all four corners, its controllers sampling every step
    // (1 kHz) and every other step (500 Hz): the commands and every channel the same bits.
    for hz in [1000.0, 500.0] {
        let model = common::model(&common::skyhook_car(hz), Layout::Full);
        let table = heights(&model);
        let (rows, states) = stepped(&model, &table);
        let (brows, bstates) = batch(&model, &table);
        assert!(bits(&rows) == bits(&brows), "skyhook at {hz} Hz: outputs differ");
        assert!(bits(&states) == bits(&bstates), "skyhook at {hz} Hz: states differ");
        // The commands moved: the controllers ran in both.
        let c = model.channel_index("damper.front_left.command").unwrap();
        let distinct = rows.iter().map(|r| r[c].to_bits()).collect::<std::collections::BTreeSet<_>>().len();
        assert!(distinct > 100, "{distinct} distinct commands");
    }
    // A model with compiled code installed: driven roads are the evaluation's, so the
    // step is still the same (the compiled code, which reads the tracks, stands aside).
    {
        let model = common::model(&reference_case(), Layout::Full);
        assert!(jounce_jit::compile(&model));
        let table = heights(&model);
        assert!(bits(&stepped(&model, &table).0) == bits(&batch(&model, &table).0));
        let plain = common::model(&reference_case(), Layout::Full);
        assert!(bits(&stepped(&model, &table).0) == bits(&stepped(&plain, &table).0));
    }
}

#[test]
fn fed_the_roads_own_heights_it_follows_the_run_on_that_road() {
    // The inputs are the 3 Hz sine sampled every ms and held linear between samples:
    // the road height is off by at most A·(ω·dt)²/8 = 0.03·0.0188²/8 = 1.3e-6 m, its
    // rate by up to ω·dt/2 ≈ 1 % (the tire damping's share of the force is small). The
    // body follows to ~1e-4 of its peak (measured 7.5e-5, bicycle); 1e-3 of it is asserted.
    let model = common::model(&reference_case(), Layout::Bicycle);
    let table = heights(&model);
    let (rows, _) = stepped(&model, &table);
    let reference = jounce::solvers::Trace::record(&model, &mut Rk4::new(DT), STEPS as f64 * DT).unwrap();
    let z = model.channel_index("body.z").unwrap();
    let peak = reference.rows.iter().fold(0.0f64, |m, r| m.max(r[z].abs()));
    let diff = rows.iter().zip(&reference.rows[1..]).fold(0.0f64, |m, (a, b)| m.max((a[z] - b[z]).abs()));
    eprintln!("real-time against the profile run: body.z differs by {:.2e} of its peak", diff / peak);
    assert!(diff < 1e-3 * peak, "{diff} of {peak}");
    // Negative control: the roads held at their start (no input) do not follow.
    let mut rt = RealTime::new(&model, DT, &["body.z"]).unwrap();
    let held = (0..STEPS).map(|_| rt.step()[0]).fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(held < 1e-9 && peak > 1e-3, "{held}");
}

#[test]
fn bad_settings_are_refused_when_built() {
    let model = common::model(&reference_case(), Layout::Bicycle);
    let e = RealTime::new(&model, 0.0, &[]).err().unwrap().to_string();
    assert!(e.contains("dt"), "{e}");
    let e = RealTime::new(&model, 1e-3, &["body.zz"]).err().unwrap().to_string();
    assert!(e.contains("body.zz") && e.contains("not a channel"), "{e}");
}

#[test]
fn a_controller_must_sample_on_whole_steps() {
    // 300 Hz is 3.33 steps of 1 ms: a real-time step is never split, so it is refused;
    // 500 Hz (two steps) is fine.
    let model = common::model(&common::skyhook_car(300.0), Layout::Bicycle);
    let e = RealTime::new(&model, 1e-3, &[]).err().unwrap().to_string();
    assert!(e.contains("whole number of steps"), "{e}");
    assert!(RealTime::new(&common::model(&common::skyhook_car(500.0), Layout::Bicycle), 1e-3, &[]).is_ok());
}

#[test]
fn an_external_actuator_is_an_input() {
    use jounce::vehicles::spec::ActuatorSpec;
    let mut spec = reference_case();
    spec.front.actuator = Some(ActuatorSpec::External { f_max: 500.0, bandwidth_hz: f64::INFINITY });
    let model = common::model(&spec, Layout::Bicycle);
    let cmd = model.command_by_name("actuator.front").unwrap();
    let mut rt = RealTime::new(&model, DT, &["actuator.front.force", "actuator.front.command"]).unwrap();
    rt.step();
    assert_eq!(rt.outputs(), [0.0, 0.0]);
    // 800 N asked, 500 N the bound; the bicycle's actuator stands for the axle's two.
    rt.set_command(cmd, 800.0);
    rt.step();
    assert_eq!(rt.outputs(), [1000.0, 500.0]);
    rt.set_command(cmd, -200.0);
    rt.step();
    assert_eq!(rt.outputs(), [-400.0, -200.0]);
}

/// A skyhook valve that estimates the body's velocity from an accelerometer: memory (the
/// estimate, a leaky integrator) that a rollback must carry.
#[derive(Debug)]
struct Estimating {
    period: f64,
}

impl jounce::mbd::Controller for Estimating {
    fn memory(&self) -> usize {
        1
    }
    fn update(&self, _t: f64, inputs: &[f64], memory: &mut [f64], commands: &mut [f64]) {
        memory[0] = 0.98 * memory[0] + self.period * inputs[0];
        let (v_body, v_rel) = (memory[0], inputs[1]);
        commands[0] = if v_body * v_rel > 0.0 { 2500.0 * v_body / v_rel } else { 300.0 };
    }
}

/// The reference bicycle without its dampers, an estimating skyhook valve at each axle
/// sampled every 2 ms.
fn estimating_car() -> Model {
    use jounce::mbd::{Actuation, Command, DamperShape, ElementOptions, Measure};
    let mut spec = reference_case();
    spec.front.damper = jounce::vehicles::spec::DamperSpec::Linear { c: 0.0 };
    spec.rear.damper = jounce::vehicles::spec::DamperSpec::Linear { c: 0.0 };
    let mut a = jounce::vehicles::assemble(&spec, Layout::Bicycle).unwrap();
    for c in a.corners.clone() {
        let name = format!("valve.{}", c.name);
        let command = Command::new(Actuation::Valve(DamperShape::Linear), 300.0, 3500.0, 300.0, 40.0).unwrap();
        let options = ElementOptions { scale: 2.0, ..ElementOptions::default() };
        let (_, cmd) =
            a.builder.commanded(&name, Measure::between(c.body_point, c.wheel_point), command, options).unwrap();
        let inputs = vec![vec![("body.z_ddot".to_string(), 1.0)], vec![(format!("{name}.rate"), 1.0)]];
        a.builder.controller(&name, Box::new(Estimating { period: 2e-3 }), 2e-3, inputs, &[cmd]).unwrap();
    }
    a.build().unwrap().model
}

/// Saved after 300 steps and restored after 500, the stepper repeats steps 301–500 bit
/// for bit: the continuous state, the road heights, the held commands, the controllers'
/// memory and their next samples all come back. Negative controls: the memory, or the
/// next samples, left as they were at step 500 give other outputs.
#[test]
fn a_restored_snapshot_repeats_the_run_bit_for_bit() {
    let model = estimating_car();
    let table = heights(&model);
    let outputs = ["body.z", "valve.front.command", "valve.rear.actual", "tire.front.force"];
    let mut rt = RealTime::new(&model, DT, &outputs).unwrap();
    let run = |rt: &mut RealTime, from: usize, to: usize| -> Vec<Vec<u64>> {
        (from..to)
            .map(|k| {
                rt.road_heights_mut().copy_from_slice(&table[k + 1]);
                rt.step().iter().map(|v| v.to_bits()).collect()
            })
            .collect()
    };
    run(&mut rt, 0, 300);
    let saved = rt.save();
    assert_eq!(saved.discrete.memory.len(), 2, "one estimate per valve");
    assert!(saved.discrete.memory.iter().all(|m| *m != 0.0), "the estimates have moved");
    let first = run(&mut rt, 300, 500);
    let at_500 = rt.save();
    rt.restore(&saved).unwrap();
    assert_eq!(rt.time(), 300.0 * DT);
    assert_eq!(rt.save(), saved);
    assert_eq!(run(&mut rt, 300, 500), first, "steps 301–500 again");

    // The memory left at step 500's: another run.
    let mut wrong = saved.clone();
    wrong.discrete.memory = at_500.discrete.memory.clone();
    rt.restore(&wrong).unwrap();
    assert_ne!(run(&mut rt, 300, 500), first, "the controllers' memory is part of the state");
    // The next samples left at step 500's: the controllers wait 200 steps, another run.
    let mut wrong = saved.clone();
    wrong.discrete.next_sample = at_500.discrete.next_sample.clone();
    rt.restore(&wrong).unwrap();
    assert_ne!(run(&mut rt, 300, 500), first, "the next samples are part of the state");
    // A snapshot of another model is refused, the stepper untouched.
    let other = common::model(&reference_case(), Layout::Quarter(jounce::vehicles::Axle::Front));
    let foreign = RealTime::new(&other, DT, &[]).unwrap().save();
    let before = rt.save();
    let e = rt.restore(&foreign).unwrap_err().to_string();
    assert!(e.contains("another model"), "{e}");
    assert_eq!(rt.save(), before);
}

/// On its own tracks (the config's road carried inside), the stepper's outputs are the
/// batch RK4 run's rows bit for bit: the same grid, split at the same road breakpoints
/// (the rear wheel meets the sine's start at t = wheelbase/speed, inside a step), the
/// controllers sampled where that run samples them — for the reference bicycle and for
/// the full car with skyhook valves. Negative control: without the split (the batch run
/// with breakpoint stepping off) the rows differ.
#[test]
fn on_its_own_tracks_it_is_the_batch_run_bit_for_bit() {
    let bicycle = ["body.z", "body.pitch", "wheel.rear.z", "tire.rear.force", "damper.front.force"];
    let full = ["body.z", "body.pitch", "wheel.rear_left.z", "tire.rear_right.force", "damper.front_left.force"];
    for (label, model, names) in [
        ("bicycle", common::model(&reference_case(), Layout::Bicycle), bicycle),
        ("full car, skyhook", common::model(&common::skyhook_car(500.0), Layout::Full), full),
    ] {
        let t_end = STEPS as f64 * DT;
        let trace = jounce::solvers::Trace::record(&model, &mut Rk4::new(DT), t_end).unwrap();
        let columns: Vec<Vec<f64>> = names.iter().map(|n| trace.column(n)).collect();
        let mut rt = RealTime::on_tracks(&model, DT, &names).unwrap();
        let rows: Vec<Vec<f64>> =
            (0..=STEPS).map(|k| if k == 0 { rt.outputs().to_vec() } else { rt.step().to_vec() }).collect();
        for (j, column) in columns.iter().enumerate() {
            assert_eq!(column.len(), rows.len(), "{label}");
            for (k, (row, v)) in rows.iter().zip(column).enumerate() {
                assert_eq!(row[j].to_bits(), v.to_bits(), "{label}: {} at step {k}", names[j]);
            }
        }
        // Saved before the rear wheel's breakpoint (t = 0.155 s) and restored after it, it
        // splits that step again: the same rows.
        let mut rt = RealTime::on_tracks(&model, DT, &names).unwrap();
        (0..100).for_each(|_| {
            rt.step();
        });
        let saved = rt.save();
        let first: Vec<Vec<u64>> = (0..200).map(|_| rt.step().iter().map(|v| v.to_bits()).collect()).collect();
        rt.restore(&saved).unwrap();
        let again: Vec<Vec<u64>> = (0..200).map(|_| rt.step().iter().map(|v| v.to_bits()).collect()).collect();
        assert_eq!(first, again, "{label}: restored across the breakpoint");
        let unsplit = Rk4 { step_onto_breakpoints: false, ..Rk4::new(DT) };
        let plain = jounce::solvers::Trace::record(&model, &mut { unsplit }, t_end).unwrap();
        assert_ne!(plain.column(names[2]), columns[2], "{label}: the split matters");
    }
}
