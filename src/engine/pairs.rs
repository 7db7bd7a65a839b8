//! Per-pair work of a step: overlap and contact law of every listed pair, each pair writing
//! only its own slot (so the result cannot depend on how the pairs are split over threads).
//!
//! The law is any [`ContactModel`], called once per contact without dynamic dispatch, then
//! the pair hooks ([`PairHook`]) in order; the force vector and the torques are formed from
//! what they leave.
//!
//! Relative velocity of `j` with respect to `i` at the contact point `c`:
//! `v_c = (v_j + ω_j × l_j) − (v_i + ω_i × l_i)`, `l = c − centroid` (the paper's eq. 3 with
//! the opposite overall sign, since the stored force acts on `j`); `v_n = v_c·n̂` (positive
//! when separating), `v_t = v_c·t̂`, `t̂ = (n_y, −n_x)`.

use bevy_ecs::prelude::*;
use glam::DVec2;

use super::bodies::Body;
use super::hooks::{ContactMut, ContactPower, PairHook};
use crate::components::{ContactForce, ContactGeometry};
use crate::geometry::{
    Crossings, Discovery, Overlap, OverlapKind, discover_within, overlap_convex_within, overlap_from_crossings,
    separation_lower_bound,
};
use crate::laws::{ContactModel, Kinematics};
use crate::params::Material;

/// Overlaps smaller than this fraction of the smaller grain's area are ignored.
pub const AREA_FLOOR_FRACTION: f64 = 1e-12;

/// The contact geometry of an overlap.
pub fn contact_geometry(o: &Overlap) -> ContactGeometry {
    ContactGeometry {
        area: o.area,
        depth: o.depth(),
        chord_length: o.chord.length(),
        penetration: o.penetration,
        point: o.centroid,
        normal: o.normal,
        contained: o.kind != OverlapKind::Crossing,
    }
}

/// A listed pair with its contact state and this step's result.
#[derive(Clone, Copy, Debug)]
pub struct Pair {
    /// Slot of the grain with the smaller id.
    pub i: u32,
    /// Slot of the other grain (the force acts on it).
    pub j: u32,
    /// Periodic shift of `j` in the unwrapped frame, in periods (the neighbour list's k₀).
    pub periods0: i64,
    /// `(id_i << 32) | id_j`.
    pub key: u64,
    /// Index of the pair's material in the engine's pair-material table.
    pub material: u32,
    /// Effective mass `(1/m_i + 1/m_j)⁻¹`, kg.
    pub m_eff: f64,
    /// Smallest overlap area counted, m².
    pub area_floor: f64,
    /// Sum of the two bounding radii, m.
    pub reach: f64,
    /// Whether the pair overlaps (a contact) after this step's detection.
    pub active: bool,
    /// Relative position `x_j + shift − x_i` when the pair's budget was set, m.
    pub ref_d: DVec2,
    /// Angles of `i` and `j` then, rad.
    pub ref_angles: (f64, f64),
    /// How far the two grains may move relative to each other from that state before the
    /// pair must be detected again, m (a gap for a separated pair, the crossings' clearance
    /// for a contact; negative: detect every step). See `evaluate`.
    pub budget: f64,
    /// Which edges cross, for a contact whose boundaries cross twice.
    pub crossings: Option<Crossings>,
    /// Tangential spring ξ, m (zero when not in contact).
    pub xi: f64,
    /// The contact's entity, if it has been given one at a synchronisation.
    pub entity: Option<Entity>,
}

/// What a synchronisation writes into a contact's components: its geometry and force of
/// that step (valid when the pair is in contact). Kept apart from [`Pair`] and only at
/// synchronisation steps: between them the contact components hold the last ones.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairRecord {
    /// Contact geometry.
    pub geometry: ContactGeometry,
    /// Contact force on `j`.
    pub force: ContactForce,
}

/// What the force sum of a step reads of a pair (kept apart from [`Pair`] so the per-grain
/// gather touches 48 bytes per pair, not the whole pair): the force and torque on each end,
/// zero while the pair is not in contact, so the gather adds without branching (adding
/// `+0.0` to a sum that starts at `+0.0` changes no bit).
#[derive(Clone, Copy, Debug, Default)]
pub struct PairForce {
    /// Force (N) and torque about the centroid (N·m) on `i` (index 0) and on `j` (index 1).
    pub ends: [(DVec2, f64); 2],
}

