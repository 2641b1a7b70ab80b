//! Real-time stepping: the full car at dt = 1 ms over 10⁶ steps (about 17 simulated
//! minutes of the reference road), timing every step, with a counting allocator that
//! proves no step allocates. Prints p50, p99, p99.9 and max latency.
//!
//! Run: `cargo run --release --example realtime_latency [-- steps]`
use jounce::solvers::{ModelSystem, OdeSystem, Rk4Stepper};
use jounce::vehicles::{build, reference_case, Layout};
use jounce_testkit::alloc::{count, Counting};
use std::time::Instant;

#[global_allocator]
static GLOBAL: Counting = Counting;

fn main() {
    let steps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(1_000_000);
    let model = build(&reference_case(), Layout::Full).expect("model");
    // Compiled before the clock starts (Model::compile_rhs): it pays after ~35 000 steps.
    jounce_jit::compile(&model);
    let mut sys = ModelSystem::new(&model);
    let mut stepper = Rk4Stepper::new(model.nstates());
    let mut x = model.static_state();
    let mut lat = vec![0u32; steps]; // [ns], allocated before the loop
    let dt = 1e-3;
    let bps = sys.breakpoints().to_vec();
    let before = count();
    for (k, l) in lat.iter_mut().enumerate() {
        let t = k as f64 * dt;
        let start = Instant::now();
        // One real-time step: the same breakpoint handling as the Rk4 solver.
        match bps.iter().find(|&&b| b > t && b < t + dt) {
            Some(&b) => {
                sys.set_segment(Some((t, b)));
                stepper.step(&mut sys, t, b - t, &mut x);
                sys.set_segment(Some((b, t + dt)));
                stepper.step(&mut sys, b, t + dt - b, &mut x);
            }
            None => {
                sys.set_segment(Some((t, t + dt)));
                stepper.step(&mut sys, t, dt, &mut x);
            }
        }
        *l = start.elapsed().as_nanos().min(u32::MAX as u128) as u32;
    }
    let allocs = count() - before;
    assert!(x.iter().all(|v| v.is_finite()));
    lat.sort_unstable();
    let p = |q: f64| lat[((steps as f64 * q) as usize).min(steps - 1)] as f64 / 1e3;
    println!("full car, RK4 at 1 ms, {steps} steps: allocations during stepping: {allocs}");
    println!(
        "latency [µs]: p50 {:.2}  p99 {:.2}  p99.9 {:.2}  max {:.2}",
        p(0.5),
        p(0.99),
        p(0.999),
        *lat.last().unwrap() as f64 / 1e3
    );
    println!("real-time margin at p99.9: {:.0}x (1 ms budget)", 1000.0 / p(0.999));
}
