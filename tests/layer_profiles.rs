//! Per-layer profiles: the strip area and the layer statistics against closed forms, and on
//! a steady sheared cell the kinematic relation mean spin = half the vorticity,
//! `ω̄ = −½ ∂v̄_x/∂y`, layer by layer, in a cell of the paper's height (30 d). In the 200-grain
//! test cell of 10 d (7 d between the wall layers' centroid lines; v = 1.6 m/s, γ 0.5–1.5,
//! 7 layers) it does not hold: layer 1 ω̄ ≈ 0 against −½ ∂v̄/∂y = 37 ± 16 rad/s, layer 2 (the
//! band) 36 against 192 ± 14 rad/s; there the band is about one grain wide and the grains
//! slide past each other more than they roll.

use polydem::compression::*;
use polydem::measure::Tensor2;
use polydem::measure::layers::{LayerGrain, layer_profiles, strip_area};
use polydem::measure::localisation::Layers;
use polydem::prelude::*;
use polydem::sample::*;
use polydem::shear::layers::LayerSeries;
use polydem::shear::*;

#[test]
fn strip_area_of_a_square_and_a_triangle() {
    // Unit square between y = 0.25 and 0.6: 0.35 m². Right triangle (0,0), (2,0), (0,2)
    // between y = 0 and 1: 2 − ½·1·1 = 1.5 m²; above y = 1: 0.5 m²; the strips add up.
    let sq = [DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0), DVec2::new(0.0, 1.0)];
    assert!((strip_area(&sq, 0.25, 0.6) - 0.35).abs() < 1e-15);
    assert_eq!(strip_area(&sq, 2.0, 3.0), 0.0);
    let tri = [DVec2::new(0.0, 0.0), DVec2::new(2.0, 0.0), DVec2::new(0.0, 2.0)];
    assert!((strip_area(&tri, 0.0, 1.0) - 1.5).abs() < 1e-15);
    assert!((strip_area(&tri, 1.0, 5.0) - 0.5).abs() < 1e-15);
    assert!((strip_area(&tri, -1.0, 5.0) - 2.0).abs() < 1e-15);
}

#[test]
fn layer_statistics_of_a_constructed_state() {
    // Two layers of height 1 m over a period of 2 m. Layer 0: grains with v = (1, 0) and
    // (3, 0), spins 1 and 3, 2 and 4 contacts → v̄_x = 2, T = ½⟨|v − v̄|²⟩ = 0.5 m²/s², ω̄ = 2,
    // C = 3; solid area 1.5 m² → e = 2·1/1.5 − 1 = 1/3. Fabric diag(2, 0) and diag(0, 1)
    // average to diag(1, 0.5): θ_F = 0°, anisotropy (1 − 0.5)/1.5 = 1/3.
    let layers = Layers::new(2, 0.0, 2.0);
    let g = |x: f64, w: f64, c: f64, f: Tensor2| LayerGrain {
        y: 0.5,
        velocity: DVec2::new(x, 0.0),
        spin: w,
        contacts: c,
        fabric: f,
        orientation: Tensor2::diagonal(1.0, 4.0),
    };
    let grains = [g(1.0, 1.0, 2.0, Tensor2::diagonal(2.0, 0.0)), g(3.0, 3.0, 4.0, Tensor2::diagonal(0.0, 1.0))];
    let p = layer_profiles(&layers, 2.0, &grains, &[1.5, 0.0]);
    let l = p[0];
    assert_eq!(l.grains, 2);
    assert!((l.v_x - 2.0).abs() < 1e-15 && (l.temperature - 0.5).abs() < 1e-15 && (l.spin - 2.0).abs() < 1e-15);
    assert!((l.coordination - 3.0).abs() < 1e-15);
    assert!((l.void_ratio - 1.0 / 3.0).abs() < 1e-15);
    assert!(l.theta_fabric.abs() < 1e-12 && (l.fabric_anisotropy - 1.0 / 3.0).abs() < 1e-15);
    assert!((l.theta_orientation - 90.0).abs() < 1e-12 && (l.orientation_anisotropy - 0.6).abs() < 1e-15);
    assert_eq!(p[1].grains, 0);
}

