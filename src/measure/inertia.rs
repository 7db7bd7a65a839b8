//! Grain inertia tensors `i_ij = ∫ρ(δ_ij x_k x_k − x_i x_j) dA` (kg·m²) in the world frame,
//! their mean over grains, and a grain's orientation θ^p.
//!
//! ## Which axis is the orientation θ^p
//! The paper defines θ^p as "the major principal direction of the inertia tensor" and, later,
//! describes that axis as "oriented in the largest dimension of the particles". For the
//! tensor as defined, those two readings disagree: the moment of inertia is *smallest* about
//! the long axis (a 2×1 rectangle along x has `i_xx = ρ w h³/12 < i_yy = ρ h w³/12`). The
//! physical meaning is kept: **θ^p is the direction of the grain's longest dimension**, the
//! eigenvector of the *smallest* eigenvalue of `i_ij` ([`long_axis_deg`]); a rectangle lying
//! along x has θ^p = 0°. Equivalently it is the major axis of the second-moment tensor
//! `J_ij = ∫ρ x_i x_j dA = tr(i) δ_ij − i_ij`, which has the same eigenvectors with the
//! order of the eigenvalues reversed.
//!
//! The same convention is used for the direction θ_I of the mean tensor `I_ij` (its long
//! axis). This is also what the paper's numbers require: it reports θ_I → ≈160° for sheared
//! elongated grains, i.e. long axes 20° off the shear direction; the other eigenvector
//! would put them at ≈70°, nearly across the flow.
//!
//! Components, the deviator `I_yy − I_xx` and the quotient `I_xx/I_yy` are those of `i_ij`
//! itself: grains lying along x have `I_xx < I_yy`.

use glam::DVec2;

use super::tensor2::{Tensor2, fold_axis_deg};
use crate::geometry::{Polygon, mass_properties};

/// Inertia tensor of a uniform polygon (vertices in any frame, counter-clockwise, m) of
/// areal density `rho` (kg/m²), about its own centroid, in the frame of the vertices, kg·m².
pub fn polygon_inertia(vertices: &[DVec2], rho: f64) -> Tensor2 {
    Tensor2::from_sym_array(mass_properties(vertices, rho).inertia_tensor)
}

/// A body-frame tensor expressed in the world frame of a grain turned by `angle`
/// (rad, counter-clockwise): `i_world = R(angle) i_body R(angle)ᵀ`.
pub fn world_inertia(body: &Tensor2, angle: f64) -> Tensor2 {
    body.rotated(angle)
}

/// What a grain's inertia tensor and orientation need of its body-frame shape, formed once
/// per shape (a shape does not change while a grain moves): its area, its inertia tensor at
/// unit density and that tensor's long axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeMoments {
    /// Area, m².
    pub area: f64,
    /// The body-frame tensor at unit areal density, `[i_xx, i_xy, i_yy]` (m⁴, i.e. kg·m² per
    /// kg/m²), as [`mass_properties`] forms it.
    pub unit_tensor: [f64; 3],
    /// [`long_axis_deg`] of the body-frame tensor, degrees in [0°, 180°).
    pub long_axis_deg: f64,
}

impl ShapeMoments {
    /// The moments of a body-frame shape.
    pub fn of(shape: &Polygon) -> Self {
        let unit = mass_properties(&shape.vertices, 1.0);
        let long_axis_deg = long_axis_deg(&Tensor2::from_sym_array(unit.inertia_tensor));
        Self { area: unit.area, unit_tensor: unit.inertia_tensor, long_axis_deg }
    }

    /// The world-frame inertia tensor of a grain of this shape, of `mass` (kg, uniform density
    /// `mass / area`) turned by `angle` (rad), kg·m². The products are those
    /// [`mass_properties`] forms at that density (a sign or a factor 1 changes no bit).
    pub fn inertia(&self, angle: f64, mass: f64) -> Tensor2 {
        let rho = if self.area > 0.0 { mass / self.area } else { 0.0 };
        world_inertia(&Tensor2::from_sym_array(self.unit_tensor.map(|u| rho * u)), angle)
    }

    /// θ^p of a grain of this shape turned by `angle` (rad): the body tensor's long axis plus
    /// the rotation, degrees in [0°, 180°).
    pub fn orientation_deg(&self, angle: f64) -> f64 {
        fold_axis_deg(self.long_axis_deg + angle.to_degrees())
    }
}

/// World-frame inertia tensor of a grain from its body-frame shape, its angle (rad) and its
/// mass (kg): the density is `mass / area`, uniform. kg·m².
pub fn grain_inertia(shape: &Polygon, angle: f64, mass: f64) -> Tensor2 {
    ShapeMoments::of(shape).inertia(angle, mass)
}

/// The direction of a grain's longest dimension: the eigenvector of the **smallest**
/// eigenvalue of its inertia tensor, degrees in [0°, 180°) counter-clockwise from +x (see the
/// module docs). For an isotropic tensor (a regular polygon has no long axis) the value is
/// meaningless: 90° when exactly isotropic, otherwise set by round-off.
pub fn long_axis_deg(inertia: &Tensor2) -> f64 {
    inertia.minor_direction_deg()
}

/// θ^p of a grain from its body-frame shape and angle (rad): [`long_axis_deg`] of the
/// body tensor plus the rotation, degrees in [0°, 180°). Avoids the round-off of
/// rotating first, so a rectangle along x at angle `a` gives exactly `a` folded.
pub fn grain_orientation_deg(shape: &Polygon, angle: f64) -> f64 {
    ShapeMoments::of(shape).orientation_deg(angle)
}

/// Mean inertia over grains `I_ij = (1/N_p) Σ_p i^p_ij`, kg·m², and its long axis θ_I.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MeanInertia {
    /// `I_ij`, kg·m².
    pub tensor: Tensor2,
    /// θ_I: the long axis of `I_ij` (eigenvector of its smaller eigenvalue), degrees in [0°, 180°).
    pub theta_deg: f64,
    /// Number of grains `N_p`.
    pub grains: usize,
}

impl MeanInertia {
    /// The mean of per-grain world-frame tensors, summed in the given order.
    pub fn from_grains(per_grain: &[Tensor2]) -> Self {
        let tensor = Tensor2::mean(per_grain);
        Self { tensor, theta_deg: long_axis_deg(&tensor), grains: per_grain.len() }
    }
}
