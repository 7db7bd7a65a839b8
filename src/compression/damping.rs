//! The compression's wall servo and damping: four walls of a [`WallBox`](crate::experiment::WallBox),
//! each a stress servo ([`StressServo`](crate::components::StressServo)) at the target pressure, with the inward speed of
//! the servo's damping term chosen box-wide, and the affine damping of the grains.
//!
//! **Load.** The engine's stress servo (its servo stage) sets each wall's
//! applied force, along its inward normal, to
//!
//! ```text
//! F_k = p · L_k · (1 − u / v_w)
//! ```
//!
//! with `p` the target pressure (N/m), `L_k` the current length of the side the wall
//! pushes (the distance between the inner faces of the two walls across it, m), `v_w` the
//! wall speed (m/s) and `u` an inward speed (m/s) chosen by [`WallDamping`] and written into
//! each servo's `reference_speed` by [`box_servo_speeds`]:
//!
//! * [`WallDamping::PerWall`]: `u = u_k · v_w / v_k`, `u_k` the wall's own inward
//!   velocity and `v_k = v_w · E_k / max(W, H)` with `E_k` the box extent the wall closes
//!   (the width for the side walls, the height for the ends). A wall that touches nothing
//!   approaches at the terminal speed `v_k ≤ v_w`, which caps its impact on the loose
//!   grains; both pairs close at the same strain rate, so a homogeneous loose sample is
//!   reached by all four walls at once (with equal speeds the ends of a 50 × 30 box jam
//!   first and the side walls then drive a long pure-shear flow). A wall at rest feels
//!   exactly `p L_k`. Used while the walls approach. In an affine approach
//!   ([`CompressionServo::strain_rate`] `ε̇` > 0) the terminal speed is `ε̇ E_k / 2`
//!   instead, where that is larger: the box closes at the strain rate `ε̇`.
//! * [`WallDamping::Volumetric`]: `u = ū ± t`, with `ū = Σ u_k L_k / Σ L_k`
//!   `= −(dV/dt) / Σ L_k` the mean inward speed of the box's area change, and `t = (u_left − u_right)/2`
//!   (`(u_bottom − u_top)/2` for the ends), + for left/bottom and − for right/top, the
//!   box's translation. It damps compaction and translation but not the pure-shear mode
//!   (side walls in, ends out): under `PerWall` that mode has
//!   `P_sides = p (1 − u/v_w)` and `P_ends = p (1 + u/v_w)`, a deviator that kept a
//!   frictionless packing of 1500 grains, whose yield deviator is small, flowing for good
//!   (1e5 steps at `P_sides ≈ 0.8 p`). Without translation damping the whole box drifted
//!   at 0.1–0.2 m/s. Used while the jammed packing settles.
//!
//! Either way the damping term is a viscous wall damping (coefficient `p L_k / v_w`,
//! N·s/m) that makes the wall a pressure servo (overdamped wall–packing mode) instead of
//! a mass on a spring ringing against the packing; it vanishes at rest.
//!
//! **Affine damping.** [`affine_damping`] (in `ForceSystems::Body`, after the contact sums
//! and the built-in body forces) adds `−m ν (v − v_aff(x))` and `−I ν ω` to every free grain, with
//! `v_aff` the homogeneous deformation of the box implied by the walls' velocities
//! (`v_aff,x = ū_x + ε̇_x (x − x̄)`, `ε̇_x = (u_right − u_left)/width`, same in y). It
//! damps the grains' motion relative to the box's deformation without dragging the
//! homogeneous compaction itself, and vanishes when the grains and the walls are at rest.
//! Its rate lives in [`AffineDamping`] (0 = off). Both systems work on the engine's views
//! of the step ([`crate::engine::views`]).
//!
//! **Pressure readout.** [`BoxWalls::state`] gives the inner faces and each wall's pressure
//! `P = −F_contacts · n_in / L` from [`Wall::force`](crate::components::Wall::force) (the contact forces only: the applied
//! force and the damping are not in it).

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::engine::Engine;
use crate::experiment::wall_box::{BoxWalls, INWARD, side_lengths};

