//! The neighbour (Verlet) list: every pair of grains whose bounding circles are closer than
//! a skin `s`, kept until some grain has moved more than `s/2` since the build (bounding
//! circles do not change under rotation, so any pair whose circles overlap is then still in
//! the list).
//!
//! **Strategies.** Which pairs to test is a [`NeighbourStrategy`]'s choice: at each build it
//! offers candidate pairs of slots to a [`PairSink`], which keeps a candidate only if the
//! circles are within the skin (minimum image in a periodic cell) and not both grains are
//! wall members (rigid walls do not act on each other), and a large rigid wall member (a
//! wall of one long rectangle, which never rotates) in a cell that is not periodic only
//! with the grains whose centre lies within their radius plus the skin of its polygon. The
//! list is then sorted by key and duplicates dropped, so **any strategy that offers every
//! pair within reach gives the same list, and the same bits, as any other**; one that
//! misses a pair misses its contacts. The default is [`CellList`]; [`AllPairs`] tests every
//! pair (the referee). A strategy is called once per build (every few hundred steps), so
//! it is a boxed trait object; the test of each candidate is inlined.
//!
//! Pairs are stored with the smaller [`ParticleId`](crate::components::ParticleId) first and
//! sorted by `(id_i, id_j)`; each keeps the periodic shift of its build in the unwrapped
//! frame as a whole number of periods (`k₀`), so the shift in the wrapped frame of any later
//! step is `(k₀ + n_j − n_i) L` with the grains' image counts `n` — one product of an integer
//! and L, the very bits of the minimum-image shift `−L round(Δx/L)` a list built at that step
//! would give (a sum `s₀ + (n_j − n_i) L` of floats is not exact once the image counts differ
//! by 3 or more, which would make a result depend on when the list was last built).

mod cell_list;

use glam::DVec2;

use super::bodies::{Body, FREE};
use crate::params::PeriodicX;
pub use cell_list::CellList;

/// A grain is "large" when its bounding radius exceeds this many median radii.
pub const LARGE_RADIUS_FACTOR: f64 = 3.0;

/// Which pairs of grains a neighbour-list build tests (see the module documentation).
pub trait NeighbourStrategy: Send + Sync + 'static {
    /// Offer to `sink` every pair of distinct slots `(a, b)` whose bounding circles may be
    /// within the skin of each other, [`NeighbourGrains::within_reach`]; extra pairs and
    /// repeats are dropped by the sink, either order of `a` and `b` will do.
    fn candidates(&mut self, grains: &NeighbourGrains, sink: &mut PairSink);

    /// Heap bytes the strategy keeps between builds (for [`Engine::heap_bytes`](super::Engine::heap_bytes)).
    fn heap_bytes(&self) -> usize {
        0
    }
}

/// The grains as a strategy sees them at a build, by slot (`0..len()`): wrapped centres,
/// bounding radii, whether each is a wall member.
pub struct NeighbourGrains<'a> {
    bodies: &'a [Body],
    periodic: Option<PeriodicX>,
    skin: f64,
    large: f64,
}

impl NeighbourGrains<'_> {
    /// Number of grains (wall members included).
    pub fn len(&self) -> usize {
        self.bodies.len()
    }
    /// Whether there are no grains.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }
    /// Centre of slot `k` (wrapped into a periodic cell), m.
    pub fn centre(&self, k: usize) -> DVec2 {
        self.bodies[k].x
    }
    /// Bounding radius of slot `k`, m.
    pub fn radius(&self, k: usize) -> f64 {
        self.bodies[k].radius
    }
    /// Whether slot `k` is a member of a wall.
    pub fn is_wall_member(&self, k: usize) -> bool {
        self.bodies[k].wall != FREE
    }
    /// The periodic cell along x, if any.
    pub fn periodic(&self) -> Option<PeriodicX> {
        self.periodic
    }
    /// The skin, m.
    pub fn skin(&self) -> f64 {
        self.skin
    }
    /// Radius above which a grain is large ([`LARGE_RADIUS_FACTOR`] median radii), m.
    pub fn large_radius(&self) -> f64 {
        self.large
    }
    /// Minimum-image shift along x of slot `b`'s centre towards slot `a`'s, m.
    pub fn shift(&self, a: usize, b: usize) -> f64 {
        self.periodic.map_or(0.0, |p| p.min_image_shift(self.bodies[a].x.x, self.bodies[b].x.x))
    }
    /// Whether the bounding circles of `a` and `b` (minimum image) are within the skin.
    #[inline]
    pub fn within_reach(&self, a: usize, b: usize) -> bool {
        self.shift_within_reach(a, b).is_some()
    }
    /// The minimum-image shift of `b` towards `a` (m) when their circles are within the skin.
    #[inline]
    fn shift_within_reach(&self, a: usize, b: usize) -> Option<f64> {
        let (ba, bb) = (&self.bodies[a], &self.bodies[b]);
        let shift = self.shift(a, b);
        let reach = ba.radius + bb.radius + self.skin;
        ((bb.x + DVec2::new(shift, 0.0) - ba.x).length_squared() <= reach * reach).then_some(shift)
    }
}

