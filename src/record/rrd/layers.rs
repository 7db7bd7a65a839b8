//! The archetypes of one frame, and the static styles of the recording.
//!
//! Draw order (higher on top): outlines 10, force chains 20, fabric axes 30; the rose 10 over
//! its isotropic reference 5. Radii: outlines and fabric axes in UI points (constant on
//! screen), force chains in scene units (m, proportional to the force).

use glam::DVec2;
use rerun::components::{Color, LineStrip2D, Radius};
use rerun::datatypes::Vec2D;
use rerun::{LineStrips2D, RecordingStream, RecordingStreamResult, SeriesLines};

use super::{RrdOptions, SeriesLine};
use crate::measure::{GrainMicro, PolarDistributions};
use crate::record::colour;
use crate::record::frame::Frame;
use crate::record::{ColourBy, ForceFilter};

/// Display coordinates: `[x, −y]` as f32 (2D views draw +y downwards).
fn p(v: DVec2) -> Vec2D {
    Vec2D([v.x as f32, -v.y as f32])
}

fn closed(points: &[DVec2]) -> LineStrip2D {
    let mut s: Vec<Vec2D> = Vec::with_capacity(points.len() + 1);
    s.extend(points.iter().map(|v| p(*v)));
    if let Some(first) = points.first() {
        s.push(p(*first));
    }
    LineStrip2D(s)
}

fn rgba(c: [u8; 4]) -> Color {
    Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])
}

/// Colour of the fabric axes: the paper draws them black on white; Rerun's 2D views are dark
/// (and 0.36's Rust blueprint API cannot set a view's background), so they are bright green.
const FABRIC: [u8; 4] = [70, 230, 110, 255];

/// Colours of the series, in the order of [`RrdOptions::series`] (repeated beyond eight).
const SERIES_COLOURS: [[u8; 4]; 8] = [
    [31, 119, 180, 255],
    [44, 160, 44, 255],
    [148, 103, 189, 255],
    [214, 39, 40, 255],
    [255, 127, 14, 255],
    [23, 190, 207, 255],
    [140, 86, 75, 255],
    [127, 127, 127, 255],
];

/// Static data: the series styles and the rose's isotropic reference.
pub fn log_static(stream: &RecordingStream, series: &[SeriesLine]) -> RecordingStreamResult<()> {
    for (line, c) in series.iter().zip(SERIES_COLOURS.iter().cycle()) {
        let style = SeriesLines::new().with_names([line.label.as_str()]).with_colors([rgba(*c)]).with_widths([1.5]);
        stream.log_static(line.path.as_str(), &style)?;
    }
    let circle: Vec<DVec2> = (0..120).map(|k| DVec2::from_angle(k as f64 * std::f64::consts::TAU / 120.0)).collect();
    let reference = LineStrips2D::new([closed(&circle)])
        .with_colors([rgba([160, 160, 160, 255])])
        .with_radii([Radius::new_ui_points(0.75)])
        .with_draw_order(5.0);
    stream.log_static("rose/isotropic", &reference)
}

/// The colour of free grain `k` of the frame.
fn grain_colour(frame: &Frame, k: usize, opts: &RrdOptions, v_max: f64, orientation: Option<f64>) -> [u8; 4] {
    let g = &frame.grains[k];
    match opts.colour {
        ColourBy::Rotation => colour::diverging((g.rotation / opts.rotation_scale).tanh()),
        ColourBy::Velocity => colour::sequential(g.velocity.length() / v_max),
        ColourBy::Coordination => colour::palette(g.contacts),
        ColourBy::Orientation => orientation.map_or(colour::WALL, colour::cyclic_axis),
    }
}

