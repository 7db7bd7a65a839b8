//! Studies (`polydem study`): the expansion of axes × rows and the directory names; a
//! four-run tiny study through the binary with `--jobs 2`; a rerun skips the finished runs;
//! two collections are byte-identical; a study stopped by SIGTERM resumes, and its
//! collected table equals that of a study that never stopped.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use polydem::study::Study;

fn tmp(name: &str) -> PathBuf {
    let d = crate::common::scratch(&format!("study-{name}"));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Two tiny packings, seeds 1 and 2 (`p-s1.json`, `p-s2.json`).
fn packings() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = tmp("packings");
        for s in [1, 2] {
            crate::common::shrunk_tessellation(200, 20.0, 10.0, s, 0.9)
                .write(dir.join(format!("p-s{s}.json")))
                .unwrap();
        }
        dir
    })
}

/// A study of four tiny runs (seed × friction) writing into `out`, as file `dir/tiny.toml`.
fn tiny_study(dir: &Path, out: &Path) -> PathBuf {
    let file = dir.join("tiny.toml");
    let text = format!(
        "out = \"{}\"\n[base]\nvelocity = 1.6\nstrain = 0.3\nsteady_from = 0.1\nevery = 20\nsettle_steps = 2000\n\
         threads = 1\npacking = \"{}/p-s{{seed}}.json\"\n[axes]\nseed = [1, 2]\nfriction = [0.3, 0.5]\n",
        out.display(),
        packings().display()
    );
    std::fs::write(&file, text).unwrap();
    file
}

fn polydem() -> Command {
    Command::new(env!("CARGO_BIN_EXE_polydem"))
}

fn study(args: &[&str], file: &Path) -> std::process::Output {
    polydem().arg("study").arg(args[0]).arg(file).args(&args[1..]).output().unwrap()
}

fn ok(o: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(0), "{err}");
    err
}

/// The uninterrupted study: its file and output directory.
fn straight() -> &'static (PathBuf, PathBuf) {
    static RUN: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tmp("straight");
        let out = dir.join("out");
        let file = tiny_study(&dir, &out);
        let err = ok(&study(&["run", "--jobs", "2", "--report-every", "0.5"], &file));
        assert!(err.contains("4/4 completed"), "{err}");
        (file, out)
    })
}

