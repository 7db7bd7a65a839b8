//! Series: named columns with units, filled from the world at a cadence, written to one CSV
//! file and kept as the latest row for recorders and drivers.
//!
//! A [`Series`] is a list of [`Column`]s and how to fill them: one closure per column
//! (`Series::new().column("q", "N/m", |w| …)`) or one closure for the whole row
//! ([`Series::from_row`], for an experiment whose columns share their arithmetic). Every
//! series starts with `step` (steps completed) and `time` (s).
//!
//! [`SeriesPlugin`] evaluates it in [`OutputSystems::Series`] of every step that completes a
//! multiple of its cadence, stores the row in [`LatestRow`] (which the `.rrd` recorder logs,
//! [`crate::record`]) and, when given a path, appends it to a CSV file, flushed per row so an
//! interrupted run keeps what it computed. Steady-state statistics over any series are in
//! [`super::statistics`].

use bevy_ecs::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::cadence::completed;
use crate::params::Clock;
use crate::schedule::{Cadence, OutputSystems};
use crate::simulation::{Plugin, SimulationBuilder};

/// What a column holds, for its format and its statistics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnKind {
    /// Steps completed: written as an integer, not averaged.
    Step,
    /// Simulated time, s: not averaged.
    Time,
    /// A quantity: averaged.
    Value,
    /// An axis direction in degrees, [0°, 180°): averaged as an axis.
    Axial,
}

/// One column: its name, its unit (or definition) and its kind.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Name (the CSV header).
    pub name: String,
    /// Unit or definition.
    pub unit: String,
    /// Kind.
    pub kind: ColumnKind,
}

impl Column {
    /// A column of kind `kind`.
    pub fn new(name: &str, unit: &str, kind: ColumnKind) -> Self {
        Self { name: name.to_string(), unit: unit.to_string(), kind }
    }
}

type Extract = Box<dyn Fn(&World) -> f64 + Send + Sync>;
type RowFn = Box<dyn Fn(&World) -> Vec<f64> + Send + Sync>;

enum Source {
    Columns(Vec<Extract>),
    Row(RowFn),
}

/// Named columns and how to fill them from the world (see the module documentation).
pub struct Series {
    columns: Vec<Column>,
    source: Source,
}

impl Default for Series {
    fn default() -> Self {
        Self::new()
    }
}

impl Series {
    /// A series of `step` and `time`; add columns with [`Series::column`].
    pub fn new() -> Self {
        let step: Extract = Box::new(|w| completed(w.resource::<Clock>()).0 as f64);
        let time: Extract = Box::new(|w| completed(w.resource::<Clock>()).1);
        Self {
            columns: vec![
                Column::new("step", "steps completed", ColumnKind::Step),
                Column::new("time", "s", ColumnKind::Time),
            ],
            source: Source::Columns(vec![step, time]),
        }
    }

    /// A series whose whole row is `row(world)`, one value per column of `columns` (which
    /// should start with `step` and `time`).
    pub fn from_row(columns: Vec<Column>, row: impl Fn(&World) -> Vec<f64> + Send + Sync + 'static) -> Self {
        Self { columns, source: Source::Row(Box::new(row)) }
    }

    /// Add a quantity column filled by `f(world)`.
    pub fn column(self, name: &str, unit: &str, f: impl Fn(&World) -> f64 + Send + Sync + 'static) -> Self {
        self.with(Column::new(name, unit, ColumnKind::Value), f)
    }

    /// Add a column of any kind filled by `f(world)`.
    pub fn with(mut self, column: Column, f: impl Fn(&World) -> f64 + Send + Sync + 'static) -> Self {
        match &mut self.source {
            Source::Columns(fs) => fs.push(Box::new(f)),
            Source::Row(_) => panic!("a series made with from_row has a fixed set of columns"),
        }
        self.columns.push(column);
        self
    }

    /// The columns.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// The row of the world now.
    pub fn row(&self, world: &World) -> Vec<f64> {
        match &self.source {
            Source::Columns(fs) => fs.iter().map(|f| f(world)).collect(),
            Source::Row(f) => f(world),
        }
    }

    /// Index of the column named `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.name == name)
    }
}

/// The latest row of the experiment's series, with the column names (a resource).
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct LatestRow {
    /// Steps completed when the row was taken.
    pub step: u64,
    /// Column names, in order.
    pub names: Arc<Vec<String>>,
    /// The values.
    pub values: Vec<f64>,
}

impl LatestRow {
    /// The value of the column named `name`.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.names.iter().position(|n| n == name).map(|k| self.values[k])
    }
}

