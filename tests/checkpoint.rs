//! Checkpoints of the shear run, against the run that never stopped (the reference is the
//! straight run's own files, compared byte for byte; wall times excepted):
//! * stopped while shearing, or while settling, and resumed: every output file identical;
//! * a finished run extended to a larger strain: identical to the run made to that strain;
//! * a branch with unchanged options: its series continues the straight run's exactly;
//! * the end state as a packing file reads back and builds a shear cell;
//! * a damaged or missing checkpoint is refused by name;
//! * the blow-up guard stops a run at the sample after a grain is kicked to 1 km/s and keeps
//!   the last good checkpoint.

use crate::common::summary_less_wall_time;
use polydem::sample::Packing;
use polydem::shear::checkpoint::{FILE_NAME, Phase, ShearCheckpoint};
use polydem::shear::resume::{ResumeOptions, change_time_step};
use polydem::shear::run::{RunEnding, ShearRun};
use polydem::shear::{RunOutcome, ShearConfig, build_shear_cell, run_shear};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn tmp(name: &str) -> PathBuf {
    crate::common::scratch(&format!("checkpoint-{name}"))
}

fn packing() -> Packing {
    crate::common::shrunk_tessellation(200, 20.0, 10.0, 4, 0.9)
}

/// Fast dense flow of the small cell ([`crate::common::fast_small_shear`]), ten grains tracked.
fn config(strain: f64) -> ShearConfig {
    ShearConfig { track: 10, ..crate::common::fast_small_shear(strain) }
}

const STRAIN: f64 = 0.03;

/// The run that never stopped.
fn straight() -> &'static (RunOutcome, PathBuf) {
    static RUN: OnceLock<(RunOutcome, PathBuf)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tmp("straight");
        let o = run_shear(&config(STRAIN), &packing(), &dir, false).expect("run");
        assert_eq!(o.ending, RunEnding::Completed);
        (o, dir)
    })
}

const FILES: [&str; 10] = [
    "config.toml",
    "series.csv",
    "tracks.csv",
    "layers.csv",
    "profile.csv",
    "polar_branch.csv",
    "polar_orientation.csv",
    "rotation_pdf.csv",
    "packing_end.json",
    "summary.json",
];

fn assert_same_files(a: &Path, b: &Path) {
    for f in FILES {
        if f == "summary.json" {
            assert_eq!(summary_less_wall_time(a), summary_less_wall_time(b), "summary.json differs");
        } else {
            let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
            assert!(x == y, "{f} differs between {} and {}", a.display(), b.display());
        }
    }
}

fn stopped_then_resumed(name: &str, stop: &dyn Fn(&Phase) -> bool) -> PathBuf {
    let dir = tmp(name);
    let mut run = ShearRun::new(&config(STRAIN), &packing(), &dir, false).unwrap();
    let o = run.execute(&|r| stop(&r.stage)).unwrap();
    assert_eq!(o.ending, RunEnding::Interrupted);
    let saved = ShearCheckpoint::load(&dir).unwrap();
    assert!(stop(&saved.run.stage), "the checkpoint holds the stage of the stop: {:?}", saved.run.stage);
    let o = ShearRun::resume(&dir, &ResumeOptions::default(), false).unwrap().execute(&|_| false).unwrap();
    assert_eq!(o.ending, RunEnding::Completed);
    dir
}

#[test]
fn a_run_stopped_while_shearing_resumes_bit_for_bit() {
    let (o, reference) = straight();
    let half = o.steps / 2;
    let dir = stopped_then_resumed("shearing", &|s| matches!(s, Phase::Shearing { steps } if *steps >= half));
    assert_same_files(reference, &dir);
    assert!(o.samples.len() > 50, "{} samples", o.samples.len());
}

#[test]
fn a_run_stopped_while_settling_resumes_bit_for_bit() {
    let (_, reference) = straight();
    let dir = stopped_then_resumed("settling", &|s| matches!(s, Phase::Settling { steps } if *steps >= 500));
    assert_same_files(reference, &dir);
}

