//! Grains from a packing file into a builder: every grain of a [`Packing`] with its id,
//! velocities and the packing's material (its density and, when recorded, its contact
//! parameters; otherwise the default material).

use crate::prelude::*;
use crate::sample::Packing;

/// Spawn every grain of `packing` (ids kept) and make its material the builder's only one:
/// the recorded material, or the default with the packing's density. Grains tagged as wall
/// grains are spawned as free grains too (an experiment makes its own walls). Returns the
/// entities in file order.
pub fn spawn_packing(b: &mut SimulationBuilder, packing: &Packing) -> Vec<Entity> {
    let mut material = packing.material.unwrap_or_default();
    material.density = packing.density;
    b.materials(vec![material]);
    let mut out = Vec::with_capacity(packing.grains.len());
    for g in &packing.grains {
        let mut spec = GrainSpec::new(g.vertices.clone());
        spec.id = Some(g.id as u32);
        spec.velocity = g.velocity.unwrap_or(DVec2::ZERO);
        spec.angular_velocity = g.angular_velocity.unwrap_or(0.0);
        out.push(b.spawn_grain(spec));
    }
    out
}
