//! The `jounce` command line. `anyhow` lives here only; the libraries return
//! structured errors. Exit codes: 0 success, 1 a run that failed (solver, I/O),
//! 2 bad input (config, options).

mod guards;
mod output;
mod workprecision;

use std::io::{self, BufWriter, Write};
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use jounce_mbd::Model;
use jounce_solvers::{
    simulate, Adaptive, Atol, Backend, Method, Rk4, Solver, SolverError, SolverStats, Trace, Trapezoid,
};
use jounce_vehicles::{Axle, ConfigError, Layout, VehicleSpec};

/// jounce — vehicle ride dynamics you can check.
#[derive(Debug, Parser)]
#[command(name = "jounce", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Runs a case and writes its channels as CSV (stdout, or -o FILE written atomically).
    Simulate {
        #[command(flatten)]
        run: RunArgs,
        /// Output file (default: stdout). Written to a temporary file and renamed on success.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Draws the seed paper's Figs. 3–11 for a case and solver as SVG and PNG, and with
    /// --data the data behind each figure as CSV.
    Plot {
        #[command(flatten)]
        run: RunArgs,
        /// Figure number (3–11, the paper's numbering).
        #[arg(long, required_unless_present = "all", conflicts_with = "all", allow_negative_numbers = true)]
        fig: Option<i64>,
        /// Every figure that applies to the model.
        #[arg(long)]
        all: bool,
        /// Directory for the files (fig03_displacements.svg, …).
        #[arg(long, default_value = ".")]
        out_dir: PathBuf,
        /// Image formats.
        #[arg(long, value_enum, default_value_t = FormatArg::Both)]
        format: FormatArg,
        /// Also write each figure's data as CSV beside it.
        #[arg(long)]
        data: bool,
    },
    /// Writes one self-contained HTML report: parameters, statics, the validation table,
    /// solver statistics and every figure (inline SVG).
    Report {
        #[command(flatten)]
        run: RunArgs,
        /// Output file.
        #[arg(short, long, default_value = "report.html")]
        output: PathBuf,
        /// Leave out the validation table (it runs every check, ~10 s).
        #[arg(long)]
        no_validation: bool,
    },
    /// Lists every output channel of a model with unit and sign convention.
    Channels {
        #[command(flatten)]
        case: CaseArgs,
    },
    /// Prints a complete, commented TOML config of a preset (the reference case by default).
    ExampleConfig {
        /// Preset.
        #[arg(long, value_enum, default_value_t = PresetArg::Reference)]
        preset: PresetArg,
    },
    /// Prints DOFs, static wheel loads, static deflections and preloads.
    Info {
        #[command(flatten)]
        case: CaseArgs,
    },
    /// Runs every validation check; prints the table and writes validation.json and
    /// validation.md. Exit code 1 if any check fails.
    Validate {
        #[command(flatten)]
        case: CaseArgs,
        /// Directory for validation.json and validation.md.
        #[arg(long, default_value = ".")]
        out_dir: PathBuf,
    },
    /// Solver benchmarks.
    Bench {
        #[command(subcommand)]
        what: BenchCommand,
    },
    /// Natural frequencies, damping ratios and mode shapes about static equilibrium.
    Modes {
        #[command(flatten)]
        case: CaseArgs,
    },
    /// Transmissibility: |response / road height| of every coordinate against frequency
    /// (linearised about static equilibrium, rear contacts delayed by wheelbase/speed).
    Frf {
        #[command(flatten)]
        case: CaseArgs,
        /// Lowest frequency [Hz].
        #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
        f_min: f64,
        /// Highest frequency [Hz].
        #[arg(long, default_value_t = 25.0, allow_negative_numbers = true)]
        f_max: f64,
        /// Number of frequencies (log-spaced).
        #[arg(long, default_value_t = 40, allow_negative_numbers = true)]
        points: usize,
    },
}

