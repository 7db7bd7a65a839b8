//! The shear run's checkpoint (`OUT/checkpoint.cbor`): everything a run needs to continue
//! **bit for bit** as if it had never stopped.
//!
//! * the simulation state ([`SimState`]: grains with every Gear term, walls and their
//!   control, contacts with their tangential springs, clock, parameters, diagnostics), in
//!   storage order;
//! * the measurement accumulators: the rotation profile and its open increment, the
//!   polar-distribution averages, the rotation reference, the latest samples;
//! * the run's own record: stage (settling or shearing, and the steps done), the start
//!   state, h₀, the planned steps and sampling interval, every row of the series and of the
//!   layer profiles so far (so the CSV files are rewritten whole on resume and rows neither
//!   repeat nor skip), the first polar sample, wall and compute time so far;
//! * the resolved configuration it ran with.
//!
//! What the fast engine keeps besides (neighbour list, skipped pairs, kept crossings) is
//! rebuilt: its results do not depend on those caches (tested in `tests/engine.rs`).
//! Written through [`crate::checkpoint`] (atomic, versioned, checksummed).

use serde::{Deserialize, Serialize};
use std::path::Path;

use super::config::ShearConfig;
use super::layers::LayerSeries;
use super::measure::{MacroSample, ShearGeometry};
use super::outcome::{RunEnding, StartState};
use super::series::Row;
use super::setup::{ShearCell, rebuild_shear_cell};
use crate::checkpoint::{CheckpointError, Format, load, save};
use crate::measure::{
    LayerRotation, MeasureEvery, MicroTensors, PolarDistributions, RotationDistribution, RotationReference,
    ShearStrain, TessellationNeighbours,
};
use crate::state::SimState;

/// File name of the checkpoint in the output directory.
pub const FILE_NAME: &str = "checkpoint.cbor";

/// The shear checkpoint's format: kind `shear`, version 1 since checkpoints began (fields
/// added since carry defaults, so every file written since reads). A change that older
/// files cannot decode into adds a migration here ([`crate::checkpoint`]).
pub const FORMAT: Format = Format { kind: "shear", oldest: 1, migrations: &[] };

/// Where the run is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Settling before shear, after this many steps (a multiple of 100 unless a stop
    /// request came between two checks).
    Settling {
        /// Settling steps done.
        steps: u64,
    },
    /// Shearing, after this many steps of the shear phase.
    Shearing {
        /// Shear steps done.
        steps: u64,
    },
}

/// The measurement resources of the shear cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measures {
    /// Cell geometry, h₀ and the strain origin (entities excluded).
    pub geometry: ShearGeometry,
    /// Rotation profile with its open increment.
    pub layer_rotation: LayerRotation,
    /// Polar distributions and their averages.
    pub polar: PolarDistributions,
    /// Reference angles of the accumulated rotation.
    pub rotation_reference: RotationReference,
    /// Rotation PDF of the latest sample.
    pub rotation_distribution: RotationDistribution,
    /// Strain of the latest sample.
    pub strain: f64,
    /// Latest micro-mechanical sample.
    pub micro: MicroTensors,
    /// Latest macroscopic sample.
    pub sample: MacroSample,
    /// Latest per-layer profiles.
    pub layer_series: LayerSeries,
    /// Sampling interval in force, steps.
    pub every: u64,
    /// The packing's tessellation neighbours, if it recorded them (absent in checkpoints
    /// written before they were kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tessellation_neighbours: Option<Vec<[u64; 2]>>,
}

impl Measures {
    /// Read them from `cell`.
    pub fn capture(cell: &ShearCell) -> Self {
        let w = &cell.sim.world;
        Self {
            geometry: w.resource::<ShearGeometry>().clone(),
            layer_rotation: w.resource::<LayerRotation>().clone(),
            polar: w.resource::<PolarDistributions>().clone(),
            rotation_reference: w.resource::<RotationReference>().clone(),
            rotation_distribution: w.resource::<RotationDistribution>().clone(),
            strain: w.resource::<ShearStrain>().0,
            micro: w.resource::<MicroTensors>().clone(),
            sample: *w.resource::<MacroSample>(),
            layer_series: w.resource::<LayerSeries>().clone(),
            every: w.get_resource::<MeasureEvery>().map_or(0, |m| m.0),
            tessellation_neighbours: w.get_resource::<TessellationNeighbours>().map(TessellationNeighbours::pairs),
        }
    }

    /// Put them into `cell` (its geometry keeps the rebuilt wall entities).
    pub fn restore(&self, cell: &mut ShearCell) {
        let w = &mut cell.sim.world;
        let mut geometry = self.geometry.clone();
        geometry.top = cell.top;
        geometry.bottom = cell.bottom;
        cell.geometry = geometry.clone();
        w.insert_resource(geometry);
        w.insert_resource(self.layer_rotation.clone());
        w.insert_resource(self.polar.clone());
        w.insert_resource(self.rotation_reference.clone());
        w.insert_resource(self.rotation_distribution.clone());
        w.insert_resource(ShearStrain(self.strain));
        w.insert_resource(self.micro.clone());
        w.insert_resource(self.sample);
        w.insert_resource(self.layer_series.clone());
        w.insert_resource(MeasureEvery(self.every));
        if let Some(pairs) = &self.tessellation_neighbours {
            w.insert_resource(TessellationNeighbours::new(pairs.iter().copied()));
        }
    }
}

