//! The lateral stress servo of the settling phase: the period `L` of the cell follows
//! `σ_xx = p`, as the top wall follows `σ_yy = p`, so shear starts from the isotropic state
//! the sample was compressed to.
//!
//! Why. A sample compressed between four walls is made periodic by joining its left and
//! right faces. The grains that touched the side walls do not fit each other across the
//! seam (their outer boundaries are arbitrary cut-outs of the tessellation, meeting the
//! wall at isolated points), so at the box width the seam carries almost no load and the
//! packing relaxes laterally: σ_xx/σ_yy at the start of shear was 0.69 (iso), 0.42 (H) and
//! 0.59 (V) after a frictionless settle under the vertical load alone. Closing the seam
//! takes a lateral strain of the order of the wall overlap over `L` (≈ 1e-4), small against
//! the elastic strain `p/k_n ≈ 1e-3` of the packing, so adjusting `L` restores σ_xx = p
//! without rearranging the packing.
//!
//! How. Every `interval` steps of the settle, `σ_xx` (Rothenburg–Selvadurai, from
//! [`super::measure::MacroSample`]) is compared with `p` and the cell is stretched
//! affinely in x by the factor `1 + g (σ_xx − p)/k_n` (all grains, wall members included;
//! `L`, the imposed `F_n = p L` and [`ShearGeometry::width`] with it). `g` (dimensionless,
//! [`SERVO_GAIN`]) is small against the ratio of the packing's lateral modulus to `k_n`
//! (of order 1), so the servo is overdamped over the sound crossing time of the cell.
//! The positions are moved between steps; the next detection sees the new period.

use crate::prelude::*;

use super::measure::ShearGeometry;

/// Gain `g` of the servo (dimensionless): the lateral strain applied per adjustment is
/// `g (σ_xx − p)/k_n`.
pub const SERVO_GAIN: f64 = 0.1;

/// Stretch the periodic cell affinely in x by `factor` about its left edge: every grain's
/// x (wall members included), the period, the imposed normal force `F_n = p L` of the top
/// wall and [`ShearGeometry::width`]. Returns the new period, m.
pub fn stretch_period(world: &mut World, factor: f64, pressure: f64) -> f64 {
    let mut params = world.resource_mut::<SimParams>();
    let Some(px) = params.periodic_x.as_mut() else { return 0.0 };
    let x_min = px.x_min;
    px.width *= factor;
    let width = px.width;
    let mut q = world.query_filtered::<&mut Position, With<ParticleId>>();
    for mut x in q.iter_mut(world) {
        x.0.x = x_min + (x.0.x - x_min) * factor;
    }
    let (top, normal_force) = {
        let mut g = world.resource_mut::<ShearGeometry>();
        g.width = width;
        g.normal_force = pressure * width;
        (g.top, g.normal_force)
    };
    if let Some(mut w) = world.get_mut::<Wall>(top) {
        w.y = AxisControl::Force(-normal_force);
    }
    width
}

/// The stretch factor of one adjustment for a measured `sigma_xx` (N/m), target `pressure`
/// (N/m) and normal stiffness `k_n` (N/m).
pub fn servo_factor(sigma_xx: f64, pressure: f64, k_n: f64) -> f64 {
    if sigma_xx.is_finite() { 1.0 + SERVO_GAIN * (sigma_xx - pressure) / k_n } else { 1.0 }
}
