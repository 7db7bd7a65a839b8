//! The fast engine against the reference pipeline (the ECS systems of the default plugins),
//! and the engine's own invariances.
//!
//! * Same forces on the same state: on the shipped dense 1500-grain packing as a shear cell,
//!   fresh and after 3000 steps of shear (contacts with tangential springs, sliding
//!   contacts, grains across the seam), every grain's force and torque agree to 1e-10 of
//!   the largest force (torque: of the largest force × mean diameter). The two sum in a
//!   different order and their clip kernels differ in the last bits, so they cannot agree
//!   bit for bit; 1e-10 is many orders above round-off (≈1e-16 relative per operation).
//! * Results independent of bookkeeping: the skin of the neighbour list, how a run is cut
//!   into `run` calls (each call synchronises with the ECS), the thread count, skipping
//!   separated pairs whose gap cannot have closed, and keeping a contact's crossing edges
//!   while they must hold change no bit of the state.

use polydem::engine::{Engine, Pipeline};
use polydem::prelude::*;
use polydem::sample::Packing;
use polydem::shear::{ShearCell, ShearConfig, build_shear_cell_with};
use polydem::state::SimState;
use std::collections::HashMap;

fn shipped() -> Packing {
    Packing::read(concat!(env!("CARGO_MANIFEST_DIR"), "/data/packing-iso-1500-s1.json")).expect("shipped packing")
}

fn cell(pipeline: Pipeline, threads: usize) -> ShearCell {
    let cfg = ShearConfig { threads, ..ShearConfig::default() };
    let mut c = build_shear_cell_with(&cfg, &shipped(), pipeline).expect("cell");
    // Shear at the default speed: top wall at −v/2, bottom at +v/2.
    let v = cfg.velocity;
    c.sim.world.get_mut::<Wall>(c.top).unwrap().x = AxisControl::Velocity(-0.5 * v);
    c.sim.world.get_mut::<Wall>(c.bottom).unwrap().x = AxisControl::Velocity(0.5 * v);
    c
}

/// The state of `from` (grains, walls, contacts with their springs, clock) continued in
/// `to` by a simulation the engine runs (`polydem::state`, exact to the bit).
fn copy_state(from: &mut ShearCell, to: &mut ShearCell) {
    to.sim = SimState::capture(&mut from.sim).into_simulation().expect("state");
    assert_eq!(to.sim.pipeline_name(), "engine");
}

/// Largest force difference / largest force, and the same for torques (scaled by d).
fn force_difference(a: &mut ShearCell, b: &mut ShearCell) -> (f64, f64, f64) {
    let read = |c: &mut ShearCell| -> HashMap<u32, (DVec2, f64)> {
        c.sim
            .world
            .query::<(&ParticleId, &Force, &Torque)>()
            .iter(&c.sim.world)
            .map(|(i, f, t)| (i.0, (f.0, t.0)))
            .collect()
    };
    let (fa, fb) = (read(a), read(b));
    let f_max = fa.values().map(|(f, _)| f.length()).fold(0.0, f64::max);
    let d = shipped().mean_diameter;
    let (mut df, mut dt) = (0.0f64, 0.0f64);
    for (id, (f, t)) in &fa {
        let (g, u) = fb[id];
        df = df.max((*f - g).length());
        dt = dt.max((t - u).abs());
    }
    (df / f_max, dt / (f_max * d), f_max)
}

