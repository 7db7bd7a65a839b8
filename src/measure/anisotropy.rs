//! Scalar measures of the anisotropy of a 2×2 tensor, as the paper's Figs. 9 and 10 plot
//! them, and the grains' orientation tensor.
//!
//! For a tensor `T` (fabric, inertia, orientation):
//! * **deviator** `T_yy − T_xx` (the paper's "deviatoric component", same units as `T`);
//! * **normalised deviator** `(T_yy − T_xx)/tr T` (dimensionless; for the fabric this is
//!   the deviator of `F/C_m`, for the inertia that of `I/tr I`), so that shapes and grain
//!   sizes compare;
//! * **quotient** `T_xx/T_yy` (the paper's text, §3.3);
//! * **principal quotient** `T_M/T_m` (major over minor principal value of the symmetric
//!   part; the caption of the paper's Fig. 10, "quotient of the principal components").
//!   In steady shear with the principal axes near 45° the component quotient is ≈ 1
//!   whatever the anisotropy; the principal quotient is not.
//!
//! ## The orientation tensor and the sign convention of the inertia figures
//! The paper calls θ^p "the major principal direction of the inertia tensor" and says it
//! lies along the grain's largest dimension. For `i_ij = ∫ρ(δ_ij x² − x_i x_j) dA` the long
//! axis belongs to the *smallest* eigenvalue, so the paper's wording fits the second-moment
//! ("orientation") tensor `J_ij = ∫ρ x_i x_j dA = tr(i) δ_ij − i_ij`, whose *major* axis is the
//! long axis ([`orientation_tensor`]). The two give opposite deviators and inverse
//! quotients: `J_yy − J_xx = −(i_yy − i_xx)`, `J_xx/J_yy = i_yy/i_xx`, equal traces and equal
//! principal quotients (`J_M/J_m = i_M/i_m`).
//!
//! Convention of the outputs: `inertia_*` columns are of the mechanical tensor `I`
//! (grains lying along x: `I_yy − I_xx > 0`, `I_xx/I_yy < 1`); `orientation_*` columns are of
//! `J` (grains lying along x: `J_yy − J_xx < 0`, `J_xx/J_yy = λ²` for rectangles of aspect λ).
//! Which of the two the paper's Figs. 9b and 10b show cannot be read from its text; compare
//! the sign with `orientation_*` if the paper's H sample starts with a negative inertia
//! deviator, with `inertia_*` otherwise. The principal quotient is the same for both.

use super::tensor2::Tensor2;

/// Anisotropy measures of one tensor (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Anisotropy {
    /// `T_yy − T_xx`, units of `T`.
    pub deviator: f64,
    /// `(T_yy − T_xx)/tr T`; 0 for a zero trace.
    pub normalised_deviator: f64,
    /// `T_xx/T_yy` (IEEE division).
    pub quotient: f64,
    /// `T_M/T_m` of the symmetric part (IEEE division).
    pub principal_quotient: f64,
    /// Major principal direction, degrees in [0°, 180°).
    pub major_deg: f64,
}

impl Anisotropy {
    /// The measures of `t`.
    pub fn of(t: &Tensor2) -> Self {
        let tr = t.trace();
        Self {
            deviator: t.deviator(),
            normalised_deviator: if tr != 0.0 { t.deviator() / tr } else { 0.0 },
            quotient: t.quotient(),
            principal_quotient: t.principal_ratio(),
            major_deg: t.major_direction_deg(),
        }
    }
}

/// The second-moment (orientation) tensor `J = tr(i) δ − i` of an inertia tensor `i`
/// (kg·m²): major axis along the long dimension of the grains (module docs).
pub fn orientation_tensor(inertia: &Tensor2) -> Tensor2 {
    Tensor2::IDENTITY * inertia.trace() - *inertia
}
