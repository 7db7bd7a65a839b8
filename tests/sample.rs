//! Sample generation: tessellation (here), elongation and shape (`shape`), packing files.

use glam::DVec2;
use polydem::geometry::{Polygon, is_convex_ccw, overlap_convex, polygon_area};
use polydem::sample::*;

mod compress;
mod memory;
mod packing_file;
mod shape;
mod shipped;

pub(crate) fn params(periodic_x: bool, periodic_y: bool, seed: u64) -> TessellationParams {
    TessellationParams { periodic_x, periodic_y, seed, ..TessellationParams::default() }
}

fn bbox(v: &[DVec2]) -> (DVec2, DVec2) {
    v.iter().fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
}

/// Largest pairwise overlap area over all pairs and periodic images, relative to the
/// mean cell area `s²`.
pub(crate) fn max_relative_overlap(cells: &[Polygon], domain: &Domain, cell_area: f64) -> f64 {
    let boxes: Vec<_> = cells.iter().map(|c| bbox(&c.vertices)).collect();
    let kx: &[f64] = if domain.periodic_x { &[-1.0, 0.0, 1.0] } else { &[0.0] };
    let ky: &[f64] = if domain.periodic_y { &[-1.0, 0.0, 1.0] } else { &[0.0] };
    let mut worst: f64 = 0.0;
    for (a, (alo, ahi)) in boxes.iter().enumerate() {
        for b in a..cells.len() {
            for &sx in kx {
                for &sy in ky {
                    let shift = DVec2::new(sx * domain.width, sy * domain.height);
                    if a == b && shift == DVec2::ZERO {
                        continue;
                    }
                    let (blo, bhi) = (boxes[b].0 + shift, boxes[b].1 + shift);
                    if blo.x > ahi.x || blo.y > ahi.y || alo.x > bhi.x || alo.y > bhi.y {
                        continue;
                    }
                    let moved: Vec<DVec2> = cells[b].vertices.iter().map(|p| *p + shift).collect();
                    if let Some(o) = overlap_convex(&cells[a].vertices, &moved, 1e-20 * cell_area) {
                        worst = worst.max(o.area / cell_area);
                    }
                }
            }
        }
    }
    worst
}

/// (a) area sum, (b) no overlaps, (c) convex CCW, each site inside its cell.
fn check_tiling(t: &Tessellation) {
    let s2 = t.spacing * t.spacing;
    let total: f64 = t.cells.iter().map(|c| polygon_area(&c.vertices)).sum();
    let rel = (total / t.domain.area() - 1.0).abs();
    println!("tiling {:?}: area sum relative error {rel:.2e}", (t.domain.periodic_x, t.domain.periodic_y));
    assert!(rel < 1e-12, "area sum {total} vs W·H {}", t.domain.area());
    for (k, c) in t.cells.iter().enumerate() {
        assert_eq!(is_convex_ccw(&c.vertices), Ok(()), "cell {k}");
        let (lo, hi) = bbox(&c.vertices);
        let p = t.sites[k];
        assert!(lo.x < p.x && p.x < hi.x && lo.y < p.y && p.y < hi.y, "site {k} outside its cell");
        // Inside the 2√2 s disk bound of the module docs; inside the box if not periodic.
        assert!(c.vertices.iter().all(|v| v.distance(p) <= 2f64.sqrt() * t.spacing * (1.0 + 1e-12)));
        if !t.domain.periodic_x {
            assert!(lo.x >= 0.0 && hi.x <= t.domain.width);
        }
        if !t.domain.periodic_y {
            assert!(lo.y >= 0.0 && hi.y <= t.domain.height);
        }
    }
    let areas: Vec<f64> = t.cells.iter().map(|c| polygon_area(&c.vertices) / s2).collect();
    println!("  cell area / s²: {}", summary(&areas));
    let ov = max_relative_overlap(&t.cells, &t.domain, s2);
    println!("  max pairwise overlap / s² = {ov:.2e}");
    assert!(ov < 1e-12, "overlap {ov}");
}

