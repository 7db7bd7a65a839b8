//! What a shear run reports: how it ended ([`RunEnding`]), the state when shearing began
//! ([`StartState`]), everything it measured ([`RunOutcome`]) and `summary.json`.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::band_stats::BandStatistics;
use super::config::ShearConfig;
use super::layers::LayerSeries;
use super::series::{MeanError, Row};

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunEnding {
    /// Reached the end strain.
    Completed,
    /// Stopped by SIGINT (Ctrl-C), SIGTERM or SIGHUP; the checkpoint holds the state at the
    /// stop and `polydem resume` continues.
    Interrupted,
    /// Stopped by the blow-up guard ([`super::guard`]); the last good checkpoint is kept.
    Failed,
}

/// What a run did.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// How it ended.
    pub ending: RunEnding,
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
    /// Why the blow-up guard stopped the run.
    pub failure: Option<String>,
    /// [`crate::simulation::Simulation::state_hash`] of the end state (hexadecimal).
    pub state_hash: String,
    /// At the end: the tessellation memory of the contacts in each fifth of the height
    /// between the wall layers' centroid lines, bottom first (`None` without a recorded
    /// tessellation; a fifth without contacts is `None`).
    pub end_memory: Option<Vec<Option<f64>>>,
    /// The band per increment over the steady window: from the rotation profile, and from
    /// the shear rate of the layer-mean v_x ([`super::band_stats`]).
    pub band_statistics: (BandStatistics, BandStatistics),
}

/// The state of the cell when shearing begins (after settling, walls at rest).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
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
    /// Share of the contacts between grains of the packing that join tessellation
    /// neighbours ([`crate::measure::memory`]); `null` when the packing did not record its
    /// tessellation.
    #[serde(default)]
    pub tessellation_memory: Option<f64>,
}

/// The keys of `summary.json` with their units and meanings, nested keys joined by `.`
/// (`steady_state.<column>` stands for one object per column of
/// [`super::series::COLUMNS`]). The book's reference is generated from it, and a test
/// checks that a written summary has exactly these keys.
pub const SUMMARY_KEYS: &[(&str, &str)] = &[
    ("version", "polydem version that wrote the file"),
    (
        "ending",
        "how the run ended: `completed`, `interrupted` (a signal; `polydem resume` continues) or `failed` (the blow-up guard)",
    ),
    ("shear_band", "band of the rotation profile over the steady window (`null` without a completed increment)"),
    ("shear_band.width", "width where `rotation_per_strain` of `profile.csv` exceeds 80 % of its peak, fraction of h"),
    ("shear_band.lower", "its lower edge, y/h"),
    ("shear_band.upper", "its upper edge, y/h"),
    ("shear_band.note", "how it is computed"),
    ("shear_band_signed", "the same on `signed_rotation_per_strain`, turned to the sense of the net rotation"),
    ("shear_band_signed.width", "fraction of h"),
    ("shear_band_signed.lower", "y/h"),
    ("shear_band_signed.upper", "y/h"),
    ("shear_band_signed.note", "how it is computed"),
    ("band_statistics", "the band of each completed increment of the steady window alone"),
    ("band_statistics.rotation", "from the increment's mean \\|Δθ\\|/Δγ per layer"),
    ("band_statistics.rotation.increments", "increments with a band"),
    ("band_statistics.rotation.centre_mean", "mean centre (midpoint of the edges), y/h"),
    (
        "band_statistics.rotation.centre_sd",
        "sample SD of the centre over the increments (its wandering), fraction of h",
    ),
    ("band_statistics.rotation.width_mean", "mean width, fraction of h"),
    ("band_statistics.rotation.width_sd", "sample SD of the width, fraction of h"),
    ("band_statistics.rotation.per_increment", "list of `{centre, width}` per increment, y/h and fraction of h"),
    ("band_statistics.shear_rate", "from \\|∂v̄_x/∂y\\| of the layer means of `layers.csv` over the increment"),
    ("band_statistics.shear_rate.increments", "increments with a band"),
    ("band_statistics.shear_rate.centre_mean", "y/h"),
    ("band_statistics.shear_rate.centre_sd", "fraction of h"),
    ("band_statistics.shear_rate.width_mean", "fraction of h"),
    ("band_statistics.shear_rate.width_sd", "fraction of h"),
    (
        "band_statistics.shear_rate.per_increment",
        "list of `{strain, centre, width}` per increment (strain at its start)",
    ),
    ("band_statistics.note", "how they are computed"),
    ("start", "the cell when shearing began (after settling, walls at rest)"),
    ("start.stress_ratio", "σ_xx/σ_yy (1 for an isotropic state)"),
    ("start.coordination", "C_m = tr F over the free grains"),
    ("start.coordination_no_rattlers", "contacts per free grain with at least two contacts"),
    ("start.stress_yy", "σ_yy, N/m"),
    ("start.stress_xy", "σ_xy (symmetric part), N/m"),
    ("start.void_ratio", "e"),
    ("start.height", "h between the wall layers' centroid lines, m"),
    ("start.normal_force", "normal force of the grains on the top wall, N"),
    ("start.stress_height", "distance between the wall layers' inner contact surfaces, m"),
    ("start.kinetic_energy", "kinetic energy of the free grains, J"),
    (
        "start.tessellation_memory",
        "share of the contacts joining tessellation neighbours (`null` without a recorded tessellation)",
    ),
    ("end", "the cell at the end of the run"),
    (
        "end.tessellation_memory_by_fifth",
        "tessellation memory of the contacts in each fifth of the height, bottom first (`null` entries: no contact)",
    ),
    ("steady_state_window", "the samples the steady-state statistics are taken over"),
    ("steady_state", "statistics over the steady window, one object per column of `series.csv`"),
    (
        "steady_state.<column>",
        "`{mean, error, samples}` of a column of `series.csv` over the window (error: block-averaged standard error of the mean)",
    ),
    ("samples", "rows of `series.csv`"),
    ("steps", "steps of the shear phase"),
    ("settle_steps", "steps of the settling phase"),
    ("dt", "time step, s"),
    ("h0", "h₀, m (the strain is the top wall's displacement over h₀)"),
    ("width", "period L of the cell during shear, m"),
    ("grains", "grains in the cell, wall grains included"),
    ("threads", "worker threads"),
    ("pipeline", "implementation of the step (`engine`)"),
    ("wall_time", "wall time of the run, all sessions (resumes included), s"),
    ("particle_steps_per_second", "grains × shear steps over the compute time of the shear phase, all sessions, 1/s"),
    ("diagnostics", "time-step failures recorded"),
    ("failure", "why the blow-up guard stopped the run (`null` otherwise)"),
    ("state_hash", "hash of the end state (hexadecimal): equal hashes, bit-identical states"),
    (
        "recording",
        "list of the recordings written (rrd first, then vtk): `path`, `frames`, `samples`, `log_seconds`, `series_seconds`, `finish_seconds` (s), `bytes`",
    ),
];

