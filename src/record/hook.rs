//! The shear driver's two calls: [`start`] inserts the writers a configuration asks for
//! (`rrd`, `vtk`) when shearing begins, [`finish`] removes and closes them at the end of the
//! run, however it ended (completed, Ctrl-C, time-step failure).

use bevy_ecs::prelude::*;

use super::vtk::VtkWriter;
use super::{RecordError, RecordStats, frame_interval};
use crate::shear::ShearConfig;

/// Insert the writers of `config` into `world`. Frames every [`frame_interval`] steps of
/// `config.rrd_every` over the `total` shear steps, on the sampling grid `sample_every`;
/// returns that interval (0 when nothing is recorded).
pub fn start(config: &ShearConfig, world: &mut World, total: u64, sample_every: u64) -> Result<u64, RecordError> {
    if config.rrd.is_none() && config.vtk.is_none() {
        return Ok(0);
    }
    let every = frame_interval(config.rrd_every, total, sample_every);
    // Frames read the components: the fast engine synchronises at them.
    world.get_resource_or_insert_with(crate::engine::SyncPoints::default).0.push(every);
    #[cfg(feature = "rerun")]
    if let Some(path) = &config.rrd {
        use super::rrd::{RrdOptions, RrdRecorder};
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| RecordError::at(dir, e))?;
        }
        let options = RrdOptions {
            every,
            colour: config.rrd_colour.parse().map_err(RecordError)?,
            forces: config.rrd_forces.parse().map_err(RecordError)?,
            recording_name: format!(
                "polydem shear: {} grains, λ = {}, {}, seed {}",
                world.query::<&crate::components::ParticleId>().iter(world).count(),
                config.aspect,
                config.orientation,
                config.seed
            ),
            ..RrdOptions::default()
        };
        world.insert_resource(RrdRecorder::create(path, options)?);
    }
    if let Some(dir) = &config.vtk {
        world.insert_resource(VtkWriter::create(dir, every)?);
    }
    Ok(every)
}

/// Remove and close the writers; their statistics (rrd first). Every writer is closed even
/// when an earlier one fails; the first error is returned.
pub fn finish(world: &mut World) -> Result<Vec<RecordStats>, RecordError> {
    let mut out = Vec::new();
    let mut first_error = None;
    #[cfg(feature = "rerun")]
    if let Some(r) = world.remove_resource::<super::rrd::RrdRecorder>() {
        match r.finish() {
            Ok(s) => out.push(s),
            Err(e) => first_error = first_error.or(Some(e)),
        }
    }
    if let Some(w) = world.remove_resource::<VtkWriter>() {
        match w.finish() {
            Ok(s) => out.push(s),
            Err(e) => first_error = first_error.or(Some(e)),
        }
    }
    match first_error {
        Some(e) => Err(e),
        None => Ok(out),
    }
}
