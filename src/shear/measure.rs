//! Macroscopic measurements of the shear cell, as a system in `StepSet::Measure` that runs
//! every `n` steps and writes the [`MacroSample`] resource (no I/O).
//!
//! Definitions (all documented in the output files too):
//! * height `h` = mean centroid height of the top wall's grains − that of the bottom's;
//! * the top wall moves towards `sense · x` (default −x, see [`ShearGeometry::sense`]);
//! * strain `γ = sense · (D_top − D_bottom)/h₀`, D the walls' x displacements since shear
//!   began, h₀ the height when shear began;
//! * shear force `F_s = −sense · F_x` on the top wall (the grains' resistance to its motion),
//!   `F_s,bottom = sense · F_x` on the bottom wall; normal force = `F_y` of the grains on the top
//!   wall (balances the imposed F_n on average); friction = `F_s/F_n` with the imposed F_n;
//! * void ratio `e = V_T/V_S − 1` with `V_T = L h` and `V_S` = area of the free grains +
//!   half the area of the wall grains (the centroid lines cut the wall layers in about half);
//! * coordination: the paper's `C_m = tr F` over **all** free grains (rattlers included,
//!   contacts with wall grains counted for the free grain) is taken from the fabric
//!   ([`crate::measure::MicroTensors`]) when the series row is made; this sample keeps
//!   `coordination_no_rattlers`, the mean number of contacts of the free grains that have at
//!   least two (grains with 0 or 1 contact excluded; their share is reported);
//! * kinetic energy of the free grains, J (2D: per unit depth of the areal density);
//! * damping share = `Σ(−m ν_b v_x)/F_s` over free grains: the part of the shear force that
//!   background damping takes;
//! * stress of the free grains (see [`MacroSample::stress`]) over the volume between the
//!   wall layers' **inner contact surfaces** ([`contact_surfaces`]): `V = L h_σ`, with
//!   `h_σ` the distance between the heights at which the two walls' normal loads act on the
//!   free grains. For a packing in static equilibrium this makes `σ_yy = F_n/L` exactly
//!   (the per-grain form of the stress reduces to the wall terms; module docs of
//!   [`crate::measure::stress`]); the distance between the centroid lines, `h`, includes about
//!   one grain diameter of the wall layers and gave `σ_yy ≈ 0.95 p` in a 30 d cell.
//! * [`follow_walls`] moves the layers of the rotation profile with the walls: their bounds
//!   are the current centroid lines of the wall layers, read at the start of every strain
//!   increment, so heights are relative to the current `h` and no grain leaves the profile
//!   as the sample dilates.

use bevy_ecs::prelude::*;
use glam::DVec2;

use crate::measure::{MeasureEvery, ShearStrain, stress::stress_of_contacts};
use crate::prelude::*;
use crate::simulation::{Plugin, SimulationBuilder};

/// Fixed geometry and loading of the cell, and the reference state of the shear phase.
#[derive(Resource, Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShearGeometry {
    /// Period L, m.
    pub width: f64,
    /// Imposed normal force F_n = p L, N.
    pub normal_force: f64,
    /// Relative wall velocity v, m/s.
    pub velocity: f64,
    /// Total area of the free grains, m².
    pub area_free: f64,
    /// Total area of the wall grains, m².
    pub area_wall: f64,
    /// Mean grain diameter d, m.
    pub mean_diameter: f64,
    /// Top wall entity (not saved: a rebuilt cell sets its own).
    #[serde(skip, default = "placeholder")]
    pub top: Entity,
    /// Bottom wall entity (not saved).
    #[serde(skip, default = "placeholder")]
    pub bottom: Entity,
    /// Height h₀ when shear began, m (0 before).
    pub h0: f64,
    /// Relative wall displacement when shear began, m.
    pub shear_origin: f64,
    /// Direction of the top wall's motion: −1 (towards −x, the default) or +1. With −1 the
    /// major principal stress lies near 45°, as the paper reports; with +1 the picture is
    /// mirrored (near 135°).
    pub sense: f64,
}

