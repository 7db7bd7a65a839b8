//! `polydem generate`: build and compress a sample, write a packing file.
//!
//! ```text
//! polydem generate --particles 1500 --aspect 2.3 --orientation H --seed 1 --out h.json
//! ```
//!
//! Pipeline and defaults: [`crate::compression::generate()`] (loose sample, compression with
//! four walls and μ = 0, then μ restored in the stored material). Progress goes to stderr
//! (about every 10 s), the summary to stdout.

use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;

use super::{number_above, number_in};
use crate::compression::{Agitation, CompressError, CompressParams, StopCriterion, generate};
use crate::params::Material;
use crate::sample::loose::{LooseParams, box_aspect_note};
use crate::sample::tessellation::TessellationParams;
use crate::sample::{Orientation, shape_summary, svg};

/// Options of `polydem generate` (units in brackets).
#[derive(Args, Debug, Clone)]
pub struct GenerateArgs {
    /// Number of grains N (one per square lattice cell; N must factor as nx × ny close to
    /// width/height, pre-compensated for the elongation: see `sample::loose`, "Box aspect").
    #[arg(long, default_value_t = 1500, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    pub particles: u64,
    /// Width of the box in mean diameters, after elongation (only the ratio width/height is
    /// used; the box ends as close to it as the factor pairs of N allow).
    #[arg(long, allow_negative_numbers = true, default_value_t = 50.0, value_parser = number_above(0.0, 1e6, ""))]
    pub width: f64,
    /// Height of the box in mean diameters, after elongation.
    #[arg(long, allow_negative_numbers = true, default_value_t = 30.0, value_parser = number_above(0.0, 1e6, ""))]
    pub height: f64,
    /// Aspect ratio λ of the stretch (1 = isotropic; the paper's elongated grains: 2.3).
    #[arg(long, allow_negative_numbers = true, value_name = "λ", default_value_t = 1.0, value_parser = number_in(1.0, 10.0, ""))]
    pub aspect: f64,
    /// Orientation of the long axes: iso, H (along x), V (along y), HR / VR (H / V, then
    /// each grain rotated randomly), isoR (iso, each grain rotated randomly).
    #[arg(long, value_enum, default_value_t = Orientation::Iso)]
    pub orientation: Orientation,
    /// Seed of the random lattice sites (and rotations).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Spread factor f of the loose state (centroids × f; > 1) [default 1.2, or 1.1 × the
    /// smallest overlap-free factor for randomly turned grains].
    #[arg(long, allow_negative_numbers = true, value_name = "f", value_parser = number_above(1.0, 20.0, ""))]
    pub spread: Option<f64>,
    /// Agitation before compression: the rms displacement, in mean diameters, of a
    /// frictionless granular gas with rotations held, so the grains change neighbours
    /// [default: none, the paper's preparation].
    #[arg(long, allow_negative_numbers = true, value_name = "d", value_parser = number_above(0.0, 1000.0, ""))]
    pub agitation: Option<f64>,
    /// Hold the grains' rotations while the walls approach (until the packing jams), so H and
    /// V grains keep their alignment through a compression from a loose, mixed state.
    #[arg(long)]
    pub hold_rotations: bool,
    /// Close the loose box affinely at the strain rate v_w/(f d), the grains carried along,
    /// up to a solid fraction of 0.6; the walls then sweep on as usual (for large spreads:
    /// randomly turned grains) [default: the walls sweep from the start].
    #[arg(long)]
    pub affine_approach: bool,
    /// Target confining pressure p [N/m] (2D stress; default p/k_n = 1e-3).
    #[arg(long, allow_negative_numbers = true, default_value_t = 1.6e5, value_parser = number_above(0.0, 8e6, " N/m"))]
    pub pressure: f64,
    /// Mean area-equivalent grain diameter d \[m\].
    #[arg(long, allow_negative_numbers = true, default_value_t = 1e-3, value_parser = number_above(0.0, 1.0, " m"))]
    pub diameter: f64,
    /// Interparticle friction μ stored for the experiment (the compression uses 0).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.5, value_parser = number_in(0.0, 10.0, ""))]
    pub friction: f64,
    /// Give up after this many time steps.
    #[arg(long, default_value_t = 3_000_000, value_parser = clap::value_parser!(u64).range(1000..))]
    pub max_steps: u64,
    /// Worker threads (0 = one per core); the result does not depend on it.
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u64).range(0..=1024))]
    pub threads: u64,
    /// Output packing file (JSON).
    #[arg(long)]
    pub out: PathBuf,
    /// Also draw the packing as an SVG picture.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
}

/// The lattice `(nx, ny)` for `args`, or the error text (too few grains, or N that does not
/// fit the shape): [`crate::sample::check_lattice`], for the box after elongation.
pub fn check_lattice(a: &GenerateArgs) -> Result<(usize, usize), String> {
    let n = a.particles as usize;
    crate::sample::check_lattice(n, a.width / a.height, a.aspect, a.orientation)
        .map_err(|e| format!("--particles {n}: {e}"))
}

