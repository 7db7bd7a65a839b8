//! Runs that survive, through the binary: SIGTERM and SIGHUP end a run cleanly with exit code
//! 3 and a checkpoint, and `polydem resume` finishes it with files identical to a run that
//! never stopped; SIGKILL at several moments leaves whole files only (series.csv in whole
//! rows, a checkpoint that reads), and resuming after each kill ends with the straight run's
//! series, byte for byte (rows neither repeated nor skipped); a signal is answered within
//! 2 s of wall time when samples are minutes apart, and a run stopped between two samples
//! resumes to the straight run's files.

use crate::common::summary_less_wall_time;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    crate::common::scratch(&format!("kill-{name}"))
}

/// The packing and the configuration shared by the runs below.
fn inputs() -> &'static (PathBuf, PathBuf) {
    static INPUTS: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    INPUTS.get_or_init(|| {
        let dir = tmp("inputs");
        std::fs::create_dir_all(&dir).unwrap();
        let packing = dir.join("packing.json");
        crate::common::shrunk_tessellation(200, 20.0, 10.0, 6, 0.9).write(&packing).unwrap();
        let config = dir.join("config.toml");
        std::fs::write(&config, "velocity = 1.6\nstrain = 0.6\nsteady_from = 0.0\nevery = 20\nsettle_steps = 2000\n")
            .unwrap();
        (packing, config)
    })
}

fn shear(out: &Path, extra: &[&str]) -> Command {
    shear_with(out, &inputs().1, extra)
}

/// `polydem shear` of the shared packing with the configuration file `config`.
fn shear_with(out: &Path, config: &Path, extra: &[&str]) -> Command {
    let packing = &inputs().0;
    let mut c = Command::new(env!("CARGO_BIN_EXE_polydem"));
    c.args(["shear", "--quiet", "--threads", "1", "--packing"])
        .arg(packing)
        .arg("--config")
        .arg(config)
        .arg("--out")
        .arg(out)
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

fn resume(out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_polydem")).args(["resume", "--quiet"]).arg(out).output().unwrap()
}

/// The run that never stopped.
fn straight() -> &'static PathBuf {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tmp("straight");
        let out = shear(&dir, &[]).output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
        dir
    })
}

fn signal(child: &Child, sig: i32) {
    // SAFETY: sending a signal to our own child process.
    unsafe { libc::kill(child.id() as i32, sig) };
}

