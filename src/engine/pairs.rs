//! Per-pair work of a step: overlap and contact law of every listed pair, each pair writing
//! only its own slot (so the result cannot depend on how the pairs are split over threads).
//!
//! The law is the paper's ([`AreaNormal`] + [`CoulombSpring`] + [`ViscousDamping`]), called
//! through the same functions the ECS contact system uses, without dynamic dispatch; the
//! relative velocity and the force vector are formed as in `systems/forces/contact_law.rs`.

use bevy_ecs::prelude::*;
use glam::DVec2;

use super::bodies::Body;
use crate::components::{ContactForce, ContactGeometry};
use crate::geometry::{overlap_convex_within, separation_lower_bound};
use crate::laws::{AreaNormal, CoulombSpring, DampingLaw, NormalLaw, TangentialLaw, ViscousDamping};
use crate::params::Material;
use crate::systems::detection::contacts::contact_geometry;
use crate::systems::detection::narrow_phase::AREA_FLOOR_FRACTION;

/// A listed pair with its contact state and this step's result.
#[derive(Clone, Copy, Debug)]
pub struct Pair {
    /// Slot of the grain with the smaller id.
    pub i: u32,
    /// Slot of the other grain (the force acts on it).
    pub j: u32,
    /// Periodic shift of `j` in the unwrapped frame, m.
    pub shift0: f64,
    /// `(id_i << 32) | id_j`.
    pub key: u64,
    /// Index of the pair's material in the engine's pair-material table.
    pub material: u32,
    /// Effective mass `(1/m_i + 1/m_j)⁻¹`, kg.
    pub m_eff: f64,
    /// Smallest overlap area counted, m².
    pub area_floor: f64,
    /// Whether the pair overlaps (a contact) after this step's detection.
    pub active: bool,
    /// A separated pair need not be tested while `motion_i + motion_j` is below this, m:
    /// its gap cannot have closed (see [`evaluate`]).
    pub wake: f64,
    /// Tangential spring ξ, m (zero when not in contact).
    pub xi: f64,
    /// The contact's entity, if it has been given one at a synchronisation.
    pub entity: Option<Entity>,
    /// Contact geometry of this step (valid when `active`).
    pub geometry: ContactGeometry,
    /// Contact force on `j` of this step (valid when `active`).
    pub force: ContactForce,
    /// Torque of the force on `i` about its centroid, N·m.
    pub torque_i: f64,
    /// Torque of the force on `j` about its (shifted) centroid, N·m.
    pub torque_j: f64,
}

impl Pair {
    /// A pair without contact.
    pub fn new(i: u32, j: u32, shift0: f64, key: u64) -> Self {
        Self {
            i,
            j,
            shift0,
            key,
            material: 0,
            m_eff: 0.0,
            area_floor: 0.0,
            active: false,
            wake: 0.0,
            xi: 0.0,
            entity: None,
            geometry: ContactGeometry::default(),
            force: ContactForce::default(),
            torque_i: 0.0,
            torque_j: 0.0,
        }
    }

    /// Constants from the two grains.
    pub fn set_constants(&mut self, bi: &Body, bj: &Body, material: u32) {
        self.material = material;
        self.m_eff = 1.0 / (1.0 / bi.mass + 1.0 / bj.mass);
        self.area_floor = AREA_FLOOR_FRACTION * bi.area.min(bj.area);
    }
}

/// What one step needs to evaluate a pair.
pub struct PairContext<'a> {
    /// Grain states (predicted).
    pub bodies: &'a [Body],
    /// World-frame vertices of every grain, concatenated, m.
    pub vertices: &'a [DVec2],
    /// Range of each slot's vertices.
    pub ranges: &'a [(u32, u32)],
    /// Pair materials.
    pub materials: &'a [Material],
    /// Period L, m (0 when not periodic).
    pub period: f64,
    /// Time step, s.
    pub dt: f64,
    /// Whether separated pairs are skipped while their gap cannot have closed.
    pub skip_separated: bool,
}

/// Margin of the skipping test as a fraction of the pair's summed radii.
pub const WAKE_MARGIN: f64 = 1e-9;

#[inline]
fn point_velocity(v: DVec2, w: f64, l: DVec2) -> DVec2 {
    v + w * l.perp()
}