#[test]
fn mean_spin_is_half_the_vorticity_in_a_cell_of_the_papers_height() {
    // 300 grains compressed in a 10 × 30 d box (seed 5), sheared at v = 1.6 m/s to γ = 1.5,
    // profiles in 20 layers (≈ 1.35 d each) averaged over γ ≥ 0.5. For each layer with a
    // neighbour on both sides, ω̄_k + ½ (v̄_{k+1} − v̄_{k−1})/(y_{k+1} − y_{k−1}) must vanish
    // within three standard errors (10 blocks of the window).
    let cp = CompressParams { threads: 1, ..CompressParams::default() };
    let lp = LooseParams {
        tessellation: TessellationParams {
            n_grains: 300,
            width_d: 10.0,
            height_d: 30.0,
            seed: 5,
            ..Default::default()
        },
        aspect: 1.0,
        orientation: Orientation::Iso,
        spread: None,
    };
    let packing = generate(&lp, &cp).expect("compression").packing;
    let cfg = ShearConfig {
        velocity: 1.6,
        strain: 1.5,
        steady_from: 0.5,
        every: 500,
        threads: 1,
        layers: 20,
        ..ShearConfig::default()
    };
    let dir = crate::common::scratch("spin-test");
    let o = run_shear(&cfg, &packing, &dir, false).expect("run");
    assert!(dir.join("layers.csv").exists());
    let window: Vec<&(f64, LayerSeries)> = o.layers.iter().filter(|(g, _)| *g >= 0.5).collect();
    let n = window[0].1.samples.len();
    let blocks = 10;
    let size = window.len() / blocks;
    let half_vorticity =
        |s: &LayerSeries, k: usize| -0.5 * (s.samples[k + 1].v_x - s.samples[k - 1].v_x) / (s.y[k + 1] - s.y[k - 1]);
    // Each layer's difference over its block error is Student-t with blocks − 1 = 9 degrees
    // of freedom; over the n − 2 layers tested the family-wise false-alarm rate is held at
    // 1 % (Bonferroni): |m| ≤ t* se with P(|t₉| > t*) = 0.01/(n − 2). (Three errors per
    // layer, P(|t₉| > 3) = 1.5 %, would fail a correct model in a quarter of the cells.)
    let t_star = student_t_critical(blocks - 1, 0.01 / (n - 2) as f64);
    let mut worst = 0.0f64;
    let mut failures = Vec::new();
    for k in 1..n - 1 {
        let block = |b: usize, f: &dyn Fn(&LayerSeries) -> f64| {
            let rows = &window[b * size..(b + 1) * size];
            rows.iter().map(|r| f(&r.1)).sum::<f64>() / rows.len() as f64
        };
        let d: Vec<f64> = (0..blocks).map(|b| block(b, &|s| s.samples[k].spin - half_vorticity(s, k))).collect();
        let m = d.iter().sum::<f64>() / blocks as f64;
        let se = (d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (blocks * (blocks - 1)) as f64).sqrt();
        let vort = (0..blocks).map(|b| block(b, &|s| half_vorticity(s, k))).sum::<f64>() / blocks as f64;
        eprintln!("layer {k:2}: ω̄ − (−½ ∂v̄/∂y) = {m:+7.2} ± {se:5.2} rad/s (−½ ∂v̄/∂y = {vort:+7.2} rad/s)");
        worst = worst.max(m.abs() / se.max(1e-12));
        if m.abs() > t_star * se {
            failures.push(format!("layer {k}: spin differs from half the vorticity by {m} ± {se} rad/s"));
        }
    }
    eprintln!("largest |difference| / standard error = {worst:.2} (t* = {t_star:.2})");
    assert!(failures.is_empty(), "{failures:?}");
}

