//! The referee: a deliberately simple step of plain ECS systems, independent of the engine —
//! every pair tested by brute force (minimum image), every overlap clipped in full in every
//! step, components exact in every step. The engine is checked against it (`tests/engine.rs`).
//!
//! Built on [`SimulationBuilder::bare`] with [`OraclePlugin`]; the contact law is any
//! [`ContactModel`] (default the paper's).
#![allow(clippy::type_complexity, clippy::too_many_arguments)]

mod detect;
mod forces;
pub use forces::account_energy;
mod motion;

use polydem::prelude::*;
use std::sync::Mutex;

/// The contact model the oracle evaluates (a resource).
#[derive(Resource)]
pub struct OracleLaw(pub Box<dyn Fn(&Kinematics, &mut f64, &Material) -> LawForce + Send + Sync>);

/// Pair hooks the oracle applies after the law, in order (a resource).
#[derive(Resource, Default)]
pub struct OracleHooks(pub Vec<Box<dyn PairHook>>);

/// The oracle's step: the ECS systems of [`detect`], [`forces`] and [`motion`].
pub struct OraclePlugin {
    law: Mutex<Option<OracleLaw>>,
}

impl OraclePlugin {
    /// The oracle with the contact model `law`.
    pub fn new(law: impl ContactModel) -> Self {
        let law = OracleLaw(Box::new(move |k, xi, m| law.force(k, xi, m)));
        Self { law: Mutex::new(Some(law)) }
    }
}

impl Plugin for OraclePlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        b.world.insert_resource(self.law.lock().unwrap().take().expect("built once"));
        b.world.init_resource::<OracleHooks>();
        b.world.init_resource::<GrainTable>();
        b.world.init_resource::<ContactIndex>();
        b.world.init_resource::<ForceAccumulator>();
        b.world.init_resource::<detect::CandidatePairs>();
        b.world.init_resource::<detect::NarrowResults>();
        let integrator = b.params.integrator;
        b.add_systems(
            (motion::predict_grains(integrator), motion::wall_predict, motion::wrap_periodic)
                .chain()
                .in_set(StepSet::Predict),
        );
        b.add_systems(
            (
                (detect::prepare_grain_table, detect::brute_force_pairs, detect::narrow_phase, detect::sync_contacts)
                    .chain(),
                (forces::reset_forces, forces::body_forces, forces::contact_forces, forces::accumulate),
            )
                .chain()
                .in_set(ForceSystems::Contact),
        );
        b.add_systems((motion::sum_wall_forces, motion::stress_servo).chain().in_set(ForceSystems::Wall));
        b.add_systems(motion::correct_grains(integrator).in_set(CorrectSystems::Grains));
        b.add_systems(motion::wall_correct.in_set(CorrectSystems::Walls));
        b.add_systems((motion::check_finite, motion::advance_clock).chain().in_set(CorrectSystems::Clock));
    }
}

/// A builder whose step is the oracle's, with the paper's law.
pub fn builder(params: SimParams) -> SimulationBuilder {
    builder_with(params, PaperLaw::default())
}

/// A builder whose step is the oracle's, with `law`.
pub fn builder_with(params: SimParams, law: impl ContactModel) -> SimulationBuilder {
    let mut b = SimulationBuilder::bare(params);
    b.add_plugin(OraclePlugin::new(law));
    b
}
