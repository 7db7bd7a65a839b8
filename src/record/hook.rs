//! An experiment's two calls: [`start`] inserts the writers a [`RecordRequest`] asks for
//! (`rrd`, `vtk`), [`finish`] removes and closes them at the end of the run, however it
//! ended (completed, a signal, a time-step failure).

use bevy_ecs::prelude::*;
use std::path::PathBuf;

use super::vtk::VtkWriter;
use super::{ColourBy, ForceFilter, RecordError, RecordStats, SeriesLine};

/// The recordings an experiment asks for.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RecordRequest {
    /// The `.rrd` file, if any.
    pub rrd: Option<PathBuf>,
    /// The VTK directory, if any.
    pub vtk: Option<PathBuf>,
    /// Frame interval, steps (frames in the steps completing a multiple of it).
    pub every: u64,
    /// What colours the free grains (rrd).
    pub colour: ColourBy,
    /// Which contacts the force-chain layer draws (rrd).
    pub forces: ForceFilter,
    /// Name shown by the viewer (rrd).
    pub recording_name: String,
    /// The time series logged (rrd).
    pub series: Vec<SeriesLine>,
}

/// Insert the writers of `request` into `world` (nothing when it asks for none). The fast
/// engine synchronises at the frames.
pub fn start(request: &RecordRequest, world: &mut World) -> Result<(), RecordError> {
    if request.rrd.is_none() && request.vtk.is_none() {
        return Ok(());
    }
    // Frames read the components: the fast engine synchronises at them.
    crate::schedule::sync_every(world, request.every);
    #[cfg(feature = "rerun")]
    if let Some(path) = &request.rrd {
        use super::rrd::{RrdOptions, RrdRecorder};
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| RecordError::at(dir, e))?;
        }
        let options = RrdOptions {
            every: request.every,
            colour: request.colour,
            forces: request.forces,
            recording_name: request.recording_name.clone(),
            series: request.series.clone(),
            ..RrdOptions::default()
        };
        world.insert_resource(RrdRecorder::create(path, options)?);
    }
    #[cfg(not(feature = "rerun"))]
    if let Some(path) = &request.rrd {
        return Err(RecordError::at(path, "this build has no `rerun` feature"));
    }
    if let Some(dir) = &request.vtk {
        world.insert_resource(VtkWriter::create(dir, request.every)?);
    }
    Ok(())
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
