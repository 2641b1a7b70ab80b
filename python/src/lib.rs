//! `jounce._jounce`: the Rust side of the Python package. Thin: every function builds a
//! car with the config's own parser and checks, runs what the CLI runs, and hands back
//! numpy arrays (owned by numpy) or plain Python values. The GIL is released while Rust
//! computes; long runs look for Ctrl-C (`Python::check_signals`) every 50 ms and stop.
//! The Python layer (`python/jounce/__init__.py`) adds names, pandas and Dask.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use jounce_case::{Allow, Case, CaseError, CaseSpec, Record, Run};
use jounce_study::{Shard, Study, StudyError};
use jounce_vehicles::{ConfigError as Config, Layout, VehicleSpec};

create_exception!(_jounce, JounceError, PyException, "Base class of jounce's errors.");
create_exception!(
    _jounce,
    ConfigError,
    JounceError,
    "A car that cannot be built: `key` (dotted, e.g. `front.spring.stiffness`, or None), `value` and `reason`."
);
create_exception!(_jounce, SolverError, JounceError, "A run that failed or a setting a solver refuses.");
create_exception!(_jounce, StudyError_, JounceError, "A study file, its results or a design that cannot be used.");

/// A Python exception of `T` with attributes `key`, `value`, `reason`.
/// The exception `T` with `message` and the one parameter-error shape's fields as
/// attributes — `key` (dotted path), `value`, `reason`, `unit`, `file`, `line` (None where
/// not known) — whatever raised it: a car config, a study file, a road file, a dict.
fn raise_fields<T: pyo3::PyTypeInfo>(message: String, fields: Option<jounce_mbd::ParamError>) -> PyErr {
    Python::attach(|py| {
        let err = PyErr::new::<T, _>(message.clone());
        let v = err.value(py);
        let f = fields.unwrap_or_else(|| jounce_mbd::ParamError::new("", "", message));
        let at = f.at.clone();
        let _ = v.setattr("key", (!f.key.is_empty()).then_some(f.key));
        let _ = v.setattr("value", f.value);
        let _ = v.setattr("reason", f.reason);
        let _ = v.setattr("unit", f.unit);
        let _ = v.setattr("file", at.as_ref().map(|p| p.file.clone()));
        let _ = v.setattr("line", at.and_then(|p| p.line));
        err
    })
}

/// `T` of a refused value `value` of `key`, and why (a keyword of a Python call).
fn refused<T: pyo3::PyTypeInfo>(key: &str, value: impl ToString, reason: impl Into<String>) -> PyErr {
    let e = jounce_mbd::ParamError::new(key, value, reason);
    raise_fields::<T>(e.to_string(), Some(e))
}

fn config_error(e: Config) -> PyErr {
    raise_fields::<ConfigError>(e.to_string(), e.fields())
}

fn solver_error(e: impl std::fmt::Display) -> PyErr {
    SolverError::new_err(e.to_string())
}

fn study_error(e: StudyError) -> PyErr {
    raise_fields::<StudyError_>(e.to_string(), e.fields())
}

/// Polls Python for a pending signal (Ctrl-C) at most every 50 ms, from a thread that
/// does not hold the GIL: `Err` once Python raised (the run then stops).
struct Interrupt {
    last: Instant,
    raised: Option<PyErr>,
}

impl Interrupt {
    fn new() -> Self {
        Interrupt { last: Instant::now(), raised: None }
    }
    fn poll(&mut self) -> bool {
        if self.raised.is_some() {
            return true;
        }
        if self.last.elapsed() < Duration::from_millis(50) {
            return false;
        }
        self.last = Instant::now();
        self.raised = Python::attach(|py| py.check_signals().err());
        self.raised.is_some()
    }
}

/// A car: a checked vehicle config.
#[pyclass(module = "jounce._jounce", frozen, from_py_object)]
#[derive(Clone)]
struct Car {
    spec: VehicleSpec,
    origin: String,
}

/// A Python value as TOML (dicts, lists, strings, numbers, booleans).
fn to_toml(v: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k.extract().map_err(|_| refused::<ConfigError>(key, "", "keys must be strings"))?;
            let sub = if key.is_empty() { k.clone() } else { format!("{key}.{k}") };
            t.insert(k, to_toml(&x, &sub)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = v.try_iter()?.collect::<PyResult<_>>()?;
        return Ok(toml::Value::Array(items.iter().map(|x| to_toml(x, key)).collect::<PyResult<_>>()?));
    }
    // numpy integers (`np.int64`: not an `int`, but an index) stay integers, so that a
    // count (`every`, `seed`, `levels`) is not refused as a float; other numbers are floats.
    if v.hasattr("__index__").unwrap_or(false) {
        if let Ok(i) = v.extract::<i64>() {
            return Ok(toml::Value::Integer(i));
        }
    }
    if let Ok(f) = v.extract::<f64>() {
        return Ok(toml::Value::Float(f));
    }
    let shown = v.repr().map(|r| r.to_string()).unwrap_or_default();
    Err(refused::<ConfigError>(key, shown, "not a TOML value (dict, list, str, int, float, bool)"))
}

