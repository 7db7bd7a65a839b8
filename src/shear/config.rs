//! Configuration of a shear run: every knob with its unit and default. The same keys are
//! the TOML file's and the command line's (`--strain` ↔ `strain = …`); flags override the
//! file, and the resolved configuration is written to `config.toml` so a run can be
//! repeated from it alone.
//!
//! Input is checked in three places, each error naming the key and the allowed values:
//! [`ShearConfig::from_toml`] (unknown keys, with the closest valid key; wrong types),
//! [`ShearConfig::validate`] (the range of every key) and [`ShearConfig::check_physics`]
//! (what the grains make of the numbers: time-step stability, inertial number, wall
//! displacement per step, damping per step, with the computed values).

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

use crate::params::{IntegratorKind, Material};
use crate::sample::{Orientation, Packing};

/// Everything a shear run needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShearConfig {
    /// Number of grains (paper: 1500).
    pub particles: usize,
    /// Cell width in mean diameters (paper: 50).
    pub width: f64,
    /// Cell height in mean diameters (paper: 30).
    pub height: f64,
    /// Grain aspect ratio λ ≥ 1 (paper: 1.0 and 2.3).
    pub aspect: f64,
    /// Initial grain orientation: iso, H, V, HR, VR, isoR.
    pub orientation: String,
    /// Seed of the sample.
    pub seed: u64,
    /// Spread factor f of the loose state (dimensionless, > 1); absent: 1.2, or the
    /// overlap-free factor with a margin for randomly turned grains (`crate::sample::loose`).
    pub spread: Option<f64>,
    /// Agitation before the compression: the root-mean-square displacement, in mean
    /// diameters, of a frictionless granular gas with rotations held
    /// (`crate::compression::agitate`); 0: none (the paper's preparation).
    pub agitation: f64,
    /// Hold the grains' rotations while the compression's walls approach, until the packing
    /// jams (`crate::compression::CompressParams::hold_rotations`).
    pub hold_rotations: bool,
    /// Close the compression's loose box affinely up to a solid fraction of 0.6
    /// (`crate::compression::CompressParams::affine_approach`).
    pub affine_approach: bool,
    /// Mean area-equivalent grain diameter d, m.
    pub diameter: f64,
    /// Areal density of the grains ρ, kg/m².
    pub density: f64,
    /// Confining stress p, N/m (2D); the normal force on the top wall is `F_n = p·L`.
    /// Default 1.6e5 N/m: p/k_n = 1e-3, the paper's regime of small deformations.
    pub pressure: f64,
    /// Relative velocity of the walls v, m/s (top −v/2, bottom +v/2; see `top_moves_positive_x`). Paper: 0.4 (orientation
    /// study) and 0.1 (seed study).
    pub velocity: f64,
    /// Shear strain γ = D_x/h₀ at which the run ends.
    pub strain: f64,
    /// Strain from which the steady-state statistics are taken (paper: 10 of 35).
    pub steady_from: f64,
    /// Time step, s; absent: `dt_fraction × t_c`.
    pub dt: Option<f64>,
    /// Fraction of the collision time used as Δt when `dt` is absent.
    pub dt_fraction: f64,
    /// Integrator: gear or verlet.
    pub integrator: IntegratorKind,
    /// Worker threads (0 = one per core).
    pub threads: usize,
    /// Sampling interval in steps (0 = about 500 samples over the run).
    pub every: u64,
    /// Interparticle friction μ during shear (compression uses μ = 0).
    pub friction: f64,
    /// Normal stiffness k_n, N/m.
    pub normal_stiffness: f64,
    /// k_t/k_n.
    pub stiffness_ratio: f64,
    /// Normal damping ν_n, s⁻¹.
    pub normal_damping: f64,
    /// ν_t/ν_n.
    pub damping_ratio: f64,
    /// Background damping ν_b, s⁻¹ (paper: 12).
    pub background_damping: f64,
    /// Thickness of each rigid wall layer, in mean diameters: grains reaching within this
    /// distance of the packing's lowest (highest) point form the bottom (top) wall.
    pub wall_layer: f64,
    /// Settling before shear: the top wall relaxes under F_n (no shear, μ = 0) until its
    /// speed falls below `settle_velocity` × v … or for at most this many steps.
    pub settle_steps: u64,
    /// Interparticle friction μ during settling (the shear phase always uses `friction`).
    /// The packing from `generate` is compressed isotropically with μ = 0 and frozen with
    /// the working μ; settling with μ keeps that isotropic state (σ_xx/σ_yy ≈ 1), settling with
    /// 0 lets it relax under the vertical load alone (σ_xx/σ_yy below 1).
    pub settle_friction: Option<f64>,
    /// While settling, servo the period L of the cell so that σ_xx = p (see
    /// `crate::shear::lateral`): shear then starts from the isotropic state of the packing.
    pub settle_lateral: bool,
    /// With `settle_lateral`, settling also waits until σ_xx/p and σ_yy/p are within this
    /// tolerance of 1 and σ_xy/p within it of 0 (dimensionless; the top wall slides freely in
    /// x while settling).
    pub settle_stress_tolerance: f64,
    /// Settling ends when the top wall's vertical speed is below this fraction of `velocity`.
    pub settle_velocity: f64,
    /// Background damping during settling only, s⁻¹ (the compression's rate: it damps the
    /// slow collective modes of the wall on the packing, which the contact dashpots barely
    /// touch; it vanishes at rest, so the settled state does not depend on it).
    pub settle_damping: f64,
    /// Move the top wall towards +x instead of −x (mirror image; the default −x puts the
    /// major principal stress near the paper's 45°).
    pub top_moves_positive_x: bool,
    /// Horizontal layers of the rotation profile (`profile.csv`).
    pub layers: usize,
    /// Free grains whose position and angle are written at every sample to `tracks.csv`
    /// (`crate::shear::tracks`); 0: none.
    pub track: usize,
    /// Choose the tracked grains among the free grains whose centroid lies in `[low, high]`
    /// (fractions of h between the wall layers' centroid lines) when the tracks begin (the
    /// start of shear, or of a branch); `None`: among all free grains.
    pub track_band: Option<[f64; 2]>,
    /// Strain increment Δγ over which the profile's rotations are accumulated (paper: 1,
    /// the default). Only increments completed inside `[steady_from, strain]` count, so a
    /// steady window shorter than one increment gives no profile and no band width.
    pub profile_increment: f64,
    /// Start from this packing file instead of generating a sample.
    pub packing: Option<PathBuf>,
    /// Wall-clock minutes between checkpoints (`checkpoint.cbor`; fractions allowed; 0: only
    /// at the end of the run). The results do not depend on it.
    pub checkpoint_every: f64,
    /// Keep the energy balance ([`crate::measure::energy`]) and write it to `energy.csv` at
    /// every sample. Its terms are tallied inside the step's loops in every step. A resumed
    /// run starts a new ledger and rewrites the file.
    pub energy: bool,
    // Recordings (see `crate::record`).
    /// Write a Rerun recording of the shear phase to this `.rrd` file.
    pub rrd: Option<PathBuf>,
    /// Frame interval of `rrd` and `vtk`, steps (0 = about 200 frames); rounded to a multiple
    /// of the sampling interval `every`.
    pub rrd_every: u64,
    /// Colour of the grains in the recording: rotation, velocity, coordination, orientation.
    pub rrd_colour: String,
    /// Force chains in the recording: all, or above_mean (normal force above the frame's mean).
    pub rrd_forces: String,
    /// Write ParaView files (`.vtp` per frame, `polydem.pvd`) into this directory.
    pub vtk: Option<PathBuf>,
    /// Snapshot interval of the contact network and the grain state as Parquet files in
    /// `OUT/snapshots/` (`crate::record::snapshots`), steps, rounded to a multiple of the
    /// sampling interval `every`; 0: none.
    pub snapshots_every: u64,
}

