//! Throughput of the time step, in particle-steps per second (medians of repeated runs),
//! measured side by side in one run:
//!
//! * `dense`: a dense packing of 1500 Voronoi grains (every cell enlarged by 0.2 %, so each
//!   grain overlaps all its neighbours), periodic in x, no walls;
//! * `shear`: the shear phase of the shipped packing `data/packing-iso-1500-s1.json` in the
//!   paper's cell (walls at ±v/2, μ = 0.5), measuring every 80 steps as the default run does,
//!   and without measurements;
//! * `compose`: the shipped packing's grains alone, and composed into experiments — with a
//!   pair hook that changes nothing, with a per-step body-force system that adds 0 N, inside
//!   a `WallBox` with velocity-driven walls, and with stress-servo walls — each against the
//!   grains alone;
//! * `sweep`: the dense packing at 1 500, 6 000, 24 000, 96 000 and 1 000 000 grains, each
//!   size in its own process so its memory can be read: the live heap per grain after the
//!   timed steps (counted by this binary's allocator), the engine's share by structure
//!   ([`Engine::heap_bytes`](polydem::engine::Engine::heap_bytes)), the rest (the ECS and its
//!   tables) and the peak resident memory. `SWEEP` (e.g. `1500,96000`) chooses the sizes.
//!
//! Run: `cargo bench --bench step` (all parts) or `BENCH=compose cargo bench --bench step`;
//! `REPEATS` (default 5) sets the repetitions per median.

use polydem::experiment::{Drive, WallBox, spawn_packing};
use polydem::measure::MeasureEvery;
use polydem::prelude::*;
use polydem::sample::{Packing, TessellationParams, tessellate};
use polydem::shear::{ShearConfig, build_shear_cell_with};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// The system allocator, counting the live heap bytes.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size(), Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size(), Ordering::Relaxed);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LIVE.fetch_add(new_size, Ordering::Relaxed);
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn dense(n: usize, threads: usize) -> Simulation {
    let (nx, ny) = lattice(n);
    let tp = TessellationParams { n_grains: nx * ny, width_d: nx as f64, height_d: ny as f64, ..Default::default() };
    let t = tessellate(&tp).expect("tessellation");
    let params = SimParams {
        threads,
        periodic_x: Some(PeriodicX { x_min: 0.0, width: t.domain.width }),
        background_damping: 12.0,
        ..SimParams::default()
    };
    let mut b = SimulationBuilder::new(params);
    for poly in &t.cells {
        let c = polygon_centroid(&poly.vertices);
        let v: Vec<DVec2> = poly.vertices.iter().map(|p| c + (*p - c) * 1.002).collect();
        b.spawn_grain(GrainSpec::new(v));
    }
    b.build().expect("builds")
}

/// A 5 : 3 lattice of about `n` sites.
fn lattice(n: usize) -> (usize, usize) {
    let ny = ((n as f64 * 3.0 / 5.0).sqrt()).round() as usize;
    (n.div_ceil(ny), ny)
}

fn shear(threads: usize, measure: bool) -> Simulation {
    let packing =
        Packing::read(concat!(env!("CARGO_MANIFEST_DIR"), "/data/packing-iso-1500-s1.json")).expect("packing");
    let cfg = ShearConfig { threads, ..ShearConfig::default() };
    let mut c = build_shear_cell_with(&cfg, &packing, SimulationBuilder::new).expect("cell");
    let v = cfg.velocity;
    c.sim.world.get_mut::<Wall>(c.top).unwrap().x = AxisControl::Velocity(-0.5 * v);
    c.sim.world.get_mut::<Wall>(c.bottom).unwrap().x = AxisControl::Velocity(0.5 * v);
    c.sim.world.insert_resource(MeasureEvery(if measure { 80 } else { 0 }));
    c.sim
}

