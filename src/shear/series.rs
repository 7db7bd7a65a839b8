//! The sampled series: `series.csv` (written row by row, flushed, so an interrupted run
//! keeps what it computed) and the steady-state statistics of `summary.json`.
//!
//! Steady-state means are taken over the samples with `strain ≥ steady_from`. Samples are
//! correlated in time, so the standard error comes from block averaging: the window is
//! cut into [`BLOCKS`] consecutive blocks of equal length and the error of the mean is
//! `sqrt(Σ_k (b_k − b̄)² / (B(B − 1)))` over the block means `b_k` (B = [`BLOCKS`]).
//! Angles (`theta_*`, axial, in [0°, 180°)) are averaged as axes: the mean of the doubled
//! angle on the circle, halved, so that 179° and 1° average to 0°, not 90°; their block
//! means are unwrapped around the mean before the error is taken.

use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;

use super::measure::MacroSample;
use crate::measure::{Anisotropy, MicroTensors, Tensor2, orientation_tensor};

/// Number of blocks of the block-averaged standard error.
pub const BLOCKS: usize = 10;

/// Number of columns.
pub const N_COLUMNS: usize = 45;

/// Column names of `series.csv`, in order, with their units. The first 23 are the
/// interface's; the rest are extras. The anisotropy columns and their sign convention are
/// defined in [`crate::measure::anisotropy`].
pub const COLUMNS: [(&str, &str); N_COLUMNS] = [
    ("step", "steps completed"),
    ("time", "s"),
    ("strain", "γ = D_x/h₀"),
    ("shear_force", "N, grains on the top wall, −F_x"),
    ("normal_force", "N, grains on the top wall, F_y"),
    ("friction", "F_s/F_n with the imposed F_n"),
    ("void_ratio", "e = V_T/V_S − 1"),
    ("coordination", "C_m = tr F, contacts per free grain, all free grains (rattlers included)"),
    ("fabric_xx", "mean fabric of unit branch directions"),
    ("fabric_xy", "mean fabric"),
    ("fabric_yy", "mean fabric"),
    ("theta_fabric", "degrees, major principal direction of the fabric"),
    ("inertia_xx", "kg·m², mean grain inertia tensor"),
    ("inertia_xy", "kg·m²"),
    ("inertia_yy", "kg·m²"),
    ("theta_inertia", "degrees, long axis of the mean inertia tensor"),
    ("stress_xx", "N/m"),
    ("stress_xy", "N/m"),
    ("stress_yx", "N/m"),
    ("stress_yy", "N/m"),
    ("theta_stress", "degrees, major principal direction of the symmetric stress"),
    ("mean_rotation", "rad, mean accumulated rotation since shear began"),
    ("kinetic_energy", "J, free grains"),
    ("shear_force_bottom", "N, grains on the bottom wall, +F_x"),
    ("height", "m, between the wall layers' centroid lines"),
    ("rattlers", "share of free grains with < 2 contacts"),
    ("damping_share", "background-damping share of F_s"),
    ("fabric_deviator", "F_yy − F_xx"),
    ("fabric_quotient", "F_xx/F_yy"),
    ("inertia_deviator", "I_yy − I_xx, kg·m²"),
    ("inertia_quotient", "I_xx/I_yy"),
    ("coordination_no_rattlers", "contacts per free grain with ≥ 2 contacts"),
    ("stress_height", "m, h_σ between the wall layers' inner contact surfaces; σ is over V = L h_σ"),
    ("fabric_norm_deviator", "(F_yy − F_xx)/C_m"),
    ("fabric_principal_quotient", "F_M/F_m, principal values"),
    ("inertia_norm_deviator", "(I_yy − I_xx)/tr I"),
    ("inertia_principal_quotient", "I_M/I_m, principal values"),
    ("orientation_norm_deviator", "(J_yy − J_xx)/tr J, J = tr(I)δ − I (long axis major)"),
    ("orientation_quotient", "J_xx/J_yy"),
    ("orientation_principal_quotient", "J_M/J_m (= I_M/I_m)"),
    ("fabric_raw_xx", "m², length-weighted fabric (1/N_p) Σ_p Σ_c l_i l_j"),
    ("fabric_raw_xy", "m²"),
    ("fabric_raw_yy", "m²"),
    ("theta_fabric_raw", "degrees, major principal direction of the length-weighted fabric"),
    ("stress_ratio", "σ_xx/σ_yy"),
];

/// One row of the series.
pub type Row = [f64; N_COLUMNS];

