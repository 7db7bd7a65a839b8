//! The simulation builder and the running simulation.
//!
//! ```no_run
//! use polydem::prelude::*;
//!
//! /// A user's body force: a drag towards the origin, N per m.
//! #[derive(Resource)]
//! struct Tether(f64);
//!
//! fn tether(k: Res<Tether>, mut engine: ResMut<Engine>) {
//!     for mut g in engine.grains_mut().filter(|g| g.is_free()) {
//!         let f = -k.0 * g.position();
//!         g.add_force(f);
//!     }
//! }
//!
//! let mut b = SimulationBuilder::new(SimParams::default());
//! b.spawn_grain(GrainSpec::new(regular_polygon(6, 5e-4, 0.0).vertices));
//! b.world.insert_resource(Tether(10.0));
//! b.add_systems(tether.in_set(ForceSystems::Body));
//! let mut sim = b.build().expect("valid schedule");
//! sim.run(100);
//! ```

use bevy_ecs::component::ComponentId;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, ScheduleConfigs};
use bevy_ecs::system::{ScheduleSystem, SystemAccess};
use std::any::{Any, TypeId};

use crate::params::{Clock, Materials, SimParams};
use crate::schedule::{Cadence, Step, configure_ladder, sync_every};
use crate::spawn::GrainSpec;
use crate::{components::*, diagnostics::Diagnostics};

/// A unit of setup: adds systems and resources to the builder.
pub trait Plugin: Any + Send + Sync {
    /// Add this plugin's systems and resources.
    fn build(&self, builder: &mut SimulationBuilder);
}

/// The set every system added with [`SimulationBuilder::add_systems`] is in: per-step systems,
/// whose access `build()` checks.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct PerStep;

/// Why a simulation could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// The schedule is inconsistent (a cycle, or an ambiguity when they are denied).
    #[error("schedule error: {0}")]
    Schedule(String),
    /// No time step could be derived (no free grain with positive mass).
    #[error("cannot derive a time step: no free grain with positive mass; give dt")]
    NoTimeStep,
    /// A parameter is out of range.
    #[error("bad parameter: {0}")]
    Parameter(String),
    /// A per-step system reads grain, wall or contact components (or the tables the engine
    /// fills at synchronisations), which hold the last synchronisation's state in between.
    #[error(
        "system `{0}` runs every step but reads {1}, which the engine writes only at \
         synchronisation steps: work on the engine's views in a per-step system (`ResMut<Engine>`: \
         `grains_mut`, `wall_mut`; a `PairHook` for contacts), or run it at a cadence with \
         `SimulationBuilder::at`"
    )]
    StaleAccess(String, String),
}

/// Builds a [`Simulation`]: grains, walls, plugins and extra systems.
pub struct SimulationBuilder {
    /// The world being populated.
    pub world: World,
    /// Parameters (moved into the world as a resource by [`SimulationBuilder::build`]).
    pub params: SimParams,
    schedule: Schedule,
    plugins: Vec<Box<dyn Plugin>>,
    deny_ambiguities: bool,
    next_id: u32,
    /// The contact stage chosen with `contact_model` (taken by the step plugin).
    pub(crate) contact_stage: Option<SystemConfigs>,
    /// The neighbour strategy chosen with `neighbour_strategy` (taken by the step plugin).
    pub(crate) neighbour_strategy: Option<Box<dyn crate::engine::NeighbourStrategy>>,
}

impl SimulationBuilder {
    /// A builder with no plugins (no step at all) and the default material: for a step of
    /// one's own. [`SimulationBuilder::new`] adds the default plugins.
    pub fn bare(params: SimParams) -> Self {
        let mut world = World::new();
        world.insert_resource(Materials(vec![crate::params::Material::default()]));
        world.init_resource::<Diagnostics>();
        let mut schedule = Schedule::new(Step);
        configure_ladder(&mut schedule);
        Self {
            world,
            schedule,
            params,
            plugins: Vec::new(),
            deny_ambiguities: false,
            next_id: 0,
            contact_stage: None,
            neighbour_strategy: None,
        }
    }

    /// Replace the material table (grains refer to it by [`MaterialId`]).
    pub fn materials(&mut self, m: Vec<crate::params::Material>) -> &mut Self {
        self.world.insert_resource(Materials(m));
        self
    }

