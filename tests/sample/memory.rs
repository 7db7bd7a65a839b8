//! The tessellation memory of a packing (`sample::adjacency`, `measure::memory`): which cells
//! share an edge, checked against an independent point-location test and Euler's formula;
//! the share of contacts between tessellation neighbours, 1 for the tiling closed again and 0
//! for grains whose recorded cells were never near; and what `generate` reports for the
//! paper's preparation and for the agitated one.

use glam::DVec2;
use polydem::compression::{Agitation, CompressParams, generate};
use polydem::geometry::{Polygon, polygon_centroid};
use polydem::measure::{TessellationNeighbours, memory_share};
use polydem::prelude::*;
use polydem::sample::*;

/// Whether `x` lies strictly inside the convex CCW polygon `v`.
fn inside(v: &[DVec2], x: DVec2) -> bool {
    (0..v.len()).all(|k| (v[(k + 1) % v.len()] - v[k]).perp_dot(x - v[k]) > 0.0)
}

#[test]
fn neighbours_are_the_cells_across_each_edge() {
    // Independent of the bisector test: a point just outside the midpoint of every edge of a
    // cell lies inside exactly one other cell (periodic images included), its neighbour
    // across that edge. And on a torus whose vertices all join three cells, Euler's formula
    // (V − E + F = 0, 3V = 2E, F = N) gives E = 3N edges, so 3N neighbour pairs.
    for (n, seed) in [(1500, 1), (300, 7)] {
        let p = TessellationParams { n_grains: n, periodic_x: true, periodic_y: true, seed, ..Default::default() };
        let t = tessellate(&p).unwrap();
        let pairs = tessellation_neighbours(&t);
        let period = DVec2::new(t.domain.width, t.domain.height);
        let mut found = Vec::new();
        for (a, c) in t.cells.iter().enumerate() {
            let v = &c.vertices;
            for k in 0..v.len() {
                let (p0, p1) = (v[k], v[(k + 1) % v.len()]);
                let out = (p1 - p0).perp().normalize() * -1e-7 * t.spacing; // outward of a CCW ring
                let x = 0.5 * (p0 + p1) + out;
                let mut hits = Vec::new();
                for (b, cb) in t.cells.iter().enumerate() {
                    for sx in -1..=1 {
                        for sy in -1..=1 {
                            let shift = DVec2::new(sx as f64, sy as f64) * period;
                            if b != a && inside(&cb.vertices, x - shift) {
                                hits.push(b);
                            }
                        }
                    }
                }
                assert_eq!(hits.len(), 1, "cell {a} edge {k}: {hits:?}");
                found.push([a.min(hits[0]) as u32, a.max(hits[0]) as u32]);
            }
        }
        found.sort_unstable();
        found.dedup();
        println!("{n} cells: {} neighbour pairs (3N = {})", pairs.len(), 3 * n);
        assert_eq!(pairs, found);
        assert_eq!(pairs.len(), 3 * n);
    }
}

/// The cells of a periodic-in-x tessellation of `n` grains, each grown by `grow` about its
/// centroid, as a simulation (periodic in x) after one step: its contacts.
fn grown_tiling(n: usize, grow: f64) -> (Tessellation, Simulation) {
    let p = TessellationParams { n_grains: n, width_d: 1.0, height_d: 1.0, seed: 3, ..Default::default() };
    let t = tessellate(&p).unwrap();
    let params = SimParams {
        periodic_x: Some(PeriodicX { x_min: 0.0, width: t.domain.width }),
        threads: 1,
        ..SimParams::default()
    };
    let mut b = SimulationBuilder::new(params);
    for (k, c) in t.cells.iter().enumerate() {
        let o = polygon_centroid(&c.vertices);
        let mut spec = GrainSpec::new(c.vertices.iter().map(|v| o + (*v - o) * grow).collect());
        spec.id = Some(k as u32);
        b.spawn_grain(spec);
    }
    let mut sim = b.build().unwrap();
    sim.run(1);
    (t, sim)
}

#[test]
fn memory_share_is_one_for_the_closed_tiling_and_zero_for_cells_never_near() {
    // 32 × 32 cells, each grown by 0.1 % about its centroid: every contact joins two cells
    // that shared an edge, so the share is exactly 1, and (almost) every shared edge is a
    // contact. The periodic-in-y pairs of the tessellation are listed too but cannot touch
    // in a cell periodic only in x.
    let (t, mut sim) = grown_tiling(1024, 1.001);
    let pairs: Vec<[u64; 2]> = tessellation_neighbours(&t).iter().map(|&[a, b]| [a as u64, b as u64]).collect();
    sim.world.insert_resource(TessellationNeighbours::new(pairs.iter().copied()));
    let m = memory_share(&sim.world).unwrap();
    let seam_y = pairs.iter().filter(|[a, b]| (a / 32).abs_diff(b / 32) > 1).count();
    println!(
        "closed tiling: {} of {} contacts; {} pairs, {seam_y} across the y seam",
        m.neighbour_contacts,
        m.contacts,
        pairs.len()
    );
    assert_eq!(m.share(), Some(1.0));
    assert!(m.contacts as f64 >= 0.98 * (pairs.len() - seam_y) as f64, "{m:?}");

    // The same grains recorded as cut from other cells: id k = (i, j) is said to come from
    // cell (5i mod 32, 5j mod 32). Two cells within 3 lattice steps of each other (every pair
    // that can share an edge: `sample::tessellation`, "Method") are then recorded as cells at
    // least 5 steps apart in x or y (5·{1,2,3} mod 32 = 5, 10, 15 or their negatives), which
    // never share an edge: no contact joins recorded neighbours.
    let relabel = |k: u64| ((5 * (k % 32)) % 32) + 32 * ((5 * (k / 32)) % 32);
    let inverse: std::collections::HashMap<u64, u64> = (0..1024).map(|k| (relabel(k), k)).collect();
    assert_eq!(inverse.len(), 1024, "a permutation");
    let recorded = pairs.iter().map(|[a, b]| [inverse[a], inverse[b]]);
    sim.world.insert_resource(TessellationNeighbours::new(recorded));
    let m0 = memory_share(&sim.world).unwrap();
    println!("relabelled: {} of {} contacts", m0.neighbour_contacts, m0.contacts);
    assert_eq!((m0.neighbour_contacts, m0.contacts), (0, m.contacts));
    assert_eq!(m0.share(), Some(0.0));
}

