//! The shear cell on a small sample (≈ 200 grains, μ = 0.5): imposed normal force,
//! balance of the wall shear forces, void ratio by two methods, a steady F_s/F_n in the
//! literature's band, and no artefact at the periodic seam.

use polydem::prelude::*;
use polydem::sample::*;
use polydem::shear::measure::{MacroSample, grid_void_ratio, layer_heights};
use polydem::shear::*;
use std::sync::OnceLock;

/// The small test sample: 200 grains, 20 × 10 diameters, cells shrunk to 90 %.
fn small_packing(seed: u64) -> Packing {
    crate::common::shrunk_tessellation(200, 20.0, 10.0, seed, 0.9)
}

/// Steady shear of the small cell: v = 1.6 m/s (inertial number ≈ 0.03, still dense
/// flow) to γ = 1.5, statistics from γ = 0.5. Shared by the tests below (run once).
fn steady_config() -> ShearConfig {
    ShearConfig { velocity: 1.6, strain: 1.5, steady_from: 0.5, every: 200, ..ShearConfig::default() }
}

fn steady_run() -> &'static (RunOutcome, std::path::PathBuf) {
    static RUN: OnceLock<(RunOutcome, std::path::PathBuf)> = OnceLock::new();
    RUN.get_or_init(|| {
        let cfg = steady_config();
        let dir = crate::common::scratch("shear-test");
        let o = run_shear(&cfg, &small_packing(3), &dir, false).expect("run");
        (o, dir)
    })
}

fn steady(o: &RunOutcome, key: &str) -> (f64, f64) {
    let m = o.steady_state[key];
    (m.mean, m.error)
}

#[test]
fn shear_run_writes_its_files_and_completes() {
    let (o, dir) = steady_run();
    assert!(matches!(o.ending, polydem::shear::run::RunEnding::Completed), "{:?}: {}", o.ending, o.diagnostics);
    for f in ["config.toml", "series.csv", "summary.json"] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let csv = std::fs::read_to_string(dir.join("series.csv")).unwrap();
    assert_eq!(csv.lines().count(), o.samples.len() + 1);
    // The written configuration reads back to the same run.
    let cfg: ShearConfig = toml::from_str(&std::fs::read_to_string(dir.join("config.toml")).unwrap()).unwrap();
    assert_eq!(cfg, steady_config().describing(&small_packing(3)));
}

#[test]
fn time_averaged_wall_normal_force_equals_imposed_normal_force() {
    let (o, _) = steady_run();
    let (fn_mean, err) = steady(o, "normal_force");
    let imposed = ShearConfig::default().pressure * o.width; // the period after the settle's lateral servo
    eprintln!("normal force {fn_mean:.2} ± {err:.2} N, imposed {imposed:.2} N");
    // The mean of a finite chaotic run carries its own block error (≈ 1 % of F_n here), so
    // it is compared with F_n within three of those, and the error itself must be small.
    assert!(err < 0.015 * imposed, "block error {err} too large for the check");
    assert!((fn_mean - imposed).abs() < 3.0 * err, "{fn_mean} ± {err} vs {imposed}");
}

#[test]
fn steady_shear_forces_on_top_and_bottom_walls_balance() {
    let (o, _) = steady_run();
    let (top, e1) = steady(o, "shear_force");
    let (bottom, e2) = steady(o, "shear_force_bottom");
    let err = (e1 * e1 + e2 * e2).sqrt();
    eprintln!("shear force top {top:.2} ± {e1:.2} N, bottom {bottom:.2} ± {e2:.2} N");
    assert!((top - bottom).abs() < 3.0 * err, "top {top} bottom {bottom} (error {err})");
}

#[test]
fn steady_friction_lies_in_the_band_of_polygon_packings() {
    // 2D packings with μ = 0.5: disks reach F_s/F_n ≈ 0.25–0.3 (GDR MiDi 2004); angular
    // polygons more, 0.4–0.6 (Azéma et al. 2007 pentagons ≈ 0.43; Voronoi polygons of
    // Alonso-Marroquín and Peña ≈ 0.5). Band: (0.3, 0.7).
    let (o, _) = steady_run();
    let (mu, err) = steady(o, "friction");
    eprintln!("steady F_s/F_n = {mu:.3} ± {err:.3}; e = {:.4}", steady(o, "void_ratio").0);
    assert!(mu > 0.3 && mu < 0.7, "F_s/F_n = {mu} ± {err}");
}