    /// Append a plugin.
    pub fn add_plugin(&mut self, p: impl Plugin) -> &mut Self {
        self.plugins.push(Box::new(p));
        self
    }

    /// Append a boxed plugin.
    pub fn add_boxed_plugin(&mut self, p: Box<dyn Plugin>) -> &mut Self {
        self.plugins.push(p);
        self
    }

    /// Remove every plugin of type `T`; returns whether one was there.
    pub fn remove_plugin<T: Plugin>(&mut self) -> bool {
        let before = self.plugins.len();
        self.plugins.retain(|p| {
            let any: &dyn Any = &**p;
            any.type_id() != TypeId::of::<T>()
        });
        before != self.plugins.len()
    }

    /// Replace the plugin of type `T` by `p` in the same place (appended if absent).
    pub fn replace_plugin<T: Plugin>(&mut self, p: impl Plugin) -> &mut Self {
        let pos = self.plugins.iter().position(|q| {
            let any: &dyn Any = &**q;
            any.type_id() == TypeId::of::<T>()
        });
        match pos {
            Some(k) => self.plugins[k] = Box::new(p),
            None => self.plugins.push(Box::new(p)),
        }
        self
    }

    /// Add per-step systems (give each a set, e.g. `.in_set(ForceSystems::Body)`). They
    /// run in every step over resources and the engine's views ([`crate::engine::views`]);
    /// `build()` refuses one that reads grain, wall or contact components
    /// ([`BuildError::StaleAccess`]): those run at a cadence ([`SimulationBuilder::at`]).
    pub fn add_systems<M>(&mut self, systems: impl IntoScheduleConfigs<ScheduleSystem, M>) -> &mut Self {
        self.schedule.add_systems(systems.in_set(PerStep));
        self
    }

    /// Add systems that run at `cadence` (give each a set, e.g. `.in_set(MeasureSystems::Compute)`);
    /// the engine writes the ECS in exactly those steps, so they may read any component.
    pub fn at<M>(&mut self, cadence: Cadence, systems: impl IntoScheduleConfigs<ScheduleSystem, M>) -> &mut Self {
        match cadence {
            Cadence::Every(n) => {
                sync_every(&mut self.world, n);
                self.schedule.add_systems(systems.run_if(crate::experiment::every(n)));
            }
            Cadence::Measurements => {
                self.schedule.add_systems(systems.run_if(crate::measure::measure_due));
            }
            Cadence::Synchronised => {
                self.schedule.add_systems(systems.run_if(crate::engine::synchronised));
            }
        }
        self
    }

    /// Add the step's own systems (the step plugin's stages), unchecked.
    pub(crate) fn add_stage_systems<M>(&mut self, systems: impl IntoScheduleConfigs<ScheduleSystem, M>) -> &mut Self {
        self.schedule.add_systems(systems);
        self
    }

    /// Add a pair hook: user code run for every contact inside the pair loop, after the law
    /// ([`crate::engine::hooks`]). Hooks run in the order they are added.
    pub fn add_pair_hook(&mut self, hook: impl crate::engine::PairHook) -> &mut Self {
        self.world.get_resource_or_insert_with(crate::engine::PairHooks::default).push(hook);
        self
    }

    /// Make execution-order ambiguities a build error (tests do this).
    pub fn deny_ambiguities(&mut self, deny: bool) -> &mut Self {
        self.deny_ambiguities = deny;
        self
    }

    /// Make the next automatic grain id at least `n` (after grains were spawned directly).
    pub fn reserve_ids(&mut self, n: u32) -> &mut Self {
        self.next_id = self.next_id.max(n);
        self
    }

    /// Spawn a grain; returns its entity. Its id is `spec.id` or the next free one.
    pub fn spawn_grain(&mut self, spec: GrainSpec) -> Entity {
        let id = spec.id.unwrap_or(self.next_id);
        self.next_id = self.next_id.max(id + 1);
        let materials = self.world.resource::<Materials>().clone();
        let bundle = spec.into_bundle(id, &materials);
        self.world.spawn(bundle).id()
    }

    /// Spawn a wall whose members are the given grains; returns the wall entity.
    /// `wall.mass` of zero is replaced by the sum of the members' masses.
    pub fn spawn_wall(&mut self, mut wall: Wall, members: &[Entity]) -> Entity {
        if wall.mass <= 0.0 {
            wall.mass = members.iter().filter_map(|e| self.world.get::<Mass>(*e)).map(|m| m.0).sum();
        }
        let w = self.world.spawn(wall).id();
        for m in members {
            self.world.entity_mut(*m).insert(WallMember(w));
        }
        w
    }

