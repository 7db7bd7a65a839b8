//! Compression by four walls: target pressure, wall stress = Rothenburg–Selvadurai stress,
//! determinism, and the orientation of elongated grains.

use polydem::compression::*;
use polydem::measure::{Tensor2, coordination};
use polydem::prelude::*;
use polydem::sample::*;

fn loose(n: usize, aspect: f64, orientation: Orientation, seed: u64) -> LooseParams {
    LooseParams {
        tessellation: TessellationParams {
            n_grains: n,
            width_d: 1.0,
            height_d: 1.0,
            seed,
            ..TessellationParams::default()
        },
        aspect,
        orientation,
        spread: None,
    }
}

fn quiet(threads: usize) -> CompressParams {
    CompressParams { threads, ..CompressParams::default() }
}

fn print_summary(name: &str, g: &Generated, p: f64) {
    let t = g.stress.total();
    let st = g.compressed.state;
    println!(
        "{name}: {} steps (settling from {}), {:.1} s; P/p = {:?}; σ/p = [{:.4} {:.4} {:.4} {:.4}]; e = {:.4}; z = {:.3} ({:.3} without {} rattlers)",
        g.compressed.steps,
        g.compressed.settling_from,
        g.compressed.wall_time,
        st.pressures.map(|q| (q / p * 1e4).round() / 1e4),
        t.xx / p,
        t.xy / p,
        t.yx / p,
        t.yy / p,
        g.void_ratio(),
        g.coordination.mean,
        g.coordination.mean_without_rattlers,
        g.coordination.rattlers
    );
}

#[test]
fn compression_reaches_the_target_and_wall_stress_equals_contact_stress() {
    let cp = quiet(1);
    let p = cp.pressure;
    let g = generate(&loose(144, 1.0, Orientation::Iso, 3), &cp).expect("compression converges");
    print_summary("iso 144", &g, p);
    let st = g.compressed.state;
    // The stop criterion: every wall within 1 %, kinetic energy below the threshold.
    assert!(st.worst_relative_error(p) <= cp.stop.pressure_tolerance, "{:?}", st.pressures);
    assert!(g.compressed.kinetic <= cp.stop.kinetic_tolerance);
    assert!(!g.compressed.sim.diagnostics().failed());
    // Rothenburg–Selvadurai stress over the box area = the walls' pressures, within 2 %.
    let t: Tensor2 = g.stress.total();
    let side = 0.5 * (st.pressures[0] + st.pressures[1]);
    let ends = 0.5 * (st.pressures[2] + st.pressures[3]);
    let (ex, ey) = (t.xx / side - 1.0, t.yy / ends - 1.0);
    println!("σ_xx / P_sides − 1 = {ex:.2e}, σ_yy / P_ends − 1 = {ey:.2e}");
    assert!(ex.abs() < 0.02 && ey.abs() < 0.02, "{ex} {ey}");
    // Torque balance of every grain: σ symmetric.
    assert!((t.xy - t.yx).abs() < 1e-3 * p, "{} {}", t.xy, t.yx);
    // Grain–wall contacts: the wall part is the boundary stress and carries load.
    assert!(g.stress.grain_wall_contacts > 0 && g.stress.grain_grain_contacts > 0);
    // Physically sensible packing, and counts consistent with the contact entities.
    let e = g.void_ratio();
    assert!(e > 0.0 && e < 0.4, "e = {e}");
    let mut sim = g.compressed.sim;
    let c = coordination(&sim.world, 2);
    assert_eq!(c.grain_grain + c.grain_wall, sim.contact_count());
    assert!(c.mean > 3.0 && c.mean < 6.0, "z = {}", c.mean);
    // Friction goes back to μ after the compression, in the simulation and the file.
    assert_eq!(sim.world.resource::<Materials>().0[0].friction, 0.5);
    let pk = &g.packing;
    assert_eq!(pk.material.map(|m| m.friction), Some(0.5));
    let prep = pk.preparation.as_ref().unwrap();
    assert_eq!((prep.compression_friction, prep.pressure), (0.0, p));
    assert_eq!(prep.void_ratio, e);
    // The box frame: inner wall faces at 0 and (width, height); grains inside up to the
    // contact overlap (≪ d).
    let slack = 0.01 * pk.mean_diameter;
    for gr in &pk.grains {
        for v in &gr.vertices {
            assert!(v.x > -slack && v.y > -slack, "{v}");
            assert!(v.x < pk.domain.width + slack && v.y < pk.domain.height + slack, "{v}");
        }
    }
    // Round trip through a file, material and preparation included, bit for bit.
    let path = crate::common::scratch("compressed.json");
    pk.write(&path).unwrap();
    let back = Packing::read(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(&back, pk);
    // A packing without the new fields still reads (older files).
    let mut plain = pk.clone();
    plain.material = None;
    plain.preparation = None;
    let text = plain.to_json_string().unwrap();
    assert!(!text.contains("material") && !text.contains("preparation"));
    assert_eq!(Packing::from_json_str(&text).unwrap(), plain);
    // A corrupt material is named.
    let bad = pk.to_json_string().unwrap().replace("\"friction\":0.5", "\"friction\":-1.0");
    let err = Packing::from_json_str(&bad).unwrap_err().to_string();
    assert!(err.contains("material.friction = -1"), "{err}");
}

#[test]
fn same_seed_same_packing_bit_for_bit_at_any_thread_count() {
    let lp = loose(100, 1.0, Orientation::Iso, 7);
    let a = generate(&lp, &quiet(1)).unwrap();
    let b = generate(&lp, &quiet(2)).unwrap();
    print_summary("iso 100 (1 thread)", &a, 1.6e5);
    assert_eq!(a.compressed.steps, b.compressed.steps);
    assert_eq!(a.packing.to_json_string().unwrap(), b.packing.to_json_string().unwrap());
    assert_eq!(a.packing, b.packing);
    let c = loose_sample(&loose(100, 1.0, Orientation::Iso, 8)).unwrap();
    assert_ne!(c.cells, a.loose.cells);
}

/// Axial distance between two angles (rad), in [0, π/2].
fn axial_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::PI);
    d.min(std::f64::consts::PI - d)
}

