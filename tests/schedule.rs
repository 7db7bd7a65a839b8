//! The schedule: no ambiguities in the default ladder (and the check can fail), and a
//! replaced stage (a user's brute-force broad phase) gives the same physics.

use crate::common::*;
use polydem::prelude::*;
use polydem::systems::plugins::CellListBroadPhasePlugin;

#[test]
fn default_schedule_has_no_ambiguities() {
    for integrator in [IntegratorKind::Gear, IntegratorKind::Verlet] {
        let mut b = SimulationBuilder::new(SimParams { integrator, ..SimParams::default() });
        b.spawn_grain(GrainSpec::new(square(D)));
        b.deny_ambiguities(true);
        if let Err(e) = b.build() {
            panic!("{integrator:?}: {e}");
        }
    }
}

fn second_force_writer(mut q: Query<&mut Force>) {
    for mut f in &mut q {
        f.0.y += 0.0;
    }
}

#[test]
fn ambiguity_detection_catches_an_unordered_writer() {
    let mut b = SimulationBuilder::new(SimParams::default());
    b.spawn_grain(GrainSpec::new(square(D)));
    b.add_systems(second_force_writer.in_set(ForceSystems::Body));
    b.deny_ambiguities(true);
    assert!(matches!(b.build(), Err(BuildError::Schedule(_))));
}

/// A user's broad phase: every pair, bounding boxes not even checked. Writes the same
/// resource in the same set as the cell list.
fn all_pairs(table: Res<GrainTable>, mut pairs: ResMut<CandidatePairs>) {
    pairs.0.clear();
    for i in 0..table.len() {
        for j in i + 1..table.len() {
            let (i, j) = if table.id[i] < table.id[j] { (i, j) } else { (j, i) };
            pairs.0.push(CandidatePair { i: i as u32, j: j as u32, shift_x: 0.0 });
        }
    }
}

struct AllPairsPlugin;

impl Plugin for AllPairsPlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        b.schedule.add_systems(all_pairs.in_set(DetectionSystems::Broad));
    }
}

fn packed(replace: bool) -> Simulation {
    let mut b = SimulationBuilder::new(SimParams::default());
    let mut rng = Rng(3);
    lattice_packing(&mut b, &mut rng, 8, 8, 0.85);
    if replace {
        b.replace_plugin::<CellListBroadPhasePlugin>(AllPairsPlugin);
    }
    b.deny_ambiguities(true);
    b.build().unwrap()
}

#[test]
fn replaced_broad_phase_finds_the_same_contacts_and_forces() {
    let mut a = packed(false);
    let mut b = packed(true);
    a.step();
    b.step();
    assert_eq!(a.contact_count(), b.contact_count());
    assert!(a.contact_count() > 50, "{} contacts", a.contact_count());
    for _ in 0..200 {
        a.step();
        b.step();
    }
    assert_eq!(a.contact_count(), b.contact_count());
    let ka = a.kinetic_energy();
    let kb = b.kinetic_energy();
    // Same contacts; only the order of summation may differ: round-off level.
    assert!((ka - kb).abs() <= 1e-9 * ka.max(f64::MIN_POSITIVE), "{ka} vs {kb}");
    // Grain by grain: the same positions to round-off (1e-9 D after 201 steps).
    let positions = |s: &mut Simulation| {
        let mut v: Vec<(u32, DVec2)> =
            s.world.query::<(&ParticleId, &Position)>().iter(&s.world).map(|(i, x)| (i.0, x.0)).collect();
        v.sort_by_key(|r| r.0);
        v
    };
    let (pa, pb) = (positions(&mut a), positions(&mut b));
    assert_eq!(pa.len(), pb.len());
    let worst = pa.iter().zip(&pb).map(|(x, y)| (x.1 - y.1).length()).fold(0.0, f64::max);
    assert!(worst <= 1e-9 * D, "largest position difference {worst} m");
}
