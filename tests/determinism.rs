//! A seeded run gives bit-identical state at 1 and 2 threads, and the contact sums run in
//! pair-key order whatever sort forms it.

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

#[test]
fn sorting_by_unique_pair_keys_gives_the_comparison_sorts_order() {
    // The measurements sum over contacts in pair-key order (`tables::sorted_by_unique_key`,
    // a radix sort over the bytes in which the keys differ); the reference is the standard
    // library's comparison sort of the same keys.
    use polydem::tables::{pair_key, sorted_by_unique_key};
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 33) as u32
    };
    for (n, ids) in [(0, 10), (1, 10), (2, 3), (2300, 1500), (5000, 70_000), (3000, u32::MAX)] {
        let mut keys: Vec<u64> = (0..n).map(|_| pair_key(next() % ids, next() % ids)).collect();
        keys.sort_unstable();
        keys.dedup();
        // Shuffled, tagged with their original place so the items are not the keys alone.
        let mut items: Vec<(u64, usize)> = keys.iter().copied().zip(0..).collect();
        for k in (1..items.len()).rev() {
            items.swap(k, next() as usize % (k + 1));
        }
        let mut expected = items.clone();
        expected.sort_unstable_by_key(|i| i.0);
        assert_eq!(sorted_by_unique_key(items.into_iter(), |i| i.0), expected, "{n} keys of ids below {ids}");
    }
}
