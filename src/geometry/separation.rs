//! A lower bound of the distance between two convex polygons, from separating axes.
//!
//! Along the outward unit normal `n` of an edge of one polygon, every point of the other
//! lies at least `min_q n·(q − e₀)` beyond that edge's line; that value, when positive, is
//! the width of a strip with the two polygons on either side, so it bounds their distance
//! from below (projection onto a line never lengthens a segment). The largest value over
//! the edges of both polygons is returned, or 0 when no edge separates them.

use glam::DVec2;

/// A lower bound of the distance between convex counter-clockwise polygons `a` and
/// `b + shift`, m (0 when they touch or overlap).
pub fn separation_lower_bound(a: &[DVec2], b: &[DVec2], shift: DVec2) -> f64 {
    let best = edge_gaps(a, b, DVec2::ZERO, shift);
    let best = best.max(edge_gaps(b, a, shift, DVec2::ZERO));
    best.max(0.0)
}

/// The largest gap beyond an edge of `p + sp` to the vertices of `q + sq`, m.
fn edge_gaps(p: &[DVec2], q: &[DVec2], sp: DVec2, sq: DVec2) -> f64 {
    let n = p.len();
    let mut best = f64::NEG_INFINITY;
    for k in 0..n {
        let e0 = p[k] + sp;
        let e1 = p[if k + 1 == n { 0 } else { k + 1 }] + sp;
        let e = e1 - e0;
        let len = e.length();
        if !(len > 0.0) {
            continue;
        }
        // Outward normal of a counter-clockwise polygon: the edge turned clockwise.
        let normal = DVec2::new(e.y, -e.x) / len;
        let mut gap = f64::INFINITY;
        for v in q {
            gap = gap.min(normal.dot(*v + sq - e0));
        }
        best = best.max(gap);
    }
    best
}
