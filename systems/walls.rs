//! Rigid walls: member grains translate with their wall and never rotate.
//!
//! A wall integrates its own motion with semi-implicit Euler: in the corrector its free
//! axes get `v += (F_members + F_applied)/M · Δt`; in the next predictor the wall and its
//! members are displaced by `v Δt`. Prescribed axes keep their velocity. A wall axis under
//! a [`StressServo`] is a free axis whose applied force [`stress_servo`] sets every step.

use bevy_ecs::prelude::*;

use crate::prelude::*;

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

/// Move walls and their members by `v Δt`; members get the wall's velocity and ω = 0.
pub fn wall_predict(
    clock: Res<Clock>,
    mut walls: Query<&mut Wall>,
    mut members: Query<(&WallMember, &mut Position, &mut Velocity, &mut AngularVelocity)>,
) {
    let dt = clock.dt;
    for mut w in &mut walls {
        advance_wall(&mut w, dt);
    }
    for (m, mut x, mut v, mut om) in &mut members {
        if let Ok(w) = walls.get(m.0) {
            x.0 += w.velocity * dt;
            v.0 = w.velocity;
            om.0 = 0.0;
        }
    }
}

/// Sum the total force on each wall's members into [`Wall::force`].
pub fn sum_wall_forces(mut walls: Query<&mut Wall>, members: Query<(&WallMember, &Force)>) {
    for mut w in &mut walls {
        w.force = glam::DVec2::ZERO;
    }
    for (m, f) in &members {
        if let Ok(mut w) = walls.get_mut(m.0) {
            w.force += f.0;
        }
    }
}

/// Free axes: `v += (F + F_applied)/M Δt`.
pub fn wall_correct(clock: Res<Clock>, mut walls: Query<&mut Wall>) {
    let dt = clock.dt;
    for mut w in &mut walls {
        let (fx, fy) = (w.force.x, w.force.y);
        let mass = w.mass;
        if let AxisControl::Force(applied) = w.x {
            w.velocity.x += (fx + applied) / mass * dt;
        }
        if let AxisControl::Force(applied) = w.y {
            w.velocity.y += (fy + applied) / mass * dt;
        }
    }
}

/// Set the applied force of every servoed wall axis to `σ L (1 − u/v_r)` along its inward
/// normal ([`StressServo`]); runs in `ForceSystems::Post`, after the wall forces are summed.
pub fn stress_servo(mut walls: Query<(&mut Wall, &StressServo)>, members: Query<&Position, With<WallMember>>) {
    for (mut wall, servo) in &mut walls {
        let pos = |e: Entity| members.get(e).map_or(DVec2::ZERO, |p| p.0);
        let length = servo.length(pos(servo.span[0]), pos(servo.span[1]));
        let u = servo.reference_speed.unwrap_or_else(|| wall.velocity.dot(servo.inward));
        let f = servo.inward * (servo.sigma * length * (1.0 - u / servo.relax_speed));
        if servo.axis() == 0 {
            wall.x = AxisControl::Force(f.x);
        } else {
            wall.y = AxisControl::Force(f.y);
        }
    }
}