impl Pair {
    /// A pair without contact.
    pub fn new(i: u32, j: u32, periods0: i64, key: u64) -> Self {
        Self {
            i,
            j,
            periods0,
            key,
            material: 0,
            m_eff: 0.0,
            area_floor: 0.0,
            reach: 0.0,
            active: false,
            ref_d: DVec2::ZERO,
            ref_angles: (0.0, 0.0),
            budget: -1.0,
            crossings: None,
            xi: 0.0,
            entity: None,
        }
    }

    /// Constants from the two grains.
    pub fn set_constants(&mut self, bi: &Body, bj: &Body, material: u32) {
        self.material = material;
        self.m_eff = 1.0 / (1.0 / bi.mass + 1.0 / bj.mass);
        self.area_floor = AREA_FLOOR_FRACTION * bi.area.min(bj.area);
        self.reach = bi.radius + bj.radius;
    }
}

/// What one step needs to evaluate a pair.
pub struct PairContext<'a, L> {
    /// The contact model.
    pub law: &'a L,
    /// The pair hooks, in order.
    pub hooks: &'a [Box<dyn PairHook>],
    /// Whether to sum the contact terms of the energy balance.
    pub power: bool,
    /// Particle ids by slot.
    pub ids: &'a [u32],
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
    /// Whether a contact's crossings are kept while they must hold.
    pub reuse_crossings: bool,
    /// Whether to compute each overlap's extent along its normal
    /// ([`ContactGeometry::penetration`]: for the ECS at synchronisations, and for a law that
    /// reads it).
    pub penetration: bool,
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
    if period == 0.0 {
        0.0
    } else {
        (p.periods0 + (bodies[p.j as usize].image - bodies[p.i as usize].image) as i64) as f64 * period
    }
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
    /// In contact, its geometry from the crossing edges kept from an earlier step.
    KnownCrossings = 5,
}

/// Full detection of a pair: bounding circles, then the crossings if the boundaries cross
/// twice (kept in the pair with their clearance as its budget), else the clip.
#[inline]
fn detect(
    p: &mut Pair,
    va: &[DVec2],
    vb: &[DVec2],
    shift: DVec2,
    (bi, bj): (&Body, &Body),
    d: DVec2,
    extent: bool,
) -> Option<Overlap> {
    if d.length_squared() > p.reach * p.reach {
        return None;
    }
    let circles = (Some((bi.x, bi.radius)), Some((bj.x, bj.radius)));
    if let Discovery::TwoCrossings(t, clearance) = discover_within(va, circles.0, vb, circles.1, shift)
        && let Some(o) = overlap_from_crossings(va, vb, shift, &t, p.area_floor, extent)
    {
        p.crossings = Some(t);
        p.budget = clearance - WAKE_MARGIN * p.reach;
        return Some(o);
    }
    p.crossings = None;
    p.budget = -1.0;
    // The disc is widened by the margin so round-off in the vertices cannot matter.
    overlap_convex_within(va, Some((bi.x, bi.radius * (1.0 + WAKE_MARGIN))), vb, shift, p.area_floor)
}