#[test]
fn a_finished_run_extended_equals_the_run_to_the_larger_strain() {
    let (_, reference) = straight();
    let dir = tmp("extended");
    let o = run_shear(&config(STRAIN / 2.0), &packing(), &dir, false).unwrap();
    assert_eq!(o.ending, RunEnding::Completed);
    // Resuming a completed run without a larger strain is refused.
    let e = ShearRun::resume(&dir, &ResumeOptions::default(), false).err().expect("refused");
    assert!(e.to_string().contains("completed"), "{e}");
    let options = ResumeOptions { strain: Some(STRAIN), ..ResumeOptions::default() };
    let o = ShearRun::resume(&dir, &options, false).unwrap().execute(&|_| false).unwrap();
    assert_eq!(o.ending, RunEnding::Completed);
    assert_same_files(reference, &dir);
}

/// A run stopped a third of the way through its shear phase (the source of the branches).
fn stopped_at_a_third(name: &str) -> PathBuf {
    let third = straight().0.steps / 3;
    let dir = tmp(name);
    let mut run = ShearRun::new(&config(STRAIN), &packing(), &dir, false).unwrap();
    run.execute(&|r| matches!(r.stage, Phase::Shearing { steps } if steps >= third)).unwrap();
    dir
}

#[test]
fn a_branch_with_unchanged_options_continues_the_series_exactly() {
    let (o, _) = straight();
    let dir = stopped_at_a_third("branch-source");
    let saved = ShearCheckpoint::load(&dir.join(FILE_NAME)).unwrap();
    let at = saved.run.samples.last().unwrap()[0];
    let branch_dir = tmp("branch");
    let b = ShearRun::branch(&dir.join(FILE_NAME), &config(STRAIN), &branch_dir, false)
        .unwrap()
        .execute(&|_| false)
        .unwrap();
    let later: Vec<_> = o.samples.iter().filter(|r| r[0] > at).collect();
    assert!(later.len() > 20);
    let n = later.len().min(b.samples.len()) - 1;
    for (k, (x, y)) in later.iter().zip(&b.samples).take(n).enumerate() {
        let (xb, yb): (Vec<u64>, Vec<u64>) =
            (x.iter().map(|v| v.to_bits()).collect(), y.iter().map(|v| v.to_bits()).collect());
        assert_eq!(xb, yb, "row {k} after the branch point (step {})", x[0]);
    }
    // A branch may not change what made the saved state.
    let mut other = config(STRAIN);
    other.pressure *= 2.0;
    let e = ShearRun::branch(&dir.join(FILE_NAME), &other, &tmp("branch-bad"), false).err().expect("refused");
    assert!(e.to_string().contains("pressure"), "{e}");
}

/// A branch stopped half-way and resumed ends where the branch that never stopped ends
/// (its steps count from the branch point, not from γ = 0), with the same files.
#[test]
fn a_branch_stopped_and_resumed_ends_at_its_strain_like_the_straight_branch() {
    let dir = stopped_at_a_third("branch-resume-source");
    let source = dir.join(FILE_NAME);
    let reference = tmp("branch-straight");
    let b = ShearRun::branch(&source, &config(STRAIN), &reference, false).unwrap().execute(&|_| false).unwrap();
    assert_eq!(b.ending, RunEnding::Completed);
    let resumed = tmp("branch-resumed");
    let half = b.steps / 2;
    let stopped = ShearRun::branch(&source, &config(STRAIN), &resumed, false)
        .unwrap()
        .execute(&|r| matches!(r.stage, Phase::Shearing { steps } if steps >= half))
        .unwrap();
    assert_eq!(stopped.ending, RunEnding::Interrupted);
    let r = ShearRun::resume(&resumed, &ResumeOptions::default(), false).unwrap().execute(&|_| false).unwrap();
    assert_eq!(r.ending, RunEnding::Completed);
    assert_eq!(r.steps, b.steps, "the resumed branch runs the straight branch's steps");
    // The last sample is the last step's (a step is about 0.5 % of this strain); counted
    // from γ = 0, the resumed branch would run a third further.
    let last = r.samples.last().unwrap()[2];
    assert!((last - STRAIN).abs() < 0.01 * STRAIN, "the resumed branch ends at γ = {last}, not at {STRAIN}");
    assert_same_files(&reference, &resumed);
}