impl Default for ShearConfig {
    fn default() -> Self {
        let m = Material::default();
        Self {
            particles: 1500,
            width: 50.0,
            height: 30.0,
            aspect: 1.0,
            orientation: "iso".into(),
            seed: 1,
            spread: None,
            agitation: 0.0,
            hold_rotations: false,
            affine_approach: false,
            diameter: 1e-3,
            density: m.density,
            pressure: 1.6e5,
            velocity: 0.4,
            strain: 0.05,
            steady_from: 0.025,
            dt: None,
            dt_fraction: 1.0 / 50.0,
            integrator: IntegratorKind::Gear,
            threads: 0,
            every: 0,
            friction: m.friction,
            normal_stiffness: m.normal_stiffness,
            stiffness_ratio: 1.0 / 3.0,
            normal_damping: m.normal_damping,
            damping_ratio: 1.0 / 3.0,
            background_damping: 12.0,
            wall_layer: 1.0,
            settle_steps: 200_000,
            settle_friction: None,
            settle_lateral: true,
            settle_stress_tolerance: 0.01,
            settle_velocity: 1e-3,
            settle_damping: 2000.0,
            top_moves_positive_x: false,
            layers: 20,
            track: 0,
            track_band: None,
            profile_increment: 1.0,
            packing: None,
            checkpoint_every: 10.0,
            energy: false,
            rrd: None,
            rrd_every: 0,
            rrd_colour: "rotation".into(),
            rrd_forces: "all".into(),
            vtk: None,
            snapshots_every: 0,
        }
    }
}

