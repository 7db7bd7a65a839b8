//! Checks a referee asks for: the tangential spring is objective (a frictional pair turned
//! rigidly keeps its tangential force), and the collision of the lightest grain of the
//! shipped isotropic packing (the pair that sets Δt) is converged at the default
//! Δt = t_c/50: restitution, contact duration and peak overlap within 1 % of Δt = t_c/200.

use crate::common::*;
use polydem::prelude::*;
use polydem::sample::Packing;

/// Prescribe a grain's state (centroid m, angle rad, velocity m/s, spin rad/s) and clear
/// its Gear history, so the next step's forces are those of exactly this motion.
fn prescribe(sim: &mut Simulation, e: Entity, x: DVec2, a: f64, v: DVec2, w: f64) {
    let mut g = sim.world.entity_mut(e);
    g.get_mut::<Position>().unwrap().0 = x;
    g.get_mut::<Angle>().unwrap().0 = a;
    g.get_mut::<Velocity>().unwrap().0 = v;
    g.get_mut::<AngularVelocity>().unwrap().0 = w;
    *g.get_mut::<GearHistory>().unwrap() = GearHistory::default();
}

fn the_contact(sim: &mut Simulation) -> ContactForce {
    let mut q = sim.world.query::<&ContactForce>();
    let v: Vec<ContactForce> = q.iter(&sim.world).copied().collect();
    assert_eq!(v.len(), 1, "one contact expected");
    v[0]
}

#[test]
fn tangential_spring_is_objective_under_rigid_rotation() {
    // Two squares (side s) pressed face to face by an overlap δ₀ = 1e-3 s; B slides along the
    // contact line by ξ = 0.5 δ₀ (below the Coulomb limit μ k_n δ₀/k_t = 1.5 δ₀), then both
    // rest, then the pair turns rigidly by 90° about its centre in 20 000 steps. A spring
    // carried with the contact line keeps f_t = −k_t ξ and f_n, and its force vector turns
    // with the pair; a spring frozen in the world frame would lose its tangential force
    // (cos 90° = 0). Residual from the prescribed motion: the predictor's first-order
    // extrapolation of the rotation (relative error ~ (ω Δt)·(offset/s) < 1e-4).
    let s = D * std::f64::consts::PI.sqrt() / 2.0;
    let d0 = 1e-3 * s;
    let params = SimParams { background_damping: 0.0, ..SimParams::default() };
    let mut b = SimulationBuilder::new(params);
    let xa = DVec2::new(-0.5 * (s - d0), 0.0);
    let xb0 = DVec2::new(0.5 * (s - d0), 0.0);
    let a = b.spawn_grain(GrainSpec::new(moved(&square(s), xa)));
    let bb = b.spawn_grain(GrainSpec::new(moved(&square(s), xb0)));
    let mut sim = b.build().unwrap();
    let dt = sim.clock().dt;
    // 1. Slide B along +y.
    let slide_steps = 1000u32;
    let u = 0.5 * d0 / (slide_steps as f64 * dt);
    for k in 0..slide_steps {
        prescribe(&mut sim, a, xa, 0.0, DVec2::ZERO, 0.0);
        prescribe(&mut sim, bb, xb0 + DVec2::new(0.0, u * k as f64 * dt), 0.0, DVec2::new(0.0, u), 0.0);
        sim.step();
    }
    // 2. Rest: the viscous part vanishes, f_t = −k_t ξ.
    let xb = xb0 + DVec2::new(0.0, u * slide_steps as f64 * dt);
    for _ in 0..10 {
        prescribe(&mut sim, a, xa, 0.0, DVec2::ZERO, 0.0);
        prescribe(&mut sim, bb, xb, 0.0, DVec2::ZERO, 0.0);
        sim.step();
    }
    let f0 = the_contact(&mut sim);
    let kt = Material::default().tangential_stiffness;
    eprintln!(
        "at rest: f_n = {:.4} N, f_t = {:.4} N (k_t · 0.5 δ₀ = {:.4} N)",
        f0.normal,
        f0.tangential,
        kt * 0.5 * d0
    );
    assert!(f0.tangential.abs() > 0.3 * kt * 0.5 * d0, "the spring must be loaded: {}", f0.tangential);
    assert!(!f0.sliding);
    // 3. Rigid rotation by 90° about the centre.
    let c = 0.5 * (xa + xb);
    let steps = 20_000u32;
    let omega = 0.5 * std::f64::consts::PI / (steps as f64 * dt);
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..steps {
        let th = omega * k as f64 * dt;
        let r = DVec2::from_angle(th);
        for (e, x) in [(a, xa), (bb, xb)] {
            let p = c + r.rotate(x - c);
            prescribe(&mut sim, e, p, th, omega * (p - c).perp(), omega);
        }
        sim.step();
        let f = the_contact(&mut sim);
        // The force was computed at the predicted angle th + ω Δt.
        let turned = DVec2::from_angle(th + omega * dt).rotate(f0.vector);
        worst.0 = worst.0.max((f.tangential - f0.tangential).abs() / f0.tangential.abs());
        worst.1 = worst.1.max((f.normal - f0.normal).abs() / f0.normal.abs());
        worst.2 = worst.2.max((f.vector - turned).length() / f0.vector.length());
    }
    eprintln!(
        "over 90°: worst relative change f_t {:.2e}, f_n {:.2e}, force vector vs rotated {:.2e}",
        worst.0, worst.1, worst.2
    );
    assert!(worst.0 < 1e-3, "tangential force changed by {:.2e}", worst.0);
    assert!(worst.1 < 1e-3, "normal force changed by {:.2e}", worst.1);
    assert!(worst.2 < 1e-3, "force vector did not turn with the pair: {:.2e}", worst.2);
}

