//! The settling phase before shear: the packing comes to rest under the imposed load in the
//! periodic cell, with the stress state it was compressed to.
//!
//! * Friction `settle_friction` (default the working μ) and background damping
//!   `settle_damping` (s⁻¹) on the free grains.
//! * The top wall carries `F_n = p L` in y and, with `settle_lateral`, slides freely in x
//!   (no shear traction), while the period follows σ_xx = p ([`super::lateral`]).
//! * **Wall damping.** The top wall (mass `M`) on the packing is a stiff, lightly damped
//!   oscillator (ω ≈ 7e4 s⁻¹ for 300 grains; the contact dashpots barely damp it): with the
//!   load alone it rang with |v_y| up to 0.1–0.4 m/s and σ_yy between 0.9 and 1.4 p for
//!   2e5 steps, and a stop on `|v_y|` small caught a random phase of that ringing. While
//!   settling the wall therefore also feels `−M ν_w v` ([`WALL_DAMPING`]), updated every
//!   [`WALL_UPDATE`] steps (`ν_w` times that interval ≈ 0.1, so the sampled damper is
//!   stable); it vanishes at rest, so the settled state does not depend on it. The damper is
//!   a wall controller of the step ([`damp_top_wall`], in `ForceSystems::Control`), active
//!   while [`TopWallDamper`] is.
//! * Every 100 steps: the servo adjusts the period; settling ends once the top wall's
//!   vertical speed is below `settle_velocity · v` and (with `settle_lateral`) σ_xx/p and
//!   σ_yy/p are within `settle_stress_tolerance` of 1 and σ_xy/p within it of 0, after at
//!   least 1000 steps, or after `settle_steps`.

use super::config::ShearConfig;
use super::lateral::{servo_factor, stretch_period};
use super::measure::MacroSample;
use super::setup::ShearCell;
use crate::measure::MeasureEvery;
use crate::prelude::*;

/// The top wall's damper while settling (a resource; absent: off).
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct TopWallDamper {
    /// The top wall.
    pub top: Entity,
    /// `M ν_w`, N·s/m.
    pub coefficient: f64,
    /// Whether the wall is free in x (damped there too).
    pub lateral: bool,
    /// Clock step from which the updates count (every [`WALL_UPDATE`] steps from it).
    pub origin: u64,
}

/// Every [`WALL_UPDATE`] steps, the top wall's applied force: the load `F_n = p L` of the
/// current period plus `−M ν_w v`
/// (x only when it is free), from its velocity at the start of the step; counted from the
/// clock step at which the damper was switched on (the settle's start, or the resumed
/// settle's, a multiple of 100 settling steps later).
pub fn damp_top_wall(
    clock: Res<Clock>,
    damper: Option<Res<TopWallDamper>>,
    geometry: Res<super::ShearGeometry>,
    engine: Option<ResMut<Engine>>,
) {
    let (Some(d), Some(mut engine)) = (damper, engine) else { return };
    if !(clock.step.wrapping_sub(d.origin)).is_multiple_of(WALL_UPDATE) {
        return;
    }
    let Some(w) = engine.wall_mut(d.top) else { return };
    let v = w.velocity;
    // The load of the current period (the lateral servo changes it at the checks).
    w.y = AxisControl::Force(-geometry.normal_force - d.coefficient * v.y);
    if d.lateral {
        w.x = AxisControl::Force(-d.coefficient * v.x);
    }
}

/// Switch the top wall's damper on (at the start of settling, or of a resumed settle).
pub fn damp(cell: &mut ShearCell, config: &ShearConfig) {
    let world = &mut cell.sim.world;
    let mass = world.get::<Wall>(cell.top).map_or(0.0, |w| w.mass);
    world.insert_resource(TopWallDamper {
        top: cell.top,
        coefficient: mass * WALL_DAMPING,
        lateral: config.settle_lateral,
        origin: world.resource::<Clock>().step,
    });
}

/// Damping rate `ν_w` of the top wall while settling, s⁻¹.
pub const WALL_DAMPING: f64 = 5e4;

/// Steps between updates of the wall damping force.
pub const WALL_UPDATE: u64 = 20;

/// Prepare `cell` for settling: settling friction and damping, samples every 100 steps,
/// the top wall free in x (with `settle_lateral`).
pub fn begin(cell: &mut ShearCell, config: &ShearConfig) {
    let world = &mut cell.sim.world;
    for m in &mut world.resource_mut::<Materials>().0 {
        m.friction = config.settling_friction();
    }
    world.resource_mut::<SimParams>().background_damping = config.settle_damping;
    world.insert_resource(MeasureEvery(100));
    if config.settle_lateral {
        world.get_mut::<Wall>(cell.top).unwrap().x = AxisControl::Force(0.0);
    }
}

/// Whether settling goes on after 100 more steps.
#[derive(Clone, Debug, PartialEq)]
pub enum Settling {
    /// Not yet settled: a status line for the progress report.
    Going(String),
    /// Settled by the criterion of the module docs.
    Settled,
}

/// The check after every 100 settling steps (`steps` done, including them): the period
/// servo, then whether the packing has settled (module docs).
pub fn check(cell: &mut ShearCell, config: &ShearConfig, steps: u64) -> Settling {
    let vy = cell.sim.world.get::<Wall>(cell.top).map_or(0.0, |w| w.velocity.y);
    let stress = cell.sim.world.resource::<MacroSample>().stress;
    let (rxx, ryy) = (stress[0] / config.pressure, stress[3] / config.pressure);
    let rxy = 0.5 * (stress[1] + stress[2]) / config.pressure;
    if config.settle_lateral {
        let f = servo_factor(stress[0], config.pressure, config.normal_stiffness);
        stretch_period(&mut cell.sim.world, f, config.pressure);
    }
    let tol = config.settle_stress_tolerance;
    let lateral_ok =
        !config.settle_lateral || ((rxx - 1.0).abs() <= tol && (ryy - 1.0).abs() <= tol && rxy.abs() <= tol);
    if vy.abs() < config.settle_velocity * config.velocity && lateral_ok && steps >= 1000 {
        Settling::Settled
    } else {
        Settling::Going(format!("top wall v_y {vy:.2e} m/s, σ_xx/p {rxx:.4}, σ_yy/p {ryy:.4}, σ_xy/p {rxy:+.4}"))
    }
}

/// End the settle: the shear phase's wall control (F_n alone in y, at rest in x). Friction
/// and damping are left at their settling values.
pub fn finish(cell: &mut ShearCell) {
    cell.sim.world.remove_resource::<TopWallDamper>();
    let normal_force = cell.sim.world.resource::<super::ShearGeometry>().normal_force;
    let mut top = cell.sim.world.get_mut::<Wall>(cell.top).unwrap();
    top.y = AxisControl::Force(-normal_force);
    top.x = AxisControl::Velocity(0.0);
    top.velocity.x = 0.0;
}
