//! Dense per-grain tables the measurements read, written by the engine at synchronisation
//! steps: [`GrainTable`] (the predicted state the contacts were computed from, in slot
//! order), [`ForceAccumulator`] (each grain's contact force sum), and [`ContactIndex`]
//! (grain pair → contact entity).

use bevy_ecs::prelude::*;
use glam::DVec2;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// The grains' state in dense slots, written at every synchronisation step.
#[derive(Resource, Default, Debug)]
pub struct GrainTable {
    /// Entity of each slot.
    pub entity: Vec<Entity>,
    /// Stable id of each slot.
    pub id: Vec<u32>,
    /// Centroid position (wrapped), m.
    pub position: Vec<DVec2>,
    /// Velocity, m/s.
    pub velocity: Vec<DVec2>,
    /// Angular velocity, rad/s.
    pub angular_velocity: Vec<f64>,
    /// Mass, kg.
    pub mass: Vec<f64>,
    /// Material index.
    pub material: Vec<u16>,
    /// Wall entity the grain belongs to, if any.
    pub wall: Vec<Option<Entity>>,
    /// World-frame vertices of all grains, concatenated, m.
    pub vertices: Vec<DVec2>,
    /// Range of each slot's vertices in `vertices` (start, end).
    pub vertex_range: Vec<(u32, u32)>,
    /// Axis-aligned bounding box, lower corner, m.
    pub aabb_min: Vec<DVec2>,
    /// Axis-aligned bounding box, upper corner, m.
    pub aabb_max: Vec<DVec2>,
    /// Bounding radius about the centroid, m.
    pub radius: Vec<f64>,
    /// Area, m² (for the overlap area floor).
    pub area: Vec<f64>,
}

impl GrainTable {
    /// Number of grains.
    pub fn len(&self) -> usize {
        self.entity.len()
    }

    /// Whether the table is empty.
    pub fn is_empty(&self) -> bool {
        self.entity.is_empty()
    }

    /// World-frame vertices of slot `k`, m.
    pub fn polygon(&self, k: usize) -> &[DVec2] {
        let (a, b) = self.vertex_range[k];
        &self.vertices[a as usize..b as usize]
    }

    /// Empty all columns, keeping their capacity.
    pub fn clear(&mut self) {
        self.entity.clear();
        self.id.clear();
        self.position.clear();
        self.velocity.clear();
        self.angular_velocity.clear();
        self.mass.clear();
        self.material.clear();
        self.wall.clear();
        self.vertices.clear();
        self.vertex_range.clear();
        self.aabb_min.clear();
        self.aabb_max.clear();
        self.radius.clear();
        self.area.clear();
    }
}

/// Hasher for the contact index keys (already well-mixed pair ids): a multiply-shift.
#[derive(Default, Clone, Copy)]
pub struct PairHasher(u64);

impl Hasher for PairHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = (self.0 ^ *b as u64).wrapping_mul(0x100_0000_01b3);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (x ^ (x >> 29)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    }
}

/// Key of a grain pair: `(id_i << 32) | id_j` with `id_i < id_j`.
#[inline]
pub fn pair_key(id_a: u32, id_b: u32) -> u64 {
    let (a, b) = if id_a < id_b { (id_a, id_b) } else { (id_b, id_a) };
    ((a as u64) << 32) | b as u64
}

/// The items sorted by a key that is unique to each (a [`pair_key`]), each key computed once.
///
/// A least-significant-digit radix sort over the key's bytes, skipping the bytes that all
/// keys share (for pair keys of grains numbered below 65 536, four passes). With unique keys
/// every correct sort gives this one order.
pub fn sorted_by_unique_key<T: Copy>(items: impl Iterator<Item = T>, key: impl Fn(&T) -> u64) -> Vec<T> {
    let mut keyed: Vec<(u64, T)> = items.map(|t| (key(&t), t)).collect();
    let (any, all) = keyed.iter().fold((0u64, u64::MAX), |(any, all), k| (any | k.0, all & k.0));
    let mut spare = keyed.clone();
    for shift in (0..64).step_by(8).filter(|s| ((any ^ all) >> s) & 0xff != 0) {
        let digit = |k: u64| ((k >> shift) & 0xff) as usize;
        let mut start = [0usize; 257];
        for k in &keyed {
            start[digit(k.0) + 1] += 1;
        }
        for d in 0..256 {
            start[d + 1] += start[d];
        }
        for k in &keyed {
            let at = &mut start[digit(k.0)];
            spare[*at] = *k;
            *at += 1;
        }
        std::mem::swap(&mut keyed, &mut spare);
    }
    keyed.into_iter().map(|k| k.1).collect()
}

/// Index from grain pair to contact entity. Only looked up, never iterated (iteration
/// order of a hash map is not deterministic).
#[derive(Resource, Default, Debug)]
pub struct ContactIndex(pub HashMap<u64, Entity, BuildHasherDefault<PairHasher>>);

/// Per-slot sums of the contact forces and torques of the last synchronised step (the
/// grains' [`crate::components::Force`] adds their body forces).
#[derive(Resource, Default, Debug)]
pub struct ForceAccumulator {
    /// Force per slot, N.
    pub force: Vec<DVec2>,
    /// Torque per slot, N·m.
    pub torque: Vec<f64>,
}

impl ForceAccumulator {
    /// Zero and size for `n` slots.
    pub fn reset(&mut self, n: usize) {
        self.force.clear();
        self.force.resize(n, DVec2::ZERO);
        self.torque.clear();
        self.torque.resize(n, 0.0);
    }

    /// Add force `f` (N) acting at `point` (m) to slot `k` whose centroid is at `centre`.
    #[inline]
    pub fn add(&mut self, k: usize, f: DVec2, point: DVec2, centre: DVec2) {
        self.force[k] += f;
        let l = point - centre;
        self.torque[k] += l.x * f.y - l.y * f.x;
    }
}
