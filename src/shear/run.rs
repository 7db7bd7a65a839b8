//! The shear run: settle, shear to the end strain, sample, report progress, checkpoint, stop
//! cleanly.
//!
//! 1. **Settle** ([`super::settle`]): friction `settle_friction` (default: the working μ),
//!    no shear; the top wall relaxes under F_n, damped, and (with `settle_lateral`, the
//!    default) slides freely in x while the period follows σ_xx = p, until the wall is at
//!    rest and σ_xx, σ_yy = p, σ_xy = 0 within `settle_stress_tolerance`. Then friction
//!    μ and damping ν_b are restored, and one step at rest measures the **start state**
//!    (σ_xx/σ_yy, C_m, z without rattlers, e, h) written under `start` in `summary.json`.
//! 2. **Shear**: friction μ; top wall at −v/2, bottom at +v/2 (mirrored with `sense = +1`);
//!    h₀ and the strain origin are taken here. The run ends at the end strain, at SIGINT,
//!    SIGTERM or SIGHUP ([`crate::signals`]), or when the blow-up guard trips
//!    ([`super::guard`]): in every case the files hold everything computed so far.
//!
//! **Checkpoints** ([`super::checkpoint`]) are written every `checkpoint_every` minutes of
//! wall time (checked at every sample, and every 100 settling steps) and at the end of the
//! run, whatever its ending — except after a blow-up, which keeps the last good one. A run
//! continued from one ([`super::resume`]) gives the same files, bit for bit, as one that
//! never stopped (wall times aside).
//!
//! Files in the output directory: `config.toml` (the resolved configuration, written
//! first; with `packing`, its sample keys are the packing's: [`ShearConfig::describing`]),
//! `series.csv` (one whole row per write), `layers.csv` (per-layer profiles,
//! [`super::layers`]), `summary.json`, `checkpoint.cbor`, `packing_end.json` (the end state
//! as a packing file with wall tags, which `--packing` reads), the distributions
//! ([`super::distributions`]), and the contact networks `contacts_start.csv` (when shearing
//! begins) and `contacts_end.csv` (with `packing_end.json`; [`crate::record::contacts`]).
//!
//! Recordings (`rrd`, `vtk`; see [`crate::record`]) cover the shear phase of one session:
//! their writers are inserted when shearing begins and closed after the loop, whichever
//! way it ended; a resumed run does not continue them.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::experiment::{Advance, Column, ColumnKind, CsvWriter, Ending, LatestRow, Stage};
use crate::measure::energy::{ENERGY_COLUMNS, EnergyLedger};

use super::checkpoint::{FILE_NAME, Phase, RunRecord, ShearCheckpoint};
use super::config::ShearConfig;
use super::control::ChunkStage;
use super::distributions::{write_polar, write_profile, write_rotation_pdf};
use super::layers::{LayerSeries, LayersWriter};
use super::measure::{MacroSample, ShearGeometry, layer_heights};
use super::outcome::io;
pub use super::outcome::{RunEnding, RunError, RunOutcome, StartState};
use super::series::{columns, steady_state};
use super::settle::{self, Settling};
use super::setup::{ShearCell, build_shear_cell};
use crate::measure::{
    LayerRotation, MeasureEvery, MicroTensors, PolarDistributions, RotationDistribution, RotationReference,
    memory_share, memory_share_by_height,
};
use crate::prelude::*;
use crate::sample::Packing;

/// Make SIGINT, SIGTERM and SIGHUP request a clean stop (see [`crate::signals`]).
pub fn install_interrupt_handler() {
    if let Err(e) = crate::signals::install() {
        eprintln!("warning: {e}");
    }
}

/// Whether a stop was requested by a signal.
pub fn interrupted() -> bool {
    crate::signals::stop_requested().is_some()
}

fn current_layers(cell: &mut ShearCell) -> (f64, f64) {
    let g = cell.sim.world.resource::<ShearGeometry>().clone();
    let mut q = cell.sim.world.query::<(&WallMember, &Position)>();
    let m: Vec<_> = q.iter(&cell.sim.world).map(|(w, x)| (w.0, x.0)).collect();
    layer_heights(&g, &m)
}

