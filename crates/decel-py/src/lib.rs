//! The PyO3 layer of decel: conversions, the GIL released during runs, and one place
//! ([`case_error`], [`internal_error`]) where Rust errors become Python exceptions.
//!
//! A run hands back its output rows' states ([`PyRows`]); their columns are computed when
//! first read and cross as one 2-D NumPy array (a row per column of the history) that owns
//! its buffer: pandas makes its blocks of it without copying.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};

use decel_core::case::{Case, Units};
use decel_core::error::Issues;
use decel_core::model::Model;
use decel_core::simulate::{simulate_with, History, Layout, Options, Rows, RunResult, COLUMNS, TENSION_TOTAL_DOC};
use decel_core::units::Dimension;
use numpy::ndarray::Array2;
use numpy::IntoPyArray;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

create_exception!(_core, CaseError, PyValueError, "An invalid case: each issue names its key path.");
create_exception!(_core, InternalError, PyRuntimeError, "A fault inside decel's core (a bug: please report it).");
create_exception!(
    _core,
    StabilityError,
    PyRuntimeError,
    "No trim, or no modes: the message says which residual or step failed."
);

/// Invalid input → `CaseError(message)` with `.issues = [(path, message), ...]`.
fn case_error(py: Python<'_>, issues: &Issues) -> PyErr {
    let err = CaseError::new_err(issues.to_string());
    let list: Vec<(String, String)> = issues.0.iter().map(|e| (e.path.clone(), e.message.clone())).collect();
    // Setting an attribute on a fresh exception instance cannot fail in practice; if it
    // did, the message still carries every issue.
    let _ = err.value(py).setattr("issues", list);
    err
}

/// A panic caught at the boundary → `InternalError`, never a crash of the interpreter.
fn internal_error(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let text = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    InternalError::new_err(format!("internal error in decel's core: {text}"))
}

/// A validated case, in its file's units, and its model compiled when first run (a case
/// never changes: editing one makes a new case, so the model never goes stale).
#[pyclass(name = "Case", module = "decel._core", frozen)]
struct PyCase {
    case: Case,
    model: OnceLock<Model>,
}

impl PyCase {
    fn new(case: Case) -> PyCase {
        PyCase { case, model: OnceLock::new() }
    }

    /// The compiled model (compiled once; a case that does not compile is re-tried and
    /// raises each time).
    fn model(&self, py: Python<'_>) -> PyResult<&Model> {
        if let Some(m) = self.model.get() {
            return Ok(m);
        }
        let m = Model::compile(&self.case).map_err(|e| case_error(py, &e))?;
        Ok(self.model.get_or_init(|| m))
    }
}

#[pymethods]
impl PyCase {
    /// Parse and validate TOML text.
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<PyCase> {
        Case::from_toml_str(text).map(PyCase::new).map_err(|e| case_error(py, &e))
    }

    /// Validate a dict with the case file's structure.
    #[staticmethod]
    fn from_dict(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<PyCase> {
        let mut de = pythonize::Depythonizer::from_object(obj);
        Case::from_deserializer(&mut de).map(PyCase::new).map_err(|e| case_error(py, &e))
    }

    /// The case as a dict (file units), arrays as lists as in the TOML file.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let value = serde_json::to_value(&self.case).map_err(|e| InternalError::new_err(e.to_string()))?;
        pythonize::pythonize(py, &value).map_err(|e| InternalError::new_err(e.to_string()))
    }

    /// The case as TOML text.
    fn to_toml(&self) -> PyResult<String> {
        self.case.to_toml_string().map_err(InternalError::new_err)
    }

    #[getter]
    fn title(&self) -> String {
        self.case.title.clone()
    }

    #[getter]
    fn units(&self) -> &'static str {
        units_name(self.case.units)
    }
}

fn units_name(u: Units) -> &'static str {
    match u {
        Units::Si => "si",
        Units::English => "english",
    }
}

/// Simulated time reached by a run in progress, readable from another thread.
#[pyclass(module = "decel._core", frozen)]
struct Progress {
    bits: Arc<AtomicU64>,
}

#[pymethods]
impl Progress {
    #[new]
    fn new() -> Self {
        Progress { bits: Arc::new(AtomicU64::new(f64::NAN.to_bits())) }
    }

    /// The simulated time reached, s (NaN before the first step).
    #[getter]
    fn time(&self) -> f64 {
        f64::from_bits(self.bits.load(Ordering::Relaxed))
    }
}

