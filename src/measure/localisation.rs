//! Shear localisation: horizontal layers, the per-layer rotation accumulated per unit strain
//! increment, and the shear-band width where that rotation exceeds 80 % of its maximum.
//!
//! ## Layers
//! `n` equal horizontal layers between `y_bottom` and `y_top` (m); heights are reported
//! relative, `y_rel = (y − y_bottom)/h` with `h = y_top − y_bottom`, 0 at the bottom and 1 at
//! the top as in the paper. A grain belongs to the layer of its centroid.
//!
//! ## Rotation per unit strain
//! For each strain increment Δγ (the paper uses unit increments in the steady state,
//! γ = 10 → 35) each grain's rotation over the increment Δθ (rad) is divided by Δγ and
//! credited to the layer the grain was in at the *start* of the increment. The profile is
//! the mean over all (grain, increment) entries of a layer, so every increment weighs by
//! the grains it holds. Both the signed mean and the mean of `|Δθ|/Δγ` are kept, and the
//! width is measured on both ([`RotationProfile::band_width`] on `|Δθ|`,
//! [`RotationProfile::band_width_signed`] on the signed mean turned to the sense of the net
//! rotation). The signed one is the paper's "accumulated rotation"; `|Δθ|` does not cancel
//! between grains that turn back and forth, so it depends on the increment length (a
//! librating grain adds a floor of order `1/Δγ`) and must be compared with the paper only
//! at its unit increments. Units: rad per unit strain.
//!
//! ## Shear-band width (exact definition)
//! Given layer centres `y_k` (increasing) and values `p_k`:
//! 1. the peak is the first index `m` of the maximum `P = p_m` (it must be positive), and the
//!    threshold is `t = 0.8 P` (`fraction` in general);
//! 2. going down from `m`, the first layer `k` with `p_k < t` gives the lower edge by linear
//!    interpolation between the centres `k` and `k+1`:
//!    `y_lo = y_k + (t − p_k)/(p_{k+1} − p_k) · (y_{k+1} − y_k)`; if no layer below the peak
//!    drops under `t`, the band reaches the bottom and `y_lo` = the lower bound of the domain;
//! 3. the upper edge likewise, going up from `m` (or the upper bound of the domain);
//! 4. the width is `y_hi − y_lo`: a fraction of `h` for relative heights.
//!
//! Only the connected region around the highest peak counts; a secondary region above the
//! threshold separated by a dip below it is not added.

/// `n` equal horizontal layers between `y_bottom` and `y_top` (m).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Layers {
    /// Number of layers (at least 1).
    pub n: usize,
    /// Bottom of the lowest layer, m.
    pub y_bottom: f64,
    /// Top of the highest layer, m.
    pub y_top: f64,
}

impl Layers {
    /// `n` layers (at least 1) between `y_bottom` and `y_top` (m).
    pub fn new(n: usize, y_bottom: f64, y_top: f64) -> Self {
        Self { n: n.max(1), y_bottom, y_top }
    }

    /// Height `h`, m.
    pub fn height(&self) -> f64 {
        self.y_top - self.y_bottom
    }

    /// Relative height `(y − y_bottom)/h`.
    pub fn relative(&self, y: f64) -> f64 {
        (y - self.y_bottom) / self.height()
    }

    /// The layer holding height `y` (m): `[y_bottom, y_top)` split evenly, with `y_top` itself
    /// in the top layer; `None` outside (or when `h ≤ 0`).
    pub fn layer_of(&self, y: f64) -> Option<usize> {
        let r = self.relative(y);
        if !(self.height() > 0.0 && (0.0..=1.0).contains(&r)) {
            return None;
        }
        Some(((r * self.n as f64).floor() as usize).min(self.n - 1))
    }

    /// Relative height of the centre of layer `k`: `(k + ½)/n`.
    pub fn centre_rel(&self, k: usize) -> f64 {
        (k as f64 + 0.5) / self.n as f64
    }

