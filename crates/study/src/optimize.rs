//! A study that searches: `[optimizer]` in a study file, run generation by generation
//! by [`Study::optimize`].
//!
//! The optimiser (`jounce_optimize::Nsga2`, or `Cmaes` for one objective) proposes a
//! generation in the unit cube of
//! the factors (a factor's `scale` maps it, as it maps a sampled design's coordinate);
//! the generation runs on the study's pool, each design as a sampled study's design
//! runs ([`crate::run::evaluate`]), and lands in the results table as a row like any
//! other — design `g·population + k` is generation `g`'s `k`-th — so `pareto`, `plot`
//! and Python read an optimisation as they read a study. Each generation is appended to
//! the results' journal and synced before the next is asked for.
//!
//! **Resume.** A generation's proposals depend on the seed, its number and the
//! population the earlier outcomes left; so a rerun replays: it asks, finds each proposal
//! in the table (factor values bit for bit, or the file is refused as another study's),
//! tells the outcomes found, and runs only the designs that are missing. A killed run
//! resumes to the same bytes as an uninterrupted one, whatever the thread count.
//!
//! **Outcomes.** Objectives are outputs, minimised or maximised (a maximised one is told
//! negated). A constraint bounds an output (`max`, `min`); its violation is the excess
//! over the bound divided by the bound's magnitude (by 1 for a bound of 0, in the
//! output's unit), and a design's violation the sum of its constraints'. A design that
//! fails as a property of its values or of its run ([`Failure::Infeasible`],
//! [`Failure::Numerical`]) is a failed design, which every evaluated one dominates; a
//! defect ([`Failure::Defect`]) stops the optimisation (the generation's other rows are
//! saved, and a rerun runs that design again).

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use jounce_optimize::{Cmaes, Nsga2, OptimizeError, Outcome};
use rayon::prelude::*;

use crate::error::StudyError;
use crate::results::{write_atomic, Journal, Results, Row};
use crate::run::{evaluate, guarded, Failure};
use crate::spec::Study;
pub use crate::spec::{ConstraintSpec, Method, Optimizer, OptimizerSpec};

