//! Gear predictor–corrector of 5th order (six values r₀…r₅, `r_k = Δt^k/k! d^k r/dt^k`)
//! for second-order equations, with the classic corrector coefficients
//! (3/16, 251/360, 1, 11/18, 1/6, 1/60) (Gear 1971; Allen & Tildesley, table E.2).
//! The velocity is stored unscaled; r₂…r₅ are kept scaled
//! ([`GearHistory`](crate::components::GearHistory)).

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
