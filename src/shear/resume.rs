//! Continuing a shear run from its checkpoint, and branching new runs from one.
//!
//! * [`ShearRun::resume`] (`polydem resume OUT`): the run in `OUT` continues from
//!   `OUT/checkpoint.cbor` with the configuration it ran with; `series.csv` and `layers.csv`
//!   are rewritten from the rows the checkpoint holds (rows written after it, by a run that
//!   was killed, are dropped), so the files end up byte for byte those of a run that never
//!   stopped. With a larger `strain`, a finished run is extended; the sampling interval
//!   stays the one it ran with, so the result is that of a run to the larger strain with
//!   the same `every` (and `steady_from`).
//! * [`ShearRun::branch`] (`polydem shear --from CHECKPOINT --out NEW`): a new run in `NEW`
//!   starts from the saved state with options that may differ ([`BRANCH_KEYS`]): the strain
//!   goes on from the saved one (γ is still measured from the start of shear with the same
//!   h₀), the series, profiles and distributions start afresh at the branch point. Changing Δt
//!   rescales the Gear predictor's scaled derivatives `rₙ = Δtⁿ/n! dⁿx/dtⁿ` exactly.

use std::path::Path;

use super::checkpoint::{FILE_NAME, Phase, RunRecord, ShearCheckpoint};
use super::config::ShearConfig;
use super::run::{RunEnding, RunError, ShearRun, drive_walls, set_friction, shear_steps};
use super::setup::ShearCell;
use crate::measure::{LayerRotation, MeasureEvery, PolarDistributions};
use crate::prelude::*;

/// Keys of the configuration a branch may change. Every other key must equal the
/// checkpoint's: they describe the sample, the walls or the contact law the saved state was
/// made with.
pub const BRANCH_KEYS: [&str; 20] = [
    "velocity",
    "strain",
    "steady_from",
    "dt",
    "dt_fraction",
    "friction",
    "background_damping",
    "normal_damping",
    "damping_ratio",
    "threads",
    "every",
    "profile_increment",
    "track",
    "track_band",
    "checkpoint_every",
    "rrd",
    "rrd_every",
    "rrd_colour",
    "rrd_forces",
    "snapshots_every",
];

/// Options of `polydem resume`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ResumeOptions {
    /// Extend to this end strain.
    pub strain: Option<f64>,
    /// Steady-state statistics from this strain instead of the run's.
    pub steady_from: Option<f64>,
    /// Worker threads (the results do not depend on them).
    pub threads: Option<usize>,
    /// Minutes between checkpoints.
    pub checkpoint_every: Option<f64>,
}

fn checkpoint_error(e: impl std::fmt::Display) -> RunError {
    RunError::Checkpoint(e.to_string())
}

/// The keys in which `a` and `b` differ, outside [`BRANCH_KEYS`] (and `vtk`).
pub fn fixed_keys_changed(a: &ShearConfig, b: &ShearConfig) -> Vec<String> {
    let table = |c: &ShearConfig| toml::Table::try_from(c).unwrap_or_default();
    let (ta, tb) = (table(a), table(b));
    let mut keys: Vec<&String> = ta.keys().chain(tb.keys()).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter(|k| !BRANCH_KEYS.contains(&k.as_str()) && k.as_str() != "vtk")
        .filter(|k| ta.get(*k) != tb.get(*k))
        .cloned()
        .collect()
}

impl ShearRun {
    /// Continue the run in `out` from its checkpoint (module docs).
    pub fn resume(out: &Path, options: &ResumeOptions, progress: bool) -> Result<Self, RunError> {
        let path = out.join(FILE_NAME);
        let lock = if out.is_dir() { Some(super::outcome::lock(out)?) } else { None };
        if !path.is_file() {
            return Err(RunError::Checkpoint(format!(
                "{}: no checkpoint, so there is nothing to resume (a shear run writes {FILE_NAME} into its output \
                 directory every checkpoint_every minutes and when it ends)",
                out.display()
            )));
        }
        let ck = ShearCheckpoint::load(&path).map_err(checkpoint_error)?;
        let mut config = ck.config.clone();
        let mut record = ck.run.clone();
        if let Some(s) = options.steady_from {
            config.steady_from = s;
        }
        if let Some(t) = options.threads {
            config.threads = t;
        }
        if let Some(m) = options.checkpoint_every {
            config.checkpoint_every = m;
        }
        let strain_now = ck.measures.sample.strain;
        if let Some(s) = options.strain {
            if s < config.strain && matches!(record.stage, Phase::Shearing { steps } if steps > 0) {
                let at = if record.samples.is_empty() { 0.0 } else { strain_now };
                if s <= at {
                    return Err(RunError::Checkpoint(format!(
                        "--strain {s}: the run is already at γ = {at:.4}; give a larger end strain"
                    )));
                }
            }
            config.strain = s;
        }
        config.validate().map_err(RunError::Config)?;
        match record.ending {
            Some(RunEnding::Completed) if options.strain.is_none_or(|s| s <= ck.config.strain) => {
                return Err(RunError::Checkpoint(format!(
                    "{}: the run completed at γ = {} already; give --strain larger than {} to extend it",
                    out.display(),
                    ck.config.strain,
                    ck.config.strain
                )));
            }
            Some(RunEnding::Failed) => {
                eprintln!("warning: the run stopped at a blow-up; it resumes from its last good checkpoint");
            }
            _ => {}
        }
        record.ending = None;
        // The steps count from the record's origin (a branch's from its start), and the end
        // strain may have been raised.
        super::control::set_end_strain(&mut record, &ck.config, &config, f64::from_bits(ck.sim.dt));
        let mut state = ck.sim.clone();
        state.threads = config.threads;
        let mut ck = ck;
        ck.sim = state;
        let mut cell = ck.rebuild(&config).map_err(RunError::Checkpoint)?;
        {
            let mut lr = cell.sim.world.resource_mut::<LayerRotation>();
            lr.start = config.steady_from;
            lr.end = config.strain;
        }
        let sample = (ck.measures.geometry.mean_diameter, density_of(&mut cell));
        let config_path = out.join("config.toml");
        super::outcome::io(&config_path, std::fs::write(&config_path, config.to_toml_described()))?;
        let lock = match lock {
            Some(l) => l,
            None => super::outcome::lock(out)?,
        };
        let mut run = ShearRun::assemble(config, cell, record, (out, lock), progress, sample);
        run.record_frames = false;
        if progress && (run.config.rrd.is_some() || run.config.vtk.is_some()) {
            eprintln!("note: recordings are not continued by a resumed run");
        }
        Ok(run)
    }

