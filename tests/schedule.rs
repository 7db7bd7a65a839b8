//! The schedule: no ambiguities in the default ladder (and the check can fail); `build()`
//! refuses a per-step system that would read the components between synchronisations, and
//! accepts the same system at a cadence, where it sees the state of its step.

use crate::common::*;
use polydem::prelude::*;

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

fn push_up(mut engine: ResMut<Engine>) {
    engine.grains_mut().for_each(|mut g| g.add_force(DVec2::new(0.0, 1e-9)));
}

fn push_down(mut engine: ResMut<Engine>) {
    engine.grains_mut().for_each(|mut g| g.add_force(DVec2::new(0.0, -1e-9)));
}

#[test]
fn ambiguity_detection_catches_two_unordered_body_forces() {
    let mut b = SimulationBuilder::new(SimParams::default());
    b.spawn_grain(GrainSpec::new(square(D)));
    b.add_systems((push_up, push_down).in_set(ForceSystems::Body));
    b.deny_ambiguities(true);
    assert!(matches!(b.build(), Err(BuildError::Schedule(_))));
    // Ordered, the same two are fine.
    let mut b = SimulationBuilder::new(SimParams::default());
    b.spawn_grain(GrainSpec::new(square(D)));
    b.add_systems((push_up, push_down).chain().in_set(ForceSystems::Body));
    b.deny_ambiguities(true);
    assert!(b.build().is_ok());
}

fn stale_force_writer(mut q: Query<&mut Force>) {
    for mut f in &mut q {
        f.0.y += 0.0;
    }
}

fn whole_world(_: &mut World) {}

/// Velocities seen at every 7th step.
#[derive(Resource, Default)]
struct Seen(Vec<(u64, f64)>);

fn note_velocity(clock: Res<Clock>, q: Query<&Velocity>, mut seen: ResMut<Seen>) {
    seen.0.extend(q.iter().map(|v| (clock.step, v.0.y)));
}

#[test]
fn build_refuses_a_per_step_system_that_reads_components_and_takes_it_at_a_cadence() {
    for exclusive in [false, true] {
        let mut b = SimulationBuilder::new(SimParams::default());
        b.spawn_grain(GrainSpec::new(square(D)));
        if exclusive {
            b.add_systems(whole_world.in_set(ForceSystems::Body));
        } else {
            b.add_systems(stale_force_writer.in_set(ForceSystems::Body));
        }
        match b.build() {
            Err(BuildError::StaleAccess(system, what)) => {
                assert!(system.contains(if exclusive { "whole_world" } else { "stale_force_writer" }), "{system}");
                assert!(what.contains(if exclusive { "exclusive" } else { "Force" }), "{what}");
            }
            Err(e) => panic!("wrong error: {e}"),
            Ok(_) => panic!("a per-step system reading components was accepted"),
        }
    }
    // At a cadence the same kind of system runs in exactly the synchronised steps and sees
    // their state: the velocities a simulation has after `run(7)`, `run(7)`, … (whose ends are
    // synchronised), bit for bit.
    let falling = |cadence: bool| {
        let mut b = SimulationBuilder::new(SimParams { gravity: DVec2::new(0.0, -9.81), ..SimParams::default() });
        b.spawn_grain(GrainSpec::new(square(D)));
        b.world.init_resource::<Seen>();
        if cadence {
            b.at(Cadence::Every(7), note_velocity.in_set(MeasureSystems::Compute));
        }
        b.build().expect("a cadence system may read components")
    };
    let mut sim = falling(true);
    sim.run(30);
    let seen = sim.world.resource::<Seen>().0.clone();
    assert_eq!(seen.iter().map(|s| s.0).collect::<Vec<_>>(), [7, 14, 21, 28]);
    let mut plain = falling(false);
    for (step, vy) in seen {
        plain.run(7);
        let v = plain.world.query::<&Velocity>().single(&plain.world).unwrap().0.y;
        assert!(v < 0.0 && v.to_bits() == vy.to_bits(), "step {step}: v_y {vy} seen, {v} after run");
    }
}
