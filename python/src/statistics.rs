//! The steady-state statistics of `summary.json` (mean and block standard error of every
//! averaged column of the shear series over γ ≥ from), computed by the Rust code that
//! writes them.

use std::collections::BTreeMap;

use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use polydem::experiment::{Column, steady_state as window_statistics};
use polydem::shear::series::kind_of;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// `{column: (mean, error, samples)}` over the rows of `values` (a 2-D float array whose
/// columns are `names`, a shear series' columns: all of `series.csv`'s, or an older run's)
/// with `strain` at least `from_strain`. Angles (`theta_*`) get the axial mean; `step` and
/// `time` are not averaged.
#[pyfunction]
pub fn steady_state(
    names: Vec<String>,
    values: PyReadonlyArray2<'_, f64>,
    from_strain: f64,
) -> PyResult<BTreeMap<String, (f64, f64, usize)>> {
    if values.shape()[1] != names.len() {
        return Err(PyValueError::new_err(format!(
            "steady_state: {} names for {} columns",
            names.len(),
            values.shape()[1]
        )));
    }
    let window = names
        .iter()
        .position(|n| n == "strain")
        .ok_or_else(|| PyValueError::new_err("steady_state: the series has no `strain` column"))?;
    let columns: Vec<Column> = names.iter().map(|n| Column::new(n, "", kind_of(n))).collect();
    let rows: Vec<Vec<f64>> = values.as_array().rows().into_iter().map(|r| r.to_vec()).collect();
    let stats = window_statistics(&columns, &rows, window, from_strain);
    Ok(stats.into_iter().map(|(k, m)| (k, (m.mean, m.error, m.samples))).collect())
}

/// `[(name, unit)]` of the columns of a run's CSV file: `"series"`, `"layers"`, `"contacts"`
/// (`contacts_start.csv`, `contacts_end.csv`), `"energy"` (after `step, time, strain`) or
/// `"tracks"`.
#[pyfunction]
pub fn columns_of(file: &str) -> PyResult<Vec<(&'static str, &'static str)>> {
    Ok(match file {
        "series" => polydem::shear::series::COLUMNS.to_vec(),
        "layers" => polydem::shear::layers::LAYER_COLUMNS.to_vec(),
        "contacts" => polydem::record::contacts::CONTACT_COLUMNS.to_vec(),
        "energy" => polydem::measure::energy::ENERGY_COLUMNS.to_vec(),
        "tracks" => polydem::shear::tracks::TRACK_COLUMNS.to_vec(),
        _ => {
            return Err(PyValueError::new_err(format!(
                "columns_of(`{file}`): the files are series, layers, contacts, energy and tracks"
            )));
        }
    })
}
