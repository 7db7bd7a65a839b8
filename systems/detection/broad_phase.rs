//! Broad phase: a cell list on centroids, periodic-aware in x.
//!
//! Grains whose bounding radius exceeds [`LARGE_RADIUS_FACTOR`] × the median radius
//! (straight walls made of one long rectangle, say) are kept out of the grid and tested
//! against every grain by bounding box; all others go into square cells of side at least
//! twice the largest small radius, so two overlapping small grains always sit in
//! neighbouring cells. Pairs of grains that both belong to walls are skipped (walls are
//! rigid and do not act on each other). Candidate pairs must overlap both by bounding box
//! and by bounding circle. The output order is deterministic: by the first
//! grain's slot, then by cell, then by slot inside the cell.
//!
//! Limitation: a large grain in a periodic cell is paired by the minimum image of its
//! centroid only, so it must be shorter than half the period.

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::prelude::*;

/// A grain is "large" when its bounding radius exceeds this many median radii.
pub const LARGE_RADIUS_FACTOR: f64 = 3.0;

/// Scratch of the cell list, reused between steps.
#[derive(Resource, Default, Debug)]
pub struct CellGrid {
    radii: Vec<f64>,
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    items: Vec<u32>,
    large: Vec<u32>,
    neighbours: Vec<u32>,
    fill: Vec<u32>,
    /// Number of cells along x and y in the last step.
    pub dims: (usize, usize),
    /// Cell side in the last step, m.
    pub cell_size: DVec2,
}

#[inline]
fn aabb_overlap(t: &GrainTable, i: usize, j: usize, shift: f64) -> bool {
    let s = DVec2::new(shift, 0.0);
    let (lo_j, hi_j) = (t.aabb_min[j] + s, t.aabb_max[j] + s);
    t.aabb_min[i].x <= hi_j.x && lo_j.x <= t.aabb_max[i].x && t.aabb_min[i].y <= hi_j.y && lo_j.y <= t.aabb_max[i].y
}

#[inline]
fn both_walls(t: &GrainTable, i: usize, j: usize) -> bool {
    t.wall[i].is_some() && t.wall[j].is_some()
}

#[inline]
fn push_pair(out: &mut Vec<CandidatePair>, t: &GrainTable, a: usize, b: usize, shift_a_to_b: f64) {
    // Order by stable id; the shift is always applied to the second grain.
    if t.id[a] < t.id[b] {
        out.push(CandidatePair { i: a as u32, j: b as u32, shift_x: shift_a_to_b });
    } else {
        out.push(CandidatePair { i: b as u32, j: a as u32, shift_x: -shift_a_to_b });
    }
}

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