#[pymethods]
impl Car {
    /// A car from TOML text (`origin` names it in errors).
    #[staticmethod]
    #[pyo3(signature = (text, origin = "config"))]
    fn from_toml(text: &str, origin: &str) -> PyResult<Car> {
        Ok(Car { spec: VehicleSpec::from_toml(text, origin).map_err(config_error)?, origin: origin.into() })
    }

    /// A car from a TOML file (relative road files from its folder).
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Car> {
        let spec = VehicleSpec::from_file(&path).map_err(config_error)?;
        Ok(Car { spec, origin: path.display().to_string() })
    }

    /// A car from a nested dict, as the TOML would hold it (road files from `dir`).
    #[staticmethod]
    #[pyo3(signature = (d, dir = None))]
    fn from_dict(d: &Bound<'_, PyDict>, dir: Option<PathBuf>) -> PyResult<Car> {
        let toml::Value::Table(table) = to_toml(d.as_any(), "")? else { unreachable!("a dict is a table") };
        let spec = VehicleSpec::from_table(table, "dict", &dir.unwrap_or_default()).map_err(config_error)?;
        Ok(Car { spec, origin: "dict".into() })
    }

    /// The presets' names (`reference`, `stiff`), as the CLI's `--preset` takes them.
    #[staticmethod]
    fn presets() -> Vec<&'static str> {
        jounce_vehicles::PRESETS.iter().map(|(n, _)| *n).collect()
    }

    /// A named preset (one of [`Car::presets`]).
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Car> {
        let spec = jounce_vehicles::preset(name).ok_or_else(|| {
            let known = Self::presets().join(", ");
            refused::<ConfigError>("preset", name, format!("not a preset ({known})"))
        })?;
        Ok(Car { spec, origin: format!("{name} preset") })
    }

    /// The same car carrying the load case `name` (a `[[load_case]]` of its config;
    /// `"design"` for the design load alone): its hardware stays, and it settles under
    /// the added masses in every run, mode and response computed from it.
    fn with_load_case(&self, name: &str) -> PyResult<Car> {
        let mut spec = self.spec.clone();
        spec.select_load(name).map_err(config_error)?;
        Ok(Car { spec, origin: format!("{} with load case {name}", self.origin) })
    }

    /// The names of the config's load cases (`design` first).
    #[getter]
    fn load_cases(&self) -> Vec<String> {
        let mut names = vec![jounce_vehicles::spec::DESIGN_LOAD.to_string()];
        names.extend(self.spec.load_case.iter().map(|l| l.name.clone()));
        names
    }

    /// The config as TOML text.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.spec).map_err(|e| JounceError::new_err(e.to_string()))
    }

    /// (name, unit, meaning) of every output channel of the car as `model`.
    #[pyo3(signature = (model = "bicycle", corner = None))]
    fn channels(&self, model: &str, corner: Option<&str>) -> PyResult<Vec<(String, String, String)>> {
        let m = self.build(model, corner)?;
        Ok(m.channels().iter().map(|c| (c.name.clone(), c.unit.to_string(), c.description.clone())).collect())
    }

    /// The static summary (`jounce info`).
    #[pyo3(signature = (model = "bicycle", corner = None))]
    fn info(&self, model: &str, corner: Option<&str>) -> PyResult<String> {
        let mut text = jounce_vehicles::info(&self.build(model, corner)?);
        text += &jounce_vehicles::load_case_info(&self.spec, layout(model, corner)?).map_err(config_error)?;
        Ok(text)
    }

    fn __repr__(&self) -> String {
        format!("Car({})", self.origin)
    }
}

/// The layout a call names, in the call's words (`model`, `corner`).
fn layout(model: &str, corner: Option<&str>) -> PyResult<Layout> {
    // The case's own parsing, so that a call that runs nothing (modes, frf, validate)
    // refuses a layout as `simulate` does.
    let spec = CaseSpec { model: model.into(), corner: corner.map(str::to_string), ..CaseSpec::default() };
    spec.layout().map_err(case_error)
}

/// A case's error in Python's words: keyed by the call's keyword (`model`, `dt`), a
/// `ConfigError` for what the car is (its layout, load, road, channels), a `SolverError`
/// for how it is run.
fn case_error(e: CaseError) -> PyErr {
    let message = e.to_string();
    match e.keyed(|k| k.to_string()) {
        CaseError::Invalid(f) => {
            if ["model", "corner", "load_case", "speed_kmh", "road", "record"].contains(&f.key.as_str()) {
                raise_fields::<ConfigError>(message, Some(f))
            } else {
                raise_fields::<SolverError>(message, Some(f))
            }
        }
        CaseError::Config(c) => config_error(c),
        CaseError::Unstable(m) => solver_error(format!("{m}, or allow_unstable=True to run it anyway")),
        other => solver_error(other),
    }
}

