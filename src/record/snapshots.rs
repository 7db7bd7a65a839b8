//! Snapshots of the contact network and the grain state as Parquet files (arrow-rs), at a
//! cadence of samples (`snapshots_every` steps, rounded to a multiple of the sampling
//! interval): `OUT/snapshots/contacts-STEP.parquet` and `OUT/snapshots/grains-STEP.parquet`,
//! `STEP` the steps completed, zero-padded to 12 digits.
//!
//! * **contacts**: the columns of the contact networks ([`super::contacts::CONTACT_COLUMNS`]),
//!   sorted by (`id_i`, `id_j`): ids `uint32`, wall flags and `sliding` `bool`, the rest
//!   `float64`;
//! * **grains**: `id`, `x`, `y` (m, centroid), `angle` (rad), `vx`, `vy` (m/s), `omega`
//!   (rad/s), `fx`, `fy` (N, contact forces of the last step), `torque` (N m), `wall`
//!   (0 free, 1 bottom, 2 top), sorted by id.
//!
//! Each column's unit is in its field's metadata (`unit`); the schema's metadata holds
//! `step`, `time` (s), `strain` and `stress_area` (m², the area `V` of the sample's
//! Rothenburg–Selvadurai stress, so that the contacts sum back to the series' stress). Floats
//! are stored exactly (no compression, no rounding).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, Float64Array, RecordBatch, UInt8Array, UInt32Array};
use arrow_schema::{DataType, Field, Schema};
use bevy_ecs::prelude::*;
use parquet::arrow::ArrowWriter;

use super::contacts::{CONTACT_COLUMNS, contact_rows};
use crate::components::{AngularVelocity, Force, ParticleId, Position, Torque, Velocity, WallMember};

/// The columns of a grains snapshot with their units.
pub const GRAIN_COLUMNS: [(&str, &str); 11] = [
    ("id", "stable grain id"),
    ("x", "m, centroid"),
    ("y", "m, centroid"),
    ("angle", "rad, rotation since the sample was made"),
    ("vx", "m/s"),
    ("vy", "m/s"),
    ("omega", "rad/s"),
    ("fx", "N, contact forces of the last step"),
    ("fy", "N, contact forces of the last step"),
    ("torque", "N m, contact torques of the last step"),
    ("wall", "0 free, 1 bottom wall, 2 top wall"),
];

/// Where and when a snapshot is taken.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SnapshotAt {
    /// Steps completed.
    pub step: u64,
    /// Simulated time, s.
    pub time: f64,
    /// Shear strain γ.
    pub strain: f64,
    /// Area of the stress average, m².
    pub stress_area: f64,
}

/// A grain's wall code: 0 for a free grain, else 1 + the index of its wall in `walls`.
pub fn wall_code(member: Option<&WallMember>, walls: &[Entity]) -> u8 {
    member.and_then(|m| walls.iter().position(|w| *w == m.0)).map_or(0, |k| k as u8 + 1)
}

/// The snapshot directory of a run in `out`.
pub fn directory(out: &Path) -> PathBuf {
    out.join("snapshots")
}

fn field(name: &str, unit: &str, t: DataType) -> Field {
    Field::new(name, t, false).with_metadata(HashMap::from([("unit".to_string(), unit.to_string())]))
}

fn schema(columns: &[(&str, &str)], types: impl Fn(&str) -> DataType, at: &SnapshotAt) -> Arc<Schema> {
    let fields: Vec<Field> = columns.iter().map(|(n, u)| field(n, u, types(n))).collect();
    let meta = HashMap::from([
        ("step".to_string(), at.step.to_string()),
        ("time".to_string(), format!("{:e}", at.time)),
        ("strain".to_string(), format!("{:e}", at.strain)),
        ("stress_area".to_string(), format!("{:e}", at.stress_area)),
    ]);
    Arc::new(Schema::new_with_metadata(fields, meta))
}

fn write(path: &Path, batch: &RecordBatch) -> std::io::Result<()> {
    let tmp = path.with_extension("parquet.part");
    let file = std::fs::File::create(&tmp)?;
    let mut w = ArrowWriter::try_new(file, batch.schema(), None).map_err(std::io::Error::other)?;
    w.write(batch).map_err(std::io::Error::other)?;
    w.close().map_err(std::io::Error::other)?;
    // Whole or absent: a stopped run leaves no half-written snapshot under the final name.
    std::fs::rename(&tmp, path)
}

