//! # polydem
//!
//! Two-dimensional discrete-element simulation of convex polygonal grains on an ECS
//! (bevy_ecs), after Peña, García-Rojo & Herrmann, *Granular Matter* 9 (2007).
//!
//! * Grains, contacts and walls are entities ([`components`]).
//! * One run of the [`schedule::Step`] schedule is one time step; its systems sit in the
//!   set ladder of [`schedule`] (First, Predict, Boundary, Detection, Forces, Correct,
//!   Measure, Output, Last).
//! * The contact law is three small traits ([`laws`]); the paper's area law is the default.
//! * Units are SI throughout, two-dimensional: m, kg, s, N; density kg/m², stress N/m.
//!
//! ## Adding a system
//! ```no_run
//! use polydem::prelude::*;
//! fn my_law(mut contacts: Query<&mut ContactForce>) { /* … */ }
//! let mut b = SimulationBuilder::new(SimParams::default());
//! b.add_systems(my_law.in_set(ForceSystems::Modify));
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
    pub use crate::geometry::*;
    pub use crate::laws::*;
    pub use crate::params::*;
    pub use crate::schedule::*;
    pub use crate::simulation::{BuildError, Plugin, Simulation, SimulationBuilder, critical_time};
    pub use crate::spawn::GrainSpec;
    pub use crate::tables::*;
    pub use bevy_ecs::prelude::*;
    pub use glam::DVec2;
}
