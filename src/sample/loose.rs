//! The loose initial state: tessellate, elongate / rotate, spread apart.
//!
//! Steps 1–3 of the pipeline in [`super`] (Peña et al. 2007, "Generation of samples"):
//!
//! 1. [`tessellate`] a jittered square lattice **periodic in x and y**, so that every grain
//!    is a whole Voronoi cell (a clipped tessellation would give the boundary grains a
//!    straight cut edge); the periodicity is dropped afterwards, the grains go into a box
//!    closed by four walls ([`crate::compression::run`]). The lattice shape is chosen for the box
//!    **after** elongation (see "Box aspect" below);
//! 2. [`apply_orientation`] with aspect ratio λ (random rotations for HR / VR drawn from
//!    [`Rng::stream`]`(seed, 1)`, independent of the site positions);
//! 3. [`spread`] the centroids by a constant factor `f`.
//!
//! # The default spread factor
//!
//! Without rotation (iso, H, V) **any** `f > 1` leaves no overlap: two cells of a tiling
//! are separated by a line with normal `n`, their centroids satisfy `c_A·n ≤ c ≤ c_B·n`, and
//! spreading moves them apart by `(f − 1)(c_B − c_A)·n > 0`. The default is
//! [`DEFAULT_SPREAD`] = 1.2: gaps of about 0.2 lattice spacings, solid fraction
//! `1/f² ≈ 0.69` ("a very loose state").
//!
//! Randomly rotated grains (HR, VR) overlap their neighbours; for them the default is
//! `max(1.2, 1.1 · f_min)`, with `f_min` the smallest overlap-free factor found by
//! [`overlap_free_spread`] (bisection on the exact polygon overlap; for one pair the set of
//! overlapping factors is an interval `[0, f*)`, so overlap is monotone in `f`).

//! # Box aspect of elongated samples
//!
//! The elongation stretches the whole tessellation, box included, by `(s_x, s_y)`
//! ([`Orientation::stretch_factors`]): a lattice of `nx × ny` square cells ends as a box of
//! aspect `(nx/ny)·(s_x/s_y)`, i.e. `λ·nx/ny` for H/HR and `nx/(λ·ny)` for V/VR. To end
//! with the requested `width / height` the lattice is chosen for the pre-compensated ratio
//! [`lattice_aspect`]` = (width/height)·(s_y/s_x)`; the lattice stays square (the grains'
//! elongation is λ, nothing else), and `nx·ny = N` exactly, so the box aspect is as close
//! as the factor pairs of `N` allow. For N = 1500, 50 × 30 and λ = 2.3: iso 50 × 30
//! (aspect 5/3 exactly); V 75 × 20 lattice → aspect 3.75/2.3 = 1.630 (2.2 % below 5/3);
//! H 30 × 50 lattice → aspect 0.6·2.3 = 1.38 (17 % below; 1500 has no factor pair between
//! 30/50 and 50/30 — N = 1485 = 33 × 45 gives 1.687). [`LooseSample::domain`] reports the
//! box actually made.

use glam::DVec2;

use super::adjacency::tessellation_neighbours;
use super::elongation::{Orientation, apply_orientation, spread};
use super::rng::Rng;
use super::tessellation::{Domain, TessellationError, TessellationParams, lattice_shape, tessellate};
use crate::geometry::{Polygon, overlap_convex, polygon_area, polygon_centroid};

/// Spread factor used when none is given and the grains are not rotated (dimensionless).
pub const DEFAULT_SPREAD: f64 = 1.2;
/// Margin over the smallest overlap-free factor for rotated grains (dimensionless).
pub const ROTATED_SPREAD_MARGIN: f64 = 1.1;

/// How to make the loose sample.
#[derive(Clone, Debug, PartialEq)]
pub struct LooseParams {
    /// Grains, lattice shape, mean diameter `d` (m) and seed; the periodic flags are
    /// ignored (the tessellation is always periodic in x and y, see the module docs).
    pub tessellation: TessellationParams,
    /// Aspect ratio λ ≥ 1 (ratio of the stretch factors; ignored for `Iso`).
    pub aspect: f64,
    /// Orientation of the long axes.
    pub orientation: Orientation,
    /// Spread factor `f` > 1; `None`: the default of the module documentation.
    pub spread: Option<f64>,
}

