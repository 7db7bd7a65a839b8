//! The shear run: settle, shear to the end strain, sample, report progress, stop cleanly.
//!
//! 1. **Settle** ([`super::settle`]): friction `settle_friction` (default: the working μ),
//!    no shear; the top wall relaxes under F_n, damped, and (with `settle_lateral`, the
//!    default) slides freely in x while the period follows σ_xx = p, until the wall is at
//!    rest and σ_xx, σ_yy = p, σ_xy = 0 within `settle_stress_tolerance`. Then friction
//!    μ and damping ν_b are restored, and one step at rest measures the **start state**
//!    (σ_xx/σ_yy, C_m, z without rattlers, e, h) written under `start` in `summary.json`.
//! 2. **Shear**: friction μ; top wall at −v/2, bottom at +v/2 (mirrored with `sense = +1`); h₀ and the strain origin
//!    are taken here. The run ends at the end strain, or at Ctrl-C (SIGINT), or at a
//!    time-step failure (a grain inside another, a non-finite state): in every case the
//!    files hold everything computed so far.
//!
//! Files in the output directory: `config.toml` (the resolved configuration, written
//! first; with `packing`, its sample keys are the packing's: [`ShearConfig::describing`]), `series.csv` (flushed every row), `layers.csv` (per-layer profiles,
//! [`super::layers`]), `summary.json` (at the end).
//!
//! Recordings (`rrd`, `vtk`; see [`crate::record`]) cover the shear phase: their writers are
//! inserted when shearing begins and closed after the loop, whichever way it ended.

use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use super::config::ShearConfig;
use super::distributions::{write_polar, write_profile, write_rotation_pdf};
use super::layers::{LayerSeries, LayersWriter};
use super::measure::{MacroSample, ShearGeometry, layer_heights};
use super::series::{MeanError, Row, SeriesWriter, row, steady_state};
use super::setup::{ShearCell, build_shear_cell};
use crate::measure::{
    LayerRotation, MeasureEvery, MicroTensors, PolarDistributions, RotationDistribution, RotationReference,
};
use crate::prelude::*;
use crate::sample::Packing;

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

#[cfg(unix)]
extern "C" fn on_sigint(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// Make Ctrl-C (SIGINT) request a clean stop instead of killing the process.
pub fn install_interrupt_handler() {
    #[cfg(unix)]
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, on_sigint as *const () as libc::sighandler_t);
    }
}

/// Whether a stop was requested.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Ending {
    /// Reached the end strain.
    Completed,
    /// Stopped by Ctrl-C.
    Interrupted,
    /// Stopped by a time-step failure (see the diagnostics).
    Failed,
}

/// What a run did.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// How it ended.
    pub ending: Ending,
    /// Rows of the series (columns as in [`super::series::COLUMNS`]).
    pub samples: Vec<Row>,
    /// Shear-band width, fraction of h, with its lower and upper edges (y/h), of the
    /// `|Δθ|/Δγ` profile.
    pub band: Option<(f64, f64, f64)>,
    /// The same for the signed profile (turned to the sense of the net rotation).
    pub band_signed: Option<(f64, f64, f64)>,
    /// Profile entries (grain × increment) and completed increments.
    pub profile_entries: (u64, u64),
    /// The state when shearing began.
    pub start: StartState,
    /// Steady-state statistics per column.
    pub steady_state: BTreeMap<String, MeanError>,
    /// Steps of the shear phase.
    pub steps: u64,
    /// Steps of the settling phase.
    pub settle_steps: u64,
    /// Time step, s.
    pub dt: f64,
    /// Wall time of the whole run, s.
    pub wall_time: f64,
    /// Particle-steps per second over the shear phase.
    pub particle_steps_per_second: f64,
    /// Grains in the cell.
    pub grains: usize,
    /// Free grains (not in a wall layer).
    pub free_grains: usize,
    /// Period L of the cell during shear (after the lateral servo of the settle), m.
    pub width: f64,
    /// Per-layer profiles of every sample, with its strain (`layers.csv`).
    pub layers: Vec<(f64, LayerSeries)>,
    /// Worker threads.
    pub threads: usize,
    /// Implementation of the step: `"engine"` or `"reference"` ([`crate::engine`]).
    pub pipeline: &'static str,
    /// h₀, m.
    pub h0: f64,
    /// Time-step failures recorded.
    pub diagnostics: String,
    /// The recordings written (rrd first, then vtk), with their cost and size.
    pub recording: Vec<crate::record::RecordStats>,
}

