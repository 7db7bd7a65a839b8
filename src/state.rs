//! The state of a simulation as data: every grain's components, the walls, the contacts
//! with their tangential springs, the clock, the parameters, the materials and the
//! diagnostics — all a step reads — so that a simulation rebuilt from it continues **bit
//! for bit** as the original would have.
//!
//! Every real number is kept as the bits of its `f64` (JSON integers), so nothing is lost to
//! decimal conversion. What the fast engine keeps besides (neighbour list, skipped pairs,
//! kept crossings) is rebuilt from this state; since the engine's results do not depend on
//! those caches, the continuation is exact (tested). Measurement accumulators belong to the
//! experiment and are not part of this state.

use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::Arc;

use crate::components::*;
use crate::diagnostics::Diagnostics;
use crate::geometry::Polygon;
use crate::params::{Clock, IntegratorKind, Material, Materials, PeriodicX, SimParams};
use crate::simulation::{BuildError, Simulation, SimulationBuilder};
use crate::tables::{ContactIndex, pair_key};

/// Version of the state format.
pub const STATE_VERSION: u32 = 2;

type V2 = [u64; 2];

fn b(x: f64) -> u64 {
    x.to_bits()
}
fn f(x: u64) -> f64 {
    f64::from_bits(x)
}
fn b2(v: DVec2) -> V2 {
    [b(v.x), b(v.y)]
}
fn f2(v: V2) -> DVec2 {
    DVec2::new(f(v[0]), f(v[1]))
}

/// One grain (all reals as `f64` bits).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct GrainState {
    /// Stable id.
    pub id: u32,
    /// Body-frame vertices, m.
    pub shape: Vec<V2>,
    /// Position, m.
    pub x: V2,
    /// Angle, rad.
    pub angle: u64,
    /// Velocity, m/s.
    pub v: V2,
    /// Angular velocity, rad/s.
    pub w: u64,
    /// Gear terms r₂…r₅ of the position, m.
    pub gear_lin: [V2; 4],
    /// Gear terms r₂…r₅ of the angle, rad.
    pub gear_ang: [u64; 4],
    /// Periodic images crossed.
    pub image: i32,
    /// Force of the last step, N.
    pub force: V2,
    /// Torque of the last step, N·m.
    pub torque: u64,
    /// Mass, kg.
    pub mass: u64,
    /// Moment of inertia, kg·m².
    pub inertia: u64,
    /// Material index.
    pub material: u16,
    /// Index of its wall in [`SimState::walls`], if a member.
    pub wall: Option<u32>,
}

/// How an axis of a wall moves (`velocity` m/s or applied `force` N).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AxisState {
    /// Prescribed velocity, bits of m/s.
    Velocity(u64),
    /// Free under an applied force, bits of N.
    Force(u64),
}

/// One wall.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct WallRecord {
    /// Control of x.
    pub x: AxisState,
    /// Control of y.
    pub y: AxisState,
    /// Mass, kg.
    pub mass: u64,
    /// Velocity, m/s.
    pub velocity: V2,
    /// Displacement since creation, m.
    pub displacement: V2,
    /// Force of the last step, N.
    pub force: V2,
}

/// One contact: its grains and its tangential spring ξ (m).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ContactRecord {
    /// Smaller grain id.
    pub id_i: u32,
    /// Other grain id.
    pub id_j: u32,
    /// ξ, bits of m.
    pub xi: u64,
}

/// The whole state (see the module documentation).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SimState {
    /// [`STATE_VERSION`].
    pub version: u32,
    /// Δt, bits of s.
    pub dt: u64,
    /// Steps completed.
    pub step: u64,
    /// Simulated time, bits of s.
    pub time: u64,
    /// Integrator.
    pub integrator: IntegratorKind,
    /// Gravity, m/s².
    pub gravity: V2,
    /// Background damping, s⁻¹.
    pub background_damping: u64,
    /// Periodic cell `(x_min, width)`, m.
    pub periodic_x: Option<V2>,
    /// Worker threads (0 = one per core; the result does not depend on it).
    pub threads: usize,
    /// Materials: normal and tangential stiffness, normal and tangential damping, friction,
    /// density (each as bits).
    pub materials: Vec<[u64; 6]>,
    /// Grains by id.
    pub grains: Vec<GrainState>,
    /// Walls.
    pub walls: Vec<WallRecord>,
    /// Contacts by grain pair.
    pub contacts: Vec<ContactRecord>,
    /// Time-step failures so far: contained contacts, non-finite grains, first step.
    pub diagnostics: (u64, u64, Option<u64>),
}

/// Why a state cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    /// Another format version.
    #[error("state format version {0}, this build reads {STATE_VERSION}")]
    Version(u32),
    /// A grain, wall or contact refers to something that is not there.
    #[error("inconsistent state: {0}")]
    Reference(String),
    /// The simulation could not be built.
    #[error("{0}")]
    Build(BuildError),
}

fn axis_state(a: AxisControl) -> AxisState {
    match a {
        AxisControl::Velocity(v) => AxisState::Velocity(b(v)),
        AxisControl::Force(x) => AxisState::Force(b(x)),
    }
}