/// Log one frame: outlines, force chains, fabric axes, the rose.
pub fn log_frame(
    stream: &RecordingStream,
    frame: &Frame,
    opts: &RrdOptions,
    scale: Option<(f64, f64)>,
    micro: Option<&GrainMicro>,
    polar: Option<&PolarDistributions>,
) -> RecordingStreamResult<()> {
    // Per-grain micro results by frame index (both sorted by id: a merge walk).
    let mut micro_of: Vec<Option<usize>> = vec![None; frame.grains.len()];
    if let Some(m) = micro {
        let mut r = 0;
        for (k, g) in frame.grains.iter().enumerate() {
            while r < m.id.len() && m.id[r].0 < g.id {
                r += 1;
            }
            if r < m.id.len() && m.id[r].0 == g.id {
                micro_of[k] = Some(r);
            }
        }
    }
    let v_max = frame.grains.iter().filter(|g| !g.wall).map(|g| g.velocity.length()).fold(f64::MIN_POSITIVE, f64::max);

    let (mut free, mut free_colours, mut walls) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..frame.grains.len() {
        let strip = closed(frame.outline(k));
        if frame.grains[k].wall {
            walls.push(strip);
        } else {
            let theta = micro_of[k].and_then(|r| micro.map(|m| m.orientation_deg[r]));
            free.push(strip);
            free_colours.push(rgba(grain_colour(frame, k, opts, v_max, theta)));
        }
    }
    let outline = Radius::new_ui_points(0.6);
    stream.log(
        "cell/grains",
        &LineStrips2D::new(free).with_colors(free_colours).with_radii([outline]).with_draw_order(10.0),
    )?;
    stream.log(
        "cell/walls",
        &LineStrips2D::new(walls).with_colors([rgba(colour::WALL)]).with_radii([outline]).with_draw_order(10.0),
    )?;

    // Force chains.
    let mean = frame.mean_normal_force();
    let (f_ref, d) = scale.unwrap_or((mean.max(f64::MIN_POSITIVE), 1e-3));
    let (mut segments, mut radii, mut colours) = (Vec::new(), Vec::new(), Vec::new());
    for c in &frame.contacts {
        if opts.forces == ForceFilter::AboveMean && c.normal <= mean {
            continue;
        }
        let f = c.normal.max(0.0);
        segments.push(LineStrip2D(vec![p(c.a), p(c.b)]));
        radii.push(Radius::new_scene_units((opts.force_radius * d * f / f_ref) as f32));
        colours.push(rgba(colour::hot(f / (4.0 * f_ref))));
    }
    stream.log(
        "cell/forces",
        &LineStrips2D::new(segments).with_radii(radii).with_colors(colours).with_draw_order(20.0),
    )?;

    // Fabric major axes of the free grains with at least two contacts; half-length
    // ½ d_p (λ₁ − λ₂)/(λ₁ + λ₂): a grain with an isotropic contact fabric draws nothing.
    if let Some(m) = micro {
        let mut axes = Vec::new();
        for (k, g) in frame.grains.iter().enumerate() {
            let Some(r) = micro_of[k] else { continue };
            let f = &m.fabric[r];
            if f.contacts < 2 {
                continue;
            }
            let (l1, l2) = f.tensor.eigenvalues();
            let anisotropy = if l1 + l2 > 0.0 { ((l1 - l2) / (l1 + l2)).abs() } else { 0.0 };
            let half = 0.5 * g.diameter * anisotropy * f.tensor.major_axis();
            axes.push(LineStrip2D(vec![p(g.position - half), p(g.position + half)]));
        }
        stream.log(
            "cell/fabric",
            &LineStrips2D::new(axes)
                .with_colors([rgba(FABRIC)])
                .with_radii([Radius::new_ui_points(1.0)])
                .with_draw_order(30.0),
        )?;
    }

    // The rose: r(θ) = density × 360° (1 for an isotropic distribution), bin centres.
    if let Some(pd) = polar {
        let h = &pd.branch;
        if h.total() > 0.0 {
            let span = h.range.span_deg();
            let pts: Vec<DVec2> = h
                .centres_deg()
                .iter()
                .zip(h.density())
                .map(|(t, rho)| rho * span * DVec2::from_angle(t.to_radians()))
                .collect();
            stream.log(
                "rose/branch",
                &LineStrips2D::new([closed(&pts)])
                    .with_colors([rgba([31, 119, 180, 255])])
                    .with_radii([Radius::new_ui_points(1.5)])
                    .with_draw_order(10.0),
            )?;
        }
    }
    Ok(())
}
