//! A small SVG writer for packings: panels side by side, one polygon per grain.
//!
//! Each grain is filled by the direction of its major axis ([`super::grain_shape`]):
//! hue = 2θ, so θ and θ + π get the same colour (0° red, 45° yellow-green, 90° cyan,
//! 135° violet), with the saturation given by the elongation (a nearly isotropic grain is
//! pale). The box is drawn as a thin outline. Coordinates: 1 px = `scale` m⁻¹, y up.

use super::packing_file::Packing;
use super::shape_stats::grain_shape;

/// Margin around and between panels, px.
const MARGIN: f64 = 12.0;
/// Height of a panel's title line, px.
const TITLE: f64 = 22.0;

/// SVG text with the given packings side by side, each scaled so that all panels share
/// one scale and the widest row is `width_px` wide; `(packing, title)` pairs.
pub fn packings_svg(panels: &[(&Packing, &str)], width_px: f64) -> String {
    let total_w: f64 = panels.iter().map(|(p, _)| p.domain.width).sum();
    let max_h = panels.iter().map(|(p, _)| p.domain.height).fold(0.0, f64::max);
    let n = panels.len().max(1) as f64;
    let scale = (width_px - MARGIN * (n + 1.0)) / total_w.max(f64::MIN_POSITIVE);
    let height_px = max_h * scale + TITLE + 2.0 * MARGIN;
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width_px:.0}\" height=\"{height_px:.0}\" \
         viewBox=\"0 0 {width_px:.0} {height_px:.0}\" font-family=\"sans-serif\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    let mut x0 = MARGIN;
    for (p, title) in panels {
        let (w, h) = (p.domain.width * scale, p.domain.height * scale);
        let y0 = TITLE + MARGIN + (max_h * scale - h);
        s += &format!("<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"14\">{}</text>\n", x0, TITLE, escape(title));
        s += "<g stroke=\"#333\" stroke-width=\"0.4\">\n";
        for g in &p.grains {
            let shape = grain_shape(&g.vertices);
            let hue = (2.0 * shape.major_axis_angle).to_degrees();
            let sat = (100.0 * (1.0 - 1.0 / shape.aspect_ratio.max(1.0)) * 1.6).clamp(8.0, 90.0);
            let pts: Vec<String> =
                g.vertices.iter().map(|v| format!("{:.1},{:.1}", x0 + v.x * scale, y0 + h - v.y * scale)).collect();
            s += &format!("<polygon points=\"{}\" fill=\"hsl({hue:.0},{sat:.0}%,62%)\"/>\n", pts.join(" "));
        }
        s += "</g>\n";
        s += &format!(
            "<rect x=\"{x0:.1}\" y=\"{y0:.1}\" width=\"{w:.1}\" height=\"{h:.1}\" fill=\"none\" \
             stroke=\"black\" stroke-width=\"1\"/>\n"
        );
        x0 += w + MARGIN;
    }
    s += "</svg>\n";
    s
}

fn escape(t: &str) -> String {
    t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}
