//! Samples: their geometry (no ECS, no simulation) and their file format.
//!
//! Pipeline of the reference study (Peña et al. 2007, "Generation of samples"):
//!
//! 1. [`tessellate`]: Voronoi tessellation of a jittered square lattice, one grain per
//!    lattice cell, periodic in x (and optionally y) or clipped to the box;
//! 2. [`apply_orientation`]: area-preserving stretch to aspect ratio λ along x (H) or y (V),
//!    and for HR / VR a uniform random rotation of each grain about its centroid;
//! 3. [`spread`]: centroids multiplied by a constant (very loose state; at least
//!    [`rotation_safe_spread`] after random rotations);
//! 4. isotropic compression by four rigid walls to the target pressure with μ = 0, then μ
//!    restored for the experiment: a simulation, in [`crate::compression`].
//!
//! [`crate::compression::generate()`] runs the whole pipeline and returns the [`Packing`] with its
//! [`Preparation`] record; [`loose`] runs steps 1–3 with the defaults of the study (and the choice of the spread
//! factor).
//!
//! [`shape_stats`] measures what came out (aspect ratio and orientation from the second
//! moments of area) and [`packing_file`] stores a sample as versioned JSON.
//! All randomness comes from the seeded, self-contained [`rng::Rng`] so a seed gives the
//! same sample bit for bit on every platform and crate version.
//!
//! Units: lengths m, areas m², areal density kg/m², angles rad.

pub mod adjacency;
pub mod elongation;
mod exact_json;
pub mod loose;
pub mod packing_file;
pub mod preparation;
pub mod rng;
pub mod shape_stats;
pub mod svg;
pub mod tessellation;

pub use adjacency::tessellation_neighbours;
pub use elongation::{
    Orientation, ParseOrientationError, apply_orientation, rotate_about_centroid, rotate_randomly,
    rotation_safe_spread, spread, stretch,
};
pub use loose::{
    LooseError, LooseParams, LooseSample, MIN_GRAINS, box_aspect_note, check_lattice, lattice_aspect, lattice_misfit,
    loose_sample, nearest_counts, overlap_free_spread,
};
pub use packing_file::{FORMAT, GrainProblem, GrainRecord, Packing, PackingError, VERSION};
pub use preparation::Preparation;
pub use rng::{Rng, SplitMix64};
pub use shape_stats::{
    AxialMean, GrainShape, ShapeSummary, Summary, axial_mean, grain_shape, second_moments, shape_from_moments,
    shape_summary, summary,
};
pub use tessellation::{
    Domain, Tessellation, TessellationError, TessellationParams, lattice_shape, lattice_sites, lattice_spacing,
    tessellate, voronoi_cells,
};
