//! Geometry kernel: convex polygons and the overlap of two of them.
//!
//! Everything here is pure (no ECS), in f64, and never panics or returns NaN for
//! finite input.

mod clip;
mod crossing;
mod discovery;
mod overlap;
mod polygon;
mod separation;

pub use clip::{STACK_VERTICES, overlap_convex_shifted, overlap_convex_within};
pub use crossing::{Crossings, Discovery, MAX_CROSSING_VERTICES, overlap_from_crossings};
pub use discovery::{BoundingCircle, discover, discover_within};
pub use overlap::{Overlap, OverlapKind, overlap_convex};
pub use polygon::{
    MassProperties, Polygon, PolygonError, is_convex_ccw, mass_properties, polygon_area, polygon_centroid, rectangle,
    regular_polygon,
};
pub use separation::separation_lower_bound;