fn invalid(key: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> StudyError {
    StudyError::Invalid(jounce_mbd::ParamError::new(key, value.to_string(), reason))
}

/// What one generation left, as [`Study::optimize`] reports it.
#[derive(Clone, Debug, PartialEq)]
pub struct Generation {
    /// Its number (0: the initial population).
    pub generation: usize,
    /// Evaluations so far.
    pub evaluations: usize,
    /// Of them, found in the results file (a resume).
    pub resumed: usize,
    /// Failed designs in this generation.
    pub failed: usize,
    /// Evaluated designs that break a constraint, in this generation.
    pub infeasible: usize,
    /// Designs on the population's feasible front.
    pub front: usize,
    /// The front's hypervolume for the reference point (NSGA-II, two or three
    /// objectives).
    pub hypervolume: Option<f64>,
    /// The best feasible objective so far, in the output's unit (CMA-ES).
    pub best: Option<f64>,
}

/// A search's method, asked and told alike, in the factors' unit cube.
#[derive(Clone, Debug)]
enum Search {
    Nsga2(Nsga2),
    Cmaes(Cmaes),
}

impl Search {
    fn new(spec: &OptimizerSpec, n: usize) -> Result<Search, OptimizeError> {
        let unit = vec![(0.0, 1.0); n];
        Ok(match spec.method {
            crate::spec::Method::Nsga2 => Search::Nsga2(Nsga2::new(unit, spec.settings())?),
            crate::spec::Method::Cmaes => Search::Cmaes(Cmaes::new(unit, spec.cmaes_settings())?),
        })
    }

    fn done(&self) -> bool {
        match self {
            Search::Nsga2(o) => o.done(),
            Search::Cmaes(o) => o.done(),
        }
    }

    fn generation(&self) -> usize {
        match self {
            Search::Nsga2(o) => o.generation(),
            Search::Cmaes(o) => o.generation(),
        }
    }

    fn ask(&mut self) -> Vec<Vec<f64>> {
        match self {
            Search::Nsga2(o) => o.ask().to_vec(),
            Search::Cmaes(o) => o.ask().to_vec(),
        }
    }

    fn tell(&mut self, outcomes: Vec<Outcome>) -> Result<(), OptimizeError> {
        match self {
            Search::Nsga2(o) => o.tell(outcomes),
            Search::Cmaes(o) => o.tell(outcomes),
        }
    }

    /// The feasible front (NSGA-II), or the best feasible design (CMA-ES).
    fn front(&self) -> Vec<Vec<f64>> {
        match self {
            Search::Nsga2(o) => o.front().map(|i| i.x.clone()).collect(),
            Search::Cmaes(o) => {
                o.best().filter(|(_, out)| out.is_feasible()).map(|(x, _)| x.to_vec()).into_iter().collect()
            }
        }
    }

    fn hypervolume(&self, reference: &[f64]) -> Option<f64> {
        match self {
            Search::Nsga2(o) => o.hypervolume(reference),
            Search::Cmaes(_) => None,
        }
    }

    /// The best feasible objective told (CMA-ES; as told, i.e. minimised).
    fn best(&self) -> Option<f64> {
        match self {
            Search::Nsga2(_) => None,
            Search::Cmaes(o) => {
                o.best().filter(|(_, out)| out.is_feasible()).and_then(|(_, out)| out.objectives().map(|f| f[0]))
            }
        }
    }
}

/// How [`Study::optimize`] runs.
pub struct OptimizeOptions<'a> {
    /// Threads (0: one per core); the results are the same bytes for any count.
    pub threads: usize,
    /// Called after each generation.
    pub progress: &'a (dyn Fn(&Generation) + Sync),
    /// Set (e.g. by Ctrl-C) to stop after the generation running.
    pub stop: Option<&'a AtomicBool>,
    /// Run designs beyond the cost guards.
    pub allow_large: bool,
    /// Evaluates a generation's designs elsewhere (a Dask cluster, from Python) instead
    /// of on the pool: given the designs' factor values and whether they are the final
    /// check's (`[scenarios] check`), their outcomes in order, each as
    /// [`Study::evaluate_designs`] gives it there. An evaluator that fails (a cluster
    /// lost) stops the search as a defect does; the generations before it are saved.
    pub evaluator: Option<&'a Evaluator<'a>>,
}

/// A generation's designs evaluated elsewhere ([`OptimizeOptions::evaluator`]).
pub type Evaluator<'a> = dyn Fn(&[Vec<f64>], bool) -> Result<Vec<Result<Vec<f64>, Failure>>, String> + Sync + 'a;

