//! The measurement systems on small packings: the fabric trace is the contact count per
//! grain, walls are left out, the run condition samples every N steps, and the rotation
//! profile closes one increment per unit of strain.

use crate::common::*;
use polydem::measure::*;
use polydem::prelude::*;

fn packing(periodic: bool, every: u64) -> (SimulationBuilder, usize) {
    let (nx, ny, spacing) = (9, 6, 0.8);
    let periodic_x = periodic.then_some(PeriodicX { x_min: 0.0, width: nx as f64 * spacing * D });
    let mut b = SimulationBuilder::new(SimParams { periodic_x, ..SimParams::default() });
    lattice_packing(&mut b, &mut Rng(17), nx, ny, spacing);
    b.add_plugin(MicroMeasurePlugin { every, ..MicroMeasurePlugin::default() });
    (b, nx * ny)
}

#[test]
fn micro_fabric_trace_is_twice_the_contacts_per_grain_without_walls() {
    for periodic in [false, true] {
        let (b, n) = packing(periodic, 1);
        let mut sim = b.build().unwrap();
        sim.step();
        let contacts = sim.contact_count();
        let seam = sim.world.query::<&ContactPair>().iter(&sim.world).filter(|p| p.shift.x != 0.0).count();
        let m = sim.world.resource::<MicroTensors>().clone();
        assert!(contacts > n, "a packing with contacts: {contacts}");
        assert!(!periodic || seam >= 3, "contacts across the seam: {seam}");
        assert_eq!((m.grains, m.contacts, m.samples, m.step), (n, contacts, 1, 1));
        let expect = 2.0 * contacts as f64 / n as f64;
        assert!((m.fabric.tensor.trace() - expect).abs() < 1e-12 * expect, "{} vs {expect}", m.fabric.tensor.trace());
        assert!((m.fabric.coordination - expect).abs() < 1e-12 * expect);
        assert!((m.fabric.normalised.trace() - 1.0).abs() < 1e-12);
        // θ_F is the major axis of the mean fabric: ½ atan2(2 F_xy, F_xx − F_yy), in [0°, 180°).
        let f = m.fabric.tensor;
        let theta = (0.5 * (2.0 * f.xy).atan2(f.xx - f.yy)).to_degrees().rem_euclid(180.0);
        let gap = (m.theta_fabric - theta).rem_euclid(180.0);
        assert!(gap.min(180.0 - gap) < 1e-9, "θ_F {} vs {theta}", m.theta_fabric);
        // Branch vectors are image-corrected: |l| stays below a grain's size even across the
        // seam (a wrong shift would add a cell width, 7 mm, here).
        let mean_l2 = m.fabric_raw.trace() / m.fabric.coordination;
        assert!(mean_l2.sqrt() < 0.8 * D, "rms branch length {} m", mean_l2.sqrt());
        // Per grain: C_p sums to 2 N_c; each branch vector was binned once.
        let per = sim.world.resource::<GrainMicro>();
        assert_eq!(per.fabric.iter().map(|f| f.contacts).sum::<usize>(), 2 * contacts);
        assert!(per.id.windows(2).all(|w| w[0] < w[1]));
        let polar = sim.world.resource::<PolarDistributions>();
        assert_eq!(polar.branch.total(), 2.0 * contacts as f64);
        assert_eq!(polar.orientation.total(), n as f64);
        assert!((polar.branch_average.density().iter().sum::<f64>() * 10.0 - 1.0).abs() < 1e-12);
    }
}

#[test]
fn micro_measurement_plugin_adds_no_schedule_ambiguity() {
    let (mut b, _) = packing(true, 5);
    b.deny_ambiguities(true);
    if let Err(e) = b.build() {
        panic!("{e}");
    }
}

#[test]
fn micro_measurements_leave_wall_grains_out_and_count_wall_contacts_for_the_grain() {
    let (mut b, n) = packing(false, 1);
    // A bottom wall: one long rectangle overlapping the lowest row.
    let wall_grain =
        b.spawn_grain(GrainSpec::new(moved(&rectangle(8.0 * D, 0.5 * D).vertices, DVec2::new(3.6e-3, 0.0))));
    b.spawn_wall(Wall::fixed(0.0), &[wall_grain]);
    let mut sim = b.build().unwrap();
    sim.step();
    let pairs: Vec<ContactPair> = sim.world.query::<&ContactPair>().iter(&sim.world).copied().collect();
    let with_wall = pairs.iter().filter(|p| p.i == wall_grain || p.j == wall_grain).count();
    assert!(with_wall >= 3, "grains touching the wall: {with_wall}");
    let m = sim.world.resource::<MicroTensors>();
    assert_eq!(m.grains, n, "the wall grain is not a grain of the averages");
    let expect = (2 * (pairs.len() - with_wall) + with_wall) as f64 / n as f64;
    assert!((m.fabric.tensor.trace() - expect).abs() < 1e-12 * expect);
    // The mean inertia is the mean over the free grains of R i_body Rᵀ.
    let mut q = sim.world.query_filtered::<(&Shape, &Angle, &Mass), Without<WallMember>>();
    let tensors: Vec<Tensor2> = q.iter(&sim.world).map(|(s, a, m)| grain_inertia(&s.0, a.0, m.0)).collect();
    let direct = Tensor2::mean(&tensors);
    let m = sim.world.resource::<MicroTensors>();
    assert!((m.inertia.tensor - direct).max_abs() < 1e-12 * direct.max_abs());
}