#[test]
fn rng_matches_reference_values() {
    // SplitMix64, seed 0: first outputs of Vigna's reference splitmix64.c.
    let mut sm = SplitMix64::new(0);
    assert_eq!(
        [sm.next_u64(), sm.next_u64(), sm.next_u64()],
        [0xe220a8397b1dcdaf, 0x6e789e6aa1b965f4, 0x06c45d188009454f]
    );
    // xoshiro256** seeded by SplitMix64(0), from an independent transcription of the
    // reference C code.
    let mut r = Rng::new(0);
    assert_eq!(
        [r.next_u64(), r.next_u64(), r.next_u64()],
        [0x99ec5f36cb75f2b4, 0xbf6e1f784956452a, 0x1a5f849d4933e6e0]
    );
    let mut r = Rng::new(3);
    assert!((0..10_000).map(|_| r.uniform()).all(|u| (0.0..1.0).contains(&u)));
}

#[test]
fn lattice_and_units_follow_the_documented_definition() {
    assert_eq!(lattice_shape(1500, 50.0 / 30.0), (50, 30));
    assert_eq!(lattice_shape(12, 1.0), (3, 4));
    let t = tessellate(&TessellationParams::default()).unwrap();
    let (s, d) = (t.spacing, 1e-3);
    // Mean cell area s² equals the area of a disk of diameter d.
    assert!((s * s / (std::f64::consts::PI * d * d / 4.0) - 1.0).abs() < 1e-15);
    assert_eq!((t.nx, t.ny, t.cells.len()), (50, 30, 1500));
    assert_eq!((t.domain.width, t.domain.height), (50.0 * s, 30.0 * s));
    // The pinned first site: cell (0, 0) at (u s, v s) with u, v the first two
    // xoshiro256** outputs of seed 0 (top 53 bits).
    let u = (0x99ec5f36cb75f2b4u64 >> 11) as f64 / (1u64 << 53) as f64;
    let v = (0xbf6e1f784956452au64 >> 11) as f64 / (1u64 << 53) as f64;
    assert_eq!(t.sites[0], DVec2::new(u * s, v * s));
}

#[test]
fn tessellation_tiles_periodic_x() {
    check_tiling(&tessellate(&params(true, false, 1)).unwrap());
}

#[test]
fn tessellation_tiles_periodic_xy() {
    check_tiling(&tessellate(&params(true, true, 2)).unwrap());
}

#[test]
fn tessellation_tiles_clipped_box() {
    check_tiling(&tessellate(&params(false, false, 3)).unwrap());
    // Small lattices: periodic images of a site itself are neighbours.
    for (n, px, py) in [(2, true, true), (6, true, false), (1, true, true), (3, false, false)] {
        let p = TessellationParams { n_grains: n, periodic_x: px, periodic_y: py, ..params(px, py, 9) };
        check_tiling(&tessellate(&p).unwrap());
    }
}

#[test]
fn same_seed_same_polygons_bit_for_bit() {
    let bits = |seed| -> Vec<u64> {
        let t = tessellate(&params(true, false, seed)).unwrap();
        t.cells.iter().flat_map(|c| c.vertices.iter().flat_map(|v| [v.x.to_bits(), v.y.to_bits()])).collect()
    };
    assert_eq!(bits(42), bits(42));
    assert_ne!(bits(42), bits(43));
}

#[test]
fn tessellation_timing_1500() {
    let p = TessellationParams::default();
    let runs = 20;
    let t0 = std::time::Instant::now();
    for seed in 0..runs {
        std::hint::black_box(tessellate(&TessellationParams { seed, ..p.clone() }).unwrap());
    }
    let ms = t0.elapsed().as_secs_f64() * 1e3 / runs as f64;
    println!("tessellating 1500 grains: {ms:.2} ms per sample");
}
