//! The shear run's recordings: which writers its configuration asks for ([`request`]), the
//! time series they plot ([`series_lines`]) and the check of the recording keys
//! ([`validate`]). The writers themselves are [`crate::record`]'s.

use bevy_ecs::prelude::*;

use super::config::{ConfigError, ShearConfig};
use crate::record::{ColourBy, ForceFilter, RRD_AVAILABLE, RecordRequest, SeriesLine, frame_interval};

/// The series a shear recording plots: `series.csv` column, entity path, label.
pub fn series_lines() -> Vec<SeriesLine> {
    [
        ("friction", "series/friction", "F_s/F_n"),
        ("void_ratio", "series/void_ratio", "void ratio e"),
        ("coordination", "series/coordination", "coordination C_m"),
        ("theta_fabric", "series/angles/theta_fabric", "θ_F (deg)"),
        ("theta_inertia", "series/angles/theta_inertia", "θ_I (deg)"),
        ("theta_stress", "series/angles/theta_stress", "θ_σ (deg)"),
        ("mean_rotation", "series/mean_rotation", "mean rotation (rad)"),
        ("kinetic_energy", "series/kinetic_energy", "kinetic energy (J)"),
    ]
    .iter()
    .map(|(c, p, l)| SeriesLine::new(c, p, l))
    .collect()
}

/// The recordings of `config` for a shear phase of `total` steps sampled every
/// `sample_every`: frames every [`frame_interval`] of `config.rrd_every`.
pub fn request(config: &ShearConfig, world: &mut World, total: u64, sample_every: u64) -> RecordRequest {
    let grains = world.query::<&crate::components::ParticleId>().iter(world).count();
    RecordRequest {
        rrd: config.rrd.clone(),
        vtk: config.vtk.clone(),
        every: frame_interval(config.rrd_every, total, sample_every),
        colour: config.rrd_colour.parse().unwrap_or_default(),
        forces: config.rrd_forces.parse().unwrap_or_default(),
        recording_name: format!(
            "polydem shear: {grains} grains, λ = {}, {}, seed {}",
            config.aspect, config.orientation, config.seed
        ),
        series: series_lines(),
    }
}

/// Check the recording keys of a shear configuration (`rrd_colour`, `rrd_forces`, and `rrd`
/// in a build without the `rerun` feature).
pub fn validate(config: &ShearConfig) -> Result<(), ConfigError> {
    let err = |key, value: String, allowed: &str| Err(ConfigError { key, value, allowed: allowed.into() });
    if let Some(p) = &config.rrd
        && !RRD_AVAILABLE
    {
        return err("rrd", p.display().to_string(), "absent: this build has no `rerun` feature");
    }
    if config.rrd_colour.parse::<ColourBy>().is_err() {
        return err("rrd_colour", config.rrd_colour.clone(), ColourBy::ALLOWED);
    }
    if config.rrd_forces.parse::<ForceFilter>().is_err() {
        return err("rrd_forces", config.rrd_forces.clone(), ForceFilter::ALLOWED);
    }
    Ok(())
}
