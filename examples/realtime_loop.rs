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
//! With `--fmu`, the loop drives the FMU that `jounce fmu --road inputs` exports (its
//! `Instance`, what `fmi3SetFloat64`/`fmi3DoStep`/`fmi3GetFloat64` call): each step the
//! road's height under each tire at the step's start and the chord's rate to the next
//! sample set as inputs, one communication step of 1 ms, the outputs read.
//!
//! Run: `cargo run --release --example realtime_loop [-- steps [road.crg] [--fmu]]`
//! (default 5000: 5 s; e.g. `tests/data/opencrg/belgian_block.crg`, a 10-m scan, held at
//! its ends).
use jounce::solvers::RealTime;
use jounce::vehicles::{build, reference_case, Layout};
use jounce_testkit::alloc::{count, Counting};
use std::time::{Duration, Instant};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let fmu_mode = args.iter().any(|a| a == "--fmu");
    let mut positional = args.iter().filter(|a| *a != "--fmu");
    let steps: usize = positional.next().and_then(|s| s.parse().ok()).unwrap_or(5000);
    let surface = positional.next().map(|p| jounce_roads::crg::read(std::path::Path::new(p)).expect("a CRG file"));
    let dt = 1e-3;
    let spec = reference_case();
    let model = build(&spec, Layout::Full).expect("model");
    let names = ["body.z", "body.pitch", "body.roll"];
    let mut rt = RealTime::new(&model, dt, &names).expect("settings");
    let mut fmu = fmu_mode.then(|| Fmu::new(&model, dt, &names));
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
        let road = |x: f64, v: f64, t: f64| {
            let s = x + speed * t;
            match &surface {
                Some(crg) => crg.elevation(crg.u_first + s, v),
                None if s > 0.0 => 0.03 * (2.0 * std::f64::consts::PI * s / wavelength).sin(),
                None => 0.0,
            }
        };
        match fmu.as_mut() {
            Some(f) => {
                let t0 = k as f64 * dt;
                let out = f.step(t0, dt, |i| {
                    let (a, b) = (road(x0[i], v[i], t0), road(x0[i], v[i], t1));
                    (a, (b - a) / dt)
                });
                for (p, v) in peak.iter_mut().zip(out) {
                    *p = p.max(v.abs());
                }
            }
            None => {
                for ((h, x), v) in rt.road_heights_mut().iter_mut().zip(&x0).zip(&v) {
                    *h = road(*x, *v, t1);
                }
                let out = rt.step();
                for (p, v) in peak.iter_mut().zip(out) {
                    *p = p.max(v.abs());
                }
            }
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
    let how = if fmu_mode { "the FMU (road inputs)" } else { "RealTime" };
    println!("full car on {road} through {how}, RK4 at 1 ms, {steps} steps paced by the wall clock over {wall:.3} s");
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

/// The FMU of the same car with its road as inputs, as `jounce fmu --road inputs` exports
/// it, driven as an importer drives it.
struct Fmu {
    fmu: jounce_fmu::Instance,
    heights: Vec<u32>,
    rates: Vec<u32>,
    outputs: Vec<u32>,
    out: Vec<f64>,
}

impl Fmu {
    fn new(model: &jounce::mbd::Model, dt: f64, names: &[&str]) -> Fmu {
        let car: toml::Table = toml::from_str(jounce::vehicles::preset_text("reference").unwrap()).unwrap();
        let case: toml::Table = toml::from_str(&format!("model = \"full\"\ndt = {dt:e}")).unwrap();
        let outputs = names.iter().map(|s| s.to_string()).collect();
        let spec = jounce_fmu::FmuSpec { road: jounce_fmu::RoadMode::Inputs, outputs, case, car };
        let mut fmu = jounce_fmu::Instance::from_spec(spec, std::path::Path::new(".")).expect("the FMU");
        fmu.enter_initialization(0.0, None).unwrap();
        fmu.exit_initialization().unwrap();
        let vr = |name: String| fmu.variables().list.iter().find(|v| v.name == name).expect("a variable").vr;
        let heights = model.contacts().iter().map(|c| vr(format!("input.road.{}.z", c.name))).collect();
        let rates = model.contacts().iter().map(|c| vr(format!("input.road.{}.z_dot", c.name))).collect();
        let outputs = names.iter().map(|n| vr(n.to_string())).collect();
        Fmu { fmu, heights, rates, outputs, out: vec![0.0; names.len()] }
    }

    /// One communication step from `t0` by `h`, contact `i`'s road the line `road(i)`
    /// (height at `t0`, rate).
    fn step(&mut self, t0: f64, h: f64, road: impl Fn(usize) -> (f64, f64)) -> &[f64] {
        for (i, (&z, &zd)) in self.heights.iter().zip(&self.rates).enumerate() {
            let (a, rate) = road(i);
            self.fmu.set_f64(z, a).unwrap();
            self.fmu.set_f64(zd, rate).unwrap();
        }
        self.fmu.do_step(t0, h).unwrap();
        for (o, &vr) in self.out.iter_mut().zip(&self.outputs) {
            *o = self.fmu.get_f64(vr).unwrap();
        }
        &self.out
    }
}