/// The cell-list broad phase system.
pub fn cell_list_broad_phase(
    table: Res<GrainTable>,
    params: Res<SimParams>,
    mut grid: ResMut<CellGrid>,
    mut pairs: ResMut<CandidatePairs>,
) {
    let t = &*table;
    let n = t.len();
    let out = &mut pairs.0;
    out.clear();
    if n < 2 {
        return;
    }
    let g = &mut *grid;
    let periodic = params.periodic_x;
    // Positions are wrapped into the cell, so |x_j − x_i| < L and the minimum image is at
    // most one period away: no rounding needed.
    let shift_for = |i: usize, j: usize| match periodic {
        Some(p) => {
            let dx = t.position[j].x - t.position[i].x;
            if dx > 0.5 * p.width {
                -p.width
            } else if dx < -0.5 * p.width {
                p.width
            } else {
                0.0
            }
        }
        None => 0.0,
    };
    // Bounding circles must overlap too (cheaper than the polygon clip, tighter than boxes).
    let circles = |i: usize, j: usize, shift: f64| {
        let d = t.position[j] + DVec2::new(shift, 0.0) - t.position[i];
        let r = t.radius[i] + t.radius[j];
        d.length_squared() <= r * r
    };

    // Median radius → which grains are large.
    g.radii.clear();
    g.radii.extend_from_slice(&t.radius);
    let mid = n / 2;
    let median = *g.radii.select_nth_unstable_by(mid, |a, b| a.total_cmp(b)).1;
    let limit = LARGE_RADIUS_FACTOR * median;
    g.large.clear();
    let mut r_max: f64 = 0.0;
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for k in 0..n {
        if t.radius[k] > limit {
            g.large.push(k as u32);
        } else {
            r_max = r_max.max(t.radius[k]);
            lo = lo.min(t.position[k]);
            hi = hi.max(t.position[k]);
        }
    }
    let small_count = n - g.large.len();
    if small_count > 0 && (hi - lo).is_finite() {
        let mut h = (2.0 * r_max).max(f64::MIN_POSITIVE);
        // Keep the grid at most ~4 cells per grain (a far-flung grain must not blow it up).
        let extent = (hi - lo).max(DVec2::splat(h));
        let max_cells = (4 * small_count).max(16) as f64;
        while (extent.x / h + 1.0) * (extent.y / h + 1.0) > max_cells {
            h *= 1.5;
        }
        let (x0, nx, wx) = match periodic {
            Some(p) => {
                let nx = ((p.width / h).floor() as usize).max(1);
                (p.x_min, nx, p.width / nx as f64)
            }
            None => (lo.x, (extent.x / h).floor() as usize + 1, h),
        };
        let ny = (extent.y / h).floor() as usize + 1;
        g.dims = (nx, ny);
        g.cell_size = DVec2::new(wx, h);
        let cell_index = |p: DVec2| -> (usize, usize) {
            let cx = (((p.x - x0) / wx).floor().max(0.0) as usize).min(nx - 1);
            let cy = (((p.y - lo.y) / h).floor().max(0.0) as usize).min(ny - 1);
            (cx, cy)
        };
        // Counting sort of small grains by cell.
        let ncell = nx * ny;
        let cells = (0..n).map(|k| {
            (t.radius[k] <= limit).then(|| {
                let (cx, cy) = cell_index(t.position[k]);
                cy * nx + cx
            })
        });
        let bins =
            CellBins { cell_of: &mut g.cell_of, start: &mut g.cell_start, items: &mut g.items, fill: &mut g.fill };
        bins.sort(cells, n, ncell);
        // Pairs among small grains.
        for i in 0..n {
            let c = g.cell_of[i];
            if c == u32::MAX {
                continue;
            }
            let (cx, cy) = ((c as usize) % nx, (c as usize) / nx);
            g.neighbours.clear();
            for dy in -1i64..=1 {
                let yy = cy as i64 + dy;
                if yy < 0 || yy >= ny as i64 {
                    continue;
                }
                for dx in -1i64..=1 {
                    let mut xx = cx as i64 + dx;
                    if periodic.is_some() {
                        xx = xx.rem_euclid(nx as i64);
                    } else if xx < 0 || xx >= nx as i64 {
                        continue;
                    }
                    g.neighbours.push((yy as usize * nx + xx as usize) as u32);
                }
            }
            if nx < 3 {
                // The stencil wraps onto itself: visit each cell once.
                g.neighbours.sort_unstable();
                g.neighbours.dedup();
            }
            for &nc in &g.neighbours {
                let (s, e) = (g.cell_start[nc as usize] as usize, g.cell_start[nc as usize + 1] as usize);
                for &j in &g.items[s..e] {
                    let j = j as usize;
                    if j <= i || both_walls(t, i, j) {
                        continue;
                    }
                    let shift = shift_for(i, j);
                    if aabb_overlap(t, i, j, shift) && circles(i, j, shift) {
                        push_pair(out, t, i, j, shift);
                    }
                }
            }
        }
    }
    // Large grains against everything.
    for (a, &l) in g.large.iter().enumerate() {
        let l = l as usize;
        for k in 0..n {
            if k == l || both_walls(t, l, k) {
                continue;
            }
            // Each large–large pair once.
            if t.radius[k] > limit && g.large[..=a].contains(&(k as u32)) {
                continue;
            }
            let shift = shift_for(l, k);
            if aabb_overlap(t, l, k, shift) && circles(l, k, shift) {
                push_pair(out, t, l, k, shift);
            }
        }
    }
}
