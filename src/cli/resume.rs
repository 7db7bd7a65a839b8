//! `polydem resume OUT`: continue the run in `OUT` from its checkpoint, bit for bit as if it
//! had never stopped; with `--strain`, extend a finished run (see [`crate::shear::resume`]).

use clap::Args;
use std::path::PathBuf;

use super::Failure;
use super::shear::{finish, input_or_run};
use crate::shear::ShearRun;
use crate::shear::resume::ResumeOptions;
use crate::shear::run::RunEnding;

/// Options of `polydem resume`.
#[derive(Args, Debug, Default)]
pub struct ResumeArgs {
    /// Output directory of the run (it holds checkpoint.cbor).
    pub out: PathBuf,
    /// Run (or extend a finished run) to this end strain γ; the sampling interval stays the
    /// run's.
    #[arg(long, value_parser = super::number_above(0.0, 1e6, ""))]
    pub strain: Option<f64>,
    /// Take the steady-state statistics from this strain instead of the run's.
    #[arg(long, value_parser = super::number_in(0.0, 1e6, ""))]
    pub steady_from: Option<f64>,
    /// Worker threads, 0 = one per core (the results do not depend on it).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Wall-clock minutes between checkpoints, fractions allowed; 0 = only at the end.
    #[arg(long, value_name = "MIN", value_parser = super::number_in(0.0, 1e9, " minutes"))]
    pub checkpoint_every: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Run `polydem resume`.
pub fn run(args: ResumeArgs) -> Result<RunEnding, Failure> {
    let options = ResumeOptions {
        strain: args.strain,
        steady_from: args.steady_from,
        threads: args.threads,
        checkpoint_every: args.checkpoint_every,
    };
    crate::shear::run::install_interrupt_handler();
    let mut run = ShearRun::resume(&args.out, &options, !args.quiet).map_err(input_or_run)?;
    finish(&mut run)
}
