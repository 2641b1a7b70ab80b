//! The `jounce` command line. `anyhow` lives here only; the libraries return
//! structured errors. Exit codes: 0 success, 1 a run that failed (solver, I/O),
//! 2 bad input (config, options).

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use jounce_mbd::Model;
use jounce_solvers::{simulate, Rk4, SolverError};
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
        case: CaseArgs,
        /// Solver.
        #[arg(long, value_enum, default_value_t = SolverArg::Rk4)]
        solver: SolverArg,
        /// Fixed step [s].
        #[arg(long, default_value_t = 1e-3)]
        dt: f64,
        /// End time [s].
        #[arg(long, default_value_t = 5.0)]
        t_end: f64,
        /// Write every N-th step.
        #[arg(long, default_value_t = 1)]
        every: usize,
        /// Output file (default: stdout). Written to a temporary file and renamed on success.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Lists every output channel of a model with unit and sign convention.
    Channels {
        #[command(flatten)]
        case: CaseArgs,
    },
    /// Prints a complete, commented TOML config of the reference case.
    ExampleConfig,
    /// Prints DOFs, static wheel loads, static deflections and preloads.
    Info {
        #[command(flatten)]
        case: CaseArgs,
    },
}

#[derive(Debug, clap::Args)]
struct CaseArgs {
    /// Vehicle model.
    #[arg(long, value_enum, default_value_t = ModelArg::Bicycle)]
    model: ModelArg,
    /// Corner of the quarter car.
    #[arg(long, value_enum, default_value_t = CornerArg::Front)]
    corner: CornerArg,
    /// Vehicle config (TOML); the reference case when absent.
    #[arg(long)]
    config: Option<PathBuf>,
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
}

impl CaseArgs {
    fn model(&self) -> Result<Model, ConfigError> {
        let spec = match &self.config {
            Some(p) => VehicleSpec::from_file(p)?,
            None => jounce_vehicles::reference_case(),
        };
        let layout = match self.model {
            ModelArg::Quarter => Layout::Quarter(match self.corner {
                CornerArg::Front => Axle::Front,
                CornerArg::Rear => Axle::Rear,
            }),
            ModelArg::Bicycle => Layout::Bicycle,
            ModelArg::Full => Layout::Full,
        };
        jounce_vehicles::build(&spec, layout)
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
            eprintln!("error: {e:#}");
            let bad_input = e.chain().any(|c| {
                c.downcast_ref::<ConfigError>().is_some()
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

fn execute(cli: Cli) -> Result<()> {
    match cli.command {
        Command::ExampleConfig => {
            print!("{}", jounce_vehicles::REFERENCE_TOML);
            Ok(())
        }
        Command::Info { case } => {
            let model = case.model()?;
            print!("{}", jounce_vehicles::info(&model));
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
        Command::Simulate { case, solver, dt, t_end, every, output } => {
            let SolverArg::Rk4 = solver;
            // Settings are checked before any output file is created.
            for (what, value, ok) in
                [("dt", dt, dt.is_finite() && dt > 0.0), ("t_end", t_end, t_end.is_finite() && t_end > 0.0)]
            {
                if !ok {
                    return Err(SolverError::Settings {
                        what,
                        value: value.to_string(),
                        reason: "must be a positive, finite number of seconds".into(),
                    }
                    .into());
                }
            }
            if every == 0 {
                return Err(SolverError::Settings {
                    what: "every",
                    value: "0".into(),
                    reason: "must be at least 1".into(),
                }
                .into());
            }
            let model = case.model()?;
            let mut rk4 = Rk4 { dt, every, step_onto_breakpoints: true };
            match output {
                None => {
                    let stdout = io::stdout();
                    let mut w = BufWriter::new(stdout.lock());
                    write_csv(&model, &mut rk4, t_end, &mut w)?;
                    w.flush()?;
                    Ok(())
                }
                Some(path) => write_atomically(&path, |w| write_csv(&model, &mut rk4, t_end, w)),
            }
        }
    }
}

fn write_csv<W: Write>(model: &Model, solver: &mut Rk4, t_end: f64, w: &mut W) -> Result<()> {
    let names: Vec<&str> = model.channels().iter().map(|c| c.name.as_str()).collect();
    writeln!(w, "{}", names.join(","))?;
    simulate(model, solver, t_end, |row| {
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                w.write_all(b",")?;
            }
            write!(w, "{v:e}")?;
        }
        w.write_all(b"\n")?;
        Ok(())
    })
    .context("simulation failed")?;
    Ok(())
}

/// Writes through a temporary file in the target's directory and renames it
/// into place only when `body` succeeded: a failed run leaves nothing behind.
fn write_atomically(
    path: &Path,
    body: impl FnOnce(&mut BufWriter<&mut tempfile::NamedTempFile>) -> Result<()>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".jounce-")
        .suffix(".tmp")
        .tempfile_in(&dir)
        .with_context(|| format!("cannot create a file in {}", dir.display()))?;
    {
        let mut w = BufWriter::new(&mut tmp);
        body(&mut w)?;
        w.flush()?;
    }
    tmp.persist(path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}
