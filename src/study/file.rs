//! The study file and its expansion into runs.
//!
//! ```toml
//! out = "out/friction-study"     # output directory (relative to the current directory)
//! [base]                         # any ShearConfig keys (units as in `polydem shear`)
//! strain = 2.0
//! packing = "packings/tiny-s{seed}.json"   # `{key}`: that key's value in each run
//! [axes]                         # lists of values, combined as a product
//! friction = [0.3, 0.5]
//! seed = [1, 2]
//! [[rows]]                       # explicit rows (optional); each is combined with the axes
//! name = "iso"                   # optional: names the row in the directory name
//! aspect = 1.0
//! ```
//!
//! Each run is `base`, then the row's keys, then one value of every axis; the runs are
//! ordered row by row, then over the axes in the order of their keys (sorted), the last
//! axis varying fastest. The run's directory, under `out`, is named from its values:
//! the row's `name` (or its `key-value` pairs), then `key-value` for every axis, joined by
//! `_` (a path value gives its file stem). A key given both as an axis and in a row, an
//! unknown key, a value of the wrong type or out of range, and two runs with one directory
//! name are refused with the key named.

use std::path::{Path, PathBuf};

use crate::shear::ShearConfig;
use crate::shear::config::{KEYS, closest_key};

/// A study: where it writes, and its runs.
#[derive(Clone, Debug)]
pub struct Study {
    /// The study file.
    pub path: PathBuf,
    /// The output directory; every run has a directory under it.
    pub out: PathBuf,
    /// The axes' keys, in expansion order.
    pub axes: Vec<String>,
    /// Whether the study has explicit rows.
    pub has_rows: bool,
    /// The runs, in expansion order (the index of a Slurm array task).
    pub runs: Vec<Run>,
}

/// One run of a study.
#[derive(Clone, Debug)]
pub struct Run {
    /// Position in the study (0-based; the Slurm array task id).
    pub index: usize,
    /// Directory name under the study's output directory.
    pub name: String,
    /// The run's directory.
    pub dir: PathBuf,
    /// The row's name (`name` key, or its `key-value` pairs), if the study has rows.
    pub row: Option<String>,
    /// The axes' values, in the study's axis order, as written in the table.
    pub axis_values: Vec<(String, String)>,
    /// The configuration it runs with.
    pub config: ShearConfig,
}

impl Run {
    /// The run's `config.toml` as the study writes it (every key).
    pub fn config_toml(&self) -> String {
        format!("# Run {} of a polydem study: written by `polydem study`.\n{}", self.name, self.config.to_toml())
    }
}

const TOP_KEYS: [&str; 4] = ["out", "base", "axes", "rows"];