#[test]
fn micro_inertia_follows_a_shape_replaced_between_measurements() {
    // The measurement keeps each shape's moments from one sample to the next; a grain whose
    // shape is replaced (here shrunk by 0.9 about its centroid, the same mass: its inertia
    // × 0.81) must be measured with the new shape, the others with theirs.
    let (b, _) = packing(false, 1);
    let mut sim = b.build().unwrap();
    sim.step();
    let direct = |sim: &mut Simulation| {
        let mut q = sim.world.query_filtered::<(&ParticleId, &Shape, &Angle, &Mass), Without<WallMember>>();
        let mut rows: Vec<_> = q.iter(&sim.world).map(|(id, s, a, m)| (id.0, grain_inertia(&s.0, a.0, m.0))).collect();
        rows.sort_by_key(|r| r.0);
        rows.into_iter().map(|r| r.1).collect::<Vec<Tensor2>>()
    };
    let expected = direct(&mut sim);
    assert_eq!(sim.world.resource::<GrainMicro>().inertia, expected);
    let (target, before) = {
        let mut q = sim.world.query::<(&ParticleId, &mut Shape)>();
        let (id, mut shape) = q.iter_mut(&mut sim.world).find(|(id, _)| id.0 == 7).unwrap();
        let before = polygon_inertia(&shape.0.vertices, 1.0);
        let smaller = Polygon::new(shape.0.vertices.iter().map(|v| *v * 0.9).collect()).unwrap();
        shape.0 = std::sync::Arc::new(smaller);
        (id.0, before)
    };
    sim.step();
    let per = sim.world.resource::<GrainMicro>().clone();
    assert_eq!(per.inertia, direct(&mut sim), "every grain with its current shape");
    let r = per.id.iter().position(|id| id.0 == target).unwrap();
    let mut q = sim.world.query::<(&ParticleId, &Shape, &Angle)>();
    let (_, shape, angle) = q.iter(&sim.world).find(|(id, _, _)| id.0 == target).unwrap();
    assert_eq!(per.orientation_deg[r], grain_orientation_deg(&shape.0, angle.0));
    // Per unit density the shrunk shape has 0.9⁴ of the moments.
    let after = polygon_inertia(&shape.0.vertices, 1.0);
    assert!((after.trace() / before.trace() - 0.9f64.powi(4)).abs() < 1e-12);
}

#[test]
fn micro_measurements_run_every_n_steps_and_rotation_is_measured_from_the_reference() {
    let (b, n) = packing(false, 3);
    let mut sim = b.build().unwrap();
    RotationReference::capture(&mut sim.world);
    sim.run(5);
    assert_eq!((sim.world.resource::<MicroTensors>().samples, sim.world.resource::<MicroTensors>().step), (1, 3));
    sim.run(1);
    let m = sim.world.resource::<MicroTensors>().clone();
    assert_eq!((m.samples, m.step), (2, 6));
    assert!((m.time - 6.0 * sim.clock().dt).abs() < 1e-15);
    let mut q = sim.world.query::<&Angle>();
    let mean = q.iter(&sim.world).map(|a| a.0).sum::<f64>() / n as f64;
    assert!(mean != 0.0 && (m.rotation.mean - mean).abs() < 1e-12 * mean.abs(), "{} vs {mean}", m.rotation.mean);
    let pdf = &sim.world.resource::<RotationDistribution>().pdf;
    assert_eq!(pdf.edges.len(), MicroMeasurePlugin::default().rotation_bins + 1);
    assert!((pdf.integral() - 1.0).abs() < 1e-12 && pdf.outside == 0);
}

fn strain_ramp(clock: Res<Clock>, mut strain: ResMut<ShearStrain>) {
    strain.0 = 0.125 * clock.step as f64;
}

#[test]
fn micro_rotation_profile_closes_one_increment_per_unit_strain() {
    let (mut b, n) = packing(false, 1);
    b.world.init_resource::<ShearStrain>();
    b.add_systems(strain_ramp.in_set(StepSet::First));
    let mut plugin = MicroMeasurePlugin { every: 1, ..MicroMeasurePlugin::default() };
    plugin.strain_window = (0.0, 100.0);
    b.replace_plugin::<MicroMeasurePlugin>(plugin);
    let mut sim = b.build().unwrap();
    // γ = 0.125 s at step s: increments open at γ = 0, 1, 2 and close at γ = 1, 2.
    sim.run(1);
    let first = sim.world.resource::<LayerRotation>().snapshot.clone().expect("opened at γ = 0");
    assert_eq!((first.strain, first.grains.len()), (0.0, n));
    sim.run(16);
    let lr = sim.world.resource::<LayerRotation>().clone();
    assert_eq!(lr.profile.increments, 2);
    assert_eq!(lr.profile.count.iter().sum::<u64>(), 2 * n as u64, "every grain in a layer, each increment");
    let last = lr.snapshot.clone().expect("reopened at γ = 2");
    assert_eq!(last.strain, 2.0);
    // Σ_layers Σ Δθ/Δγ with Δγ = 1 twice is the grains' total rotation from γ = 0 to γ = 2,
    // and the snapshot at γ = 2 holds the current angles.
    let total: f64 = lr.profile.sum.iter().sum();
    let expect: f64 = last.grains.iter().zip(&first.grains).map(|(b, a)| b.1 - a.1).sum();
    assert!(expect != 0.0 && (total - expect).abs() < 1e-9 * expect.abs(), "{total} vs {expect}");
    let mut q = sim.world.query::<(&ParticleId, &Angle)>();
    let mut now: Vec<(u32, f64)> = q.iter(&sim.world).map(|(i, a)| (i.0, a.0)).collect();
    now.sort_by_key(|r| r.0);
    assert!(now.iter().zip(&last.grains).all(|(a, b)| a.0 == b.0 && a.1 == b.1));
    assert!(lr.profile.band_width().is_some_and(|b| b.width > 0.0 && b.width <= 1.0));
}
