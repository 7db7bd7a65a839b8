//! A shear configuration from Python: a TOML file (path), a dict, keyword arguments, or a
//! file or dict with keyword arguments over it. The keys are `polydem shear`'s TOML keys and
//! go through the same reader and checks ([`ShearConfig::from_toml`], `validate`), so a bad
//! key or value raises `ValueError` with the CLI's message. As on the command line, a
//! `strain` given as a keyword without `steady_from` puts the steady window at its half.

use std::path::PathBuf;

use polydem::shear::ShearConfig;
use pyo3::exceptions::{PyFileNotFoundError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A Python value as a TOML value (`None`: the key's default, so no value).
fn to_toml(key: &str, v: &Bound<'_, PyAny>) -> PyResult<Option<toml::Value>> {
    if v.is_none() {
        return Ok(None);
    }
    // bool before int: Python's bool is an int.
    let value = if v.is_instance_of::<PyBool>() {
        toml::Value::Boolean(v.extract()?)
    } else if v.is_instance_of::<PyInt>() {
        toml::Value::Integer(v.extract()?)
    } else if v.is_instance_of::<PyFloat>() {
        toml::Value::Float(v.extract()?)
    } else if v.is_instance_of::<PyString>() {
        toml::Value::String(v.extract()?)
    } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let mut items = Vec::new();
        for item in v.try_iter()? {
            items.extend(to_toml(key, &item?)?);
        }
        toml::Value::Array(items)
    } else if let Ok(path) = v.extract::<PathBuf>() {
        toml::Value::String(path.to_string_lossy().into_owned())
    } else {
        return Err(PyTypeError::new_err(format!(
            "{key}: a {} cannot be a configuration value (give a number, a string, a bool, a path or a list)",
            v.get_type().name()?
        )));
    };
    Ok(Some(value))
}

/// The TOML table of a dict's items.
fn table_of(d: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| PyTypeError::new_err("configuration keys are strings"))?;
        if let Some(value) = to_toml(&key, &v)? {
            t.insert(key, value);
        }
    }
    Ok(t)
}

/// The keys given by a file (checked as `polydem shear --config` checks it) or a dict.
fn base_table(config: &Bound<'_, PyAny>) -> PyResult<toml::Table> {
    if let Ok(d) = config.cast::<PyDict>() {
        return table_of(d);
    }
    let path: PathBuf = config
        .extract()
        .map_err(|_| PyTypeError::new_err("config: give the path of a TOML file or a dict of its keys"))?;
    let text = std::fs::read_to_string(&path)
        .map_err(|e| PyFileNotFoundError::new_err(format!("config {}: {e}", path.display())))?;
    ShearConfig::from_toml(&text).map_err(|e| PyValueError::new_err(format!("config {}: {e}", path.display())))?;
    text.parse::<toml::Table>().map_err(|e| PyValueError::new_err(format!("config {}: {e}", path.display())))
}

/// The resolved, validated configuration of `config` (path or dict) with `keys` over it.
pub fn resolve(config: Option<&Bound<'_, PyAny>>, keys: Option<&Bound<'_, PyDict>>) -> PyResult<ShearConfig> {
    let table = match config {
        Some(c) if !c.is_none() => base_table(c)?,
        _ => toml::Table::new(),
    };
    resolve_over(table, keys)
}

/// `base`'s configuration (a run's, e.g. a checkpoint's) with `keys` over it, validated.
pub fn resolve_onto(base: &ShearConfig, keys: Option<&Bound<'_, PyDict>>) -> PyResult<ShearConfig> {
    let table = toml::Table::try_from(base).map_err(|e| PyValueError::new_err(e.to_string()))?;
    resolve_over(table, keys)
}

fn resolve_over(mut table: toml::Table, keys: Option<&Bound<'_, PyDict>>) -> PyResult<ShearConfig> {
    if let Some(k) = keys {
        let over = table_of(k)?;
        if over.contains_key("strain") && !over.contains_key("steady_from") {
            table.remove("steady_from");
        }
        table.extend(over);
    }
    let text = toml::to_string(&table).map_err(|e| PyValueError::new_err(e.to_string()))?;
    // The lines of this generated text mean nothing to the caller: the message without them.
    let cfg = ShearConfig::from_toml(&text).map_err(|e| PyValueError::new_err(without_line(&e).to_string()))?;
    cfg.validate().map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(cfg)
}

fn without_line(message: &str) -> &str {
    match message.strip_prefix("line ").and_then(|r| r.split_once(": ")) {
        Some((n, rest)) if n.chars().all(|c| c.is_ascii_digit()) => rest,
        _ => message,
    }
}

/// The keys of a shear configuration, in the order of `polydem shear`'s TOML reference.
#[pyfunction]
pub fn config_keys() -> Vec<&'static str> {
    polydem::shear::config::KEYS.to_vec()
}

/// The resolved configuration (every key, defaults filled in) of `config` (a TOML file's
/// path or a dict) with `keys` over it, as a dict; raises `ValueError` for a bad key or value.
#[pyfunction]
#[pyo3(signature = (config=None, **keys))]
pub fn resolve_config<'py>(
    py: Python<'py>,
    config: Option<&Bound<'py, PyAny>>,
    keys: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    to_python(py, &resolve(config, keys)?)
}

/// A configuration as a Python dict (through JSON: numbers, strings, lists, `None`).
pub fn to_python<'py>(py: Python<'py>, cfg: &ShearConfig) -> PyResult<Bound<'py, PyAny>> {
    let json = serde_json::to_string(cfg).map_err(crate::errors::runtime)?;
    py.import("json")?.call_method1("loads", (json,))
}
