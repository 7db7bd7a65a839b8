//! A small 2×2 tensor (f64): trace, deviator, quotient, eigenvalues and principal directions.
//!
//! Used for the fabric (dimensionless, or m² for the raw fabric), inertia (kg·m²) and stress
//! (N/m) tensors.
//!
//! ## Angle convention
//! A principal direction is the angle of an eigenvector with the +x axis, measured
//! counter-clockwise, in **degrees**, folded into **[0°, 180°)** (an eigenvector has no sign,
//! so θ and θ + 180° are the same axis). The *major* direction belongs to the larger
//! eigenvalue, the *minor* direction (always major + 90°, folded) to the smaller.
//!
//! ## Non-symmetric tensors
//! The stress `σ_ij = (1/V) Σ l_i f_j` is not symmetric when contacts carry friction (or the
//! packing is not in equilibrium). Eigenvalues and principal directions are always those of
//! the **symmetric part** `(T + Tᵀ)/2`, which is real-diagonalisable with orthogonal axes;
//! the antisymmetric part (a net torque density) has no principal axes and is ignored there.
//! Components, trace, deviator and quotient use the tensor as stored.
//!
//! When the symmetric part is isotropic (equal eigenvalues) every direction is principal;
//! the directions returned are then 0° (major) and 90° (minor).

use glam::DVec2;
use std::ops::{Add, AddAssign, Div, Mul, Sub};

/// Fold an axis angle (degrees) into [0°, 180°). Exact for multiples of 180°, never returns
/// 180.0 (round-off just below 180° wraps to 0°), and maps −0.0 to 0.0.
pub fn fold_axis_deg(deg: f64) -> f64 {
    let t = deg.rem_euclid(180.0);
    if t >= 180.0 { 0.0 } else { t + 0.0 }
}

/// Fold a direction angle (degrees) into [0°, 360°), with the same guards as [`fold_axis_deg`].
pub fn fold_direction_deg(deg: f64) -> f64 {
    let t = deg.rem_euclid(360.0);
    if t >= 360.0 { 0.0 } else { t + 0.0 }
}

/// Angle of a vector with +x, counter-clockwise, degrees in [0°, 360°). Zero for the zero vector.
pub fn direction_deg(v: DVec2) -> f64 {
    fold_direction_deg(v.y.atan2(v.x).to_degrees())
}

/// A general (not necessarily symmetric) 2×2 tensor `T_ij`, row `i`, column `j`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tensor2 {
    /// `T_xx`.
    pub xx: f64,
    /// `T_xy`.
    pub xy: f64,
    /// `T_yx`.
    pub yx: f64,
    /// `T_yy`.
    pub yy: f64,
}

impl Tensor2 {
    /// The zero tensor.
    pub const ZERO: Tensor2 = Tensor2 { xx: 0.0, xy: 0.0, yx: 0.0, yy: 0.0 };
    /// The identity `δ_ij`.
    pub const IDENTITY: Tensor2 = Tensor2 { xx: 1.0, xy: 0.0, yx: 0.0, yy: 1.0 };

    /// A tensor from its four components.
    pub const fn new(xx: f64, xy: f64, yx: f64, yy: f64) -> Self {
        Self { xx, xy, yx, yy }
    }

    /// A symmetric tensor (`T_yx = T_xy`).
    pub const fn symmetric(xx: f64, xy: f64, yy: f64) -> Self {
        Self { xx, xy, yx: xy, yy }
    }

    /// A symmetric tensor from `[T_xx, T_xy, T_yy]` (the layout of
    /// [`crate::geometry::MassProperties::inertia_tensor`]).
    pub const fn from_sym_array(a: [f64; 3]) -> Self {
        Self::symmetric(a[0], a[1], a[2])
    }

    /// `diag(a, b)`.
    pub const fn diagonal(a: f64, b: f64) -> Self {
        Self::symmetric(a, 0.0, b)
    }

    /// The dyadic product `a_i b_j`.
    pub fn outer(a: DVec2, b: DVec2) -> Self {
        Self { xx: a.x * b.x, xy: a.x * b.y, yx: a.y * b.x, yy: a.y * b.y }
    }

    /// `[T_xx, T_xy, T_yx, T_yy]`.
    pub fn to_array(&self) -> [f64; 4] {
        [self.xx, self.xy, self.yx, self.yy]
    }

    /// The transpose `T_ji`.
    pub fn transpose(&self) -> Self {
        Self { xx: self.xx, xy: self.yx, yx: self.xy, yy: self.yy }
    }

    /// The symmetric part `(T + Tᵀ)/2`.
    pub fn symmetric_part(&self) -> Self {
        let s = 0.5 * (self.xy + self.yx);
        Self { xx: self.xx, xy: s, yx: s, yy: self.yy }
    }

    /// The antisymmetric off-diagonal component `(T_xy − T_yx)/2`.
    pub fn antisymmetric_component(&self) -> f64 {
        0.5 * (self.xy - self.yx)
    }

