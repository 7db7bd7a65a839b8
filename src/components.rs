//! Components of grains, walls and contacts, each with its unit.
//!
//! A **grain** is an entity with [`GrainBundle`]'s components. A **contact** is an entity
//! with [`ContactPair`], [`ContactGeometry`], [`TangentialSpring`] and [`ContactForce`];
//! the contact system creates and removes them. A **wall** is an entity with [`Wall`];
//! grains that belong to it carry [`WallMember`] and move rigidly with it.

use bevy_ecs::prelude::*;
use glam::DVec2;
use std::sync::Arc;

use crate::geometry::Polygon;

/// Stable identity of a grain, independent of entity allocation. Used to order pairs,
/// key the contact index, and name grains in files and error messages.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ParticleId(pub u32);

/// Convex polygon in the body frame (centroid at the origin, counter-clockwise), m.
/// Shared: many systems read it, none writes it during a run.
#[derive(Component, Clone, Debug)]
pub struct Shape(pub Arc<Polygon>);

/// Position of the grain's centroid in the world frame, m. In a periodic direction it is
/// wrapped into the cell; [`ImageCount`] records the wraps.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Position(pub DVec2);

/// Orientation: rotation from the body frame to the world frame, rad (counter-clockwise).
/// Never wrapped, so it is also the accumulated rotation since the start.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Angle(pub f64);

/// Velocity of the centroid, m/s.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Velocity(pub DVec2);

/// Angular velocity, rad/s (counter-clockwise positive).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct AngularVelocity(pub f64);

/// Total force on the grain in the current step, N.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Force(pub DVec2);

/// Total torque about the centroid in the current step, N·m.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct Torque(pub f64);

/// Mass, kg (areal density × area in 2D).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Mass(pub f64);

/// Polar moment of inertia about the centroid, kg·m².
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct MomentOfInertia(pub f64);

/// Index into [`crate::params::Materials`]: the grain's contact material.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MaterialId(pub u16);

/// Number of times the grain crossed the periodic seam in +x (negative for −x), so that
/// the unwrapped position is `x + n·L`.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ImageCount(pub i32);

/// Higher time derivatives kept by the Gear predictor–corrector, scaled as Taylor terms
/// `r_k = Δt^k/k! · d^k r/dt^k` for k = 2..=5 (units m, and rad for the angle).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct GearHistory {
    /// Scaled derivatives 2..=5 of the position, m.
    pub lin: [DVec2; 4],
    /// Scaled derivatives 2..=5 of the angle, rad.
    pub ang: [f64; 4],
}

/// The components every grain carries.
#[derive(Bundle, Clone)]
pub struct GrainBundle {
    /// Stable identity.
    pub id: ParticleId,
    /// Body-frame polygon.
    pub shape: Shape,
    /// Centroid position, m.
    pub position: Position,
    /// Orientation, rad.
    pub angle: Angle,
    /// Velocity, m/s.
    pub velocity: Velocity,
    /// Angular velocity, rad/s.
    pub angular_velocity: AngularVelocity,
    /// Force accumulator, N.
    pub force: Force,
    /// Torque accumulator, N·m.
    pub torque: Torque,
    /// Mass, kg.
    pub mass: Mass,
    /// Moment of inertia, kg·m².
    pub inertia: MomentOfInertia,
    /// Material index.
    pub material: MaterialId,
    /// Periodic image counter.
    pub image: ImageCount,
    /// Gear history (unused by Verlet).
    pub gear: GearHistory,
}

/// Marks a grain as part of a rigid wall (the wall entity). Its motion is the wall's.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct WallMember(pub Entity);

/// How one translational axis of a wall moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AxisControl {
    /// Prescribed velocity, m/s; the wall does not respond to forces on this axis.
    Velocity(f64),
    /// Free: the wall obeys `M a = F_contacts + F_applied` on this axis, with `F_applied` in N.
    Force(f64),
}

/// A rigid wall: a group of member grains (each with [`WallMember`]) that translate
/// together and never rotate. A straight wall is a single long rectangle grain.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct Wall {
    /// Motion along x.
    pub x: AxisControl,
    /// Motion along y.
    pub y: AxisControl,
    /// Mass used in the wall's equation of motion on free axes, kg.
    pub mass: f64,
    /// Current wall velocity, m/s.
    pub velocity: DVec2,
    /// Displacement since the wall was created, m.
    pub displacement: DVec2,
    /// Sum of the contact forces on its members in the last step, N (members get no body
    /// forces; the applied force of a free axis is not in it).
    pub force: DVec2,
}

impl Wall {
    /// A wall held at rest on both axes.
    pub fn fixed(mass: f64) -> Self {
        Self::new(AxisControl::Velocity(0.0), AxisControl::Velocity(0.0), mass)
    }

