//! Overlap of two convex polygons: area, centroid and contact line.
//!
//! The overlap is computed by clipping polygon `a` against every edge of polygon `b`
//! (Sutherland–Hodgman), keeping for each edge of the clipped polygon a label that says
//! whether it lies on the boundary of `a` or of `b`. From the labels:
//!
//! * the **contact line** `S` is the sum of the overlap's edges that lie on `b`'s
//!   boundary (they are inside `a`). With two boundary crossings P1, P2 this is exactly the
//!   chord P1P2 of the paper; with four or more crossings (grains crossed like an X, or
//!   several shallow intersections) it is the sum of the chords, which keeps the normal
//!   continuous when crossings appear or vanish;
//! * the normal `n̂ = perp(S)/|S|` points from `a` into `b`, so the elastic force on `b`
//!   is `+k_n δ n̂`.
//!
//! Degenerate input (touching edges, a vertex on an edge, coincident vertices, near-zero
//! area) never panics and never produces NaN: intersections are only formed where the
//! signed distances of an edge's ends have strictly opposite signs, so the division is by
//! a non-zero number. One polygon lying wholly inside the other has no boundary crossing
//! and `S = 0`; it is returned as [`OverlapKind::Contained`] so the caller can report a
//! time-step failure. Likewise a polygon piercing the other like an X (four crossings,
//! chords cancelling) is [`OverlapKind::Pierced`]. Both get a fallback normal along the
//! line between the vertex means and `δ = sqrt(a)`.

use glam::DVec2;

/// Initial capacity of the scratch buffers (an overlap has at most the sum of both
/// polygons' vertex counts; longer inputs grow the buffers once).
const INLINE: usize = 32;

/// How two polygons overlap.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OverlapKind {
    /// The boundaries cross; the contact line is well defined.
    Crossing,
    /// One polygon lies inside the other: no boundary crossing, `S = 0`.
    Contained,
    /// The boundaries cross four or more times and the chords cancel (one polygon pierces
    /// the other like an X): `S ≈ 0`, no contact line.
    Pierced,
}

/// The overlap region of two convex polygons.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overlap {
    /// Overlap area, m².
    pub area: f64,
    /// Centroid of the overlap area (point of application of the contact force), m.
    pub centroid: DVec2,
    /// Contact line vector `S` (sum of the chords), m. Zero unless [`OverlapKind::Crossing`].
    pub chord: DVec2,
    /// First and last crossing point of the boundaries (P1, P2), m. With two crossings
    /// `p2 − p1 = chord`.
    pub p1: DVec2,
    /// See [`Overlap::p1`].
    pub p2: DVec2,
    /// Unit normal from `a` into `b`. For a contained overlap it is the direction between
    /// the two vertex means (a fallback; the configuration is a time-step failure).
    pub normal: DVec2,
    /// Extent of the overlap polygon along `normal`, m (penetration depth).
    pub penetration: f64,
    /// Whether the boundaries cross.
    pub kind: OverlapKind,
}

impl Overlap {
    /// Deformation length `δ = a/|S|`, m (paper, eq. 1). For a contained overlap,
    /// `sqrt(area)` (a bounded fallback).
    pub fn depth(&self) -> f64 {
        let s = self.chord.length();
        match self.kind {
            OverlapKind::Crossing if s > 0.0 => self.area / s,
            _ => self.area.sqrt(),
        }
    }

    /// Unit tangent `t̂ = S/|S|` (the normal rotated clockwise by 90°).
    pub fn tangent(&self) -> DVec2 {
        DVec2::new(self.normal.y, -self.normal.x)
    }
}

/// Edge label: which polygon's boundary an edge of the clipped polygon lies on.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Side {
    A,
    B,
}

#[inline]
pub(crate) fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

type Labelled = Vec<(DVec2, Side)>;

thread_local! {
    /// Per-thread scratch buffers for the clipping, reused so a step allocates nothing.
    static SCRATCH: std::cell::RefCell<(Labelled, Labelled)> =
        std::cell::RefCell::new((Vec::with_capacity(INLINE), Vec::with_capacity(INLINE)));
}

/// Overlap of two convex counter-clockwise polygons given in the same frame.
///
/// `area_floor` (m²) is the smallest area reported as an overlap; pass a tiny positive
/// number relative to the grain area (e.g. `1e-14 × area`). Returns `None` when the
/// polygons do not overlap by more than that.
pub fn overlap_convex(a: &[DVec2], b: &[DVec2], area_floor: f64) -> Option<Overlap> {
    if a.len() < 3 || b.len() < 3 {
        return None;
    }
    SCRATCH.with(|s| {
        let mut s = s.borrow_mut();
        let (cur, nxt) = &mut *s;
        clip(a, b, cur, nxt);
        summarize(cur, a, b, DVec2::ZERO, area_floor)
    })
}

