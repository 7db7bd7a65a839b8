//! The step's engine: dense state behind the stages of every time step (predict, the pair
//! loop, the sums, walls, correct), with a neighbour list and persistent contacts.
//!
//! The ECS stays the model users see and the source of truth between calls: grains, walls
//! and contacts are entities with their components. The [`Engine`] resource pulls their
//! state at the start of every [`Simulation::run`](crate::simulation::Simulation::run) and
//! writes it back — components, [`GrainTable`](crate::tables::GrainTable), contact entities,
//! [`ForceAccumulator`](crate::tables::ForceAccumulator) — in every step where something
//! reads it: a measurement step ([`MeasureEvery`](crate::measure::MeasureEvery)), a step of a
//! cadence registered with [`SimulationBuilder::at`](crate::simulation::SimulationBuilder::at),
//! and the last step of each `run`. In between, the components hold the state of the last
//! synchronisation; the step's own systems and a user's per-step systems work on the
//! engine's views ([`views`]) and hooks ([`hooks`]).
//!
//! The stages are systems in the set ladder of [`crate::schedule`] (added by the default
//! step plugin, `systems/plugins.rs`); each is a method here:
//!
//! | stage | set | method |
//! |---|---|---|
//! | read the ECS (first step of a `run`), walls and grains predicted and wrapped, list rebuilt on drift | `StepSet::Predict` | [`Engine::predict_stage`] |
//! | detection, contact law, pair hooks, per pair | `ForceSystems::Contact` | [`Engine::pair_stage`] |
//! | contact sums (pair-id order), gravity, background damping | `ForceSystems::Accumulate` | [`Engine::accumulate_stage`] |
//! | wall sums | `ForceSystems::Wall` | [`Engine::wall_sum_stage`] |
//! | stress servos | `ForceSystems::Servo` | [`Engine::servo_stage`] |
//! | free grains corrected, finite check | `CorrectSystems::Grains` | [`Engine::correct_stage`] |
//! | walls' equations of motion | `CorrectSystems::Walls` | [`Engine::wall_correct_stage`] |
//! | the ECS written back (synchronisation steps) | `CorrectSystems::Sync` | [`Engine::sync_stage`] |
//!
//! **The same numbers whatever the bookkeeping.** Every per-pair and per-grain result is a
//! function of the current state alone, written to its own slot, and every sum runs in a
//! fixed order (a grain's contact forces in pair-id order; float tallies per fixed chunk,
//! the chunks in order), so the result is bit-identical at any thread count, for any skin,
//! and wherever the synchronisations fall.

mod bodies;
mod disjoint;
pub mod gear;
pub mod hooks;
mod memory;
mod neighbours;
mod pairs;
mod sync;
pub mod views;
mod walls;

use bevy_ecs::prelude::*;
use glam::DVec2;
use rayon::prelude::*;

pub use bodies::{Body, FREE};
use disjoint::DisjointSlice;
pub use hooks::{ContactMut, ContactPower, PairHook, PairHooks};
pub(crate) use neighbours::Strategy;
pub use neighbours::{
    AllPairs, CellList, LARGE_RADIUS_FACTOR, ListedPair, NeighbourGrains, NeighbourStrategy, PairSink,
};
pub use pairs::{AREA_FLOOR_FRACTION, Pair, PairForce, PairOutcome, PairRecord, contact_geometry};
pub use walls::{WallState, advance_wall};

use crate::laws::ContactModel;
use crate::params::{Clock, IntegratorKind, Material, PeriodicX};

/// Skin of the neighbour list as a fraction of the median bounding radius.
pub const DEFAULT_SKIN_FRACTION: f64 = 0.1;

/// Grains per parallel chunk.
const GRAIN_CHUNK: usize = 128;
/// Pairs per parallel chunk.
const PAIR_CHUNK: usize = 256;

