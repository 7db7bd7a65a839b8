//! One frame of the assembly, gathered from the world for the writers: every grain (free and
//! wall) in [`ParticleId`] order with its world-frame outline, and every contact with the
//! segment between the two grain centres. State as the integrator left it at the end of
//! the step (after the corrector); SI units, f64.

use bevy_ecs::prelude::*;
use bevy_ecs::system::SystemParam;
use glam::DVec2;
use std::collections::HashMap;

use crate::measure::RotationReference;
use crate::prelude::*;

/// One grain of a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GrainState {
    /// Stable id.
    pub id: u32,
    /// Whether the grain belongs to a wall.
    pub wall: bool,
    /// Centroid, m (wrapped into the periodic cell).
    pub position: DVec2,
    /// Velocity, m/s.
    pub velocity: DVec2,
    /// Angular velocity, rad/s.
    pub angular_velocity: f64,
    /// Accumulated rotation since [`RotationReference`] (since spawn without one), rad.
    pub rotation: f64,
    /// Contacts of this grain in the frame.
    pub contacts: u32,
    /// Area-equivalent diameter `√(4A/π)`, m.
    pub diameter: f64,
}

/// One contact of a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactState {
    /// Index of grain `i` in [`Frame::grains`].
    pub i: usize,
    /// Index of grain `j`.
    pub j: usize,
    /// Centre of `i`, m.
    pub a: DVec2,
    /// Centre of `j`'s image next to `i` (periodic shift applied), m.
    pub b: DVec2,
    /// Normal force (positive = repulsive), N.
    pub normal: f64,
    /// Tangential force along `t̂`, N.
    pub tangential: f64,
}

/// A frame: grains in id order, their outlines, contacts in query order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// Steps completed at the end of this step.
    pub step: u64,
    /// Simulated time at the end of this step, s.
    pub time: f64,
    /// Grains, sorted by id.
    pub grains: Vec<GrainState>,
    /// World-frame vertices of all grains, concatenated in grain order, m.
    pub vertices: Vec<DVec2>,
    /// Start of each grain's vertices in `vertices`; one more entry than grains.
    pub vertex_start: Vec<usize>,
    /// Contacts.
    pub contacts: Vec<ContactState>,
}

impl Frame {
    /// World-frame outline of grain `k` (counter-clockwise, not closed), m.
    pub fn outline(&self, k: usize) -> &[DVec2] {
        &self.vertices[self.vertex_start[k]..self.vertex_start[k + 1]]
    }

    /// Mean normal force over all contacts, N (0 without contacts).
    pub fn mean_normal_force(&self) -> f64 {
        if self.contacts.is_empty() {
            return 0.0;
        }
        self.contacts.iter().map(|c| c.normal).sum::<f64>() / self.contacts.len() as f64
    }
}

/// What a frame is gathered from.
#[derive(SystemParam)]
pub struct FrameQuery<'w, 's> {
    /// The clock.
    pub clock: Res<'w, Clock>,
    grains: Query<
        'w,
        's,
        (
            Entity,
            &'static ParticleId,
            &'static Shape,
            &'static Position,
            &'static Angle,
            &'static Velocity,
            &'static AngularVelocity,
            Has<WallMember>,
        ),
    >,
    contacts: Query<'w, 's, (&'static ContactPair, &'static ContactForce), With<Contact>>,
    reference: Option<Res<'w, RotationReference>>,
}

impl FrameQuery<'_, '_> {
    /// Gather the current state into `frame`, reusing its buffers.
    pub fn gather(&self, frame: &mut Frame) {
        frame.step = self.clock.step;
        frame.time = self.clock.time;
        let mut rows: Vec<_> = self.grains.iter().collect();
        rows.sort_by_key(|r| r.1.0);
        frame.grains.clear();
        frame.vertices.clear();
        frame.vertex_start.clear();
        frame.contacts.clear();
        let mut index: HashMap<Entity, usize> = HashMap::with_capacity(rows.len());
        for (k, (e, id, shape, x, a, v, w, wall)) in rows.into_iter().enumerate() {
            index.insert(e, k);
            frame.vertex_start.push(frame.vertices.len());
            let r = DVec2::from_angle(a.0);
            frame.vertices.extend(shape.0.vertices.iter().map(|p| x.0 + r.rotate(*p)));
            let area = polygon_area(&shape.0.vertices);
            frame.grains.push(GrainState {
                id: id.0,
                wall,
                position: x.0,
                velocity: v.0,
                angular_velocity: w.0,
                rotation: if wall { 0.0 } else { a.0 - self.reference.as_ref().map_or(0.0, |r| r.of(id.0)) },
                contacts: 0,
                diameter: (4.0 * area / std::f64::consts::PI).sqrt(),
            });
        }
        frame.vertex_start.push(frame.vertices.len());
        for (pair, force) in &self.contacts {
            let (Some(&i), Some(&j)) = (index.get(&pair.i), index.get(&pair.j)) else { continue };
            frame.grains[i].contacts += 1;
            frame.grains[j].contacts += 1;
            let a = frame.grains[i].position;
            let b = frame.grains[j].position + pair.shift;
            frame.contacts.push(ContactState { i, j, a, b, normal: force.normal, tangential: force.tangential });
        }
    }
}
