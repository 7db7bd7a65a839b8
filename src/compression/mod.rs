//! The isotropic compression of a loose sample to a target pressure — step 4 of the sample
//! pipeline of the reference study (Peña et al. 2007, "Generation of samples"; steps 1–3,
//! pure geometry, are in [`crate::sample`]) — and [`generate()`](generate::generate), the whole pipeline.
//!
//! * [`agitate`](mod@agitate): the optional granular gas before the compression, which makes the grains change
//!   neighbours;
//! * [`run`]: the compression: four walls of a [`WallBox`](crate::experiment::WallBox),
//!   each a stress servo at `p`, μ = 0, damped; one [`Stage`](crate::experiment::Stage)
//!   until the stop criterion;
//! * [`damping`]: the box-wide damping of the wall servos and the affine damping of the
//!   grains;
//! * [`params`]: its parameters, stop criterion and errors;
//! * [`generate`](mod@generate): tessellate, elongate, spread, agitate (optionally), compress; the [`Packing`](crate::sample::Packing)
//!   with its [`Preparation`](crate::sample::Preparation) record.

pub mod agitate;
pub mod damping;
pub mod generate;
pub mod params;
pub mod run;

pub use agitate::{Agitated, Agitation, agitate};
pub use damping::{AffineDamping, CompressionServo, WallDamping, affine_damping};
pub use generate::{GenerateError, Generated, generate};
pub use params::{CompressError, CompressParams, StopCriterion};
pub use run::{Compressed, WALL_GAP, compress, compression_simulation, elastic_energy};
