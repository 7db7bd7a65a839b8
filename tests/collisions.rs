//! Binary collisions against closed forms: the restitution coefficient of the damped
//! linear oscillator, and energy conservation with all damping off.

use crate::common::*;
use polydem::prelude::*;

/// Collide two identical squares face to face at ±v0; return (measured e, analytic e).
///
/// Face to face, δ = a/|S| is the overlap width, so the contact is a linear spring k_n on
/// δ with damping m_eff ν_n: e = exp(−πζ/√(1−ζ²)), ζ = ν_n/(2ω₀), ω₀ = √(k_n/m_eff).
fn face_to_face_restitution(integrator: IntegratorKind, nu_n: f64, law: ContactLaw, steps_per_tc: f64) -> (f64, f64) {
    let s = D * std::f64::consts::PI.sqrt() / 2.0; // area-equivalent diameter D
    let material = Material { normal_damping: nu_n, ..Material::default() };
    let mut b =
        SimulationBuilder::new(SimParams { integrator, dt_fraction: 1.0 / steps_per_tc, ..SimParams::default() });
    b.materials(vec![material]);
    b.contact_law(law);
    let v0 = 0.1;
    let gap = 0.02 * s;
    let a = b.spawn_grain(
        GrainSpec::new(moved(&square(s), DVec2::new(-s / 2.0 - gap, 0.0))).with_velocity(DVec2::new(v0, 0.0)),
    );
    let c = b.spawn_grain(
        GrainSpec::new(moved(&square(s), DVec2::new(s / 2.0 + gap, 0.0))).with_velocity(DVec2::new(-v0, 0.0)),
    );
    let mut sim = b.build().unwrap();
    let mut touched = false;
    for _ in 0..100_000 {
        sim.step();
        let n = sim.contact_count();
        if n > 0 {
            touched = true;
        } else if touched {
            break;
        }
    }
    assert!(touched, "the squares never met");
    assert!(!sim.diagnostics().failed());
    let (va, vc) = (state(&sim, a).2, state(&sim, c).2);
    let e = (vc.x - va.x) / (2.0 * v0);
    let m = material.density * s * s;
    let omega = (material.normal_stiffness / (m / 2.0)).sqrt();
    let zeta = nu_n / (2.0 * omega);
    let e_th = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    // Check the step is the requested fraction of t_c.
    let t_c = std::f64::consts::PI / omega;
    assert!((sim.clock().dt - t_c / steps_per_tc).abs() < 1e-12 * t_c);
    (e, e_th)
}

fn restitution_error(integrator: IntegratorKind, nu_n: f64, law: ContactLaw, steps_per_tc: f64) -> f64 {
    let (e, e_th) = face_to_face_restitution(integrator, nu_n, law, steps_per_tc);
    let err = (e - e_th).abs() / e_th;
    eprintln!(
        "restitution {integrator:?} ν_n={nu_n} t_c/Δt={steps_per_tc}: e = {e:.6}, analytic {e_th:.6}, error {:.3} %",
        100.0 * err
    );
    err
}

#[test]
fn face_to_face_restitution_matches_damped_oscillator_at_paper_damping() {
    // The paper's ν_n = 4000 s⁻¹ (ζ ≈ 0.005), at the default Δt = t_c/50: within 1 %.
    for integrator in [IntegratorKind::Gear, IntegratorKind::Verlet] {
        let err = restitution_error(integrator, 4000.0, ContactLaw::default(), 50.0);
        assert!(err < 0.01, "{integrator:?}: relative error {err}");
    }
}

#[test]
fn strongly_damped_restitution_converges_to_damped_oscillator() {
    // ζ ≈ 0.25 (ν_n = 2e5 s⁻¹): the contact starts and ends between steps, and the damping
    // force uses the predicted velocity, so the error grows with ζ Δt/t_c and depends on
    // where in a step the contact begins; measured 1.7 % (Gear) and 3.1 % (Verlet) at
    // t_c/50. With Δt = t_c/100 and t_c/200 it must be within 1 %.
    for integrator in [IntegratorKind::Gear, IntegratorKind::Verlet] {
        restitution_error(integrator, 2.0e5, ContactLaw::default(), 50.0);
        for steps in [100.0, 200.0] {
            let err = restitution_error(integrator, 2.0e5, ContactLaw::default(), steps);
            assert!(err < 0.01, "{integrator:?} at t_c/{steps}: {err}");
        }
    }
}