/// The engine's state (see the module documentation).
#[derive(Resource, Default)]
pub struct Engine {
    /// Skin of the neighbour list as a fraction of the median bounding radius.
    pub skin_fraction: f64,
    /// Neighbour-list builds so far.
    pub rebuilds: u64,
    /// Wall-clock seconds spent so far in each phase of the step: predict and place,
    /// list builds, pairs (detection and law), gather and correct, writing the ECS, reading it.
    pub phase_seconds: [f64; 6],
    /// Pair detections so far by outcome ([`PairOutcome`]): skipped, circles apart, clipped
    /// apart, contact (detected), contact without contact line, contact from kept crossings.
    pub pair_outcomes: [u64; 6],
    /// Skip separated pairs while their gap cannot have closed (default on; the result is
    /// the same either way, which a test checks).
    pub skip_separated: bool,
    /// Keep a contact's crossing edges while they must hold (default on; the result is the
    /// same either way, which a test checks).
    pub reuse_crossings: bool,
    pub(crate) ready: bool,
    pub(crate) pull_next: bool,
    pub(crate) sync_at: Option<u64>,
    pub(crate) entities: Vec<Entity>,
    pub(crate) ids: Vec<u32>,
    pub(crate) shapes: Vec<std::sync::Arc<crate::geometry::Polygon>>,
    pub(crate) bodies: Vec<Body>,
    pub(crate) body_vertices: Vec<DVec2>,
    pub(crate) vertices: Vec<DVec2>,
    pub(crate) ranges: Vec<(u32, u32)>,
    pub(crate) walls: Vec<WallState>,
    pub(crate) pairs: Vec<Pair>,
    pub(crate) pair_forces: Vec<PairForce>,
    /// Each pair's geometry and force at a synchronisation step, for the ECS (empty between
    /// synchronisations).
    pub(crate) records: Vec<PairRecord>,
    pub(crate) incidence_fill: Vec<u32>,
    pub(crate) listed: Vec<ListedPair>,
    pub(crate) neighbours: neighbours::Strategy,
    pub(crate) radii: Vec<f64>,
    pub(crate) incidence_start: Vec<u32>,
    pub(crate) incidence: Vec<u32>,
    pub(crate) x_ref: Vec<DVec2>,
    pub(crate) skin: f64,
    pub(crate) list_valid: bool,
    pub(crate) materials: Vec<Material>,
    pub(crate) material_count: usize,
    pub(crate) integrator: IntegratorKind,
    pub(crate) gravity: DVec2,
    pub(crate) background_damping: f64,
    pub(crate) periodic: Option<PeriodicX>,
    pub(crate) dt: f64,
    pub(crate) to_despawn: Vec<(Entity, u64)>,
    pub(crate) pending_contacts: Vec<(u64, Entity, f64)>,
    pub(crate) contacts_pending: bool,
    pub(crate) queries: Option<sync::Queries>,
    pub(crate) slot_of: std::collections::HashMap<Entity, u32>,
    /// Whether this step synchronises with the ECS (set by the predictor).
    pub(crate) due: bool,
    /// Contacts without a contact line found by this step's pair loop.
    pub(crate) contained: u64,
    /// Whether the energy balance's terms are summed (an `EnergyLedger` exists).
    pub(crate) tally_power: bool,
    /// This step's contact power terms (with `tally_power`).
    pub(crate) contact_power: ContactPower,
    /// This step's background-damping power `Σ ν_b (m v² + I ω²)` over free grains, W/m.
    pub(crate) background_power: f64,
    pub(crate) chunk_results: Vec<([u64; 6], ContactPower)>,
    pub(crate) chunk_sums: Vec<f64>,
}

impl Engine {
    /// An engine with the default skin.
    pub fn new() -> Self {
        Self { skin_fraction: DEFAULT_SKIN_FRACTION, skip_separated: true, reuse_crossings: true, ..Default::default() }
    }

    /// Read the ECS at the next step and write it back at step `last` (the last step of a
    /// `run` call).
    pub fn request(&mut self, last: u64) {
        self.pull_next = true;
        self.sync_at = Some(last);
    }