    /// Relative heights of all layer centres, bottom to top.
    pub fn centres_rel(&self) -> Vec<f64> {
        (0..self.n).map(|k| self.centre_rel(k)).collect()
    }
}

/// Per-layer means of a per-grain quantity.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LayerProfile {
    /// Relative height of each layer centre.
    pub y_rel: Vec<f64>,
    /// Mean per layer (0 for an empty layer).
    pub mean: Vec<f64>,
    /// Entries per layer.
    pub count: Vec<u64>,
}

/// The mean of `values[g]` over the grains `g` whose height `ys[g]` (m) is in each layer;
/// grains outside the layers are ignored.
pub fn layer_means(layers: &Layers, ys: &[f64], values: &[f64]) -> LayerProfile {
    let mut sum = vec![0.0; layers.n];
    let mut count = vec![0u64; layers.n];
    for (y, v) in ys.iter().zip(values) {
        if let Some(k) = layers.layer_of(*y) {
            sum[k] += v;
            count[k] += 1;
        }
    }
    let mean = sum.iter().zip(&count).map(|(s, c)| if *c > 0 { s / *c as f64 } else { 0.0 }).collect();
    LayerProfile { y_rel: layers.centres_rel(), mean, count }
}

/// The shear band found by [`band_width`]: edges in the units of the heights given.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BandWidth {
    /// `y_hi − y_lo`.
    pub width: f64,
    /// Lower edge `y_lo`.
    pub lower: f64,
    /// Upper edge `y_hi`.
    pub upper: f64,
    /// Index of the peak layer.
    pub peak_index: usize,
    /// Peak value `P`.
    pub peak: f64,
    /// Threshold `fraction · P`.
    pub threshold: f64,
}

/// Width of the region around the peak where `profile` exceeds `fraction` of its maximum,
/// with linear interpolation between the centres `y` at the crossings, as defined in the
/// module docs. `bounds` are the domain's ends (e.g. `(0, 1)` for relative heights), used
/// when the band reaches them. `None` for an empty or mismatched input, a non-finite value,
/// or a peak that is not positive.
pub fn band_width(y: &[f64], profile: &[f64], fraction: f64, bounds: (f64, f64)) -> Option<BandWidth> {
    let n = profile.len();
    if n == 0 || y.len() != n || profile.iter().chain(y).any(|v| !v.is_finite()) {
        return None;
    }
    let mut m = 0;
    for k in 1..n {
        if profile[k] > profile[m] {
            m = k;
        }
    }
    let peak = profile[m];
    if !(peak > 0.0) {
        return None;
    }
    let t = fraction * peak;
    let cross = |a: usize, b: usize| y[a] + (t - profile[a]) / (profile[b] - profile[a]) * (y[b] - y[a]);
    let lower = match (0..m).rev().find(|&k| profile[k] < t) {
        Some(k) => cross(k, k + 1),
        None => bounds.0,
    };
    let upper = match (m + 1..n).find(|&k| profile[k] < t) {
        Some(k) => cross(k - 1, k),
        None => bounds.1,
    };
    Some(BandWidth { width: upper - lower, lower, upper, peak_index: m, peak, threshold: t })
}

/// Band width of a layer profile in relative heights (a fraction of `h`), bounds `(0, 1)`.
pub fn band_width_rel(layers: &Layers, profile: &[f64], fraction: f64) -> Option<BandWidth> {
    band_width(&layers.centres_rel(), profile, fraction, (0.0, 1.0))
}

/// Accumulates per-layer rotation per unit strain over strain increments (module docs).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RotationProfile {
    /// Number of layers (the heights are given with each increment).
    pub n: usize,
    /// Σ Δθ/Δγ per layer, rad.
    pub sum: Vec<f64>,
    /// Σ |Δθ|/Δγ per layer, rad.
    pub sum_abs: Vec<f64>,
    /// Entries per layer.
    pub count: Vec<u64>,
    /// Increments added.
    pub increments: u64,
    /// The band of each increment alone (80 % of the peak of its own `|Δθ|/Δγ` profile), in
    /// the order added; absent in checkpoints written before it was kept.
    #[serde(default)]
    pub bands: Vec<BandWidth>,
}