/// Writes a series as CSV: a header of column names, then one row per line, flushed per
/// row. Step columns are integers, the others the shortest
/// text that reads back to the same f64 (`{:e}`).
pub struct CsvWriter {
    out: std::io::BufWriter<std::fs::File>,
    kinds: Vec<ColumnKind>,
}

impl CsvWriter {
    /// Create `path` and write the header of `columns`.
    pub fn create(path: &Path, columns: &[Column]) -> std::io::Result<Self> {
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        let header: Vec<&str> = columns.iter().map(|c| c.name.as_str()).collect();
        writeln!(out, "{}", header.join(","))?;
        out.flush()?;
        Ok(Self { out, kinds: columns.iter().map(|c| c.kind).collect() })
    }

    /// Append one row and flush.
    pub fn push(&mut self, row: &[f64]) -> std::io::Result<()> {
        let mut line = String::new();
        for (k, x) in row.iter().enumerate() {
            if k > 0 {
                line.push(',');
            }
            match self.kinds.get(k) {
                Some(ColumnKind::Step) => line.push_str(&format!("{}", *x as u64)),
                _ => line.push_str(&format!("{x:e}")),
            }
        }
        writeln!(self.out, "{line}")?;
        self.out.flush()
    }
}

/// When a [`SeriesPlugin`] takes a row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeriesCadence {
    /// After every `n`-th completed step (the fast engine synchronises there).
    Every(u64),
    /// With the measurements ([`crate::measure::measure_due`]), whose interval an experiment
    /// may change between stages.
    Measurements,
}

/// The series of an experiment, its cadence and its CSV file (a resource).
#[derive(Resource)]
pub struct SeriesOutput {
    /// The series.
    pub series: Series,
    /// Its CSV writer, if any.
    pub csv: Option<CsvWriter>,
    /// The first write error (the run goes on; the driver reports it).
    pub error: Option<String>,
    /// Rows taken so far.
    pub rows: u64,
}

/// Adds a [`Series`]: taken at its cadence into [`LatestRow`] and, with a path, appended to a
/// CSV file (created when the simulation is built).
pub struct SeriesPlugin {
    series: std::sync::Mutex<Option<Series>>,
    cadence: SeriesCadence,
    csv: Option<PathBuf>,
}

impl SeriesPlugin {
    /// `series` at `cadence`, without a file.
    pub fn new(series: Series, cadence: SeriesCadence) -> Self {
        Self { series: std::sync::Mutex::new(Some(series)), cadence, csv: None }
    }

    /// `series` every `n` steps, written to the CSV file `path`.
    pub fn csv(path: impl Into<PathBuf>, n: u64, series: Series) -> Self {
        Self { csv: Some(path.into()), ..Self::new(series, SeriesCadence::Every(n)) }
    }
}

/// Take a row of the series if its cadence is due (the system of [`SeriesPlugin`]).
pub fn take_series_row(world: &mut World) {
    let Some(out) = world.get_resource::<SeriesOutput>() else { return };
    let names: Arc<Vec<String>> = match world.get_resource::<LatestRow>() {
        Some(l) if l.names.len() == out.series.columns.len() => Arc::clone(&l.names),
        _ => Arc::new(out.series.columns.iter().map(|c| c.name.clone()).collect()),
    };
    let values = out.series.row(world);
    let step = completed(world.resource::<Clock>()).0;
    let mut out = world.resource_mut::<SeriesOutput>();
    out.rows += 1;
    if let Some(csv) = out.csv.as_mut()
        && let Err(e) = csv.push(&values)
    {
        out.error.get_or_insert(e.to_string());
    }
    world.insert_resource(LatestRow { step, names, values });
}

impl Plugin for SeriesPlugin {
    fn build(&self, b: &mut SimulationBuilder) {
        let series = self.series.lock().expect("series lock").take().expect("a SeriesPlugin is built once");
        let csv = self.csv.as_ref().map(|p| CsvWriter::create(p, series.columns()));
        let (csv, error) = match csv {
            Some(Ok(w)) => (Some(w), None),
            Some(Err(e)) => (None, Some(format!("{}: {e}", self.csv.as_ref().unwrap().display()))),
            None => (None, None),
        };
        b.world.insert_resource(SeriesOutput { series, csv, error, rows: 0 });
        let system = take_series_row.in_set(OutputSystems::Series);
        let cadence = match self.cadence {
            SeriesCadence::Every(n) => Cadence::Every(n),
            SeriesCadence::Measurements => Cadence::Measurements,
        };
        b.at(cadence, system);
    }
}
