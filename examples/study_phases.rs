//! Where a study design's time goes (build, compile, run, metrics): the reference case
//! (bicycle, 5 s) and a ride case (full car, 20 s, class-C road at 80 km/h).
//! `cargo run --release --example study_phases`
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
        // As a study compiles each design: the structure's code, compiled for the first.
        jounce_jit::compile_shared(&model);
        let t2 = Instant::now();
        let trace = jounce::solvers::Trace::record(&model, &mut jounce::solvers::Rk4::new(1e-3), t_end).unwrap();
        let t3 = Instant::now();
        let seat = jounce::ride::Seat::floor("d", 0.5, 0.0);
        std::hint::black_box(jounce::ride::ride_metrics(&model, &trace, &[seat], 1.0).unwrap());
        let t4 = Instant::now();
        tb += (t1 - t0).as_secs_f64();
        tc += (t2 - t1).as_secs_f64();
        tr += (t3 - t2).as_secs_f64();
        tm += (t4 - t3).as_secs_f64();
    }
    let ms = |t: f64| t / n as f64 * 1e3;
    println!(
        "{name}: build {:.2} ms, compile {:.2} ms, run {:.2} ms, metrics {:.2} ms",
        ms(tb),
        ms(tc),
        ms(tr),
        ms(tm)
    );
}

fn main() {
    use jounce::vehicles::{reference_case, Layout};
    phases("reference bicycle 5 s", reference_case(), Layout::Bicycle, 5.0);
    let mut ride = reference_case();
    ride.speed_kmh = 80.0;
    let text = "left = { type = \"iso8608\", class = \"C\", length = 600.0, seed = 1 }\nright = { type = \"iso8608_parallel\" }";
    ride.road = toml::from_str(text).unwrap();
    phases("full car 20 s class C", ride, Layout::Full, 20.0);
}
