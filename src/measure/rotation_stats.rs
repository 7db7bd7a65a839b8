//! Accumulated grain rotation: its mean over grains and its probability density (PDF).
//!
//! The accumulated rotation of a grain is `θ(t) − θ_ref` in **rad** (counter-clockwise
//! positive), never wrapped: [`crate::components::Angle`] is itself never wrapped, so a grain
//! that turned twice clockwise has −4π. Both the signed mean and the mean magnitude are
//! reported: in simple shear most grains turn the same way (the sign of the vorticity), and
//! the paper's curves are magnitudes. The PDF is of the signed values as given; pass
//! magnitudes to get the PDF of `|θ − θ_ref|`. One complete rotation is 2π rad.

use super::histogram::Histogram;

/// Mean accumulated rotation over grains.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RotationSummary {
    /// Mean of `θ − θ_ref`, rad.
    pub mean: f64,
    /// Mean of `|θ − θ_ref|`, rad.
    pub mean_abs: f64,
    /// Root mean square of `θ − θ_ref`, rad.
    pub rms: f64,
    /// Number of grains.
    pub grains: usize,
}

/// Accumulated rotations `angles[g] − reference[g]`, rad (pairs beyond the shorter list ignored).
pub fn accumulated_rotations(angles: &[f64], reference: &[f64]) -> Vec<f64> {
    angles.iter().zip(reference).map(|(a, r)| a - r).collect()
}

/// Mean, mean magnitude and RMS of accumulated rotations (rad), summed in the given order;
/// all zero for no grains.
pub fn rotation_summary(rotations: &[f64]) -> RotationSummary {
    let n = rotations.len();
    if n == 0 {
        return RotationSummary::default();
    }
    let (mut s, mut a, mut q) = (0.0, 0.0, 0.0);
    for r in rotations {
        s += r;
        a += r.abs();
        q += r * r;
    }
    let k = n as f64;
    RotationSummary { mean: s / k, mean_abs: a / k, rms: (q / k).sqrt(), grains: n }
}

/// The PDF of accumulated rotation (rad) on `bins` equal bins over `range` (rad), or over
/// `[min, max]` of the data when `range` is `None` (so nothing falls outside). Density in
/// 1/rad, `Σ density · width = 1` (see [`super::histogram`] for the bin conventions).
pub fn rotation_pdf(rotations: &[f64], bins: usize, range: Option<(f64, f64)>) -> Histogram {
    let (lo, hi) = range.unwrap_or_else(|| {
        let finite = rotations.iter().copied().filter(|r| r.is_finite());
        let lo = finite.clone().fold(f64::INFINITY, f64::min);
        let hi = finite.fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() { (lo, hi) } else { (0.0, 1.0) }
    });
    let mut h = Histogram::new(bins, lo, hi);
    h.extend(rotations.iter().copied());
    h
}
