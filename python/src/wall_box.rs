//! `polydem.WallBox`: a packing between four smooth walls, each pair driven at a velocity,
//! by a force or as a stress servo (the experiment layer's `WallBox`, `BoxStressPlugin` and
//! `Stage`), run in stages until a Python condition holds, with callbacks at a cadence. The
//! biaxial test of `examples/biaxial.rs` in Python is `examples/python/biaxial.py`.
//!
//! A drive is a tuple: `("velocity", v)` (each wall inwards at v m/s), `("force", F)` (each
//! wall free along its axis under the inward force F, N) or `("stress", sigma, relax_speed)`
//! (a stress servo at σ N/m with relaxation speed m/s); `polydem.velocity`, `polydem.force`
//! and `polydem.stress` make them.

use std::sync::{Mutex, MutexGuard};

use polydem::experiment::{
    BoxMeasure, BoxStressPlugin, BoxWalls, Drive, Stage, WallBox as Walls, WallPair, spawn_packing,
};
use polydem::experiment::{Ending, wall_box::WALL_NAMES};
use polydem::prelude::*;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::cadence::{Kind, Registered, advance, fail, finished, with_view};
use crate::errors::value;
use crate::packing::Packing;
use crate::state;

/// A drive from its Python tuple.
fn drive_of(d: &Bound<'_, PyAny>) -> PyResult<Drive> {
    let bad = || {
        PyValueError::new_err(format!(
            "drive {}: give (\"velocity\", v), (\"force\", F) or (\"stress\", sigma, relax_speed)",
            d.repr().map(|r| r.to_string()).unwrap_or_default()
        ))
    };
    let t = d.cast::<PyTuple>().map_err(|_| bad())?;
    let kind: String = t.get_item(0).and_then(|k| k.extract()).map_err(|_| bad())?;
    let num = |k: usize| -> PyResult<f64> {
        let x: f64 = t.get_item(k).and_then(|v| v.extract()).map_err(|_| bad())?;
        if x.is_finite() { Ok(x) } else { Err(bad()) }
    };
    match (kind.as_str(), t.len()) {
        ("velocity", 2) => Ok(Drive::Velocity(num(1)?)),
        ("force", 2) => Ok(Drive::Force(num(1)?)),
        ("stress", 3) => {
            let (sigma, relax_speed) = (num(1)?, num(2)?);
            if !(sigma > 0.0 && relax_speed > 0.0) {
                return Err(PyValueError::new_err(format!(
                    "stress drive: sigma = {sigma} N/m and relax_speed = {relax_speed} m/s must be positive"
                )));
            }
            Ok(Drive::Stress { sigma, relax_speed })
        }
        _ => Err(bad()),
    }
}

fn pair_of(pair: &str) -> PyResult<WallPair> {
    match pair {
        "sides" => Ok(WallPair::Sides),
        "ends" => Ok(WallPair::Ends),
        _ => Err(PyValueError::new_err(format!(
            "pair `{pair}`: the pairs are `sides` (left, right) and `ends` (bottom, top)"
        ))),
    }
}

/// Drive the pair `pair` with the drive tuple `drive` from the next step.
pub fn drive(world: &mut World, walls: BoxWalls, pair: &str, drive: &Bound<'_, PyAny>) -> PyResult<()> {
    walls.drive(world, pair_of(pair)?, drive_of(drive)?);
    Ok(())
}

