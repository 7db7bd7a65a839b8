//! Checkpoints across versions: this build reads the shear checkpoints of the builds before
//! it and continues them to the same state.
//! * a small checkpoint of format 1 committed under `tests/fixtures/shear-v1/` (64 grains,
//!   a run completed at γ = 0.2; how it was made: `tests/fixtures/README.md`), extended to
//!   γ = 0.4, ends in the state of the straight run to γ = 0.4, and in the state pinned
//!   when the fixture was made;
//! * a campaign checkpoint written by an earlier build (`docs/runs/iso-dt25` as it stopped at
//!   γ = 6.26, kept as `tests/fixtures/iso-dt25-g6.26/`), extended by 589 steps, ends in the
//!   state the build of `cb4e99f` reached from it (`bbc117a5530ea3f1`, measured with that
//!   build and with this one);
//! * a checkpoint claiming a later format version is refused with the versions this build
//!   reads, exit code 2.

use polydem::checkpoint::version_of;
use polydem::sample::Packing;
use polydem::shear::checkpoint::{FILE_NAME, FORMAT, ShearCheckpoint};
use polydem::shear::resume::ResumeOptions;
use polydem::shear::run::RunEnding;
use polydem::shear::{ShearRun, run_shear};
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = crate::common::scratch(&format!("versions-{name}"));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

/// A copy of the checkpoint file `from` alone in a fresh run directory `name`.
fn copy_checkpoint(from: &Path, name: &str) -> PathBuf {
    let dir = tmp(name);
    std::fs::copy(from, dir.join(FILE_NAME)).unwrap();
    dir
}

/// The state of the fixture extended to γ = 0.4, pinned with the build of `cb4e99f` and
/// with the build that made the fixture.
const FIXTURE_EXTENDED: &str = "26f67af9e7e8767d";

#[test]
fn the_fixture_of_format_1_extends_to_the_straight_runs_state() {
    let file = fixture().join("shear-v1").join(FILE_NAME);
    assert_eq!(version_of(&file, &std::fs::read(&file).unwrap(), &FORMAT).unwrap(), 1);
    let saved = ShearCheckpoint::load(&file).expect("the fixture reads");
    assert_eq!(saved.run.ending, Some(RunEnding::Completed));
    let dir = copy_checkpoint(&file, "fixture");
    let options = ResumeOptions { strain: Some(0.4), ..ResumeOptions::default() };
    let extended = ShearRun::resume(&dir, &options, false).unwrap().execute(&|_| false).unwrap();
    assert_eq!(extended.ending, RunEnding::Completed);
    let packing = Packing::read(fixture().join("packing-64.json")).unwrap();
    let config = polydem::shear::ShearConfig { strain: 0.4, ..saved.config.clone() };
    let straight = run_shear(&config, &packing, &tmp("fixture-straight"), false).unwrap();
    assert_eq!(extended.state_hash, straight.state_hash, "the extension is the straight run");
    assert_eq!(extended.samples.len(), straight.samples.len());
    assert_eq!(extended.state_hash, FIXTURE_EXTENDED, "the state pinned when the fixture was made");
}

fn polydem(args: &[&str], dir: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_polydem")).args(args).arg(dir).output().unwrap()
}

#[test]
fn a_campaign_checkpoint_of_an_earlier_build_continues_to_that_builds_state() {
    let file = fixture().join("iso-dt25-g6.26").join(FILE_NAME);
    let dir = copy_checkpoint(&file, "campaign");
    let out = polydem(&["resume", "--quiet", "--strain", "6.3015", "--steady-from", "0"], &dir);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 2_397_289, "589 steps past the checkpoint's 2 396 700");
    assert_eq!(summary["state_hash"], "bbc117a5530ea3f1");
}

#[test]
fn a_checkpoint_of_a_later_format_is_refused_with_the_versions_this_build_reads() {
    let mut bytes = std::fs::read(fixture().join("shear-v1").join(FILE_NAME)).unwrap();
    // The version follows the 8-byte magic and the kind line `shear\n`; the checksum covers
    // the body only, so the file is whole but claims version 2.
    let at = 8 + "shear\n".len();
    bytes[at..at + 4].copy_from_slice(&(FORMAT.version() + 1).to_le_bytes());
    let dir = tmp("later");
    std::fs::write(dir.join(FILE_NAME), &bytes).unwrap();
    let out = polydem(&["resume", "--quiet", "--strain", "0.4"], &dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("checkpoint format version 2, this build reads versions 1 to 1"), "{err}");
    assert!(err.contains("written by a newer polydem") && !err.contains("panicked"), "{err}");
}
