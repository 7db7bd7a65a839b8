//! The fast overlap kernel: the same Sutherland–Hodgman clip as
//! [`overlap_convex`](super::overlap_convex), written for the hot loop.
//!
//! * The second polygon is used shifted by a periodic image (`shift`, m) without being
//!   copied.
//! * Clip edges are not normalised: the inside test `cross(e, p − e₀) ≥ 0` and the crossing
//!   parameter `t = d_p/(d_p − d_q)` do not depend on the edge's length.
//! * Each vertex's signed distance to a clip edge is computed once; there is no `%` in the
//!   inner loops, and the working polygons live in fixed arrays on the stack.
//!
//! It returns what the reference kernel returns, to round-off (the tests compare the two on
//! random and on degenerate polygons). Polygons with more than [`STACK_VERTICES`] vertices
//! between them fall back to the reference kernel.

use glam::DVec2;

use super::overlap::{Overlap, Side, cross, overlap_convex, summarize};

/// Largest `|a| + |b|` handled on the stack (an overlap has at most that many vertices).
pub const STACK_VERTICES: usize = 24;

type Labelled = [(DVec2, Side); STACK_VERTICES];

/// Overlap of convex counter-clockwise polygons `a` and `b + shift` (same frame, m).
/// `area_floor` (m²): smaller overlaps are reported as none.
#[inline]
pub fn overlap_convex_shifted(a: &[DVec2], b: &[DVec2], shift: DVec2, area_floor: f64) -> Option<Overlap> {
    overlap_convex_within(a, None, b, shift, area_floor)
}

/// [`overlap_convex_shifted`] given a disc `(centre, radius)` (m) that contains `a`: a clip
/// edge of `b` whose half-plane contains the whole disc cannot cut `a` (nor what is left of
/// it), and its pass is skipped.
#[inline]
pub fn overlap_convex_within(
    a: &[DVec2],
    a_disc: Option<(DVec2, f64)>,
    b: &[DVec2],
    shift: DVec2,
    area_floor: f64,
) -> Option<Overlap> {
    let (na, nb) = (a.len(), b.len());
    if na < 3 || nb < 3 {
        return None;
    }
    if na + nb > STACK_VERTICES {
        return reference(a, b, shift, area_floor);
    }
    let mut buf_a: Labelled = [(DVec2::ZERO, Side::A); STACK_VERTICES];
    let mut buf_b: Labelled = [(DVec2::ZERO, Side::A); STACK_VERTICES];
    // Double buffering by swapping references (not the arrays).
    let (mut cur, mut nxt) = (&mut buf_a, &mut buf_b);
    let mut dist = [0.0f64; STACK_VERTICES];
    for (c, p) in cur.iter_mut().zip(a) {
        *c = (*p, Side::A);
    }
    let mut n = na;
    for k in 0..nb {
        let e0 = b[k] + shift;
        let e1 = b[if k + 1 == nb { 0 } else { k + 1 }] + shift;
        let dir = e1 - e0;
        if !(dir.x != 0.0 || dir.y != 0.0) || !dir.is_finite() {
            continue; // repeated vertex in b: no edge to clip by
        }
        if let Some((centre, radius)) = a_disc {
            // Every point within `radius` of `centre` is inside: cross(dir, p − e₀) ≥ 0.
            let c = cross(dir, centre - e0);
            if c > 0.0 && c * c >= radius * radius * dir.length_squared() {
                continue;
            }
        }
        for i in 0..n {
            dist[i] = cross(dir, cur[i].0 - e0);
        }
        let mut m = 0;
        for i in 0..n {
            if m + 2 > STACK_VERTICES {
                // Only reachable with round-off on a near-degenerate polygon.
                return reference(a, b, shift, area_floor);
            }
            let i1 = if i + 1 == n { 0 } else { i + 1 };
            let (p, _) = cur[i];
            let (q, lq) = cur[i1];
            let (dp, dq) = (dist[i], dist[i1]);
            match (dp >= 0.0, dq >= 0.0) {
                (true, true) => {
                    nxt[m] = (q, lq);
                    m += 1;
                }
                (true, false) => {
                    let t = dp / (dp - dq);
                    nxt[m] = (p + (q - p) * t, lq);
                    m += 1;
                }
                (false, true) => {
                    let t = dp / (dp - dq);
                    nxt[m] = (p + (q - p) * t, Side::B);
                    nxt[m + 1] = (q, lq);
                    m += 2;
                }
                (false, false) => {}
            }
        }
        if m == 0 {
            return None;
        }
        std::mem::swap(&mut cur, &mut nxt);
        n = m;
    }
    summarize(&cur[..n], a, b, shift, area_floor)
}

/// The reference kernel on a shifted copy of `b` (allocates; for the rare large inputs).
#[cold]
fn reference(a: &[DVec2], b: &[DVec2], shift: DVec2, area_floor: f64) -> Option<Overlap> {
    let moved: Vec<DVec2> = b.iter().map(|q| *q + shift).collect();
    overlap_convex(a, &moved, area_floor)
}