/// The latest box measurement (every `measure_every` steps): `step`, `strain_x`, `strain_y`,
/// `volumetric_strain` (from the box at the first measurement), `stress_xx`, `stress_xy`,
/// `stress_yx`, `stress_yy` (N/m, contacts over the box area, compression positive),
/// `width`, `height` (m, between the inner faces) and `pressures` (N/m on the left, right,
/// bottom, top walls); empty before the first measurement.
pub fn measure<'py>(py: Python<'py>, world: &World) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let Some(m) = world.get_resource::<BoxMeasure>() else { return Ok(d) };
    d.set_item("step", m.step)?;
    d.set_item("strain_x", m.strain_x())?;
    d.set_item("strain_y", m.strain_y())?;
    d.set_item("volumetric_strain", m.volumetric_strain())?;
    d.set_item("stress_xx", m.stress.xx)?;
    d.set_item("stress_xy", m.stress.xy)?;
    d.set_item("stress_yx", m.stress.yx)?;
    d.set_item("stress_yy", m.stress.yy)?;
    d.set_item("width", m.state.width)?;
    d.set_item("height", m.state.height)?;
    d.set_item("pressures", m.state.pressures)?;
    Ok(d)
}

/// The box now: `faces` (m: left x, right x, bottom y, top y), `width`, `height` (m) and
/// `pressures` (N/m, left, right, bottom, top), with `walls` naming their order.
pub fn box_state<'py>(py: Python<'py>, world: &World, walls: BoxWalls) -> PyResult<Bound<'py, PyDict>> {
    let s = walls.state(world);
    let d = PyDict::new(py);
    d.set_item("faces", s.faces)?;
    d.set_item("width", s.width)?;
    d.set_item("height", s.height)?;
    d.set_item("pressures", s.pressures)?;
    d.set_item("walls", WALL_NAMES)?;
    Ok(d)
}

/// A packing between four walls (module docs).
///
/// `WallBox(packing, *, sides, ends, thickness=None, overhang=None, smooth=True,
/// measure_every=200, threads=0, progress=False)`: the walls around the packing's box, of
/// thickness `thickness` (m; default half the mean diameter) reaching `overhang` beyond the
/// corners (m; default 0.3 of the box width), frictionless with `smooth`; the box measured
/// every `measure_every` steps.
#[pyclass(module = "polydem._polydem")]
pub struct WallBox {
    sim: Mutex<Simulation>,
    walls: BoxWalls,
    callbacks: Registered,
    grains: usize,
    progress: bool,
}

impl WallBox {
    fn sim(&self) -> PyResult<MutexGuard<'_, Simulation>> {
        self.sim
            .try_lock()
            .map_err(|_| PyRuntimeError::new_err("the box is running: a callback reads it through its view"))
    }
}