#[test]
fn changing_the_time_step_rescales_the_gear_terms_exactly() {
    use polydem::prelude::*;
    let mut cell = build_shear_cell(&config(STRAIN), &packing()).unwrap();
    cell.sim.run(50);
    let before: Vec<GearHistory> = cell.sim.world.query::<&GearHistory>().iter(&cell.sim.world).cloned().collect();
    let dt = cell.sim.clock().dt;
    change_time_step(&mut cell, 0.5 * dt);
    let after: Vec<GearHistory> = cell.sim.world.query::<&GearHistory>().iter(&cell.sim.world).cloned().collect();
    assert_eq!(cell.sim.clock().dt, 0.5 * dt);
    // r_n = Δtⁿ/n! dⁿx/dtⁿ, n = 2…5: halving Δt divides r_n by 2ⁿ (exact in binary).
    for (b, a) in before.iter().zip(&after) {
        for k in 0..4 {
            let s = 0.5f64.powi(k as i32 + 2);
            assert_eq!(a.lin[k], b.lin[k] * s);
            assert_eq!(a.ang[k], b.ang[k] * s);
        }
    }
}

#[test]
fn the_end_state_is_a_packing_the_shear_cell_reads() {
    let (o, dir) = straight();
    let p = Packing::read(dir.join("packing_end.json")).expect("valid packing");
    assert_eq!(p.grains.len(), o.grains);
    let tagged = |t: &str| p.grains.iter().filter(|g| g.wall.as_deref() == Some(t)).count();
    assert!(tagged("top") >= 3 && tagged("bottom") >= 3, "{} top, {} bottom", tagged("top"), tagged("bottom"));
    assert_eq!(o.grains - tagged("top") - tagged("bottom"), o.free_grains);
    assert_eq!(p.domain.width.to_bits(), o.width.to_bits(), "the box width is the period");
    let cell = build_shear_cell(&config(STRAIN), &p).expect("a cell from the end state");
    assert_eq!(cell.geometry.width.to_bits(), o.width.to_bits());
}

#[test]
fn damaged_or_missing_checkpoints_are_refused_by_name() {
    let (_, dir) = straight();
    let bytes = std::fs::read(dir.join(FILE_NAME)).unwrap();
    let copy = tmp("damaged");
    std::fs::create_dir_all(&copy).unwrap();
    {
        let f = "config.toml";
        std::fs::copy(dir.join(f), copy.join(f)).unwrap();
    }
    std::fs::write(copy.join(FILE_NAME), &bytes[..bytes.len() / 2]).unwrap();
    let e = ShearRun::resume(&copy, &ResumeOptions::default(), false).err().expect("refused").to_string();
    assert!(e.contains(FILE_NAME) && e.contains("truncated"), "{e}");
    std::fs::write(copy.join(FILE_NAME), b"{\"not\": \"a checkpoint\"}").unwrap();
    let e = ShearRun::resume(&copy, &ResumeOptions::default(), false).err().expect("refused").to_string();
    assert!(e.contains("not a valid checkpoint"), "{e}");
    std::fs::remove_file(copy.join(FILE_NAME)).unwrap();
    let e = ShearRun::resume(&copy, &ResumeOptions::default(), false).err().expect("refused").to_string();
    assert!(e.contains("no checkpoint"), "{e}");
}

