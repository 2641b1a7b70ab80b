//! The command line's arguments: subcommands, the case (model, config, preset) and the
//! solver settings, and how they turn into a vehicle spec, a model and a solver.

use std::path::PathBuf;

use anyhow::Result;
use clap::{Parser, Subcommand, ValueEnum};
use jounce_case::{Allow, Case, CaseError, CaseSpec, Record, Run};
use jounce_mbd::Model;
use jounce_vehicles::{Axle, CarModel, ConfigError, Layout, VehicleSpec};

use crate::{guards, warn, BadInput};

/// jounce — vehicle ride dynamics you can check.
#[derive(Debug, Parser)]
#[command(name = "jounce", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Runs a case and writes its channels as CSV (stdout, or -o FILE written atomically).
    Simulate {
        #[command(flatten)]
        run: RunArgs,
        /// Output file (default: stdout). Written to a temporary file and renamed on success.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// The channels to write: `all`, `none` (the run alone, for --stats), or names
        /// separated by commas (`body.z,body.pitch`; `jounce channels` lists them).
        #[arg(long, value_parser = Record::parse)]
        record: Option<Record>,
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
    /// Runs a case and prints its ride metrics: comfort at seats (ISO 2631-1 Wk r.m.s.,
    /// VDV, MTVV, crest factor; We for pitch and roll), road holding per tire (dynamic
    /// load over static, lift-off time), working space per strut (deflection, stop contact).
    Ride {
        #[command(flatten)]
        run: RunArgs,
        /// A seat NAME=X,Y \[m\] forward and left of the empty body's CG, the body's datum (repeat; default cg=0,0).
        #[arg(long, value_parser = parse_seat)]
        seat: Vec<jounce_ride::Seat>,
        /// Leave out the first seconds (the start from rest) \[s\].
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        skip: f64,
        /// Print JSON instead of the table.
        #[arg(long)]
        json: bool,
        /// Also draw road_psd, weightings and seat_psd (SVG and PNG) in this directory.
        #[arg(long)]
        plot_dir: Option<PathBuf>,
        /// A daily exposure \[h\]: add each seat's health guidance (ISO 2631-1 Annex B: the
        /// VDV carried to it, and the caution zone).
        #[arg(long, allow_negative_numbers = true)]
        exposure_h: Option<f64>,
    },
    /// Writes a case's sampled road (generated or read) as a road file (CSV: station,
    /// left and right heights), which a config can name to run the same road again; to a
    /// `.crg` path, as an ASAM OpenCRG surface (binary KDBI, the tracks at ±half the front
    /// track width).
    Road {
        #[command(flatten)]
        case: CaseArgs,
        /// Output file.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Writes the case as an FMI 3.0 co-simulation FMU (for Simulink, Dymola, CarMaker, a
    /// HIL rig, fmpy): the model in the FMU's shared library, stepped by RK4 at --dt,
    /// its road inside or given as inputs, the config's numbers as parameters.
    Fmu {
        #[command(flatten)]
        case: CaseArgs,
        /// The internal step \[s\] (RK4; a communication step is a whole number of them).
        #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
        dt: f64,
        /// The default experiment's stop time \[s\].
        #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
        t_end: f64,
        /// The road: the config's, carried inside, or a height and a rate per contact as inputs.
        #[arg(long, value_enum, default_value_t = FmuRoadArg::Inside)]
        road: FmuRoadArg,
        /// The output channels, separated by commas (default: body, wheels, tire loads, strut travel).
        #[arg(long, value_delimiter = ',')]
        outputs: Option<Vec<String>>,
        /// The FMI standard: 3 (3.0), or 2 (2.0, for the tools that still need it).
        #[arg(long, value_enum, default_value_t = FmiVersionArg::V3)]
        fmi_version: FmiVersionArg,
        /// The FMU's shared library (default: libjounce_fmu.so beside this executable; `cargo
        /// build --release -p jounce-fmu` makes it).
        #[arg(long)]
        library: Option<PathBuf>,
        /// Output file (`.fmu`).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Lists every output channel of a model with unit and sign convention.
    Channels {
        #[command(flatten)]
        case: CaseArgs,
    },
    /// Lists every ride metric with unit and meaning: the names `ride --json` and a study's
    /// outputs (`NAME.WHAT`) use.
    Outputs,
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
        /// Directory for validation.json and validation.md, made if missing (by default
        /// `jounce-validation` in the working folder, never the folder itself).
        #[arg(long, default_value = "jounce-validation")]
        out_dir: PathBuf,
    },
    /// Studies: many variants of one car (a study file names the base config, the case,
    /// the factors, the design and the outputs), run on every core, resumable and
    /// shardable, into one results table (CSV and Parquet).
    Study {
        #[command(subcommand)]
        what: StudyCommand,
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
    /// Frequency responses (magnitude and phase, per metre of road) of the body's
    /// coordinates, each strut's travel and tire's load, seats' accelerations and any
    /// channel, to a road input (one track, both in phase or in anti-phase), the car
    /// linearised about static equilibrium (rear contacts delayed by wheelbase/speed). A car
    /// whose dampers have no damping at rest (quadratic) is refused: its linearisation is
    /// undamped.
    Frf {
        #[command(flatten)]
        case: CaseArgs,
        /// The road input: `left` (the one track of the bicycle and quarter car), `right`,
        /// `in-phase` (both tracks) or `anti-phase` (left up, right down: roll).
        #[arg(long, default_value = "in-phase")]
        input: String,
        /// An output channel (repeatable; `jounce channels` lists them); default: the
        /// body's coordinates, each wheel, strut travel and tire load.
        #[arg(long = "output")]
        outputs: Vec<String>,
        /// A seat whose vertical acceleration is an output: NAME=X,Y [m] from the body's datum.
        #[arg(long, value_parser = parse_seat)]
        seat: Vec<jounce_ride::Seat>,
        /// Also draw the Bode diagram to this file (.svg or .png).
        #[arg(long)]
        plot: Option<PathBuf>,
        /// Give the response of a car linearised without the damping its dampers lack at
        /// rest (a flagged, undamped response).
        #[arg(long)]
        allow_undamped: bool,
        /// Lowest frequency \[Hz\].
        #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
        f_min: f64,
        /// Highest frequency \[Hz\].
        #[arg(long, default_value_t = 25.0, allow_negative_numbers = true)]
        f_max: f64,
        /// Number of frequencies (log-spaced).
        #[arg(long, default_value_t = 40, allow_negative_numbers = true)]
        points: usize,
    },
}

#[derive(Debug, Subcommand)]
pub(crate) enum BenchCommand {
    /// Work-precision diagram: error against wall time for every solver over a ladder of
    /// tolerances (steps for the fixed-step methods); CSV and an SVG log–log plot.
    WorkPrecision {
        #[command(flatten)]
        case: CaseArgs,
        /// End time \[s\].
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

#[derive(Debug, Subcommand)]
pub(crate) enum StudyCommand {
    /// Runs the study's designs that its results file does not hold yet, in batches
    /// (each appended to the journal beside the results and synced: a killed run loses
    /// at most one batch); the sorted table and its Parquet twin are written at the end.
    Run {
        /// The study file (TOML).
        study: PathBuf,
        /// Results (CSV; the .parquet beside it) [default: STUDY's name with .csv, or
        /// .shard-K-of-N.csv with --shard].
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Threads [default: one per core]; the table is the same bytes for any count.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Run every N-th design from the K-th (K/N, e.g. 2/8): one shard of a study
        /// spread over machines (a Slurm job array, an indexed Kubernetes job).
        #[arg(long, value_parser = jounce_study::Shard::parse)]
        shard: Option<jounce_study::Shard>,
        /// Designs per batch (each is saved to the results' journal as it ends).
        #[arg(long, default_value_t = 16)]
        batch: usize,
        /// Run a study beyond the cost guards (total steps, trace memory; docs/errors.md).
        #[arg(long)]
        allow_large: bool,
    },
    /// Runs the search of a study file with `[optimizer]` (NSGA-II over its factors'
    /// ranges): generation by generation, each appended to the journal beside the results
    /// and synced, every evaluation a row of the results table; a rerun resumes. Prints
    /// each generation's front and hypervolume, and writes them to
    /// `<results>.convergence.csv`.
    Optimize {
        /// The study file (TOML) with `[optimizer]`.
        study: PathBuf,
        /// Results (CSV; the .parquet beside it) [default: STUDY's name with .csv].
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Threads [default: one per core]; the results are the same bytes for any count.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Run beyond the cost guards (total steps, trace memory; docs/errors.md).
        #[arg(long)]
        allow_large: bool,
    },
    /// Joins shard results into the whole study's table (the same bytes as one
    /// unsharded run), checking every design is there once with the study's values.
    Merge {
        /// The study file.
        study: PathBuf,
        /// The shards' results files.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// The merged results (CSV; the .parquet beside it).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Prints the non-dominated (Pareto) designs over the objectives (all minimised),
    /// as CSV rows of the results table.
    Pareto {
        /// The study file.
        study: PathBuf,
        /// Its results [default: as `study run` writes them].
        #[arg(long)]
        results: Option<PathBuf>,
        /// Outputs to minimise, comma-separated [default: the study's first two].
        #[arg(long, value_delimiter = ',')]
        objectives: Vec<String>,
    },
    /// The damper comparison of docs/dampers.md: passive linear, passive quadratic (the
    /// reference), the stroke-stepped self-adjustable damper and skyhook on the reference
    /// bicycle, each from 1/4 to 4 times its nominal coefficients, on the reference sine
    /// and a class-C road. Writes DIR/dampers/results.csv and table.md, and
    /// DIR/figures/dampers/pareto_sine and pareto_class_c (.svg, .png).
    Dampers {
        /// Root of the outputs.
        #[arg(long, default_value = "docs")]
        out_dir: PathBuf,
        /// Scales per family (log-spaced from 1/4 to 4; odd counts include the nominal).
        #[arg(long, default_value_t = 9)]
        levels: usize,
        /// Threads [default: one per core]; the results are the same bytes for any count.
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Draw the table and figures from DIR/dampers/results.csv as it is, without running.
        #[arg(long)]
        redraw: bool,
    },
    /// Draws pareto (the first two objectives, coloured by a factor, the front ringed),
    /// carpet (the first objective over two factors) and effects (main effects of every
    /// factor on every objective), as SVG and PNG.
    Plot {
        /// The study file.
        study: PathBuf,
        /// Its results [default: as `study run` writes them].
        #[arg(long)]
        results: Option<PathBuf>,
        /// Outputs, comma-separated: the first two are the trade-off's axes [default: the study's first two].
        #[arg(long, value_delimiter = ',')]
        objectives: Vec<String>,
        /// The factor that colours the trade-off [default: the first].
        #[arg(long)]
        colour: Option<String>,
        /// The carpet's two factors, comma-separated [default: the first two].
        #[arg(long, value_delimiter = ',')]
        carpet: Vec<String>,
        /// Directory for pareto, carpet and effects (.svg, .png).
        #[arg(long, default_value = ".")]
        out_dir: PathBuf,
        /// Image formats.
        #[arg(long, value_enum, default_value_t = FormatArg::Both)]
        format: FormatArg,
    },
}

/// A run: which case, which solver, how long.
#[derive(Debug, clap::Args)]
pub(crate) struct RunArgs {
    #[command(flatten)]
    pub(crate) case: CaseArgs,
    #[command(flatten)]
    pub(crate) solver: SolverArgs,
    /// End time \[s\].
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    pub(crate) t_end: f64,
    /// Run even when the estimate exceeds 1e8 steps, 1e7 rows or 2 GiB of output.
    #[arg(long)]
    pub(crate) allow_large: bool,
    /// Run RK4 even beyond its stability bound at static equilibrium (a warning instead of a refusal).
    #[arg(long)]
    pub(crate) allow_unstable: bool,
}

#[derive(Debug, clap::Args)]
pub(crate) struct CaseArgs {
    /// Vehicle model.
    #[arg(long, value_enum, default_value_t = ModelArg::Bicycle)]
    pub(crate) model: ModelArg,
    /// Corner of the quarter car [default: front].
    #[arg(long, value_enum)]
    pub(crate) corner: Option<CornerArg>,
    /// Vehicle config (TOML); a preset when absent.
    #[arg(long, conflicts_with = "preset")]
    pub(crate) config: Option<PathBuf>,
    /// Named preset: the reference case, or its stiff variant (strut top mounts on 3e8 N/m bushings).
    #[arg(long, value_enum)]
    pub(crate) preset: Option<PresetArg>,
    /// Load case to carry (a `[[load_case]]` of the config by name; `design` for the design load alone):
    /// the car keeps its hardware and settles under the added masses.
    #[arg(long, value_name = "NAME")]
    pub(crate) load_case: Option<String>,
}

/// The FMI standard of an FMU.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum FmiVersionArg {
    /// FMI 2.0.
    #[value(name = "2")]
    V2,
    /// FMI 3.0.
    #[value(name = "3")]
    V3,
}

/// Where an FMU's road comes from.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum FmuRoadArg {
    /// The config's road, carried inside the FMU.
    Inside,
    /// Inputs: the road height and rate under each contact.
    Inputs,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum PresetArg {
    Reference,
    Stiff,
}

impl PresetArg {
    pub(crate) fn name(self) -> &'static str {
        match self {
            PresetArg::Reference => "reference",
            PresetArg::Stiff => "stiff",
        }
    }
}

#[derive(Debug, clap::Args)]
pub(crate) struct SolverArgs {
    /// Solver.
    #[arg(long, value_enum, default_value_t = SolverArg::Rk4)]
    pub(crate) solver: SolverArg,
    /// Step of the fixed-step solvers \[s\]; for the adaptive ones, the output grid spacing is dt·every.
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    pub(crate) dt: f64,
    /// Write every N-th step (every N-th grid point).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub(crate) every: usize,
    /// Relative tolerance of the adaptive solvers, in [1e-12, 1e-2] [default: 1e-6].
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) rtol: Option<f64>,
    /// Absolute tolerance of the adaptive solvers [m, rad, m/s, rad/s], in [1e-15, 1e-2]; default rtol/100.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) atol: Option<f64>,
    /// Initial step of the adaptive solvers \[s\] (default: diffsol's estimate).
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) h0: Option<f64>,
    /// Maximum number of steps of the adaptive solvers [default: 10000000].
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) max_steps: Option<usize>,
    /// Locate state events (bump stops engaging, tires leaving or touching the road) and restart on them.
    #[arg(long)]
    pub(crate) events: bool,
    /// Linear algebra of the adaptive implicit solvers [default: nalgebra].
    #[arg(long, value_enum)]
    pub(crate) backend: Option<BackendArg>,
    /// Print the solver statistics as JSON on stderr.
    #[arg(long)]
    pub(crate) stats: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum FormatArg {
    Svg,
    Png,
    Both,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum BackendArg {
    Nalgebra,
    Faer,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum ModelArg {
    Quarter,
    Bicycle,
    Full,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum CornerArg {
    Front,
    Rear,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum SolverArg {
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
    /// The car as its config or preset gives it, at its design load.
    pub(crate) fn car(&self) -> Result<VehicleSpec, ConfigError> {
        Ok(match &self.config {
            Some(p) => VehicleSpec::from_file(p)?,
            None => jounce_vehicles::preset(self.preset.unwrap_or(PresetArg::Reference).name()).expect("known preset"),
        })
    }

    /// The car with its `--load-case` selected (for the commands that inspect it; a run
    /// selects it through its case).
    pub(crate) fn spec(&self) -> Result<VehicleSpec, ConfigError> {
        let mut spec = self.car()?;
        if let Some(name) = &self.load_case {
            spec.select_load(name).map_err(|e| match e {
                ConfigError::Invalid(jounce_mbd::ParamError { value, reason, .. }) => {
                    ConfigError::Invalid(jounce_mbd::ParamError::new("--load-case", value, reason))
                }
                other => other,
            })?;
        }
        Ok(spec)
    }

    pub(crate) fn case_name(&self) -> String {
        match &self.config {
            Some(p) => p.display().to_string(),
            None => format!("the {} preset", self.preset.unwrap_or(PresetArg::Reference).name()),
        }
    }

    pub(crate) fn layout(&self) -> Layout {
        match self.model {
            ModelArg::Quarter => Layout::Quarter(match self.corner.unwrap_or(CornerArg::Front) {
                CornerArg::Front => Axle::Front,
                CornerArg::Rear => Axle::Rear,
            }),
            ModelArg::Bicycle => Layout::Bicycle,
            ModelArg::Full => Layout::Full,
        }
    }

    /// The model of the case, warning on stderr where its static state rests on a bump stop.
    pub(crate) fn model(&self) -> Result<CarModel, ConfigError> {
        let model = jounce_vehicles::build(&self.spec()?, self.layout())?;
        for w in jounce_vehicles::static_warnings(&model) {
            warn(&w);
        }
        Ok(model)
    }

    /// The vehicle parameters as TOML text: the config file, or the preset's text.
    pub(crate) fn parameters(&self) -> Result<String> {
        Ok(match &self.config {
            Some(p) => jounce_io::read_text(p, jounce_io::CONFIG_LIMIT, "a car config")?,
            None => {
                let name = self.preset.unwrap_or(PresetArg::Reference).name();
                jounce_vehicles::preset_text(name).expect("known preset").to_string()
            }
        })
    }

    pub(crate) fn model_description(&self) -> &'static str {
        match self.layout() {
            Layout::Bicycle => "bicycle: each axle lumps its two corners (masses and forces ×2)",
            Layout::Full => "full car: one element per corner",
            Layout::Quarter(_) => "quarter car: one corner, its share of the sprung mass",
        }
    }
}

impl RunArgs {
    /// The case these flags name (`record`: the channels of a command that records some;
    /// `skip`: the window of one that measures): one [`CaseSpec`], as a study file and
    /// Python fill it in, checked by the case, its errors keyed by the flags' names.
    pub(crate) fn case(&self, record: Option<Record>, skip: Option<f64>) -> Result<Case> {
        let name = |v: Option<clap::builder::PossibleValue>| v.map(|v| v.get_name().to_string());
        let s = &self.solver;
        let spec = CaseSpec {
            model: name(self.case.model.to_possible_value()).unwrap_or_default(),
            corner: self.case.corner.and_then(|c| name(c.to_possible_value())),
            load_case: self.case.load_case.clone(),
            solver: name(s.solver.to_possible_value()).unwrap_or_default(),
            dt: s.dt,
            every: s.every,
            rtol: s.rtol,
            atol: s.atol,
            h0: s.h0,
            max_steps: s.max_steps,
            events: s.events,
            backend: s.backend.and_then(|b| name(b.to_possible_value())),
            t_end: self.t_end,
            skip,
            record,
            ..CaseSpec::default()
        };
        if skip.is_some() {
            spec.check_window().map_err(cli_error)?;
        }
        let case = spec.case(self.case.car()?, Record::All).map_err(cli_error)?;
        let ignored: Vec<String> =
            case.settings.ignored().iter().map(|n| format!("--{}", n.replace('_', "-"))).collect();
        if !ignored.is_empty() {
            warn(&format!(
                "{} {} only to the adaptive solvers; ignored by {} (fixed step --dt)",
                ignored.join(", "),
                if ignored.len() == 1 { "applies" } else { "apply" },
                case.settings.kind.name()
            ));
        }
        Ok(case)
    }

    /// The case's model, warning on stderr where its static state rests on a bump stop.
    pub(crate) fn model(case: &Case) -> Result<CarModel> {
        let model = case.model().map_err(cli_error)?;
        for w in jounce_vehicles::static_warnings(&model) {
            warn(&w);
        }
        Ok(model)
    }

    /// The solver of `case`'s run of `model`, once it may start: the case's guards
    /// (time resolution, cost, road length, RK4's stability bound; `jounce_case`) and the
    /// size of the CSV of `columns` it writes (`guards.rs`), the right-hand side compiled
    /// where the run is long enough for it to pay.
    pub(crate) fn start(
        &self,
        case: &Case,
        model: &Model,
        output: Option<&std::path::Path>,
        in_memory: bool,
        columns: usize,
    ) -> Result<Run> {
        let allow = Allow { large: self.allow_large, unstable: self.allow_unstable };
        let (solver, warnings) = case.start(model, in_memory, allow).map_err(cli_error)?;
        for w in warnings {
            warn(&w);
        }
        let plan = guards::Plan {
            fixed_dt: case.settings.kind.fixed().then_some(case.settings.dt),
            dt_out: case.settings.dt_out(),
            t_end: case.t_end,
            output: output.map(|p| p.to_path_buf()),
            in_memory,
            allow_large: self.allow_large,
            columns,
        };
        guards::check_size(model, &plan)?;
        Ok(solver)
    }
}

/// A case's error as the CLI says it: keyed by the flag (`--t-end`), exit code 2 for
/// bad input (1 stays for a run that failed).
pub(crate) fn cli_error(e: CaseError) -> anyhow::Error {
    match e.keyed(|k| format!("--{}", k.replace('_', "-"))) {
        CaseError::Config(c) => c.into(),
        CaseError::Unstable(m) => BadInput(format!("{m}, or --allow-unstable to run it anyway")).into(),
        other => BadInput(other.to_string()).into(),
    }
}

/// `--seat NAME=X,Y` \[m\]: a seat on the body, forward and left of the empty body's CG (its datum, which a load does not move).
pub(crate) fn parse_seat(s: &str) -> std::result::Result<jounce_ride::Seat, String> {
    let bad =
        || format!("`{s}`: a seat is NAME=X,Y in metres forward and left of the empty body's CG, e.g. driver=0.5,0.35");
    let (name, xy) = s.split_once('=').ok_or_else(bad)?;
    let (x, y) = xy.split_once(',').ok_or_else(bad)?;
    let (x, y): (f64, f64) = (x.trim().parse().map_err(|_| bad())?, y.trim().parse().map_err(|_| bad())?);
    if name.trim().is_empty() || !x.is_finite() || !y.is_finite() {
        return Err(bad());
    }
    Ok(jounce_ride::Seat::floor(name.trim(), x, y))
}
