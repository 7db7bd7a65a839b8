//! The blow-up guard: checked at every sample of the shear phase and every 100 steps of the
//! settle, it stops the run when the state can no longer be physical, naming the step, the
//! grains and the likely cause.
//!
//! It trips on the first of:
//! 1. a non-finite position, angle or velocity (counted by the step in
//!    [`crate::diagnostics::Diagnostics`]);
//! 2. one grain inside or piercing another (a contact without a contact line);
//! 3. a contact deformation `δ = a/|S|` deeper than [`MAX_DEPTH`] mean diameters (the
//!    paper's regime is `δ/d ≈ p/k_n ≈ 10⁻³`);
//! 4. a grain or the top wall moving faster than [`MAX_SPEED`] × the speed scale `u`;
//! 5. the free grains' kinetic energy above `½ M u²` with `M` their mass: more than the
//!    driving can supply in a quasi-static flow.
//!
//! The speed scale is `u = max(10 v, sqrt(p/ρ))`: ten times the relative wall velocity, or
//! the speed at which the inertial number would reach 1 (p in N/m, ρ the areal density in
//! kg/m²), whichever is larger (the settle has no wall velocity but the load's own scale).

use glam::DVec2;

use super::config::ShearConfig;
use crate::prelude::*;

/// Deepest contact deformation allowed, in mean grain diameters.
pub const MAX_DEPTH: f64 = 0.1;

/// Fastest grain or wall allowed, in units of the speed scale `u` (module docs).
pub const MAX_SPEED: f64 = 10.0;

/// Why the guard stopped a run.
#[derive(Clone, Debug, PartialEq)]
pub struct BlowUp {
    /// Steps completed (the simulation clock).
    pub step: u64,
    /// What was seen, with the grains concerned.
    pub what: String,
    /// The likely cause and what to change.
    pub cause: String,
}

impl std::fmt::Display for BlowUp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "blow-up at step {}: {}. Likely cause: {}", self.step, self.what, self.cause)
    }
}

/// The speed scale `u` of the module docs, m/s.
pub fn speed_scale(config: &ShearConfig, density: f64) -> f64 {
    (10.0 * config.velocity).max((config.pressure / density.max(f64::MIN_POSITIVE)).sqrt())
}

fn likely_cause(sim: &mut Simulation, d: f64, config: &ShearConfig) -> String {
    let dt = sim.clock().dt;
    let t_c = crate::simulation::critical_time(&mut sim.world).unwrap_or(f64::NAN);
    let fraction = t_c / dt;
    let density = sim.world.resource::<Materials>().0.first().map_or(f64::NAN, |m| m.density);
    let inertial = config.velocity / (sim.world.resource::<super::ShearGeometry>().h0.max(d))
        * d
        * (density / config.pressure).sqrt();
    if fraction < 10.0 {
        format!(
            "the time step is too large for the stiffness: Δt = {dt:.3e} s is {:.3} t_c with t_c = {t_c:.3e} s (the \
             default is t_c/50 = {:.3e} s); choose a smaller --dt",
            dt / t_c,
            t_c / 50.0
        )
    } else if inertial > 0.1 {
        format!(
            "the velocity is too high: the inertial number γ̇ d sqrt(ρ/p) is {inertial:.2e} (quasi-static flow needs \
             ≲ 1e-2); choose a smaller --velocity"
        )
    } else {
        format!(
            "Δt = t_c/{fraction:.0} and the inertial number {inertial:.1e} look safe: check the packing (overlapping \
             grains) and the stiffness and damping (--config)"
        )
    }
}