/// The two-sided critical value `t*` of Student's t with `nu` degrees of freedom:
/// `P(|t| > t*) = alpha` (Simpson's rule on the density, then bisection).
fn student_t_critical(nu: usize, alpha: f64) -> f64 {
    let nu = nu as f64;
    let ln_gamma = |x: f64| -> f64 {
        // Lanczos (g = 7, 9 terms), good to ~1e-15 for x > 0.5.
        const C: [f64; 9] = [
            0.999_999_999_999_809_9,
            676.520_368_121_885_1,
            -1_259.139_216_722_402_8,
            771.323_428_777_653_1,
            -176.615_029_162_140_6,
            12.507_343_278_686_905,
            -0.138_571_095_265_720_12,
            9.984_369_578_019_572e-6,
            1.505_632_735_149_311_6e-7,
        ];
        let x = x - 1.0;
        let t = x + 7.5;
        let s: f64 = C[0] + (1..9).map(|i| C[i] / (x + i as f64)).sum::<f64>();
        0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + s.ln()
    };
    let norm = (ln_gamma(0.5 * (nu + 1.0)) - ln_gamma(0.5 * nu)).exp() / (nu * std::f64::consts::PI).sqrt();
    let pdf = |x: f64| norm * (1.0 + x * x / nu).powf(-0.5 * (nu + 1.0));
    // P(|t| > x) = 1 − 2 ∫₀ˣ pdf.
    let tail = |x: f64| {
        let m = 2000;
        let h = x / m as f64;
        let mut s = pdf(0.0) + pdf(x);
        for i in 1..m {
            s += pdf(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        1.0 - 2.0 * s * h / 3.0
    };
    let (mut lo, mut hi) = (0.0, 100.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if tail(mid) > alpha { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

#[test]
fn student_t_critical_values_match_the_tables() {
    // Tables: t_{0.975, 9} = 2.262, t_{0.995, 9} = 3.250, t_{0.9995, 9} = 4.781.
    for (alpha, table) in [(0.05, 2.262), (0.01, 3.250), (0.001, 4.781)] {
        let t = student_t_critical(9, alpha);
        assert!((t - table).abs() < 1e-3, "alpha {alpha}: {t} against {table}");
    }
}

#[test]
fn band_statistics_of_the_campaign_iso_run_are_the_physics_reviews() {
    // The shear-rate estimator of `shear::band_stats` on the campaign's iso run
    // (docs/runs/iso/layers.csv, γ 10–35): the physics review computed it independently from
    // the same file (its §2, estimator b, "width of one increment"): 0.18 ± 0.07 h over 25
    // unit increments. The centre must stay inside the dilated zone the review names
    // (0.47–0.81 h here; the rotation estimator's range there is 0.52–0.79).
    use polydem::measure::layers::LayerSample;
    use polydem::shear::band_stats::from_shear_rate;
    use polydem::shear::layers::LayerSeries;
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/runs/iso/layers.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (c_step, c_strain, c_y, c_v) = (col("step"), col("strain"), col("y_rel"), col("v_x"));
    let mut rows: Vec<(f64, LayerSeries)> = Vec::new();
    let mut last_step = None;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let step: u64 = f[c_step].parse().unwrap();
        if last_step != Some(step) {
            rows.push((f[c_strain].parse().unwrap(), LayerSeries { layers: 20, ..LayerSeries::default() }));
            last_step = Some(step);
        }
        let s = LayerSample { y_rel: f[c_y].parse().unwrap(), v_x: f[c_v].parse().unwrap(), ..LayerSample::default() };
        rows.last_mut().unwrap().1.samples.push(s);
    }
    let b = from_shear_rate(&rows, 10.0, 35.0);
    let (w, sd) = (b.width_mean.unwrap(), b.width_sd.unwrap());
    println!(
        "{} increments: width {w:.3} ± {sd:.3} h, centre {:.3} ± {:.3} h",
        b.increments,
        b.centre_mean.unwrap(),
        b.centre_sd.unwrap()
    );
    assert_eq!(b.increments, 25);
    assert!((w - 0.18).abs() < 0.005 && (sd - 0.07).abs() < 0.005, "{w} ± {sd}");
    assert!(b.per_increment.iter().all(|i| (0.45..0.85).contains(&i.centre)));
}
