//! The command line: bad input is refused with the key, the value and the allowed range,
//! exit status 2 and no panic; a short run from a packing file writes its outputs.

use std::process::Command;

fn polydem(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_polydem")).args(args).output().expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

fn tmp(name: &str) -> std::path::PathBuf {
    crate::common::scratch(&format!("cli-{name}"))
}

#[test]
fn bad_values_name_the_key_and_the_allowed_range() {
    let out = tmp("bad").to_string_lossy().to_string();
    // Numbers: the key and its range ("must be …"); enumerations: clap names the flag and
    // lists the values.
    for (flag, value, key, allowed) in [
        ("--aspect", "0.5", "aspect", "must be"),
        ("--orientation", "diagonal", "orientation", "[possible values: iso, H, V, HR, VR, isoR]"),
        ("--velocity", "-1", "velocity", "must be"),
        ("--integrator", "euler", "integrator", "[possible values: gear, verlet]"),
        ("--strain", "0", "strain", "must be"),
    ] {
        let (code, _, err) = polydem(&["shear", "--out", &out, flag, value]);
        assert_eq!(code, 2, "{flag} {value}: {err}");
        assert!(err.contains(key) && err.contains(allowed), "{flag} {value}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn unknown_config_key_is_named() {
    let cfg = tmp("cfg.toml");
    std::fs::write(&cfg, "strain = 0.1\nveloctiy = 0.2\n").unwrap();
    let out = tmp("cfg-out").to_string_lossy().to_string();
    let (code, _, err) = polydem(&["shear", "--out", &out, "--config", &cfg.to_string_lossy()]);
    assert_eq!(code, 2);
    assert!(err.contains("veloctiy"), "{err}");
}

#[test]
fn missing_packing_file_is_an_error_not_a_panic() {
    let out = tmp("nopack").to_string_lossy().to_string();
    let (code, _, err) = polydem(&["shear", "--out", &out, "--packing", "/nonexistent/packing.json"]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/packing.json") && !err.contains("panicked"), "{err}");
}

/// A 200-grain periodic tessellation with cells shrunk to 95 %, written as a packing file.
fn small_packing_file(name: &str) -> std::path::PathBuf {
    let packing = crate::common::shrunk_tessellation(200, 20.0, 10.0, 9, 0.95);
    let file = tmp(name);
    packing.write(&file).unwrap();
    file
}

#[test]
fn short_shear_run_from_a_packing_file_writes_the_output_directory() {
    let file = small_packing_file("packing.json");
    let out = tmp("run");
    let (code, stdout, err) = polydem(&[
        "shear",
        "--packing",
        &file.to_string_lossy(),
        "--out",
        &out.to_string_lossy(),
        "--strain",
        "0.01",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("Completed"), "{stdout}");
    for f in ["config.toml", "series.csv", "summary.json"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["steady_state"]["friction"]["mean"].is_number());
    assert!(summary["particle_steps_per_second"].as_f64().unwrap() > 0.0);
    // config.toml describes the grains sheared: the packing's count and seed (200, 9), not
    // the defaults (1500, 1), and it says so.
    let text = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(text.starts_with("# Grains from "), "{text}");
    let cfg: toml::Value = toml::from_str(&text).unwrap();
    assert_eq!(cfg["particles"].as_integer(), Some(200), "{text}");
    assert_eq!(cfg["seed"].as_integer(), Some(9), "{text}");
}

#[test]
fn ctrl_c_stops_cleanly_with_the_outputs_written() {
    let file = small_packing_file("packing-int.json");
    let out = tmp("interrupted");
    let mut child = Command::new(env!("CARGO_BIN_EXE_polydem"))
        .args([
            "shear",
            "--packing",
            &file.to_string_lossy(),
            "--out",
            &out.to_string_lossy(),
            "--strain",
            "50",
            "--quiet",
        ])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until shearing has begun (the series file has a header and a few rows).
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(out.join("series.csv")).map_or(0, |s| s.lines().count()) < 3 {
        assert!(t0.elapsed().as_secs() < 120, "the run never started shearing");
        std::thread::sleep(std::time::Duration::from_millis(200));
    }
    // SAFETY: sending SIGINT to our own child process.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(3), "exit status {status:?}: 3 = stopped by a signal, checkpoint written");
    assert!(out.join("checkpoint.cbor").exists(), "the stop writes a checkpoint");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["ending"], "interrupted");
    let rows = std::fs::read_to_string(out.join("series.csv")).unwrap().lines().count() - 1;
    assert_eq!(summary["samples"].as_u64().unwrap() as usize, rows, "every computed sample is in series.csv");
}
