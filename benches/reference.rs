//! Cost of the generic core on the reference case: one right-hand side, one RK4
//! step, and a whole 5 s run at 1 ms, for the quarter car, the bicycle and the full
//! car. Setup stays outside the timed region; inputs pass through `black_box`.
//! (The solver comparison and the hand-written baseline belong to the benchmark
//! issue; this is the foundation's own measurement.)

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use jounce::solvers::{ModelSystem, Rk4, Rk4Stepper, Solver};
use jounce::vehicles::{build, reference_case, Axle, Layout};

fn layouts() -> [(&'static str, Layout); 3] {
    [("quarter", Layout::Quarter(Axle::Front)), ("bicycle", Layout::Bicycle), ("full", Layout::Full)]
}

fn rhs(c: &mut Criterion) {
    let mut g = c.benchmark_group("rhs");
    for ((name, layout), compiled) in layouts().into_iter().flat_map(|l| [(l, false), (l, true)]) {
        let model = build(&reference_case(), layout).unwrap();
        if compiled && !jounce_jit::compile(&model) {
            continue; // a host where the model runs uncompiled
        }
        let mut ws = model.workspace();
        let mut x = model.static_state();
        x[model.ndof()] = 0.1;
        let mut dx = vec![0.0; x.len()];
        g.bench_function(if compiled { format!("{name}/compiled") } else { name.to_string() }, |b| {
            b.iter(|| {
                model.rhs(&mut ws, black_box(0.3), black_box(&x), &mut dx);
                black_box(&dx);
            })
        });
    }
    g.finish();
}

fn rk4_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("rk4_step");
    for (name, layout) in layouts() {
        let model = build(&reference_case(), layout).unwrap();
        let mut sys = ModelSystem::new(&model);
        let mut stepper = Rk4Stepper::new(model.nstates());
        let x0 = model.static_state();
        let mut x = x0.clone();
        g.bench_function(name, |b| {
            b.iter(|| {
                x.copy_from_slice(&x0);
                stepper.step(&mut sys, black_box(0.3), black_box(1e-3), &mut x);
                black_box(&x);
            })
        });
    }
    g.finish();
}

fn whole_run(c: &mut Criterion) {
    let mut g = c.benchmark_group("run_5s_rk4_1ms");
    g.sample_size(20);
    // The uncompiled evaluation, and the model
    // compiled beforehand, as a longer run or a sweep that compiles once would run it.
    for ((name, layout), compiled) in layouts().into_iter().flat_map(|l| [(l, false), (l, true)]) {
        let model = build(&reference_case(), layout).unwrap();
        if compiled && !jounce_jit::compile(&model) {
            continue; // a host where the model runs uncompiled
        }
        g.bench_function(if compiled { format!("{name}/compiled") } else { name.to_string() }, |b| {
            b.iter(|| {
                let mut x = model.static_state();
                let mut sys = ModelSystem::new(&model);
                let mut obs = |_t: f64, x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
                    black_box(x);
                    Ok(())
                };
                Rk4::new(black_box(1e-3)).solve(&mut sys, 0.0, 5.0, &mut x, &mut obs).unwrap();
                x
            })
        });
    }
    g.finish();
}

/// A generic chain of `n` point masses on springs and dampers over a bumpy road:
/// a model larger than any car, to see where faer's linear algebra starts to pay.
fn chain(n: usize) -> jounce::mbd::Model {
    use jounce::mbd::{Body, Damper, DamperShape, ElementOptions, LinearSpring, Measure, ModelBuilder, Profile, Tire};
    let mut b = ModelBuilder::new(9.81, 10.0).unwrap();
    let track = b.track(Profile::Bump { height: 0.05, length: 2.0, start: 1.0 }).unwrap();
    let contact = b.contact("c", track, 0.0).unwrap();
    let mut below = None;
    for i in 0..n {
        let body = b.body(&format!("m{i}"), Body::PointMass { mass: 10.0 + i as f64 }).unwrap();
        let p = b.center(body).unwrap();
        match below {
            None => {
                b.element(
                    "tire",
                    Measure::between(p, contact),
                    Box::new(Tire::new(2e5, 100.0).unwrap()),
                    ElementOptions::default(),
                )
                .unwrap();
            }
            Some(q) => {
                b.element(
                    &format!("k{i}"),
                    Measure::between(p, q),
                    Box::new(LinearSpring::new(5e4).unwrap()),
                    ElementOptions::default(),
                )
                .unwrap();
                b.element(
                    &format!("c{i}"),
                    Measure::between(p, q),
                    Box::new(Damper::new(DamperShape::Linear, 200.0).unwrap()),
                    ElementOptions::default(),
                )
                .unwrap();
            }
        }
        below = Some(p);
    }
    b.build().unwrap()
}

fn bdf_backend(c: &mut Criterion) {
    use jounce::solvers::{Adaptive, Backend, Method};
    let mut g = c.benchmark_group("bdf_backend");
    g.sample_size(10);
    let models = [
        ("bicycle", build(&reference_case(), Layout::Bicycle).unwrap().model, 5.0),
        ("full", build(&reference_case(), Layout::Full).unwrap().model, 5.0),
        ("chain20", chain(20), 1.0),
        ("chain60", chain(60), 1.0),
    ];
    for (name, model, t_end) in &models {
        for (bname, backend) in [("nalgebra", Backend::Nalgebra), ("faer", Backend::Faer)] {
            g.bench_function(format!("{name}/{bname}"), |b| {
                b.iter(|| {
                    let mut s = Adaptive::new(Method::Bdf);
                    s.backend = backend;
                    s.dt_out = 1e-2;
                    let mut x = model.static_state();
                    let mut sys = ModelSystem::new(model);
                    let mut obs = |_t: f64, x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
                        black_box(x);
                        Ok(())
                    };
                    s.solve(&mut sys, 0.0, *t_end, &mut x, &mut obs).unwrap()
                })
            });
        }
    }
    g.finish();
}

