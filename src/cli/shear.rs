//! `polydem shear`: options, the TOML config they override, and the run.

use clap::Args;
use std::path::PathBuf;

use super::Failure;
use crate::params::IntegratorKind;
use crate::sample::{Packing, PackingError};
use crate::shear::ShearConfig;
use crate::shear::checkpoint::ShearCheckpoint;
use crate::shear::config::GrainScale;
use crate::shear::run::{RunEnding, RunError, RunOutcome, ShearRun};

/// Options of `polydem shear`. Every option is also a key of the `--config` TOML file
/// (same name with `_` for `-`); an option given on the command line overrides the file.
#[derive(Args, Debug, Default)]
pub struct ShearArgs {
    /// Output directory (created): config.toml, series.csv, summary.json.
    #[arg(long)]
    pub out: PathBuf,
    /// TOML file with any of the keys below.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Start from this packing file (from `polydem generate`) instead of generating one.
    #[arg(long)]
    pub packing: Option<PathBuf>,
    /// Number of grains [default 1500].
    #[arg(long)]
    pub particles: Option<usize>,
    /// Cell width in mean diameters [default 50].
    #[arg(long)]
    pub width: Option<f64>,
    /// Cell height in mean diameters [default 30].
    #[arg(long)]
    pub height: Option<f64>,
    /// Grain aspect ratio λ ≥ 1 [default 1.0].
    #[arg(long)]
    pub aspect: Option<f64>,
    /// Initial orientation [default iso].
    #[arg(long, value_enum)]
    pub orientation: Option<crate::sample::Orientation>,
    /// Seed of the sample [default 1].
    #[arg(long)]
    pub seed: Option<u64>,
    /// Spread factor f of the loose state, > 1 [default 1.2; more for turned grains].
    #[arg(long)]
    pub spread: Option<f64>,
    /// Agitation before compression: rms displacement of a frictionless gas, in mean
    /// diameters [default 0: none].
    #[arg(long)]
    pub agitation: Option<f64>,
    /// Hold the grains' rotations while the compression's walls approach.
    #[arg(long)]
    pub hold_rotations: bool,
    /// Close the compression's loose box affinely up to a solid fraction of 0.6.
    #[arg(long)]
    pub affine_approach: bool,
    /// Relative wall velocity, m/s [default 0.4].
    #[arg(long)]
    pub velocity: Option<f64>,
    /// End strain γ [default 0.05: a few minutes; the paper's study runs to 35].
    #[arg(long)]
    pub strain: Option<f64>,
    /// Strain from which steady-state statistics are taken [default: half the end strain].
    #[arg(long)]
    pub steady_from: Option<f64>,
    /// Confining stress p, N/m [default 1.6e5, p/k_n = 1e-3].
    #[arg(long)]
    pub pressure: Option<f64>,
    /// Interparticle friction μ [default 0.5].
    #[arg(long)]
    pub friction: Option<f64>,
    /// Time step, s [default: t_c/50 of the stiffest pair].
    #[arg(long)]
    pub dt: Option<f64>,
    /// Integrator [default gear].
    #[arg(long, value_enum)]
    pub integrator: Option<IntegratorKind>,
    /// Worker threads, 0 = one per core [default 0].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Sampling interval in steps, 0 = about 500 samples [default 0].
    #[arg(long)]
    pub every: Option<u64>,
    /// Strain increment of the rotation profile and band width [default 1, the paper's].
    #[arg(long)]
    pub profile_increment: Option<f64>,
    /// Write the position and angle of this many free grains at every sample to tracks.csv
    /// [default 0: none].
    #[arg(long)]
    pub track: Option<usize>,
    /// Choose the tracked grains among those whose centroid lies between these heights when
    /// the tracks begin, as fractions of h between the wall layers (e.g. 0.4,0.8).
    #[arg(long, value_name = "LOW,HIGH", value_parser = parse_band)]
    pub track_band: Option<[f64; 2]>,
    /// Friction μ while the packing settles under the normal load before shear
    /// [default: the working --friction; 0 reproduces the older frictionless settle].
    #[arg(long)]
    pub settle_friction: Option<f64>,
    /// Settle with a fixed period instead of servoing it to σ_xx = p (the older preparation).
    #[arg(long)]
    pub no_settle_lateral: bool,
    /// Background damping ν_b, s⁻¹ [default 12, the paper's].
    #[arg(long)]
    pub background_damping: Option<f64>,
    /// Keep the energy balance and write OUT/energy.csv at every sample (tallied in every
    /// step inside the step's loops).
    #[arg(long)]
    pub energy: bool,
    /// Wall-clock minutes between checkpoints (OUT/checkpoint.cbor), fractions allowed;
    /// 0 = only at the end [default 10].
    #[arg(long, value_name = "MIN")]
    pub checkpoint_every: Option<f64>,
    /// Branch a new run from this checkpoint (a run's OUT/checkpoint.cbor, or its directory)
    /// instead of starting from a packing: the saved state with the options given here;
    /// only velocity, strain, steady-from, dt, friction, background-damping, threads, every,
    /// profile-increment, checkpoint-every and the recording options may differ.
    #[arg(long, value_name = "CHECKPOINT")]
    pub from: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Write into an --out directory that already holds a run (its files are replaced).
    #[arg(long)]
    pub overwrite: bool,
    /// Write a Rerun recording of the shear phase (open it with the viewer of the same
    /// version: `pip install rerun-sdk==0.36.3`, then `rerun FILE`).
    #[arg(long, value_name = "FILE")]
    pub rrd: Option<PathBuf>,
    /// Frame interval of --rrd and --vtk in steps, rounded to a multiple of --every
    /// [default 0: about 200 frames].
    #[arg(long, value_name = "N")]
    pub rrd_every: Option<u64>,
    /// Grain colour in the recording [default rotation].
    #[arg(long, value_enum)]
    pub rrd_colour: Option<crate::record::ColourBy>,
    /// Force chains in the recording [default all].
    #[arg(long, value_enum)]
    pub rrd_forces: Option<crate::record::ForceFilter>,
    /// Write ParaView files into this directory: a .vtp per frame and polydem.pvd.
    #[arg(long, value_name = "DIR")]
    pub vtk: Option<PathBuf>,
    /// Write the contact network and the grain state as Parquet files into OUT/snapshots/
    /// every N steps, rounded to a multiple of --every [default 0: none].
    #[arg(long, value_name = "N")]
    pub snapshots_every: Option<u64>,
}