/// The run's own record (module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Where the run is.
    pub stage: Phase,
    /// How it ended, once it has (a finished run can be extended to a larger strain).
    pub ending: Option<RunEnding>,
    /// Settling steps, the start measurement included (known once shearing).
    pub settle_steps: u64,
    /// The state when shearing began.
    pub start: Option<StartState>,
    /// h₀, m.
    pub h0: f64,
    /// Steps of the shear phase to the end strain.
    pub total: u64,
    /// Sampling interval of the shear phase, steps.
    pub every: u64,
    /// Series rows so far.
    pub samples: Vec<Vec<f64>>,
    /// Per-layer profiles so far: `(step, strain, profiles)`.
    pub layers: Vec<(u64, f64, LayerSeries)>,
    /// The first polar sample of the shear phase.
    pub initial_polar: Option<PolarDistributions>,
    /// Whether the steady-state averages have begun.
    pub steady_started: bool,
    /// Wall time so far, s (all sessions).
    pub wall_time: f64,
    /// Compute time of the shear phase so far, s (all sessions).
    pub shear_time: f64,
    /// The grains of `tracks.csv`, so a resumed run follows the same ones (empty without
    /// tracks; a checkpoint written before this field chooses them again, by id).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tracked: Vec<u32>,
    /// The strain at which the shear steps of this record begin to count: 0 for a run
    /// sheared from its packing, the saved state's strain for a branch. `None` in a
    /// checkpoint written before this field (a resume infers it, [`RunRecord::origin`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin_strain: Option<f64>,
}

impl RunRecord {
    /// A run about to settle.
    pub fn new() -> Self {
        Self {
            stage: Phase::Settling { steps: 0 },
            ending: None,
            settle_steps: 0,
            start: None,
            h0: 0.0,
            total: 0,
            every: 0,
            samples: Vec::new(),
            layers: Vec::new(),
            initial_polar: None,
            steady_started: false,
            wall_time: 0.0,
            shear_time: 0.0,
            tracked: Vec::new(),
            origin_strain: Some(0.0),
        }
    }

    /// The strain at which the shear steps count from: the recorded one, or for a
    /// checkpoint written before it was recorded, inferred from the step total to `strain`
    /// (with `h0` in m, `velocity` in m/s, `dt` in s): 0 when it is the total of a run from
    /// γ = 0, else the branch's start to within one step's strain.
    pub fn origin(&self, strain: f64, h0: f64, velocity: f64, dt: f64) -> f64 {
        self.origin_strain.unwrap_or_else(|| {
            if self.total == super::run::shear_steps(strain, h0, velocity, dt) {
                0.0
            } else {
                strain - self.total as f64 * velocity * dt / h0
            }
        })
    }

    /// The series rows as fixed-size rows.
    pub fn rows(&self) -> Vec<Row> {
        self.samples
            .iter()
            .map(|r| {
                let mut row = [f64::NAN; super::series::N_COLUMNS];
                for (a, b) in row.iter_mut().zip(r) {
                    *a = *b;
                }
                row
            })
            .collect()
    }
}

impl Default for RunRecord {
    fn default() -> Self {
        Self::new()
    }
}

/// A checkpoint of the shear run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShearCheckpoint {
    /// The resolved configuration.
    pub config: ShearConfig,
    /// The simulation state.
    pub sim: SimState,
    /// Index of the top wall in `sim.walls`.
    pub top: usize,
    /// Index of the bottom wall in `sim.walls`.
    pub bottom: usize,
    /// Measurement accumulators.
    pub measures: Measures,
    /// The run's record.
    pub run: RunRecord,
}

impl ShearCheckpoint {
    /// Capture `cell` (between `run` calls) with the run's `record`.
    pub fn capture(config: &ShearConfig, cell: &mut ShearCell, record: &RunRecord) -> Self {
        let walls = crate::state::wall_entities(&mut cell.sim.world);
        let index = |e| walls.iter().position(|w| *w == e).unwrap_or(usize::MAX);
        let (top, bottom) = (index(cell.top), index(cell.bottom));
        Self {
            config: config.clone(),
            sim: SimState::capture(&mut cell.sim),
            top,
            bottom,
            measures: Measures::capture(cell),
            run: record.clone(),
        }
    }

    /// The shear cell continuing from this checkpoint, with `config` (the checkpoint's own,
    /// or a branch's).
    pub fn rebuild(&self, config: &ShearConfig) -> Result<ShearCell, String> {
        let mut cell = rebuild_shear_cell(config, &self.sim, self.top, self.bottom, self.measures.geometry.clone())?;
        self.measures.restore(&mut cell);
        Ok(cell)
    }

    /// Write to `path` atomically.
    pub fn save(&self, path: &Path) -> Result<(), CheckpointError> {
        save(path, &FORMAT, self)
    }

    /// Read from `path` (a directory means its [`FILE_NAME`]).
    pub fn load(path: &Path) -> Result<Self, CheckpointError> {
        let file = if path.is_dir() { path.join(FILE_NAME) } else { path.to_path_buf() };
        load(&file, &FORMAT)
    }
}
