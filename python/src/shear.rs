//! `polydem.Shear`: the shear run of `polydem shear` (the same run, files and bits), driven
//! from Python: run to the end, or pause at a step count or a strain and continue; read the
//! state; change the walls' drive, the normal force and μ between calls or from callbacks at
//! a cadence; checkpoint and resume through the CLI's files.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

use polydem::cli::shear::{ShearArgs, branch_with, input_or_run, open};
use polydem::shear::ShearRun;
use polydem::shear::checkpoint::ShearCheckpoint;
use polydem::shear::control::Pause;
use polydem::shear::resume::ResumeOptions;
use polydem::shear::run::RunEnding;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::cadence::{Registered, finished, runner};
use crate::errors::{failure, runtime};
use crate::state::{self, Walls};

/// A shear run in its output directory.
///
/// `Shear(out, config=None, *, overwrite=False, progress=False, **keys)` opens a new run as
/// `polydem shear --out OUT` would: `config` is a TOML file's path or a dict of its keys,
/// `keys` override it (the same keys and checks as the CLI: a bad one raises `ValueError`
/// with the CLI's message). Nothing runs until `run`.
#[pyclass(module = "polydem._polydem")]
pub struct Shear {
    run: Mutex<Option<ShearRun>>,
    callbacks: Registered,
    out: PathBuf,
}

fn ending_name(e: RunEnding) -> &'static str {
    match e {
        RunEnding::Completed => "completed",
        RunEnding::Interrupted => "interrupted",
        RunEnding::Failed => "failed",
    }
}

impl Shear {
    fn wrap(run: ShearRun) -> Self {
        let out = run.out.clone();
        Self { run: Mutex::new(Some(run)), callbacks: Registered::default(), out }
    }

    /// The run, unless it is running (a callback reads the state from its view) or closed.
    fn held(&self) -> PyResult<MutexGuard<'_, Option<ShearRun>>> {
        let guard = self.run.try_lock().map_err(|_| {
            PyRuntimeError::new_err("the run is running: a callback reads and changes the state through its view")
        })?;
        if guard.is_none() {
            return Err(PyRuntimeError::new_err("the run is closed"));
        }
        Ok(guard)
    }

    fn with<T>(&self, f: impl FnOnce(&mut ShearRun) -> PyResult<T>) -> PyResult<T> {
        let mut guard = self.held()?;
        f(guard.as_mut().expect("held() checks the run is open"))
    }
}

fn walls_of(run: &ShearRun) -> Walls {
    Walls { top: run.cell.top, bottom: run.cell.bottom }
}

#[pymethods]
impl Shear {
    #[new]
    #[pyo3(signature = (out, config=None, *, overwrite=false, progress=false, **keys))]
    fn new(
        out: PathBuf,
        config: Option<&Bound<'_, PyAny>>,
        overwrite: bool,
        progress: bool,
        keys: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let cfg = crate::config::resolve(config, keys)?;
        let args = ShearArgs { out, overwrite, quiet: !progress, ..ShearArgs::default() };
        Ok(Self::wrap(open(cfg, &args).map_err(failure)?))
    }

    /// Continue the run in `out` from its checkpoint, as `polydem resume OUT` does; `strain`
    /// raises its end strain, `steady_from`, `threads` and `checkpoint_every` (minutes) replace
    /// the run's.
    #[staticmethod]
    #[pyo3(signature = (out, *, strain=None, steady_from=None, threads=None, checkpoint_every=None, progress=false))]
    fn resume(
        out: PathBuf,
        strain: Option<f64>,
        steady_from: Option<f64>,
        threads: Option<usize>,
        checkpoint_every: Option<f64>,
        progress: bool,
    ) -> PyResult<Self> {
        let options = ResumeOptions { strain, steady_from, threads, checkpoint_every };
        let run = ShearRun::resume(&out, &options, progress).map_err(|e| failure(input_or_run(e)))?;
        Ok(Self::wrap(run))
    }

