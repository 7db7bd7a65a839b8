//! Samples: `polydem.generate(...)` (the sample of `polydem generate`, with its options as
//! keywords and its checks) and `polydem.Packing` (a packing file read, written, and seen as
//! numpy arrays).

use std::path::PathBuf;

use clap::Parser;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use polydem::cli::generate::{GenerateArgs, GenerateFailure, make};
use polydem::sample::Packing as PackingFile;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict};

use crate::errors::value;

/// A packing: the box, the grains (vertices in the world frame, m), the material and how it
/// was made. `Packing.read(path)` reads a packing file (`polydem generate`'s, a run's
/// `packing_end.json`), `write(path)` writes one, bit for bit the same numbers.
#[pyclass(module = "polydem._polydem")]
pub struct Packing {
    pub(crate) inner: PackingFile,
}

#[pymethods]
impl Packing {
    /// Read a packing file.
    #[staticmethod]
    fn read(path: PathBuf) -> PyResult<Self> {
        let inner = PackingFile::read(&path).map_err(|e| match e {
            polydem::sample::PackingError::Io { .. } => {
                pyo3::exceptions::PyFileNotFoundError::new_err(format!("{}: {e}", path.display()))
            }
            _ => PyValueError::new_err(format!("{}: {e}", path.display())),
        })?;
        Ok(Self { inner })
    }

    /// Write the packing file (JSON).
    fn write(&self, path: PathBuf) -> PyResult<()> {
        self.inner.write(&path).map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", path.display())))
    }

    fn __len__(&self) -> usize {
        self.inner.grains.len()
    }

    /// Box width, m.
    #[getter]
    fn width(&self) -> f64 {
        self.inner.domain.width
    }

    /// Box height, m.
    #[getter]
    fn height(&self) -> f64 {
        self.inner.domain.height
    }

    /// Mean area-equivalent grain diameter, m.
    #[getter]
    fn mean_diameter(&self) -> f64 {
        self.inner.mean_diameter
    }

    /// Areal density of the grains, kg/m².
    #[getter]
    fn density(&self) -> f64 {
        self.inner.density
    }

    /// The seed the sample was generated from.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// Grain ids, in file order.
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        self.inner.grains.iter().map(|g| g.id).collect::<Vec<_>>().into_pyarray(py)
    }

    /// Each grain's vertices, counter-clockwise, as an (k, 2) array (m).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
        self.inner
            .grains
            .iter()
            .map(|g| {
                let flat: Vec<f64> = g.vertices.iter().flat_map(|p| [p.x, p.y]).collect();
                Ok(PyArray1::from_vec(py, flat).reshape([g.vertices.len(), 2])?.into_any())
            })
            .collect()
    }

    /// Each grain's area centroid, an (n, 2) array (m).
    #[getter]
    fn centroids<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<f64> = self
            .inner
            .grains
            .iter()
            .flat_map(|g| {
                let c = polydem::geometry::polygon_centroid(&g.vertices);
                [c.x, c.y]
            })
            .collect();
        Ok(PyArray1::from_vec(py, flat).reshape([self.inner.grains.len(), 2])?.into_any())
    }

    /// Each grain's wall tag (`"top"`, `"bottom"`) or `None`.
    #[getter]
    fn walls(&self) -> Vec<Option<String>> {
        self.inner.grains.iter().map(|g| g.wall.clone()).collect()
    }

    /// The share of contacts between grains that were neighbours in the tessellation the
    /// grains came from, as `polydem generate` reports it (`None` when not recorded).
    #[getter]
    fn preparation<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        match &self.inner.preparation {
            None => Ok(None),
            Some(p) => {
                let json = serde_json::to_string(p).map_err(crate::errors::runtime)?;
                Ok(Some(py.import("json")?.call_method1("loads", (json,))?))
            }
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Packing({} grains, box {:.4e} × {:.4e} m, d = {:.4e} m, seed {})",
            self.inner.grains.len(),
            self.inner.domain.width,
            self.inner.domain.height,
            self.inner.mean_diameter,
            self.inner.seed
        )
    }
}

#[derive(Parser)]
#[command(name = "generate")]
struct GenerateCommand {
    #[command(flatten)]
    args: GenerateArgs,
}

/// The options of `polydem generate` as its command line, from keywords (`spread=2.0` →
/// `--spread 2.0`, `hold_rotations=True` → `--hold-rotations`).
fn arguments(keys: Option<&Bound<'_, PyDict>>, progress: bool) -> PyResult<Vec<String>> {
    // `out` is required by the command line and unused here.
    let mut argv = vec!["generate".to_string(), "--out".to_string(), "-".to_string()];
    if !progress {
        argv.push("--quiet".into());
    }
    for (k, v) in keys.into_iter().flat_map(|d| d.iter()) {
        let key: String = k.extract()?;
        if matches!(key.as_str(), "out" | "svg" | "quiet") {
            return Err(PyValueError::new_err(format!(
                "generate: `{key}` is not an option here (the packing is returned; write it with .write(path))"
            )));
        }
        let flag = format!("--{}", key.replace('_', "-"));
        if v.is_instance_of::<PyBool>() {
            if v.extract::<bool>()? {
                argv.push(flag);
            }
        } else if !v.is_none() {
            argv.push(flag);
            argv.push(v.str()?.to_string());
        }
    }
    Ok(argv)
}

/// Generate and compress a sample as `polydem generate` does (the same options as keywords,
/// the same checks: a bad value raises `ValueError` with the CLI's message), with the GIL
/// released; Ctrl-C stops the compression (`KeyboardInterrupt`, nothing kept).
#[pyfunction]
#[pyo3(signature = (*, progress=false, **keys))]
pub fn generate(py: Python<'_>, progress: bool, keys: Option<&Bound<'_, PyDict>>) -> PyResult<Packing> {
    let argv = arguments(keys, progress)?;
    let command = GenerateCommand::try_parse_from(&argv).map_err(|e| {
        // clap's first line, without its `error: ` and its pointer to `--help`.
        let text = e.to_string();
        let first = text.lines().next().unwrap_or_default();
        value(first.strip_prefix("error: ").unwrap_or(first))
    })?;
    polydem::signals::clear();
    // Ctrl-C stops the compression at its next check (polydem's handler, chained to Python's).
    let made = py.detach(|| polydem::signals::during(|| make(&command.args)));
    polydem::signals::clear();
    match made {
        Ok(g) => Ok(Packing { inner: g.packing }),
        Err(GenerateFailure { message, exit }) => Err(match exit {
            2 => PyValueError::new_err(message),
            // Python's own handler ran too (chained): its KeyboardInterrupt, raised once.
            3 => py.check_signals().err().unwrap_or_else(|| PyKeyboardInterrupt::new_err(message)),
            _ => PyRuntimeError::new_err(message),
        }),
    }
}