impl RotationProfile {
    /// An empty profile of `n` layers (at least 1).
    pub fn new(n: usize) -> Self {
        let n = n.max(1);
        Self { n, sum: vec![0.0; n], sum_abs: vec![0.0; n], count: vec![0; n], increments: 0, bands: Vec::new() }
    }

    /// Add one strain increment `dgamma` (> 0): grain `g` was at height `ys[g]` (m) at its
    /// start and turned by `dtheta[g]` (rad) over it. `layers` are this increment's layers
    /// (their count must be `n`; the heights may follow a moving wall). Ignored when
    /// `dgamma` is not positive or the layer count differs.
    pub fn add_increment(&mut self, layers: &Layers, ys: &[f64], dtheta: &[f64], dgamma: f64) {
        if !(dgamma > 0.0) || layers.n != self.n {
            return;
        }
        let (mut abs, mut count) = (vec![0.0; self.n], vec![0u64; self.n]);
        for (y, d) in ys.iter().zip(dtheta) {
            if let Some(k) = layers.layer_of(*y) {
                self.sum[k] += d / dgamma;
                self.sum_abs[k] += d.abs() / dgamma;
                self.count[k] += 1;
                abs[k] += d.abs() / dgamma;
                count[k] += 1;
            }
        }
        self.increments += 1;
        let mean: Vec<f64> = abs.iter().zip(&count).map(|(s, c)| if *c > 0 { s / *c as f64 } else { 0.0 }).collect();
        if let Some(b) = band_width(&self.y_rel(), &mean, 0.8, (0.0, 1.0)) {
            self.bands.push(b);
        }
    }

    /// Relative heights of the layer centres.
    pub fn y_rel(&self) -> Vec<f64> {
        Layers::new(self.n, 0.0, 1.0).centres_rel()
    }

    /// Mean signed rotation per unit strain per layer, rad (0 for an empty layer).
    pub fn mean(&self) -> Vec<f64> {
        self.sum.iter().zip(&self.count).map(|(s, c)| if *c > 0 { s / *c as f64 } else { 0.0 }).collect()
    }

    /// Mean of `|Δθ|/Δγ` per layer, rad (0 for an empty layer).
    pub fn mean_abs(&self) -> Vec<f64> {
        self.sum_abs.iter().zip(&self.count).map(|(s, c)| if *c > 0 { s / *c as f64 } else { 0.0 }).collect()
    }

    /// Shear-band width (fraction of `h`) of [`RotationProfile::mean_abs`] at 80 % of its peak.
    pub fn band_width(&self) -> Option<BandWidth> {
        band_width(&self.y_rel(), &self.mean_abs(), 0.8, (0.0, 1.0))
    }

    /// The signed profile [`RotationProfile::mean`] turned to the sense of the net rotation:
    /// multiplied by the sign of `Σ_k count_k · mean_k` (the mean rotation of all entries), so
    /// its band is a peak whichever way the cell is sheared. rad per unit strain.
    pub fn mean_oriented(&self) -> Vec<f64> {
        let net: f64 = self.sum.iter().sum();
        let s = if net < 0.0 { -1.0 } else { 1.0 };
        self.mean().iter().map(|m| s * m).collect()
    }

    /// Shear-band width (fraction of `h`) of the signed profile ([`RotationProfile::mean_oriented`])
    /// at 80 % of its peak: grains that turn back and forth cancel here, while they add a
    /// floor of order `1/Δγ` to the `|Δθ|` profile.
    pub fn band_width_signed(&self) -> Option<BandWidth> {
        band_width(&self.y_rel(), &self.mean_oriented(), 0.8, (0.0, 1.0))
    }

    /// Entries (grain × increment) summed over all layers.
    pub fn entries(&self) -> u64 {
        self.count.iter().sum()
    }

    /// Forget all increments.
    pub fn clear(&mut self) {
        *self = Self::new(self.n);
    }
}
