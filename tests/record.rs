//! Recordings read back: a short shear run writes an `.rrd` and VTK files; the `.rrd` is
//! decoded with `re_log_encoding` (the SDK's exact version) and must hold the documented
//! entity paths, one frame per interval with one outline per grain, the force chains of the
//! contacts above the threshold, and time series equal to `series.csv` at the same steps.

use polydem::measure::MeasureEvery;
use polydem::prelude::*;
use polydem::record::rrd::{RrdOptions, RrdRecorder};
use polydem::record::vtk::COLLECTION;
use polydem::record::{ForceFilter, RecordPlugin};
use polydem::sample::*;
use polydem::shear::recording::series_lines;
use polydem::shear::*;
use rerun::components::{LineStrip2D, Radius, Scalar};
use rerun::log::{Chunk, LogMsg};
use rerun::{LineStrips2D, Scalars, TimelineName};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// 200 grains in 20 × 10 diameters, cells scaled by `scale` about their centroids (0.9 is
/// the loose sample of tests/shear.rs; above 1 neighbours overlap from the start).
fn small_packing(seed: u64, scale: f64) -> Packing {
    crate::common::shrunk_tessellation(200, 20.0, 10.0, seed, scale)
}

fn tmp(name: &str) -> PathBuf {
    crate::common::scratch(&format!("record-{name}"))
}

/// Frame interval of the shared run, steps (a multiple of its sampling interval 20).
const FRAME_EVERY: u64 = 100;

/// A short shear run (brief settling) with `--rrd` and `--vtk`, shared by the tests.
fn recorded_run() -> &'static (RunOutcome, PathBuf) {
    static RUN: OnceLock<(RunOutcome, PathBuf)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tmp("run");
        let cfg = ShearConfig {
            velocity: 1.6,
            strain: 0.05,
            steady_from: 0.0,
            every: 20,
            settle_steps: 2000,
            rrd: Some(dir.join("run.rrd")),
            rrd_every: FRAME_EVERY,
            vtk: Some(dir.join("vtk")),
            threads: 1,
            ..ShearConfig::default()
        };
        let o = run_shear(&cfg, &small_packing(3, 0.9), &dir, false).expect("run");
        (o, dir)
    })
}

/// What a recording holds: the recording store's chunks and what the blueprint store sent.
struct Decoded {
    chunks: Vec<Chunk>,
    blueprint: Vec<Chunk>,
    activated: bool,
    manifests: usize,
}

fn decode(path: &Path) -> Decoded {
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("rrd exists"));
    let mut it = re_log_encoding::DecoderApp::decode_lazy(file);
    let mut d = Decoded { chunks: Vec::new(), blueprint: Vec::new(), activated: false, manifests: 0 };
    for msg in &mut it {
        match msg.expect("decodes") {
            LogMsg::ArrowMsg(store, arrow) => {
                let chunk = Chunk::from_arrow_msg(&arrow).expect("a chunk");
                if store.is_recording() {
                    d.chunks.push(chunk);
                } else {
                    d.blueprint.push(chunk);
                }
            }
            LogMsg::BlueprintActivationCommand(_) => d.activated = true,
            LogMsg::SetStoreInfo(_) => {}
        }
    }
    d.manifests = it.rrd_manifests().expect("footer parses").len();
    d
}

impl Decoded {
    /// Rows of `entity` by step: the strips of each row.
    fn strips(&self, entity: &str) -> BTreeMap<i64, Vec<LineStrip2D>> {
        self.rows(entity, LineStrips2D::descriptor_strips().component)
    }

    fn radii(&self, entity: &str) -> BTreeMap<i64, Vec<Radius>> {
        self.rows(entity, LineStrips2D::descriptor_radii().component)
    }

    fn scalars(&self, entity: &str) -> BTreeMap<i64, f64> {
        let rows: BTreeMap<i64, Vec<Scalar>> = self.rows(entity, Scalars::descriptor_scalars().component);
        rows.into_iter().map(|(k, v)| (k, v[0].0.0)).collect()
    }