    /// Whether `|T_xy − T_yx| ≤ tol · max|T_ij|` (and so also for the zero tensor).
    pub fn is_symmetric(&self, tol: f64) -> bool {
        (self.xy - self.yx).abs() <= tol * self.max_abs()
    }

    /// Largest absolute component.
    pub fn max_abs(&self) -> f64 {
        self.xx.abs().max(self.xy.abs()).max(self.yx.abs()).max(self.yy.abs())
    }

    /// Trace `T_xx + T_yy` (for the fabric: the number of contacts, or the coordination).
    pub fn trace(&self) -> f64 {
        self.xx + self.yy
    }

    /// The paper's deviatoric component `T_yy − T_xx` (not the deviatoric tensor).
    pub fn deviator(&self) -> f64 {
        self.yy - self.xx
    }

    /// The paper's quotient `T_xx / T_yy` (IEEE division: ±∞ or NaN when `T_yy = 0`).
    pub fn quotient(&self) -> f64 {
        self.xx / self.yy
    }

    /// Determinant.
    pub fn determinant(&self) -> f64 {
        self.xx * self.yy - self.xy * self.yx
    }

    /// Eigenvalues of the symmetric part, `(major, minor)` with `major ≥ minor`.
    pub fn eigenvalues(&self) -> (f64, f64) {
        let s = self.symmetric_part();
        let mean = 0.5 * (s.xx + s.yy);
        let r = (0.5 * (s.xx - s.yy)).hypot(s.xy);
        (mean + r, mean - r)
    }

    /// Ratio of the principal values `major / minor` of the symmetric part.
    pub fn principal_ratio(&self) -> f64 {
        let (a, b) = self.eigenvalues();
        a / b
    }

    /// Major principal direction (eigenvector of the larger eigenvalue of the symmetric part),
    /// degrees in [0°, 180°) counter-clockwise from +x: `θ = ½ atan2(2 S_xy, S_xx − S_yy)`.
    pub fn major_direction_deg(&self) -> f64 {
        let s = self.symmetric_part();
        fold_axis_deg(0.5 * (2.0 * s.xy).atan2(s.xx - s.yy).to_degrees())
    }

    /// Minor principal direction (eigenvector of the smaller eigenvalue), degrees in [0°, 180°):
    /// the major direction + 90°.
    pub fn minor_direction_deg(&self) -> f64 {
        fold_axis_deg(self.major_direction_deg() + 90.0)
    }

    /// Unit eigenvector of the major principal direction (symmetric part), with `y ≥ 0`.
    pub fn major_axis(&self) -> DVec2 {
        DVec2::from_angle(self.major_direction_deg().to_radians())
    }

    /// The tensor rotated by `angle` (rad, counter-clockwise): `R T Rᵀ`. Rotating a body-frame
    /// tensor by the grain's angle gives its world-frame components.
    pub fn rotated(&self, angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        // R T
        let a = Self {
            xx: c * self.xx - s * self.yx,
            xy: c * self.xy - s * self.yy,
            yx: s * self.xx + c * self.yx,
            yy: s * self.xy + c * self.yy,
        };
        // (R T) Rᵀ
        Self { xx: a.xx * c - a.xy * s, xy: a.xx * s + a.xy * c, yx: a.yx * c - a.yy * s, yy: a.yx * s + a.yy * c }
    }

    /// `T / trace` (trace unity); the zero tensor when the trace is zero.
    pub fn normalised_by_trace(&self) -> Self {
        let t = self.trace();
        if t == 0.0 { Self::ZERO } else { *self / t }
    }

    /// Arithmetic mean of the tensors, summed in the given order; the zero tensor for none.
    pub fn mean<'a>(tensors: impl IntoIterator<Item = &'a Tensor2>) -> Self {
        let (mut sum, mut n) = (Self::ZERO, 0usize);
        for t in tensors {
            sum += *t;
            n += 1;
        }
        if n == 0 { Self::ZERO } else { sum / n as f64 }
    }
}

impl Add for Tensor2 {
    type Output = Tensor2;
    fn add(self, o: Tensor2) -> Tensor2 {
        Tensor2 { xx: self.xx + o.xx, xy: self.xy + o.xy, yx: self.yx + o.yx, yy: self.yy + o.yy }
    }
}

impl AddAssign for Tensor2 {
    fn add_assign(&mut self, o: Tensor2) {
        *self = *self + o;
    }
}

impl Sub for Tensor2 {
    type Output = Tensor2;
    fn sub(self, o: Tensor2) -> Tensor2 {
        Tensor2 { xx: self.xx - o.xx, xy: self.xy - o.xy, yx: self.yx - o.yx, yy: self.yy - o.yy }
    }
}

impl Mul<f64> for Tensor2 {
    type Output = Tensor2;
    fn mul(self, k: f64) -> Tensor2 {
        Tensor2 { xx: self.xx * k, xy: self.xy * k, yx: self.yx * k, yy: self.yy * k }
    }
}

impl Div<f64> for Tensor2 {
    type Output = Tensor2;
    fn div(self, k: f64) -> Tensor2 {
        Tensor2 { xx: self.xx / k, xy: self.xy / k, yx: self.yx / k, yy: self.yy / k }
    }
}