#[test]
fn void_ratio_from_wall_height_agrees_with_grid_sampling() {
    let packing = small_packing(5);
    let cfg = ShearConfig::default();
    let mut cell = build_shear_cell(&cfg, &packing).unwrap();
    cell.sim.world.insert_resource(polydem::measure::MeasureEvery(1));
    cell.sim.run(30_000); // the top wall compacts the sample
    let sample = *cell.sim.world.resource::<MacroSample>();
    let geometry = cell.sim.world.resource::<ShearGeometry>().clone();
    let members: Vec<_> =
        cell.sim.world.query::<(&WallMember, &Position)>().iter(&cell.sim.world).map(|(w, x)| (w.0, x.0)).collect();
    let (yb, yt) = layer_heights(&geometry, &members);
    let table = cell.sim.world.resource::<GrainTable>();
    let e_grid = grid_void_ratio(table, geometry.width, yb, yt, 800, 400);
    eprintln!("void ratio: wall height {:.4}, grid {e_grid:.4}", sample.void_ratio);
    // The wall-height definition counts half of each wall grain's area inside the band;
    // the grid counts what is really there. They differ by the asymmetry of the wall grains
    // about their centroid line (a few % of one layer's area ≈ 1 % of V_S) plus the grid's
    // resolution (0.05 % of the band): agree within 0.02 in e.
    assert!((sample.void_ratio - e_grid).abs() < 0.02, "{} vs {e_grid}", sample.void_ratio);
}

#[test]
fn velocity_profile_is_continuous_across_the_periodic_seam() {
    // During steady shear, the mean x velocity of the free grains near the seam (within
    // 2 d of x = 0 on either side) equals the mean over the whole cell at the same height.
    let packing = small_packing(7);
    let cfg = ShearConfig { velocity: 1.6, strain: 0.3, steady_from: 0.1, every: 500, ..ShearConfig::default() };
    let dir = crate::common::scratch("seam-test");
    let o = run_shear(&cfg, &packing, &dir, false).unwrap();
    assert!(matches!(o.ending, polydem::shear::run::RunEnding::Completed));
    // Rebuild and shear again, this time collecting velocities by position.
    let mut cell = build_shear_cell(&cfg, &packing).unwrap();
    let v = cfg.velocity;
    cell.sim.world.get_mut::<Wall>(cell.top).unwrap().x = AxisControl::Velocity(0.5 * v);
    cell.sim.world.get_mut::<Wall>(cell.bottom).unwrap().x = AxisControl::Velocity(-0.5 * v);
    let width = packing.domain.width;
    let d = packing.mean_diameter;
    let (mut seam, mut bulk) = (vec![(0.0, 0usize); 4], vec![(0.0, 0usize); 4]);
    let (y0, y1) = (2.0 * d, 8.0 * d);
    for round in 0..40 {
        cell.sim.run(1000);
        if round < 10 {
            continue; // transient
        }
        let mut q = cell.sim.world.query_filtered::<(&Position, &Velocity), Without<WallMember>>();
        for (x, vel) in q.iter(&cell.sim.world) {
            if x.0.y < y0 || x.0.y >= y1 {
                continue;
            }
            let band = (((x.0.y - y0) / (y1 - y0)) * 4.0) as usize;
            bulk[band].0 += vel.0.x;
            bulk[band].1 += 1;
            if x.0.x < 2.0 * d || x.0.x > width - 2.0 * d {
                seam[band].0 += vel.0.x;
                seam[band].1 += 1;
            }
        }
    }
    for k in 0..4 {
        let s = seam[k].0 / seam[k].1 as f64;
        let b = bulk[k].0 / bulk[k].1 as f64;
        eprintln!("band {k}: seam {s:+.4} m/s ({} samples), cell {b:+.4} m/s", seam[k].1);
        // Fluctuations of grain velocities are ~0.1 v; with ≳100 samples the means agree to 0.1 v.
        assert!((s - b).abs() < 0.1 * v, "band {k}: seam {s} vs cell {b}");
    }
}

