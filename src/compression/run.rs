//! Isotropic compression of a loose sample by four rigid walls to a target pressure.
//!
//! Step 4 of the pipeline in [`super`]: the grains of a [`LooseSample`] go into a box of
//! four walls ([`crate::experiment::WallBox`], damped as in [`super::damping`]) a gap of [`WALL_GAP`] · d outside their bounding box;
//! every wall is pushed inwards by `p L` (`p` the target pressure, N/m; `L` the current
//! length of its side) with interparticle friction **μ = 0** (paper); walls and grains share
//! the material. When the stop criterion holds, friction is set back to the experiment's μ
//! in the returned simulation and in the packing's material.
//!
//! # Parameters and why
//! * Contact law and material: the paper's (k_n = 1.6e8 N/m, ν_n = 4000 s⁻¹,
//!   k_t/k_n = ν_t/ν_n = 1/3, μ = 0.5 for the experiment), density 2500 kg/m².
//! * Target pressure `p` = 1.6e5 N/m: `p/k_n = 1e-3`, the paper's regime of small deformations.
//! * Wall speed `v_w` = 0.5 m/s ([`super::damping`]): the terminal speed of a wall that
//!   touches nothing. `v_w / √(k_n/ρ) = 2e-3`, so an impact at `v_w` deforms a contact by
//!   about `v_w √(m/k_n) ≈ 2e-3 d`, comparable to the final static overlap `p d / k_n`.
//! * Wall mass `M = m_grains / √N` (about one row of grains along a side), each wall.
//!   With the wall damping the wall–packing mode is overdamped, so `M` matters little.
//! * Two phases:
//!   - **approach**: background damping `ν_b` = 2000 s⁻¹ (force `−m ν_b v`, torque
//!     `−I ν_b ω`; `ν_b t_c ≈ 0.015` for the mean grain), light so that the walls sweep the
//!     loose grains together quickly; per-wall damping of the walls (each approaches at
//!     most at `v_w`);
//!   - **settling**, from the first check at which every wall feels at least
//!     `settle_fraction` (1/2) of the target pressure (the grains then form a jammed
//!     network from wall to wall; the approach damping alone cannot hold a wall at half
//!     the pressure): the background damping stays (it damps the slow deviatoric
//!     wall–packing mode), **affine damping** at 1e5 s⁻¹ is added
//!     ([`super::damping::affine_damping`]: the grains' velocity relative to the
//!     homogeneous deformation of the box is damped, so the remaining compaction is not
//!     dragged; `ν/ω ≈ 0.25` with `ω = √(k_n/m)` of the mean grain, contacts stay
//!     underdamped), and the walls switch to volumetric damping (no deviatoric stress
//!     from the servo; [`super::damping::WallDamping`]).
//!
//!   Why so strong: with μ = 0 the area law is **not conservative** for sliding along a
//!   face contact whose ends lie on different grains (the point of application moves with
//!   the overlap, so the torque depends on the sliding distance while the tangential force
//!   is zero: a curl of order `f_n/2`). In a dense frictionless packing that drives
//!   self-sustained agitation (flutter): with `ν_b` = 2000 s⁻¹, 144 grains at
//!   `p/k_n = 1e-3` kept a kinetic energy of about 1e-3 `p d²` per grain (velocities
//!   ≈ 0.5 m/s, wall pressures ±30 %) for 3 million steps, with fixed or servo walls, Gear
//!   or Verlet, at `t_c/50` or `t_c/200`; `ν_b` = 2e4 s⁻¹ left 1e-4, rotational damping
//!   alone (1e5 s⁻¹) 2e-6, while `ν_b` = 1e5 s⁻¹ brought it below 1e-8 within about
//!   3e4 steps. Plain background damping that strong, however, drags the last compaction
//!   of a large packing (1500 grains crept at 6 % below the target pressure for 4e4
//!   steps), hence the affine form. Both vanish at rest, so the final static state does
//!   not depend on them, only the path there.
//! * **Affine approach** ([`CompressParams::affine_approach`], off by default): for a very
//!   loose sample (randomly turned elongated grains need a spread `f ≈ 5`, so the walls
//!   sweep a gas 27 times the final area, about 2.5 million steps at `v_w`), the box first
//!   closes at the strain rate `ε̇ = v_w / (f d)` with the grains carried along: grains and
//!   walls start in the homogeneous contraction `v = −ε̇ (x − centre)`, the walls' terminal
//!   speeds are `ε̇ E_k / 2` ([`super::damping::CompressionServo::strain_rate`]) and the
//!   background damping `ν_b` acts relative to that flow (affine damping at `ν_b`) instead
//!   of relative to rest. Neighbours at the loose spacing `f d` then approach at `v_w`, the
//!   impact speed of the walls in the plain approach, and closer ones slower. At the first
//!   check where the box's solid fraction reaches [`super::params::AFFINE_UNTIL`] (0.6,
//!   well below jamming, ≈ 0.85) or the packing jams, the walls sweep on as in the plain
//!   approach from there. The grains keep more of their lattice neighbours than when the
//!   walls sweep them together (`docs/validation.md`).
//! * Rotations: free, unless [`CompressParams::hold_rotations`] holds them (torques
//!   cancelled) during the approach, to keep the alignment of elongated grains that start
//!   from a mixed loose state ([`mod@super::agitate`]); they are free while the packing settles.
//! * Time step: `t_c/50` of the stiffest pair (the simulation default).
//!
//! # Stop criterion ([`StopCriterion`])
//! Every `check_every` steps: (a) every wall's pressure within `pressure_tolerance` (1 %) of
//! `p`, and (b) the kinetic energy per grain below `kinetic_tolerance` · `p d²`
//! (default 1e-6: about 1e-3 of the elastic energy per grain, `≈ z/4 · p/k_n · p d²
//! ≈ 1e-3 p d²`; mean grain speed ≈ 1 cm/s, dynamic stress `ρ v²/p ≈ 1e-6`). 144 grains
//! settle below 1e-8, but 1500 grains kept a floor of 2–3e-7 for 2e5 steps after their box
//! and wall pressures had stopped changing (residual flutter), so 1e-8 would never stop.
//! Both must hold at `consecutive` (5) checks in a row.
//!
//! **Frictional relaxation.** A frictionless packing can hold every wall pressure within
//! 0.1 % of `p` while its kinetic energy stays at 2e-5 – 1.5e-4 `p d²` per grain for good
//! (300 grains, 20 × 15 d, seed 2: more than 2.7e5 steps; that is 2–15 % of the elastic
//! energy, the self-sustained agitation described above), so (b) is never met. When the
//! pressures have been within tolerance for `relax_after` (40) consecutive checks without
//! (b), the packing is mechanically settled, the agitation is the μ = 0 law's and not the
//! packing's: friction is switched to the experiment's μ (which stops the sliding that
//! feeds the agitation; the walls keep the pressure at `p`) and the compression goes on
//! until (a) and (b) hold. The record says so ([`Compressed::relaxed_from`]); the
//! structure compressed is still the frictionless one (the pressures were already at `p`).
//! After `max_steps` without the criterion, [`CompressError::NotConverged`] reports the
//! last state.

