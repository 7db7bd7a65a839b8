//! The simulation builder and the running simulation.
//!
//! ```no_run
//! use polydem::prelude::*;
//! let mut b = SimulationBuilder::new(SimParams::default());
//! let g = b.spawn_grain(GrainSpec::new(regular_polygon(6, 5e-4, 0.0).vertices));
//! // A user's system, one line:
//! b.add_systems((|| {}).in_set(ForceSystems::Modify));
//! let mut sim = b.build().expect("valid schedule");
//! sim.run(100);
//! ```

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, ScheduleConfigs};
use bevy_ecs::system::ScheduleSystem;
use std::any::{Any, TypeId};

pub use crate::engine::Pipeline;
use crate::params::{Clock, Materials, SimParams};
use crate::schedule::{Step, configure_ladder};
use crate::spawn::GrainSpec;
use crate::systems::plugins::{default_plugins, step_plugin_types};
use crate::{components::*, diagnostics::Diagnostics};

/// A unit of setup: adds systems and resources to the builder.
pub trait Plugin: Any + Send + Sync {
    /// Add this plugin's systems and resources.
    fn build(&self, builder: &mut SimulationBuilder);

    /// Whether this plugin's systems read or change the world only at synchronisation points:
    /// under [`measure_due`](crate::measure::measure_due), at intervals listed in
    /// [`SyncPoints`](crate::engine::SyncPoints), or not at all during a step. Then the fast
    /// engine may run the step ([`crate::engine`]); a plugin that returns `false` (the
    /// default) makes the simulation run the reference pipeline, whose components are exact
    /// in every step.
    fn runs_at_sync_points(&self) -> bool {
        false
    }
}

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
}

/// Builds a [`Simulation`]: grains, walls, plugins and extra systems.
pub struct SimulationBuilder {
    /// The world being populated.
    pub world: World,
    /// The step schedule being assembled.
    pub schedule: Schedule,
    /// Parameters (moved into the world as a resource by [`SimulationBuilder::build`]).
    pub params: SimParams,
    plugins: Vec<Box<dyn Plugin>>,
    deny_ambiguities: bool,
    next_id: u32,
    user_systems: bool,
    pipeline: Pipeline,
}

impl SimulationBuilder {
    /// A builder with the default plugins and the default material.
    pub fn new(params: SimParams) -> Self {
        let mut world = World::new();
        world.insert_resource(Materials(vec![crate::params::Material::default()]));
        world.init_resource::<Diagnostics>();
        let mut schedule = Schedule::new(Step);
        configure_ladder(&mut schedule);
        Self {
            world,
            schedule,
            params,
            plugins: default_plugins(),
            deny_ambiguities: false,
            next_id: 0,
            user_systems: false,
            pipeline: Pipeline::Auto,
        }
    }

    /// Replace the material table (grains refer to it by [`MaterialId`]).
    pub fn materials(&mut self, m: Vec<crate::params::Material>) -> &mut Self {
        self.world.insert_resource(Materials(m));
        self
    }

    /// Use this contact law instead of the paper's.
    pub fn contact_law(&mut self, law: crate::laws::ContactLaw) -> &mut Self {
        self.world.insert_resource(law);
        self
    }

    /// Append a plugin.
    pub fn add_plugin(&mut self, p: impl Plugin) -> &mut Self {
        self.plugins.push(Box::new(p));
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

    /// Add systems to the step schedule (give each a set, e.g. `.in_set(ForceSystems::Modify)`).
    /// A simulation with systems added here runs the reference pipeline, whose components
    /// are exact in every step (see [`crate::engine`]).
    pub fn add_systems<M>(&mut self, systems: impl IntoScheduleConfigs<ScheduleSystem, M>) -> &mut Self {
        self.schedule.add_systems(systems);
        self.user_systems = true;
        self
    }

    /// Choose the implementation of the step ([`Pipeline::Auto`] by default).
    pub fn pipeline(&mut self, p: Pipeline) -> &mut Self {
        self.pipeline = p;
        self
    }

    /// Whether the fast engine can run this simulation's step: [`Pipeline::Auto`], the
    /// default step plugins, the paper's law, no user systems, only plugins that run at
    /// synchronisation points, and a period at least twice the list's reach.
    fn engine_suits(&mut self, plugins: &[Box<dyn Plugin>]) -> bool {
        if self.pipeline != Pipeline::Auto || self.user_systems {
            return false;
        }
        let steps = step_plugin_types();
        let ids: Vec<TypeId> = plugins.iter().map(|p| (**p).type_id()).collect();
        let all_steps = steps.iter().all(|t| ids.iter().filter(|i| *i == t).count() == 1);
        let others_sync =
            plugins.iter().filter(|p| !steps.contains(&(***p).type_id())).all(|p| p.runs_at_sync_points());
        let law_default = self.world.get_resource::<crate::laws::ContactLaw>().is_none_or(|l| {
            (l.normal.name(), l.tangential.name(), l.damping.name()) == ("area", "coulomb_spring", "viscous")
        });
        all_steps && others_sync && law_default && crate::engine::fits_period(&mut self.world, &self.params)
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

    /// Install the plugins, derive Δt, and check the schedule.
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
        let plugins = std::mem::take(&mut self.plugins);
        let fast = self.engine_suits(&plugins);
        let steps = step_plugin_types();
        for plugin in &plugins {
            if !(fast && steps.contains(&(**plugin).type_id())) {
                plugin.build(&mut self);
            }
        }
        if fast {
            crate::engine::EnginePlugin.build(&mut self);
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
        let threads = if self.params.threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            self.params.threads
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| BuildError::Parameter(format!("thread pool: {e}")))?;
        Ok(Simulation { world: self.world, schedule: self.schedule, pool, threads, fast })
    }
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
    /// The step schedule.
    pub schedule: Schedule,
    pool: rayon::ThreadPool,
    threads: usize,
    fast: bool,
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

    /// Which implementation runs the step: `"engine"` (fast) or `"reference"`.
    pub fn pipeline_name(&self) -> &'static str {
        if self.fast { "engine" } else { "reference" }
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