/// Median rate over `repeats` fresh simulations: `warm` steps untimed, then `steps` timed
/// in calls of `chunk` steps.
fn rate(mut make: impl FnMut() -> Simulation, warm: u64, steps: u64, chunk: u64, repeats: usize) -> (f64, usize) {
    let mut rates = Vec::new();
    let mut grains = 0;
    for _ in 0..repeats {
        let mut sim = make();
        sim.run(warm);
        grains = sim.world.query::<&ParticleId>().iter(&sim.world).count();
        let t0 = Instant::now();
        let mut done = 0;
        while done < steps {
            let k = chunk.min(steps - done);
            sim.run(k);
            done += k;
        }
        rates.push((grains as u64 * steps) as f64 / t0.elapsed().as_secs_f64());
        if let Some(e) = sim.world.get_resource::<polydem::engine::Engine>()
            && std::env::var("PHASES").is_ok()
        {
            let total: f64 = e.phase_seconds.iter().sum();
            let share: Vec<String> = e.phase_seconds.iter().map(|t| format!("{:.0}%", 100.0 * t / total)).collect();
            let all: u64 = e.pair_outcomes.iter().sum();
            let o: Vec<String> =
                e.pair_outcomes.iter().map(|n| format!("{:.1}%", 100.0 * *n as f64 / all as f64)).collect();
            eprintln!(
                "phases (predict, list, pairs, gather+correct, write ECS, read ECS): {}; {} pairs; outcomes (skipped, circles apart, clipped apart, contact detected, contained, contact from kept crossings): {}; {} list builds",
                share.join(" "),
                e.pair_count(),
                o.join(" "),
                e.rebuilds
            );
        }
    }
    rates.sort_by(|a, b| a.total_cmp(b));
    (rates[rates.len() / 2], grains)
}

/// What the grains of the shipped packing are composed into (`compose`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Composition {
    Alone,
    /// The box's four rectangles as plain grains of enormous mass (no wall machinery): the
    /// confined workload of a box, the baseline of the two box cases.
    HeavyRectangles,
    Hook,
    BodySystem,
    /// The same body force over the parallel view.
    ParallelBodySystem,
    VelocityBox,
    ServoBox,
}

/// A pair hook that changes nothing (it subtracts 0 N).
struct NoOpHook;

impl PairHook for NoOpHook {
    fn modify(&self, c: &mut ContactMut, _: &Kinematics) {
        c.normal -= 0.0;
    }
}

/// A per-step body force of 0 N on every free grain.
fn zero_body_force(mut engine: ResMut<Engine>) {
    for mut g in engine.grains_mut().filter(|g| g.is_free()) {
        g.add_force(DVec2::ZERO);
    }
}

/// [`zero_body_force`] over [`Engine::par_grains_mut`].
fn zero_body_force_parallel(mut engine: ResMut<Engine>) {
    engine.par_grains_mut().filter(|g| g.is_free()).for_each(|mut g| g.add_force(DVec2::ZERO));
}

/// The shipped packing's grains, shaken (0.1 m/s in a direction per grain), in `c`.
fn composed(threads: usize, c: Composition) -> Simulation {
    let packing =
        Packing::read(concat!(env!("CARGO_MANIFEST_DIR"), "/data/packing-iso-1500-s1.json")).expect("packing");
    let mut b = SimulationBuilder::new(SimParams { threads, background_damping: 12.0, ..SimParams::default() });
    for (k, e) in spawn_packing(&mut b, &packing).into_iter().enumerate() {
        b.world.get_mut::<Velocity>(e).unwrap().0 = DVec2::from_angle(k as f64) * 0.1;
    }
    let size = DVec2::new(packing.domain.width, packing.domain.height);
    let walls = WallBox::around(DVec2::ZERO, size).thickness(0.5 * packing.mean_diameter);
    match c {
        Composition::Alone => {}
        Composition::Hook => {
            b.add_pair_hook(NoOpHook);
        }
        Composition::BodySystem => {
            b.add_systems(zero_body_force.in_set(ForceSystems::Body));
        }
        Composition::ParallelBodySystem => {
            b.add_systems(zero_body_force_parallel.in_set(ForceSystems::Body));
        }
        Composition::HeavyRectangles => {
            let bw = walls.spawn(&mut b);
            for (m, w) in bw.members.into_iter().zip(bw.walls()) {
                b.world.entity_mut(m).remove::<WallMember>();
                b.world.despawn(w);
                b.world.get_mut::<Mass>(m).unwrap().0 = 1e20;
                b.world.get_mut::<MomentOfInertia>(m).unwrap().0 = 1e20;
            }
            b.world.remove_resource::<polydem::experiment::BoxWalls>();
        }
        Composition::VelocityBox => {
            walls.sides(Drive::Velocity(0.0)).ends(Drive::Velocity(0.0)).spawn(&mut b);
        }
        Composition::ServoBox => {
            let servo = Drive::Stress { sigma: 1.6e5, relax_speed: 5.0 };
            walls.sides(servo).ends(servo).spawn(&mut b);
        }
    }
    b.build().expect("builds")
}

