//! Running a study: each design built from the base config and its factor values, run
//! with the case's solver, and measured; designs in parallel on a rayon pool, in
//! batches, each batch appended to the results' journal and synced (one write, one
//! fsync) so that a killed run loses at most the batch it was running, the sorted table
//! written once at the end, and a rerun skips every design already in the table or its
//! journal.
//!
//! Each design depends only on its own values (no state is shared between designs), and
//! rows are collected in design order, so the table is the same bytes whatever the
//! thread count, the batch size, the shard split or the interruptions.

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use jounce_vehicles::VehicleSpec;
use rayon::prelude::*;

use crate::case::{recorded, study_error};
use crate::error::StudyError;
use crate::results::{write_atomic, Journal, Results, Row};
use crate::spec::Study;
use jounce_case::Allow;
use jounce_solvers::cost::RunCost;

fn invalid(key: &str, value: impl ToString, reason: impl Into<String>) -> StudyError {
    StudyError::Invalid(jounce_mbd::ParamError::new(key, value.to_string(), reason))
}

/// Why a design has no outputs, in the kinds an optimiser must tell apart. Its text
/// (`Display`) is the message alone, as the results table's `error` column holds it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Failure {
    /// The design is not a car this case can run: a value refused (a negative
    /// stiffness, a geometry that does not add up, a seat off the body) or a case guard's
    /// refusal (cost, stability). A property of the design: an optimiser penalises it.
    Infeasible(String),
    /// The run failed: the solver's own message, or an output that is not finite. It
    /// may pass with other solver settings; an optimiser counts it as a failed design
    /// and says how many there were.
    Numerical(String),
    /// A defect: a panic inside jounce, or a trace that could not be written. Not a
    /// property of the design: a run that searches stops on it.
    Defect(String),
}

impl Failure {
    /// The kind's name: `infeasible`, `numerical` or `defect`.
    pub fn kind(&self) -> &'static str {
        match self {
            Failure::Infeasible(_) => "infeasible",
            Failure::Numerical(_) => "numerical",
            Failure::Defect(_) => "defect",
        }
    }

    /// The same failure, its message prefixed with where it happened.
    pub fn within(self, context: &str) -> Failure {
        match self {
            Failure::Infeasible(m) => Failure::Infeasible(format!("{context}: {m}")),
            Failure::Numerical(m) => Failure::Numerical(format!("{context}: {m}")),
            Failure::Defect(m) => Failure::Defect(format!("{context}: {m}")),
        }
    }

    /// The message.
    pub fn message(&self) -> &str {
        match self {
            Failure::Infeasible(m) | Failure::Numerical(m) | Failure::Defect(m) => m,
        }
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.message())
    }
}

fn infeasible(e: impl std::fmt::Display) -> Failure {
    Failure::Infeasible(e.to_string())
}

/// Runs one design point: its outputs, or why it failed, typed ([`Failure`]): the
/// config's, the build's or the case's guards' refusal (infeasible), the solver's own
/// message or an output that is not finite (numerical), or a trace that could not be
/// written (a defect). Each design is guarded as any run is (`jounce_case`: the cost guard unless
/// `allow_large` — a factor such as a controller's `sample_hz` sets the cost design by
/// design —, the road's length, RK4's stability bound).
pub fn evaluate(study: &Study, point: &[f64], allow_large: bool, trace_to: Option<&Path>) -> Result<Vec<f64>, Failure> {
    let table = study.table(point).map_err(|(k, r)| Failure::Infeasible(format!("{k}: {r}")))?;
    if study.scenarios.is_empty() {
        return evaluate_car(study, table, allow_large, trace_to);
    }
    // Every scenario's run, then each output's aggregate over them.
    let mut runs = Vec::with_capacity(study.scenarios.len());
    for (k, sc) in study.scenarios.iter().enumerate() {
        let mut t = table.clone();
        for (key, v) in sc {
            crate::spec::set(&mut t, key, v.clone()).map_err(|r| Failure::Infeasible(format!("{key}: {r}")))?;
        }
        let trace = trace_to.map(|p| p.with_extension(format!("s{k}.csv")));
        let run = evaluate_car(study, t, allow_large, trace.as_deref()).map_err(|f| {
            let named: Vec<String> = sc.iter().map(|(k, v)| format!("{k} = {v}")).collect();
            f.within(&format!("scenario {k} ({})", named.join(", ")))
        })?;
        runs.push(run);
    }
    Ok(study
        .outputs
        .iter()
        .enumerate()
        .map(|(j, o)| {
            let column: Vec<f64> = runs.iter().map(|r| r[j]).collect();
            match o {
                crate::output::Output::Over(agg, _) => agg.of(&column),
                _ => column[0],
            }
        })
        .collect())
}