#[test]
fn the_blow_up_guard_stops_names_the_grain_and_keeps_the_last_good_checkpoint() {
    use polydem::prelude::*;
    let (o, _) = straight();
    let dir = tmp("blow-up");
    let half = o.steps / 2;
    let mut run = ShearRun::new(&config(STRAIN), &packing(), &dir, false).unwrap();
    run.execute(&|r| matches!(r.stage, Phase::Shearing { steps } if steps >= half)).unwrap();
    let good = std::fs::read(dir.join(FILE_NAME)).unwrap();
    // A grain kicked to 1 km/s, as a time step far too large would: the guard must stop the
    // run at the next sample and name that grain.
    let mut run = ShearRun::resume(&dir, &ResumeOptions::default(), false).unwrap();
    let world = &mut run.cell.sim.world;
    let mut q = world.query_filtered::<(&ParticleId, &mut Velocity), Without<WallMember>>();
    let (_, mut v) = q.iter_mut(world).next().unwrap();
    v.0 = DVec2::new(1000.0, 0.0);
    let kicked_at = run.cell.sim.clock().step;
    let out = run.execute(&|_| false).unwrap();
    assert_eq!(out.ending, RunEnding::Failed);
    let failure = out.failure.expect("a reason");
    // Stopped at the first sample after the kick (every 20 steps), naming grains and a cause.
    let step = kicked_at + 20;
    assert!(failure.starts_with(&format!("blow-up at step {step}: ")), "{failure}");
    assert!(failure.contains("grain") && failure.contains("Likely cause"), "{failure}");
    assert_eq!(std::fs::read(dir.join(FILE_NAME)).unwrap(), good, "the last good checkpoint is kept");
    let summary = summary_less_wall_time(&dir);
    assert_eq!(summary["ending"], "failed");
}

/// A long run resumes bit for bit too: a narrow cell (100 grains, 10 × 10 d, μ = 0.3, the
/// Slurm test's) sheared to γ = 8, where the walls pass the grains by several periods, so
/// contacts join grains whose image counts differ by 3 or more. The run made to γ = 3 and
/// extended to 8 equals the straight one. (The engine used to add the shift of a list's build
/// and the image difference as floats, not exact there: the extended run, its list built at
/// γ = 3, diverged from the straight one at γ ≈ 6.8. This test failed then.)
#[test]
fn a_long_run_with_walls_several_periods_on_resumes_bit_for_bit() {
    use polydem::compression::{CompressParams, generate};
    use polydem::sample::{LooseParams, Orientation, TessellationParams};
    // The packing of `polydem generate --particles 100 --width 10 --height 10 --seed 1`.
    let tessellation =
        TessellationParams { n_grains: 100, width_d: 10.0, height_d: 10.0, seed: 1, ..Default::default() };
    let lp = LooseParams { tessellation, aspect: 1.0, orientation: Orientation::Iso, spread: None };
    let packing = generate(&lp, &CompressParams { threads: 1, ..CompressParams::default() }).unwrap().packing;
    let long =
        ShearConfig { strain: 8.0, every: 200, steady_from: 2.0, profile_increment: 1.0, friction: 0.3, ..config(8.0) };
    let straight = tmp("long-straight");
    let o = run_shear(&long, &packing, &straight, false).unwrap();
    assert_eq!(o.ending, RunEnding::Completed);
    // The same run made to γ = 3, then extended to 8 (the list is built anew at γ = 3).
    let dir = tmp("long-resumed");
    let first = run_shear(&ShearConfig { strain: 3.0, ..long.clone() }, &packing, &dir, false).unwrap();
    assert_eq!(first.ending, RunEnding::Completed);
    let options = ResumeOptions { strain: Some(8.0), ..ResumeOptions::default() };
    let o = ShearRun::resume(&dir, &options, false).unwrap().execute(&|_| false).unwrap();
    assert_eq!(o.ending, RunEnding::Completed);
    for f in ["series.csv", "layers.csv", "packing_end.json"] {
        let (x, y) = (std::fs::read(straight.join(f)).unwrap(), std::fs::read(dir.join(f)).unwrap());
        assert!(x == y, "{f} differs between the straight and the extended run");
    }
}

