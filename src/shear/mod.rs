//! The periodic shear cell of Peña, García-Rojo & Herrmann (2007), "Numerical experiment":
//! a dense packing, periodic in x, between two rigid layers of grains; the bottom layer is
//! fixed, the top one moves at the relative velocity `v` and is free in y under a
//! constant normal force `F_n`.
//!
//! * [`config`]: every parameter, with units and defaults (the TOML keys of `polydem shear`);
//! * [`setup`]: a packing → a [`Simulation`](crate::simulation::Simulation) with the wall layers;
//! * [`measure`]: the macroscopic measurements (strain, `F_s/F_n`, void ratio, coordination,
//!   kinetic energy, background-damping share) as a system in `StepSet::Measure`;
//! * [`series`]: the sampled series, its CSV file and the steady-state statistics;
//! * [`distributions`]: polar histograms, rotation PDF, rotation profile and band width;
//! * [`layers`]: per-layer profiles written with the series (`layers.csv`);
//! * [`lateral`]: the lateral stress servo of the settling phase (σ_xx = p at the start);
//! * [`settle`]: the settling phase (damped top wall, lateral servo, stop rule);
//! * [`run`]: the driver (settling, shearing, progress, signals, checkpoints, output files);
//! * [`outcome`]: how a run ended, what it measured, `summary.json`;
//! * [`checkpoint`]: the run's checkpoint (state, accumulators, stage);
//! * [`control`]: pausing, continuing and extending a run from a program; its chunk runner;
//! * [`resume`]: resuming, extending and branching runs; the end state as a packing;
//! * [`guard`]: the blow-up guard.
//! * [`output`]: the output directory, checked before the run (writable, not another run's);

pub mod band_stats;
pub mod checkpoint;
pub mod config;
pub mod control;
pub mod distributions;
pub mod guard;
pub mod lateral;
pub mod layers;
pub mod measure;
pub mod outcome;
pub mod output;
pub mod recording;
pub mod resume;
pub mod run;
pub mod sample;
pub mod series;
pub mod settle;
pub mod setup;
pub mod tracks;

pub use config::ShearConfig;
pub use measure::{MacroSample, ShearGeometry};
pub use run::{RunOutcome, ShearRun, run_shear};
pub use setup::{ShearCell, build_shear_cell, build_shear_cell_with};