/// One run of the car `table` describes: its outputs (for an aggregated output, its
/// inner output's value), or why it failed.
fn evaluate_car(
    study: &Study,
    table: toml::Table,
    allow_large: bool,
    trace_to: Option<&Path>,
) -> Result<Vec<f64>, Failure> {
    let spec = VehicleSpec::from_table(table, &study.origin, &study.dir).map_err(infeasible)?;
    let case = study.case.case(spec, recorded(&study.case)).map_err(|e| infeasible(study_error(e)))?;
    let model = case.model().map_err(infeasible)?;
    let (mut solver, _) = case
        .start_design(&model, true, Allow { large: allow_large, unstable: false }, study.runs())
        .map_err(infeasible)?;
    // The study's points of the body, and the design's own seats on their cushions (a
    // factor may move or soften them).
    let seats: Vec<jounce_ride::Seat> =
        study.seats.iter().cloned().chain(jounce_ride::Seat::of_config(&case.car)).collect();
    // Nothing is stored but what a weighting needs: the metrics are taken as the run
    // goes (`RideAccumulator`), and the trace's channels only where asked (`case.record`).
    let channels: Vec<usize> = study.outputs.iter().filter_map(|o| o.channel(&model)).collect();
    let mut metrics = jounce_ride::RideAccumulator::new(&model, &seats, case.skip, &channels).map_err(infeasible)?;
    // Room for the run's rows up front (at most a million: beyond, the buffers grow).
    metrics.reserve(((case.t_end / case.settings.dt_out()).ceil() as usize + 1).min(1 << 20));
    let cols = match trace_to {
        Some(_) => case.columns(&model).map_err(|e| infeasible(study_error(e)))?,
        None => vec![],
    };
    let mut text = Vec::new();
    if !cols.is_empty() {
        jounce_case::write_csv_header(&model, &cols, &mut text).map_err(|e| Failure::Defect(e.to_string()))?;
    }
    let run = if cols.is_empty() {
        // Rows of the channels the metrics read, and nothing else.
        let columns = metrics.columns().to_vec();
        solver.simulate_states_of(&model, case.t_end, &columns, |row, x| {
            metrics.push(row, x);
            Ok(())
        })
    } else {
        solver.simulate_states(&model, case.t_end, |row, x| {
            metrics.push_channels(row, x);
            jounce_case::write_csv_row(row, &cols, &mut text)?;
            Ok(())
        })
    };
    run.map_err(|e| Failure::Numerical(format!("the run failed: {e}")))?;
    if let (Some(path), false) = (trace_to, cols.is_empty()) {
        write_atomic(path, &text).map_err(|e| Failure::Defect(format!("its trace {}: {e}", path.display())))?;
    }
    // Only the weighted signals the outputs read: a full-window FFT each.
    let weighs = study.outputs.iter().fold(jounce_ride::Weighs::NOTHING, |w, o| w.and(o.weighs()));
    let (metrics, stats) = metrics.finish_weighing(weighs).map_err(|e| Failure::Numerical(e.to_string()))?;
    let mut stats = stats.into_iter();
    let mut out = Vec::with_capacity(study.outputs.len());
    for o in &study.outputs {
        let channel = o.channel(&model).map(|_| stats.next().expect("one for each channel output"));
        let v = o.value(&metrics, channel);
        if !v.is_finite() {
            return Err(Failure::Numerical(format!("{o} = {v}: not finite")));
        }
        out.push(v);
    }
    Ok(out)
}

/// The folder of a study's traces (`case.record`): beside its results, `<results>.traces`,
/// one `design-<i>.csv` a design.
pub fn traces_dir(results: &Path) -> std::path::PathBuf {
    let mut name = results.file_name().unwrap_or_default().to_os_string();
    name.push(".traces");
    results.with_file_name(name)
}