    /// A wall with the given per-axis control and mass (kg).
    pub fn new(x: AxisControl, y: AxisControl, mass: f64) -> Self {
        let v = DVec2::new(
            if let AxisControl::Velocity(v) = x { v } else { 0.0 },
            if let AxisControl::Velocity(v) = y { v } else { 0.0 },
        );
        Self { x, y, mass, velocity: v, displacement: DVec2::ZERO, force: DVec2::ZERO }
    }
}

/// A stress servo on one axis of a wall (the engine's servo stage, every
/// step, before the walls' equations of motion): the wall's applied force on the axis of
/// `inward` becomes
///
/// ```text
/// F = inward · σ L (1 − u / v_r)
/// ```
///
/// with `L` the current length of the side the wall pushes (the distance between the inner
/// faces of the two walls across it, m), `u` the wall's inward speed (m/s; or
/// [`StressServo::reference_speed`] when an experiment sets it) and `v_r` the relaxation
/// speed. The `1 − u/v_r` term is a viscous wall damping (coefficient `σ L / v_r`, N·s/m)
/// that makes the wall a servo instead of a mass ringing against the packing; it vanishes
/// at rest, where the wall feels exactly `σ L`. A wall that touches nothing approaches at
/// `v_r`.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct StressServo {
    /// Inward unit normal of the wall: ±x or ±y (the servoed axis).
    pub inward: DVec2,
    /// Target stress σ, N/m (2D).
    pub sigma: f64,
    /// Member grains of the two walls across the side (the lower, then the higher along the
    /// other axis).
    pub span: [Entity; 2],
    /// Distance from each of those members' centroids to its inner face, m.
    pub inset: [f64; 2],
    /// Relaxation speed `v_r`, m/s.
    pub relax_speed: f64,
    /// Inward speed used in the damping term instead of the wall's own, m/s (`None`: its
    /// own); a box that damps its walls together sets it every step.
    pub reference_speed: Option<f64>,
}

impl StressServo {
    /// The axis the servo drives: 0 (x) or 1 (y).
    pub fn axis(&self) -> usize {
        if self.inward.x != 0.0 { 0 } else { 1 }
    }

    /// The current side length `L` from the span members' centroids `lo`, `hi` (m).
    pub fn length(&self, lo: DVec2, hi: DVec2) -> f64 {
        let k = 1 - self.axis();
        (hi[k] - self.inset[1]) - (lo[k] + self.inset[0])
    }
}

/// The two grains of a contact, ordered so that `id_i < id_j`. The force stored in
/// [`ContactForce`] acts on `j`; `i` receives its opposite.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct ContactPair {
    /// First grain (smaller [`ParticleId`]).
    pub i: Entity,
    /// Second grain.
    pub j: Entity,
    /// Dense index of `i` in [`crate::tables::GrainTable`] at detection time.
    pub slot_i: u32,
    /// Dense index of `j`.
    pub slot_j: u32,
    /// Periodic shift added to `j`'s position to bring it next to `i`, m.
    pub shift: DVec2,
    /// Stable id of `i`.
    pub id_i: u32,
    /// Stable id of `j`.
    pub id_j: u32,
    /// Step at which the overlap was last seen (contacts not seen this step are removed).
    pub seen_step: u64,
}

/// Geometry of a contact in the current step (world frame).
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactGeometry {
    /// Overlap area `a`, m².
    pub area: f64,
    /// Deformation length `δ = a/|S|`, m.
    pub depth: f64,
    /// Contact line length `|S|`, m.
    pub chord_length: f64,
    /// Extent of the overlap polygon along the normal, m (used by
    /// [`crate::laws::LinearDepthNormal`]).
    pub penetration: f64,
    /// Point of application (overlap centroid), in `i`'s image frame, m.
    pub point: DVec2,
    /// Unit normal from `i` into `j`.
    pub normal: DVec2,
    /// Whether the overlap has no contact line (one grain inside or piercing the other): a
    /// time-step failure, counted in [`crate::diagnostics::Diagnostics`].
    pub contained: bool,
}

/// Tangential spring length `ξ` along the current tangent, m. Zero when the contact is new.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct TangentialSpring(pub f64);

/// Contact force on grain `j` (on `i` it is the opposite), N.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForce {
    /// Normal component along `n̂` (positive = repulsive), N.
    pub normal: f64,
    /// Tangential component along `t̂`, N.
    pub tangential: f64,
    /// Total force vector on `j`, N: `normal n̂ + tangential t̂` (`t̂ = (n_y, −n_x)`), derived
    /// from the two components when the forces are summed (`ForceSystems::Accumulate`), so a
    /// system that adjusts a contact force changes `normal` and `tangential` only.
    pub vector: DVec2,
    /// Whether the tangential force is at the Coulomb limit (sliding).
    pub sliding: bool,
}

/// Marker for contact entities (the grains never carry it).
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct Contact;
