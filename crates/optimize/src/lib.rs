//! Optimisers over a box of design variables, for studies that search instead of
//! sample.
//!
//! An optimiser here is *asked* for a generation of designs and *told* how each one
//! fared ([`Nsga2::ask`], [`Nsga2::tell`]); it never calls the model itself. That is
//! what lets a study evaluate a generation on its own pool (every core, or Dask from
//! Python), write every evaluation into its results table as it lands, and resume a
//! killed run by telling the optimiser the rows already on disk: a generation's
//! proposals depend only on the seed, the generation's number and the population the
//! earlier evaluations left, never on timing or thread count.
//!
//! - [`Nsga2`]: NSGA-II (Deb, Pratap, Agarwal and Meyarivan, 2002) — fast
//!   non-dominated sorting, crowding distance, binary tournaments, simulated binary
//!   crossover and polynomial mutation with Deb's bounded forms — with *constrained
//!   domination* (a feasible design beats an infeasible one; of two infeasible ones, the
//!   smaller total violation wins), so constraints on any output need no penalty weights,
//!   and a design that could not be evaluated ([`Outcome::Failed`]) loses to every design
//!   that could.
//! - [`Cmaes`]: CMA-ES (Hansen's tutorial defaults) for one objective, its candidates
//!   ranked by the same constrained domination — for "the best comfort with the dynamic
//!   tire load at most x and the travel at most y".
//! - [`hypervolume`]: the exact dominated hypervolume for two and three objectives.
//! - [`problems`]: ZDT1, ZDT2 and Deb's constrained CONSTR, with their known fronts and
//!   hypervolumes — what the optimisers are tested against.
//!
//! Why not a crate: the ones on crates.io (`moors`, `nsga_rs`, `nsga`,
//! `scirs2-optimize`'s module, `math-optimisation`) each drive the loop themselves
//! through a fitness closure over the whole population, draw from a generator whose state
//! is not tied to the generation, and resume (where they do) from their own JSON. jounce
//! needs the inverse — ask/tell, a stream per generation, resume from a results table — and
//! the algorithm is a few hundred lines whose every step is tested here against problems
//! with known answers, with ablated variants as negative controls.

mod cmaes;
mod nsga2;
mod pareto;

pub mod hypervolume;
pub mod problems;

pub use cmaes::{Cmaes, CmaesSettings};
pub use nsga2::{Individual, Nsga2, Nsga2Settings, Survival};
pub use pareto::{constrained_dominates, non_dominated_fronts};

/// How a design fared.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// It was evaluated: its objectives (each minimised) and its total constraint
    /// violation (0 when every constraint holds, else the sum of the amounts by which
    /// they are broken, each in units the caller chose to make comparable).
    Evaluated {
        /// The objectives, each minimised.
        objectives: Vec<f64>,
        /// Total constraint violation, ≥ 0; 0 is feasible.
        violation: f64,
    },
    /// It could not be evaluated (a run that failed, a design outside what the model
    /// accepts): it loses to every evaluated design, and stays out of the front.
    Failed,
}

impl Outcome {
    /// A feasible evaluation.
    pub fn feasible(objectives: Vec<f64>) -> Outcome {
        Outcome::Evaluated { objectives, violation: 0.0 }
    }

    /// Evaluated, and every constraint holds.
    pub fn is_feasible(&self) -> bool {
        matches!(self, Outcome::Evaluated { violation, .. } if *violation == 0.0)
    }

    /// The objectives of an evaluated design.
    pub fn objectives(&self) -> Option<&[f64]> {
        match self {
            Outcome::Evaluated { objectives, .. } => Some(objectives),
            Outcome::Failed => None,
        }
    }

    /// The violation, `+∞` for a failed design.
    pub fn violation(&self) -> f64 {
        match self {
            Outcome::Evaluated { violation, .. } => *violation,
            Outcome::Failed => f64::INFINITY,
        }
    }
}

/// What an optimiser refuses: each names the setting or input, its value and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OptimizeError {
    /// A setting out of its range.
    #[error("optimizer.{key} = {value}: {reason}")]
    Setting {
        /// The setting's name.
        key: &'static str,
        /// Its value, as given.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// A variable's bounds that are not a finite, non-empty interval.
    #[error("variable {index} has bounds [{lo}, {hi}]: they must be finite with lo < hi")]
    Bounds {
        /// The variable's index.
        index: usize,
        /// Its lower bound.
        lo: f64,
        /// Its upper bound.
        hi: f64,
    },
    /// An answer that does not fit the question.
    #[error("told {got}: {reason}")]
    Told {
        /// What was told.
        got: String,
        /// Why it does not fit.
        reason: String,
    },
}
