//! # polydem
//!
//! Two-dimensional discrete-element simulation of convex polygonal grains on an ECS
//! (bevy_ecs), after Peña, García-Rojo & Herrmann, *Granular Matter* 9 (2007).
//!
//! * Grains, contacts and walls are entities ([`components`]): the model between `run`
//!   calls, and what measurements, recorders and checkpoints read.
//! * One run of the [`schedule::Step`] schedule is one time step; its stages are systems over
//!   the engine's dense state ([`engine`]) in the set ladder of [`schedule`], whose sets are
//!   the hook points for a user's systems.
//! * The contact law is any [`laws::ContactModel`], run inside the pair loop; the paper's
//!   area law is the default. Per-contact user code is a pair hook ([`engine::hooks`]).
//! * Units are SI throughout, two-dimensional: m, kg, s, N; density kg/m², stress N/m.
//!
//! ## Adding to the step
//! ```no_run
//! use polydem::prelude::*;
//! /// Cohesion per unit contact-line length, N/m.
//! struct Cohesion(f64);
//! impl PairHook for Cohesion {
//!     fn modify(&self, c: &mut ContactMut, _: &Kinematics) {
//!         c.normal -= self.0 * c.geometry.chord_length;
//!     }
//! }
//! let mut b = SimulationBuilder::new(SimParams::default());
//! b.add_pair_hook(Cohesion(5e4));
//! ```
#![warn(missing_docs)]
// `!(x > 0.0)` is how the parameter checks reject NaN along with the out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// ECS queries and system parameters are tuples of components by nature.
#![allow(clippy::type_complexity)]
// Index loops over the parallel arrays of the dense tables read better than zips of five.
#![allow(clippy::needless_range_loop)]

pub mod checkpoint;
pub mod cli;
pub mod components;
pub mod compression;
pub mod diagnostics;
pub mod engine;
pub mod experiment;
pub mod geometry;
pub mod laws;
pub mod measure;
pub mod params;
pub mod record;
pub mod run_lock;
pub mod sample;
pub mod schedule;
pub mod shear;
pub mod signals;
pub mod simulation;
pub mod spawn;
pub mod state;
pub mod study;
pub mod tables;

#[path = "../systems/mod.rs"]
pub mod systems;

/// Everything a user's experiment or system needs.
pub mod prelude {
    pub use crate::components::*;
    pub use crate::diagnostics::Diagnostics;
    pub use crate::engine::{ContactMut, Engine, PairHook, views::GrainMut};
    pub use crate::geometry::*;
    pub use crate::laws::*;
    pub use crate::params::*;
    pub use crate::schedule::*;
    pub use crate::simulation::{BuildError, Plugin, Simulation, SimulationBuilder, critical_time};
    pub use crate::spawn::GrainSpec;
    pub use crate::tables::*;
    /// The ECS crate, so a user's `#[derive(Resource)]` and `#[derive(Component)]` expand
    /// without a dependency of their own on `bevy_ecs`.
    pub use bevy_ecs;
    pub use bevy_ecs::prelude::*;
    pub use glam::DVec2;
    /// The traits of [`Engine::par_grains_mut`]'s parallel iterator.
    pub use rayon::iter::{IndexedParallelIterator, ParallelIterator};
}

/// The ECS crate polydem is built on (`bevy_ecs`), at the version polydem uses.
pub use bevy_ecs as ecs;
