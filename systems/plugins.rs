//! The default plugins: each adds one stage's systems and resources. The default list is
//! data ([`default_plugins`]); a user removes or replaces any entry on the
//! [`crate::simulation::SimulationBuilder`].

use bevy_ecs::prelude::*;

use super::{boundary, clock, detection, forces, integrate, walls};
use crate::prelude::*;
use crate::simulation::{Plugin, SimulationBuilder};

/// The integrator chosen in [`SimParams::integrator`].
#[derive(Debug, Default, Clone, Copy)]
pub struct IntegratorPlugin;

impl Plugin for IntegratorPlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        match b.params.integrator {
            IntegratorKind::Gear => {
                b.schedule.add_systems(integrate::gear::gear_predict.in_set(PredictSystems::Grains));
                b.schedule.add_systems(integrate::gear::gear_correct.in_set(CorrectSystems::Grains));
            }
            IntegratorKind::Verlet => {
                b.schedule.add_systems(integrate::verlet::verlet_predict.in_set(PredictSystems::Grains));
                b.schedule.add_systems(integrate::verlet::verlet_correct.in_set(CorrectSystems::Grains));
            }
        }
    }
}

/// Rigid walls: prediction, force sums, equations of motion.
#[derive(Debug, Default, Clone, Copy)]
pub struct WallPlugin;

impl Plugin for WallPlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        b.schedule.add_systems(walls::wall_predict.in_set(PredictSystems::Walls));
        b.schedule.add_systems(walls::sum_wall_forces.in_set(ForceSystems::Wall));
        b.schedule.add_systems(walls::wall_correct.in_set(CorrectSystems::Walls));
    }
}

/// Periodic wrapping in x (runs only when [`SimParams::periodic_x`] is set).
#[derive(Debug, Default, Clone, Copy)]
pub struct PeriodicPlugin;

impl Plugin for PeriodicPlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        b.schedule.add_systems(boundary::wrap_periodic.run_if(boundary::is_periodic).in_set(StepSet::Boundary));
    }
}

/// Gathering grain state, the narrow phase and the contact entities.
#[derive(Debug, Default, Clone, Copy)]
pub struct DetectionPlugin;

impl Plugin for DetectionPlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        b.world.init_resource::<GrainTable>();
        b.world.init_resource::<CandidatePairs>();
        b.world.init_resource::<NarrowResults>();
        b.world.init_resource::<ContactIndex>();
        b.schedule.add_systems(detection::prepare::prepare_grain_table.in_set(DetectionSystems::Prepare));
        b.schedule.add_systems(detection::narrow_phase::polygon_narrow_phase.in_set(DetectionSystems::Narrow));
        b.schedule.add_systems(detection::contacts::sync_contacts.in_set(DetectionSystems::Contacts));
    }
}

/// The default broad phase: a cell list. Replace it with another plugin that writes
/// [`CandidatePairs`] in [`DetectionSystems::Broad`].
#[derive(Debug, Default, Clone, Copy)]
pub struct CellListBroadPhasePlugin;

impl Plugin for CellListBroadPhasePlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        b.world.init_resource::<detection::broad_phase::CellGrid>();
        b.schedule.add_systems(detection::broad_phase::cell_list_broad_phase.in_set(DetectionSystems::Broad));
    }
}

/// Force reset, body forces, the contact law and the sum onto grains.
#[derive(Debug, Default, Clone, Copy)]
pub struct ForcePlugin;

impl Plugin for ForcePlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        b.world.init_resource::<ForceAccumulator>();
        if !b.world.contains_resource::<ContactLaw>() {
            b.world.insert_resource(ContactLaw::default());
        }
        b.schedule.add_systems(forces::reset::reset_forces.in_set(ForceSystems::Reset));
        b.schedule.add_systems(forces::body::body_forces.in_set(ForceSystems::Body));
        b.schedule.add_systems(forces::contact_law::contact_forces.in_set(ForceSystems::Contact));
        b.schedule.add_systems(forces::accumulate::accumulate_contact_forces.in_set(ForceSystems::Accumulate));
    }
}

/// The finite-state check and the clock.
#[derive(Debug, Default, Clone, Copy)]
pub struct ClockPlugin;

impl Plugin for ClockPlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        b.schedule.add_systems((clock::check_finite, clock::advance_clock).chain().in_set(CorrectSystems::Clock));
    }
}

/// The default plugin list, in order.
pub fn default_plugins() -> Vec<Box<dyn Plugin>> {
    vec![
        Box::new(IntegratorPlugin),
        Box::new(WallPlugin),
        Box::new(PeriodicPlugin),
        Box::new(DetectionPlugin),
        Box::new(CellListBroadPhasePlugin),
        Box::new(ForcePlugin),
        Box::new(ClockPlugin),
    ]
}

/// The plugins whose systems make up the step; the fast engine replaces exactly these.
pub fn step_plugin_types() -> [std::any::TypeId; 7] {
    use std::any::TypeId;
    [
        TypeId::of::<IntegratorPlugin>(),
        TypeId::of::<WallPlugin>(),
        TypeId::of::<PeriodicPlugin>(),
        TypeId::of::<DetectionPlugin>(),
        TypeId::of::<CellListBroadPhasePlugin>(),
        TypeId::of::<ForcePlugin>(),
        TypeId::of::<ClockPlugin>(),
    ]
}
