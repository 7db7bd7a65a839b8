//! Biaxial compression between four smooth walls: the side walls a stress servo at p, the ends a
//! servo too while the packing consolidates, then moving in at a constant axial strain rate
//! to 10 % axial strain. Writes step, time, ε_a, ε_v (from the packing's box), σ_1 = σ_yy,
//! σ_3 = σ_xx (contacts over the box area, N/m), q = σ_1 − σ_3 and the wall pressures to a CSV
//! file.
//!
//! `cargo run --release --example biaxial -- [PACKING] [OUT.csv]`
use polydem::experiment::{BoxMeasure, BoxStressPlugin, Drive, Series, SeriesPlugin, Stage, StageEnd};
use polydem::experiment::{WallBox, WallPair, spawn_packing};
use polydem::prelude::*;
use polydem::sample::Packing;

/// Consolidate `packing` at `p` (N/m), then compress at axial strain rate `rate` (s⁻¹) to axial
/// strain `end`, writing the series to `csv` every 200 steps; how the two stages ended.
pub fn biaxial(packing: &Packing, csv: &str, p: f64, rate: f64, end: f64) -> Result<(StageEnd, StageEnd), BuildError> {
    // ANCHOR: grains
    let mut b = SimulationBuilder::new(SimParams::default());
    spawn_packing(&mut b, packing);
    // ANCHOR_END: grains
    let (size, d, n) =
        (DVec2::new(packing.domain.width, packing.domain.height), packing.mean_diameter, packing.grains.len());
    // ANCHOR: walls
    let servo = Drive::Stress { sigma: p, relax_speed: 5.0 };
    let walls = WallBox::around(DVec2::ZERO, size)
        .thickness(0.5 * d)
        .overhang(0.3 * size.x)
        .smooth()
        .sides(servo)
        .ends(servo)
        .spawn(&mut b);
    // ANCHOR_END: walls
    // ANCHOR: series
    b.add_plugin(BoxStressPlugin { every: 200 });
    let m = |w: &World| *w.resource::<BoxMeasure>();
    let series = Series::new()
        .column("eps_a", "-", move |w| m(w).strain_y())
        .column("eps_v", "-", move |w| m(w).volumetric_strain())
        .column("sigma_1", "N/m", move |w| m(w).stress.yy)
        .column("sigma_3", "N/m", move |w| m(w).stress.xx)
        .column("q", "N/m", move |w| m(w).stress.yy - m(w).stress.xx)
        .column("p_sides", "N/m", move |w| 0.5 * (m(w).state.pressures[0] + m(w).state.pressures[1]))
        .column("p_ends", "N/m", move |w| 0.5 * (m(w).state.pressures[2] + m(w).state.pressures[3]));
    b.add_plugin(SeriesPlugin::csv(csv, 200, series));
    // ANCHOR_END: series
    // ANCHOR: stages
    let mut sim = b.build()?;
    let at_rest = move |s: &mut Simulation| {
        walls.state(&s.world).worst_relative_error(p) < 0.01 && s.kinetic_energy() < 1e-6 * n as f64 * p * d * d
    };
    let consolidated = Stage::new("consolidate").check_every(1000).max_steps(200_000).run(&mut sim, at_rest);
    let height = walls.state(&sim.world).height;
    walls.drive(&mut sim.world, WallPair::Ends, Drive::Velocity(0.5 * rate * height));
    let compressed = |s: &mut Simulation| s.world.resource::<BoxMeasure>().strain_y() >= end;
    Ok((consolidated, Stage::new("compress").check_every(200).progress(true, n).run(&mut sim, compressed)))
    // ANCHOR_END: stages
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let packing = Packing::read(args.get(1).map_or("data/packing-iso-1500-s1.json", |s| s.as_str()))?;
    let csv = args.get(2).map_or("out/biaxial.csv", |s| s.as_str());
    std::fs::create_dir_all(std::path::Path::new(csv).parent().unwrap_or(std::path::Path::new(".")))?;
    let (consolidated, compressed) = biaxial(&packing, csv, 1.6e5, 8.0, 0.10)?;
    println!("consolidation {consolidated:?}, compression {compressed:?}: the series is in {csv}");
    Ok(())
}
