//! Elongation, rotation, spreading and measured grain shape.

use polydem::geometry::{Polygon, is_convex_ccw, polygon_area, polygon_centroid};
use polydem::sample::*;

use super::{max_relative_overlap, params};

fn shaped(orientation: Orientation, lambda: f64, seed: u64, periodic_y: bool) -> (Vec<Polygon>, Domain) {
    let mut t = tessellate(&params(true, periodic_y, seed)).unwrap();
    let mut rng = Rng::stream(seed, 1);
    apply_orientation(&mut t.cells, &mut t.domain, lambda, orientation, &mut rng);
    (t.cells, t.domain)
}

#[test]
fn orientation_names_round_trip() {
    for o in Orientation::ALL {
        assert_eq!(o.to_string().parse::<Orientation>(), Ok(o));
    }
    assert_eq!(Orientation::ALL.map(|o| o.to_string()), ["iso", "H", "V", "HR", "VR", "isoR"]);
    let e = "h".parse::<Orientation>().unwrap_err().to_string();
    assert!(e.contains("\"h\"") && e.contains("iso, H, V, HR, VR, isoR"), "{e}");
}

/// Shape statistics of 4 samples (6000 grains) per orientation, λ = 2.3.
fn shape_report(periodic_y: bool) -> Vec<(Orientation, ShapeSummary)> {
    let lambda = 2.3;
    Orientation::ALL
        .iter()
        .map(|&o| {
            let mut all = Vec::new();
            for seed in 0..4 {
                let (cells, domain) = shaped(o, lambda, seed, periodic_y);
                // Stretch keeps areas (to rounding), convexity, and the tiling of the new box.
                let total: f64 = cells.iter().map(|c| polygon_area(&c.vertices)).sum();
                assert!((total / domain.area() - 1.0).abs() < 1e-12);
                assert!(cells.iter().all(|c| is_convex_ccw(&c.vertices).is_ok()));
                all.extend(cells);
            }
            let s = shape_summary(all.iter().map(|c| c.vertices.as_slice()));
            println!(
                "{o:>3} (periodic y: {periodic_y}): aspect {}; axis {:.2}° order {:.3}; ensemble aspect {:.4} axis {:.2}°",
                s.aspect_ratio,
                s.orientation.angle.to_degrees(),
                s.orientation.order,
                s.ensemble.aspect_ratio,
                s.ensemble.major_axis_angle.to_degrees()
            );
            (o, s)
        })
        .collect()
}

/// Measured (seeds 0–3, 4 × 1500 grains; std of a mean ≈ 0.34/√6000 ≈ 0.005 for iso,
/// 0.01 for λ = 2.3), bulk = periodic x and y, box = periodic x, clipped at y = 0, H:
///
/// | set        | mean  | std   | q1    | median | q3    | max   | ensemble |
/// |------------|-------|-------|-------|--------|-------|-------|----------|
/// | iso bulk   | 1.462 | 0.333 | 1.231 | 1.393  | 1.600 | 7.15  | 1.009    |
/// | H bulk     | 2.553 | 0.722 | 2.074 | 2.448  | 2.909 | 14.85 | 2.300    |
/// | V bulk     | 2.552 | 0.721 | 2.055 | 2.433  | 2.925 | 7.88  | 2.301    |
/// | iso box    | 1.465 | 0.338 | 1.232 | 1.393  | 1.604 | 7.15  | 1.011    |
/// | H box      | 2.573 | 0.742 | 2.079 | 2.457  | 2.938 | 14.85 | 2.313    |
/// | V box      | 2.538 | 0.730 | 2.038 | 2.418  | 2.913 | 8.05  | 2.287    |
///
/// The Voronoi cells are themselves elongated (iso mean 1.46) in random directions, so
/// the mean of the individual aspect ratios after the stretch exceeds λ by ≈ 11 % and the
/// median by ≈ 6 %; the aspect ratio of the summed second-moment tensor (isotropic to
/// 1 % for iso) equals λ to 0.6 %. Tolerances below are about 5 standard errors.
#[test]
fn elongation_measured_aspect_ratio() {
    let lambda = 2.3;
    let get = |r: &[(Orientation, ShapeSummary)], o| r.iter().find(|x| x.0 == o).unwrap().1;
    for r in [shape_report(true), shape_report(false)] {
        let (iso, h, v) = (get(&r, Orientation::Iso), get(&r, Orientation::H), get(&r, Orientation::V));
        let (hr, vr) = (get(&r, Orientation::HR), get(&r, Orientation::VR));
        assert!((iso.aspect_ratio.mean - 1.46).abs() < 0.025, "{}", iso.aspect_ratio);
        assert!((iso.aspect_ratio.median - 1.39).abs() < 0.025, "{}", iso.aspect_ratio);
        assert!(iso.orientation.order < 0.05, "iso cells have no preferred axis");
        assert!((iso.ensemble.aspect_ratio - 1.0).abs() < 0.02);
        for s in [h, v] {
            assert!((s.aspect_ratio.mean - 2.555).abs() < 0.05, "{}", s.aspect_ratio);
            assert!((s.aspect_ratio.median - 2.44).abs() < 0.05, "{}", s.aspect_ratio);
            assert!((s.ensemble.aspect_ratio / lambda - 1.0).abs() < 0.01, "{}", s.ensemble.aspect_ratio);
            assert!(s.orientation.order > 0.9);
        }
        // H along x (0° ≡ 180°), V along y (90°); random rotation removes the alignment.
        let from_x = h.orientation.angle.min(std::f64::consts::PI - h.orientation.angle);
        assert!(from_x.to_degrees() < 1.0, "H axis {}°", from_x.to_degrees());
        assert!((v.orientation.angle.to_degrees() - 90.0).abs() < 1.0);
        assert!(hr.orientation.order < 0.05 && vr.orientation.order < 0.05);
        assert!((hr.ensemble.aspect_ratio - 1.0).abs() < 0.03);
        // Rotation does not change a grain's shape: same aspect ratios as unrotated H / V.
        assert!((hr.aspect_ratio.mean - h.aspect_ratio.mean).abs() < 1e-9);
        assert!((vr.aspect_ratio.median - v.aspect_ratio.median).abs() < 1e-9);
    }
}

