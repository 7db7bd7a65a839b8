//! The contact law per contact entity: relative velocity at the contact point, the
//! normal, tangential and damping parts from [`ContactLaw`], the force into
//! [`ContactForce`].
//!
//! Relative velocity of `j` with respect to `i` at the contact point `c`:
//! `v_c = (v_j + ω_j × l_j) − (v_i + ω_i × l_i)`, `l = c − centroid` (the paper's eq. 3
//! with the opposite overall sign, since the stored force acts on `j`).
//! `v_n = v_c·n̂` (positive when separating), `v_t = v_c·t̂`.
//!
//! The normal force is `k_n δ − m_eff ν_n v_n`, not clipped at zero: the viscous part may
//! pull at the end of a collision, which is what the analytic restitution coefficient of
//! the damped linear oscillator assumes (tested).

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::prelude::*;

#[inline]
fn point_velocity(v: DVec2, w: f64, l: DVec2) -> DVec2 {
    v + w * l.perp()
}

/// The material of the contact between slots `i` and `j`.
#[inline]
pub fn pair_material(materials: &Materials, t: &GrainTable, i: usize, j: usize) -> Material {
    let (a, b) = (t.material[i], t.material[j]);
    if a == b { materials.get(a) } else { Material::combine(&materials.get(a), &materials.get(b)) }
}

/// Normal and tangential relative velocity (m/s) at the contact point, and the effective
/// mass (kg), of the contact `p` with geometry `g` (see the module documentation).
#[inline]
pub fn contact_kinematics(t: &GrainTable, p: &ContactPair, g: &ContactGeometry) -> (f64, f64, f64) {
    let (i, j) = (p.slot_i as usize, p.slot_j as usize);
    let xi_pos = t.position[i];
    let xj_pos = t.position[j] + p.shift;
    let vi = point_velocity(t.velocity[i], t.angular_velocity[i], g.point - xi_pos);
    let vj = point_velocity(t.velocity[j], t.angular_velocity[j], g.point - xj_pos);
    let vc = vj - vi;
    let n = g.normal;
    let tan = DVec2::new(n.y, -n.x);
    let m_eff = 1.0 / (1.0 / t.mass[i] + 1.0 / t.mass[j]);
    (vc.dot(n), vc.dot(tan), m_eff)
}

/// Evaluate the contact law for every contact.
pub fn contact_forces(
    clock: Res<Clock>,
    table: Res<GrainTable>,
    materials: Res<Materials>,
    law: Res<ContactLaw>,
    mut contacts: Query<(&ContactPair, &ContactGeometry, &mut TangentialSpring, &mut ContactForce)>,
) {
    let t = &*table;
    let dt = clock.dt;
    for (p, g, mut xi, mut out) in &mut contacts {
        let (vn, vt, m_eff) = contact_kinematics(t, p, g);
        let (n, tan) = (g.normal, DVec2::new(g.normal.y, -g.normal.x));
        let m = pair_material(&materials, t, p.slot_i as usize, p.slot_j as usize);
        let fn_el = law.normal.normal_force(g, &m);
        let (dn, dtan) = law.damping.damping_force(vn, vt, m_eff, &m);
        let (tangential, sliding) = law.tangential.tangential_force(&mut xi.0, vt, dt, fn_el, dtan, &m);
        let normal = fn_el + dn;
        *out = ContactForce { normal, tangential, vector: normal * n + tangential * tan, sliding };
    }
}
