//! Voronoi tessellation of a rectangle seeded by a jittered square lattice.
//!
//! # Lattice and units
//!
//! The domain `[0, W] × [0, H]` (m) is divided into `nx × ny` square lattice cells of side
//! `s`, and one point is placed uniformly at random in each lattice cell (Moukarzel &
//! Herrmann 1992; Peña et al. 2007, "Generation of samples"). The Voronoi cell of each
//! point is one grain. Every grain therefore has on average the area of a lattice cell,
//! `s²`, and the **mean diameter** `d` is defined as the area-equivalent diameter of that
//! mean cell: `π d² / 4 = s²`, i.e.
//!
//! ```text
//! s = d · √π / 2 ≈ 0.886 227 d,   W = nx · s,   H = ny · s.
//! ```
//!
//! The requested width and height "in mean diameters" (defaults 50 × 30) only choose the
//! lattice shape: `nx · ny = N` exactly, with `nx / ny` the factor pair of `N` closest to
//! `width / height` in log ratio ([`lattice_shape`]). For the defaults (N = 1500, 50 × 30,
//! d = 1 mm) that is `nx = 50`, `ny = 30`, `s = 0.886 227 mm`, `W = 44.311 mm`,
//! `H = 26.587 mm`, so `W / d = 44.31`, `H / d = 26.59` (the paper's "50 × 30 diameters"
//! counts lattice cells; after compression the box changes anyway). For elongated samples
//! [`super::loose_sample`] asks for the pre-compensated ratio, so that the box after the
//! stretch has the requested aspect (`super::loose`, "Box aspect").
//!
//! # Method: exact half-plane clipping
//!
//! Each cell is the intersection of the domain (in non-periodic directions) with the
//! half-planes `{x : |x − p| ≤ |x − q|}` of its site `p` against every other site `q`,
//! periodic images included. This is exact up to rounding and needs no Delaunay
//! triangulation. Only a local neighbourhood of sites can matter:
//!
//! * every point `x` of the domain lies in some (closed) lattice cell, whose site is at
//!   most one cell diagonal `√2 s` from `x`; a point of the Voronoi cell of `p` is no
//!   farther from `p` than from that site, so **the cell of `p` lies in the disk of radius
//!   `√2 s` about `p`**;
//! * the bisector of `p` and `q` is at distance `|q − p| / 2` from `p`, so it can cut the
//!   cell only if `|q − p| < 2√2 s ≈ 2.83 s`;
//! * a site in the lattice cell offset by `(di, dj)` from `p`'s is at least
//!   `s · √(max(|di|−1, 0)² + max(|dj|−1, 0)²)` away, which is `≥ 3 s` for `|di| ≥ 4` or
//!   `|dj| ≥ 4`. Hence the 7 × 7 block of lattice cells around `p` (48 neighbour sites)
//!   contains every site that can contribute.
//!
//! The clipping starts from the box `p ± 3 s` (which contains the `√2 s` disk) cut to the
//! domain in non-periodic directions, and applies the neighbours in order of distance;
//! it stops as soon as `|q − p| / 2` exceeds the farthest vertex (no later half-plane can
//! cut). In a periodic direction a cell near the seam is kept whole and sticks out of the
//! domain; the tiling is then exact modulo the period.

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::rng::Rng;
use crate::geometry::{Polygon, PolygonError};

/// A rectangular domain `[0, width] × [0, height]`, m, with its periodic directions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Domain {
    /// Width (period in x when `periodic_x`), m.
    pub width: f64,
    /// Height (period in y when `periodic_y`), m.
    pub height: f64,
    /// Periodic in x (the shear direction).
    pub periodic_x: bool,
    /// Periodic in y.
    pub periodic_y: bool,
}

impl Domain {
    /// Area `width · height`, m².
    pub fn area(&self) -> f64 {
        self.width * self.height
    }
}

/// Parameters of [`tessellate`].
#[derive(Clone, Debug, PartialEq)]
pub struct TessellationParams {
    /// Number of grains `N` (= `nx · ny`). Default 1500.
    pub n_grains: usize,
    /// Requested width in mean diameters; only the ratio to `height_d` is used. Default 50.
    pub width_d: f64,
    /// Requested height in mean diameters. Default 30.
    pub height_d: f64,
    /// Mean (area-equivalent) grain diameter `d`, m. Default 1 mm.
    pub mean_diameter: f64,
    /// Periodic in x. Default true (shear cell).
    pub periodic_x: bool,
    /// Periodic in y. Default false.
    pub periodic_y: bool,
    /// Seed of the site positions.
    pub seed: u64,
}

impl Default for TessellationParams {
    fn default() -> Self {
        Self {
            n_grains: 1500,
            width_d: 50.0,
            height_d: 30.0,
            mean_diameter: 1e-3,
            periodic_x: true,
            periodic_y: false,
            seed: 0,
        }
    }
}

