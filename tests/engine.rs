//! The engine against the oracle (`tests/oracle`: brute-force pairs, a full clip of every
//! pair in every step, plain ECS systems), and the engine's own invariances.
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
//! * Any neighbour strategy that offers every pair within reach gives the same bits: the
//!   cell list against all pairs tested, in the periodic shear cell and in a box of four
//!   one-rectangle walls (whose pairs the engine filters by the wall's polygon); a strategy
//!   that leaves pairs out changes the state.

use polydem::engine::{AllPairs, Engine, NeighbourGrains, NeighbourStrategy, PairSink};
use polydem::prelude::*;
use polydem::sample::Packing;
use polydem::shear::{ShearCell, ShearConfig, build_shear_cell_with};
use polydem::state::SimState;
use std::collections::HashMap;

fn shipped() -> Packing {
    Packing::read(concat!(env!("CARGO_MANIFEST_DIR"), "/data/packing-iso-1500-s1.json")).expect("shipped packing")
}

fn cell(oracle: bool, threads: usize) -> ShearCell {
    let cfg = ShearConfig { threads, ..ShearConfig::default() };
    let builder = if oracle { crate::oracle::builder } else { SimulationBuilder::new };
    let mut c = build_shear_cell_with(&cfg, &shipped(), builder).expect("cell");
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
fn engine_gives_the_oracle_forces_on_the_dense_and_the_sheared_packing() {
    let mut reference = cell(true, 2);
    let mut fast = cell(false, 2);
    assert_eq!(reference.sim.pipeline_name(), "bare");
    assert_eq!(fast.sim.pipeline_name(), "engine");
    // Dense packing, fresh: one step each from the same state.
    reference.sim.step();
    fast.sim.step();
    let (df, dt, f_max) = force_difference(&mut reference, &mut fast);
    eprintln!("fresh packing: |ΔF|/F_max = {df:.2e}, |ΔT|/(F_max d) = {dt:.2e}, F_max = {f_max:.3e} N");
    assert!(df < 1e-10 && dt < 1e-10, "fresh: {df:e} {dt:e}");
    assert_eq!(reference.sim.contact_count(), fast.sim.contact_count());

    // Sheared: 3000 oracle steps (springs loaded, some contacts sliding), then the same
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
    let mut c = cell(false, threads);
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

/// Cohesion per unit contact-line length, N/m (the example's hook).
struct Cohesion(f64);

impl PairHook for Cohesion {
    fn modify(&self, c: &mut ContactMut, _: &Kinematics) {
        c.normal -= self.0 * c.geometry.chord_length;
    }
}

/// 144 shaken grains in a box whose side walls are stress servos and whose ends move in,
/// with a cohesion hook and the energy ledger, on the engine or on the oracle.
fn servo_box(oracle: bool) -> Simulation {
    servo_box_with(oracle, |_| {})
}

/// [`servo_box`] with the builder changed by `configure` before the build.
fn servo_box_with(oracle: bool, configure: impl FnOnce(&mut SimulationBuilder)) -> Simulation {
    use polydem::experiment::{Drive, WallBox};
    use polydem::measure::energy::{EnergyLedger, EnergyPlugin};
    let params = SimParams { background_damping: 50.0, ..SimParams::default() };
    let mut b = if oracle { crate::oracle::builder(params) } else { SimulationBuilder::new(params) };
    let mut rng = crate::common::Rng(11);
    let grains = crate::common::lattice_packing(&mut b, &mut rng, 12, 12, 0.9);
    for (k, e) in grains.into_iter().enumerate() {
        b.world.get_mut::<Velocity>(e).unwrap().0 = DVec2::from_angle(k as f64) * 0.2;
    }
    let d = crate::common::D;
    let (lo, hi) = (DVec2::splat(-0.25 * d), DVec2::splat((12.0 * 0.9 + 0.25) * d));
    WallBox::around(lo, hi)
        .thickness(0.5 * d)
        .sides(Drive::Stress { sigma: 1.6e5, relax_speed: 0.5 })
        .ends(Drive::Velocity(0.02))
        .spawn(&mut b);
    if oracle {
        b.world.get_resource_or_insert_with(crate::oracle::OracleHooks::default).0.push(Box::new(Cohesion(2e4)));
        b.world.init_resource::<EnergyLedger>();
        b.add_systems(crate::oracle::account_energy.in_set(ForceSystems::Observe));
    } else {
        b.add_pair_hook(Cohesion(2e4));
        b.add_plugin(EnergyPlugin);
    }
    configure(&mut b);
    b.build().expect("box")
}

#[test]
fn engine_gives_the_oracle_forces_and_energy_in_a_servo_box_with_a_cohesion_hook() {
    use polydem::measure::energy::EnergyLedger;
    let (mut oracle, mut engine) = (servo_box(true), servo_box(false));
    assert_eq!((oracle.pipeline_name(), engine.pipeline_name()), ("bare", "engine"));
    let forces = |s: &mut Simulation| -> HashMap<u32, (DVec2, f64)> {
        s.world.query::<(&ParticleId, &Force, &Torque)>().iter(&s.world).map(|(i, f, t)| (i.0, (f.0, t.0))).collect()
    };
    for steps in [1u64, 399] {
        oracle.run(steps);
        engine.run(steps);
        let (fa, fb) = (forces(&mut oracle), forces(&mut engine));
        let f_max = fa.values().map(|(f, _)| f.length()).fold(0.0, f64::max);
        let df = fa.iter().map(|(id, (f, _))| (*f - fb[id].0).length()).fold(0.0, f64::max);
        let dt = fa.iter().map(|(id, (_, t))| (t - fb[id].1).abs()).fold(0.0, f64::max);
        eprintln!(
            "servo box after {} steps: |ΔF|/F_max = {:.2e}, |ΔT|/(F_max d) = {:.2e}",
            oracle.clock().step,
            df / f_max,
            dt / (f_max * crate::common::D)
        );
        assert!(
            df < 1e-10 * f_max && dt < 1e-10 * f_max * crate::common::D,
            "forces differ: {df:e} {dt:e} of {f_max:e}"
        );
        assert_eq!(oracle.contact_count(), engine.contact_count());
        let wall_x = |s: &mut Simulation| {
            let mut v: Vec<(u32, f64)> = s
                .world
                .query_filtered::<(&ParticleId, &Position), With<WallMember>>()
                .iter(&s.world)
                .map(|(i, x)| (i.0, x.0.x))
                .collect();
            v.sort_by_key(|r| r.0);
            v
        };
        let (wa, wb) = (wall_x(&mut oracle), wall_x(&mut engine));
        assert!(
            wa.iter().zip(&wb).all(|(a, b)| (a.1 - b.1).abs() < 1e-12 * crate::common::D),
            "walls {wa:?} vs {wb:?}"
        );
    }
    // The servo moved the side walls, the cohesion held contacts, the ledger saw work.
    let (la, lb) = (*oracle.world.resource::<EnergyLedger>(), *engine.world.resource::<EnergyLedger>());
    let terms = |l: &EnergyLedger| {
        [l.wall_work, l.normal_dashpot, l.tangential_dashpot, l.sliding, l.background, l.contact_work]
    };
    let scale = terms(&la).iter().map(|x| x.abs()).fold(0.0, f64::max);
    eprintln!("ledger terms: oracle {:?}\n              engine {:?}", terms(&la), terms(&lb));
    assert!(la.wall_work != 0.0 && la.normal_dashpot > 0.0 && la.background > 0.0);
    for (a, b) in terms(&la).iter().zip(terms(&lb)) {
        assert!((a - b).abs() < 1e-9 * scale, "ledger term {a:e} vs {b:e} (largest {scale:e})");
    }
}

/// Offers only the pairs of two even slots: a strategy that misses pairs.
struct EvenSlotsOnly;

impl NeighbourStrategy for EvenSlotsOnly {
    fn candidates(&mut self, grains: &NeighbourGrains, sink: &mut PairSink) {
        for a in (0..grains.len() as u32).step_by(2) {
            for b in (a + 2..grains.len() as u32).step_by(2) {
                sink.push(a, b);
            }
        }
    }
}

#[test]
fn neighbour_strategies_that_offer_every_pair_within_reach_give_the_same_bits() {
    let sheared = |configure: &dyn Fn(&mut SimulationBuilder)| {
        let cfg = ShearConfig { threads: 2, ..ShearConfig::default() };
        let mut c = build_shear_cell_with(&cfg, &shipped(), |params| {
            let mut b = SimulationBuilder::new(params);
            configure(&mut b);
            b
        })
        .expect("cell");
        c.sim.world.get_mut::<Wall>(c.top).unwrap().x = AxisControl::Velocity(-2.0);
        c.sim.world.get_mut::<Wall>(c.bottom).unwrap().x = AxisControl::Velocity(2.0);
        c.sim.run(1500);
        let pairs = c.sim.world.resource::<Engine>().pair_count();
        (c.sim.state_hash(), pairs)
    };
    let (cells, all) = (sheared(&|_| {}), sheared(&|b| _ = b.neighbour_strategy(AllPairs)));
    let missing = sheared(&|b| _ = b.neighbour_strategy(EvenSlotsOnly));
    eprintln!("shear cell: {} listed pairs (cell list), {} (all pairs), {} (even slots)", cells.1, all.1, missing.1);
    assert_eq!(cells, all, "the cell list and all pairs must list the same pairs and give the same state");
    assert_ne!(cells.0, missing.0, "a strategy that misses pairs must change the state");
    let boxed = |all_pairs: bool| {
        let mut s = servo_box_with(false, |b| {
            if all_pairs {
                b.neighbour_strategy(AllPairs);
            }
        });
        s.run(400);
        let pairs = s.world.resource::<Engine>().pair_count();
        (s.state_hash(), pairs)
    };
    let (cells, all) = (boxed(false), boxed(true));
    eprintln!("servo box: {} listed pairs both ways", cells.1);
    assert_eq!(cells, all, "the box: the same pairs and the same state with either strategy");
}

/// A body force pulling every free grain towards the origin (N per m of distance: 50 N/m).
fn pull_serial(mut engine: ResMut<Engine>) {
    for mut g in engine.grains_mut().filter(|g| g.is_free()) {
        let f = -50.0 * g.position() - 1e-3 * g.velocity();
        g.add_force(f);
    }
}

/// [`pull_serial`] over the parallel view.
fn pull_parallel(mut engine: ResMut<Engine>) {
    engine.par_grains_mut().filter(|g| g.is_free()).for_each(|mut g| {
        let f = -50.0 * g.position() - 1e-3 * g.velocity();
        g.add_force(f);
    });
}

#[test]
fn a_body_force_over_the_parallel_view_gives_the_serial_views_bits_at_any_thread_count() {
    let run = |parallel: bool, threads: usize| {
        let mut b = SimulationBuilder::new(SimParams { threads, ..SimParams::default() });
        polydem::experiment::spawn_packing(&mut b, &shipped());
        if parallel {
            b.add_systems(pull_parallel.in_set(ForceSystems::Body));
        } else {
            b.add_systems(pull_serial.in_set(ForceSystems::Body));
        }
        let mut s = b.build().expect("builds");
        let before = s.state_hash();
        s.run(300);
        (before, s.state_hash())
    };
    let serial = run(false, 2);
    assert_ne!(serial.0, serial.1, "the force must move the grains");
    assert_eq!(serial, run(true, 2), "parallel view, two threads");
    assert_eq!(serial, run(true, 1), "parallel view, one thread");
}