#[derive(Debug, Subcommand)]
enum BenchCommand {
    /// Work-precision diagram: error against wall time for every solver over a ladder of
    /// tolerances (steps for the fixed-step methods); CSV and an SVG log–log plot.
    WorkPrecision {
        #[command(flatten)]
        case: CaseArgs,
        /// End time [s].
        #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
        t_end: f64,
        /// Run even when the reference run's estimate exceeds 1e8 steps.
        #[arg(long)]
        allow_large: bool,
        /// CSV output.
        #[arg(short, long, default_value = "work_precision.csv")]
        output: PathBuf,
        /// The diagram: PNG if the name ends in .png, SVG otherwise (repeat for both).
        #[arg(long, default_value = "work_precision.svg")]
        plot: Vec<PathBuf>,
    },
}

/// A run: which case, which solver, how long.
#[derive(Debug, clap::Args)]
struct RunArgs {
    #[command(flatten)]
    case: CaseArgs,
    #[command(flatten)]
    solver: SolverArgs,
    /// End time [s].
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    t_end: f64,
    /// Run even when the estimate exceeds 1e8 steps, 1e7 rows or 2 GiB of output.
    #[arg(long)]
    allow_large: bool,
    /// Run RK4 even beyond its stability bound at static equilibrium (a warning instead of a refusal).
    #[arg(long)]
    allow_unstable: bool,
}

#[derive(Debug, clap::Args)]
struct CaseArgs {
    /// Vehicle model.
    #[arg(long, value_enum, default_value_t = ModelArg::Bicycle)]
    model: ModelArg,
    /// Corner of the quarter car [default: front].
    #[arg(long, value_enum)]
    corner: Option<CornerArg>,
    /// Vehicle config (TOML); a preset when absent.
    #[arg(long, conflicts_with = "preset")]
    config: Option<PathBuf>,
    /// Named preset: the reference case, or its stiff variant (strut top mounts on 3e8 N/m bushings).
    #[arg(long, value_enum)]
    preset: Option<PresetArg>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum PresetArg {
    Reference,
    Stiff,
}

impl PresetArg {
    fn name(self) -> &'static str {
        match self {
            PresetArg::Reference => "reference",
            PresetArg::Stiff => "stiff",
        }
    }
}

