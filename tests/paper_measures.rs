//! The measurements as the paper defines them: the anisotropy measures of the fabric and
//! inertia tensors against closed forms, the band width of the signed rotation profile,
//! and, on a small sheared cell, the paper's C_m = tr F, the stress over the volume between
//! the wall layers' inner contact surfaces (σ_yy = F_n/L and σ_yx = F_s/L), and profile
//! layers that follow the walls.

use polydem::geometry::rectangle;
use polydem::measure::fabric::grain_fabric;
use polydem::measure::localisation::{Layers, RotationProfile};
use polydem::measure::*;
use polydem::prelude::*;
use polydem::shear::series::COLUMNS;
use polydem::shear::*;
use std::sync::OnceLock;

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn anisotropy_of_a_rectangle_matches_its_closed_form() {
    // A w × s rectangle along x (λ = w/s = 2.3): i_xx = ρ w s³/12, i_yy = ρ s w³/12, so
    // (i_yy − i_xx)/tr i = (λ² − 1)/(λ² + 1); J = tr(i)δ − i has J_xx/J_yy = λ², J_M/J_m = λ²,
    // and (J_yy − J_xx)/tr J = −(λ² − 1)/(λ² + 1).
    let (lambda, s) = (2.3, 1e-3);
    let body = polygon_inertia(&rectangle(lambda * s, s).vertices, 2500.0);
    let a = Anisotropy::of(&body);
    let expect = (lambda * lambda - 1.0) / (lambda * lambda + 1.0);
    assert!(close(a.normalised_deviator, expect, 1e-12), "{} vs {expect}", a.normalised_deviator);
    assert!(close(a.principal_quotient, lambda * lambda, 1e-12), "{}", a.principal_quotient);
    let j = Anisotropy::of(&orientation_tensor(&body));
    assert!(close(j.normalised_deviator, -expect, 1e-12));
    assert!(close(j.quotient, lambda * lambda, 1e-12), "J_xx/J_yy = {}", j.quotient);
    assert!(j.major_deg.abs() < 1e-9, "J's major axis is the long axis (0°), got {}", j.major_deg);
    // Rotated by 30°: J_xx/J_yy = (λ² cos² + sin²)/(λ² sin² + cos²); the principal quotient
    // stays λ² and the major axis turns to 30°.
    let t = 30f64.to_radians();
    let jr = Anisotropy::of(&orientation_tensor(&body.rotated(t)));
    let (c2, s2) = (t.cos().powi(2), t.sin().powi(2));
    let q = (lambda * lambda * c2 + s2) / (lambda * lambda * s2 + c2);
    assert!(close(jr.quotient, q, 1e-12), "{} vs {q}", jr.quotient);
    assert!(close(jr.principal_quotient, lambda * lambda, 1e-12));
    assert!((jr.major_deg - 30.0).abs() < 1e-9, "{}", jr.major_deg);
}

#[test]
fn fabric_principal_quotient_and_normalised_deviator_of_constructed_contacts() {
    // Contacts at 30°, 210° and 120° from the centroid: F^p = R(30°) diag(2, 1) R(30°)ᵀ, so
    // F_M/F_m = 2, F_xx = 2 cos²30° + sin²30° = 1.75, F_yy = 1.25, (F_yy − F_xx)/C_p = −1/6.
    let c = DVec2::new(0.3, -0.2);
    let pts: Vec<DVec2> =
        [30.0f64, 210.0, 120.0].iter().map(|a| c + 4e-4 * DVec2::from_angle(a.to_radians())).collect();
    let f = grain_fabric(c, &pts);
    let a = Anisotropy::of(&f.tensor);
    assert!(close(f.tensor.xx, 1.75, 1e-12) && close(f.tensor.yy, 1.25, 1e-12), "{:?}", f.tensor);
    assert!(close(a.principal_quotient, 2.0, 1e-12), "{}", a.principal_quotient);
    assert!(close(a.normalised_deviator, -1.0 / 6.0, 1e-12), "{}", a.normalised_deviator);
    assert!((a.major_deg - 30.0).abs() < 1e-9, "{}", a.major_deg);
}