impl Study {
    /// Runs the optimisation of `[optimizer]` into `results` (CSV) and `parquet`,
    /// resuming from what `results` and its journal hold; returns every generation's
    /// report. Refused for a study without `[optimizer]`.
    pub fn optimize(
        &self,
        results: &Path,
        parquet: &Path,
        opts: &OptimizeOptions,
    ) -> Result<Vec<Generation>, StudyError> {
        let opt = self.optimizer.as_ref().ok_or_else(|| {
            invalid("optimizer", "", "missing: `study optimize` runs a study file with an [optimizer] section")
        })?;
        self.check_results_paths(results, parquet)?;
        let spec = &opt.spec;
        let n = spec.population;
        self.cost(n * (spec.generations + 1), opts.threads)?.check(opts.allow_large)?;
        let _lock = crate::run::lock(results)?;
        let started = results.exists() || crate::results::journal_path(results).exists();
        let mut table = if started { self.read_rows(results)? } else { self.empty_table() };
        if !started {
            write_atomic(&crate::identity::identity_path(results), self.identity().to_json().as_bytes())?;
        }
        let mut journal = Journal::open(results, &table)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(opts.threads)
            .build()
            .map_err(|e| invalid("threads", opts.threads, e.to_string()))?;
        let bad = |reason: String| StudyError::Results { path: results.display().to_string(), line: None, reason };
        let mut nsga = Search::new(spec, self.factors.len()).map_err(|e| invalid("optimizer", "", e.to_string()))?;
        let mut reference = spec
            .reference
            .clone()
            .map(|r| r.iter().zip(&opt.objectives).map(|(v, &(_, sign))| sign * v).collect::<Vec<f64>>());
        let mut reports = vec![];
        let mut evaluations = 0;
        while !nsga.done() {
            let g = nsga.generation();
            let designs: Vec<Vec<f64>> =
                nsga.ask().into_iter().map(|u| self.factors.iter().zip(&u).map(|(f, &u)| f.at(u)).collect()).collect();
            let first = g * n;
            // This generation's rows already in the file, checked against the proposals.
            let mut found: Vec<Option<Row>> = vec![None; n];
            for r in table.rows.iter().filter(|r| (first..first + n).contains(&r.design)) {
                let p = &designs[r.design - first];
                if p.iter().map(|v| v.to_bits()).ne(r.factors.iter().map(|v| v.to_bits())) {
                    return Err(bad(format!(
                        "design {} has factor values {:?}, this optimisation proposes {:?}: the file is another \
                         study's",
                        r.design, r.factors, p
                    )));
                }
                found[r.design - first] = Some(r.clone());
            }
            let resumed = found.iter().filter(|r| r.is_some()).count();
            if resumed < n && opts.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                journal.finish(results, &table)?;
                return Err(StudyError::Stopped { done: evaluations, total: n * (spec.generations + 1) });
            }
            let todo: Vec<usize> = (0..n).filter(|&k| found[k].is_none()).collect();
            let asked: Vec<Vec<f64>> = todo.iter().map(|&k| designs[k].clone()).collect();
            let ran = match self.run_generation(&asked, false, &pool, opts) {
                Ok(ran) => ran,
                Err(reason) => {
                    journal.finish(results, &table)?;
                    return Err(bad(format!("generation {g}'s designs could not be evaluated: {reason}")));
                }
            };
            let ran: Vec<(usize, Result<Vec<f64>, Failure>)> = todo.iter().copied().zip(ran).collect();
            let mut rows = vec![];
            let mut defect = None;
            for (k, outcome) in ran {
                match outcome {
                    Err(Failure::Defect(m)) => {
                        defect.get_or_insert((first + k, m));
                    }
                    outcome => rows.push(Row {
                        design: first + k,
                        factors: designs[k].clone(),
                        outcome: outcome.map_err(|f| f.to_string()),
                    }),
                }
            }
            journal.append(&table, &rows)?;
            for r in &rows {
                found[r.design - first] = Some(r.clone());
            }
            table.rows.extend(rows);
            table.rows.sort_by_key(|r| r.design);
            if let Some((design, message)) = defect {
                journal.finish(results, &table)?;
                return Err(StudyError::Results {
                    path: results.display().to_string(),
                    line: None,
                    reason: format!(
                        "design {design} met a defect (please report): {message}; the rows so far are saved"
                    ),
                });
            }
            let outcomes: Vec<Outcome> =
                found.iter().map(|r| opt.outcome(&r.as_ref().expect("every design ran").outcome)).collect();
            let failed = outcomes.iter().filter(|o| **o == Outcome::Failed).count();
            let infeasible = outcomes
                .iter()
                .filter(|o| matches!(o, Outcome::Evaluated { violation, .. } if *violation > 0.0))
                .count();
            if reference.is_none() && matches!(nsga, Search::Nsga2(_)) {
                reference = default_reference(&outcomes);
            }
            nsga.tell(outcomes).map_err(|e| invalid("optimizer", "", e.to_string()))?;
            evaluations += n;
            let report = Generation {
                generation: g,
                evaluations,
                resumed,
                failed,
                infeasible,
                front: nsga.front().len(),
                hypervolume: reference.as_deref().and_then(|r| nsga.hypervolume(r)),
                best: nsga.best().map(|b| b * opt.objectives[0].1),
            };
            (opts.progress)(&report);
            reports.push(report);
        }
        journal.finish(results, &table)?;
        write_atomic(parquet, &table.to_parquet(parquet)?)?;
        write_atomic(&convergence_path(results), convergence_csv(&reports).as_bytes())?;
        if !self.check.is_empty() {
            let check = self.check_front(&nsga, &table, &pool, opts).map_err(bad)?;
            write_atomic(&check_path(results), &check.to_csv())?;
        }
        Ok(reports)
    }

    /// The final population's feasible front run again in the check's scenarios
    /// (`[scenarios] check`: fresh road seeds): a row per design, under its index in the
    /// search's table, in design order.
    fn check_front(
        &self,
        nsga: &Search,
        table: &Results,
        pool: &rayon::ThreadPool,
        opts: &OptimizeOptions,
    ) -> Result<Results, String> {
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
        let mut designs: Vec<(usize, Vec<f64>)> = nsga
            .front()
            .into_iter()
            .filter_map(|x| {
                let values: Vec<f64> = self.factors.iter().zip(&x).map(|(f, &u)| f.at(u)).collect();
                // Its first row in the table (a search proposes no design twice).
                table.rows.iter().find(|r| bits(&r.factors) == bits(&values)).map(|r| (r.design, values))
            })
            .collect();
        designs.sort_by_key(|d| d.0);
        designs.dedup_by_key(|d| d.0);
        let values: Vec<Vec<f64>> = designs.iter().map(|d| d.1.clone()).collect();
        let ran = self.run_generation(&values, true, pool, opts)?;
        let rows = designs
            .into_iter()
            .zip(ran)
            .map(|((design, factors), outcome)| Row { design, factors, outcome: outcome.map_err(|f| f.to_string()) })
            .collect();
        Ok(Results { rows, ..self.empty_table() })
    }

    /// Designs of a search evaluated by the options' evaluator, or on the pool; an
    /// evaluator that gives another count of outcomes is refused.
    fn run_generation(
        &self,
        designs: &[Vec<f64>],
        check: bool,
        pool: &rayon::ThreadPool,
        opts: &OptimizeOptions,
    ) -> Result<Vec<Result<Vec<f64>, Failure>>, String> {
        let Some(evaluator) = opts.evaluator else {
            let study = if check { &self.checked() } else { self };
            return Ok(
                pool.install(|| designs.par_iter().map(|x| study.evaluate_design(x, opts.allow_large)).collect())
            );
        };
        let ran = evaluator(designs, check)?;
        if ran.len() != designs.len() {
            return Err(format!("the evaluator gave {} outcomes for {} designs", ran.len(), designs.len()));
        }
        Ok(ran)
    }

    /// The study whose scenarios are the final check's.
    fn checked(&self) -> Study {
        let mut checked = self.clone();
        checked.scenarios = self.check.clone();
        checked
    }

    /// Designs of a search (factor values, in the factors' order) evaluated here, one
    /// after another, in its scenarios or (`check`) in the final check's: what a search's
    /// [`OptimizeOptions::evaluator`] runs on a cluster's worker. The same outcomes, bit
    /// for bit, as the search's own pool gives.
    pub fn evaluate_designs(
        &self,
        designs: &[Vec<f64>],
        check: bool,
        allow_large: bool,
    ) -> Vec<Result<Vec<f64>, Failure>> {
        let study = if check { &self.checked() } else { self };
        designs.iter().map(|x| study.evaluate_design(x, allow_large)).collect()
    }

    /// One design of a search, its panics caught as defects: what the pool and an
    /// evaluator elsewhere both run.
    fn evaluate_design(&self, x: &[f64], allow_large: bool) -> Result<Vec<f64>, Failure> {
        guarded(|| evaluate(self, x, allow_large, None))
    }

    /// The rows (indices into `t.rows`) no other row dominates over the output columns
    /// `cols`, each minimised — for a search (`[optimizer]`), as it searched: its
    /// maximised objectives maximised, and only the designs that keep its constraints
    /// (constrained domination's feasible front). What `study pareto` and `study plot`
    /// draw, and docs/dampers.md's tables read.
    pub fn front(&self, t: &Results, cols: &[usize]) -> Vec<usize> {
        let opt = self.optimizer.as_ref();
        let sign = |c: usize| opt.and_then(|o| o.objectives.iter().find(|&&(k, _)| k == c)).map_or(1.0, |&(_, g)| g);
        let pts: Vec<Vec<f64>> = t
            .rows
            .iter()
            .map(|r| match &r.outcome {
                Ok(v) if opt.is_none_or(|o| o.outcome(&r.outcome).is_feasible()) => {
                    cols.iter().map(|&c| sign(c) * v[c]).collect()
                }
                _ => vec![f64::NAN; cols.len()],
            })
            .collect();
        crate::pareto::pareto_front(&pts)
    }

    /// The rows of a results file and its journal, its identity checked, before any
    /// design is known (an optimisation's designs are known as it replays).
    pub(crate) fn read_rows(&self, path: &Path) -> Result<Results, StudyError> {
        self.identity().check(path)?;
        let mut t = self.empty_table();
        if path.exists() || !crate::results::journal_path(path).exists() {
            t.read_csv(path)?;
        }
        let journal = Journal::read(path, &t)?;
        let fresh: Vec<Row> =
            journal.into_iter().filter(|j| t.rows.binary_search_by_key(&j.design, |r| r.design).is_err()).collect();
        t.rows.extend(fresh);
        t.rows.sort_by_key(|r| r.design);
        Ok(t)
    }
}

