//! The overlap of two convex polygons whose boundaries cross exactly twice, computed from
//! which edges cross ("the topology") instead of by clipping.
//!
//! Walking `a`'s boundary counter-clockwise, it enters `b` at `X_in` (on `a`'s edge
//! `a_in → a_in+1` and `b`'s edge `b_in`), runs through the vertices of `a` inside `b`, leaves
//! at `X_out` (edges `a_out`, `b_out`), and the overlap closes along `b`'s boundary through
//! `b`'s vertices inside `a`. So the overlap polygon is
//! `X_in, a[a_in+1 ..= a_out], X_out, b[b_out+1 ..= b_in]`, its contact line is
//! `S = X_in − X_out` (the part on `b`'s boundary, as in [`super::overlap_convex`]), and each
//! crossing is where an edge of one meets the line of an edge of the other, with the
//! clip's formula `t = d₀/(d₀ − d₁)`.
//!
//! [`discover`] finds the topology and a **clearance**: a lower bound of how far any vertex
//! lies from the other polygon's boundary. The topology is a function of which vertices lie
//! inside the other polygon, and a vertex changes side only by crossing that boundary; so
//! while the two polygons have moved, relative to each other, by less than the clearance,
//! the topology holds and [`overlap_from_crossings`] gives the overlap — the same numbers a
//! new discovery would give, since the geometry is always computed by this one formula.

use glam::DVec2;

use super::overlap::{Overlap, OverlapKind, cross};

/// Largest vertex count of either polygon handled here (larger ones are clipped).
pub const MAX_CROSSING_VERTICES: usize = 16;

/// Which edges cross (vertex indices of each edge's start).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Crossings {
    /// `a`'s edge where its boundary enters `b`.
    pub a_in: u8,
    /// `b`'s edge crossed there.
    pub b_in: u8,
    /// `a`'s edge where its boundary leaves `b`.
    pub a_out: u8,
    /// `b`'s edge crossed there.
    pub b_out: u8,
}

/// What [`discover`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Discovery {
    /// Two crossings, with the topology and its clearance (m).
    TwoCrossings(Crossings, f64),
    /// Anything else (apart, contained, four or more crossings, degenerate edges): clip.
    Other,
}

#[inline]
fn next(k: usize, n: usize) -> usize {
    if k + 1 == n { 0 } else { k + 1 }
}

/// Vertex count up to which [`discover`] works on 8 × 8 tables (most grains).
const SMALL: usize = 8;

/// Signed distances (unnormalised: × edge length) of the vertices of `p + sp` to the edge
/// lines of `q + sq`, positive inside; whether each vertex is inside; its clearance (m).
/// Each edge's start, direction and inverse length are formed once per call, by the
/// operations a vertex would use, so the distances are those of forming them per vertex.
fn classify<const N: usize>(
    p: &[DVec2],
    sp: DVec2,
    q: &[DVec2],
    sq: DVec2,
    d: &mut [[f64; N]; N],
    inside: &mut [bool; N],
) -> Option<f64> {
    let nq = q.len();
    let (mut start, mut dir, mut inv_len) = ([DVec2::ZERO; N], [DVec2::ZERO; N], [0.0; N]);
    for k in 0..nq {
        let l = (q[next(k, nq)] - q[k]).length();
        if !(l > 0.0) || !l.is_finite() {
            return None;
        }
        inv_len[k] = 1.0 / l;
        start[k] = q[k] + sq;
        dir[k] = (q[next(k, nq)] + sq) - start[k];
    }
    let mut clearance = f64::INFINITY;
    for ((v, row), inside) in p.iter().zip(d.iter_mut()).zip(inside.iter_mut()) {
        let v = *v + sp;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let edges = start[..nq].iter().zip(&dir[..nq]).zip(&inv_len[..nq]);
        for (out, ((e0, dir), inv_len)) in row[..nq].iter_mut().zip(edges) {
            let c = cross(*dir, v - *e0);
            *out = c;
            let s = c * inv_len;
            // As `min` and `max`, the comparisons keep the running bound for a NaN.
            if s < lo {
                lo = s;
            }
            if -s > hi {
                hi = -s;
            }
        }
        *inside = lo >= 0.0;
        // Inside: distance to the boundary is the smallest edge distance; outside: the
        // distance to the polygon is at least the largest violation.
        clearance = clearance.min(if *inside { lo } else { hi });
    }
    Some(clearance)
}

