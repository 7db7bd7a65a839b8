//! The agitation stage: before the compression, the loose grains fly as a granular gas, so
//! that they change neighbours and the packing forgets the tessellation it was cut from
//! ([`crate::measure::memory`]).
//!
//! The grains of the loose sample go into a closed box of four fixed walls (the box the
//! compression would start from), each with a velocity of magnitude `speed` in a uniformly
//! random direction (drawn from [`Rng::stream`]`(seed, 2)`, the mean momentum removed), and
//! move with **μ = 0, no damping** (normal and tangential damping and the background damping
//! zero: an elastic gas that does not cool). Rotations are **held**: each grain's torque is
//! cancelled in `ForceSystems::Body`, so every grain keeps the orientation the loose sample
//! gave it (H and V keep their alignment; only positions mix). The stage ends at the first
//! check (every 100 steps) at which the root-mean-square displacement of the grains'
//! centroids reaches `displacement` mean diameters; the grains then start the compression
//! from rest at their new places.
//!
//! Units: `displacement` in mean diameters d, `speed` in m/s. The default 1 m/s deforms a
//! head-on contact by about `v √(m/k_n) ≈ 3.5e-3 d` (paper's material), well inside the
//! small-overlap regime, and moves a grain one diameter in about 4500 steps at `t_c/50`.

use glam::DVec2;

use super::params::{CompressError, CompressParams, check};
use super::run::WALL_GAP;
use crate::experiment::wall_box::{Drive, WallBox};
use crate::experiment::{Advance, Ending, Stage};
use crate::prelude::*;
use crate::sample::{LooseSample, Rng};

/// Parameters of the agitation stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Agitation {
    /// Root-mean-square displacement of the centroids at which the gas stops, in mean
    /// diameters d (> 0).
    pub displacement: f64,
    /// Initial speed of every grain, m/s (> 0). Default 1.
    pub speed: f64,
    /// Give up after this many steps. Default 2 000 000.
    pub max_steps: u64,
}

impl Agitation {
    /// Agitation to an rms displacement of `displacement` d at the default speed.
    pub fn to(displacement: f64) -> Self {
        Self { displacement, speed: 1.0, max_steps: 2_000_000 }
    }
}

/// What the agitation did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Agitated {
    /// Steps of the gas.
    pub steps: u64,
    /// Root-mean-square displacement reached, d.
    pub displacement: f64,
    /// Wall time of the stage, s.
    pub wall_time: f64,
}

/// Whether [`hold_rotations`] holds the grains' rotations (a resource; absent: no).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct HoldRotations(pub bool);

/// Torque-free grains while [`HoldRotations`] is on: cancel each free grain's torque, so a
/// grain at rest in rotation keeps its orientation. Runs in `ForceSystems::Body`, after the
/// contact forces.
pub fn hold_rotations(hold: Option<Res<HoldRotations>>, mut engine: ResMut<Engine>) {
    if !hold.is_some_and(|h| h.0) {
        return;
    }
    for mut g in engine.grains_mut().filter(|g| g.is_free()) {
        let t = g.torque();
        g.add_torque(-t);
    }
}

/// Agitate `sample` in place (see the module documentation); `p` gives the material, the
/// time step fraction, the threads and the progress switch, `seed` the velocities.
pub fn agitate(
    sample: &mut LooseSample,
    a: &Agitation,
    p: &CompressParams,
    seed: u64,
) -> Result<Agitated, CompressError> {
    check("agitation.displacement", a.displacement, a.displacement > 0.0, "finite and > 0 (in d)")?;
    check("agitation.speed", a.speed, a.speed > 0.0, "finite and > 0 m/s")?;
    if sample.cells.is_empty() {
        return Err(CompressError::Parameter("the sample has no grains".into()));
    }
    let t0 = std::time::Instant::now();
    let d = sample.mean_diameter;
    let params =
        SimParams { dt_fraction: p.dt_fraction, background_damping: 0.0, threads: p.threads, ..SimParams::default() };
    let mut b = SimulationBuilder::new(params);
    b.materials(vec![Material { friction: 0.0, normal_damping: 0.0, tangential_damping: 0.0, ..p.material }]);
    let mut rng = Rng::stream(seed, 2);
    let n = sample.cells.len();
    let velocities: Vec<DVec2> =
        (0..n).map(|_| a.speed * DVec2::from_angle(std::f64::consts::TAU * rng.uniform())).collect();
    // One areal density for all grains: mass-weighted is area-weighted.
    let areas: Vec<f64> = sample.cells.iter().map(|c| crate::geometry::polygon_area(&c.vertices)).collect();
    let drift = velocities.iter().zip(&areas).map(|(v, a)| *v * *a).sum::<DVec2>() / areas.iter().sum::<f64>();
    let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
    let mut start = Vec::with_capacity(n);
    for (k, c) in sample.cells.iter().enumerate() {
        c.vertices.iter().for_each(|v| {
            lo = lo.min(*v);
            hi = hi.max(*v);
        });
        start.push(crate::geometry::polygon_centroid(&c.vertices));
        let mut spec = GrainSpec::new(c.vertices.clone()).with_velocity(velocities[k] - drift);
        spec.id = Some(k as u32);
        b.spawn_grain(spec);
    }
    let gap = DVec2::splat(WALL_GAP * d);
    WallBox::around(lo - gap, hi + gap)
        .thickness(p.wall_thickness * d)
        .first_id(n as u32)
        .sides(Drive::Velocity(0.0))
        .ends(Drive::Velocity(0.0))
        .spawn(&mut b);
    b.world.insert_resource(HoldRotations(true));
    b.add_systems(hold_rotations.in_set(ForceSystems::Body));
    let mut sim = b.build().map_err(CompressError::Build)?;

    let rms = |sim: &mut Simulation| {
        let mut q = sim.world.query_filtered::<(&ParticleId, &Position), Without<WallMember>>();
        let sum: f64 = q.iter(&sim.world).map(|(id, x)| x.0.distance_squared(start[id.0 as usize])).sum();
        (sum / n as f64).sqrt() / d
    };
    let mut stage = Stage::new("agitate").check_every(100).max_steps(a.max_steps).progress(p.progress, n);
    let reached = loop {
        match stage.advance(&mut sim) {
            Advance::Check(_) => {
                let r = rms(&mut sim);
                if let Some(end) = stage.checked(&mut sim, &format!("rms displacement {r:.3} d")) {
                    let diag = sim.diagnostics();
                    return Err(CompressError::Failure {
                        step: diag.first_failure_step.unwrap_or(end.steps),
                        what: format!("agitation: {:?}", end.ending),
                    });
                }
                if r >= a.displacement {
                    stage.reached();
                    break r;
                }
            }
            Advance::Ended(end) => {
                return Err(match end.ending {
                    Ending::Interrupted(signal) => CompressError::Interrupted { steps: end.steps, signal },
                    _ => CompressError::Parameter(format!(
                        "agitation: the rms displacement stayed at {:.3} d after {} steps (max_steps), short of {} d",
                        rms(&mut sim),
                        end.steps,
                        a.displacement
                    )),
                });
            }
        }
    };
    let mut q = sim.world.query_filtered::<(&ParticleId, &Position, &Angle), Without<WallMember>>();
    for (id, x, angle) in q.iter(&sim.world) {
        let k = id.0 as usize;
        let rot = DVec2::from_angle(angle.0);
        for v in &mut sample.cells[k].vertices {
            *v = x.0 + rot.rotate(*v - start[k]);
        }
    }
    Ok(Agitated { steps: stage.steps(), displacement: reached, wall_time: t0.elapsed().as_secs_f64() })
}
