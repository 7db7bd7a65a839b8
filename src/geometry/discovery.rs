//! Discovery of the two-crossing topology of two convex polygons ([`super::crossing`]):
//! which vertices of each lie inside the other, the edges where the boundaries cross, and a
//! **clearance** — a lower bound of how far any vertex lies from the other polygon's
//! boundary. The topology is a function of which vertices lie inside the other polygon, and
//! a vertex changes side only by crossing that boundary; so while the two polygons have
//! moved, relative to each other, by less than the clearance, the topology holds.
//!
//! [`discover_within`] is given the polygons' bounding circles: a vertex outside the other's
//! circle is outside it, its clearance at least its distance to the circle, and its
//! distances to the other's edges are formed only where the crossing edges need them.

use glam::DVec2;

use super::crossing::{Crossings, Discovery, MAX_CROSSING_VERTICES, next};
use super::overlap::cross;

/// Vertex count up to which [`discover`] works on 8 × 8 tables (most grains).
const SMALL: usize = 8;

/// A polygon's edges as the distance tests use them: each edge's start, direction and
/// inverse length (`p + shift`), formed once per discovery by the operations a vertex would
/// use, so the distances are those of forming them per vertex.
struct Edges<const N: usize> {
    start: [DVec2; N],
    dir: [DVec2; N],
    inv_len: [f64; N],
    n: usize,
}

impl<const N: usize> Edges<N> {
    /// `None` if an edge is degenerate (zero or non-finite length).
    #[inline(always)]
    fn of(p: &[DVec2], shift: DVec2) -> Option<Self> {
        let n = p.len();
        let mut e = Self { start: [DVec2::ZERO; N], dir: [DVec2::ZERO; N], inv_len: [0.0; N], n };
        let ends = p.iter().zip(p[1..].iter().chain(&p[..1]));
        for ((((v, w), start), dir), inv_len) in ends.zip(&mut e.start).zip(&mut e.dir).zip(&mut e.inv_len) {
            let l = (*w - *v).length();
            if !(l > 0.0) || !l.is_finite() {
                return None;
            }
            *inv_len = 1.0 / l;
            *start = *v + shift;
            *dir = (*w + shift) - *start;
        }
        Some(e)
    }

    /// Signed distances (unnormalised: × edge length) of `v` to the edge lines, positive
    /// inside, into `row`; returns the smallest and the largest violation, normalised (m).
    #[inline(always)]
    fn row(&self, v: DVec2, row: &mut [f64; N]) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let edges = self.start[..self.n].iter().zip(&self.dir[..self.n]).zip(&self.inv_len[..self.n]);
        for (out, ((e0, dir), inv_len)) in row[..self.n].iter_mut().zip(edges) {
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
        (lo, hi)
    }
}

/// A polygon's bounding circle: its centre and radius, m.
pub type BoundingCircle = (DVec2, f64);

/// Margin by which a bounding circle is widened before a vertex outside it is taken to be
/// outside the polygon (relative to the radius; far above the vertices' round-off).
const CULL_MARGIN: f64 = 1e-9;

/// Classify the vertices of `p + sp` against the polygon whose edges are `q`: each vertex's
/// row of distances, whether it is inside, and the clearance (m) of them all. A vertex
/// outside `q`'s bounding circle (`circle`: centre with `q`'s shift applied, radius,
/// widened by [`CULL_MARGIN`]) is outside: its row is not formed (`culled`) and its
/// clearance is its distance to the circle, a lower bound of its distance to the polygon.
fn classify<const N: usize>(
    p: &[DVec2],
    sp: DVec2,
    q: &Edges<N>,
    circle: Option<BoundingCircle>,
    d: &mut [[f64; N]; N],
    inside: &mut [bool; N],
    culled: &mut [bool; N],
) -> f64 {
    let (centre, reach) = circle.map_or((DVec2::ZERO, f64::INFINITY), |(c, r)| (c, r * (1.0 + CULL_MARGIN)));
    let mut clearance = f64::INFINITY;
    for (((v, row), inside), culled) in p.iter().zip(d.iter_mut()).zip(inside.iter_mut()).zip(culled.iter_mut()) {
        let v = *v + sp;
        let from_centre = (v - centre).length_squared();
        if from_centre > reach * reach {
            (*inside, *culled) = (false, true);
            clearance = clearance.min(from_centre.sqrt() - reach);
            continue;
        }
        let (lo, hi) = q.row(v, row);
        *inside = lo >= 0.0;
        // Inside: distance to the boundary is the smallest edge distance; outside: the
        // distance to the polygon is at least the largest violation.
        clearance = clearance.min(if *inside { lo } else { hi });
    }
    clearance
}

