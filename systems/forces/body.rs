//! Body forces on free grains: gravity `m g` and background damping `−m ν_b v`, `−I ν_b ω`
//! (one rate ν_b, s⁻¹, for force and torque).
//! Wall members get none: a wall's external load is its applied force.

use bevy_ecs::prelude::*;

use crate::prelude::*;

/// Add gravity and background damping.
pub fn body_forces(
    params: Res<SimParams>,
    mut grains: Query<
        (&mut Force, &mut Torque, &Velocity, &AngularVelocity, &Mass, &MomentOfInertia),
        Without<WallMember>,
    >,
) {
    let g = params.gravity;
    let nb = params.background_damping;
    if g == glam::DVec2::ZERO && nb == 0.0 {
        return;
    }
    for (mut f, mut t, v, w, m, i) in &mut grains {
        f.0 += m.0 * (g - nb * v.0);
        t.0 -= i.0 * nb * w.0;
    }
}