/// The configuration: defaults, then the file, then the flags.
pub fn resolve(args: &ShearArgs) -> Result<ShearConfig, String> {
    let cfg = match &args.config {
        Some(path) => {
            let text = std::fs::read_to_string(path).map_err(|e| format!("--config {}: {e}", path.display()))?;
            ShearConfig::from_toml(&text).map_err(|e| format!("--config {}: {e}", path.display()))?
        }
        None => ShearConfig::default(),
    };
    resolve_onto(cfg, args)
}

/// `base` with the flags of `args` applied, validated.
pub fn resolve_onto(mut cfg: ShearConfig, args: &ShearArgs) -> Result<ShearConfig, String> {
    macro_rules! take {
        ($($f:ident),*) => { $( if let Some(v) = args.$f.clone() { cfg.$f = v; } )* };
    }
    take!(particles, width, height, aspect, seed, velocity, strain, pressure, friction, threads, every, agitation);
    take!(rrd_every, profile_increment, background_damping, checkpoint_every, track, snapshots_every);
    if let Some(o) = args.orientation {
        cfg.orientation = o.to_string();
    }
    if let Some(c) = args.rrd_colour {
        cfg.rrd_colour = c.name().to_string();
    }
    if let Some(f) = args.rrd_forces {
        cfg.rrd_forces = f.name().to_string();
    }
    if let Some(i) = args.integrator {
        cfg.integrator = i;
    }
    if args.energy {
        cfg.energy = true;
    }
    if args.no_settle_lateral {
        cfg.settle_lateral = false;
    }
    if args.hold_rotations {
        cfg.hold_rotations = true;
    }
    if args.affine_approach {
        cfg.affine_approach = true;
    }
    if args.spread.is_some() {
        cfg.spread = args.spread;
    }
    if args.track_band.is_some() {
        cfg.track_band = args.track_band;
    }
    if args.settle_friction.is_some() {
        cfg.settle_friction = args.settle_friction;
    }
    if args.rrd.is_some() {
        cfg.rrd = args.rrd.clone();
    }
    if args.vtk.is_some() {
        cfg.vtk = args.vtk.clone();
    }
    if args.strain.is_some() && args.steady_from.is_none() {
        cfg.steady_from = 0.5 * cfg.strain;
    }
    if let Some(s) = args.steady_from {
        cfg.steady_from = s;
    }
    if args.dt.is_some() {
        cfg.dt = args.dt;
    }
    if let Some(p) = &args.packing {
        cfg.packing = Some(p.clone());
    }
    cfg.validate().map_err(|e| e.to_string())?;
    Ok(cfg)
}