/// Form the rows of `rows` that were culled (vertices of `p + sp` against `q`).
fn fill_rows<const N: usize>(
    p: &[DVec2],
    sp: DVec2,
    q: &Edges<N>,
    d: &mut [[f64; N]; N],
    culled: &mut [bool; N],
    rows: [usize; 4],
) {
    for k in rows {
        if culled[k] {
            q.row(p[k] + sp, &mut d[k]);
            culled[k] = false;
        }
    }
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
    discover_within(a, None, b, None, shift)
}

/// [`discover`] with the polygons' bounding circles (centre of `b`'s before the shift,
/// radius; m): the vertices outside the other's circle are outside it without testing its
/// edges. The topology is [`discover`]'s; the clearance is a lower bound as there (for such
/// a vertex, its distance to the circle instead of its largest edge violation).
pub fn discover_within(
    a: &[DVec2],
    a_circle: Option<BoundingCircle>,
    b: &[DVec2],
    b_circle: Option<BoundingCircle>,
    shift: DVec2,
) -> Discovery {
    let (na, nb) = (a.len(), b.len());
    if na < 3 || nb < 3 || na > MAX_CROSSING_VERTICES || nb > MAX_CROSSING_VERTICES {
        return Discovery::Other;
    }
    let b_circle = b_circle.map(|(c, r)| (c + shift, r));
    if na <= SMALL && nb <= SMALL {
        discover_in::<SMALL>(a, b, [a_circle, b_circle], shift)
    } else {
        discover_in::<MAX_CROSSING_VERTICES>(a, b, [a_circle, b_circle], shift)
    }
}

/// [`discover_within`] on `N × N` tables (`N` at least both vertex counts; the circles of
/// `a` and of `b`, `b`'s shifted).
fn discover_in<const N: usize>(
    a: &[DVec2],
    b: &[DVec2],
    circles: [Option<BoundingCircle>; 2],
    shift: DVec2,
) -> Discovery {
    let [a_circle, b_circle] = circles;
    let (na, nb) = (a.len(), b.len());
    let mut da = [[0.0; N]; N];
    let mut db = [[0.0; N]; N];
    let (mut in_a, mut in_b) = ([false; N], [false; N]);
    let (mut culled_a, mut culled_b) = ([false; N], [false; N]);
    let Some(edges_b) = Edges::<N>::of(b, shift) else { return Discovery::Other };
    let Some(edges_a) = Edges::<N>::of(a, DVec2::ZERO) else { return Discovery::Other };
    // da[i][k]: a's vertex i against b's edge k; db[j][k]: b's vertex j against a's edge k.
    let ca = classify(a, DVec2::ZERO, &edges_b, b_circle, &mut da, &mut in_a, &mut culled_a);
    let cb = classify(b, shift, &edges_a, a_circle, &mut db, &mut in_b, &mut culled_b);
    let (in_a, in_b) = (&in_a[..na], &in_b[..nb]);
    let (a_count, b_count) = (in_a.iter().filter(|x| **x).count(), in_b.iter().filter(|x| **x).count());
    if a_count == na || b_count == nb || a_count + b_count == 0 {
        return Discovery::Other; // contained, or no vertex inside (apart or crossed like an X)
    }
    // a's transitions give a_in, a_out; b's give b_out (b enters a at X_out) and b_in.
    let ta = if a_count > 0 { Some(transitions(in_a)) } else { None };
    let tb = if b_count > 0 { Some(transitions(in_b)) } else { None };
    // The rows the crossing edges are found from: both ends of each transition edge.
    let ends = |s: usize, e: usize, n: usize| [s, next(s, n), e, next(e, n)];
    let (a_in, a_out, b_in, b_out) = match (ta, tb) {
        (Some(Some((ai, ao))), Some(Some((bo, bi)))) => {
            fill_rows(a, DVec2::ZERO, &edges_b, &mut da, &mut culled_a, ends(ai, ao, na));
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
            fill_rows(a, DVec2::ZERO, &edges_b, &mut da, &mut culled_a, ends(ai, ao, na));
            // No vertex of b inside a: both crossings on one edge of b.
            let Some(k) = crossed_edge(&da, ai, next(ai, na), nb, true) else { return Discovery::Other };
            let Some(l) = crossed_edge(&da, ao, next(ao, na), nb, false) else { return Discovery::Other };
            if k != l {
                return Discovery::Other;
            }
            (ai, ao, k, k)
        }
        (None, Some(Some((bo, bi)))) => {
            fill_rows(b, shift, &edges_a, &mut db, &mut culled_b, ends(bo, bi, nb));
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
