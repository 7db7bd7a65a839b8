//! Pair hooks: user code inside the engine's pair loop ([`PairHook`]), run for every contact
//! after the contact law and before the force is summed onto the grains.
//!
//! A hook sees the contact's geometry and relative velocity and may change its normal and
//! tangential force ([`ContactMut`]): cohesion, a rolling resistance, a bond. The force
//! vector and the torques are formed from what the hooks leave, so linear and angular
//! momentum stay conserved. Hooks run in the order they were added. Without hooks the loop
//! does not look for them (one branch per step).

use bevy_ecs::prelude::*;

use crate::components::ContactGeometry;
use crate::laws::Kinematics;
use crate::params::Material;

/// One contact as a hook sees it: the force on `j` (the opposite acts on `i`) to change,
/// and what it was computed from.
#[derive(Debug)]
pub struct ContactMut<'a> {
    /// Normal force along `n̂`, N (positive: repulsive). The hook may change it.
    pub normal: f64,
    /// Tangential force along `t̂ = (n_y, −n_x)`, N. The hook may change it.
    pub tangential: f64,
    /// Whether the law put the tangential force at the Coulomb limit.
    pub sliding: bool,
    /// Particle id of `i` (the smaller).
    pub id_i: u32,
    /// Particle id of `j`.
    pub id_j: u32,
    /// Geometry of the overlap.
    pub geometry: &'a ContactGeometry,
    /// The contact's material.
    pub material: &'a Material,
}

/// User code run for every contact inside the pair loop (module documentation).
pub trait PairHook: Send + Sync + 'static {
    /// Change the contact's force after the law.
    fn modify(&self, contact: &mut ContactMut, kinematics: &Kinematics);
}

/// The pair hooks of a simulation, in the order they run (a resource).
#[derive(Resource, Default)]
pub struct PairHooks(pub(crate) Vec<Box<dyn PairHook>>);

impl PairHooks {
    /// Append a hook.
    pub fn push(&mut self, hook: impl PairHook) {
        self.0.push(Box::new(hook));
    }

    /// Number of hooks.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// This step's contact terms of the energy balance, J/s per metre of depth (summed over
/// contacts in pair order per chunk of pairs, the chunks in order: the same bits at any
/// thread count).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactPower {
    /// `Σ −f_n,visc v_n`: the normal dashpots.
    pub normal_dashpot: f64,
    /// `Σ −f_t,visc v_t` over the sticking contacts.
    pub tangential_dashpot: f64,
    /// `Σ −f_t v_t` over the sliding contacts.
    pub sliding: f64,
    /// `Σ (f_n v_n + f_t v_t)`: the contact forces' power on the relative motion.
    pub work: f64,
}

impl ContactPower {
    /// Add one contact's terms.
    #[inline]
    pub fn add(
        &mut self,
        normal: f64,
        tangential: f64,
        sliding: bool,
        k: &Kinematics,
        normal_damping: f64,
        tangential_damping: f64,
    ) {
        self.normal_dashpot -= normal_damping * k.v_n;
        if sliding {
            self.sliding -= tangential * k.v_t;
        } else {
            self.tangential_dashpot -= tangential_damping * k.v_t;
        }
        self.work += normal * k.v_n + tangential * k.v_t;
    }

    /// Add another partial sum.
    pub fn merge(&mut self, o: &ContactPower) {
        self.normal_dashpot += o.normal_dashpot;
        self.tangential_dashpot += o.tangential_dashpot;
        self.sliding += o.sliding;
        self.work += o.work;
    }
}