/// A value as text for a directory name or a table: strings bare, numbers as TOML writes
/// them.
pub fn plain(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// `value` as a piece of a directory name: a path gives its file stem; characters other
/// than letters, digits, `.`, `+` and `-` become `-`.
fn name_piece(v: &toml::Value) -> String {
    let s = plain(v);
    let s = if s.contains('/') || s.ends_with(".json") {
        Path::new(&s).file_stem().map(|f| f.to_string_lossy().into_owned()).unwrap_or(s)
    } else {
        s
    };
    s.chars().map(|c| if c.is_ascii_alphanumeric() || ".+-".contains(c) { c } else { '-' }).collect()
}

fn check_key(key: &str, at: &str) -> Result<(), String> {
    if KEYS.contains(&key) {
        Ok(())
    } else {
        Err(format!("{at}: unknown key `{key}`; the closest valid key is `{}`", closest_key(key)))
    }
}

/// Replace `{key}` in the string values of `table` by the plain value of `key` in `table`.
fn substitute(table: &mut toml::Table) -> Result<(), String> {
    let values: Vec<(String, String)> =
        table.iter().filter(|(_, v)| !v.is_str()).map(|(k, v)| (k.clone(), plain(v))).collect();
    for (key, v) in table.iter_mut() {
        if let toml::Value::String(s) = v {
            if !s.contains('{') {
                continue;
            }
            let mut out = s.clone();
            for (k, val) in &values {
                out = out.replace(&format!("{{{k}}}"), val);
            }
            if let Some(i) = out.find('{') {
                let rest = &out[i + 1..];
                let name = rest.split('}').next().unwrap_or(rest);
                return Err(format!("{key} = \"{s}\": `{{{name}}}` names no number or boolean key of this run"));
            }
            *s = out;
        }
    }
    Ok(())
}

/// The most runs one study file may expand to.
pub const MAX_RUNS: usize = 100_000;

impl Study {
    /// Read and expand the study file at `path`.
    pub fn read(path: &Path) -> Result<Study, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("study file {}: {e}", path.display()))?;
        Self::parse(&text, path).map_err(|e| format!("study file {}: {e}", path.display()))
    }

    /// Parse and expand a study file's text (`path` names it and gives the default output
    /// directory `out/<file stem>`).
    pub fn parse(text: &str, path: &Path) -> Result<Study, String> {
        let top: toml::Table = text.parse().map_err(|e: toml::de::Error| e.to_string().trim_end().to_owned())?;
        for k in top.keys() {
            if !TOP_KEYS.contains(&k.as_str()) {
                let hint = if KEYS.contains(&k.as_str()) { " (configuration keys go under [base])" } else { "" };
                return Err(format!("unknown key `{k}`{hint}; a study file has {}", TOP_KEYS.join(", ")));
            }
        }
        let out = match top.get("out") {
            None => {
                let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or("study".into());
                PathBuf::from("out").join(stem)
            }
            Some(toml::Value::String(s)) if !s.is_empty() => PathBuf::from(s),
            Some(v) => return Err(format!("out = {v}: must be a non-empty string (a directory)")),
        };
        let base = match top.get("base") {
            None => toml::Table::new(),
            Some(toml::Value::Table(t)) => t.clone(),
            Some(_) => return Err("base: must be a table ([base])".into()),
        };
        for k in base.keys() {
            check_key(k, "base")?;
        }
        let mut axes: Vec<(String, Vec<toml::Value>)> = Vec::new();
        match top.get("axes") {
            None => {}
            Some(toml::Value::Table(t)) => {
                for (k, v) in t {
                    check_key(k, "axes")?;
                    match v {
                        toml::Value::Array(a) if !a.is_empty() => axes.push((k.clone(), a.clone())),
                        _ => return Err(format!("axes.{k}: must be a non-empty list of values")),
                    }
                }
            }
            Some(_) => return Err("axes: must be a table ([axes])".into()),
        }
        let rows: Vec<toml::Table> = match top.get("rows") {
            None => Vec::new(),
            Some(toml::Value::Array(a)) => {
                let mut rows = Vec::new();
                for (i, r) in a.iter().enumerate() {
                    let toml::Value::Table(t) = r else { return Err(format!("rows[{i}]: must be a table ([[rows]])")) };
                    for k in t.keys() {
                        if k == "name" {
                            continue;
                        }
                        check_key(k, &format!("rows[{i}]"))?;
                        if axes.iter().any(|(a, _)| a == k) {
                            return Err(format!("rows[{i}].{k}: `{k}` is also an axis; give it in one place"));
                        }
                    }
                    rows.push(t.clone());
                }
                if rows.is_empty() {
                    return Err("rows: an empty list; leave it out or give rows".into());
                }
                rows
            }
            Some(_) => return Err("rows: must be a list of tables ([[rows]])".into()),
        };
        let mut factors = axes.iter().map(|(_, v)| v.len()).chain([rows.len().max(1)]);
        if factors.try_fold(1usize, |n, k| n.checked_mul(k).filter(|n| *n <= MAX_RUNS)).is_none() {
            return Err(format!("the axes and rows make more than {MAX_RUNS} runs; split the study"));
        }
        let has_rows = !rows.is_empty();
        let row_list: Vec<Option<(usize, toml::Table)>> =
            if has_rows { rows.into_iter().enumerate().map(Some).collect() } else { vec![None] };
        let mut runs = Vec::new();
        for row in &row_list {
            // Every combination of the axes (last axis fastest).
            let total: usize = axes.iter().map(|(_, v)| v.len()).product();
            for combo in 0..total {
                let mut rem = combo;
                let mut picks = vec![0usize; axes.len()];
                for (j, (_, vals)) in axes.iter().enumerate().rev() {
                    picks[j] = rem % vals.len();
                    rem /= vals.len();
                }
                let mut table = base.clone();
                let mut pieces = Vec::new();
                let mut row_name = None;
                let mut at = String::new();
                if let Some((i, r)) = row {
                    at = format!("rows[{i}]");
                    let mut keyed = Vec::new();
                    for (k, v) in r {
                        if k == "name" {
                            continue;
                        }
                        table.insert(k.clone(), v.clone());
                        keyed.push(format!("{k}-{}", name_piece(v)));
                    }
                    let name = match r.get("name") {
                        Some(toml::Value::String(s)) if !s.is_empty() => name_piece(&toml::Value::String(s.clone())),
                        Some(v) if !v.is_str() => return Err(format!("rows[{i}].name = {v}: must be a string")),
                        _ => keyed.join("_"),
                    };
                    if !name.is_empty() {
                        pieces.push(name.clone());
                    }
                    row_name = Some(name);
                }
                let mut axis_values = Vec::new();
                for ((k, vals), &p) in axes.iter().zip(&picks) {
                    let v = &vals[p];
                    table.insert(k.clone(), v.clone());
                    pieces.push(format!("{k}-{}", name_piece(v)));
                    axis_values.push((k.clone(), plain(v)));
                }
                let name = if pieces.is_empty() { "run".to_string() } else { pieces.join("_") };
                let whence = if at.is_empty() { format!("run {name}") } else { format!("run {name} ({at})") };
                substitute(&mut table).map_err(|e| format!("{whence}: {e}"))?;
                // As with `--config`, steady_from defaults to half the strain.
                let text = toml::to_string(&table).map_err(|e| format!("{whence}: {e}"))?;
                let config = ShearConfig::from_toml(&text).map_err(|e| format!("{whence}: {e}"))?;
                config.validate().map_err(|e| format!("{whence}: {e}"))?;
                runs.push(Run { index: runs.len(), dir: out.join(&name), name, row: row_name, axis_values, config });
            }
        }
        let mut names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("two runs would share the directory `{}`: give the rows distinct names", w[0]));
        }
        Ok(Study { path: path.to_path_buf(), out, axes: axes.into_iter().map(|(k, _)| k).collect(), has_rows, runs })
    }

    /// Run `k` (the Slurm array task id), or an error naming the range.
    pub fn run(&self, k: usize) -> Result<&Run, String> {
        self.runs
            .get(k)
            .ok_or_else(|| format!("run {k}: the study has runs 0 to {}", self.runs.len().saturating_sub(1)))
    }

    /// Write every run's directory and `config.toml` (not for a run that has started: one
    /// with a checkpoint or a summary keeps the configuration it ran with).
    pub fn prepare(&self) -> Result<(), String> {
        for r in &self.runs {
            prepare_run(r)?;
        }
        Ok(())
    }
}

/// Create the run's directory and write its `config.toml`, unless it has started.
pub fn prepare_run(r: &Run) -> Result<(), String> {
    std::fs::create_dir_all(&r.dir).map_err(|e| format!("{}: {e}", r.dir.display()))?;
    if r.dir.join("checkpoint.cbor").exists() || r.dir.join("summary.json").exists() {
        return Ok(());
    }
    let path = r.dir.join("config.toml");
    std::fs::write(&path, r.config_toml()).map_err(|e| format!("{}: {e}", path.display()))
}
