//! Parameters, stop criterion and errors of the compression ([`super::run::compress`]); the
//! defaults and the reasons for them are documented there.

use crate::prelude::*;
use crate::simulation::BuildError;

/// When the compression is done (see [`super::run::compress`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopCriterion {
    /// Largest allowed `|P_wall/p − 1|` for every wall (dimensionless). Default 0.01.
    pub pressure_tolerance: f64,
    /// Largest allowed kinetic energy per grain over `p d²` (dimensionless). Default 1e-6.
    pub kinetic_tolerance: f64,
    /// Steps between checks. Default 500.
    pub check_every: u64,
    /// Consecutive passing checks required. Default 5.
    pub consecutive: u32,
    /// Frictional relaxation: after this many consecutive checks with every wall pressure
    /// within `pressure_tolerance` but the kinetic energy still above `kinetic_tolerance`
    /// (the frictionless packing's self-sustained agitation), friction is switched to the
    /// experiment's μ and the compression goes on until the criterion holds. 0 = never.
    /// Default 40 (2e4 steps at the default `check_every`).
    pub relax_after: u32,
    /// Give up after this many steps. Default 3 000 000.
    pub max_steps: u64,
}

impl Default for StopCriterion {
    fn default() -> Self {
        Self {
            pressure_tolerance: 0.01,
            kinetic_tolerance: 1e-6,
            check_every: 500,
            consecutive: 5,
            relax_after: 40,
            max_steps: 3_000_000,
        }
    }
}

/// Parameters of the compression.
#[derive(Clone, Debug, PartialEq)]
pub struct CompressParams {
    /// Target pressure `p`, N/m (2D stress). Default 1.6e5 (`p/k_n = 1e-3`).
    pub pressure: f64,
    /// Material of grains and walls; its `friction` is the experiment's μ (0.5), used
    /// after the compression (the compression itself runs with μ = 0).
    pub material: Material,
    /// Terminal wall speed `v_w`, m/s. Default 0.5.
    pub wall_speed: f64,
    /// Mass of each wall, kg. `None`: total grain mass / √N.
    pub wall_mass: Option<f64>,
    /// Wall thickness, in mean diameters d. Default 1.
    pub wall_thickness: f64,
    /// Background damping rate while the walls approach, s⁻¹. Default 2000.
    pub background_damping: f64,
    /// Affine damping rate while the jammed packing settles, s⁻¹. Default 1e5.
    pub settle_damping: f64,
    /// Settling starts at the first check at which every wall pressure is at least this
    /// fraction of the target (dimensionless). Default 0.5.
    pub settle_fraction: f64,
    /// Time step as a fraction of the collision time `t_c`. Default 1/50.
    pub dt_fraction: f64,
    /// Worker threads (0 = one per core). The result does not depend on it.
    pub threads: usize,
    /// When to stop.
    pub stop: StopCriterion,
    /// The granular gas run before the compression ([`mod@super::agitate`]); `None`: none
    /// (the paper's preparation). Default `None`.
    pub agitation: Option<super::agitate::Agitation>,
    /// Hold the grains' rotations (their torques cancelled) while the walls approach, up to
    /// the jamming that starts the settling phase; they turn freely while the packing
    /// settles. Keeps the alignment of H and V grains through a compression from a loose,
    /// mixed state. Default false (the paper's preparation).
    pub hold_rotations: bool,
    /// Close the loose box affinely ([`super::run`], "Affine approach"): while the box's
    /// solid fraction is below [`AFFINE_UNTIL`], the box shrinks at the strain rate
    /// `v_w/(f d)` (`f` the spread) with the grains carried along, instead of being swept by
    /// walls at `v_w`. Default false (the paper's preparation).
    pub affine_approach: bool,
    /// Print progress lines on stderr (about every 10 s of wall time).
    pub progress: bool,
}

/// Solid fraction of the box up to which an affine approach runs (dimensionless).
pub const AFFINE_UNTIL: f64 = 0.6;

impl Default for CompressParams {
    fn default() -> Self {
        Self {
            pressure: 1.6e5,
            material: Material::default(),
            wall_speed: 0.5,
            wall_mass: None,
            wall_thickness: 1.0,
            background_damping: 2000.0,
            settle_damping: 1e5,
            settle_fraction: 0.5,
            dt_fraction: 1.0 / 50.0,
            threads: 0,
            stop: StopCriterion::default(),
            agitation: None,
            hold_rotations: false,
            affine_approach: false,
            progress: false,
        }
    }
}

/// Why a compression failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompressError {
    /// A parameter out of range: its name and the reason.
    #[error("bad compression parameter: {0}")]
    Parameter(String),
    /// The simulation could not be built.
    #[error("{0}")]
    Build(BuildError),
    /// A time-step failure (grain inside another, or non-finite state) at this step.
    #[error("time-step failure at step {step}: {what}")]
    Failure {
        /// Step of the first failure.
        step: u64,
        /// What was seen.
        what: String,
    },
    /// The stop criterion was not met within `max_steps`.
    #[error(
        "compression did not converge in {steps} steps (max_steps): wall pressure / target = {:.4} {:.4} {:.4} {:.4} \
         (left right bottom top), kinetic energy per grain / (p d²) = {kinetic:.3e}",
        relative_pressures[0], relative_pressures[1], relative_pressures[2], relative_pressures[3]
    )]
    NotConverged {
        /// Steps run.
        steps: u64,
        /// Last wall pressures over the target (left, right, bottom, top).
        relative_pressures: [f64; 4],
        /// Last kinetic energy per grain over `p d²`.
        kinetic: f64,
    },
    /// A stop was requested (a signal) after this many steps; nothing was written.
    #[error("compression stopped by {} after {steps} steps; nothing was written", crate::signals::name(*signal))]
    Interrupted {
        /// Steps run.
        steps: u64,
        /// The signal.
        signal: i32,
    },
}

pub(crate) fn check(name: &str, v: f64, ok: bool, range: &str) -> Result<(), CompressError> {
    if v.is_finite() && ok { Ok(()) } else { Err(CompressError::Parameter(format!("{name} = {v} must be {range}"))) }
}
