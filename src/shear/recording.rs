//! The shear run's recordings: which writers its configuration asks for ([`request`]) and
//! the time series they plot ([`series_lines`]). The writers themselves are
//! [`crate::record`]'s; the recording keys are checked with the rest of the configuration.

use bevy_ecs::prelude::*;

use super::config::ShearConfig;
use crate::record::{RecordRequest, SeriesLine, frame_interval};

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