fn f64s(v: impl Iterator<Item = f64>) -> ArrayRef {
    Arc::new(Float64Array::from_iter_values(v))
}

/// Write the contacts and grains snapshots of `world` at `at` into `dir`; the two paths.
pub fn write_snapshot(
    world: &mut World,
    walls: [Entity; 2],
    at: &SnapshotAt,
    dir: &Path,
) -> std::io::Result<[PathBuf; 2]> {
    std::fs::create_dir_all(dir)?;
    let rows = contact_rows(world);
    let contact_type = |n: &str| match n {
        "id_i" | "id_j" => DataType::UInt32,
        "wall_i" | "wall_j" | "sliding" => DataType::Boolean,
        _ => DataType::Float64,
    };
    let columns: Vec<ArrayRef> = vec![
        Arc::new(UInt32Array::from_iter_values(rows.iter().map(|r| r.id_i))),
        Arc::new(UInt32Array::from_iter_values(rows.iter().map(|r| r.id_j))),
        Arc::new(BooleanArray::from_iter(rows.iter().map(|r| Some(r.wall_i)))),
        Arc::new(BooleanArray::from_iter(rows.iter().map(|r| Some(r.wall_j)))),
        f64s(rows.iter().map(|r| r.centre_i.x)),
        f64s(rows.iter().map(|r| r.centre_i.y)),
        f64s(rows.iter().map(|r| r.centre_j.x)),
        f64s(rows.iter().map(|r| r.centre_j.y)),
        f64s(rows.iter().map(|r| r.point.x)),
        f64s(rows.iter().map(|r| r.point.y)),
        f64s(rows.iter().map(|r| r.normal.x)),
        f64s(rows.iter().map(|r| r.normal.y)),
        f64s(rows.iter().map(|r| r.force_normal)),
        f64s(rows.iter().map(|r| r.force_tangential)),
        Arc::new(BooleanArray::from_iter(rows.iter().map(|r| Some(r.sliding)))),
    ];
    let batch =
        RecordBatch::try_new(schema(&CONTACT_COLUMNS, contact_type, at), columns).map_err(std::io::Error::other)?;
    let contacts = dir.join(format!("contacts-{:012}.parquet", at.step));
    write(&contacts, &batch)?;

    let mut q = world.query::<(
        &ParticleId,
        &Position,
        &crate::components::Angle,
        &Velocity,
        &AngularVelocity,
        &Force,
        &Torque,
        Option<&WallMember>,
    )>();
    let mut g: Vec<_> = q.iter(world).collect();
    g.sort_by_key(|r| r.0.0);
    let wall = |m: Option<&WallMember>| wall_code(m, &walls);
    let grain_type = |n: &str| match n {
        "id" => DataType::UInt32,
        "wall" => DataType::UInt8,
        _ => DataType::Float64,
    };
    let columns: Vec<ArrayRef> = vec![
        Arc::new(UInt32Array::from_iter_values(g.iter().map(|r| r.0.0))),
        f64s(g.iter().map(|r| r.1.0.x)),
        f64s(g.iter().map(|r| r.1.0.y)),
        f64s(g.iter().map(|r| r.2.0)),
        f64s(g.iter().map(|r| r.3.0.x)),
        f64s(g.iter().map(|r| r.3.0.y)),
        f64s(g.iter().map(|r| r.4.0)),
        f64s(g.iter().map(|r| r.5.0.x)),
        f64s(g.iter().map(|r| r.5.0.y)),
        f64s(g.iter().map(|r| r.6.0)),
        Arc::new(UInt8Array::from_iter_values(g.iter().map(|r| wall(r.7)))),
    ];
    let batch = RecordBatch::try_new(schema(&GRAIN_COLUMNS, grain_type, at), columns).map_err(std::io::Error::other)?;
    let grains = dir.join(format!("grains-{:012}.parquet", at.step));
    write(&grains, &batch)?;
    Ok([contacts, grains])
}
