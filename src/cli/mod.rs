//! The `polydem` command line (clap derive): one subcommand per experiment.
//!
//! * `polydem generate … --out FILE` ([`generate`]): build and compress a sample, write a
//!   packing file;
//! * `polydem shear … --out DIR` ([`shear`]): the periodic shear cell.
//!
//! The other commands of the interface (`run`, `resume`) arrive with their issues. Every error names the bad option or value and the allowed range and exits
//! non-zero (2 for a usage error, 1 for a failed run) without a panic.

pub mod generate;
pub mod shear;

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
pub enum Command {
    /// Build a sample (Voronoi grains, elongation), compress it isotropically with four
    /// walls to the target pressure (friction 0), write a packing file.
    Generate(generate::GenerateArgs),
    /// The periodic shear cell of Peña, García-Rojo & Herrmann (2007).
    #[command(allow_negative_numbers = true)]
    Shear(shear::ShearArgs),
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
        Command::Shear(a) => match shear::run(a) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(if matches!(e, shear::ShearError::Failed(_)) { 1 } else { 2 })
            }
        },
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