/// The summary's figures with their dimensions (SI values; angles in radians in the core).
fn summary_dict<'py>(py: Python<'py>, r: &RunResult) -> PyResult<Bound<'py, PyDict>> {
    let s = &r.summary;
    let d = PyDict::new(py);
    d.set_item("end_reason", s.end_reason.as_str())?;
    d.set_item("t_end", s.t_end)?;
    d.set_item("peak_tension", s.peak_tension)?;
    d.set_item("t_peak_tension", s.t_peak_tension)?;
    d.set_item("peak_tension_of", &s.peak_tension_of)?;
    let decs = PyDict::new(py);
    for dec in &s.decelerators {
        let e = PyDict::new(py);
        e.set_item("peak_tension", dec.peak_tension)?;
        e.set_item("t_peak_tension", dec.t_peak_tension)?;
        e.set_item("t_deploy", dec.t_deploy)?;
        e.set_item("t_line_stretch", dec.t_line_stretch)?;
        e.set_item("t_release", dec.t_release)?;
        decs.set_item(&dec.name, e)?;
    }
    d.set_item("decelerators", decs)?;
    let parts = PyDict::new(py);
    for (name, t) in &s.jettisons {
        parts.set_item(name, *t)?;
    }
    d.set_item("jettisons", parts)?;
    let i = s.impact.as_ref();
    d.set_item("impact_speed", i.map(|i| i.speed))?;
    d.set_item("impact_vertical_speed", i.map(|i| i.vertical_speed))?;
    d.set_item("impact_angle", i.map(|i| i.angle))?;
    d.set_item("drift", i.map(|i| i.drift))?;
    d.set_item("impact_x", i.map(|i| i.x))?;
    d.set_item("impact_y", i.map(|i| i.y))?;
    d.set_item("t_impact", i.map(|i| i.t))?;
    d.set_item("max_alpha", s.max_alpha)?;
    d.set_item("final_alpha", s.final_alpha)?;
    d.set_item("max_body_rate", s.max_body_rate)?;
    d.set_item("min_altitude", s.min_altitude)?;
    d.set_item("steps", s.steps)?;
    d.set_item("rejected_steps", s.rejected_steps)?;
    d.set_item("rhs_evaluations", s.rhs_evaluations)?;
    d.set_item("implicit_steps", s.implicit_steps)?;
    d.set_item("jacobians", s.jacobians)?;
    d.set_item("wall_seconds", s.wall_seconds)?;
    d.set_item("quaternion_norm_drift", s.quaternion_norm_drift)?;
    d.set_item("energy_drift", s.energy_drift)?;
    d.set_item("warnings", PyList::new(py, &s.warnings)?)?;
    d.set_item("error", s.error.clone())?;
    for (suffix, o) in [("", &s.forebody_oscillation), ("_canopy", &s.canopy_oscillation)] {
        d.set_item(format!("t_stabilised{suffix}"), o.t_stabilised)?;
        d.set_item(format!("oscillation_amplitude{suffix}"), o.amplitude)?;
        d.set_item(format!("oscillation_period{suffix}"), o.period)?;
    }
    Ok(d)
}

/// The trim and modes of a case at a frozen altitude (m; default: the forebody's initial
/// altitude), SI with angles in radians. `planar` defaults to the case's `run.planar`.
#[pyfunction]
#[pyo3(signature = (case, altitude = None, planar = None))]
fn stability<'py>(
    py: Python<'py>,
    case: &PyCase,
    altitude: Option<f64>,
    planar: Option<bool>,
) -> PyResult<Bound<'py, PyDict>> {
    let model = case.model(py)?;
    let h = altitude.unwrap_or(model.initial.position.z);
    let planar = planar.unwrap_or(model.run.planar);
    let clock = std::time::Instant::now();
    let analysis = py
        .detach(|| catch_unwind(AssertUnwindSafe(|| decel_core::stability::analyse(model, h, planar))))
        .map_err(internal_error)?
        .map_err(|e| StabilityError::new_err(e.to_string()))?;
    let seconds = clock.elapsed().as_secs_f64();
    let t = &analysis.trim;
    let trim = PyDict::new(py);
    trim.set_item("altitude", t.altitude)?;
    trim.set_item("density", t.density)?;
    trim.set_item("speed", t.speed)?;
    trim.set_item("flight_path_angle", t.flight_path_angle)?;
    trim.set_item("forebody_alpha", t.forebody_alpha)?;
    trim.set_item("forebody_from_trailing", t.forebody_from_trailing)?;
    trim.set_item("decelerator_alpha", t.decelerator_alpha.clone())?;
    trim.set_item("tension", t.tension.clone())?;
    trim.set_item("elongation", t.elongation.clone())?;
    trim.set_item("spring_constant", t.spring_constant.clone())?;
    trim.set_item("iterations", t.iterations)?;
    trim.set_item("residual", t.residual)?;
    trim.set_item("state", t.state.clone())?;
    let modes = PyList::empty(py);
    for m in &analysis.modes {
        let d = PyDict::new(py);
        d.set_item("name", &m.name)?;
        d.set_item("real", m.eigenvalue.re)?;
        d.set_item("imag", m.eigenvalue.im)?;
        d.set_item("frequency", m.frequency)?;
        d.set_item("natural_frequency", m.natural_frequency)?;
        d.set_item("period", m.period)?;
        d.set_item("damping_ratio", m.damping_ratio)?;
        d.set_item("time_to_half", m.time_to_half)?;
        d.set_item("time_to_double", m.time_to_double)?;
        d.set_item("unstable", m.unstable)?;
        d.set_item("neutral", m.neutral)?;
        d.set_item("dominant", m.dominant.clone())?;
        modes.append(d)?;
    }
    let out = PyDict::new(py);
    out.set_item("trim", trim)?;
    out.set_item("modes", modes)?;
    out.set_item("planar", planar)?;
    out.set_item("wall_seconds", seconds)?;
    Ok(out)
}