    /// Choose which pairs the neighbour-list builds test ([`NeighbourStrategy`]; default
    /// [`CellList`]). Any strategy that offers every pair within reach gives the same bits.
    pub fn set_neighbour_strategy(&mut self, strategy: impl NeighbourStrategy) {
        self.neighbours = neighbours::Strategy(Box::new(strategy));
        self.list_valid = false;
    }

    /// Listed pairs (for benchmarks and tests).
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    fn sync_due(&self, world: &World, step: u64) -> bool {
        let due = |k: u64| k > 0 && (step + 1).is_multiple_of(k);
        self.sync_at == Some(step)
            || world.get_resource::<crate::measure::MeasureEvery>().is_some_and(|m| due(m.0))
            || world.get_resource::<crate::schedule::SyncCadences>().is_some_and(|s| s.0.iter().any(|k| due(*k)))
    }

    /// Predict stage: read the ECS when a `run` starts, move the walls and grains, wrap them,
    /// rebuild the neighbour list when a grain has drifted half the skin; at a
    /// synchronisation step, the predicted state into [`GrainTable`](crate::tables::GrainTable).
    pub fn predict_stage(&mut self, world: &mut World) {
        if self.pull_next || !self.ready {
            let mut read = PhaseClock::start();
            self.pull(world);
            self.pull_next = false;
            read.lap(&mut self.phase_seconds[5]);
        }
        let clock = *world.resource::<Clock>();
        self.due = self.sync_due(world, clock.step);
        let mut clock_phase = PhaseClock::start();
        let dt = self.dt;
        for w in &mut self.walls {
            advance_wall(&mut w.wall, dt);
        }
        let max_drift2 = self.predict_and_place();
        clock_phase.lap(&mut self.phase_seconds[0]);
        if !self.list_valid || max_drift2 > (0.5 * self.skin).powi(2) {
            self.rebuild_list();
        }
        if self.contacts_pending {
            self.merge_pending_contacts();
        }
        if self.due {
            self.fill_grain_table(world);
        }
        clock_phase.lap(&mut self.phase_seconds[1]);
    }

    /// Pair stage: overlap, contact law and pair hooks of every listed pair.
    pub fn pair_stage<L: ContactModel>(&mut self, law: &L, hooks: &PairHooks) {
        let mut clock = PhaseClock::start();
        let ctx = pairs::PairContext {
            law,
            hooks: &hooks.0,
            power: self.tally_power,
            ids: &self.ids,
            bodies: &self.bodies,
            vertices: &self.vertices,
            ranges: &self.ranges,
            materials: &self.materials,
            period: self.periodic.map_or(0.0, |p| p.width),
            dt: self.dt,
            skip_separated: self.skip_separated,
            reuse_crossings: self.reuse_crossings,
            penetration: self.due || law.uses_penetration(),
        };
        self.pair_forces.resize(self.pairs.len(), PairForce::default());
        let record = self.due;
        if record {
            self.records.clear();
            self.records.resize(self.pairs.len(), PairRecord::default());
        }
        let records = DisjointSlice::new(&mut self.records);
        self.pairs
            .par_chunks_mut(PAIR_CHUNK)
            .zip(self.pair_forces.par_chunks_mut(PAIR_CHUNK))
            .enumerate()
            .map(|(c, (chunk, out))| {
                let (mut n, mut power) = ([0u64; 6], ContactPower::default());
                if record {
                    // SAFETY: each chunk of pairs has its own range of records.
                    let rec = unsafe { records.range(c * PAIR_CHUNK, c * PAIR_CHUNK + chunk.len()) };
                    for ((p, o), r) in chunk.iter_mut().zip(out).zip(rec) {
                        n[pairs::evaluate(p, o, Some(r), &ctx, &mut power) as usize] += 1;
                    }
                } else {
                    for (p, o) in chunk.iter_mut().zip(out) {
                        n[pairs::evaluate(p, o, None, &ctx, &mut power) as usize] += 1;
                    }
                }
                (n, power)
            })
            .collect_into_vec(&mut self.chunk_results);
        // Partial sums in chunk order: the same bits at any thread count.
        self.contact_power = ContactPower::default();
        let mut counts = [0u64; 6];
        for (n, power) in &self.chunk_results {
            self.contact_power.merge(power);
            (0..6).for_each(|k| counts[k] += n[k]);
        }
        for (total, n) in self.pair_outcomes.iter_mut().zip(counts) {
            *total += n;
        }
        self.contained = counts[pairs::PairOutcome::Contained as usize];
        clock.lap(&mut self.phase_seconds[2]);
    }

