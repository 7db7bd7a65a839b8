//! Optional packing-file header fields written by `polydem generate`: the contact
//! material of the experiment and the record of how the sample was prepared.
//!
//! Both are optional in [`super::Packing`] (older files without them still read, and the
//! format version is unchanged); a packing with a [`Preparation`] is a **compressed**
//! sample. In the file:
//!
//! ```text
//!   "material": {"normal_stiffness": 1.6e8, ..., "friction": 0.5, "density": 2500.0},
//!   "preparation": {"orientation": "H", "aspect": 2.3, "spread": 1.2, "pressure": 160000.0,
//!                   "wall_pressures": [..4..], "stress": [xx, xy, yx, yy],
//!                   "void_ratio": 0.12, "coordination": 4.1, "steps": 151000, ...},
//! ```

use serde::{Deserialize, Serialize};

use crate::params::Material;

/// How a compressed sample was made and what it measured at the end (SI units).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preparation {
    /// Orientation name (`iso`, `H`, `V`, `HR`, `VR`).
    pub orientation: String,
    /// Aspect ratio λ (ratio of the stretch factors).
    pub aspect: f64,
    /// Spread factor of the loose state.
    pub spread: f64,
    /// Target confining pressure `p`, N/m.
    pub pressure: f64,
    /// Interparticle friction during compression (0 in the study).
    pub compression_friction: f64,
    /// Final pressure on each wall (left, right, bottom, top), N/m.
    pub wall_pressures: [f64; 4],
    /// Rothenburg–Selvadurai stress of the final packing `[xx, xy, yx, yy]`, N/m
    /// (compression positive; V = the box area).
    pub stress: [f64; 4],
    /// Void ratio `e = V_T/V_S − 1` (`V_T` = box area between the walls).
    pub void_ratio: f64,
    /// Mean coordination number `(2 C_gg + C_gw)/N` (wall contacts included, rattlers too).
    pub coordination: f64,
    /// Kinetic energy per grain over `p d²` at the end.
    pub kinetic: f64,
    /// Time steps of the compression.
    pub steps: u64,
    /// Time step, s.
    pub dt: f64,
    /// Step from which the compression went on with friction μ (frictional relaxation of
    /// [`crate::compression::run`]); absent when the frictionless packing met the stop criterion.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relaxed_from: Option<u64>,
    /// Root-mean-square displacement (mean diameters) reached by the granular gas that ran
    /// before the compression ([`crate::compression::agitate()`]); absent: no agitation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agitation: Option<f64>,
    /// Time steps of that gas.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agitation_steps: Option<u64>,
    /// Whether the rotations were held while the walls approached
    /// ([`crate::compression::CompressParams::hold_rotations`]).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub hold_rotations: bool,
    /// Step at which the affine approach ended
    /// ([`crate::compression::CompressParams::affine_approach`]); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub affine_until: Option<u64>,
    /// Share of the final packing's grain–grain contacts between tessellation neighbours
    /// ([`crate::measure::memory`]); absent in files written before it was measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tessellation_memory: Option<f64>,
}

impl Preparation {
    /// Names the first field that is not finite (or out of range), if any.
    pub fn check(&self) -> Result<(), String> {
        let scalars = [
            ("aspect", self.aspect, self.aspect >= 1.0),
            ("spread", self.spread, self.spread > 0.0),
            ("pressure", self.pressure, self.pressure > 0.0),
            ("compression_friction", self.compression_friction, self.compression_friction >= 0.0),
            ("void_ratio", self.void_ratio, true),
            ("coordination", self.coordination, self.coordination >= 0.0),
            ("kinetic", self.kinetic, self.kinetic >= 0.0),
            ("dt", self.dt, self.dt > 0.0),
        ];
        for (name, v, ok) in scalars {
            if !(v.is_finite() && ok) {
                return Err(format!("preparation.{name} = {v} is out of range"));
            }
        }
        for (name, a) in [("wall_pressures", self.wall_pressures), ("stress", self.stress)] {
            if let Some(k) = a.iter().position(|v| !v.is_finite()) {
                return Err(format!("preparation.{name}[{k}] is not finite"));
            }
        }
        for (name, v) in [("agitation", self.agitation), ("tessellation_memory", self.tessellation_memory)] {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(format!("preparation.{name} = {v} is out of range (finite, >= 0)"));
            }
        }
        let names = crate::sample::Orientation::NAMES;
        if !names.contains(&self.orientation.as_str()) {
            return Err(format!("preparation.orientation = {:?}; allowed: {}", self.orientation, names.join(", ")));
        }
        Ok(())
    }
}

/// Names the first field of a material that is out of range, if any; `density` must
/// equal the packing's density (kg/m²).
pub fn check_material(m: &Material, density: f64) -> Result<(), String> {
    let fields = [
        ("normal_stiffness", m.normal_stiffness, m.normal_stiffness > 0.0),
        ("tangential_stiffness", m.tangential_stiffness, m.tangential_stiffness >= 0.0),
        ("normal_damping", m.normal_damping, m.normal_damping >= 0.0),
        ("tangential_damping", m.tangential_damping, m.tangential_damping >= 0.0),
        ("friction", m.friction, m.friction >= 0.0),
        ("density", m.density, m.density > 0.0),
    ];
    for (name, v, ok) in fields {
        if !(v.is_finite() && ok) {
            return Err(format!("material.{name} = {v} is out of range (finite, >= 0; stiffness and density > 0)"));
        }
    }
    if m.density != density {
        return Err(format!("material.density = {} differs from the packing's density = {density}", m.density));
    }
    Ok(())
}
