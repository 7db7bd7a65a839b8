//! Recordings of a run: a Rerun `.rrd` stream ([`rrd`], behind the default-on `rerun`
//! feature) and ParaView `.vtp`/`.pvd` files ([`vtk`]); and, as a plain file, the contact
//! network of one step ([`contacts`]: one CSV row a contact, for force-chain pictures), and
//! snapshots of the contact network and the grain state as Parquet files ([`snapshots`]).
//!
//! Both follow the same pattern (architecture pattern 5): [`RecordPlugin`] adds their systems
//! to `OutputSystems::Record`, each gated by `resource_exists` on its writer resource, so a run
//! records only when the experiment inserted a writer ([`rrd::RrdRecorder`],
//! [`vtk::VtkWriter`]); nothing outside this module knows that Rerun exists.
//!
//! * Frames (geometry) are written every `every` steps, counted like
//!   [`crate::measure::MeasureEvery`]: a frame is taken in the step that completes a multiple
//!   of `every` steps. The shear run makes `every` a multiple of the sampling interval
//!   ([`frame_interval`]), so each frame sees this step's per-grain measurements.
//! * The Rerun time series are logged at every fresh row of the experiment's series
//!   ([`crate::experiment::LatestRow`]), with exactly its values (those of its CSV file).
//! * Finishing (flush, footer, `.pvd` collection) is explicit ([`finish`]) and also happens
//!   when the writer resource is dropped, so an interrupted or failed run keeps a valid file.

use bevy_ecs::prelude::*;
use serde::Serialize;
use std::path::Path;

use crate::schedule::{Cadence, OutputSystems};
use crate::simulation::{Plugin, SimulationBuilder};

pub mod colour;
pub mod contacts;
pub mod frame;
pub mod hook;
#[cfg(feature = "rerun")]
pub mod rrd;
pub mod snapshots;
pub mod vtk;

pub use contacts::{ContactRow, contact_rows, write_contacts};
pub use frame::{ContactState, Frame, FrameQuery, GrainState};
pub use hook::{RecordRequest, finish, start};

/// One time series of a recording: a column of the experiment's series
/// ([`crate::experiment::LatestRow`]), the entity path it is logged at and its label.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesLine {
    /// Column name in [`crate::experiment::LatestRow`].
    pub column: String,
    /// Entity path, below `series/`.
    pub path: String,
    /// Label in the viewer.
    pub label: String,
}

impl SeriesLine {
    /// Column `column` at `path` labelled `label`.
    pub fn new(column: &str, path: &str, label: &str) -> Self {
        Self { column: column.into(), path: path.into(), label: label.into() }
    }
}

/// Whether this build can write `.rrd` recordings (the `rerun` cargo feature).
pub const RRD_AVAILABLE: bool = cfg!(feature = "rerun");

/// Default number of frames of a recording when no interval is given.
pub const DEFAULT_FRAMES: u64 = 200;

/// What colours the grain outlines of a recording.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ColourBy {
    /// Accumulated rotation since shearing began (rad): diverging map, red counter-clockwise,
    /// blue clockwise, `tanh(θ/0.2 rad)` so that ±0.5 rad is nearly saturated.
    #[default]
    Rotation,
    /// Speed |v| (m/s), relative to the fastest free grain of the frame.
    Velocity,
    /// Number of contacts: one colour per count 0, 1, …, 6, ≥ 7.
    Coordination,
    /// Long-axis direction θ^p in [0°, 180°): cyclic hue.
    Orientation,
}

impl ColourBy {
    /// The accepted names.
    pub const NAMES: [(&'static str, Self); 4] = [
        ("rotation", Self::Rotation),
        ("velocity", Self::Velocity),
        ("coordination", Self::Coordination),
        ("orientation", Self::Orientation),
    ];
    /// The allowed values, as error messages say them.
    pub const ALLOWED: &'static str = "one of rotation, velocity, coordination, orientation";
}

impl ColourBy {
    /// The canonical name.
    pub fn name(self) -> &'static str {
        Self::NAMES.iter().find(|(_, v)| *v == self).map_or("rotation", |(n, _)| n)
    }
}

impl std::str::FromStr for ColourBy {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        parse_named(s, &Self::NAMES, Self::ALLOWED)
    }
}