/// Run a case in the compiled core with the GIL released. Returns a dict with `rows` (the
/// output rows, [`PyRows`]: their columns computed when read), `summary`, `events` and
/// `decelerators`. With `history=False` only the last row is kept (the summary is complete
/// either way).
#[pyfunction]
#[pyo3(signature = (case, progress = None, history = true))]
fn simulate<'py>(
    py: Python<'py>,
    case: Bound<'py, PyCase>,
    progress: Option<&Progress>,
    history: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let model = case.get().model(py)?;
    let bits = progress.map(|p| Arc::clone(&p.bits));
    let options =
        Options { progress: bits.as_deref(), summary_only: !history, defer_columns: true, ..Default::default() };
    let mut result =
        py.detach(|| catch_unwind(AssertUnwindSafe(|| simulate_with(model, &options)))).map_err(internal_error)?;
    let out = PyDict::new(py);
    out.set_item("summary", summary_dict(py, &result)?)?;
    let units = case.get().case.units;
    let events: Vec<_> = result
        .events
        .iter()
        .map(|e| {
            let values: Vec<_> = e.values.iter().map(|q| (q.name, q.value, q.dimension.name())).collect();
            (e.t, e.kind, e.detail_in(units), e.detail.clone(), values)
        })
        .collect();
    out.set_item("events", events)?;
    let n = model.decelerators.len();
    let decelerators: Vec<(String, String)> = model
        .decelerators
        .iter()
        .map(|d| (d.name.clone(), if n == 1 { String::new() } else { format!("{}.", d.name) }))
        .collect();
    out.set_item("decelerators", decelerators)?;
    let rows = PyRows { case: case.unbind(), rows: std::mem::take(&mut result.rows) };
    out.set_item("rows", Py::new(py, rows)?)?;
    Ok(out)
}

/// The output rows of a run: each row's state, its columns computed from it when asked.
#[pyclass(name = "Rows", module = "decel._core", frozen)]
struct PyRows {
    case: Py<PyCase>,
    rows: Rows,
}

#[pymethods]
impl PyRows {
    fn __len__(&self) -> usize {
        self.rows.len()
    }

    /// `(names, values, error)`: the column names, a 2-D array with a row per column (SI,
    /// angles in radians), and None, or the message of an evaluation that failed (the
    /// columns then stop at that row). Computed with the GIL released.
    fn columns<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Vec<String>, Bound<'py, numpy::PyArray2<f64>>, Option<String>)> {
        let case = self.case.get();
        let model = case.model(py)?;
        let (mut history, failed) = py
            .detach(|| catch_unwind(AssertUnwindSafe(|| decel_core::simulate::history(model, &self.rows, false))))
            .map_err(internal_error)?;
        let values = history_matrix(&mut history);
        let failed = failed.map(|e| e.message(case.case.units));
        Ok((std::mem::take(&mut history.names), values.into_pyarray(py), failed))
    }
}