#[test]
fn a_finished_run_extends_when_its_samples_are_offset_from_the_checks() {
    // The clock measures every `every` steps counted from the start of the simulation, the
    // shear stage checks every `every` steps counted from the start of shear, so the two grids
    // are offset by the settle's S steps. A completed run's last chunk is partial (D shear
    // steps); extending it, the first chunk is n = every − D mod every steps, and it holds no
    // measurement when n < S mod every. That case used to stop with an internal error (no
    // series row to take); it must go on, its rows in increasing steps (none repeated).
    let probe = run_shear(&config(STRAIN / 2.0), &packing(), &tmp("extended-probe"), false).unwrap();
    let (done, settle) = (probe.steps, probe.settle_steps);
    let every = (5..400).find(|e| e - done % e < settle % e).expect("an interval with the offset");
    println!("D = {done} shear steps, S = {settle} settle steps: every = {every}");
    let dir = tmp("extended-offset");
    let cfg = ShearConfig { every, ..config(STRAIN / 2.0) };
    let o = run_shear(&cfg, &packing(), &dir, false).unwrap();
    assert_eq!((o.ending, o.steps, o.settle_steps), (RunEnding::Completed, done, settle));
    let before = o.samples.len();
    let options = ResumeOptions { strain: Some(STRAIN), ..ResumeOptions::default() };
    let o = ShearRun::resume(&dir, &options, false).unwrap().execute(&|_| false).unwrap();
    assert_eq!(o.ending, RunEnding::Completed);
    let steps: Vec<f64> = o.samples.iter().map(|r| r[0]).collect();
    assert!(steps.windows(2).all(|w| w[1] > w[0]), "rows in increasing steps");
    assert!(o.samples.len() > before + 5, "{} rows after the extension, {before} before", o.samples.len());
}

/// `(id, y)` of the first sample's rows of `tracks.csv` in `dir`.
fn first_tracks(dir: &Path) -> Vec<(u32, f64)> {
    let text = std::fs::read_to_string(dir.join("tracks.csv")).unwrap();
    let rows: Vec<Vec<&str>> = text.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let first = rows[0][0];
    rows.iter().take_while(|r| r[0] == first).map(|r| (r[2].parse().unwrap(), r[4].parse().unwrap())).collect()
}

#[test]
fn grains_tracked_by_height_come_from_their_band_and_a_resumed_run_follows_the_same_ones() {
    let banded = |band| ShearConfig { track_band: Some(band), ..config(STRAIN) };
    let (low, high) = (tmp("band-low"), tmp("band-high"));
    run_shear(&banded([0.0, 0.5]), &packing(), &low, false).unwrap();
    let o = run_shear(&banded([0.5, 1.0]), &packing(), &high, false).unwrap();
    let (a, b) = (first_tracks(&low), first_tracks(&high));
    assert_eq!((a.len(), b.len()), (10, 10), "ten grains each");
    assert!(a.iter().all(|g| b.iter().all(|h| g.0 != h.0)), "the halves share no grain");
    // Chosen at the start of shear by height: the lower half's highest grain is below the
    // upper half's lowest, up to what 20 steps of shear move a grain (well under 0.1 d).
    let top_of_low = a.iter().map(|g| g.1).fold(f64::MIN, f64::max);
    let bottom_of_high = b.iter().map(|g| g.1).fold(f64::MAX, f64::min);
    assert!(top_of_low < bottom_of_high + 1e-4, "{top_of_low} vs {bottom_of_high}");
    // The set is kept in the checkpoint: stopped halfway and resumed, the same file.
    let dir = tmp("band-resumed");
    let half = o.steps / 2;
    let mut run = ShearRun::new(&banded([0.5, 1.0]), &packing(), &dir, false).unwrap();
    let stopped = run.execute(&|r| matches!(r.stage, Phase::Shearing { steps } if steps >= half)).unwrap();
    assert_eq!(stopped.ending, RunEnding::Interrupted);
    assert_eq!(ShearCheckpoint::load(&dir).unwrap().run.tracked.len(), 10);
    ShearRun::resume(&dir, &ResumeOptions::default(), false).unwrap().execute(&|_| false).unwrap();
    assert_eq!(std::fs::read(dir.join("tracks.csv")).unwrap(), std::fs::read(high.join("tracks.csv")).unwrap());
}