    fn rows<C: rerun::Component + Clone>(
        &self,
        entity: &str,
        component: rerun::ComponentIdentifier,
    ) -> BTreeMap<i64, Vec<C>> {
        let step = TimelineName::from("step");
        let mut out = BTreeMap::new();
        for c in self.chunks.iter().filter(|c| c.entity_path().to_string() == format!("/{entity}") && !c.is_static()) {
            let times = c.timelines()[&step].times_raw().to_vec();
            for (t, batch) in times.into_iter().zip(c.iter_component::<C>(component)) {
                assert!(out.insert(t, batch.to_vec()).is_none(), "{entity}: two rows at step {t}");
            }
        }
        out
    }
}

fn series_csv(dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("series.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    (header, rows)
}

#[test]
fn recording_has_the_documented_entity_paths_timelines_blueprint_and_footer() {
    let (o, dir) = recorded_run();
    let d = decode(&dir.join("run.rrd"));
    let paths: BTreeSet<String> = d.chunks.iter().map(|c| c.entity_path().to_string()).collect();
    let mut want: Vec<String> =
        ["cell/grains", "cell/walls", "cell/forces", "cell/fabric", "rose/branch", "rose/isotropic"]
            .map(String::from)
            .into();
    want.extend(series_lines().iter().map(|s| s.path.clone()));
    for p in &want {
        assert!(paths.contains(&format!("/{p}")), "{p} missing; paths: {paths:?}");
    }
    for c in d.chunks.iter().filter(|c| !c.is_static() && !c.entity_path().to_string().starts_with("/__")) {
        let names: BTreeSet<String> = c.timelines().keys().map(|k| k.to_string()).collect();
        assert_eq!(names, ["sim_time", "step"].map(String::from).into(), "{}", c.entity_path());
        let sim = &c.timelines()[&TimelineName::from("sim_time")];
        assert_eq!(sim.timeline().typ(), rerun::time::TimeType::DurationNs);
    }
    assert!(!d.blueprint.is_empty() && d.activated, "the blueprint is in the file and activated");
    assert!(d.manifests > 0, "the file ends with its footer");
    assert_eq!(o.recording[0].frames as usize, d.strips("cell/grains").len());
}

#[test]
fn every_time_series_view_of_the_blueprint_opens_on_the_whole_run() {
    use rerun::external::re_sdk_types::blueprint::archetypes::{TimeAxis, ViewBlueprint};
    use rerun::external::re_sdk_types::blueprint::components::{TimeRange, ViewClass};
    let (_, dir) = recorded_run();
    let d = decode(&dir.join("run.rrd"));
    let mut plots = BTreeSet::new();
    let mut ranges = BTreeMap::new();
    for c in &d.blueprint {
        let path = c.entity_path().to_string();
        for class in c.iter_component::<ViewClass>(ViewBlueprint::descriptor_class_identifier().component) {
            if class.iter().any(|k| k.0.as_str() == "TimeSeries") {
                plots.insert(path.clone());
            }
        }
        for r in c.iter_component::<TimeRange>(TimeAxis::descriptor_view_range().component) {
            ranges.insert(path.trim_end_matches("/TimeAxis").to_string(), r.to_vec());
        }
    }
    // One plot per group of series (the second component of their entity path).
    let groups: BTreeSet<String> = series_lines().iter().map(|l| l.path.split('/').take(2).collect()).collect();
    assert_eq!(plots.len(), groups.len(), "{plots:?}");
    // The viewer's own default for a sequence timeline longer than 2000 steps is the 2000
    // steps around the cursor; each plot's time axis is set to the whole timeline instead.
    for p in &plots {
        assert_eq!(ranges.get(p).map(|r| r.len()), Some(1), "{p} has one view range");
        let whole = rerun::external::re_sdk_types::datatypes::TimeRange::EVERYTHING;
        assert!(ranges[p][0].0 == whole, "{p}: {:?}", ranges[p]);
    }
}

#[test]
fn one_frame_per_interval_with_one_outline_per_grain() {
    let (o, dir) = recorded_run();
    let d = decode(&dir.join("run.rrd"));
    let (free, walls) = (d.strips("cell/grains"), d.strips("cell/walls"));
    // Frames in the steps completing a multiple of the interval during the shear phase.
    let (first, last) = (o.settle_steps, o.settle_steps + o.steps);
    let expected: Vec<i64> = (first / FRAME_EVERY + 1..=last / FRAME_EVERY).map(|k| (k * FRAME_EVERY) as i64).collect();
    assert_eq!(free.keys().copied().collect::<Vec<_>>(), expected);
    assert_eq!(walls.keys().copied().collect::<Vec<_>>(), expected);
    for (step, strips) in &free {
        assert_eq!(strips.len() + walls[step].len(), o.grains, "step {step}");
        for s in strips {
            assert!(s.0.len() >= 4 && s.0.first() == s.0.last(), "outlines are closed");
        }
    }
    assert!(walls.values().all(|w| w.len() == walls[&expected[0]].len() && !w.is_empty()));
    assert_eq!(d.strips("cell/fabric").len(), expected.len());
    assert_eq!(d.strips("rose/branch").len(), expected.len());
}

#[test]
fn recorded_scalars_equal_the_series_csv_values_at_the_same_steps() {
    let (o, dir) = recorded_run();
    let d = decode(&dir.join("run.rrd"));
    let (header, rows) = series_csv(dir);
    assert_eq!(rows.len(), o.samples.len());
    for line in series_lines() {
        let (column, path) = (line.column.as_str(), line.path.as_str());
        let k = header.iter().position(|h| h == column).unwrap();
        let got = d.scalars(path);
        let csv: BTreeMap<i64, f64> = rows.iter().map(|r| (r[0] as i64, r[k])).collect();
        assert_eq!(got.keys().collect::<Vec<_>>(), csv.keys().collect::<Vec<_>>(), "{column}: steps");
        for (step, v) in &got {
            // series.csv holds 11 significant digits; the run's own rows are exact.
            let exact = o.samples.iter().find(|r| r[0] as i64 == *step).unwrap()[k];
            assert_eq!(v.to_bits(), exact.to_bits(), "{column} at {step}");
            assert!(
                (v - csv[step]).abs() <= 1e-10 * csv[step].abs().max(1e-300),
                "{column} at {step}: {v} vs {}",
                csv[step]
            );
        }
    }
}

#[test]
fn force_chain_segments_are_the_contacts_above_the_mean_with_radius_proportional_to_the_force() {
    let dir = tmp("threshold");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("threshold.rrd");
    let mut cell =
        build_shear_cell(&ShearConfig { threads: 1, ..ShearConfig::default() }, &small_packing(4, 1.01)).unwrap();
    cell.sim.world.insert_resource(MeasureEvery(25));
    let options = RrdOptions { every: 50, forces: ForceFilter::AboveMean, ..RrdOptions::default() };
    cell.sim.world.insert_resource(RrdRecorder::create(&path, options).unwrap());
    let mut expected: BTreeMap<i64, Vec<f64>> = BTreeMap::new();
    for _ in 0..600 {
        cell.sim.step();
        let step = cell.sim.clock().step;
        if step.is_multiple_of(50) {
            let f: Vec<f64> = cell.sim.world.query::<&ContactForce>().iter(&cell.sim.world).map(|c| c.normal).collect();
            let mean = f.iter().sum::<f64>() / f.len() as f64;
            expected.insert(step as i64, f.into_iter().filter(|x| *x > mean).collect());
        }
    }
    let rec = cell.sim.world.remove_resource::<RrdRecorder>().unwrap();
    rec.finish().unwrap();
    let d = decode(&path);
    let (strips, radii) = (d.strips("cell/forces"), d.radii("cell/forces"));
    assert_eq!(strips.keys().collect::<Vec<_>>(), expected.keys().collect::<Vec<_>>());
    let mut factors = Vec::new();
    for (step, forces) in &expected {
        assert!(!forces.is_empty(), "contacts at step {step}");
        assert_eq!(strips[step].len(), forces.len(), "segments at step {step}");
        assert!(strips[step].iter().all(|s| s.0.len() == 2));
        // Radius ∝ f_n with one factor for the whole recording (scene units, m).
        let mut r: Vec<f64> = radii[step].iter().map(|r| r.0.0 as f64).collect();
        let mut f = forces.clone();
        r.sort_by(f64::total_cmp);
        f.sort_by(f64::total_cmp);
        for (r, f) in r.iter().zip(&f) {
            factors.push(r / f);
        }
    }
    let f0 = factors[0];
    assert!(factors.iter().all(|k| (k / f0 - 1.0).abs() < 1e-5), "radius/force varies: {factors:?}");
}

/// The collection at `pvd` as VTK's own reader decodes it (`scripts/vtk_read.py`, which
/// installs VTK's Python package when it is missing).
fn vtk_read(pvd: &Path) -> serde_json::Value {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/vtk_read.py");
    let out = std::process::Command::new("python3").arg(script).arg(pvd).output().expect("python3 runs");
    assert!(out.status.success(), "vtk_read.py failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("vtk_read.py prints JSON")
}

/// A cell-data array of a file read by [`vtk_read`]: its VTK type and values.
fn cell_array<'a>(file: &'a serde_json::Value, name: &str, comps: u64) -> (&'a str, Vec<f64>) {
    let a = &file["cell_data"][name];
    assert_eq!(a["components"].as_u64(), Some(comps), "{name}");
    let values = a["values"].as_array().unwrap_or_else(|| panic!("{name} missing")).iter();
    (a["type"].as_str().unwrap(), values.map(|v| v.as_f64().unwrap()).collect())
}

/// The cells of a file read by [`vtk_read`] as lists of points in the recording's display
/// coordinates (`[x as f32, −y as f32]`, as bits), each list sorted, the lists sorted.
fn display_cells(file: &serde_json::Value, kind: &str) -> Vec<Vec<[u32; 2]>> {
    let points = file["points"].as_array().unwrap();
    let mut cells: Vec<Vec<[u32; 2]>> = file[kind]
        .as_array()
        .unwrap()
        .iter()
        .map(|cell| {
            let mut c: Vec<[u32; 2]> = cell
                .as_array()
                .unwrap()
                .iter()
                .map(|k| {
                    let p = &points[k.as_u64().unwrap() as usize];
                    assert_eq!(p[2].as_f64(), Some(0.0), "z = 0");
                    [(p[0].as_f64().unwrap() as f32).to_bits(), (-p[1].as_f64().unwrap() as f32).to_bits()]
                })
                .collect();
            c.sort();
            c
        })
        .collect();
    cells.sort();
    cells
}

/// Strips of the recording in the same form (a closed outline without its repeated point).
fn display_strips<'a>(strips: impl Iterator<Item = &'a LineStrip2D>, closed: bool) -> Vec<Vec<[u32; 2]>> {
    let mut cells: Vec<Vec<[u32; 2]>> = strips
        .map(|s| {
            let n = s.0.len() - usize::from(closed);
            let mut c: Vec<[u32; 2]> = s.0[..n].iter().map(|p| [p.0[0].to_bits(), p.0[1].to_bits()]).collect();
            c.sort();
            c
        })
        .collect();
    cells.sort();
    cells
}

