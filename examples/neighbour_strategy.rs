//! A neighbour strategy of one's own: sweep and prune instead of the cell list.
//!
//! At every neighbour-list build the engine asks its strategy for candidate pairs and tests
//! each one itself (bounding circles within the skin, minimum image), then sorts them by
//! key, so any strategy that offers every pair within reach gives the same list, and the
//! same bits, as the default cell list. Here the bounding intervals along x are sorted and
//! swept, and a pair is offered when the intervals overlap in y too; in the periodic cell
//! every grain also enters one period to the left, so pairs across the seam are found.
//!
//! The shipped packing is sheared in its periodic cell (top wall at 2 m/s, so grains
//! cross the seam) with both strategies; the example checks that the states agree bit for
//! bit and prints the time each took.
//!
//! Run: `cargo run --release --example neighbour_strategy -- [PACKING] [STEPS]`

use polydem::engine::{NeighbourGrains, NeighbourStrategy, PairSink};
use polydem::prelude::*;
use polydem::sample::Packing;
use polydem::shear::{ShearConfig, build_shear_cell_with};

// ANCHOR: strategy
/// Sweep and prune along x; `entries` is kept between builds.
#[derive(Default)]
struct SweepAndPrune {
    entries: Vec<(f64, f64, u32)>, // (interval start, end, slot)
}

impl NeighbourStrategy for SweepAndPrune {
    fn candidates(&mut self, grains: &NeighbourGrains, sink: &mut PairSink) {
        let reach = |k: usize| grains.radius(k) + 0.5 * grains.skin();
        let shifts: &[f64] = match grains.periodic() {
            Some(p) => &[0.0, -p.width],
            None => &[0.0],
        };
        self.entries.clear();
        for k in 0..grains.len() {
            for s in shifts {
                let x = grains.centre(k).x + s;
                self.entries.push((x - reach(k), x + reach(k), k as u32));
            }
        }
        self.entries.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        for (n, &(_, end, a)) in self.entries.iter().enumerate() {
            for &(_, _, b) in self.entries[n + 1..].iter().take_while(|e| e.0 <= end) {
                let dy = (grains.centre(a as usize).y - grains.centre(b as usize).y).abs();
                if dy <= reach(a as usize) + reach(b as usize) {
                    sink.push(a, b);
                }
            }
        }
    }
}
// ANCHOR_END: strategy

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "data/packing-iso-1500-s1.json".into());
    let steps: u64 = args.next().map_or(Ok(20_000), |s| s.parse())?;
    let packing = Packing::read(&path)?;
    let config = ShearConfig::default();
    let run = |sweep: bool| -> Result<(u64, f64, u64), Box<dyn std::error::Error>> {
        let mut cell = build_shear_cell_with(&config, &packing, |params| {
            let mut b = SimulationBuilder::new(params);
            if sweep {
                // ANCHOR: choose
                b.neighbour_strategy(SweepAndPrune::default());
                // ANCHOR_END: choose
            }
            b
        })?;
        cell.sim.world.get_mut::<Wall>(cell.top).expect("top wall").x = AxisControl::Velocity(2.0);
        let start = std::time::Instant::now();
        cell.sim.run(steps);
        let seconds = start.elapsed().as_secs_f64();
        let rebuilds = cell.sim.world.resource::<polydem::engine::Engine>().rebuilds;
        Ok((cell.sim.state_hash(), seconds, rebuilds))
    };
    let (cells, sweep) = (run(false)?, run(true)?);
    println!("{steps} steps of {path}, {} list builds each", cells.2);
    println!("cell list:       state hash {:016x}, {:.2} s", cells.0, cells.1);
    println!("sweep and prune: state hash {:016x}, {:.2} s", sweep.0, sweep.1);
    assert_eq!(cells.0, sweep.0, "the same list gives the same bits");
    Ok(())
}
