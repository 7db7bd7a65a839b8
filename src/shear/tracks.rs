//! Single-grain tracks: the position and angle of a fixed set of free grains at every
//! sample, written to `tracks.csv` (config key `track`: how many grains; 0, the default,
//! writes nothing). Columns: `step,strain,id,x,y,angle,long_axis` — centroid (m, x wrapped
//! into the periodic cell), accumulated rotation since the packing (rad, unbounded) and the
//! long-axis direction (degrees in [0°, 180°), [`crate::measure::grain_orientation_deg`]).
//!
//! The grains are `track` free grains spread evenly over the free ids in increasing order
//! (every `N_free/track`-th), so the set depends only on the packing and the wall layers.
//! With `track_band = [low, high]` they are spread over the free grains whose centroid lies
//! between those fractions of h (between the wall layers' centroid lines) when the tracks
//! begin. The set is kept in the checkpoint. A resumed run keeps the rows up to its
//! checkpoint's last sample and appends; rows neither repeat nor skip.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::Path;

use bevy_ecs::prelude::*;

use crate::measure::grain_orientation_deg;
use crate::prelude::*;

/// The columns of `tracks.csv` with their units.
pub const TRACK_COLUMNS: [(&str, &str); 7] = [
    ("step", "steps completed at the sample"),
    ("strain", "γ of the sample"),
    ("id", "grain id"),
    ("x", "m, centroid (wrapped into the periodic cell)"),
    ("y", "m, centroid"),
    ("angle", "rad, accumulated rotation since the packing (unbounded)"),
    ("long_axis", "degrees in [0, 180), long-axis direction"),
];

/// `count` free grains spread evenly over the free ids (those in `band` of the height when
/// given), sorted.
fn choose(world: &mut World, count: usize, band: Option<[f64; 2]>) -> Vec<u32> {
    let members: Vec<(Entity, glam::DVec2)> =
        world.query::<(&WallMember, &Position)>().iter(world).map(|(m, x)| (m.0, x.0)).collect();
    let geometry = world.get_resource::<super::ShearGeometry>();
    let lines = geometry.map(|g| super::measure::layer_heights(g, &members));
    let inside = |y: f64| match (band, lines) {
        (Some([low, high]), Some((bottom, top))) => (low..=high).contains(&((y - bottom) / (top - bottom))),
        _ => true,
    };
    let mut free: Vec<u32> = world
        .query_filtered::<(&ParticleId, &Position), Without<WallMember>>()
        .iter(world)
        .filter(|(_, x)| inside(x.0.y))
        .map(|(id, _)| id.0)
        .collect();
    free.sort_unstable();
    let count = count.min(free.len());
    (0..count).map(|k| free[k * free.len() / count]).collect()
}

/// The open `tracks.csv` and the ids it follows.
pub struct Tracks {
    ids: Vec<u32>,
    out: BufWriter<File>,
}

impl Tracks {
    /// Open `path` for the grains in `tracked`, first chosen into it (`count` grains of
    /// `world`, within `band` when given) when it is empty; rows of an existing file with a
    /// step above `keep_through` are dropped (a resumed run writes them again).
    pub fn open(
        path: &Path,
        world: &mut World,
        count: usize,
        band: Option<[f64; 2]>,
        tracked: &mut Vec<u32>,
        keep_through: u64,
    ) -> std::io::Result<Self> {
        if tracked.is_empty() {
            *tracked = choose(world, count, band);
        }
        let ids = tracked.clone();
        let mut kept = Vec::new();
        if let Ok(f) = File::open(path) {
            for line in BufReader::new(f).lines().skip(1) {
                let line = line?;
                let step = line.split(',').next().and_then(|s| s.parse::<u64>().ok());
                if step.is_some_and(|s| s <= keep_through) {
                    kept.push(line);
                }
            }
        }
        let mut out = BufWriter::new(File::create(path)?);
        writeln!(out, "{}", TRACK_COLUMNS.map(|(name, _)| name).join(","))?;
        for line in kept {
            writeln!(out, "{line}")?;
        }
        out.flush()?;
        Ok(Self { ids, out })
    }

    /// Append the tracked grains' rows for this sample.
    pub fn push(&mut self, world: &mut World, step: u64, strain: f64) -> std::io::Result<()> {
        let mut q = world.query_filtered::<(&ParticleId, &Position, &Angle, &Shape), Without<WallMember>>();
        let mut rows: Vec<(u32, String)> = q
            .iter(world)
            .filter(|(id, ..)| self.ids.binary_search(&id.0).is_ok())
            .map(|(id, x, a, s)| {
                let axis = grain_orientation_deg(&s.0, a.0);
                (id.0, format!("{step},{strain:e},{},{:e},{:e},{:e},{axis:e}", id.0, x.0.x, x.0.y, a.0))
            })
            .collect();
        rows.sort_by_key(|r| r.0);
        for (_, r) in rows {
            writeln!(self.out, "{r}")?;
        }
        self.out.flush()
    }
}
