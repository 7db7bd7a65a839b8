//! Driving a shear run from a program ([`polydem::shear::control`]), against the run that
//! was never paused (its files, byte for byte, wall times excepted), and the run's CSV files
//! against the f64 values they were written from (every number reads back to the same bits).

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use crate::common::summary_less_wall_time;
use polydem::record::contacts::contact_rows;
use polydem::sample::Packing;
use polydem::shear::control::{ChunkStage, Pause};
use polydem::shear::run::{RunEnding, ShearRun};
use polydem::shear::{ShearConfig, run_shear};
use polydem::simulation::Simulation;

fn tmp(name: &str) -> PathBuf {
    crate::common::scratch(&format!("control-{name}"))
}

fn packing() -> Packing {
    crate::common::shrunk_tessellation(200, 20.0, 10.0, 4, 0.9)
}

fn config() -> ShearConfig {
    crate::common::fast_small_shear(0.02)
}

const FILES: [&str; 7] = [
    "series.csv",
    "layers.csv",
    "profile.csv",
    "contacts_start.csv",
    "contacts_end.csv",
    "packing_end.json",
    "rotation_pdf.csv",
];

#[test]
fn a_run_paused_twice_and_run_in_odd_pieces_equals_the_straight_run() {
    let straight = tmp("straight");
    run_shear(&config(), &packing(), &straight, false).unwrap();
    let dir = tmp("paused");
    let mut run = ShearRun::new(&config(), &packing(), &dir, false).unwrap();
    // Pieces of 7 steps, with a look at the state between them, and a count of the steps run.
    let ran = Arc::new(Mutex::new((0u64, 0u64)));
    let seen = ran.clone();
    run.run_chunks_with(Some(Arc::new(Mutex::new(move |sim: &mut Simulation, k: u64, stage: ChunkStage| {
        let mut left = k;
        while left > 0 {
            let piece = left.min(7);
            sim.run(piece);
            left -= piece;
            let _ = sim.contact_count();
        }
        let mut s = seen.lock().unwrap();
        match stage {
            ChunkStage::Settling => s.0 += k,
            ChunkStage::Shearing { .. } => s.1 += k,
        }
    }))));
    run.pause_at(Some(Pause::Steps(150)));
    let first = run.execute(&|_| false).unwrap();
    assert_eq!((first.ending, first.steps), (RunEnding::Interrupted, 150), "paused after 150 shear steps");
    run.pause_at(Some(Pause::Strain(0.01)));
    let second = run.execute(&|_| false).unwrap();
    assert_eq!(second.ending, RunEnding::Interrupted);
    let nominal = |steps: u64| steps as f64 * config().velocity * second.dt / second.h0;
    assert!(nominal(second.steps) >= 0.01 && nominal(second.steps - 1) < 0.01, "the first step at γ = 0.01");
    run.pause_at(None);
    let end = run.execute(&|_| false).unwrap();
    assert_eq!(end.ending, RunEnding::Completed);
    let (settle, shear) = *ran.lock().unwrap();
    assert_eq!((settle, shear), (end.settle_steps - 1, end.steps), "every step went through the chunk runner");
    assert_eq!(summary_less_wall_time(&straight), summary_less_wall_time(&dir));
    for f in FILES {
        assert!(std::fs::read(straight.join(f)).unwrap() == std::fs::read(dir.join(f)).unwrap(), "{f} differs");
    }
}

#[test]
fn an_extended_run_equals_the_run_made_to_the_larger_strain() {
    let longer = tmp("longer");
    run_shear(&ShearConfig { strain: 0.03, ..config() }, &packing(), &longer, false).unwrap();
    let dir = tmp("extended");
    let mut run = ShearRun::new(&config(), &packing(), &dir, false).unwrap();
    assert_eq!(run.execute(&|_| false).unwrap().ending, RunEnding::Completed);
    assert!(run.extend_to(0.01).is_err(), "a smaller end strain is refused");
    run.extend_to(0.03).unwrap();
    assert_eq!(run.execute(&|_| false).unwrap().ending, RunEnding::Completed);
    for f in ["series.csv", "layers.csv", "contacts_end.csv", "packing_end.json"] {
        assert!(std::fs::read(longer.join(f)).unwrap() == std::fs::read(dir.join(f)).unwrap(), "{f} differs");
    }
}

fn csv(path: &std::path::Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect()
}

/// Equal bits (NaN equals NaN).
fn same(text: &str, x: f64) -> bool {
    let y: f64 = text.parse().unwrap_or_else(|_| panic!("not a number: {text}"));
    y.to_bits() == x.to_bits() || (y.is_nan() && x.is_nan())
}

#[test]
fn every_number_of_the_csv_files_reads_back_to_the_value_written() {
    let dir = tmp("csv");
    let mut run = ShearRun::new(&config(), &packing(), &dir, false).unwrap();
    let o = run.execute(&|_| false).unwrap();
    // series.csv: every column of every row, against the rows the run kept.
    let rows = csv(&dir.join("series.csv"));
    assert_eq!(rows.len(), o.samples.len());
    for (text, row) in rows.iter().zip(&o.samples) {
        for (k, (t, x)) in text.iter().zip(row.iter()).enumerate() {
            assert!(same(t, *x), "series.csv column {k}: {t} is not {x:e}");
        }
    }
    // layers.csv: every layer of every sample: the strain, y, and the layer's fields by the
    // column names (`LayerSample`'s field names).
    let rows = csv(&dir.join("layers.csv"));
    let names = polydem::shear::layers::LAYER_COLUMNS.map(|(name, _)| name);
    let written: Vec<(f64, f64, serde_json::Value)> = o
        .layers
        .iter()
        .flat_map(|(strain, s)| {
            s.samples.iter().enumerate().map(move |(k, l)| (*strain, s.y[k], serde_json::to_value(l).unwrap()))
        })
        .collect();
    assert_eq!(rows.len(), written.len());
    for (text, (strain, y, fields)) in rows.iter().zip(&written) {
        assert!(same(&text[1], *strain) && same(&text[4], *y), "layers.csv: strain {}, y {}", text[1], text[4]);
        for k in [3].into_iter().chain(5..15) {
            let v = fields[names[k]].as_f64().unwrap_or_else(|| panic!("no field {}", names[k]));
            assert!(same(&text[k], v), "layers.csv {}: {} is not {v:e}", names[k], text[k]);
        }
    }
    // contacts_end.csv: the contact network of the end state.
    let rows = csv(&dir.join("contacts_end.csv"));
    let contacts = contact_rows(&run.cell.sim.world);
    assert_eq!(rows.len(), contacts.len());
    for (text, c) in rows.iter().zip(&contacts) {
        let reals = [
            c.centre_i.x,
            c.centre_i.y,
            c.centre_j.x,
            c.centre_j.y,
            c.point.x,
            c.point.y,
            c.normal.x,
            c.normal.y,
            c.force_normal,
            c.force_tangential,
        ];
        for (t, v) in text[4..14].iter().zip(reals) {
            assert!(same(t, v), "contacts_end.csv: {t} is not {v:e}");
        }
    }
}