#[test]
fn engine_gives_the_reference_forces_on_the_dense_and_the_sheared_packing() {
    let mut reference = cell(Pipeline::Reference, 2);
    let mut fast = cell(Pipeline::Auto, 2);
    assert_eq!(reference.sim.pipeline_name(), "reference");
    assert_eq!(fast.sim.pipeline_name(), "engine");
    // Dense packing, fresh: one step each from the same state.
    reference.sim.step();
    fast.sim.step();
    let (df, dt, f_max) = force_difference(&mut reference, &mut fast);
    eprintln!("fresh packing: |ΔF|/F_max = {df:.2e}, |ΔT|/(F_max d) = {dt:.2e}, F_max = {f_max:.3e} N");
    assert!(df < 1e-10 && dt < 1e-10, "fresh: {df:e} {dt:e}");
    assert_eq!(reference.sim.contact_count(), fast.sim.contact_count());

    // Sheared: 3000 reference steps (springs loaded, some contacts sliding), then the same
    // state in both, one step each.
    reference.sim.run(3000);
    copy_state(&mut reference, &mut fast);
    let sliding = reference.sim.world.query::<&ContactForce>().iter(&reference.sim.world).filter(|f| f.sliding).count();
    let springs =
        reference.sim.world.query::<&TangentialSpring>().iter(&reference.sim.world).filter(|s| s.0 != 0.0).count();
    assert!(sliding > 0 && springs > 1000, "the sheared state must load springs: {springs} springs, {sliding} sliding");
    reference.sim.step();
    fast.sim.step();
    let (df, dt, f_max) = force_difference(&mut reference, &mut fast);
    eprintln!(
        "sheared: |ΔF|/F_max = {df:.2e}, |ΔT|/(F_max d) = {dt:.2e}, F_max = {f_max:.3e} N, {springs} springs, {sliding} sliding"
    );
    assert!(df < 1e-10 && dt < 1e-10, "sheared: {df:e} {dt:e}");
    assert_eq!(reference.sim.contact_count(), fast.sim.contact_count());
    // The springs too.
    let springs = |c: &mut ShearCell| -> HashMap<(u32, u32), f64> {
        c.sim
            .world
            .query::<(&ContactPair, &TangentialSpring)>()
            .iter(&c.sim.world)
            .map(|(p, s)| ((p.id_i, p.id_j), s.0))
            .collect()
    };
    let (sa, sb) = (springs(&mut reference), springs(&mut fast));
    let xi_max = sa.values().map(|x| x.abs()).fold(0.0, f64::max);
    let dxi = sa.iter().map(|(k, x)| (x - sb[k]).abs()).fold(0.0, f64::max);
    eprintln!("springs: max |Δξ|/ξ_max = {:.2e}", dxi / xi_max);
    assert!(dxi < 1e-10 * xi_max);
}

fn sheared_hash(threads: usize, skin: f64, chunks: &[u64]) -> (u64, u64) {
    sheared_hash_with(threads, skin, chunks, true, true)
}

fn sheared_hash_with(threads: usize, skin: f64, chunks: &[u64], skip: bool, reuse: bool) -> (u64, u64) {
    let mut c = cell(Pipeline::Auto, threads);
    let mut e = c.sim.world.resource_mut::<Engine>();
    (e.skin_fraction, e.skip_separated, e.reuse_crossings) = (skin, skip, reuse);
    for n in chunks {
        c.sim.run(*n);
    }
    (c.sim.state_hash(), c.sim.world.resource::<Engine>().rebuilds)
}

#[test]
fn engine_state_does_not_depend_on_skin_run_calls_or_threads() {
    let (base, rebuilds) = sheared_hash(2, 0.01, &[1200]);
    let (other_skin, rebuilds_other) = sheared_hash(2, 0.4, &[1200]);
    let (cut, _) = sheared_hash(2, 0.01, &[1, 299, 500, 400]);
    let (one_thread, _) = sheared_hash(1, 0.01, &[1200]);
    let (every_pair_tested, _) = sheared_hash_with(2, 0.01, &[1200], false, true);
    let (crossings_rediscovered, _) = sheared_hash_with(2, 0.01, &[1200], true, false);
    eprintln!("list builds: skin 0.01 → {rebuilds}, skin 0.4 → {rebuilds_other}");
    assert!(rebuilds > rebuilds_other, "a thicker skin must rebuild less often");
    assert_eq!(base, other_skin, "skin changed the state");
    assert_eq!(base, cut, "synchronising with the ECS changed the state");
    assert_eq!(base, one_thread, "the thread count changed the state");
    assert_eq!(base, every_pair_tested, "skipping separated pairs changed the state");
    assert_eq!(base, crossings_rediscovered, "keeping the crossing edges changed the state");
}
