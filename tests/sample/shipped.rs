//! The packings shipped in `data/`: they read back valid, and their contact fabric is what
//! the paper states for the initial samples (its finding 5): no preferred direction for the
//! isotropic grains, the major axis along the stretch for the elongated ones.

use glam::DVec2;
use polydem::geometry::{overlap_convex, polygon_centroid};
use polydem::measure::Tensor2;
use polydem::sample::Packing;

/// Fabric of the grain–grain contacts of `p`: `(2/N_p) Σ_c u⊗u` over overlapping pairs, `u`
/// the unit centre-to-centre direction (trace = mean grain–grain coordination), and the
/// number of contacts. Pairs farther apart than 4 d cannot touch (no grain is that long).
fn contact_fabric(p: &Packing) -> (Tensor2, usize) {
    let c: Vec<DVec2> = p.grains.iter().map(|g| polygon_centroid(&g.vertices)).collect();
    let (mut t, mut n) = (Tensor2::default(), 0);
    for a in 0..c.len() {
        for b in a + 1..c.len() {
            let d = c[b] - c[a];
            if d.length() < 4.0 * p.mean_diameter
                && overlap_convex(&p.grains[a].vertices, &p.grains[b].vertices, 0.0).is_some()
            {
                let u = d.normalize();
                t.xx += u.x * u.x;
                t.xy += u.x * u.y;
                t.yx += u.x * u.y;
                t.yy += u.y * u.y;
                n += 1;
            }
        }
    }
    let k = 2.0 / c.len() as f64;
    (Tensor2 { xx: k * t.xx, xy: k * t.xy, yx: k * t.yx, yy: k * t.yy }, n)
}

#[test]
fn shipped_packings_have_the_papers_initial_fabric() {
    // (file, expected major direction in degrees or None for isotropic)
    for (name, axis) in [("iso", None), ("h23", Some(0.0)), ("v23", Some(90.0))] {
        let path = format!("{}/data/packing-{name}-1500-s1.json", env!("CARGO_MANIFEST_DIR"));
        let p = Packing::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let (f, n) = contact_fabric(&p);
        let anisotropy = (f.xx - f.yy).hypot(2.0 * f.xy) / f.trace();
        let theta = 0.5 * (2.0 * f.xy).atan2(f.xx - f.yy).to_degrees();
        println!(
            "{name}: {n} contacts, F = [{:.3} {:.3}; {:.3}], F_yy − F_xx = {:.3}, θ_F = {:.1}°, anisotropy {anisotropy:.3}",
            f.xx,
            f.xy,
            f.yy,
            f.yy - f.xx,
            theta.rem_euclid(180.0)
        );
        assert_eq!(p.grains.len(), 1500);
        match axis {
            // Sampling noise of a random contact network is ~ 1/√n_c ≈ 0.017 here; the iso
            // packing has 0.051 at θ_F = 44.7°, the fabric side of its residual shear stress
            // σ_xy = 0.11 p. 0.1 is far below the elongated samples' 0.34.
            None => assert!(anisotropy < 0.1, "{name}: anisotropy {anisotropy}"),
            Some(want) => {
                assert!(anisotropy > 0.25, "{name}: anisotropy {anisotropy}");
                let off = (theta - want).rem_euclid(180.0);
                assert!(off.min(180.0 - off) < 5.0, "{name}: θ_F = {theta}° vs {want}°");
            }
        }
    }
}
