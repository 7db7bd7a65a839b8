//! Measurement systems: read the world every N steps, write the micro-mechanical results
//! into resources. They never do I/O; output systems read the resources.
//!
//! * [`measure_micro`] → [`MicroTensors`] (mean fabric, inertia, rotation), [`GrainMicro`]
//!   (per grain, by id), [`PolarDistributions`] and [`RotationDistribution`].
//! * [`measure_rotation_profile`] → [`LayerRotation`], when the experiment provides
//!   [`ShearStrain`].
//!
//! Both run in [`StepSet::Measure`] under [`measure_due`]; [`MicroMeasurePlugin`] adds them.
//!
//! ## What is averaged
//! * **Wall grains are excluded** from every grain average (`N_p` counts free grains only).
//!   A contact between a free grain and a wall grain is a contact *of the free grain*: it
//!   enters that grain's fabric and `C_p`; the wall side of it enters nothing. Without walls
//!   the trace of the mean fabric is therefore `2 N_c / N_p`.
//! * Rattlers (free grains with no contact) count in `N_p` with a zero fabric.
//! * Branch vectors go from the grain's centroid, as gathered in
//!   [`GrainTable`] at this step's detection, to the contact point
//!   ([`ContactGeometry::point`], in `i`'s image frame): for `j` the centroid is moved by the
//!   contact's periodic `shift`, so a contact across the seam gives the short vector.
//! * Sums run in a fixed order (contact query order per grain; grains in id order).

use bevy_ecs::prelude::*;
use glam::DVec2;
use rayon::prelude::*;
use std::collections::HashMap;

use super::fabric::{GrainFabric, MeanFabric, grain_fabric_raw};
use super::histogram::Histogram;
use super::inertia::{MeanInertia, ShapeMoments};
use super::localisation::{Layers, RotationProfile};
use super::polar::{AngleRange, PolarAverage, PolarHistogram};
use super::rotation_stats::{RotationSummary, rotation_pdf, rotation_summary};
use super::tensor2::Tensor2;
use crate::prelude::*;
use crate::simulation::{Plugin, SimulationBuilder};

/// Measure after every `n`-th completed step (`n = 0`: never). A measurement system runs in
/// the step that completes `k n` steps (its [`Clock::step`] reads `k n` in `Measure`), so it
/// sees the state after `k n` steps.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq)]
pub struct MeasureEvery(pub u64);

/// Run condition: true when this step completes a multiple of [`MeasureEvery`] steps
/// (false when the resource is absent or zero).
pub fn measure_due(every: Option<Res<MeasureEvery>>, clock: Res<Clock>) -> bool {
    match every {
        Some(n) if n.0 > 0 => clock.step.is_multiple_of(n.0),
        _ => false,
    }
}

/// The assembly's micro-mechanical tensors at the latest measurement.
#[derive(Resource, Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MicroTensors {
    /// Steps completed when measured.
    pub step: u64,
    /// Simulated time at the end of that step, s.
    pub time: f64,
    /// Measurements taken so far.
    pub samples: u64,
    /// Free (non-wall) grains `N_p`.
    pub grains: usize,
    /// Contacts with at least one free grain.
    pub contacts: usize,
    /// Mean fabric of unit branch directions (dimensionless; trace = coordination `C_m`).
    pub fabric: MeanFabric,
    /// θ_F: major principal direction of the mean fabric, degrees in [0°, 180°).
    pub theta_fabric: f64,
    /// Mean length-weighted fabric `(1/N_p) Σ_p Σ_c l_i l_j`, m².
    pub fabric_raw: Tensor2,
    /// Mean inertia tensor, kg·m², and θ_I (its long axis, degrees).
    pub inertia: MeanInertia,
    /// Mean accumulated rotation since [`RotationReference`], rad.
    pub rotation: RotationSummary,
}

/// Per-grain results of the latest measurement, free grains in [`ParticleId`] order.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct GrainMicro {
    /// Grain ids.
    pub id: Vec<ParticleId>,
    /// Fabric `F^p` (unit directions) and contact count `C_p`.
    pub fabric: Vec<GrainFabric>,
    /// World-frame inertia tensor, kg·m².
    pub inertia: Vec<Tensor2>,
    /// θ^p, the long axis, degrees in [0°, 180°).
    pub orientation_deg: Vec<f64>,
    /// Accumulated rotation since [`RotationReference`], rad.
    pub rotation: Vec<f64>,
}

