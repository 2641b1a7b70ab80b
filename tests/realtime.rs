//! Real-time stepping (`jounce::solvers::RealTime`): the step API with road heights fed
//! from outside is, bit for bit, the batch RK4 run with the same inputs; fed with the
//! road's own heights it follows the batch run on that road to the interpolation's
//! error; bad settings are refused when it is built.

mod common;

use jounce::mbd::Model;
use jounce::solvers::{ModelSystem, OdeSystem, RealTime, Rk4, Solver};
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
}

fn batch(model: &Model, table: &[Vec<f64>]) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let mut sys = Playback { inner: ModelSystem::new(model), table };
    let mut ws = model.workspace();
    let mut buf = vec![0.0; model.channels().len()];
    let (mut rows, mut states) = (vec![], vec![]);
    let mut obs = |t: f64, x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        let k = (t / DT).round() as usize;
        if k > 0 {
            let (a, b) = ((k - 1) as f64 * DT, k as f64 * DT);
            model.drive_roads(&mut ws, a, b - a, &table[k - 1], &table[k]);
            model.outputs(&mut ws, t, x, &mut buf);
            rows.push(buf.clone());
            states.push(x.to_vec());
        }
        Ok(())
    };
    let mut x = model.static_state();
    Rk4::new(DT).solve(&mut sys, 0.0, STEPS as f64 * DT, &mut x, &mut obs).unwrap();
    (rows, states)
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
    // A model with compiled code installed: driven roads are the evaluation's, so the
    // step is still the same (the compiled code, which reads the tracks, stands aside).
    #[cfg(feature = "jit")]
    {
        let model = common::model(&reference_case(), Layout::Full);
        assert!(jounce::jit::compile(&model));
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