#[test]
fn stretched_isotropic_shape_has_aspect_lambda() {
    // A regular 64-gon has isotropic second moments: stretched, its aspect ratio is λ.
    let mut cells = vec![polydem::geometry::regular_polygon(64, 1e-3, 0.3)];
    let mut d = Domain { width: 1.0, height: 1.0, periodic_x: false, periodic_y: false };
    stretch(&mut cells, &mut d, Orientation::V.stretch_factors(2.3));
    let g = grain_shape(&cells[0].vertices);
    assert!((g.aspect_ratio - 2.3).abs() < 1e-12 && (g.major_axis_angle - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
}

#[test]
fn spread_and_random_rotation_without_overlap() {
    let (mut cells, mut domain) = shaped(Orientation::H, 2.3, 5, false);
    let shapes: Vec<_> = cells.iter().map(|c| c.centred().0).collect();
    let centroids: Vec<_> = cells.iter().map(|c| polygon_centroid(&c.vertices)).collect();
    let f = rotation_safe_spread(&cells, &domain);
    println!("rotation-safe spread factor for λ = 2.3: {f:.3}");
    let w0 = domain.width;
    spread(&mut cells, &mut domain, f);
    assert_eq!(domain.width, w0 * f);
    for (k, c) in cells.iter().enumerate() {
        let (shape, centroid) = c.centred();
        assert!((centroid - f * centroids[k]).length() < 1e-12 * domain.width);
        let dev = shape.vertices.iter().zip(&shapes[k].vertices).map(|(a, b)| a.distance(*b)).fold(0.0, f64::max);
        assert!(dev < 1e-15, "grain {k} changed shape by {dev} m");
    }
    rotate_randomly(&mut cells, &mut Rng::stream(5, 1));
    assert_eq!(max_relative_overlap(&cells, &domain, 1e-6), 0.0);
}

/// The box aspect after elongation (`polydem::sample::loose` docs, "Box aspect"): the lattice
/// is chosen for `(W/H)·s_y/s_x`, so the stretched box ends near the requested 50 × 30 instead of
/// `(5/3)·λ^{±1}`; exactly `(nx/ny)·s_x/s_y` for the factor pair of N closest to that ratio.
#[test]
fn elongated_box_keeps_the_requested_aspect() {
    let want = 50.0 / 30.0;
    for (n, o, lattice, max_off) in [
        (1500, Orientation::Iso, (50.0, 30.0), 1e-12),
        (1500, Orientation::V, (75.0, 20.0), 0.025),
        (1500, Orientation::VR, (75.0, 20.0), 0.025),
        (1500, Orientation::H, (30.0, 50.0), 0.18),
        (1485, Orientation::H, (33.0, 45.0), 0.015),
    ] {
        let lambda = if o == Orientation::Iso { 1.0 } else { 2.3 };
        let lp = LooseParams {
            tessellation: TessellationParams { n_grains: n, seed: 4, ..TessellationParams::default() },
            aspect: lambda,
            orientation: o,
            spread: None,
        };
        let s = loose_sample(&lp).unwrap();
        let aspect = s.domain.width / s.domain.height;
        let f = o.stretch_factors(lambda);
        let exact = lattice.0 / lattice.1 * f.x / f.y;
        println!(
            "{o} N = {n}: box {:.3} × {:.3} d, aspect {aspect:.4} (requested {want:.4})",
            s.domain.width / s.mean_diameter / s.spread,
            s.domain.height / s.mean_diameter / s.spread
        );
        assert!((aspect / exact - 1.0).abs() < 1e-12, "{o}: {aspect} vs lattice {lattice:?} → {exact}");
        assert!((aspect / want - 1.0).abs() < max_off, "{o}: aspect {aspect}");
        assert_eq!(lattice_shape(n, lattice_aspect(want, lambda, o)), (lattice.0 as usize, lattice.1 as usize));
    }
}
