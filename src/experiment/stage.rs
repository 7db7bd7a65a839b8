//! Stages: a simulation advanced in chunks up to checks, until a condition holds, a step
//! budget is spent, a stop is requested (a signal, [`crate::signals`]) or the step reports a
//! failure ([`Diagnostics`]); how it ended is returned, never hidden.
//!
//! A stage counts its own steps (`0` at its start, or where a checkpoint left it:
//! [`Stage::from_step`]) and checks after every `check_every`-th of them, counted from the
//! stage's start (or shifted onto another grid, [`Stage::align`]), so a resumed stage checks
//! at the same steps as one that never stopped.
//!
//! Two ways to drive one:
//! * [`Stage::run`] with a condition: `Stage::new("consolidate").check_every(500)
//!   .max_steps(500_000).run(&mut sim, |sim| at_rest(sim))`;
//! * [`Stage::advance`] in the caller's loop, for an experiment that does work at each check
//!   (sample, write, checkpoint): `while let Advance::Check(steps) = stage.advance(&mut sim)
//!   { …; if let Some(end) = stage.checked(&mut sim, &status) { … } }`.
//!
//! Between checks, a stage runs its steps in pieces of bounded wall time ([`Pace`], about
//! half a second) and looks at the stop flag between pieces, so a signal is answered within
//! a second however far apart the checks are; a stage stopped there has done a number of
//! steps off the check grid, which a checkpoint records like any other.
//!
//! The order at a check is fixed: the caller's measurement first, then the failure checks
//! ([`Stage::checked`]: every [`Stage::fail_when`], then the diagnostics), then the progress
//! report; a caller that writes a checkpoint does so after `checked`, so a failed state is
//! never checkpointed.

use super::pace::Pace;
use super::progress::Progress;
use crate::prelude::*;
use std::time::Instant;

/// How a stage ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Ending {
    /// Its condition held at a check.
    Reached,
    /// Its step budget ([`Stage::max_steps`]) was spent.
    MaxSteps,
    /// A stop was requested: by the signal with this number, or by the caller (0).
    Interrupted(i32),
    /// The step failed (a time-step failure in the diagnostics, or a [`Stage::fail_when`]
    /// check): what was found.
    Failed(String),
}

/// A stage's end: how, and after how many of its steps.
#[derive(Clone, Debug, PartialEq)]
pub struct StageEnd {
    /// How it ended.
    pub ending: Ending,
    /// Steps of the stage done (counted from its start).
    pub steps: u64,
}

/// What [`Stage::advance`] reached.
#[derive(Clone, Debug, PartialEq)]
pub enum Advance {
    /// A check, after this many steps of the stage.
    Check(u64),
    /// The end of the stage.
    Ended(StageEnd),
}

type Chunk<'a> = Box<dyn FnMut(&mut Simulation, u64) + 'a>;
type FailCheck<'a> = Box<dyn FnMut(&mut Simulation) -> Option<String> + 'a>;
type StopCheck<'a> = Box<dyn Fn(u64) -> bool + 'a>;

/// A stage of an experiment (see the module documentation).
pub struct Stage<'a> {
    name: String,
    check_every: u64,
    max_steps: u64,
    done: u64,
    offset: u64,
    report: Option<usize>,
    progress: Option<Progress>,
    chunk: Option<Chunk<'a>>,
    fail: Vec<FailCheck<'a>>,
    stop: Option<StopCheck<'a>>,
    pace: Pace,
    piece: u64,
}

impl<'a> Stage<'a> {
    /// A stage named `name` (the progress label): checks every 1000 steps, no step budget,
    /// no progress report.
    pub fn new(name: &str) -> Self {
        Self {
            name: name.to_string(),
            check_every: 1000,
            max_steps: u64::MAX,
            done: 0,
            offset: 0,
            report: None,
            progress: None,
            chunk: None,
            fail: Vec::new(),
            stop: None,
            pace: Pace::default(),
            piece: 0,
        }
    }

    /// Check after every `n`-th step of the stage (at least 1).
    pub fn check_every(mut self, n: u64) -> Self {
        self.check_every = n.max(1);
        self
    }

    /// End the stage after `n` steps ([`Ending::MaxSteps`]).
    pub fn max_steps(mut self, n: u64) -> Self {
        self.max_steps = n;
        self
    }

    /// The stage has done `n` steps already (resumed from a checkpoint).
    pub fn from_step(mut self, n: u64) -> Self {
        self.done = n;
        self
    }

    /// Check where `offset + steps` is a multiple of `check_every` instead of at multiples of
    /// the stage's own steps: with `offset` the clock's step at the stage's start, the checks
    /// fall on the steps that complete a multiple of `check_every` steps of the clock (those
    /// a measurement every `check_every` steps is taken in).
    pub fn align(mut self, offset: u64) -> Self {
        self.offset = offset;
        self
    }

    /// Report progress on stderr ([`Progress`]) for a system of `grains` grains.
    pub fn progress(mut self, enabled: bool, grains: usize) -> Self {
        self.report = enabled.then_some(grains);
        self
    }

