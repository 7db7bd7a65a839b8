//! What the engine's state occupies: the heap bytes of each of its arrays (capacity ×
//! element size), by structure, as the engine holds them between steps.
//!
//! The shapes (`Arc<Polygon>`) are the components' own, shared with the ECS, and are not
//! counted here; nor is the ECS itself (entities, components, tables), which a caller
//! measures as what is left of the process's live heap.

use std::mem::size_of;

use super::Engine;

/// Heap bytes of a vector's storage.
pub(super) fn bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * size_of::<T>()
}

impl Engine {
    /// Heap bytes by structure, largest first: `(name, bytes)`.
    pub fn heap_bytes(&self) -> Vec<(&'static str, usize)> {
        let map = self.slot_of.capacity() * (size_of::<(bevy_ecs::entity::Entity, u32)>() + 1);
        let mut parts = vec![
            ("pairs (listed pairs with their contact state)", bytes(&self.pairs)),
            ("pair forces (force and torque on each end)", bytes(&self.pair_forces)),
            ("pair records (geometry and force for the ECS, synchronisation steps only)", bytes(&self.records)),
            ("listed (the last build's candidate pairs)", bytes(&self.listed)),
            (
                "incidence (each grain's pairs)",
                bytes(&self.incidence) + bytes(&self.incidence_start) + bytes(&self.incidence_fill),
            ),
            ("bodies (grain state, Gear terms, constants)", bytes(&self.bodies)),
            (
                "vertices (body and world frame)",
                bytes(&self.body_vertices) + bytes(&self.vertices) + bytes(&self.ranges),
            ),
            (
                "neighbour strategy (the cell grid of the list builds)",
                self.neighbours.0.heap_bytes() + bytes(&self.radii),
            ),
            ("list references (positions at the last build)", bytes(&self.x_ref)),
            (
                "slots (entities, ids, shape handles, entity → slot map)",
                bytes(&self.entities) + bytes(&self.ids) + bytes(&self.shapes) + map,
            ),
            ("walls", bytes(&self.walls) + self.walls.iter().map(|w| bytes(&w.members)).sum::<usize>()),
            (
                "contact bookkeeping (pending, despawns, chunk tallies)",
                bytes(&self.pending_contacts)
                    + bytes(&self.to_despawn)
                    + bytes(&self.chunk_results)
                    + bytes(&self.chunk_sums),
            ),
            ("materials", bytes(&self.materials)),
        ];
        parts.sort_by_key(|p| std::cmp::Reverse(p.1));
        parts
    }
}
