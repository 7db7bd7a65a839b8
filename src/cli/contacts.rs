//! `polydem contacts OUT`: the contact network at a run's checkpoint as a CSV file
//! ([`crate::record::contacts`]), for runs that ended before shear runs wrote
//! `contacts_end.csv` and for a running run's latest state. The checkpoint holds the grains
//! and the tangential springs but not the forces, so the state is rebuilt and advanced by
//! one time step (Δγ ≈ 10⁻⁶ in the paper's cell): the file holds that step's forces. The run
//! directory is not changed unless `--out` points into it (the default does:
//! `OUT/contacts_end.csv`).

use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

use crate::shear::checkpoint::ShearCheckpoint;
use crate::signals::{EXIT_BAD_INPUT, EXIT_OK, EXIT_RUN_ERROR};

/// Options of `polydem contacts`.
#[derive(Args, Debug)]
pub struct ContactsArgs {
    /// Output directory of the run (it holds checkpoint.cbor).
    pub run: PathBuf,
    /// File to write [default: RUN/contacts_end.csv].
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Run `polydem contacts`.
pub fn run(args: &ContactsArgs) -> ExitCode {
    let mut ck = match ShearCheckpoint::load(&args.run) {
        Ok(ck) => ck,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let mut config = ck.config.clone();
    (ck.sim.threads, config.threads) = (1, 1);
    let mut cell = match ck.rebuild(&config) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {}: {e}", args.run.display());
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    cell.sim.step();
    let path = args.out.clone().unwrap_or_else(|| args.run.join("contacts_end.csv"));
    match crate::record::write_contacts(&cell.sim.world, &path) {
        Ok(n) => {
            eprintln!(
                "{}: {n} contacts of step {} (the step after the checkpoint; its last sample at γ = {:.4})",
                path.display(),
                cell.sim.clock().step,
                ck.measures.sample.strain
            );
            ExitCode::from(EXIT_OK)
        }
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            ExitCode::from(EXIT_RUN_ERROR)
        }
    }
}