impl Default for LooseParams {
    fn default() -> Self {
        Self { tessellation: TessellationParams::default(), aspect: 1.0, orientation: Orientation::Iso, spread: None }
    }
}

/// A loose sample: grains in the world frame, m, not overlapping.
#[derive(Clone, Debug, PartialEq)]
pub struct LooseSample {
    /// The grains (CCW polygons, m), in lattice order (`j · nx + i`).
    pub cells: Vec<Polygon>,
    /// Rotation applied to each grain by HR / VR, rad (zero otherwise).
    pub angles: Vec<f64>,
    /// The spread factor used.
    pub spread: f64,
    /// The tessellated (stretched, spread) rectangle, m; informational, grains at the
    /// periodic seams stick out of it.
    pub domain: Domain,
    /// Mean area-equivalent diameter `d`, m.
    pub mean_diameter: f64,
    /// Total grain area `V_S`, m².
    pub solid_area: f64,
    /// Pairs of grains (by index) whose tessellation cells share an edge, periodic seams
    /// included ([`super::adjacency`]).
    pub neighbours: Vec<[u32; 2]>,
}

/// Why a loose sample could not be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LooseError {
    /// The tessellation failed.
    #[error("{0}")]
    Tessellation(TessellationError),
    /// λ is not finite or below 1.
    #[error("aspect ratio {0} must be finite and >= 1")]
    Aspect(f64),
    /// The spread factor is not finite or not above 1, or it leaves overlaps.
    #[error("spread factor: {0}")]
    Spread(String),
}

/// Tessellate, orient and spread (see the module documentation).
pub fn loose_sample(p: &LooseParams) -> Result<LooseSample, LooseError> {
    if !(p.aspect.is_finite() && p.aspect >= 1.0) {
        return Err(LooseError::Aspect(p.aspect));
    }
    let (w, h) = (p.tessellation.width_d, p.tessellation.height_d);
    let mut tp = TessellationParams { periodic_x: true, periodic_y: true, ..p.tessellation.clone() };
    if w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0 {
        // Only the ratio is used; a bad width or height is left for `tessellate` to report.
        tp.width_d = lattice_aspect(w / h, p.aspect, p.orientation);
        tp.height_d = 1.0;
    }
    let mut t = tessellate(&tp).map_err(LooseError::Tessellation)?;
    let neighbours = tessellation_neighbours(&t);
    let mut rng = Rng::stream(tp.seed, 1);
    let angles = apply_orientation(&mut t.cells, &mut t.domain, p.aspect, p.orientation, &mut rng);
    t.domain.periodic_x = false;
    t.domain.periodic_y = false;
    let factor = match p.spread {
        Some(f) if !(f.is_finite() && f > 1.0) => {
            return Err(LooseError::Spread(format!("{f} must be finite and > 1")));
        }
        Some(f) => {
            if p.orientation.rotates() && overlapping(&t.cells, f) {
                let need = overlap_free_spread(&t.cells);
                return Err(LooseError::Spread(format!(
                    "{f} leaves rotated grains overlapping; the smallest overlap-free factor is {need:.4}"
                )));
            }
            f
        }
        None if p.orientation.rotates() => DEFAULT_SPREAD.max(ROTATED_SPREAD_MARGIN * overlap_free_spread(&t.cells)),
        None => DEFAULT_SPREAD,
    };
    spread(&mut t.cells, &mut t.domain, factor);
    let solid_area = t.cells.iter().map(|c| polygon_area(&c.vertices)).sum();
    Ok(LooseSample {
        cells: t.cells,
        angles,
        spread: factor,
        domain: t.domain,
        mean_diameter: tp.mean_diameter,
        solid_area,
        neighbours,
    })
}