    /// Install the plugins, derive Δt, and check the schedule and the per-step systems.
    pub fn build(mut self) -> Result<Simulation, BuildError> {
        let p = &self.params;
        if p.dt_fraction <= 0.0 || p.dt_fraction > 0.5 || !p.dt_fraction.is_finite() {
            return Err(BuildError::Parameter(format!("dt_fraction = {} must be in (0, 0.5]", p.dt_fraction)));
        }
        if let Some(dt) = p.dt
            && !(dt > 0.0 && dt.is_finite())
        {
            return Err(BuildError::Parameter(format!("dt = {dt} s must be positive and finite")));
        }
        if let Some(px) = p.periodic_x
            && !(px.width > 0.0 && px.width.is_finite() && px.x_min.is_finite())
        {
            return Err(BuildError::Parameter(format!("periodic width = {} m must be positive", px.width)));
        }
        let dt = match self.params.dt {
            Some(dt) => dt,
            None => critical_time(&mut self.world).ok_or(BuildError::NoTimeStep)? * self.params.dt_fraction,
        };
        for plugin in std::mem::take(&mut self.plugins) {
            plugin.build(&mut self);
        }
        let engine = self.world.contains_resource::<crate::engine::Engine>();
        if engine && let Some(limit) = crate::engine::narrowest_period(&mut self.world, &self.params) {
            return Err(BuildError::Parameter(format!(
                "periodic width = {} m must exceed {limit:.6e} m, twice the neighbour list's reach (two of the largest grains and the skin)",
                self.params.periodic_x.map_or(0.0, |p| p.width)
            )));
        }
        self.world.insert_resource(self.params.clone());
        self.world.insert_resource(Clock { dt, step: 0, time: 0.0 });
        let mut settings = ScheduleBuildSettings::default();
        if self.deny_ambiguities {
            settings.ambiguity_detection = LogLevel::Error;
        }
        self.schedule.set_build_settings(settings);
        if let Err(e) = self.schedule.initialize(&mut self.world) {
            return Err(BuildError::Schedule(e.to_string(self.schedule.graph(), &self.world)));
        }
        if engine {
            check_per_step_access(&self.schedule, &mut self.world)?;
        }
        let threads = if self.params.threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            self.params.threads
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| BuildError::Parameter(format!("thread pool: {e}")))?;
        Ok(Simulation { world: self.world, schedule: self.schedule, pool, threads, engine })
    }
}

/// The components and tables the engine writes only at synchronisation steps, by name.
fn mirrored(world: &mut World) -> Vec<(ComponentId, &'static str)> {
    macro_rules! ids {
        ($($t:ty),*) => { vec![$((world.register_component::<$t>(), stringify!($t))),*] };
    }
    use crate::tables::{ContactIndex, ForceAccumulator, GrainTable};
    ids!(
        Position,
        Angle,
        Velocity,
        AngularVelocity,
        GearHistory,
        ImageCount,
        Force,
        Torque,
        Wall,
        StressServo,
        Contact,
        ContactPair,
        ContactGeometry,
        TangentialSpring,
        ContactForce,
        GrainTable,
        ForceAccumulator,
        ContactIndex
    )
}

/// Refuse a per-step system that reads what the engine writes only at synchronisations.
fn check_per_step_access(schedule: &Schedule, world: &mut World) -> Result<(), BuildError> {
    let Ok(per_step) = schedule.graph().systems_in_set(PerStep.intern()) else { return Ok(()) };
    let mirrored = mirrored(world);
    let Ok(systems) = schedule.systems_with_access() else { return Ok(()) };
    for (key, s) in systems {
        if !per_step.contains(&key) {
            continue;
        }
        let read = match s.access() {
            SystemAccess::None => None,
            SystemAccess::Exclusive => Some("the whole world (an exclusive system)".to_string()),
            SystemAccess::Shared(set) => {
                let access = set.combined_access();
                let names: Vec<&str> = mirrored.iter().filter(|(id, _)| access.has_read(*id)).map(|m| m.1).collect();
                (!names.is_empty()).then(|| names.join(", "))
            }
        };
        if let Some(what) = read {
            return Err(BuildError::StaleAccess(s.system().name().to_string(), what));
        }
    }
    Ok(())
}

