//! What a user's per-step system sees of the engine: the grains and walls of this step, read
//! and changed through views ([`GrainMut`], [`Engine::wall_mut`]) while the layout stays the
//! engine's own.
//!
//! A system in `ForceSystems::Body` adds body forces with [`GrainMut::add_force`]; one in
//! `ForceSystems::Control` sets wall controls and servo targets. Positions and velocities are
//! this step's predicted ones (what the contact forces were computed from); forces are this
//! step's so far.

use bevy_ecs::prelude::*;
use glam::DVec2;
use rayon::prelude::*;

use super::Engine;
use super::bodies::{Body, FREE};
use crate::components::{StressServo, Wall};

/// One grain of this step, changeable.
#[derive(Debug)]
pub struct GrainMut<'a> {
    body: &'a mut Body,
    id: u32,
    entity: Entity,
}

impl GrainMut<'_> {
    /// Particle id.
    pub fn id(&self) -> u32 {
        self.id
    }
    /// The grain's entity.
    pub fn entity(&self) -> Entity {
        self.entity
    }
    /// Whether the grain is free (not a wall member).
    pub fn is_free(&self) -> bool {
        self.body.wall == FREE
    }
    /// Centroid (wrapped into a periodic cell), m.
    pub fn position(&self) -> DVec2 {
        self.body.x
    }
    /// Angle, rad.
    pub fn angle(&self) -> f64 {
        self.body.angle
    }
    /// Velocity, m/s.
    pub fn velocity(&self) -> DVec2 {
        self.body.v
    }
    /// Angular velocity, rad/s.
    pub fn angular_velocity(&self) -> f64 {
        self.body.w
    }
    /// Mass, kg.
    pub fn mass(&self) -> f64 {
        self.body.mass
    }
    /// Moment of inertia about the centroid, kg·m².
    pub fn inertia(&self) -> f64 {
        self.body.inertia
    }
    /// Total force so far this step, N.
    pub fn force(&self) -> DVec2 {
        self.body.force
    }
    /// Total torque so far this step, N·m.
    pub fn torque(&self) -> f64 {
        self.body.torque
    }
    /// Add a force at the centroid, N.
    pub fn add_force(&mut self, f: DVec2) {
        self.body.force += f;
    }
    /// Add a torque, N·m.
    pub fn add_torque(&mut self, t: f64) {
        self.body.torque += t;
    }
}

impl Engine {
    /// Every grain of this step, in slot order.
    pub fn grains_mut(&mut self) -> impl Iterator<Item = GrainMut<'_>> {
        self.bodies.iter_mut().zip(&self.ids).zip(&self.entities).map(|((body, id), entity)| GrainMut {
            body,
            id: *id,
            entity: *entity,
        })
    }

    /// Every grain of this step, as a parallel iterator on the simulation's threads (each
    /// grain's own writes, so the result does not depend on the thread count): for a body
    /// force over many grains, which [`Self::grains_mut`] would run on one thread.
    pub fn par_grains_mut(&mut self) -> impl IndexedParallelIterator<Item = GrainMut<'_>> {
        self.bodies
            .par_iter_mut()
            .zip(self.ids.par_iter())
            .zip(self.entities.par_iter())
            .with_min_len(super::GRAIN_CHUNK)
            .map(|((body, id), entity)| GrainMut { body, id: *id, entity: *entity })
    }

    /// Number of grains (wall members included).
    pub fn grain_count(&self) -> usize {
        self.bodies.len()
    }

    /// This step's centroid of the grain `e`, m (`None`: not a grain of the simulation).
    pub fn position_of(&self, e: Entity) -> Option<DVec2> {
        self.slot_of.get(&e).map(|&k| self.bodies[k as usize].x)
    }

    /// The wall `e` of this step.
    pub fn wall(&self, e: Entity) -> Option<&Wall> {
        self.walls.iter().find(|w| w.entity == e).map(|w| &w.wall)
    }

    /// The wall `e` of this step, changeable (its controls and velocity).
    pub fn wall_mut(&mut self, e: Entity) -> Option<&mut Wall> {
        self.walls.iter_mut().find(|w| w.entity == e).map(|w| &mut w.wall)
    }

    /// The stress servo of wall `e`, changeable (its target and reference speed).
    pub fn servo_mut(&mut self, e: Entity) -> Option<&mut StressServo> {
        self.walls.iter_mut().find(|w| w.entity == e).and_then(|w| w.servo.as_mut())
    }

    /// The walls' power on the grains, `−Σ_walls F_w · v_w`, W/m (`F_w` the grains' force on
    /// the wall's members this step).
    pub fn wall_power(&self) -> f64 {
        self.walls.iter().map(|w| -w.wall.force.dot(w.wall.velocity)).sum()
    }
}
