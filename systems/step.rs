//! The step's systems: each runs one stage of the engine ([`crate::engine`]) in its set of
//! the ladder ([`crate::schedule`]).

use bevy_ecs::prelude::*;

use crate::diagnostics::Diagnostics;
use crate::engine::{Engine, PairHooks};
use crate::laws::ContactModel;
use crate::params::Clock;

/// The contact model the pair stage runs (a resource; its type picks the stage's code).
#[derive(Resource)]
pub struct Law<L: ContactModel>(pub L);

/// Read the ECS when a `run` starts; predict walls and grains; the neighbour list.
pub fn predict(world: &mut World) {
    world.resource_scope(|world, mut engine: Mut<Engine>| engine.predict_stage(world));
}

/// Detection, the contact law and the pair hooks of every listed pair.
pub fn contacts<L: ContactModel>(mut engine: ResMut<Engine>, law: Res<Law<L>>, hooks: Res<PairHooks>) {
    engine.pair_stage(&law.0, &hooks);
}

/// Contact sums, gravity and background damping.
pub fn accumulate(mut engine: ResMut<Engine>) {
    engine.accumulate_stage();
}

/// Wall force sums.
pub fn wall_sums(mut engine: ResMut<Engine>) {
    engine.wall_sum_stage();
}

/// The stress servos' applied forces.
pub fn stress_servos(mut engine: ResMut<Engine>) {
    engine.servo_stage();
}

/// Free grains corrected; contained contacts and non-finite grains into the diagnostics.
pub fn correct(mut engine: ResMut<Engine>, clock: Res<Clock>, mut diag: ResMut<Diagnostics>) {
    let (contained, non_finite) = engine.correct_stage();
    if contained > 0 || non_finite > 0 {
        diag.contained_contacts += contained;
        diag.non_finite_grains += non_finite;
        diag.note_step(clock.step);
    }
}

/// The walls' equations of motion.
pub fn wall_correct(mut engine: ResMut<Engine>) {
    engine.wall_correct_stage();
}

/// The ECS written back at synchronisation steps.
pub fn sync(world: &mut World) {
    world.resource_scope(|world, mut engine: Mut<Engine>| engine.sync_stage(world));
}

/// `step += 1; time += Δt`.
pub fn advance_clock(mut clock: ResMut<Clock>) {
    clock.step += 1;
    clock.time += clock.dt;
}