    /// A new run in `out` from the checkpoint at `from` with `config` (module docs).
    pub fn branch(from: &Path, config: &ShearConfig, out: &Path, progress: bool) -> Result<Self, RunError> {
        let lock = super::outcome::lock(out)?;
        let ck = ShearCheckpoint::load(from).map_err(checkpoint_error)?;
        let mut config = config.clone();
        // The sample's description stays the checkpoint's.
        config.packing = ck.config.packing.clone();
        let changed = fixed_keys_changed(&ck.config, &config);
        if !changed.is_empty() {
            return Err(RunError::Checkpoint(format!(
                "--from: {} cannot change in a branch (the saved state was made with them); a branch may change {}",
                changed.join(", "),
                BRANCH_KEYS.join(", ")
            )));
        }
        config.validate().map_err(RunError::Config)?;
        let old_dt = f64::from_bits(ck.sim.dt);
        let mut cell = ck.rebuild(&config).map_err(RunError::Checkpoint)?;
        let new_dt = match config.dt {
            Some(dt) => dt,
            None => {
                let t_c = crate::simulation::critical_time(&mut cell.sim.world)
                    .ok_or_else(|| RunError::Checkpoint("no free grain of positive mass: no collision time".into()))?;
                t_c * config.dt_fraction
            }
        };
        if new_dt.to_bits() != old_dt.to_bits() {
            change_time_step(&mut cell, new_dt);
        }
        {
            let w = &mut cell.sim.world;
            w.resource_mut::<SimParams>().threads = config.threads;
            for m in &mut w.resource_mut::<Materials>().0 {
                m.normal_damping = config.normal_damping;
                m.tangential_damping = config.damping_ratio * config.normal_damping;
            }
        }
        let mut record = RunRecord::new();
        match ck.run.stage {
            Phase::Settling { steps } => record.stage = Phase::Settling { steps },
            Phase::Shearing { .. } => {
                set_friction(&mut cell, config.friction);
                cell.sim.world.resource_mut::<SimParams>().background_damping = config.background_damping;
                drive_walls(&mut cell, config.velocity);
                let strain_now = ck.measures.sample.strain;
                if config.strain <= strain_now {
                    return Err(RunError::Checkpoint(format!(
                        "--strain {}: the saved state is at γ = {strain_now:.4} already; give a larger end strain",
                        config.strain
                    )));
                }
                record.start = ck.run.start;
                record.settle_steps = ck.run.settle_steps;
                record.h0 = ck.run.h0;
                record.total = shear_steps(config.strain - strain_now, record.h0, config.velocity, new_dt);
                record.origin_strain = Some(strain_now);
                record.every = if config.every > 0 { config.every } else { (record.total / 500).max(1) };
                record.stage = Phase::Shearing { steps: 0 };
                let w = &mut cell.sim.world;
                w.insert_resource(MeasureEvery(record.every));
                *w.resource_mut::<LayerRotation>() =
                    LayerRotation::new(config.layers, config.profile_increment, config.steady_from, config.strain);
                w.resource_mut::<PolarDistributions>().clear_averages();
            }
        }
        std::fs::create_dir_all(out).map_err(|e| RunError::Io(out.to_path_buf(), e))?;
        let config_path = out.join("config.toml");
        super::outcome::io(&config_path, std::fs::write(&config_path, config.to_toml_described()))?;
        let sample = (ck.measures.geometry.mean_diameter, density_of(&mut cell));
        Ok(ShearRun::assemble(config, cell, record, (out, lock), progress, sample))
    }
}

fn density_of(cell: &mut ShearCell) -> f64 {
    cell.sim.world.resource::<Materials>().0.first().map_or(f64::NAN, |m| m.density)
}

/// Change Δt to `dt` (s), rescaling every grain's Gear terms `rₙ` by `(dt/Δt)ⁿ`.
pub fn change_time_step(cell: &mut ShearCell, dt: f64) {
    let world = &mut cell.sim.world;
    let old = world.resource::<Clock>().dt;
    let r = dt / old;
    let mut q = world.query::<&mut GearHistory>();
    for mut g in q.iter_mut(world) {
        let mut scale = r * r;
        for k in 0..4 {
            g.lin[k] *= scale;
            g.ang[k] *= scale;
            scale *= r;
        }
    }
    world.resource_mut::<Clock>().dt = dt;
}