fn placeholder() -> Entity {
    Entity::PLACEHOLDER
}

impl ShearGeometry {
    /// Strain from the walls' x displacements: `sense · (D_top − D_bottom)/h₀` since shear began.
    pub fn strain(&self, top: &Wall, bottom: &Wall) -> f64 {
        if self.h0 > 0.0 {
            (self.sense * (top.displacement.x - bottom.displacement.x) - self.shear_origin) / self.h0
        } else {
            0.0
        }
    }
}

/// One sample of the macroscopic state.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MacroSample {
    /// Steps completed.
    pub step: u64,
    /// Simulated time, s.
    pub time: f64,
    /// Shear strain γ.
    pub strain: f64,
    /// Shear force on the top wall F_s, N.
    pub shear_force: f64,
    /// Shear force on the bottom wall, N.
    pub shear_force_bottom: f64,
    /// Normal force of the grains on the top wall, N.
    pub normal_force: f64,
    /// F_s/F_n.
    pub friction: f64,
    /// Void ratio e.
    pub void_ratio: f64,
    /// Cell height h, m.
    pub height: f64,
    /// Contacts per free grain with at least two contacts (rattlers excluded).
    pub coordination_no_rattlers: f64,
    /// Share of free grains that are rattlers.
    pub rattlers: f64,
    /// Kinetic energy of the free grains, J.
    pub kinetic_energy: f64,
    /// Share of the shear force taken by background damping.
    pub damping_share: f64,
    /// Distance between the wall layers' inner contact surfaces `h_σ`, m ([`contact_surfaces`]).
    pub stress_height: f64,
    /// Rothenburg–Selvadurai stress over `V = L h_σ`, N/m, compression positive
    /// ([`crate::measure::stress`]: branch vectors between free grains, the free grain's
    /// term for contacts with wall grains). Stored as `[σ_xx, σ_xy, σ_yx, σ_yy]`.
    pub stress: [f64; 4],
}

/// Mean centroid heights (bottom, top) of the wall layers, m.
pub fn layer_heights(geometry: &ShearGeometry, members: &[(Entity, DVec2)]) -> (f64, f64) {
    let (mut b, mut nb, mut t, mut nt) = (0.0, 0, 0.0, 0);
    for (w, x) in members {
        if *w == geometry.bottom {
            b += x.y;
            nb += 1;
        } else if *w == geometry.top {
            t += x.y;
            nt += 1;
        }
    }
    (b / nb.max(1) as f64, t / nt.max(1) as f64)
}

/// Heights (bottom, top) of the wall layers' inner contact surfaces, m: for each wall the
/// mean height of its contact points with free grains, weighted by the normal (y) force the
/// wall exerts on the free grain there (`Σ w_c y_c / Σ w_c`). That is the height at which
/// the wall's normal load enters the free grains, and with it the per-grain stress sum gives
/// `σ_yy V = W_top ȳ_top − W_bottom ȳ_bottom` exactly in statics (`W` each wall's load).
/// `None` when a wall carries no compressive load (then the caller falls back to the
/// centroid lines).
pub fn contact_surfaces<'a>(
    geometry: &ShearGeometry,
    table: &GrainTable,
    contacts: impl Iterator<Item = (&'a ContactPair, &'a ContactGeometry, &'a ContactForce)>,
) -> Option<(f64, f64)> {
    let ((bs, bw), (ts, tw)) = load_moments(geometry, table, contacts, |f| f.y)?;
    (bw > 0.0 && tw < 0.0).then(|| (bs / bw, ts / tw))
}

