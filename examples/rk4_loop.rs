//! Whole 5-s RK4 runs (dt 1 ms) of the bicycle — generic, or the benchmarks' hand-written
//! baseline with `hand` — for instruction-count profiling, the reproducible companion of
//! `cargo bench --bench abstraction -- abstraction_run_5s`:
//! `cargo build --profile profiling --examples`, then `valgrind --tool=callgrind target/profiling/examples/rk4_loop [hand|plain|tape|shared|called|c|c_unfused] [runs]`.
//! `c`: the same run in C (benches/c-baseline, -O3 -march=native); `c_unfused`: the same
//! built with -ffp-contract=off (no fused multiply-adds).
//! `shared`: the code of the model's structure (`jounce_jit::compile_shared`); `called`: an
//! RK4 step that calls the right-hand side (`compile_for` a 5-s run's evaluations).
//! Divide the total by runs × 5000 steps for instructions per step.
//!
//! With `plain`, the generic (compiled) right-hand side is driven by the hand-written
//! baseline's plain fixed-size RK4 loop instead of `Rk4`: the time between `plain` and the
//! default is the generic driver's, the time between `hand` and `plain` the right-hand
//! side's. For wall time, `perf stat -e task-clock` over a few hundred runs, alternating the
//! modes (the VM's noise is ±15 %).
#[path = "../benches/common/generic_run.rs"]
mod generic_run;
#[path = "../benches/common/handwritten.rs"]
mod handwritten;

use jounce::vehicles::{build, reference_case, Layout};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let hand_mode = args.iter().any(|a| a == "hand");
    let runs: usize = args.iter().find_map(|a| a.parse().ok()).unwrap_or(20);
    let model = build(&reference_case(), Layout::Bicycle).unwrap();
    // `tape`: the core's evaluation, uncompiled (`Model::rhs_interpreted`).
    if args.iter().any(|a| a == "shared") {
        jounce_jit::compile_shared(&model);
    } else if args.iter().any(|a| a == "called") {
        jounce_jit::compile_for(&model, jounce_jit::COMPILE_BREAK_EVEN);
    } else if !args.iter().any(|a| a == "tape") {
        jounce_jit::compile(&model);
    }
    let x0 = model.static_state();
    let mut acc = 0.0;
    for _ in 0..runs {
        if args.iter().any(|a| a == "plain") {
            // Generic RHS, plain fixed-size RK4 driver (as the hand-written one).
            let mut ws = model.workspace();
            let mut x = [0.0; 8];
            x.copy_from_slice(&x0);
            let kink = handwritten::Bicycle::reference().rear_kink();
            let dt = std::hint::black_box(1e-3);
            let n = ((5.0 / dt) - 1e-9f64).ceil() as usize;
            let mut step = |t: f64, h: f64, x: &mut [f64; 8]| {
                model.set_segment(&mut ws, t, t + h);
                let (mut k1, mut k2, mut k3, mut k4, mut y) = ([0.0; 8], [0.0; 8], [0.0; 8], [0.0; 8], [0.0; 8]);
                model.rhs(&mut ws, t, x, &mut k1);
                for i in 0..8 {
                    y[i] = x[i] + 0.5 * h * k1[i];
                }
                model.rhs(&mut ws, t + 0.5 * h, &y, &mut k2);
                for i in 0..8 {
                    y[i] = x[i] + 0.5 * h * k2[i];
                }
                model.rhs(&mut ws, t + 0.5 * h, &y, &mut k3);
                for i in 0..8 {
                    y[i] = x[i] + h * k3[i];
                }
                model.rhs(&mut ws, t + h, &y, &mut k4);
                for i in 0..8 {
                    x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
                }
            };
            for k in 0..n {
                let a = k as f64 * dt;
                let b = if k + 1 == n { 5.0 } else { (k + 1) as f64 * dt };
                if kink > a + 1e-9 * dt && kink < b - 1e-9 * dt {
                    step(a, kink - a, &mut x);
                    step(kink, b - kink, &mut x);
                } else {
                    step(a, b - a, &mut x);
                }
                std::hint::black_box(&x);
            }
            acc += x[0];
        } else if args.iter().any(|a| a == "c" || a == "c_unfused") {
            // The C peer (benches/c-baseline, -O3 -march=native; `c_unfused` with
            // -ffp-contract=off).
            let mut x = [0.0; 8];
            x.copy_from_slice(&x0);
            if args.iter().any(|a| a == "c") {
                jounce_c_baseline::run(&mut x, std::hint::black_box(1e-3), 5.0, None);
            } else {
                jounce_c_baseline::run_unfused(&mut x, std::hint::black_box(1e-3), 5.0, None);
            }
            acc += x[0];
        } else if hand_mode {
            let hand = handwritten::Bicycle::reference();
            let mut x = [0.0; 8];
            x.copy_from_slice(&x0);
            hand.run(std::hint::black_box(1e-3), 5.0, &mut x, |_t, x| {
                std::hint::black_box(x);
            });
            acc += x[0];
        } else {
            acc += generic_run::reference_run(&model, &x0)[0];
        }
    }
    println!("{acc}");
}