#[test]
fn vtk_files_read_by_vtk_itself_hold_the_grains_and_contacts_the_recording_draws() {
    let (o, dir) = recorded_run();
    let read = vtk_read(&dir.join("vtk").join(COLLECTION));
    let files = read["files"].as_array().unwrap();
    assert_eq!(files.len(), 2 * o.recording[1].frames as usize);
    assert!(files.len() >= 2 * 10, "at least ten frames: {}", files.len());
    let d = decode(&dir.join("run.rrd"));
    let (outlines, walls, forces) = (d.strips("cell/grains"), d.strips("cell/walls"), d.strips("cell/forces"));
    for pair in files.chunks(2) {
        let (grains, contacts) = (&pair[0], &pair[1]);
        assert_eq!((grains["part"].as_u64(), contacts["part"].as_u64()), (Some(0), Some(1)));
        assert_eq!(grains["timestep"], contacts["timestep"]);
        let name = contacts["file"].as_str().unwrap();
        let step: i64 = name.trim_start_matches("contacts_").trim_end_matches(".vtp").parse().unwrap();
        // One polygon per grain, ids 0..n, the documented types.
        assert_eq!(grains["polys"].as_array().unwrap().len(), o.grains);
        let (ty, ids) = cell_array(grains, "id", 1);
        assert_eq!(ty, "int");
        assert_eq!(ids.iter().map(|x| *x as u64).collect::<BTreeSet<_>>(), (0..o.grains as u64).collect());
        for (name, comps) in [("velocity", 3), ("angular_velocity", 1), ("rotation", 1)] {
            let (ty, v) = cell_array(grains, name, comps);
            assert_eq!((ty, v.len()), ("float", comps as usize * o.grains), "{name}");
        }
        let (ty, wall) = cell_array(grains, "wall", 1);
        assert_eq!(ty, "unsigned char");
        let wall_grains = wall.iter().filter(|w| **w == 1.0).count();
        // The polygons are the recording's outlines of this frame (free grains and walls),
        // vertex for vertex, bit for bit (both are the state rounded to f32).
        let drawn = display_strips(outlines[&step].iter().chain(&walls[&step]), true);
        assert_eq!(walls[&step].len(), wall_grains);
        assert_eq!(display_cells(grains, "polys"), drawn, "outlines at step {step}");
        // One line per contact: the recording's force chains (filter: all), end for end.
        let lines = contacts["lines"].as_array().unwrap().len();
        assert_eq!(lines, forces[&step].len(), "step {step}");
        assert_eq!(display_cells(contacts, "lines"), display_strips(forces[&step].iter(), false));
        for name in ["f_n", "f_t"] {
            let (ty, v) = cell_array(contacts, name, 1);
            assert_eq!((ty, v.len()), ("float", lines), "{name}");
        }
    }
}