/// The case a call names (its keywords as a dict, read as a study file's `[case]` is:
/// `jounce_case::CaseSpec`), of `car` (with the case's speed and road, if it sets them).
fn case_of(car: &Car, case: &Bound<'_, PyDict>, measured: bool) -> PyResult<Case> {
    let table = match to_toml(case.as_any(), "")? {
        toml::Value::Table(t) => t,
        _ => unreachable!("a dict is a table"),
    };
    let spec = CaseSpec::from_table(table).map_err(case_error)?;
    if measured {
        spec.check_window().map_err(case_error)?;
    }
    let car_spec = if spec.speed_kmh.is_some() || spec.road.is_some() {
        let mut t = toml::Table::try_from(&car.spec).map_err(|e| JounceError::new_err(e.to_string()))?;
        spec.apply_car(&mut t);
        VehicleSpec::from_table(t, &car.origin, std::path::Path::new("")).map_err(config_error)?
    } else {
        car.spec.clone()
    };
    spec.case(car_spec, Record::All).map_err(case_error)
}

/// The case's solver for its run of `m`, guarded and prepared as the CLI's and a study's
/// are (`jounce_case`: the cost guard, the road's length, RK4's stability bound).
fn start(case: &Case, m: &jounce_mbd::Model, allow: Allow) -> PyResult<Run> {
    Ok(case.start(m, true, allow).map_err(case_error)?.0)
}

impl Car {
    fn build(&self, model: &str, corner: Option<&str>) -> PyResult<jounce_vehicles::CarModel> {
        jounce_vehicles::build(&self.spec, layout(model, corner)?).map_err(config_error)
    }
}

/// A run's rows (t first) as one owned array, the channel names, and the solver's
/// statistics.
type RunOut<'py> = (Vec<String>, Vec<String>, Bound<'py, PyArray2<f64>>, Bound<'py, PyDict>);

/// Runs `car` from static as `case` says (its keywords, `jounce_case::CaseSpec`: model,
/// solver, t_end, dt, record, …): (channel names, units, rows × recorded channels, stats).
#[pyfunction]
#[pyo3(signature = (car, case, allow_large = false, allow_unstable = false))]
fn simulate<'py>(
    py: Python<'py>,
    car: &Car,
    case: &Bound<'py, PyDict>,
    allow_large: bool,
    allow_unstable: bool,
) -> PyResult<RunOut<'py>> {
    let case = case_of(car, case, false)?;
    let m = case.model().map_err(case_error)?;
    let cols = case.columns(&m).map_err(case_error)?;
    let mut s = start(&case, &m, Allow { large: allow_large, unstable: allow_unstable })?;
    let t_end = case.t_end;
    let (data, stats, interrupted) = py.detach(|| {
        let mut data: Vec<f64> = Vec::new();
        let mut stop = Interrupt::new();
        let stats = s.simulate(&m, t_end, |row| {
            data.extend(cols.iter().map(|&c| row[c]));
            if stop.poll() {
                return Err("interrupted".into());
            }
            Ok(())
        });
        (data, stats, stop.raised)
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    let stats = stats.map_err(solver_error)?;
    let names = cols.iter().map(|&c| m.channels()[c].name.clone()).collect();
    let units = cols.iter().map(|&c| m.channels()[c].unit.to_string()).collect();
    let width = cols.len();
    let rows = data.len().checked_div(width).unwrap_or(0);
    let arr = data.into_pyarray(py).reshape([rows, width])?;
    let st = PyDict::new(py);
    st.set_item("steps", stats.steps)?;
    st.set_item("rejected_steps", stats.rejected_steps)?;
    st.set_item("rhs_evals", stats.rhs_evals)?;
    st.set_item("jac_evals", stats.jac_evals)?;
    st.set_item("lu_factorizations", stats.lu_factorizations)?;
    st.set_item("events", stats.events)?;
    st.set_item("wall_time_s", stats.wall_time.as_secs_f64())?;
    st.set_item("compiled", m.rhs_is_compiled())?;
    Ok((names, units, arr, st))
}

/// A mode as Python gets it: f_n [Hz], f_d [Hz], ζ, (coordinate, |shape|, phase [deg]).
type ModeOut = (f64, f64, f64, Vec<(String, f64, f64)>);

/// The linearised car's modes: (f_n [Hz], f_d [Hz], ζ, [(coordinate, |shape|, phase [deg])]).
#[pyfunction]
#[pyo3(signature = (car, model = "bicycle", corner = None))]
fn modes(car: &Car, model: &str, corner: Option<&str>) -> PyResult<Vec<ModeOut>> {
    let m = car.build(model, corner)?;
    Ok(jounce_linear::modes(&m)
        .into_iter()
        .map(|md| {
            let shape = md.shape.iter().map(|(n, c)| (n.clone(), c.norm(), c.arg().to_degrees())).collect();
            (md.frequency_hz, md.damped_frequency_hz, md.damping_ratio, shape)
        })
        .collect())
}

/// Frequency responses per metre of road (`jounce frf`): at `n` log-spaced frequencies
/// from `f_min` to `f_max` [Hz], for `outputs` (channel names; none: the body's
/// coordinates, wheels, strut travels and tire loads) and `seats` (name, x, y [m]: their
/// vertical acceleration), driven by `input` (`left`, `right`, `in-phase`, `anti-phase`):
/// (output names, units, frequencies, magnitudes rows × outputs, phases [deg] rows ×
/// outputs). A car without damping at rest is refused unless `allow_undamped`.
#[pyfunction]
#[pyo3(signature = (car, model = "bicycle", f_min = 0.5, f_max = 30.0, n = 200, corner = None, input = "in-phase", outputs = vec![], seats = vec![], allow_undamped = false))]
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
fn frf<'py>(
    py: Python<'py>,
    car: &Car,
    model: &str,
    f_min: f64,
    f_max: f64,
    n: usize,
    corner: Option<&str>,
    input: &str,
    outputs: Vec<String>,
    seats: Vec<(String, f64, f64)>,
    allow_undamped: bool,
) -> PyResult<(Vec<String>, Vec<String>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)>
{
    use jounce_linear::frf::{phase_deg, unit, Frf, RoadInput};
    if !(f_min.is_finite() && f_min > 0.0 && f_max.is_finite() && f_max > f_min && n >= 2) {
        return Err(refused::<ConfigError>(
            "f_min",
            f_min,
            format!("with f_max = {f_max}, n = {n}: need 0 < f_min < f_max and n ≥ 2"),
        ));
    }
    let road = RoadInput::parse(input).ok_or_else(|| {
        let known: Vec<&str> = RoadInput::ALL.iter().map(|r| r.name()).collect();
        refused::<SolverError>("input", input, format!("one of {}", known.join(", ")))
    })?;
    let m = car.build(model, corner)?;
    if let Some(reason) = jounce_ride::spectral::undamped_at_rest(&m) {
        if !allow_undamped {
            return Err(refused::<SolverError>(
                "allow_undamped",
                "False",
                format!("{reason}; allow_undamped=True gives it anyway"),
            ));
        }
    }
    let seats: Vec<jounce_ride::Seat> = seats.into_iter().map(|(s, x, y)| jounce_ride::Seat::floor(&s, x, y)).collect();
    let named = jounce_ride::spectral::frf_outputs(&m, &outputs, &seats)
        .map_err(|e| raise_fields::<ConfigError>(e.to_string(), Some(e.fields())))?;
    let frf = Frf::new(&m).with_sides(m.contact_sides());
    let road = if frf.tracks() < 2 && road == RoadInput::InPhase { RoadInput::Left } else { road };
    let freqs = jounce_linear::frf::log_spaced(f_min, f_max, n);
    let list: Vec<jounce_linear::Output> = named.iter().map(|o| o.1).collect();
    let h = py
        .detach(|| frf.responses(road, &list, &freqs))
        .map_err(|e| refused::<SolverError>("input", input, e.to_string()))?;
    let k = named.len();
    let mag = numpy::ndarray::Array2::from_shape_fn((n, k), |(i, j)| h[i][j].norm());
    let phase = numpy::ndarray::Array2::from_shape_fn((n, k), |(i, j)| phase_deg(h[i][j]));
    let units = named.iter().map(|o| unit(&m, o.1)).collect();
    let names = named.into_iter().map(|o| o.0).collect();
    Ok((names, units, freqs.into_pyarray(py), mag.into_pyarray(py), phase.into_pyarray(py)))
}

