//! `polydem study …`: a study file's runs, locally or on Slurm, their state and their
//! collected statistics (see [`crate::study`]).

use clap::{Args, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use crate::signals::{EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_OK, EXIT_RUN_ERROR};
use crate::study::{Study, collect, runner, slurm, state};

/// Options of `polydem study`.
#[derive(Args, Debug)]
pub struct StudyArgs {
    /// What to do with the study.
    #[command(subcommand)]
    pub action: Action,
}

/// The study subcommands.
#[derive(Subcommand, Debug)]
pub enum Action {
    /// Run the study's runs on this machine, N at a time; completed runs are skipped and
    /// stopped ones resumed. Ctrl-C or SIGTERM stops every run with its checkpoint (exit 3).
    Run {
        /// The study file (TOML: out, `[base]`, `[axes]`, `[[rows]]`).
        file: PathBuf,
        /// Runs at a time.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..=1024))]
        jobs: u64,
        /// Seconds between progress lines.
        #[arg(long, default_value_t = 10.0, value_parser = super::number_above(0.0, 1e6, " s"))]
        report_every: f64,
    },
    /// Write OUT/slurm.sh, a Slurm job array with one task per run (each checkpoints
    /// before its time limit and requeues itself); with --submit, submit it.
    Slurm {
        /// The study file.
        file: PathBuf,
        /// Time limit of each task.
        #[arg(long, default_value = "24:00:00", value_name = "HH:MM:SS")]
        time: String,
        /// Seconds before the time limit at which Slurm sends SIGTERM.
        #[arg(long, default_value_t = 60)]
        margin: u32,
        /// Slurm partition.
        #[arg(long)]
        partition: Option<String>,
        /// The polydem binary the tasks run [default: this one].
        #[arg(long)]
        polydem: Option<PathBuf>,
        /// Submit the script with sbatch.
        #[arg(long)]
        submit: bool,
    },
    /// Run (or resume) run K of the study in the foreground: what each Slurm array task
    /// executes. Stopped by SIGTERM under Slurm, it requeues itself.
    #[command(hide = true)]
    Task {
        /// The study file.
        file: PathBuf,
        /// The run's index (SLURM_ARRAY_TASK_ID), from 0.
        k: usize,
    },
    /// Each run's state and the strain it reached.
    Status {
        /// The study file.
        file: PathBuf,
    },
    /// One table of every run's steady-state statistics: OUT/collected.csv and
    /// OUT/collected.md (with a seed axis, also means over the seeds).
    Collect {
        /// The study file.
        file: PathBuf,
    },
    /// List the runs the study file expands to (index, directory), without running them.
    List {
        /// The study file.
        file: PathBuf,
    },
}

fn bad(e: String) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(EXIT_BAD_INPUT)
}

fn failed(e: String) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(EXIT_RUN_ERROR)
}

fn exe() -> Result<PathBuf, String> {
    std::env::current_exe().map_err(|e| format!("cannot find the polydem binary: {e}"))
}

/// Run `polydem study …`; the exit code.
pub fn run(args: StudyArgs) -> ExitCode {
    let file = match &args.action {
        Action::Run { file, .. }
        | Action::Slurm { file, .. }
        | Action::Task { file, .. }
        | Action::Status { file }
        | Action::Collect { file }
        | Action::List { file } => file.clone(),
    };
    let study = match Study::read(&file) {
        Ok(s) => s,
        Err(e) => return bad(e),
    };
    match args.action {
        Action::Run { jobs, report_every, .. } => {
            let exe = match exe() {
                Ok(e) => e,
                Err(e) => return failed(e),
            };
            match runner::run(&study, jobs as usize, &exe, Duration::from_secs_f64(report_every)) {
                Ok(t) if t.interrupted => ExitCode::from(EXIT_INTERRUPTED),
                Ok(t) if t.failed > 0 => ExitCode::from(EXIT_RUN_ERROR),
                Ok(_) => ExitCode::from(EXIT_OK),
                Err(e) => failed(e),
            }
        }
        Action::Slurm { time, margin, partition, polydem, submit, .. } => {
            if let Err(e) = slurm::check_time(&time) {
                return bad(e);
            }
            let polydem = match polydem.map(Ok).unwrap_or_else(exe) {
                Ok(p) => std::path::absolute(&p).unwrap_or(p),
                Err(e) => return failed(e),
            };
            let o = slurm::ScriptOptions { time, margin, partition, polydem };
            let path = match slurm::write_script(&study, &o) {
                Ok(p) => p,
                Err(e) => return failed(e),
            };
            println!("{}", path.display());
            if submit {
                match slurm::submit(&path) {
                    Ok(answer) => println!("{answer}"),
                    Err(e) => return failed(e),
                }
            }
            ExitCode::from(EXIT_OK)
        }
        Action::Task { k, .. } => {
            let exe = match exe() {
                Ok(e) => e,
                Err(e) => return failed(e),
            };
            if let Err(e) = study.run(k) {
                return bad(e);
            }
            match slurm::task(&study, k, &exe) {
                Ok(c) => ExitCode::from(c),
                Err(e) => failed(e),
            }
        }
        Action::Status { .. } => {
            let (mut done, mut failed_n) = (0, 0);
            for r in &study.runs {
                let s = state::state(&r.dir);
                done += usize::from(s == state::State::Completed);
                let why = match &s {
                    state::State::Failed(w) => {
                        failed_n += 1;
                        format!(": {w}")
                    }
                    _ => String::new(),
                };
                let g = state::strain_reached(&r.dir).map_or("-".into(), |g| format!("{g:.4}"));
                println!("{:>4}  {:<40}  γ {g:>8} of {:<6}  {}{why}", r.index, r.name, r.config.strain, s.word());
            }
            println!("{done}/{} completed, {failed_n} failed ({})", study.runs.len(), study.out.display());
            ExitCode::from(EXIT_OK)
        }
        Action::Collect { .. } => match collect::write(&study) {
            Ok(paths) => {
                for p in paths {
                    println!("{}", p.display());
                }
                ExitCode::from(EXIT_OK)
            }
            Err(e) => failed(e),
        },
        Action::List { .. } => {
            for r in &study.runs {
                println!("{}\t{}", r.index, r.dir.display());
            }
            ExitCode::from(EXIT_OK)
        }
    }
}