/// The Rothenburg–Selvadurai stress `[xx, xy, yx, yy]` (N/m) summed from a contacts file
/// over the area `area` (m²), as `polydem::measure::stress` defines it: `l ⊗ f` for
/// grain–grain contacts, the free grain's `−(x_c − x_p) ⊗ f_{c→p}` for wall contacts.
/// Also the sum of the free grains' contact counts, `2 N_grain-grain + N_grain-wall`.
fn stress_from_contacts_file(path: &std::path::Path, area: f64) -> ([f64; 4], usize) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.join(","), polydem::record::contacts::contact_header());
    let (mut s, mut n) = ([0.0; 4], 0);
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (wall_i, wall_j) = (v[2] == 1.0, v[3] == 1.0);
        let (ci, cj, point) = ([v[4], v[5]], [v[6], v[7]], [v[8], v[9]]);
        let (nx, ny, fn_, ft) = (v[10], v[11], v[12], v[13]);
        let f = [fn_ * nx + ft * ny, fn_ * ny - ft * nx]; // on j; t̂ = (n_y, −n_x)
        let mut add = |a: [f64; 2], b: [f64; 2]| {
            s[0] += a[0] * b[0];
            s[1] += a[0] * b[1];
            s[2] += a[1] * b[0];
            s[3] += a[1] * b[1];
        };
        n += 2 - usize::from(wall_i) - usize::from(wall_j);
        match (wall_i, wall_j) {
            (false, false) => add([cj[0] - ci[0], cj[1] - ci[1]], f),
            // free i: −(x_c − x_i) ⊗ (−f); free j: −(x_c − x_j) ⊗ f
            (false, true) => add([point[0] - ci[0], point[1] - ci[1]], f),
            (true, false) => add([cj[0] - point[0], cj[1] - point[1]], f),
            (true, true) => {}
        }
    }
    (s.map(|x| x / area), n)
}

#[test]
fn contact_files_hold_the_runs_contacts_and_stress() {
    // contacts_start.csv is the step measure_start measured (summary's `start`): every
    // contact of it, with the centroids its forces were computed from, so the stress summed
    // from the file is the run's own, to the ten significant digits written.
    let (o, dir) = steady_run();
    let (start, ends) = stress_from_contacts_file(&dir.join("contacts_start.csv"), o.width * o.start.stress_height);
    let c_m = o.start.coordination * o.free_grains as f64;
    assert!((ends as f64 - c_m).abs() < 1e-6, "{ends} contact ends in the file, C_m N = {c_m}");
    let s = o.start.stress_yy.abs();
    assert!(
        (start[3] - o.start.stress_yy).abs() < 1e-8 * s,
        "σ_yy: file {} against start {}",
        start[3],
        o.start.stress_yy
    );
    assert!((start[0] / start[3] - o.start.stress_ratio).abs() < 1e-8, "σ_xx/σ_yy: {}", start[0] / start[3]);
    assert!((0.5 * (start[1] + start[2]) - o.start.stress_xy).abs() < 1e-8 * s, "σ_xy: {:?}", start);
    // contacts_end.csv is the last step (after the last sample); `polydem contacts`
    // rebuilds that state from the checkpoint and takes one step, Δγ = v Δt / h ≈ 1e-5 on:
    // the same network within 1 % of σ_yy if the checkpoint holds the end state.
    let series = std::fs::read_to_string(dir.join("series.csv")).unwrap();
    let header: Vec<&str> = series.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> = series.lines().last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    let col = |name: &str| last[header.iter().position(|h| *h == name).unwrap()];
    let height = col("stress_height");
    let (end, end_ends) = stress_from_contacts_file(&dir.join("contacts_end.csv"), o.width * height);
    let out = dir.join("contacts_from_checkpoint.csv");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_polydem"))
        .args(["contacts", dir.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(status.success());
    let (next, next_ends) = stress_from_contacts_file(&out, o.width * height);
    let scale = end[3].abs();
    assert!((next[3] - end[3]).abs() < 0.01 * scale, "σ_yy one step on: {} against {}", next[3], end[3]);
    assert!((next[1] - end[1]).abs() < 0.01 * scale, "σ_xy one step on: {} against {}", next[1], end[1]);
    assert!(next_ends.abs_diff(end_ends) <= 2, "contact ends {next_ends} one step on against {end_ends}");
}
