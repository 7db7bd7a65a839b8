//! The set ladder: one schedule run is one time step.
//!
//! | set | what runs there |
//! |---|---|
//! | [`StepSet::First`] | nothing (a stable hook for users) |
//! | [`StepSet::Predict`] | [`PredictSystems`]: integrator predictor / first half-kick and drift; walls move |
//! | [`StepSet::Boundary`] | periodic wrapping of positions |
//! | [`StepSet::Detection`] | [`DetectionSystems`]: prepare → broad → narrow → contacts |
//! | [`StepSet::Forces`] | [`ForceSystems`]: reset → body → contact → modify → accumulate → wall → post |
//! | [`StepSet::Correct`] | [`CorrectSystems`]: integrator corrector / second half-kick; wall equations of motion; finite-state check and clock advance |
//! | [`StepSet::Measure`] | [`MeasureSystems`]: prepare → compute → derive; measurements into resources (no I/O) |
//! | [`StepSet::Output`] | [`OutputSystems`]: series → record; writers and recorders |
//! | [`StepSet::Last`] | nothing (a stable hook for users) |
//!
//! The clock advances at the end of [`StepSet::Correct`] ([`CorrectSystems::Clock`]): a system
//! before it sees [`Clock::step`](crate::params::Clock::step) = the steps completed before this
//! one, a system in `Measure`, `Output` or `Last` sees the steps completed including this one
//! (and `Clock::time` at the end of the step).

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;

/// Label of the step schedule.
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Step;

/// Top-level stages of a step, chained in this order.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StepSet {
    /// Empty bookend.
    First,
    /// Predictor / first half of the integrator.
    Predict,
    /// Boundary conditions on positions (periodic wrap).
    Boundary,
    /// Contact detection.
    Detection,
    /// Force computation.
    Forces,
    /// Corrector / second half of the integrator.
    Correct,
    /// Measurements.
    Measure,
    /// Output.
    Output,
    /// Empty bookend.
    Last,
}

/// Stages of [`StepSet::Predict`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PredictSystems {
    /// Free grains.
    Grains,
    /// Walls and their member grains.
    Walls,
}

/// Stages of [`StepSet::Correct`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CorrectSystems {
    /// Free grains.
    Grains,
    /// Walls and their member grains.
    Walls,
    /// The finite-state check, then the clock advance (`step += 1; time += Δt`).
    Clock,
}

/// Stages of [`StepSet::Detection`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DetectionSystems {
    /// Gather grain state into [`crate::tables::GrainTable`].
    Prepare,
    /// Broad phase into [`crate::tables::CandidatePairs`].
    Broad,
    /// Narrow phase into [`crate::tables::NarrowResults`].
    Narrow,
    /// Create, update and remove contact entities (the one sync point for contacts).
    Contacts,
}

/// Stages of [`StepSet::Forces`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ForceSystems {
    /// Zero the accumulators.
    Reset,
    /// Body forces: gravity, background damping.
    Body,
    /// The contact law, per contact, into [`crate::components::ContactForce`].
    Contact,
    /// User adjustments of per-contact forces (cohesion, …) before they are summed.
    Modify,
    /// Sum per-contact forces onto grains.
    Accumulate,
    /// Wall forces and controls.
    Wall,
    /// Write the sums into the grains' Force and Torque.
    Post,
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

/// Configure the ladder on a schedule.
pub fn configure_ladder(schedule: &mut Schedule) {
    use StepSet::*;
    schedule.configure_sets((First, Predict, Boundary, Detection, Forces, Correct, Measure, Output, Last).chain());
    schedule.configure_sets((PredictSystems::Grains, PredictSystems::Walls).chain().in_set(Predict));
    use CorrectSystems as C;
    schedule.configure_sets((C::Grains, C::Walls, C::Clock).chain().in_set(Correct));
    use DetectionSystems as D;
    schedule.configure_sets((D::Prepare, D::Broad, D::Narrow, D::Contacts).chain().in_set(Detection));
    use MeasureSystems as M;
    schedule.configure_sets((M::Prepare, M::Compute, M::Derive).chain().in_set(Measure));
    schedule.configure_sets((OutputSystems::Series, OutputSystems::Record).chain().in_set(Output));
    use ForceSystems as F;
    schedule.configure_sets(
        (F::Reset, F::Body, F::Contact, F::Modify, F::Accumulate, F::Wall, F::Post).chain().in_set(Forces),
    );
}
