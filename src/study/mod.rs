//! Studies: many shear runs described by one TOML file, run on one machine or as a Slurm
//! job array, and their steady-state statistics collected into one table.
//!
//! * [`file`](mod@file): the study file (a base configuration, axes combined as a product, explicit
//!   rows) and its expansion into runs, each with a directory named from its values;
//! * [`state`]: where a run stands (not started, running or stopped, completed, failed) and
//!   the strain it reached; the child command that starts or resumes it;
//! * [`runner`]: `polydem study run FILE --jobs N` (N child processes at a time, SIGTERM
//!   forwarded to each on a stop request);
//! * [`slurm`]: `polydem study slurm` (an sbatch job-array script) and `polydem study task`
//!   (one run in the foreground, requeued when cut by SIGTERM under Slurm);
//! * [`collect`]: `polydem study collect` (`collected.csv`, `collected.md`).

pub mod collect;
pub mod file;
pub mod runner;
pub mod slurm;
pub mod state;

pub use file::{Run, Study};
