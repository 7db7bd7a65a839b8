//! Linear and angular momentum: contact forces sum to zero and exert no net torque
//! (they act in pairs at one point), so with velocity Verlet — whose kick–drift–kick
//! steps preserve both exactly for such forces — the totals stay constant to round-off.

use crate::common::*;
use polydem::prelude::*;

fn cloud(integrator: IntegratorKind, seed: u64) -> Simulation {
    let mut rng = Rng(seed);
    let mut b = SimulationBuilder::new(SimParams { integrator, ..SimParams::default() });
    let grains = lattice_packing(&mut b, &mut rng, 6, 6, 1.05);
    // Random velocities and spins so that grains collide, with the default (damped,
    // frictional) law: dissipation must not create momentum either.
    for e in grains {
        let v = DVec2::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5));
        let w = rng.range(-200.0, 200.0);
        b.world.get_mut::<Velocity>(e).unwrap().0 = v;
        b.world.get_mut::<AngularVelocity>(e).unwrap().0 = w;
    }
    b.build().unwrap()
}

fn totals(sim: &mut Simulation) -> (DVec2, f64, f64) {
    let mut q = sim.world.query::<(&Position, &Velocity, &AngularVelocity, &Mass, &MomentOfInertia)>();
    let (mut p, mut l, mut scale) = (DVec2::ZERO, 0.0, 0.0);
    for (x, v, w, m, i) in q.iter(&sim.world) {
        p += m.0 * v.0;
        l += m.0 * x.0.perp_dot(v.0) + i.0 * w.0;
        scale += m.0 * v.0.length();
    }
    (p, l, scale)
}

#[test]
fn contact_forces_sum_to_zero_force_and_torque_at_every_step() {
    let mut sim = cloud(IntegratorKind::Gear, 7);
    let mut steps_with_contacts = 0;
    for _ in 0..3000 {
        sim.step();
        // The contact sums of this step, at the positions they were computed for.
        let table = sim.world.resource::<GrainTable>();
        let acc = sim.world.resource::<ForceAccumulator>();
        let (mut f, mut t, mut fs, mut ts) = (DVec2::ZERO, 0.0, 0.0, 0.0);
        for k in 0..table.len() {
            let (x, fo, to) = (table.position[k], acc.force[k], acc.torque[k]);
            f += fo;
            t += x.perp_dot(fo) + to;
            fs += fo.length();
            ts += x.perp_dot(fo).abs() + to.abs();
        }
        if fs > 0.0 {
            steps_with_contacts += 1;
            assert!(f.length() <= 1e-12 * fs, "net force {f:?} of total {fs}");
            assert!(t.abs() <= 1e-12 * ts, "net torque {t} of total {ts}");
        }
    }
    assert!(steps_with_contacts > 500, "too few contact steps ({steps_with_contacts}) to test anything");
}

#[test]
fn verlet_conserves_linear_and_angular_momentum_to_round_off() {
    let mut sim = cloud(IntegratorKind::Verlet, 11);
    let (p0, l0, s0) = totals(&mut sim);
    let mut steps_with_contacts = 0;
    for _ in 0..5000 {
        sim.step();
        steps_with_contacts += usize::from(sim.contact_count() > 0);
    }
    assert!(steps_with_contacts > 500, "too few contact steps ({steps_with_contacts}) to test anything");
    let (p1, l1, _) = totals(&mut sim);
    let mut q = sim.world.query::<(&Position, &Mass)>();
    let r: f64 = q.iter(&sim.world).map(|(x, _)| x.0.length()).fold(0.0, f64::max);
    eprintln!("Verlet: |ΔP| = {:.3e} of {s0:.3e}; ΔL = {:.3e} of {:.3e}", (p1 - p0).length(), l1 - l0, s0 * r);
    assert!((p1 - p0).length() <= 1e-12 * s0);
    assert!((l1 - l0).abs() <= 1e-12 * s0 * r);
}

#[test]
fn gear_conserves_linear_momentum_to_round_off() {
    // The corrector adds the same multiple of F/m to each grain's scaled derivatives, so
    // Σ m r_k stays zero for k ≥ 2 and Σ m v is constant; angular momentum is not exact
    // for Gear (truncation error), so it is not asserted here.
    let mut sim = cloud(IntegratorKind::Gear, 13);
    let (p0, _, s0) = totals(&mut sim);
    sim.run(5000);
    let (p1, _, _) = totals(&mut sim);
    assert!((p1 - p0).length() <= 1e-12 * s0, "ΔP = {:?}", p1 - p0);
}
