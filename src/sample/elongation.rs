//! Elongation, random rotation and spreading of grains (pure geometry).
//!
//! The paper makes elongated grains by stretching the tessellation's coordinates in x and
//! contracting them in y (or vice versa) before compression, with aspect ratio λ = ratio
//! of the two factors (Peña et al. 2007, "Generation of samples"). Here the stretch is
//! area-preserving: `x ← √λ x`, `y ← y / √λ` for [`Orientation::H`] (long axis along x) and
//! the opposite for [`Orientation::V`]. An affine map keeps every cell convex and keeps the
//! tessellation a tiling of the stretched domain. An isotropic cell (equal principal
//! second moments) becomes one of measured aspect ratio exactly λ
//! ([`super::shape_stats`]).
//!
//! λ is the ratio of the stretch factors, as in the paper, not the mean of the grains'
//! measured aspect ratios: the Voronoi cells are themselves elongated in random directions
//! (measured mean aspect ratio 1.46, median 1.39, for λ = 1), so after a stretch by
//! λ = 2.3 the measured aspect ratios have mean 2.55 (+11 %), median 2.44 (+6 %), std 0.72,
//! while the aspect ratio of the summed second-moment tensor of all grains is λ to 0.6 %
//! (6000 grains; the table is in `tests/sample/shape.rs`).
//!
//! [`Orientation::HR`] / [`Orientation::VR`] (and [`Orientation::IsoR`], unstretched) additionally rotate each grain about its
//! centroid by a uniform random angle in `[0, 2π)` after the stretch. Rotated grains
//! overlap their neighbours, so the sample must be spread apart ([`spread`]) by at least
//! [`rotation_safe_spread`] before it is compressed. Spreading (centroids × factor) and
//! rotation about the centroid commute, so their order does not matter.

use glam::DVec2;

use super::rng::Rng;
use super::tessellation::Domain;
use crate::geometry::{Polygon, polygon_centroid};

/// Orientation of the grains' long axes in a sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Orientation {
    /// No stretch, no rotation (λ is ignored): `"iso"`.
    #[value(name = "iso")]
    Iso,
    /// Long axis along x (horizontal): `"H"`.
    #[value(name = "H")]
    H,
    /// Long axis along y (vertical): `"V"`.
    #[value(name = "V")]
    V,
    /// Stretched as `H`, then each grain rotated randomly: `"HR"`.
    #[value(name = "HR")]
    HR,
    /// Stretched as `V`, then each grain rotated randomly: `"VR"`.
    #[value(name = "VR")]
    VR,
    /// Not stretched, each grain rotated randomly: `"isoR"`.
    #[value(name = "isoR")]
    IsoR,
}

impl Orientation {
    /// All orientations, in the order of their names in [`Orientation::NAMES`].
    pub const ALL: [Orientation; 6] = [Self::Iso, Self::H, Self::V, Self::HR, Self::VR, Self::IsoR];
    /// The accepted names.
    pub const NAMES: [&'static str; 6] = ["iso", "H", "V", "HR", "VR", "isoR"];

    /// Canonical name (`"iso"`, `"H"`, `"V"`, `"HR"`, `"VR"`, `"isoR"`).
    pub fn name(self) -> &'static str {
        Self::NAMES[Self::ALL.iter().position(|o| *o == self).unwrap_or(0)]
    }

    /// Stretch factors `(s_x, s_y)` for aspect ratio `lambda` (≥ 1): `(√λ, 1/√λ)` for H/HR,
    /// `(1/√λ, √λ)` for V/VR, `(1, 1)` for iso/isoR.
    pub fn stretch_factors(self, lambda: f64) -> DVec2 {
        let r = lambda.sqrt();
        match self {
            Self::Iso | Self::IsoR => DVec2::ONE,
            Self::H | Self::HR => DVec2::new(r, 1.0 / r),
            Self::V | Self::VR => DVec2::new(1.0 / r, r),
        }
    }

    /// Whether each grain is rotated by a random angle (HR, VR, isoR).
    pub fn rotates(self) -> bool {
        matches!(self, Self::HR | Self::VR | Self::IsoR)
    }