/// The row of one sample.
pub fn row(m: &MacroSample, micro: &MicroTensors) -> Row {
    let f = &micro.fabric.tensor;
    let i = &micro.inertia.tensor;
    let s = Tensor2::new(m.stress[0], m.stress[1], m.stress[2], m.stress[3]);
    let (af, ai) = (Anisotropy::of(f), Anisotropy::of(i));
    let aj = Anisotropy::of(&orientation_tensor(i));
    let raw = &micro.fabric_raw;
    [
        m.step as f64,
        m.time,
        m.strain,
        m.shear_force,
        m.normal_force,
        m.friction,
        m.void_ratio,
        micro.fabric.coordination,
        f.xx,
        f.xy,
        f.yy,
        micro.theta_fabric,
        i.xx,
        i.xy,
        i.yy,
        micro.inertia.theta_deg,
        s.xx,
        s.xy,
        s.yx,
        s.yy,
        s.major_direction_deg(),
        micro.rotation.mean,
        m.kinetic_energy,
        m.shear_force_bottom,
        m.height,
        m.rattlers,
        m.damping_share,
        f.deviator(),
        f.quotient(),
        i.deviator(),
        i.quotient(),
        m.coordination_no_rattlers,
        m.stress_height,
        af.normalised_deviator,
        af.principal_quotient,
        ai.normalised_deviator,
        ai.principal_quotient,
        aj.normalised_deviator,
        aj.quotient,
        aj.principal_quotient,
        raw.xx,
        raw.xy,
        raw.yy,
        raw.major_direction_deg(),
        s.xx / s.yy,
    ]
}

/// Writes `series.csv` row by row.
pub struct SeriesWriter {
    out: std::io::BufWriter<std::fs::File>,
}

impl SeriesWriter {
    /// Create the file and write the header.
    pub fn create(path: &std::path::Path) -> std::io::Result<Self> {
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        let header: Vec<&str> = COLUMNS.iter().map(|c| c.0).collect();
        writeln!(out, "{}", header.join(","))?;
        out.flush()?;
        Ok(Self { out })
    }

    /// Append one row and flush.
    pub fn push(&mut self, r: &Row) -> std::io::Result<()> {
        let mut line = format!("{}", r[0] as u64);
        for x in &r[1..] {
            line.push_str(&format!(",{x:.10e}"));
        }
        writeln!(self.out, "{line}")?;
        self.out.flush()
    }
}

/// Mean and block-averaged standard error of one column over the steady window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MeanError {
    /// Mean.
    pub mean: f64,
    /// Standard error of the mean (block averaging); NaN with fewer samples than blocks.
    pub error: f64,
    /// Samples in the window.
    pub samples: usize,
}

fn block_error(x: &[f64]) -> f64 {
    let size = x.len() / BLOCKS;
    let blocks: Vec<f64> = (0..BLOCKS).map(|b| x[b * size..(b + 1) * size].iter().sum::<f64>() / size as f64).collect();
    let bm = blocks.iter().sum::<f64>() / BLOCKS as f64;
    (blocks.iter().map(|b| (b - bm).powi(2)).sum::<f64>() / (BLOCKS * (BLOCKS - 1)) as f64).sqrt()
}

/// Mean and block standard error of `x`.
pub fn mean_error(x: &[f64]) -> MeanError {
    let n = x.len();
    let mean = if n > 0 { x.iter().sum::<f64>() / n as f64 } else { f64::NAN };
    let error = if n < BLOCKS { f64::NAN } else { block_error(x) };
    MeanError { mean, error, samples: n }
}

/// Axial mean (degrees in [0, 180)) and block error of angles in degrees.
pub fn axial_mean_error(x: &[f64]) -> MeanError {
    let n = x.len();
    let (s, c) = x.iter().fold((0.0, 0.0), |(s, c), a| {
        let t = (2.0 * a).to_radians();
        (s + t.sin(), c + t.cos())
    });
    let mean = (0.5 * s.atan2(c).to_degrees()).rem_euclid(180.0);
    // Unwrap each angle to within ±90° of the mean, then the ordinary block error.
    let unwrapped: Vec<f64> = x.iter().map(|a| mean + (a - mean + 90.0).rem_euclid(180.0) - 90.0).collect();
    let error = if n < BLOCKS { f64::NAN } else { block_error(&unwrapped) };
    MeanError { mean: if n > 0 { mean } else { f64::NAN }, error, samples: n }
}

/// Steady-state statistics of every column (except step and time) over `strain ≥ from`.
pub fn steady_state(rows: &[Row], from: f64) -> BTreeMap<String, MeanError> {
    let window: Vec<&Row> = rows.iter().filter(|r| r[2] >= from).collect();
    COLUMNS
        .iter()
        .enumerate()
        .skip(2)
        .map(|(k, (name, _))| {
            let col: Vec<f64> = window.iter().map(|r| r[k]).collect();
            let stat = if name.starts_with("theta_") { axial_mean_error(&col) } else { mean_error(&col) };
            (name.to_string(), stat)
        })
        .collect()
}
