//! The experiment layer: what sits between [`Simulation::run`](crate::simulation::Simulation::run)
//! and an experiment's `main`, written once.
//!
//! * [`stage`]: a stage runs the simulation in chunks to checks, until a condition, a step
//!   budget, a stop request or a failure, and says how it ended ([`Ending`]); its step count
//!   is what a checkpoint records ([`Stage::from_step`]).
//! * [`pace`]: pieces of bounded wall time between checks, so a stop is answered soon.
//! * [`progress`]: the one progress report (a bar on a terminal, plain lines in a log).
//! * [`series`]: named columns with units filled from the world at a cadence, one CSV
//!   writer, the latest row for recorders ([`LatestRow`]); [`statistics`]: steady-state
//!   means and block errors over any series.
//! * [`wall_box`]: four named walls with a drive per pair (velocity, force, stress servo);
//!   [`box_stress`]: the box's faces, wall pressures, contact stress and strains as a
//!   measurement with its own cadence.
//! * [`cadence`]: `every(n)` run conditions, one per plugin; [`packing`]: grains from a
//!   packing file.
//!
//! Its users: the shear run ([`crate::shear`]), the isotropic compression
//! ([`crate::compression`]) and `examples/biaxial.rs`.

pub mod box_stress;
pub mod cadence;
pub mod pace;
pub mod packing;
pub mod progress;
pub mod series;
pub mod stage;
pub mod statistics;
pub mod wall_box;

pub use box_stress::{BoxMeasure, BoxStressPlugin};
pub use cadence::every;
pub use packing::spawn_packing;
pub use progress::Progress;
pub use series::{Column, ColumnKind, CsvWriter, LatestRow, Series, SeriesCadence, SeriesPlugin};
pub use stage::{Advance, Ending, Stage, StageEnd};
pub use statistics::{MeanError, axial_mean_error, mean_error, steady_state};
pub use wall_box::{BoxState, BoxWalls, Drive, WallBox, WallPair};