/// An error that stops a run before it starts, or while writing files.
#[derive(Debug)]
pub enum RunError {
    /// The configuration is invalid.
    Config(super::config::ConfigError),
    /// The cell could not be built.
    Setup(super::setup::SetupError),
    /// A file could not be written.
    Io(PathBuf, std::io::Error),
    /// A recording could not be created or finished.
    Record(crate::record::RecordError),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Config(e) => write!(f, "{e}"),
            RunError::Setup(e) => write!(f, "{e}"),
            RunError::Io(p, e) => write!(f, "{}: {e}", p.display()),
            RunError::Record(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for RunError {}

fn io<T>(path: &Path, r: std::io::Result<T>) -> Result<T, RunError> {
    r.map_err(|e| RunError::Io(path.to_path_buf(), e))
}

fn current_layers(cell: &mut ShearCell) -> (f64, f64) {
    let g = cell.sim.world.resource::<ShearGeometry>().clone();
    let mut q = cell.sim.world.query::<(&WallMember, &Position)>();
    let m: Vec<_> = q.iter(&cell.sim.world).map(|(w, x)| (w.0, x.0)).collect();
    layer_heights(&g, &m)
}

/// The state of the cell when shearing begins (after settling, walls at rest).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StartState {
    /// σ_xx/σ_yy of the Rothenburg–Selvadurai stress (1 for an isotropic state).
    pub stress_ratio: f64,
    /// The paper's C_m = tr F over all free grains.
    pub coordination: f64,
    /// Contacts per free grain with at least two contacts.
    pub coordination_no_rattlers: f64,
    /// σ_yy, N/m (the imposed p in statics).
    pub stress_yy: f64,
    /// σ_xy (symmetric part), N/m.
    pub stress_xy: f64,
    /// Void ratio e.
    pub void_ratio: f64,
    /// Height h between the wall layers' centroid lines, m.
    pub height: f64,
    /// Normal force of the grains on the top wall, N.
    pub normal_force: f64,
    /// Distance between the wall layers' inner contact surfaces (σ's V = L h_σ), m.
    pub stress_height: f64,
    /// Kinetic energy of the free grains, J.
    pub kinetic_energy: f64,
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
    }
}

fn set_friction(cell: &mut ShearCell, mu: f64) {
    for m in &mut cell.sim.world.resource_mut::<Materials>().0 {
        m.friction = mu;
    }
}

/// Progress on stderr, at most twice a second.
struct Progress {
    enabled: bool,
    start: Instant,
    last: Instant,
}

impl Progress {
    fn tick(&mut self, label: &str, done: u64, total: u64, grains: usize, extra: &str) {
        if !self.enabled || self.last.elapsed().as_secs_f64() < 0.5 {
            return;
        }
        self.last = Instant::now();
        let t = self.start.elapsed().as_secs_f64();
        let rate = done as f64 * grains as f64 / t.max(1e-9);
        let eta = if done > 0 { t * (total.saturating_sub(done)) as f64 / done as f64 } else { f64::NAN };
        eprint!("\r{label} {done}/{total} steps  {rate:.2e} particle-steps/s  ETA {eta:.0} s  {extra}    ");
    }
}