    /// Branch a new run in `out` from the checkpoint of the run in `source` (or the
    /// checkpoint file), as `polydem shear --from SOURCE --out OUT` does: the saved state with
    /// `keys` changed (only velocity, strain, steady_from, dt, friction, background_damping,
    /// threads, every, profile_increment, checkpoint_every and the recording keys may differ).
    #[staticmethod]
    #[pyo3(signature = (source, out, *, overwrite=false, progress=false, **keys))]
    fn branch(
        source: PathBuf,
        out: PathBuf,
        overwrite: bool,
        progress: bool,
        keys: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let saved = ShearCheckpoint::load(&source).map_err(|e| PyValueError::new_err(e.to_string()))?;
        // As on the command line, a new end strain without steady_from puts it at the half.
        let cfg = crate::config::resolve_onto(&saved.config, keys)?;
        let args = ShearArgs { out, overwrite, quiet: !progress, from: Some(source.clone()), ..ShearArgs::default() };
        Ok(Self::wrap(branch_with(&source, &saved, cfg, &args).map_err(failure)?))
    }

    /// Run with the GIL released: to the end strain (no argument), for `steps` more shear
    /// steps, or to `strain` (pausing there if it is below the end strain, extending the run
    /// if above). The settle, when still to do, runs first. A pause ends the call as a stop
    /// would (the files and the checkpoint written, so `polydem resume` could continue it);
    /// the next call continues with the same bits as a run that never paused. Callbacks added
    /// with `every` run inside. Returns `{"ending", "step", "strain"}`; Ctrl-C raises
    /// `KeyboardInterrupt` once the checkpoint is written.
    #[pyo3(signature = (*, steps=None, strain=None, progress=None))]
    fn run<'py>(
        &self,
        py: Python<'py>,
        steps: Option<u64>,
        strain: Option<f64>,
        progress: Option<bool>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mut guard = self.held()?;
        let run = guard.as_mut().expect("held() checks the run is open");
        let pause = match (steps, strain) {
            (Some(_), Some(_)) => return Err(PyValueError::new_err("give steps or strain, not both")),
            (Some(n), None) => Some(Pause::Steps(n)),
            (None, Some(g)) if !(g.is_finite() && g > 0.0) => {
                return Err(PyValueError::new_err(format!("strain = {g}: must be a positive number")));
            }
            (None, Some(g)) if g > run.config.strain => {
                run.extend_to(g).map_err(|e| failure(input_or_run(e)))?;
                None
            }
            (None, Some(g)) => Some(Pause::Strain(g)),
            (None, None) => None,
        };
        let extended = strain.is_some_and(|g| g >= run.config.strain);
        if run.record.ending == Some(RunEnding::Completed) && !extended {
            return Err(PyValueError::new_err(format!(
                "the run completed at γ = {} already; run(strain=…) with a larger strain extends it",
                run.config.strain
            )));
        }
        if let Some(p) = progress {
            run.progress = p;
        }
        let shared = self.callbacks.for_run(py);
        run.pause_at(pause);
        run.run_chunks_with(Some(runner(shared.clone(), walls_of(run))));
        let outcome = py.detach(|| run.execute(&|_| false));
        run.run_chunks_with(None);
        run.pause_at(None);
        finished(&shared)?;
        let outcome = outcome.map_err(runtime)?;
        let d = PyDict::new(py);
        d.set_item("ending", ending_name(outcome.ending))?;
        d.set_item("step", outcome.steps)?;
        d.set_item("strain", state::strain(&run.cell.sim.world, walls_of(run)))?;
        Ok(d)
    }

    /// Call `callback(view)` after every `n` shear steps inside `run` (steps counted from
    /// the start of shear). The view reads the state and sets the walls' drive, the normal
    /// force and μ, like this object; between calls the steps run at the engine's speed.
    fn every(&self, n: u64, callback: Py<PyAny>) -> PyResult<()> {
        self.callbacks.add(n, callback)
    }

    /// Remove every callback.
    fn clear_callbacks(&self) {
        self.callbacks.clear();
    }

    /// Write the checkpoint now (`OUT/checkpoint.cbor`, what `resume` reads); its path.
    fn save(&self) -> PyResult<PathBuf> {
        self.with(|run| {
            run.save_checkpoint().map_err(runtime)?;
            Ok(run.out.join(polydem::shear::checkpoint::FILE_NAME))
        })
    }

    /// Close the run: its directory's lock is released; the object can no longer run.
    fn close(&self) -> PyResult<()> {
        let mut guard = self.held()?;
        *guard = None;
        Ok(())
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_args))]
    fn __exit__(&self, _args: &Bound<'_, pyo3::types::PyTuple>) -> PyResult<bool> {
        self.close()?;
        Ok(false)
    }

    /// The output directory.
    #[getter]
    fn out(&self) -> PathBuf {
        self.out.clone()
    }

    /// The resolved configuration (every key) as a dict.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.with(|run| crate::config::to_python(py, &run.config))
    }

    /// Shear steps completed (0 while settling).
    #[getter]
    fn step(&self) -> PyResult<u64> {
        self.with(|run| {
            Ok(match run.record.stage {
                polydem::shear::checkpoint::Phase::Shearing { steps } => steps,
                polydem::shear::checkpoint::Phase::Settling { .. } => 0,
            })
        })
    }

    /// The shear strain γ.
    #[getter]
    fn strain(&self) -> PyResult<f64> {
        self.with(|run| Ok(state::strain(&run.cell.sim.world, walls_of(run))))
    }

    /// The clock: `step` (all steps, settling included), `time` (s), `dt` (s).
    fn clock<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.with(|run| state::clock(py, &run.cell.sim.world))
    }

    /// The grains, sorted by id: `id`, `position` (m, (n, 2)), `angle` (rad), `velocity`
    /// (m/s), `angular_velocity` (rad/s), `force` (N), `torque` (N m), `mass` (kg), `wall`
    /// (0 free, 1 bottom, 2 top) and `vertices` (list of (k, 2) arrays, world frame, m).
    fn grains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.with(|run| {
            let walls = walls_of(run);
            state::grains(py, &mut run.cell.sim.world, &walls.coded())
        })
    }

    /// The contacts of the last step, sorted by (`id_i`, `id_j`): `id_i`, `id_j`, `wall_i`,
    /// `wall_j`, `centre_i`, `centre_j` (m; j's image next to i), `point` (m), `normal` (unit,
    /// i into j), `force_normal` (N, repulsive > 0), `force_tangential` (N, along (n_y, −n_x)),
    /// `sliding`.
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.with(|run| state::contacts(py, &run.cell.sim.world))
    }

    /// The walls: `top` and `bottom`, each with `velocity`, `displacement`, `force` and the
    /// control of its `x` and `y` axes.
    fn walls<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.with(|run| state::walls(py, &run.cell.sim.world, walls_of(run)))
    }

    /// The latest sample's series row (the columns of `series.csv`), empty before the first.
    fn measurements<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.with(|run| state::measurements(py, &run.cell.sim.world))
    }

    /// Drive a wall (`"top"` or `"bottom"`) along x at `velocity` m/s from the next step.
    fn set_wall_velocity(&self, wall: &str, velocity: f64) -> PyResult<()> {
        self.with(|run| {
            let walls = walls_of(run);
            state::set_wall_velocity(&mut run.cell.sim.world, walls, wall, velocity)
        })
    }

    /// The normal force F_n on the top wall, N.
    #[getter]
    fn get_normal_force(&self) -> PyResult<f64> {
        self.with(|run| Ok(state::normal_force(&run.cell.sim.world)))
    }

    #[setter]
    fn set_normal_force(&self, force: f64) -> PyResult<()> {
        self.with(|run| {
            let walls = walls_of(run);
            state::set_normal_force(&mut run.cell.sim.world, walls, force)?;
            run.cell.geometry.normal_force = force;
            Ok(())
        })
    }

    /// The interparticle friction μ.
    #[getter]
    fn get_friction(&self) -> PyResult<f64> {
        self.with(|run| Ok(state::friction(&run.cell.sim.world)))
    }

    #[setter]
    fn set_friction(&self, mu: f64) -> PyResult<()> {
        self.with(|run| state::set_friction(&mut run.cell.sim.world, mu))
    }

    /// The hash of every grain's state bits (as `summary.json`'s `state_hash`).
    fn state_hash(&self) -> PyResult<String> {
        self.with(|run| Ok(format!("{:016x}", run.cell.sim.state_hash())))
    }

    fn __repr__(&self) -> String {
        format!("Shear(out={:?})", self.out)
    }
}