/// Measure the start state: one step with every measurement due (the walls at rest).
fn measure_start(cell: &mut ShearCell) -> StartState {
    cell.sim.world.insert_resource(MeasureEvery(1));
    cell.sim.step();
    let w = &cell.sim.world;
    let m = *w.resource::<MacroSample>();
    let micro = w.resource::<MicroTensors>();
    let s = m.stress;
    StartState {
        stress_ratio: s[0] / s[3],
        coordination: micro.fabric.coordination,
        coordination_no_rattlers: m.coordination_no_rattlers,
        stress_yy: s[3],
        stress_xy: 0.5 * (s[1] + s[2]),
        void_ratio: m.void_ratio,
        height: m.height,
        normal_force: m.normal_force,
        stress_height: m.stress_height,
        kinetic_energy: m.kinetic_energy,
        tessellation_memory: memory_share(w).and_then(|s| s.share()),
    }
}

/// The tessellation memory by fifth of the height between the wall layers' centroid lines.
fn memory_by_fifth(cell: &mut ShearCell) -> Option<Vec<Option<f64>>> {
    let (bottom, top) = current_layers(cell);
    let fifths = memory_share_by_height(&cell.sim.world, 5, bottom, top)?;
    Some(fifths.iter().map(|m| m.share()).collect())
}

pub(super) fn set_friction(cell: &mut ShearCell, mu: f64) {
    for m in &mut cell.sim.world.resource_mut::<Materials>().0 {
        m.friction = mu;
    }
}

/// Set the walls to shear at the configured velocity (top `sense · v/2`, bottom the opposite).
pub(super) fn drive_walls(cell: &mut ShearCell, velocity: f64) {
    let sense = cell.sim.world.resource::<ShearGeometry>().sense;
    cell.sim.world.get_mut::<Wall>(cell.top).unwrap().x = AxisControl::Velocity(0.5 * sense * velocity);
    cell.sim.world.get_mut::<Wall>(cell.bottom).unwrap().x = AxisControl::Velocity(-0.5 * sense * velocity);
}

/// Steps of the shear phase from γ = 0 to `strain` with `h0` (m) and `dt` (s).
pub(super) fn shear_steps(strain: f64, h0: f64, velocity: f64, dt: f64) -> u64 {
    (strain * h0 / (velocity * dt)).ceil() as u64
}

/// A shear run in progress: the cell, the configuration and the run's record. Made by
/// [`ShearRun::new`] (from a packing), [`ShearRun::resume`] or [`ShearRun::branch`]
/// ([`super::resume`]); [`ShearRun::execute`] runs it to its end.
pub struct ShearRun {
    /// The resolved configuration.
    pub config: ShearConfig,
    /// The cell.
    pub cell: ShearCell,
    /// Stage, rows and statistics so far.
    pub record: RunRecord,
    /// Output directory.
    pub out: PathBuf,
    /// Report progress on stderr.
    pub progress: bool,
    /// Start the recorders of `config` when shearing begins in this session.
    pub(super) record_frames: bool,
    /// Mean grain diameter (m) and areal density (kg/m²) of the packing.
    pub(super) sample: (f64, f64),
    pub(super) series: Option<CsvWriter>,
    pub(super) layers: Option<LayersWriter>,
    energy: Option<CsvWriter>,
    pub(super) tracks: Option<super::tracks::Tracks>,
    /// Where the next `execute` pauses ([`super::control`]).
    pub(super) pause: Option<super::control::Pause>,
    /// Runs the chunks of steps instead of `Simulation::run` ([`super::control`]).
    pub(super) chunk_runner: Option<super::control::ChunkRunner>,
    /// The lock of `out`, held for the run's life.
    _lock: crate::run_lock::RunLock,
    session: Instant,
    last_checkpoint: Instant,
    failure: Option<String>,
}