/// A tessellated domain: one convex CCW polygon (world frame, m) per lattice cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Tessellation {
    /// The tessellated rectangle, m.
    pub domain: Domain,
    /// Lattice cells in x.
    pub nx: usize,
    /// Lattice cells in y.
    pub ny: usize,
    /// Lattice spacing `s = d √π / 2`, m.
    pub spacing: f64,
    /// Voronoi sites, m; site `j · nx + i` lies in lattice cell `(i, j)`.
    pub sites: Vec<DVec2>,
    /// Voronoi cells, same order as `sites`.
    pub cells: Vec<Polygon>,
}

/// Why a tessellation could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TessellationError {
    /// Zero grains, or a lattice with zero cells in a direction.
    #[error("tessellation needs at least one grain")]
    NoGrains,
    /// Width/height not finite and positive.
    #[error("width {0} and height {1} must be finite and > 0")]
    BadAspect(f64, f64),
    /// Mean diameter / spacing not finite and positive, m.
    #[error("length {0} m must be finite and > 0")]
    BadLength(f64),
    /// The site list does not have `nx · ny` entries.
    #[error("expected {expected} sites (nx·ny), found {found}")]
    SiteCount {
        /// Expected `nx · ny`.
        expected: usize,
        /// Given.
        found: usize,
    },
    /// A site is not inside its lattice cell (required for the neighbourhood bound).
    #[error("site {0} is not inside its lattice cell")]
    SiteOutsideCell(usize),
    /// A cell came out degenerate (coincident sites).
    #[error("Voronoi cell {0} is degenerate: {1}")]
    DegenerateCell(usize, PolygonError),
}

/// Lattice spacing `s = d √π / 2` (m) for mean area-equivalent diameter `d` (m).
pub fn lattice_spacing(mean_diameter: f64) -> f64 {
    0.5 * mean_diameter * std::f64::consts::PI.sqrt()
}

/// The factor pair `(nx, ny)` of `n` (`nx · ny = n`) whose ratio `nx / ny` is closest to
/// `aspect` in log ratio; ties go to the smaller `nx`. For a prime `n` this is `(n, 1)`
/// or `(1, n)`, so choose `n` with a suitable factor pair.
pub fn lattice_shape(n: usize, aspect: f64) -> (usize, usize) {
    let mut best = (n, 1);
    let mut best_err = f64::INFINITY;
    for nx in 1..=n {
        if n.is_multiple_of(nx) {
            let err = ((nx as f64 / (n / nx) as f64) / aspect).ln().abs();
            if err < best_err - 1e-12 {
                best_err = err;
                best = (nx, n / nx);
            }
        }
    }
    best
}

/// One uniformly random site per lattice cell, row by row (`k = j · nx + i`), m.
pub fn lattice_sites(nx: usize, ny: usize, spacing: f64, rng: &mut Rng) -> Vec<DVec2> {
    let mut sites = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let u = rng.uniform();
            let v = rng.uniform();
            sites.push(DVec2::new((i as f64 + u) * spacing, (j as f64 + v) * spacing));
        }
    }
    sites
}

/// Tessellate according to `params` (see the module documentation).
pub fn tessellate(params: &TessellationParams) -> Result<Tessellation, TessellationError> {
    let (w, h) = (params.width_d, params.height_d);
    if params.n_grains == 0 {
        return Err(TessellationError::NoGrains);
    }
    if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
        return Err(TessellationError::BadAspect(w, h));
    }
    let d = params.mean_diameter;
    if !(d.is_finite() && d > 0.0) {
        return Err(TessellationError::BadLength(d));
    }
    let (nx, ny) = lattice_shape(params.n_grains, w / h);
    let s = lattice_spacing(d);
    let sites = lattice_sites(nx, ny, s, &mut Rng::new(params.seed));
    let cells = voronoi_cells(&sites, nx, ny, s, params.periodic_x, params.periodic_y)?;
    let domain = Domain {
        width: nx as f64 * s,
        height: ny as f64 * s,
        periodic_x: params.periodic_x,
        periodic_y: params.periodic_y,
    };
    Ok(Tessellation { domain, nx, ny, spacing: s, sites, cells })
}

