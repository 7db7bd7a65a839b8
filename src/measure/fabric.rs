//! The fabric tensor: per grain `F^p_ij = Σ_c n_i n_j`, its mean over grains, and the
//! normalised forms `F^p/C_p` and `F/C_m`.
//!
//! ## Unit branch directions (a deliberate reading of the paper)
//! The paper writes `F^p_ij = Σ_c l_i^c l_j^c` with `l^c` the branch vector from the grain's
//! centre of mass to contact `c`, and then states that the trace `F^p_ii` is the number of
//! contacts `C_p`. Both can only hold if `l^c` is a **unit** vector: with lengths the trace
//! is `Σ_c |l^c|²` (m²). The default here therefore sums the dyads of the unit branch
//! directions `n^c = l^c/|l^c|` ([`grain_fabric`]): dimensionless, trace `C_p`, and the
//! trace of the mean is the mean coordination `C_m` — the definitions the paper goes on to
//! use. The length-weighted form is kept as [`grain_fabric_raw`] (m²).
//!
//! A contact point that coincides with the centroid (`|l| ≤ 1e-12 ×` the largest branch
//! length of that grain, or exactly zero) has no direction; it is skipped by the unit form
//! (so the trace is then `C_p` minus the skipped contacts, reported by [`GrainFabric::skipped`]).
//! In a simulation the contact point is the overlap centroid, near the grain's boundary,
//! so this does not happen for physical contacts.
//!
//! Inputs are world-frame positions with periodic images already resolved: the contact
//! point must lie next to the centroid it is paired with (for a contact across the
//! periodic seam, the image of the point nearest to the grain).

use glam::DVec2;

use super::tensor2::Tensor2;

/// One grain's centroid and the points of its contacts, world frame, m.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GrainContacts {
    /// Centre of mass, m.
    pub centroid: DVec2,
    /// Contact points (image-corrected, next to the centroid), m.
    pub points: Vec<DVec2>,
}

/// A grain's fabric tensor with the bookkeeping of how it was built.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GrainFabric {
    /// `F^p_ij = Σ_c n_i n_j` over unit branch directions (dimensionless, trace = `contacts`).
    pub tensor: Tensor2,
    /// Contacts that entered the sum.
    pub contacts: usize,
    /// Contacts skipped because their branch vector has no direction (zero length).
    pub skipped: usize,
}

impl GrainFabric {
    /// `F^p/C_p` (trace unity); zero for a grain without contacts.
    pub fn normalised(&self) -> Tensor2 {
        if self.contacts == 0 { Tensor2::ZERO } else { self.tensor / self.contacts as f64 }
    }
}

/// The unit branch direction from `centroid` to `point`, or `None` for a zero-length branch.
pub fn branch_direction(centroid: DVec2, point: DVec2) -> Option<DVec2> {
    let l = point - centroid;
    let len = l.length();
    if len > 0.0 && len.is_finite() { Some(l / len) } else { None }
}

/// Per-grain fabric from unit branch directions (see the module docs): `Σ_c n_i n_j`.
pub fn grain_fabric(centroid: DVec2, points: &[DVec2]) -> GrainFabric {
    let scale = points.iter().map(|p| (*p - centroid).length()).fold(0.0, f64::max);
    let mut out = GrainFabric::default();
    for p in points {
        let l = *p - centroid;
        let len = l.length();
        if !(len > 1e-12 * scale) || !len.is_finite() {
            out.skipped += 1;
            continue;
        }
        let n = l / len;
        out.tensor += Tensor2::outer(n, n);
        out.contacts += 1;
    }
    out
}

/// Per-grain fabric with branch lengths, `Σ_c l_i l_j`, m² (the paper's formula read
/// literally; its trace is `Σ_c |l^c|²`, not the number of contacts).
pub fn grain_fabric_raw(centroid: DVec2, points: &[DVec2]) -> Tensor2 {
    points.iter().fold(Tensor2::ZERO, |s, p| {
        let l = *p - centroid;
        s + Tensor2::outer(l, l)
    })
}

/// The assembly's fabric: the mean `F_ij = (1/N_p) Σ_p F^p_ij` and its normalised form.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeanFabric {
    /// Mean fabric `F_ij` (dimensionless; trace = mean coordination `C_m`).
    pub tensor: Tensor2,
    /// `F_ij / C_m` (trace unity; zero when there are no contacts).
    pub normalised: Tensor2,
    /// Mean coordination `C_m` = trace of `F_ij` = (Σ_p C_p) / N_p.
    pub coordination: f64,
    /// Number of grains `N_p` averaged over (grains without contacts included).
    pub grains: usize,
}

impl MeanFabric {
    /// The mean of per-grain fabrics, summed in the given order. Every grain counts in
    /// `N_p`, including rattlers with no contact (their `F^p` is zero): the mean coordination
    /// is then the plain number of contact ends per grain.
    pub fn from_grains(per_grain: &[GrainFabric]) -> Self {
        let n = per_grain.len();
        if n == 0 {
            return Self::default();
        }
        let tensor = Tensor2::mean(per_grain.iter().map(|g| &g.tensor));
        let coordination = tensor.trace();
        Self { tensor, normalised: tensor.normalised_by_trace(), coordination, grains: n }
    }
}

/// Per-grain fabrics of each grain's contacts ([`grain_fabric`]), in input order.
pub fn grain_fabrics(grains: &[GrainContacts]) -> Vec<GrainFabric> {
    grains.iter().map(|g| grain_fabric(g.centroid, &g.points)).collect()
}

/// The mean fabric of an assembly given each grain's centroid and contact points.
pub fn mean_fabric(grains: &[GrainContacts]) -> MeanFabric {
    MeanFabric::from_grains(&grain_fabrics(grains))
}