fn axis_control(a: AxisState) -> AxisControl {
    match a {
        AxisState::Velocity(v) => AxisControl::Velocity(f(v)),
        AxisState::Force(x) => AxisControl::Force(f(x)),
    }
}

/// The wall entities in the order [`SimState::capture`] stores the walls.
pub fn wall_entities(world: &mut World) -> Vec<Entity> {
    let mut q = world.query_filtered::<Entity, With<Wall>>();
    q.iter(world).collect()
}

/// What [`SimState::capture`] reads of a grain.
type GrainRead = (
    (
        &'static ParticleId,
        &'static Shape,
        &'static Position,
        &'static Angle,
        &'static Velocity,
        &'static AngularVelocity,
        &'static GearHistory,
        &'static ImageCount,
        &'static Force,
        &'static Torque,
        &'static Mass,
        &'static MomentOfInertia,
        &'static MaterialId,
    ),
    Option<&'static WallMember>,
);

type GrainRefs<'a> = (
    &'a ParticleId,
    &'a Shape,
    &'a Position,
    &'a Angle,
    &'a Velocity,
    &'a AngularVelocity,
    &'a GearHistory,
    &'a ImageCount,
    &'a Force,
    &'a Torque,
    &'a Mass,
    &'a MomentOfInertia,
    &'a MaterialId,
);

fn grain_state(g: GrainRefs<'_>, wall: Option<u32>) -> GrainState {
    let (id, shape, x, a, v, w, gear, img, force, t, m, i, mat) = g;
    GrainState {
        id: id.0,
        shape: shape.0.vertices.iter().map(|p| b2(*p)).collect(),
        x: b2(x.0),
        angle: b(a.0),
        v: b2(v.0),
        w: b(w.0),
        gear_lin: gear.lin.map(b2),
        gear_ang: gear.ang.map(b),
        image: img.0,
        force: b2(force.0),
        torque: b(t.0),
        mass: b(m.0),
        inertia: b(i.0),
        material: mat.0,
        wall,
    }
}

impl SimState {
    /// The state of `sim` now (its components are exact between `run` calls).
    pub fn capture(sim: &mut Simulation) -> Self {
        let world = &mut sim.world;
        let clock = *world.resource::<Clock>();
        let params = world.resource::<SimParams>().clone();
        let materials = world.resource::<Materials>().0.iter().map(|m| {
            [
                b(m.normal_stiffness),
                b(m.tangential_stiffness),
                b(m.normal_damping),
                b(m.tangential_damping),
                b(m.friction),
                b(m.density),
            ]
        });
        let materials = materials.collect();
        let mut wall_q = world.query::<(Entity, &Wall)>();
        let wall_list: Vec<(Entity, Wall)> = wall_q.iter(world).map(|(e, w)| (e, *w)).collect();
        let wall_index: HashMap<Entity, u32> = wall_list.iter().enumerate().map(|(k, (e, _))| (*e, k as u32)).collect();
        let walls = wall_list
            .iter()
            .map(|(_, w)| WallRecord {
                x: axis_state(w.x),
                y: axis_state(w.y),
                mass: b(w.mass),
                velocity: b2(w.velocity),
                displacement: b2(w.displacement),
                force: b2(w.force),
            })
            .collect();
        // Storage order, not id order: free grains, then wall members, then contacts, each as
        // their tables hold them, so a rebuilt world iterates (and sums) in the same order.
        let mut grains: Vec<GrainState> = Vec::new();
        let mut free = world.query_filtered::<GrainRead, Without<WallMember>>();
        grains.extend(free.iter(world).map(|(g, _)| grain_state(g, None)));
        let mut members = world.query_filtered::<GrainRead, With<WallMember>>();
        grains.extend(members.iter(world).map(|(g, m)| grain_state(g, m.and_then(|m| wall_index.get(&m.0).copied()))));
        let mut cq = world.query_filtered::<(&ContactPair, &TangentialSpring), With<Contact>>();
        let contacts: Vec<ContactRecord> =
            cq.iter(world).map(|(p, s)| ContactRecord { id_i: p.id_i, id_j: p.id_j, xi: b(s.0) }).collect();
        let d = world.resource::<Diagnostics>();
        SimState {
            version: STATE_VERSION,
            dt: b(clock.dt),
            step: clock.step,
            time: b(clock.time),
            integrator: params.integrator,
            gravity: b2(params.gravity),
            background_damping: b(params.background_damping),
            periodic_x: params.periodic_x.map(|p| [b(p.x_min), b(p.width)]),
            threads: params.threads,
            materials,
            grains,
            walls,
            contacts,
            diagnostics: (d.contained_contacts, d.non_finite_grains, d.first_failure_step),
        }
    }

    /// A builder holding this state (grains, walls, contacts, parameters, materials): add
    /// the experiment's plugins, build, then [`SimState::restore_clock`].
    pub fn builder(&self) -> Result<SimulationBuilder, StateError> {
        Ok(self.builder_with_walls()?.0)
    }

