//! The biaxial example (`examples/biaxial.rs`) run small: 120 grains compressed to p, then a
//! biaxial compression at ε̇ = 8 s⁻¹ (inertial number ε̇ d √(ρ/p) = 1e-3, quasi-static) to 10 %
//! axial strain between smooth walls. Checked against statics and granular physics:
//! * the contact stress over the box area equals the wall pressures (static equilibrium of the
//!   packing; smooth walls carry no shear): mean σ_1 = mean end pressure and mean σ_3 = mean
//!   side pressure within 2 % over the compression (measured 0.1 % and 0.2 %);
//! * the lateral servo holds σ_3 at p: the mean side pressure within 3 % of p (measured 1.3 %;
//!   its damping term adds `p |u|/v_r` ≈ 1 % for side walls moving out at |u| ≈ 0.05 m/s);
//! * the peak friction angle `φ = asin(q/(σ_1 + σ_3))` of a dense packing of polygons with
//!   μ = 0.5 lies between 25° and 50° (measured 40°; 2D polygon packings give 30–45°);
//! * the dense packing dilates after its peak (Reynolds dilatancy): ε_v at the end is at least
//!   1 % below its largest value (measured −4.6 % against +0.25 %).

#[allow(dead_code)]
#[path = "../examples/biaxial.rs"]
mod example;

use polydem::compression::*;
use polydem::experiment::Ending;
use polydem::sample::*;

fn packing() -> Packing {
    let lp = LooseParams {
        tessellation: TessellationParams {
            n_grains: 120,
            width_d: 12.0,
            height_d: 10.0,
            seed: 3,
            ..TessellationParams::default()
        },
        aspect: 1.0,
        orientation: Orientation::Iso,
        spread: None,
    };
    generate(&lp, &CompressParams { threads: 1, ..CompressParams::default() }).expect("compression").packing
}

#[test]
fn biaxial_example_holds_sigma_3_and_peaks_at_a_granular_friction_angle() {
    let dir = crate::common::scratch("biaxial");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("biaxial.csv");
    let p = 1.6e5;
    let (consolidated, compressed) = example::biaxial(&packing(), csv.to_str().unwrap(), p, 8.0, 0.10).unwrap();
    assert_eq!(consolidated.ending, Ending::Reached, "{consolidated:?}");
    assert_eq!(compressed.ending, Ending::Reached, "{compressed:?}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, ["step", "time", "eps_a", "eps_v", "sigma_1", "sigma_3", "q", "p_sides", "p_ends"]);
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    let during: Vec<&Vec<f64>> = rows.iter().filter(|r| r[2] > 1e-3).collect();
    assert!(during.last().unwrap()[2] >= 0.10, "reached 10 % axial strain");
    let mean = |k: usize| during.iter().map(|r| r[k]).sum::<f64>() / during.len() as f64;
    let (s1, s3, sides, ends) = (mean(4), mean(5), mean(7), mean(8));
    assert!((s1 / ends - 1.0).abs() < 0.02, "σ_1 {s1} vs end walls {ends}");
    assert!((s3 / sides - 1.0).abs() < 0.02, "σ_3 {s3} vs side walls {sides}");
    assert!((sides / p - 1.0).abs() < 0.03, "side walls {sides} vs p {p}");
    let phi = during.iter().map(|r| (r[6] / (r[4] + r[5])).asin().to_degrees()).fold(f64::MIN, f64::max);
    assert!((25.0..50.0).contains(&phi), "peak friction angle {phi}°");
    let largest = during.iter().map(|r| r[3]).fold(f64::MIN, f64::max);
    let last = during.last().unwrap()[3];
    assert!(last < largest - 0.01, "dilatancy: ε_v {last} at the end, largest {largest}");
    std::fs::remove_dir_all(&dir).ok();
}
