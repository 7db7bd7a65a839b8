//! `polydem study run FILE --jobs N`: the study's runs on this machine, N at a time.
//!
//! Every run is a child process of the same binary ([`super::state::command`]: `shear`
//! for a run not started, `resume` for one with a checkpoint); completed runs (and runs
//! stopped by the blow-up guard) are skipped, so running a study again continues it. The
//! children's output is appended to `RUN/run.log`; on stderr: a line when a run starts or
//! ends, and every `report_every` seconds the strain each running run has reached and the
//! overall count. A stop request (SIGINT, SIGTERM, SIGHUP: [`crate::signals`]) forwards
//! SIGTERM to every running child, so each writes its checkpoint, waits for them and ends
//! with [`crate::signals::EXIT_INTERRUPTED`]; no new run is started.

use std::fs::OpenOptions;
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use super::Study;
use super::file::prepare_run;
use super::state::{self, State};
use crate::signals;

/// How the study run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Tally {
    /// Runs completed (including those already completed before).
    pub completed: usize,
    /// Runs that failed.
    pub failed: usize,
    /// Runs stopped by a stop request (checkpointed) or not started because of one.
    pub stopped: usize,
    /// Runs skipped because another process holds their directory ([`crate::run_lock`]).
    pub held: usize,
    /// Whether a stop was requested.
    pub interrupted: bool,
}

struct Active {
    index: usize,
    child: Child,
    started: Instant,
}

fn log_tail(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join(state::LOG_FILE)).unwrap_or_default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines[lines.len().saturating_sub(5)..].join("\n")
}

/// Run the study with `jobs` children at a time; `exe` is the polydem binary.
pub fn run(study: &Study, jobs: usize, exe: &Path, report_every: Duration) -> Result<Tally, String> {
    crate::shear::run::install_interrupt_handler();
    let n = study.runs.len();
    let mut pending = Vec::new();
    let mut tally = Tally { completed: 0, failed: 0, stopped: 0, held: 0, interrupted: false };
    for r in &study.runs {
        if let Some(h) = crate::run_lock::holder(&r.dir) {
            eprintln!("[{}] {}: skipped, another process runs it ({})", r.index, r.name, h.holder);
            tally.held += 1;
            continue;
        }
        prepare_run(r)?;
        match state::state(&r.dir) {
            State::Completed => tally.completed += 1,
            State::Failed(why) if !state::needs_running(&r.dir) => {
                eprintln!("[{}] {}: failed before, skipped: {why}", r.index, r.name);
                tally.failed += 1;
            }
            _ => pending.push(r.index),
        }
    }
    eprintln!(
        "study {}: {n} runs, {} completed before, {} to run, {jobs} at a time",
        study.path.display(),
        tally.completed,
        pending.len()
    );
    pending.reverse();
    let mut active: Vec<Active> = Vec::new();
    let mut forwarded = false;
    let mut last_report = Instant::now();
    loop {
        if signals::stop_requested().is_some() && !forwarded {
            forwarded = true;
            tally.interrupted = true;
            eprintln!("stop requested: SIGTERM to {} running runs (each writes its checkpoint)", active.len());
            for a in &active {
                state::signal(a.child.id(), libc::SIGTERM);
            }
        }
        while !forwarded && active.len() < jobs.max(1) {
            let Some(i) = pending.pop() else { break };
            let r = &study.runs[i];
            state::clear_failure(&r.dir);
            let log_path = r.dir.join(state::LOG_FILE);
            let log = OpenOptions::new()
                .create(true)
                .append(true)
                .open(&log_path)
                .map_err(|e| format!("{}: {e}", log_path.display()))?;
            let err = log.try_clone().map_err(|e| format!("{}: {e}", log_path.display()))?;
            let mut cmd = state::command(exe, r);
            let how = cmd.get_args().next().map(|a| a.to_string_lossy().into_owned()).unwrap_or_default();
            cmd.stdin(Stdio::null()).stdout(log).stderr(err);
            let child = cmd.spawn().map_err(|e| format!("cannot start {}: {e}", exe.display()))?;
            eprintln!("[{i}] {}: {} (pid {})", r.name, if how == "resume" { "resumed" } else { "started" }, child.id());
            active.push(Active { index: i, child, started: Instant::now() });
        }
        let mut k = 0;
        while k < active.len() {
            let a = &mut active[k];
            match a.child.try_wait() {
                Ok(None) => k += 1,
                Ok(Some(status)) => {
                    let r = &study.runs[a.index];
                    let secs = a.started.elapsed().as_secs_f64();
                    let code = status.code();
                    let word = match code {
                        Some(c) if c == signals::EXIT_OK as i32 => {
                            tally.completed += 1;
                            "completed".to_string()
                        }
                        Some(c) if c == signals::EXIT_INTERRUPTED as i32 => {
                            tally.stopped += 1;
                            "stopped, checkpoint written".to_string()
                        }
                        // Taken by another process between our look and its start.
                        Some(c) if c == signals::EXIT_BAD_INPUT as i32 && crate::run_lock::holder(&r.dir).is_some() => {
                            tally.held += 1;
                            "skipped, another process runs it".to_string()
                        }
                        // Our SIGTERM reached it before it could handle signals: nothing
                        // to continue from yet, not a failure (the next study run starts it).
                        None if forwarded => {
                            tally.stopped += 1;
                            "stopped before its first checkpoint".to_string()
                        }
                        _ => {
                            tally.failed += 1;
                            let tail = log_tail(&r.dir);
                            state::record_failure(&r.dir, code, &tail);
                            format!(
                                "FAILED ({}; see {})",
                                code.map_or("a signal".into(), |c| format!("exit {c}")),
                                r.dir.join(state::LOG_FILE).display()
                            )
                        }
                    };
                    let strain = state::strain_reached(&r.dir).map_or("-".into(), |g| format!("{g:.4}"));
                    eprintln!(
                        "[{}] {}: {word} at γ {strain} of {} after {secs:.1} s",
                        a.index, r.name, r.config.strain
                    );
                    active.swap_remove(k);
                }
                Err(e) => return Err(format!("waiting for run {}: {e}", a.index)),
            }
        }
        if active.is_empty() && (pending.is_empty() || forwarded) {
            break;
        }
        if last_report.elapsed() >= report_every {
            last_report = Instant::now();
            let mut now: Vec<String> = active
                .iter()
                .map(|a| {
                    let r = &study.runs[a.index];
                    let g = state::strain_reached(&r.dir).map_or("settling".into(), |g| format!("γ {g:.3}"));
                    format!("{} {g}/{}", r.name, r.config.strain)
                })
                .collect();
            now.sort();
            eprintln!(
                "study: {}/{n} completed, {} failed, {} running, {} waiting; {}",
                tally.completed,
                tally.failed,
                active.len(),
                pending.len(),
                now.join("; ")
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    tally.stopped += pending.len();
    eprintln!(
        "study: {}/{n} completed, {} failed, {} stopped or not run, {} held by another process{}",
        tally.completed,
        tally.failed,
        tally.stopped,
        tally.held,
        if tally.interrupted { " (stopped by a signal: `polydem study run` again continues)" } else { "" }
    );
    Ok(tally)
}
