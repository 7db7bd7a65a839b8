//! Shared helpers for the tests: shapes, a seeded generator, packings.

#![allow(dead_code)]

use polydem::prelude::*;

/// Area-equivalent diameter of the test grains, m.
pub const D: f64 = 1e-3;

/// SplitMix64: a tiny seeded generator, stable across versions.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }
}

/// Square of side `s` (m) centred at the origin.
pub fn square(s: f64) -> Vec<DVec2> {
    rectangle(s, s).vertices
}

/// Rotate a vertex list by `a` (rad) about the origin.
pub fn rotated(v: &[DVec2], a: f64) -> Vec<DVec2> {
    let r = DVec2::from_angle(a);
    v.iter().map(|p| r.rotate(*p)).collect()
}

/// Translate a vertex list.
pub fn moved(v: &[DVec2], d: DVec2) -> Vec<DVec2> {
    v.iter().map(|p| *p + d).collect()
}

/// A random convex polygon with `n` vertices on a circle of radius ~`r` (m).
pub fn random_convex(rng: &mut Rng, n: usize, r: f64) -> Vec<DVec2> {
    let mut angles: Vec<f64> = (0..n).map(|_| rng.range(0.0, std::f64::consts::TAU)).collect();
    angles.sort_by(|a, b| a.total_cmp(b));
    angles.dedup_by(|a, b| (*a - *b).abs() < 1e-3);
    let mut v: Vec<DVec2> = angles.iter().map(|a| DVec2::new(r * a.cos(), r * a.sin() * 0.8)).collect();
    if v.len() < 3 || polygon_area(&v) < 0.05 * r * r {
        v = regular_polygon(n.max(3), r, rng.uniform()).vertices;
    }
    v
}

/// State of one grain: (position, angle, velocity, angular velocity).
pub fn state(sim: &Simulation, e: Entity) -> (DVec2, f64, DVec2, f64) {
    let w = &sim.world;
    (
        w.get::<Position>(e).unwrap().0,
        w.get::<Angle>(e).unwrap().0,
        w.get::<Velocity>(e).unwrap().0,
        w.get::<AngularVelocity>(e).unwrap().0,
    )
}

/// A jittered lattice of random polygons of mean diameter `D`, spaced `spacing × D`
/// (below ~0.9 they overlap), `nx × ny` of them, lower-left at the origin.
pub fn lattice_packing(b: &mut SimulationBuilder, rng: &mut Rng, nx: usize, ny: usize, spacing: f64) -> Vec<Entity> {
    let mut out = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let c = DVec2::new((i as f64 + 0.5) * spacing * D, (j as f64 + 0.5) * spacing * D);
            let c = c + DVec2::new(rng.range(-0.05, 0.05), rng.range(-0.05, 0.05)) * D;
            let nv = 5 + (rng.next_u64() % 4) as usize;
            let poly = random_convex(rng, nv, 0.6 * D);
            out.push(b.spawn_grain(GrainSpec::new(moved(&poly, c))));
        }
    }
    out
}

/// A periodic-x tessellation of `n` grains over `w × h` mean diameters (d = 1 mm) whose
/// cells are shrunk to `shrink` about their centroids: a loose sample that a top wall
/// compacts while settling.
pub fn shrunk_tessellation(n: usize, w: f64, h: f64, seed: u64, shrink: f64) -> polydem::sample::Packing {
    use polydem::sample::*;
    let tp = TessellationParams { n_grains: n, width_d: w, height_d: h, seed, ..Default::default() };
    let t = tessellate(&tp).unwrap();
    let grains = t
        .cells
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let cen = polygon_centroid(&c.vertices);
            GrainRecord {
                id: k as u64,
                vertices: c.vertices.iter().map(|p| cen + (*p - cen) * shrink).collect(),
                velocity: None,
                angular_velocity: None,
                angle: None,
                wall: None,
            }
        })
        .collect();
    Packing {
        format: FORMAT.into(),
        version: VERSION,
        domain: t.domain,
        mean_diameter: 1e-3,
        density: 2500.0,
        seed,
        material: None,
        preparation: None,
        tessellation_neighbours: None,
        grains,
    }
}

/// A run's `summary.json` without its wall-clock entries (what a resumed run must match).
pub fn summary_less_wall_time(dir: &std::path::Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let m = v.as_object_mut().unwrap();
    m.remove("wall_time");
    m.remove("particle_steps_per_second");
    v
}

/// Fast dense flow of a small cell to `strain`: v = 1.6 m/s, sampled every 20 steps, a short
/// settle, one thread, no timed checkpoints, rotation increments of 0.01.
pub fn fast_small_shear(strain: f64) -> polydem::shear::ShearConfig {
    polydem::shear::ShearConfig {
        velocity: 1.6,
        strain,
        steady_from: 0.0,
        every: 20,
        settle_steps: 2000,
        threads: 1,
        checkpoint_every: 0.0,
        profile_increment: 0.01,
        ..polydem::shear::ShearConfig::default()
    }
}

/// A scratch path for one test: `name` under this test process's directory in cargo's
/// temporary directory for integration tests (`target/tmp`, which `cargo clean` empties),
/// removed first if a path of that name is there. The directories of earlier test processes
/// that are more than an hour old are removed when a process first asks for one, so repeated
/// test runs do not fill the disk; the last run's files stay for inspection.
pub fn scratch(name: &str) -> std::path::PathBuf {
    static ROOT: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();
    let root = ROOT.get_or_init(|| {
        let base = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
        let own = format!("polydem-tests-{}", std::process::id());
        let hour = std::time::Duration::from_secs(3600);
        for entry in std::fs::read_dir(base).into_iter().flatten().flatten() {
            let stale =
                entry.metadata().and_then(|m| m.modified()).is_ok_and(|t| t.elapsed().is_ok_and(|age| age > hour));
            let file_name = entry.file_name();
            let name = file_name.to_string_lossy();
            if name.starts_with("polydem-tests-") && name != own && stale {
                let _ = std::fs::remove_dir_all(entry.path());
            }
        }
        base.join(own)
    });
    std::fs::create_dir_all(root).expect("the test scratch directory");
    let path = root.join(name);
    let _ = std::fs::remove_dir_all(&path);
    let _ = std::fs::remove_file(&path);
    path
}
