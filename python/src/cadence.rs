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

use polydem::experiment::BoxWalls;
use polydem::shear::control::{ChunkRunner, ChunkStage};
use polydem::simulation::Simulation;
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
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

/// The callbacks an object (`Shear`, `WallBox`) has registered with `every`.
#[derive(Default)]
pub struct Registered(Mutex<Vec<(u64, Py<PyAny>)>>);

impl Registered {
    fn list(&self) -> std::sync::MutexGuard<'_, Vec<(u64, Py<PyAny>)>> {
        self.0.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Add `callback`, called every `n` steps (> 0).
    pub fn add(&self, n: u64, callback: Py<PyAny>) -> PyResult<()> {
        if n == 0 {
            return Err(pyo3::exceptions::PyValueError::new_err("every: the interval is a number of steps > 0"));
        }
        self.list().push((n, callback));
        Ok(())
    }

    /// Remove every callback.
    pub fn clear(&self) {
        self.list().clear();
    }

    /// What one run shares with its chunk runner: these callbacks and no exception yet. The
    /// stop flag of an earlier run is cleared.
    pub fn for_run(&self, py: Python<'_>) -> Arc<Mutex<Shared>> {
        polydem::signals::clear();
        let callbacks = self.list().iter().map(|(n, f)| Callback { every: *n, function: f.clone_ref(py) }).collect();
        Arc::new(Mutex::new(Shared { callbacks, error: None }))
    }
}

/// After a run: its stop request cleared, and the exception it kept, if any.
pub fn finished(shared: &Arc<Mutex<Shared>>) -> PyResult<()> {
    polydem::signals::clear();
    match shared.lock().unwrap_or_else(|e| e.into_inner()).error.take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// What a view looks at: a shear cell (its two walls) or a wall box (its four).
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// The shear cell.
    Shear(Walls),
    /// A box of four walls.
    Box(BoxWalls),
}

/// The chunk runner of one shear `run` call.
pub fn runner(shared: Arc<Mutex<Shared>>, walls: Walls) -> ChunkRunner {
    Arc::new(Mutex::new(move |sim: &mut Simulation, k: u64, stage: ChunkStage| {
        let origin = match stage {
            ChunkStage::Shearing { clock_at_start } => Some(clock_at_start),
            ChunkStage::Settling => None,
        };
        advance(sim, k, origin, &shared, Kind::Shear(walls));
    }))
}

/// Run exactly `k` steps, split at the callbacks' multiples of the steps counted from the
/// clock's `origin` (no callbacks without one), with Python's turn between the pieces.
pub fn advance(sim: &mut Simulation, k: u64, origin: Option<u64>, shared: &Arc<Mutex<Shared>>, kind: Kind) {
    let mut left = k;
    while left > 0 {
        let piece = match origin {
            Some(origin) => {
                let done = sim.clock().step - origin;
                let s = shared.lock().unwrap_or_else(|e| e.into_inner());
                let live = s.error.is_none();
                let next = s.callbacks.iter().filter(|_| live).map(|c| c.every - done % c.every).min();
                next.unwrap_or(left).min(left)
            }
            None => left,
        };
        sim.run(piece);
        left -= piece;
        between_pieces(sim, origin, shared, kind);
    }
}

/// Keep `e` as the run's exception and ask the run to stop as a signal would.
pub fn fail(shared: &Arc<Mutex<Shared>>, e: PyErr) {
    shared.lock().unwrap_or_else(|e| e.into_inner()).error.get_or_insert(e);
    polydem::signals::request_stop(2);
}

/// Call `f` with a view of `sim`, valid for the call only.
pub fn with_view<R>(
    py: Python<'_>,
    sim: &mut Simulation,
    kind: Kind,
    origin: u64,
    f: impl FnOnce(Py<View>) -> PyResult<R>,
) -> PyResult<R> {
    let valid = Rc::new(Cell::new(true));
    let view = View { sim: sim as *mut Simulation, kind, clock_at_start: origin, valid: valid.clone() };
    let result = Py::new(py, view).and_then(f);
    valid.set(false);
    result
}

/// Python's turn between two pieces: signals, then the callbacks that are due.
fn between_pieces(sim: &mut Simulation, origin: Option<u64>, shared: &Arc<Mutex<Shared>>, kind: Kind) {
    Python::attach(|py| {
        let s = shared.lock().unwrap_or_else(|e| e.into_inner());
        if s.error.is_some() {
            return;
        }
        drop(s);
        if let Err(e) = py.check_signals() {
            return fail(shared, e);
        }
        let Some(origin) = origin else { return };
        let done = sim.clock().step - origin;
        let due: Vec<Py<PyAny>> = shared
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .callbacks
            .iter()
            .filter(|c| done.is_multiple_of(c.every))
            .map(|c| c.function.clone_ref(py))
            .collect();
        // The lock is not held while Python runs.
        for f in due {
            if let Err(e) = with_view(py, sim, kind, origin, |v| f.call1(py, (v,))) {
                return fail(shared, e);
            }
        }
    });
}