/// The validation checks (`jounce validate`) as dicts, the JSON report's fields: every
/// check, its measured value, tolerance, reason and verdict.
#[pyfunction]
#[pyo3(signature = (car, model = "bicycle", corner = None))]
fn validate<'py>(py: Python<'py>, car: &Car, model: &str, corner: Option<&str>) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let layout = layout(model, corner)?;
    let spec = car.spec.clone();
    let origin = car.origin.clone();
    let report = py.detach(|| jounce_validation::validate(&spec, layout, &origin)).map_err(solver_error)?;
    report
        .results
        .iter()
        .map(|r| {
            let d = PyDict::new(py);
            d.set_item("id", &r.id)?;
            d.set_item("claim", &r.claim)?;
            d.set_item("measured", r.measured)?;
            d.set_item("reference", r.reference)?;
            d.set_item("tolerance", r.tolerance)?;
            d.set_item("tolerance_reason", &r.tolerance_reason)?;
            d.set_item("unit", &r.unit)?;
            d.set_item("comparison", r.comparison.name())?;
            d.set_item("passed", r.passed)?;
            d.set_item("status", r.status.name())?;
            d.set_item("note", &r.note)?;
            Ok(d)
        })
        .collect()
}

/// Ride metrics of a run (`jounce ride`): comfort per seat, road holding per tire,
/// working space per strut, as a dict. `seats`: (name, x forward of the CG [m], y left [m]).
#[pyfunction]
#[pyo3(signature = (car, seats, case, allow_large = false, allow_unstable = false))]
fn ride<'py>(
    py: Python<'py>,
    car: &Car,
    seats: Vec<(String, f64, f64)>,
    case: &Bound<'py, PyDict>,
    allow_large: bool,
    allow_unstable: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let case = case_of(car, case, true)?;
    let m = case.model().map_err(case_error)?;
    let mut s = start(&case, &m, Allow { large: allow_large, unstable: allow_unstable })?;
    let (t_end, skip) = (case.t_end, case.skip);
    // The car's own seats on their cushions, then the points of the body asked for.
    let seats: Vec<jounce_ride::Seat> = jounce_ride::Seat::of_config(&case.car)
        .into_iter()
        .chain(seats.into_iter().map(|(name, x, y)| jounce_ride::Seat::floor(&name, x, y)))
        .collect();
    // The body's centre of mass where there is no seat, as `jounce ride`.
    let seats = if seats.is_empty() { vec![jounce_ride::Seat::floor("cg", 0.0, 0.0)] } else { seats };
    for (i, st) in seats.iter().enumerate() {
        if seats[..i].iter().any(|t| t.name == st.name) {
            return Err(JounceError::new_err(format!(
                "seat `{}` is named twice (the car's [[seat]] names count too)",
                st.name
            )));
        }
    }
    let r = py
        .detach(|| {
            let trace = s.record(&m, t_end, |_| {}).map_err(|e| e.to_string())?;
            jounce_ride::ride_metrics(&m, &trace, &seats, skip).map_err(|e| e.to_string())
        })
        .map_err(SolverError::new_err)?;
    metrics_dict(py, &r)
}