/// The one edge of `p` entered (`entering`) or left by the boundary crossing, found by
/// Cyrus–Beck on the segment `p[s] → p[s+1]` against `q`: the edge of `q` with the largest
/// entry (smallest exit) parameter.
fn crossed_edge<const N: usize>(d: &[[f64; N]; N], s: usize, e: usize, nq: usize, entering: bool) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for k in 0..nq {
        let (d0, d1) = (d[s][k], d[e][k]);
        let crosses = if entering { d0 < 0.0 && d1 >= 0.0 } else { d0 >= 0.0 && d1 < 0.0 };
        if !crosses {
            continue;
        }
        let t = d0 / (d0 - d1);
        let better = match best {
            None => true,
            Some((_, b)) => {
                if entering {
                    t > b
                } else {
                    t < b
                }
            }
        };
        if better {
            best = Some((k, t));
        }
    }
    best.map(|b| b.0)
}

/// The single out→in and in→out transitions of a cyclic inside/outside sequence: the
/// indices of the edges `(i → i+1)` where they happen. `None` unless there is exactly one
/// of each.
fn transitions(inside: &[bool]) -> Option<(usize, usize)> {
    let n = inside.len();
    let (mut enter, mut leave) = (None, None);
    for i in 0..n {
        match (inside[i], inside[next(i, n)]) {
            (false, true) if enter.replace(i).is_some() => {
                return None;
            }
            (true, false) if leave.replace(i).is_some() => {
                return None;
            }
            _ => {}
        }
    }
    Some((enter?, leave?))
}

/// Find the two-crossing topology of `a` and `b + shift`, if that is what they form.
pub fn discover(a: &[DVec2], b: &[DVec2], shift: DVec2) -> Discovery {
    let (na, nb) = (a.len(), b.len());
    if na < 3 || nb < 3 || na > MAX_CROSSING_VERTICES || nb > MAX_CROSSING_VERTICES {
        return Discovery::Other;
    }
    if na <= SMALL && nb <= SMALL {
        discover_in::<SMALL>(a, b, shift)
    } else {
        discover_in::<MAX_CROSSING_VERTICES>(a, b, shift)
    }
}

/// [`discover`] on `N × N` tables (`N` at least both vertex counts).
fn discover_in<const N: usize>(a: &[DVec2], b: &[DVec2], shift: DVec2) -> Discovery {
    let (na, nb) = (a.len(), b.len());
    let mut da = [[0.0; N]; N];
    let mut db = [[0.0; N]; N];
    let (mut in_a, mut in_b) = ([false; N], [false; N]);
    // da[i][k]: a's vertex i against b's edge k; db[j][k]: b's vertex j against a's edge k.
    let Some(ca) = classify(a, DVec2::ZERO, b, shift, &mut da, &mut in_a) else { return Discovery::Other };
    let Some(cb) = classify(b, shift, a, DVec2::ZERO, &mut db, &mut in_b) else { return Discovery::Other };
    let (in_a, in_b) = (&in_a[..na], &in_b[..nb]);
    let (a_count, b_count) = (in_a.iter().filter(|x| **x).count(), in_b.iter().filter(|x| **x).count());
    if a_count == na || b_count == nb || a_count + b_count == 0 {
        return Discovery::Other; // contained, or no vertex inside (apart or crossed like an X)
    }
    // a's transitions give a_in, a_out; b's give b_out (b enters a at X_out) and b_in.
    let ta = if a_count > 0 { Some(transitions(in_a)) } else { None };
    let tb = if b_count > 0 { Some(transitions(in_b)) } else { None };
    let (a_in, a_out, b_in, b_out) = match (ta, tb) {
        (Some(Some((ai, ao))), Some(Some((bo, bi)))) => {
            // The edges of b that a's crossing edges actually meet must be b's own
            // transitions; otherwise the boundaries cross more than twice.
            let k = crossed_edge(&da, ai, next(ai, na), nb, true);
            let l = crossed_edge(&da, ao, next(ao, na), nb, false);
            if k != Some(bi) || l != Some(bo) {
                return Discovery::Other;
            }
            (ai, ao, bi, bo)
        }
        (Some(Some((ai, ao))), None) => {
            // No vertex of b inside a: both crossings on one edge of b.
            let Some(k) = crossed_edge(&da, ai, next(ai, na), nb, true) else { return Discovery::Other };
            let Some(l) = crossed_edge(&da, ao, next(ao, na), nb, false) else { return Discovery::Other };
            if k != l {
                return Discovery::Other;
            }
            (ai, ao, k, k)
        }
        (None, Some(Some((bo, bi)))) => {
            let Some(k) = crossed_edge(&db, bo, next(bo, nb), na, true) else { return Discovery::Other };
            let Some(l) = crossed_edge(&db, bi, next(bi, nb), na, false) else { return Discovery::Other };
            if k != l {
                return Discovery::Other;
            }
            (l, k, bi, bo)
        }
        _ => return Discovery::Other,
    };
    let t = Crossings { a_in: a_in as u8, b_in: b_in as u8, a_out: a_out as u8, b_out: b_out as u8 };
    Discovery::TwoCrossings(t, ca.min(cb))
}