#[test]
fn record_plugin_adds_no_ambiguity() {
    let mut b = SimulationBuilder::new(SimParams::default());
    b.spawn_grain(GrainSpec::new(regular_polygon(6, 5e-4, 0.0).vertices));
    b.add_plugin(RecordPlugin);
    b.deny_ambiguities(true);
    b.build().expect("no ambiguity");
}

#[test]
fn ctrl_c_during_shear_leaves_a_complete_recording_with_its_footer() {
    let dir = tmp("sigint");
    std::fs::create_dir_all(&dir).unwrap();
    let packing = dir.join("packing.json");
    small_packing(5, 0.9).write(&packing).unwrap();
    let config = dir.join("config.toml");
    std::fs::write(&config, "settle_steps = 1000\nstrain = 20.0\nvelocity = 1.6\nthreads = 1\nevery = 20\n").unwrap();
    let rrd = dir.join("out/int.rrd");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_polydem"))
        .args(["shear", "--quiet", "--config", &config.to_string_lossy(), "--packing", &packing.to_string_lossy()])
        .args(["--out", &dir.join("out").to_string_lossy(), "--rrd", &rrd.to_string_lossy(), "--rrd-every", "100"])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until frames are being written, then interrupt.
    let start = std::time::Instant::now();
    while std::fs::metadata(&rrd).map_or(0, |m| m.len()) < 200_000 {
        assert!(start.elapsed().as_secs() < 120, "no recording after 120 s");
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    // SAFETY: sending a signal to our own child process.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    // Exit code 3: stopped by a signal, checkpoint written.
    assert!(out.status.code() == Some(3) && stdout.contains("Interrupted"), "{stdout}");
    let d = decode(&rrd);
    assert!(d.manifests > 0, "the interrupted file ends with its footer");
    assert!(!d.strips("cell/grains").is_empty());
}
