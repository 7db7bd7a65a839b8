//! The neighbour (Verlet) list: every pair of grains whose bounding circles are closer than
//! a skin `s`, built with a cell list and a half stencil, kept until some grain has moved
//! more than `s/2` since the build (bounding circles do not change under rotation, so any
//! pair whose circles overlap is then still in the list).
//!
//! Pairs are stored with the smaller [`ParticleId`](crate::components::ParticleId) first and
//! sorted by `(id_i, id_j)`; each keeps the periodic shift of its build in the unwrapped
//! frame as a whole number of periods (`k₀`), so the shift in the wrapped frame of any later
//! step is `(k₀ + n_j − n_i) L` with the grains' image counts `n` — one product of an integer
//! and L, the very bits of the minimum-image shift `−L round(Δx/L)` a list built at that step
//! would give (a sum `s₀ + (n_j − n_i) L` of floats is not exact once the image counts differ
//! by 3 or more, which would make a result depend on when the list was last built). Grains
//! whose radius exceeds [`LARGE_RADIUS_FACTOR`] median radii (walls made of one long
//! rectangle) are paired with every grain by a direct test; pairs of two wall members are
//! left out (rigid walls do not act on each other).

use glam::DVec2;

use super::bodies::{Body, FREE};
use crate::params::PeriodicX;

/// A grain is "large" when its bounding radius exceeds this many median radii.
pub const LARGE_RADIUS_FACTOR: f64 = 3.0;

/// The buffers of a counting sort of grains by cell: after [`CellBins::sort`], the grains of
/// cell `c` are `items[start[c]..start[c + 1]]` in slot order and `cell_of[k]` is grain `k`'s
/// cell (`u32::MAX`: not binned).
pub struct CellBins<'a> {
    /// Cell of each grain.
    pub cell_of: &'a mut Vec<u32>,
    /// Start of each cell's run in `items` (one more entry than cells).
    pub start: &'a mut Vec<u32>,
    /// Grain slots by cell.
    pub items: &'a mut Vec<u32>,
    /// Scratch.
    pub fill: &'a mut Vec<u32>,
}

