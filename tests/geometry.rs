//! The overlap kernel against an independent computation (parry's convex polygon
//! intersection, then the shoelace formula) and its symmetries; degenerate cases.

use crate::common::*;
use polydem::prelude::*;
use proptest::prelude::*;

fn parry_area(a: &[DVec2], b: &[DVec2]) -> f64 {
    let mut pts = Vec::new();
    parry2d_f64::transformation::convex_polygons_intersection_points(a, b, &mut pts);
    polygon_area(&pts).abs()
}

fn area_of(o: Option<Overlap>) -> f64 {
    o.map_or(0.0, |o| o.area)
}

fn poly_strategy() -> impl Strategy<Value = (Vec<DVec2>, Vec<DVec2>, f64, f64, f64, f64)> {
    (any::<u64>(), 3usize..9, 3usize..9, -1.2f64..1.2, -1.2f64..1.2, 0.0f64..6.3).prop_map(
        |(seed, na, nb, dx, dy, rot)| {
            let mut rng = Rng(seed);
            let a = random_convex(&mut rng, na, 1.0);
            let b = moved(&rotated(&random_convex(&mut rng, nb, 0.8), rot), DVec2::new(dx, dy));
            (a, b, rng.range(-5.0, 5.0), rng.range(-5.0, 5.0), rng.range(0.0, 6.3), 0.0)
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// Area equals parry's independent intersection to 1e-9 of the polygon area.
    #[test]
    fn overlap_area_matches_parry((a, b, _, _, _, _) in poly_strategy()) {
        let ours = area_of(overlap_convex(&a, &b, 0.0));
        let theirs = parry_area(&a, &b);
        prop_assert!((ours - theirs).abs() <= 1e-9 * polygon_area(&a), "ours {ours} parry {theirs}");
    }

    /// Symmetric in (a, b); bounded by 0 and the smaller area; finite fields.
    #[test]
    fn overlap_is_symmetric_and_bounded((a, b, _, _, _, _) in poly_strategy()) {
        let ab = overlap_convex(&a, &b, 0.0);
        let ba = overlap_convex(&b, &a, 0.0);
        let (x, y) = (area_of(ab), area_of(ba));
        let scale = polygon_area(&a).min(polygon_area(&b));
        prop_assert!((x - y).abs() <= 1e-12 * scale.max(1.0));
        prop_assert!(x >= 0.0 && x <= scale * (1.0 + 1e-12));
        if let (Some(o), Some(p)) = (ab, ba) {
            prop_assert!(o.centroid.is_finite() && o.normal.is_finite() && o.depth().is_finite());
            prop_assert!((o.centroid - p.centroid).length() <= 1e-9);
            if o.kind == OverlapKind::Crossing && o.area > 1e-6 {
                // The normal from b into a is the opposite of the one from a into b.
                prop_assert!((o.normal + p.normal).length() <= 1e-6, "{:?} {:?}", o.normal, p.normal);
            }
        }
    }

    /// Invariant under a joint translation and rotation (area, depth; centroid and normal move along).
    #[test]
    fn overlap_is_invariant_under_rigid_motion((a, b, tx, ty, rot, _) in poly_strategy()) {
        let o = overlap_convex(&a, &b, 0.0);
        let r = DVec2::from_angle(rot);
        let t = DVec2::new(tx, ty);
        let ma: Vec<_> = a.iter().map(|p| r.rotate(*p) + t).collect();
        let mb: Vec<_> = b.iter().map(|p| r.rotate(*p) + t).collect();
        let m = overlap_convex(&ma, &mb, 0.0);
        prop_assert!((area_of(o) - area_of(m)).abs() <= 1e-9);
        if let (Some(o), Some(m)) = (o, m) {
            prop_assert!((r.rotate(o.centroid) + t - m.centroid).length() <= 1e-8);
            if o.kind == OverlapKind::Crossing && o.area > 1e-6 {
                prop_assert!((r.rotate(o.normal) - m.normal).length() <= 1e-6);
                // depth = a/|S|: its error is the chord's relative error times the depth, so
                // for a crossing with a tiny chord (a polygon through the other, depth ≫ its
                // size: 2.4e3 with |S| = 1.1e-4 in proptest-regressions/geometry.txt) the bound is
                // relative; for depths up to the polygons' size it is the absolute 1e-8.
                prop_assert!((o.depth() - m.depth()).abs() <= 1e-8 * o.depth().max(1.0));
            }
        }
    }
}

#[test]
fn face_to_face_overlap_gives_depth_equal_to_overlap_width() {
    // Two unit squares overlapping by h along x: area = h·1, |S| = 1, δ = h, n̂ = +x.
    let h = 0.01;
    let a = square(1.0);
    let b = moved(&square(1.0), DVec2::new(1.0 - h, 0.0));
    let o = overlap_convex(&a, &b, 0.0).unwrap();
    assert!((o.area - h).abs() < 1e-14);
    assert!((o.depth() - h).abs() < 1e-14);
    assert!((o.normal - DVec2::X).length() < 1e-14);
    assert!((o.centroid - DVec2::new(0.5 - h / 2.0, 0.0)).length() < 1e-14);
    assert!((o.penetration - h).abs() < 1e-14);
}

#[test]
fn vertex_into_edge_depth_is_half_the_indentation() {
    // A square standing on a vertex pressed a depth h into a flat face: the overlap is a
    // right isosceles triangle of area h², chord 2h, so δ = a/|S| = h/2.
    let h = 0.02;
    let s = 1.0;
    let diamond =
        moved(&rotated(&square(s), std::f64::consts::FRAC_PI_4), DVec2::new(0.0, s / 2.0 + s / 2f64.sqrt() - h));
    let floor = square(s);
    let o = overlap_convex(&floor, &diamond, 0.0).unwrap();
    assert!((o.area - h * h).abs() < 1e-12, "{}", o.area);
    assert!((o.depth() - h / 2.0).abs() < 1e-12);
    assert!((o.normal - DVec2::Y).length() < 1e-12);
}

#[test]
fn degenerate_configurations_give_finite_results() {
    let a = square(1.0);
    let cases: Vec<(&str, Vec<DVec2>)> = vec![
        ("identical", a.clone()),
        ("touching edge", moved(&a, DVec2::new(1.0, 0.0))),
        ("touching corner", moved(&a, DVec2::new(1.0, 1.0))),
        ("shared edge line, half overlap", moved(&a, DVec2::new(0.5, 0.0))),
        (
            "vertex on edge",
            moved(&rotated(&a, std::f64::consts::FRAC_PI_4), DVec2::new(0.5 + std::f64::consts::FRAC_1_SQRT_2, 0.0)),
        ),
        ("contained", moved(&square(0.2), DVec2::new(0.1, 0.1))),
        ("near-zero overlap", moved(&a, DVec2::new(1.0 - 1e-13, 0.3))),
        ("crossed (X)", rectangle(3.0, 0.2).vertices),
        (
            "repeated vertex",
            vec![DVec2::new(-0.5, -0.5), DVec2::new(-0.5, -0.5), DVec2::new(0.5, -0.5), DVec2::new(0.0, 0.5)],
        ),
    ];
    for (name, b) in cases {
        for (p, q) in [(&a, &b), (&b, &a)] {
            if let Some(o) = overlap_convex(p, q, 0.0) {
                let fields = [
                    o.area,
                    o.centroid.x,
                    o.centroid.y,
                    o.chord.x,
                    o.chord.y,
                    o.normal.x,
                    o.normal.y,
                    o.depth(),
                    o.penetration,
                ];
                assert!(fields.iter().all(|x| x.is_finite()), "{name}: {o:?}");
                assert!((o.normal.length() - 1.0).abs() < 1e-12, "{name}: normal {:?}", o.normal);
            }
        }
    }
    // Touching without overlap is no overlap.
    assert!(overlap_convex(&a, &moved(&a, DVec2::new(1.0, 0.0)), 0.0).is_none());
    // One inside the other is reported as contained (a time-step failure), with its area.
    let o = overlap_convex(&a, &moved(&square(0.2), DVec2::new(0.1, 0.1)), 0.0).unwrap();
    assert_eq!(o.kind, OverlapKind::Contained);
    assert!((o.area - 0.04).abs() < 1e-14);
    // A bar through the square has four crossings whose chords cancel: no contact line.
    let o = overlap_convex(&a, &rectangle(3.0, 0.2).vertices, 0.0).unwrap();
    assert_eq!(o.kind, OverlapKind::Pierced);
    assert!((o.area - 0.2).abs() < 1e-14);
    // A bar across the corner crosses the boundary twice: a proper contact line, whose
    // normal points from the square's centre towards the corner.
    let bar = moved(&rotated(&rectangle(3.0, 0.2).vertices, -std::f64::consts::FRAC_PI_4), DVec2::new(0.5, 0.5));
    let o = overlap_convex(&a, &bar, 0.0).unwrap();
    assert_eq!(o.kind, OverlapKind::Crossing);
    assert!((o.normal - DVec2::new(1.0, 1.0).normalize()).length() < 1e-12, "{:?}", o.normal);
}

#[test]
fn polygon_mass_properties_match_closed_forms() {
    // Rectangle w × h: I = ρ w h (w² + h²)/12; i_xx = ρ w h³/12, i_yy = ρ h w³/12, i_xy = 0.
    let (w, h, rho) = (3.0, 2.0, 7.0);
    let mp = mass_properties(&rectangle(w, h).vertices, rho);
    assert!((mp.area - w * h).abs() < 1e-12);
    assert!((mp.moment - rho * w * h * (w * w + h * h) / 12.0).abs() < 1e-10);
    assert!((mp.inertia_tensor[0] - rho * w * h.powi(3) / 12.0).abs() < 1e-10);
    assert!((mp.inertia_tensor[2] - rho * h * w.powi(3) / 12.0).abs() < 1e-10);
    assert!(mp.inertia_tensor[1].abs() < 1e-10);
    // Regular N-gon of circumradius R: I = ρ A R² (2 + cos(2π/N))/6 (polar), A = N R² sin(2π/N)/2.
    for n in [3usize, 5, 6, 12] {
        let r = 1.3;
        let mp = mass_properties(&regular_polygon(n, r, 0.3).vertices, 1.0);
        let a = n as f64 * r * r * (std::f64::consts::TAU / n as f64).sin() / 2.0;
        let i = a * r * r * (2.0 + (std::f64::consts::TAU / n as f64).cos()) / 6.0;
        assert!((mp.area - a).abs() < 1e-12 * a, "N={n}");
        assert!((mp.moment - i).abs() < 1e-12 * i, "N={n}: {} vs {i}", mp.moment);
    }
}

/// The fast kernel (stack buffers, unnormalised edges, shift passed in, passes skipped for
/// edges whose half-plane holds `a`'s bounding disc) against the reference kernel on a
/// shifted copy: the same overlap to 1e-12 of the polygon size.
fn same_overlap(r: Option<Overlap>, f: Option<Overlap>, scale: f64) -> Result<(), String> {
    match (r, f) {
        (None, None) => Ok(()),
        (Some(r), Some(f)) => {
            let close = |x: DVec2, y: DVec2, s: f64| (x - y).length() <= 1e-12 * s;
            let ok = (r.area - f.area).abs() <= 1e-12 * scale * scale
                && close(r.centroid, f.centroid, scale)
                && close(r.chord, f.chord, scale)
                && (r.kind != OverlapKind::Crossing || close(r.normal, f.normal, 1e3))
                && r.kind == f.kind;
            if ok { Ok(()) } else { Err(format!("reference {r:?}\nfast {f:?}")) }
        }
        (r, f) => {
            // Only an overlap at the area floor may be found by one and not the other.
            let a = r.or(f).unwrap().area;
            if a <= 1e-12 * scale * scale { Ok(()) } else { Err(format!("reference {r:?}\nfast {f:?}")) }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, ..ProptestConfig::default() })]

    #[test]
    fn fast_kernel_matches_the_reference_kernel((a, b, sx, _, _, _) in poly_strategy()) {
        let shift = DVec2::new(sx.round() * 7.0, 0.0);
        let b_home = moved(&b, -shift);
        let reference = overlap_convex(&a, &b, 0.0);
        let fast = overlap_convex_shifted(&a, &b_home, shift, 0.0);
        let centre = polygon_centroid(&a);
        let radius = a.iter().map(|p| (*p - centre).length()).fold(0.0, f64::max);
        let within = overlap_convex_within(&a, Some((centre, radius)), &b_home, shift, 0.0);
        prop_assert!(same_overlap(reference, fast, 1.0).is_ok(), "{}", same_overlap(reference, fast, 1.0).unwrap_err());
        prop_assert!(same_overlap(reference, within, 1.0).is_ok(), "{}", same_overlap(reference, within, 1.0).unwrap_err());
    }

    /// The separating-axis bound never exceeds the true distance (zero when they overlap).
    #[test]
    fn separation_bound_is_below_the_distance((a, b, _, _, _, _) in poly_strategy()) {
        let g = separation_lower_bound(&a, &b, DVec2::ZERO);
        prop_assert!(g >= 0.0);
        if overlap_convex(&a, &b, 0.0).is_some() {
            prop_assert!(g <= 1e-12, "overlapping but bound {g}");
        } else {
            // The distance is at most the smallest vertex-to-vertex distance.
            let d = a.iter().flat_map(|p| b.iter().map(move |q| (*p - *q).length())).fold(f64::INFINITY, f64::min);
            prop_assert!(g <= d + 1e-12, "bound {g} above a vertex distance {d}");
        }
    }
}

/// A polygon's centroid and the largest distance of a vertex from it, m.
fn bounding_circle(p: &[DVec2]) -> (DVec2, f64) {
    let c = polygon_centroid(p);
    (c, p.iter().map(|v| (*v - c).length()).fold(0.0, f64::max))
}

/// Distance from `v` to the boundary of `p` (the nearest point of any edge), m.
fn distance_to_boundary(v: DVec2, p: &[DVec2]) -> f64 {
    (0..p.len())
        .map(|k| {
            let (s, e) = (p[k], p[(k + 1) % p.len()]);
            let t = ((v - s).dot(e - s) / (e - s).length_squared()).clamp(0.0, 1.0);
            (v - (s + (e - s) * t)).length()
        })
        .fold(f64::INFINITY, f64::min)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6000, ..ProptestConfig::default() })]

    /// With the bounding circles (the vertices outside the other's circle not tested against
    /// its edges) the discovery finds the same topology, or declines alike, and its
    /// clearance is still a lower bound of how far every vertex lies from the other
    /// polygon's boundary (measured here point to segment).
    #[test]
    fn discovery_within_the_circles_finds_the_same_topology((a, b, sx, _, _, _) in poly_strategy()) {
        let shift = DVec2::new(sx.round() * 3.0, 0.0);
        let b_home = moved(&b, -shift);
        let full = discover(&a, &b_home, shift);
        let culled = discover_within(&a, Some(bounding_circle(&a)), &b_home, Some(bounding_circle(&b_home)), shift);
        match (full, culled) {
            (Discovery::TwoCrossings(t, _), Discovery::TwoCrossings(u, d)) => {
                prop_assert_eq!(t, u);
                let nearest = a.iter().map(|v| distance_to_boundary(*v, &b))
                    .chain(b.iter().map(|v| distance_to_boundary(*v, &a)))
                    .fold(f64::INFINITY, f64::min);
                prop_assert!(d >= 0.0 && d <= nearest * (1.0 + 1e-9) + 1e-12, "clearance {d}, nearest vertex {nearest}");
            }
            (Discovery::Other, Discovery::Other) => {}
            (f, c) => prop_assert!(false, "from the edges {f:?}, within the circles {c:?}"),
        }
    }

    /// Where two boundaries cross twice, the overlap from the crossing edges equals the clip
    /// (to 1e-12 of the size); elsewhere the discovery declines and the clip is used.
    #[test]
    fn overlap_from_crossings_matches_the_clip((a, b, sx, _, _, _) in poly_strategy()) {
        let shift = DVec2::new(sx.round() * 3.0, 0.0);
        let b_home = moved(&b, -shift);
        let reference = overlap_convex(&a, &b, 0.0);
        if let Discovery::TwoCrossings(t, clearance) = discover(&a, &b_home, shift) {
            prop_assert!(clearance >= 0.0);
            let o = overlap_from_crossings(&a, &b_home, shift, &t, 0.0, true);
            prop_assert!(reference.is_some_and(|r| r.kind == OverlapKind::Crossing), "two crossings but clip says {reference:?}");
            if let Some(o) = o {
                prop_assert!(same_overlap(reference, Some(o), 1.0).is_ok(), "{}", same_overlap(reference, Some(o), 1.0).unwrap_err());
                let r = reference.unwrap();
                // The extent is measured along the normal, the contact line's perpendicular:
                // a round-off ε in the crossing points turns it by ε/|S| and moves the extent
                // by its length times that, so a short line (a vertex barely across the
                // other's edge: |S| = 3.7e-5 for an extent of 1.34 in the saved case) magnifies
                // the round-off by extent/|S|.
                let tol = 1e-12 * (1.0 + r.penetration / r.chord.length());
                prop_assert!((r.penetration - o.penetration).abs() <= tol, "penetration {} vs {} (tolerance {tol})", r.penetration, o.penetration);
            }
        }
    }
}