/// Collision of the lightest grain of `packing` (long axis turned along y) with its image
/// turned by 180°, head-on along x at ±v0 = 0.1 m/s, Δt = t_c/steps_per_tc (t_c of this pair, the lightest of the packing).
/// Returns (restitution of the centroid velocities along x, contact duration in t_c,
/// peak overlap depth δ = a/|S| in m).
fn lightest_collision(packing: &Packing, steps_per_tc: f64, tip: bool) -> (f64, f64, f64) {
    let lightest =
        packing.grains.iter().min_by(|p, q| polygon_area(&p.vertices).total_cmp(&polygon_area(&q.vertices))).unwrap();
    // Centred, and turned so that its long axis is along y (`tip` false: the pair meets
    // side to side, the partner is the grain turned by 180°; a Voronoi sliver approached
    // along a slanted length would slide past its image) or along x (`tip`: the partner is
    // the mirror image in the y axis, so the tips meet, the contact of largest lever arm).
    let c = polygon_centroid(&lightest.vertices);
    let centred: Vec<DVec2> = lightest.vertices.iter().map(|p| *p - c).collect();
    let long = polydem::measure::long_axis_deg(&polydem::measure::polygon_inertia(&centred, 1.0));
    let shape = rotated(&centred, ((if tip { 0.0 } else { 90.0 }) - long).to_radians());
    let half_extent = shape.iter().map(|p| p.x.abs()).fold(0.0, f64::max);
    let gap = 0.01 * half_extent;
    let left = moved(&shape, DVec2::new(-half_extent - gap, 0.0));
    let right: Vec<DVec2> = if tip {
        shape.iter().rev().map(|p| DVec2::new(half_extent + gap - p.x, p.y)).collect()
    } else {
        shape.iter().map(|p| DVec2::new(half_extent + gap, 0.0) - *p).collect()
    };
    let material = packing.material.unwrap_or_default();
    let params = SimParams { dt_fraction: 1.0 / steps_per_tc, background_damping: 0.0, ..SimParams::default() };
    let mut b = SimulationBuilder::new(params);
    b.materials(vec![material]);
    let v0 = 0.1;
    let ea = b.spawn_grain(GrainSpec::new(left).with_velocity(DVec2::new(v0, 0.0)));
    let eb = b.spawn_grain(GrainSpec::new(right).with_velocity(DVec2::new(-v0, 0.0)));
    let mut sim = b.build().unwrap();
    let dt = sim.clock().dt;
    let t_c = dt * steps_per_tc;
    let mut depth: Vec<(f64, f64)> = Vec::new(); // (time, δ) while in contact
    for k in 0..(400.0 * steps_per_tc) as u64 {
        sim.step();
        let mut q = sim.world.query::<&ContactGeometry>();
        match q.iter(&sim.world).next() {
            Some(g) => depth.push(((k + 1) as f64 * dt, g.depth)),
            None if !depth.is_empty() => break,
            None => {}
        }
    }
    assert!(
        depth.len() > 4,
        "the grains never met: {} samples, half extent {half_extent:e} m, dt {dt:e}, states {:?} {:?}",
        depth.len(),
        state(&sim, ea),
        state(&sim, eb)
    );
    assert!(!sim.diagnostics().failed());
    let (va, vb) = (state(&sim, ea).2, state(&sim, eb).2);
    let e = (vb.x - va.x) / (2.0 * v0);
    // Start and end of the contact: the depth extrapolated linearly to zero from its first
    // (last) two samples, so the duration is not quantised by Δt.
    let n = depth.len();
    let zero = |(t1, d1): (f64, f64), (t2, d2): (f64, f64)| t1 - d1 * (t2 - t1) / (d2 - d1);
    let (t_on, t_off) = (zero(depth[0], depth[1]), zero(depth[n - 1], depth[n - 2]));
    // Peak: parabola through the largest sample and its neighbours.
    let m = (1..n - 1).max_by(|&i, &j| depth[i].1.total_cmp(&depth[j].1)).unwrap();
    let (y0, y1, y2) = (depth[m - 1].1, depth[m].1, depth[m + 1].1);
    let peak = y1 + 0.125 * (y2 - y0).powi(2) / (2.0 * y1 - y0 - y2);
    ((e), (t_off - t_on) / t_c, peak)
}

