//! Reading the ECS into the engine and writing it back.
//!
//! * **pull** (first step of every `run`): grains, walls, materials, parameters and the
//!   contact entities' springs; the neighbour list and contact state are kept when the grains
//!   are the same entities with the same shapes, and rebuilt otherwise.
//! * **push** (synchronisation steps): grain components (the corrected state), walls and
//!   their servos,
//!   [`GrainTable`] (filled earlier in the step from the predicted state the contacts were
//!   computed from), [`ForceAccumulator`], and the
//!   contact entities: spawned for new contacts (in pair-id order), updated, or despawned.

use bevy_ecs::prelude::*;
use glam::DVec2;
use std::sync::Arc;

use super::bodies::{Body, FREE};
use super::pairs::{PairForce, current_shift};
use super::walls::WallState;
use super::{Engine, neighbours};
use crate::components::*;
use crate::params::{Clock, Material, Materials, SimParams};
use crate::tables::{ContactIndex, ForceAccumulator, GrainTable};

type GrainRead = (
    Entity,
    &'static ParticleId,
    &'static Shape,
    &'static Position,
    &'static Angle,
    &'static Velocity,
    &'static AngularVelocity,
    &'static Mass,
    &'static MomentOfInertia,
    &'static MaterialId,
    &'static ImageCount,
    &'static GearHistory,
    &'static Force,
    &'static Torque,
    Option<&'static WallMember>,
);

type GrainWrite = (
    &'static mut Position,
    &'static mut Angle,
    &'static mut Velocity,
    &'static mut AngularVelocity,
    &'static mut GearHistory,
    &'static mut ImageCount,
    &'static mut Force,
    &'static mut Torque,
);

type ContactWrite =
    (&'static mut ContactPair, &'static mut ContactGeometry, &'static mut TangentialSpring, &'static mut ContactForce);

/// Cached queries of the engine.
pub(crate) struct Queries {
    grains_read: QueryState<GrainRead>,
    grains_write: QueryState<GrainWrite>,
    walls: QueryState<(Entity, &'static Wall, Option<&'static StressServo>)>,
    contacts_read: QueryState<(Entity, &'static ContactPair, &'static TangentialSpring), With<Contact>>,
    contacts_write: QueryState<ContactWrite, With<Contact>>,
}

impl Queries {
    fn new(world: &mut World) -> Self {
        Self {
            grains_read: world.query(),
            grains_write: world.query(),
            walls: world.query(),
            contacts_read: world.query_filtered(),
            contacts_write: world.query_filtered(),
        }
    }
}