/// Polar distributions of the latest sample, and their averages over all samples since the
/// last [`PolarDistributions::clear_averages`] (call it at the start of the steady state).
#[derive(Resource, Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PolarDistributions {
    /// Branch-vector directions of free grains, [0°, 360°).
    pub branch: PolarHistogram,
    /// Grain long axes θ^p, [0°, 180°).
    pub orientation: PolarHistogram,
    /// Average of `branch` over samples.
    pub branch_average: PolarAverage,
    /// Average of `orientation` over samples.
    pub orientation_average: PolarAverage,
}

impl PolarDistributions {
    /// Empty distributions with `branch_bins` over 360° and `orientation_bins` over 180°.
    pub fn new(branch_bins: usize, orientation_bins: usize) -> Self {
        let branch = PolarHistogram::new(branch_bins, AngleRange::Full);
        let orientation = PolarHistogram::new(orientation_bins, AngleRange::Axial);
        let (branch_average, orientation_average) = (PolarAverage::new(&branch), PolarAverage::new(&orientation));
        Self { branch, orientation, branch_average, orientation_average }
    }

    /// Restart the averages.
    pub fn clear_averages(&mut self) {
        self.branch_average.clear();
        self.orientation_average.clear();
    }
}

/// PDF of the accumulated rotation (rad, signed) at the latest measurement, over the data's
/// range, `bins` bins.
#[derive(Resource, Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RotationDistribution {
    /// Number of bins.
    pub bins: usize,
    /// The histogram (edges in rad, density in 1/rad).
    pub pdf: Histogram,
}

/// Reference angles (rad) by grain id for accumulated rotations; a grain not listed has
/// reference 0 (its angle at spawn, since [`Angle`] starts at 0 and is never wrapped).
#[derive(Resource, Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RotationReference(pub HashMap<u32, f64>);

impl RotationReference {
    /// Record every grain's current angle as its reference (e.g. when shearing starts).
    pub fn capture(world: &mut World) {
        let mut q = world.query::<(&ParticleId, &Angle)>();
        let map = q.iter(world).map(|(id, a)| (id.0, a.0)).collect();
        world.insert_resource(RotationReference(map));
    }

    /// The reference angle of grain `id`, rad.
    pub fn of(&self, id: u32) -> f64 {
        self.0.get(&id).copied().unwrap_or(0.0)
    }
}

/// The shear strain γ (dimensionless), written by the experiment (e.g. the shear cell:
/// wall displacement / height). [`measure_rotation_profile`] does nothing without it.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShearStrain(pub f64);

/// Grain angles and heights at the start of the current strain increment, by id.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ProfileSnapshot {
    /// γ at the start of the increment.
    pub strain: f64,
    /// The layers of this increment.
    pub layers: Layers,
    /// `(id, angle rad, y m)`, sorted by id.
    pub grains: Vec<(u32, f64, f64)>,
}

/// Rotation per unit strain per layer over strain increments of `unit` from `start` to
/// `end` (see [`super::localisation`]). Increments are closed at the first measurement
/// with `γ ≥ γ_start_of_increment + unit`, and divided by the actual Δγ.
#[derive(Resource, Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LayerRotation {
    /// Strain increment Δγ_unit (paper: 1).
    pub unit: f64,
    /// First strain of the window (paper: 10).
    pub start: f64,
    /// Last strain of the window (paper: 35).
    pub end: f64,
    /// Layer bounds (y_bottom, y_top) in m; `None`: the lowest and highest free-grain
    /// centroids at the start of each increment. The experiment may update it (e.g. from
    /// the walls).
    pub bounds: Option<(f64, f64)>,
    /// The accumulated profile.
    pub profile: RotationProfile,
    /// The open increment.
    pub snapshot: Option<ProfileSnapshot>,
}

impl LayerRotation {
    /// `layers` layers, increments of `unit` over `[start, end]`.
    pub fn new(layers: usize, unit: f64, start: f64, end: f64) -> Self {
        Self { unit, start, end, bounds: None, profile: RotationProfile::new(layers), snapshot: None }
    }
}