/// Detect and evaluate one pair.
///
/// **Detecting only what can have changed.** When a pair is detected its state is noted
/// (relative position `d = x_j + shift − x_i`, both angles) with a budget: for a separated
/// pair a lower bound of the gap between the polygons; for a contact whose boundaries cross
/// twice, the clearance of its crossings ([`discover`]). Relative to each other no point of
/// the two grains moves further than `|Δd| + R_i|Δθ_i| + R_j|Δθ_j|` (a chord is never longer
/// than `R|Δθ|`), so while that stays below the budget the gap cannot have closed (the test
/// would find no overlap: the pair is skipped) and no vertex can have changed side (the
/// crossings hold: the overlap is computed from them, with the one formula discovery uses
/// too). Either way the numbers are those of a full detection (tests compare the two). The
/// budget is reduced by [`WAKE_MARGIN`] × the radii, far above the round-off of the vertices.
///
/// `record` (synchronisation steps only) receives a contact's geometry and force for the ECS.
#[inline(always)]
pub fn evaluate<L: ContactModel>(
    p: &mut Pair,
    out: &mut PairForce,
    record: Option<&mut PairRecord>,
    c: &PairContext<L>,
    power: &mut ContactPower,
) -> PairOutcome {
    let (i, j) = (p.i as usize, p.j as usize);
    let (bi, bj) = (&c.bodies[i], &c.bodies[j]);
    let shift = DVec2::new(current_shift(p, c.bodies, c.period), 0.0);
    let xj = bj.x + shift;
    let d = xj - bi.x;
    let holds = p.budget > 0.0 && (!p.active || p.crossings.is_some()) && {
        let turn = bi.radius * (bi.angle - p.ref_angles.0).abs() + bj.radius * (bj.angle - p.ref_angles.1).abs();
        turn < p.budget && (d - p.ref_d).length_squared() < (p.budget - turn) * (p.budget - turn)
    };
    if !p.active && holds && c.skip_separated {
        return PairOutcome::Skipped;
    }
    let (a0, a1) = c.ranges[i];
    let (b0, b1) = c.ranges[j];
    let (va, vb) = (&c.vertices[a0 as usize..a1 as usize], &c.vertices[b0 as usize..b1 as usize]);
    // The geometry, from the kept crossings while they hold, else from a full detection.
    let mut reused = false;
    let g = 'geometry: {
        if let Some(t) = p.crossings
            && p.active
            && holds
            && c.reuse_crossings
            && let Some(o) = overlap_from_crossings(va, vb, shift, &t, p.area_floor, c.penetration)
        {
            reused = true;
            break 'geometry contact_geometry(&o);
        }
        (p.ref_d, p.ref_angles) = (d, (bi.angle, bj.angle));
        match detect(p, va, vb, shift, (bi, bj), d, c.penetration) {
            Some(o) => contact_geometry(&o),
            None => {
                p.active = false;
                p.xi = 0.0;
                p.crossings = None;
                *out = PairForce::default();
                let circles_apart = d.length_squared() > p.reach * p.reach;
                let gap = if circles_apart { d.length() - p.reach } else { separation_lower_bound(va, vb, shift) };
                p.budget = gap - WAKE_MARGIN * p.reach;
                return if circles_apart { PairOutcome::CirclesApart } else { PairOutcome::Apart };
            }
        }
    };
    if !p.active {
        p.active = true;
        p.xi = 0.0;
    }
    let m = &c.materials[p.material as usize];
    let vi = point_velocity(bi.v, bi.w, g.point - bi.x);
    let vj = point_velocity(bj.v, bj.w, g.point - xj);
    let vc = vj - vi;
    let n = g.normal;
    let tan = DVec2::new(n.y, -n.x);
    let k = Kinematics { geometry: &g, v_n: vc.dot(n), v_t: vc.dot(tan), m_eff: p.m_eff, dt: c.dt };
    let law = c.law.force(&k, &mut p.xi, m);
    let (mut normal, mut tangential, sliding) = (law.normal, law.tangential, law.sliding);
    if !c.hooks.is_empty() {
        let (id_i, id_j) = (c.ids[i], c.ids[j]);
        let mut contact = ContactMut { normal, tangential, sliding, id_i, id_j, geometry: &g, material: m };
        for h in c.hooks {
            h.modify(&mut contact, &k);
        }
        (normal, tangential) = (contact.normal, contact.tangential);
    }
    if c.power {
        power.add(normal, tangential, sliding, &k, law.normal_damping, law.tangential_damping);
    }
    let f = normal * n + tangential * tan;
    // Torques as `ForceAccumulator::add` forms them: l × F with l = point − centre.
    let (li, lj) = (g.point - bi.x, g.point - xj);
    out.ends = [(-f, li.x * (-f.y) - li.y * (-f.x)), (f, lj.x * f.y - lj.y * f.x)];
    if let Some(r) = record {
        *r = PairRecord { geometry: g, force: ContactForce { normal, tangential, vector: f, sliding } };
    }
    if g.contained {
        PairOutcome::Contained
    } else if reused {
        PairOutcome::KnownCrossings
    } else {
        PairOutcome::Contact
    }
}
