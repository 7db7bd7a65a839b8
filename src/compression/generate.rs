//! The whole sample preparation: loose sample → compression → packing with its record.
//!
//! [`generate`] runs [`loose_sample`], the agitation when asked for ([`super::agitate()`]) and
//! [`compress`], measures the final packing
//! ([`crate::measure`]: Rothenburg–Selvadurai stress over the box area, coordination, void
//! ratio, the share of contacts between tessellation neighbours) and writes it as a [`Packing`]: grains in the box frame (the left and bottom
//! inner wall faces at x = 0 and y = 0), box = the area between the walls' inner faces
//! (not periodic), `material` = the experiment's (friction μ), `preparation` = the record.

use bevy_ecs::prelude::*;
use glam::DVec2;

use super::agitate::agitate;
use super::run::{CompressError, CompressParams, Compressed, compress};
use crate::measure::{ContactStress, Coordination, contact_stress, coordination, memory_share};
use crate::prelude::*;
use crate::sample::loose::{LooseError, LooseParams, LooseSample, loose_sample};
use crate::sample::packing_file::{GrainRecord, Packing};
use crate::sample::preparation::Preparation;
use crate::sample::tessellation::Domain;

/// Why a sample could not be generated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GenerateError {
    /// The loose sample could not be made.
    #[error("{0}")]
    Loose(LooseError),
    /// The compression failed.
    #[error("{0}")]
    Compress(CompressError),
}

/// A generated sample.
pub struct Generated {
    /// The packing (what `polydem generate` writes).
    pub packing: Packing,
    /// The loose sample it came from (after the agitation, when there was one).
    pub loose: LooseSample,
    /// The compression (simulation at the end, box state, steps, wall time).
    pub compressed: Compressed,
    /// Stress of the final packing, N/m.
    pub stress: ContactStress,
    /// Contact statistics of the final packing (rattlers: fewer than 2 contacts).
    pub coordination: Coordination,
    /// Wall time of the loose sample, s.
    pub loose_time: f64,
    /// The agitation, when there was one.
    pub agitated: Option<super::agitate::Agitated>,
}

impl Generated {
    /// Void ratio `e = V_T/V_S − 1` (`V_T` = box area between the walls, `V_S` = grain area).
    pub fn void_ratio(&self) -> f64 {
        self.compressed.state.area() / self.loose.solid_area - 1.0
    }
}

/// Make, compress and measure a sample.
pub fn generate(lp: &LooseParams, cp: &CompressParams) -> Result<Generated, GenerateError> {
    let t0 = std::time::Instant::now();
    let mut loose = loose_sample(lp).map_err(GenerateError::Loose)?;
    let loose_time = t0.elapsed().as_secs_f64();
    let agitated = match &cp.agitation {
        Some(a) => Some(agitate(&mut loose, a, cp, lp.tessellation.seed).map_err(GenerateError::Compress)?),
        None => None,
    };
    let mut compressed = compress(&loose, cp).map_err(GenerateError::Compress)?;
    let memory = memory_share(&compressed.sim.world).and_then(|m| m.share());
    let state = compressed.state;
    let stress = contact_stress(&compressed.sim.world, state.area());
    let coordination = coordination(&compressed.sim.world, 2);
    let t = stress.total();
    let prep = Preparation {
        orientation: lp.orientation.name().into(),
        aspect: if lp.orientation.stretches() { lp.aspect } else { 1.0 },
        spread: loose.spread,
        pressure: cp.pressure,
        compression_friction: 0.0,
        wall_pressures: state.pressures,
        stress: [t.xx, t.xy, t.yx, t.yy],
        void_ratio: state.area() / loose.solid_area - 1.0,
        coordination: coordination.mean,
        kinetic: compressed.kinetic,
        steps: compressed.steps,
        dt: compressed.sim.clock().dt,
        relaxed_from: compressed.relaxed_from,
        agitation: agitated.map(|a| a.displacement),
        agitation_steps: agitated.map(|a| a.steps),
        hold_rotations: cp.hold_rotations,
        affine_until: compressed.affine_until,
        tessellation_memory: memory,
    };
    let origin = DVec2::new(state.faces[0], state.faces[2]);
    let domain = Domain { width: state.width, height: state.height, periodic_x: false, periodic_y: false };
    let grains = grain_records(&mut compressed, origin);
    let packing = Packing {
        material: Some(cp.material),
        preparation: Some(prep),
        grains,
        tessellation_neighbours: Some(loose.neighbours.iter().map(|&[a, b]| [a as u64, b as u64]).collect()),
        ..Packing::new(domain, loose.mean_diameter, cp.material.density, lp.tessellation.seed, &[])
    };
    Ok(Generated { packing, loose, compressed, stress, coordination, loose_time, agitated })
}

/// Free grains in id order, world vertices shifted by `−origin` (m).
fn grain_records(c: &mut Compressed, origin: DVec2) -> Vec<GrainRecord> {
    let world = &mut c.sim.world;
    let mut q = world
        .query_filtered::<(&ParticleId, &Shape, &Position, &Angle, &Velocity, &AngularVelocity), Without<WallMember>>();
    let mut rows: Vec<_> = q
        .iter(world)
        .map(|(id, s, x, a, v, w)| {
            let rot = DVec2::from_angle(a.0);
            let vertices = s.0.vertices.iter().map(|p| x.0 + rot.rotate(*p) - origin).collect();
            let initial = c.initial_angles.get(id.0 as usize).copied().unwrap_or(0.0);
            GrainRecord {
                id: id.0 as u64,
                vertices,
                velocity: Some(v.0),
                angular_velocity: Some(w.0),
                angle: Some(initial + a.0),
                wall: None,
            }
        })
        .collect();
    rows.sort_by_key(|r| r.id);
    rows
}
