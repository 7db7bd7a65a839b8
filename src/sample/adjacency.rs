//! Which cells of a tessellation are neighbours: they share an edge of positive length.
//!
//! A grain keeps the index of the Voronoi cell it came from (its id), so the pairs listed
//! here are the contacts a packing would have if it were the tiling closed again. Their share
//! among a packing's contacts ([`crate::measure::memory`]) measures how much of the
//! tessellation the packing remembers.
//!
//! An edge of the cell of site `p` lies on the bisector of `p` and the site `q` that cut it,
//! so its midpoint `m` is equidistant from both: `|m − p|² = |m − q|²`. Every site that can
//! cut a cell lies in the 7 × 7 block of lattice cells around it
//! ([`super::tessellation`], "Method"); each edge is matched against those sites (periodic
//! images included) within `1e-9 s²`. Three sites equidistant from an edge's midpoint would
//! be a degenerate tiling (probability zero for random sites).

use glam::DVec2;

use super::tessellation::Tessellation;

/// Neighbour offsets searched in each direction, lattice cells (as in the tessellation).
const REACH: isize = 3;

/// The pairs `[a, b]` (`a < b`, cell indices) of cells sharing an edge, sorted, each once;
/// across the periodic seams too where the tessellation is periodic.
pub fn tessellation_neighbours(t: &Tessellation) -> Vec<[u32; 2]> {
    let (nx, ny, s) = (t.nx as isize, t.ny as isize, t.spacing);
    let period = DVec2::new(t.domain.width, t.domain.height);
    let periodic = [t.domain.periodic_x, t.domain.periodic_y];
    let wrap = |c: isize, n: isize, axis: usize| -> Option<(usize, f64)> {
        if periodic[axis] {
            Some((c.rem_euclid(n) as usize, c.div_euclid(n) as f64))
        } else {
            (0..n).contains(&c).then_some((c as usize, 0.0))
        }
    };
    let tol = 1e-9 * s * s;
    let min_edge2 = (1e-9 * s) * (1e-9 * s);
    let mut pairs = Vec::with_capacity(3 * t.cells.len());
    for (k, cell) in t.cells.iter().enumerate() {
        let p = t.sites[k];
        let (i, j) = (k as isize % nx, k as isize / nx);
        let v = &cell.vertices;
        let edges: Vec<DVec2> = (0..v.len())
            .filter(|&e| v[e].distance_squared(v[(e + 1) % v.len()]) > min_edge2)
            .map(|e| 0.5 * (v[e] + v[(e + 1) % v.len()]))
            .collect();
        for dj in -REACH..=REACH {
            let Some((jj, sy)) = wrap(j + dj, ny, 1) else { continue };
            for di in -REACH..=REACH {
                let Some((ii, sx)) = wrap(i + di, nx, 0) else { continue };
                let other = jj * t.nx + ii;
                if other == k {
                    continue;
                }
                let q = t.sites[other] + DVec2::new(sx, sy) * period;
                if edges.iter().any(|m| (m.distance_squared(p) - m.distance_squared(q)).abs() <= tol) {
                    pairs.push([k.min(other) as u32, k.max(other) as u32]);
                }
            }
        }
    }
    pairs.sort_unstable();
    pairs.dedup();
    pairs
}
