//! Python bindings of titan-sim (`import titan_sim`).
//!
//! This private `_ext` module is re-exported by `python/titan_sim/__init__.py`; its typed
//! interface is `python/titan_sim/_ext.pyi`. Front-end only: every computation is a call into
//! the `titan_sim` engine, so Python and the CLI give the same numbers.

use numpy::{PyArray1, ToPyArray};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Maps an engine error to the Python exception a user expects: bad input is a `ValueError`
/// naming the field (and line/column for files); an unreadable file is an `OSError`.
fn to_py_err(err: titan_sim::ScenarioError) -> PyErr {
    match err {
        titan_sim::ScenarioError::Io { .. } => PyOSError::new_err(err.to_string()),
        _ => PyValueError::new_err(err.to_string()),
    }
}

/// A validated titan-sim scenario.
#[pyclass(module = "titan_sim._ext", frozen)]
struct Scenario {
    inner: titan_sim::Scenario,
}

#[pymethods]
impl Scenario {
    /// The embedded default scenario (the paper's parafoil deployed at 40 km).
    #[staticmethod]
    fn default() -> PyResult<Self> {
        Ok(Self {
            inner: titan_sim::Scenario::default_scenario().map_err(to_py_err)?,
        })
    }

    /// A scenario from a YAML file path, or from YAML text when `path_or_text` is not an
    /// existing file (text containing a newline or a `:` is always treated as YAML).
    #[staticmethod]
    fn from_yaml(path_or_text: &str) -> PyResult<Self> {
        let looks_like_yaml = path_or_text.contains('\n') || path_or_text.contains(": ");
        let path = std::path::Path::new(path_or_text);
        let inner = if !looks_like_yaml && (path.exists() || path_or_text.ends_with(".yaml")) {
            titan_sim::Scenario::from_path(path)
        } else {
            titan_sim::Scenario::from_yaml_str(path_or_text, "<string>", None)
        }
        .map_err(to_py_err)?;
        Ok(Self { inner })
    }

    /// The fully resolved scenario as YAML; `Scenario.from_yaml` of it gives the same scenario.
    fn to_yaml(&self) -> String {
        self.inner.to_yaml()
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.file.name.clone()
    }

    fn __repr__(&self) -> String {
        format!("Scenario(name={:?})", self.inner.file.name)
    }
}

/// The scenario's environment at the given altitudes (m above the reference sphere): a dict of
/// float64 numpy arrays keyed like `titan-sim env --json` (`alt_m`, `density_kg_m3`,
/// `temperature_k`, `pressure_pa`, `gravity_m_s2`, `wind_north_m_s`, `wind_east_m_s`,
/// `wind_down_m_s`); temperature and pressure are NaN where the model has none.
#[pyfunction]
fn env_profile<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    altitudes_m: Vec<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(bad) = altitudes_m.iter().find(|a| !a.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "altitudes_m: {bad} is not a finite altitude in metres"
        )));
    }
    let rows = titan_sim::env_profile(&scenario.inner, &altitudes_m);
    let out = PyDict::new(py);
    let column =
        |f: &dyn Fn(&titan_sim::EnvRow) -> f64| -> Vec<f64> { rows.iter().map(f).collect() };
    let columns: [(&str, Vec<f64>); 8] = [
        ("alt_m", column(&|r| r.alt_m)),
        ("density_kg_m3", column(&|r| r.density_kg_m3)),
        (
            "temperature_k",
            column(&|r| r.temperature_k.unwrap_or(f64::NAN)),
        ),
        (
            "pressure_pa",
            column(&|r| r.pressure_pa.unwrap_or(f64::NAN)),
        ),
        ("gravity_m_s2", column(&|r| r.gravity_m_s2)),
        ("wind_north_m_s", column(&|r| r.wind_north_m_s)),
        ("wind_east_m_s", column(&|r| r.wind_east_m_s)),
        ("wind_down_m_s", column(&|r| r.wind_down_m_s)),
    ];
    for (key, values) in columns {
        let array: Bound<'py, PyArray1<f64>> = values.to_pyarray(py);
        out.set_item(key, array)?;
    }
    Ok(out)
}

#[pymodule]
fn _ext(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scenario>()?;
    m.add_function(wrap_pyfunction!(env_profile, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
