//! `polydem study collect FILE`: every run's steady-state statistics in one table,
//! `OUT/collected.csv` and `OUT/collected.md`.
//!
//! One row per run, in the study's order: the row name, the axes' values, the state, the
//! strain reached, then for each quantity of [`QUANTITIES`] the steady-state mean and its
//! block-averaged standard error from `summary.json` (`steady_state`: units of
//! `series.csv`, SI, angles in degrees), and the shear-band width (in units of h, the
//! `shear_band.width` of `summary.json`). A run not completed has empty fields.
//!
//! With a `seed` axis, a second table (`OUT/collected_seeds.csv`, and a second table in
//! the Markdown) averages over the seeds: for every combination of the other values, the
//! mean of the runs' means and the standard error over seeds, `s/√n` (s the sample standard
//! deviation of the means, n the completed seeds; empty with n < 2).
//!
//! The text is deterministic: CSV numbers in Rust's shortest round-trip form (`{:e}`),
//! Markdown with fixed digits, no dates or wall times; two collections of the same runs are
//! byte-identical.

use std::path::{Path, PathBuf};

use super::state::{self, State};
use super::{Run, Study};

/// The quantities collected (keys of `steady_state` in `summary.json`).
pub const QUANTITIES: [&str; 10] = [
    "friction",
    "void_ratio",
    "coordination",
    "coordination_no_rattlers",
    "stress_ratio",
    "theta_stress",
    "theta_fabric",
    "theta_inertia",
    "fabric_norm_deviator",
    "mean_rotation",
];

/// Column heads of [`QUANTITIES`] in the Markdown table (distinct from the axes' keys).
pub const LABELS: [&str; 10] = [
    "F_s/F_n",
    "e",
    "C_m",
    "z (no rattlers)",
    "σ_xx/σ_yy",
    "θ_σ (°)",
    "θ_F (°)",
    "θ_I (°)",
    "fabric deviator",
    "mean rotation (rad)",
];

/// Mean and standard error.
type Stat = Option<(f64, f64)>;

/// One run's collected numbers.
#[derive(Clone, Debug)]
pub struct Collected {
    /// State word.
    pub state: &'static str,
    /// Strain reached.
    pub strain: Option<f64>,
    /// Per quantity, then the band width (error empty).
    pub stats: Vec<Stat>,
}

fn num(v: Option<&serde_json::Value>) -> f64 {
    v.and_then(|v| v.as_f64()).unwrap_or(f64::NAN)
}

/// The numbers of the run in `dir`.
pub fn collect_run(dir: &Path) -> Collected {
    let st = state::state(dir);
    let summary: Option<serde_json::Value> = (st == State::Completed)
        .then(|| std::fs::read_to_string(dir.join("summary.json")).ok())
        .flatten()
        .and_then(|t| serde_json::from_str(&t).ok());
    let mut stats: Vec<Stat> = QUANTITIES
        .iter()
        .map(|q| {
            let e = summary.as_ref()?.get("steady_state")?.get(*q)?;
            Some((num(e.get("mean")), num(e.get("error"))))
        })
        .collect();
    stats.push(summary.as_ref().and_then(|s| Some((num(s.get("shear_band")?.get("width")), f64::NAN))));
    Collected { state: st.word(), strain: state::strain_reached(dir), stats }
}

fn e(x: f64) -> String {
    if x.is_nan() { String::new() } else { format!("{x:e}") }
}

fn fixed(x: f64, digits: usize) -> String {
    if x.is_nan() { "–".into() } else { format!("{x:.digits$}") }
}

fn pm(s: Stat, band: bool) -> String {
    match s {
        None => String::new(),
        Some((m, _)) if band => fixed(m, 4),
        Some((m, err)) => format!("{} ± {}", fixed(m, 4), if err.is_nan() { "–".into() } else { format!("{err:.1e}") }),
    }
}

fn headers(study: &Study, skip: Option<&str>) -> Vec<String> {
    let mut h = vec!["run".to_string()];
    if study.has_rows {
        h.push("row".into());
    }
    h.extend(study.axes.iter().filter(|a| Some(a.as_str()) != skip).cloned());
    h
}

fn keys_of(study: &Study, r: &Run, skip: Option<&str>) -> Vec<String> {
    let mut k = vec![r.name.clone()];
    if study.has_rows {
        k.push(r.row.clone().unwrap_or_default());
    }
    k.extend(r.axis_values.iter().filter(|(a, _)| Some(a.as_str()) != skip).map(|(_, v)| v.clone()));
    k
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_owned() }
}

