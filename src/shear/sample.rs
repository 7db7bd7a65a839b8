//! The sample a shear run starts from when no packing file is given: the paper's
//! preparation ([`crate::compression::generate()`]: Voronoi lattice grains, elongation, spreading,
//! the agitation when `agitation` > 0, isotropic compression by four walls with μ = 0 to the confining pressure), with the
//! shear run's grains, geometry, seed, material and pressure.

use super::config::ShearConfig;
use crate::compression::{Agitation, CompressParams, generate};
use crate::params::Material;
use crate::sample::{LooseParams, Orientation, Packing, TessellationParams, box_aspect_note};

/// Generate and compress the sample described by `config`.
pub fn generate_for(config: &ShearConfig, progress: bool) -> Result<Packing, String> {
    let orientation: Orientation = config.orientation.parse().map_err(|e| format!("orientation: {e}"))?;
    let lp = LooseParams {
        tessellation: TessellationParams {
            n_grains: config.particles,
            width_d: config.width,
            height_d: config.height,
            mean_diameter: config.diameter,
            seed: config.seed,
            ..TessellationParams::default()
        },
        aspect: config.aspect,
        orientation,
        spread: config.spread,
    };
    let ratio = config.width / config.height;
    if let Some(note) = box_aspect_note(config.particles, ratio, config.aspect, orientation) {
        eprintln!("{note}");
    }
    let material = Material { density: config.density, ..config.material() };
    let cp = CompressParams {
        pressure: config.pressure,
        material,
        threads: config.threads,
        progress,
        agitation: (config.agitation > 0.0).then(|| Agitation::to(config.agitation)),
        hold_rotations: config.hold_rotations,
        affine_approach: config.affine_approach,
        ..CompressParams::default()
    };
    let t0 = std::time::Instant::now();
    let g = generate(&lp, &cp).map_err(|e| format!("sample generation: {e}"))?;
    if progress {
        eprintln!(
            "sample: {} grains compressed to p = {:.3e} N/m in {:.1} s, void ratio {:.4}",
            g.packing.grains.len(),
            config.pressure,
            t0.elapsed().as_secs_f64(),
            g.void_ratio()
        );
    }
    Ok(g.packing)
}
