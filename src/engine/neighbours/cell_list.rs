//! The default neighbour strategy: a cell list with a half stencil for the grains that are
//! not large, and every large grain (a wall of one long rectangle) offered with every other.

use glam::DVec2;

use super::{NeighbourGrains, NeighbourStrategy, PairSink};
use crate::engine::memory::bytes;

/// Cells of side `2 r_max + s` (`r_max` the largest radius of a grain that is not large, `s`
/// the skin), the grains counting-sorted by cell; each cell offered with itself and four
/// forward neighbours. A periodic row of fewer than three cells, or a grid far larger than
/// the grains (a far-flung grain, a state gone non-finite), falls back to all pairs.
#[derive(Default, Debug)]
pub struct CellList {
    cell_of: Vec<u32>,
    start: Vec<u32>,
    items: Vec<u32>,
    fill: Vec<u32>,
    large: Vec<u32>,
}

/// Half stencil: the cell itself (later items only) and four forward neighbours.
const FORWARD: [(i64, i64); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];

impl CellList {
    /// Counting sort of the grains by cell (`None`: not binned): afterwards the grains of
    /// cell `c` are `items[start[c]..start[c + 1]]` in slot order.
    fn sort(&mut self, cells: impl Iterator<Item = Option<usize>>, n: usize, ncell: usize) {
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
        self.fill.extend_from_slice(&self.start);
        for k in 0..n {
            let c = self.cell_of[k];
            if c != u32::MAX {
                self.items[self.fill[c as usize] as usize] = k as u32;
                self.fill[c as usize] += 1;
            }
        }
    }
}

impl NeighbourStrategy for CellList {
    fn candidates(&mut self, grains: &NeighbourGrains, sink: &mut PairSink) {
        let n = grains.len();
        let (limit, skin, periodic) = (grains.large_radius(), grains.skin(), grains.periodic());
        self.large.clear();
        let mut r_max: f64 = 0.0;
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for k in 0..n {
            if grains.radius(k) > limit {
                self.large.push(k as u32);
            } else {
                r_max = r_max.max(grains.radius(k));
                lo = lo.min(grains.centre(k));
                hi = hi.max(grains.centre(k));
            }
        }
        let small = n - self.large.len();
        let h = 2.0 * r_max + skin;
        let extent = hi - lo;
        let (x0, nx, ny) = match periodic {
            Some(p) => (p.x_min, (p.width / h).floor(), (extent.y / h).floor() + 1.0),
            None => (lo.x, (extent.x / h).floor() + 1.0, (extent.y / h).floor() + 1.0),
        };
        // The counts are checked as reals, before any conversion.
        let grid = small > 0
            && extent.is_finite()
            && h > 0.0
            && h.is_finite()
            && (periodic.is_none() || nx >= 3.0)
            && nx * ny <= (4 * small).max(16) as f64;
        if !grid {
            return super::AllPairs.candidates(grains, sink);
        }
        let (nx, ny) = (nx as usize, ny as usize);
        let wx = periodic.map_or(h, |p| p.width / nx as f64);
        let cell = |p: DVec2| -> usize {
            let cx = (((p.x - x0) / wx).floor().max(0.0) as usize).min(nx - 1);
            let cy = (((p.y - lo.y) / h).floor().max(0.0) as usize).min(ny - 1);
            cy * nx + cx
        };
        self.sort((0..n).map(|k| (grains.radius(k) <= limit).then(|| cell(grains.centre(k)))), n, nx * ny);
        let range = |c: usize| self.start[c] as usize..self.start[c + 1] as usize;
        for cy in 0..ny {
            for cx in 0..nx {
                let own = &self.items[range(cy * nx + cx)];
                for (k, &a) in own.iter().enumerate() {
                    own[k + 1..].iter().for_each(|&b| sink.push(a, b));
                }
                for (dx, dy) in FORWARD {
                    let (yy, mut xx) = (cy as i64 + dy, cx as i64 + dx);
                    if periodic.is_some() {
                        xx = xx.rem_euclid(nx as i64);
                    }
                    if yy >= ny as i64 || xx < 0 || xx >= nx as i64 {
                        continue;
                    }
                    for &b in &self.items[range(yy as usize * nx + xx as usize)] {
                        own.iter().for_each(|&a| sink.push(a, b));
                    }
                }
            }
        }
        // Large–small pairs once; large–large pairs once (the earlier large one).
        for (k, &l) in self.large.iter().enumerate() {
            for m in 0..n as u32 {
                if m != l && !self.large[..=k].contains(&m) {
                    sink.push(l, m);
                }
            }
        }
    }

    fn heap_bytes(&self) -> usize {
        bytes(&self.cell_of) + bytes(&self.start) + bytes(&self.items) + bytes(&self.fill) + bytes(&self.large)
    }
}
