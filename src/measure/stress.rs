//! The Rothenburg–Selvadurai (1981) stress tensor of a packing.
//!
//! For grain–grain contacts the classic form is
//!
//! ```text
//! σ_ij = (1/V) Σ_c l_i f_j ,
//! ```
//!
//! `l` the branch vector from the centroid of grain `i` to that of grain `j` (periodic image
//! corrected with the contact's shift), `f` the contact force on `j` (N), `V` the area
//! (m²). Compression is positive: a repulsive force points along `l`.
//!
//! The same sum written per grain is `σ = −(1/V) Σ_p Σ_{c ∋ p} (x_c − x_p) ⊗ f_{c→p}`
//! (`x_c` the point of application, `x_p` the grain's centroid): for a grain–grain contact
//! the two terms add up to `(x_j − x_i) ⊗ f = l ⊗ f`, whatever `x_c`. That form also handles
//! **contacts with walls**, whose "centroid" is meaningless for a branch vector: only the
//! free grain's term is kept. For a packing in static equilibrium inside walls the
//! per-grain sum equals the boundary stress `(1/V) Σ_walls x ⊗ F` exactly, which is why
//! the wall pressure and `σ` agree (tested to < 2 % after compression, and in the biaxial test).
//!
//! **Which V.** The caller passes it. For a box closed by walls it is the area between the
//! walls' inner faces (the total volume `V_T` of the void ratio), so that `σ_xx` is the
//! pressure on the side walls; for a periodic cell, the cell area between the wall layers.
//!
//! Positions are taken from [`GrainTable`] (the state the contact geometry and forces of
//! the last step were computed from) when it matches the contact's slots, else from the
//! grains' [`Position`] components.

use bevy_ecs::prelude::*;
use glam::DVec2;

use super::tensor2::Tensor2;
use crate::prelude::*;

/// The stress of a packing split by contact type, N/m (compression positive).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactStress {
    /// `(1/V) Σ l ⊗ f` over grain–grain contacts (branch vectors, image corrected).
    pub grain_grain: Tensor2,
    /// `−(1/V) Σ (x_c − x_p) ⊗ f_{c→p}` over grain–wall contacts, free grain's term only.
    pub grain_wall: Tensor2,
    /// Number of grain–grain contacts.
    pub grain_grain_contacts: usize,
    /// Number of grain–wall contacts.
    pub grain_wall_contacts: usize,
}

impl ContactStress {
    /// The total stress `σ`, N/m.
    pub fn total(&self) -> Tensor2 {
        self.grain_grain + self.grain_wall
    }
}

/// The Rothenburg–Selvadurai stress of the world's contacts over area `area` (m²).
/// Contacts between two wall members (none exist with the default broad phase) are
/// ignored. See the module documentation for the formula and the choice of `V`.
pub fn contact_stress(world: &World, area: f64) -> ContactStress {
    let Some(mut q) = world.try_query::<(&ContactPair, &ContactGeometry, &ContactForce)>() else {
        return ContactStress::default();
    };
    let centres = GrainCentres::new(world);
    let centre = |e: Entity, slot: u32| centres.of(e, slot);
    let free = |e: Entity, _slot: u32| world.get::<WallMember>(e).is_none();
    stress_of_contacts(q.iter(world), centre, free, area)
}

/// The centroids (m) of grains in the state the last step's contacts were computed from,
/// with the world's [`GrainTable`] looked up once rather than per contact.
pub struct GrainCentres<'w> {
    world: &'w World,
    table: Option<&'w GrainTable>,
}

impl<'w> GrainCentres<'w> {
    /// The centroid source of `world`.
    pub fn new(world: &'w World) -> Self {
        Self { world, table: world.get_resource::<GrainTable>() }
    }

    /// The centroid (m) of grain `e`: [`GrainTable`]'s position when its `slot` holds `e`,
    /// else the grain's [`Position`] (origin for an entity without one).
    pub fn of(&self, e: Entity, slot: u32) -> DVec2 {
        if let Some(t) = self.table
            && t.entity.get(slot as usize) == Some(&e)
        {
            return t.position[slot as usize];
        }
        self.world.get::<Position>(e).map_or(DVec2::ZERO, |p| p.0)
    }
}

/// The same sum over any contacts: `centre(entity, slot)` gives a grain's centroid (m) and
/// `free(entity, slot)` whether it is a free grain (not a wall member). Usable inside a
/// system, with the [`GrainTable`] as the source of both.
pub fn stress_of_contacts<'a>(
    contacts: impl Iterator<Item = (&'a ContactPair, &'a ContactGeometry, &'a ContactForce)>,
    centre: impl Fn(Entity, u32) -> DVec2,
    free: impl Fn(Entity, u32) -> bool,
    area: f64,
) -> ContactStress {
    let mut out = ContactStress::default();
    let (mut gg, mut gw) = (Tensor2::default(), Tensor2::default());
    for (p, g, f) in contacts {
        let xi = centre(p.i, p.slot_i);
        let xj = centre(p.j, p.slot_j) + p.shift;
        match (free(p.i, p.slot_i), free(p.j, p.slot_j)) {
            (true, true) => {
                gg += Tensor2::outer(xj - xi, f.vector);
                out.grain_grain_contacts += 1;
            }
            // Σ (x_c − x_p) ⊗ f_on_p, with f_on_j = +f and f_on_i = −f.
            (true, false) => {
                gw += Tensor2::outer(g.point - xi, -f.vector);
                out.grain_wall_contacts += 1;
            }
            (false, true) => {
                gw += Tensor2::outer(g.point - xj, f.vector);
                out.grain_wall_contacts += 1;
            }
            (false, false) => {}
        }
    }
    out.grain_grain = gg * (1.0 / area);
    out.grain_wall = gw * (-1.0 / area);
    out
}