/// Which contacts the force-chain layer draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum ForceFilter {
    /// Every contact with a repulsive normal force.
    #[default]
    All,
    /// The paper's threshold: contacts whose normal force exceeds the frame's mean normal
    /// force (mean over all contacts of the frame).
    #[value(name = "above_mean")]
    AboveMean,
}

impl ForceFilter {
    /// The accepted names.
    pub const NAMES: [(&'static str, Self); 2] = [("all", Self::All), ("above_mean", Self::AboveMean)];
    /// The allowed values, as error messages say them.
    pub const ALLOWED: &'static str = "all or above_mean";
}

impl ForceFilter {
    /// The canonical name.
    pub fn name(self) -> &'static str {
        Self::NAMES.iter().find(|(_, v)| *v == self).map_or("all", |(n, _)| n)
    }
}

impl std::str::FromStr for ForceFilter {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        parse_named(s, &Self::NAMES, Self::ALLOWED)
    }
}

/// The value named `s` in `names`, or the error `"{s}: must be {allowed}"`.
fn parse_named<T: Copy>(s: &str, names: &[(&str, T)], allowed: &str) -> Result<T, String> {
    names.iter().find(|(n, _)| *n == s).map(|(_, v)| *v).ok_or_else(|| format!("{s}: must be {allowed}"))
}

/// Cost and size of a recording, for the summary.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RecordStats {
    /// The file (`.rrd`) or directory (`--vtk`).
    pub path: String,
    /// Frames written.
    pub frames: u64,
    /// Samples of the time series written (rrd only).
    pub samples: u64,
    /// Wall time spent inside the recorder system (gathering, building and logging), s.
    pub log_seconds: f64,
    /// The part of `log_seconds` spent on the time series (rrd only), s.
    pub series_seconds: f64,
    /// Wall time of the final flush (encoding of what was still queued, footer), s.
    pub finish_seconds: f64,
    /// Size of the output, bytes.
    pub bytes: u64,
}

impl RecordStats {
    /// Mean time per frame inside the recorder system, s (the time series excluded).
    pub fn seconds_per_frame(&self) -> f64 {
        (self.log_seconds - self.series_seconds) / self.frames.max(1) as f64
    }

    /// Mean size per frame, bytes.
    pub fn bytes_per_frame(&self) -> f64 {
        self.bytes as f64 / self.frames.max(1) as f64
    }
}

/// The frame interval in steps: `requested` (0 = about [`DEFAULT_FRAMES`] frames over
/// `total` steps) rounded to the nearest multiple of the sampling interval `sample_every`
/// (at least one), so every frame falls on a sample.
pub fn frame_interval(requested: u64, total: u64, sample_every: u64) -> u64 {
    let every = sample_every.max(1);
    let want = if requested > 0 { requested as f64 } else { total as f64 / DEFAULT_FRAMES as f64 };
    every * ((want / every as f64).round() as u64).max(1)
}

/// Whether the step that completed `step` steps (the clock in `Output`) completes a multiple
/// of `every` steps.
pub fn frame_due(step: u64, every: u64) -> bool {
    every > 0 && step.is_multiple_of(every)
}

/// Adds the recorder systems to [`OutputSystems::Record`], each running only when its writer
/// resource exists. Adding the plugin costs nothing when no writer is inserted.
#[derive(Clone, Copy, Debug, Default)]
pub struct RecordPlugin;

impl Plugin for RecordPlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        let vtk = vtk::write_vtk.run_if(resource_exists::<vtk::VtkWriter>);
        #[cfg(feature = "rerun")]
        b.at(
            Cadence::Synchronised,
            (rrd::record_rrd.run_if(resource_exists::<rrd::RrdRecorder>), vtk).chain().in_set(OutputSystems::Record),
        );
        #[cfg(not(feature = "rerun"))]
        b.at(Cadence::Synchronised, vtk.in_set(OutputSystems::Record));
    }
}

/// A recording error, naming the file.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct RecordError(pub String);

impl RecordError {
    pub(crate) fn at(path: &Path, e: impl std::fmt::Display) -> Self {
        Self(format!("{}: {e}", path.display()))
    }
}