    /// Accumulate stage: each grain's contact forces summed in pair-id order, then its body
    /// forces (gravity `m g`, background damping `−m ν_b v`, `−I ν_b ω`; free grains only)
    /// into its force and torque.
    pub fn accumulate_stage(&mut self) {
        let mut clock = PhaseClock::start();
        let (g, nb, tally) = (self.gravity, self.background_damping, self.tally_power);
        let body_forces = g != DVec2::ZERO || nb != 0.0;
        let pairs = &self.pair_forces;
        let start = &self.incidence_start;
        let incidence = &self.incidence;
        self.bodies
            .par_chunks_mut(GRAIN_CHUNK)
            .enumerate()
            .map(|(c, chunk)| {
                let mut background = 0.0;
                for (k, b) in chunk.iter_mut().enumerate() {
                    let slot = c * GRAIN_CHUNK + k;
                    let (mut f, mut t) = (DVec2::ZERO, 0.0);
                    for &e in &incidence[start[slot] as usize..start[slot + 1] as usize] {
                        let (fe, te) = pairs[(e >> 1) as usize].ends[(e & 1) as usize];
                        f += fe;
                        t += te;
                    }
                    b.contact_force = f;
                    b.contact_torque = t;
                    if b.wall == FREE {
                        let (mut fb, mut tb) = (DVec2::ZERO, 0.0);
                        if body_forces {
                            fb += b.mass * (g - nb * b.v);
                            tb -= b.inertia * nb * b.w;
                        }
                        if tally {
                            background += nb * (b.mass * b.v.length_squared() + b.inertia * b.w * b.w);
                        }
                        b.force = fb + f;
                        b.torque = tb + t;
                    } else {
                        b.force = f;
                        b.torque = t;
                    }
                }
                background
            })
            .collect_into_vec(&mut self.chunk_sums);
        self.background_power = self.chunk_sums.iter().sum();
        clock.lap(&mut self.phase_seconds[3]);
    }

    /// Wall-sum stage: every wall's force, the sum of its members' (in id order).
    pub fn wall_sum_stage(&mut self) {
        walls::sum_forces(&mut self.walls, &self.bodies);
    }

    /// Servo stage: the applied force of every stress-servoed wall axis.
    pub fn servo_stage(&mut self) {
        walls::apply_servos(&mut self.walls, &self.bodies);
    }

    /// Correct stage: the free grains corrected with their forces; returns the contacts
    /// without a contact line and the grains whose state is not finite, this step.
    pub fn correct_stage(&mut self) -> (u64, u64) {
        let mut clock = PhaseClock::start();
        let (kind, dt) = (self.integrator, self.dt);
        let bad = self
            .bodies
            .par_chunks_mut(GRAIN_CHUNK)
            .map(|chunk| {
                let mut bad = 0u64;
                for b in chunk.iter_mut() {
                    if b.wall == FREE {
                        bodies::correct_free(b, kind, dt);
                    }
                    let ok = b.x.is_finite() && b.v.is_finite() && b.angle.is_finite() && b.w.is_finite();
                    bad += (!ok) as u64;
                }
                bad
            })
            .sum();
        clock.lap(&mut self.phase_seconds[3]);
        (std::mem::take(&mut self.contained), bad)
    }