/// Runs `f`, turning a panic (a defect, not a property of the design) into that design's
/// [`Failure::Defect`], so that it cannot end the study and lose the batch around it. A
/// failure's message is made one line (a row of a table is one line, and the journal's
/// torn-record rule relies on it).
pub fn guarded(f: impl FnOnce() -> Result<Vec<f64>, Failure>) -> Result<Vec<f64>, Failure> {
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|p| {
        let msg = p.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| p.downcast_ref::<String>().cloned());
        Err(Failure::Defect(format!("internal error (please report): {}", msg.unwrap_or_else(|| "a panic".into()))))
    });
    let one_line =
        |e: String| if e.contains(['\n', '\r']) { e.split_whitespace().collect::<Vec<_>>().join(" ") } else { e };
    outcome.map_err(|e| match e {
        Failure::Infeasible(m) => Failure::Infeasible(one_line(m)),
        Failure::Numerical(m) => Failure::Numerical(one_line(m)),
        Failure::Defect(m) => Failure::Defect(one_line(m)),
    })
}

/// Which designs this process runs: every `count`-th from `index − 1` (1-based `k/n`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 1..=count.
    pub index: usize,
    /// Shards in all.
    pub count: usize,
}

impl Shard {
    /// The whole study.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// Parses `k/n`.
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}`: a shard is k/n with 1 ≤ k ≤ n, e.g. 2/8");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) =
            (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether design `i` is this shard's.
    pub fn has(&self, i: usize) -> bool {
        i % self.count == self.index - 1
    }
}

/// How a study is run.
pub struct RunOptions<'a> {
    /// Threads (0: rayon's default, one per core).
    pub threads: usize,
    /// The designs this process runs.
    pub shard: Shard,
    /// Designs per batch: each is appended to the results' journal and synced.
    pub batch: usize,
    /// Called after each design with (designs done, designs in this shard).
    pub progress: &'a (dyn Fn(usize, usize) + Sync),
    /// Set (by a Ctrl-C handler, a Python caller) to stop after the running batch.
    pub stop: Option<&'a AtomicBool>,
    /// Run beyond the cost guards ([`Study::cost`]).
    pub allow_large: bool,
}

/// Steps a whole study may take without `allow_large`: ~3 h of the reference bicycle's
/// RK4 on one core (about 1 µs a step, four right-hand sides), a thousand times the
/// worked study's 128 × 20 000.
pub const STUDY_STEP_LIMIT: f64 = 1e10;
/// Trace memory \[bytes\] the running designs may hold at once without `allow_large`:
/// each design keeps its whole trace (every channel of every row) for its metrics.
pub const TRACE_MEMORY_LIMIT: f64 = 4.0 * (1u64 << 30) as f64;
/// Threads beyond this many per core are refused: they only add contention.
pub const THREADS_PER_CORE: usize = 4;

/// What a study will cost, estimated before it runs.
#[derive(Clone, Debug, PartialEq)]
pub struct Cost {
    /// Designs to run.
    pub designs: usize,
    /// Solver steps (or output rows, for an adaptive solver) per design.
    pub steps_per_design: f64,
    /// Trace memory of one running design \[bytes\].
    pub trace_bytes: f64,
    /// Threads that run designs at once.
    pub threads: usize,
    /// One design's cost, as a single run's is estimated.
    pub per_design: RunCost,
}

/// What a run did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Summary {
    /// Designs in this shard.
    pub total: usize,
    /// Already in the results file, skipped.
    pub skipped: usize,
    /// Run now.
    pub ran: usize,
    /// Failed rows in the table (skipped or run).
    pub failed: usize,
}

impl Study {
    /// Runs design `i` (a panic inside it becomes its failed row): its row of the
    /// results table, what `run` writes for it.
    /// With `traces` (a folder), the design's recorded channels (`case.record`) are
    /// written there as `design-<i>.csv`.
    pub fn row(&self, i: usize, allow_large: bool, traces: Option<&Path>) -> Row {
        let trace = traces.map(|d| d.join(format!("design-{i}.csv")));
        Row {
            design: i,
            factors: self.points[i].clone(),
            outcome: guarded(|| evaluate(self, &self.points[i], allow_large, trace.as_deref()))
                .map_err(|f| f.to_string()),
        }
    }

    /// Writes `table`, rows of this study computed elsewhere (a cluster's tasks), as its
    /// results file would be after a run: its identity beside it, the CSV and the Parquet
    /// (`parquet`), each written whole and renamed, so that every reader — a resume, a
    /// merge, `Results::read_file` — takes it as a run's.
    pub fn write_table(&self, results: &Path, parquet: &Path, table: &Results) -> Result<(), StudyError> {
        write_atomic(&crate::identity::identity_path(results), self.identity().to_json().as_bytes())?;
        write_atomic(results, &table.to_csv())?;
        write_atomic(parquet, &table.to_parquet(parquet)?)
    }

    /// An empty results table with this study's columns.
    pub fn empty_table(&self) -> Results {
        Results { factors: self.keys(), outputs: self.output_names(), rows: vec![] }
    }

    /// Reads a results file of this study, checking that every row is a design of it
    /// with this design's factor values (bit for bit) and, where `shard` is given, of
    /// that shard.
    /// The file's identity (crate::identity) must be this study's: a file of another
    /// setup is refused, naming what differs.
    /// The rows of a journal beside it (a run in progress, or killed) are taken in; where
    /// a design is in both, the table's row stands (the journal outlived its table's write).
    /// A search's (`[optimizer]`) rows are its proposals, checked as they were written.
    pub fn read_results(&self, path: &Path, shard: Option<Shard>) -> Result<Results, StudyError> {
        if self.optimizer.is_some() {
            // A search's designs are its proposals, checked against them bit for bit as
            // they were written (crate::optimize); the identity ties the file to them.
            return self.read_rows(path);
        }
        self.identity().check(path)?;
        let mut t = self.empty_table();
        if path.exists() || !crate::results::journal_path(path).exists() {
            t.read_csv(path)?;
        }
        let journal = Journal::read(path, &t)?;
        if !journal.is_empty() {
            let fresh: Vec<Row> =
                journal.into_iter().filter(|j| t.rows.binary_search_by_key(&j.design, |r| r.design).is_err()).collect();
            t.rows.extend(fresh);
            t.rows.sort_by_key(|r| r.design);
        }
        let bad = |reason: String| StudyError::Results { path: path.display().to_string(), line: None, reason };
        for r in &t.rows {
            let Some(p) = self.points.get(r.design) else {
                return Err(bad(format!("design {} is beyond this study's {} designs", r.design, self.points.len())));
            };
            if p.iter().map(|v| v.to_bits()).ne(r.factors.iter().map(|v| v.to_bits())) {
                return Err(bad(format!(
                    "design {} has factor values {:?}, this study's are {:?}: the file is another study's",
                    r.design, r.factors, p
                )));
            }
            if let Some(s) = shard {
                if !s.has(r.design) {
                    return Err(bad(format!("design {} is not shard {}/{}'s", r.design, s.index, s.count)));
                }
            }
        }
        Ok(t)
    }

    /// Runs the designs of `opts.shard` that `results` (CSV) does not hold yet, writing
    /// each batch to its journal (`table::Journal`) and the sorted table once at the end
    /// (or on a stop), and its Parquet twin `parquet` when all are done.
    ///
    /// Before anything runs: `results` and `parquet` must be two files, neither of them
    /// one of the study's inputs; a lock (`<results>.lock`) keeps a second writer out; and
    /// an existing `results` is resumed only if its identity (crate::identity) is this
    /// study's — otherwise it is refused, naming what differs. A new `results` gets this
    /// study's identity written beside it first.
    pub fn run(&self, results: &Path, parquet: &Path, opts: &RunOptions) -> Result<Summary, StudyError> {
        if self.optimizer.is_some() {
            return Err(invalid(
                "optimizer",
                "[optimizer]",
                "this study searches: run it with `study optimize` (its designs are proposed as it goes)",
            ));
        }
        self.check_results_paths(results, parquet)?;
        let mine: Vec<usize> = (0..self.points.len()).filter(|&i| opts.shard.has(i)).collect();
        self.cost(mine.len(), opts.threads)?.check(opts.allow_large)?;
        let _lock = lock(results)?;
        let started = results.exists() || crate::results::journal_path(results).exists();
        let mut table = if started { self.read_results(results, Some(opts.shard))? } else { self.empty_table() };
        // A new results file gets its identity just before its first rows (a killed run
        // leaves both or neither; a run refused before any design leaves nothing).
        if !started {
            write_atomic(&crate::identity::identity_path(results), self.identity().to_json().as_bytes())?;
        }
        let mut journal = Journal::open(results, &table)?;
        // The recorded channels of each design, if the case records any (checked against
        // the first design's channels before a design runs).
        let traces = (recorded(&self.case) != jounce_case::Record::Nothing).then(|| traces_dir(results));
        if let Some(dir) = &traces {
            std::fs::create_dir_all(dir).map_err(|e| StudyError::Results {
                path: dir.display().to_string(),
                line: None,
                reason: format!("the traces' folder cannot be made: {e}"),
            })?;
        }
        let todo: Vec<usize> =
            mine.iter().copied().filter(|i| table.rows.binary_search_by_key(i, |r| r.design).is_err()).collect();
        let skipped = mine.len() - todo.len();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(opts.threads)
            .build()
            .map_err(|e| invalid("threads", opts.threads, e.to_string()))?;
        let done = AtomicUsize::new(skipped);
        (opts.progress)(skipped, mine.len());
        for chunk in todo.chunks(opts.batch.max(1)) {
            if opts.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                // What ran is saved as a table, as a finished run's is.
                journal.finish(results, &table)?;
                return Err(StudyError::Stopped { done: done.load(Ordering::Relaxed), total: mine.len() });
            }
            let rows: Vec<Row> = pool.install(|| {
                chunk
                    .par_iter()
                    .map(|&i| {
                        let row = self.row(i, opts.allow_large, traces.as_deref());
                        (opts.progress)(done.fetch_add(1, Ordering::Relaxed) + 1, mine.len());
                        row
                    })
                    .collect()
            });
            journal.append(&table, &rows)?;
            table.rows.extend(rows);
        }
        // Designs ran in increasing order after the resumed rows; one sort makes the table.
        table.rows.sort_by_key(|r| r.design);
        journal.finish(results, &table)?;
        write_atomic(parquet, &table.to_parquet(parquet)?)?;
        let failed = table.rows.iter().filter(|r| r.outcome.is_err()).count();
        Ok(Summary { total: mine.len(), skipped, ran: todo.len(), failed })
    }

    /// The results files of a run that resumes (`run`, `optimize`): two files, neither
    /// an input of the study, neither a device nor a FIFO.
    pub(crate) fn check_results_paths(&self, results: &Path, parquet: &Path) -> Result<(), StudyError> {
        distinct_outputs(&[results, parquet], &self.inputs)?;
        if let Some(special) = [results, parquet].into_iter().find(|p| jounce_io::is_special(p)) {
            return Err(StudyError::Results {
                path: special.display().to_string(),
                line: None,
                reason: "a device or a FIFO: a study's results are read back to resume, and journalled, locked and \
                         identified by files beside them; give the path of a file (study merge -o can write to a \
                         device)"
                    .into(),
            });
        }
        Ok(())
    }

    /// Joins shard result files into the whole study's table: every design exactly once,
    /// none missing, each with this study's values.
    pub fn merge(&self, shards: &[&Path]) -> Result<Results, StudyError> {
        let mut all = self.empty_table();
        // Each row with the shard it came from, for the message about a repeated design.
        let mut rows: Vec<(Row, &Path)> = vec![];
        for p in shards {
            rows.extend(self.read_results(p, None)?.rows.into_iter().map(|r| (r, *p)));
        }
        rows.sort_by_key(|(r, _)| r.design);
        if let Some(w) = rows.windows(2).find(|w| w[0].0.design == w[1].0.design) {
            return Err(StudyError::Results {
                path: w[1].1.display().to_string(),
                line: None,
                reason: format!("design {} is also in another shard", w[1].0.design),
            });
        }
        all.rows = rows.into_iter().map(|(r, _)| r).collect();
        if all.rows.len() != self.points.len() {
            let missing: Vec<usize> =
                (0..self.points.len()).filter(|i| all.rows.binary_search_by_key(i, |r| r.design).is_err()).collect();
            return Err(StudyError::Results {
                path: shards.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "),
                line: None,
                reason: format!(
                    "{} of {} designs are in no shard (first: {:?}): run the missing shards first",
                    missing.len(),
                    self.points.len(),
                    &missing[..missing.len().min(5)]
                ),
            });
        }
        Ok(all)
    }
}

/// Refuses more than [`THREADS_PER_CORE`] threads per core; returns the cores.
pub fn check_threads(threads: usize) -> Result<usize, StudyError> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if threads > THREADS_PER_CORE * cores {
        return Err(invalid(
            "threads",
            threads,
            format!(
                "at most {THREADS_PER_CORE} per core ({} here): more only adds contention",
                THREADS_PER_CORE * cores
            ),
        ));
    }
    Ok(cores)
}

impl Study {
    /// The cost of running `designs` of this study on `threads` (0: one per core): steps
    /// from the case, trace rows × (channels + states) × 8 bytes from the base car's model.
    /// Threads above [`THREADS_PER_CORE`] per core are refused here.
    ///
    /// Each design's cost is `jounce_solvers::cost`'s estimate for the first design's
    /// model (the one guard of every entry point: steps, rows, controller samples, trace
    /// memory), checked per design by [`Cost::check`] as a single run's is.
    pub fn cost(&self, designs: usize, threads: usize) -> Result<Cost, StudyError> {
        let cores = check_threads(threads)?;
        let case = &self.case;
        let (layout, settings) = case.check().map_err(study_error)?;
        let plan = settings.plan(case.t_end, true);
        let per_design = match self.table(&self.points[0]).ok().and_then(|t| {
            let spec = VehicleSpec::from_table(t, &self.origin, &self.dir).ok()?;
            jounce_vehicles::build(&spec, layout).ok()
        }) {
            Some(m) => RunCost::of(&m, &plan),
            // A first design that does not build (its row will say why): the full car's
            // width, no controller.
            None => RunCost {
                steps: plan.fixed_dt.map(|dt| case.t_end / dt),
                rows: (case.t_end / plan.dt_out).ceil() + 1.0,
                stops: 0.0,
                row_bytes: 8.0 * 100.0,
                keep_trace: true,
            },
        };
        let steps = per_design.steps.unwrap_or(per_design.rows);
        let threads = if threads == 0 { cores } else { threads }.min(designs.max(1));
        // A design runs once in each of its scenarios.
        let steps = steps * self.scenarios.len().max(1) as f64;
        Ok(Cost { designs, steps_per_design: steps, trace_bytes: per_design.trace_bytes(), threads, per_design })
    }
}

impl Cost {
    /// Refuses a cost beyond the guards, with the estimate, unless `allow_large`.
    pub fn check(&self, allow_large: bool) -> Result<(), StudyError> {
        if allow_large {
            return Ok(());
        }
        self.per_design.check(false).map_err(|e| invalid("case", "one design", e.to_string()))?;
        let total = self.designs as f64 * self.steps_per_design;
        if total > STUDY_STEP_LIMIT {
            return Err(invalid(
                "design",
                format!("{} designs × {:.3e} steps", self.designs, self.steps_per_design),
                format!(
                    "{total:.3e} steps in all, more than {STUDY_STEP_LIMIT:.0e} (~{:.0} h on one core at 1 µs a \
                     step): fewer designs, a shorter t_end, or --allow-large",
                    total * 1e-6 / 3600.0
                ),
            ));
        }
        let memory = self.trace_bytes * self.threads as f64;
        if memory > TRACE_MEMORY_LIMIT {
            return Err(invalid(
                "case.t_end",
                format!("{:.3e} values per design", self.trace_bytes / 8.0),
                format!(
                    "each running design keeps a {:.2} GB trace, {:.1} GB on {} threads, more than {:.0} GB: a \
                     shorter t_end, fewer --threads, or --allow-large",
                    self.trace_bytes / 1e9,
                    memory / 1e9,
                    self.threads,
                    TRACE_MEMORY_LIMIT / 1e9
                ),
            ));
        }
        Ok(())
    }
}

/// Whether two paths name one file: by their canonical forms where they exist, else by
/// their absolute lexical forms.
pub fn same_file(a: &Path, b: &Path) -> bool {
    let canon = |p: &Path| {
        std::fs::canonicalize(p).unwrap_or_else(|_| std::env::current_dir().map(|d| d.join(p)).unwrap_or(p.into()))
    };
    canon(a) == canon(b)
}

/// Refuses outputs that are one file twice, or one of the command's `inputs`.
pub fn distinct_outputs(outputs: &[&Path], inputs: &[std::path::PathBuf]) -> Result<(), StudyError> {
    let refuse = |p: &Path, reason: String| {
        Err(StudyError::Invalid(jounce_mbd::ParamError::new("-o", p.display().to_string(), reason)))
    };
    for (i, o) in outputs.iter().enumerate() {
        if let Some(other) = outputs[..i].iter().find(|q| same_file(o, q)) {
            return refuse(o, format!("is also this command's output {}: give two different files", other.display()));
        }
        if let Some(input) = inputs.iter().find(|q| same_file(o, q)) {
            return refuse(o, format!("is this command's input {}: writing it would destroy it", input.display()));
        }
    }
    Ok(())
}

/// The lock of a results file: removed, then released, when dropped.
pub(crate) struct Lock {
    path: std::path::PathBuf,
    _file: std::fs::File,
}

impl Drop for Lock {
    fn drop(&mut self) {
        // Removed while still held, so a writer that opens the name afterwards makes a
        // new file and locks that.
        let _ = std::fs::remove_file(&self.path);
    }
}

/// An advisory lock on `<results>.lock`, held while the returned guard lives: a second
/// `study run` on the same results refuses at once, naming the holder's pid.
pub(crate) fn lock(results: &Path) -> Result<Lock, StudyError> {
    use fs4::FileExt;
    use std::io::{Read, Seek, Write};
    let path = crate::identity::beside(results, ".lock");
    let io = |source| StudyError::Io { path: path.display().to_string(), source };
    let mut f =
        std::fs::OpenOptions::new().read(true).write(true).create(true).truncate(false).open(&path).map_err(io)?;
    // fs4's, by its path: the standard library's own `File::try_lock` is newer than
    // this workspace's minimum Rust.
    match FileExt::try_lock(&f) {
        Ok(()) => {}
        Err(_) => {
            let mut holder = String::new();
            let _ = f.read_to_string(&mut holder);
            return Err(StudyError::Results {
                path: results.display().to_string(),
                line: None,
                reason: format!(
                    "another `jounce study run` (pid {}) is writing it; wait for it, or write elsewhere with -o",
                    holder.trim()
                ),
            });
        }
    }
    f.set_len(0).map_err(io)?;
    f.rewind().map_err(io)?;
    write!(f, "{}", std::process::id()).map_err(io)?;
    f.flush().map_err(io)?;
    Ok(Lock { path, _file: f })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A second writer of one results file is refused at once, naming the holder; the
    /// lock goes with its holder, and so does its file.
    #[test]
    fn a_second_writer_is_refused_while_the_first_holds_the_lock() {
        let dir = tempfile::tempdir().unwrap();
        let r = dir.path().join("r.csv");
        let first = lock(&r).unwrap();
        let e = lock(&r).err().expect("refused").to_string();
        assert!(e.contains(&format!("pid {}", std::process::id())) && e.contains("is writing it"), "{e}");
        drop(first);
        assert!(!dir.path().join("r.csv.lock").exists());
        assert!(lock(&r).is_ok(), "free once the first is done");
    }

    /// A panicking design is a failed row naming the panic; a normal one passes through.
    /// (The process-wide panic hook is left alone: swapping it would silence, or race
    /// with, the panics of the tests running beside this one; the harness captures the
    /// message.)
    #[test]
    fn a_panic_is_a_failed_row() {
        let e = guarded(|| panic!("index out of bounds")).unwrap_err();
        let f = guarded(|| panic!("{} of {}", 3, 4)).unwrap_err();
        assert_eq!(e.kind(), "defect");
        assert!(e.message().contains("internal error") && e.message().contains("index out of bounds"), "{e}");
        assert!(f.to_string().contains("3 of 4"), "{f}");
        assert_eq!(guarded(|| Ok(vec![1.0])), Ok(vec![1.0]));
        let failed = Failure::Numerical("the run failed".into());
        assert_eq!(guarded(|| Err(failed.clone())), Err(failed));
        // A message is made one line, its kind kept.
        let two = guarded(|| Err(Failure::Infeasible("a\nb".into()))).unwrap_err();
        assert_eq!(two, Failure::Infeasible("a b".into()));
    }
}