/// Collision time `t_c = π/ω`, `ω = sqrt(k_n/m_eff)`, of the stiffest pair: the largest
/// normal stiffness of any material and `m_eff = m_min/2` for the two lightest free grains
/// (s). `None` when there is no free grain of positive mass.
pub fn critical_time(world: &mut World) -> Option<f64> {
    let k = world.resource::<Materials>().0.iter().map(|m| m.normal_stiffness).fold(0.0, f64::max);
    let mut q = world.query_filtered::<&Mass, Without<WallMember>>();
    let m_min = q.iter(world).map(|m| m.0).filter(|m| *m > 0.0).fold(f64::INFINITY, f64::min);
    if !(m_min.is_finite() && k > 0.0) {
        return None;
    }
    let m_eff = 0.5 * m_min;
    Some(std::f64::consts::PI / (k / m_eff).sqrt())
}

/// A built simulation: the world, the step schedule and the worker threads.
pub struct Simulation {
    /// All entities and resources.
    pub world: World,
    schedule: Schedule,
    pool: rayon::ThreadPool,
    threads: usize,
    engine: bool,
}

impl Simulation {
    /// Advance one time step (the components are exact afterwards).
    pub fn step(&mut self) {
        self.run(1);
    }

    /// Advance `n` time steps. Between calls the components hold the exact state; a change
    /// made to them between calls is taken into account by the next call.
    pub fn run(&mut self, n: u64) {
        if n == 0 {
            return;
        }
        let last = self.world.resource::<Clock>().step + n - 1;
        if let Some(mut e) = self.world.get_resource_mut::<crate::engine::Engine>() {
            e.request(last);
        }
        let (world, schedule) = (&mut self.world, &mut self.schedule);
        self.pool.install(|| {
            for _ in 0..n {
                schedule.run(world);
            }
        });
    }

    /// What runs the step: `"engine"` (the default step plugin), or `"bare"` (a builder's
    /// own step on [`SimulationBuilder::bare`]).
    pub fn pipeline_name(&self) -> &'static str {
        if self.engine { "engine" } else { "bare" }
    }

    /// The clock (Δt, step, time).
    pub fn clock(&self) -> Clock {
        *self.world.resource::<Clock>()
    }

    /// Worker threads in use.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Problems recorded so far.
    pub fn diagnostics(&self) -> Diagnostics {
        self.world.resource::<Diagnostics>().clone()
    }

    /// Number of contact entities.
    pub fn contact_count(&mut self) -> usize {
        self.world.query::<&Contact>().iter(&self.world).count()
    }

    /// Kinetic energy of all free grains, J (per metre of depth in 2D).
    pub fn kinetic_energy(&mut self) -> f64 {
        let mut q =
            self.world.query_filtered::<(&Velocity, &AngularVelocity, &Mass, &MomentOfInertia), Without<WallMember>>();
        q.iter(&self.world).map(|(v, w, m, i)| 0.5 * m.0 * v.0.length_squared() + 0.5 * i.0 * w.0 * w.0).sum()
    }

    /// A hash of every grain's state bits (id, position, angle, velocities, images),
    /// in id order: equal hashes mean bit-identical states.
    pub fn state_hash(&mut self) -> u64 {
        let mut rows: Vec<_> = self
            .world
            .query::<(&ParticleId, &Position, &Angle, &Velocity, &AngularVelocity, &ImageCount)>()
            .iter(&self.world)
            .map(|(id, x, a, v, w, n)| {
                (
                    id.0,
                    [x.0.x.to_bits(), x.0.y.to_bits(), a.0.to_bits(), v.0.x.to_bits(), v.0.y.to_bits(), w.0.to_bits()],
                    n.0,
                )
            })
            .collect();
        rows.sort_by_key(|r| r.0);
        // FNV-1a over the bits: stable across Rust versions (unlike DefaultHasher).
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: u64| {
            for b in x.to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x100_0000_01b3);
            }
        };
        for (id, bits, n) in rows {
            eat(id as u64);
            bits.iter().for_each(|b| eat(*b));
            eat(n as u32 as u64);
        }
        h
    }
}

/// Convenience to make a `ScheduleConfigs` from a system for plugin code.
pub type SystemConfigs = ScheduleConfigs<ScheduleSystem>;
