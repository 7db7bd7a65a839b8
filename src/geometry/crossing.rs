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
//! [`discover`](super::discover) finds the topology and a clearance
//! ([`super::discovery`]); while the polygons have moved, relative to each other, by less
//! than the clearance, the topology holds and [`overlap_from_crossings`] gives the overlap —
//! the same numbers a new discovery would give, since the geometry is always computed by
//! this one formula.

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

/// What [`discover`](super::discover) found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Discovery {
    /// Two crossings, with the topology and its clearance (m).
    TwoCrossings(Crossings, f64),
    /// Anything else (apart, contained, four or more crossings, degenerate edges): clip.
    Other,
}

#[inline]
pub(super) fn next(k: usize, n: usize) -> usize {
    if k + 1 == n { 0 } else { k + 1 }
}

/// The edge of `p` that starts at vertex `k`: its two ends.
#[inline(always)]
fn edge(p: &[DVec2], k: usize) -> (DVec2, DVec2) {
    match (p.get(k), p.get(k + 1)) {
        (Some(&s), Some(&e)) => (s, e),
        (Some(&s), None) => (s, p[0]),
        _ => panic!("edge {k} of a polygon of {} vertices", p.len()),
    }
}

/// Where `a`'s edge `ka` meets the line of `b`'s edge `kb` (`b` shifted), by the clip's
/// formula; `None` if the edge does not cross the line.
#[inline(always)]
fn crossing_point(a: &[DVec2], ka: usize, b: &[DVec2], kb: usize, shift: DVec2) -> Option<DVec2> {
    let ((p, q), (b0, b1)) = (edge(a, ka), edge(b, kb));
    let e0 = b0 + shift;
    let dir = b1 + shift - e0;
    let (dp, dq) = (cross(dir, p - e0), cross(dir, q - e0));
    if (dp >= 0.0) == (dq >= 0.0) {
        return None;
    }
    Some(p + (q - p) * (dp / (dp - dq)))
}

/// The overlap of `a` and `b + shift` for the topology `t` (`area_floor` in m², as for the
/// clip). `None` when the crossings are no longer there or the result is degenerate: the
/// caller clips instead. `extent`: whether to compute [`Overlap::penetration`] (else 0).
#[inline(always)]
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
