//! Detection: the grains gathered into [`GrainTable`], every pair by brute force (minimum
//! image, wall–wall pairs left out), the full clip of every candidate, contact entities
//! created, updated and removed.

use polydem::prelude::*;
use rayon::prelude::*;
use std::cell::RefCell;

/// A pair whose bounding circles overlap.
#[derive(Clone, Copy, Debug)]
pub struct CandidatePair {
    /// Slot of the grain with the smaller id.
    pub i: u32,
    /// Slot of the other.
    pub j: u32,
    /// Periodic shift added to `j`'s coordinates, m.
    pub shift_x: f64,
}

/// Candidate pairs of this step.
#[derive(Resource, Default)]
pub struct CandidatePairs(pub Vec<CandidatePair>);

/// The overlap of each candidate (same index).
#[derive(Resource, Default)]
pub struct NarrowResults(pub Vec<Option<Overlap>>);

/// Rebuild [`GrainTable`] from the grain components (query order, deterministic).
#[allow(clippy::type_complexity)]
pub fn prepare_grain_table(
    grains: Query<(
        Entity,
        &ParticleId,
        &Shape,
        &Position,
        &Angle,
        &Velocity,
        &AngularVelocity,
        &Mass,
        &MaterialId,
        Option<&WallMember>,
    )>,
    mut table: ResMut<GrainTable>,
) {
    table.clear();
    for (e, id, shape, x, a, v, w, m, mat, wall) in &grains {
        let (s, c) = a.0.sin_cos();
        let start = table.vertices.len() as u32;
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        let mut r2: f64 = 0.0;
        for p in &shape.0.vertices {
            let q = DVec2::new(c * p.x - s * p.y, s * p.x + c * p.y);
            r2 = r2.max(q.length_squared());
            let q = q + x.0;
            lo = lo.min(q);
            hi = hi.max(q);
            table.vertices.push(q);
        }
        let end = table.vertices.len() as u32;
        table.vertex_range.push((start, end));
        table.entity.push(e);
        table.id.push(id.0);
        table.position.push(x.0);
        table.velocity.push(v.0);
        table.angular_velocity.push(w.0);
        table.mass.push(m.0);
        table.material.push(mat.0);
        table.wall.push(wall.map(|w| w.0));
        table.aabb_min.push(lo);
        table.aabb_max.push(hi);
        table.radius.push(r2.sqrt());
        table.area.push(shape.0.area());
    }
}

/// Every pair of grains, not both wall members, whose bounding circles overlap at the
/// minimum image.
pub fn brute_force_pairs(table: Res<GrainTable>, params: Res<SimParams>, mut pairs: ResMut<CandidatePairs>) {
    let t = &*table;
    pairs.0.clear();
    for a in 0..t.len() {
        for b in a + 1..t.len() {
            if t.wall[a].is_some() && t.wall[b].is_some() {
                continue;
            }
            let (i, j) = if t.id[a] < t.id[b] { (a, b) } else { (b, a) };
            let shift_x = params.periodic_x.map_or(0.0, |p| p.min_image_shift(t.position[i].x, t.position[j].x));
            let d = t.position[j] + DVec2::new(shift_x, 0.0) - t.position[i];
            let r = t.radius[i] + t.radius[j];
            if d.length_squared() <= r * r {
                pairs.0.push(CandidatePair { i: i as u32, j: j as u32, shift_x });
            }
        }
    }
}

thread_local! {
    static SHIFTED: RefCell<Vec<DVec2>> = RefCell::new(Vec::with_capacity(32));
}

/// Overlap of candidate pair `p` in the table, in `i`'s frame (`j` shifted by the image).
fn pair_overlap(t: &GrainTable, p: &CandidatePair) -> Option<Overlap> {
    let (i, j) = (p.i as usize, p.j as usize);
    let floor = polydem::engine::AREA_FLOOR_FRACTION * t.area[i].min(t.area[j]);
    let a = t.polygon(i);
    if p.shift_x == 0.0 {
        overlap_convex(a, t.polygon(j), floor)
    } else {
        SHIFTED.with(|buf| {
            let mut b = buf.borrow_mut();
            b.clear();
            let s = DVec2::new(p.shift_x, 0.0);
            b.extend(t.polygon(j).iter().map(|q| *q + s));
            overlap_convex(a, &b, floor)
        })
    }
}

/// The overlap of every candidate pair, clipped in full.
pub fn narrow_phase(table: Res<GrainTable>, pairs: Res<CandidatePairs>, mut results: ResMut<NarrowResults>) {
    let t = &*table;
    let out = &mut results.0;
    out.clear();
    out.resize(pairs.0.len(), None);
    const CHUNK: usize = 64;
    out.par_chunks_mut(CHUNK).zip(pairs.0.par_chunks(CHUNK)).for_each(|(r, p)| {
        for (r, p) in r.iter_mut().zip(p) {
            *r = pair_overlap(t, p);
        }
    });
}

/// Synchronise contact entities with this step's overlaps.
#[allow(clippy::too_many_arguments)]
pub fn sync_contacts(
    mut commands: Commands,
    clock: Res<Clock>,
    table: Res<GrainTable>,
    pairs: Res<CandidatePairs>,
    results: Res<NarrowResults>,
    mut index: ResMut<ContactIndex>,
    mut diag: ResMut<Diagnostics>,
    mut contacts: Query<(Entity, &mut ContactPair, &mut ContactGeometry), With<Contact>>,
) {
    let step = clock.step;
    let mut contained = 0u64;
    for (p, r) in pairs.0.iter().zip(&results.0) {
        let Some(o) = r else { continue };
        let (i, j) = (p.i as usize, p.j as usize);
        let geometry = polydem::engine::contact_geometry(o);
        contained += geometry.contained as u64;
        let pair = ContactPair {
            i: table.entity[i],
            j: table.entity[j],
            slot_i: p.i,
            slot_j: p.j,
            shift: DVec2::new(p.shift_x, 0.0),
            id_i: table.id[i],
            id_j: table.id[j],
            seen_step: step,
        };
        let key = pair_key(pair.id_i, pair.id_j);
        if let Some(&e) = index.0.get(&key)
            && let Ok((_, mut cp, mut cg)) = contacts.get_mut(e)
        {
            *cp = pair;
            *cg = geometry;
            continue;
        }
        let e = commands.spawn((Contact, pair, geometry, TangentialSpring(0.0), ContactForce::default())).id();
        index.0.insert(key, e);
    }
    if contained > 0 {
        diag.contained_contacts += contained;
        diag.note_step(step);
    }
    // Remove contacts not seen this step (query order: deterministic).
    for (e, cp, _) in &contacts {
        if cp.seen_step != step {
            index.0.remove(&pair_key(cp.id_i, cp.id_j));
            commands.entity(e).despawn();
        }
    }
}