/// A run's ride metrics as `jounce ride --json` writes them, keyed the same way: `from`,
/// `duration`, `dt` [s]; per kind (`seats`, `rotations`, `tires`, `struts`) a dict of
/// item name -> its metrics by their names in the metric table (`jounce.outputs()`),
/// `None` where one does not apply; a seat also has `x`, `y` [m] and `on_cushion`.
fn metrics_dict<'py>(py: Python<'py>, r: &jounce_ride::RideMetrics) -> PyResult<Bound<'py, PyDict>> {
    use jounce_ride::catalog::Of;
    let out = PyDict::new(py);
    out.set_item("from", r.from)?;
    out.set_item("duration", r.duration)?;
    out.set_item("dt", r.dt)?;
    let items = r.items();
    for kind in Of::ALL {
        let d = PyDict::new(py);
        for item in items.iter().filter(|i| i.of == kind) {
            let m = PyDict::new(py);
            if let Some(s) = r.seats.iter().find(|s| kind == Of::Seat && s.seat.name == item.name) {
                m.set_item("x", s.seat.x)?;
                m.set_item("y", s.seat.y)?;
                m.set_item("on_cushion", s.seat.cushion)?;
            }
            for (metric, v) in &item.values {
                m.set_item(metric.name, *v)?;
            }
            d.set_item(item.name, m)?;
        }
        out.set_item(kind.plural(), d)?;
    }
    Ok(out)
}

/// A study's results file read by the Rust reader (its columns from its identity file,
/// its rows checked as a resume checks them): (factor names, output names, designs,
/// factor values (designs × factors), outputs (designs × outputs, NaN where a design
/// failed), errors (None where it ran)).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn read_results<'py>(
    py: Python<'py>,
    path: PathBuf,
) -> PyResult<(
    Vec<String>,
    Vec<String>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Vec<Option<String>>,
)> {
    let t = py.detach(|| jounce_study::Results::read_file(&path)).map_err(study_error)?;
    let (nf, no) = (t.factors.len(), t.outputs.len());
    let designs: Vec<i64> = t.rows.iter().map(|r| r.design as i64).collect();
    let factors = numpy::ndarray::Array2::from_shape_fn((t.rows.len(), nf), |(i, j)| t.rows[i].factors[j]);
    let outputs = numpy::ndarray::Array2::from_shape_fn((t.rows.len(), no), |(i, j)| match &t.rows[i].outcome {
        Ok(v) => v[j],
        Err(_) => f64::NAN,
    });
    let errors = t.rows.iter().map(|r| r.outcome.as_ref().err().cloned()).collect();
    Ok((t.factors, t.outputs, designs.into_pyarray(py), factors.into_pyarray(py), outputs.into_pyarray(py), errors))
}

/// The metric table: each ride metric's `name`, what it is `of` (`seats`, `rotations`,
/// `tires`, `struts`), its `unit` and `description`, as `jounce outputs` lists them.
#[pyfunction]
fn outputs(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    jounce_ride::METRICS
        .iter()
        .map(|m| {
            let d = PyDict::new(py);
            d.set_item("name", m.name)?;
            d.set_item("of", m.of.plural())?;
            d.set_item("unit", m.unit)?;
            d.set_item("description", m.description)?;
            Ok(d)
        })
        .collect()
}

/// Stations and heights of a road profile [m].
type Profile<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// An ISO 8608 road of `class` (A–H), `length` [m], `seed`: (stations [m], heights [m]).
#[pyfunction]
#[pyo3(signature = (road_class, length, seed = 1))]
fn iso8608<'py>(py: Python<'py>, road_class: &str, length: f64, seed: u64) -> PyResult<Profile<'py>> {
    use jounce_roads::iso8608::{Iso8608, RoadClass};
    let c = RoadClass::from_letter(road_class)
        .ok_or_else(|| refused::<ConfigError>("road_class", road_class, "one of A to H"))?;
    let road = Iso8608::class(c, length, seed);
    let bad = |e: jounce_mbd::ParamError| raise_fields::<ConfigError>(e.to_string(), Some(e));
    road.validate().map_err(bad)?;
    let heights = road.heights().map_err(bad)?;
    let stations = road.stations(heights.len());
    Ok((stations.into_pyarray(py), heights.into_pyarray(py)))
}