/// Voronoi cells of `sites` (one per lattice cell of side `spacing`, ordered
/// `k = j · nx + i`) in `[0, nx·s] × [0, ny·s]`, periodic or clipped per direction.
pub fn voronoi_cells(
    sites: &[DVec2],
    nx: usize,
    ny: usize,
    spacing: f64,
    periodic_x: bool,
    periodic_y: bool,
) -> Result<Vec<Polygon>, TessellationError> {
    if nx == 0 || ny == 0 {
        return Err(TessellationError::NoGrains);
    }
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(TessellationError::BadLength(spacing));
    }
    if sites.len() != nx * ny {
        return Err(TessellationError::SiteCount { expected: nx * ny, found: sites.len() });
    }
    let s = spacing;
    let tol = 1e-9 * s;
    for (k, p) in sites.iter().enumerate() {
        let (i, j) = ((k % nx) as f64, (k / nx) as f64);
        let inside =
            p.x >= i * s - tol && p.x <= (i + 1.0) * s + tol && p.y >= j * s - tol && p.y <= (j + 1.0) * s + tol;
        if !inside {
            return Err(TessellationError::SiteOutsideCell(k));
        }
    }
    let period = DVec2::new(nx as f64 * s, ny as f64 * s);
    let lattice = Lattice { sites, nx, ny, s, period, periodic: [periodic_x, periodic_y] };
    (0..sites.len())
        .map(|k| {
            let v = lattice.cell(k);
            Polygon::new(v).map_err(|e| TessellationError::DegenerateCell(k, e))
        })
        .collect()
}

/// Neighbour offsets considered in each direction (see the module docs: 3 cells).
const REACH: isize = 3;

struct Lattice<'a> {
    sites: &'a [DVec2],
    nx: usize,
    ny: usize,
    s: f64,
    period: DVec2,
    periodic: [bool; 2],
}

impl Lattice<'_> {
    /// Index and periodic shift (in periods) of lattice coordinate `c` in direction `axis`,
    /// or `None` outside a non-periodic domain.
    fn wrap(&self, c: isize, axis: usize) -> Option<(usize, f64)> {
        let n = [self.nx, self.ny][axis] as isize;
        if self.periodic[axis] {
            Some((c.rem_euclid(n) as usize, c.div_euclid(n) as f64))
        } else if (0..n).contains(&c) {
            Some((c as usize, 0.0))
        } else {
            None
        }
    }

    /// Vertices (world frame, CCW) of the Voronoi cell of site `k`.
    fn cell(&self, k: usize) -> Vec<DVec2> {
        let p = self.sites[k];
        let (i, j) = ((k % self.nx) as isize, (k / self.nx) as isize);
        // Neighbour sites relative to p, nearest first.
        let mut near: Vec<DVec2> = Vec::with_capacity(48);
        for dj in -REACH..=REACH {
            let Some((jj, sy)) = self.wrap(j + dj, 1) else {
                continue;
            };
            for di in -REACH..=REACH {
                if di == 0 && dj == 0 {
                    continue;
                }
                let Some((ii, sx)) = self.wrap(i + di, 0) else {
                    continue;
                };
                let q = self.sites[jj * self.nx + ii] + DVec2::new(sx, sy) * self.period;
                near.push(q - p);
            }
        }
        near.sort_by(|a, b| a.length_squared().total_cmp(&b.length_squared()));

        // Start box p ± 3s, cut to the domain in non-periodic directions (local frame).
        let r = 3.0 * self.s;
        let (mut lo, mut hi) = (DVec2::splat(-r), DVec2::splat(r));
        for axis in 0..2 {
            if !self.periodic[axis] {
                lo[axis] = lo[axis].max(-p[axis]);
                hi[axis] = hi[axis].min(self.period[axis] - p[axis]);
            }
        }
        let mut poly = vec![lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
        let mut scratch = Vec::with_capacity(16);
        for q in &near {
            let r2 = poly.iter().map(|v| v.length_squared()).fold(0.0, f64::max);
            if 0.25 * q.length_squared() >= r2 {
                break;
            }
            clip_half_plane(&poly, *q, &mut scratch);
            std::mem::swap(&mut poly, &mut scratch);
        }
        dedup_ring(&mut poly, 1e-12 * self.s);
        let mut out: Vec<DVec2> = poly.into_iter().map(|v| v + p).collect();
        // Boundary vertices exactly on the walls of a non-periodic direction.
        for v in &mut out {
            for axis in 0..2 {
                if !self.periodic[axis] {
                    v[axis] = v[axis].clamp(0.0, self.period[axis]);
                }
            }
        }
        out
    }
}

/// Clip convex `poly` (local frame, site at the origin) to the half-plane nearer to the
/// origin than to `q`: `x · q ≤ |q|² / 2`. Result in `out`.
fn clip_half_plane(poly: &[DVec2], q: DVec2, out: &mut Vec<DVec2>) {
    out.clear();
    let c = 0.5 * q.length_squared();
    let n = poly.len();
    for k in 0..n {
        let a = poly[k];
        let b = poly[(k + 1) % n];
        let da = a.dot(q) - c;
        let db = b.dot(q) - c;
        if da <= 0.0 {
            out.push(a);
        }
        if (da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
}

/// Remove consecutive (cyclically) vertices closer than `eps`.
fn dedup_ring(poly: &mut Vec<DVec2>, eps: f64) {
    poly.dedup_by(|b, a| a.distance(*b) <= eps);
    while poly.len() > 1 && poly[0].distance(poly[poly.len() - 1]) <= eps {
        poly.pop();
    }
}