#[test]
fn lightest_grain_collision_is_converged_at_the_default_time_step() {
    let path = format!("{}/data/packing-iso-1500-s1.json", env!("CARGO_MANIFEST_DIR"));
    let packing = Packing::read(&path).unwrap();
    for tip in [false, true] {
        let name = if tip { "tip to tip" } else { "side to side" };
        let reference = lightest_collision(&packing, 200.0, tip);
        eprintln!(
            "{name}, t_c/200: e = {:.5}, duration = {:.5} t_c, peak δ = {:.5e} m",
            reference.0, reference.1, reference.2
        );
        for steps in [25.0, 50.0, 100.0] {
            let (e, dur, peak) = lightest_collision(&packing, steps, tip);
            eprintln!(
                "{name}, t_c/{steps}: e = {e:.5} ({:+.3} %), duration = {dur:.5} t_c ({:+.3} %), peak δ = {:.5e} m ({:+.3} %)",
                100.0 * (e / reference.0 - 1.0),
                100.0 * (dur / reference.1 - 1.0),
                peak,
                100.0 * (peak / reference.2 - 1.0)
            );
            if steps == 50.0 {
                assert!((e / reference.0 - 1.0).abs() < 0.01, "{name}: restitution {e} vs {}", reference.0);
                assert!((dur / reference.1 - 1.0).abs() < 0.01, "{name}: duration {dur} vs {}", reference.1);
                assert!((peak / reference.2 - 1.0).abs() < 0.01, "{name}: peak {peak} vs {}", reference.2);
            }
        }
    }
}
