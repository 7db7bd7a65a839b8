//! The preparation a shear run starts from: a compression that ends (the frictional
//! relaxation of an agitated frictionless packing), and a shear cell that starts from the
//! isotropic state the sample was compressed to (σ_xx/σ_yy = 1 ± 0.1, the bound; the
//! older settle gave 0.69 iso, 0.42 H, 0.59 V).

use polydem::compression::*;
use polydem::sample::*;
use polydem::shear::run::StartState;
use polydem::shear::*;

fn loose(n: usize, w: f64, h: f64, aspect: f64, orientation: Orientation, seed: u64) -> LooseParams {
    LooseParams {
        tessellation: TessellationParams {
            n_grains: n,
            width_d: w,
            height_d: h,
            seed,
            ..TessellationParams::default()
        },
        aspect,
        orientation,
        spread: None,
    }
}

#[test]
fn compression_of_an_agitated_frictionless_packing_ends_by_frictional_relaxation() {
    // 300 grains, 20 × 15 d, seed 2. On the old reference pipeline this frictionless packing
    // held every wall pressure within 0.1 % of p with E_kin/(N p d²) between 2e-5 and 1.5e-4
    // for 2.7e5+ steps; on the engine (another order of the force sums, so another chaotic
    // trajectory) it meets the 1e-6 criterion alone after 127 500 steps, its pressures never
    // within 1 % while E_kin is above it. Asked for E_kin/(N p d²) ≤ 1e-8, below the floor of
    // frictionless agitation (module documentation of `compression::run`), it must take the
    // relaxation and end with the full criterion met: pressures within 1 %, E_kin ≤ 1e-8.
    let mut cp = CompressParams { threads: 1, ..CompressParams::default() };
    cp.stop.kinetic_tolerance = 1e-8;
    let g = generate(&loose(300, 20.0, 15.0, 1.0, Orientation::Iso, 2), &cp).expect("the compression ends");
    let c = &g.compressed;
    eprintln!(
        "{} steps, relaxation from {:?}, E_kin/(N p d²) {:.2e}, elastic {:.2e}, P/p {:?}",
        c.steps,
        c.relaxed_from,
        c.kinetic,
        c.elastic,
        c.state.pressures.map(|q| q / cp.pressure)
    );
    assert!(c.relaxed_from.is_some(), "this sample needs the relaxation");
    assert!(c.kinetic <= cp.stop.kinetic_tolerance);
    assert!(c.state.worst_relative_error(cp.pressure) <= cp.stop.pressure_tolerance);
    assert!(c.steps < 300_000, "{} steps", c.steps);
    assert_eq!(g.packing.preparation.as_ref().unwrap().relaxed_from, c.relaxed_from);
}

/// Compress a small sample and settle it in the shear cell; the state at γ = 0.
fn start_state(orientation: Orientation, aspect: f64, seed: u64) -> StartState {
    let cp = CompressParams { threads: 1, ..CompressParams::default() };
    let g = generate(&loose(120, 12.0, 10.0, aspect, orientation, seed), &cp).expect("compression");
    let cfg = ShearConfig { strain: 0.001, steady_from: 0.0, every: 100, threads: 1, ..ShearConfig::default() };
    let dir = crate::common::scratch(&format!("start-{}", orientation.name()));
    let o = run_shear(&cfg, &g.packing, &dir, false).expect("run");
    let s = o.start;
    eprintln!(
        "{}: σ_xx/σ_yy = {:.4}, σ_yy/p = {:.4}, σ_xy/p = {:+.4}, C_m = {:.3}, z_nr = {:.3}, e = {:.4}; settled in {} steps",
        orientation.name(),
        s.stress_ratio,
        s.stress_yy / cfg.pressure,
        s.stress_xy / cfg.pressure,
        s.coordination,
        s.coordination_no_rattlers,
        s.void_ratio,
        o.settle_steps
    );
    // The paper's preparation (spread 1.2) closes the tiling again; the share of contacts
    // between tessellation neighbours at the start of shear is that of the campaign's
    // packings (0.96–0.97, physics review §4) to within the small cell's scatter.
    let memory = s.tessellation_memory.expect("a generated packing records its tessellation");
    eprintln!("  tessellation memory at the start of shear: {memory:.3}");
    assert!(memory > 0.85, "{memory}");
    s
}

#[test]
fn shear_starts_from_an_isotropic_stress_for_iso_h_and_v() {
    // 120 grains, 12 × 10 d: σ_xx/σ_yy and σ_yy/p within 0.1 of 1 (the servoed settle aims at
    // 1 %). σ_xy is printed, not asserted: this V cell, six grains high, keeps creeping
    // under the free top wall at σ_xy ≈ 0.08 p (the 300-grain V cell settles to −0.008 p).
    for (orientation, aspect) in [(Orientation::Iso, 1.0), (Orientation::H, 2.3), (Orientation::V, 2.3)] {
        let s = start_state(orientation, aspect, 4);
        let p = ShearConfig::default().pressure;
        assert!((s.stress_ratio - 1.0).abs() <= 0.1, "{}: σ_xx/σ_yy = {}", orientation.name(), s.stress_ratio);
        assert!((s.stress_yy / p - 1.0).abs() <= 0.1, "{}: σ_yy/p = {}", orientation.name(), s.stress_yy / p);
        assert!(s.coordination > 3.0, "{}: C_m = {} (a jammed packing)", orientation.name(), s.coordination);
    }
}