/// Fewest grains of a sample: the shear cell needs at least 3 grains in each wall layer
/// and 10 between them ([`crate::shear::setup`]), so fewer than 3 + 3 + 10 grains cannot
/// be sheared.
pub const MIN_GRAINS: usize = 16;

/// Fewest lattice cells along each side: a wall layer of at least 3 grains, and a bottom
/// row, a top row and at least one row between them.
pub const MIN_LATTICE_SIDE: usize = 3;

/// The lattice `(nx, ny)` of `n` grains for a box of aspect `box_aspect` (width/height)
/// after elongation, or why there is none: fewer than [`MIN_GRAINS`] grains, a side of the
/// lattice shorter than [`MIN_LATTICE_SIDE`], or a lattice more than a factor 2 away from
/// the aspect needed. The text names the best lattice and the nearest counts that fit.
pub fn check_lattice(
    n: usize,
    box_aspect: f64,
    lambda: f64,
    orientation: Orientation,
) -> Result<(usize, usize), String> {
    let want = lattice_aspect(box_aspect, lambda, orientation);
    let sides = |m: usize| {
        let (nx, ny) = lattice_shape(m, want);
        nx >= MIN_LATTICE_SIDE && ny >= MIN_LATTICE_SIDE
    };
    let fits = |m: usize| m >= MIN_GRAINS && lattice_misfit(m, want) <= 2f64.ln() && sides(m);
    let (nx, ny) = lattice_shape(n, want);
    if fits(n) {
        return Ok((nx, ny));
    }
    let why = if n < MIN_GRAINS {
        format!(
            "too few grains: at least {MIN_GRAINS} are needed (a shear cell needs at least 3 grains in each wall \
             layer and 10 between them)"
        )
    } else if lattice_misfit(n, want) > 2f64.ln() {
        format!(
            "the best lattice is {nx} × {ny}, more than a factor 2 away from the lattice aspect {want:.3} that \
             width/height need at this elongation"
        )
    } else {
        format!(
            "the lattice is {nx} × {ny}: fewer than {MIN_LATTICE_SIDE} grains along a side (a wall layer needs 3 \
             grains, and a free row must lie between the two wall rows)"
        )
    };
    let near = nearest_counts(n.max(MIN_GRAINS - 1), fits);
    if near.is_empty() {
        Err(format!("{why}; no count up to {} fits this width/height", 4 * n.max(MIN_GRAINS) + 4))
    } else {
        Err(format!("{why}; nearest counts that fit: {near}"))
    }
}

/// The lattice aspect `nx/ny` that ends, after elongation, as a box of aspect
/// `box_aspect` (= width/height): `box_aspect · s_y / s_x` (module docs, "Box aspect").
pub fn lattice_aspect(box_aspect: f64, lambda: f64, orientation: Orientation) -> f64 {
    let s = orientation.stretch_factors(lambda);
    box_aspect * s.y / s.x
}

/// A note when the factor pairs of `n` leave the box more than 5 % from `box_aspect`
/// (width/height) after elongation, naming nearby counts within 2 %; `None` otherwise.
pub fn box_aspect_note(n: usize, box_aspect: f64, lambda: f64, orientation: Orientation) -> Option<String> {
    let want = lattice_aspect(box_aspect, lambda, orientation);
    let off = |m: usize| lattice_misfit(m, want);
    if !(want.is_finite() && want > 0.0) || n == 0 || off(n) <= 0.05 {
        return None;
    }
    let (nx, ny) = lattice_shape(n, want);
    let f = orientation.stretch_factors(lambda);
    let made = nx as f64 / ny as f64 * f.x / f.y;
    Some(format!(
        "note: lattice {nx} × {ny} gives a box of aspect {made:.3} after elongation, {:.0} % from \
         width/height = {box_aspect:.3}; counts within 2 %: {}",
        100.0 * (made / box_aspect - 1.0).abs(),
        nearest_counts(n, |m| off(m) <= 0.02)
    ))
}

/// How far the best lattice of `n` grains ([`lattice_shape`]) is from the aspect `want`:
/// `|ln((nx/ny)/want)|`.
pub fn lattice_misfit(n: usize, want: f64) -> f64 {
    let (nx, ny) = lattice_shape(n, want);
    ((nx as f64 / ny as f64) / want).ln().abs()
}

