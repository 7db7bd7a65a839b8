//! Bad input, tried as a user would, through the binary: each case is refused (exit
//! status 2; 1 for a run that cannot be carried out) with a message naming the offending
//! option, key, field, grain or file and the computed number where a physical limit is
//! passed, and nothing reaches the user as a panic or a backtrace. One case checks that
//! `--overwrite` lets a run replace an earlier one.

use std::path::{Path, PathBuf};
use std::process::Command;

use polydem::sample::Packing;
use serde_json::Value;

fn polydem(args: &[String]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_polydem")).args(args).output().expect("runs");
    let s = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.code().unwrap_or(-1), s(&out.stdout), s(&out.stderr))
}

/// The test's directory, emptied once per test process.
fn dir() -> PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let d = crate::common::scratch("bad-input");
        std::fs::create_dir_all(&d).unwrap();
        d
    })
    .clone()
}

fn path(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// A small valid packing: 60 grains over 10 × 6 diameters, cells shrunk to 95 %.
fn packing() -> Packing {
    crate::common::shrunk_tessellation(60, 10.0, 6.0, 4, 0.95)
}

/// Write `text` as `name` in the test directory.
fn file(name: &str, text: &str) -> String {
    let p = dir().join(name);
    std::fs::write(&p, text).unwrap();
    path(&p)
}

/// The packing as a JSON value, changed by `f`, written as `name`.
fn packing_with(name: &str, f: impl FnOnce(&mut Value)) -> String {
    let mut v: Value = serde_json::from_str(&packing().to_json_string().unwrap()).unwrap();
    f(&mut v);
    file(name, &serde_json::to_string_pretty(&v).unwrap())
}

/// Grain 5 of a packing value.
fn grain5(v: &mut Value) -> &mut Value {
    &mut v["grains"][5]
}

struct Case {
    what: &'static str,
    args: Vec<String>,
    code: i32,
    needles: Vec<&'static str>,
}

fn case(what: &'static str, args: &[&str], code: i32, needles: &[&'static str]) -> Case {
    Case { what, args: args.iter().map(|s| s.to_string()).collect(), code, needles: needles.to_vec() }
}

/// `polydem shear --packing P --out (fresh dir) …`
fn shear_on(what: &'static str, packing: &str, extra: &[&str], code: i32, needles: &[&'static str]) -> Case {
    let out = path(&dir().join(format!("out-{}", what.replace(' ', "-"))));
    let mut args = vec!["shear", "--quiet", "--packing", packing, "--out", &out];
    args.extend_from_slice(extra);
    case(what, &args, code, needles)
}