use glam::DVec2;

use super::agitate::{HoldRotations, hold_rotations};
use super::damping::{AffineDamping, CompressionServo, WallDamping, affine_damping, box_servo_speeds};
use super::params::check;
pub use super::params::{AFFINE_UNTIL, CompressError, CompressParams, StopCriterion};
use crate::experiment::wall_box::{BoxState, BoxWalls, Drive, INWARD, WALL_NAMES, WallBox};
use crate::experiment::{Advance, Ending, Stage};
use crate::measure::TessellationNeighbours;
use crate::prelude::*;
use crate::sample::LooseSample;

/// Gap between the loose grains' bounding box and the walls' inner faces, in d.
pub const WALL_GAP: f64 = 0.1;

/// A compressed sample: the simulation at the end (friction restored to μ) and its record.
pub struct Compressed {
    /// The compression simulation, stopped; `Materials` now hold the experiment's μ.
    pub sim: Simulation,
    /// The last box state (faces, wall pressures).
    pub state: BoxState,
    /// Steps run.
    pub steps: u64,
    /// Step at which the settling phase began.
    pub settling_from: u64,
    /// Kinetic energy per grain over `p d²` at the end.
    pub kinetic: f64,
    /// Wall time of the compression, s.
    pub wall_time: f64,
    /// Rotation applied before compression (HR / VR), rad, by grain id.
    pub initial_angles: Vec<f64>,
    /// Number of free grains (ids `0..grains`).
    pub grains: usize,
    /// Step at which the frictional relaxation began (`None`: the frictionless packing met
    /// the criterion by itself).
    pub relaxed_from: Option<u64>,
    /// Step at which an affine approach ended (`None`: none was asked for).
    pub affine_until: Option<u64>,
    /// Elastic energy of the normal springs per grain over `p d²` at the end
    /// (`Σ_c ½ k_n δ_c² / (N p d²)`).
    pub elastic: f64,
}

