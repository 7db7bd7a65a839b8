//! Uniform-bin histograms with explicit bin edges, normalised to a probability density, and
//! the average of several samples' densities.
//!
//! ## Conventions
//! * `bins` equal bins on `[lo, hi]`; `edges` has `bins + 1` entries, `edges[0] = lo`,
//!   `edges[bins] = hi` exactly.
//! * Bin `k` holds `edges[k] ≤ x < edges[k+1]`; the **last bin is closed**, `x = hi` falls in
//!   it (numpy's convention). Values outside `[lo, hi]` and NaN are not binned; they are
//!   counted in [`Histogram::outside`].
//! * [`Histogram::density`] is `count_k / (N_in · width)` with `N_in` the number of binned
//!   values, so `Σ_k density_k · width = 1` whenever anything was binned (units: per unit of
//!   the binned quantity, e.g. 1/degree or 1/rad). Values outside the range do not enter the
//!   normalisation; check `outside` when the range was not chosen to cover the data.

/// A histogram of `f64` values over uniform bins.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Histogram {
    /// Bin edges, `bins + 1` of them, increasing.
    pub edges: Vec<f64>,
    /// Weight (count) per bin.
    pub counts: Vec<f64>,
    /// Values not binned (outside `[lo, hi]`, or NaN).
    pub outside: u64,
}

impl Histogram {
    /// An empty histogram of `bins` equal bins on `[lo, hi]`. `bins` is at least 1. When
    /// `hi ≤ lo` the range becomes `[lo − ½, lo + ½]` (so a single repeated value still has
    /// a bin), and `[0, 1]` when `lo` is not finite.
    pub fn new(bins: usize, lo: f64, hi: f64) -> Self {
        let bins = bins.max(1);
        let (lo, hi) = if lo.is_finite() && hi.is_finite() && hi > lo {
            (lo, hi)
        } else if lo.is_finite() {
            (lo - 0.5, lo + 0.5)
        } else {
            (0.0, 1.0)
        };
        let w = (hi - lo) / bins as f64;
        let mut edges: Vec<f64> = (0..=bins).map(|k| lo + w * k as f64).collect();
        edges[bins] = hi;
        Self { edges, counts: vec![0.0; bins], outside: 0 }
    }

    /// Number of bins.
    pub fn bins(&self) -> usize {
        self.counts.len()
    }

    /// Lower end of the range.
    pub fn lo(&self) -> f64 {
        self.edges[0]
    }

    /// Upper end of the range.
    pub fn hi(&self) -> f64 {
        self.edges[self.bins()]
    }

    /// Bin width (all bins are equal).
    pub fn width(&self) -> f64 {
        (self.hi() - self.lo()) / self.bins() as f64
    }

    /// Bin centres.
    pub fn centres(&self) -> Vec<f64> {
        self.edges.windows(2).map(|e| 0.5 * (e[0] + e[1])).collect()
    }

    /// The bin of `x`, if it is in range.
    pub fn bin_of(&self, x: f64) -> Option<usize> {
        let (lo, hi) = (self.lo(), self.hi());
        if !(x >= lo && x <= hi) {
            return None;
        }
        let n = self.bins();
        let k = (((x - lo) / (hi - lo)) * n as f64).floor() as usize;
        // Round-off near an edge: settle against the stored edges.
        let mut k = k.min(n - 1);
        while k > 0 && x < self.edges[k] {
            k -= 1;
        }
        while k + 1 < n && x >= self.edges[k + 1] {
            k += 1;
        }
        Some(k)
    }

    /// Add one value with weight 1.
    pub fn add(&mut self, x: f64) {
        self.add_weighted(x, 1.0);
    }

    /// Add one value with a weight.
    pub fn add_weighted(&mut self, x: f64, w: f64) {
        match self.bin_of(x) {
            Some(k) => self.counts[k] += w,
            None => self.outside += 1,
        }
    }

    /// Add every value.
    pub fn extend(&mut self, xs: impl IntoIterator<Item = f64>) {
        for x in xs {
            self.add(x);
        }
    }

    /// Total binned weight `N_in`.
    pub fn total(&self) -> f64 {
        self.counts.iter().sum()
    }

    /// Probability density per bin: `count / (N_in · width)` (all zero when nothing is binned).
    pub fn density(&self) -> Vec<f64> {
        let norm = self.total() * self.width();
        self.counts.iter().map(|c| if norm > 0.0 { c / norm } else { 0.0 }).collect()
    }

    /// `Σ density · width`: 1 when anything was binned, else 0.
    pub fn integral(&self) -> f64 {
        self.density().iter().sum::<f64>() * self.width()
    }

    /// Empty the counts, keeping the bins.
    pub fn clear(&mut self) {
        self.counts.iter_mut().for_each(|c| *c = 0.0);
        self.outside = 0;
    }
}

/// The average over samples of histogram densities on the same bins: each sample weighs the
/// same, however many values it binned (so a sample with more contacts does not dominate).
/// Empty samples (nothing binned) are not counted.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HistogramAverage {
    /// Bin edges shared by all samples.
    pub edges: Vec<f64>,
    /// Sum of the samples' densities, per bin.
    pub sum_density: Vec<f64>,
    /// Number of samples averaged.
    pub samples: u64,
}

impl HistogramAverage {
    /// An empty average on the bins of `like`.
    pub fn new(like: &Histogram) -> Self {
        Self { edges: like.edges.clone(), sum_density: vec![0.0; like.bins()], samples: 0 }
    }

    /// Add one sample. Returns `false` (and adds nothing) when its edges differ.
    pub fn add(&mut self, h: &Histogram) -> bool {
        if h.edges != self.edges {
            return false;
        }
        if h.total() > 0.0 {
            for (s, d) in self.sum_density.iter_mut().zip(h.density()) {
                *s += d;
            }
            self.samples += 1;
        }
        true
    }

    /// The mean density (zero before any sample). Integrates to 1 after one sample or more.
    pub fn density(&self) -> Vec<f64> {
        let n = self.samples.max(1) as f64;
        self.sum_density.iter().map(|s| s / n).collect()
    }

    /// Forget the samples, keeping the bins (e.g. at the start of the steady state).
    pub fn clear(&mut self) {
        self.sum_density.iter_mut().for_each(|s| *s = 0.0);
        self.samples = 0;
    }
}

/// The mean density of several histograms on identical bins (each sample weighs the same);
/// `None` when there are none or their edges differ.
pub fn average_density(samples: &[Histogram]) -> Option<Vec<f64>> {
    let first = samples.first()?;
    let mut avg = HistogramAverage::new(first);
    for h in samples {
        if !avg.add(h) {
            return None;
        }
    }
    Some(avg.density())
}