/// A road file (`jounce road` writes them; CSV `x, z[, z_right]` with `#` comments):
/// (stations [m], heights [m]) of `column` (default: the first height column).
#[pyfunction]
#[pyo3(signature = (path, column = None))]
fn read_road<'py>(py: Python<'py>, path: PathBuf, column: Option<&str>) -> PyResult<Profile<'py>> {
    let road =
        jounce_roads::file::read(&path, column).map_err(|e| raise_fields::<ConfigError>(e.to_string(), Some(e)))?;
    Ok((road.stations().to_vec().into_pyarray(py), road.heights().to_vec().into_pyarray(py)))
}

/// An ASAM OpenCRG surface (`type = "crg"`): `(u [m], v [m], z [m])`, the elevation at
/// every grid point (`len(u) × len(v)`) as the OpenCRG manual defines it (the grid, the
/// reference line's integrated slope, banking, the modifiers); or, with `v`, the wheel
/// track at that offset as a run reads it: `(stations [m] from the first cross section,
/// heights [m])`.
#[pyfunction]
#[pyo3(signature = (path, v = None))]
#[allow(clippy::type_complexity)]
fn read_crg<'py>(
    py: Python<'py>,
    path: PathBuf,
    v: Option<f64>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Option<Bound<'py, PyArray2<f64>>>)> {
    let bad = |e: jounce_mbd::ParamError| raise_fields::<ConfigError>(e.to_string(), Some(e));
    let crg = jounce_roads::crg::read(&path).map_err(bad)?;
    if let Some(v) = v {
        let track = crg.track(v).map_err(|e| bad(e.read_at(path.display().to_string(), None)))?;
        return Ok((track.stations().to_vec().into_pyarray(py), track.heights().to_vec().into_pyarray(py), None));
    }
    let u: Vec<f64> = (0..crg.nu).map(|i| crg.u_first + i as f64 * crg.u_increment).collect();
    let z: Vec<f64> =
        u.iter().flat_map(|&u| crg.v.iter().map(move |&v| (u, v))).map(|(u, v)| crg.elevation(u, v)).collect();
    let z = z.into_pyarray(py).reshape([u.len(), crg.v.len()])?;
    Ok((u.into_pyarray(py), crg.v.clone().into_pyarray(py), Some(z)))
}

/// Welch's one-sided PSD of `x` sampled every `dx` (Hann windows of `segment` samples
/// overlapping by half): (frequencies [1/unit of dx], PSD [unit of x² · unit of dx]);
/// for heights in m on stations in m, m³ against cycles/m, ISO 8608's Gd(n).
#[pyfunction]
#[pyo3(signature = (x, dx, segment = 1024))]
fn psd<'py>(py: Python<'py>, x: Vec<f64>, dx: f64, segment: usize) -> PyResult<Profile<'py>> {
    if !(dx.is_finite() && dx > 0.0) || segment < 4 || x.len() < segment {
        return Err(refused::<ConfigError>(
            "segment",
            segment,
            format!("with dx = {dx} and {} samples: need dx > 0, segment ≥ 4 and at least one segment", x.len()),
        ));
    }
    let (f, p) = py.detach(|| jounce_roads::spectrum::welch(&x, dx, segment));
    Ok((f.into_pyarray(py), p.into_pyarray(py)))
}

/// ISO 8608's displacement PSD Gd(n) [m³] of `road_class` (A–H, waviness 2) at spatial
/// frequencies `n` [cycles/m].
#[pyfunction]
fn iso8608_psd<'py>(py: Python<'py>, road_class: &str, n: Vec<f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    use jounce_roads::iso8608::{Iso8608, RoadClass};
    let c = RoadClass::from_letter(road_class)
        .ok_or_else(|| refused::<ConfigError>("road_class", road_class, "one of A to H"))?;
    let road = Iso8608::class(c, 100.0, 1);
    Ok(n.iter().map(|&v| road.psd(v)).collect::<Vec<f64>>().into_pyarray(py))
}

/// Runs `work` on a thread of its own while this (the main) thread waits for it and asks
/// Python for a signal every 50 ms — only the main thread sees Ctrl-C. A signal sets the
/// stop flag `work` is given (the running batch or generation finishes and is saved), and
/// is raised once `work` has returned.
fn interruptible<T: Send>(py: Python<'_>, work: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let stop = AtomicBool::new(false);
    let (out, raised) = py.detach(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| work(&stop));
            let mut raised = None;
            while !worker.is_finished() {
                std::thread::sleep(Duration::from_millis(50));
                if raised.is_none() {
                    raised = Python::attach(|py| py.check_signals().err());
                    if raised.is_some() {
                        stop.store(true, Ordering::Relaxed);
                    }
                }
            }
            (worker.join().expect("a study catches its designs' panics"), raised)
        })
    });
    match raised {
        Some(e) => Err(e),
        None => Ok(out),
    }
}

/// One design's outcome as Python gives it: `(outputs, None, None)` or `(None, kind,
/// message)`.
type PyOutcome = (Option<Vec<f64>>, Option<String>, Option<String>);

