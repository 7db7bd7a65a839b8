//! `polydem._polydem`: the extension module of the Python package. It mirrors the Rust API
//! (no second implementation): the shear run of `polydem shear` ([`shear`]), its state as
//! numpy arrays and its controls ([`state`]), callbacks at a cadence inside the run's loop
//! ([`cadence`]), a packing between four driven walls ([`wall_box`]), samples ([`packing`]), the configuration keys ([`config`]) and the
//! steady-state statistics of `summary.json` ([`statistics`]).

use pyo3::prelude::*;

mod cadence;
mod config;
mod errors;
mod packing;
mod shear;
mod state;
mod statistics;
mod wall_box;

/// The extension module.
#[pymodule]
fn _polydem(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<shear::Shear>()?;
    m.add_class::<cadence::View>()?;
    m.add_class::<packing::Packing>()?;
    m.add_class::<wall_box::WallBox>()?;
    m.add_function(wrap_pyfunction!(packing::generate, m)?)?;
    m.add_function(wrap_pyfunction!(statistics::steady_state, m)?)?;
    m.add_function(wrap_pyfunction!(statistics::columns_of, m)?)?;
    m.add_function(wrap_pyfunction!(config::config_keys, m)?)?;
    m.add_function(wrap_pyfunction!(config::resolve_config, m)?)?;
    Ok(())
}
