//! The Rerun recorder: a `.rrd` file with the grains, force chains, fabric axes, the polar
//! rose of branch vectors and the time series of a run, laid out by a blueprint.
//!
//! ## Entity paths (one batched archetype per path and frame)
//! | path | archetype | what |
//! |---|---|---|
//! | `cell/grains` | `LineStrips2D` | free-grain outlines, closed, coloured by [`ColourBy`] |
//! | `cell/walls` | `LineStrips2D` | wall-grain outlines, grey |
//! | `cell/forces` | `LineStrips2D` | one 2-point strip per drawn contact, centre to centre |
//! | `cell/fabric` | `LineStrips2D` | each free grain's fabric major axis, green |
//! | `rose/branch` | `LineStrips2D` | polar density of branch-vector directions, closed |
//! | `rose/isotropic` | `LineStrips2D` (static) | the isotropic reference (unit circle) |
//! | `series/<column>` | `Scalars` (+ static `SeriesLines`) | columns of the experiment's series ([`RrdOptions::series`]) |
//!
//! Coordinates are metres with **y negated** (`[x, −y]`): Rerun's 2D views draw +y downwards
//! and ignore view coordinates (rerun-io/rerun#1387), so the cell appears upright.
//! Points reach Rerun as `[f32; 2]` arrays, never glam types (parry and rerun use different
//! glam versions).
//!
//! ## Time
//! Timelines `step` (sequence: steps completed, the `step` column of `series.csv`) and
//! `sim_time` (duration, s). The wall-clock `log_time` timeline is switched off so the data
//! of two runs of the same configuration are identical (ids of the store, chunks and rows
//! are random by Rerun's design, so the bytes differ). All logging happens in the one
//! recorder system, which sets the (per-thread) time cursor before it logs.
//!
//! ## Finishing
//! [`RrdRecorder::finish`] flushes and drops the stream, which writes the footer; dropping
//! the resource does the same, so a run stopped by Ctrl-C, by a time-step failure or by an
//! I/O error still leaves a complete file.

mod blueprint;
mod layers;

use bevy_ecs::prelude::*;
use rerun::{RecordingStream, RecordingStreamBuilder};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

pub use super::SeriesLine;
use super::frame::{Frame, FrameQuery};
use super::{ColourBy, ForceFilter, RecordError, RecordStats, frame_due};
use crate::experiment::LatestRow;
use crate::measure::{GrainMicro, PolarDistributions};

/// Options of a recording.
#[derive(Clone, Debug, PartialEq)]
pub struct RrdOptions {
    /// Frame interval, steps (frames in the steps completing a multiple of it).
    pub every: u64,
    /// What colours the free grains.
    pub colour: ColourBy,
    /// Which contacts the force-chain layer draws.
    pub forces: ForceFilter,
    /// Rotation of half-saturation of [`ColourBy::Rotation`], rad: colour `tanh(θ/scale)`.
    pub rotation_scale: f64,
    /// Force-chain radius at the reference force, in mean grain diameters. The reference
    /// force is the mean normal force of the first frame with contacts, kept for the whole
    /// recording, so the radius is proportional to the force and comparable across frames.
    pub force_radius: f64,
    /// Name shown by the viewer.
    pub recording_name: String,
    /// The time series logged at every fresh row of the experiment's series.
    pub series: Vec<SeriesLine>,
}

impl Default for RrdOptions {
    fn default() -> Self {
        Self {
            every: 1,
            colour: ColourBy::Rotation,
            forces: ForceFilter::All,
            rotation_scale: 0.2,
            force_radius: 0.02,
            recording_name: "polydem".into(),
            series: Vec::new(),
        }
    }
}

/// The recorder resource: while it exists, [`record_rrd`] logs into its stream.
#[derive(Resource)]
pub struct RrdRecorder {
    stream: Option<RecordingStream>,
    path: PathBuf,
    options: RrdOptions,
    stats: RecordStats,
    /// Reference normal force (N) and mean free-grain diameter (m), fixed at the first frame
    /// with contacts.
    scale: Option<(f64, f64)>,
    error: Option<String>,
}

