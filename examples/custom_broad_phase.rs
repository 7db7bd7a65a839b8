//! Replacing a stage of the step: a sweep-and-prune broad phase (sort the bounding boxes
//! along x, sweep, keep the pairs whose boxes also overlap in y) instead of the cell list.
//! It writes the same `CandidatePairs` in the same set, so the rest of the step is unchanged:
//! the packing in its box of walls, shaken, runs with both and finds the same contacts at
//! every step (their order, and so the last bits of the sums, may differ).
//!
//! `cargo run --release --example custom_broad_phase -- [PACKING]`
use polydem::experiment::{WallBox, spawn_packing};
use polydem::prelude::*;
use polydem::sample::Packing;
use polydem::systems::plugins::CellListBroadPhasePlugin;

fn sweep_and_prune(table: Res<GrainTable>, mut pairs: ResMut<CandidatePairs>) {
    let mut order: Vec<usize> = (0..table.len()).collect();
    order.sort_by(|a, b| table.aabb_min[*a].x.total_cmp(&table.aabb_min[*b].x));
    pairs.0.clear();
    for (k, &a) in order.iter().enumerate() {
        for &b in order[k + 1..].iter().take_while(|b| table.aabb_min[**b].x <= table.aabb_max[a].x) {
            let walls = table.wall[a].is_some() && table.wall[b].is_some();
            if walls || table.aabb_min[b].y > table.aabb_max[a].y || table.aabb_min[a].y > table.aabb_max[b].y {
                continue;
            }
            let (i, j) = if table.id[a] < table.id[b] { (a, b) } else { (b, a) };
            pairs.0.push(CandidatePair { i: i as u32, j: j as u32, shift_x: 0.0 });
        }
    }
}

struct SweepAndPrune;

impl Plugin for SweepAndPrune {
    fn build(&self, b: &mut SimulationBuilder) {
        b.schedule.add_systems(sweep_and_prune.in_set(DetectionSystems::Broad));
    }
}

fn shaken(packing: &Packing, replace: bool) -> Result<Simulation, BuildError> {
    let mut b = SimulationBuilder::new(SimParams::default());
    for (k, e) in spawn_packing(&mut b, packing).into_iter().enumerate() {
        b.world.get_mut::<Velocity>(e).unwrap().0 = DVec2::from_angle(k as f64) * 0.1;
    }
    WallBox::around(DVec2::ZERO, DVec2::new(packing.domain.width, packing.domain.height)).spawn(&mut b);
    if replace {
        b.replace_plugin::<CellListBroadPhasePlugin>(SweepAndPrune);
    }
    b.build()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args().nth(1).unwrap_or_else(|| "data/packing-iso-1500-s1.json".into());
    let packing = Packing::read(path)?;
    let (mut cells, mut sweep) = (shaken(&packing, false)?, shaken(&packing, true)?);
    for step in 1..=500 {
        cells.step();
        sweep.step();
        let (a, b) = (cells.contact_count(), sweep.contact_count());
        assert_eq!(a, b, "step {step}: {a} contacts with the cell list, {b} with sweep and prune");
    }
    let (ka, kb) = (cells.kinetic_energy(), sweep.kinetic_energy());
    println!("500 steps, {} contacts both ways; kinetic energy {ka:.6e} J vs {kb:.6e} J", cells.contact_count());
    assert!((ka - kb).abs() <= 1e-9 * ka, "the same physics to round-off");
    Ok(())
}
