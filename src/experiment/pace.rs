//! Pacing: how many steps a stage runs between two looks at the stop flag, so that a signal
//! is answered within a bounded wall time however far apart the checks are.
//!
//! A chunk of steps up to the next check is run in pieces of about [`DEFAULT_TARGET`] seconds
//! of wall time each, sized from the measured time per step of the pieces before. The
//! pieces change nothing in the results: a run of `a + b` steps and a run of `a` then `b`
//! steps give the same state bit for bit (the engine keeps its caches across `run` calls;
//! tested in `tests/engine.rs`).

use std::time::Duration;

/// The default longest wall time between two looks at the stop flag, s.
pub const DEFAULT_TARGET: f64 = 0.5;

/// The piece sizer (module docs).
#[derive(Clone, Debug)]
pub struct Pace {
    /// Aimed wall time of one piece, s.
    target: f64,
    /// Measured wall time per step, s (none before the first piece).
    per_step: Option<f64>,
}

impl Pace {
    /// Pieces of about `target` seconds (at least 1 ms).
    pub fn new(target: Duration) -> Self {
        Self { target: target.as_secs_f64().max(1e-3), per_step: None }
    }

    /// Steps of the next piece when `left` steps remain to the check (at least 1 when
    /// `left > 0`). The first piece of a stage is one step (it measures); a piece grows at
    /// most eightfold over the one before, so a step that suddenly costs more (a list rebuild,
    /// a jam) still leaves the flag looked at soon.
    pub fn next(&self, left: u64, previous: u64) -> u64 {
        let Some(per_step) = self.per_step else { return left.min(1) };
        let fit = (self.target / per_step.max(1e-12)).floor();
        let cap = previous.max(1).saturating_mul(8) as f64;
        (fit.min(cap).min(left as f64) as u64).max(1).min(left)
    }

    /// Record that `steps` steps took `took` of wall time.
    pub fn observe(&mut self, steps: u64, took: Duration) {
        if steps > 0 {
            self.per_step = Some(took.as_secs_f64() / steps as f64);
        }
    }
}

impl Default for Pace {
    fn default() -> Self {
        Self::new(Duration::from_secs_f64(DEFAULT_TARGET))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_fit_the_target_and_grow_at_most_eightfold() {
        let mut p = Pace::new(Duration::from_millis(500));
        assert_eq!(p.next(1000, 0), 1, "the first piece measures");
        assert_eq!(p.next(0, 0), 0);
        p.observe(1, Duration::from_millis(1));
        assert_eq!(p.next(100_000, 1), 8, "grows eightfold at most");
        assert_eq!(p.next(100_000, 100), 500, "0.5 s at 1 ms a step");
        assert_eq!(p.next(300, 100), 300, "never past the check");
        p.observe(10, Duration::from_secs(10));
        assert_eq!(p.next(100_000, 500), 1, "a step slower than the target: one at a time");
    }
}