fn jacobian(c: &mut Criterion) {
    let mut g = c.benchmark_group("jacobian");
    for (name, layout) in layouts() {
        let model = build(&reference_case(), layout).unwrap();
        let mut ws = model.workspace();
        let mut x = model.static_state();
        x[model.ndof()] = 0.1;
        let mut jac = vec![0.0; x.len() * x.len()];
        g.bench_function(name, |b| {
            b.iter(|| {
                model.jacobian(&mut ws, black_box(0.3), black_box(&x), &mut jac);
                black_box(&jac);
            })
        });
    }
    g.finish();
}

fn every_solver(c: &mut Criterion) {
    use jounce::solvers::{Adaptive, Atol, Method, Trapezoid};
    let mut g = c.benchmark_group("solver_5s");
    g.sample_size(10);
    for (name, layout) in layouts() {
        let model = build(&reference_case(), layout).unwrap();
        let run = |s: &mut dyn FnMut(&mut ModelSystem<'_>, &mut Vec<f64>)| {
            let mut x = model.static_state();
            let mut sys = ModelSystem::new(&model);
            s(&mut sys, &mut x);
            x
        };
        let mut obs = |_t: f64, x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
            black_box(x);
            Ok(())
        };
        g.bench_function(format!("{name}/trapezoid/1ms"), |b| {
            b.iter(|| {
                run(&mut |sys, x| {
                    black_box(Trapezoid::new(1e-3).solve(sys, 0.0, 5.0, x, &mut obs).unwrap());
                })
            })
        });
        for method in [Method::Tsit45, Method::Bdf, Method::Esdirk34, Method::TrBdf2] {
            for rtol in [1e-6, 1e-9] {
                g.bench_function(format!("{name}/{}/{rtol:e}", method.name()), |b| {
                    b.iter(|| {
                        run(&mut |sys, x| {
                            let mut s = Adaptive::new(method);
                            s.rtol = rtol;
                            s.atol = Atol::Scalar(1e-2 * rtol);
                            s.dt_out = 1e-3;
                            black_box(s.solve(sys, 0.0, 5.0, x, &mut obs).unwrap());
                        })
                    })
                });
            }
        }
    }
    g.finish();
}

/// A ride study's unit of work: the full car on a 1-km class-C road at 80 km/h (45 s
/// simulated, RK4 at 1 ms, compiled as the CLI compiles a run that long), recorded, and
/// its ride metrics (a seat, four tires, four struts); beside it the reference case's
/// 5-s full-car run, recorded, as the baseline of the same run.
fn ride(c: &mut Criterion) {
    use jounce::ride::{ride_metrics, Seat};
    use jounce::solvers::Trace;
    use jounce::vehicles::spec::ProfileSpec;
    let mut g = c.benchmark_group("ride");
    g.sample_size(10);
    let mut spec = reference_case();
    spec.speed_kmh = 80.0;
    spec.road.left = ProfileSpec::iso8608_class("C", 1100.0, 1);
    spec.road.right = Some(ProfileSpec::Iso8608Parallel { track_width: None });
    let seats = [Seat::floor("driver", 0.5, 0.35)];
    for (name, spec, t_end) in [("reference_5s", reference_case(), 5.0), ("class_c_80kmh_45s", spec, 45.0)] {
        let model = build(&spec, Layout::Full).unwrap();
        jounce_jit::compile(&model);
        g.bench_function(format!("full/{name}"), |b| {
            b.iter(|| {
                let trace = Trace::record(&model, &mut Rk4::new(1e-3), black_box(t_end)).unwrap();
                black_box(ride_metrics(&model, &trace, &seats, 1.0).unwrap())
            })
        });
    }
    g.finish();
}

/// A sampled road's lookup: a 100 000-station road (5 km at 5 cm, as generated roads are)
/// evaluated at 1000 stations along it, evenly spaced (the O(1) guess of the piece) against
/// the same road with one station nudged off the grid (the binary search): the ratio is the
/// lookup's share of a road evaluation.
fn road_lookup(c: &mut Criterion) {
    use jounce::mbd::road::Sampled;
    use jounce::mbd::Profile;
    let mut g = c.benchmark_group("road_lookup");
    let n = 100_000;
    let xs: Vec<f64> = (0..n).map(|k| 0.05 * k as f64).collect();
    let zs: Vec<f64> = (0..n).map(|k| (k as f64 * 0.37).sin() * 1e-3).collect();
    let mut nudged = xs.clone();
    nudged[n / 2] += 0.01;
    let probes: Vec<f64> = (0..1000).map(|k| 4999.0 * k as f64 / 999.0 + 0.013).collect();
    for (name, stations) in [("even", xs), ("uneven", nudged)] {
        let p = Profile::Sampled(Sampled::new(stations, zs.clone()).unwrap());
        g.bench_function(name, |b| b.iter(|| probes.iter().map(|&x| p.eval(black_box(x), x).0).sum::<f64>()));
    }
    g.finish();
}

criterion_group!(benches, rhs, jacobian, rk4_step, whole_run, every_solver, bdf_backend, ride, road_lookup);
criterion_main!(benches);
