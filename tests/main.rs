//! The one integration-test binary: each module checks physics or numerics against a
//! stated value (an analytic result, a conservation law, or an independent computation).

mod common;
mod oracle;

mod bad_input;
mod biaxial;
mod book;
mod checkpoint;
mod checkpoint_versions;
mod cli;
mod collisions;
mod conservation;
mod determinism;
mod energy;
mod engine;
mod friction;
mod fuzz_geometry;
mod geometry;
mod invariance;
mod kill;
mod layer_profiles;
mod micro;
mod paper_measures;
mod periodic;
mod preparation;
#[cfg(feature = "rerun")]
mod record;
mod referee;
mod run_control;
mod run_lock;
mod sample;
mod schedule;
mod shear;
mod shear_cli;
mod state;
mod study;
