//! Per-layer profiles of a sheared packing: `n` horizontal layers between two heights (the
//! shear cell passes the wall layers' current centroid lines, so the layers follow the walls)
//! and, per layer, the kinematics and the structure of the grains whose centroid lies in it.
//!
//! Per layer `k` (grains `g` with centroid in the layer, `N_k` of them):
//! * `v_x` = mean of `v_x,g`, m/s; `spin` = mean of `ω_g`, rad/s (counter-clockwise positive);
//! * `temperature` = `½ ⟨|v_g − v̄_k|²⟩`, m²/s² (the velocity fluctuation about the layer's
//!   mean velocity `v̄_k`, per grain, both components);
//! * `void_ratio` = `L Δy / A_s,k − 1` with `A_s,k` the **exact** area of all grains (wall
//!   grains included: they are solid) inside the strip ([`strip_area`]), `Δy` the layer
//!   thickness, `L` the period;
//! * `coordination` = mean `C_p` (contacts) of the layer's free grains, the layer's `C_m`;
//! * fabric: the mean of `F^p` over the layer's grains, its major direction `theta_fabric`
//!   (degrees in [0°, 180°)) and anisotropy `(F_1 − F_2)/(F_1 + F_2)` of its principal values;
//! * orientation: the mean of the grains' orientation tensors `J^p` (second moment of area
//!   about the centroid, major axis = long axis; [`super::anisotropy::orientation_tensor`]),
//!   its major direction `theta_orientation` and anisotropy `(J_1 − J_2)/(J_1 + J_2)`.
//!
//! Empty layers report zeros (and `grains = 0`).

use glam::DVec2;

use super::localisation::Layers;
use super::tensor2::Tensor2;

/// One grain's data for the profiles.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LayerGrain {
    /// Centroid height, m.
    pub y: f64,
    /// Velocity, m/s.
    pub velocity: DVec2,
    /// Angular velocity, rad/s.
    pub spin: f64,
    /// Contacts `C_p`.
    pub contacts: f64,
    /// Fabric `F^p` (unit branch directions).
    pub fabric: Tensor2,
    /// Orientation tensor `J^p`, any consistent unit (only directions and ratios are used).
    pub orientation: Tensor2,
}

/// The profile values of one layer (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LayerSample {
    /// Relative height of the layer centre.
    pub y_rel: f64,
    /// Free grains in the layer.
    pub grains: usize,
    /// Mean v_x, m/s.
    pub v_x: f64,
    /// Granular temperature ½⟨|v − v̄|²⟩, m²/s².
    pub temperature: f64,
    /// Mean angular velocity, rad/s.
    pub spin: f64,
    /// Void ratio of the strip.
    pub void_ratio: f64,
    /// Mean contacts per grain.
    pub coordination: f64,
    /// Major direction of the mean fabric, degrees.
    pub theta_fabric: f64,
    /// `(F_1 − F_2)/(F_1 + F_2)`.
    pub fabric_anisotropy: f64,
    /// Major (long-axis) direction of the mean orientation tensor, degrees.
    pub theta_orientation: f64,
    /// `(J_1 − J_2)/(J_1 + J_2)`.
    pub orientation_anisotropy: f64,
}

/// Area of the convex polygon `v` (m, counter-clockwise) between heights `y0 < y1`, m²:
/// the polygon clipped by the two horizontal lines (Sutherland–Hodgman), by the shoelace
/// formula.
pub fn strip_area(v: &[DVec2], y0: f64, y1: f64) -> f64 {
    strip_area_with(v, y0, y1, &mut [Vec::new(), Vec::new()])
}

/// [`strip_area`] with the clipped polygons in `scratch` (reused between calls; the same
/// operations, so the same bits).
pub fn strip_area_with(v: &[DVec2], y0: f64, y1: f64, scratch: &mut [Vec<DVec2>; 2]) -> f64 {
    fn clip(poly: &[DVec2], inside: impl Fn(DVec2) -> bool, cut: f64, out: &mut Vec<DVec2>) {
        out.clear();
        for k in 0..poly.len() {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            let (ia, ib) = (inside(a), inside(b));
            if ia {
                out.push(a);
            }
            if ia != ib {
                let t = (cut - a.y) / (b.y - a.y);
                out.push(a + (b - a) * t);
            }
        }
    }
    let [lower, both] = scratch;
    clip(v, |p: DVec2| p.y >= y0, y0, lower);
    clip(lower, |p: DVec2| p.y <= y1, y1, both);
    let n = both.len();
    if n < 3 {
        return 0.0;
    }
    0.5 * (0..n).map(|k| both[k].perp_dot(both[(k + 1) % n])).sum::<f64>()
}

fn anisotropy(t: &Tensor2) -> f64 {
    let (a, b) = t.eigenvalues();
    if a + b != 0.0 { (a - b) / (a + b) } else { 0.0 }
}

/// The profiles of `grains` (free grains) over `layers`, with `solid[k]` the grain area
/// inside layer `k` (m², e.g. summed [`strip_area`]) and `width` the period `L` (m).
pub fn layer_profiles(layers: &Layers, width: f64, grains: &[LayerGrain], solid: &[f64]) -> Vec<LayerSample> {
    let n = layers.n;
    let mut members: Vec<Vec<&LayerGrain>> = vec![Vec::new(); n];
    for g in grains {
        if let Some(k) = layers.layer_of(g.y) {
            members[k].push(g);
        }
    }
    let dy = layers.height() / n as f64;
    (0..n)
        .map(|k| {
            let m = &members[k];
            let a_s = solid.get(k).copied().unwrap_or(0.0);
            let mut s = LayerSample {
                y_rel: layers.centre_rel(k),
                grains: m.len(),
                void_ratio: if a_s > 0.0 { width * dy / a_s - 1.0 } else { 0.0 },
                ..LayerSample::default()
            };
            if m.is_empty() {
                return s;
            }
            let c = m.len() as f64;
            let v_mean = m.iter().map(|g| g.velocity).sum::<DVec2>() / c;
            s.v_x = v_mean.x;
            s.temperature = 0.5 * m.iter().map(|g| (g.velocity - v_mean).length_squared()).sum::<f64>() / c;
            s.spin = m.iter().map(|g| g.spin).sum::<f64>() / c;
            s.coordination = m.iter().map(|g| g.contacts).sum::<f64>() / c;
            let f = Tensor2::mean(m.iter().map(|g| &g.fabric));
            let j = Tensor2::mean(m.iter().map(|g| &g.orientation));
            s.theta_fabric = f.major_direction_deg();
            s.fabric_anisotropy = anisotropy(&f);
            s.theta_orientation = j.major_direction_deg();
            s.orientation_anisotropy = anisotropy(&j);
            s
        })
        .collect()
}