#[derive(Debug, clap::Args)]
struct SolverArgs {
    /// Solver.
    #[arg(long, value_enum, default_value_t = SolverArg::Rk4)]
    solver: SolverArg,
    /// Step of the fixed-step solvers [s]; for the adaptive ones, the output grid spacing is dt·every.
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    dt: f64,
    /// Write every N-th step (every N-th grid point).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    every: usize,
    /// Relative tolerance of the adaptive solvers, in [1e-12, 1e-2] [default: 1e-6].
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Absolute tolerance of the adaptive solvers [m, rad, m/s, rad/s], in [1e-15, 1e-2]; default rtol/100.
    #[arg(long, allow_negative_numbers = true)]
    atol: Option<f64>,
    /// Initial step of the adaptive solvers [s] (default: diffsol's estimate).
    #[arg(long, allow_negative_numbers = true)]
    h0: Option<f64>,
    /// Maximum number of steps of the adaptive solvers [default: 10000000].
    #[arg(long, allow_negative_numbers = true)]
    max_steps: Option<usize>,
    /// Locate state events (bump stops engaging, tires leaving or touching the road) and restart on them.
    #[arg(long)]
    events: bool,
    /// Linear algebra of the adaptive implicit solvers [default: nalgebra].
    #[arg(long, value_enum)]
    backend: Option<BackendArg>,
    /// Print the solver statistics as JSON on stderr.
    #[arg(long)]
    stats: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FormatArg {
    Svg,
    Png,
    Both,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum BackendArg {
    Nalgebra,
    Faer,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ModelArg {
    Quarter,
    Bicycle,
    Full,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum CornerArg {
    Front,
    Rear,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum SolverArg {
    /// Classical fixed-step Runge–Kutta 4, stepping onto road breakpoints.
    Rk4,
    /// Fixed-step implicit trapezoid with Newton on the analytic Jacobian.
    Trapezoid,
    /// diffsol's adaptive explicit Tsitouras 5(4).
    Tsit45,
    /// diffsol's adaptive variable-order BDF.
    Bdf,
    /// diffsol's adaptive ESDIRK34.
    Esdirk34,
    /// diffsol's adaptive TR-BDF2.
    Trbdf2,
}

impl CaseArgs {
    fn spec(&self) -> Result<VehicleSpec, ConfigError> {
        Ok(match &self.config {
            Some(p) => VehicleSpec::from_file(p)?,
            None => jounce_vehicles::preset(self.preset.unwrap_or(PresetArg::Reference).name()).expect("known preset"),
        })
    }

    fn case_name(&self) -> String {
        match &self.config {
            Some(p) => p.display().to_string(),
            None => format!("the {} preset", self.preset.unwrap_or(PresetArg::Reference).name()),
        }
    }

    fn layout(&self) -> Layout {
        match self.model {
            ModelArg::Quarter => Layout::Quarter(match self.corner.unwrap_or(CornerArg::Front) {
                CornerArg::Front => Axle::Front,
                CornerArg::Rear => Axle::Rear,
            }),
            ModelArg::Bicycle => Layout::Bicycle,
            ModelArg::Full => Layout::Full,
        }
    }

    fn model(&self) -> Result<Model, ConfigError> {
        jounce_vehicles::build(&self.spec()?, self.layout())
    }

    /// The vehicle parameters as TOML text: the config file, or the preset's text.
    fn parameters(&self) -> Result<String> {
        Ok(match &self.config {
            Some(p) => std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?,
            None => {
                let name = self.preset.unwrap_or(PresetArg::Reference).name();
                jounce_vehicles::PRESETS.iter().find(|(n, _)| *n == name).expect("known preset").1.to_string()
            }
        })
    }

    fn model_description(&self) -> &'static str {
        match self.layout() {
            Layout::Bicycle => "bicycle: each axle lumps its two corners (masses and forces ×2)",
            Layout::Full => "full car: one element per corner",
            Layout::Quarter(_) => "quarter car: one corner, its share of the sprung mass",
        }
    }
}

/// Runs the CLI on `args` and returns the process exit code.
pub fn run<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { 2 } else { 0 };
        }
    };
    match execute(cli) {
        Ok(()) => 0,
        Err(e) => {
            // A closed pipe (`jounce simulate | head`) is the reader's choice, not a failure.
            if e.chain().any(|c| c.downcast_ref::<io::Error>().is_some_and(|io| io.kind() == io::ErrorKind::BrokenPipe))
            {
                return 0;
            }
            // The chain of causes, each said once: library errors often repeat their
            // source in their own message ("cannot read x: No such file"), and `{:#}`
            // would print it again.
            let mut msg = e.to_string();
            for cause in e.chain().skip(1) {
                let s = cause.to_string();
                if !msg.contains(&s) {
                    msg.push_str(": ");
                    msg.push_str(&s);
                }
            }
            eprintln!("error: {msg}");
            let bad_input = e.chain().any(|c| {
                c.downcast_ref::<ConfigError>().is_some()
                    || c.downcast_ref::<BadInput>().is_some()
                    || matches!(c.downcast_ref::<SolverError>(), Some(SolverError::Settings { .. }))
            });
            if bad_input {
                2
            } else {
                1
            }
        }
    }
}

/// A warning on stderr (an option that does not apply, a run insisted on).
fn warn(msg: &str) {
    let _ = io::stderr().write_all(format!("warning: {msg}\n").as_bytes());
}

/// Warns about options that the command's case does not use.
fn warn_ignored_case_options(command: &Command) {
    let case = match command {
        Command::Simulate { run, .. } | Command::Plot { run, .. } | Command::Report { run, .. } => &run.case,
        Command::Channels { case }
        | Command::Info { case }
        | Command::Validate { case, .. }
        | Command::Modes { case }
        | Command::Frf { case, .. } => case,
        Command::Bench { what: BenchCommand::WorkPrecision { case, .. } } => case,
        Command::ExampleConfig { .. } => return,
    };
    if case.corner.is_some() && !matches!(case.model, ModelArg::Quarter) {
        warn("--corner only applies to --model quarter; ignored");
    }
}

fn execute(cli: Cli) -> Result<()> {
    warn_ignored_case_options(&cli.command);
    match cli.command {
        Command::ExampleConfig { preset } => {
            let (_, text) = jounce_vehicles::PRESETS.iter().find(|(n, _)| *n == preset.name()).expect("known preset");
            io::stdout().lock().write_all(text.as_bytes())?;
            Ok(())
        }
        Command::Validate { case, out_dir } => {
            let report = jounce_validation::validate(&case.spec()?, case.layout(), &case.case_name())?;
            io::stdout().lock().write_all(report.table().as_bytes())?;
            output::write_output(&out_dir.join("validation.json"), |w| Ok(w.write_all(report.json().as_bytes())?))?;
            output::write_output(&out_dir.join("validation.md"), |w| Ok(w.write_all(report.markdown().as_bytes())?))?;
            if report.passed() {
                Ok(())
            } else {
                Err(ValidationFailed.into())
            }
        }
        Command::Bench { what: BenchCommand::WorkPrecision { case, t_end, allow_large, output, plot } } => {
            if !(t_end.is_finite() && t_end > 0.0) {
                return Err(setting("t_end", t_end, "must be a positive, finite number of seconds"));
            }
            let model = case.model()?;
            // The costliest run of the ladder is its reference, RK4 at 1/64 ms kept in memory.
            let plan = guards::Plan {
                fixed_dt: Some(workprecision::REFERENCE_DT),
                dt_out: workprecision::GRID,
                t_end,
                output: Some(output.clone()),
                in_memory: true,
                allow_large,
            };
            guards::check_size(&model, &plan)?;
            let points = workprecision::run(&model, t_end)
                .context("the work-precision reference (RK4 at 1/64 ms) failed: the model is too stiff for it")?;
            let table = workprecision::csv(&points);
            io::stdout().lock().write_all(table.as_bytes())?;
            output::write_output(&output, |w| Ok(w.write_all(table.as_bytes())?))?;
            let title = format!("work-precision, {} ({}), {t_end} s", case.case_name(), case.layout());
            let diagram = workprecision::diagram(&points, &title);
            for path in &plot {
                let bytes = match path.extension().and_then(|e| e.to_str()) {
                    Some("png") => diagram.png()?,
                    _ => diagram.svg()?.into_bytes(),
                };
                output::write_output(path, |w| Ok(w.write_all(&bytes)?))?;
            }
            Ok(())
        }
        Command::Modes { case } => {
            let model = case.model()?;
            let mut out = io::stdout().lock();
            let about = if model.pins().is_empty() {
                "static equilibrium, attitude from gravity"
            } else {
                "static equilibrium at the design position"
            };
            writeln!(out, "# modes linearised about {about}; quadratic dampers have no linear part at rest")?;
            writeln!(out, "# f_n = |λ|/2π undamped natural frequency, f_d = Im λ/2π damped natural frequency")?;
            writeln!(
                out,
                "{:>10} {:>10} {:>10}  shape (position part, largest = 1; magnitude∠phase°)",
                "f_n [Hz]", "f_d [Hz]", "zeta"
            )?;
            for m in jounce_validation::linear::modes(&model) {
                let shape: Vec<String> = m
                    .shape
                    .iter()
                    .filter(|(_, v)| v.norm() > 1e-3)
                    .map(|(n, v)| format!("{n} {:.3}∠{:.0}", v.norm(), v.im.atan2(v.re).to_degrees()))
                    .collect();
                writeln!(
                    out,
                    "{:>10.4} {:>10.4} {:>10.4}  {}",
                    m.frequency_hz,
                    m.damped_frequency_hz,
                    m.damping_ratio,
                    shape.join(", ")
                )?;
            }
            Ok(())
        }
        Command::Frf { case, f_min, f_max, points } => {
            if !(f_min.is_finite() && f_min > 0.0) {
                return Err(setting("f_min", f_min, "must be a positive, finite frequency [Hz]"));
            }
            if !(f_max.is_finite() && f_max > f_min) {
                return Err(setting("f_max", f_max, &format!("must be finite and above f_min = {f_min} Hz")));
            }
            if points < 2 {
                return Err(setting("points", points, "needs at least 2 frequencies"));
            }
            let model = case.model()?;
            let names: Vec<String> =
                model.bodies().flat_map(|(_, n, b)| b.dof_names().iter().map(move |d| format!("{n}.{d}"))).collect();
            let freqs: Vec<f64> =
                (0..points).map(|i| f_min * (f_max / f_min).powf(i as f64 / (points - 1) as f64)).collect();
            let mut out = io::stdout().lock();
            writeln!(out, "f_hz,{}", names.join(","))?;
            for (f, mags) in jounce_validation::linear::transmissibility(&model, &freqs) {
                let cols: Vec<String> = mags.iter().map(|m| format!("{m:e}")).collect();
                writeln!(out, "{f:e},{}", cols.join(","))?;
            }
            Ok(())
        }
        Command::Plot { run: args, fig, all, out_dir, format, data } => {
            let RunArgs { case, solver, t_end, .. } = &args;
            let t_end = *t_end;
            let mut run = solver.build(t_end)?;
            if out_dir.exists() && !out_dir.is_dir() {
                return Err(BadInput(format!("--out-dir {} is a file, not a directory", out_dir.display())).into());
            }
            if !out_dir.is_dir() {
                return Err(BadInput(format!("output directory {} does not exist", out_dir.display())).into());
            }
            let model = case.model()?;
            // A figure that does not exist, or not for this model, is refused before the run.
            if let Some(n) = fig {
                jounce_figures::applies(&model, n).map_err(|e| BadInput(e.to_string()))?;
            }
            solver.guard(&model, &args, None, true)?;
            let trace = run.record(&model, t_end)?;
            let numbers: Vec<i64> = match fig {
                Some(n) => vec![n],
                None => jounce_figures::NUMBERS.iter().map(|&n| i64::from(n)).collect(),
            };
            for n in numbers {
                let f = match jounce_figures::figure(&model, &trace, n) {
                    Ok(f) => f,
                    Err(e @ jounce_figures::FigureError::NotApplicable { .. }) if all => {
                        eprintln!("skipped: {e}");
                        continue;
                    }
                    Err(e) => return Err(e.into()),
                };
                let stem = out_dir.join(f.stem());
                if format != FormatArg::Png {
                    let svg = jounce_figures::render_svg(&f)?;
                    output::write_output(&stem.with_extension("svg"), |w| Ok(w.write_all(svg.as_bytes())?))?;
                }
                if format != FormatArg::Svg {
                    let png = jounce_figures::render_png(&f)?;
                    output::write_output(&stem.with_extension("png"), |w| Ok(w.write_all(&png)?))?;
                }
                if data {
                    output::write_output(&stem.with_extension("csv"), |w| Ok(w.write_all(f.csv().as_bytes())?))?;
                }
                eprintln!("wrote {}.*", stem.display());
            }
            Ok(())
        }
        Command::Report { run: args, output, no_validation } => {
            let RunArgs { case, solver, t_end, .. } = &args;
            let t_end = *t_end;
            let mut run = solver.build(t_end)?;
            let model = case.model()?;
            solver.guard(&model, &args, None, true)?;
            let spec = case.spec()?;
            let parameters = case.parameters()?;
            let trace = run.record(&model, t_end)?;
            let validation = if no_validation {
                None
            } else {
                Some(jounce_validation::validate(&spec, case.layout(), &case.case_name())?)
            };
            let (mut figures, mut skipped) = (vec![], vec![]);
            for &n in &jounce_figures::NUMBERS {
                match jounce_figures::figure(&model, &trace, i64::from(n)) {
                    Ok(f) => {
                        let svg = jounce_figures::render_svg(&f)?;
                        figures.push((f, svg));
                    }
                    Err(e @ jounce_figures::FigureError::NotApplicable { .. }) => skipped.push(e.to_string()),
                    Err(e) => return Err(e.into()),
                }
            }
            let input = jounce_figures::report::ReportInput {
                case: case.case_name(),
                model: case.model_description().into(),
                parameters,
                statics: jounce_vehicles::info(&model),
                solver: solver.describe(),
                stats: trace.stats,
                validation: validation.as_ref(),
                figures: &figures,
                skipped: &skipped,
            };
            let html = jounce_figures::report::html(&input);
            output::write_output(&output, |w| Ok(w.write_all(html.as_bytes())?))?;
            eprintln!("wrote {}", output.display());
            Ok(())
        }
        Command::Info { case } => {
            let model = case.model()?;
            let mut out = io::stdout().lock();
            writeln!(out, "{}, {}", case.case_name(), case.model_description())?;
            out.write_all(jounce_vehicles::info(&model).as_bytes())?;
            out.flush()?;
            Ok(())
        }
        Command::Channels { case } => {
            let model = case.model()?;
            let mut out = io::stdout().lock();
            writeln!(out, "{:<32} {:<8} meaning", "channel", "unit")?;
            for c in model.channels() {
                writeln!(out, "{:<32} {:<8} {}", c.name, c.unit, c.description)?;
            }
            Ok(())
        }
        Command::Simulate { run: args, output } => {
            let RunArgs { case, solver, t_end, .. } = &args;
            let t_end = *t_end;
            // Settings are checked before any output file is created.
            let mut run = solver.build(t_end)?;
            let model = case.model()?;
            solver.guard(&model, &args, output.as_deref(), false)?;
            let stats = match output {
                None => {
                    let stdout = io::stdout();
                    let mut w = BufWriter::new(stdout.lock());
                    let stats = run.write_csv(&model, t_end, &mut w)?;
                    w.flush()?;
                    stats
                }
                Some(path) => {
                    let mut stats = SolverStats::default();
                    output::write_output(&path, |w| {
                        stats = run.write_csv(&model, t_end, w)?;
                        Ok(())
                    })?;
                    stats
                }
            };
            if solver.stats {
                eprintln!("{}", run.stats_json(&stats));
            }
            Ok(())
        }
    }
}

/// Some validation check failed (exit code 1; the table says which).
#[derive(Debug)]
struct ValidationFailed;

impl std::fmt::Display for ValidationFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "validation failed: see the table above and validation.md")
    }
}

