//! Python callbacks at a cadence inside a shear run's loop, and Python's own stop requests.
//!
//! The run's chunks of steps go through a [`ChunkRunner`] that splits them at multiples of
//! each callback's interval (counted in shear steps) and, between the pieces, takes the GIL:
//! it runs Python's signal handlers (Ctrl-C) and calls the callbacks that are due with a
//! [`View`] of the state. The steps themselves run without the GIL at the engine's speed;
//! splitting a chunk does not change a bit of the result (the state between two
//! `Simulation::run` calls is exact).
//!
//! An exception (a callback's, or `KeyboardInterrupt`) is kept, the run is asked to stop as a
//! signal would ask it (the remaining steps of the chunk run, then the run ends `Interrupted`
//! with its files and checkpoint written), and the exception is raised when `run` returns.

use std::cell::Cell;
use std::rc::Rc;
use std::sync::{Arc, Mutex};

use polydem::shear::control::{ChunkRunner, ChunkStage};
use polydem::simulation::Simulation;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::state::{self, Walls};

/// A callback and its interval in shear steps.
pub struct Callback {
    /// Interval, steps (> 0).
    pub every: u64,
    /// The Python callable, called with a [`View`].
    pub function: Py<PyAny>,
}

/// What the chunk runner shares with the `run` call that installed it.
#[derive(Default)]
pub struct Shared {
    /// The callbacks, in the order they were added.
    pub callbacks: Vec<Callback>,
    /// The first exception raised inside the run.
    pub error: Option<PyErr>,
}

/// The chunk runner of one `run` call.
pub fn runner(shared: Arc<Mutex<Shared>>, walls: Walls) -> ChunkRunner {
    Arc::new(Mutex::new(move |sim: &mut Simulation, k: u64, stage: ChunkStage| {
        let mut left = k;
        while left > 0 {
            let piece = match stage {
                ChunkStage::Shearing { clock_at_start } => {
                    let done = sim.clock().step - clock_at_start;
                    let s = shared.lock().unwrap_or_else(|e| e.into_inner());
                    let live = s.error.is_none();
                    let next = s.callbacks.iter().filter(|_| live).map(|c| c.every - done % c.every).min();
                    next.unwrap_or(left).min(left)
                }
                ChunkStage::Settling => left,
            };
            sim.run(piece);
            left -= piece;
            between_pieces(sim, stage, &shared, walls);
        }
    }))
}

/// Python's turn between two pieces: signals, then the callbacks that are due.
fn between_pieces(sim: &mut Simulation, stage: ChunkStage, shared: &Arc<Mutex<Shared>>, walls: Walls) {
    Python::attach(|py| {
        let mut s = shared.lock().unwrap_or_else(|e| e.into_inner());
        if s.error.is_some() {
            return;
        }
        if let Err(e) = py.check_signals() {
            s.error = Some(e);
            polydem::signals::request_stop(2);
            return;
        }
        let ChunkStage::Shearing { clock_at_start } = stage else { return };
        let done = sim.clock().step - clock_at_start;
        let due: Vec<Py<PyAny>> =
            s.callbacks.iter().filter(|c| done.is_multiple_of(c.every)).map(|c| c.function.clone_ref(py)).collect();
        // The lock is not held while Python runs (a callback may add another).
        drop(s);
        for f in due {
            let valid = Rc::new(Cell::new(true));
            let view = View { sim: sim as *mut Simulation, walls, clock_at_start, valid: valid.clone() };
            let result = Py::new(py, view).and_then(|v| f.call1(py, (v,)));
            valid.set(false);
            if let Err(e) = result {
                shared.lock().unwrap_or_else(|e| e.into_inner()).error = Some(e);
                polydem::signals::request_stop(2);
                return;
            }
        }
    });
}

/// The state of a running shear cell, passed to a callback and valid only during the call:
/// the same readings and controls as the `Shear` object's, on the step just completed.
#[pyclass(unsendable, module = "polydem._polydem")]
pub struct View {
    sim: *mut Simulation,
    walls: Walls,
    clock_at_start: u64,
    valid: Rc<Cell<bool>>,
}

impl View {
    fn sim(&mut self) -> PyResult<(&mut Simulation, Walls)> {
        if !self.valid.get() {
            return Err(PyRuntimeError::new_err(
                "this view belongs to a callback that has returned; read the state from the Shear object",
            ));
        }
        // SAFETY: valid only while the callback runs, inside the chunk runner that holds the
        // simulation's only mutable borrow and does nothing else until the callback returns;
        // the view is unsendable, so it is used on this thread only.
        Ok((unsafe { &mut *self.sim }, self.walls))
    }
}

#[pymethods]
impl View {
    /// Shear steps completed.
    #[getter]
    fn step(&mut self) -> PyResult<u64> {
        let at_start = self.clock_at_start;
        Ok(self.sim()?.0.clock().step - at_start)
    }

    /// The shear strain γ.
    #[getter]
    fn strain(&mut self) -> PyResult<f64> {
        let (sim, walls) = self.sim()?;
        Ok(state::strain(&sim.world, walls))
    }

    /// The clock: `step` (all steps, settling included), `time` (s), `dt` (s).
    fn clock<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state::clock(py, &self.sim()?.0.world)
    }

    /// The grains as arrays (see `Shear.grains`).
    fn grains<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (sim, walls) = self.sim()?;
        state::grains(py, &mut sim.world, walls)
    }

    /// The contacts as arrays (see `Shear.contacts`).
    fn contacts<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state::contacts(py, &self.sim()?.0.world)
    }

    /// The walls (see `Shear.walls`).
    fn walls<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (sim, walls) = self.sim()?;
        state::walls(py, &sim.world, walls)
    }

    /// The latest sample's series row (see `Shear.measurements`).
    fn measurements<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state::measurements(py, &self.sim()?.0.world)
    }

    /// Drive a wall (`"top"` or `"bottom"`) along x at `velocity` m/s from the next step.
    fn set_wall_velocity(&mut self, wall: &str, velocity: f64) -> PyResult<()> {
        let (sim, walls) = self.sim()?;
        state::set_wall_velocity(&mut sim.world, walls, wall, velocity)
    }

    /// The normal force F_n on the top wall, N.
    #[getter]
    fn get_normal_force(&mut self) -> PyResult<f64> {
        Ok(state::normal_force(&self.sim()?.0.world))
    }

    #[setter]
    fn set_normal_force(&mut self, force: f64) -> PyResult<()> {
        let (sim, walls) = self.sim()?;
        state::set_normal_force(&mut sim.world, walls, force)
    }

    /// The interparticle friction μ.
    #[getter]
    fn get_friction(&mut self) -> PyResult<f64> {
        Ok(state::friction(&self.sim()?.0.world))
    }

    #[setter]
    fn set_friction(&mut self, mu: f64) -> PyResult<()> {
        state::set_friction(&mut self.sim()?.0.world, mu)
    }
}
