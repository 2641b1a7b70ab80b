//! A tight loop over the bicycle's right-hand side — generic (compiled), the core's evaluation (uncompiled)
//! with `tape`, the structure's shared code with `shared` (parameters loaded from the model's array), or the
//! benchmarks' hand-written baseline with `hand` — for instruction-count profiling:
//! `cargo build --profile profiling --examples`, then `valgrind --tool=callgrind target/profiling/examples/rhs_loop [tape|shared|hand]`.
#[path = "../benches/common/handwritten.rs"]
mod handwritten;

use jounce::vehicles::{build, reference_case, Layout};

fn main() {
    let model = build(&reference_case(), Layout::Bicycle).unwrap();
    let mut x = model.static_state();
    x[4] = 0.1;
    x[5] = 0.05;
    let n = 1_000_000;
    let mut acc = 0.0;
    if std::env::args().nth(1).as_deref() == Some("hand") {
        let hand = handwritten::Bicycle::reference();
        let mut xa = [0.0; 8];
        xa.copy_from_slice(&x);
        let mut dx = [0.0; 8];
        for i in 0..n {
            let t = 0.3 + 1e-9 * i as f64;
            hand.rhs(t, t, std::hint::black_box(&xa), &mut dx);
            // All of ẋ is used: otherwise the road (which only the wheels feel) is dead code.
            acc += std::hint::black_box(&mut dx)[5];
        }
    } else if std::env::args().nth(1).as_deref() == Some("tape") {
        let mut ws = model.workspace();
        let mut dx = vec![0.0; x.len()];
        for i in 0..n {
            model.rhs_interpreted(&mut ws, 0.3 + 1e-9 * i as f64, std::hint::black_box(&x), &mut dx);
            acc += std::hint::black_box(&mut dx)[5];
        }
    } else {
        if std::env::args().nth(1).as_deref() == Some("shared") {
            jounce_jit::compile_shared(&model);
        } else {
            jounce_jit::compile(&model);
        }
        let mut ws = model.workspace();
        let mut dx = vec![0.0; x.len()];
        for i in 0..n {
            model.rhs(&mut ws, 0.3 + 1e-9 * i as f64, std::hint::black_box(&x), &mut dx);
            acc += std::hint::black_box(&mut dx)[5];
        }
    }
    println!("{acc}");
}
