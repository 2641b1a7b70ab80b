//! The `jounce` command line. `anyhow` lives here only; the libraries return
//! structured errors. Exit codes: 0 success, 1 a run that failed (solver, I/O),
//! 2 bad input (config, options).

// Output goes through `output::stdout` and `output::note`, which return or swallow the
// errors that `print!` and `eprintln!` turn into panics (a closed pipe, a full disk).
#![deny(clippy::print_stdout, clippy::print_stderr)]

mod args;
mod commands;
mod guards;
mod output;
mod report_html;
mod solver;
mod workprecision;

use std::io::{self, Write};

use anyhow::Result;
use clap::Parser;
use jounce_solvers::SolverError;
use jounce_vehicles::ConfigError;

use args::{BenchCommand, Cli, Command, ModelArg};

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
            output::note(&format!("error: {msg}"));
            let bad_input = e.chain().any(|c| {
                c.downcast_ref::<ConfigError>().is_some()
                    || c.downcast_ref::<jounce_study::StudyError>().is_some_and(|e| {
                        !matches!(e, jounce_study::StudyError::Io { .. } | jounce_study::StudyError::Stopped { .. })
                    })
                    || c.downcast_ref::<BadInput>().is_some()
                    || matches!(
                        c.downcast_ref::<SolverError>(),
                        Some(SolverError::Settings(jounce_mbd::ParamError { .. }))
                    )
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
        Command::Simulate { run, .. }
        | Command::Plot { run, .. }
        | Command::Report { run, .. }
        | Command::Ride { run, .. } => &run.case,
        Command::Channels { case }
        | Command::Road { case, .. }
        | Command::Fmu { case, .. }
        | Command::Info { case }
        | Command::Validate { case, .. }
        | Command::Modes { case }
        | Command::Frf { case, .. } => case,
        Command::Bench { what: BenchCommand::WorkPrecision { case, .. } } => case,
        Command::ExampleConfig { .. } | Command::Outputs | Command::Study { .. } => return,
    };
    if case.corner.is_some() && !matches!(case.model, ModelArg::Quarter) {
        warn("--corner only applies to --model quarter; ignored");
    }
}

fn execute(cli: Cli) -> Result<()> {
    warn_ignored_case_options(&cli.command);
    match cli.command {
        Command::ExampleConfig { preset } => commands::info::example_config(preset),
        Command::Validate { case, out_dir } => commands::validate::validate(case, out_dir),
        Command::Bench { what: BenchCommand::WorkPrecision { case, t_end, allow_large, output, plot } } => {
            commands::bench::work_precision(case, t_end, allow_large, output, plot)
        }
        Command::Modes { case } => commands::linear::modes(case),
        Command::Frf { case, f_min, f_max, points, input, outputs, seat, plot, allow_undamped } => {
            commands::linear::frf(case, (f_min, f_max, points), &input, outputs, seat, plot, allow_undamped)
        }
        Command::Plot { run: args, fig, all, out_dir, format, data } => {
            commands::plot::plot(args, fig, all, out_dir, format, data)
        }
        Command::Report { run: args, output, no_validation } => commands::report::report(args, output, no_validation),
        Command::Info { case } => commands::info::info(case),
        Command::Channels { case } => commands::info::channels(case),
        Command::Outputs => commands::info::outputs(),
        Command::Road { case, output } => commands::road::road(case, output),
        Command::Fmu { case, dt, t_end, road, outputs, fmi_version, library, output } => {
            commands::fmu::fmu(commands::fmu::FmuArgs { case, dt, t_end, road, outputs, fmi_version, library, output })
        }
        Command::Ride { run, seat, skip, json, plot_dir, exposure_h } => {
            commands::ride::ride(run, seat, skip, json, plot_dir, exposure_h)
        }
        Command::Simulate { run: args, output, record } => commands::simulate::simulate(args, output, record),
        Command::Study { what } => commands::study::study(what),
    }
}

/// Some validation check failed (exit code 1; the table says which).
#[derive(Debug)]
struct ValidationFailed;

impl std::fmt::Display for ValidationFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "validation failed: see the table above and validation.md in --out-dir")
    }
}

impl std::error::Error for ValidationFailed {}

/// An option value that is out of range (exit code 2), e.g. a figure number.
#[derive(Debug)]
pub(crate) struct BadInput(pub(crate) String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}
