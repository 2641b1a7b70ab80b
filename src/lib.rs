//! # jounce — a workbench for vehicle ride (vertical) dynamics
//!
//! This facade re-exports the workspace crates:
//! - [`mbd`]: the generic multibody core (bodies, force elements and laws, road
//!   contacts, static equilibrium, outputs);
//! - [`solvers`]: the solver trait, RK4 and the run helpers;
//! - [`vehicles`]: vehicle specs, presets, and the quarter/bicycle/full assemblies;
//! - [`linear`]: the model linearised about its static state (modes, FRFs, equivalent linearisation);
//! - [`validation`]: the checks (force balance, damping law, equivalence, energy, …);
//! - [`figures`]: the seed paper's Figs. 3–11 as data, SVG and PNG, and the HTML report;
//! - [`roads`]: ISO 8608 random roads, road files, spectra;
//! - [`ride`]: ISO 2631-1 weightings and the ride metrics, in time and in frequency;
//! - `jit` (feature `jit`, opt-in: `--features jit`): a model's right-hand side as machine code (`jounce_jit`).
//!
//! ```
//! use jounce::solvers::{Rk4, Trace};
//! use jounce::vehicles::{build, reference_case, Layout};
//!
//! let model = build(&reference_case(), Layout::Bicycle).unwrap();
//! let trace = Trace::record(&model, &mut Rk4::new(1e-3), 0.5).unwrap();
//! let pitch = trace.column("body.pitch");
//! assert_eq!(pitch.len(), 501);
//! assert_eq!(pitch[0], 0.0); // starts at static equilibrium
//! ```

pub use jounce_case as case;
pub mod gallery;
pub use jounce_figures as figures;
#[cfg(feature = "jit")]
pub use jounce_jit as jit;
pub use jounce_linear as linear;
pub use jounce_mbd as mbd;
pub use jounce_ride as ride;
pub use jounce_roads as roads;
pub use jounce_solvers as solvers;
pub use jounce_study as study;
pub use jounce_validation as validation;
pub use jounce_vehicles as vehicles;

/// The README's Rust example is compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
mod readme {}