impl std::error::Error for ValidationFailed {}

/// An option value that is out of range (exit code 2), e.g. a figure number.
#[derive(Debug)]
struct BadInput(String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// A progress bar over simulated time on stderr, drawn only when stderr is a
/// terminal: piped or redirected output (and CSV on stdout) never sees it.
fn progress(t_end: f64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::with_draw_target(
        Some((t_end * 1e3).ceil() as u64),
        indicatif::ProgressDrawTarget::stderr(),
    );
    pb.set_style(
        indicatif::ProgressStyle::with_template("{spinner} simulated {pos}/{len} ms [{bar:40}] {elapsed} (eta {eta})")
            .expect("constant template")
            .progress_chars("=> "),
    );
    pb
}

/// A configured solver of any kind.
enum AnySolver {
    Rk4(Rk4),
    Trapezoid(Trapezoid),
    Adaptive(Adaptive),
}

fn setting(what: &'static str, value: impl ToString, reason: &str) -> anyhow::Error {
    SolverError::Settings { what, value: value.to_string(), reason: reason.into() }.into()
}

impl SolverArgs {
    fn rtol(&self) -> f64 {
        self.rtol.unwrap_or(1e-6)
    }

    /// The checks made before a run of `model` starts (`guards.rs`): time resolution,
    /// work and output size, and RK4's stability bound.
    fn guard(&self, model: &Model, run: &RunArgs, output: Option<&std::path::Path>, in_memory: bool) -> Result<()> {
        let fixed = matches!(self.solver, SolverArg::Rk4 | SolverArg::Trapezoid);
        let plan = guards::Plan {
            fixed_dt: fixed.then_some(self.dt),
            dt_out: self.dt * self.every as f64,
            t_end: run.t_end,
            output: output.map(|p| p.to_path_buf()),
            in_memory,
            allow_large: run.allow_large,
        };
        guards::check_size(model, &plan)?;
        if matches!(self.solver, SolverArg::Rk4) {
            guards::check_rk4_stability(model, self.dt, run.allow_unstable)?;
        }
        Ok(())
    }

    /// The solver and the settings that matter for it, in one line.
    fn describe(&self) -> String {
        let name = format!("{:?}", self.solver).to_lowercase();
        match self.solver {
            SolverArg::Rk4 | SolverArg::Trapezoid => {
                format!("{name}, dt {} ms, output every {} step(s)", self.dt * 1e3, self.every)
            }
            _ => format!(
                "{name}, rtol {:e}, atol {:e}, output every {} ms{}",
                self.rtol(),
                self.atol.unwrap_or(1e-2 * self.rtol()),
                self.dt * self.every as f64 * 1e3,
                if self.events { ", state events located" } else { "" }
            ),
        }
    }

    fn build(&self, t_end: f64) -> Result<AnySolver> {
        // `dt` and `every` are checked here as the options they are: for the adaptive
        // solvers they only set the output grid (`dt_out`). The rest is each solver's
        // own `check_settings`, called below.
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(setting("dt", self.dt, "must be a positive, finite number of seconds"));
        }
        if self.every == 0 {
            return Err(setting("every", 0, "must be at least 1"));
        }
        let atol = self.atol.unwrap_or(1e-2 * self.rtol());
        if matches!(self.solver, SolverArg::Rk4 | SolverArg::Trapezoid) {
            let given: Vec<&str> = [
                ("--rtol", self.rtol.is_some()),
                ("--atol", self.atol.is_some()),
                ("--h0", self.h0.is_some()),
                ("--max-steps", self.max_steps.is_some()),
                ("--backend", self.backend.is_some()),
            ]
            .into_iter()
            .filter_map(|(n, g)| g.then_some(n))
            .collect();
            if !given.is_empty() {
                warn(&format!(
                    "{} {} only to the adaptive solvers; ignored by {} (fixed step --dt)",
                    given.join(", "),
                    if given.len() == 1 { "applies" } else { "apply" },
                    format!("{:?}", self.solver).to_lowercase()
                ));
            }
        }
        if self.events && matches!(self.solver, SolverArg::Rk4 | SolverArg::Trapezoid) {
            return Err(setting(
                "events",
                true,
                "state events need an adaptive solver (tsit45, bdf, esdirk34, trbdf2)",
            ));
        }
        let method = match self.solver {
            SolverArg::Rk4 => return AnySolver::Rk4(Rk4::new(self.dt).with_every(self.every)).checked(t_end),
            SolverArg::Trapezoid => {
                let mut t = Trapezoid::new(self.dt);
                t.every = self.every;
                return AnySolver::Trapezoid(t).checked(t_end);
            }
            SolverArg::Tsit45 => Method::Tsit45,
            SolverArg::Bdf => Method::Bdf,
            SolverArg::Esdirk34 => Method::Esdirk34,
            SolverArg::Trbdf2 => Method::TrBdf2,
        };
        let mut a = Adaptive::new(method);
        a.rtol = self.rtol();
        a.atol = Atol::Scalar(atol);
        a.dt_out = self.dt * self.every as f64;
        a.max_steps = self.max_steps.unwrap_or(10_000_000);
        a.h0 = self.h0;
        a.events = self.events;
        a.backend = match self.backend.unwrap_or(BackendArg::Nalgebra) {
            BackendArg::Nalgebra => Backend::Nalgebra,
            BackendArg::Faer => Backend::Faer,
        };
        AnySolver::Adaptive(a).checked(t_end)
    }
}