#[test]
fn elongated_grains_keep_their_orientation_through_compression() {
    for (o, want) in [(Orientation::H, 0.0_f64), (Orientation::V, 90.0)] {
        let g = generate(&loose(144, 2.3, o, 5), &quiet(1)).expect("converges");
        print_summary(&format!("{o} λ = 2.3, 144"), &g, 1.6e5);
        let before = shape_summary(g.loose.cells.iter().map(|c| c.vertices.as_slice()));
        let after = shape_summary(g.packing.grains.iter().map(|r| r.vertices.as_slice()));
        let (a0, a1) = (before.orientation.angle.to_degrees(), after.orientation.angle.to_degrees());
        println!(
            "  mean axis before {a0:.2}° (order {:.3}), after {a1:.2}° (order {:.3}); aspect {}",
            before.orientation.order, after.orientation.order, after.aspect_ratio
        );
        let off = axial_distance(after.orientation.angle, want.to_radians()).to_degrees();
        assert!(off < 3.0, "{o}: mean axis {a1}° vs {want}°");
        assert!(after.orientation.order > 0.8, "{o}: order {}", after.orientation.order);
        // Shapes are rigid: the aspect-ratio distribution is unchanged.
        assert!((after.aspect_ratio.mean / before.aspect_ratio.mean - 1.0).abs() < 1e-9);
    }
}

#[test]
fn an_affine_approach_closes_a_very_loose_box_in_fewer_steps_and_meets_the_same_checks() {
    // Randomly turned elongated grains need a large spread (f = 3.5 here, 5.25 for 1500
    // grains): the plain walls sweep a gas of f² times the final area at v_w; the affine
    // approach closes it at v_w/(f d).
    let lp = loose(144, 2.3, Orientation::VR, 3);
    let plain = generate(&lp, &quiet(2)).expect("plain compression converges");
    let cp = CompressParams { affine_approach: true, ..quiet(2) };
    let g = generate(&lp, &cp).expect("affine compression converges");
    print_summary("VR 144 plain", &plain, cp.pressure);
    print_summary("VR 144 affine", &g, cp.pressure);
    let (p, st) = (cp.pressure, g.compressed.state);
    assert!(plain.loose.spread > 3.0, "spread {}", plain.loose.spread);
    let until = g.compressed.affine_until.expect("the affine stage ended at a check");
    println!("affine stage to step {until}; {} steps against {}", g.compressed.steps, plain.compressed.steps);
    assert!(plain.compressed.affine_until.is_none());
    // The plain approach's steps grow with the box (the walls travel at v_w), the affine
    // one's with ln f only: 217 000 against 372 000 steps here, 428 500 against 2 650 500
    // for the 1500-grain VR sample (docs/validation.md).
    assert!(g.compressed.steps < plain.compressed.steps, "the affine approach must take fewer steps");
    // The same checks as the plain compression: the criterion, wall stress = contact stress.
    assert!(st.worst_relative_error(p) <= cp.stop.pressure_tolerance, "{:?}", st.pressures);
    assert!(g.compressed.kinetic <= cp.stop.kinetic_tolerance);
    let t = g.stress.total();
    let (ex, ey) = (
        t.xx / (0.5 * (st.pressures[0] + st.pressures[1])) - 1.0,
        t.yy / (0.5 * (st.pressures[2] + st.pressures[3])) - 1.0,
    );
    assert!(ex.abs() < 0.02 && ey.abs() < 0.02, "{ex} {ey}");
    assert!((t.xy - t.yx).abs() < 1e-3 * p, "{} {}", t.xy, t.yx);
    // Recorded in the packing file, and read back.
    let prep = g.packing.preparation.as_ref().unwrap();
    assert_eq!(prep.affine_until, Some(until));
    let back = Packing::from_json_str(&g.packing.to_json_string().unwrap()).unwrap();
    assert_eq!(back, g.packing);
    assert!(!plain.packing.to_json_string().unwrap().contains("affine_until"));
}