/// Fabric, inertia, orientations, rotations and their distributions of the free grains.
#[allow(clippy::too_many_arguments)]
pub fn measure_micro(
    clock: Res<Clock>,
    table: Res<GrainTable>,
    reference: Option<Res<RotationReference>>,
    contacts: Query<(&ContactPair, &ContactGeometry), With<Contact>>,
    grains: Query<(Entity, &ParticleId, Ref<Shape>, &Angle, &Mass), Without<WallMember>>,
    mut moments: Local<Vec<(Entity, ShapeMoments)>>,
    mut micro: ResMut<MicroTensors>,
    mut per: ResMut<GrainMicro>,
    mut polar: ResMut<PolarDistributions>,
    mut rot_pdf: ResMut<RotationDistribution>,
) {
    // Contact points per slot (slot k's are points[start[k]..start[k + 1]]), branch vectors
    // into the polar histogram.
    let n = table.len();
    let mut n_contacts = 0;
    polar.branch.clear();
    // In pair-id order: the per-grain sums must not depend on the entities' storage order.
    let by_pair = crate::tables::sorted_by_unique_key(
        contacts.iter().filter(|(p, _)| (p.slot_i as usize) < n && (p.slot_j as usize) < n),
        |(p, _)| crate::tables::pair_key(p.id_i, p.id_j),
    );
    let ends = |pair: &ContactPair| {
        let (i, j) = (pair.slot_i as usize, pair.slot_j as usize);
        [(i, table.position[i]), (j, table.position[j] + pair.shift)]
            .into_iter()
            .filter(|(k, _)| table.wall[*k].is_none())
    };
    let mut start = vec![0usize; n + 1];
    for (pair, _) in &by_pair {
        ends(pair).for_each(|(k, _)| start[k + 1] += 1);
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut points = vec![DVec2::ZERO; start[n]];
    let mut branches = Vec::with_capacity(start[n]);
    for (pair, geom) in &by_pair {
        let mut counted = false;
        for (slot, centre) in ends(pair) {
            points[fill[slot]] = geom.point - centre + table.position[slot];
            fill[slot] += 1;
            branches.push(geom.point - centre);
            counted = true;
        }
        n_contacts += counted as usize;
    }
    polar.branch.add_vectors(&branches);
    let points_of = |k: usize| &points[start[k]..start[k + 1]];
    // Per-grain fabric by id (free slots only).
    let mut slots: Vec<usize> = (0..n).filter(|&k| table.wall[k].is_none()).collect();
    slots.sort_by_key(|&k| table.id[k]);
    // Per-grain work in parallel, collected in order (the result does not depend on threads).
    let fabrics: Vec<(u32, GrainFabric, Tensor2)> = slots
        .par_iter()
        .map(|&k| {
            let c = table.position[k];
            (table.id[k], super::fabric::grain_fabric(c, points_of(k)), grain_fabric_raw(c, points_of(k)))
        })
        .collect();

    // Per-grain inertia, orientation, rotation by id.
    let mut rows: Vec<_> = grains.iter().collect();
    rows.sort_by_key(|r| r.1.0);
    // Each shape's moments, kept in id order from one measurement to the next and formed
    // again for a grain that is new at its place or whose shape was replaced.
    if moments.len() != rows.len() {
        moments.clear();
        moments.extend(rows.par_iter().map(|(e, _, shape, _, _)| (*e, ShapeMoments::of(&shape.0))).collect::<Vec<_>>());
    } else {
        moments.par_iter_mut().zip(rows.par_iter()).for_each(|(kept, (e, _, shape, _, _))| {
            if kept.0 != *e || shape.is_changed() {
                *kept = (*e, ShapeMoments::of(&shape.0));
            }
        });
    }
    per.id.clear();
    per.fabric.clear();
    per.inertia.clear();
    per.orientation_deg.clear();
    per.rotation.clear();
    polar.orientation.clear();
    let shapes: Vec<_> = rows
        .par_iter()
        .zip(moments.par_iter())
        .map(|((_, _, _, angle, mass), (_, m))| (m.inertia(angle.0, mass.0), m.orientation_deg(angle.0)))
        .collect();
    for ((_, id, _, angle, _), (inertia, theta)) in rows.into_iter().zip(shapes) {
        per.id.push(*id);
        // Both lists are in id order.
        let at = fabrics.binary_search_by_key(&id.0, |f| f.0);
        per.fabric.push(at.map_or(GrainFabric::default(), |r| fabrics[r].1));
        per.inertia.push(inertia);
        per.orientation_deg.push(theta);
        polar.orientation.add_deg(theta);
        per.rotation.push(angle.0 - reference.as_ref().map_or(0.0, |r| r.of(id.0)));
    }
    let PolarDistributions { branch, orientation, branch_average, orientation_average } = &mut *polar;
    branch_average.add(branch);
    orientation_average.add(orientation);
    rot_pdf.pdf = rotation_pdf(&per.rotation, rot_pdf.bins, None);

    let fabric = MeanFabric::from_grains(&per.fabric);
    *micro = MicroTensors {
        step: clock.step,
        time: clock.time,
        samples: micro.samples + 1,
        grains: per.id.len(),
        contacts: n_contacts,
        theta_fabric: fabric.tensor.major_direction_deg(),
        fabric,
        fabric_raw: Tensor2::mean(fabrics.iter().map(|f| &f.2)),
        inertia: MeanInertia::from_grains(&per.inertia),
        rotation: rotation_summary(&per.rotation),
    };
}

/// Advance the layer rotation profile: open an increment once `γ ≥ start`, close it after
/// `unit` of strain (crediting each grain's rotation to its starting layer), open the next
/// while `γ < end`. Does nothing without [`ShearStrain`].
pub fn measure_rotation_profile(
    strain: Option<Res<ShearStrain>>,
    mut lr: ResMut<LayerRotation>,
    grains: Query<(&ParticleId, &Position, &Angle), Without<WallMember>>,
) {
    let Some(strain) = strain else { return };
    let gamma = strain.0;
    if let Some(snap) = &lr.snapshot {
        if gamma - snap.strain < lr.unit {
            return;
        }
        let snap = lr.snapshot.take().expect("checked");
        let now: HashMap<u32, f64> = grains.iter().map(|(id, _, a)| (id.0, a.0)).collect();
        let (mut ys, mut dtheta) = (Vec::with_capacity(snap.grains.len()), Vec::with_capacity(snap.grains.len()));
        for (id, a0, y0) in &snap.grains {
            if let Some(a) = now.get(id) {
                ys.push(*y0);
                dtheta.push(a - a0);
            }
        }
        lr.profile.add_increment(&snap.layers, &ys, &dtheta, gamma - snap.strain);
    }
    if gamma >= lr.start && gamma < lr.end && lr.unit > 0.0 {
        let mut g: Vec<(u32, f64, f64)> = grains.iter().map(|(id, x, a)| (id.0, a.0, x.0.y)).collect();
        g.sort_by_key(|r| r.0);
        let (lo, hi) = lr.bounds.unwrap_or_else(|| {
            g.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| (lo.min(r.2), hi.max(r.2)))
        });
        let layers = Layers::new(lr.profile.n, lo, hi);
        lr.snapshot = Some(ProfileSnapshot { strain: gamma, layers, grains: g });
    }
}