/// The history's columns as the rows of one matrix (columns × rows, row-major: each
/// column contiguous, as a pandas block holds it); the columns are freed as they are copied.
fn history_matrix(history: &mut History) -> Array2<f64> {
    let (n, rows) = (history.columns.len(), history.rows());
    let mut flat = Vec::with_capacity(n * rows);
    for column in history.columns.drain(..) {
        flat.extend_from_slice(&column);
    }
    Array2::from_shape_vec((n, rows), flat).expect("every column has the history's rows")
}

/// Time `evaluations` derivative evaluations of a case at its initial state (its stages
/// started as at t_start), GIL released; returns the seconds taken. For benchmarks.
#[pyfunction]
fn time_derivative(py: Python<'_>, case: &PyCase, evaluations: u64) -> PyResult<f64> {
    let model = case.model(py)?;
    let y = decel_core::simulate::initial_state(model);
    let disc = decel_core::simulate::initial_modes(model).map_err(|e| InternalError::new_err(e.to_string()))?;
    let mut dy = vec![0.0; y.len()];
    py.detach(|| {
        let start = std::time::Instant::now();
        for i in 0..evaluations {
            let t = model.run.t_start + 1e-9 * i as f64;
            decel_core::dynamics::derivative(model, &disc, t, std::hint::black_box(&y), &mut dy)
                .map_err(|e| InternalError::new_err(e.to_string()))?;
        }
        Ok(start.elapsed().as_secs_f64())
    })
}

/// The history columns: (name, dimension, description), in order. Without a case, those
/// of a one-decelerator case (with `several`, also `tension_total`, the one column a case of
/// several decelerators adds besides the prefixed ones); with a case, that case's columns
/// (several decelerators: each one's prefixed by its name and a dot).
#[pyfunction]
#[pyo3(signature = (case = None, several = false))]
fn columns(
    py: Python<'_>,
    case: Option<&PyCase>,
    several: bool,
) -> PyResult<Vec<(String, &'static str, &'static str)>> {
    let Some(case) = case else {
        let mut out: Vec<_> = COLUMNS.iter().map(|c| (c.name.to_string(), c.dimension.name(), c.doc)).collect();
        if several {
            out.push(("tension_total".into(), Dimension::Force.name(), TENSION_TOTAL_DOC));
        }
        return Ok(out);
    };
    let layout = Layout::new(case.model(py)?);
    let rows = layout.names.iter().zip(&layout.dimensions).zip(&layout.docs);
    Ok(rows.map(|((n, d), doc)| (n.clone(), d.name(), *doc)).collect())
}

/// Every dimension: name → (SI units per unit of the system, the unit's name), for "si" and "english".
#[pyfunction]
fn dimensions<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for dim in Dimension::ALL {
        let per = PyDict::new(py);
        for u in [Units::Si, Units::English] {
            per.set_item(units_name(u), (dim.to_si(u), dim.unit_name(u)))?;
        }
        d.set_item(dim.name(), per)?;
    }
    Ok(d)
}

/// Write a message template (`{name}` or `{name:.N}` placeholders) with its values
/// `[(name, SI value, dimension name)]` in `units` ("si" or "english").
#[pyfunction]
fn render(template: &str, values: Vec<(String, f64, String)>, units: &str) -> PyResult<String> {
    let units = match units {
        "si" => Units::Si,
        "english" => Units::English,
        other => return Err(PyValueError::new_err(format!("unknown unit system {other:?}: expected si or english"))),
    };
    let mut parsed = Vec::with_capacity(values.len());
    for (name, value, dim) in values {
        let d =
            Dimension::from_name(&dim).ok_or_else(|| PyValueError::new_err(format!("unknown dimension {dim:?}")))?;
        parsed.push((name, value, d));
    }
    Ok(decel_core::units::render(
        template,
        |n| parsed.iter().find(|(name, ..)| name == n).map(|&(_, v, d)| (v, d)),
        units,
    ))
}

/// The JSON Schema of the case file, as JSON text.
#[pyfunction]
fn schema() -> String {
    serde_json::to_string_pretty(&Case::json_schema()).expect("a schema is JSON")
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyCase>()?;
    m.add_class::<Progress>()?;
    m.add_class::<PyRows>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(columns, m)?)?;
    m.add_function(wrap_pyfunction!(time_derivative, m)?)?;
    m.add_function(wrap_pyfunction!(dimensions, m)?)?;
    m.add_function(wrap_pyfunction!(schema, m)?)?;
    m.add_function(wrap_pyfunction!(stability, m)?)?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add("CaseError", m.py().get_type::<CaseError>())?;
    m.add("InternalError", m.py().get_type::<InternalError>())?;
    m.add("StabilityError", m.py().get_type::<StabilityError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