/// The nearest grain counts below and above `n` that satisfy `fits`, as text.
pub fn nearest_counts(n: usize, fits: impl Fn(usize) -> bool) -> String {
    let below = (1..n).rev().find(|m| fits(*m));
    let above = (n + 1..4 * n + 4).find(|m| fits(*m));
    below.into_iter().chain(above).map(|m| m.to_string()).collect::<Vec<_>>().join(", ")
}

/// Centroid, bounding radius and centred vertices of each cell.
fn centred(cells: &[Polygon]) -> Vec<(DVec2, f64, Vec<DVec2>)> {
    cells
        .iter()
        .map(|c| {
            let o = polygon_centroid(&c.vertices);
            let v: Vec<DVec2> = c.vertices.iter().map(|p| *p - o).collect();
            let r = v.iter().map(|p| p.length()).fold(0.0, f64::max);
            (o, r, v)
        })
        .collect()
}

/// Pairs `(a, b)` whose bounding circles overlap (spread factor 1), found with a grid on the centroids (no periodic images).
fn candidate_pairs(g: &[(DVec2, f64, Vec<DVec2>)]) -> Vec<(usize, usize)> {
    let r_max = g.iter().map(|x| x.1).fold(0.0, f64::max);
    let h = (2.0 * r_max).max(f64::MIN_POSITIVE);
    let key = |p: DVec2| ((p.x / h).floor() as i64, (p.y / h).floor() as i64);
    let mut grid: std::collections::BTreeMap<(i64, i64), Vec<usize>> = Default::default();
    for (k, x) in g.iter().enumerate() {
        grid.entry(key(x.0)).or_default().push(k);
    }
    let mut pairs = Vec::new();
    for (a, x) in g.iter().enumerate() {
        let (cx, cy) = key(x.0);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for &b in grid.get(&(cx + dx, cy + dy)).map_or(&[][..], |v| v.as_slice()) {
                    if b > a && x.0.distance(g[b].0) < x.1 + g[b].1 {
                        pairs.push((a, b));
                    }
                }
            }
        }
    }
    pairs
}

fn pair_overlaps(g: &[(DVec2, f64, Vec<DVec2>)], a: usize, b: usize, f: f64) -> bool {
    let d = (g[b].0 - g[a].0) * f;
    if d.length() >= g[a].1 + g[b].1 {
        return false;
    }
    let moved: Vec<DVec2> = g[b].2.iter().map(|p| *p + d).collect();
    let floor = 1e-12 * polygon_area(&g[a].2).min(polygon_area(&g[b].2));
    overlap_convex(&g[a].2, &moved, floor).is_some()
}

/// Whether any two grains overlap after spreading the centroids by `f` (no periodic images).
fn overlapping(cells: &[Polygon], f: f64) -> bool {
    let g = centred(cells);
    candidate_pairs(&g).iter().any(|&(a, b)| pair_overlaps(&g, a, b, f))
}

/// The smallest spread factor (≥ 1, to a relative 1e-6) after which no two grains overlap,
/// periodic images ignored (the compression box has none). Bisection between 1 and the
/// bounding-circle bound `max (R_a + R_b)/|c_a − c_b|`.
pub fn overlap_free_spread(cells: &[Polygon]) -> f64 {
    let g = centred(cells);
    let pairs = candidate_pairs(&g);
    let any = |f: f64| pairs.iter().any(|&(a, b)| pair_overlaps(&g, a, b, f));
    if !any(1.0) {
        return 1.0;
    }
    let mut hi =
        pairs.iter().map(|&(a, b)| (g[a].1 + g[b].1) / g[a].0.distance(g[b].0)).fold(1.0, f64::max) * (1.0 + 1e-9);
    let mut lo = 1.0;
    while hi / lo - 1.0 > 1e-6 {
        let mid = 0.5 * (lo + hi);
        if any(mid) { lo = mid } else { hi = mid }
    }
    hi
}
