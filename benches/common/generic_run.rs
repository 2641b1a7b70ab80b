//! The generic model's whole reference run, as every bench and example that times it
//! runs it: RK4 at 1 ms for 5 s from `x0` through `ModelSystem` (the compiled code, where
//! the caller compiled the model), each row handed to an observer that only keeps it
//! alive (`black_box`), so the run is not optimised away and records nothing.

use jounce::mbd::Model;
use jounce::solvers::{ModelSystem, Rk4, Solver};

/// The 5-s RK4 run at 1 ms from `x0`: the final state.
pub fn reference_run(model: &Model, x0: &[f64]) -> Vec<f64> {
    let mut x = x0.to_vec();
    let mut sys = ModelSystem::new(model);
    let mut obs = |_t: f64, x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        std::hint::black_box(x);
        Ok(())
    };
    Rk4::new(std::hint::black_box(1e-3)).solve(&mut sys, 0.0, 5.0, &mut x, &mut obs).unwrap();
    x
}