impl AnySolver {
    /// The solver, if its settings are valid for a run to `t_end` (any state length:
    /// the CLI gives scalar tolerances).
    fn checked(self, t_end: f64) -> Result<Self> {
        let r = match &self {
            AnySolver::Rk4(s) => s.check_settings(0, 0.0, t_end),
            AnySolver::Trapezoid(s) => s.check_settings(0, 0.0, t_end),
            AnySolver::Adaptive(s) => s.check_settings(0, 0.0, t_end),
        };
        r?;
        Ok(self)
    }

    /// Runs `model` and keeps the whole trace (figures, report), showing progress.
    fn record(&mut self, model: &Model, t_end: f64) -> Result<Trace> {
        let pb = progress(t_end);
        let tick = |t: f64| pb.set_position((t * 1e3) as u64);
        let r = match self {
            AnySolver::Rk4(s) => Trace::record_with(model, s, t_end, tick),
            AnySolver::Trapezoid(s) => Trace::record_with(model, s, t_end, tick),
            AnySolver::Adaptive(s) => Trace::record_with(model, s, t_end, tick),
        };
        pb.finish_and_clear();
        r.context("simulation failed")
    }

    fn write_csv<W: Write + ?Sized>(&mut self, model: &Model, t_end: f64, w: &mut W) -> Result<SolverStats> {
        match self {
            AnySolver::Rk4(s) => write_csv(model, s, t_end, w),
            AnySolver::Trapezoid(s) => write_csv(model, s, t_end, w),
            AnySolver::Adaptive(s) => write_csv(model, s, t_end, w),
        }
    }

