//! The state of a box of walls as a measurement: faces, wall pressures, the stress from the
//! contacts over the box's area, and the strains since a reference state, every `n` steps
//! ([`BoxStressPlugin`] → [`BoxMeasure`]).
//!
//! Signs: compression positive. `σ` is the Rothenburg–Selvadurai stress of the contacts
//! over the area between the walls' inner faces ([`crate::measure::contact_stress`]), so for
//! a packing at rest `σ_xx` equals the side walls' pressure and `σ_yy` the ends'. Strains are
//! engineering strains from the reference box: `ε_x = 1 − W/W₀`, `ε_y = 1 − H/H₀`,
//! `ε_v = 1 − A/A₀`.

use bevy_ecs::prelude::*;

use super::cadence::completed;
use super::wall_box::{BoxState, BoxWalls};
use crate::measure::{Tensor2, contact_stress};
use crate::schedule::{Cadence, MeasureSystems};
use crate::simulation::{Plugin, SimulationBuilder};

/// The box measured (a resource).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct BoxMeasure {
    /// Steps completed when measured.
    pub step: u64,
    /// Faces, size and wall pressures.
    pub state: BoxState,
    /// Stress of the contacts over the box area, N/m (compression positive).
    pub stress: Tensor2,
    /// The reference box of the strains (the first measurement unless reset).
    pub reference: Option<BoxState>,
}

impl BoxMeasure {
    /// Strain along x, `1 − W/W₀`.
    pub fn strain_x(&self) -> f64 {
        self.reference.map_or(0.0, |r| 1.0 - self.state.width / r.width)
    }

    /// Strain along y, `1 − H/H₀`.
    pub fn strain_y(&self) -> f64 {
        self.reference.map_or(0.0, |r| 1.0 - self.state.height / r.height)
    }

    /// Volumetric strain `1 − A/A₀` (positive: compaction).
    pub fn volumetric_strain(&self) -> f64 {
        self.reference.map_or(0.0, |r| 1.0 - self.state.area() / r.area())
    }

    /// Take the current box as the strains' reference.
    pub fn reset_strain(&mut self) {
        self.reference = Some(self.state);
    }
}

/// Measure the box (the system of [`BoxStressPlugin`]).
pub fn measure_box(world: &mut World) {
    let Some(walls) = world.get_resource::<BoxWalls>().copied() else { return };
    let state = walls.state(world);
    let stress = contact_stress(world, state.area()).total();
    let step = completed(world.resource::<crate::params::Clock>()).0;
    let mut m = world.get_resource_or_insert_with(BoxMeasure::default);
    m.step = step;
    m.state = state;
    m.stress = stress;
    if m.reference.is_none() {
        m.reference = Some(state);
    }
}

/// Measures the box of [`BoxWalls`] every `every` steps into [`BoxMeasure`].
#[derive(Clone, Copy, Debug)]
pub struct BoxStressPlugin {
    /// Measurement interval, steps.
    pub every: u64,
}

impl Plugin for BoxStressPlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        b.world.init_resource::<BoxMeasure>();
        b.at(Cadence::Every(self.every), measure_box.in_set(MeasureSystems::Compute));
    }
}