/// Run `polydem shear`: how it ended, or why it could not run.
pub fn run(args: ShearArgs) -> Result<RunEnding, Failure> {
    let mut run = match &args.from {
        Some(from) => branch(from, &args)?,
        None => open(resolve(&args).map_err(Failure::Input)?, &args)?,
    };
    crate::shear::run::install_interrupt_handler();
    finish(&mut run)
}

/// A new run of `cfg` (resolved) in `args.out`, ready to execute: the packing read or
/// generated, the output directory checked and locked, nothing run yet. What `polydem
/// shear` does before its first step (without installing its signal handler).
pub fn open(cfg: ShearConfig, args: &ShearArgs) -> Result<ShearRun, Failure> {
    // Nothing is created before the input is known to be good (but a sample is generated
    // only once the output directory is known to take it).
    let prepare = || {
        crate::shear::output::prepare_output(&args.out, args.overwrite, cfg.rrd.as_deref(), cfg.vtk.as_deref())
            .map_err(Failure::Input)
    };
    // One process at a time in a run directory, from before anything is written there.
    let mut held = None;
    let packing = match &cfg.packing {
        Some(path) => Packing::read(path).map_err(|e| match e {
            PackingError::Io { .. } => Failure::Input(format!("--packing {e}")),
            _ => Failure::Input(format!("--packing {}: {e}", path.display())),
        })?,
        None => {
            // Before minutes of compression; the generated sample is checked again below.
            cfg.check_physics(&GrainScale::estimate(&cfg)).map_err(|e| Failure::Input(e.to_string()))?;
            held = lock_out(&args.out)?;
            prepare()?;
            held = held.or(lock_out(&args.out)?);
            let p = crate::shear::sample::generate_for(&cfg, !args.quiet).map_err(Failure::Run)?;
            // Keep the generated sample: `--packing OUT/packing.json` skips the compression.
            p.write(args.out.join("packing.json")).map_err(|e| Failure::Run(e.to_string()))?;
            p
        }
    };
    let warnings = cfg.check_physics(&GrainScale::of_packing(&packing)).map_err(|e| Failure::Input(e.to_string()))?;
    held = held.or(lock_out(&args.out)?);
    prepare()?;
    held = held.or(lock_out(&args.out)?);
    for w in warnings {
        eprintln!("warning: {w}");
    }
    let run = ShearRun::new(&cfg, &packing, &args.out, !args.quiet).map_err(input_or_run)?;
    drop(held); // the run holds the lock now
    Ok(run)
}

/// `polydem shear --from CHECKPOINT`: the branch, ready to execute.
pub fn branch(from: &std::path::Path, args: &ShearArgs) -> Result<ShearRun, Failure> {
    if args.config.is_some() || args.packing.is_some() {
        return Err(Failure::Input(
            "--from takes the sample and configuration of the checkpoint; change options with flags, not --config or \
             --packing"
                .into(),
        ));
    }
    let saved = ShearCheckpoint::load(from).map_err(|e| Failure::Input(e.to_string()))?;
    let cfg = resolve_onto(saved.config.clone(), args).map_err(Failure::Input)?;
    branch_with(from, &saved, cfg, args)
}

