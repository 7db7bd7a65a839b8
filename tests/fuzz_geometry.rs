//! Fuzzing the overlap kernels (reference clip, fast clip, crossing edges) on hard input:
//! elongated and near-degenerate polygons (nearly collinear or repeated vertices), shallow
//! overlaps of 1e-9 of the size, coordinates far from the origin. Every kernel must return
//! without panicking, with finite fields and a non-negative area, and the overlap must not
//! depend on the order of the two polygons (area and centroid).
//!
//! CI runs `POLYDEM_FUZZ_CASES` cases (default 3000); a long run outside CI:
//! `POLYDEM_FUZZ_CASES=1000000 cargo test --release -- fuzz_geometry`.

use crate::common::Rng;
use crate::common::*;
use polydem::prelude::*;
use proptest::prelude::*;

fn cases() -> u32 {
    std::env::var("POLYDEM_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(3000)
}

/// A convex polygon: random, then stretched by `aspect` (turning it stays convex), with some
/// vertices nudged towards collinearity or duplicated when `degenerate`.
fn hard_polygon(rng: &mut Rng, n: usize, aspect: f64, degenerate: bool) -> Vec<DVec2> {
    let mut v: Vec<DVec2> = random_convex(rng, n, 1.0).iter().map(|p| DVec2::new(p.x * aspect, p.y / aspect)).collect();
    if degenerate && v.len() >= 4 {
        let k = (rng.uniform() * v.len() as f64) as usize % v.len();
        let (a, c) = (v[(k + v.len() - 1) % v.len()], v[(k + 1) % v.len()]);
        let mid = 0.5 * (a + c);
        // Towards the chord of its neighbours (nearly collinear), or onto a neighbour (repeated).
        v[k] = if rng.uniform() < 0.5 { mid + (v[k] - mid) * 1e-9 } else { a };
    }
    v
}

#[derive(Debug, Clone)]
struct Case {
    a: Vec<DVec2>,
    b: Vec<DVec2>,
    /// Size of the polygons (their aspect stretch), m.
    size: f64,
    /// Distance from the origin, m.
    far: f64,
}

fn case_strategy() -> impl Strategy<Value = Case> {
    (any::<u64>(), 3usize..11, 3usize..11, 0u8..4, 0u8..3).prop_map(|(seed, na, nb, kind, place)| {
        let mut rng = Rng(seed);
        let aspect = if kind == 1 { 10f64.powf(rng.range(0.5, 3.0)) } else { rng.range(1.0, 2.0) };
        let degenerate = kind == 2;
        let a = hard_polygon(&mut rng, na, aspect, degenerate);
        let mut b = rotated(&hard_polygon(&mut rng, nb, aspect, degenerate), rng.range(0.0, 6.3));
        // Place b: anywhere near a, or just touching a (shallow: depth ~1e-9 of the size).
        let dir = DVec2::from_angle(rng.range(0.0, 6.3));
        let reach = |p: &[DVec2]| p.iter().map(|q| q.dot(dir)).fold(f64::NEG_INFINITY, f64::max);
        let back = |p: &[DVec2]| p.iter().map(|q| -q.dot(dir)).fold(f64::NEG_INFINITY, f64::max);
        let offset = if kind == 3 {
            dir * (reach(&a) + back(&b) - 1e-9 * aspect)
        } else {
            DVec2::new(rng.range(-1.5, 1.5), rng.range(-1.5, 1.5)) * aspect
        };
        b = moved(&b, offset);
        // Far from the origin: both moved by up to 1e6 sizes.
        let far = match place {
            0 => DVec2::ZERO,
            1 => DVec2::new(rng.range(-1e3, 1e3), rng.range(-1e3, 1e3)),
            _ => DVec2::new(rng.range(-1e6, 1e6), rng.range(-1e6, 1e6)),
        };
        Case { a: moved(&a, far), b: moved(&b, far), size: aspect, far: far.length() }
    })
}

fn check(o: &Option<Overlap>, what: &str) -> Result<(), TestCaseError> {
    if let Some(o) = o {
        let fields = [o.area, o.centroid.x, o.centroid.y, o.chord.x, o.chord.y, o.normal.x, o.normal.y, o.penetration];
        prop_assert!(fields.iter().all(|x| x.is_finite()), "{what}: non-finite {o:?}");
        prop_assert!(o.area >= 0.0 && o.depth().is_finite(), "{what}: {o:?}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn overlap_kernels_survive_hard_input(c in case_strategy()) {
        let (a, b) = (&c.a, &c.b);
        // Areas to 1e-9 of the size², plus the round-off of coordinates `far` from the origin.
        let tol = 1e-9 * c.size * c.size + 1e-12 * c.far * c.size;
        let len_tol = 1e-9 * c.size + 1e-12 * c.far;
        let shift = DVec2::new(3.0, 0.0);
        let b_home = moved(b, -shift);
        let ab = overlap_convex(a, b, 0.0);
        let ba = overlap_convex(b, a, 0.0);
        let fast = overlap_convex_shifted(a, &b_home, shift, 0.0);
        let fast_ba = overlap_convex_shifted(b, a, DVec2::ZERO, 0.0);
        for (o, what) in [(&ab, "clip ab"), (&ba, "clip ba"), (&fast, "fast ab"), (&fast_ba, "fast ba")] {
            check(o, what)?;
        }
        let area = |o: &Option<Overlap>| o.map_or(0.0, |o| o.area);
        prop_assert!((area(&ab) - area(&ba)).abs() <= tol, "area ab {} ba {}", area(&ab), area(&ba));
        prop_assert!((area(&ab) - area(&fast)).abs() <= tol, "area clip {} fast {}", area(&ab), area(&fast));
        if let (Some(x), Some(y)) = (ab, ba)
            && x.area > 1e3 * tol {
                // The centroid of a small overlap is as uncertain as its area is, relatively.
                let slack = len_tol + c.size * tol / x.area;
                prop_assert!((x.centroid - y.centroid).length() <= slack, "{x:?} {y:?}");
            }
        if let Discovery::TwoCrossings(t, clearance) = discover(a, &b_home, shift) {
            prop_assert!(clearance >= 0.0 && clearance.is_finite());
            let o = overlap_from_crossings(a, &b_home, shift, &t, 0.0, true);
            check(&o, "crossings")?;
            // None means "clip instead" (the engine does); a value must be the clip's.
            if o.is_some() {
                prop_assert!((area(&o) - area(&ab)).abs() <= tol, "area crossings {} clip {}", area(&o), area(&ab));
            }
        }
        prop_assert!(separation_lower_bound(a, b, DVec2::ZERO).is_finite());
    }
}
