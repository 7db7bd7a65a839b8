//! A study as a Slurm job array: `polydem study slurm FILE [--time HH:MM:SS] [--submit]`
//! writes `OUT/slurm.sh`, one array task per run, and `polydem study task FILE K` is what
//! each task executes.
//!
//! The script asks for `--signal=B:TERM@MARGIN`: Slurm sends SIGTERM to the batch shell
//! MARGIN seconds (default 60) before the time limit; the script `exec`s polydem, so the
//! signal reaches it, the run writes its checkpoint and ends with exit code 3. The task
//! then requeues itself (`scontrol requeue ${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}`;
//! `--requeue` allows it), and the requeued task resumes from the checkpoint.
//! `--open-mode=append` keeps one log per task across requeues (`OUT/slurm-%A_%a.log`).
//! An explicit `scancel --batch --signal=TERM JOB_TASK` has the same effect.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use super::Study;
use super::file::prepare_run;
use super::state;
use crate::signals;

/// Options of the job script.
#[derive(Clone, Debug)]
pub struct ScriptOptions {
    /// Time limit of each task, `HH:MM:SS` (or `D-HH:MM:SS`).
    pub time: String,
    /// Seconds before the limit at which SIGTERM is sent.
    pub margin: u32,
    /// Partition (`--partition`), if any.
    pub partition: Option<String>,
    /// The polydem binary the tasks run (absolute).
    pub polydem: PathBuf,
}

/// Check a Slurm time limit: `[D-]HH:MM:SS` or `MM:SS` or minutes.
pub fn check_time(t: &str) -> Result<(), String> {
    let (days, rest) = match t.split_once('-') {
        Some((d, r)) => (Some(d), r),
        None => (None, t),
    };
    let parts: Vec<&str> = rest.split(':').collect();
    let ok = days.is_none_or(|d| d.parse::<u32>().is_ok())
        && (1..=3).contains(&parts.len())
        && parts.iter().all(|p| !p.is_empty() && p.len() <= 3 && p.parse::<u32>().is_ok());
    if ok { Ok(()) } else { Err(format!("--time {t}: must be HH:MM:SS (or D-HH:MM:SS, MM:SS, minutes)")) }
}

