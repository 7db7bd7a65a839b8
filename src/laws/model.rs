//! The contact model the step runs: one call per contact from inside the engine's pair
//! loop, statically dispatched ([`ContactModel`]).
//!
//! [`Composed`] builds a model from one normal, one tangential and one damping law, each
//! known by its type, so the paper's law ([`PaperLaw`]) and any other composition of the
//! built-in parts compile to straight-line code. [`ContactLaw`](super::ContactLaw), whose
//! parts are boxed, is a model too: three indirect calls per contact, for parts chosen at
//! run time.

use super::{AreaNormal, CoulombSpring, DampingLaw, NormalLaw, TangentialLaw, ViscousDamping};
use crate::components::ContactGeometry;
use crate::params::Material;

/// What the law of one contact sees: its geometry and the relative velocity of `j` with
/// respect to `i` at the contact point.
#[derive(Clone, Copy, Debug)]
pub struct Kinematics<'a> {
    /// Geometry of the overlap (area, depth, contact line, normal).
    pub geometry: &'a ContactGeometry,
    /// Normal relative velocity `v_c·n̂`, m/s (positive when separating).
    pub v_n: f64,
    /// Tangential relative velocity `v_c·t̂`, m/s.
    pub v_t: f64,
    /// Effective mass `(1/m_i + 1/m_j)⁻¹`, kg.
    pub m_eff: f64,
    /// Time step, s.
    pub dt: f64,
}

/// The force of one contact on grain `j` (the opposite acts on `i`), with its parts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawForce {
    /// Total normal force along `n̂`, N (elastic plus viscous).
    pub normal: f64,
    /// Total tangential force along `t̂`, N.
    pub tangential: f64,
    /// Whether the tangential force is at the Coulomb limit.
    pub sliding: bool,
    /// The viscous normal part, N (the energy ledger's normal dashpot).
    pub normal_damping: f64,
    /// The viscous tangential part, N (the tangential dashpot of a sticking contact).
    pub tangential_damping: f64,
}

/// A contact model: the force of a contact from its geometry, relative velocity, material
/// and tangential history `ξ` (m, zero when the contact forms).
pub trait ContactModel: Send + Sync + 'static {
    /// Whether the model reads [`ContactGeometry::penetration`] (the overlap's extent along
    /// its normal), which the pair loop computes only when a model or a measurement needs it.
    fn uses_penetration(&self) -> bool {
        false
    }
    /// The force on `j`; advances the spring `xi` (m).
    fn force(&self, k: &Kinematics, xi: &mut f64, material: &Material) -> LawForce;
}

/// A model made of one normal, one tangential and one damping law.
#[derive(Clone, Copy, Debug, Default)]
pub struct Composed<N, T, D> {
    /// Normal elastic part.
    pub normal: N,
    /// Tangential part.
    pub tangential: T,
    /// Damping part.
    pub damping: D,
}

/// The paper's law: area normal force, Coulomb-capped tangential spring, viscous damping.
pub type PaperLaw = Composed<AreaNormal, CoulombSpring, ViscousDamping>;

/// The composed force: `f_n = f_el + f_n,visc` and the tangential law fed the elastic
/// normal force and the viscous tangential part.
#[inline(always)]
fn compose<N: NormalLaw + ?Sized, T: TangentialLaw + ?Sized, D: DampingLaw + ?Sized>(
    normal: &N,
    tangential: &T,
    damping: &D,
    k: &Kinematics,
    xi: &mut f64,
    m: &Material,
) -> LawForce {
    let fn_el = normal.normal_force(k.geometry, m);
    let (dn, dt) = damping.damping_force(k.v_n, k.v_t, k.m_eff, m);
    let (tangential, sliding) = tangential.tangential_force(xi, k.v_t, k.dt, fn_el, dt, m);
    LawForce { normal: fn_el + dn, tangential, sliding, normal_damping: dn, tangential_damping: dt }
}

impl<N: NormalLaw, T: TangentialLaw, D: DampingLaw> ContactModel for Composed<N, T, D> {
    fn uses_penetration(&self) -> bool {
        self.normal.uses_penetration()
    }
    #[inline(always)]
    fn force(&self, k: &Kinematics, xi: &mut f64, m: &Material) -> LawForce {
        compose(&self.normal, &self.tangential, &self.damping, k, xi, m)
    }
}

impl ContactModel for super::ContactLaw {
    fn uses_penetration(&self) -> bool {
        self.normal.uses_penetration()
    }
    #[inline]
    fn force(&self, k: &Kinematics, xi: &mut f64, m: &Material) -> LawForce {
        compose(&*self.normal, &*self.tangential, &*self.damping, k, xi, m)
    }
}
