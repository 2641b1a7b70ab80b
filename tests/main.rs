//! The root package's integration tests, one module a file, in one test binary: one
//! link instead of twenty (each linking diffsol, faer and Cranelift), which was most of a
//! cold `cargo test`. `alloc.rs` stays a binary of its own: its counting global allocator
//! would count every other test's allocations too.

mod common;

mod antiroll;
mod cli;
#[cfg(unix)]
mod contract;
mod convergence;
mod dampers;
mod design;
mod docs;
mod elements;
mod energy;
mod equivalence;
mod errors;
mod fmu;
mod handwritten;
mod hostile;
mod jacobian;
mod jit;
mod layout;
mod realtime;
mod semiactive;
mod solver_behaviour;
mod solvers;
mod statics;
mod study;
