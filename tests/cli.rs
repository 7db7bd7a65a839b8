//! The `polydem` binary: `generate` end to end on a small sample, and its errors (named
//! option, value and range; non-zero exit; no panic).

use std::process::Command;

fn polydem(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_polydem")).args(args).output().expect("runs");
    let s = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.code().unwrap_or(-1), s(&out.stdout), s(&out.stderr))
}

#[test]
fn generate_rejects_bad_values_naming_them() {
    let cases: [(&[&str], &[&str]); 7] = [
        (&["--aspect", "0.5"], &["--aspect", "0.5", "1 to 10"]),
        (&["--orientation", "h"], &["--orientation", "'h'", "iso, H, V, HR, VR, isoR"]),
        (&["--pressure", "-1"], &["--pressure", "-1", "> 0"]),
        (&["--diameter", "abc"], &["--diameter", "abc", "not a number"]),
        (&["--particles", "0"], &["--particles", "1..=1000000"]),
        (&["--particles", "1499"], &["--particles 1499", "1496, 1500"]),
        (&["--aspect", "2.3"], &["--aspect 2.3", "--orientation H, V, HR or VR"]),
    ];
    for (args, needles) in cases {
        let mut all = vec!["generate", "--out", "/nonexistent/never-written.json"];
        all.extend_from_slice(args);
        let (code, _, err) = polydem(&all);
        println!("{args:?} → {code}: {}", err.lines().next().unwrap_or(""));
        assert_eq!(code, 2, "{err}");
        assert!(!err.contains("panicked"), "{err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: {n:?} not in {err}");
        }
    }
    let (code, _, err) = polydem(&["generate"]);
    assert!(code == 2 && err.contains("--out"), "{err}");
    let (code, out, _) = polydem(&["generate", "--help"]);
    assert!(code == 0 && out.contains("--pressure") && out.contains("N/m"), "{out}");
}

#[test]
fn generate_writes_a_compressed_packing() {
    let dir = crate::common::scratch("cli");
    std::fs::create_dir_all(&dir).unwrap();
    let (json, svg) = (dir.join("p.json"), dir.join("p.svg"));
    let (code, out, err) = polydem(&[
        "generate",
        "--particles",
        "64",
        "--width",
        "1",
        "--height",
        "1",
        "--seed",
        "2",
        "--threads",
        "1",
        "--quiet",
        "--out",
        json.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    println!("{out}{err}");
    assert_eq!(code, 0, "{err}");
    let p = polydem::sample::Packing::read(&json).unwrap();
    assert_eq!(p.grains.len(), 64);
    assert!(p.preparation.is_some() && p.material.unwrap().friction == 0.5);
    assert!(std::fs::read_to_string(&svg).unwrap().matches("<polygon").count() == 64);
    // An unwritable output is an error, not a panic.
    let (code, _, err) = polydem(&[
        "generate",
        "--particles",
        "16",
        "--width",
        "1",
        "--height",
        "1",
        "--quiet",
        "--out",
        "/nonexistent/dir/p.json",
    ]);
    assert!(code == 1 && err.contains("/nonexistent/dir/p.json") && !err.contains("panicked"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// H λ = 2.3 with N = 1500: the closest exact lattice (30 × 50 before the stretch) ends at
/// box aspect 0.6 · 2.3 = 1.38, 17 % from 50/30; the command says so and names N = 1485
/// (33 × 45 → 1.687, 1.2 %). The run is cut by `--max-steps` (exit 1, nothing written).
#[test]
fn generate_notes_a_box_aspect_the_lattice_cannot_reach() {
    let out = "/nonexistent/never-written.json";
    let args = ["generate", "--aspect", "2.3", "--orientation", "H", "--max-steps", "1000", "--quiet", "--out", out];
    let (code, _, err) = polydem(&args);
    println!("{err}");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("note: lattice 30 × 50 gives a box of aspect 1.380"), "{err}");
    assert!(err.contains("17 %") && err.contains("1485"), "{err}");
    assert!(!std::path::Path::new(out).exists());
    let (_, _, err) =
        polydem(&["generate", "--aspect", "2.3", "--orientation", "V", "--max-steps", "1000", "--quiet", "--out", out]);
    assert!(!err.contains("note:"), "V: lattice 75 × 20 → 1.630, within 5 %: {err}");
}