impl CellBins<'_> {
    /// Bin `n` grains into `ncell` cells; `cells` gives each grain's cell or `None`.
    pub fn sort(self, cells: impl Iterator<Item = Option<usize>>, n: usize, ncell: usize) {
        self.start.clear();
        self.start.resize(ncell + 1, 0);
        self.cell_of.clear();
        self.cell_of.resize(n, u32::MAX);
        for (k, c) in cells.enumerate() {
            if let Some(c) = c {
                self.cell_of[k] = c as u32;
                self.start[c + 1] += 1;
            }
        }
        for c in 0..ncell {
            self.start[c + 1] += self.start[c];
        }
        self.items.clear();
        self.items.resize(self.start[ncell] as usize, 0);
        self.fill.clear();
        self.fill.extend_from_slice(self.start);
        for k in 0..n {
            let c = self.cell_of[k];
            if c != u32::MAX {
                self.items[self.fill[c as usize] as usize] = k as u32;
                self.fill[c as usize] += 1;
            }
        }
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

/// Scratch for the cell list, reused between builds.
#[derive(Default, Debug)]
pub struct CellScratch {
    cell_of: Vec<u32>,
    start: Vec<u32>,
    items: Vec<u32>,
    large: Vec<u32>,
    radii: Vec<f64>,
    fill: Vec<u32>,
}

impl CellScratch {
    /// Heap bytes of the grid's arrays.
    pub(crate) fn heap_bytes(&self) -> usize {
        use super::memory::bytes;
        bytes(&self.cell_of)
            + bytes(&self.start)
            + bytes(&self.items)
            + bytes(&self.large)
            + bytes(&self.radii)
            + bytes(&self.fill)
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

/// Minimum-image shift of `xj` towards `xi`, m.
#[inline]
fn wrapped_shift(periodic: Option<PeriodicX>, xi: f64, xj: f64) -> f64 {
    periodic.map_or(0.0, |p| p.min_image_shift(xi, xj))
}

/// `1` for a counter-clockwise polygon, `−1` for a clockwise one.
fn orientation(poly: &[DVec2]) -> f64 {
    let area2: f64 = (0..poly.len()).map(|k| poly[k].perp_dot(poly[(k + 1) % poly.len()])).sum();
    if area2 >= 0.0 { 1.0 } else { -1.0 }
}

/// A lower bound of the distance from `p` to the convex polygon `poly` of orientation
/// `sign` ([`orientation`]): the largest signed distance of `p` outside an edge's line, m
/// (≤ 0 inside).
fn gap_lower_bound(poly: &[DVec2], sign: f64, p: DVec2) -> f64 {
    (0..poly.len())
        .map(|k| {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            let e = b - a;
            sign * e.perp_dot(p - a) / -e.length()
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Build the list for the current (wrapped) positions into `out`, sorted by key. A large
/// wall member (a wall of one long rectangle, which never rotates) in a cell that is not
/// periodic is paired only with the grains whose centre lies within their radius plus the
/// skin of its polygon, not of its bounding circle: both move less than half the skin until
/// the next build, so no pair that can touch is left out.
#[allow(clippy::too_many_arguments)]
pub fn build_list(
    bodies: &[Body],
    vertices: &[DVec2],
    ranges: &[(u32, u32)],
    ids: &[u32],
    periodic: Option<PeriodicX>,
    skin: f64,
    scratch: &mut CellScratch,
    out: &mut Vec<ListedPair>,
) {
    out.clear();
    let n = bodies.len();
    if n < 2 {
        return;
    }
    let median = median_radius(bodies, &mut scratch.radii);
    let limit = LARGE_RADIUS_FACTOR * median;
    let consider = |a: usize, b: usize, out: &mut Vec<ListedPair>| {
        let (ba, bb) = (&bodies[a], &bodies[b]);
        if ba.wall != FREE && bb.wall != FREE {
            return;
        }
        let shift = wrapped_shift(periodic, ba.x.x, bb.x.x);
        let d = bb.x + DVec2::new(shift, 0.0) - ba.x;
        let reach = ba.radius + bb.radius + skin;
        if d.length_squared() > reach * reach {
            return;
        }
        // Smaller id first; the shift always moves the second grain.
        let (i, j, s) = if ids[a] < ids[b] { (a, b, shift) } else { (b, a, -shift) };
        let periods0 = match periodic {
            Some(p) => (s / p.width).round() as i64 - (bodies[j].image - bodies[i].image) as i64,
            None => 0,
        };
        out.push(ListedPair { i: i as u32, j: j as u32, periods0, key: ((ids[i] as u64) << 32) | ids[j] as u64 });
    };
    scratch.large.clear();
    let mut r_max: f64 = 0.0;
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for (k, b) in bodies.iter().enumerate() {
        if b.radius > limit {
            scratch.large.push(k as u32);
        } else {
            r_max = r_max.max(b.radius);
            lo = lo.min(b.x);
            hi = hi.max(b.x);
        }
    }
    let small = n - scratch.large.len();
    let h = 2.0 * r_max + skin;
    let extent = hi - lo;
    let grid = if small > 0 && extent.is_finite() && h > 0.0 && h.is_finite() {
        let (x0, nx, wx) = match periodic {
            Some(p) => (p.x_min, (p.width / h).floor(), h),
            None => (lo.x, (extent.x / h).floor() + 1.0, h),
        };
        let ny = (extent.y / h).floor() + 1.0;
        // A periodic row of fewer than three cells would meet itself in the stencil, and a
        // far-flung grain (or a state gone non-finite) must not blow up the grid: test all
        // pairs directly then. The counts are checked as reals, before any conversion.
        let ok = (periodic.is_none() || nx >= 3.0) && nx * ny <= (4 * small).max(16) as f64;
        ok.then(|| {
            let (nx, ny) = (nx as usize, ny as usize);
            let wx = match periodic {
                Some(p) => p.width / nx as f64,
                None => wx,
            };
            (x0, nx, wx, ny)
        })
    } else {
        None
    };
    match grid {
        Some((x0, nx, wx, ny)) => {
            let cell = |p: DVec2| -> usize {
                let cx = (((p.x - x0) / wx).floor().max(0.0) as usize).min(nx - 1);
                let cy = (((p.y - lo.y) / h).floor().max(0.0) as usize).min(ny - 1);
                cy * nx + cx
            };
            let ncell = nx * ny;
            let s = scratch;
            let cells = bodies.iter().map(|b| (b.radius <= limit).then(|| cell(b.x)));
            let bins =
                CellBins { cell_of: &mut s.cell_of, start: &mut s.start, items: &mut s.items, fill: &mut s.fill };
            bins.sort(cells, n, ncell);
            let range = |c: usize| s.start[c] as usize..s.start[c + 1] as usize;
            // Half stencil: the cell itself (later items only) and four forward neighbours.
            const FORWARD: [(i64, i64); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];
            for cy in 0..ny {
                for cx in 0..nx {
                    let c = cy * nx + cx;
                    let own = &s.items[range(c)];
                    for (k, &a) in own.iter().enumerate() {
                        for &b in &own[k + 1..] {
                            consider(a as usize, b as usize, out);
                        }
                    }
                    for (dx, dy) in FORWARD {
                        let yy = cy as i64 + dy;
                        if yy >= ny as i64 {
                            continue;
                        }
                        let mut xx = cx as i64 + dx;
                        if periodic.is_some() {
                            xx = xx.rem_euclid(nx as i64);
                        } else if xx < 0 || xx >= nx as i64 {
                            continue;
                        }
                        let other = &s.items[range(yy as usize * nx + xx as usize)];
                        for &a in own {
                            for &b in other {
                                consider(a as usize, b as usize, out);
                            }
                        }
                    }
                }
            }
            for (k, &l) in s.large.iter().enumerate() {
                let rigid = bodies[l as usize].wall != FREE && periodic.is_none();
                let (v0, v1) = ranges[l as usize];
                let poly = &vertices[v0 as usize..v1 as usize];
                let sign = orientation(poly);
                for m in 0..n {
                    let is_large = bodies[m].radius > limit;
                    // Large–small pairs once; large–large pairs once (the earlier large one).
                    if m == l as usize || (is_large && s.large[..=k].contains(&(m as u32))) {
                        continue;
                    }
                    if rigid && !is_large && gap_lower_bound(poly, sign, bodies[m].x) > bodies[m].radius + skin {
                        continue;
                    }
                    consider(l as usize, m, out);
                }
            }
        }
        None => {
            for a in 0..n {
                for b in a + 1..n {
                    consider(a, b, out);
                }
            }
        }
    }
    out.sort_unstable_by_key(|p| p.key);
}
