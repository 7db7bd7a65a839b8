//! A user's crate with polydem as its only dependency: its own resource and component
//! (derived without a `bevy_ecs` dependency of its own) and a per-step body-force system on
//! the engine's grains. A hexagon launched at 1 m/s under a linear drag `−ν m v` slows as
//! `v = v₀ e^{−ν t}`; the program checks that within 1e-3.

use polydem::prelude::*;

/// Drag rate ν, s⁻¹.
#[derive(Resource)]
struct Drag(f64);

/// A marker on the grain followed.
#[derive(Component)]
struct Followed;

// ANCHOR: drag
/// `−ν m v` on every free grain, every step.
fn drag(k: Res<Drag>, mut engine: ResMut<Engine>) {
    for mut g in engine.grains_mut().filter(|g| g.is_free()) {
        let f = -k.0 * g.mass() * g.velocity();
        g.add_force(f);
    }
}
// ANCHOR_END: drag

fn main() {
    let nu = 1000.0;
    let mut b = SimulationBuilder::new(SimParams::default());
    let hexagon = GrainSpec::new(regular_polygon(6, 5e-4, 0.0).vertices).with_velocity(DVec2::new(1.0, 0.0));
    let g = b.spawn_grain(hexagon);
    b.world.entity_mut(g).insert(Followed);
    b.world.insert_resource(Drag(nu));
    // ANCHOR: add
    b.add_systems(drag.in_set(ForceSystems::Body));
    // ANCHOR_END: add
    let mut sim = b.build().expect("builds");
    sim.run(2000);
    let mut q = sim.world.query_filtered::<&Velocity, With<Followed>>();
    let v = q.single(&sim.world).expect("one followed grain").0.x;
    let expect = (-nu * sim.clock().time).exp();
    println!("after {:.3e} s of drag ν = {nu} s⁻¹: v = {v:.6} m/s, v₀ e^(−ν t) = {expect:.6} m/s", sim.clock().time);
    assert!((v / expect - 1.0).abs() < 1e-3, "drag: {v} vs {expect}");
}