/// Shift of `j` towards `i` in this step's wrapped frame, m.
#[inline]
pub fn current_shift(p: &Pair, bodies: &[Body], period: f64) -> f64 {
    if period == 0.0 { p.shift0 } else { p.shift0 + (bodies[p.j as usize].image - bodies[p.i as usize].image) as f64 * period }
}

/// What the detection of a pair did in a step (counted in [`Engine::pair_outcomes`](super::Engine::pair_outcomes)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum PairOutcome {
    /// Separated, and its gap cannot have closed: not tested.
    Skipped = 0,
    /// Bounding circles apart.
    CirclesApart = 1,
    /// Clipped, no overlap.
    Apart = 2,
    /// In contact with a contact line.
    Contact = 3,
    /// In contact without a contact line (one grain inside or through the other).
    Contained = 4,
}

/// Detect and evaluate one pair.
///
/// **Skipping separated pairs.** When a pair is found apart, a lower bound `g` of the
/// distance between the two polygons is kept as `wake = M_i + M_j + g − ε`, where `M` is each
/// grain's motion bound ([`Body::motion`]: no point of a grain moves further than
/// `|Δx| + R|Δθ|` in a step). While `M_i + M_j < wake` the gap cannot have closed, so the
/// test would find no overlap: skipping it changes nothing (a test compares the two). `ε` is
/// [`WAKE_MARGIN`] × the pair's radii, far above the round-off of the vertex positions.
#[inline]
pub fn evaluate(p: &mut Pair, c: &PairContext) -> PairOutcome {
    let (i, j) = (p.i as usize, p.j as usize);
    let (bi, bj) = (&c.bodies[i], &c.bodies[j]);
    let motion = bi.motion + bj.motion;
    if !p.active && motion < p.wake {
        return PairOutcome::Skipped;
    }
    let shift = DVec2::new(current_shift(p, c.bodies, c.period), 0.0);
    let xj = bj.x + shift;
    let reach = bi.radius + bj.radius;
    let margin = WAKE_MARGIN * reach;
    let distance2 = (xj - bi.x).length_squared();
    let (a0, a1) = c.ranges[i];
    let (b0, b1) = c.ranges[j];
    let (va, vb) = (&c.vertices[a0 as usize..a1 as usize], &c.vertices[b0 as usize..b1 as usize]);
    let overlap = if distance2 <= reach * reach {
        // The disc is widened by the margin so round-off in the vertices cannot matter.
        overlap_convex_within(va, Some((bi.x, bi.radius * (1.0 + WAKE_MARGIN))), vb, shift, p.area_floor)
    } else {
        None
    };
    let Some(o) = overlap else {
        p.active = false;
        p.xi = 0.0;
        let circles_apart = distance2 > reach * reach;
        if c.skip_separated {
            let gap = if circles_apart { distance2.sqrt() - reach } else { separation_lower_bound(va, vb, shift) };
            p.wake = motion + gap - margin;
        }
        return if circles_apart { PairOutcome::CirclesApart } else { PairOutcome::Apart };
    };
    if !p.active {
        p.active = true;
        p.xi = 0.0;
    }
    p.wake = 0.0;
    let g = contact_geometry(&o);
    let m = &c.materials[p.material as usize];
    let vi = point_velocity(bi.v, bi.w, g.point - bi.x);
    let vj = point_velocity(bj.v, bj.w, g.point - xj);
    let vc = vj - vi;
    let n = g.normal;
    let tan = DVec2::new(n.y, -n.x);
    let (vn, vt) = (vc.dot(n), vc.dot(tan));
    let fn_el = AreaNormal.normal_force(&g, m);
    let (dn, dtan) = ViscousDamping.damping_force(vn, vt, p.m_eff, m);
    let (tangential, sliding) = CoulombSpring.tangential_force(&mut p.xi, vt, c.dt, fn_el, dtan, m);
    let normal = fn_el + dn;
    let f = normal * n + tangential * tan;
    p.force = ContactForce { normal, tangential, vector: f, sliding };
    // Torques as `ForceAccumulator::add` forms them: l × F with l = point − centre.
    let (li, lj) = (g.point - bi.x, g.point - xj);
    p.torque_j = lj.x * f.y - lj.y * f.x;
    p.torque_i = li.x * (-f.y) - li.y * (-f.x);
    p.geometry = g;
    if g.contained { PairOutcome::Contained } else { PairOutcome::Contact }
}
