//! Real-time step times, as a distribution: `RealTime::step` on the full car (passive,
//! and with continuous skyhook valves at its four corners sampled every step), and the
//! bicycle, at 1 ms, each step timed on its own, p50/p99/p99.9/max printed, against a
//! baseline measured in the same run: the batch RK4 step of the same model on its
//! track (interpreted, as the real-time step is). Criterion reports means; a deadline
//! is about the tail, so this bench is a plain `main` (`harness = false`).
//! `cargo bench --bench realtime`; `-- --test` runs a short pass (CI).

use std::hint::black_box;
use std::time::Instant;

use jounce::solvers::{ModelSystem, OdeSystem, RealTime, Rk4Stepper};
use jounce::vehicles::{build, reference_case, Layout};

/// The reference car with the damper comparison's continuous skyhook valves
/// (docs/dampers.md: 300–3500 N·s/m, c_sky 2500 N·s/m, a 40-Hz lag), sampled at 1 kHz.
fn skyhook() -> jounce::vehicles::VehicleSpec {
    let mut damper = jounce::study::dampers::Family::Skyhook.damper(1.0);
    if let jounce::vehicles::spec::DamperSpec::Skyhook { sample_hz, .. } = &mut damper {
        *sample_hz = 1000.0;
    }
    let mut s = reference_case();
    s.front.damper = damper.clone();
    s.rear.damper = damper;
    s
}

fn percentiles(mut ns: Vec<u32>) -> [f64; 4] {
    ns.sort_unstable();
    let n = ns.len();
    let p = |q: f64| ns[((n as f64 * q) as usize).min(n - 1)] as f64 / 1e3;
    [p(0.5), p(0.99), p(0.999), ns[n - 1] as f64 / 1e3]
}

fn main() {
    let test = std::env::args().any(|a| a == "--test");
    let steps = if test { 2_000 } else { 300_000 };
    let dt = 1e-3;
    for (name, spec, layout) in [
        ("full", reference_case(), Layout::Full),
        ("full+skyhook", skyhook(), Layout::Full),
        ("bicycle", reference_case(), Layout::Bicycle),
    ] {
        let model = build(&spec, layout).expect("model");
        let mut rt = RealTime::new(&model, dt, &["body.z"]).expect("settings");
        let mut times = vec![0u32; steps];
        for (k, t) in times.iter_mut().enumerate() {
            let h = 0.03 * ((k + 1) as f64 * 0.0188).sin();
            let start = Instant::now();
            rt.road_heights_mut().iter_mut().for_each(|r| *r = h);
            black_box(rt.step());
            *t = start.elapsed().as_nanos().min(u32::MAX as u128) as u32;
        }
        let [p50, p99, p999, max] = percentiles(times);
        // Baseline: the batch step (RK4 on the model's own track, no outputs).
        let mut sys = ModelSystem::new(&model);
        let mut stepper = Rk4Stepper::new(model.nstates());
        let mut x = model.static_state();
        let start = Instant::now();
        for k in 0..steps {
            let t = k as f64 * dt;
            sys.set_segment(Some((t, t + dt)));
            sys.sample(t, &x);
            stepper.step(&mut sys, t, dt, &mut x);
        }
        let batch = start.elapsed().as_secs_f64() / steps as f64 * 1e6;
        black_box(&x);
        println!(
            "realtime/{name}: {steps} steps of 1 ms: step [µs] p50 {p50:.2} p99 {p99:.2} p99.9 {p999:.2} max {max:.2}; \
             batch RK4 step {batch:.2} µs (p50 {:.2}×); p99.9 uses {:.3} % of the 1-ms budget",
            p50 / batch,
            p999 / 10.0
        );
    }
}
