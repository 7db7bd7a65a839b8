//! The set ladder: one schedule run is one time step, every stage a system over the engine's
//! dense state ([`crate::engine`]), every hook point a set.
//!
//! | set | the engine's stage | what a user's system does there |
//! |---|---|---|
//! | [`StepSet::First`] | — | resources that drive the step (a strain ramp) |
//! | [`StepSet::Predict`] | read the ECS when a `run` starts; walls and grains predicted, wrapped; neighbour list | — |
//! | [`ForceSystems::Contact`] | detection, contact law, pair hooks ([`PairHook`](crate::engine::PairHook)) | — (per-contact code is a pair hook) |
//! | [`ForceSystems::Accumulate`] | contact sums, gravity, background damping | — |
//! | [`ForceSystems::Body`] | — | body forces over the grains ([`Engine::grains_mut`](crate::engine::Engine::grains_mut)) |
//! | [`ForceSystems::Wall`] | wall force sums | — |
//! | [`ForceSystems::Control`] | — | wall controls and servo targets ([`Engine::wall_mut`](crate::engine::Engine::wall_mut)) |
//! | [`ForceSystems::Servo`] | stress servos' applied forces | — |
//! | [`ForceSystems::Observe`] | — | what reads the step's final forces (the energy ledger) |
//! | [`CorrectSystems::Grains`], [`CorrectSystems::Walls`] | correctors; finite check | — |
//! | [`CorrectSystems::Sync`] | the ECS written back at synchronisation steps | — |
//! | [`CorrectSystems::Clock`] | `step += 1; time += Δt` | — |
//! | [`StepSet::Measure`] ([`MeasureSystems`]), [`StepSet::Output`] ([`OutputSystems`]) | — | measurements and writers, at a [`Cadence`] |
//! | [`StepSet::Last`] | — | — |
//!
//! A per-step system (added with
//! [`SimulationBuilder::add_systems`](crate::simulation::SimulationBuilder::add_systems)) works
//! on resources and the engine's views; one that reads grain or contact components directly
//! would see the state of the last synchronisation, so `build()` refuses it. Systems that
//! read the components run at a cadence
//! ([`SimulationBuilder::at`](crate::simulation::SimulationBuilder::at)), where the engine has
//! written them.
//!
//! The clock advances at the end of [`StepSet::Correct`]: a system before it sees
//! [`Clock::step`](crate::params::Clock::step) = the steps completed before this one, a system
//! in `Measure`, `Output` or `Last` sees the steps completed including this one (and
//! `Clock::time` at the end of the step).

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;

/// Label of the step schedule.
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Step;

/// Top-level stages of a step, chained in this order.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StepSet {
    /// Before the step's motion.
    First,
    /// Predictor: walls and grains move, periodic wrap, neighbour list.
    Predict,
    /// Force computation ([`ForceSystems`]).
    Forces,
    /// Correctors, synchronisation, clock ([`CorrectSystems`]).
    Correct,
    /// Measurements ([`MeasureSystems`]).
    Measure,
    /// Output ([`OutputSystems`]).
    Output,
    /// Empty bookend.
    Last,
}

/// Stages of [`StepSet::Forces`], chained in this order.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ForceSystems {
    /// The pair loop: detection, contact law, pair hooks.
    Contact,
    /// The sums onto the grains and the built-in body forces.
    Accumulate,
    /// A user's body forces and damping, over the grains.
    Body,
    /// Wall force sums.
    Wall,
    /// A user's wall controllers (controls, servo targets).
    Control,
    /// The stress servos.
    Servo,
    /// What reads the step's final forces (the energy ledger).
    Observe,
}

/// Stages of [`StepSet::Correct`], chained in this order.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CorrectSystems {
    /// Free grains (and the finite-state check).
    Grains,
    /// Walls' equations of motion.
    Walls,
    /// The state written into the ECS at synchronisation steps.
    Sync,
    /// The clock advance (`step += 1; time += Δt`).
    Clock,
}

/// Stages of [`StepSet::Measure`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MeasureSystems {
    /// What the measurements read and an experiment keeps current (its strain, the layers'
    /// bounds).
    Prepare,
    /// The measurements (stress, fabric, rotations, box state).
    Compute,
    /// Quantities derived from them (per-layer profiles).
    Derive,
}

/// Stages of [`StepSet::Output`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OutputSystems {
    /// The experiment's series row ([`crate::experiment::SeriesPlugin`]).
    Series,
    /// Recorders and writers, which may log that row.
    Record,
}

/// How often systems that read the ECS run ([`SimulationBuilder::at`](crate::simulation::SimulationBuilder::at)):
/// the engine writes the components in exactly those steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cadence {
    /// In every step that completes a multiple of `n` steps (`n = 0`: never).
    Every(u64),
    /// At the measurements ([`MeasureEvery`](crate::measure::MeasureEvery)).
    Measurements,
    /// In every step in which the engine writes the ECS, for whatever reason (for systems
    /// that keep an interval of their own, registered with [`sync_every`]).
    Synchronised,
}

/// The intervals (steps) at which the ECS must be written because a system reads it.
#[derive(Resource, Clone, Debug, Default, PartialEq, Eq)]
pub struct SyncCadences(pub(crate) Vec<u64>);

/// Make the engine write the ECS every `n` completed steps (for writers inserted into a
/// built simulation, like the recorders).
pub fn sync_every(world: &mut World, n: u64) {
    world.get_resource_or_insert_with(SyncCadences::default).0.push(n);
}

/// Configure the ladder on a schedule.
pub fn configure_ladder(schedule: &mut Schedule) {
    use StepSet::*;
    schedule.configure_sets((First, Predict, Forces, Correct, Measure, Output, Last).chain());
    use ForceSystems as F;
    schedule.configure_sets(
        (F::Contact, F::Accumulate, F::Body, F::Wall, F::Control, F::Servo, F::Observe).chain().in_set(Forces),
    );
    use CorrectSystems as C;
    schedule.configure_sets((C::Grains, C::Walls, C::Sync, C::Clock).chain().in_set(Correct));
    use MeasureSystems as M;
    schedule.configure_sets((M::Prepare, M::Compute, M::Derive).chain().in_set(Measure));
    schedule.configure_sets((OutputSystems::Series, OutputSystems::Record).chain().in_set(Output));
}