#[test]
fn band_width_of_the_signed_profile_ignores_librating_grains() {
    // 10 layers; layers 3–6 hold a grain turning by −1 rad per unit strain (the band,
    // clockwise), every layer also holds a pair turning +1 and −1 (libration). Signed and
    // turned to the net sense, the profile is 1/3 in layers 3–6 and 0 elsewhere: edges at
    // 0.25 + 0.8·0.1 = 0.33 and 0.65 + 0.2·0.1 = 0.67, width 0.34. The |Δθ| profile is 1
    // everywhere: its band fills the cell (width 1).
    let layers = Layers::new(10, 0.0, 1.0);
    let (mut ys, mut dth) = (Vec::new(), Vec::new());
    for k in 0..10 {
        let y = layers.centre_rel(k);
        ys.extend([y, y]);
        dth.extend([1.0, -1.0]);
        if (3..=6).contains(&k) {
            ys.push(y);
            dth.push(-1.0);
        }
    }
    let mut p = RotationProfile::new(10);
    p.add_increment(&layers, &ys, &dth, 1.0);
    let b = p.band_width_signed().expect("a band");
    assert!((b.lower - 0.33).abs() < 1e-12 && (b.upper - 0.67).abs() < 1e-12, "{b:?}");
    assert!((b.width - 0.34).abs() < 1e-12);
    let a = p.band_width().expect("a band");
    assert!((a.width - 1.0).abs() < 1e-12, "{a:?}");
    assert_eq!(p.entries(), 20 + 4);
}

/// A small sheared cell: 200 grains, 20 × 10 d, v = 1.6 m/s to γ = 1.25, steady from 0.2,
/// one unit increment of the profile. Shared by the tests below (run once).
fn run() -> &'static (RunOutcome, std::path::PathBuf, f64) {
    static RUN: OnceLock<(RunOutcome, std::path::PathBuf, f64)> = OnceLock::new();
    RUN.get_or_init(|| {
        let packing = crate::common::shrunk_tessellation(200, 20.0, 10.0, 11, 0.9);
        let cfg = ShearConfig {
            velocity: 1.6,
            strain: 1.25,
            steady_from: 0.2,
            every: 200,
            profile_increment: 1.0,
            threads: 1,
            ..ShearConfig::default()
        };
        let dir = crate::common::scratch("measures-test");
        let o = run_shear(&cfg, &packing, &dir, false).expect("run");
        let width = o.width;
        (o, dir, width)
    })
}

