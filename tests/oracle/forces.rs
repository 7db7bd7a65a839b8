//! Forces: reset, body forces (gravity, background damping), the contact law and the hooks
//! per contact entity, the sum onto the grains (in query order, on one thread).
#![allow(clippy::type_complexity)]

use super::detect::NarrowResults;
use super::{OracleHooks, OracleLaw};
use polydem::prelude::*;

/// `F = 0, T = 0` for every grain; the accumulator sized to the grain table.
pub fn reset_forces(
    table: Res<GrainTable>,
    mut acc: ResMut<ForceAccumulator>,
    mut grains: Query<(&mut Force, &mut Torque)>,
) {
    for (mut f, mut t) in &mut grains {
        f.0 = DVec2::ZERO;
        t.0 = 0.0;
    }
    acc.force.clear();
    acc.force.resize(table.len(), DVec2::ZERO);
    acc.torque.clear();
    acc.torque.resize(table.len(), 0.0);
}

/// Gravity `m g` and background damping `−m ν_b v`, `−I ν_b ω` on free grains.
pub fn body_forces(
    params: Res<SimParams>,
    mut grains: Query<
        (&mut Force, &mut Torque, &Velocity, &AngularVelocity, &Mass, &MomentOfInertia),
        Without<WallMember>,
    >,
) {
    let (g, nb) = (params.gravity, params.background_damping);
    for (mut f, mut t, v, w, m, i) in &mut grains {
        f.0 += m.0 * (g - nb * v.0);
        t.0 -= i.0 * nb * w.0;
    }
}

/// Relative velocity of `j` with respect to `i` at the contact point (normal, tangential)
/// and the effective mass, from the table.
pub fn kinematics(t: &GrainTable, p: &ContactPair, g: &ContactGeometry) -> (f64, f64, f64) {
    let (i, j) = (p.slot_i as usize, p.slot_j as usize);
    let at = |k: usize, centre: DVec2| t.velocity[k] + t.angular_velocity[k] * (g.point - centre).perp();
    let vc = at(j, t.position[j] + p.shift) - at(i, t.position[i]);
    let tan = DVec2::new(g.normal.y, -g.normal.x);
    (vc.dot(g.normal), vc.dot(tan), 1.0 / (1.0 / t.mass[i] + 1.0 / t.mass[j]))
}

/// The law, then the hooks, for every contact.
pub fn contact_forces(
    clock: Res<Clock>,
    table: Res<GrainTable>,
    materials: Res<Materials>,
    law: Res<OracleLaw>,
    hooks: Res<OracleHooks>,
    _narrow: Res<NarrowResults>,
    mut contacts: Query<(&ContactPair, &ContactGeometry, &mut TangentialSpring, &mut ContactForce)>,
) {
    let t = &*table;
    for (p, g, mut xi, mut out) in &mut contacts {
        let (v_n, v_t, m_eff) = kinematics(t, p, g);
        let m = materials.pair(t.material[p.slot_i as usize], t.material[p.slot_j as usize]);
        let k = Kinematics { geometry: g, v_n, v_t, m_eff, dt: clock.dt };
        let f = (law.0)(&k, &mut xi.0, &m);
        let mut c = ContactMut {
            normal: f.normal,
            tangential: f.tangential,
            sliding: f.sliding,
            id_i: p.id_i,
            id_j: p.id_j,
            geometry: g,
            material: &m,
        };
        for h in &hooks.0 {
            h.modify(&mut c, &k);
        }
        *out = ContactForce { normal: c.normal, tangential: c.tangential, vector: DVec2::ZERO, sliding: f.sliding };
    }
}

/// `+F` on `j`, `−F` on `i` at the overlap centroid, `F = f_n n̂ + f_t t̂`.
pub fn accumulate(
    table: Res<GrainTable>,
    mut acc: ResMut<ForceAccumulator>,
    mut contacts: Query<(&ContactPair, &ContactGeometry, &mut ContactForce)>,
    mut grains: Query<(&mut Force, &mut Torque)>,
) {
    let t = &*table;
    let mut add = |k: usize, f: DVec2, point: DVec2, centre: DVec2| {
        acc.force[k] += f;
        let l = point - centre;
        acc.torque[k] += l.x * f.y - l.y * f.x;
    };
    for (p, g, mut f) in &mut contacts {
        let n = g.normal;
        f.vector = f.normal * n + f.tangential * DVec2::new(n.y, -n.x);
        let (i, j) = (p.slot_i as usize, p.slot_j as usize);
        add(j, f.vector, g.point, t.position[j] + p.shift);
        add(i, -f.vector, g.point, t.position[i]);
    }
    for (k, e) in t.entity.iter().enumerate() {
        if let Ok((mut f, mut tq)) = grains.get_mut(*e) {
            f.0 += acc.force[k];
            tq.0 += acc.torque[k];
        }
    }
}

/// The energy ledger's per-step terms from the components, as the ledger defines them
/// (`polydem::measure::energy`), for the oracle's step (in `ForceSystems::Observe`).
pub fn account_energy(
    clock: Res<Clock>,
    params: Res<SimParams>,
    table: Res<GrainTable>,
    contacts: Query<(&ContactPair, &ContactGeometry, &ContactForce)>,
    materials: Res<Materials>,
    walls: Query<&Wall>,
    grains: Query<(&Velocity, &AngularVelocity, &Mass, &MomentOfInertia), Without<WallMember>>,
    mut ledger: ResMut<polydem::measure::energy::EnergyLedger>,
) {
    let dt = clock.dt;
    let wall_power: f64 = walls.iter().map(|w| -w.force.dot(w.velocity)).sum();
    let (mut normal, mut tangential, mut sliding, mut work) = (0.0, 0.0, 0.0, 0.0);
    for (p, g, f) in &contacts {
        let (vn, vt, m_eff) = kinematics(&table, p, g);
        let m = materials.pair(table.material[p.slot_i as usize], table.material[p.slot_j as usize]);
        // The paper's dashpots: f_visc = −m_eff ν v.
        let (dn, dtan) = (-m_eff * m.normal_damping * vn, -m_eff * m.tangential_damping * vt);
        normal -= dn * vn;
        if f.sliding {
            sliding -= f.tangential * vt;
        } else {
            tangential -= dtan * vt;
        }
        work += f.normal * vn + f.tangential * vt;
    }
    let nb = params.background_damping;
    let background: f64 = grains.iter().map(|(v, w, m, i)| nb * (m.0 * v.0.length_squared() + i.0 * w.0 * w.0)).sum();
    ledger.wall_work += wall_power * dt;
    ledger.normal_dashpot += normal * dt;
    ledger.tangential_dashpot += tangential * dt;
    ledger.sliding += sliding * dt;
    ledger.background += background * dt;
    ledger.contact_work += work * dt;
}