/// Run `polydem generate`.
pub fn run(a: &GenerateArgs) -> ExitCode {
    // SIGINT, SIGTERM, SIGHUP stop the compression at its next check, nothing written (exit 3).
    crate::shear::run::install_interrupt_handler();
    let g = match make(a) {
        Ok(g) => g,
        Err(GenerateFailure { message, exit }) => {
            eprintln!("error: {message}");
            return ExitCode::from(exit);
        }
    };
    if let Err(e) = g.packing.write(&a.out) {
        eprintln!("error: --out: {e}");
        return ExitCode::from(1);
    }
    if let Some(path) = &a.svg {
        let title = format!("{} λ = {} seed {}", a.orientation, a.aspect, a.seed);
        if let Err(e) = std::fs::write(path, svg::packings_svg(&[(&g.packing, title.as_str())], 900.0)) {
            eprintln!("error: --svg {}: {e}", path.display());
            return ExitCode::from(1);
        }
    }
    let p = g.packing.preparation.as_ref().expect("generate records the preparation");
    let c = &g.coordination;
    let rel = p.wall_pressures.map(|q| q / a.pressure);
    println!("wrote {} ({} grains)", a.out.display(), g.packing.grains.len());
    println!(
        "box {:.4} × {:.4} mm, void ratio e = {:.4}, spread factor {:.3}",
        g.packing.domain.width * 1e3,
        g.packing.domain.height * 1e3,
        p.void_ratio,
        p.spread
    );
    if let (Some(d), Some(steps)) = (p.agitation, p.agitation_steps) {
        println!("agitation: a frictionless gas (rotations held) for {steps} steps, rms displacement {d:.3} d");
    }
    if let Some(m) = p.tessellation_memory {
        println!(
            "tessellation memory: {m:.4} of the grain–grain contacts join tessellation neighbours (e = {:.4})",
            p.void_ratio
        );
    }
    println!(
        "wall pressure / p: left {:.4} right {:.4} bottom {:.4} top {:.4}; stress / p: xx {:.4} yy {:.4} xy {:.4}",
        rel[0],
        rel[1],
        rel[2],
        rel[3],
        p.stress[0] / a.pressure,
        p.stress[3] / a.pressure,
        p.stress[1] / a.pressure
    );
    println!(
        "coordination z = {:.3} (wall contacts included), {:.3} without {} rattlers (< 2 contacts)",
        c.mean, c.mean_without_rattlers, c.rattlers
    );
    let shape = shape_summary(g.packing.grains.iter().map(|r| r.vertices.as_slice()));
    println!("grain aspect ratio: {}", shape.aspect_ratio);
    println!(
        "major axes: mean {:.2}° (order {:.3}); aspect ratio of the summed second moments {:.4}",
        shape.orientation.angle.to_degrees(),
        shape.orientation.order,
        shape.ensemble.aspect_ratio
    );
    println!(
        "{} steps (dt = {:.3e} s), settling from step {}; wall time {:.1} s",
        p.steps,
        p.dt,
        g.compressed.settling_from,
        g.compressed.wall_time + g.loose_time + g.agitated.map_or(0.0, |a| a.wall_time)
    );
    let k = &g.compressed;
    match k.relaxed_from {
        Some(step) => println!(
            "frictional relaxation (μ = {}) from step {step}: the frictionless packing held the pressures but not \
             the kinetic criterion; end E_kin/(N p d²) {:.2e}, elastic {:.2e}",
            a.friction, k.kinetic, k.elastic
        ),
        None => println!("end E_kin/(N p d²) {:.2e}, elastic {:.2e} (frictionless to the end)", k.kinetic, k.elastic),
    }
    ExitCode::SUCCESS
}

/// Why [`make`] made no sample: the message and the exit code of `polydem generate`.
#[derive(Debug)]
pub struct GenerateFailure {
    /// What went wrong.
    pub message: String,
    /// 2 for bad options, 3 when a stop request ended the compression, 1 otherwise.
    pub exit: u8,
}

/// The sample of `a` (loose sample, compression), as `polydem generate` makes it before it
/// writes anything; `a.out` and `a.svg` are not used.
pub fn make(a: &GenerateArgs) -> Result<crate::compression::Generated, GenerateFailure> {
    let bad = |message: String| GenerateFailure { message, exit: crate::signals::EXIT_BAD_INPUT };
    if !a.orientation.stretches() && a.aspect != 1.0 {
        return Err(bad(format!(
            "--aspect {} needs --orientation H, V, HR or VR ({} grains are not stretched)",
            a.aspect, a.orientation
        )));
    }
    check_lattice(a).map_err(bad)?;
    if let Some(note) = box_aspect_note(a.particles as usize, a.width / a.height, a.aspect, a.orientation) {
        eprintln!("{note}");
    }
    let lp = LooseParams {
        tessellation: TessellationParams {
            n_grains: a.particles as usize,
            width_d: a.width,
            height_d: a.height,
            mean_diameter: a.diameter,
            seed: a.seed,
            ..TessellationParams::default()
        },
        aspect: a.aspect,
        orientation: a.orientation,
        spread: a.spread,
    };
    let cp = CompressParams {
        pressure: a.pressure,
        material: Material { friction: a.friction, ..Material::default() },
        threads: a.threads as usize,
        stop: StopCriterion { max_steps: a.max_steps, ..StopCriterion::default() },
        progress: !a.quiet,
        agitation: a.agitation.map(Agitation::to),
        hold_rotations: a.hold_rotations,
        affine_approach: a.affine_approach,
        ..CompressParams::default()
    };
    generate(&lp, &cp).map_err(|e| {
        let interrupted = matches!(e, crate::compression::GenerateError::Compress(CompressError::Interrupted { .. }));
        let exit = if interrupted { crate::signals::EXIT_INTERRUPTED } else { crate::signals::EXIT_RUN_ERROR };
        GenerateFailure { message: e.to_string(), exit }
    })
}