/// A configuration value out of its allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{key} = {value} is not allowed: must be {allowed}")]
pub struct ConfigError {
    /// The key.
    pub key: &'static str,
    /// The value, as given.
    pub value: String,
    /// What is allowed (and, for a bound computed from other keys, how it was computed).
    pub allowed: String,
}

fn check(ok: bool, key: &'static str, value: impl ToString, allowed: impl Into<String>) -> Result<(), ConfigError> {
    if ok { Ok(()) } else { Err(ConfigError { key, value: value.to_string(), allowed: allowed.into() }) }
}

/// Every key of the TOML file (the fields of [`ShearConfig`], in order).
pub const KEYS: [&str; 48] = [
    "particles",
    "width",
    "height",
    "aspect",
    "orientation",
    "seed",
    "spread",
    "agitation",
    "hold_rotations",
    "affine_approach",
    "diameter",
    "density",
    "pressure",
    "velocity",
    "strain",
    "steady_from",
    "dt",
    "dt_fraction",
    "integrator",
    "threads",
    "every",
    "friction",
    "normal_stiffness",
    "stiffness_ratio",
    "normal_damping",
    "damping_ratio",
    "background_damping",
    "wall_layer",
    "settle_steps",
    "settle_friction",
    "settle_lateral",
    "settle_stress_tolerance",
    "settle_velocity",
    "settle_damping",
    "top_moves_positive_x",
    "layers",
    "track",
    "track_band",
    "profile_increment",
    "packing",
    "checkpoint_every",
    "energy",
    "rrd",
    "rrd_every",
    "rrd_colour",
    "rrd_forces",
    "vtk",
    "snapshots_every",
];

/// Levenshtein distance between `a` and `b` (characters).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1).min(row[j] + 1).min(diag + usize::from(ca != *cb));
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

/// The valid key closest to `key` (edit distance; `-` read as `_`, case ignored).
pub fn closest_key(key: &str) -> &'static str {
    let k = key.to_lowercase().replace('-', "_");
    KEYS.iter().copied().min_by_key(|c| edit_distance(&k, c)).unwrap_or(KEYS[0])
}

/// `"line N: "` for the first line of `text` that assigns `key` (or opens a `[key]` table).
fn line_of(text: &str, key: &str) -> String {
    let hit = text.lines().position(|l| {
        let l = l.trim_start();
        let rest = l.strip_prefix('[').unwrap_or(l).trim_start_matches('[');
        let rest = rest.strip_prefix('"').unwrap_or(rest);
        rest.strip_prefix(key).is_some_and(|r| {
            let r = r.strip_prefix('"').unwrap_or(r).trim_start();
            r.starts_with('=') || r.starts_with(']') || r.starts_with('.')
        })
    });
    hit.map_or_else(String::new, |n| format!("line {}: ", n + 1))
}

/// A TOML value for a message (strings quoted, tables shortened).
fn show_toml(v: &toml::Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 40 { format!("{}…", s.chars().take(40).collect::<String>()) } else { s }
}

