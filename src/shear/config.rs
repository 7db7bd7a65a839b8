//! Configuration of a shear run: every knob with its unit and default. The same keys are
//! the TOML file's and the command line's (`--strain` ↔ `strain = …`); flags override the
//! file, and the resolved configuration is written to `config.toml` so a run can be
//! repeated from it alone.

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
    /// Initial grain orientation: iso, H, V, HR, VR.
    pub orientation: String,
    /// Seed of the sample.
    pub seed: u64,
    /// Mean area-equivalent grain diameter d, m.
    pub diameter: f64,
    /// Areal density of the grains ρ, kg/m².
    pub density: f64,
    /// Confining stress p, N/m (2D); the normal force on the top wall is `F_n = p·L`.
    /// Default 1.6e5 N/m: p/k_n = 1e-3 (model.md).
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
    /// 0 lets it relax under the vertical load alone (σ_xx/σ_yy 0.4–0.7 before this option).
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
    /// Strain increment Δγ over which the profile's rotations are accumulated (paper: 1,
    /// the default). Only increments completed inside `[steady_from, strain]` count, so a
    /// steady window shorter than one increment gives no profile and no band width.
    pub profile_increment: f64,
    /// Start from this packing file instead of generating a sample.
    pub packing: Option<PathBuf>,
    /// Wall-clock minutes between checkpoints (`checkpoint.cbor`; fractions allowed; 0: only
    /// at the end of the run). The results do not depend on it.
    pub checkpoint_every: f64,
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
            profile_increment: 1.0,
            packing: None,
            checkpoint_every: 10.0,
            rrd: None,
            rrd_every: 0,
            rrd_colour: "rotation".into(),
            rrd_forces: "all".into(),
            vtk: None,
        }
    }
}

/// A configuration value out of its allowed range.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    /// The key.
    pub key: &'static str,
    /// The value, as given.
    pub value: String,
    /// What is allowed.
    pub allowed: &'static str,
}

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} = {} is not allowed: must be {}", self.key, self.value, self.allowed)
    }
}

impl std::error::Error for ConfigError {}

fn check(ok: bool, key: &'static str, value: impl ToString, allowed: &'static str) -> Result<(), ConfigError> {
    if ok { Ok(()) } else { Err(ConfigError { key, value: value.to_string(), allowed }) }
}

impl ShearConfig {
    /// Check every value's range; the error names the key, the value and the range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let pos = |x: f64| x.is_finite() && x > 0.0;
        check(self.particles >= 20, "particles", self.particles, "at least 20")?;
        check(pos(self.width), "width", self.width, "a positive number of mean diameters")?;
        check(pos(self.height), "height", self.height, "a positive number of mean diameters")?;
        check(self.aspect.is_finite() && self.aspect >= 1.0, "aspect", self.aspect, "≥ 1")?;
        check(
            self.orientation.parse::<Orientation>().is_ok(),
            "orientation",
            &self.orientation,
            "one of iso, H, V, HR, VR",
        )?;
        check(pos(self.diameter), "diameter", self.diameter, "positive (m)")?;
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
        check(pos(self.dt_fraction) && self.dt_fraction <= 0.5, "dt_fraction", self.dt_fraction, "in (0, 0.5]")?;
        check(
            self.checkpoint_every.is_finite() && self.checkpoint_every >= 0.0,
            "checkpoint_every",
            self.checkpoint_every,
            "≥ 0 minutes (0: only at the end)",
        )?;
        check(self.friction.is_finite() && self.friction >= 0.0, "friction", self.friction, "≥ 0")?;
        check(pos(self.normal_stiffness), "normal_stiffness", self.normal_stiffness, "positive (N/m)")?;
        check(
            self.stiffness_ratio.is_finite() && self.stiffness_ratio >= 0.0,
            "stiffness_ratio",
            self.stiffness_ratio,
            "≥ 0",
        )?;
        check(
            self.normal_damping.is_finite() && self.normal_damping >= 0.0,
            "normal_damping",
            self.normal_damping,
            "≥ 0 (1/s)",
        )?;
        check(self.damping_ratio.is_finite() && self.damping_ratio >= 0.0, "damping_ratio", self.damping_ratio, "≥ 0")?;
        check(
            self.background_damping.is_finite() && self.background_damping >= 0.0,
            "background_damping",
            self.background_damping,
            "≥ 0 (1/s)",
        )?;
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
        check(self.layers >= 1, "layers", self.layers, "at least 1")?;
        check(
            pos(self.settle_stress_tolerance),
            "settle_stress_tolerance",
            self.settle_stress_tolerance,
            "positive (dimensionless)",
        )?;
        if let Some(m) = self.settle_friction {
            check(m.is_finite() && m >= 0.0, "settle_friction", m, "≥ 0")?;
        }
        crate::record::validate(self)?;
        Ok(())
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
                "# Grains from {}: particles, aspect, orientation, seed, diameter and density are that packing's;\n\
                 # width and height only shape generated samples.\n{body}",
                path.display()
            ),
            None => body,
        }
    }
}