/// Check the shear cell's simulation `sim` (between `run` calls, components exact; `d` the
/// mean grain diameter, m); `None` when all is well.
pub fn check(sim: &mut Simulation, d: f64, config: &ShearConfig) -> Option<BlowUp> {
    let step = sim.clock().step;
    let world = &mut sim.world;
    let density = world.resource::<Materials>().0.first().map_or(f64::NAN, |m| m.density);
    let u = speed_scale(config, density);
    let mut what = None;

    let mut grains = world.query::<(
        &ParticleId,
        &Position,
        &Angle,
        &Velocity,
        &AngularVelocity,
        &Mass,
        &MomentOfInertia,
        Option<&WallMember>,
    )>();
    let mut bad: Vec<u32> = Vec::new();
    let (mut fastest, mut fastest_speed) = (None, 0.0);
    let (mut ke, mut mass) = (0.0, 0.0);
    for (id, x, a, v, w, m, i, member) in grains.iter(world) {
        if !(x.0.is_finite() && a.0.is_finite() && v.0.is_finite() && w.0.is_finite()) {
            bad.push(id.0);
            continue;
        }
        let speed = v.0.length();
        if speed > fastest_speed {
            (fastest, fastest_speed) = (Some(id.0), speed);
        }
        if member.is_none() {
            ke += 0.5 * m.0 * v.0.length_squared() + 0.5 * i.0 * w.0 * w.0;
            mass += m.0;
        }
    }
    if !bad.is_empty() {
        bad.sort_unstable();
        what = Some(format!("{} grains have a non-finite state (ids {})", bad.len(), list(&bad)));
    }
    if what.is_none() {
        let mut contacts = world.query::<(&ContactPair, &ContactGeometry)>();
        let mut contained: Vec<(u32, u32)> = Vec::new();
        let mut deepest: Option<(u32, u32, f64)> = None;
        for (p, g) in contacts.iter(world) {
            if g.contained {
                contained.push((p.id_i, p.id_j));
            }
            if g.depth.is_finite() && deepest.is_none_or(|(_, _, dd)| g.depth > dd) {
                deepest = Some((p.id_i, p.id_j, g.depth));
            }
        }
        contained.sort_unstable();
        if let Some(&(i, j)) = contained.first() {
            what = Some(format!(
                "{} contacts have one grain inside or through the other (first: grains {i} and {j})",
                contained.len()
            ));
        } else if let Some((i, j, depth)) = deepest.filter(|c| c.2 > MAX_DEPTH * d) {
            what = Some(format!(
                "grains {i} and {j} overlap {:.3} mean diameters deep (the guard allows {MAX_DEPTH}; the paper's regime is \
                 about p/k_n = {:.1e})",
                depth / d,
                config.pressure / config.normal_stiffness
            ));
        }
    }
    if what.is_none() {
        let walls: Vec<DVec2> = world.query::<&Wall>().iter(world).map(|w| w.velocity).collect();
        let wall_speed = walls.iter().map(|v| v.length()).fold(0.0, f64::max);
        if fastest_speed > MAX_SPEED * u {
            what = Some(format!(
                "grain {} moves at {fastest_speed:.3e} m/s, more than {MAX_SPEED} × the speed scale {u:.3e} m/s",
                fastest.unwrap_or(0)
            ));
        } else if !wall_speed.is_finite() || wall_speed > MAX_SPEED * u {
            what = Some(format!(
                "a wall moves at {wall_speed:.3e} m/s, more than {MAX_SPEED} × the speed scale {u:.3e} m/s"
            ));
        } else if ke > 0.5 * mass * u * u {
            what = Some(format!(
                "the free grains' kinetic energy {ke:.3e} J exceeds ½ M u² = {:.3e} J (u = {u:.3e} m/s): energy \
                 grows without an input to supply it",
                0.5 * mass * u * u
            ));
        }
    }
    let what = what?;
    let cause = likely_cause(sim, d, config);
    Some(BlowUp { step, what, cause })
}

fn list(ids: &[u32]) -> String {
    let shown: Vec<String> = ids.iter().take(8).map(|i| i.to_string()).collect();
    if ids.len() > 8 { format!("{}, …", shown.join(", ")) } else { shown.join(", ") }
}
