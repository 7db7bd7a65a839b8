//! The energy balance of a run: the work the walls do on the grains against what the grains
//! store (kinetic and elastic energy) and what the contact law and the background damping
//! dissipate, accumulated every step ([`EnergyLedger`], [`EnergyPlugin`]).
//!
//! Per step (Δt) the ledger adds, all in J per metre of depth:
//! * **wall work** `−Σ_walls F_w · v_w Δt`, `F_w` the grains' force on the wall's members;
//! * **normal dashpot** `Σ_c m_eff ν_n v_n² Δt` (the viscous part of the normal force times
//!   the normal relative velocity, with the opposite sign);
//! * **tangential dashpot** `−Σ_c f_t,visc v_t Δt` over the contacts that stick;
//! * **sliding** `−Σ_c f_t v_t Δt` over the contacts at the Coulomb limit (their whole
//!   tangential force does work against the slip);
//! * **background damping** `Σ_p ν_b (m v² + I ω²) Δt` over the free grains;
//! * **contact work** `Σ_c (f_n v_n + f_t v_t) Δt`, the work of all contact forces on the
//!   relative motion at the contact points.
//!
//! At every measurement ([`measure_energy`]) it takes the kinetic energy of the free grains
//! and the elastic energy `Σ_c ½ k_n δ h + ½ k_t ξ²`, with `δ = a/|S|` the area law's
//! deformation and `h` the overlap's extent along the normal: `½ k_n δ h = ½ f_el h` is the
//! work `∫ k_n δ dh` of an approach along the normal whenever δ grows in proportion to h (a
//! vertex into an edge: δ = h/2; two parallel edges: δ = h), the shapes of the paper's
//! contacts. The **residual** `W_walls − ΔE_kin − ΔE_el − D` (D the four dissipations,
//! Δ since the first measurement) is what the books do not close: the integrator's error, the
//! energy released when a sliding contact's spring is reset, and the non-conservative part of
//! the overlap-area law (the point of application moves with the overlap, so the normal force
//! is not the gradient of `½ k_n δ²` in general). The **contact residual**
//! `−W_contacts − ΔE_el − D_contacts` isolates the contact law's part.
//!
//! The per-step terms are tallied inside the engine's loops while a ledger exists (the pair
//! loop for the contacts, the force sums for the background damping, per chunk and summed in
//! a fixed order, so the ledger has the same bits at any thread count) and added up by
//! [`account_energy`] in `ForceSystems::Observe`.

use bevy_ecs::prelude::*;

use crate::engine::Engine;
use crate::prelude::*;
use crate::simulation::{Plugin, SimulationBuilder};

/// Cumulative energies of a run, J (per metre of depth), and the latest stored energies.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyLedger {
    /// Work of the walls on the grains.
    pub wall_work: f64,
    /// Dissipated by the normal dashpots.
    pub normal_dashpot: f64,
    /// Dissipated by the tangential dashpots (sticking contacts).
    pub tangential_dashpot: f64,
    /// Dissipated by Coulomb sliding.
    pub sliding: f64,
    /// Dissipated by the background damping.
    pub background: f64,
    /// Work of the contact forces on the relative motion at the contact points.
    pub contact_work: f64,
    /// Kinetic energy of the free grains at the latest measurement.
    pub kinetic: f64,
    /// `Σ ½ k_n δ²` at the latest measurement.
    pub elastic_normal: f64,
    /// `Σ ½ k_t ξ²` at the latest measurement.
    pub elastic_tangential: f64,
    /// Kinetic and elastic energy at the first measurement (the origin of the balance).
    pub start: Option<(f64, f64)>,
}

impl EnergyLedger {
    /// Total dissipation of the contacts (dashpots and sliding).
    pub fn contact_dissipation(&self) -> f64 {
        self.normal_dashpot + self.tangential_dashpot + self.sliding
    }

    /// Stored elastic energy at the latest measurement.
    pub fn elastic(&self) -> f64 {
        self.elastic_normal + self.elastic_tangential
    }

    /// `W_walls − ΔE_kin − ΔE_el − D` since the first measurement (module documentation).
    pub fn residual(&self) -> f64 {
        let (k0, e0) = self.start.unwrap_or((self.kinetic, self.elastic()));
        self.wall_work - (self.kinetic - k0) - (self.elastic() - e0) - self.contact_dissipation() - self.background
    }

    /// `−W_contacts − ΔE_el − D_contacts` since the first measurement.
    pub fn contact_residual(&self) -> f64 {
        let e0 = self.start.map_or(self.elastic(), |s| s.1);
        -self.contact_work - (self.elastic() - e0) - self.contact_dissipation()
    }
}

