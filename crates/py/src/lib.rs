//! Python bindings of titan-sim (`import titan_sim`).
//!
//! This private `_ext` module is re-exported by `python/titan_sim/__init__.py`, which wraps
//! its results in small dataclasses; its typed interface is `python/titan_sim/_ext.pyi`.
//! Front-end only: every computation is a call into the `titan_sim` engine, so Python and the
//! CLI give the same numbers, bit for bit. Long computations release the GIL.

use numpy::{PyArray1, PyArray2, PyArrayMethods, ToPyArray};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use titan_sim::campaign::output::{run_columns, run_fields};
use titan_sim::campaign::sweep::{Sweep, SweepError, SweepParam};
use titan_sim::campaign::sweep_table::PointMetrics;
use titan_sim::campaign::{ArgumentNames, Campaign, CampaignRun, Outcome, summarize};
use titan_sim::record::{ColumnData, TrajectoryBuffer};
use titan_sim::run::RunStatus;
use titan_sim::scenario::path;

/// Maps an engine error to the Python exception a user expects: bad input is a `ValueError`
/// naming the field (and line/column for files); an unreadable file is an `OSError`.
fn to_py_err(err: titan_sim::ScenarioError) -> PyErr {
    match err {
        titan_sim::ScenarioError::Io { .. } => PyOSError::new_err(err.to_string()),
        _ => PyValueError::new_err(err.to_string()),
    }
}

fn json_to_py<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

fn py_to_json(py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<serde_json::Value> {
    let text: String = py
        .import("json")?
        .call_method1("dumps", (value,))
        .map_err(|_| {
            PyValueError::new_err("value must be JSON-like (numbers, strings, lists, dicts)")
        })?
        .extract()?;
    serde_json::from_str(&text).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// A validated titan-sim scenario. Values can be read and set by dotted path,
/// `sc["vehicle.payload.mass_kg"] = 150`, with the same validation as a file.
#[pyclass(module = "titan_sim._ext")]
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

    /// An embedded scenario by name (`titan-default`, `titan-full-descent`, `titan-mission`,
    /// `titan-shoreline`).
    #[staticmethod]
    fn embedded(name: &str) -> PyResult<Self> {
        let inner = titan_sim::Scenario::embedded(name)
            .ok_or_else(|| PyValueError::new_err(format!("no embedded scenario `{name}`")))?
            .map_err(to_py_err)?;
        Ok(Self { inner })
    }

    /// A scenario from a YAML file path, or from YAML text when `path_or_text` is not an
    /// existing file (text containing a newline or `: ` is always treated as YAML).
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

    /// A copy with the value at dotted `path` replaced (validated like a file).
    fn with_value(&self, path: &str, value: &Bound<'_, PyAny>) -> PyResult<Self> {
        let v = py_to_json(value.py(), value)?;
        Ok(Self {
            inner: path::set(&self.inner, path, v).map_err(to_py_err)?,
        })
    }

    /// The screening form of this scenario: the point mass with a 1 Hz GNC, for cheap trade
    /// studies to confirm with the 6-DOF (`titan-sim sweep --screen`; docs/physics.md
    /// section 25).
    fn screening(&self) -> PyResult<Self> {
        Ok(Self {
            inner: titan_sim::scenario::screening::screening(&self.inner).map_err(to_py_err)?,
        })
    }

    /// The value at dotted `path`, e.g. `"vehicle.payload.mass_kg"`.
    fn __getitem__<'py>(&self, py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &path::get(&self.inner, path).map_err(to_py_err)?)
    }

    /// Sets the value at dotted `path`; a `ValueError` names the field if it is invalid.
    fn __setitem__(&mut self, path: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = py_to_json(value.py(), value)?;
        self.inner = path::set(&self.inner, path, v).map_err(to_py_err)?;
        Ok(())
    }

    /// Pickles as its YAML (for multiprocessing and Dask).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_yaml = slf.get_type().getattr("from_yaml")?;
        Ok((from_yaml, (slf.borrow().inner.to_yaml(),)))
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
/// float64 numpy arrays keyed like `titan-sim env --json`; temperature and pressure are NaN
/// where the model has none.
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

/// A trajectory buffer column as numpy: a 1-D array for one value per tick, (ticks, width)
/// for a vector per tick; a list of str for text.
fn buffer_column<'py>(py: Python<'py>, data: &ColumnData) -> PyResult<Bound<'py, PyAny>> {
    match data {
        ColumnData::Numbers { width: 1, values } => Ok(values.to_pyarray(py).into_any()),
        ColumnData::Numbers { width, values } => {
            let rows = values.len() / width;
            // The buffer holds `width` values per tick, so the reshape cannot fail.
            let matrix: Bound<'py, PyArray2<f64>> = values
                .to_pyarray(py)
                .reshape([rows, *width])
                .expect("shape matches the data");
            Ok(matrix.into_any())
        }
        ColumnData::Text(texts) => Ok(PyList::new(py, texts)?.into_any()),
    }
}