/// Build the compression simulation of `sample` (walls, μ = 0, damping), not yet run.
pub fn compression_simulation(sample: &LooseSample, p: &CompressParams) -> Result<Simulation, CompressError> {
    check("pressure", p.pressure, p.pressure > 0.0, "finite and > 0 N/m")?;
    check("wall_speed", p.wall_speed, p.wall_speed > 0.0, "finite and > 0 m/s")?;
    check("wall_thickness", p.wall_thickness, p.wall_thickness > 0.0, "finite and > 0 (in d)")?;
    check("background_damping", p.background_damping, p.background_damping >= 0.0, "finite and >= 0 s^-1")?;
    check("settle_damping", p.settle_damping, p.settle_damping >= 0.0, "finite and >= 0 s^-1")?;
    check("settle_fraction", p.settle_fraction, p.settle_fraction > 0.0 && p.settle_fraction <= 1.0, "in (0, 1]")?;
    check("friction", p.material.friction, p.material.friction >= 0.0, "finite and >= 0")?;
    if let Some(m) = p.wall_mass {
        check("wall_mass", m, m > 0.0, "finite and > 0 kg")?;
    }
    if sample.cells.is_empty() {
        return Err(CompressError::Parameter("the sample has no grains".into()));
    }
    let d = sample.mean_diameter;
    // Affine approach: strain rate v_w/(f d), the background damping replaced by the affine.
    let rate = if p.affine_approach { p.wall_speed / (sample.spread * d) } else { 0.0 };
    let params = SimParams {
        dt_fraction: p.dt_fraction,
        background_damping: if rate > 0.0 { 0.0 } else { p.background_damping },
        threads: p.threads,
        ..SimParams::default()
    };
    let mut b = SimulationBuilder::new(params);
    b.materials(vec![Material { friction: 0.0, ..p.material }]);
    let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
    let mut grains = Vec::with_capacity(sample.cells.len());
    for (k, c) in sample.cells.iter().enumerate() {
        c.vertices.iter().for_each(|v| {
            lo = lo.min(*v);
            hi = hi.max(*v);
        });
        let mut spec = GrainSpec::new(c.vertices.clone());
        spec.id = Some(k as u32);
        grains.push(b.spawn_grain(spec));
    }
    let n = sample.cells.len();
    let mass = p.wall_mass.unwrap_or(p.material.density * sample.solid_area / (n as f64).sqrt());
    let gap = DVec2::splat(WALL_GAP * d);
    let t = p.wall_thickness * d;
    let walls = WallBox::around(lo - gap, hi + gap)
        .thickness(t)
        .mass(mass)
        .first_id(n as u32)
        .sides(Drive::Stress { sigma: p.pressure, relax_speed: p.wall_speed })
        .ends(Drive::Stress { sigma: p.pressure, relax_speed: p.wall_speed })
        .spawn(&mut b);
    if rate > 0.0 {
        // Grains and walls start in the homogeneous contraction v = −ε̇ (x − centre).
        let centre = 0.5 * (lo + hi);
        for e in grains {
            let x = b.world.get::<Position>(e).expect("grain").0;
            b.world.get_mut::<Velocity>(e).expect("grain").0 = -rate * (x - centre);
        }
        let extent = hi - lo + 2.0 * gap;
        for (k, e) in walls.walls().into_iter().enumerate() {
            let e_k = if k < 2 { extent.x } else { extent.y };
            b.world.get_mut::<Wall>(e).expect("wall").velocity = 0.5 * rate * e_k * INWARD[k];
        }
    }
    b.world.insert_resource(CompressionServo {
        wall_speed: p.wall_speed,
        damping: WallDamping::PerWall,
        strain_rate: rate,
    });
    b.world.insert_resource(AffineDamping(if rate > 0.0 { p.background_damping } else { 0.0 }));
    b.world.insert_resource(TessellationNeighbours::new(sample.neighbours.iter().map(|&[a, b]| [a as u64, b as u64])));
    b.add_systems(box_servo_speeds.in_set(ForceSystems::Control));
    b.add_systems(affine_damping.in_set(ForceSystems::Body));
    b.world.insert_resource(HoldRotations(p.hold_rotations));
    b.add_systems(hold_rotations.after(affine_damping).in_set(ForceSystems::Body));
    b.build().map_err(CompressError::Build)
}

