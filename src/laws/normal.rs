//! Normal elastic laws: the paper's area law and a linear spring on penetration depth.

use super::NormalLaw;
use crate::components::ContactGeometry;
use crate::params::Material;

/// The paper's law: `f_n = k_n δ` with `δ = a/|S|` (overlap area over contact-line length).
#[derive(Clone, Copy, Debug, Default)]
pub struct AreaNormal;

impl NormalLaw for AreaNormal {
    #[inline]
    fn normal_force(&self, g: &ContactGeometry, m: &Material) -> f64 {
        m.normal_stiffness * g.depth
    }
    fn name(&self) -> &'static str {
        "area"
    }
}

// ANCHOR: linear_depth
/// Linear spring on the penetration depth: `f_n = k_n h`, where `h` is the extent of the
/// overlap polygon along the normal (the depth a sphere-like code would use).
#[derive(Clone, Copy, Debug, Default)]
pub struct LinearDepthNormal;

impl NormalLaw for LinearDepthNormal {
    #[inline]
    fn normal_force(&self, g: &ContactGeometry, m: &Material) -> f64 {
        m.normal_stiffness * g.penetration
    }
    fn uses_penetration(&self) -> bool {
        true
    }
    fn name(&self) -> &'static str {
        "linear_depth"
    }
}
// ANCHOR_END: linear_depth
