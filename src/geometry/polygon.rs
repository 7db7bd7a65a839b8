//! Convex polygons: area, centroid, second moments, validation.
//!
//! A polygon is a list of vertices in counter-clockwise order, each vertex once (the
//! first is not repeated). Units are those of the coordinates (metres in a simulation).

use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Twice the signed area contribution of edge `a → b` (shoelace term), m².
#[inline]
fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Signed area of a simple polygon (positive when counter-clockwise), m².
pub fn polygon_area(v: &[DVec2]) -> f64 {
    let n = v.len();
    if n < 3 {
        return 0.0;
    }
    // Shift by the first vertex so large coordinates do not cost precision.
    let o = v[0];
    let mut s = 0.0;
    for k in 1..n - 1 {
        s += cross(v[k] - o, v[k + 1] - o);
    }
    0.5 * s
}

/// Area centroid of a simple polygon, m. Falls back to the vertex mean when the area
/// vanishes (degenerate polygon), so the result is always finite for finite input.
pub fn polygon_centroid(v: &[DVec2]) -> DVec2 {
    let n = v.len();
    if n == 0 {
        return DVec2::ZERO;
    }
    let o = v[0];
    let mut a2 = 0.0;
    let mut c = DVec2::ZERO;
    for k in 1..n.saturating_sub(1) {
        let p = v[k] - o;
        let q = v[k + 1] - o;
        let w = cross(p, q);
        a2 += w;
        c += (p + q) * w;
    }
    let mean = v.iter().fold(DVec2::ZERO, |s, p| s + (*p - o)) / n as f64;
    if a2.abs() <= f64::EPSILON * polygon_scale2(v) {
        return o + mean;
    }
    o + c / (3.0 * a2)
}

/// Square of the largest coordinate extent, m²; used to scale degeneracy tolerances.
fn polygon_scale2(v: &[DVec2]) -> f64 {
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for p in v {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let d = hi - lo;
    d.length_squared().max(f64::MIN_POSITIVE)
}

/// Mass properties of a uniform polygon of areal density `rho` (kg/m²), about its centroid.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MassProperties {
    /// Area, m².
    pub area: f64,
    /// Centroid in the polygon's coordinates, m.
    pub centroid: DVec2,
    /// Mass, kg.
    pub mass: f64,
    /// Polar moment of inertia about the centroid, kg·m².
    pub moment: f64,
    /// Inertia tensor about the centroid, `i_ij = ∫ρ(δ_ij x_k x_k − x_i x_j) dA`, kg·m²,
    /// stored as `[i_xx, i_xy, i_yy]`.
    pub inertia_tensor: [f64; 3],
}

/// Area, centroid, mass, polar moment and inertia tensor of a uniform convex polygon.
pub fn mass_properties(v: &[DVec2], rho: f64) -> MassProperties {
    let area = polygon_area(v);
    let c = polygon_centroid(v);
    // Second moments about the centroid by triangle fans from the centroid.
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    let n = v.len();
    for k in 0..n {
        let p = v[k] - c;
        let q = v[(k + 1) % n] - c;
        let w = cross(p, q);
        sxx += w * (p.x * p.x + p.x * q.x + q.x * q.x);
        syy += w * (p.y * p.y + p.y * q.y + q.y * q.y);
        sxy += w * (2.0 * p.x * p.y + p.x * q.y + q.x * p.y + 2.0 * q.x * q.y);
    }
    // ∫x² dA, ∫y² dA, ∫xy dA.
    let ixx_geo = sxx / 12.0;
    let iyy_geo = syy / 12.0;
    let ixy_geo = sxy / 24.0;
    MassProperties {
        area,
        centroid: c,
        mass: rho * area,
        moment: rho * (ixx_geo + iyy_geo),
        inertia_tensor: [rho * iyy_geo, -rho * ixy_geo, rho * ixx_geo],
    }
}

/// Why a vertex list is not an admissible grain polygon.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PolygonError {
    /// Fewer than three vertices.
    #[error("polygon has {0} vertices, needs at least 3")]
    TooFewVertices(usize),
    /// A coordinate is NaN or infinite.
    #[error("polygon has a non-finite coordinate")]
    NonFinite,
    /// Area is zero or negative (clockwise or degenerate), m².
    #[error("polygon area {0:e} m² is not positive (vertices must be counter-clockwise)")]
    NonPositiveArea(f64),
    /// The polygon turns clockwise at this vertex (not convex).
    #[error("polygon is not convex at vertex {0}")]
    NotConvexAt(usize),
}

/// Check that `v` is a convex polygon with counter-clockwise vertices and positive area.
/// Collinear consecutive vertices are accepted (turn of exactly zero).
pub fn is_convex_ccw(v: &[DVec2]) -> Result<(), PolygonError> {
    let n = v.len();
    if n < 3 {
        return Err(PolygonError::TooFewVertices(n));
    }
    if v.iter().any(|p| !p.is_finite()) {
        return Err(PolygonError::NonFinite);
    }
    let area = polygon_area(v);
    if !(area > 0.0) {
        return Err(PolygonError::NonPositiveArea(area));
    }
    let tol = 1e-12 * polygon_scale2(v);
    for k in 0..n {
        let a = v[(k + n - 1) % n];
        let b = v[k];
        let c = v[(k + 1) % n];
        if cross(b - a, c - b) < -tol {
            return Err(PolygonError::NotConvexAt(k));
        }
    }
    Ok(())
}

/// A validated convex polygon, counter-clockwise, in its own (body) frame, m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Polygon {
    /// Vertices, counter-clockwise, m.
    pub vertices: Vec<DVec2>,
}

impl Polygon {
    /// Validate and wrap a vertex list.
    pub fn new(vertices: Vec<DVec2>) -> Result<Self, PolygonError> {
        is_convex_ccw(&vertices)?;
        Ok(Self { vertices })
    }

    /// The same polygon translated so that its area centroid is the origin, and that centroid.
    pub fn centred(&self) -> (Polygon, DVec2) {
        let c = polygon_centroid(&self.vertices);
        (Polygon { vertices: self.vertices.iter().map(|p| *p - c).collect() }, c)
    }

    /// Area, m².
    pub fn area(&self) -> f64 {
        polygon_area(&self.vertices)
    }

    /// Largest distance from the origin to a vertex, m (bounding radius in the body frame).
    pub fn bounding_radius(&self) -> f64 {
        self.vertices.iter().map(|p| p.length()).fold(0.0, f64::max)
    }
}

/// Regular polygon with `n` vertices on a circle of radius `r` (m), first vertex at
/// angle `phase` (rad), centred at the origin.
pub fn regular_polygon(n: usize, r: f64, phase: f64) -> Polygon {
    let vertices = (0..n)
        .map(|k| {
            let a = phase + std::f64::consts::TAU * k as f64 / n as f64;
            DVec2::new(r * a.cos(), r * a.sin())
        })
        .collect();
    Polygon { vertices }
}

/// Axis-aligned rectangle `w × h` (m) centred at the origin.
pub fn rectangle(w: f64, h: f64) -> Polygon {
    let (a, b) = (0.5 * w, 0.5 * h);
    Polygon { vertices: vec![DVec2::new(-a, -b), DVec2::new(a, -b), DVec2::new(a, b), DVec2::new(-a, b)] }
}
