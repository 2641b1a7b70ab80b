//! The cost of abstraction: the generic bicycle against the same bicycle typed out
//! (benches/common/handwritten.rs, and for the whole run also in C, benches/c-baseline,
//! -O3 -march=native), RHS and a whole 5 s RK4 run at 1 ms, measured in the same run. Report the ratio generic / hand-written (target ≤ 1.3). "generic" is
//! the model's right-hand side compiled to machine code (`Model::compile_rhs`, done
//! outside the timed region); "interpreted" is its tape, what a model runs until it is
//! compiled.

#[path = "common/generic_run.rs"]
mod generic_run;
#[path = "common/handwritten.rs"]
mod handwritten;

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use jounce::solvers::{Adaptive, Method, ModelSystem, Solver};
use jounce::vehicles::{build, reference_case, Layout};

fn rhs(c: &mut Criterion) {
    let model = build(&reference_case(), Layout::Bicycle).unwrap();
    let interpreted = build(&reference_case(), Layout::Bicycle).unwrap();
    assert!(jounce_jit::compile(&model), "the bicycle compiles on this host");
    let mut wi = interpreted.workspace();
    let hand = handwritten::Bicycle::reference();
    let mut ws = model.workspace();
    let mut x = model.static_state();
    x[4] = 0.1;
    x[5] = 0.05;
    let mut xa = [0.0; 8];
    xa.copy_from_slice(&x);
    let mut dx = vec![0.0; 8];
    let mut dxa = [0.0; 8];
    let mut g = c.benchmark_group("abstraction_rhs");
    g.bench_function("generic", |b| {
        b.iter(|| {
            model.rhs(&mut ws, black_box(0.3), black_box(&x), &mut dx);
            black_box(&dx);
        })
    });
    g.bench_function("interpreted", |b| {
        b.iter(|| {
            interpreted.rhs(&mut wi, black_box(0.3), black_box(&x), &mut dx);
            black_box(&dx);
        })
    });
    g.bench_function("handwritten", |b| {
        b.iter(|| {
            hand.rhs(black_box(0.3), black_box(0.3), black_box(&xa), &mut dxa);
            black_box(&dxa);
        })
    });
    g.finish();
}

fn run(c: &mut Criterion) {
    let model = build(&reference_case(), Layout::Bicycle).unwrap();
    jounce_jit::compile(&model);
    let hand = handwritten::Bicycle::reference();
    let x0 = model.static_state();
    let mut g = c.benchmark_group("abstraction_run_5s");
    g.sample_size(20);
    g.bench_function("generic", |b| b.iter(|| generic_run::reference_run(&model, &x0)));
    g.bench_function("handwritten", |b| {
        b.iter(|| {
            let mut x = [0.0; 8];
            x.copy_from_slice(&x0);
            hand.run(black_box(1e-3), 5.0, &mut x, |_t, x| {
                black_box(x);
            });
            x
        })
    });
    // The peer: the same run in C, -O3 -march=native (benches/c-baseline).
    g.bench_function("c_o3_native", |b| {
        b.iter(|| {
            let mut x = [0.0; 8];
            x.copy_from_slice(&x0);
            jounce_c_baseline::run(&mut x, black_box(1e-3), 5.0, None);
            x
        })
    });
    // The same C source built with `-ffp-contract=off`: every product rounded before it
    // is added, as the generic model and the hand-written Rust compute.
    g.bench_function("c_o3_native_unfused", |b| {
        b.iter(|| {
            let mut x = [0.0; 8];
            x.copy_from_slice(&x0);
            jounce_c_baseline::run_unfused(&mut x, black_box(1e-3), 5.0, None);
            x
        })
    });
    g.finish();
}

fn diffsol_bdf(c: &mut Criterion) {
    let model = build(&reference_case(), Layout::Bicycle).unwrap();
    jounce_jit::compile(&model);
    let x0 = model.static_state();
    let hand = handwritten::Bicycle::reference();
    let mut g = c.benchmark_group("abstraction_bdf_5s");
    g.sample_size(20);
    let solver = || {
        let mut s = Adaptive::new(Method::Bdf);
        s.dt_out = 1e-2;
        s
    };
    let obs = |_t: f64, x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        black_box(x);
        Ok(())
    };
    g.bench_function("generic", |b| {
        b.iter(|| {
            let mut x = x0.clone();
            let mut sys = ModelSystem::new(&model);
            solver().solve(&mut sys, 0.0, 5.0, &mut x, &mut obs.clone()).unwrap()
        })
    });
    g.bench_function("handwritten", |b| {
        b.iter(|| {
            let mut x = x0.clone();
            let mut sys = handwritten::HandSystem::new(hand);
            solver().solve(&mut sys, 0.0, 5.0, &mut x, &mut obs.clone()).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, rhs, run, diffsol_bdf);
criterion_main!(benches);
