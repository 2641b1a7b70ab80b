//! Studies: thousands of variants of one car, run on every core, and the trade-off
//! between comfort, road holding and travel they map out.
//!
//! A study file (TOML, [`spec::StudySpec`]) names a base config, a case (model, solver,
//! duration; optionally speed and road), factors (any numeric config key by its dotted
//! name, with a range or values), a design (full grid, Latin hypercube, Sobol; seeded)
//! and outputs (ride metrics, channel peaks: [`output::Output`]). [`Study::run`] runs
//! it into a tidy results table ([`results::Results`]: CSV and Parquet), resumably and
//! shardably; [`pareto::pareto_front`] finds its non-dominated designs.
//!
//! A design that cannot be built (a factor value the car cannot take) or run (a solver
//! failure) is a row with its reason, never the end of the study; a study file that is
//! wrong (an unknown key as a factor, an empty range, a design of no points) is an error
//! before anything runs.

pub mod case;
pub mod dampers;
pub mod design;
pub mod effects;
pub mod error;
pub mod identity;
pub mod optimize;
pub mod output;
pub mod pareto;
pub mod results;
pub mod run;
pub mod spec;

pub use error::StudyError;
pub use jounce_case::CaseSpec;
pub use results::{Results, Row};
pub use run::{Failure, RunOptions, Shard, Summary};
pub use spec::Study;
