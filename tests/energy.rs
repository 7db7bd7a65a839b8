//! The energy ledger (`measure::energy`) against closed forms and against itself:
//! * a damped face-to-face collision: the normal dashpots dissipate exactly the kinetic
//!   energy lost, ½ m_eff (2 v₀)² (1 − e²), and the books close (residual below 1e-3 of the
//!   initial kinetic energy, the integrator's error at t_c/50);
//! * a sheared cell: the walls' work equals the grains' energy budget — the full residual and
//!   the contact law's own residual agree within 1e-3 of the wall work, so what does not close
//!   is the contact law's, not the walls' accounting.

use crate::common::*;
use polydem::measure::MeasureEvery;
use polydem::measure::energy::{EnergyLedger, EnergyPlugin};
use polydem::prelude::*;

#[test]
fn dashpots_dissipate_the_kinetic_energy_a_damped_collision_loses() {
    let s = D * std::f64::consts::PI.sqrt() / 2.0;
    let mut b = SimulationBuilder::new(SimParams { background_damping: 0.0, ..SimParams::default() });
    let v0 = 0.1;
    let gap = 0.02 * s;
    for sign in [-1.0, 1.0] {
        let spec = GrainSpec::new(moved(&square(s), DVec2::new(sign * (s / 2.0 + gap), 0.0)));
        b.spawn_grain(spec.with_velocity(DVec2::new(-sign * v0, 0.0)));
    }
    b.add_plugin(EnergyPlugin);
    b.world.insert_resource(MeasureEvery(1));
    let mut sim = b.build().unwrap();
    let k0 = sim.kinetic_energy();
    let mut touched = false;
    for _ in 0..100_000 {
        sim.step();
        touched |= sim.contact_count() > 0;
        if touched && sim.contact_count() == 0 {
            break;
        }
    }
    assert!(touched, "the squares never met");
    let l = *sim.world.resource::<EnergyLedger>();
    let lost = k0 - l.kinetic;
    assert!(lost > 0.01 * k0, "a damped collision loses energy: {lost} of {k0}");
    assert!((l.normal_dashpot - lost).abs() < 1e-3 * k0, "dashpot {} vs lost {lost}", l.normal_dashpot);
    assert!(l.residual().abs() < 1e-3 * k0, "residual {} of {k0}", l.residual());
    assert_eq!((l.sliding, l.wall_work, l.background), (0.0, 0.0, 0.0));
}

#[test]
fn walls_work_equals_the_grains_energy_budget_in_a_sheared_cell() {
    use polydem::shear::*;
    let packing = shrunk_tessellation(200, 20.0, 10.0, 3, 0.9);
    let dir = crate::common::scratch("energy");
    let cfg = ShearConfig {
        velocity: 1.6,
        strain: 0.3,
        steady_from: 0.1,
        every: 200,
        energy: true,
        ..ShearConfig::default()
    };
    let o = run_shear(&cfg, &packing, &dir, false).expect("run");
    assert_eq!(o.pipeline, "engine");
    let text = std::fs::read_to_string(dir.join("energy.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let last: Vec<f64> = lines.last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    let col = |name: &str| last[header.iter().position(|h| *h == name).unwrap()];
    let w = col("wall_work");
    assert!(w > 0.0, "the walls do work on a sheared packing: {w}");
    let dissipated = col("normal_dashpot") + col("tangential_dashpot") + col("sliding") + col("background");
    assert!(dissipated > 0.5 * w, "most of the work is dissipated: {dissipated} of {w}");
    let (r, rc) = (col("residual"), col("contact_residual"));
    eprintln!("γ 0.3: W = {w:.4e} J, D = {dissipated:.4e} J, residual {r:.3e} J, contact residual {rc:.3e} J");
    assert!((r - rc).abs() < 1e-3 * w, "residual {r} vs the contact law's {rc} (W = {w})");
    std::fs::remove_dir_all(&dir).ok();
}
