//! A seeded run gives bit-identical state at 1 and 2 threads.

use crate::common::*;
use polydem::prelude::*;

fn run(threads: usize, seed: u64) -> u64 {
    run_with(threads, seed, SimulationBuilder::new)
}

fn run_with(threads: usize, seed: u64, builder: fn(SimParams) -> SimulationBuilder) -> u64 {
    let width = 12.0 * 1.0 * D;
    let params = SimParams {
        threads,
        periodic_x: Some(PeriodicX { x_min: 0.0, width }),
        background_damping: 12.0,
        ..SimParams::default()
    };
    let mut b = builder(params);
    let mut rng = Rng(seed);
    let grains = lattice_packing(&mut b, &mut rng, 12, 8, 1.0);
    for e in grains {
        b.world.get_mut::<Velocity>(e).unwrap().0 = DVec2::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3));
    }
    let mut sim = b.build().unwrap();
    assert_eq!(sim.threads(), threads);
    sim.run(1500);
    assert!(sim.contact_count() > 0);
    sim.state_hash()
}

#[test]
fn seeded_run_is_bit_identical_at_one_and_two_threads() {
    let one = run(1, 5);
    let two = run(2, 5);
    assert_eq!(one, two, "state differs between 1 and 2 threads");
    // And the hash does see the state: another seed gives another one.
    assert_ne!(one, run(2, 6));
}

/// The state hashes of `run(1, 5)` with the engine and with the oracle (`tests/oracle`, the
/// reference pipeline's systems moved out of the product unchanged in their arithmetic),
/// pinned when first computed (2026-12-16; the oracle's on 2026-12-18, when its pairs came
/// from a brute-force search instead of the cell list, which changed the order of its
/// contacts and so the last bits of its sums). Equal hashes at 1 and 2 threads cannot see a change of
/// the physics that hits both alike; these constants can. Change them only with a change
/// meant to change results, and say why in the commit.
const GOLDEN_STATE_HASH: [u64; 2] = [0x39376dd4e9786b2c, 0x1963e185251e2809];

#[test]
fn seeded_run_reproduces_the_pinned_golden_state_hashes() {
    let h = [run_with(1, 5, SimulationBuilder::new), run_with(1, 5, crate::oracle::builder)];
    assert_eq!(h, GOLDEN_STATE_HASH, "state hashes {:#018x} {:#018x}", h[0], h[1]);
}