impl ShearRun {
    /// A new run of `config` on `packing` in `out`: writes `config.toml`, builds the cell.
    pub fn new(config: &ShearConfig, packing: &Packing, out: &Path, progress: bool) -> Result<Self, RunError> {
        config.validate().map_err(RunError::Config)?;
        let lock = super::outcome::lock(out)?;
        io(out, std::fs::create_dir_all(out))?;
        let config_path = out.join("config.toml");
        io(&config_path, std::fs::write(&config_path, config.to_toml_for(packing)))?;
        let cell = build_shear_cell(config, packing).map_err(RunError::Setup)?;
        Ok(Self::assemble(
            config.clone(),
            cell,
            RunRecord::new(),
            (out, lock),
            progress,
            (packing.mean_diameter, packing.density),
        ))
    }

    pub(super) fn assemble(
        config: ShearConfig,
        cell: ShearCell,
        record: RunRecord,
        (out, lock): (&Path, crate::run_lock::RunLock),
        progress: bool,
        sample: (f64, f64),
    ) -> Self {
        Self {
            config,
            cell,
            record,
            out: out.to_path_buf(),
            _lock: lock,
            progress,
            record_frames: true,
            sample,
            series: None,
            layers: None,
            energy: None,
            tracks: None,
            pause: None,
            chunk_runner: None,
            session: Instant::now(),
            last_checkpoint: Instant::now(),
            failure: None,
        }
    }

    /// The checkpoint of the run now.
    pub fn checkpoint(&mut self) -> ShearCheckpoint {
        let mut record = self.record.clone();
        record.wall_time += self.session.elapsed().as_secs_f64();
        ShearCheckpoint::capture(&self.config, &mut self.cell, &record)
    }

    /// Write the checkpoint of the run now into its directory (`checkpoint.cbor`).
    pub fn save_checkpoint(&mut self) -> Result<(), RunError> {
        let path = self.out.join(FILE_NAME);
        self.checkpoint().save(&path).map_err(|e| RunError::Checkpoint(e.to_string()))?;
        self.last_checkpoint = Instant::now();
        Ok(())
    }

    fn checkpoint_due(&self) -> bool {
        let minutes = self.config.checkpoint_every;
        minutes > 0.0 && self.last_checkpoint.elapsed().as_secs_f64() >= 60.0 * minutes
    }