/// Flies one case (GIL released) and returns `(arrays, summary, plans)`: a dict of numpy
/// arrays of the trajectory at every GNC tick, the landing summary (the keys of `titan-sim run
/// --json`), and the guidance plans as `(time_s, waypoints)` with waypoints an (n, 4) array of
/// north (m), east (m), spherical altitude (m) and planned time (s).
#[pyfunction]
#[pyo3(signature = (scenario, seed=0))]
#[allow(clippy::type_complexity)]
fn _run<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    seed: u64,
) -> PyResult<(
    Bound<'py, PyDict>,
    Bound<'py, PyAny>,
    Vec<(f64, Bound<'py, PyArray2<f64>>)>,
)> {
    let inner = &scenario.inner;
    let (result, buf) = py
        .detach(|| {
            let mut buf = TrajectoryBuffer::default();
            titan_sim::fly(inner, seed, 0, &mut buf).map(|r| (r, buf))
        })
        .map_err(to_py_err)?;
    let d = PyDict::new(py);
    for (column, data) in buf.columns() {
        d.set_item(column.key, buffer_column(py, data)?)?;
    }
    let summary =
        serde_json::to_value(&result).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let mut plans = Vec::with_capacity(buf.plans().len());
    for plan in buf.plans() {
        let flat: Vec<f64> = plan
            .waypoints
            .iter()
            .flat_map(|w| [w.north_m, w.east_m, w.altitude_m, w.time_s])
            .collect();
        let rows = plan.waypoints.len();
        // Four values per waypoint, so the reshape cannot fail.
        let matrix = flat
            .to_pyarray(py)
            .reshape([rows, 4])
            .expect("shape matches the data");
        plans.push((plan.time_s, matrix));
    }
    Ok((d, json_to_py(py, &summary)?, plans))
}

/// The nominal vehicle's mass properties at each altitude (m above the reference sphere), as
/// a dict of numpy arrays (the keys of `titan-sim vehicle --json`): apparent masses A, B, C
/// (kg) and inertias I_A, I_B, I_C (kg m^2) in the canopy frame, enclosed air (kg), solid mass
/// (kg), mass ratio.
#[pyfunction]
fn vehicle_profile<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    altitudes_m: Vec<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(bad) = altitudes_m.iter().find(|a| !a.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "altitudes_m: {bad} is not a finite altitude in metres"
        )));
    }
    let rows = titan_sim::vehicle_profile(&scenario.inner, &altitudes_m).map_err(to_py_err)?;
    let out = PyDict::new(py);
    let column =
        |f: &dyn Fn(&titan_sim::VehicleRow) -> f64| -> Vec<f64> { rows.iter().map(f).collect() };
    let columns: [(&str, Vec<f64>); 11] = [
        ("alt_m", column(&|r| r.alt_m)),
        ("density_kg_m3", column(&|r| r.density_kg_m3)),
        ("apparent_mass_a_kg", column(&|r| r.apparent_mass_a_kg)),
        ("apparent_mass_b_kg", column(&|r| r.apparent_mass_b_kg)),
        ("apparent_mass_c_kg", column(&|r| r.apparent_mass_c_kg)),
        (
            "apparent_inertia_a_kg_m2",
            column(&|r| r.apparent_inertia_a_kg_m2),
        ),
        (
            "apparent_inertia_b_kg_m2",
            column(&|r| r.apparent_inertia_b_kg_m2),
        ),
        (
            "apparent_inertia_c_kg_m2",
            column(&|r| r.apparent_inertia_c_kg_m2),
        ),
        ("enclosed_air_kg", column(&|r| r.enclosed_air_kg)),
        ("solid_mass_kg", column(&|r| r.solid_mass_kg)),
        ("mass_ratio", column(&|r| r.mass_ratio)),
    ];
    for (key, values) in columns {
        out.set_item(key, values.to_pyarray(py))?;
    }
    Ok(out)
}

