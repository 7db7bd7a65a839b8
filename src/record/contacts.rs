//! The contact network of one step as a CSV file: one row a contact, for force-chain
//! pictures and for stress or fabric computed outside polydem. A shear run writes
//! `contacts_start.csv` when shearing begins and `contacts_end.csv` at its end;
//! `polydem contacts OUT` writes the latter from a run's checkpoint.
//!
//! Columns (SI units; forces in N as everywhere in this 2-D model, i.e. per unit depth of
//! the grains' areal density):
//!
//! | column | meaning |
//! |---|---|
//! | `id_i`, `id_j` | the grains' stable ids, `id_i < id_j` |
//! | `wall_i`, `wall_j` | 1 when that grain belongs to a wall, else 0 |
//! | `x_i`, `y_i` | centroid of `i`, m (wrapped into the periodic cell) |
//! | `x_j`, `y_j` | centroid of the image of `j` next to `i`, m (so `x_j − x_i` is the branch vector) |
//! | `point_x`, `point_y` | point of application (overlap centroid), in `i`'s image frame, m |
//! | `normal_x`, `normal_y` | unit normal from `i` into `j` |
//! | `force_normal` | normal force, N (positive: repulsive) |
//! | `force_tangential` | tangential force along `t̂ = (n_y, −n_x)`, N |
//! | `sliding` | 1 when the tangential force is at the Coulomb limit |
//!
//! The force on `j` is `force_normal n̂ + force_tangential t̂`; `i` receives its opposite.
//! Centroids are those the step's contacts were computed from
//! ([`crate::measure::stress::GrainCentres`]), so the Rothenburg–Selvadurai stress summed
//! from this file is the run's `stress_*` columns for that step. Rows are sorted by
//! (`id_i`, `id_j`), so the file does not depend on storage order or thread count.

use bevy_ecs::prelude::*;
use glam::DVec2;
use std::io::Write;
use std::path::Path;

use crate::components::{Contact, ContactForce, ContactGeometry, ContactPair, WallMember};
use crate::measure::stress::GrainCentres;

/// The columns of a contacts file with their units and meaning (module docs).
pub const CONTACT_COLUMNS: [(&str, &str); 15] = [
    ("id_i", "the smaller grain id"),
    ("id_j", "the other grain id"),
    ("wall_i", "1 when grain i belongs to a wall, else 0"),
    ("wall_j", "1 when grain j belongs to a wall, else 0"),
    ("x_i", "m, centroid of i (wrapped into the periodic cell)"),
    ("y_i", "m, centroid of i"),
    ("x_j", "m, centroid of the image of j next to i (x_j − x_i is the branch vector)"),
    ("y_j", "m, centroid of the image of j next to i"),
    ("point_x", "m, point of application (overlap centroid), in i's image frame"),
    ("point_y", "m, point of application"),
    ("normal_x", "unit normal from i into j"),
    ("normal_y", "unit normal from i into j"),
    ("force_normal", "N, normal force (positive: repulsive)"),
    ("force_tangential", "N, tangential force along t = (n_y, −n_x)"),
    ("sliding", "1 when the tangential force is at the Coulomb limit"),
];

/// The header line of a contacts file (the names of [`CONTACT_COLUMNS`]).
pub fn contact_header() -> String {
    CONTACT_COLUMNS.map(|(name, _)| name).join(",")
}

/// One contact of the network (see the module documentation for the meaning of each field).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactRow {
    /// Stable id of `i` (the smaller).
    pub id_i: u32,
    /// Stable id of `j`.
    pub id_j: u32,
    /// Whether `i` is a wall member.
    pub wall_i: bool,
    /// Whether `j` is a wall member.
    pub wall_j: bool,
    /// Centroid of `i`, m.
    pub centre_i: DVec2,
    /// Centroid of `j`'s image next to `i`, m.
    pub centre_j: DVec2,
    /// Point of application, m.
    pub point: DVec2,
    /// Unit normal from `i` into `j`.
    pub normal: DVec2,
    /// Normal force, N (positive: repulsive).
    pub force_normal: f64,
    /// Tangential force along `t̂ = (n_y, −n_x)`, N.
    pub force_tangential: f64,
    /// At the Coulomb limit.
    pub sliding: bool,
}

/// The world's contacts as rows, sorted by (`id_i`, `id_j`). The contact entities must hold
/// the last step's forces (true between `run` calls of either pipeline).
pub fn contact_rows(world: &World) -> Vec<ContactRow> {
    let Some(mut q) = world.try_query_filtered::<(&ContactPair, &ContactGeometry, &ContactForce), With<Contact>>()
    else {
        return Vec::new();
    };
    let wall = |e: Entity| world.get::<WallMember>(e).is_some();
    let centres = GrainCentres::new(world);
    let mut rows: Vec<ContactRow> = q
        .iter(world)
        .map(|(p, g, f)| ContactRow {
            id_i: p.id_i,
            id_j: p.id_j,
            wall_i: wall(p.i),
            wall_j: wall(p.j),
            centre_i: centres.of(p.i, p.slot_i),
            centre_j: centres.of(p.j, p.slot_j) + p.shift,
            point: g.point,
            normal: g.normal,
            force_normal: f.normal,
            force_tangential: f.tangential,
            sliding: f.sliding,
        })
        .collect();
    rows.sort_by_key(|r| (r.id_i, r.id_j));
    rows
}

/// Write the world's contacts to `path` (CSV, header [`CONTACT_COLUMNS`], numbers as the
/// shortest text that reads back to the same f64); the number of contacts written.
pub fn write_contacts(world: &World, path: &Path) -> std::io::Result<usize> {
    let rows = contact_rows(world);
    let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "{}", contact_header())?;
    for r in &rows {
        let reals = [
            r.centre_i.x,
            r.centre_i.y,
            r.centre_j.x,
            r.centre_j.y,
            r.point.x,
            r.point.y,
            r.normal.x,
            r.normal.y,
            r.force_normal,
            r.force_tangential,
        ];
        let reals: Vec<String> = reals.iter().map(|x| format!("{x:e}")).collect();
        writeln!(
            out,
            "{},{},{},{},{},{}",
            r.id_i,
            r.id_j,
            u8::from(r.wall_i),
            u8::from(r.wall_j),
            reals.join(","),
            u8::from(r.sliding)
        )?;
    }
    out.flush()?;
    Ok(rows.len())
}