/// Compress `sample` (see the module documentation for the method and the criterion).
pub fn compress(sample: &LooseSample, p: &CompressParams) -> Result<Compressed, CompressError> {
    let s = p.stop;
    if s.check_every == 0 || s.consecutive == 0 {
        return Err(CompressError::Parameter("stop.check_every and stop.consecutive must be >= 1".into()));
    }
    check("stop.pressure_tolerance", s.pressure_tolerance, s.pressure_tolerance > 0.0, "finite and > 0")?;
    check("stop.kinetic_tolerance", s.kinetic_tolerance, s.kinetic_tolerance > 0.0, "finite and > 0")?;
    let start = std::time::Instant::now();
    let mut sim = compression_simulation(sample, p)?;
    let n = sample.cells.len();
    let d = sample.mean_diameter;
    let ke_unit = n as f64 * p.pressure * d * d;
    let walls = *sim.world.resource::<BoxWalls>();
    let mut passed = 0;
    let mut pressure_held = 0u32;
    let mut relaxed_from = None;
    let mut settling_from = None;
    let mut affine_until = None;
    // The criterion is looked at after every whole chunk of `check_every` steps, up to the
    // first multiple of it at or beyond `max_steps`.
    let budget = s.max_steps.div_ceil(s.check_every) * s.check_every;
    let mut stage = Stage::new("compress").check_every(s.check_every).max_steps(budget).progress(p.progress, n);
    let (state, kinetic) = loop {
        let step = match stage.advance(&mut sim) {
            Advance::Check(step) => step,
            Advance::Ended(end) => {
                let state = walls.state(&sim.world);
                let kinetic = sim.kinetic_energy() / ke_unit;
                return Err(match end.ending {
                    Ending::Interrupted(signal) => CompressError::Interrupted { steps: end.steps, signal },
                    _ => CompressError::NotConverged {
                        steps: end.steps,
                        relative_pressures: state.pressures.map(|q| q / p.pressure),
                        kinetic,
                    },
                });
            }
        };
        let state = walls.state(&sim.world);
        let kinetic = sim.kinetic_energy() / ke_unit;
        if let Some(end) = stage.checked(&mut sim, &status(&state, p.pressure, kinetic)) {
            let diag = sim.diagnostics();
            let what = match end.ending {
                Ending::Failed(_) => {
                    format!(
                        "{} contained contacts, {} non-finite grains",
                        diag.contained_contacts, diag.non_finite_grains
                    )
                }
                other => format!("{other:?}"),
            };
            return Err(CompressError::Failure { step: diag.first_failure_step.unwrap_or(step), what });
        }
        let jammed = state.pressures.iter().all(|q| *q >= p.settle_fraction * p.pressure);
        let servo = *sim.world.resource::<CompressionServo>();
        if servo.strain_rate > 0.0 && (jammed || sample.solid_area >= AFFINE_UNTIL * state.area()) {
            affine_until = Some(step);
            sim.world.resource_mut::<CompressionServo>().strain_rate = 0.0;
            sim.world.insert_resource(AffineDamping(0.0));
            sim.world.resource_mut::<SimParams>().background_damping = p.background_damping;
            note(
                p.progress,
                &format!(
                    "compress: step {step}: solid fraction {:.3}; the affine approach ends, the walls sweep on",
                    sample.solid_area / state.area()
                ),
            );
        }
        if settling_from.is_none() && jammed {
            settling_from = Some(step);
            sim.world.insert_resource(AffineDamping(p.settle_damping));
            sim.world.resource_mut::<CompressionServo>().damping = WallDamping::Volumetric;
            sim.world.insert_resource(HoldRotations(false));
            note(
                p.progress,
                &format!(
                    "compress: step {step}: jammed (every wall at >= {} p); settling with affine damping {} s^-1",
                    p.settle_fraction, p.settle_damping
                ),
            );
        }
        let pressure_ok = settling_from.is_some() && state.worst_relative_error(p.pressure) <= s.pressure_tolerance;
        let ok = pressure_ok && kinetic <= s.kinetic_tolerance;
        passed = if ok { passed + 1 } else { 0 };
        pressure_held = if pressure_ok && !ok { pressure_held + 1 } else { 0 };
        if relaxed_from.is_none() && s.relax_after > 0 && pressure_held >= s.relax_after {
            relaxed_from = Some(step);
            set_friction(&mut sim, p.material.friction);
            note(
                p.progress,
                &format!(
                    "compress: step {step}: pressures within {} of p for {} checks, E_kin/(N p d²) {kinetic:.2e}; \
                 relaxing with friction μ = {}",
                    s.pressure_tolerance, s.relax_after, p.material.friction
                ),
            );
        }
        if passed >= s.consecutive {
            stage.reached();
            break (state, kinetic);
        }
    };
    let steps = stage.steps();
    set_friction(&mut sim, p.material.friction);
    let elastic = elastic_energy(&mut sim, p.material.normal_stiffness) / ke_unit;
    note(p.progress, &format!("compress: converged after {steps} steps: {}", status(&state, p.pressure, kinetic)));
    Ok(Compressed {
        relaxed_from,
        affine_until,
        elastic,
        sim,
        state,
        steps,
        settling_from: settling_from.unwrap_or(steps),
        kinetic,
        wall_time: start.elapsed().as_secs_f64(),
        initial_angles: sample.angles.clone(),
        grains: n,
    })
}

