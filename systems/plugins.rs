//! The default plugins and the builder's defaults: [`StepPlugin`] puts the step's systems
//! ([`super::step`]) into the ladder; [`SimulationBuilder::new`] is
//! [`SimulationBuilder::bare`] with [`default_plugins`]; the contact model is chosen with
//! [`SimulationBuilder::contact_model`], the neighbour strategy with
//! [`SimulationBuilder::neighbour_strategy`].

use bevy_ecs::prelude::*;

use super::step::{self, Law};
use crate::engine::{Engine, NeighbourStrategy, PairHooks, Strategy};
use crate::laws::{ContactLaw, ContactModel, PaperLaw};
use crate::prelude::*;
use crate::simulation::{Plugin, SimulationBuilder};
use crate::tables::{ContactIndex, ForceAccumulator, GrainTable};

/// The time step: the engine and its stages, the clock, the tables the measurements read.
#[derive(Debug, Default, Clone, Copy)]
pub struct StepPlugin;

impl Plugin for StepPlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        b.world.init_resource::<GrainTable>();
        b.world.init_resource::<ContactIndex>();
        b.world.init_resource::<ForceAccumulator>();
        b.world.init_resource::<PairHooks>();
        let mut engine = Engine::new();
        if let Some(strategy) = b.neighbour_strategy.take() {
            engine.neighbours = Strategy(strategy);
        }
        b.world.insert_resource(engine);
        let contacts = match b.contact_stage.take() {
            Some(stage) => stage,
            None => {
                b.world.insert_resource(Law(PaperLaw::default()));
                step::contacts::<PaperLaw>.into_configs()
            }
        };
        b.add_stage_systems(step::predict.in_set(StepSet::Predict));
        b.add_stage_systems(contacts.in_set(ForceSystems::Contact));
        b.add_stage_systems(step::accumulate.in_set(ForceSystems::Accumulate));
        b.add_stage_systems(step::wall_sums.in_set(ForceSystems::Wall));
        b.add_stage_systems(step::stress_servos.in_set(ForceSystems::Servo));
        b.add_stage_systems(step::correct.in_set(CorrectSystems::Grains));
        b.add_stage_systems(step::wall_correct.in_set(CorrectSystems::Walls));
        b.add_stage_systems(step::sync.in_set(CorrectSystems::Sync));
        b.add_stage_systems(step::advance_clock.in_set(CorrectSystems::Clock));
    }
}

/// The default plugin list, in order.
pub fn default_plugins() -> Vec<Box<dyn Plugin>> {
    vec![Box::new(StepPlugin)]
}

impl SimulationBuilder {
    /// A builder with the default plugins ([`default_plugins`]) and the default material.
    pub fn new(params: SimParams) -> Self {
        let mut b = Self::bare(params);
        for p in default_plugins() {
            b.add_boxed_plugin(p);
        }
        b
    }

    /// Run `law` in the pair loop instead of the paper's ([`ContactModel`]; statically
    /// dispatched).
    pub fn contact_model<L: ContactModel>(&mut self, law: L) -> &mut Self {
        self.world.insert_resource(Law(law));
        self.contact_stage = Some(step::contacts::<L>.into_configs());
        self
    }

    /// Choose which pairs the neighbour-list builds test ([`NeighbourStrategy`]; default
    /// [`CellList`](crate::engine::CellList)). Any strategy that offers every pair within
    /// reach gives the same list and the same bits.
    pub fn neighbour_strategy(&mut self, strategy: impl NeighbourStrategy) -> &mut Self {
        self.neighbour_strategy = Some(Box::new(strategy));
        self
    }

    /// Run a law of boxed parts ([`ContactLaw`]).
    pub fn contact_law(&mut self, law: ContactLaw) -> &mut Self {
        self.contact_model(law)
    }
}