    /// The statistics (and located events) as one JSON object.
    fn stats_json(&self, st: &SolverStats) -> String {
        let name = match self {
            AnySolver::Rk4(s) => s.name(),
            AnySolver::Trapezoid(s) => s.name(),
            AnySolver::Adaptive(s) => s.name(),
        };
        let events: Vec<String> = match self {
            AnySolver::Adaptive(s) => {
                s.found.iter().map(|e| format!("{{\"t\": {:e}, \"element\": \"{}\"}}", e.t, e.name)).collect()
            }
            _ => vec![],
        };
        format!(
            "{{\"solver\": \"{name}\", \"steps\": {}, \"rejected_steps\": {}, \"rhs_evals\": {}, \"jac_evals\": {}, \"lu_factorizations\": {}, \"events\": {}, \"wall_time_s\": {:e}, \"event_list\": [{}]}}",
            st.steps,
            st.rejected_steps,
            st.rhs_evals,
            st.jac_evals,
            st.lu_factorizations,
            st.events,
            st.wall_time.as_secs_f64(),
            events.join(", ")
        )
    }
}

fn write_csv<S: Solver, W: Write + ?Sized>(
    model: &Model,
    solver: &mut S,
    t_end: f64,
    w: &mut W,
) -> Result<SolverStats> {
    let names: Vec<&str> = model.channels().iter().map(|c| c.name.as_str()).collect();
    writeln!(w, "{}", names.join(","))?;
    let pb = progress(t_end);
    let stats = simulate(model, solver, t_end, |row| {
        pb.set_position((row[0] * 1e3) as u64);
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                w.write_all(b",")?;
            }
            write!(w, "{v:e}")?;
        }
        w.write_all(b"\n")?;
        Ok(())
    })
    .context("simulation failed");
    pb.finish_and_clear();
    stats
}
