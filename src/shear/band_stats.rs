//! The shear band increment by increment: where it is and how wide, and how much it wanders
//! over the steady window (`summary.json` → `band_statistics`).
//!
//! Two estimators, independent of each other:
//!
//! * **rotation**: for each completed strain increment of the rotation profile
//!   ([`crate::measure::RotationProfile::bands`]), the band of that increment's own mean
//!   `|Δθ|/Δγ` per layer, at 80 % of its peak;
//! * **shear rate**: for each whole unit of strain `[k, k + 1)` inside the steady window, the
//!   layer-mean `v_x` of `layers.csv` averaged over the samples in it, its shear rate
//!   `|∂v̄_x/∂y|` at the layer centres (central differences, one-sided at the two end layers),
//!   and the band at 80 % of its peak. This uses no rotation. On the campaign's iso run
//!   (γ 10–35) it gives a width of 0.179 ± 0.070 h per increment, the physics review's
//!   0.18 ± 0.07 (its §2, estimator b).
//!
//! For each: the band's centre (the midpoint of its edges) and width, in units of h (relative
//! heights between the wall layers' centroid lines), per increment, and their means and
//! standard deviations (the SD of the centre is the wandering).

use serde::Serialize;

use super::layers::LayerSeries;
use crate::measure::{BandWidth, band_width};

/// Centre and width of the band in one increment, fractions of h.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct IncrementBand {
    /// Strain at the start of the increment (`None`: not known, for the rotation estimator).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub strain: Option<f64>,
    /// Midpoint of the edges.
    pub centre: f64,
    /// Upper minus lower edge.
    pub width: f64,
}

impl IncrementBand {
    fn of(b: &BandWidth, strain: Option<f64>) -> Self {
        Self { strain, centre: 0.5 * (b.lower + b.upper), width: b.width }
    }
}

/// One estimator's increments with their means and sample standard deviations.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BandStatistics {
    /// Increments with a band.
    pub increments: usize,
    /// Mean centre, fraction of h.
    pub centre_mean: Option<f64>,
    /// Standard deviation of the centre (the wandering), fraction of h.
    pub centre_sd: Option<f64>,
    /// Mean width, fraction of h.
    pub width_mean: Option<f64>,
    /// Standard deviation of the width, fraction of h.
    pub width_sd: Option<f64>,
    /// Each increment.
    pub per_increment: Vec<IncrementBand>,
}

/// Mean and sample standard deviation (`None` for fewer than 1 and 2 values).
fn mean_sd(v: &[f64]) -> (Option<f64>, Option<f64>) {
    let n = v.len() as f64;
    if v.is_empty() {
        return (None, None);
    }
    let m = v.iter().sum::<f64>() / n;
    let sd = (v.len() > 1).then(|| (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0)).sqrt());
    (Some(m), sd)
}

impl BandStatistics {
    /// The statistics of `bands`.
    pub fn of(bands: Vec<IncrementBand>) -> Self {
        let (centre_mean, centre_sd) = mean_sd(&bands.iter().map(|b| b.centre).collect::<Vec<_>>());
        let (width_mean, width_sd) = mean_sd(&bands.iter().map(|b| b.width).collect::<Vec<_>>());
        Self { increments: bands.len(), centre_mean, centre_sd, width_mean, width_sd, per_increment: bands }
    }
}

/// The rotation estimator from the profile's per-increment bands.
pub fn from_rotation(bands: &[BandWidth]) -> BandStatistics {
    BandStatistics::of(bands.iter().map(|b| IncrementBand::of(b, None)).collect())
}

/// The shear-rate estimator from the layer profiles `(strain, profiles)` of the samples, over
/// the whole units of strain in `[steady_from, end]`.
pub fn from_shear_rate(layers: &[(f64, LayerSeries)], steady_from: f64, end: f64) -> BandStatistics {
    let mut bands = Vec::new();
    let mut k = steady_from.ceil();
    while k + 1.0 <= end + 1e-9 {
        let inside: Vec<&LayerSeries> =
            layers.iter().filter(|(g, _)| *g >= k && *g < k + 1.0).map(|(_, l)| l).collect();
        let n = inside.first().map_or(0, |l| l.samples.len());
        if n >= 3 && inside.iter().all(|l| l.samples.len() == n) {
            let mut v = vec![0.0; n];
            for l in &inside {
                l.samples.iter().enumerate().for_each(|(i, s)| v[i] += s.v_x / inside.len() as f64);
            }
            let y: Vec<f64> = inside[0].samples.iter().map(|s| s.y_rel).collect();
            let rate: Vec<f64> = (0..n)
                .map(|i| {
                    let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                    ((v[b] - v[a]) / (y[b] - y[a])).abs()
                })
                .collect();
            if let Some(b) = band_width(&y, &rate, 0.8, (0.0, 1.0)) {
                bands.push(IncrementBand::of(&b, Some(k)));
            }
        }
        k += 1.0;
    }
    BandStatistics::of(bands)
}
