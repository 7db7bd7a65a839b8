//! A user's force law as a pair hook, run inside the engine's pair loop: cohesion.
//!
//! Two squares (area-equivalent diameter 1 mm) meet face to face at 4 mm/s with the
//! paper's contact law. Without cohesion the contact lasts one collision time
//! `t_c = π/ω ≈ 8 µs` and they bounce apart (restitution ≈ 0.98). With an attractive
//! normal force `c |S|` per contact (c in N/m, |S| the contact-line length) subtracted by
//! a pair hook after the law, they are caught: they oscillate about the overlap
//! `δ_c = c|S|/k_n` for many periods. The hook is one `impl` and one line of setup.
//!
//! This naive cohesion is not a model to use for real work: a force pair applied at one
//! point (the overlap centroid) with zero net normal force has no restoring moment, so
//! round-off rocking grows, and the law is not conservative under rotation — run it long
//! enough and the pair rocks itself apart. The example shows how to plug a law in.
//!
//! Run: `cargo run --release --example cohesion`

use polydem::prelude::*;

// ANCHOR: hook
/// Cohesion per unit contact-line length, N/m.
struct Cohesion(f64);

/// The user's law: subtract `c |S|` from every contact's normal force.
impl PairHook for Cohesion {
    fn modify(&self, contact: &mut ContactMut, _: &Kinematics) {
        contact.normal -= self.0 * contact.geometry.chord_length;
    }
}
// ANCHOR_END: hook

/// Outcome of one collision.
struct Outcome {
    /// How long the pair stayed in contact, s (up to `horizon`).
    contact_time: f64,
    /// Relative velocity at the end, m/s (positive = separating).
    relative_velocity: f64,
    /// Whether the contact still existed at the end.
    in_contact: bool,
}

/// Collide the squares and follow them for `horizon` seconds after they first touch.
fn collide(cohesion_per_length: Option<f64>, horizon: f64) -> Outcome {
    let d = 1e-3; // area-equivalent diameter, m
    let s = d * std::f64::consts::PI.sqrt() / 2.0; // side of the square, m
    let v0 = 0.002; // m/s, each grain
    let square = || GrainSpec::new(rectangle(s, s).vertices);
    let mut b = SimulationBuilder::new(SimParams::default());
    let left = b.spawn_grain(square().translated(DVec2::new(-0.501 * s, 0.0)).with_velocity(DVec2::new(v0, 0.0)));
    let right = b.spawn_grain(square().translated(DVec2::new(0.501 * s, 0.0)).with_velocity(DVec2::new(-v0, 0.0)));
    if let Some(c) = cohesion_per_length {
        // ANCHOR: add
        b.add_pair_hook(Cohesion(c)); // ← the one line
        // ANCHOR_END: add
    }
    let mut sim = b.build().expect("schedule builds");
    let dt = sim.clock().dt;
    let (mut first, mut last) = (None, 0.0);
    while first.is_none_or(|t0| sim.clock().time < t0 + horizon) && sim.clock().time < 0.01 {
        sim.step();
        if sim.contact_count() > 0 {
            first.get_or_insert(sim.clock().time);
            last = sim.clock().time;
        }
    }
    let v = |e| sim.world.get::<Velocity>(e).unwrap().0.x;
    Outcome {
        contact_time: first.map_or(0.0, |t0| last - t0 + dt),
        relative_velocity: v(right) - v(left),
        in_contact: sim.contact_count() > 0,
    }
}

fn main() {
    let horizon = 5e-5; // follow each collision for 50 µs after first touch
    let plain = collide(None, horizon);
    let sticky = collide(Some(5.0e4), horizon);
    println!("approach: relative velocity -0.0040 m/s");
    println!(
        "without cohesion:         in contact {:5.1} µs, then {:+.4} m/s (bounced apart)",
        plain.contact_time * 1e6,
        plain.relative_velocity
    );
    println!(
        "with cohesion c = 5e4 N/m: in contact {:5.1} µs of the {:.0} µs followed, still touching: {}",
        sticky.contact_time * 1e6,
        horizon * 1e6,
        sticky.in_contact
    );
    assert!(!plain.in_contact && plain.relative_velocity > 0.0, "the plain collision should rebound");
    assert!(sticky.in_contact && sticky.contact_time > 5.0 * plain.contact_time, "cohesion should hold the pair");
}