#[derive(Serialize)]
struct Band {
    /// Width of the region where the rotation profile exceeds 80 % of its peak, fraction of h.
    width: f64,
    lower: f64,
    upper: f64,
    note: &'static str,
}

#[derive(Serialize)]
struct BandStats<'a> {
    rotation: &'a BandStatistics,
    shear_rate: &'a BandStatistics,
    note: &'static str,
}

#[derive(Serialize)]
struct End<'a> {
    /// See [`RunOutcome::end_memory`].
    tessellation_memory_by_fifth: Option<&'a [Option<f64>]>,
}

#[derive(Serialize)]
struct Summary<'a> {
    version: &'static str,
    ending: &'a RunEnding,
    shear_band: Option<Band>,
    shear_band_signed: Option<Band>,
    band_statistics: BandStats<'a>,
    start: &'a StartState,
    end: End<'a>,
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
    failure: Option<&'a str>,
    state_hash: &'a str,
    recording: &'a [crate::record::RecordStats],
}

/// Write `summary.json` into `out`.
pub fn write_summary(config: &ShearConfig, o: &RunOutcome, out: &Path) -> Result<(), RunError> {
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
        band_statistics: BandStats {
            rotation: &o.band_statistics.0,
            shear_rate: &o.band_statistics.1,
            note: "per completed increment of the steady window, the band (80 % of the peak) of that increment alone: \
                   rotation from its mean |Δθ|/Δγ per layer, shear_rate from |∂v̄_x/∂y| (central differences) of the layer means of \
                   layers.csv over the unit of strain; centre = midpoint of the edges; heights in units of h; \
                   SD = sample standard deviation over the increments (the SD of the centre is the wandering)",
        },
        start: &o.start,
        end: End { tessellation_memory_by_fifth: o.end_memory.as_deref() },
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
        failure: o.failure.as_deref(),
        state_hash: &o.state_hash,
        recording: &o.recording,
    };
    let path = out.join("summary.json");
    let text = serde_json::to_string_pretty(&s).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
    crate::checkpoint::write_atomic(&path, text.as_bytes()).map_err(|e| RunError::Io(path.clone(), e))
}

/// An error that stops a run before it starts, or while writing files.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The configuration is invalid.
    #[error("{0}")]
    Config(super::config::ConfigError),
    /// The cell could not be built.
    #[error("{0}")]
    Setup(super::setup::SetupError),
    /// A file could not be written.
    #[error("{path}: {1}", path = .0.display())]
    Io(PathBuf, std::io::Error),
    /// A recording could not be created or finished.
    #[error("{0}")]
    Record(crate::record::RecordError),
    /// A checkpoint could not be read or written, or does not fit the request.
    #[error("{0}")]
    Checkpoint(String),
    /// The run directory is held by another process, or its lock could not be taken.
    #[error("{0}")]
    Locked(String),
}

/// Take the lock of the run directory `out` ([`crate::run_lock`]).
pub(super) fn lock(out: &Path) -> Result<crate::run_lock::RunLock, RunError> {
    crate::run_lock::acquire(out).map_err(|e| RunError::Locked(e.to_string()))
}

pub(super) fn io<T>(path: &Path, r: std::io::Result<T>) -> Result<T, RunError> {
    r.map_err(|e| RunError::Io(path.to_path_buf(), e))
}
