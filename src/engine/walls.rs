//! The engine's rigid walls: member grains translate with their wall and never rotate.
//!
//! A wall integrates its own motion with semi-implicit Euler: in the predictor prescribed
//! axes take their velocity and the wall and its members are displaced by `v Δt`; after the
//! forces, the wall's force is the sum of its members' forces (in id order) and, in the
//! corrector, its free axes get `v += (F_members + F_applied)/M · Δt`. A wall axis under a
//! [`StressServo`] is a free axis whose applied force [`apply_servos`] sets every step.

use bevy_ecs::prelude::*;
use glam::DVec2;

use super::bodies::Body;
use crate::components::{AxisControl, StressServo, Wall};

/// A rigid wall as the engine integrates it (the [`Wall`] component's state, and its servo).
#[derive(Clone, Debug)]
pub struct WallState {
    /// The wall entity.
    pub entity: Entity,
    /// Its component (control, mass, velocity, displacement, force).
    pub wall: Wall,
    /// Its stress servo, if it has one.
    pub servo: Option<StressServo>,
    /// Slots of the servo's span members (valid with `servo`).
    pub(crate) span: [u32; 2],
    /// Slots of its member grains, in id order.
    pub members: Vec<u32>,
}

/// A wall's predictor: prescribed axes take their velocity, the wall is displaced by `v Δt`.
#[inline]
pub fn advance_wall(w: &mut Wall, dt: f64) {
    if let AxisControl::Velocity(v) = w.x {
        w.velocity.x = v;
    }
    if let AxisControl::Velocity(v) = w.y {
        w.velocity.y = v;
    }
    let d = w.velocity * dt;
    w.displacement += d;
}

/// A wall member follows its wall: `x += v Δt`, `v = v_wall`, `ω = 0`.
#[inline]
pub fn member_predict(b: &mut Body, wall: &Wall, dt: f64) {
    b.x += wall.velocity * dt;
    b.v = wall.velocity;
    b.w = 0.0;
}

/// Every wall's force: the sum of its members' forces, members in id order.
pub fn sum_forces(walls: &mut [WallState], bodies: &[Body]) {
    for w in walls.iter_mut() {
        let mut f = DVec2::ZERO;
        for &m in &w.members {
            f += bodies[m as usize].force;
        }
        w.wall.force = f;
    }
}

/// The applied force of every servoed wall axis, `σ L (1 − u/v_r)` along its inward normal
/// ([`StressServo`]), from the span members' predicted positions.
pub fn apply_servos(walls: &mut [WallState], bodies: &[Body]) {
    for w in walls.iter_mut() {
        let Some(servo) = w.servo else { continue };
        let length = servo.length(bodies[w.span[0] as usize].x, bodies[w.span[1] as usize].x);
        let u = servo.reference_speed.unwrap_or_else(|| w.wall.velocity.dot(servo.inward));
        let f = servo.inward * (servo.sigma * length * (1.0 - u / servo.relax_speed));
        if servo.axis() == 0 {
            w.wall.x = AxisControl::Force(f.x);
        } else {
            w.wall.y = AxisControl::Force(f.y);
        }
    }
}

/// The walls' equations of motion on free axes: `v += (F + F_applied)/M Δt`.
pub fn correct(walls: &mut [WallState], dt: f64) {
    for w in walls.iter_mut() {
        let wall = &mut w.wall;
        let f = wall.force;
        if let AxisControl::Force(applied) = wall.x {
            wall.velocity.x += (f.x + applied) / wall.mass * dt;
        }
        if let AxisControl::Force(applied) = wall.y {
            wall.velocity.y += (f.y + applied) / wall.mass * dt;
        }
    }
}