    /// A stage's checks of this run: the blow-up guard ([`super::guard`]) before the step's
    /// own diagnostics, and progress on stderr.
    fn stage(
        &self,
        name: &str,
        (check_every, max_steps, done): (u64, u64, u64),
        grains: usize,
        part: ChunkStage,
    ) -> Stage<'static> {
        let (config, d) = (self.config.clone(), self.cell.geometry.mean_diameter);
        let stage = Stage::new(name)
            .check_every(check_every)
            .max_steps(max_steps)
            .from_step(done)
            .progress(self.progress, grains)
            .fail_when(move |sim| super::guard::check(sim, d, &config).map(|b| b.to_string()));
        match self.chunk_runner.clone() {
            Some(runner) => {
                stage.chunks_with(move |sim, k| (runner.lock().unwrap_or_else(|e| e.into_inner()))(sim, k, part))
            }
            None => stage,
        }
    }

    /// A stop request ended `stage` at `at`: the record takes its steps. Stopped between two
    /// checks, the failure checks run first, so a failed state is never checkpointed.
    fn stopped(&mut self, stage: &mut Stage, at: Phase) -> RunEnding {
        self.record.stage = at;
        if !stage.at_check()
            && let Some(what) = stage.failure(&mut self.cell.sim)
        {
            self.report_failure(what);
            return RunEnding::Failed;
        }
        RunEnding::Interrupted
    }

    /// The stage reached the pause ([`super::control`]): checked, then ended as a stop would.
    fn paused(&mut self, stage: &mut Stage) -> RunEnding {
        if let Some(what) = stage.failure(&mut self.cell.sim) {
            self.report_failure(what);
            return RunEnding::Failed;
        }
        RunEnding::Interrupted
    }

    /// A failure found: reported on stderr and kept for the summary.
    fn report_failure(&mut self, what: String) {
        eprintln!("{what}");
        self.failure = Some(what);
    }

    /// Whether a check ended the stage in a failure (then reported and kept for the summary).
    fn failed(&mut self, stage: &mut Stage, status: &str) -> bool {
        match stage.checked(&mut self.cell.sim, status) {
            Some(end) => {
                if let Ending::Failed(what) = end.ending {
                    self.report_failure(what);
                }
                true
            }
            None => false,
        }
    }

    /// Run to the end (end strain, stop request, blow-up). `stop(record)` is asked between
    /// chunks of steps, as a signal would be (tests stop at a chosen step with it).
    pub fn execute(&mut self, stop: &dyn Fn(&RunRecord) -> bool) -> Result<RunOutcome, RunError> {
        let grains = self.cell.sim.world.resource::<GrainTable>().len().max(self.grain_count());
        let mut ending = None;
        if let Phase::Settling { steps } = self.record.stage {
            ending = self.settle(steps, stop, grains)?;
        }
        if ending.is_none() {
            ending = Some(self.shear(stop, grains)?);
        }
        self.finish(ending.unwrap_or(RunEnding::Interrupted), grains)
    }

    fn grain_count(&mut self) -> usize {
        self.cell.sim.world.query::<&ParticleId>().iter(&self.cell.sim.world).count()
    }

    /// The settling stage from `steps` done; `Some(ending)` if the run ends in it.
    fn settle(
        &mut self,
        steps: u64,
        stop: &dyn Fn(&RunRecord) -> bool,
        grains: usize,
    ) -> Result<Option<RunEnding>, RunError> {
        let config = self.config.clone();
        if steps == 0 {
            settle::begin(&mut self.cell, &config);
        }
        settle::damp(&mut self.cell, &config);
        // Checks every 100 steps, up to the first multiple of 100 at or beyond settle_steps.
        let plan = (100, config.settle_steps.div_ceil(100) * 100, steps);
        let mut stage = self.stage("settling", plan, grains, ChunkStage::Settling);
        let mut steps = steps;
        loop {
            if steps < config.settle_steps && stop(&self.record) {
                return Ok(Some(RunEnding::Interrupted));
            }
            match stage.advance(&mut self.cell.sim) {
                Advance::Check(done) => steps = done,
                Advance::Ended(end) => match end.ending {
                    Ending::Interrupted(_) => {
                        return Ok(Some(self.stopped(&mut stage, Phase::Settling { steps: end.steps })));
                    }
                    _ => break,
                },
            }
            let status = settle::check(&mut self.cell, &config, steps);
            self.record.stage = Phase::Settling { steps };
            let text = match &status {
                Settling::Going(s) => s.as_str(),
                Settling::Settled => "settled",
            };
            if self.failed(&mut stage, text) {
                return Ok(Some(RunEnding::Failed));
            }
            if self.checkpoint_due() {
                self.save_checkpoint()?;
            }
            if status == Settling::Settled {
                stage.reached();
                break;
            }
        }
        settle::finish(&mut self.cell);
        set_friction(&mut self.cell, config.friction);
        self.cell.sim.world.resource_mut::<SimParams>().background_damping = config.background_damping;
        self.record.start = Some(measure_start(&mut self.cell));
        self.record.settle_steps = steps + 1;
        {
            // Nothing measured while settling belongs to the shear phase's profile.
            let mut lr = self.cell.sim.world.resource_mut::<LayerRotation>();
            lr.snapshot = None;
            lr.profile.clear();
        }
        self.begin_shear()?;
        Ok(None)
    }

    /// Take h₀ and the strain origin, set the walls moving, plan the steps and samples.
    fn begin_shear(&mut self) -> Result<(), RunError> {
        let (y_bottom, y_top) = current_layers(&mut self.cell);
        let h0 = y_top - y_bottom;
        RotationReference::capture(&mut self.cell.sim.world);
        let shear_origin = {
            let w = &self.cell.sim.world;
            let sense = w.resource::<ShearGeometry>().sense;
            sense
                * (w.get::<Wall>(self.cell.top).unwrap().displacement.x
                    - w.get::<Wall>(self.cell.bottom).unwrap().displacement.x)
        };
        {
            let mut g = self.cell.sim.world.resource_mut::<ShearGeometry>();
            g.h0 = h0;
            g.shear_origin = shear_origin;
        }
        self.cell.geometry = self.cell.sim.world.resource::<ShearGeometry>().clone();
        drive_walls(&mut self.cell, self.config.velocity);
        let dt = self.cell.sim.clock().dt;
        let total = shear_steps(self.config.strain, h0, self.config.velocity, dt);
        let every = if self.config.every > 0 { self.config.every } else { (total / 500).max(1) };
        self.cell.sim.world.insert_resource(MeasureEvery(every));
        self.record.h0 = h0;
        self.record.total = total;
        self.record.every = every;
        self.record.stage = Phase::Shearing { steps: 0 };
        self.write_contacts("contacts_start.csv")
    }

    /// The contact network of the last step as `OUT/name`.
    fn write_contacts(&mut self, name: &str) -> Result<(), RunError> {
        let path = self.out.join(name);
        io(&path, crate::record::write_contacts(&self.cell.sim.world, &path)).map(|_| ())
    }

    fn open_files(&mut self) -> Result<(), RunError> {
        let series_path = self.out.join("series.csv");
        let mut series = io(&series_path, CsvWriter::create(&series_path, &columns()))?;
        for r in self.record.rows() {
            io(&series_path, series.push(&r))?;
        }
        let layers_path = self.out.join("layers.csv");
        let mut layers = io(&layers_path, LayersWriter::create(&layers_path))?;
        for (step, strain, ls) in &self.record.layers {
            io(&layers_path, layers.push(*step, *strain, ls))?;
        }
        (self.series, self.layers) = (Some(series), Some(layers));
        if self.config.energy {
            let path = self.out.join("energy.csv");
            let mut columns = columns()[..3].to_vec();
            columns.extend(ENERGY_COLUMNS.iter().map(|(c, unit)| Column::new(c, unit, ColumnKind::Value)));
            self.energy = Some(io(&path, CsvWriter::create(&path, &columns))?);
        }
        if self.config.track > 0 {
            let path = self.out.join("tracks.csv");
            let keep = self.record.layers.last().map_or(0, |(step, ..)| *step);
            let (count, band) = (self.config.track, self.config.track_band);
            let tracks = super::tracks::Tracks::open(
                &path,
                &mut self.cell.sim.world,
                count,
                band,
                &mut self.record.tracked,
                keep,
            );
            self.tracks = Some(io(&path, tracks)?);
        }
        Ok(())
    }

    /// The shear stage to its end.
    fn shear(&mut self, stop: &dyn Fn(&RunRecord) -> bool, grains: usize) -> Result<RunEnding, RunError> {
        let Phase::Shearing { steps } = self.record.stage else { unreachable!("shear() runs after the settle") };
        let (total, every) = (self.record.total, self.record.every);
        if self.record_frames {
            // One recording per run: an `execute` that continues a paused run does not restart it.
            self.record_frames = false;
            let request = super::recording::request(&self.config, &mut self.cell.sim.world, total, every);
            crate::record::start(&request, &mut self.cell.sim.world).map_err(RunError::Record)?;
            if self.progress && (request.rrd.is_some() || request.vtk.is_some()) {
                eprintln!("recording a frame every {} steps (samples every {every})", request.every);
            }
        }
        self.open_files()?;
        if self.config.energy {
            // The balance covers the shear phase of this session (the settle's period servo
            // rescales positions; a resumed run starts a new ledger).
            crate::measure::energy::restart(&mut self.cell.sim.world);
        }
        // Checks on the measurement grid (steps of the clock that complete a multiple of
        // `every`): each sample is recorded in the step it was measured in.
        let clock_at_start = self.cell.sim.clock().step - steps;
        let pause = self.pause_step(steps, total);
        let part = ChunkStage::Shearing { clock_at_start };
        let mut stage = self.stage("shear", (every, pause, steps), grains, part).align(clock_at_start);
        let shear_start = Instant::now();
        let time_before = self.record.shear_time;
        loop {
            if stage.steps() < total && stop(&self.record) {
                return Ok(RunEnding::Interrupted);
            }
            let advanced = stage.advance(&mut self.cell.sim);
            let steps = stage.steps();
            self.record.stage = Phase::Shearing { steps };
            self.record.shear_time = time_before + shear_start.elapsed().as_secs_f64();
            match advanced {
                Advance::Ended(end) => {
                    return Ok(match end.ending {
                        Ending::Interrupted(_) => self.stopped(&mut stage, Phase::Shearing { steps }),
                        _ if steps < total => self.paused(&mut stage),
                        _ => RunEnding::Completed,
                    });
                }
                Advance::Check(_) => {}
            }
            // Every check follows a measurement; a check that finds no new row (none can, on
            // the aligned grid) records nothing rather than a row twice.
            let Some(s) = self.sample()? else { continue };
            if self.failed(&mut stage, &format!("γ {:.4}  F_s/F_n {:.3}", s.strain, s.friction)) {
                return Ok(RunEnding::Failed);
            }
            if self.checkpoint_due() {
                self.save_checkpoint()?;
            }
        }
    }

    /// Record the sample just measured: a series row, the layer profiles, the polar
    /// distributions' averages.
    /// `None` when no measurement was taken since the last sample.
    fn sample(&mut self) -> Result<Option<MacroSample>, RunError> {
        let w = &self.cell.sim.world;
        let s = *w.resource::<MacroSample>();
        let last = self.record.samples.last().map(|r| r[0] as u64);
        let Some(latest) = w.get_resource::<LatestRow>().filter(|l| last.is_none_or(|step| l.step > step)) else {
            return Ok(None);
        };
        let r = latest.values.clone();
        debug_assert_eq!(w.resource::<LatestRow>().step, s.step, "the series row is this sample's");
        let ls = w.resource::<LayerSeries>().clone();
        let series_path = self.out.join("series.csv");
        if let Some(series) = self.series.as_mut() {
            io(&series_path, series.push(&r))?;
        }
        let layers_path = self.out.join("layers.csv");
        if let Some(layers) = self.layers.as_mut() {
            io(&layers_path, layers.push(s.step, s.strain, &ls))?;
        }
        self.record.samples.push(r);
        if let (Some(csv), Some(ledger)) = (self.energy.as_mut(), w.get_resource::<EnergyLedger>()) {
            let mut row = vec![s.step as f64, s.time, s.strain];
            row.extend(ledger.row());
            let path = self.out.join("energy.csv");
            io(&path, csv.push(&row))?;
        }
        self.record.layers.push((s.step, s.strain, ls));
        if let Some(t) = self.tracks.as_mut() {
            let path = self.out.join("tracks.csv");
            io(&path, t.push(&mut self.cell.sim.world, s.step, s.strain))?;
        }
        self.snapshot(&s)?;
        if self.record.initial_polar.is_none() {
            self.record.initial_polar = Some(self.cell.sim.world.resource::<PolarDistributions>().clone());
        }
        if !self.record.steady_started && s.strain >= self.config.steady_from {
            // The steady-state averages start with this sample.
            self.record.steady_started = true;
            let mut p = self.cell.sim.world.resource_mut::<PolarDistributions>();
            let (b, o) = (p.branch.clone(), p.orientation.clone());
            p.clear_averages();
            p.branch_average.add(&b);
            p.orientation_average.add(&o);
        }
        Ok(Some(s))
    }

    /// The Parquet snapshots of this sample, when `snapshots_every` makes it due.
    fn snapshot(&mut self, s: &MacroSample) -> Result<(), RunError> {
        let n = self.config.snapshots_every;
        if n == 0
            || !crate::record::frame_due(s.step, crate::record::frame_interval(n, self.record.total, self.record.every))
        {
            return Ok(());
        }
        let width = self.cell.sim.world.resource::<ShearGeometry>().width;
        let at = crate::record::snapshots::SnapshotAt {
            step: s.step,
            time: s.time,
            strain: s.strain,
            stress_area: width * s.stress_height,
        };
        let dir = crate::record::snapshots::directory(&self.out);
        let walls = [self.cell.bottom, self.cell.top];
        io(&dir, crate::record::snapshots::write_snapshot(&mut self.cell.sim.world, walls, &at, &dir)).map(|_| ())
    }

    /// Close the recordings, write the distributions, the summary, the end packing and the
    /// checkpoint (not after a blow-up).
    fn finish(&mut self, ending: RunEnding, grains: usize) -> Result<RunOutcome, RunError> {
        let end_memory = memory_by_fifth(&mut self.cell);
        let (recording, record_error) = match crate::record::finish(&mut self.cell.sim.world) {
            Ok(stats) => (stats, None),
            Err(e) => (Vec::new(), Some(e)),
        };
        let out = self.out.clone();
        self.record.ending = Some(ending);
        let state_hash = format!("{:016x}", self.cell.sim.state_hash());
        let w = &self.cell.sim.world;
        let last_polar = w.resource::<PolarDistributions>().clone();
        io(&out, write_polar(&out, self.record.initial_polar.as_ref().unwrap_or(&last_polar), &last_polar))?;
        io(&out, write_rotation_pdf(&out, w.resource::<RotationDistribution>()))?;
        let lr = w.resource::<LayerRotation>();
        let band = io(&out, write_profile(&out, lr))?.map(|b| (b.width, b.lower, b.upper));
        let band_signed = if lr.profile.increments > 0 { lr.profile.band_width_signed() } else { None }
            .map(|b| (b.width, b.lower, b.upper));
        let profile_entries = (lr.profile.entries(), lr.profile.increments);
        let layer_rows: Vec<(f64, LayerSeries)> = self.record.layers.iter().map(|(_, g, l)| (*g, l.clone())).collect();
        let band_statistics = (
            super::band_stats::from_rotation(&lr.profile.bands),
            super::band_stats::from_shear_rate(&layer_rows, self.config.steady_from, self.config.strain),
        );
        let samples = self.record.rows();
        let steps = match self.record.stage {
            Phase::Shearing { steps } => steps,
            Phase::Settling { .. } => 0,
        };
        let wall_time = self.record.wall_time + self.session.elapsed().as_secs_f64();
        let outcome = RunOutcome {
            band,
            band_signed,
            profile_entries,
            start: self.record.start.unwrap_or_default(),
            ending,
            steady_state: steady_state(&samples, self.config.steady_from),
            samples,
            steps,
            settle_steps: self.record.settle_steps,
            dt: self.cell.sim.clock().dt,
            wall_time,
            particle_steps_per_second: steps as f64 * grains as f64 / self.record.shear_time.max(1e-9),
            grains,
            free_grains: w.resource::<MicroTensors>().grains,
            width: w.resource::<ShearGeometry>().width,
            layers: layer_rows,
            threads: self.cell.sim.threads(),
            pipeline: self.cell.sim.pipeline_name(),
            h0: self.record.h0,
            diagnostics: format!("{:?}", self.cell.sim.diagnostics()),
            recording,
            failure: self.failure.clone(),
            state_hash,
            end_memory,
            band_statistics,
        };
        super::outcome::write_summary(&self.config, &outcome, &out)?;
        if ending != RunEnding::Failed {
            let packing = super::setup::end_packing(&mut self.cell, &self.config, self.sample);
            let packing_path = out.join("packing_end.json");
            packing
                .write(&packing_path)
                .map_err(|e| RunError::Checkpoint(format!("{}: {e}", packing_path.display())))?;
            self.write_contacts("contacts_end.csv")?;
            self.save_checkpoint()?;
        }
        match record_error {
            Some(e) => Err(RunError::Record(e)),
            None => Ok(outcome),
        }
    }
}

/// Run the shear experiment on `packing`, writing into `out`. `progress`: report on stderr.
pub fn run_shear(config: &ShearConfig, packing: &Packing, out: &Path, progress: bool) -> Result<RunOutcome, RunError> {
    ShearRun::new(config, packing, out, progress)?.execute(&|_| false)
}