impl Engine {
    /// Read the ECS state (see the module documentation).
    pub(crate) fn pull(&mut self, world: &mut World) {
        let mut q = self.queries.take().unwrap_or_else(|| Queries::new(world));
        let params = world.resource::<SimParams>().clone();
        self.integrator = params.integrator;
        self.gravity = params.gravity;
        self.background_damping = params.background_damping;
        if self.periodic != params.periodic_x {
            self.list_valid = false;
        }
        self.periodic = params.periodic_x;
        self.dt = world.resource::<Clock>().dt;

        self.walls = q
            .walls
            .iter(world)
            .map(|(e, w, s)| WallState { entity: e, wall: *w, servo: s.copied(), span: [0; 2], members: Vec::new() })
            .collect();
        self.tally_power = world.contains_resource::<crate::measure::energy::EnergyLedger>();
        let (old_entities, old_shapes) = (std::mem::take(&mut self.entities), std::mem::take(&mut self.shapes));
        self.ids.clear();
        self.bodies.clear();
        self.body_vertices.clear();
        self.ranges.clear();
        for (e, id, shape, x, a, v, w, m, i, mat, img, gear, f, t, member) in q.grains_read.iter(world) {
            let slot = self.entities.len() as u32;
            let wall = match member {
                Some(m) => match self.walls.iter().position(|w| w.entity == m.0) {
                    Some(k) => {
                        self.walls[k].members.push(slot);
                        k as u32
                    }
                    None => FREE,
                },
                None => FREE,
            };
            self.entities.push(e);
            self.ids.push(id.0);
            // Held, not only compared: a dropped shape's address could be reused.
            self.shapes.push(Arc::clone(&shape.0));
            let start = self.body_vertices.len() as u32;
            self.body_vertices.extend_from_slice(&shape.0.vertices);
            self.ranges.push((start, self.body_vertices.len() as u32));
            self.bodies.push(Body {
                x: x.0,
                angle: a.0,
                v: v.0,
                w: w.0,
                lin: gear.lin,
                ang: gear.ang,
                image: img.0,
                force: f.0,
                torque: t.0,
                contact_force: DVec2::ZERO,
                contact_torque: 0.0,
                mass: m.0,
                inertia: i.0,
                radius: shape.0.bounding_radius(),
                area: shape.0.area(),
                wall,
                material: mat.0,
            });
        }
        // Wall force sums run over the members in id order, whatever the entity order.
        for w in &mut self.walls {
            w.members.sort_by_key(|&s| self.ids[s as usize]);
        }
        // The entity → slot map changes only with the entities (compared in slot order).
        if !self.ready || old_entities != self.entities {
            self.slot_of = self.entities.iter().copied().zip(0u32..).collect();
        }
        for w in &mut self.walls {
            if let Some(servo) = &w.servo {
                let slot = |e: Entity| self.slot_of.get(&e).copied();
                match (slot(servo.span[0]), slot(servo.span[1])) {
                    (Some(a), Some(b)) => w.span = [a, b],
                    // A servo whose span is not two grains measures no side: it is dropped.
                    _ => w.servo = None,
                }
            }
        }
        self.vertices.resize(self.body_vertices.len(), DVec2::ZERO);
        let same = self.ready
            && old_entities == self.entities
            && old_shapes.len() == self.shapes.len()
            && old_shapes.iter().zip(&self.shapes).all(|(a, b)| Arc::ptr_eq(a, b));
        let period = self.periodic.map_or(0.0, |p| p.width);
        if !same {
            // Slots changed: the pairs refer to nothing; contacts come from the ECS below.
            self.pairs.clear();
            self.list_valid = false;
            let mut scratch = Vec::new();
            self.skin = self.skin_fraction * neighbours::median_radius(&self.bodies, &mut scratch);
        }
        self.set_materials(world.resource::<Materials>());
        let drift = self
            .bodies
            .iter()
            .zip(&self.x_ref)
            .map(|(b, r)| (b.x + DVec2::new(b.image as f64 * period, 0.0) - *r).length_squared())
            .fold(0.0, f64::max);
        if !self.list_valid || drift > (0.5 * self.skin).powi(2) {
            self.list_valid = false; // rebuilt in the step, from wrapped positions
        } else {
            self.set_pair_constants();
        }
        // Contacts: the entities say which pairs touch and hold their springs; they are
        // matched to the pairs once the step has a valid list.
        self.pending_contacts.clear();
        self.pending_contacts
            .extend(q.contacts_read.iter(world).map(|(e, p, xi)| (crate::tables::pair_key(p.id_i, p.id_j), e, xi.0)));
        self.pending_contacts.sort_unstable_by_key(|c| c.0);
        self.contacts_pending = true;
        self.queries = Some(q);
        self.ready = true;
    }

    /// The pair-material table: entry `a·n + b` is the material of a contact between
    /// material ids `a` and `b`, as [`Materials::pair`] resolves it.
    fn set_materials(&mut self, materials: &Materials) {
        let used = self.bodies.iter().map(|b| b.material as usize + 1).max().unwrap_or(1);
        let n = used.max(materials.0.len()).max(1);
        self.material_count = n;
        self.materials.clear();
        for a in 0..n {
            for b in 0..n {
                let (ma, mb) = (materials.get(a as u16), materials.get(b as u16));
                self.materials.push(if a == b { ma } else { Material::combine(&ma, &mb) });
            }
        }
    }

    /// [`GrainTable`] from the predicted state of this step.
    pub(crate) fn fill_grain_table(&self, world: &mut World) {
        let mut t = world.resource_mut::<GrainTable>();
        let t = &mut *t;
        // The engine's world-frame vertices are already concatenated in slot order.
        t.vertices.clone_from(&self.vertices);
        t.vertex_range.clone_from(&self.ranges);
        t.entity.clone_from(&self.entities);
        t.id.clone_from(&self.ids);
        let bodies = &self.bodies;
        refill(&mut t.position, bodies.iter().map(|b| b.x));
        refill(&mut t.velocity, bodies.iter().map(|b| b.v));
        refill(&mut t.angular_velocity, bodies.iter().map(|b| b.w));
        refill(&mut t.mass, bodies.iter().map(|b| b.mass));
        refill(&mut t.material, bodies.iter().map(|b| b.material));
        refill(&mut t.wall, bodies.iter().map(|b| (b.wall != FREE).then(|| self.walls[b.wall as usize].entity)));
        refill(&mut t.radius, bodies.iter().map(|b| b.radius));
        refill(&mut t.area, bodies.iter().map(|b| b.area));
        t.aabb_min.clear();
        t.aabb_max.clear();
        for &(v0, v1) in &self.ranges {
            let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
            for q in &self.vertices[v0 as usize..v1 as usize] {
                lo = lo.min(*q);
                hi = hi.max(*q);
            }
            t.aabb_min.push(lo);
            t.aabb_max.push(hi);
        }
    }

