//! Per-layer profiles of the shear cell, sampled with the series: 20 layers (`layers`)
//! between the wall layers' current centroid lines (so they follow the walls as the cell
//! dilates), the quantities of [`crate::measure::layers`], written to `layers.csv` one row per
//! (sample, layer): `step,strain,layer,y_rel,y,grains,v_x,temperature,spin,void_ratio,`
//! `coordination,theta_fabric,fabric_anisotropy,theta_orientation,orientation_anisotropy`
//! (SI: m, m/s, m²/s², rad/s, degrees).
//!
//! [`measure_layers`] runs in `StepSet::Measure` after the micro measurements (it reads
//! [`GrainMicro`]) and writes [`LayerSeries`]; no I/O there.

use bevy_ecs::prelude::*;
use rayon::prelude::*;
use std::io::Write;

use super::measure::{ShearGeometry, layer_heights};
use crate::measure::layers::{LayerGrain, LayerSample, layer_profiles, strip_area_with};
use crate::measure::localisation::Layers;
use crate::measure::{GrainMicro, orientation_tensor};
use crate::prelude::*;

/// The latest per-layer profiles and the absolute heights of the layer centres.
#[derive(Resource, Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LayerSeries {
    /// Number of layers.
    pub layers: usize,
    /// Layer centre heights, m (current walls).
    pub y: Vec<f64>,
    /// Profiles of the latest sample, bottom to top.
    pub samples: Vec<LayerSample>,
}

/// The measurement system (module docs).
#[allow(clippy::too_many_arguments)]
pub fn measure_layers(
    geometry: Res<ShearGeometry>,
    table: Res<GrainTable>,
    micro: Option<Res<GrainMicro>>,
    members: Query<(&WallMember, &Position)>,
    grains: Query<(&ParticleId, &Position, &Velocity, &AngularVelocity), Without<WallMember>>,
    mut out: ResMut<LayerSeries>,
) {
    let Some(micro) = micro else { return };
    let positions: Vec<(Entity, glam::DVec2)> = members.iter().map(|(m, x)| (m.0, x.0)).collect();
    let (yb, yt) = layer_heights(&geometry, &positions);
    let layers = Layers::new(out.layers.max(1), yb, yt);
    // Exact solid area per layer, all grains (wall grains are solid too).
    let dy = layers.height() / layers.n as f64;
    let mut solid = vec![0.0; layers.n];
    if dy > 0.0 {
        // In id order: the storage order of a resumed run is not the straight run's, and the
        // sums must not depend on it.
        let mut by_id: Vec<usize> = (0..table.len()).collect();
        by_id.sort_unstable_by_key(|&k| table.id[k]);
        // Each grain's pieces in parallel, collected in id order and summed in that order.
        let pieces: Vec<(usize, f64)> = by_id
            .par_iter()
            .map_init(
                || [Vec::new(), Vec::new()],
                |scratch, &k| {
                    let (lo, hi) = (table.aabb_min[k].y, table.aabb_max[k].y);
                    let (a, b) = (((lo - yb) / dy).floor(), ((hi - yb) / dy).floor());
                    if b < 0.0 || a >= layers.n as f64 {
                        return Vec::new();
                    }
                    (a.max(0.0) as usize..=(b as usize).min(layers.n - 1))
                        .map(|l| {
                            let y0 = yb + l as f64 * dy;
                            (l, strip_area_with(table.polygon(k), y0, y0 + dy, scratch))
                        })
                        .collect::<Vec<_>>()
                },
            )
            .flatten_iter()
            .collect();
        for (l, area) in pieces {
            solid[l] += area;
        }
    }
    // The grains' state in id order, matched to the micro rows (also in id order).
    let mut state: Vec<(u32, f64, glam::DVec2, f64)> =
        grains.iter().map(|(id, x, v, w)| (id.0, x.0.y, v.0, w.0)).collect();
    state.sort_unstable_by_key(|s| s.0);
    let data: Vec<LayerGrain> = (0..micro.id.len())
        .filter_map(|r| {
            let at = state.binary_search_by_key(&micro.id[r].0, |s| s.0).ok()?;
            let (_, y, velocity, spin) = state[at];
            Some(LayerGrain {
                y,
                velocity,
                spin,
                contacts: micro.fabric[r].contacts as f64,
                fabric: micro.fabric[r].tensor,
                orientation: orientation_tensor(&micro.inertia[r]),
            })
        })
        .collect();
    out.samples = layer_profiles(&layers, geometry.width, &data, &solid);
    out.y = (0..layers.n).map(|k| yb + (k as f64 + 0.5) * dy).collect();
}

/// The columns of `layers.csv` with their units (one row per sample and layer).
pub const LAYER_COLUMNS: [(&str, &str); 15] = [
    ("step", "steps completed at the sample"),
    ("strain", "γ of the sample"),
    ("layer", "layer index, 0 at the bottom"),
    ("y_rel", "relative height of the layer centre, 0 to 1 between the wall layers' centroid lines"),
    ("y", "m, layer centre"),
    ("grains", "free grains whose centroid is in the layer"),
    ("v_x", "m/s, mean x velocity"),
    ("temperature", "m²/s², granular temperature ½⟨|v − v̄|²⟩"),
    ("spin", "rad/s, mean angular velocity"),
    ("void_ratio", "void ratio of the layer's strip"),
    ("coordination", "mean contacts per grain of the layer"),
    ("theta_fabric", "degrees, major direction of the layer's mean fabric"),
    ("fabric_anisotropy", "(F_1 − F_2)/(F_1 + F_2) of the layer's mean fabric"),
    ("theta_orientation", "degrees, major (long-axis) direction of the mean orientation tensor"),
    ("orientation_anisotropy", "(J_1 − J_2)/(J_1 + J_2) of the mean orientation tensor"),
];

/// Writes `layers.csv` (module docs).
pub struct LayersWriter {
    out: std::io::BufWriter<std::fs::File>,
}

impl LayersWriter {
    /// Create the file with its header.
    pub fn create(path: &std::path::Path) -> std::io::Result<Self> {
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(out, "{}", LAYER_COLUMNS.map(|(name, _)| name).join(","))?;
        Ok(Self { out })
    }

    /// Append the layers of one sample and flush.
    pub fn push(&mut self, step: u64, strain: f64, s: &LayerSeries) -> std::io::Result<()> {
        for (k, l) in s.samples.iter().enumerate() {
            writeln!(
                self.out,
                "{step},{strain:e},{k},{:e},{:e},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                l.y_rel,
                s.y.get(k).copied().unwrap_or(f64::NAN),
                l.grains,
                l.v_x,
                l.temperature,
                l.spin,
                l.void_ratio,
                l.coordination,
                l.theta_fabric,
                l.fabric_anisotropy,
                l.theta_orientation,
                l.orientation_anisotropy
            )?;
        }
        self.out.flush()
    }
}