    /// Whether the grains are stretched by λ (H, V, HR, VR).
    pub fn stretches(self) -> bool {
        !matches!(self, Self::Iso | Self::IsoR)
    }
}

impl std::fmt::Display for Orientation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An orientation name that is none of `"iso"`, `"H"`, `"V"`, `"HR"`, `"VR"`, `"isoR"`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown orientation {:?}; allowed values: iso, H, V, HR, VR, isoR", self.0)]
pub struct ParseOrientationError(pub String);

impl std::str::FromStr for Orientation {
    type Err = ParseOrientationError;

    /// Parses the canonical names exactly (case-sensitive).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::NAMES
            .iter()
            .position(|n| *n == s)
            .map(|k| Self::ALL[k])
            .ok_or_else(|| ParseOrientationError(s.to_owned()))
    }
}

/// Affine stretch of all coordinates about the origin by `factors` (dimensionless),
/// domain included: a tiling of `domain` stays a tiling of the stretched domain.
pub fn stretch(cells: &mut [Polygon], domain: &mut Domain, factors: DVec2) {
    for c in cells.iter_mut() {
        for v in &mut c.vertices {
            *v *= factors;
        }
    }
    domain.width *= factors.x;
    domain.height *= factors.y;
}

/// Stretch for `orientation` and aspect ratio `lambda` (see [`Orientation`]), then for
/// HR/VR rotate every grain randomly with `rng`. Returns the rotation angles (rad; all
/// zero without rotation).
pub fn apply_orientation(
    cells: &mut [Polygon],
    domain: &mut Domain,
    lambda: f64,
    orientation: Orientation,
    rng: &mut Rng,
) -> Vec<f64> {
    stretch(cells, domain, orientation.stretch_factors(lambda));
    if orientation.rotates() { rotate_randomly(cells, rng) } else { vec![0.0; cells.len()] }
}

/// Rotate `poly` about its area centroid by `angle` (rad, counter-clockwise).
pub fn rotate_about_centroid(poly: &mut Polygon, angle: f64) {
    let c = polygon_centroid(&poly.vertices);
    let rot = DVec2::from_angle(angle);
    for v in &mut poly.vertices {
        *v = c + rot.rotate(*v - c);
    }
}

/// Rotate every grain about its centroid by its own uniform random angle in `[0, 2π)`;
/// returns the angles, rad.
pub fn rotate_randomly(cells: &mut [Polygon], rng: &mut Rng) -> Vec<f64> {
    cells
        .iter_mut()
        .map(|c| {
            let a = rng.uniform_in(0.0, std::f64::consts::TAU);
            rotate_about_centroid(c, a);
            a
        })
        .collect()
}

/// Move the grains apart: each centroid `c` goes to `factor · c` (shapes unchanged), and
/// the domain is scaled by `factor`.
pub fn spread(cells: &mut [Polygon], domain: &mut Domain, factor: f64) {
    for c in cells.iter_mut() {
        let shift = (factor - 1.0) * polygon_centroid(&c.vertices);
        for v in &mut c.vertices {
            *v += shift;
        }
    }
    domain.width *= factor;
    domain.height *= factor;
}

/// Smallest spread factor after which no two grains can touch whatever their rotation:
/// `max (R_i + R_j) / |c_i − c_j|` over pairs (periodic images included), with `R` the
/// largest centroid–vertex distance. At least 1. Cost O(N²).
pub fn rotation_safe_spread(cells: &[Polygon], domain: &Domain) -> f64 {
    let cr: Vec<(DVec2, f64)> = cells
        .iter()
        .map(|c| {
            let (centred, centroid) = c.centred();
            (centroid, centred.bounding_radius())
        })
        .collect();
    let period = DVec2::new(domain.width, domain.height);
    let periodic = [domain.periodic_x, domain.periodic_y];
    let mut f: f64 = 1.0;
    for (a, &(ca, ra)) in cr.iter().enumerate() {
        for &(cb, rb) in &cr[a + 1..] {
            let mut d = cb - ca;
            for axis in 0..2 {
                if periodic[axis] {
                    d[axis] -= period[axis] * (d[axis] / period[axis]).round();
                }
            }
            f = f.max((ra + rb) / d.length());
        }
    }
    f
}