/// Run the shear experiment on `packing`, writing into `out`. `progress`: report on stderr.
pub fn run_shear(config: &ShearConfig, packing: &Packing, out: &Path, progress: bool) -> Result<RunOutcome, RunError> {
    config.validate().map_err(RunError::Config)?;
    let wall_start = Instant::now();
    io(out, std::fs::create_dir_all(out))?;
    let config_path = out.join("config.toml");
    io(&config_path, std::fs::write(&config_path, config.to_toml_for(packing)))?;
    let mut cell = build_shear_cell(config, packing).map_err(RunError::Setup)?;
    let grains = packing.grains.len();
    let dt = cell.sim.clock().dt;

    // 1. Settle under F_n, no shear (see `super::settle`).
    let mut bar = Progress { enabled: progress, start: Instant::now(), last: Instant::now() };
    let settle_max = config.settle_steps;
    let mut settle = super::settle::settle(
        &mut cell,
        config,
        |steps, status| bar.tick("settling", steps, settle_max, grains, &status),
        interrupted,
    );
    set_friction(&mut cell, config.friction);
    cell.sim.world.resource_mut::<SimParams>().background_damping = config.background_damping;
    let start = measure_start(&mut cell);
    settle += 1;
    {
        // Nothing measured while settling belongs to the shear phase's profile.
        let mut lr = cell.sim.world.resource_mut::<LayerRotation>();
        lr.snapshot = None;
        lr.profile.clear();
    }

    // 2. Shear.
    let (y_bottom, y_top) = current_layers(&mut cell);
    let h0 = y_top - y_bottom;
    RotationReference::capture(&mut cell.sim.world);
    let sense = cell.sim.world.resource::<ShearGeometry>().sense;
    let shear_origin = {
        let w = &cell.sim.world;
        sense * (w.get::<Wall>(cell.top).unwrap().displacement.x - w.get::<Wall>(cell.bottom).unwrap().displacement.x)
    };
    {
        let mut g = cell.sim.world.resource_mut::<ShearGeometry>();
        g.h0 = h0;
        g.shear_origin = shear_origin;
    }
    cell.sim.world.get_mut::<Wall>(cell.top).unwrap().x = AxisControl::Velocity(0.5 * sense * config.velocity);
    cell.sim.world.get_mut::<Wall>(cell.bottom).unwrap().x = AxisControl::Velocity(-0.5 * sense * config.velocity);
    let total = (config.strain * h0 / (config.velocity * dt)).ceil() as u64;
    let every = if config.every > 0 { config.every } else { (total / 500).max(1) };
    cell.sim.world.insert_resource(MeasureEvery(every));
    let frame_every = crate::record::start(config, &mut cell.sim.world, total, every).map_err(RunError::Record)?;
    if progress && frame_every > 0 {
        eprintln!("recording a frame every {frame_every} steps (samples every {every})");
    }
    let series_path = out.join("series.csv");
    let mut writer = io(&series_path, SeriesWriter::create(&series_path))?;
    let layers_path = out.join("layers.csv");
    let mut layers_writer = io(&layers_path, LayersWriter::create(&layers_path))?;
    let mut layer_samples: Vec<(f64, LayerSeries)> = Vec::new();
    let mut samples: Vec<Row> = Vec::new();
    let mut initial_polar: Option<PolarDistributions> = None;
    let mut steady_started = false;
    let mut bar = Progress { enabled: progress, start: Instant::now(), last: Instant::now() };
    let shear_start = Instant::now();
    let mut steps = 0u64;
    let mut ending = Ending::Completed;
    while steps < total {
        if interrupted() {
            ending = Ending::Interrupted;
            break;
        }
        // Up to the next sample in one call (the engine synchronises at its end).
        let chunk = (every - steps % every).min(total - steps);
        cell.sim.run(chunk);
        steps += chunk;
        if steps % every == 0 {
            let s = *cell.sim.world.resource::<MacroSample>();
            let r = row(&s, cell.sim.world.resource::<MicroTensors>());
            io(&series_path, writer.push(&r))?;
            samples.push(r);
            let ls = cell.sim.world.resource::<LayerSeries>().clone();
            io(&layers_path, layers_writer.push(s.step, s.strain, &ls))?;
            layer_samples.push((s.strain, ls));
            if initial_polar.is_none() {
                initial_polar = Some(cell.sim.world.resource::<PolarDistributions>().clone());
            }
            if !steady_started && s.strain >= config.steady_from {
                // The steady-state averages start with this sample.
                steady_started = true;
                let mut p = cell.sim.world.resource_mut::<PolarDistributions>();
                let (b, o) = (p.branch.clone(), p.orientation.clone());
                p.clear_averages();
                p.branch_average.add(&b);
                p.orientation_average.add(&o);
            }
            if cell.sim.diagnostics().failed() {
                ending = Ending::Failed;
                break;
            }
            bar.tick("shear", steps, total, grains, &format!("γ {:.4}  F_s/F_n {:.3}", s.strain, s.friction));
        }
    }
    if progress {
        eprintln!();
    }
    let shear_time = shear_start.elapsed().as_secs_f64();
    let (recording, record_error) = match crate::record::finish(&mut cell.sim.world) {
        Ok(stats) => (stats, None),
        Err(e) => (Vec::new(), Some(e)),
    };
    let w = &cell.sim.world;
    let last_polar = w.resource::<PolarDistributions>().clone();
    io(out, write_polar(out, initial_polar.as_ref().unwrap_or(&last_polar), &last_polar))?;
    io(out, write_rotation_pdf(out, w.resource::<RotationDistribution>()))?;
    let lr = w.resource::<LayerRotation>();
    let band = io(out, write_profile(out, lr))?.map(|b| (b.width, b.lower, b.upper));
    let band_signed = if lr.profile.increments > 0 { lr.profile.band_width_signed() } else { None }
        .map(|b| (b.width, b.lower, b.upper));
    let profile_entries = (lr.profile.entries(), lr.profile.increments);
    let outcome = RunOutcome {
        band,
        band_signed,
        profile_entries,
        start,
        ending,
        steady_state: steady_state(&samples, config.steady_from),
        samples,
        steps,
        settle_steps: settle,
        dt,
        wall_time: wall_start.elapsed().as_secs_f64(),
        particle_steps_per_second: steps as f64 * grains as f64 / shear_time.max(1e-9),
        grains,
        free_grains: w.resource::<MicroTensors>().grains,
        width: w.resource::<ShearGeometry>().width,
        layers: layer_samples,
        threads: cell.sim.threads(),
        pipeline: cell.sim.pipeline_name(),
        h0,
        diagnostics: format!("{:?}", cell.sim.diagnostics()),
        recording,
    };
    write_summary(config, &outcome, out)?;
    match record_error {
        Some(e) => Err(RunError::Record(e)),
        None => Ok(outcome),
    }
}