fn n_grains(sim: &mut Simulation) -> usize {
    sim.world.query::<&ParticleId>().iter(&sim.world).count()
}

fn peak_rss_kb() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    // Child process of the sweep: `--sweep-one N THREADS`.
    if let Some(k) = args.iter().position(|a| a == "--sweep-one") {
        let n: usize = args[k + 1].parse().unwrap();
        let threads: usize = args[k + 2].parse().unwrap();
        // The same steps at every size (the packing relaxes as it runs, so the workload
        // changes with time, not with N): past the first detections, then 300 timed.
        // 300 timed steps after 100; the median of 3 (one run from 200 000 grains); the
        // memory is the last simulation's, after its steps.
        let repeats = if n >= 200_000 { 1 } else { 3 };
        let (mut rates, mut last) = (Vec::new(), None);
        for _ in 0..repeats {
            // The previous simulation is freed first, so the peak RSS is one simulation's.
            drop(last.take());
            let mut sim = dense(n, threads);
            sim.run(100);
            let t0 = Instant::now();
            sim.run(300);
            rates.push(300.0 * n_grains(&mut sim) as f64 / t0.elapsed().as_secs_f64());
            last = Some(sim);
        }
        rates.sort_by(|a, b| a.total_cmp(b));
        let (r, mut sim) = (rates[rates.len() / 2], last.expect("one run"));
        let grains = n_grains(&mut sim);
        let live = LIVE.load(Ordering::Relaxed) as f64 / grains as f64;
        let parts = sim.world.resource::<Engine>().heap_bytes();
        let engine: usize = parts.iter().map(|p| p.1).sum();
        let per = |b: usize| b as f64 / grains as f64;
        println!(
            "{grains} {threads} {r:.6e} {:.3} {live:.1} {:.1}",
            peak_rss_kb() * 1024.0 / grains as f64,
            per(engine)
        );
        for (name, b) in parts {
            println!("part {:.1} {name}", per(b));
        }
        return;
    }
    // One run of the shear phase, for profilers: `--profile-shear STEPS THREADS [MODE]`, MODE
    // `sample` (default: measuring every 80 steps), `sync` (run(80) calls, no measuring: a
    // synchronisation with the ECS every 80 steps) or `none` (one run call, no measuring).
    if let Some(k) = args.iter().position(|a| a == "--profile-shear") {
        let steps: u64 = args[k + 1].parse().unwrap();
        let threads: usize = args[k + 2].parse().unwrap();
        let (measure, chunk) = match args.get(k + 3).map(String::as_str) {
            None | Some("sample") => (true, 80),
            Some("sync") => (false, 80),
            Some("none") => (false, steps),
            Some(other) => panic!("--profile-shear mode {other}: expected sample, sync or none"),
        };
        let (r, _) = rate(|| shear(threads, measure), 0, steps, chunk, 1);
        println!("{r:.4e} particle-steps/s");
        return;
    }
    let parts = std::env::var("BENCH").unwrap_or_else(|_| "dense,shear,compose,sweep".into());
    let repeats: usize = std::env::var("REPEATS").ok().and_then(|s| s.parse().ok()).unwrap_or(5);
    println!("| case | threads | M particle-steps/s |");
    println!("|---|---|---|");
    let row = |case: &str, threads: usize, e: f64| println!("| {case} | {threads} | {:.2} |", e / 1e6);
    if parts.contains("dense") {
        for threads in [1, 2] {
            row("dense 1500", threads, rate(|| dense(1500, threads), 5, 2000, 2000, repeats).0);
        }
    }
    if parts.contains("shear") {
        for threads in [1, 2] {
            row("shear, sampling every 80", threads, rate(|| shear(threads, true), 500, 6000, 80, repeats).0);
            row("shear, no sampling", threads, rate(|| shear(threads, false), 500, 6000, 6000, repeats).0);
            if std::env::var("SYNC_ONLY").is_ok() {
                row(
                    "shear, run(80) calls, no sampling",
                    threads,
                    rate(|| shear(threads, false), 500, 6000, 80, repeats).0,
                );
            }
        }
    }
    if parts.contains("compose") {
        println!();
        println!(
            "| composition | threads | M particle-steps/s | / baseline (the boxes: / heavy rectangles; the rest: / grains alone) |"
        );
        println!("|---|---|---|---|");
        use Composition::*;
        for threads in [1, 2] {
            let alone = rate(|| composed(threads, Alone), 5, 3000, 3000, repeats).0;
            let heavy = rate(|| composed(threads, HeavyRectangles), 5, 3000, 3000, repeats).0;
            for c in [Alone, Hook, BodySystem, ParallelBodySystem, HeavyRectangles, VelocityBox, ServoBox] {
                let r = match c {
                    Alone => alone,
                    HeavyRectangles => heavy,
                    _ => rate(|| composed(threads, c), 5, 3000, 3000, repeats).0,
                };
                let base = if matches!(c, VelocityBox | ServoBox) { heavy } else { alone };
                println!("| {c:?} | {threads} | {:.2} | {:.2} |", r / 1e6, r / base);
            }
        }
    }
    if parts.contains("sweep") {
        println!();
        println!(
            "| grains | threads | engine (M p-s/s) | ns per particle-step | live heap per grain (B) | engine | ECS and the rest | peak RSS per grain (B) |"
        );
        println!("|---|---|---|---|---|---|---|---|");
        let exe = std::env::current_exe().expect("bench binary");
        let sizes: Vec<usize> = std::env::var("SWEEP")
            .ok()
            .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
            .unwrap_or_else(|| vec![1500, 6000, 24000, 96000, 1_000_000]);
        let mut structures = Vec::new();
        for n in sizes {
            for threads in [1usize, 2] {
                let out = std::process::Command::new(&exe)
                    .args(["--sweep-one", &n.to_string(), &threads.to_string()])
                    .output()
                    .expect("child");
                let text = String::from_utf8_lossy(&out.stdout);
                let mut lines = text.lines();
                let f: Vec<f64> =
                    lines.next().unwrap_or("").split_whitespace().filter_map(|x| x.parse().ok()).collect();
                if f.len() == 6 {
                    println!(
                        "| {} | {} | {:.2} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} |",
                        f[0],
                        f[1],
                        f[2] / 1e6,
                        1e9 / f[2],
                        f[4],
                        f[5],
                        f[4] - f[5],
                        f[3]
                    );
                    if threads == 2 {
                        structures.push((f[0], lines.map(str::to_owned).collect::<Vec<_>>()));
                    }
                } else {
                    println!("| {n} | {threads} | failed: {} |", String::from_utf8_lossy(&out.stderr).trim());
                }
            }
        }
        println!();
        println!("Engine bytes per grain by structure (two threads):");
        for (n, lines) in structures {
            println!();
            println!("{n} grains:");
            for l in lines {
                if let Some(rest) = l.strip_prefix("part ") {
                    let (b, name) = rest.split_once(' ').unwrap_or((rest, ""));
                    println!("- {name}: {b} B");
                }
            }
        }
    }
}
