//! A simulation rebuilt from its saved state continues bit for bit: the shear cell of the
//! shipped 1500-grain packing (walls at ±0.2 m/s, μ = 0.5) run 2N steps straight, and N steps, saved to JSON, read back into a new simulation, N more
//! steps, end in the same state (grain hash and walls, compared exactly).

use polydem::prelude::*;
use polydem::shear::{ShearCell, ShearConfig, build_shear_cell};
use polydem::state::SimState;

fn cell() -> ShearCell {
    let packing = polydem::sample::Packing::read(concat!(env!("CARGO_MANIFEST_DIR"), "/data/packing-iso-1500-s1.json"))
        .expect("shipped packing");
    let cfg = ShearConfig { threads: 2, ..ShearConfig::default() };
    let mut c = build_shear_cell(&cfg, &packing).expect("cell");
    c.sim.world.get_mut::<Wall>(c.top).unwrap().x = AxisControl::Velocity(-0.2);
    c.sim.world.get_mut::<Wall>(c.bottom).unwrap().x = AxisControl::Velocity(0.2);
    c
}

fn walls(sim: &mut Simulation) -> Vec<[u64; 6]> {
    let mut q = sim.world.query::<&Wall>();
    q.iter(&sim.world)
        .map(|w| {
            let v = [w.velocity.x, w.velocity.y, w.displacement.x, w.displacement.y, w.force.x, w.force.y];
            v.map(f64::to_bits)
        })
        .collect()
}

#[test]
fn saved_state_continues_bit_for_bit() {
    const N: u64 = 2000;
    let mut straight = cell();
    straight.sim.run(2 * N);
    let mut first = cell();
    first.sim.run(N);
    let json = serde_json::to_string(&SimState::capture(&mut first.sim)).unwrap();
    let state: SimState = serde_json::from_str(&json).unwrap();
    assert!(state.contacts.len() > 100, "the saved state should hold loaded contacts");
    let mut resumed = state.into_simulation().expect("rebuilt");
    assert_eq!(resumed.pipeline_name(), "engine");
    resumed.run(N);
    assert_eq!(resumed.clock().step, straight.sim.clock().step);
    assert_eq!(resumed.clock().time.to_bits(), straight.sim.clock().time.to_bits());
    assert_eq!(resumed.state_hash(), straight.sim.state_hash(), "grains differ after the resume");
    assert_eq!(walls(&mut resumed), walls(&mut straight.sim), "walls differ after the resume");
    // And the state read back equals the state written.
    assert_eq!(SimState::capture(&mut first.sim), state);
}