    /// Wall-correct stage: the walls' equations of motion on free axes.
    pub fn wall_correct_stage(&mut self) {
        walls::correct(&mut self.walls, self.dt);
    }

    /// Sync stage: at a synchronisation step, the state into the ECS.
    pub fn sync_stage(&mut self, world: &mut World) {
        if self.due {
            let mut clock = PhaseClock::start();
            let step = world.resource::<Clock>().step;
            self.push(world, step);
            clock.lap(&mut self.phase_seconds[4]);
        }
    }

    /// The contact and background-damping power of this step, W/m (zero unless an energy
    /// ledger is kept).
    pub fn power(&self) -> (ContactPower, f64) {
        (self.contact_power, self.background_power)
    }

    /// Predict every grain, wrap it into the cell, place its vertices; returns the largest
    /// squared displacement since the neighbour list was built, m².
    fn predict_and_place(&mut self) -> f64 {
        let (kind, dt, periodic) = (self.integrator, self.dt, self.periodic);
        let walls = &self.walls;
        let ranges = &self.ranges;
        let body_vertices = &self.body_vertices;
        let x_ref = &self.x_ref;
        let vertices = DisjointSlice::new(&mut self.vertices);
        let period = periodic.map_or(0.0, |p| p.width);
        self.bodies
            .par_chunks_mut(GRAIN_CHUNK)
            .enumerate()
            .map(|(c, chunk)| {
                let mut drift2: f64 = 0.0;
                for (k, b) in chunk.iter_mut().enumerate() {
                    let slot = c * GRAIN_CHUNK + k;
                    if b.wall == FREE {
                        bodies::predict_free(b, kind, dt);
                    } else {
                        walls::member_predict(b, &walls[b.wall as usize].wall, dt);
                    }
                    if let Some(p) = periodic {
                        let (w, n) = p.wrap(b.x.x);
                        if n != 0 {
                            b.x.x = w;
                            b.image += n;
                        }
                    }
                    let (s, co) = b.angle.sin_cos();
                    let (v0, v1) = ranges[slot];
                    // SAFETY: each slot's vertex range is its own; slots are split over chunks.
                    let out = unsafe { vertices.range(v0 as usize, v1 as usize) };
                    for (q, p) in out.iter_mut().zip(&body_vertices[v0 as usize..v1 as usize]) {
                        *q = DVec2::new(co * p.x - s * p.y, s * p.x + co * p.y) + b.x;
                    }
                    let unwrapped = b.x + DVec2::new(b.image as f64 * period, 0.0);
                    // No reference yet (no list built): the list is invalid anyway.
                    let reference = x_ref.get(slot).copied().unwrap_or(DVec2::splat(f64::INFINITY));
                    drift2 = drift2.max((unwrapped - reference).length_squared());
                }
                drift2
            })
            .reduce(|| 0.0, f64::max)
    }

