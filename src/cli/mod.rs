//! The `polydem` command line (clap derive): one subcommand per experiment.
//!
//! * `polydem generate … --out FILE` ([`generate`]): build and compress a sample, write a
//!   packing file;
//! * `polydem shear … --out DIR` ([`shear`]): the periodic shear cell (`--from CHECKPOINT`
//!   branches a new run from a saved state);
//! * `polydem resume OUT` ([`resume`]): continue a run from its checkpoint;
//! * `polydem study run|slurm|status|collect FILE` ([`study`]): many runs from one study file;
//! * `polydem contacts OUT` ([`contacts`]): the contact network at a run's checkpoint as CSV.
//!
//! Every error names the bad option or value and the allowed range and exits non-zero
//! without a panic; the exit codes are those of [`crate::signals`] (0 completed, 1 a file
//! could not be written while running, 2 bad input, 3 stopped by a signal with the
//! checkpoint written, 4 stopped by the blow-up guard).

pub mod contacts;
pub mod generate;
pub mod resume;
pub mod shear;
pub mod study;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Two-dimensional discrete-element simulation of convex polygonal grains.
#[derive(Parser, Debug)]
#[command(name = "polydem", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
#[allow(clippy::large_enum_variant)] // parsed once per process
pub enum Command {
    /// Build a sample (Voronoi grains, elongation), compress it isotropically with four
    /// walls to the target pressure (friction 0), write a packing file.
    Generate(generate::GenerateArgs),
    /// The periodic shear cell of Peña, García-Rojo & Herrmann (2007).
    #[command(allow_negative_numbers = true)]
    Shear(shear::ShearArgs),
    /// Continue a shear run from its checkpoint (OUT/checkpoint.cbor), bit for bit as if it
    /// had never stopped; with --strain, extend a finished run.
    Resume(resume::ResumeArgs),
    /// Many runs from one study file (base configuration, axes, rows): run them here N at a
    /// time or as a Slurm job array, see where they stand, collect their statistics.
    Study(study::StudyArgs),
    /// Write the contact network (grains, branch vectors, normal and tangential forces) at a
    /// run's checkpoint as CSV: RUN/contacts_end.csv unless --out is given.
    Contacts(contacts::ContactsArgs),
}

/// Why a command did not complete.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// Bad options, configuration or input files: nothing was run (exit code 2).
    Input(String),
    /// A file could not be written while running (exit code 1).
    Run(String),
}

fn exit_code(r: Result<crate::shear::run::RunEnding, Failure>) -> ExitCode {
    use crate::shear::run::RunEnding;
    use crate::signals::*;
    ExitCode::from(match r {
        Ok(RunEnding::Completed) => EXIT_OK,
        Ok(RunEnding::Interrupted) => EXIT_INTERRUPTED,
        Ok(RunEnding::Failed) => EXIT_BLOWN_UP,
        Err(Failure::Input(e)) => {
            eprintln!("error: {e}");
            EXIT_BAD_INPUT
        }
        Err(Failure::Run(e)) => {
            eprintln!("error: {e}");
            EXIT_RUN_ERROR
        }
    })
}

/// Parse the process arguments and run the command; the process exit code.
pub fn run() -> ExitCode {
    install_panic_hook();
    run_from(std::env::args_os())
}

/// A panic is a bug, not a message for the user: report it on one line (where and what,
/// no backtrace) and exit with status 1 (a failed run). `POLYDEM_BACKTRACE=1` keeps Rust's
/// own report (with `RUST_BACKTRACE`, its backtrace).
fn install_panic_hook() {
    if std::env::var_os("POLYDEM_BACKTRACE").is_some_and(|v| v != "0") {
        return;
    }
    std::panic::set_hook(Box::new(|info| {
        let payload = info.payload();
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let at = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        eprintln!(
            "\nerror: internal error{at}: {what}\n(a bug in polydem: please report it with the command line; \
             POLYDEM_BACKTRACE=1 shows the details)"
        );
        std::process::exit(1);
    }));
}

/// Parse `args` (the first is the program name) and run the command.
pub fn run_from<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    match cli.command {
        Command::Generate(a) => generate::run(&a),
        Command::Shear(a) => exit_code(shear::run(a)),
        Command::Resume(a) => exit_code(resume::run(a)),
        Command::Study(a) => study::run(a),
        Command::Contacts(a) => contacts::run(&a),
    }
}

/// A clap value parser for a finite number in `[lo, hi]` (message names the range).
pub fn number_in(lo: f64, hi: f64, unit: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |s: &str| {
        let v: f64 = s.trim().parse().map_err(|_| format!("not a number; allowed: {lo} to {hi}{unit}"))?;
        if v.is_finite() && v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(format!("out of range; allowed: {lo} to {hi}{unit}"))
        }
    }
}

/// A clap value parser for a finite number in `(lo, hi]` (lower bound excluded).
pub fn number_above(lo: f64, hi: f64, unit: &'static str) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |s: &str| {
        let v: f64 = s.trim().parse().map_err(|_| format!("not a number; allowed: > {lo} and <= {hi}{unit}"))?;
        if v.is_finite() && v > lo && v <= hi {
            Ok(v)
        } else {
            Err(format!("out of range; allowed: > {lo} and <= {hi}{unit}"))
        }
    }
}
