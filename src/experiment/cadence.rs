//! Cadences: how often a plugin's systems run, each plugin its own (`every(n)`), counted in
//! completed steps like [`MeasureEvery`](crate::measure::MeasureEvery).
//!
//! Systems in [`StepSet::Measure`](crate::schedule::StepSet::Measure) and
//! [`StepSet::Output`](crate::schedule::StepSet::Output) run after the clock advanced (at the
//! end of [`StepSet::Correct`](crate::schedule::StepSet::Correct)), so the clock they read
//! counts the step they complete.

use bevy_ecs::prelude::*;

use crate::params::Clock;

/// Steps completed and simulated time (s) at the end of the step now running, as a system
/// in `Measure` or `Output` sees it.
pub fn completed(clock: &Clock) -> (u64, f64) {
    (clock.step, clock.time)
}

/// Whether the step now running completes a multiple of `n` steps (`n = 0`: never).
pub fn due(clock: &Clock, n: u64) -> bool {
    n > 0 && completed(clock).0.is_multiple_of(n)
}

/// Run condition: the step completes a multiple of `n` steps (`n = 0`: never).
pub fn every(n: u64) -> impl FnMut(Res<Clock>) -> bool + Clone {
    move |clock: Res<Clock>| due(&clock, n)
}
