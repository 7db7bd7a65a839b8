//! The output directory of a shear run, checked before anything is computed: it must be
//! a directory (created if absent) that can be written, and must not hold another run
//! unless `--overwrite` is given.

use std::path::Path;

/// Files whose presence marks a directory as holding a run.
pub const RUN_FILES: [&str; 3] = ["config.toml", "series.csv", "summary.json"];

/// Create `out` if needed and check that a run can be written there: an existing file of
/// that name, a directory that cannot be created or written, or one that already holds a
/// run ([`RUN_FILES`]) without `overwrite`, is refused with the reason. Also checks that
/// the directories of the recordings `rrd` (its parent) and `vtk` can be written.
pub fn prepare_output(out: &Path, overwrite: bool, rrd: Option<&Path>, vtk: Option<&Path>) -> Result<(), String> {
    let shown = out.display();
    if out.exists() && !out.is_dir() {
        return Err(format!("--out {shown} exists and is not a directory"));
    }
    if out.is_dir() && !overwrite {
        let held: Vec<&str> = RUN_FILES.iter().copied().filter(|f| out.join(f).exists()).collect();
        if !held.is_empty() {
            return Err(format!(
                "--out {shown} already holds a run ({}): choose another directory, or give --overwrite to \
                 replace it",
                held.join(", ")
            ));
        }
    }
    writable_dir("--out", out)?;
    if let Some(rrd) = rrd {
        if rrd.is_dir() {
            return Err(format!("--rrd {} is a directory; give a file name", rrd.display()));
        }
        let parent = rrd.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if !parent.is_dir() {
            return Err(format!("--rrd {}: the directory {} does not exist", rrd.display(), parent.display()));
        }
        probe("--rrd", parent)?;
    }
    if let Some(vtk) = vtk {
        writable_dir("--vtk", vtk)?;
    }
    Ok(())
}

/// Create `dir` (and its parents) and check that a file can be written into it.
fn writable_dir(flag: &str, dir: &Path) -> Result<(), String> {
    if dir.exists() && !dir.is_dir() {
        return Err(format!("{flag} {} exists and is not a directory", dir.display()));
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{flag} {}: cannot create the directory: {e}", dir.display()))?;
    probe(flag, dir)
}

/// Write and remove a small file in `dir`.
fn probe(flag: &str, dir: &Path) -> Result<(), String> {
    let file = dir.join(format!(".polydem-write-test-{}", std::process::id()));
    std::fs::write(&file, b"")
        .map_err(|e| format!("{flag} {}: cannot write into the directory: {e}", dir.display()))?;
    std::fs::remove_file(&file).ok();
    Ok(())
}