/// Add this step's work and dissipation to the ledger (in `ForceSystems::Observe`, after the
/// contact law, the sums and the servos).
pub fn account_energy(clock: Res<Clock>, engine: Res<Engine>, mut ledger: ResMut<EnergyLedger>) {
    let dt = clock.dt;
    let (c, background) = engine.power();
    ledger.wall_work += engine.wall_power() * dt;
    ledger.normal_dashpot += c.normal_dashpot * dt;
    ledger.tangential_dashpot += c.tangential_dashpot * dt;
    ledger.sliding += c.sliding * dt;
    ledger.background += background * dt;
    ledger.contact_work += c.work * dt;
}

/// Kinetic energy of the free grains and the elastic energies `Σ_c ½ k_n δ h` and
/// `Σ_c ½ k_t ξ²` of the world now, J (see the module documentation).
pub fn stored_energies(world: &mut World) -> (f64, f64, f64) {
    let materials = world.resource::<Materials>().clone();
    let mut q = world.query::<(&ContactPair, &ContactGeometry, &TangentialSpring)>();
    let (mut en, mut et) = (0.0, 0.0);
    let table = world.resource::<GrainTable>();
    for (p, g, xi) in q.iter(world) {
        let m = materials.pair(table.material[p.slot_i as usize], table.material[p.slot_j as usize]);
        en += 0.5 * m.normal_stiffness * g.depth * g.penetration;
        et += 0.5 * m.tangential_stiffness * xi.0 * xi.0;
    }
    let mut grains =
        world.query_filtered::<(&Velocity, &AngularVelocity, &Mass, &MomentOfInertia), Without<WallMember>>();
    let kinetic = grains.iter(world).map(|(v, w, m, i)| 0.5 * m.0 * v.0.length_squared() + 0.5 * i.0 * w.0 * w.0).sum();
    (kinetic, en, et)
}

/// Take the kinetic and elastic energies (under [`crate::measure::measure_due`]).
pub fn measure_energy(world: &mut World) {
    let (kinetic, en, et) = stored_energies(world);
    let mut ledger = world.resource_mut::<EnergyLedger>();
    (ledger.kinetic, ledger.elastic_normal, ledger.elastic_tangential) = (kinetic, en, et);
    if ledger.start.is_none() {
        ledger.start = Some((kinetic, en + et));
    }
}

/// Start the balance now: every sum to zero, the stored energies of the world now as its
/// origin (between `run` calls, components exact).
pub fn restart(world: &mut World) {
    let (kinetic, en, et) = stored_energies(world);
    world.insert_resource(EnergyLedger {
        kinetic,
        elastic_normal: en,
        elastic_tangential: et,
        start: Some((kinetic, en + et)),
        ..EnergyLedger::default()
    });
}

/// The energy ledger of a simulation: [`account_energy`] every step, [`measure_energy`] at
/// the measurements.
#[derive(Clone, Copy, Debug, Default)]
pub struct EnergyPlugin;

impl Plugin for EnergyPlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        b.world.init_resource::<EnergyLedger>();
        b.add_systems(account_energy.in_set(ForceSystems::Observe));
        b.at(Cadence::Measurements, measure_energy.in_set(MeasureSystems::Compute));
    }
}

/// The columns of `energy.csv` after `step`, `time` and `strain`, with their meaning (every
/// one in J per metre of depth; the module docs define each term).
pub const ENERGY_COLUMNS: [(&str, &str); 11] = [
    ("wall_work", "J/m, work of the walls on the grains since the first measurement"),
    ("kinetic", "J/m, kinetic energy of the free grains"),
    ("elastic_normal", "J/m, Σ ½ k_n δ h over the contacts"),
    ("elastic_tangential", "J/m, Σ ½ k_t ξ² over the contacts"),
    ("normal_dashpot", "J/m, dissipated by the normal dashpots"),
    ("tangential_dashpot", "J/m, dissipated by the tangential dashpots of sticking contacts"),
    ("sliding", "J/m, dissipated by Coulomb sliding"),
    ("background", "J/m, dissipated by the background damping"),
    ("contact_work", "J/m, work of all contact forces on the relative motion"),
    ("residual", "J/m, W_walls − ΔE_kin − ΔE_el − D"),
    ("contact_residual", "J/m, −W_contacts − ΔE_el − D_contacts"),
];

impl EnergyLedger {
    /// The values of [`ENERGY_COLUMNS`], in order.
    pub fn row(&self) -> [f64; 11] {
        [
            self.wall_work,
            self.kinetic,
            self.elastic_normal,
            self.elastic_tangential,
            self.normal_dashpot,
            self.tangential_dashpot,
            self.sliding,
            self.background,
            self.contact_work,
            self.residual(),
            self.contact_residual(),
        ]
    }
}
