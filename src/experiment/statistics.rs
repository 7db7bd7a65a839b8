//! Steady-state statistics over any series: the mean and its block-averaged standard error.
//!
//! Samples are correlated in time, so the standard error comes from block averaging: the
//! window is cut into [`BLOCKS`] consecutive blocks of equal length and the error of the
//! mean is `sqrt(Σ_k (b_k − b̄)² / (B(B − 1)))` over the block means `b_k` (B = [`BLOCKS`]).
//! Axial columns ([`ColumnKind::Axial`], degrees in [0°, 180°)) are averaged as axes: the
//! mean of the doubled angle on the circle, halved, so that 179° and 1° average to 0°, not
//! 90°; their values are unwrapped around the mean before the error is taken.

use serde::Serialize;
use std::collections::BTreeMap;

use super::series::{Column, ColumnKind};

/// Number of blocks of the block-averaged standard error.
pub const BLOCKS: usize = 10;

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

/// Statistics of every averaged column (kinds [`ColumnKind::Value`] and
/// [`ColumnKind::Axial`]) over the rows whose column `window` is at least `from`.
pub fn steady_state<R: AsRef<[f64]>>(
    columns: &[Column],
    rows: &[R],
    window: usize,
    from: f64,
) -> BTreeMap<String, MeanError> {
    let inside: Vec<&[f64]> = rows.iter().map(|r| r.as_ref()).filter(|r| r[window] >= from).collect();
    columns
        .iter()
        .enumerate()
        .filter(|(_, c)| matches!(c.kind, ColumnKind::Value | ColumnKind::Axial))
        .map(|(k, c)| {
            let col: Vec<f64> = inside.iter().map(|r| r[k]).collect();
            let stat = if c.kind == ColumnKind::Axial { axial_mean_error(&col) } else { mean_error(&col) };
            (c.name.clone(), stat)
        })
        .collect()
}