/// Each objective's worst feasible value plus a tenth of its spread (or of its
/// magnitude, or 1, where all are equal): a reference every feasible design of the
/// initial generation lies strictly below. `None` without a feasible design.
fn default_reference(outcomes: &[Outcome]) -> Option<Vec<f64>> {
    let feasible: Vec<&[f64]> = outcomes.iter().filter(|o| o.is_feasible()).filter_map(|o| o.objectives()).collect();
    let m = feasible.first()?.len();
    Some(
        (0..m)
            .map(|j| {
                let (lo, hi) = feasible
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), f| (lo.min(f[j]), hi.max(f[j])));
                let spread = if hi > lo {
                    hi - lo
                } else if hi != 0.0 {
                    hi.abs()
                } else {
                    1.0
                };
                hi + 0.1 * spread
            })
            .collect(),
    )
}

/// The final check's table beside a results file: `<results>.check.csv`, the search's
/// front in `[scenarios] check`'s scenarios.
pub fn check_path(results: &Path) -> std::path::PathBuf {
    crate::identity::beside(results, ".check.csv")
}

/// The convergence table beside a results file: `<results>.convergence.csv`.
pub fn convergence_path(results: &Path) -> std::path::PathBuf {
    crate::identity::beside(results, ".convergence.csv")
}

/// One row per generation: its number, the evaluations so far, failed and infeasible
/// designs, the front's size and hypervolume (NSGA-II) or the best objective (CMA-ES).
fn convergence_csv(reports: &[Generation]) -> String {
    let mut s = String::from("generation,evaluations,failed,infeasible,front,hypervolume,best\n");
    for r in reports {
        let hv = r.hypervolume.map(|h| h.to_string()).unwrap_or_default();
        let best = r.best.map(|h| h.to_string()).unwrap_or_default();
        s += &format!("{},{},{},{},{},{hv},{best}\n", r.generation, r.evaluations, r.failed, r.infeasible, r.front);
    }
    s
}