    /// Write the engine's state into the ECS at the end of step `step`.
    pub(crate) fn push(&mut self, world: &mut World, step: u64) {
        let mut q = self.queries.take().unwrap_or_else(|| Queries::new(world));
        for (k, b) in self.bodies.iter().enumerate() {
            if let Ok((mut x, mut a, mut v, mut w, mut gear, mut img, mut f, mut t)) =
                q.grains_write.get_mut(world, self.entities[k])
            {
                x.0 = b.x;
                a.0 = b.angle;
                v.0 = b.v;
                w.0 = b.w;
                gear.lin = b.lin;
                gear.ang = b.ang;
                img.0 = b.image;
                f.0 = b.force;
                t.0 = b.torque;
            }
        }
        for w in &self.walls {
            if let Some(mut c) = world.get_mut::<Wall>(w.entity) {
                *c = w.wall;
            }
            if let Some(servo) = w.servo
                && let Some(mut c) = world.get_mut::<StressServo>(w.entity)
            {
                *c = servo;
            }
        }
        {
            let mut acc = world.resource_mut::<ForceAccumulator>();
            acc.force.clear();
            acc.force.extend(self.bodies.iter().map(|b| b.contact_force));
            acc.torque.clear();
            acc.torque.extend(self.bodies.iter().map(|b| b.contact_torque));
        }
        for (e, key) in self.to_despawn.drain(..) {
            if world.get_entity(e).is_ok() {
                world.despawn(e);
            }
            let mut index = world.resource_mut::<ContactIndex>();
            if index.0.get(&key) == Some(&e) {
                index.0.remove(&key);
            }
        }
        let period = self.periodic.map_or(0.0, |p| p.width);
        // This step's geometry and force of every contact (the pair stage filled them); the
        // buffer is released once they are in the components.
        let records = std::mem::take(&mut self.records);
        assert_eq!(records.len(), self.pairs.len(), "a synchronisation without this step's pair records");
        for (p, r) in self.pairs.iter_mut().zip(&records) {
            match (p.active, p.entity) {
                (true, entity) => {
                    let pair = ContactPair {
                        i: self.entities[p.i as usize],
                        j: self.entities[p.j as usize],
                        slot_i: p.i,
                        slot_j: p.j,
                        shift: DVec2::new(current_shift(p, &self.bodies, period), 0.0),
                        id_i: self.ids[p.i as usize],
                        id_j: self.ids[p.j as usize],
                        seen_step: step,
                    };
                    let existing = entity.and_then(|e| q.contacts_write.get_mut(world, e).ok());
                    match existing {
                        Some((mut cp, mut cg, mut xi, mut cf)) => {
                            *cp = pair;
                            *cg = r.geometry;
                            xi.0 = p.xi;
                            *cf = r.force;
                        }
                        None => {
                            let e = world.spawn((Contact, pair, r.geometry, TangentialSpring(p.xi), r.force)).id();
                            p.entity = Some(e);
                            world.resource_mut::<ContactIndex>().0.insert(p.key, e);
                        }
                    }
                }
                (false, Some(e)) => {
                    if world.get_entity(e).is_ok() {
                        world.despawn(e);
                    }
                    world.resource_mut::<ContactIndex>().0.remove(&p.key);
                    p.entity = None;
                }
                (false, None) => {}
            }
        }
        self.queries = Some(q);
    }
}

impl Engine {
    /// Give the listed pairs the contact state of the entities read by the last pull.
    pub(crate) fn merge_pending_contacts(&mut self) {
        let ecs = std::mem::take(&mut self.pending_contacts);
        let mut k = 0;
        for p in &mut self.pairs {
            while k < ecs.len() && ecs[k].0 < p.key {
                self.to_despawn.push((ecs[k].1, ecs[k].0));
                k += 1;
            }
            if k < ecs.len() && ecs[k].0 == p.key {
                (p.active, p.entity, p.xi) = (true, Some(ecs[k].1), ecs[k].2);
                k += 1;
            } else {
                if p.active {
                    p.budget = -1.0; // its contact was removed: detect it again
                }
                (p.active, p.entity, p.xi) = (false, None, 0.0);
            }
        }
        for c in &ecs[k..] {
            self.to_despawn.push((c.1, c.0));
        }
        self.pending_contacts = ecs;
        self.contacts_pending = false;
        // The contacts read from the ECS have no forces yet: the force slots start at zero.
        self.pair_forces = vec![PairForce::default(); self.pairs.len()];
    }
}

/// Replace a column's contents, keeping its allocation.
fn refill<T>(column: &mut Vec<T>, values: impl Iterator<Item = T>) {
    column.clear();
    column.extend(values);
}