#[test]
fn study_expansion_of_axes_and_rows_names_directories() {
    let text = "out = \"o\"\n[base]\nstrain = 1\n[axes]\nfriction = [0.3, 0.5]\nvelocity = [0.1, 0.4]\n\
                [[rows]]\nname = \"iso\"\npacking = \"data/packing-iso-1500-s1.json\"\n\
                [[rows]]\naspect = 2.3\norientation = \"H\"\n";
    let s = Study::parse(text, Path::new("x.toml")).unwrap();
    assert_eq!(s.runs.len(), 8);
    let names: Vec<&str> = s.runs.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(
        &names[..4],
        [
            "iso_friction-0.3_velocity-0.1",
            "iso_friction-0.3_velocity-0.4",
            "iso_friction-0.5_velocity-0.1",
            "iso_friction-0.5_velocity-0.4"
        ]
    );
    assert_eq!(names[4], "aspect-2.3_orientation-H_friction-0.3_velocity-0.1");
    let r = &s.runs[6];
    assert_eq!((r.config.friction, r.config.velocity, r.config.aspect), (0.5, 0.1, 2.3));
    assert_eq!(r.config.strain, 1.0);
    assert_eq!(r.config.steady_from, 0.5, "steady_from defaults to half the strain, as with --config");
    assert_eq!(r.dir, Path::new("o").join(&r.name));
    assert_eq!(s.runs[1].config.packing.as_deref(), Some(Path::new("data/packing-iso-1500-s1.json")));
    // Axes only; a template; no axes and no rows: one run.
    let s =
        Study::parse("[base]\npacking = \"p-s{seed}.json\"\n[axes]\nseed = [3, 4]\n", Path::new("d/s.toml")).unwrap();
    assert_eq!(s.out, Path::new("out/s"));
    assert_eq!(s.runs[1].config.packing.as_deref(), Some(Path::new("p-s4.json")));
    assert_eq!(s.runs[1].name, "seed-4");
    assert_eq!(Study::parse("", Path::new("e.toml")).unwrap().runs[0].name, "run");
    // Refusals name the key.
    let list = (1..=20).map(|k| format!("{}.0", k)).collect::<Vec<_>>().join(", ");
    let big_axes =
        &format!("[axes]\nstrain = [{list}]\nvelocity = [{list}]\nfriction = [{list}]\nsettle_steps = [{list}]\n");
    for (text, needle) in [
        ("[axes]\nfrikshun = [0.3]\n", "frikshun"),
        ("[base]\nstrian = 1\n", "`strain`"),
        ("strain = 1\n", "under [base]"),
        ("[axes]\nfriction = []\n", "axes.friction"),
        ("[axes]\nfriction = [\"a\"]\n", "friction"),
        ("[axes]\nfriction = [-1.0]\n", "friction"),
        ("[axes]\nfriction = [0.3]\n[[rows]]\nfriction = 0.5\n", "rows[0].friction"),
        ("[[rows]]\nname = \"a\"\n[[rows]]\nname = \"a\"\n", "share the directory `a`"),
        ("[base]\npacking = \"p{sed}.json\"\n", "{sed}"),
        // 20⁴ = 160 000 combinations, over the 100 000 a study may hold: refused before any
        // is made (long axes would otherwise expand to any number of runs).
        (big_axes, "more than 100000 runs"),
    ] {
        let e = Study::parse(text, Path::new("b.toml")).unwrap_err();
        assert!(e.contains(needle), "{text}: {e}");
    }
    // Through the binary: exit 2, no panic.
    let dir = tmp("bad");
    std::fs::write(dir.join("bad.toml"), "[axes]\nfrikshun = [0.3]\n").unwrap();
    let o = study(&["run"], &dir.join("bad.toml"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("frikshun") && !err.contains("panicked"), "{err}");
}

#[test]
fn study_run_jobs_2_rerun_skips_and_collect_is_deterministic() {
    let (file, out) = straight();
    let s = Study::read(file).unwrap();
    for r in &s.runs {
        let summary = std::fs::read_to_string(r.dir.join("summary.json")).unwrap();
        assert!(summary.contains("\"ending\": \"completed\""), "{}", r.name);
        let cfg = polydem::shear::ShearConfig::from_toml(&std::fs::read_to_string(r.dir.join("config.toml")).unwrap())
            .unwrap();
        assert_eq!(cfg.friction, r.config.friction, "config.toml is the one it ran with");
    }
    let mtime = |p: &Path| std::fs::metadata(p).unwrap().modified().unwrap();
    let before: Vec<_> = s.runs.iter().map(|r| mtime(&r.dir.join("series.csv"))).collect();
    let err = ok(&study(&["run", "--jobs", "2"], file));
    assert!(err.contains("4 completed before, 0 to run"), "{err}");
    let after: Vec<_> = s.runs.iter().map(|r| mtime(&r.dir.join("series.csv"))).collect();
    assert_eq!(before, after, "finished runs are not run again");
    let status = String::from_utf8_lossy(&study(&["status"], file).stdout).into_owned();
    assert!(status.contains("4/4 completed"), "{status}");
    ok(&study(&["collect"], file));
    let first: Vec<Vec<u8>> = ["collected.csv", "collected.md", "collected_seeds.csv"]
        .iter()
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .collect();
    ok(&study(&["collect"], file));
    for (i, f) in ["collected.csv", "collected.md", "collected_seeds.csv"].iter().enumerate() {
        assert_eq!(first[i], std::fs::read(out.join(f)).unwrap(), "{f} differs between two collections");
    }
    let csv = String::from_utf8(first[0].clone()).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    assert!(csv.lines().nth(1).unwrap().starts_with("friction-0.3_seed-1,0.3,1,completed,"), "{csv}");
    let seeds = String::from_utf8(first[2].clone()).unwrap();
    assert_eq!(seeds.lines().count(), 3, "two groups of two seeds: {seeds}");
    assert!(seeds.lines().nth(1).unwrap().starts_with("friction-0.3,0.3,2,2,"), "{seeds}");
}

#[test]
fn study_stopped_by_sigterm_resumes_to_the_same_table() {
    let dir = tmp("stopped");
    let out = dir.join("out");
    let file = tiny_study(&dir, &out);
    let child = polydem()
        .args(["study", "run", "--jobs", "2"])
        .arg(&file)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Stop once the first run is shearing.
    let series = out.join("friction-0.3_seed-1").join("series.csv");
    let t0 = Instant::now();
    while std::fs::read_to_string(&series).map_or(true, |s| s.lines().count() < 4) {
        assert!(t0.elapsed().as_secs() < 120, "the study never started shearing");
        std::thread::sleep(Duration::from_millis(10));
    }
    // SAFETY: a signal to our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("stop requested") && !err.contains("panicked"), "{err}");
    let status = String::from_utf8_lossy(&study(&["status"], &file).stdout).into_owned();
    assert!(status.contains("running or stopped"), "a run was cut: {status}");
    assert!(!status.contains("4/4 completed"), "{status}");
    let err = ok(&study(&["run", "--jobs", "2"], &file));
    assert!(err.contains("resumed"), "{err}");
    ok(&study(&["collect"], &file));
    // The uninterrupted study's tables, computed here (the other test writes its files).
    let (csv, md, seeds) = polydem::study::collect::tables(&Study::read(&straight().0).unwrap());
    assert_eq!(std::fs::read_to_string(out.join("collected.csv")).unwrap(), csv);
    assert!(std::fs::read_to_string(out.join("collected.md")).unwrap().contains(&md));
    assert_eq!(std::fs::read_to_string(out.join("collected_seeds.csv")).unwrap(), seeds.unwrap().0);
}

#[test]
fn the_papers_campaign_files_hold_the_papers_values() {
    // The campaign as data (docs/reproduction.md): five orientation runs to γ = 35 at
    // 0.4 m/s with the window γ = 10–35, the seeds study at the paper's 0.1 m/s to γ = 10,
    // all at Δt = t_c/50, the paper's material and pressure (model notes: μ 0.5,
    // k_n 1.6e8 N/m, p = 1.6e5 N/m, ρ = 2500 kg/m², d = 1 mm), each in its one-run file and
    // in the study files alike.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let paper = |c: &polydem::shear::ShearConfig, what: &str| {
        assert_eq!((c.friction, c.normal_stiffness, c.pressure), (0.5, 1.6e8, 1.6e5), "{what}: material");
        assert_eq!((c.density, c.diameter, c.dt_fraction, c.threads), (2500.0, 1e-3, 0.02, 1), "{what}: grains, Δt");
        assert_eq!((c.width, c.height), (50.0, 30.0), "{what}: cell");
    };
    let study = Study::read(&root.join("studies/paper.toml")).unwrap();
    let names: Vec<&str> = study.runs.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["iso", "V", "H", "HR", "VR"]);
    for (run, file) in study.runs.iter().zip(["iso", "v23", "h23", "hr23", "vr23"]) {
        let text = std::fs::read_to_string(root.join(format!("studies/paper/{file}.toml"))).unwrap();
        let one = polydem::shear::ShearConfig::from_toml(&text).unwrap();
        for c in [&run.config, &one] {
            paper(c, file);
            assert_eq!((c.velocity, c.strain, c.steady_from), (0.4, 35.0, 10.0), "{file}: protocol");
            assert_eq!((c.aspect, c.orientation.as_str()), (one.aspect, one.orientation.as_str()), "{file}");
            assert_eq!(c.packing, one.packing, "{file}: packing");
        }
        assert_eq!(one.particles, if file.starts_with('h') { 1485 } else { 1500 }, "{file}");
        assert_eq!(one.aspect, if file == "iso" { 1.0 } else { 2.3 }, "{file}");
    }
    let seeds = Study::read(&root.join("studies/paper-seeds.toml")).unwrap();
    assert_eq!(seeds.runs.len(), 6);
    for run in &seeds.runs {
        let c = &run.config;
        paper(c, &run.name);
        assert_eq!((c.velocity, c.strain, c.steady_from, c.particles), (0.1, 10.0, 5.0, 1500), "{}", run.name);
        assert!(c.packing.is_none(), "{}: generated from its seed", run.name);
    }
    let seed_set: Vec<(String, u64)> =
        seeds.runs.iter().map(|r| (r.config.orientation.clone(), r.config.seed)).collect();
    for o in ["iso", "V"] {
        for s in 1..=3 {
            assert!(seed_set.contains(&(o.to_string(), s)), "{o} seed {s}");
        }
    }
    // The runs from packings without tessellation memory (docs/validation.md §3): the
    // campaign's protocol, and every generated sample made with the mixed preparation.
    for (file, runs) in [("mixed", 2), ("mixed-seeds", 4), ("mixed-heights", 2)] {
        let study = Study::read(&root.join(format!("studies/{file}.toml"))).unwrap();
        assert_eq!(study.runs.len(), runs, "{file}");
        for run in &study.runs {
            let c = &run.config;
            assert_eq!((c.friction, c.normal_stiffness, c.pressure), (0.5, 1.6e8, 1.6e5), "{file}: material");
            assert_eq!((c.velocity, c.strain, c.steady_from, c.dt_fraction), (0.4, 35.0, 10.0, 0.02), "{file}");
            match &c.packing {
                Some(p) => assert!(p.to_string_lossy().contains("-mixed-"), "{file}: {}", p.display()),
                None => assert_eq!((c.spread, c.agitation, c.hold_rotations), (Some(2.0), 6.0, true), "{file}"),
            }
        }
    }
}