    /// Run `n` steps with `f(sim, n)` instead of `sim.run(n)` (e.g. to update a control
    /// between pieces). It must advance the simulation by exactly `n` steps.
    pub fn chunks_with(mut self, f: impl FnMut(&mut Simulation, u64) + 'a) -> Self {
        self.chunk = Some(Box::new(f));
        self
    }

    /// Also fail when `f` finds something (its text) at a check.
    pub fn fail_when(mut self, f: impl FnMut(&mut Simulation) -> Option<String> + 'a) -> Self {
        self.fail.push(Box::new(f));
        self
    }

    /// Also stop ([`Ending::Interrupted`] with 0) when `f(steps)` says so, asked where the
    /// stop flag is (before a chunk and between its pieces).
    pub fn stop_when(mut self, f: impl Fn(u64) -> bool + 'a) -> Self {
        self.stop = Some(Box::new(f));
        self
    }

    /// Steps of the stage done.
    pub fn steps(&self) -> u64 {
        self.done
    }

    /// End the stage now with [`Ending::Reached`] (a caller's condition held at a check).
    pub fn reached(&mut self) -> StageEnd {
        self.end(Ending::Reached)
    }

    /// The stage's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    fn end(&mut self, ending: Ending) -> StageEnd {
        if let Some(p) = self.progress.as_mut() {
            p.finish();
        }
        StageEnd { ending, steps: self.done }
    }

    /// Whether a stop was requested (the signal flag, then the caller's [`Stage::stop_when`]).
    fn stop_asked(&self) -> Option<i32> {
        crate::signals::stop_requested().or_else(|| self.stop.as_ref().is_some_and(|f| f(self.done)).then_some(0))
    }

    /// Run up to the next check or the end of the stage. A stop request is looked at before
    /// every chunk and between its pieces (module docs), so a stage stopped by a signal may
    /// end between two checks.
    pub fn advance(&mut self, sim: &mut Simulation) -> Advance {
        if self.progress.is_none()
            && let Some(grains) = self.report
        {
            self.progress = Some(Progress::new(&self.name, self.max_steps, grains, true));
        }
        loop {
            if self.done >= self.max_steps {
                return Advance::Ended(self.end(Ending::MaxSteps));
            }
            if let Some(sig) = self.stop_asked() {
                return Advance::Ended(self.end(Ending::Interrupted(sig)));
            }
            let to_check = self.check_every - (self.offset + self.done) % self.check_every;
            let mut left = to_check.min(self.max_steps - self.done);
            while left > 0 {
                let k = self.pace.next(left, self.piece);
                let started = Instant::now();
                match self.chunk.as_mut() {
                    Some(f) => f(sim, k),
                    None => sim.run(k),
                }
                self.pace.observe(k, started.elapsed());
                (self.piece, self.done, left) = (k, self.done + k, left - k);
                if left > 0
                    && let Some(sig) = self.stop_asked()
                {
                    return Advance::Ended(self.end(Ending::Interrupted(sig)));
                }
            }
            if self.at_grid() {
                return Advance::Check(self.done);
            }
        }
    }

    fn at_grid(&self) -> bool {
        (self.offset + self.done).is_multiple_of(self.check_every)
    }

    /// Whether the stage stands at one of its checks (not between two, where a stop can
    /// leave it).
    pub fn at_check(&self) -> bool {
        self.at_grid() || self.done >= self.max_steps
    }

    /// The failure checks of a check (every [`Stage::fail_when`], then the diagnostics), and
    /// the progress report with `status`; the stage's end if it failed.
    pub fn checked(&mut self, sim: &mut Simulation, status: &str) -> Option<StageEnd> {
        if let Some(what) = self.failure(sim) {
            return Some(self.end(Ending::Failed(what)));
        }
        if let Some(p) = self.progress.as_mut() {
            p.tick(self.done, status);
        }
        None
    }

    /// What the failure checks find now (every [`Stage::fail_when`], then the diagnostics),
    /// without a progress report: a caller stopped between checks asks this before it
    /// writes a checkpoint.
    pub fn failure(&mut self, sim: &mut Simulation) -> Option<String> {
        for f in &mut self.fail {
            if let Some(what) = f(sim) {
                return Some(what);
            }
        }
        let d = sim.diagnostics();
        d.failed().then(|| format!("time-step failure recorded by the step: {d:?}"))
    }

    /// Run the stage to its end: at every check, the failure checks, then `until(sim)`.
    pub fn run(mut self, sim: &mut Simulation, mut until: impl FnMut(&mut Simulation) -> bool) -> StageEnd {
        loop {
            match self.advance(sim) {
                Advance::Ended(end) => return end,
                Advance::Check(_) => {
                    if let Some(end) = self.checked(sim, "") {
                        return end;
                    }
                    if until(sim) {
                        return self.end(Ending::Reached);
                    }
                }
            }
        }
    }
}