/// Wait until `file` exists (and has at least `lines` lines), at most 120 s.
fn wait_for(file: &Path, lines: usize) {
    let t0 = Instant::now();
    let short = |f: &Path| match lines {
        0 => !f.exists(),
        n => std::fs::read_to_string(f).map_or(true, |s| s.lines().count() < n),
    };
    while short(file) {
        assert!(t0.elapsed().as_secs() < 120, "{} never appeared", file.display());
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn assert_same_as_straight(dir: &Path) {
    let reference = straight();
    for f in ["series.csv", "layers.csv", "profile.csv", "polar_branch.csv", "rotation_pdf.csv", "packing_end.json"] {
        let (a, b) = (std::fs::read(reference.join(f)).unwrap(), std::fs::read(dir.join(f)).unwrap());
        assert!(a == b, "{f} differs from the straight run's");
    }
    assert_eq!(summary_less_wall_time(reference), summary_less_wall_time(dir));
}

#[test]
fn sigterm_and_sighup_checkpoint_and_resume_finishes_identically() {
    for (name, sig) in [("term", libc::SIGTERM), ("hup", libc::SIGHUP)] {
        let dir = tmp(name);
        let child = shear(&dir, &[]).spawn().unwrap();
        wait_for(&dir.join("series.csv"), 5);
        signal(&child, sig);
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{name}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        let summary = summary_less_wall_time(&dir);
        assert_eq!(summary["ending"], "interrupted");
        let rows = std::fs::read_to_string(dir.join("series.csv")).unwrap().lines().count() - 1;
        assert_eq!(summary["samples"].as_u64().unwrap() as usize, rows, "every computed sample is in series.csv");
        let out = resume(&dir);
        assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
        assert_same_as_straight(&dir);
    }
}

/// Every line of series.csv has the header's number of fields.
fn assert_whole_rows(file: &Path) {
    let text = std::fs::read_to_string(file).unwrap();
    assert!(text.is_empty() || text.ends_with('\n'), "series.csv ends inside a row");
    let mut lines = text.lines();
    let n = lines.next().map_or(0, |h| h.split(',').count());
    for (k, l) in lines.enumerate() {
        assert_eq!(l.split(',').count(), n, "row {k} is not whole: {l}");
    }
}

#[test]
fn sigkill_at_several_moments_loses_nothing_a_resume_cannot_redo() {
    let dir = tmp("sigkill");
    // Checkpoints every 0.1 s of wall time, so every kill falls between two of them.
    let every = ["--checkpoint-every", "0.0017"];
    let checkpoint = dir.join("checkpoint.cbor");
    let mut child = shear(&dir, &every).spawn().unwrap();
    wait_for(&checkpoint, 0);
    let mut kills = 0;
    for delay_ms in [150u64, 400, 700] {
        std::thread::sleep(Duration::from_millis(delay_ms));
        if child.try_wait().unwrap().is_some() {
            break; // finished before this kill
        }
        signal(&child, libc::SIGKILL);
        child.wait().unwrap();
        kills += 1;
        if dir.join("series.csv").exists() {
            assert_whole_rows(&dir.join("series.csv"));
        }
        polydem::shear::checkpoint::ShearCheckpoint::load(&checkpoint).expect("the last checkpoint reads");
        child = Command::new(env!("CARGO_BIN_EXE_polydem"))
            .args(["resume", "--quiet", "--checkpoint-every", "0.0017"])
            .arg(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
    }
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(kills >= 2, "only {kills} kills landed before the run finished");
    assert_same_as_straight(&dir);
}

#[test]
fn resume_refuses_a_directory_without_a_checkpoint() {
    let dir = tmp("empty");
    std::fs::create_dir_all(&dir).unwrap();
    let out = resume(&dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("no checkpoint") && !err.contains("panicked"), "{err}");
}

/// `generate` honours the same signals: SIGTERM during the compression ends it at its next
/// check with exit code 3, the message naming the signal, and no packing file written.
#[test]
fn sigterm_stops_generate_cleanly_without_writing() {
    let dir = tmp("generate");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("packing.json");
    let child = Command::new(env!("CARGO_BIN_EXE_polydem"))
        .args(["generate", "--particles", "1500", "--threads", "1", "--quiet", "--out"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The loose sample takes well under a second; the compression of 1500 grains minutes.
    std::thread::sleep(Duration::from_millis(1500));
    signal(&child, libc::SIGTERM);
    let started = Instant::now();
    let output = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{err}");
    assert!(err.contains("stopped by SIGTERM"), "{err}");
    assert!(started.elapsed() < Duration::from_secs(20), "acted on within a check");
    assert!(!out.exists(), "no packing written");
}

/// A configuration file `name` in the inputs' folder.
fn config_file(name: &str, text: &str) -> PathBuf {
    let path = inputs().1.with_file_name(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// SIGTERM once the shear phase has run for `after` (contacts_start.csv is written when it
/// begins); the exit status and the seconds from the signal to the exit.
fn terminate_while_shearing(child: Child, dir: &Path, after: Duration) -> (std::process::Output, f64) {
    wait_for(&dir.join("contacts_start.csv"), 1);
    std::thread::sleep(after);
    signal(&child, libc::SIGTERM);
    let sent = Instant::now();
    let out = child.wait_with_output().unwrap();
    (out, sent.elapsed().as_secs_f64())
}

fn shear_steps_of(dir: &Path) -> u64 {
    let saved = polydem::shear::checkpoint::ShearCheckpoint::load(dir).expect("the checkpoint reads");
    match saved.run.stage {
        polydem::shear::checkpoint::Phase::Shearing { steps } => steps,
        other => panic!("stopped while {other:?}"),
    }
}

/// Samples minutes apart (one every 5·10⁷ steps, hours at this size): SIGTERM is answered
/// within 2 s of wall time (the stage looks at the flag between pieces of about 0.5 s), with
/// exit code 3 and a checkpoint between two samples.
#[test]
fn a_signal_is_answered_within_two_seconds_when_samples_are_minutes_apart() {
    let config = config_file("sparse.toml", "velocity = 1.6\nstrain = 1000.0\nevery = 50000000\nsettle_steps = 2000\n");
    let dir = tmp("sparse");
    let child = shear_with(&dir, &config, &[]).spawn().unwrap();
    let (out, seconds) = terminate_while_shearing(child, &dir, Duration::from_millis(1500));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    eprintln!("SIGTERM answered in {seconds:.2} s (checkpoint written)");
    assert!(seconds < 2.0, "the signal took {seconds:.2} s to be answered");
    let steps = shear_steps_of(&dir);
    assert!(steps > 0 && steps < 50_000_000, "stopped between the shear's start and its first sample: {steps}");
}

/// A run stopped between two samples (samples 50 000 steps apart, about 1.5 s on one thread
/// here; SIGTERM a tenth of a second after the shear began, noticed at the end of the piece
/// of steps then running, at most about half a second later: near step 31 000, inside the
/// first interval; with 30 000 the stop reached the first sample on a machine twice as fast)
/// resumes from that step to files identical to those of the run that never stopped.
#[test]
fn a_run_stopped_between_two_samples_resumes_bit_for_bit() {
    let text = "velocity = 1.6\nstrain = 1.2\nsteady_from = 0.0\nevery = 50000\nsettle_steps = 2000\n";
    let config = config_file("between.toml", text);
    let straight = tmp("between-straight");
    let out = shear_with(&straight, &config, &[]).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let dir = tmp("between");
    let child = shear_with(&dir, &config, &[]).spawn().unwrap();
    let (out, seconds) = terminate_while_shearing(child, &dir, Duration::from_millis(100));
    assert_eq!(out.status.code(), Some(3), "finished before the signal? {}", String::from_utf8_lossy(&out.stderr));
    let steps = shear_steps_of(&dir);
    assert!(steps > 0, "the stop came after the shear's first steps");
    eprintln!("stopped after {steps} shear steps, {seconds:.2} s after the signal");
    let clock = polydem::shear::checkpoint::ShearCheckpoint::load(&dir).unwrap().sim.step;
    assert!(!clock.is_multiple_of(50_000), "the stop fell between two samples (clock step {clock})");
    let out = resume(&dir);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    for f in ["series.csv", "layers.csv", "profile.csv", "polar_branch.csv", "rotation_pdf.csv", "packing_end.json"] {
        let (a, b) = (std::fs::read(straight.join(f)).unwrap(), std::fs::read(dir.join(f)).unwrap());
        assert!(a == b, "{f} differs from the straight run's");
    }
    assert_eq!(summary_less_wall_time(&straight), summary_less_wall_time(&dir));
}