fn quote(s: &Path) -> String {
    format!("'{}'", s.display().to_string().replace('\'', r"'\''"))
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// The job script of `study`.
pub fn script(study: &Study, o: &ScriptOptions) -> String {
    let n = study.runs.len();
    let cwd = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
    let out = absolute(&study.out);
    let threads = study.runs.iter().map(|r| r.config.threads).max().unwrap_or(1).max(1);
    let name = study.path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or("study".into());
    let mut s = String::new();
    s += "#!/bin/bash\n";
    s += &format!(
        "# polydem study {}: {n} runs, one array task each (written by `polydem study slurm`).\n",
        study.path.display()
    );
    s += "# Each task runs or resumes its run; cut by SIGTERM before the time limit it writes its\n";
    s += "# checkpoint and requeues itself, and the requeued task resumes where it stopped.\n";
    s += &format!("#SBATCH --job-name=polydem-{name}\n");
    s += &format!("#SBATCH --array=0-{}\n", n.saturating_sub(1));
    s += &format!("#SBATCH --time={}\n", o.time);
    s += &format!("#SBATCH --signal=B:TERM@{}\n", o.margin);
    s += "#SBATCH --requeue\n";
    s += "#SBATCH --open-mode=append\n";
    s += "#SBATCH --ntasks=1\n";
    s += &format!("#SBATCH --cpus-per-task={threads}\n");
    s += &format!("#SBATCH --output={}/slurm-%A_%a.log\n", out.display());
    if let Some(p) = &o.partition {
        s += &format!("#SBATCH --partition={p}\n");
    }
    s += &format!("cd {}\n", quote(&cwd));
    s += &format!("exec {} study task {} \"$SLURM_ARRAY_TASK_ID\"\n", quote(&o.polydem), quote(&absolute(&study.path)));
    s
}

/// Write `OUT/slurm.sh`; its path.
pub fn write_script(study: &Study, o: &ScriptOptions) -> Result<PathBuf, String> {
    study.prepare()?;
    let path = study.out.join("slurm.sh");
    std::fs::write(&path, script(study, o)).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(path)
}

/// Submit the script with `sbatch`; sbatch's answer (the job id line).
pub fn submit(script: &Path) -> Result<String, String> {
    let out = Command::new("sbatch")
        .arg(script)
        .output()
        .map_err(|e| format!("cannot run sbatch ({e}): is Slurm installed here? the script is {}", script.display()))?;
    if !out.status.success() {
        return Err(format!("sbatch {} failed: {}", script.display(), String::from_utf8_lossy(&out.stderr).trim()));
    }
    Ok(String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

/// The job id to requeue from inside an array task (`ARRAYJOB_TASK`), or a plain job's.
pub fn own_job_id() -> Option<String> {
    let var = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
    match (var("SLURM_ARRAY_JOB_ID"), var("SLURM_ARRAY_TASK_ID")) {
        (Some(j), Some(t)) => Some(format!("{j}_{t}")),
        _ => var("SLURM_JOB_ID"),
    }
}

/// `polydem study task FILE K`: run or resume run `k` in the foreground (output inherited),
/// forwarding a stop request to it as SIGTERM. Stopped by a signal under Slurm, the task
/// requeues itself. The exit code of the run.
pub fn task(study: &Study, k: usize, exe: &Path) -> Result<u8, String> {
    crate::shear::run::install_interrupt_handler();
    let r = study.run(k)?;
    prepare_run(r)?;
    if !state::needs_running(&r.dir) {
        eprintln!("study task {k} ({}): {}, nothing to do", r.name, state::state(&r.dir).word());
        return Ok(match state::state(&r.dir) {
            state::State::Completed => signals::EXIT_OK,
            _ => signals::EXIT_BLOWN_UP,
        });
    }
    state::clear_failure(&r.dir);
    let mut cmd = state::command(exe, r);
    let how = cmd.get_args().next().map(|a| a.to_string_lossy().into_owned()).unwrap_or_default();
    eprintln!("study task {k} ({}): {how} in {}", r.name, r.dir.display());
    let mut child = cmd.stdin(Stdio::null()).spawn().map_err(|e| format!("cannot start {}: {e}", exe.display()))?;
    let mut forwarded = false;
    let status = loop {
        if let Some(s) = child.try_wait().map_err(|e| format!("waiting for run {k}: {e}"))? {
            break s;
        }
        if !forwarded && signals::stop_requested().is_some() {
            forwarded = true;
            state::signal(child.id(), libc::SIGTERM);
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let code = status.code();
    let strain = state::strain_reached(&r.dir).map_or("-".into(), |g| format!("{g:.4}"));
    eprintln!("study task {k} ({}): exit {code:?} at γ {strain} of {}", r.name, r.config.strain);
    match code {
        Some(c) if c == signals::EXIT_INTERRUPTED as i32 => {
            if let Some(id) = own_job_id() {
                eprintln!("study task {k}: stopped by a signal, checkpoint written; requeueing {id}");
                match Command::new("scontrol").args(["requeue", &id]).status() {
                    Ok(s) if s.success() => {}
                    Ok(s) => eprintln!("study task {k}: scontrol requeue {id} failed ({s}); resubmit to continue"),
                    Err(e) => eprintln!("study task {k}: cannot run scontrol ({e}); resubmit to continue"),
                }
            }
            Ok(signals::EXIT_INTERRUPTED)
        }
        Some(c) if (0..=255).contains(&c) => {
            if c != 0 {
                state::record_failure(&r.dir, code, "see the task's log");
            }
            Ok(c as u8)
        }
        _ => {
            state::record_failure(&r.dir, code, "see the task's log");
            Ok(signals::EXIT_RUN_ERROR)
        }
    }
}