/// The type a key's value must have, for a message.
fn expected_type(key: &str) -> &'static str {
    match key {
        "particles" | "threads" | "layers" | "track" => "a non-negative integer",
        "seed" | "every" | "settle_steps" | "rrd_every" | "snapshots_every" => "a non-negative integer",
        "integrator" => "\"gear\" or \"verlet\"",
        "orientation" | "rrd_colour" | "rrd_forces" => "a string",
        "packing" | "rrd" | "vtk" => "a string (a path)",
        "track_band" => "two numbers [low, high]",
        "settle_lateral" | "top_moves_positive_x" | "energy" | "hold_rotations" | "affine_approach" => "true or false",
        _ => "a number",
    }
}

/// A run the physics cannot hold ([`ShearConfig::check_physics`]): the key refused and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Implausible {
    /// The key whose value is refused.
    pub key: &'static str,
    /// What is wrong, with the computed numbers.
    pub message: String,
}

impl std::fmt::Display for Implausible {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Implausible {}

/// Largest Δt as a fraction of the collision time t_c of the lightest pair: the 5th-order
/// Gear integrator of a 64-grain shear cell ran stably at t_c/5 and blew up at t_c/3 (the
/// packing expanded to e = 0.29, F_s/F_n < 0); Verlet held to t_c/2.
pub const MAX_DT_FRACTION: f64 = 0.2;
/// Largest relative wall displacement per step, v Δt, in mean diameters: at 1 % of a grain
/// per step the overlaps (≈ p/k_n d = 10⁻³ d at the default load) change ten times over in
/// one step.
pub const MAX_WALL_STEP: f64 = 0.01;
/// Inertial number I = γ̇ d √(ρ/p) above which a run is refused: beyond the dense-flow
/// regime (GDR MiDi 2004: quasi-static I ≲ 10⁻³, dense flow to ~0.1, then collisional),
/// where the quasi-static measurements of the paper have no meaning.
pub const MAX_INERTIAL_NUMBER: f64 = 0.1;
/// Inertial number above which a run is warned about (not quasi-static). The paper's
/// orientation study, v = 0.4 m/s with h ≈ 27 d, runs at I ≈ 2·10⁻³.
pub const WARN_INERTIAL_NUMBER: f64 = 0.01;
/// Largest damping rate times Δt (ν Δt) of any viscous force: an explicit step of a
/// decay `v̇ = −ν v` loses accuracy well before ν Δt = 1.
pub const MAX_DAMPING_STEP: f64 = 0.1;
/// Largest confining stress relative to the normal stiffness, p/k_n: the overlaps are
/// about p/k_n of a diameter, and the contact law assumes them small.
pub const MAX_PRESSURE_RATIO: f64 = 0.05;
/// Runs longer than this many shear steps are warned about.
pub const WARN_STEPS: f64 = 1e9;

/// The grains a configuration is checked against ([`ShearConfig::check_physics`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrainScale {
    /// Mean area-equivalent diameter d, m.
    pub diameter: f64,
    /// Areal density ρ, kg/m².
    pub density: f64,
    /// Mass of the lightest grain, kg.
    pub lightest_mass: f64,
    /// Height of the packing (its extent in y), m.
    pub height: f64,
    /// True for an estimate made before the sample exists (mean grain, nominal height).
    pub estimated: bool,
}

impl GrainScale {
    /// The scale of `packing`'s grains.
    pub fn of_packing(packing: &Packing) -> Self {
        let (lo, hi) = packing
            .grains
            .iter()
            .flat_map(|g| g.vertices.iter().map(|v| v.y))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| (a.min(y), b.max(y)));
        let area =
            packing.grains.iter().map(|g| crate::geometry::polygon_area(&g.vertices)).fold(f64::INFINITY, f64::min);
        Self {
            diameter: packing.mean_diameter,
            density: packing.density,
            lightest_mass: packing.density * area,
            height: if hi > lo { hi - lo } else { packing.domain.height },
            estimated: false,
        }
    }

    /// An estimate for the sample `config` would generate: a grain of the mean diameter,
    /// the nominal height `height · d`. The generated sample is checked again.
    pub fn estimate(config: &ShearConfig) -> Self {
        let d = config.diameter;
        Self {
            diameter: d,
            density: config.density,
            lightest_mass: config.density * std::f64::consts::FRAC_PI_4 * d * d,
            height: config.height * d,
            estimated: true,
        }
    }
}

