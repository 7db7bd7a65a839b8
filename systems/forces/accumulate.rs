//! Sum per-contact forces onto the grains: `+F` on `j`, `−F` on `i`, both applied at the
//! overlap centroid, with `F = f_n n̂ + f_t t̂` made here from the contact's normal and
//! tangential components (a system in `ForceSystems::Modify` changes those two only), so linear and angular momentum are conserved to round-off. The sum
//! runs over contacts in query order on one thread: the result is the same at any
//! thread count.

use bevy_ecs::prelude::*;

use crate::prelude::*;

/// Accumulate contact forces and add them to the grains' Force and Torque.
pub fn accumulate_contact_forces(
    table: Res<GrainTable>,
    mut acc: ResMut<ForceAccumulator>,
    mut contacts: Query<(&ContactPair, &ContactGeometry, &mut ContactForce)>,
    mut grains: Query<(&mut Force, &mut Torque)>,
) {
    let t = &*table;
    for (p, g, mut f) in &mut contacts {
        let n = g.normal;
        f.vector = f.normal * n + f.tangential * DVec2::new(n.y, -n.x);
        let (i, j) = (p.slot_i as usize, p.slot_j as usize);
        acc.add(j, f.vector, g.point, t.position[j] + p.shift);
        acc.add(i, -f.vector, g.point, t.position[i]);
    }
    for (k, e) in t.entity.iter().enumerate() {
        if let Ok((mut f, mut tq)) = grains.get_mut(*e) {
            f.0 += acc.force[k];
            tq.0 += acc.torque[k];
        }
    }
}
