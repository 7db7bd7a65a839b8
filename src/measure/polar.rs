//! Polar distributions of orientations: grain long axes θ^p (axes, folded into [0°, 180°))
//! and branch vectors (directions, in [0°, 360°)), as probability densities per degree.
//!
//! ## Which range
//! * [`AngleRange::Axial`], [0°, 180°): an *axis* has no sign (a grain's long axis, a
//!   principal direction); θ and θ + 180° are the same and are folded together. Used for
//!   grain orientations θ^p.
//! * [`AngleRange::Full`], [0°, 360°): a *direction* (a branch vector from a centroid to a
//!   contact point) is binned as it is. Each contact contributes two branch vectors, one
//!   from each grain, pointing roughly opposite ways, so the distribution of a packing is
//!   nearly centro-symmetric; plotting the full circle shows the paper's figures directly.
//!
//! Angles are counter-clockwise from +x, degrees; any input is folded into the range first,
//! so no value falls outside. Bins follow [`super::histogram`]: equal widths, edges stored,
//! density `count/(N·width)` in 1/degree so that `Σ density · width = 1`.

use glam::DVec2;

use super::histogram::{Histogram, HistogramAverage};
use super::tensor2::{direction_deg, fold_axis_deg, fold_direction_deg};

/// The angular range of a polar histogram.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum AngleRange {
    /// Axes: [0°, 180°), θ and θ + 180° folded together.
    Axial,
    /// Directions: [0°, 360°).
    Full,
}

impl AngleRange {
    /// Upper end of the range, degrees.
    pub fn span_deg(self) -> f64 {
        match self {
            AngleRange::Axial => 180.0,
            AngleRange::Full => 360.0,
        }
    }

    /// Fold an angle (degrees) into the range.
    pub fn fold(self, deg: f64) -> f64 {
        match self {
            AngleRange::Axial => fold_axis_deg(deg),
            AngleRange::Full => fold_direction_deg(deg),
        }
    }
}

/// A histogram of angles (degrees) over [0°, span).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PolarHistogram {
    /// Axial or full circle.
    pub range: AngleRange,
    /// The bins (edges in degrees) and counts.
    pub hist: Histogram,
}

impl PolarHistogram {
    /// An empty histogram of `bins` equal bins over the range.
    pub fn new(bins: usize, range: AngleRange) -> Self {
        Self { range, hist: Histogram::new(bins, 0.0, range.span_deg()) }
    }

    /// Add an angle in degrees (folded into the range first).
    pub fn add_deg(&mut self, deg: f64) {
        self.hist.add(self.range.fold(deg));
    }

    /// Add an angle in radians.
    pub fn add_rad(&mut self, rad: f64) {
        self.add_deg(rad.to_degrees());
    }

    /// Add the direction of a vector (folded to an axis in the axial range). The zero
    /// vector is ignored.
    pub fn add_vector(&mut self, v: DVec2) {
        if let Some(bin) = self.vector_bin(v) {
            self.count(bin);
        }
    }

    /// The bin of `v`'s direction (`Some(None)`: outside the bins; `None`: not counted, the
    /// zero or a non-finite vector).
    fn vector_bin(&self, v: DVec2) -> Option<Option<usize>> {
        (v != DVec2::ZERO && v.is_finite()).then(|| self.hist.bin_of(self.range.fold(direction_deg(v))))
    }

    fn count(&mut self, bin: Option<usize>) {
        match bin {
            Some(k) => self.hist.counts[k] += 1.0,
            None => self.hist.outside += 1,
        }
    }

    /// Bin edges, degrees.
    pub fn edges_deg(&self) -> &[f64] {
        &self.hist.edges
    }

    /// Bin centres, degrees.
    pub fn centres_deg(&self) -> Vec<f64> {
        self.hist.centres()
    }

    /// Probability density per bin, 1/degree.
    pub fn density(&self) -> Vec<f64> {
        self.hist.density()
    }

    /// Number of angles binned.
    pub fn total(&self) -> f64 {
        self.hist.total()
    }

    /// [`Self::add_vector`] for each of `vectors`, the bins found in parallel (the counts are
    /// sums of ones, exact in any order).
    pub fn add_vectors(&mut self, vectors: &[DVec2]) {
        use rayon::prelude::*;
        let bins: Vec<_> = vectors.par_iter().map(|v| self.vector_bin(*v)).collect();
        bins.into_iter().flatten().for_each(|bin| self.count(bin));
    }

    /// Empty the counts.
    pub fn clear(&mut self) {
        self.hist.clear();
    }
}

/// Histogram of axis angles (degrees, folded into [0°, 180°)).
pub fn axial_histogram(angles_deg: impl IntoIterator<Item = f64>, bins: usize) -> PolarHistogram {
    let mut h = PolarHistogram::new(bins, AngleRange::Axial);
    angles_deg.into_iter().for_each(|a| h.add_deg(a));
    h
}

/// Histogram of vector directions in [0°, 360°) (zero vectors ignored).
pub fn direction_histogram(vectors: impl IntoIterator<Item = DVec2>, bins: usize) -> PolarHistogram {
    let mut h = PolarHistogram::new(bins, AngleRange::Full);
    vectors.into_iter().for_each(|v| h.add_vector(v));
    h
}

/// Average of polar densities over samples (each sample weighs the same).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PolarAverage {
    /// Axial or full circle.
    pub range: AngleRange,
    /// The running average.
    pub average: HistogramAverage,
}

impl PolarAverage {
    /// An empty average on the bins of `like`.
    pub fn new(like: &PolarHistogram) -> Self {
        Self { range: like.range, average: HistogramAverage::new(&like.hist) }
    }

    /// Add one sample; `false` (nothing added) if its range or bins differ.
    pub fn add(&mut self, h: &PolarHistogram) -> bool {
        h.range == self.range && self.average.add(&h.hist)
    }

    /// Mean density, 1/degree.
    pub fn density(&self) -> Vec<f64> {
        self.average.density()
    }

    /// Samples averaged.
    pub fn samples(&self) -> u64 {
        self.average.samples
    }

    /// Bin edges, degrees.
    pub fn edges_deg(&self) -> &[f64] {
        &self.average.edges
    }

    /// Forget the samples.
    pub fn clear(&mut self) {
        self.average.clear();
    }
}