fn loose(n: usize, w: f64, h: f64, seed: u64) -> LooseParams {
    LooseParams {
        tessellation: TessellationParams { n_grains: n, width_d: w, height_d: h, seed, ..Default::default() },
        aspect: 1.0,
        orientation: Orientation::Iso,
        spread: None,
    }
}

#[test]
fn generate_reports_the_memory_of_the_paper_preparation_and_of_an_agitated_one() {
    // 120 grains, 12 × 10 d, seed 1. The paper's preparation (spread 1.2, frictionless
    // compression) closes the tiling again: the campaign's 1500-grain packings had 0.96–0.97
    // of their contacts between lattice neighbours (physics review, §4), so more than 0.9
    // here. The mixed preparation (docs/validation.md §3: spread 2, a gas in which the grains
    // move 6 d rms, rotations held until the packing jams) must bring it below 0.3, the
    // issue's bound for a packing that has forgotten. The record round-trips through the
    // file, and the recorded pairs are the tessellation's.
    let cp = CompressParams { threads: 1, ..CompressParams::default() };
    let paper = generate(&loose(120, 12.0, 10.0, 1), &cp).unwrap();
    let mixed = CompressParams { agitation: Some(Agitation::to(6.0)), hold_rotations: true, ..cp.clone() };
    let agitated = generate(&LooseParams { spread: Some(2.0), ..loose(120, 12.0, 10.0, 1) }, &mixed).unwrap();
    let (p0, p1) = (paper.packing.preparation.clone().unwrap(), agitated.packing.preparation.clone().unwrap());
    println!(
        "paper: memory {:?}, e {:.4}; agitated ({:?} steps): memory {:?}, e {:.4}",
        p0.tessellation_memory, p0.void_ratio, p1.agitation_steps, p1.tessellation_memory, p1.void_ratio
    );
    assert!(p0.tessellation_memory.unwrap() > 0.9);
    assert!(p1.tessellation_memory.unwrap() < 0.3);
    assert!(p0.agitation.is_none() && p1.agitation.unwrap() >= 6.0);
    assert!(!p0.hold_rotations && p1.hold_rotations && p1.spread == 2.0);
    let dir = crate::common::scratch("memory");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("agitated.json");
    agitated.packing.write(&path).unwrap();
    let back = Packing::read(&path).unwrap();
    assert_eq!(back, agitated.packing);
    let t = tessellate(&TessellationParams { periodic_y: true, ..loose(120, 12.0, 10.0, 1).tessellation }).unwrap();
    let expected: Vec<[u64; 2]> = tessellation_neighbours(&t).iter().map(|&[a, b]| [a as u64, b as u64]).collect();
    assert_eq!(back.tessellation_neighbours.as_deref(), Some(expected.as_slice()));
    // Held rotations: after the gas every loose grain has the orientation of its cell.
    for (g, c) in agitated.loose.cells.iter().zip(&t.cells) {
        let (eg, ec) = (g.vertices[1] - g.vertices[0], c.vertices[1] - c.vertices[0]);
        assert!(eg.perp_dot(ec).abs() < 1e-9 * eg.length() * ec.length(), "{eg} {ec}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_packing_refuses_neighbour_pairs_that_name_no_grain() {
    let mut p = polydem::sample::Packing::new(
        Domain { width: 2e-3, height: 1e-3, periodic_x: false, periodic_y: false },
        1e-3,
        2500.0,
        0,
        &[Polygon {
            vertices: vec![DVec2::ZERO, DVec2::new(8.8e-4, 0.0), DVec2::new(8.8e-4, 8.8e-4), DVec2::new(0.0, 8.8e-4)],
        }],
    );
    p.tessellation_neighbours = Some(vec![[0, 7]]);
    let e = p.to_json_string().unwrap_err().to_string();
    assert!(e.contains("tessellation_neighbours[0] = [0, 7]"), "{e}");
    p.tessellation_neighbours = Some(vec![[0, 0]]);
    assert!(p.to_json_string().is_err());
}

#[test]
fn spread_and_agitation_are_keys_of_shear_and_study_files() {
    use polydem::shear::ShearConfig;
    let c = ShearConfig::from_toml("spread = 2\nagitation = 6\norientation = \"isoR\"\n").unwrap();
    assert_eq!((c.spread, c.agitation, c.orientation.as_str()), (Some(2.0), 6.0, "isoR"));
    c.validate().unwrap();
    for (text, key) in [("spread = 1.0", "spread"), ("agitation = -1", "agitation")] {
        let e = ShearConfig::from_toml(text).unwrap().validate().unwrap_err();
        assert_eq!(e.key, key, "{e}");
    }
    let e = ShearConfig::from_toml("orientation = \"isoR\"\naspect = 2.3").unwrap().validate().unwrap_err();
    assert_eq!(e.key, "aspect", "{e}");
}