/// The per-run table: CSV and Markdown text.
pub fn tables(study: &Study) -> (String, String, Option<(String, String)>) {
    let rows: Vec<(&Run, Collected)> = study.runs.iter().map(|r| (r, collect_run(&r.dir))).collect();
    let mut csv_head = headers(study, None);
    csv_head.extend(["state".into(), "strain_reached".into()]);
    for q in QUANTITIES {
        csv_head.push(format!("{q}_mean"));
        csv_head.push(format!("{q}_error"));
    }
    csv_head.push("shear_band_width".into());
    let mut csv = csv_head.join(",") + "\n";
    let mut md_head = headers(study, None);
    md_head.extend(["state".into(), "γ reached".into()]);
    md_head.extend(LABELS.iter().map(|q| q.to_string()));
    md_head.push("band width / h".into());
    let mut md = format!("| {} |\n|{}\n", md_head.join(" | "), "---|".repeat(md_head.len()));
    for (r, c) in &rows {
        let mut f: Vec<String> = keys_of(study, r, None).iter().map(|s| csv_field(s)).collect();
        f.push(c.state.into());
        f.push(c.strain.map_or(String::new(), e));
        for (i, s) in c.stats.iter().enumerate() {
            let band = i == QUANTITIES.len();
            match s {
                Some((m, err)) => {
                    f.push(e(*m));
                    if !band {
                        f.push(e(*err));
                    }
                }
                None => f.extend(std::iter::repeat_n(String::new(), if band { 1 } else { 2 })),
            }
        }
        csv += &(f.join(",") + "\n");
        let mut m = keys_of(study, r, None);
        m.push(c.state.into());
        m.push(c.strain.map_or("–".into(), |g| fixed(g, 3)));
        for (i, s) in c.stats.iter().enumerate() {
            m.push(pm(*s, i == QUANTITIES.len()));
        }
        md += &format!("| {} |\n", m.join(" | "));
    }
    let seeds = study.axes.iter().any(|a| a == "seed").then(|| seed_tables(study, &rows));
    (csv, md, seeds)
}

/// Means over the seed axis.
fn seed_tables(study: &Study, rows: &[(&Run, Collected)]) -> (String, String) {
    // Groups in the order of their first run; the run name without its seed piece.
    let mut groups: Vec<(Vec<String>, Vec<&Collected>)> = Vec::new();
    for (r, c) in rows {
        let mut key = keys_of(study, r, Some("seed"));
        let seed = r.axis_values.iter().find(|(a, _)| a == "seed").map(|(_, v)| v.clone()).unwrap_or_default();
        key[0] = r.name.split('_').filter(|p| *p != format!("seed-{seed}")).collect::<Vec<_>>().join("_");
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(c),
            None => groups.push((key, vec![c])),
        }
    }
    let mut head = headers(study, Some("seed"));
    head[0] = "group".into();
    let mut csv_head = head.clone();
    csv_head.extend(["seeds".into(), "completed".into()]);
    for q in QUANTITIES {
        csv_head.push(format!("{q}_mean"));
        csv_head.push(format!("{q}_error"));
    }
    csv_head.push("shear_band_width_mean".into());
    csv_head.push("shear_band_width_error".into());
    let mut csv = csv_head.join(",") + "\n";
    let mut md_head = head.clone();
    md_head.extend(["seeds (completed)".into()]);
    md_head.extend(LABELS.iter().map(|q| q.to_string()));
    md_head.push("band width / h".into());
    let mut md = format!("| {} |\n|{}\n", md_head.join(" | "), "---|".repeat(md_head.len()));
    for (key, members) in &groups {
        let done = members.iter().filter(|c| c.state == "completed").count();
        let mut f: Vec<String> = key.iter().map(|s| csv_field(s)).collect();
        f.push(members.len().to_string());
        f.push(done.to_string());
        let mut m = key.clone();
        m.push(format!("{} ({done})", members.len()));
        for i in 0..=QUANTITIES.len() {
            let means: Vec<f64> =
                members.iter().filter_map(|c| c.stats[i].map(|s| s.0)).filter(|x| !x.is_nan()).collect();
            let n = means.len();
            let mean = if n > 0 { means.iter().sum::<f64>() / n as f64 } else { f64::NAN };
            let err = if n > 1 {
                (means.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt() / (n as f64).sqrt()
            } else {
                f64::NAN
            };
            f.push(e(mean));
            f.push(e(err));
            m.push(if n > 0 { pm(Some((mean, err)), false) } else { String::new() });
        }
        csv += &(f.join(",") + "\n");
        md += &format!("| {} |\n", m.join(" | "));
    }
    (csv, md)
}

/// Write `collected.csv`, `collected.md` (and `collected_seeds.csv` with a seed axis) into
/// the study's output directory; the paths written.
pub fn write(study: &Study) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(&study.out).map_err(|e| format!("{}: {e}", study.out.display()))?;
    let (csv, md, seeds) = tables(study);
    let mut text = format!(
        "# Study {}\n\nSteady-state means ± block-averaged standard errors (summary.json), one row per run.\n\n{md}",
        study.path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default()
    );
    let mut files = vec![(study.out.join("collected.csv"), csv)];
    if let Some((scsv, smd)) = seeds {
        text += &format!("\nMeans over the seeds ± standard error over the seeds (s/√n).\n\n{smd}");
        files.push((study.out.join("collected_seeds.csv"), scsv));
    }
    files.push((study.out.join("collected.md"), text));
    for (p, t) in &files {
        std::fs::write(p, t).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    Ok(files.into_iter().map(|(p, _)| p).collect())
}
