//! One 5-s diffsol BDF run (rtol 1e-6) of the bicycle — generic, or the benchmarks'
//! hand-written system with `hand` — for instruction-count profiling, the
//! reproducible companion of `cargo bench --bench abstraction -- abstraction_bdf`:
//! `cargo build --profile profiling --examples`, then `valgrind --tool=callgrind target/profiling/examples/bdf_loop [hand]`.
#[path = "../benches/common/handwritten.rs"]
mod handwritten;

use jounce::solvers::{Adaptive, Method, ModelSystem, Solver};
use jounce::vehicles::{build, reference_case, Layout};

fn main() {
    let model = build(&reference_case(), Layout::Bicycle).unwrap();
    let mut x = model.static_state();
    let mut s = Adaptive::new(Method::Bdf);
    s.dt_out = 1e-2;
    let mut obs = |_t: f64, x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        std::hint::black_box(x);
        Ok(())
    };
    let stats = if std::env::args().nth(1).as_deref() == Some("hand") {
        let mut sys = handwritten::HandSystem::new(handwritten::Bicycle::reference());
        s.solve(&mut sys, 0.0, 5.0, &mut x, &mut obs).unwrap()
    } else {
        // The compiled right-hand side; its compiling (~6.6 M instructions) is counted
        // too, and makes up most of what is left of the gap.
        jounce_jit::compile(&model);
        let mut sys = ModelSystem::new(&model);
        s.solve(&mut sys, 0.0, 5.0, &mut x, &mut obs).unwrap()
    };
    println!("{} steps, {} rhs, {} jacobians, body.z {:.6e}", stats.steps, stats.rhs_evals, stats.jac_evals, x[0]);
}