#[test]
fn linear_depth_law_gives_the_same_restitution_face_to_face() {
    // Face to face the penetration depth equals a/|S|: the alternative law must agree.
    let law = ContactLaw { normal: Box::new(LinearDepthNormal), ..ContactLaw::default() };
    let err = restitution_error(IntegratorKind::Gear, 4000.0, law, 50.0);
    assert!(err < 0.01, "relative error {err}");
}

fn undamped() -> ContactLaw {
    ContactLaw { normal: Box::new(AreaNormal), tangential: Box::new(Frictionless), damping: Box::new(NoDamping) }
}

/// A square on its vertex (a diamond) hits a square's face at v0 with lateral offset
/// `offset` (m); all damping and friction off. Returns the relative change of kinetic
/// energy across the collision and the final angular speed.
fn vertex_into_edge(integrator: IntegratorKind, offset: f64, steps_per_tc: f64) -> (f64, f64) {
    let s = D * std::f64::consts::PI.sqrt() / 2.0;
    let mut b =
        SimulationBuilder::new(SimParams { integrator, dt_fraction: 1.0 / steps_per_tc, ..SimParams::default() });
    b.contact_law(undamped());
    let v0 = 0.1;
    let half_diag = s / 2f64.sqrt();
    let diamond =
        moved(&rotated(&square(s), std::f64::consts::FRAC_PI_4), DVec2::new(offset, s / 2.0 + half_diag + 0.02 * s));
    b.spawn_grain(GrainSpec::new(diamond).with_velocity(DVec2::new(0.0, -v0)));
    b.spawn_grain(GrainSpec::new(square(s)));
    let mut sim = b.build().unwrap();
    let e0 = sim.kinetic_energy();
    let mut touched = false;
    for _ in 0..200_000 {
        sim.step();
        if sim.contact_count() > 0 {
            touched = true;
        } else if touched {
            break;
        }
    }
    assert!(touched);
    let e1 = sim.kinetic_energy();
    let mut q = sim.world.query::<&AngularVelocity>();
    let w = q.iter(&sim.world).map(|w| w.0.abs()).fold(0.0, f64::max);
    ((e1 - e0) / e0, w)
}

/// The law is exactly conservative for a vertex into an edge, so the energy
/// error is the integrator's alone (mostly where the contact starts and ends inside a
/// step): below 1e-3 at t_c/50 and below 1e-4 at t_c/200. A non-conservative law, such
/// as crossed contacts with rotation, loses 1–2 % of force × path instead.
fn assert_energy_converges(offset: f64, must_spin: bool) {
    for integrator in [IntegratorKind::Gear, IntegratorKind::Verlet] {
        let (de50, w) = vertex_into_edge(integrator, offset, 50.0);
        let (de100, _) = vertex_into_edge(integrator, offset, 100.0);
        let (de200, _) = vertex_into_edge(integrator, offset, 200.0);
        eprintln!(
            "vertex-edge offset {offset:.2e} {integrator:?}: ΔE/E = {de50:.3e} (t_c/50), {de100:.3e} (/100), {de200:.3e} (/200); ω = {w:.3e}"
        );
        assert!(de50.abs() < 1e-3, "{integrator:?}: ΔE/E = {de50}");
        assert!(de100.abs() < 1e-3, "{integrator:?}: ΔE/E = {de100}");
        assert!(de200.abs() < 1e-4, "{integrator:?}: ΔE/E = {de200}");
        if must_spin {
            assert!(w > 1.0, "an off-centre impact must spin the grains (ω = {w})");
        } else {
            assert!(w < 1e-9, "a head-on symmetric collision must not spin the grains");
        }
    }
}

#[test]
fn undamped_vertex_edge_collision_conserves_energy() {
    assert_energy_converges(0.0, false);
}

#[test]
fn undamped_off_centre_vertex_edge_collision_conserves_energy() {
    let s = D * std::f64::consts::PI.sqrt() / 2.0;
    assert_energy_converges(0.3 * s, true);
}
