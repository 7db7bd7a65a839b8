//! Gear predictor–corrector of 5th order (six values r₀…r₅, `r_k = Δt^k/k! d^k r/dt^k`)
//! for second-order equations, with the classic corrector coefficients
//! (3/16, 251/360, 1, 11/18, 1/6, 1/60) (Gear 1971; Allen & Tildesley, table E.2).
//! The velocity is stored unscaled in [`Velocity`]; r₂…r₅ live in [`GearHistory`].

use crate::prelude::*;
use bevy_ecs::prelude::*;
use std::ops::{Add, Mul};

/// Corrector coefficients for a second-order equation, six values.
pub const GEAR_CORRECTOR: [f64; 6] = [3.0 / 16.0, 251.0 / 360.0, 1.0, 11.0 / 18.0, 1.0 / 6.0, 1.0 / 60.0];

/// Taylor predictor on six scaled values (Pascal's triangle).
#[inline]
pub fn predict<T: Copy + Add<Output = T> + Mul<f64, Output = T>>(r: &mut [T; 6]) {
    r[0] = r[0] + r[1] + r[2] + r[3] + r[4] + r[5];
    r[1] = r[1] + r[2] * 2.0 + r[3] * 3.0 + r[4] * 4.0 + r[5] * 5.0;
    r[2] = r[2] + r[3] * 3.0 + r[4] * 6.0 + r[5] * 10.0;
    r[3] = r[3] + r[4] * 4.0 + r[5] * 10.0;
    r[4] = r[4] + r[5] * 5.0;
}

/// Corrector: `Δ = a Δt²/2 − r₂ᵖ`, `r_k += c_k Δ`.
#[inline]
pub fn correct<T: Copy + Add<Output = T> + Mul<f64, Output = T>>(r: &mut [T; 6], delta: T) {
    for (rk, c) in r.iter_mut().zip(GEAR_CORRECTOR) {
        *rk = *rk + delta * c;
    }
}

/// Free grains: predict positions, velocities and higher derivatives.
pub fn gear_predict(
    clock: Res<Clock>,
    mut grains: Query<
        (&mut Position, &mut Angle, &mut Velocity, &mut AngularVelocity, &mut GearHistory),
        Without<WallMember>,
    >,
) {
    let dt = clock.dt;
    for (mut x, mut th, mut v, mut w, mut h) in &mut grains {
        let mut r = [x.0, v.0 * dt, h.lin[0], h.lin[1], h.lin[2], h.lin[3]];
        predict(&mut r);
        x.0 = r[0];
        v.0 = r[1] / dt;
        h.lin = [r[2], r[3], r[4], r[5]];
        let mut q = [th.0, w.0 * dt, h.ang[0], h.ang[1], h.ang[2], h.ang[3]];
        predict(&mut q);
        th.0 = q[0];
        w.0 = q[1] / dt;
        h.ang = [q[2], q[3], q[4], q[5]];
    }
}

/// Free grains: correct with the accelerations from this step's forces.
pub fn gear_correct(
    clock: Res<Clock>,
    mut grains: Query<
        (
            &mut Position,
            &mut Angle,
            &mut Velocity,
            &mut AngularVelocity,
            &mut GearHistory,
            &Force,
            &Torque,
            &Mass,
            &MomentOfInertia,
        ),
        Without<WallMember>,
    >,
) {
    let dt = clock.dt;
    let half_dt2 = 0.5 * dt * dt;
    for (mut x, mut th, mut v, mut w, mut h, f, t, m, i) in &mut grains {
        let mut r = [x.0, v.0 * dt, h.lin[0], h.lin[1], h.lin[2], h.lin[3]];
        let delta = f.0 / m.0 * half_dt2 - r[2];
        correct(&mut r, delta);
        x.0 = r[0];
        v.0 = r[1] / dt;
        h.lin = [r[2], r[3], r[4], r[5]];
        let mut q = [th.0, w.0 * dt, h.ang[0], h.ang[1], h.ang[2], h.ang[3]];
        let delta = t.0 / i.0 * half_dt2 - q[2];
        correct(&mut q, delta);
        th.0 = q[0];
        w.0 = q[1] / dt;
        h.ang = [q[2], q[3], q[4], q[5]];
    }
}
