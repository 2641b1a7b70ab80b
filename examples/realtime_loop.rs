//! A real-time loop, paced by the wall clock: the full car stepped every 1 ms with
//! `RealTime`, the road heights under its four tires fed in before each step (here from
//! a 3 Hz sine, as a haptic road simulator would feed them from its road model), the
//! body's heave, pitch and roll read out after it. Reports each step's compute time
//! (p50, p99, p99.9, max), the deadlines missed, and the allocations made while
//! looping (none: a counting allocator checks).
//!
//! With an OpenCRG file as the road model (`-- steps road.crg`), the heights come from the
//! surface instead, each tire on its track (`v` = ±half the front track width) at its
//! distance along the reference line: a road simulator replaying a measured road.
//!
//! Run: `cargo run --release --example realtime_loop [-- steps [road.crg]]` (default 5000:
//! 5 s; e.g. `tests/data/opencrg/belgian_block.crg`, a 10-m scan, held at its ends).
use jounce::solvers::RealTime;
use jounce::vehicles::{build, reference_case, Layout};
use jounce_testkit::alloc::{count, Counting};
use std::time::{Duration, Instant};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn main() {
    let steps: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(5000);
    let surface =
        std::env::args().nth(2).map(|p| jounce_roads::crg::read(std::path::Path::new(&p)).expect("a CRG file"));
    let dt = 1e-3;
    let spec = reference_case();
    let model = build(&spec, Layout::Full).expect("model");
    let mut rt = RealTime::new(&model, dt, &["body.z", "body.pitch", "body.roll"]).expect("settings");
    // Where each tire is along the road at t = 0, and the speed: the feed's road model.
    let x0: Vec<f64> = model.contacts().iter().map(|c| c.x0).collect();
    let (speed, wavelength) = (model.speed(), model.speed() / 3.0);
    // Each tire's lateral offset on a CRG surface: left positive.
    let half = 0.5 * spec.body.track_front;
    let v: Vec<f64> = model.contacts().iter().map(|c| if c.name.contains("right") { -half } else { half }).collect();
    let mut compute = vec![0u32; steps]; // [ns], allocated before the loop
    let (mut missed, mut worst_late) = (0usize, Duration::ZERO);
    let mut peak = [0.0f64; 3];
    let before = count();
    let start = Instant::now();
    for (k, c) in compute.iter_mut().enumerate() {
        let deadline = start + Duration::from_secs_f64((k + 1) as f64 * dt);
        let t1 = (k + 1) as f64 * dt;
        let began = Instant::now();
        for ((h, x), v) in rt.road_heights_mut().iter_mut().zip(&x0).zip(&v) {
            let s = x + speed * t1;
            *h = match &surface {
                Some(crg) => crg.elevation(crg.u_first + s, *v),
                None if s > 0.0 => 0.03 * (2.0 * std::f64::consts::PI * s / wavelength).sin(),
                None => 0.0,
            };
        }
        let out = rt.step();
        for (p, v) in peak.iter_mut().zip(out) {
            *p = p.max(v.abs());
        }
        let done = Instant::now();
        *c = (done - began).as_nanos().min(u32::MAX as u128) as u32;
        if done > deadline {
            missed += 1;
            worst_late = worst_late.max(done - deadline);
        } else {
            // Sleep most of the wait, spin the last 300 µs (a sleep can overshoot by more
            // than 100 µs on a loaded or virtual machine).
            let spare = deadline - done;
            if spare > Duration::from_micros(350) {
                std::thread::sleep(spare - Duration::from_micros(300));
            }
            while Instant::now() < deadline {
                std::hint::spin_loop();
            }
        }
    }
    let allocs = count() - before;
    let wall = start.elapsed().as_secs_f64();
    compute.sort_unstable();
    let p = |q: f64| compute[((steps as f64 * q) as usize).min(steps - 1)] as f64 / 1e3;
    let road = if surface.is_some() { "an OpenCRG surface" } else { "a 3 Hz sine" };
    println!("full car on {road}, RK4 at 1 ms, {steps} steps paced by the wall clock over {wall:.3} s");
    println!(
        "step compute [µs]: p50 {:.2}  p99 {:.2}  p99.9 {:.2}  max {:.2}",
        p(0.5),
        p(0.99),
        p(0.999),
        *compute.last().unwrap() as f64 / 1e3
    );
    println!("deadlines missed: {missed} of {steps} (latest by {:.1} µs)", worst_late.as_secs_f64() * 1e6);
    println!("allocations while looping: {allocs}");
    println!("peak heave {:.4} m, pitch {:.4} rad, roll {:.4} rad", peak[0], peak[1], peak[2]);
}
