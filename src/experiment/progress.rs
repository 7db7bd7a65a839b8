//! Progress of a stage on stderr: an [`indicatif`] bar (steps done of the stage's steps,
//! rate in particle-steps/s, ETA, the stage's status) when stderr is a terminal, and a
//! plain line every [`PLAIN_INTERVAL`] seconds when it is not, so that a scheduler's log
//! stays readable (no carriage returns, one line per report).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Instant;

/// Seconds between two plain progress lines (stderr not a terminal).
pub const PLAIN_INTERVAL: f64 = 30.0;

/// One stage's progress report.
pub struct Progress {
    label: String,
    total: u64,
    grains: usize,
    bar: Option<ProgressBar>,
    plain: bool,
    start: Instant,
    last: Option<Instant>,
    done0: Option<u64>,
}

impl Progress {
    /// A report for `total` steps of `grains` grains, labelled `label`; silent when
    /// `enabled` is false.
    pub fn new(label: &str, total: u64, grains: usize, enabled: bool) -> Self {
        let terminal = enabled && std::io::stderr().is_terminal();
        let bar = terminal.then(|| {
            let bounded = total != u64::MAX;
            let bar = ProgressBar::with_draw_target(bounded.then_some(total), ProgressDrawTarget::stderr_with_hz(2));
            let template = if bounded {
                "{prefix} {pos}/{len} steps [{elapsed_precise}, ETA {eta}] {msg}"
            } else {
                "{prefix} {pos} steps [{elapsed_precise}] {msg}"
            };
            let style = ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style);
            bar.set_prefix(label.to_string());
            bar
        });
        Self {
            label: label.to_string(),
            total,
            grains,
            bar,
            plain: enabled && !terminal,
            start: Instant::now(),
            last: None,
            done0: None,
        }
    }

    /// Particle-steps per second since the first report, as text (`-` before any step has
    /// been done since it).
    fn rate(&self, done: u64) -> String {
        let done0 = self.done0.unwrap_or(done);
        if done <= done0 {
            return "- particle-steps/s".into();
        }
        let rate = (done - done0) as f64 * self.grains as f64 / self.start.elapsed().as_secs_f64().max(1e-9);
        format!("{rate:.2e} particle-steps/s")
    }

    /// Report `done` steps of the stage with a status text.
    pub fn tick(&mut self, done: u64, status: &str) {
        let done0 = *self.done0.get_or_insert(done);
        if let Some(bar) = &self.bar {
            bar.set_position(done);
            bar.set_message(format!("{}  {status}", self.rate(done)));
            return;
        }
        if !self.plain || self.last.is_some_and(|t| t.elapsed().as_secs_f64() < PLAIN_INTERVAL) {
            return;
        }
        self.last = Some(Instant::now());
        let t = self.start.elapsed().as_secs_f64();
        let rate = self.rate(done);
        if self.total == u64::MAX {
            // A stage without a step budget: no total and no ETA.
            eprintln!("{} {done} steps  {rate}  {status}", self.label);
            return;
        }
        let eta = if done > done0 {
            format!("{:.0} s", t * self.total.saturating_sub(done) as f64 / (done - done0) as f64)
        } else {
            "-".into()
        };
        eprintln!("{} {done}/{} steps  {rate}  ETA {eta}  {status}", self.label, self.total);
    }

    /// Close the bar (the plain report needs nothing).
    pub fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.abandon();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.finish();
    }
}
