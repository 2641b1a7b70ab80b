//! Where a study design's time goes (build, compile, run with the metrics taken as it
//! goes, the weighted metrics at the end): the reference case (bicycle, 5 s) and a ride
//! case (full car, 20 s, class-C road at 80 km/h).
//! `cargo run --release --example study_phases [reference|ride]`
use std::time::Instant;

fn phases(name: &str, base: jounce::vehicles::VehicleSpec, layout: jounce::vehicles::Layout, t_end: f64) {
    let n = 40;
    let (mut tb, mut tc, mut tr, mut tm) = (0.0, 0.0, 0.0, 0.0);
    for i in 0..n {
        let t0 = Instant::now();
        let mut spec = base.clone();
        spec.front.damper = jounce::vehicles::spec::DamperSpec::Quadratic { c: 1000.0 + i as f64 };
        let model = jounce::vehicles::build(&spec, layout).unwrap();
        let t1 = Instant::now();
        // As a study of `n` designs compiles each: the structure's code, compiled for the
        // first (its step in line only where the designs' runs together pay for it).
        jounce_jit::compile_shared_for(&model, (4.0 * t_end / 1e-3) as u64, n as u64);
        let t2 = Instant::now();
        // As a study runs a design: the metrics taken as the run goes from rows of the
        // channels they read, nothing stored but the signals a weighting needs.
        let seat = jounce::ride::Seat::floor("d", 0.5, 0.0);
        let mut acc = jounce::ride::RideAccumulator::new(&model, std::slice::from_ref(&seat), 1.0, &[]).unwrap();
        acc.reserve((t_end / 1e-3) as usize + 1);
        let columns = acc.columns().to_vec();
        jounce::solvers::simulate_states_of(&model, &mut jounce::solvers::Rk4::new(1e-3), t_end, &columns, |row, x| {
            acc.push(row, x);
            Ok(())
        })
        .unwrap();
        let t3 = Instant::now();
        std::hint::black_box(acc.finish().unwrap());
        let t4 = Instant::now();
        tb += (t1 - t0).as_secs_f64();
        tc += (t2 - t1).as_secs_f64();
        tr += (t3 - t2).as_secs_f64();
        tm += (t4 - t3).as_secs_f64();
    }
    let ms = |t: f64| t / n as f64 * 1e3;
    println!(
        "{name}: build {:.2} ms, compile {:.2} ms, run and running metrics {:.2} ms, weighted metrics {:.2} ms",
        ms(tb),
        ms(tc),
        ms(tr),
        ms(tm)
    );
}

fn main() {
    use jounce::vehicles::{reference_case, Layout};
    // `reference` or `ride` runs only that case (for a profiler).
    let only = std::env::args().nth(1);
    if only.as_deref() != Some("ride") {
        phases("reference bicycle 5 s", reference_case(), Layout::Bicycle, 5.0);
    }
    if only.as_deref() == Some("reference") {
        return;
    }
    let mut ride = reference_case();
    ride.speed_kmh = 80.0;
    let text = "left = { type = \"iso8608\", class = \"C\", length = 600.0, seed = 1 }\nright = { type = \"iso8608_parallel\" }";
    ride.road = toml::from_str(text).unwrap();
    phases("full car 20 s class C", ride, Layout::Full, 20.0);
}