/// One listed pair of grain slots.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ListedPair {
    /// Slot of the grain with the smaller id.
    pub i: u32,
    /// Slot of the other grain.
    pub j: u32,
    /// Periodic shift of `j` in the unwrapped frame, in periods (x only).
    pub periods0: i64,
    /// `(id_i << 32) | id_j`.
    pub key: u64,
}

/// Where a strategy puts its candidates: each is tested and, if kept, listed.
pub struct PairSink<'a> {
    grains: &'a NeighbourGrains<'a>,
    vertices: &'a [DVec2],
    ranges: &'a [(u32, u32)],
    ids: &'a [u32],
    out: &'a mut Vec<ListedPair>,
}

impl PairSink<'_> {
    /// Offer the pair of slots `(a, b)`.
    #[inline]
    pub fn push(&mut self, a: u32, b: u32) {
        let (a, b) = (a as usize, b as usize);
        let g = self.grains;
        if a == b || (g.is_wall_member(a) && g.is_wall_member(b)) {
            return;
        }
        let Some(shift) = g.shift_within_reach(a, b) else { return };
        let (large_a, large_b) = (g.radius(a) > g.large, g.radius(b) > g.large);
        if large_a != large_b && g.periodic.is_none() {
            let (l, m) = if large_a { (a, b) } else { (b, a) };
            let (v0, v1) = self.ranges[l];
            let poly = &self.vertices[v0 as usize..v1 as usize];
            if g.is_wall_member(l) && gap_lower_bound(poly, g.centre(m)) > g.radius(m) + g.skin {
                return;
            }
        }
        // Smaller id first; the shift always moves the second grain.
        let ids = self.ids;
        let (i, j, s) = if ids[a] < ids[b] { (a, b, shift) } else { (b, a, -shift) };
        let periods0 = match g.periodic {
            Some(p) => (s / p.width).round() as i64 - (g.bodies[j].image - g.bodies[i].image) as i64,
            None => 0,
        };
        self.out.push(ListedPair { i: i as u32, j: j as u32, periods0, key: ((ids[i] as u64) << 32) | ids[j] as u64 });
    }
}

/// Every pair tested: the referee of the other strategies (O(N²) per build).
#[derive(Clone, Copy, Debug, Default)]
pub struct AllPairs;

impl NeighbourStrategy for AllPairs {
    fn candidates(&mut self, grains: &NeighbourGrains, sink: &mut PairSink) {
        for a in 0..grains.len() as u32 {
            for b in a + 1..grains.len() as u32 {
                sink.push(a, b);
            }
        }
    }
}

/// The engine's strategy (a box, so the engine stays one type; default [`CellList`]).
pub(crate) struct Strategy(pub(crate) Box<dyn NeighbourStrategy>);

impl Default for Strategy {
    fn default() -> Self {
        Self(Box::new(CellList::default()))
    }
}

/// The median bounding radius of the grains, m.
pub fn median_radius(bodies: &[Body], scratch: &mut Vec<f64>) -> f64 {
    scratch.clear();
    scratch.extend(bodies.iter().map(|b| b.radius));
    if scratch.is_empty() {
        return 0.0;
    }
    let mid = scratch.len() / 2;
    *scratch.select_nth_unstable_by(mid, |a, b| a.total_cmp(b)).1
}

/// A lower bound of the distance from `p` to the convex polygon `poly`: the largest signed
/// distance of `p` outside an edge's line, m (≤ 0 inside).
fn gap_lower_bound(poly: &[DVec2], p: DVec2) -> f64 {
    let area2: f64 = (0..poly.len()).map(|k| poly[k].perp_dot(poly[(k + 1) % poly.len()])).sum();
    let sign = if area2 >= 0.0 { 1.0 } else { -1.0 };
    (0..poly.len())
        .map(|k| {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            let e = b - a;
            sign * e.perp_dot(p - a) / -e.length()
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Build the list for the current (wrapped) positions into `out`, sorted by key, with the
/// candidates of `strategy`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn build_list(
    strategy: &mut dyn NeighbourStrategy,
    bodies: &[Body],
    vertices: &[DVec2],
    ranges: &[(u32, u32)],
    ids: &[u32],
    periodic: Option<PeriodicX>,
    skin: f64,
    radii: &mut Vec<f64>,
    out: &mut Vec<ListedPair>,
) {
    out.clear();
    if bodies.len() < 2 {
        return;
    }
    let large = LARGE_RADIUS_FACTOR * median_radius(bodies, radii);
    let grains = NeighbourGrains { bodies, periodic, skin, large };
    strategy.candidates(&grains, &mut PairSink { grains: &grains, vertices, ranges, ids, out });
    out.sort_unstable_by_key(|p| p.key);
    out.dedup_by_key(|p| p.key);
}