impl ShearConfig {
    /// Read a configuration from TOML text: the keys given override the defaults, and
    /// `steady_from` defaults to half of `strain`. The error names the line and the key: an
    /// unknown key with the closest valid key, a value of the wrong type with the type
    /// expected. An integer is accepted for a number (`strain = 1`). Ranges are checked by
    /// [`Self::validate`].
    pub fn from_toml(text: &str) -> Result<ShearConfig, String> {
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| e.to_string().trim_end().to_owned())?;
        for (key, value) in table.iter_mut() {
            let at = line_of(text, key);
            if !KEYS.contains(&key.as_str()) {
                let near = closest_key(key);
                let far = edit_distance(&key.to_lowercase().replace('-', "_"), near) > key.chars().count().div_ceil(2);
                let hint =
                    if far { format!(" (not close; the valid keys: {})", KEYS.join(", ")) } else { String::new() };
                return Err(format!("{at}unknown key `{key}`; the closest valid key is `{near}`{hint}"));
            }
            let one = |v: &toml::Value| {
                let mut t = toml::Table::new();
                t.insert(key.clone(), v.clone());
                toml::Value::Table(t).try_into::<ShearConfig>()
            };
            if let Err(e) = one(value) {
                let as_float = value.as_integer().map(|i| toml::Value::Float(i as f64));
                match as_float {
                    Some(f) if one(&f).is_ok() => *value = f,
                    _ => {
                        let why = e.message().trim_end().to_owned();
                        return Err(format!(
                            "{at}{key} = {}: must be {} ({why})",
                            show_toml(value),
                            expected_type(key)
                        ));
                    }
                }
            }
        }
        let steady_given = table.contains_key("steady_from");
        let mut cfg: ShearConfig =
            toml::Value::Table(table).try_into().map_err(|e| e.message().trim_end().to_owned())?;
        if !steady_given {
            cfg.steady_from = 0.5 * cfg.strain;
        }
        Ok(cfg)
    }

    /// Check every value's range; the error names the key, the value and the range. The
    /// sample keys (`particles`, `width`, `height`, `aspect`, `orientation`) are checked
    /// only when the sample is generated (no `packing`): a packing file's grains replace them.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let pos = |x: f64| x.is_finite() && x > 0.0;
        let nonneg = |x: f64| x.is_finite() && x >= 0.0;
        check(self.particles >= 20 && self.particles <= 1_000_000, "particles", self.particles, "20 to 1000000")?;
        check(pos(self.width) && self.width <= 1e6, "width", self.width, "> 0 and ≤ 1e6 mean diameters")?;
        check(pos(self.height) && self.height <= 1e6, "height", self.height, "> 0 and ≤ 1e6 mean diameters")?;
        check(self.aspect.is_finite() && (1.0..=10.0).contains(&self.aspect), "aspect", self.aspect, "1 to 10")?;
        let orientation = self.orientation.parse::<Orientation>();
        check(orientation.is_ok(), "orientation", &self.orientation, "one of iso, H, V, HR, VR, isoR")?;
        if let Some(f) = self.spread {
            check(f.is_finite() && f > 1.0 && f <= 20.0, "spread", f, "> 1 and ≤ 20")?;
        }
        check(
            nonneg(self.agitation) && self.agitation <= 1000.0,
            "agitation",
            self.agitation,
            "0 to 1000 (mean diameters)",
        )?;
        if let (Ok(o), None) = (orientation, &self.packing) {
            check(
                o.stretches() || self.aspect == 1.0,
                "aspect",
                self.aspect,
                "1 with orientation = iso or isoR (those grains are not stretched; give H, V, HR or VR)",
            )?;
            if let Err(e) = crate::sample::check_lattice(self.particles, self.width / self.height, self.aspect, o) {
                let allowed = format!("a count whose lattice fits width/height: {e}");
                return Err(ConfigError { key: "particles", value: self.particles.to_string(), allowed });
            }
        }
        check(pos(self.diameter) && self.diameter <= 1.0, "diameter", self.diameter, "> 0 and ≤ 1 (m)")?;
        check(pos(self.density), "density", self.density, "positive (kg/m²)")?;
        check(pos(self.pressure), "pressure", self.pressure, "positive (N/m)")?;
        check(pos(self.velocity), "velocity", self.velocity, "positive (m/s)")?;
        check(pos(self.strain), "strain", self.strain, "positive")?;
        check(
            self.steady_from.is_finite() && self.steady_from >= 0.0 && self.steady_from < self.strain,
            "steady_from",
            self.steady_from,
            "in [0, strain)",
        )?;
        if let Some(dt) = self.dt {
            check(pos(dt), "dt", dt, "positive (s)")?;
        }
        check(
            pos(self.dt_fraction) && self.dt_fraction <= MAX_DT_FRACTION,
            "dt_fraction",
            self.dt_fraction,
            format!("in (0, {MAX_DT_FRACTION}]: Δt above t_c/5 is unstable (Gear blows up at t_c/3)"),
        )?;
        check(
            self.checkpoint_every.is_finite() && self.checkpoint_every >= 0.0,
            "checkpoint_every",
            self.checkpoint_every,
            "≥ 0 minutes (0: only at the end)",
        )?;
        check(self.threads <= 1024, "threads", self.threads, "0 (one per core) to 1024")?;
        check(nonneg(self.friction) && self.friction <= 10.0, "friction", self.friction, "0 to 10")?;
        check(pos(self.normal_stiffness), "normal_stiffness", self.normal_stiffness, "positive (N/m)")?;
        check(
            self.pressure <= MAX_PRESSURE_RATIO * self.normal_stiffness,
            "pressure",
            self.pressure,
            format!(
                "≤ {MAX_PRESSURE_RATIO} normal_stiffness = {:e} N/m: p/k_n = {:.3} would make overlaps of about {:.0} % \
                 of a grain diameter",
                MAX_PRESSURE_RATIO * self.normal_stiffness,
                self.pressure / self.normal_stiffness,
                100.0 * self.pressure / self.normal_stiffness
            ),
        )?;
        check(
            nonneg(self.stiffness_ratio) && self.stiffness_ratio <= 1.0,
            "stiffness_ratio",
            self.stiffness_ratio,
            "0 to 1 (k_t ≤ k_n: the time step is derived from k_n)",
        )?;
        check(nonneg(self.normal_damping), "normal_damping", self.normal_damping, "≥ 0 (1/s)")?;
        check(nonneg(self.damping_ratio), "damping_ratio", self.damping_ratio, "≥ 0")?;
        check(nonneg(self.background_damping), "background_damping", self.background_damping, "≥ 0 (1/s)")?;
        check(nonneg(self.settle_damping), "settle_damping", self.settle_damping, "≥ 0 (1/s)")?;
        check(
            pos(self.wall_layer) && self.wall_layer < 0.25 * self.height,
            "wall_layer",
            self.wall_layer,
            "in (0, height/4) diameters",
        )?;
        check(
            self.settle_velocity.is_finite() && self.settle_velocity > 0.0,
            "settle_velocity",
            self.settle_velocity,
            "positive",
        )?;
        check(pos(self.profile_increment), "profile_increment", self.profile_increment, "positive (strain)")?;
        check(self.layers >= 1 && self.layers <= 10_000, "layers", self.layers, "1 to 10000")?;
        check(
            pos(self.settle_stress_tolerance) && self.settle_stress_tolerance <= 1.0,
            "settle_stress_tolerance",
            self.settle_stress_tolerance,
            "in (0, 1] (dimensionless)",
        )?;
        if let Some([low, high]) = self.track_band {
            let ok = low.is_finite() && high.is_finite() && 0.0 <= low && low < high && high <= 1.0;
            check(ok, "track_band", format!("[{low}, {high}]"), "[low, high] with 0 ≤ low < high ≤ 1")?;
        }
        if let Some(m) = self.settle_friction {
            check(nonneg(m) && m <= 10.0, "settle_friction", m, "0 to 10")?;
        }
        validate_recording(self)?;
        Ok(())
    }

    /// Whether the run can be the quasi-static experiment it is meant to be, on grains of
    /// scale `g` ([`GrainScale::of_packing`], or [`GrainScale::estimate`] before a sample
    /// is generated). Refused, with the computed numbers:
    ///
    /// * Δt above the stability bound t_c/5 ([`MAX_DT_FRACTION`]), t_c = π √(m_eff/k_n)
    ///   with m_eff half the lightest grain's mass (as Δt is derived, see
    ///   [`crate::simulation::critical_time`]);
    /// * a damping rate ν with ν Δt > [`MAX_DAMPING_STEP`];
    /// * a wall displacement per step v Δt above [`MAX_WALL_STEP`] d, i.e. a strain per step
    ///   v Δt/h above 0.01 d/h;
    /// * an inertial number I = (v/h) d √(ρ/p) above [`MAX_INERTIAL_NUMBER`].
    ///
    /// Warned about (the returned messages): I above [`WARN_INERTIAL_NUMBER`], a sampling
    /// interval `every` longer than the run, a run of more than [`WARN_STEPS`] steps.
    pub fn check_physics(&self, g: &GrainScale) -> Result<Vec<String>, Implausible> {
        let refuse = |key, message| Err(Implausible { key, message });
        let of = if g.estimated { "a grain of the mean diameter" } else { "the lightest grain" };
        let t_c = std::f64::consts::PI * (0.5 * g.lightest_mass / self.normal_stiffness).sqrt();
        let bound = MAX_DT_FRACTION * t_c;
        let dt = self.dt.unwrap_or(self.dt_fraction * t_c);
        if let Some(given) = self.dt
            && !(given <= bound)
        {
            return refuse(
                "dt",
                format!(
                    "dt = {given:e} s is above the stability bound t_c/5 = {bound:.3e} s: the collision time \
                         t_c = π √(m_eff/k_n) = {t_c:.3e} s for {of} (m = {:.3e} kg, m_eff = m/2, k_n = {:e} N/m); \
                         give dt ≤ {bound:.3e} s, or leave dt out for dt_fraction × t_c = {:.3e} s",
                    g.lightest_mass,
                    self.normal_stiffness,
                    self.dt_fraction * t_c
                ),
            );
        }
        for (key, nu) in [
            ("normal_damping", self.normal_damping),
            ("damping_ratio", self.damping_ratio * self.normal_damping),
            ("background_damping", self.background_damping),
            ("settle_damping", self.settle_damping),
        ] {
            if !(nu * dt <= MAX_DAMPING_STEP) {
                return refuse(
                    key,
                    format!(
                        "{key} gives a damping rate ν = {nu:e} 1/s with ν Δt = {:.3} at Δt = {dt:.3e} s; must be \
                         ≤ {MAX_DAMPING_STEP} (ν ≤ {:.3e} 1/s)",
                        nu * dt,
                        MAX_DAMPING_STEP / dt
                    ),
                );
            }
        }
        let d = g.diameter;
        let h = g.height;
        let rate = self.velocity / h;
        let inertial = rate * d * (g.density / self.pressure).sqrt();
        let about = format!(
            "inertial number I = γ̇ d √(ρ/p) = {inertial:.3e} (γ̇ = v/h = {rate:.3e} 1/s with h = {:.3e} m{}, \
             d = {d:e} m, ρ = {} kg/m², p = {:e} N/m)",
            h,
            if g.estimated { " estimated" } else { "" },
            g.density,
            self.pressure
        );
        if !(inertial <= MAX_INERTIAL_NUMBER) {
            return refuse(
                "velocity",
                format!(
                    "velocity = {:e} m/s is far from quasi-static: {about}; must be ≤ {MAX_INERTIAL_NUMBER}, \
                     v ≤ {:.3e} m/s",
                    self.velocity,
                    self.velocity * MAX_INERTIAL_NUMBER / inertial
                ),
            );
        }
        let step = self.velocity * dt;
        if !(step <= MAX_WALL_STEP * d) {
            return refuse(
                "velocity",
                format!(
                    "velocity = {:e} m/s moves the walls {:.3e} grain diameters per time step (v Δt/d with Δt = \
                     {dt:.3e} s; strain per step v Δt/h = {:.3e}); must be ≤ {MAX_WALL_STEP} d per step, \
                     v ≤ {:.3e} m/s",
                    self.velocity,
                    step / d,
                    step / h,
                    MAX_WALL_STEP * d / dt
                ),
            );
        }
        let mut warnings = Vec::new();
        if inertial > WARN_INERTIAL_NUMBER {
            warnings.push(format!(
                "velocity = {:e} m/s is not quasi-static: {about} > {WARN_INERTIAL_NUMBER} (the paper's runs: I ≈ 2e-3)",
                self.velocity
            ));
        }
        let steps = self.strain * h / step;
        if self.every > 0 && self.every as f64 > steps {
            warnings.push(format!(
                "every = {} is longer than the whole shear phase (about {steps:.0} steps): no sample will be taken",
                self.every
            ));
        }
        if steps > WARN_STEPS {
            warnings.push(format!(
                "strain = {} at velocity = {:e} m/s takes about {steps:.2e} time steps of {dt:.3e} s",
                self.strain, self.velocity
            ));
        }
        Ok(warnings)
    }

    /// Friction during settling: `settle_friction`, or the working `friction` when absent.
    pub fn settling_friction(&self) -> f64 {
        self.settle_friction.unwrap_or(self.friction)
    }

    /// The contact material of the shear phase.
    pub fn material(&self) -> Material {
        Material {
            normal_stiffness: self.normal_stiffness,
            tangential_stiffness: self.stiffness_ratio * self.normal_stiffness,
            normal_damping: self.normal_damping,
            tangential_damping: self.damping_ratio * self.normal_damping,
            friction: self.friction,
            density: self.density,
        }
    }

    /// The configuration as TOML (every key written out).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# could not serialise the configuration: {e}\n"))
    }

    /// The configuration as run on `packing`: when the grains come from a packing file the
    /// sample keys (`particles`, `aspect`, `orientation`, `seed`, `diameter`, `density`) are
    /// replaced by that packing's, so `config.toml` describes the grains actually sheared
    /// (the run reads them from the packing, not from these keys).
    pub fn describing(&self, packing: &Packing) -> ShearConfig {
        let mut c = self.clone();
        if c.packing.is_some() {
            c.particles = packing.grains.len();
            c.seed = packing.seed;
            c.diameter = packing.mean_diameter;
            c.density = packing.density;
            if let Some(p) = &packing.preparation {
                c.aspect = p.aspect;
                c.orientation = p.orientation.clone();
                c.spread = Some(p.spread);
                c.agitation = p.agitation.unwrap_or(0.0);
                c.hold_rotations = p.hold_rotations;
                c.affine_approach = p.affine_until.is_some();
            }
        }
        c
    }

    /// [`Self::to_toml`] of [`Self::describing`] `packing`, headed by a comment saying which
    /// keys came from the packing file.
    pub fn to_toml_for(&self, packing: &Packing) -> String {
        self.describing(packing).to_toml_described()
    }

    /// The text of `config.toml` for a configuration that already describes its packing
    /// ([`Self::describing`]): [`Self::to_toml`], headed by a comment when the grains came
    /// from a packing file.
    pub fn to_toml_described(&self) -> String {
        let body = self.to_toml();
        match &self.packing {
            Some(path) => format!(
                "# Grains from {}: particles, aspect, orientation, seed, spread, agitation, hold_rotations, \
                 affine_approach, diameter and density are that packing's;\n\
                 # width and height only shape generated samples.\n{body}",
                path.display()
            ),
            None => body,
        }
    }
}

/// Check the recording keys of a shear configuration (`rrd_colour`, `rrd_forces`, and `rrd`
/// in a build without the `rerun` feature).
fn validate_recording(config: &ShearConfig) -> Result<(), ConfigError> {
    let err = |key, value: String, allowed: &str| Err(ConfigError { key, value, allowed: allowed.into() });
    if let Some(p) = &config.rrd
        && !crate::record::RRD_AVAILABLE
    {
        return err("rrd", p.display().to_string(), "absent: this build has no `rerun` feature");
    }
    if config.rrd_colour.parse::<crate::record::ColourBy>().is_err() {
        return err("rrd_colour", config.rrd_colour.clone(), crate::record::ColourBy::ALLOWED);
    }
    if config.rrd_forces.parse::<crate::record::ForceFilter>().is_err() {
        return err("rrd_forces", config.rrd_forces.clone(), crate::record::ForceFilter::ALLOWED);
    }
    Ok(())
}
