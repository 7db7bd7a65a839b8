//! Motion: the integrators on the components, rigid walls (predict, force sums, stress
//! servo, equations of motion), the periodic wrap, the finite check and the clock.

use polydem::engine::gear;
use polydem::prelude::*;

type FreeGrain = (
    &'static mut Position,
    &'static mut Angle,
    &'static mut Velocity,
    &'static mut AngularVelocity,
    &'static mut GearHistory,
    &'static Force,
    &'static Torque,
    &'static Mass,
    &'static MomentOfInertia,
);

/// The predictor of `kind` on free grains.
pub fn predict_grains(kind: IntegratorKind) -> impl FnMut(Res<Clock>, Query<FreeGrain, Without<WallMember>>) {
    move |clock, mut grains| {
        let dt = clock.dt;
        for (mut x, mut th, mut v, mut w, mut h, f, t, m, i) in &mut grains {
            match kind {
                IntegratorKind::Gear => {
                    let mut r = [x.0, v.0 * dt, h.lin[0], h.lin[1], h.lin[2], h.lin[3]];
                    gear::predict(&mut r);
                    (x.0, v.0, h.lin) = (r[0], r[1] / dt, [r[2], r[3], r[4], r[5]]);
                    let mut q = [th.0, w.0 * dt, h.ang[0], h.ang[1], h.ang[2], h.ang[3]];
                    gear::predict(&mut q);
                    (th.0, w.0, h.ang) = (q[0], q[1] / dt, [q[2], q[3], q[4], q[5]]);
                }
                IntegratorKind::Verlet => {
                    v.0 += f.0 / m.0 * (0.5 * dt);
                    w.0 += t.0 / i.0 * (0.5 * dt);
                    x.0 += v.0 * dt;
                    th.0 += w.0 * dt;
                }
            }
        }
    }
}

/// The corrector of `kind` on free grains, with this step's force.
pub fn correct_grains(kind: IntegratorKind) -> impl FnMut(Res<Clock>, Query<FreeGrain, Without<WallMember>>) {
    move |clock, mut grains| {
        let dt = clock.dt;
        let half_dt2 = 0.5 * dt * dt;
        for (mut x, mut th, mut v, mut w, mut h, f, t, m, i) in &mut grains {
            match kind {
                IntegratorKind::Gear => {
                    let mut r = [x.0, v.0 * dt, h.lin[0], h.lin[1], h.lin[2], h.lin[3]];
                    let delta = f.0 / m.0 * half_dt2 - r[2];
                    gear::correct(&mut r, delta);
                    (x.0, v.0, h.lin) = (r[0], r[1] / dt, [r[2], r[3], r[4], r[5]]);
                    let mut q = [th.0, w.0 * dt, h.ang[0], h.ang[1], h.ang[2], h.ang[3]];
                    let delta = t.0 / i.0 * half_dt2 - q[2];
                    gear::correct(&mut q, delta);
                    (th.0, w.0, h.ang) = (q[0], q[1] / dt, [q[2], q[3], q[4], q[5]]);
                }
                IntegratorKind::Verlet => {
                    v.0 += f.0 / m.0 * (0.5 * dt);
                    w.0 += t.0 / i.0 * (0.5 * dt);
                }
            }
        }
    }
}

/// Walls and their members move by `v Δt`; members get the wall's velocity and ω = 0.
pub fn wall_predict(
    clock: Res<Clock>,
    mut walls: Query<&mut Wall>,
    mut members: Query<(&WallMember, &mut Position, &mut Velocity, &mut AngularVelocity)>,
) {
    for mut w in &mut walls {
        polydem::engine::advance_wall(&mut w, clock.dt);
    }
    for (m, mut x, mut v, mut om) in &mut members {
        if let Ok(w) = walls.get(m.0) {
            x.0 += w.velocity * clock.dt;
            v.0 = w.velocity;
            om.0 = 0.0;
        }
    }
}

/// Every grain's x into `[x_min, x_min + L)`, the wraps counted.
pub fn wrap_periodic(params: Res<SimParams>, mut grains: Query<(&mut Position, &mut ImageCount)>) {
    let Some(p) = params.periodic_x else { return };
    for (mut x, mut n) in &mut grains {
        let (w, k) = p.wrap(x.0.x);
        if k != 0 {
            x.0.x = w;
            n.0 += k;
        }
    }
}

/// The members' total force into [`Wall::force`].
pub fn sum_wall_forces(mut walls: Query<&mut Wall>, members: Query<(&WallMember, &Force)>) {
    for mut w in &mut walls {
        w.force = DVec2::ZERO;
    }
    for (m, f) in &members {
        if let Ok(mut w) = walls.get_mut(m.0) {
            w.force += f.0;
        }
    }
}

/// Servoed axes: applied force `σ L (1 − u/v_r)` along the inward normal.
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

/// Free wall axes: `v += (F + F_applied)/M Δt`.
pub fn wall_correct(clock: Res<Clock>, mut walls: Query<&mut Wall>) {
    for mut w in &mut walls {
        let (f, mass) = (w.force, w.mass);
        if let AxisControl::Force(applied) = w.x {
            w.velocity.x += (f.x + applied) / mass * clock.dt;
        }
        if let AxisControl::Force(applied) = w.y {
            w.velocity.y += (f.y + applied) / mass * clock.dt;
        }
    }
}

/// Count grains whose state is no longer finite.
pub fn check_finite(
    clock: Res<Clock>,
    mut diag: ResMut<Diagnostics>,
    grains: Query<(&Position, &Velocity, &Angle, &AngularVelocity)>,
) {
    let bad = grains
        .iter()
        .filter(|(x, v, a, w)| !(x.0.is_finite() && v.0.is_finite() && a.0.is_finite() && w.0.is_finite()))
        .count();
    if bad > 0 {
        diag.non_finite_grains += bad as u64;
        diag.note_step(clock.step);
    }
}

/// `step += 1; time += Δt`.
pub fn advance_clock(mut clock: ResMut<Clock>) {
    clock.step += 1;
    clock.time += clock.dt;
}
