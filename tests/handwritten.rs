//! The benchmarks' hand-written bicycles — Rust (benches/common/handwritten.rs) and C
//! (benches/c-baseline, -O3 -march=native) — equal the generic model to round-off, so
//! the ratios measured between them are fair ones.

#[path = "../benches/common/handwritten.rs"]
mod typed;

use jounce::solvers::{Rk4, Trace};
use jounce::vehicles::{build, reference_case, Layout};

/// The generic model's 5-s reference run (RK4 at 1 ms) and its starting state.
fn generic() -> (Trace, Vec<f64>) {
    let model = build(&reference_case(), Layout::Bicycle).unwrap();
    (Trace::record(&model, &mut Rk4::new(1e-3), 5.0).unwrap(), model.static_state())
}

/// The largest difference between `states` (the state after each step) and the
/// generic run's, each coordinate relative to its own peak excursion from static.
fn residual(generic: &Trace, xs: &[f64], states: &[[f64; 8]]) -> f64 {
    assert_eq!(generic.states.len(), states.len() + 1, "one state a step, the kink's split step inside one");
    let mut worst = 0.0f64;
    for i in 0..8 {
        let peak = generic.states.iter().map(|s| (s[i] - xs[i]).abs()).fold(0.0, f64::max);
        let d = generic.states[1..].iter().zip(states).map(|(a, b)| (a[i] - b[i]).abs()).fold(0.0, f64::max);
        worst = worst.max(d / peak);
    }
    worst
}

fn start(xs: &[f64]) -> [f64; 8] {
    let mut x = [0.0; 8];
    x.copy_from_slice(xs);
    x
}

#[test]
fn the_handwritten_bicycle_is_the_generic_one() {
    let (trace, xs) = generic();
    let hand = |car: typed::Bicycle| {
        let mut states = Vec::new();
        car.run(1e-3, 5.0, &mut start(&xs), |_t, x| states.push(*x));
        residual(&trace, &xs, &states)
    };
    // The same arithmetic but for the order of additions: round-off, ~1e-14 of the peaks.
    let r = hand(typed::Bicycle::reference());
    assert!(r < 1e-10, "{r:e}");
    // Negative control: springs 1 % stiffer are visibly different.
    assert!(hand(typed::Bicycle::reference().with_spring_scale(1.01)) > 1e-3);
}

#[test]
fn the_c_bicycle_is_the_generic_one() {
    the_c_program_is_the_generic_one(jounce_c_baseline::run);
}

/// The C source built without contraction (`-ffp-contract=off`, the bench's unfused
/// peer) follows the generic model as closely: the same equations, each product rounded.
#[test]
fn the_unfused_c_bicycle_is_the_generic_one() {
    the_c_program_is_the_generic_one(jounce_c_baseline::run_unfused);
}

type CRun = fn(&mut [f64; 8], f64, f64, Option<&mut [f64]>) -> usize;

fn the_c_program_is_the_generic_one(run: CRun) {
    let (trace, xs) = generic();
    let n = jounce_c_baseline::steps(1e-3, 5.0);
    let mut flat = vec![0.0; 8 * n];
    let mut x = start(&xs);
    assert_eq!(run(&mut x, 1e-3, 5.0, Some(&mut flat)), n);
    let states: Vec<[f64; 8]> = flat.chunks_exact(8).map(start).collect();
    assert_eq!(x, states[n - 1], "the final state is the last row");
    // The same equations; C may fuse multiply-adds and order sums its own way, so
    // round-off grows along 5000 steps (3.5e-15 observed, 1.7e-15 unfused as the Rust one): allowed 1e-10 of the peaks, as for the Rust one
    // above, whose negative control (1 % stiffer springs, > 1e-3) shows the measure tells.
    let r = residual(&trace, &xs, &states);
    assert!(r < 1e-10, "{r:e}");
    // And the C run is not the Rust one copied: a started-late run (one step fewer) fails.
    let mut short = vec![0.0; 8 * (n - 1)];
    run(&mut start(&xs), 1e-3, 5.0 - 1e-3, Some(&mut short));
    let shifted: Vec<[f64; 8]> = std::iter::once(start(&xs)).chain(short.chunks_exact(8).map(start)).collect();
    assert!(residual(&trace, &xs, &shifted) > 1e-3, "a run a step behind is visibly different");
}
