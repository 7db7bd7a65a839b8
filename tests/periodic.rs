//! The periodic boundary in x: wrapping with image counters, and the engine's neighbour list
//! against the oracle's brute-force minimum-image pair search.

use crate::common::*;
use polydem::prelude::*;

#[test]
fn image_counter_keeps_the_unwrapped_displacement_across_the_seam() {
    // A free grain at 3 m/s crosses a 5 mm cell many times in 20 ms: x + n·L = x₀ + v t.
    let width = 5e-3;
    let params =
        SimParams { periodic_x: Some(PeriodicX { x_min: 0.0, width }), dt: Some(1e-6), ..SimParams::default() };
    for v in [3.0, -3.0] {
        let mut b = SimulationBuilder::new(params.clone());
        let g = b.spawn_grain(
            GrainSpec::new(square(D)).translated(DVec2::new(1e-3, 2e-3)).with_velocity(DVec2::new(v, 0.0)),
        );
        let mut sim = b.build().unwrap();
        let x0 = sim.world.get::<Position>(g).unwrap().0.x;
        sim.run(20_000);
        let x = sim.world.get::<Position>(g).unwrap().0.x;
        let n = sim.world.get::<ImageCount>(g).unwrap().0;
        let t = sim.clock().time;
        assert!((0.0..width).contains(&x), "x = {x} not wrapped");
        assert_eq!(n.abs(), 12, "crossings: {n}");
        assert!(
            (x + n as f64 * width - (x0 + v * t)).abs() < 1e-12,
            "unwrapped {} vs {}",
            x + n as f64 * width,
            x0 + v * t
        );
    }
}

fn periodic_packing(brute: bool) -> Simulation {
    let (nx, ny, spacing) = (9, 6, 0.8);
    let width = nx as f64 * spacing * D;
    let params = SimParams { periodic_x: Some(PeriodicX { x_min: 0.0, width }), ..SimParams::default() };
    let mut b = if brute { crate::oracle::builder(params) } else { SimulationBuilder::new(params) };
    let mut rng = Rng(17);
    lattice_packing(&mut b, &mut rng, nx, ny, spacing);
    b.build().unwrap()
}

#[test]
fn periodic_cell_list_finds_every_contact_across_the_seam() {
    let mut cells = periodic_packing(false);
    let mut brute = periodic_packing(true);
    cells.step();
    brute.step();
    let seam =
        |sim: &mut Simulation| sim.world.query::<&ContactPair>().iter(&sim.world).filter(|p| p.shift.x != 0.0).count();
    assert_eq!(cells.contact_count(), brute.contact_count());
    assert!(seam(&mut cells) >= 3, "contacts across the seam: {}", seam(&mut cells));
    assert_eq!(seam(&mut cells), seam(&mut brute));
    for _ in 0..300 {
        cells.step();
        brute.step();
    }
    assert_eq!(cells.contact_count(), brute.contact_count());
    let (a, b) = (cells.kinetic_energy(), brute.kinetic_energy());
    assert!((a - b).abs() <= 1e-9 * a, "{a} vs {b}");
}