    /// [`SimState::builder`] and the wall entities, in the order of [`SimState::walls`].
    ///
    /// Entities are spawned in the stored order (free grains, then wall members, then
    /// contacts), so the rebuilt world's tables hold them in the original's order.
    pub fn builder_with_walls(&self) -> Result<(SimulationBuilder, Vec<Entity>), StateError> {
        if self.version != STATE_VERSION {
            return Err(StateError::Version(self.version));
        }
        let params = SimParams {
            dt: Some(f(self.dt)),
            dt_fraction: SimParams::default().dt_fraction,
            integrator: self.integrator,
            gravity: f2(self.gravity),
            background_damping: f(self.background_damping),
            periodic_x: self.periodic_x.map(|p| PeriodicX { x_min: f(p[0]), width: f(p[1]) }),
            threads: self.threads,
        };
        let mut bld = SimulationBuilder::new(params);
        let materials = self.materials.iter().map(|m| Material {
            normal_stiffness: f(m[0]),
            tangential_stiffness: f(m[1]),
            normal_damping: f(m[2]),
            tangential_damping: f(m[3]),
            friction: f(m[4]),
            density: f(m[5]),
        });
        bld.materials(materials.collect());
        let mut entity_of: HashMap<u32, Entity> = HashMap::new();
        let mut members: Vec<(Entity, u32)> = Vec::new();
        let free_first =
            self.grains.iter().filter(|g| g.wall.is_none()).chain(self.grains.iter().filter(|g| g.wall.is_some()));
        for g in free_first {
            if g.material as usize >= self.materials.len() {
                return Err(StateError::Reference(format!(
                    "grain {} names material {} of {}",
                    g.id,
                    g.material,
                    self.materials.len()
                )));
            }
            let bundle = GrainBundle {
                id: ParticleId(g.id),
                shape: Shape(Arc::new(Polygon { vertices: g.shape.iter().map(|p| f2(*p)).collect() })),
                position: Position(f2(g.x)),
                angle: Angle(f(g.angle)),
                velocity: Velocity(f2(g.v)),
                angular_velocity: AngularVelocity(f(g.w)),
                force: Force(f2(g.force)),
                torque: Torque(f(g.torque)),
                mass: Mass(f(g.mass)),
                inertia: MomentOfInertia(f(g.inertia)),
                material: MaterialId(g.material),
                image: ImageCount(g.image),
                gear: GearHistory { lin: g.gear_lin.map(f2), ang: g.gear_ang.map(f) },
            };
            let e = bld.world.spawn(bundle).id();
            if entity_of.insert(g.id, e).is_some() {
                return Err(StateError::Reference(format!("grain id {} appears twice", g.id)));
            }
            if let Some(w) = g.wall {
                if w as usize >= self.walls.len() {
                    return Err(StateError::Reference(format!(
                        "grain {} names wall {w} of {}",
                        g.id,
                        self.walls.len()
                    )));
                }
                members.push((e, w));
            }
        }
        bld.reserve_ids(self.grains.iter().map(|g| g.id + 1).max().unwrap_or(0));
        let mut walls = Vec::with_capacity(self.walls.len());
        for w in &self.walls {
            let wall = Wall {
                x: axis_control(w.x),
                y: axis_control(w.y),
                mass: f(w.mass),
                velocity: f2(w.velocity),
                displacement: f2(w.displacement),
                force: f2(w.force),
            };
            walls.push(bld.spawn_wall(wall, &[]));
        }
        for (e, w) in members {
            bld.world.entity_mut(e).insert(WallMember(walls[w as usize]));
        }
        let mut index = ContactIndex::default();
        for c in &self.contacts {
            let (Some(&i), Some(&j)) = (entity_of.get(&c.id_i), entity_of.get(&c.id_j)) else {
                return Err(StateError::Reference(format!("contact {}–{} names a missing grain", c.id_i, c.id_j)));
            };
            let pair = ContactPair {
                i,
                j,
                slot_i: 0,
                slot_j: 0,
                shift: DVec2::ZERO,
                id_i: c.id_i,
                id_j: c.id_j,
                seen_step: 0,
            };
            let e = bld
                .world
                .spawn((Contact, pair, ContactGeometry::default(), TangentialSpring(f(c.xi)), ContactForce::default()))
                .id();
            index.0.insert(pair_key(c.id_i, c.id_j), e);
        }
        bld.world.insert_resource(index);
        let (contained, non_finite, first) = self.diagnostics;
        bld.world.insert_resource(Diagnostics {
            contained_contacts: contained,
            non_finite_grains: non_finite,
            first_failure_step: first,
        });
        Ok((bld, walls))
    }

    /// Set the built simulation's clock to this state's step and time.
    pub fn restore_clock(&self, sim: &mut Simulation) {
        let mut c = sim.world.resource_mut::<Clock>();
        (c.dt, c.step, c.time) = (f(self.dt), self.step, f(self.time));
    }

    /// A simulation with the default plugins continuing from this state.
    pub fn into_simulation(&self) -> Result<Simulation, StateError> {
        let mut sim = self.builder()?.build().map_err(StateError::Build)?;
        self.restore_clock(&mut sim);
        Ok(sim)
    }
}
