//! Driving a shear run from a program (the Python package, a user's driver): pause it at a
//! step count or a strain and continue it, raise its end strain, and run its steps through
//! the caller's own chunk function (callbacks at a cadence, a check for the caller's own
//! stop requests).
//!
//! A paused run ends its [`ShearRun::execute`] call as a stop request would (ending
//! `Interrupted`, every file and the checkpoint written); calling `execute` again continues
//! it, with the same bits as a run that never paused.

use std::sync::{Arc, Mutex};

use super::checkpoint::{Phase, RunRecord};
use super::config::ShearConfig;
use super::run::{RunError, ShearRun, shear_steps};
use crate::measure::LayerRotation;
use crate::simulation::Simulation;

/// Where the run pauses: after this many more shear steps (counted from the start of the next
/// `execute` call), or at this strain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pause {
    /// More steps of the shear phase (a settle still to do runs first, whole).
    Steps(u64),
    /// At the first step whose nominal strain `v t / h₀` (the count the end strain uses) is at
    /// or beyond this γ.
    Strain(f64),
}

/// Which stage a chunk of steps belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChunkStage {
    /// The settle before shear.
    Settling,
    /// The shear phase, which began at this step of the simulation's clock.
    Shearing {
        /// The clock's step count when shearing began.
        clock_at_start: u64,
    },
}

/// Runs a chunk of `k` steps: `f(sim, k, stage)` must advance the simulation by exactly `k`
/// steps (in `Simulation::run` calls of any sizes; between them it may read and change the
/// state as between any two `run` calls).
pub type ChunkRunner = Arc<Mutex<dyn FnMut(&mut Simulation, u64, ChunkStage) + Send>>;

impl ShearRun {
    /// Pause the next [`ShearRun::execute`] call at `pause` (`None`: run to the end strain).
    pub fn pause_at(&mut self, pause: Option<Pause>) {
        self.pause = pause;
    }

    /// Run every chunk of steps through `runner` instead of `Simulation::run`.
    pub fn run_chunks_with(&mut self, runner: Option<ChunkRunner>) {
        self.chunk_runner = runner;
    }

    /// Raise the end strain to `strain` (a completed run is extended, as `polydem resume
    /// --strain` extends it). A strain not above the configured one is refused.
    pub fn extend_to(&mut self, strain: f64) -> Result<(), RunError> {
        if !(strain > self.config.strain) {
            return Err(RunError::Checkpoint(format!(
                "strain {strain}: the run's end strain is {} already; give a larger one to extend it",
                self.config.strain
            )));
        }
        let before = self.config.clone();
        self.config.strain = strain;
        self.config.validate().map_err(RunError::Config)?;
        let dt = self.cell.sim.clock().dt;
        set_end_strain(&mut self.record, &before, &self.config, dt);
        self.cell.sim.world.resource_mut::<LayerRotation>().end = strain;
        Ok(())
    }

    /// The shear steps at which the pause set by [`ShearRun::pause_at`] falls, for a shear
    /// phase that has done `steps` of `total` (never beyond `total`).
    pub(super) fn pause_step(&self, steps: u64, total: u64) -> u64 {
        let at = match self.pause {
            None => total,
            Some(Pause::Steps(n)) => steps.saturating_add(n),
            Some(Pause::Strain(g)) => {
                let origin = self.record.origin_strain.unwrap_or(0.0);
                let dt = self.cell.sim.clock().dt;
                shear_steps((g - origin).max(0.0), self.record.h0, self.config.velocity, dt)
            }
        };
        at.clamp(steps, total)
    }
}

/// The record's planned shear steps for a new end strain (`config`, raised from `before`'s):
/// counted from the record's strain origin, as a resumed run counts them.
pub(super) fn set_end_strain(record: &mut RunRecord, before: &ShearConfig, config: &ShearConfig, dt: f64) {
    if let Phase::Shearing { .. } = record.stage {
        let origin = record.origin(before.strain, record.h0, config.velocity, dt);
        record.origin_strain = Some(origin);
        if config.strain != before.strain {
            record.total = shear_steps(config.strain - origin, record.h0, config.velocity, dt);
        }
    }
}