/// The state of a running simulation, passed to a callback and valid only during the call:
/// the same readings and controls as the `Shear` (or `WallBox`) object's, on the step just
/// completed.
#[pyclass(unsendable, module = "polydem._polydem")]
pub struct View {
    sim: *mut Simulation,
    kind: Kind,
    clock_at_start: u64,
    valid: Rc<Cell<bool>>,
}

impl View {
    fn sim(&mut self) -> PyResult<(&mut Simulation, Kind)> {
        if !self.valid.get() {
            return Err(PyRuntimeError::new_err(
                "this view belongs to a callback that has returned; read the state from the Shear object",
            ));
        }
        // SAFETY: valid only while the callback runs, inside the chunk runner that holds the
        // simulation's only mutable borrow and does nothing else until the callback returns;
        // the view is unsendable, so it is used on this thread only.
        Ok((unsafe { &mut *self.sim }, self.kind))
    }
}

impl View {
    fn shear(&mut self) -> PyResult<(&mut Simulation, Walls)> {
        match self.sim()? {
            (sim, Kind::Shear(walls)) => Ok((sim, walls)),
            _ => Err(PyTypeError::new_err("a wall box's view has no shear-cell walls (see WallBox)")),
        }
    }

    fn boxed(&mut self) -> PyResult<(&mut Simulation, BoxWalls)> {
        match self.sim()? {
            (sim, Kind::Box(walls)) => Ok((sim, walls)),
            _ => Err(PyTypeError::new_err("a shear cell's view has no wall box (see Shear)")),
        }
    }
}

#[pymethods]
impl View {
    /// Steps completed since the callbacks' origin (the start of shear; a box's first step).
    #[getter]
    fn step(&mut self) -> PyResult<u64> {
        let at_start = self.clock_at_start;
        Ok(self.sim()?.0.clock().step - at_start)
    }

    /// The clock: `step` (all steps), `time` (s), `dt` (s).
    fn clock<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state::clock(py, &self.sim()?.0.world)
    }

    /// The grains as arrays (see `Shear.grains`; in a box, `wall` 1–4 is left, right,
    /// bottom, top).
    fn grains<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        match self.sim()? {
            (sim, Kind::Shear(walls)) => state::grains(py, &mut sim.world, &walls.coded()),
            (sim, Kind::Box(walls)) => state::grains(py, &mut sim.world, &walls.walls()),
        }
    }

    /// The contacts as arrays (see `Shear.contacts`).
    fn contacts<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state::contacts(py, &self.sim()?.0.world)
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

    // The shear cell's.

    /// The shear strain γ.
    #[getter]
    fn strain(&mut self) -> PyResult<f64> {
        let (sim, walls) = self.shear()?;
        Ok(state::strain(&sim.world, walls))
    }

    /// The walls (see `Shear.walls`).
    fn walls<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (sim, walls) = self.shear()?;
        state::walls(py, &sim.world, walls)
    }

    /// The latest sample's series row (see `Shear.measurements`).
    fn measurements<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state::measurements(py, &self.shear()?.0.world)
    }

    /// Drive a wall (`"top"` or `"bottom"`) along x at `velocity` m/s from the next step.
    fn set_wall_velocity(&mut self, wall: &str, velocity: f64) -> PyResult<()> {
        let (sim, walls) = self.shear()?;
        state::set_wall_velocity(&mut sim.world, walls, wall, velocity)
    }

    /// The normal force F_n on the top wall, N.
    #[getter]
    fn get_normal_force(&mut self) -> PyResult<f64> {
        Ok(state::normal_force(&self.shear()?.0.world))
    }

    #[setter]
    fn set_normal_force(&mut self, force: f64) -> PyResult<()> {
        let (sim, walls) = self.shear()?;
        state::set_normal_force(&mut sim.world, walls, force)
    }

    // The wall box's.

    /// The box's latest measurement (see `WallBox.measure`).
    fn measure<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        crate::wall_box::measure(py, &self.boxed()?.0.world)
    }

    /// The box's faces and wall pressures now (see `WallBox.state`).
    fn state<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (sim, walls) = self.boxed()?;
        crate::wall_box::box_state(py, &sim.world, walls)
    }

    /// Kinetic energy of the free grains, J (per metre of depth).
    fn kinetic_energy(&mut self) -> PyResult<f64> {
        Ok(self.boxed()?.0.kinetic_energy())
    }

    /// Drive a pair of walls (`"sides"` or `"ends"`) from the next step (see `WallBox.drive`).
    fn drive(&mut self, pair: &str, drive: &Bound<'_, PyAny>) -> PyResult<()> {
        let (sim, walls) = self.boxed()?;
        crate::wall_box::drive(&mut sim.world, walls, pair, drive)
    }
}
