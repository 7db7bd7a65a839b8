//! The engine's grains: dense per-slot state (slot order = the grain query's order, as in
//! [`GrainTable`](crate::tables::GrainTable)) and the integrators on it.
//!
//! The state kept here
//! is exactly the components' (velocities unscaled, Gear terms r₂…r₅ scaled): pulling it from
//! the components and pushing it back changes no bit, so where the engine synchronises
//! cannot change a result.

use glam::DVec2;

use super::gear;
use crate::params::IntegratorKind;

/// No wall: the grain is free.
pub const FREE: u32 = u32::MAX;

/// One grain's dynamic state and constants.
#[derive(Clone, Copy, Debug, Default)]
pub struct Body {
    /// Centroid, wrapped into the periodic cell, m.
    pub x: DVec2,
    /// Angle, rad.
    pub angle: f64,
    /// Velocity, m/s.
    pub v: DVec2,
    /// Angular velocity, rad/s.
    pub w: f64,
    /// Gear terms r₂…r₅ of the position, m.
    pub lin: [DVec2; 4],
    /// Gear terms r₂…r₅ of the angle, rad.
    pub ang: [f64; 4],
    /// Periodic images crossed.
    pub image: i32,
    /// Total force of the last completed step, N.
    pub force: DVec2,
    /// Total torque of the last completed step, N·m.
    pub torque: f64,
    /// Sum of the contact forces only, N ([`ForceAccumulator`](crate::tables::ForceAccumulator)).
    pub contact_force: DVec2,
    /// Sum of the contact torques only, N·m.
    pub contact_torque: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Moment of inertia, kg·m².
    pub inertia: f64,
    /// Bounding radius about the centroid, m.
    pub radius: f64,
    /// Area, m².
    pub area: f64,
    /// Index of the grain's wall in the engine's walls (`Walls`), or [`FREE`].
    pub wall: u32,
    /// Material index.
    pub material: u16,
}

/// Gear predictor ([`gear::predict`]) on a grain.
#[inline]
pub fn gear_predict(b: &mut Body, dt: f64) {
    let mut r = [b.x, b.v * dt, b.lin[0], b.lin[1], b.lin[2], b.lin[3]];
    gear::predict(&mut r);
    b.x = r[0];
    b.v = r[1] / dt;
    b.lin = [r[2], r[3], r[4], r[5]];
    let mut q = [b.angle, b.w * dt, b.ang[0], b.ang[1], b.ang[2], b.ang[3]];
    gear::predict(&mut q);
    b.angle = q[0];
    b.w = q[1] / dt;
    b.ang = [q[2], q[3], q[4], q[5]];
}

/// Gear corrector with this step's force and torque.
#[inline]
pub fn gear_correct(b: &mut Body, dt: f64) {
    let half_dt2 = 0.5 * dt * dt;
    let mut r = [b.x, b.v * dt, b.lin[0], b.lin[1], b.lin[2], b.lin[3]];
    let delta = b.force / b.mass * half_dt2 - r[2];
    gear::correct(&mut r, delta);
    b.x = r[0];
    b.v = r[1] / dt;
    b.lin = [r[2], r[3], r[4], r[5]];
    let mut q = [b.angle, b.w * dt, b.ang[0], b.ang[1], b.ang[2], b.ang[3]];
    let delta = b.torque / b.inertia * half_dt2 - q[2];
    gear::correct(&mut q, delta);
    b.angle = q[0];
    b.w = q[1] / dt;
    b.ang = [q[2], q[3], q[4], q[5]];
}

/// Velocity-Verlet first half-kick and drift with the previous step's force.
#[inline]
pub fn verlet_predict(b: &mut Body, dt: f64) {
    b.v += b.force / b.mass * (0.5 * dt);
    b.w += b.torque / b.inertia * (0.5 * dt);
    b.x += b.v * dt;
    b.angle += b.w * dt;
}

/// Velocity-Verlet second half-kick with this step's force.
#[inline]
pub fn verlet_correct(b: &mut Body, dt: f64) {
    b.v += b.force / b.mass * (0.5 * dt);
    b.w += b.torque / b.inertia * (0.5 * dt);
}

/// Predict a free grain with the chosen integrator.
#[inline]
pub fn predict_free(b: &mut Body, kind: IntegratorKind, dt: f64) {
    match kind {
        IntegratorKind::Gear => gear_predict(b, dt),
        IntegratorKind::Verlet => verlet_predict(b, dt),
    }
}

/// Correct a free grain with the chosen integrator.
#[inline]
pub fn correct_free(b: &mut Body, kind: IntegratorKind, dt: f64) {
    match kind {
        IntegratorKind::Gear => gear_correct(b, dt),
        IntegratorKind::Verlet => verlet_correct(b, dt),
    }
}