impl RrdRecorder {
    /// Create `path` (its directory must exist), write the blueprint and the static styles.
    pub fn create(path: &Path, options: RrdOptions) -> Result<Self, RecordError> {
        // Rerun's default 200 ms batching tick would write each sample of each series as a
        // chunk of its own (~1 kB of overhead each, more than the frames in a long run); a 10 s
        // tick batches them (frames flush by size, at 2 MiB). RERUN_FLUSH_TICK_SECS etc. still
        // override it.
        let batching = rerun::log::ChunkBatcherConfig { flush_tick: Duration::from_secs(10), ..Default::default() };
        let batching = batching.apply_env().unwrap_or(batching);
        let stream = RecordingStreamBuilder::new("polydem")
            .batcher_config(batching)
            .recording_name(options.recording_name.clone())
            .enabled(true)
            .save(path)
            .map_err(|e| RecordError::at(path, e))?;
        blueprint::send(&stream, &options.series).map_err(|e| RecordError::at(path, e))?;
        stream.set_log_time_enabled(false);
        stream.set_log_tick_enabled(false);
        layers::log_static(&stream, &options.series).map_err(|e| RecordError::at(path, e))?;
        let stats = RecordStats { path: path.display().to_string(), ..RecordStats::default() };
        Ok(Self { stream: Some(stream), path: path.to_path_buf(), options, stats, scale: None, error: None })
    }

    /// The options.
    pub fn options(&self) -> &RrdOptions {
        &self.options
    }

    /// Statistics so far (bytes are known after [`Self::finish`]).
    pub fn stats(&self) -> &RecordStats {
        &self.stats
    }

    /// Flush everything, write the footer, close the file; the statistics with its size.
    pub fn finish(mut self) -> Result<RecordStats, RecordError> {
        let t0 = Instant::now();
        if let Some(stream) = self.stream.take() {
            stream.flush_blocking().map_err(|e| RecordError::at(&self.path, e))?;
            drop(stream); // the last handle: joins the writer thread, which writes the footer
        }
        self.stats.finish_seconds = t0.elapsed().as_secs_f64();
        self.stats.bytes = std::fs::metadata(&self.path).map(|m| m.len()).unwrap_or(0);
        match self.error.take() {
            Some(e) => Err(RecordError::at(&self.path, e)),
            None => Ok(self.stats.clone()),
        }
    }

    fn keep<E: std::fmt::Display>(&mut self, r: Result<(), E>) {
        if let (Err(e), None) = (r, &self.error) {
            self.error = Some(e.to_string());
        }
    }
}

/// The recorder system (in `OutputSystems::Record`, only while [`RrdRecorder`] exists): the
/// time series at every fresh row of the experiment's series ([`LatestRow`], taken in this
/// step), a frame every `every` steps.
pub fn record_rrd(
    fq: FrameQuery,
    latest: Option<Res<LatestRow>>,
    grain_micro: Option<Res<GrainMicro>>,
    polar: Option<Res<PolarDistributions>>,
    mut rec: ResMut<RrdRecorder>,
    mut frame: Local<Frame>,
) {
    let step = crate::experiment::cadence::completed(&fq.clock).0;
    let fresh = latest.filter(|l| l.step == step);
    let due = frame_due(fq.clock.step, rec.options.every);
    if fresh.is_none() && !due {
        return;
    }
    let t0 = Instant::now();
    let Some(stream) = rec.stream.clone() else { return };
    stream.set_time_sequence("step", step as i64);
    stream.set_duration_secs("sim_time", crate::experiment::cadence::completed(&fq.clock).1);
    if let Some(r) = fresh {
        let lines = rec.options.series.clone();
        for line in lines.iter() {
            if let Some(v) = r.get(&line.column) {
                let res = stream.log(line.path.as_str(), &rerun::Scalars::single(v));
                rec.keep(res);
            }
        }
        rec.stats.samples += 1;
        rec.stats.series_seconds += t0.elapsed().as_secs_f64();
    }
    if due {
        fq.gather(&mut frame);
        if rec.scale.is_none() && !frame.contacts.is_empty() {
            let free: Vec<f64> = frame.grains.iter().filter(|g| !g.wall).map(|g| g.diameter).collect();
            let d = free.iter().sum::<f64>() / free.len().max(1) as f64;
            rec.scale = Some((frame.mean_normal_force().max(f64::MIN_POSITIVE), d));
        }
        let opts = rec.options.clone();
        let res = layers::log_frame(&stream, &frame, &opts, rec.scale, grain_micro.as_deref(), polar.as_deref());
        rec.keep(res);
        rec.stats.frames += 1;
    }
    rec.stats.log_seconds += t0.elapsed().as_secs_f64();
}