/// Adds the micro-mechanics measurements to [`StepSet::Measure`], each gated by
/// [`measure_due`], with their resources. A [`MeasureEvery`] already present (inserted by
/// the user or another measurement plugin) is kept.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MicroMeasurePlugin {
    /// Measurement interval, steps: inserted as the shared [`MeasureEvery`] when no plugin
    /// inserted one before (the measurements of a simulation share one interval, which an
    /// experiment may change between stages; the shear cell sets it itself and passes 0).
    pub every: u64,
    /// Bins of the branch-vector distribution over 360° (default 36: 10°).
    pub branch_bins: usize,
    /// Bins of the orientation distribution over 180° (default 36: 5°).
    pub orientation_bins: usize,
    /// Bins of the rotation PDF (default 50).
    pub rotation_bins: usize,
    /// Horizontal layers of the rotation profile (default 20).
    pub layers: usize,
    /// Strain increment of the profile (default 1, the paper's).
    pub strain_unit: f64,
    /// Strain window of the profile (default 10 → 35, the paper's).
    pub strain_window: (f64, f64),
}

impl Default for MicroMeasurePlugin {
    fn default() -> Self {
        Self {
            every: 100,
            branch_bins: 36,
            orientation_bins: 36,
            rotation_bins: 50,
            layers: 20,
            strain_unit: 1.0,
            strain_window: (10.0, 35.0),
        }
    }
}

impl Plugin for MicroMeasurePlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        if !b.world.contains_resource::<MeasureEvery>() {
            b.world.insert_resource(MeasureEvery(self.every));
        }
        b.world.init_resource::<MicroTensors>();
        b.world.init_resource::<GrainMicro>();
        b.world.init_resource::<RotationReference>();
        b.world.insert_resource(PolarDistributions::new(self.branch_bins, self.orientation_bins));
        b.world.insert_resource(RotationDistribution {
            bins: self.rotation_bins,
            pdf: Histogram::new(self.rotation_bins, 0.0, 1.0),
        });
        let (start, end) = self.strain_window;
        b.world.insert_resource(LayerRotation::new(self.layers, self.strain_unit, start, end));
        b.at(Cadence::Measurements, (measure_micro, measure_rotation_profile).in_set(MeasureSystems::Compute));
    }
}