/// `(Σ w y, Σ w)` over the contacts of each wall (bottom, top) with free grains, `w` the
/// component `pick` of the force the wall exerts on the free grain, `y` the contact point's
/// height. `None` when a slot is outside the table.
fn load_moments<'a>(
    geometry: &ShearGeometry,
    table: &GrainTable,
    contacts: impl Iterator<Item = (&'a ContactPair, &'a ContactGeometry, &'a ContactForce)>,
    pick: impl Fn(DVec2) -> f64,
) -> Option<((f64, f64), (f64, f64))> {
    let (mut b, mut t) = ((0.0, 0.0), (0.0, 0.0));
    for (p, geom, f) in contacts {
        let (wi, wj) = (table.wall.get(p.slot_i as usize)?, table.wall.get(p.slot_j as usize)?);
        // The wall side and the force it exerts on the free grain (f.vector acts on j).
        let (wall, on_free) = match (wi, wj) {
            (Some(w), None) => (*w, f.vector),
            (None, Some(w)) => (*w, -f.vector),
            _ => continue,
        };
        let w = pick(on_free);
        if wall == geometry.bottom {
            b.0 += w * geom.point.y;
            b.1 += w;
        } else if wall == geometry.top {
            t.0 += w * geom.point.y;
            t.1 += w;
        }
    }
    Some((b, t))
}

/// Keep the rotation profile's layer bounds at the wall layers' current centroid lines
/// ([`layer_heights`]); runs before [`measure_rotation_profile`](crate::measure::systems::measure_rotation_profile), which reads them when an
/// increment opens.
pub fn follow_walls(
    geometry: Res<ShearGeometry>,
    members: Query<(&WallMember, &Position)>,
    profile: Option<ResMut<crate::measure::LayerRotation>>,
) {
    let Some(mut profile) = profile else { return };
    let positions: Vec<(Entity, DVec2)> = members.iter().map(|(m, x)| (m.0, x.0)).collect();
    profile.bounds = Some(layer_heights(&geometry, &positions));
}

/// The measurement system.
#[allow(clippy::too_many_arguments)]
pub fn measure_macro(
    clock: Res<Clock>,
    params: Res<SimParams>,
    geometry: Res<ShearGeometry>,
    table: Res<GrainTable>,
    walls: Query<&Wall>,
    members: Query<(&WallMember, &Position)>,
    free: Query<(&Velocity, &AngularVelocity, &Mass, &MomentOfInertia), Without<WallMember>>,
    contacts: Query<&ContactPair>,
    forces: Query<(&ContactPair, &ContactGeometry, &ContactForce)>,
    mut sample: ResMut<MacroSample>,
    mut counts: Local<Vec<u32>>,
) {
    let g = &*geometry;
    let (Ok(top), Ok(bottom)) = (walls.get(g.top), walls.get(g.bottom)) else { return };
    let positions: Vec<(Entity, DVec2)> = members.iter().map(|(m, x)| (m.0, x.0)).collect();
    let (yb, yt) = layer_heights(g, &positions);
    let height = yt - yb;
    let shear_force = -g.sense * top.force.x;
    let (mut ke, mut damp_x) = (0.0, 0.0);
    for (v, w, m, i) in &free {
        ke += 0.5 * m.0 * v.0.length_squared() + 0.5 * i.0 * w.0 * w.0;
        damp_x -= m.0 * params.background_damping * v.0.x;
    }
    counts.clear();
    counts.resize(table.len(), 0);
    for c in &contacts {
        counts[c.slot_i as usize] += 1;
        counts[c.slot_j as usize] += 1;
    }
    let (mut sum, mut n, mut n_free) = (0u64, 0u64, 0u64);
    for (k, c) in counts.iter().enumerate() {
        if table.wall[k].is_none() {
            n_free += 1;
            if *c >= 2 {
                sum += *c as u64;
                n += 1;
            }
        }
    }
    // Sums over contacts run in pair-id order: the contact entities' storage order depends on
    // when the step last wrote them, the sums' last bits must not.
    let by_pair =
        crate::tables::sorted_by_unique_key(forces.iter(), |(p, _, _)| crate::tables::pair_key(p.id_i, p.id_j));
    let (face_bottom, face_top) = contact_surfaces(g, &table, by_pair.iter().copied()).unwrap_or((yb, yt));
    let stress_height = face_top - face_bottom;
    let stress = stress_of_contacts(
        by_pair.iter().copied(),
        |_, slot| table.position[slot as usize],
        |_, slot| table.wall[slot as usize].is_none(),
        g.width * stress_height,
    )
    .total()
    .to_array();
    let strain = g.strain(top, bottom);
    let solid = g.area_free + 0.5 * g.area_wall;
    *sample = MacroSample {
        step: clock.step,
        time: clock.time,
        strain,
        shear_force,
        shear_force_bottom: g.sense * bottom.force.x,
        normal_force: top.force.y,
        friction: shear_force / g.normal_force,
        void_ratio: g.width * height / solid - 1.0,
        height,
        coordination_no_rattlers: if n > 0 { sum as f64 / n as f64 } else { 0.0 },
        stress_height,
        rattlers: if n_free > 0 { 1.0 - n as f64 / n_free as f64 } else { 0.0 },
        kinetic_energy: ke,
        damping_share: if shear_force != 0.0 { damp_x / shear_force } else { 0.0 },
        stress,
    };
}