#[test]
fn bad_input_is_refused_with_a_message_naming_it() {
    let d = dir();
    let good = path(&d.join("good.json"));
    packing().write(&good).unwrap();
    let out = path(&d.join("out-generated"));
    let gen_out = path(&d.join("never-written.json"));
    let cfg = |name: &str, text: &str| file(name, text);

    // A directory that already holds a run, a file where a directory is wanted.
    let held = d.join("held");
    std::fs::create_dir_all(&held).unwrap();
    std::fs::write(held.join("config.toml"), "strain = 0.1\n").unwrap();
    std::fs::write(held.join("series.csv"), "step\n").unwrap();
    let held = path(&held);
    let under_file = format!("{good}/sub");

    // A valid packing text cut in the middle of a grain line.
    let text = packing().to_json_string().unwrap();
    let truncated = file("truncated.json", &text[..text.len() / 2]);
    // NaN as Python writes it.
    let nan = {
        let mut v: Value = serde_json::from_str(&text).unwrap();
        grain5(&mut v)["vertices"][0][0] = serde_json::json!(12345.678);
        file("nan.json", &serde_json::to_string(&v).unwrap().replace("12345.678", "NaN"))
    };
    // Too few grains for the wall layers and the free region (but a valid file).
    let tiny = {
        let p = crate::common::shrunk_tessellation(12, 4.0, 3.0, 2, 0.95);
        let f = path(&d.join("tiny.json"));
        p.write(&f).unwrap();
        f
    };

    let cases = vec![
        // generate
        case(
            "generate 3 grains",
            &["generate", "--particles", "3", "--out", &gen_out],
            2,
            &["--particles 3", "too few grains: at least 16", "nearest counts that fit: 16"],
        ),
        case(
            "generate flat box",
            &["generate", "--particles", "1000", "--width", "1000", "--height", "1", "--out", &gen_out],
            2,
            &["--particles 1000", "1000 × 1", "fewer than 3 grains along a side"],
        ),
        case("generate friction", &["generate", "--friction", "-1", "--out", &gen_out], 2, &["--friction", "0 to 10"]),
        // physics, on a packing
        shear_on(
            "velocity 1e9",
            &good,
            &["--velocity", "1e9", "--strain", "0.001"],
            2,
            &["velocity = 1e9 m/s is far from quasi-static", "inertial number I = γ̇ d √(ρ/p) = ", "must be ≤ 0.1"],
        ),
        shear_on(
            "dt 1e-3",
            &good,
            &["--dt", "1e-3"],
            2,
            &["dt = 1e-3 s is above the stability bound t_c/5", "t_c = π √(m_eff/k_n) = ", "lightest grain"],
        ),
        shear_on(
            "wall step",
            &good,
            &["--config", &cfg("step.toml", "dt_fraction = 0.2\npressure = 8e6\nvelocity = 20\n")],
            2,
            &["velocity = 2e1 m/s moves the walls", "grain diameters per time step", "must be ≤ 0.01 d per step"],
        ),
        shear_on(
            "damping",
            &good,
            &["--config", &cfg("damp.toml", "normal_damping = 1e7\n")],
            2,
            &["normal_damping gives a damping rate ν = 1e7 1/s with ν Δt = ", "must be ≤ 0.1"],
        ),
        shear_on("pressure", &good, &["--pressure", "1e8"], 2, &["pressure = 100000000", "p/k_n = 0.625"]),
        shear_on(
            "dt_fraction",
            &good,
            &["--config", &cfg("dtf.toml", "dt_fraction = 0.3\n")],
            2,
            &["dt_fraction = 0.3 is not allowed", "(0, 0.2]"],
        ),
        // physics and ranges, generated sample (checked before generating)
        case(
            "generated velocity",
            &["shear", "--out", &out, "--velocity", "1e9"],
            2,
            &["far from quasi-static", "estimated"],
        ),
        case(
            "generated 3 grains",
            &["shear", "--out", &out, "--particles", "3"],
            2,
            &["particles = 3 is not allowed: must be 20 to 1000000"],
        ),
        case(
            "generated lattice",
            &["shear", "--out", &out, "--particles", "1499"],
            2,
            &["particles = 1499", "nearest counts that fit: 1496, 1500"],
        ),
        case("iso stretched", &["shear", "--out", &out, "--aspect", "2.3"], 2, &["aspect = 2.3", "orientation = iso"]),
        case("threads", &["shear", "--out", &out, "--threads", "5000"], 2, &["threads = 5000", "1024"]),
        case("friction", &["shear", "--out", &out, "--friction", "-0.5"], 2, &["friction = -0.5", "0 to 10"]),
        case(
            "track band",
            &["shear", "--out", &out, "--track", "5", "--track-band", "0.8,0.2"],
            2,
            &["track_band = [0.8, 0.2]", "0 ≤ low < high ≤ 1"],
        ),
        case(
            "not a number",
            &["shear", "--out", &out, "--velocity", "fast"],
            2,
            &["invalid value 'fast'", "--velocity"],
        ),
        case(
            "misspelt option",
            &["shear", "--out", &out, "--veloctiy", "1"],
            2,
            &["'--veloctiy'", "a similar argument exists: '--velocity'"],
        ),
        // config file
        case(
            "unknown key",
            &["shear", "--out", &out, "--config", &cfg("typo.toml", "strain = 0.1\nveloctiy = 0.2\n")],
            2,
            &["typo.toml: line 2: unknown key `veloctiy`; the closest valid key is `velocity`"],
        ),
        case(
            "unknown table",
            &["shear", "--out", &out, "--config", &cfg("table.toml", "strain = 1\n[contact]\nk = 1\n")],
            2,
            &[
                "line 2: unknown key `contact`; the closest valid key is `",
                "(not close; the valid keys: particles, width,",
            ],
        ),
        case(
            "table for a value",
            &["shear", "--out", &out, "--config", &cfg("map.toml", "[settle_lateral]\nx = 1\n")],
            2,
            &["line 1: settle_lateral = { x = 1 }: must be true or false"],
        ),
        case(
            "wrong type",
            &["shear", "--out", &out, "--config", &cfg("type.toml", "strain = \"a\"\n")],
            2,
            &["line 1: strain = \"a\": must be a number"],
        ),
        case(
            "integer key",
            &["shear", "--out", &out, "--config", &cfg("int.toml", "strain = 1\nparticles = 1.5\n")],
            2,
            &["line 2: particles = 1.5: must be a non-negative integer"],
        ),
        case(
            "enum key",
            &["shear", "--out", &out, "--config", &cfg("enum.toml", "integrator = \"euler\"\n")],
            2,
            &["integrator = \"euler\": must be \"gear\" or \"verlet\""],
        ),
        case(
            "toml syntax",
            &["shear", "--out", &out, "--config", &cfg("syntax.toml", "strain = 0.1\n[foo\n")],
            2,
            &["syntax.toml: TOML parse error at line 2"],
        ),
        case(
            "config missing",
            &["shear", "--out", &out, "--config", "/nonexistent/c.toml"],
            2,
            &["--config /nonexistent/c.toml: No such file"],
        ),
        // packing files
        shear_on("packing missing", "/nonexistent/p.json", &[], 2, &["--packing /nonexistent/p.json: No such file"]),
        shear_on("packing empty", &file("empty.json", "\n"), &[], 2, &["empty.json: the packing file is empty"]),
        shear_on(
            "packing truncated",
            &truncated,
            &[],
            2,
            &["truncated.json: the packing JSON ends early", "truncated"],
        ),
        shear_on("packing not json", &file("text.json", "hello"), &[], 2, &["invalid packing JSON", "line 1 column 1"]),
        shear_on(
            "packing format",
            &packing_with("format.json", |v| v["format"] = "polydem-checkpoint".into()),
            &[],
            2,
            &["format is \"polydem-checkpoint\", expected \"polydem-packing\""],
        ),
        shear_on(
            "packing version",
            &packing_with("version.json", |v| v["version"] = 7.into()),
            &[],
            2,
            &["packing version 7 is not supported"],
        ),
        shear_on(
            "packing seed type",
            &packing_with("seed.json", |v| v["seed"] = "x".into()),
            &[],
            2,
            &["seed: must be a non-negative integer, found the string \"x\""],
        ),
        shear_on("packing NaN", &nan, &[], 2, &["grain id 5 (index 5): non-finite number in vertices[0][0]"]),
        shear_on(
            "packing clockwise",
            &packing_with("cw.json", |v| {
                let g = grain5(v);
                let mut vs = g["vertices"].as_array().unwrap().clone();
                vs.reverse();
                g["vertices"] = vs.into();
            }),
            &[],
            2,
            &["grain id 5 (index 5): polygon area", "not positive (vertices must be counter-clockwise)"],
        ),
        shear_on(
            "packing not convex",
            &packing_with("dart.json", |v| {
                let g = grain5(v);
                let mut vs = g["vertices"].as_array().unwrap().clone();
                let n = vs.len() as f64;
                let c = |k: usize| vs.iter().map(|p| p[k].as_f64().unwrap()).sum::<f64>() / n;
                let centre = serde_json::json!([c(0), c(1)]);
                vs.insert(2, centre);
                g["vertices"] = vs.into();
            }),
            &[],
            2,
            &["grain id 5 (index 5): polygon is not convex at vertex 2"],
        ),
        shear_on(
            "packing two vertices",
            &packing_with("two.json", |v| {
                let g = grain5(v);
                let vs = g["vertices"].as_array().unwrap()[..2].to_vec();
                g["vertices"] = vs.into();
            }),
            &[],
            2,
            &["grain id 5 (index 5): polygon has 2 vertices, needs at least 3"],
        ),
        shear_on(
            "packing duplicate id",
            &packing_with("dup.json", |v| grain5(v)["id"] = 3.into()),
            &[],
            2,
            &["grain id 3 (index 5) repeats the id of index 3"],
        ),
        shear_on(
            "packing vertex type",
            &packing_with("vtype.json", |v| grain5(v)["vertices"][1] = "x".into()),
            &[],
            2,
            &["grain id 5 (index 5): malformed record: vertices[1]: must be a pair [x, y] of numbers"],
        ),
        shear_on(
            "packing wall tag",
            &packing_with("wall.json", |v| grain5(v)["wall"] = "middle".into()),
            &[],
            2,
            &["grain id 5 (index 5)", "wall = \"middle\" is not a wall tag"],
        ),
        shear_on(
            "packing outside",
            &packing_with("outside.json", |v| {
                for p in grain5(v)["vertices"].as_array_mut().unwrap() {
                    p[1] = (p[1].as_f64().unwrap() + 1.0).into();
                }
            }),
            &[],
            2,
            &["grain id 5 (index 5): lies outside the box"],
        ),
        shear_on(
            "packing units",
            &packing_with("units.json", |v| v["mean_diameter"] = 1.0.into()),
            &[],
            2,
            &["mean_diameter = 1e0 m, but the grains' mean area-equivalent diameter is"],
        ),
        shear_on("packing too small", &tiny, &[], 2, &["wall layers:", "need at least 3, 3 and 10"]),
        // output directory
        case(
            "out holds a run",
            &["shear", "--quiet", "--packing", &good, "--out", &held],
            2,
            &["already holds a run (config.toml, series.csv)", "--overwrite"],
        ),
        case("out is a file", &["shear", "--packing", &good, "--out", &good], 2, &["exists and is not a directory"]),
        case(
            "out not creatable",
            &["shear", "--packing", &good, "--out", &under_file],
            2,
            &["cannot create the directory"],
        ),
        shear_on(
            "rrd directory",
            &good,
            &["--rrd", "/nonexistent/dir/x.rrd"],
            2,
            &["--rrd /nonexistent/dir/x.rrd: the directory /nonexistent/dir does not exist"],
        ),
    ];

    let mut failures = Vec::new();
    for c in &cases {
        let (code, stdout, err) = polydem(&c.args);
        println!("{:22} → {code}: {}", c.what, err.trim_end());
        let mut wrong = Vec::new();
        if code != c.code {
            wrong.push(format!("exit status {code}, expected {}", c.code));
        }
        for n in &c.needles {
            if !err.contains(n) {
                wrong.push(format!("{n:?} not in the message"));
            }
        }
        for leak in ["panicked", "RUST_BACKTRACE", "stack backtrace", "internal error"] {
            if err.contains(leak) || stdout.contains(leak) {
                wrong.push(format!("{leak:?} reached the user"));
            }
        }
        if !err.lines().any(|l| l.starts_with("error: ")) {
            wrong.push("no line starts with \"error: \"".into());
        }
        if !wrong.is_empty() {
            failures.push(format!("{}: {}\n{err}", c.what, wrong.join("; ")));
        }
    }
    assert!(cases.len() >= 25, "{} cases", cases.len());
    assert!(!std::path::Path::new(&gen_out).exists(), "a refused generate wrote its output");
    for refused in ["out-dt-1e-3", "out-packing-NaN", "out-velocity-1e9", "out-generated"] {
        assert!(!d.join(refused).exists(), "a refused run created {refused}");
    }
    assert!(failures.is_empty(), "{} of {} cases wrong:\n{}", failures.len(), cases.len(), failures.join("\n"));
    std::fs::remove_dir_all(&d).ok();
}