fn set_friction(sim: &mut Simulation, mu: f64) {
    sim.world.resource_mut::<Materials>().0.iter_mut().for_each(|m| m.friction = mu);
}

/// A line on stderr when the progress report is on (it ends any progress bar's line).
fn note(progress: bool, line: &str) {
    if progress {
        eprintln!("{line}");
    }
}

/// Elastic energy of the normal springs, `Σ_c ½ k_n δ_c²` (J per unit depth), `δ` the
/// contacts' depths `a/|S|`.
pub fn elastic_energy(sim: &mut Simulation, normal_stiffness: f64) -> f64 {
    let mut q = sim.world.query::<&ContactGeometry>();
    q.iter(&sim.world).map(|g| 0.5 * normal_stiffness * g.depth * g.depth).sum()
}

/// The status of a check: wall pressures over the target, kinetic energy, box size.
fn status(st: &BoxState, p: f64, kinetic: f64) -> String {
    let rel: Vec<String> = (0..4).map(|k| format!("{} {:.4}", WALL_NAMES[k], st.pressures[k] / p)).collect();
    format!(
        "P/p {}; E_kin/(N p d²) {:.2e}; box {:.3} × {:.3} mm",
        rel.join(", "),
        kinetic,
        st.width * 1e3,
        st.height * 1e3
    )
}

impl Compressed {
    /// The box walls of the simulation.
    pub fn walls(&self) -> BoxWalls {
        *self.sim.world.resource::<BoxWalls>()
    }
}
