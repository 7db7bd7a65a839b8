//! One writer per run directory, through the binary (`run_lock`): a second `resume` or
//! `shear --overwrite` on a directory in use is refused at once with exit code 2 and a message
//! naming the holder's pid; after SIGKILL of the holder the kernel has released the lock and a
//! resume runs; a second `study run` on a study whose run is in use skips it and says so. And
//! a checkpoint that cannot be written (a file-size limit) leaves no temporary file.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    let d = crate::common::scratch(&format!("lock-{name}"));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn polydem() -> Command {
    Command::new(env!("CARGO_BIN_EXE_polydem"))
}

/// A 200-grain packing and a config that runs far longer than the test (strain 50).
fn inputs(dir: &Path) -> (PathBuf, PathBuf) {
    let packing = dir.join("packing.json");
    crate::common::shrunk_tessellation(200, 20.0, 10.0, 6, 0.9).write(&packing).unwrap();
    let config = dir.join("config.toml");
    std::fs::write(
        &config,
        "velocity = 1.6\nstrain = 50\nsteady_from = 0.0\nevery = 20\nsettle_steps = 2000\ncheckpoint_every = 0.005\n",
    )
    .unwrap();
    (packing, config)
}

fn start_shear(packing: &Path, config: &Path, out: &Path) -> Child {
    polydem()
        .args(["shear", "--quiet", "--threads", "1", "--packing"])
        .arg(packing)
        .arg("--config")
        .arg(config)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// Wait (up to 60 s) until `f` holds.
fn wait_for(what: &str, f: impl Fn() -> bool) {
    let t = Instant::now();
    while !f() {
        assert!(t.elapsed() < Duration::from_secs(60), "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_second_writer_is_refused_naming_the_holder_and_a_killed_holder_blocks_nothing() {
    let dir = tmp("resume");
    let (packing, config) = inputs(&dir);
    let out = dir.join("run");
    let mut holder = start_shear(&packing, &config, &out);
    wait_for("the first checkpoint", || out.join("checkpoint.cbor").exists());
    let pid = holder.id().to_string();
    let started = Instant::now();
    let second = polydem().args(["resume", "--quiet"]).arg(&out).output().unwrap();
    let e = stderr(&second);
    println!("second resume ({:.2} s): exit {:?}: {e}", started.elapsed().as_secs_f64(), second.status.code());
    assert_eq!(second.status.code(), Some(2), "{e}");
    assert!(e.contains("in use by another polydem process") && e.contains(&format!("pid {pid} ")), "{e}");
    assert!(started.elapsed() < Duration::from_secs(5), "refused at once");
    let overwrite = polydem()
        .args(["shear", "--quiet", "--overwrite", "--packing"])
        .arg(&packing)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(overwrite.status.code(), Some(2), "{}", stderr(&overwrite));
    assert!(stderr(&overwrite).contains(&format!("pid {pid} ")), "{}", stderr(&overwrite));
    assert!(holder.try_wait().unwrap().is_none(), "the holder runs on");

    // SIGKILL: no chance to clean up, and yet the lock is gone with the process.
    holder.kill().unwrap();
    holder.wait().unwrap();
    let mut resumed = polydem()
        .args(["resume", "--quiet", "--threads", "1"])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let lock_text = || std::fs::read_to_string(out.join(".polydem-lock")).unwrap_or_default();
    let rpid = resumed.id().to_string();
    wait_for("the resume to take the lock", || lock_text().contains(&format!("pid {rpid} ")));
    assert!(resumed.try_wait().unwrap().is_none(), "the resume runs");
    unsafe { libc::kill(resumed.id() as i32, libc::SIGTERM) };
    let status = resumed.wait().unwrap();
    assert_eq!(status.code(), Some(3), "a stopped resume checkpoints and exits 3");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_second_study_run_skips_the_runs_another_process_holds() {
    let dir = tmp("study");
    let (packing, _) = inputs(&dir);
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        format!(
            "out = \"{}\"\n[base]\npacking = \"{}\"\nvelocity = 1.6\nstrain = 50\nsteady_from = 0.0\nevery = 20\n\
             settle_steps = 2000\nthreads = 1\n[axes]\nfriction = [0.5]\n",
            dir.join("out").display(),
            packing.display()
        ),
    )
    .unwrap();
    let mut first = polydem()
        .args(["study", "run", "--jobs", "1"])
        .arg(&study)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let run_dir = dir.join("out").join("friction-0.5");
    wait_for("the first study's run to hold its directory", || {
        std::fs::read_to_string(run_dir.join(".polydem-lock")).is_ok_and(|t| t.contains("pid "))
    });
    let second = polydem().args(["study", "run", "--jobs", "1"]).arg(&study).output().unwrap();
    let e = stderr(&second);
    println!("second study run: exit {:?}: {e}", second.status.code());
    assert_eq!(second.status.code(), Some(0), "{e}");
    assert!(e.contains("skipped, another process runs it") && e.contains("1 held by another process"), "{e}");
    unsafe { libc::kill(first.id() as i32, libc::SIGTERM) };
    assert_eq!(first.wait().unwrap().code(), Some(3));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_checkpoint_that_cannot_be_written_leaves_no_temporary_file() {
    // RLIMIT_FSIZE of 1 MiB (set by the shell, SIGXFSZ ignored so the write fails with EFBIG
    // instead of killing the process): the series and layer files (one sample every 2000
    // steps) stay below it, the
    // checkpoint of a 200-grain cell (about 1.8 MB) does not. The run must fail with exit 1
    // naming the checkpoint, and leave no `checkpoint.cbor.tmp`.
    let dir = tmp("fsize");
    let (packing, config) = inputs(&dir);
    // Samples 100 times rarer, so the CSV files stay small.
    std::fs::write(&config, std::fs::read_to_string(&config).unwrap().replace("every = 20\n", "every = 2000\n"))
        .unwrap();
    let out = dir.join("run");
    let script = format!(
        "trap '' XFSZ; ulimit -f 1024; exec {} shear --quiet --threads 1 --packing {} --config {} --out {}",
        env!("CARGO_BIN_EXE_polydem"),
        packing.display(),
        config.display(),
        out.display()
    );
    let o = Command::new("bash").arg("-c").arg(&script).output().unwrap();
    let e = stderr(&o);
    println!("exit {:?}: {e}", o.status.code());
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("checkpoint.cbor"), "{e}");
    assert!(!out.join("checkpoint.cbor.tmp").exists(), "a partial checkpoint was left behind");
    let _ = std::fs::remove_dir_all(&dir);
}