fn column(o: &RunOutcome, name: &str) -> Vec<f64> {
    let k = COLUMNS.iter().position(|c| c.0 == name).unwrap_or_else(|| panic!("no column {name}"));
    o.samples.iter().map(|r| r[k]).collect()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

#[test]
fn coordination_column_is_the_trace_of_the_fabric_over_all_grains() {
    let (o, _, _) = run();
    let (c, fx, fy) = (column(o, "coordination"), column(o, "fabric_xx"), column(o, "fabric_yy"));
    let z_nr = column(o, "coordination_no_rattlers");
    for k in 0..c.len() {
        assert!(close(c[k], fx[k] + fy[k], 1e-9), "row {k}: C_m {} vs tr F {}", c[k], fx[k] + fy[k]);
    }
    // Rattlers count in C_m with no contact, so C_m ≤ z without rattlers, sample by sample.
    assert!(c.iter().zip(&z_nr).all(|(a, b)| a <= b), "C_m must not exceed z_nr");
    eprintln!("C_m = {:.3}, z_nr = {:.3} (means over the run)", mean(&c), mean(&z_nr));
}

#[test]
fn coordination_equals_contact_ends_per_free_grain() {
    // C_m = tr F must equal (2 C_gg + C_gw)/N counted from the contact entities.
    let packing = crate::common::shrunk_tessellation(200, 20.0, 10.0, 12, 0.9);
    let mut cell = build_shear_cell(&ShearConfig { threads: 1, ..ShearConfig::default() }, &packing).unwrap();
    cell.sim.world.insert_resource(MeasureEvery(1));
    cell.sim.run(15_000); // the top wall compacts the loose sample
    let c_m = cell.sim.world.resource::<MicroTensors>().fabric.coordination;
    let counted = coordination(&cell.sim.world, 2);
    eprintln!("C_m = {c_m:.4}, (2 C_gg + C_gw)/N = {:.4} ({} grains)", counted.mean, counted.grains);
    assert!(counted.grain_grain > 50 && counted.grain_wall > 10, "the settling cell should be in contact: {counted:?}");
    assert!(close(c_m, counted.mean, 1e-12), "{c_m} vs {}", counted.mean);
}

#[test]
fn stress_over_the_inner_contact_surfaces_equals_the_wall_stress() {
    // Start of shear (after settling): σ_yy = p = F_n/L (imposed) within 1 %; the force of
    // the grains on the top wall itself still rings by a few % about F_n as the wall settles.
    // Steady shear (means over γ ≥ 0.2): σ_yy = F_n/L within 1 %, F_n the force of the grains
    // on the top wall (Rothenburg–Selvadurai over V = L h_σ; over the centroid lines' V = L h
    // it would be h_σ/h ≈ 0.7–0.85 of it in this 10 d cell). A rough wall's shear load enters the
    // free grains at other heights than its normal load (tips, interlocking), within about
    // half a diameter: σ_yx = F_s/L within d/(2 h_σ) (8 % in this 6 d high cell, 2 % at 30 d).
    let (o, _, width) = run();
    let s = &o.start;
    eprintln!(
        "start: σ_yy L = {:.3} N, F_n = {:.3} N; h_σ = {:.4} mm, h = {:.4} mm",
        s.stress_yy * width,
        s.normal_force,
        s.stress_height * 1e3,
        s.height * 1e3
    );
    let imposed = ShearConfig::default().pressure * width;
    assert!(close(s.stress_yy * width, imposed, 0.01), "σ_yy L {} vs p L {imposed}", s.stress_yy * width);
    assert!(s.stress_height < s.height, "the inner surfaces lie inside the centroid lines");
    let strain = column(o, "strain");
    let window: Vec<usize> = (0..strain.len()).filter(|&k| strain[k] >= 0.2).collect();
    let pick = |name: &str| {
        let c = column(o, name);
        mean(&window.iter().map(|&k| c[k]).collect::<Vec<_>>())
    };
    let (syy, syx, sxy) = (pick("stress_yy") * width, pick("stress_yx") * width, pick("stress_xy") * width);
    let (fnn, fs) = (pick("normal_force"), pick("shear_force"));
    let h_s = pick("stress_height");
    eprintln!(
        "steady: σ_yy L = {syy:.3} N vs F_n {fnn:.3} N; σ_yx L = {syx:.3}, σ_xy L = {sxy:.3} vs F_s {fs:.3} N; h_σ = {:.4} mm",
        h_s * 1e3
    );
    assert!(close(syy, fnn, 0.01), "σ_yy L {syy} vs F_n {fnn}");
    let d = 1e-3;
    assert!(close(syx.abs(), fs, 0.5 * d / h_s), "σ_yx L {syx} vs F_s {fs} (h_σ {h_s} m)");
}

#[test]
fn profile_layers_follow_the_walls_and_keep_every_free_grain() {
    // With bounds taken from the wall layers at the start of each increment, every free
    // grain is in a layer: entries = increments × free grains. With bounds frozen at the
    // initial height, the grains above it (the cell dilates under shear) were dropped.
    let (o, dir, _) = run();
    let (entries, increments) = o.profile_entries;
    eprintln!("{increments} increments, {entries} entries, {} free grains", o.free_grains);
    assert_eq!(increments, 1);
    assert_eq!(entries, increments * o.free_grains as u64);
    let h = column(o, "height");
    assert!(h.last().unwrap() > &o.h0, "the sheared cell dilates (h {} vs h₀ {})", h.last().unwrap(), o.h0);
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert!(v["shear_band_signed"]["width"].as_f64().is_some(), "signed band width in summary.json");
    assert!(v["start"]["stress_ratio"].as_f64().is_some() && v["start"]["coordination"].as_f64().is_some());
}

/// The key paths of a `summary.json` value, nested keys joined by `.`; the objects of
/// `steady_state` are `steady_state.<column>` (each column checked to be one of `series.csv`).
fn key_paths(v: &serde_json::Value, prefix: &str, out: &mut std::collections::BTreeSet<String>) {
    let Some(map) = v.as_object() else { return };
    for (k, child) in map {
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        if path == "steady_state" {
            out.insert(path);
            for column in child.as_object().expect("steady_state is an object").keys() {
                assert!(polydem::shear::series::COLUMNS.iter().any(|c| c.0 == column), "steady_state.{column}");
            }
            out.insert("steady_state.<column>".into());
            continue;
        }
        out.insert(path.clone());
        key_paths(child, &path, out);
    }
}

#[test]
fn summary_json_has_exactly_the_keys_of_its_reference_table() {
    let (_, dir, _) = run();
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert!(
        v["shear_band"].is_object() && v["shear_band_signed"].is_object(),
        "the run has a completed increment (bands)"
    );
    let mut have = std::collections::BTreeSet::new();
    key_paths(&v, "", &mut have);
    let table: std::collections::BTreeSet<String> =
        polydem::shear::outcome::SUMMARY_KEYS.iter().map(|k| k.0.to_string()).collect();
    assert_eq!(have, table, "summary.json against SUMMARY_KEYS");
}