/// A search evaluator's answer read back: per design `(outputs, None, None)` or
/// `(None, kind, message)`, `n` of them.
fn outcomes(r: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<Result<Vec<f64>, jounce_study::run::Failure>>> {
    use jounce_study::run::Failure;
    let rows: Vec<PyOutcome> = r.extract()?;
    if rows.len() != n {
        return Err(StudyError_::new_err(format!("the evaluator returned {} outcomes for {n} designs", rows.len())));
    }
    rows.into_iter()
        .enumerate()
        .map(|(i, row)| match row {
            (Some(v), None, None) => Ok(Ok(v)),
            (None, Some(kind), Some(m)) => match kind.as_str() {
                "infeasible" => Ok(Err(Failure::Infeasible(m))),
                "numerical" => Ok(Err(Failure::Numerical(m))),
                "defect" => Ok(Err(Failure::Defect(m))),
                other => Err(refused::<StudyError_>(
                    &format!("outcome[{i}].kind"),
                    other,
                    "one of infeasible, numerical, defect",
                )),
            },
            _ => {
                Err(StudyError_::new_err(format!("outcome[{i}]: give (outputs, None, None) or (None, kind, message)")))
            }
        })
        .collect()
}

/// A study file, checked (`jounce study`).
#[pyclass(module = "jounce._jounce", name = "Study", frozen)]
struct PyStudy {
    study: Study,
}

#[pymethods]
impl PyStudy {
    #[new]
    fn new(path: PathBuf) -> PyResult<Self> {
        Ok(PyStudy { study: Study::from_file(&path).map_err(study_error)? })
    }

    /// Number of designs.
    fn __len__(&self) -> usize {
        self.study.points.len()
    }

    /// Factor keys, in column order.
    fn factors(&self) -> Vec<String> {
        self.study.keys()
    }

    /// Output names, in column order.
    fn outputs(&self) -> Vec<String> {
        self.study.output_names()
    }

    /// The design points (designs × factors).
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.study.points.len();
        let k = self.study.factors.len();
        let flat: Vec<f64> = self.study.points.iter().flatten().copied().collect();
        flat.into_pyarray(py).reshape([n, k])
    }

    /// Runs the designs `results` does not hold yet (resuming), as `jounce study run`:
    /// (total, skipped, ran, failed). Ctrl-C stops after the running batch (saved).
    #[pyo3(signature = (results, threads = 0, shard = None, batch = 16, allow_large = false))]
    fn run(
        &self,
        py: Python<'_>,
        results: PathBuf,
        threads: usize,
        shard: Option<(usize, usize)>,
        batch: usize,
        allow_large: bool,
    ) -> PyResult<(usize, usize, usize, usize)> {
        let shard = match shard {
            None => Shard::ALL,
            Some((k, n)) => {
                Shard::parse(&format!("{k}/{n}")).map_err(|e| refused::<StudyError_>("shard", format!("{k}/{n}"), e))?
            }
        };
        let parquet = results.with_extension("parquet");
        let sum = interruptible(py, |stop| {
            let opts =
                jounce_study::RunOptions { threads, shard, batch, progress: &|_, _| {}, stop: Some(stop), allow_large };
            self.study.run(&results, &parquet, &opts)
        })?;
        let s = sum.map_err(study_error)?;
        Ok((s.total, s.skipped, s.ran, s.failed))
    }

    /// Runs the search of a study with `[optimizer]` into `results` (resuming), as
    /// `jounce study optimize`: one dict per generation (generation, evaluations,
    /// resumed, failed, infeasible, front, hypervolume). Ctrl-C stops after the running
    /// generation (saved). `evaluator(designs, check)`, if given, evaluates each
    /// generation's designs (lists of factor values) instead of the pool, returning per
    /// design what `evaluate` returns: a Dask cluster's map (`jounce.dask`). An exception
    /// it raises stops the search (the generations before are saved) and is raised here.
    #[pyo3(signature = (results, threads = 0, allow_large = false, evaluator = None))]
    fn optimize<'py>(
        &self,
        py: Python<'py>,
        results: PathBuf,
        threads: usize,
        allow_large: bool,
        evaluator: Option<Py<PyAny>>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let parquet = results.with_extension("parquet");
        let raised: std::sync::Mutex<Option<PyErr>> = std::sync::Mutex::new(None);
        let elsewhere = |designs: &[Vec<f64>], check: bool| {
            let f = evaluator.as_ref().expect("only given with an evaluator");
            Python::attach(|py| {
                let got = f.call1(py, (designs.to_vec(), check)).and_then(|r| outcomes(r.bind(py), designs.len()));
                got.map_err(|e| {
                    let text = e.to_string();
                    raised.lock().expect("not poisoned").get_or_insert(e);
                    text
                })
            })
        };
        let gens = interruptible(py, |stop| {
            let opts = jounce_study::optimize::OptimizeOptions {
                threads,
                progress: &|_| {},
                stop: Some(stop),
                allow_large,
                evaluator: evaluator.as_ref().map(|_| &elsewhere as &jounce_study::optimize::Evaluator),
            };
            self.study.optimize(&results, &parquet, &opts)
        })?;
        if let (Err(_), Some(e)) = (&gens, raised.lock().expect("not poisoned").take()) {
            return Err(e);
        }
        let gens = gens.map_err(study_error)?;
        gens.iter()
            .map(|g| {
                let d = PyDict::new(py);
                d.set_item("generation", g.generation)?;
                d.set_item("evaluations", g.evaluations)?;
                d.set_item("resumed", g.resumed)?;
                d.set_item("failed", g.failed)?;
                d.set_item("infeasible", g.infeasible)?;
                d.set_item("front", g.front)?;
                d.set_item("hypervolume", g.hypervolume)?;
                d.set_item("best", g.best)?;
                Ok(d)
            })
            .collect()
    }

    /// Evaluates designs of a search (lists of factor values, in the factors' order)
    /// here, one after another, in its scenarios or (`check`) its final check's: per
    /// design `(outputs, None, None)` or `(None, kind, message)` with kind `infeasible`,
    /// `numerical` or `defect` — what a search's evaluator returns (a Dask task's batch).
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (designs, check = false, allow_large = false))]
    fn evaluate(
        &self,
        py: Python<'_>,
        designs: Vec<Vec<f64>>,
        check: bool,
        allow_large: bool,
    ) -> PyResult<Vec<(Option<Vec<f64>>, Option<&'static str>, Option<String>)>> {
        let n = self.study.factors.len();
        if let Some((i, d)) = designs.iter().enumerate().find(|(_, d)| d.len() != n) {
            return Err(refused::<StudyError_>(
                &format!("designs[{i}]"),
                format!("{d:?}"),
                format!("{} values for the study's {n} factors", d.len()),
            ));
        }
        Ok(py.detach(|| {
            self.study
                .evaluate_designs(&designs, check, allow_large)
                .into_iter()
                .map(|o| match o {
                    Ok(v) => (Some(v), None, None),
                    Err(f) => (None, Some(f.kind()), Some(f.message().to_string())),
                })
                .collect()
        }))
    }

    /// Runs the given designs here (a Dask task's batch): per design (index, outputs or
    /// None, error or None), in the order given. A design beyond the cost guard is a
    /// failed row with the estimate, unless `allow_large`.
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (designs, allow_large = false))]
    fn run_designs(
        &self,
        py: Python<'_>,
        designs: Vec<usize>,
        allow_large: bool,
    ) -> PyResult<Vec<(usize, Option<Vec<f64>>, Option<String>)>> {
        if let Some(&bad) = designs.iter().find(|&&i| i >= self.study.points.len()) {
            return Err(refused::<StudyError_>(
                "designs",
                bad,
                format!("beyond the study's designs (it has {})", self.study.points.len()),
            ));
        }
        Ok(py.detach(|| {
            designs
                .iter()
                .map(|&i| match self.study.row(i, allow_large, None).outcome {
                    Ok(v) => (i, Some(v), None),
                    Err(e) => (i, None, Some(e)),
                })
                .collect()
        }))
    }

    /// Writes results rows (as `run_designs` gives them, every design once) as the
    /// study's table: `results` (CSV) and its Parquet twin, the bytes `jounce study run`
    /// writes.
    #[allow(clippy::type_complexity)]
    fn write_results(&self, rows: Vec<(usize, Option<Vec<f64>>, Option<String>)>, results: PathBuf) -> PyResult<()> {
        let mut t = self.study.empty_table();
        for (i, values, error) in rows {
            let Some(p) = self.study.points.get(i) else {
                return Err(StudyError_::new_err(format!("design {i} is not one of the study's")));
            };
            let outcome = match (values, error) {
                (Some(v), None) => Ok(v),
                (None, Some(e)) => Err(e),
                _ => return Err(StudyError_::new_err(format!("design {i}: give outputs or an error, not both"))),
            };
            t.rows.push(jounce_study::Row { design: i, factors: p.clone(), outcome });
        }
        t.rows.sort_by_key(|r| r.design);
        if let Some(w) = t.rows.windows(2).find(|w| w[0].design == w[1].design) {
            return Err(StudyError_::new_err(format!("design {} is given twice", w[0].design)));
        }
        self.study.write_table(&results, &results.with_extension("parquet"), &t).map_err(study_error)
    }
}

#[pymodule]
fn _jounce(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("JounceError", py.get_type::<JounceError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("SolverError", py.get_type::<SolverError>())?;
    m.add("StudyError", py.get_type::<StudyError_>())?;
    m.add_class::<Car>()?;
    m.add_class::<PyStudy>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(frf, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(ride, m)?)?;
    m.add_function(wrap_pyfunction!(outputs, m)?)?;
    m.add_function(wrap_pyfunction!(read_results, m)?)?;
    m.add_function(wrap_pyfunction!(iso8608, m)?)?;
    m.add_function(wrap_pyfunction!(iso8608_psd, m)?)?;
    m.add_function(wrap_pyfunction!(read_road, m)?)?;
    m.add_function(wrap_pyfunction!(read_crg, m)?)?;
    m.add_function(wrap_pyfunction!(psd, m)?)?;
    Ok(())
}
