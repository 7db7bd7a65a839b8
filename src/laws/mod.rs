//! Contact force laws as three small traits chosen independently: the normal elastic
//! law, the tangential (friction) law and the viscous damping law.
//!
//! The paper's law is [`AreaNormal`] + [`CoulombSpring`] + [`ViscousDamping`] ([`PaperLaw`]).
//! The step runs any [`ContactModel`] inside its pair loop: a [`Composed`] of three parts
//! (statically dispatched), a [`ContactLaw`] whose parts are boxed, or a user's own type,
//! given to [`SimulationBuilder::contact_model`](crate::simulation::SimulationBuilder::contact_model).
//! Laws are told apart by their types; `name()` is for configs and logs only.

mod damping;
mod model;
mod normal;
mod tangential;

pub use damping::{NoDamping, ViscousDamping};
pub use model::{Composed, ContactModel, Kinematics, LawForce, PaperLaw};
pub use normal::{AreaNormal, LinearDepthNormal};
pub use tangential::{CoulombSpring, Frictionless};

use crate::components::ContactGeometry;
use crate::params::Material;

/// Elastic normal force of a contact.
pub trait NormalLaw: Send + Sync + 'static {
    /// Repulsive normal force magnitude, N (≥ 0 for a repulsive law).
    fn normal_force(&self, geometry: &ContactGeometry, material: &Material) -> f64;
    /// Whether the law reads [`ContactGeometry::penetration`] (computed only when asked).
    fn uses_penetration(&self) -> bool {
        false
    }
    /// Short name, for configs and logs.
    fn name(&self) -> &'static str;
}

/// Tangential force with history.
pub trait TangentialLaw: Send + Sync + 'static {
    /// Advance the spring `xi` (m) by the tangential relative velocity `v_t` (m/s) over
    /// `dt` (s); return the **total** tangential force on grain `j` along `t̂` (N),
    /// including the viscous part `f_visc` (N) from the damping law, and whether it is at
    /// the sliding limit. `f_n` is the elastic normal force (N).
    fn tangential_force(
        &self,
        xi: &mut f64,
        v_t: f64,
        dt: f64,
        f_n: f64,
        f_visc: f64,
        material: &Material,
    ) -> (f64, bool);
    /// Short name.
    fn name(&self) -> &'static str;
}

/// Viscous contact damping.
pub trait DampingLaw: Send + Sync + 'static {
    /// Damping force on grain `j` as (normal, tangential) components, N, from the relative
    /// normal and tangential velocities (m/s, of `j` relative to `i`) and the effective
    /// mass `m_eff = (1/m_i + 1/m_j)⁻¹` (kg).
    fn damping_force(&self, v_n: f64, v_t: f64, m_eff: f64, material: &Material) -> (f64, f64);
    /// Short name.
    fn name(&self) -> &'static str;
}

/// A contact law whose three parts are chosen at run time (boxed; three indirect calls per
/// contact). Prefer [`Composed`] when the parts are known at compile time.
pub struct ContactLaw {
    /// Normal elastic part.
    pub normal: Box<dyn NormalLaw>,
    /// Tangential part.
    pub tangential: Box<dyn TangentialLaw>,
    /// Damping part.
    pub damping: Box<dyn DampingLaw>,
}

impl Default for ContactLaw {
    /// The paper's law.
    fn default() -> Self {
        Self { normal: Box::new(AreaNormal), tangential: Box::new(CoulombSpring), damping: Box::new(ViscousDamping) }
    }
}

impl std::fmt::Debug for ContactLaw {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ContactLaw({} + {} + {})", self.normal.name(), self.tangential.name(), self.damping.name())
    }
}