/// Clip `a` by every edge of `b`; result in `out` as (vertex, label of the edge arriving
/// at that vertex).
fn clip(a: &[DVec2], b: &[DVec2], out: &mut Vec<(DVec2, Side)>, tmp: &mut Vec<(DVec2, Side)>) {
    out.clear();
    out.extend(a.iter().map(|p| (*p, Side::A)));
    let nb = b.len();
    for k in 0..nb {
        if out.is_empty() {
            return;
        }
        let e0 = b[k];
        let e1 = b[(k + 1) % nb];
        let dir = e1 - e0;
        let len = dir.length();
        if !(len > 0.0) {
            continue; // repeated vertex in b: no edge to clip by
        }
        let dir = dir / len;
        tmp.clear();
        let n = out.len();
        for i in 0..n {
            let (p, _) = out[i];
            let (q, lq) = out[(i + 1) % n];
            let dp = cross(dir, p - e0);
            let dq = cross(dir, q - e0);
            let p_in = dp >= 0.0;
            let q_in = dq >= 0.0;
            match (p_in, q_in) {
                (true, true) => tmp.push((q, lq)),
                (true, false) => {
                    // dp ≥ 0 > dq, so dp − dq > 0.
                    let t = dp / (dp - dq);
                    tmp.push((p + (q - p) * t, lq));
                }
                (false, true) => {
                    // dq ≥ 0 > dp, so dq − dp > 0.
                    let t = dp / (dp - dq);
                    tmp.push((p + (q - p) * t, Side::B));
                    tmp.push((q, lq));
                }
                (false, false) => {}
            }
        }
        std::mem::swap(out, tmp);
    }
}

/// Area, centroid and chord of a labelled clipped polygon; `b` is used shifted by `shift`
/// (only in the fallback normal of a contained overlap).
pub(crate) fn summarize(
    poly: &[(DVec2, Side)],
    a: &[DVec2],
    b: &[DVec2],
    shift: DVec2,
    area_floor: f64,
) -> Option<Overlap> {
    let n = poly.len();
    if n < 3 {
        return None;
    }
    let o = poly[0].0;
    let mut a2 = 0.0;
    let mut c = DVec2::ZERO;
    let mut chord = DVec2::ZERO;
    let mut first_cross: Option<DVec2> = None;
    let mut last_cross = o;
    for i in 0..n {
        let (p, lp) = poly[i];
        let (q, lq) = poly[if i + 1 == n { 0 } else { i + 1 }];
        let (pp, qq) = (p - o, q - o);
        let w = cross(pp, qq);
        a2 += w;
        c += (pp + qq) * w;
        // lq is the label of the edge p → q.
        if lq == Side::B {
            chord += q - p;
        }
        // A crossing point is where the boundary label changes.
        if lp != lq {
            if first_cross.is_none() {
                first_cross = Some(p);
            }
            last_cross = p;
        }
    }
    let area = 0.5 * a2;
    if !(area > area_floor) || !area.is_finite() {
        return None;
    }
    let centroid = o + c / (3.0 * a2);
    let chord_len = chord.length();
    // A chord shorter than round-off relative to the overlap size means no crossing.
    let scale = area.sqrt();
    if first_cross.is_some() && chord_len > 1e-12 * scale {
        let normal = DVec2::new(-chord.y, chord.x) / chord_len;
        // Order the crossings so that p2 − p1 is along the chord.
        let (mut p1, mut p2) = (first_cross.unwrap_or(o), last_cross);
        if (p2 - p1).dot(chord) < 0.0 {
            std::mem::swap(&mut p1, &mut p2);
        }
        let penetration = extent(poly, normal);
        Some(Overlap { area, centroid, chord, p1, p2, normal, penetration, kind: OverlapKind::Crossing })
    } else {
        let kind = if first_cross.is_some() { OverlapKind::Pierced } else { OverlapKind::Contained };
        let ma = a.iter().fold(DVec2::ZERO, |s, p| s + *p) / a.len() as f64;
        let mb = b.iter().fold(DVec2::ZERO, |s, p| s + (*p + shift)) / b.len() as f64;
        let d = mb - ma;
        let normal = if d.length() > 0.0 { d / d.length() } else { DVec2::X };
        Some(Overlap {
            area,
            centroid,
            chord: DVec2::ZERO,
            p1: centroid,
            p2: centroid,
            normal,
            penetration: extent(poly, normal),
            kind,
        })
    }
}

/// Width of a polygon along a unit direction, m.
fn extent(poly: &[(DVec2, Side)], dir: DVec2) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (p, _) in poly {
        let s = p.dot(dir);
        lo = lo.min(s);
        hi = hi.max(s);
    }
    (hi - lo).max(0.0)
}
