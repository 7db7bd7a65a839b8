//! The one system that creates, updates and removes contact entities.
//!
//! A pair that overlaps now and had a contact entity keeps it (with its tangential
//! spring); a new overlap spawns a contact with `ξ = 0`; a contact whose pair no longer
//! overlaps is despawned. Spawns and despawns go through `Commands`, applied at the sync
//! point between detection and forces, so the rest of the step sees a consistent set.

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::prelude::*;

/// The contact geometry of an overlap.
pub fn contact_geometry(o: &Overlap) -> ContactGeometry {
    ContactGeometry {
        area: o.area,
        depth: o.depth(),
        chord_length: o.chord.length(),
        penetration: o.penetration,
        point: o.centroid,
        normal: o.normal,
        contained: o.kind != OverlapKind::Crossing,
    }
}

/// Synchronise contact entities with this step's overlaps.
#[allow(clippy::too_many_arguments)]
pub fn sync_contacts(
    mut commands: Commands,
    clock: Res<Clock>,
    table: Res<GrainTable>,
    pairs: Res<CandidatePairs>,
    results: Res<NarrowResults>,
    mut index: ResMut<ContactIndex>,
    mut diag: ResMut<Diagnostics>,
    mut contacts: Query<(Entity, &mut ContactPair, &mut ContactGeometry), With<Contact>>,
) {
    let step = clock.step;
    let mut contained = 0u64;
    for (p, r) in pairs.0.iter().zip(&results.0) {
        let Some(o) = r else { continue };
        let (i, j) = (p.i as usize, p.j as usize);
        let geometry = contact_geometry(o);
        contained += geometry.contained as u64;
        let pair = ContactPair {
            i: table.entity[i],
            j: table.entity[j],
            slot_i: p.i,
            slot_j: p.j,
            shift: DVec2::new(p.shift_x, 0.0),
            id_i: table.id[i],
            id_j: table.id[j],
            seen_step: step,
        };
        let key = pair_key(pair.id_i, pair.id_j);
        if let Some(&e) = index.0.get(&key)
            && let Ok((_, mut cp, mut cg)) = contacts.get_mut(e)
        {
            *cp = pair;
            *cg = geometry;
            continue;
        }
        let e = commands.spawn((Contact, pair, geometry, TangentialSpring(0.0), ContactForce::default())).id();
        index.0.insert(key, e);
    }
    if contained > 0 {
        diag.contained_contacts += contained;
        diag.note_step(step);
    }
    // Remove contacts not seen this step (query order: deterministic).
    for (e, cp, _) in &contacts {
        if cp.seen_step != step {
            index.0.remove(&pair_key(cp.id_i, cp.id_j));
            commands.entity(e).despawn();
        }
    }
}