/// `--overwrite` lets a run go into a directory that holds one (a short run: settle 1000
/// steps, strain 0.001); without it the same command is refused.
#[test]
fn bad_input_overwrite_replaces_an_earlier_run() {
    let d = crate::common::scratch("bad-overwrite");
    std::fs::create_dir_all(&d).unwrap();
    let good = path(&d.join("good.json"));
    packing().write(&good).unwrap();
    let config = path(&d.join("overwrite.toml"));
    std::fs::write(&config, "settle_steps = 1000\nstrain = 0.001\nthreads = 1\n").unwrap();
    let out = path(&d.join("run"));
    let args: Vec<String> = ["shear", "--quiet", "--packing", &good, "--config", &config, "--out", &out]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let (code, _, err) = polydem(&args);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = polydem(&args);
    assert!(code == 2 && err.contains("already holds a run (config.toml, series.csv, summary.json)"), "{err}");
    let mut again = args.clone();
    again.push("--overwrite".into());
    let (code, stdout, err) = polydem(&again);
    assert!(code == 0 && stdout.contains("Completed"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

/// The keys the config reader accepts (and suggests) are exactly the configuration's
/// fields, and a written `config.toml` reads back equal through the same reader.
#[test]
fn bad_input_config_keys_are_the_fields() {
    use polydem::shear::ShearConfig;
    use polydem::shear::config::{KEYS, closest_key};
    let mut c = ShearConfig {
        dt: Some(1e-8),
        settle_friction: Some(0.2),
        spread: Some(2.0),
        packing: Some("p.json".into()),
        rrd: Some("r.rrd".into()),
        vtk: Some("vtk".into()),
        track_band: Some([0.25, 0.75]),
        ..ShearConfig::default()
    };
    let table: toml::Table = toml::from_str(&c.to_toml()).unwrap();
    let mut fields: Vec<&str> = table.keys().map(String::as_str).collect();
    let mut keys = KEYS.to_vec();
    fields.sort_unstable();
    keys.sort_unstable();
    assert_eq!(fields, keys);
    assert_eq!(ShearConfig::from_toml(&c.to_toml()).unwrap(), c);
    c.packing = None;
    let p = packing();
    assert_eq!(ShearConfig::from_toml(&c.to_toml_for(&p)).unwrap(), c);
    for (typo, key) in
        [("veloctiy", "velocity"), ("Strain", "strain"), ("dt-fraction", "dt_fraction"), ("layer", "layers")]
    {
        assert_eq!(closest_key(typo), key, "{typo}");
    }
}