#[pymethods]
impl WallBox {
    #[new]
    #[pyo3(signature = (packing, *, sides, ends, thickness=None, overhang=None, smooth=true, measure_every=200, threads=0, progress=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        packing: &Packing,
        sides: &Bound<'_, PyAny>,
        ends: &Bound<'_, PyAny>,
        thickness: Option<f64>,
        overhang: Option<f64>,
        smooth: bool,
        measure_every: u64,
        threads: usize,
        progress: bool,
    ) -> PyResult<Self> {
        let p = &packing.inner;
        let (size, d) = (DVec2::new(p.domain.width, p.domain.height), p.mean_diameter);
        let (t, o) = (thickness.unwrap_or(0.5 * d), overhang.unwrap_or(0.3 * size.x));
        if !(t > 0.0 && o >= 0.0 && measure_every > 0) {
            return Err(PyValueError::new_err(format!(
                "thickness = {t} m must be positive, overhang = {o} m not negative, measure_every = {measure_every} > 0"
            )));
        }
        let mut b = SimulationBuilder::new(SimParams { threads, ..SimParams::default() });
        spawn_packing(&mut b, p);
        let mut walls = Walls::around(DVec2::ZERO, size).thickness(t).overhang(o);
        if smooth {
            walls = walls.smooth();
        }
        let walls = walls.sides(drive_of(sides)?).ends(drive_of(ends)?).spawn(&mut b);
        b.add_plugin(BoxStressPlugin { every: measure_every });
        let sim = b.build().map_err(value)?;
        Ok(Self { sim: Mutex::new(sim), walls, callbacks: Registered::default(), grains: p.grains.len(), progress })
    }

    /// Call `callback(view)` after every `n` steps (counted from the box's first step) inside
    /// `run` and `run_until`.
    fn every(&self, n: u64, callback: Py<PyAny>) -> PyResult<()> {
        self.callbacks.add(n, callback)
    }

    /// Run `steps` steps, the GIL released (callbacks inside).
    fn run(&self, py: Python<'_>, steps: u64) -> PyResult<()> {
        let mut guard = self.sim()?;
        let sim: &mut Simulation = &mut guard;
        let shared = self.callbacks.for_run(py);
        let kind = Kind::Box(self.walls);
        py.detach(|| advance(sim, steps, Some(0), &shared, kind));
        finished(&shared)
    }

    /// A stage: run until `condition(view)` is true, asked every `check_every` steps, at most
    /// `max_steps` steps; the GIL released between the checks. Returns how it ended:
    /// `"reached"`, `"max_steps"`, `"interrupted"` or the failure's text.
    #[pyo3(signature = (condition, *, check_every=1000, max_steps=u64::MAX, name="stage"))]
    fn run_until(
        &self,
        py: Python<'_>,
        condition: Py<PyAny>,
        check_every: u64,
        max_steps: u64,
        name: &str,
    ) -> PyResult<String> {
        let mut guard = self.sim()?;
        let sim: &mut Simulation = &mut guard;
        let shared = self.callbacks.for_run(py);
        let (kind, progress, grains) = (Kind::Box(self.walls), self.progress, self.grains);
        let end = py.detach(|| {
            let chunks = shared.clone();
            let stage = Stage::new(name)
                .check_every(check_every)
                .max_steps(max_steps)
                .progress(progress, grains)
                .chunks_with(move |sim, k| advance(sim, k, Some(0), &chunks, kind));
            stage.run(sim, |s| {
                Python::attach(|py| {
                    let asked = with_view(py, s, kind, 0, |v| condition.call1(py, (v,))?.is_truthy(py));
                    asked.unwrap_or_else(|e| {
                        fail(&shared, e);
                        true
                    })
                })
            })
        });
        finished(&shared)?;
        Ok(match end.ending {
            Ending::Reached => "reached".into(),
            Ending::MaxSteps => "max_steps".into(),
            Ending::Interrupted(_) => "interrupted".into(),
            Ending::Failed(what) => what,
        })
    }

    /// Drive the pair `pair` (`"sides"` or `"ends"`) with `drive` from the next step.
    fn drive(&self, pair: &str, drive: &Bound<'_, PyAny>) -> PyResult<()> {
        crate::wall_box::drive(&mut self.sim()?.world, self.walls, pair, drive)
    }

    /// The latest box measurement (see the module docs of `polydem._polydem.WallBox`).
    fn measure<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        measure(py, &self.sim()?.world)
    }

    /// The faces, size and wall pressures now.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        box_state(py, &self.sim()?.world, self.walls)
    }

    /// Kinetic energy of the free grains, J (per metre of depth).
    fn kinetic_energy(&self) -> PyResult<f64> {
        Ok(self.sim()?.kinetic_energy())
    }

    /// The grains as arrays (see `Shear.grains`; `wall` 1–4: left, right, bottom, top).
    fn grains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state::grains(py, &mut self.sim()?.world, &self.walls.walls())
    }

    /// The contacts as arrays (see `Shear.contacts`).
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state::contacts(py, &self.sim()?.world)
    }

    /// The clock: `step`, `time` (s), `dt` (s).
    fn clock<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        state::clock(py, &self.sim()?.world)
    }

    /// The interparticle friction μ of the grains.
    #[getter]
    fn get_friction(&self) -> PyResult<f64> {
        Ok(state::friction(&self.sim()?.world))
    }

    #[setter]
    fn set_friction(&self, mu: f64) -> PyResult<()> {
        state::set_friction(&mut self.sim()?.world, mu)
    }

    /// The hash of every grain's state bits.
    fn state_hash(&self) -> PyResult<String> {
        Ok(format!("{:016x}", self.sim()?.state_hash()))
    }
}
