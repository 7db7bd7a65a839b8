//! The shear run's series: the columns of `series.csv` with their units ([`COLUMNS`]), the
//! row of one sample ([`row`]), and the [`Series`] that fills it from the world
//! ([`shear_series`]), written by the experiment layer ([`crate::experiment::series`]) and
//! averaged over the steady window by [`steady_state`] (block errors, axial means for the
//! `theta_*` columns: [`crate::experiment::statistics`]).

use std::collections::BTreeMap;

use super::measure::MacroSample;
pub use crate::experiment::MeanError;
use crate::experiment::{Column, ColumnKind, Series};
use crate::measure::{Anisotropy, MicroTensors, Tensor2, orientation_tensor};

/// Number of columns.
pub const N_COLUMNS: usize = 45;

/// Column names of `series.csv`, in order, with their units. The first 23 are the
/// interface's; the rest are extras. The anisotropy columns and their sign convention are
/// defined in [`crate::measure::anisotropy`].
pub const COLUMNS: [(&str, &str); N_COLUMNS] = [
    ("step", "steps completed"),
    ("time", "s"),
    ("strain", "γ = D_x/h₀"),
    ("shear_force", "N, grains on the top wall, −F_x"),
    ("normal_force", "N, grains on the top wall, F_y"),
    ("friction", "F_s/F_n with the imposed F_n"),
    ("void_ratio", "e = V_T/V_S − 1"),
    ("coordination", "C_m = tr F, contacts per free grain, all free grains (rattlers included)"),
    ("fabric_xx", "mean fabric of unit branch directions"),
    ("fabric_xy", "mean fabric"),
    ("fabric_yy", "mean fabric"),
    ("theta_fabric", "degrees, major principal direction of the fabric"),
    ("inertia_xx", "kg·m², mean grain inertia tensor"),
    ("inertia_xy", "kg·m²"),
    ("inertia_yy", "kg·m²"),
    ("theta_inertia", "degrees, long axis of the mean inertia tensor"),
    ("stress_xx", "N/m"),
    ("stress_xy", "N/m"),
    ("stress_yx", "N/m"),
    ("stress_yy", "N/m"),
    ("theta_stress", "degrees, major principal direction of the symmetric stress"),
    ("mean_rotation", "rad, mean accumulated rotation since shear began"),
    ("kinetic_energy", "J, free grains"),
    ("shear_force_bottom", "N, grains on the bottom wall, +F_x"),
    ("height", "m, between the wall layers' centroid lines"),
    ("rattlers", "share of free grains with < 2 contacts"),
    ("damping_share", "background-damping share of F_s"),
    ("fabric_deviator", "F_yy − F_xx"),
    ("fabric_quotient", "F_xx/F_yy"),
    ("inertia_deviator", "I_yy − I_xx, kg·m²"),
    ("inertia_quotient", "I_xx/I_yy"),
    ("coordination_no_rattlers", "contacts per free grain with ≥ 2 contacts"),
    ("stress_height", "m, h_σ between the wall layers' inner contact surfaces; σ is over V = L h_σ"),
    ("fabric_norm_deviator", "(F_yy − F_xx)/C_m"),
    ("fabric_principal_quotient", "F_M/F_m, principal values"),
    ("inertia_norm_deviator", "(I_yy − I_xx)/tr I"),
    ("inertia_principal_quotient", "I_M/I_m, principal values"),
    ("orientation_norm_deviator", "(J_yy − J_xx)/tr J, J = tr(I)δ − I (long axis major)"),
    ("orientation_quotient", "J_xx/J_yy"),
    ("orientation_principal_quotient", "J_M/J_m (= I_M/I_m)"),
    ("fabric_raw_xx", "m², length-weighted fabric (1/N_p) Σ_p Σ_c l_i l_j"),
    ("fabric_raw_xy", "m²"),
    ("fabric_raw_yy", "m²"),
    ("theta_fabric_raw", "degrees, major principal direction of the length-weighted fabric"),
    ("stress_ratio", "σ_xx/σ_yy"),
];

/// One row of the series.
pub type Row = [f64; N_COLUMNS];

/// The row of one sample.
pub fn row(m: &MacroSample, micro: &MicroTensors) -> Row {
    let f = &micro.fabric.tensor;
    let i = &micro.inertia.tensor;
    let s = Tensor2::new(m.stress[0], m.stress[1], m.stress[2], m.stress[3]);
    let (af, ai) = (Anisotropy::of(f), Anisotropy::of(i));
    let aj = Anisotropy::of(&orientation_tensor(i));
    let raw = &micro.fabric_raw;
    [
        m.step as f64,
        m.time,
        m.strain,
        m.shear_force,
        m.normal_force,
        m.friction,
        m.void_ratio,
        micro.fabric.coordination,
        f.xx,
        f.xy,
        f.yy,
        micro.theta_fabric,
        i.xx,
        i.xy,
        i.yy,
        micro.inertia.theta_deg,
        s.xx,
        s.xy,
        s.yx,
        s.yy,
        s.major_direction_deg(),
        micro.rotation.mean,
        m.kinetic_energy,
        m.shear_force_bottom,
        m.height,
        m.rattlers,
        m.damping_share,
        f.deviator(),
        f.quotient(),
        i.deviator(),
        i.quotient(),
        m.coordination_no_rattlers,
        m.stress_height,
        af.normalised_deviator,
        af.principal_quotient,
        ai.normalised_deviator,
        ai.principal_quotient,
        aj.normalised_deviator,
        aj.quotient,
        aj.principal_quotient,
        raw.xx,
        raw.xy,
        raw.yy,
        raw.major_direction_deg(),
        s.xx / s.yy,
    ]
}

/// The columns as the experiment layer names them: `step` and `time` first, the
/// `theta_*` directions axial.
pub fn columns() -> Vec<Column> {
    COLUMNS.iter().map(|(name, unit)| Column::new(name, unit, kind_of(name))).collect()
}

/// The kind of a shear-series column by its name: `step` and `time` first, the `theta_*`
/// directions axial, every other column a value (also for the columns of older runs' files).
pub fn kind_of(name: &str) -> ColumnKind {
    match name {
        "step" => ColumnKind::Step,
        "time" => ColumnKind::Time,
        n if n.starts_with("theta_") => ColumnKind::Axial,
        _ => ColumnKind::Value,
    }
}

/// The shear run's series: [`row`] of the world's [`MacroSample`] and [`MicroTensors`].
pub fn shear_series() -> Series {
    Series::from_row(columns(), |w| row(w.resource::<MacroSample>(), w.resource::<MicroTensors>()).to_vec())
}

/// Steady-state statistics of every column (except step and time) over `strain ≥ from`.
pub fn steady_state(rows: &[Row], from: f64) -> BTreeMap<String, MeanError> {
    crate::experiment::steady_state(&columns(), rows, 2, from)
}