/// The speed in the wall damping term (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum WallDamping {
    /// Each wall's own inward velocity.
    #[default]
    PerWall,
    /// The mean inward speed of the box's area change, common to all walls.
    Volumetric,
}

/// The compression's damping of its wall servos (a resource).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct CompressionServo {
    /// Terminal wall speed `v_w`, m/s.
    pub wall_speed: f64,
    /// Which inward speed the wall damping uses.
    pub damping: WallDamping,
    /// Strain rate `ε̇` of an affine approach, s⁻¹ (0 = none): under `PerWall` each wall's
    /// terminal speed is then `ε̇ E_k / 2` when that exceeds `v_w E_k / max E`.
    pub strain_rate: f64,
}

/// Rate `ν` of [`affine_damping`], s⁻¹ (0 = off).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct AffineDamping(pub f64);

/// Damp every free grain's velocity relative to the box's homogeneous deformation (see
/// the module documentation).
pub fn affine_damping(rate: Res<AffineDamping>, walls: Res<BoxWalls>, mut engine: ResMut<Engine>) {
    let nu = rate.0;
    if nu == 0.0 {
        return;
    }
    let f = walls.faces_with(|e| engine.position_of(e).unwrap_or(DVec2::ZERO));
    let ids = walls.walls();
    let u = |k: usize| engine.wall(ids[k]).map_or(DVec2::ZERO, |w| w.velocity);
    let centre = DVec2::new(0.5 * (f[0] + f[1]), 0.5 * (f[2] + f[3]));
    let mean = DVec2::new(0.5 * (u(0).x + u(1).x), 0.5 * (u(2).y + u(3).y));
    let rate_xy = DVec2::new((u(1).x - u(0).x) / (f[1] - f[0]), (u(3).y - u(2).y) / (f[3] - f[2]));
    for mut g in engine.grains_mut().filter(|g| g.is_free()) {
        let v_aff = mean + rate_xy * (g.position() - centre);
        let (force, torque) = (-g.mass() * nu * (g.velocity() - v_aff), -g.inertia() * nu * g.angular_velocity());
        g.add_force(force);
        g.add_torque(torque);
    }
}

/// Write each box wall's damping speed `u` ([`WallDamping`]) into its servo's
/// `reference_speed`; runs in `ForceSystems::Control`, before the servos.
pub fn box_servo_speeds(walls: Res<BoxWalls>, servo: Res<CompressionServo>, mut engine: ResMut<Engine>) {
    let faces = walls.faces_with(|e| engine.position_of(e).unwrap_or(DVec2::ZERO));
    let len = side_lengths(&faces);
    let ids = walls.walls();
    let inward = |k: usize| engine.wall(ids[k]).map_or(0.0, |w| w.velocity.dot(INWARD[k]));
    let speeds = [inward(0), inward(1), inward(2), inward(3)];
    let mean = (0..4).map(|k| speeds[k] * len[k]).sum::<f64>() / len.iter().sum::<f64>();
    // Extent each wall closes, and the largest (PerWall: v_k = v_w E_k / max E).
    let extent_k = [len[2], len[2], len[0], len[0]];
    let extent = len[0].max(len[2]);
    // Half the difference of a pair's inward speeds: the box's translation (x, then y).
    let shift = [0.5 * (speeds[0] - speeds[1]), 0.5 * (speeds[2] - speeds[3])];
    for k in 0..4 {
        let affine = 0.5 * servo.strain_rate * extent_k[k];
        let u = match servo.damping {
            WallDamping::PerWall if affine * extent > servo.wall_speed * extent_k[k] => {
                speeds[k] * servo.wall_speed / affine
            }
            WallDamping::PerWall => speeds[k] * extent.max(f64::MIN_POSITIVE) / extent_k[k],
            WallDamping::Volumetric => mean + if k % 2 == 0 { shift[k / 2] } else { -shift[k / 2] },
        };
        if let Some(s) = engine.servo_mut(ids[k]) {
            s.reference_speed = Some(u);
        }
    }
}
