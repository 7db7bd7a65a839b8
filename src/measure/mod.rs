//! Measurements: pure functions on tensors, histograms and profiles, and the systems that
//! apply them to the world every N steps, writing resources (never doing I/O).
//!
//! * [`energy`]: the energy balance (wall work, stored and dissipated energy, residual);
//! * [`stress`]: the Rothenburg–Selvadurai stress tensor `σ_ij = (1/V) Σ_c l_i f_j`, N/m
//!   (compression positive); [`contacts`]: contact counts and coordination;
//! * micro-mechanics: [`tensor2`] (2×2 tensors, principal directions in degrees),
//!   [`anisotropy`] (deviators, quotients, the orientation tensor and their sign convention),
//!   [`fabric`], [`inertia`], [`polar`] and [`histogram`] (distributions with bin edges),
//!   [`localisation`] (layer profiles, shear-band width), [`layers`] (per-layer kinematics
//!   and structure), [`rotation_stats`], [`memory`] (contacts between tessellation neighbours), and the ECS side in [`systems`]
//!   ([`MicroMeasurePlugin`]).

pub mod anisotropy;
pub mod contacts;
pub mod energy;
pub mod fabric;
pub mod histogram;
pub mod inertia;
pub mod layers;
pub mod localisation;
pub mod memory;
pub mod polar;
pub mod rotation_stats;
pub mod stress;
pub mod systems;
pub mod tensor2;

pub use anisotropy::{Anisotropy, orientation_tensor};
pub use contacts::{Coordination, coordination};
pub use fabric::{GrainContacts, GrainFabric, MeanFabric, grain_fabric, grain_fabric_raw, mean_fabric};
pub use histogram::{Histogram, HistogramAverage, average_density};
pub use inertia::{MeanInertia, ShapeMoments, grain_inertia, grain_orientation_deg, long_axis_deg, polygon_inertia};
pub use localisation::{BandWidth, Layers, RotationProfile, band_width, band_width_rel};
pub use memory::{MemoryShare, TessellationNeighbours, memory_share, memory_share_by_height};
pub use polar::{AngleRange, PolarAverage, PolarHistogram};
pub use rotation_stats::{RotationSummary, rotation_pdf, rotation_summary};
pub use stress::{ContactStress, contact_stress};
pub use systems::{
    GrainMicro, LayerRotation, MeasureEvery, MicroMeasurePlugin, MicroTensors, PolarDistributions,
    RotationDistribution, RotationReference, ShearStrain, measure_due,
};
pub use tensor2::{Tensor2, fold_axis_deg};