/// The branch from `from` (its checkpoint `saved`, loaded) with the resolved configuration
/// `cfg` (the checkpoint's with the changes), in `args.out`: the physics checks, the output
/// directory checked and locked, nothing run yet.
pub fn branch_with(
    from: &std::path::Path,
    saved: &ShearCheckpoint,
    cfg: ShearConfig,
    args: &ShearArgs,
) -> Result<ShearRun, Failure> {
    let lightest = saved
        .sim
        .grains
        .iter()
        .filter(|g| g.wall.is_none())
        .map(|g| f64::from_bits(g.mass))
        .fold(f64::INFINITY, f64::min);
    let scale = GrainScale {
        diameter: saved.measures.geometry.mean_diameter,
        density: saved.config.density,
        lightest_mass: lightest,
        height: saved.measures.sample.height.max(saved.run.h0),
        estimated: false,
    };
    let warnings = cfg.check_physics(&scale).map_err(|e| Failure::Input(e.to_string()))?;
    let lock = lock_out(&args.out)?;
    crate::shear::output::prepare_output(&args.out, args.overwrite, cfg.rrd.as_deref(), cfg.vtk.as_deref())
        .map_err(Failure::Input)?;
    let _lock = lock.or(lock_out(&args.out)?);
    for w in warnings {
        eprintln!("warning: {w}");
    }
    ShearRun::branch(from, &cfg, &args.out, !args.quiet).map_err(input_or_run)
}

/// The lock of the output directory ([`crate::run_lock`]) if it is a directory (the output
/// checks create it or say why not; the lock is taken before and after them).
fn lock_out(out: &std::path::Path) -> Result<Option<crate::run_lock::RunLock>, Failure> {
    if !out.is_dir() {
        return Ok(None);
    }
    crate::run_lock::acquire(out).map(Some).map_err(|e| Failure::Input(e.to_string()))
}

/// Errors before the first step are the input's; later ones the run's.
pub fn input_or_run(e: RunError) -> Failure {
    match e {
        RunError::Io(..) | RunError::Record(_) => Failure::Run(e.to_string()),
        _ => Failure::Input(e.to_string()),
    }
}

/// Execute `run` and print its report.
pub fn finish(run: &mut ShearRun) -> Result<RunEnding, Failure> {
    let o = run.execute(&|_| false).map_err(|e| Failure::Run(e.to_string()))?;
    report(&o, &run.config, &run.out);
    Ok(o.ending)
}

/// Print what a run did (stdout).
pub fn report(o: &RunOutcome, cfg: &ShearConfig, out: &std::path::Path) {
    let f = o.steady_state.get("friction").copied();
    let e = o.steady_state.get("void_ratio").copied();
    println!(
        "{:?}: {} grains, {} shear steps (+{} settling) in {:.1} s, {:.2e} particle-steps/s",
        o.ending, o.grains, o.steps, o.settle_steps, o.wall_time, o.particle_steps_per_second
    );
    match (f, e) {
        (Some(f), Some(e)) if f.samples > 0 => {
            let pm =
                |x: f64| if x.is_finite() { format!(" ± {x:.4}") } else { " (too few samples for an error)".into() };
            println!(
                "steady state (γ ≥ {}, {} samples): F_s/F_n = {:.4}{}, e = {:.4}{}",
                cfg.steady_from,
                f.samples,
                f.mean,
                pm(f.error),
                e.mean,
                pm(e.error)
            );
        }
        _ => println!("steady state (γ ≥ {}): no sample in the window yet", cfg.steady_from),
    }
    match o.ending {
        RunEnding::Interrupted => {
            println!("stopped by a signal; the checkpoint is written: `polydem resume {}` continues", out.display())
        }
        RunEnding::Failed => println!("stopped by the blow-up guard; the last good checkpoint is kept"),
        RunEnding::Completed => {}
    }
    println!("outputs in {}", out.display());
    for r in &o.recording {
        println!(
            "recording {}: {} frames, {:.2} MB; {:.1} ms/frame in the recorder system, {:.2} s closing",
            r.path,
            r.frames,
            r.bytes as f64 / 1e6,
            1e3 * r.seconds_per_frame(),
            r.finish_seconds,
        );
    }
}

/// `LOW,HIGH` as two numbers (their range is checked with the configuration).
fn parse_band(s: &str) -> Result<[f64; 2], String> {
    let (low, high) = s.split_once(',').unwrap_or((s, ""));
    match (low.trim().parse(), high.trim().parse()) {
        (Ok(low), Ok(high)) => Ok([low, high]),
        _ => Err(format!("'{s}' is not two numbers LOW,HIGH")),
    }
}