/// Runs a Monte Carlo campaign (GIL released) and returns `(columns, summary)`: the columns of
/// `runs.csv` (`run` int64, `status`/`reason` lists of str, the rest float64) and the
/// `summary.json` dict. Same seed, same numbers as `titan-sim mc`.
#[pyfunction]
#[pyo3(signature = (scenario, runs, seed=0, threads=None, run_range=None, baseline=false, sampling="random"))]
#[allow(clippy::too_many_arguments)]
fn _monte_carlo<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    runs: u64,
    seed: u64,
    threads: Option<usize>,
    run_range: Option<(u64, u64)>,
    baseline: bool,
    sampling: &str,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>)> {
    let inner = &scenario.inner;
    let sampling: titan_sim::campaign::sampling::Sampling = sampling
        .parse()
        .map_err(|e| PyValueError::new_err(format!("sampling: {e}")))?;
    let names = ArgumentNames {
        runs: "runs",
        run_range: "run_range",
        threads: "threads",
    };
    let campaign = Campaign::new(
        inner,
        runs,
        run_range.map(|(a, b)| a..b),
        seed,
        baseline,
        threads,
        names,
    )
    .and_then(|c| c.with_sampling(sampling, names))
    .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let CampaignRun { rows, summary } = py
        .detach(|| campaign.run(&|| {}))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let names = run_columns(inner, baseline);
    let fields: Vec<Vec<String>> = rows.iter().map(|r| run_fields(r, baseline)).collect();
    let out = PyDict::new(py);
    for (j, name) in names.iter().enumerate() {
        match name.as_str() {
            "run" => {
                let v: Vec<i64> = rows.iter().map(|r| r.run as i64).collect();
                out.set_item(name, v.to_pyarray(py))?;
            }
            "status" | "reason" => {
                let v: Vec<&str> = fields.iter().map(|f| f[j].as_str()).collect();
                out.set_item(name, PyList::new(py, v)?)?;
            }
            _ => {
                // runs.csv prints the shortest representation that reads back to the same
                // f64, so parsing it gives the CLI's numbers exactly; empty means "none".
                let v: Vec<f64> = fields
                    .iter()
                    .map(|f| f[j].parse().unwrap_or(f64::NAN))
                    .collect();
                out.set_item(name, v.to_pyarray(py))?;
            }
        }
    }
    let summary =
        serde_json::to_value(&summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok((out, json_to_py(py, &summary)?))
}

/// The `summary.json` dict of already-flown runs given as columns (`run`, `status`,
/// `landing_north_m`, `landing_east_m`, optionally `baseline_north_m`, `baseline_east_m`), in
/// run order: how a campaign split across machines is reduced.
#[pyfunction]
#[pyo3(signature = (scenario, seed, run, status, landing_north_m, landing_east_m, baseline_north_m=None, baseline_east_m=None))]
#[allow(clippy::too_many_arguments)]
fn _summarize<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    seed: u64,
    run: Vec<u64>,
    status: Vec<String>,
    landing_north_m: Vec<f64>,
    landing_east_m: Vec<f64>,
    baseline_north_m: Option<Vec<f64>>,
    baseline_east_m: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyAny>> {
    let n = run.len();
    if [status.len(), landing_north_m.len(), landing_east_m.len()]
        .iter()
        .any(|&l| l != n)
    {
        return Err(PyValueError::new_err("columns must have the same length"));
    }
    let mut outcomes = Vec::with_capacity(n);
    for i in 0..n {
        let status = match status[i].as_str() {
            "landed" => RunStatus::Landed,
            "unreachable" => RunStatus::Unreachable,
            "diverged" => RunStatus::Diverged,
            "timeout" => RunStatus::Timeout,
            "error" => RunStatus::Error,
            other => return Err(PyValueError::new_err(format!("status: unknown `{other}`"))),
        };
        let baseline = match (&baseline_north_m, &baseline_east_m) {
            (Some(bn), Some(be)) if bn.len() == n && be.len() == n && !bn[i].is_nan() => {
                Some((bn[i], be[i]))
            }
            _ => None,
        };
        outcomes.push(Outcome {
            run: run[i],
            status,
            landing: (landing_north_m[i], landing_east_m[i]),
            baseline,
        });
    }
    let summary = summarize(&scenario.inner.file.name, seed, &outcomes, None);
    let summary =
        serde_json::to_value(&summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    json_to_py(py, &summary)
}

/// Flies a sweep (GIL released): a campaign at every point of the grid of `params` (pairs of
/// a dotted path and either a `"START:STOP:STEP"` string or a list of values) and returns
/// the columns of `sweep.csv` (`point` and `seed` int lists, the parameters' value lists, the
/// metrics float64 arrays). Same seed, same numbers as `titan-sim sweep`.
#[pyfunction]
#[pyo3(signature = (scenario, params, runs, seed=0, threads=None, points_range=None, baseline=false))]
#[allow(clippy::too_many_arguments)]
fn _sweep<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    params: Vec<(String, Bound<'py, PyAny>)>,
    runs: u64,
    seed: u64,
    threads: Option<usize>,
    points_range: Option<(usize, usize)>,
    baseline: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let params = params
        .iter()
        .map(|(path, values)| {
            let spec = match values.extract::<String>() {
                Ok(range) => format!("{path}={range}"),
                Err(_) => {
                    let list = py_to_json(py, values)?;
                    let items = list.as_array().cloned().ok_or_else(|| {
                        PyValueError::new_err(format!(
                            "params[{path:?}]: a \"START:STOP:STEP\" string or a list of values"
                        ))
                    })?;
                    return Ok(SweepParam {
                        path: path.clone(),
                        values: items,
                    });
                }
            };
            SweepParam::parse(&spec).map_err(|e| PyValueError::new_err(e.to_string()))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let sweep = Sweep::new(
        &scenario.inner,
        params,
        runs,
        seed,
        baseline,
        threads,
        points_range.map(|(a, b)| a..b),
    )
    .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let flown = py
        .detach(|| sweep.run::<SweepError>(&|| {}, |_| Ok(())))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let out = PyDict::new(py);
    let point: Vec<i64> = flown.iter().map(|p| p.point.index as i64).collect();
    out.set_item("point", point.to_pyarray(py))?;
    for (j, p) in sweep.params().iter().enumerate() {
        let values = PyList::empty(py);
        for f in &flown {
            values.append(json_to_py(py, &f.point.values[j])?)?;
        }
        out.set_item(&p.path, values)?;
    }
    let seeds: Vec<u64> = flown.iter().map(|p| p.point.seed).collect();
    out.set_item("seed", PyList::new(py, seeds)?)?;
    let metrics: Vec<[f64; PointMetrics::COUNT]> =
        flown.iter().map(|p| PointMetrics::of(p).values()).collect();
    for (k, name) in PointMetrics::COLUMNS.iter().enumerate() {
        let v: Vec<f64> = metrics.iter().map(|m| m[k]).collect();
        out.set_item(*name, v.to_pyarray(py))?;
    }
    Ok(out)
}

#[pymodule]
fn _ext(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scenario>()?;
    m.add_function(wrap_pyfunction!(env_profile, m)?)?;
    m.add_function(wrap_pyfunction!(vehicle_profile, m)?)?;
    m.add_function(wrap_pyfunction!(_run, m)?)?;
    m.add_function(wrap_pyfunction!(_monte_carlo, m)?)?;
    m.add_function(wrap_pyfunction!(_summarize, m)?)?;
    m.add_function(wrap_pyfunction!(_sweep, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