/// Where `a`'s edge `ka` meets the line of `b`'s edge `kb` (`b` shifted), by the clip's
/// formula; `None` if the edge does not cross the line.
#[inline(always)]
fn crossing_point(a: &[DVec2], ka: usize, b: &[DVec2], kb: usize, shift: DVec2) -> Option<DVec2> {
    let (p, q) = (a[ka], a[next(ka, a.len())]);
    let e0 = b[kb] + shift;
    let dir = b[next(kb, b.len())] + shift - e0;
    let (dp, dq) = (cross(dir, p - e0), cross(dir, q - e0));
    if (dp >= 0.0) == (dq >= 0.0) {
        return None;
    }
    Some(p + (q - p) * (dp / (dp - dq)))
}

/// The overlap of `a` and `b + shift` for the topology `t` (`area_floor` in m², as for the
/// clip). `None` when the crossings are no longer there or the result is degenerate: the
/// caller clips instead. `extent`: whether to compute [`Overlap::penetration`] (else 0).
#[inline]
pub fn overlap_from_crossings(
    a: &[DVec2],
    b: &[DVec2],
    shift: DVec2,
    t: &Crossings,
    area_floor: f64,
    extent: bool,
) -> Option<Overlap> {
    let x_in = crossing_point(a, t.a_in as usize, b, t.b_in as usize, shift)?;
    let x_out = crossing_point(a, t.a_out as usize, b, t.b_out as usize, shift)?;
    let o = x_in;
    let (mut a2, mut c) = (0.0, DVec2::ZERO);
    let mut prev = DVec2::ZERO; // x_in − o
    let mut add = |v: DVec2| {
        let q = v - o;
        let w = cross(prev, q);
        a2 += w;
        c += (prev + q) * w;
        prev = q;
    };
    // a's vertices inside b, a_in + 1 ..= a_out; then b's inside a, b_out + 1 ..= b_in.
    let (mut k, na) = (t.a_in as usize, a.len());
    while k != t.a_out as usize {
        k = next(k, na);
        add(a[k]);
    }
    add(x_out);
    let (mut k, nb) = (t.b_out as usize, b.len());
    while k != t.b_in as usize {
        k = next(k, nb);
        add(b[k] + shift);
    }
    add(x_in);
    let area = 0.5 * a2;
    if !(area > area_floor) || !area.is_finite() {
        return None;
    }
    let centroid = o + c / (3.0 * a2);
    let chord = x_in - x_out;
    let chord_len = chord.length();
    if !(chord_len > 1e-12 * area.sqrt()) {
        return None;
    }
    let normal = DVec2::new(-chord.y, chord.x) / chord_len;
    let penetration = if extent { extent_along(a, b, shift, t, x_in, x_out, normal) } else { 0.0 };
    Some(Overlap { area, centroid, chord, p1: x_out, p2: x_in, normal, penetration, kind: OverlapKind::Crossing })
}

/// The vertices of `p` from `after + 1` to `last` (cyclic), none when `after == last`.
fn cyclic_run(p: &[DVec2], after: u8, last: u8) -> impl Iterator<Item = DVec2> + '_ {
    let n = p.len();
    let mut k = after as usize;
    let mut done = after == last;
    std::iter::from_fn(move || {
        if done {
            return None;
        }
        k = next(k, n);
        done = k == last as usize;
        Some(p[k])
    })
}

/// `a`'s vertices inside `b`: `a_in + 1 ..= a_out` (none when both crossings share an edge).
fn a_run<'a>(a: &'a [DVec2], t: &Crossings) -> impl Iterator<Item = DVec2> + 'a {
    cyclic_run(a, t.a_in, t.a_out)
}

/// `b`'s vertices inside `a`, shifted: `b_out + 1 ..= b_in`.
fn b_run<'b>(b: &'b [DVec2], shift: DVec2, t: &Crossings) -> impl Iterator<Item = DVec2> + 'b {
    cyclic_run(b, t.b_out, t.b_in).map(move |v| v + shift)
}

/// Width of the overlap polygon along `normal`, m.
fn extent_along(
    a: &[DVec2],
    b: &[DVec2],
    shift: DVec2,
    t: &Crossings,
    x_in: DVec2,
    x_out: DVec2,
    normal: DVec2,
) -> f64 {
    // Extent along the normal: the crossings and the vertices between them.
    let (mut lo, mut hi) = (x_in.dot(normal).min(x_out.dot(normal)), x_in.dot(normal).max(x_out.dot(normal)));
    let mut extend = |v: DVec2| {
        let s = v.dot(normal);
        lo = lo.min(s);
        hi = hi.max(s);
    };
    for v in a_run(a, t).chain(b_run(b, shift, t)) {
        extend(v);
    }
    (hi - lo).max(0.0)
}