/// The strain `γ` of the current state, into [`ShearStrain`] for the micro measurements.
pub fn update_shear_strain(geometry: Res<ShearGeometry>, walls: Query<&Wall>, mut strain: ResMut<ShearStrain>) {
    let g = &*geometry;
    if let (Ok(top), Ok(bottom)) = (walls.get(g.top), walls.get(g.bottom)) {
        strain.0 = g.strain(top, bottom);
    }
}

/// Adds [`measure_macro`] to `StepSet::Measure`, gated by [`measure_due`](crate::measure::measure_due) (the
/// [`MeasureEvery`] interval), keeps [`ShearStrain`] current for the micro systems and the
/// profile's layers on the walls ([`follow_walls`]).
#[derive(Debug, Default, Clone, Copy)]
pub struct ShearMeasurePlugin;

impl Plugin for ShearMeasurePlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        b.world.init_resource::<MacroSample>();
        b.world.init_resource::<ShearStrain>();
        if !b.world.contains_resource::<MeasureEvery>() {
            b.world.insert_resource(MeasureEvery(0));
        }
        b.at(Cadence::Measurements, (update_shear_strain, follow_walls).in_set(MeasureSystems::Prepare));
        b.at(Cadence::Measurements, measure_macro.in_set(MeasureSystems::Compute));
    }
}

/// Void ratio from a grid of sample points: the share of `n_x × n_y` points of the band
/// between the wall layers' centroid lines that fall inside a grain (periodic images
/// included) gives the solid fraction φ, and `e = 1/φ − 1`. An independent check of the
/// wall-height definition.
pub fn grid_void_ratio(table: &GrainTable, width: f64, y_bottom: f64, y_top: f64, n_x: usize, n_y: usize) -> f64 {
    // Bucket grains by x column so each point tests only nearby polygons.
    let cols = (n_x / 8).max(1);
    let col_w = width / cols as f64;
    let mut buckets: Vec<Vec<usize>> = vec![Vec::new(); cols];
    for k in 0..table.len() {
        let (lo, hi) = (table.aabb_min[k].x, table.aabb_max[k].x);
        let (a, b) = ((lo / col_w).floor() as i64, (hi / col_w).floor() as i64);
        for c in a..=b {
            buckets[c.rem_euclid(cols as i64) as usize].push(k);
        }
    }
    let mut inside = 0usize;
    for iy in 0..n_y {
        let y = y_bottom + (iy as f64 + 0.5) / n_y as f64 * (y_top - y_bottom);
        for ix in 0..n_x {
            let x = (ix as f64 + 0.5) / n_x as f64 * width;
            let col = ((x / col_w) as usize).min(cols - 1);
            let hit = buckets[col]
                .iter()
                .any(|&k| [-width, 0.0, width].iter().any(|s| point_in_convex(table.polygon(k), DVec2::new(x - s, y))));
            inside += hit as usize;
        }
    }
    let phi = inside as f64 / (n_x * n_y) as f64;
    1.0 / phi - 1.0
}

fn point_in_convex(v: &[DVec2], p: DVec2) -> bool {
    let n = v.len();
    (0..n).all(|k| (v[(k + 1) % n] - v[k]).perp_dot(p - v[k]) >= 0.0)
}