#[derive(Serialize)]
struct Band {
    /// Width of the region where the rotation profile exceeds 80 % of its peak, fraction of h.
    width: f64,
    lower: f64,
    upper: f64,
    note: &'static str,
}

#[derive(Serialize)]
struct Summary<'a> {
    version: &'static str,
    ending: &'a Ending,
    shear_band: Option<Band>,
    shear_band_signed: Option<Band>,
    start: &'a StartState,
    steady_state_window: String,
    steady_state: &'a BTreeMap<String, MeanError>,
    samples: usize,
    steps: u64,
    settle_steps: u64,
    dt: f64,
    h0: f64,
    width: f64,
    grains: usize,
    threads: usize,
    pipeline: &'static str,
    wall_time: f64,
    particle_steps_per_second: f64,
    diagnostics: &'a str,
    recording: &'a [crate::record::RecordStats],
}

fn write_summary(config: &ShearConfig, o: &RunOutcome, out: &Path) -> Result<(), RunError> {
    let s = Summary {
        version: env!("CARGO_PKG_VERSION"),
        ending: &o.ending,
        shear_band: o.band.map(|(width, lower, upper)| Band {
            width,
            lower,
            upper,
            note: "profile.csv rotation_per_strain: mean |Δθ|/Δγ per layer over the completed strain increments \
                   (profile_increment) of the steady window, layers between the wall layers' centroid lines at the \
                   start of each increment; edges by linear interpolation between layer centres at 80 % of the peak",
        }),
        shear_band_signed: o.band_signed.map(|(width, lower, upper)| Band {
            width,
            lower,
            upper,
            note: "the same on signed_rotation_per_strain, turned to the sense of the net rotation",
        }),
        start: &o.start,
        steady_state_window: format!(
            "samples with strain in [{}, {}]; error = block-averaged standard error of the mean",
            config.steady_from, config.strain
        ),
        steady_state: &o.steady_state,
        samples: o.samples.len(),
        steps: o.steps,
        settle_steps: o.settle_steps,
        dt: o.dt,
        h0: o.h0,
        width: o.width,
        grains: o.grains,
        threads: o.threads,
        pipeline: o.pipeline,
        wall_time: o.wall_time,
        particle_steps_per_second: o.particle_steps_per_second,
        diagnostics: &o.diagnostics,
        recording: &o.recording,
    };
    let path = out.join("summary.json");
    let text = serde_json::to_string_pretty(&s).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
    io(&path, std::fs::write(&path, text))
}