    /// Build the neighbour list for the current positions, carrying contact state over.
    fn rebuild_list(&mut self) {
        neighbours::build_list(
            self.neighbours.0.as_mut(),
            &self.bodies,
            &self.vertices,
            &self.ranges,
            &self.ids,
            self.periodic,
            self.skin,
            &mut self.radii,
            &mut self.listed,
        );
        // The new list is built beside the previous one, which is then freed (a build every
        // few hundred steps; no second list is kept between builds).
        let old = std::mem::replace(&mut self.pairs, Vec::with_capacity(self.listed.len()));
        let next = &mut self.pairs;
        let mut k = 0;
        for l in &self.listed {
            while k < old.len() && old[k].key < l.key {
                if let Some(e) = old[k].entity {
                    self.to_despawn.push((e, old[k].key));
                }
                k += 1;
            }
            let mut p = Pair::new(l.i, l.j, l.periods0, l.key);
            if k < old.len() && old[k].key == l.key {
                let o = &old[k];
                (p.active, p.xi, p.entity) = (o.active, o.xi, o.entity);
                (p.ref_d, p.ref_angles, p.budget, p.crossings) = (o.ref_d, o.ref_angles, o.budget, o.crossings);
                k += 1;
            }
            next.push(p);
        }
        for o in &old[k..] {
            if let Some(e) = o.entity {
                self.to_despawn.push((e, o.key));
            }
        }
        drop(old);
        // The candidates are not needed until the next build.
        self.listed = Vec::new();
        self.set_pair_constants();
        // Force slots start at zero (a slot holds forces only while its pair is in contact).
        self.pair_forces = vec![PairForce::default(); self.pairs.len()];
        // Incidence lists in pair order (pairs are sorted by id, so each grain's contacts
        // are summed in the order of its partners' ids).
        let n = self.bodies.len();
        self.incidence_start.clear();
        self.incidence_start.resize(n + 1, 0);
        for p in &self.pairs {
            self.incidence_start[p.i as usize + 1] += 1;
            self.incidence_start[p.j as usize + 1] += 1;
        }
        for s in 0..n {
            self.incidence_start[s + 1] += self.incidence_start[s];
        }
        self.incidence.clear();
        self.incidence.resize(2 * self.pairs.len(), 0);
        let fill = &mut self.incidence_fill;
        fill.clear();
        fill.extend_from_slice(&self.incidence_start[..n]);
        for (q, p) in self.pairs.iter().enumerate() {
            for (slot, is_j) in [(p.i, 0u32), (p.j, 1u32)] {
                self.incidence[fill[slot as usize] as usize] = ((q as u32) << 1) | is_j;
                fill[slot as usize] += 1;
            }
        }
        let period = self.periodic.map_or(0.0, |p| p.width);
        self.x_ref.clear();
        self.x_ref.extend(self.bodies.iter().map(|b| b.x + DVec2::new(b.image as f64 * period, 0.0)));
        self.list_valid = true;
        self.rebuilds += 1;
    }

    /// Material, effective mass and area floor of every pair.
    fn set_pair_constants(&mut self) {
        let n = self.material_count.max(1);
        for p in &mut self.pairs {
            let (bi, bj) = (&self.bodies[p.i as usize], &self.bodies[p.j as usize]);
            let m = (bi.material as usize).min(n - 1) * n + (bj.material as usize).min(n - 1);
            p.set_constants(bi, bj, m as u32);
        }
    }
}

/// Run condition: the engine writes the ECS in this step (always true without an engine).
pub fn synchronised(engine: Option<Res<Engine>>) -> bool {
    engine.is_none_or(|e| e.due)
}

/// Laps of a stopwatch, added to the phase totals.
struct PhaseClock(std::time::Instant);

impl PhaseClock {
    fn start() -> Self {
        Self(std::time::Instant::now())
    }
    fn lap(&mut self, total: &mut f64) {
        let now = std::time::Instant::now();
        *total += (now - self.0).as_secs_f64();
        self.0 = now;
    }
}

/// The smallest periodic width the neighbour list allows, when the cell is narrower: twice
/// the list's reach (two of the largest grains not counted as large, and the skin), m, so a
/// listed pair keeps the periodic image of its build. `None` when the cell is wide enough.
pub fn narrowest_period(world: &mut World, params: &crate::params::SimParams) -> Option<f64> {
    let p = params.periodic_x?;
    let mut q = world.query::<&crate::components::Shape>();
    let mut radii: Vec<f64> = q.iter(world).map(|s| s.0.bounding_radius()).collect();
    if radii.is_empty() {
        return None;
    }
    let mid = radii.len() / 2;
    let median = *radii.select_nth_unstable_by(mid, |a, b| a.total_cmp(b)).1;
    let limit = neighbours::LARGE_RADIUS_FACTOR * median;
    let r_max = radii.iter().copied().filter(|r| *r <= limit).fold(0.0, f64::max);
    let least = 2.0 * (2.0 * r_max + DEFAULT_SKIN_FRACTION * median);
    (p.width <= least).then_some(least)
}
