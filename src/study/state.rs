//! Where a run of a study stands, read from its directory, and the child command that
//! starts or continues it.
//!
//! * **completed**: `summary.json` says `"ending": "completed"`;
//! * **failed**: `summary.json` says `"failed"` (the blow-up guard stopped it), or the last
//!   attempt ended with another error (`study-failed.txt` holds the exit code and the
//!   message's last lines);
//! * **running or stopped**: it has a checkpoint (`checkpoint.cbor`) and is not completed;
//!   it continues with `polydem resume RUN`;
//! * **not started**: none of these; it starts with `polydem shear --config RUN/config.toml
//!   --out RUN`.
//!
//! The strain reached is the `strain` column of the last row of `series.csv`.

use std::path::Path;
use std::process::Command;

use super::Run;

/// File a failed attempt leaves in the run's directory.
pub const FAILED_FILE: &str = "study-failed.txt";
/// The children's stdout and stderr (appended to) under `polydem study run`.
pub const LOG_FILE: &str = "run.log";

/// A run's state.
#[derive(Clone, Debug, PartialEq)]
pub enum State {
    /// Nothing run yet (or nothing that can be continued).
    NotStarted,
    /// A checkpoint exists, the run has not completed: it is running, or was stopped.
    RunningOrStopped,
    /// Finished at its end strain.
    Completed,
    /// Stopped by the blow-up guard, or the last attempt failed: the reason.
    Failed(String),
}

impl State {
    /// A short word for tables.
    pub fn word(&self) -> &'static str {
        match self {
            State::NotStarted => "not started",
            State::RunningOrStopped => "running or stopped",
            State::Completed => "completed",
            State::Failed(_) => "failed",
        }
    }
}

/// The `ending` of `dir/summary.json`, if it reads.
pub fn ending(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    v.get("ending")?.as_str().map(str::to_owned)
}

/// The state of the run in `dir`.
pub fn state(dir: &Path) -> State {
    match ending(dir).as_deref() {
        Some("completed") => return State::Completed,
        Some("failed") => return State::Failed("stopped by the blow-up guard (see summary.json)".into()),
        _ => {}
    }
    if let Ok(why) = std::fs::read_to_string(dir.join(FAILED_FILE)) {
        return State::Failed(why.lines().next().unwrap_or("").to_owned());
    }
    if dir.join(super::super::shear::checkpoint::FILE_NAME).exists() {
        State::RunningOrStopped
    } else {
        State::NotStarted
    }
}

/// The strain of the last row of `dir/series.csv`, if there is one.
pub fn strain_reached(dir: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(dir.join("series.csv")).ok()?;
    let mut lines = text.lines();
    let col = lines.next()?.split(',').position(|h| h == "strain")?;
    let last = lines.rfind(|l| !l.trim().is_empty())?;
    last.split(',').nth(col)?.parse().ok()
}

/// The command that starts the run (`shear --config RUN/config.toml --out RUN
/// --overwrite`) or continues it from its checkpoint (`resume RUN`), with the binary `exe`.
pub fn command(exe: &Path, run: &Run) -> Command {
    let mut c = Command::new(exe);
    if run.dir.join(crate::shear::checkpoint::FILE_NAME).exists() {
        c.arg("resume").arg(&run.dir);
    } else {
        // --overwrite: the directory holds the study's config.toml (and perhaps the files
        // of an attempt killed before its first checkpoint).
        c.args(["shear", "--config"]).arg(run.dir.join("config.toml")).arg("--out").arg(&run.dir).arg("--overwrite");
    }
    c.arg("--quiet");
    c
}

/// Whether the run still needs running: not completed and not stopped by the blow-up
/// guard (a resumed blow-up would blow up again).
pub fn needs_running(dir: &Path) -> bool {
    !matches!(ending(dir).as_deref(), Some("completed") | Some("failed"))
}

/// Record a failed attempt (exit `code`, the message's last lines) in the run's directory.
pub fn record_failure(dir: &Path, code: Option<i32>, message: &str) {
    let tail: Vec<&str> = message.lines().rev().take(5).collect::<Vec<_>>().into_iter().rev().collect();
    let code = code.map_or_else(|| "killed by a signal".to_string(), |c| format!("exit code {c}"));
    let _ = std::fs::write(dir.join(FAILED_FILE), format!("{code}\n{}\n", tail.join("\n")));
}

/// Forget a failed attempt (before the next).
pub fn clear_failure(dir: &Path) {
    let _ = std::fs::remove_file(dir.join(FAILED_FILE));
}

/// Send `sig` to the process `pid`.
pub fn signal(pid: u32, sig: i32) {
    // SAFETY: kill(2) with a pid of our own child; no memory is touched.
    unsafe {
        libc::kill(pid as i32, sig);
    }
}
