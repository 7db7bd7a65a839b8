//! Cadences: how often a plugin's systems run, each plugin its own (`every(n)`), counted in
//! completed steps like [`MeasureEvery`](crate::measure::MeasureEvery).
//!
//! Systems in [`StepSet::Measure`](crate::schedule::StepSet::Measure) and
//! [`StepSet::Output`](crate::schedule::StepSet::Output) run before the clock advances (in
//! [`StepSet::Last`](crate::schedule::StepSet::Last)), so the step they complete is
//! `clock.step + 1`: [`completed`] is the one place that says so.

use bevy_ecs::prelude::*;

use crate::params::Clock;

/// Steps completed and simulated time (s) at the end of the step now running, as a system
/// in `Measure` or `Output` sees it.
pub fn completed(clock: &Clock) -> (u64, f64) {
    (clock.step + 1, clock.time + clock.dt)
}

/// Whether the step now running completes a multiple of `n` steps (`n = 0`: never).
pub fn due(clock: &Clock, n: u64) -> bool {
    n > 0 && completed(clock).0 % n == 0
}

/// Run condition: the step completes a multiple of `n` steps (`n = 0`: never).
pub fn every(n: u64) -> impl FnMut(Res<Clock>) -> bool + Clone {
    move |clock: Res<Clock>| due(&clock, n)
}
