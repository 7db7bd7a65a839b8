//! Every numerical knob in one place, each with its unit and the reason for its default.

use bevy_ecs::prelude::*;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Contact material: stiffness, damping and friction of the paper's law.
///
/// Defaults are the paper's (Peña, García-Rojo & Herrmann 2007, "Numerical experiment").
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Normal stiffness `k_n`, N/m (force per unit deformation length δ = a/|S|).
    pub normal_stiffness: f64,
    /// Tangential stiffness `k_t`, N/m. Paper: k_t/k_n = 1/3.
    pub tangential_stiffness: f64,
    /// Normal viscous damping rate `ν_n`, s⁻¹ (force = −m_eff ν_n v_n).
    pub normal_damping: f64,
    /// Tangential viscous damping rate `ν_t`, s⁻¹. Paper: ν_t/ν_n = 1/3.
    pub tangential_damping: f64,
    /// Coulomb friction coefficient μ (dimensionless).
    pub friction: f64,
    /// Areal density ρ, kg/m² (not in the paper; only dimensionless groups matter).
    pub density: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            normal_stiffness: 1.6e8,
            tangential_stiffness: 1.6e8 / 3.0,
            normal_damping: 4000.0,
            tangential_damping: 4000.0 / 3.0,
            friction: 0.5,
            density: 2500.0,
        }
    }
}

impl Material {
    /// The material a contact between `a` and `b` uses: each parameter the arithmetic mean
    /// of the two, except friction, the geometric mean `sqrt(μ_a μ_b)`, so that a frictionless
    /// material (a smooth wall) makes its contacts frictionless (identical materials give that
    /// material exactly).
    pub fn combine(a: &Material, b: &Material) -> Material {
        if a == b {
            return *a;
        }
        let m = |x: f64, y: f64| 0.5 * (x + y);
        Material {
            normal_stiffness: m(a.normal_stiffness, b.normal_stiffness),
            tangential_stiffness: m(a.tangential_stiffness, b.tangential_stiffness),
            normal_damping: m(a.normal_damping, b.normal_damping),
            tangential_damping: m(a.tangential_damping, b.tangential_damping),
            friction: (a.friction * b.friction).sqrt(),
            density: m(a.density, b.density),
        }
    }
}

/// The materials grains refer to by [`crate::components::MaterialId`].
#[derive(Resource, Clone, Debug, Default)]
pub struct Materials(pub Vec<Material>);

impl Materials {
    /// The material of index `id`, or the default material if the index is unknown.
    pub fn get(&self, id: u16) -> Material {
        self.0.get(id as usize).copied().unwrap_or_default()
    }

    /// The material of a contact between materials `a` and `b`: the material itself when
    /// they are equal, else [`Material::combine`].
    pub fn pair(&self, a: u16, b: u16) -> Material {
        if a == b { self.get(a) } else { Material::combine(&self.get(a), &self.get(b)) }
    }
}

/// Which time integrator advances the grains.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum IntegratorKind {
    /// 5th-order Gear predictor–corrector (six values), as in the group's codes.
    #[default]
    Gear,
    /// Velocity Verlet (kick–drift–kick).
    Verlet,
}

/// Time stepping and global body forces.
#[derive(Resource, Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimParams {
    /// Time step Δt, s. `None`: derived as `dt_fraction × t_c` of the stiffest pair when
    /// the simulation is built (see [`crate::simulation::critical_time`]).
    pub dt: Option<f64>,
    /// Fraction of the collision time `t_c = π/ω` used as Δt when `dt` is `None`.
    /// Default 1/50: restitution within 1 % (tested); the sensitivity study of
    /// `docs/validation.md` §5 keeps it.
    pub dt_fraction: f64,
    /// Integrator.
    pub integrator: IntegratorKind,
    /// Gravitational acceleration, m/s². Default zero (the shear cell has none).
    pub gravity: DVec2,
    /// Background damping rate `ν_b`, s⁻¹: force `−m ν_b v` and torque `−I ν_b ω`.
    /// Default 0; the paper's shear cell uses 12 s⁻¹.
    pub background_damping: f64,
    /// Periodic boundary in x: the cell `[x_min, x_min + width)`, m. `None`: not periodic.
    pub periodic_x: Option<PeriodicX>,
    /// Worker threads for the parallel parts (0 = one per core).
    pub threads: usize,
}

impl Default for SimParams {
    fn default() -> Self {
        Self {
            dt: None,
            dt_fraction: 1.0 / 50.0,
            integrator: IntegratorKind::Gear,
            gravity: DVec2::ZERO,
            background_damping: 0.0,
            periodic_x: None,
            threads: 0,
        }
    }
}

/// Periodic cell along x.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeriodicX {
    /// Left edge of the cell, m.
    pub x_min: f64,
    /// Period L, m.
    pub width: f64,
}

impl PeriodicX {
    /// Wrap `x` into `[x_min, x_min + width)`; returns the wrapped value and the number of
    /// periods added (positive when the point left through the right edge).
    #[inline]
    pub fn wrap(&self, x: f64) -> (f64, i32) {
        let k = ((x - self.x_min) / self.width).floor();
        let w = x - k * self.width;
        // Guard the right edge against round-off (w == x_min + width).
        if w >= self.x_min + self.width { (w - self.width, k as i32 + 1) } else { (w, k as i32) }
    }

    /// Minimum-image shift to add to a point at `xj` so it is nearest to `xi`, m.
    #[inline]
    pub fn min_image_shift(&self, xi: f64, xj: f64) -> f64 {
        -self.width * ((xj - xi) / self.width).round()
    }
}

/// The time step in force, s, and the step counter. Inserted when the simulation is built;
/// advanced once per step at the end of `StepSet::Correct` (`CorrectSystems::Clock`), so the
/// systems of `Measure` and `Output` read the steps completed including their own.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// Time step Δt, s.
    pub dt: f64,
    /// Steps completed.
    pub step: u64,
    /// Simulated time, s (`step` Δt when Δt never changed).
    pub time: f64,
}
