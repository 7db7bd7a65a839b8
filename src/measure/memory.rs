//! How much of its tessellation a packing remembers: the share of its grain–grain contacts
//! that join two grains whose cells were neighbours in the tiling they were cut from
//! ([`crate::sample::adjacency`]).
//!
//! A packing that is the tiling closed again has a share of 1; in a packing whose grains
//! have changed neighbours it falls towards the chance level, about `z / N` for `N` grains of
//! `z` tessellation neighbours each (≈ 6/N). Only contacts between two grains of the
//! packing count (both ids among the listed pairs' ids); contacts with rigid walls that are
//! not packing grains (a compression box) do not.

use std::collections::HashSet;

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

use crate::components::{Contact, ContactGeometry, ContactPair};

/// The tessellation neighbours of a packing's grains (by id), kept in the world of a
/// simulation made from it.
#[derive(Resource, Clone, Debug, Default)]
pub struct TessellationNeighbours {
    pairs: HashSet<(u32, u32)>,
    ids: HashSet<u32>,
}

impl TessellationNeighbours {
    /// From the pairs `[a, b]` of grain ids (either order).
    pub fn new(pairs: impl IntoIterator<Item = [u64; 2]>) -> Self {
        let mut out = Self::default();
        for [a, b] in pairs {
            let (a, b) = (a as u32, b as u32);
            out.pairs.insert((a.min(b), a.max(b)));
            out.ids.extend([a, b]);
        }
        out
    }

    /// The pairs `[a, b]` (`a < b`), sorted.
    pub fn pairs(&self) -> Vec<[u64; 2]> {
        let mut v: Vec<[u64; 2]> = self.pairs.iter().map(|&(a, b)| [a as u64, b as u64]).collect();
        v.sort_unstable();
        v
    }

    /// Whether grains `a` and `b` were tessellation neighbours.
    pub fn adjacent(&self, a: u32, b: u32) -> bool {
        self.pairs.contains(&(a.min(b), a.max(b)))
    }

    /// The share among `contacts` (pairs of grain ids) between two grains of the packing.
    pub fn share(&self, contacts: impl IntoIterator<Item = (u32, u32)>) -> MemoryShare {
        let mut m = MemoryShare::default();
        for (a, b) in contacts {
            if self.ids.contains(&a) && self.ids.contains(&b) {
                m.contacts += 1;
                m.neighbour_contacts += usize::from(self.adjacent(a, b));
            }
        }
        m
    }
}

/// Contacts between tessellation neighbours among the contacts between grains of a packing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MemoryShare {
    /// Contacts whose grains were tessellation neighbours.
    pub neighbour_contacts: usize,
    /// Contacts between two grains of the packing.
    pub contacts: usize,
}

impl MemoryShare {
    /// `neighbour_contacts / contacts`; `None` without contacts.
    pub fn share(&self) -> Option<f64> {
        (self.contacts > 0).then(|| self.neighbour_contacts as f64 / self.contacts as f64)
    }
}

/// The memory share of the world's contacts, if the world holds [`TessellationNeighbours`].
pub fn memory_share(world: &World) -> Option<MemoryShare> {
    let t = world.get_resource::<TessellationNeighbours>()?;
    let Some(mut q) = world.try_query_filtered::<&ContactPair, With<Contact>>() else {
        return Some(MemoryShare::default());
    };
    Some(t.share(q.iter(world).map(|p| (p.id_i, p.id_j))))
}

/// The memory share in `bins` equal slabs of `[y_lo, y_hi)` (m), each contact counted in the
/// slab of its point of application (contacts outside are left out); `None` without
/// [`TessellationNeighbours`].
pub fn memory_share_by_height(world: &World, bins: usize, y_lo: f64, y_hi: f64) -> Option<Vec<MemoryShare>> {
    let t = world.get_resource::<TessellationNeighbours>()?;
    let mut out = vec![MemoryShare::default(); bins];
    let Some(mut q) = world.try_query_filtered::<(&ContactPair, &ContactGeometry), With<Contact>>() else {
        return Some(out);
    };
    let width = (y_hi - y_lo) / bins as f64;
    for (p, g) in q.iter(world) {
        let k = ((g.point.y - y_lo) / width).floor();
        if k >= 0.0 && (k as usize) < bins && t.ids.contains(&p.id_i) && t.ids.contains(&p.id_j) {
            out[k as usize].contacts += 1;
            out[k as usize].neighbour_contacts += usize::from(t.adjacent(p.id_i, p.id_j));
        }
    }
    Some(out)
}
