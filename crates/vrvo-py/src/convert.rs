//! Python values in and out: errors with the CLI's messages, points, arrays.

use glam::DVec2;
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray2, PyArrayLike1, PyArrayLike2};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use vrvo_planner::{Command, PlanError};
use vrvo_scenario::ScenarioError;
use vrvo_sim::SimError;

/// A named choice (`"vrvo"`, `"double"`, ...) parsed as the CLI parses it: `ValueError` with
/// its message for an unknown word.
pub fn kind<T: std::str::FromStr<Err = vrvo_scenario::ParseKindError>>(word: &str) -> PyResult<T> {
    word.parse()
        .map_err(|e: vrvo_scenario::ParseKindError| PyValueError::new_err(e.to_string()))
}

/// A world error as `vrvo run` prints it after its `vrvo: ` prefix (`simulation: ...`):
/// `ValueError` for bad input, `RuntimeError` for a thread pool that cannot start.
pub fn sim_error(e: SimError) -> PyErr {
    match e {
        SimError::Threads { .. } => PyRuntimeError::new_err(format!("simulation: {e}")),
        _ => PyValueError::new_err(format!("simulation: {e}")),
    }
}

/// A scenario error as the CLI prints it (`file:line:col: message`): `ValueError`, or `OSError`
/// when the file cannot be read.
pub fn scenario_error(e: ScenarioError) -> PyErr {
    match e {
        ScenarioError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A planner's refusal of its input: `ValueError` with the planner's message.
pub fn plan_error(e: PlanError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `ValueError` for a parameter that must be finite and positive, in the words of the crates.
pub fn positive(what: &str, value: f64) -> PyResult<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(PyValueError::new_err(format!(
            "{what} must be finite and positive, got {value}"
        )))
    }
}

/// A point or vector `(x, y)` from any sequence of two numbers (a tuple, a list, a numpy array).
/// Finiteness is left to the crates, which name the value in their own words.
pub fn vec2(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<DVec2> {
    let [x, y] = obj
        .extract::<[f64; 2]>()
        .map_err(|_| PyTypeError::new_err(format!("{what} must be a pair of numbers (x, y)")))?;
    Ok(DVec2::new(x, y))
}

/// [`vec2`], refusing NaN and infinities with `ValueError: {what} is not finite`.
pub fn finite_vec2(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<DVec2> {
    let v = vec2(obj, what)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(PyValueError::new_err(format!("{what} is not finite")))
    }
}

/// The rows of an `(N, COLS)` array of numbers (any array-like; `None` and empty sequences give
/// no rows). Errors name `what` and the shape found; non-finite entries are refused.
pub fn rows<const COLS: usize>(
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
) -> PyResult<Vec<[f64; COLS]>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Vec::new());
    };
    let Ok(array) = obj.extract::<PyArrayLike2<'_, f64, AllowTypeChange>>() else {
        if let Ok(flat) = obj.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() {
            if flat.as_array().is_empty() {
                return Ok(Vec::new());
            }
        }
        return Err(PyTypeError::new_err(format!(
            "{what} must be an (N, {COLS}) array of numbers"
        )));
    };
    let view = array.as_array();
    let (n, cols) = view.dim();
    if cols != COLS {
        return Err(PyValueError::new_err(format!(
            "{what} must have shape (N, {COLS}), got ({n}, {cols})"
        )));
    }
    let mut out = Vec::with_capacity(n);
    for (i, row) in view.rows().into_iter().enumerate() {
        let mut r = [0.0; COLS];
        for (k, x) in row.iter().enumerate() {
            if !x.is_finite() {
                return Err(PyValueError::new_err(format!(
                    "{what}: row {i} is not finite"
                )));
            }
            r[k] = *x;
        }
        out.push(r);
    }
    Ok(out)
}

/// A command as Python sees it: `("velocity", v)` (m/s), `("acceleration", a)` (m/s²),
/// `("brake", (0, 0))` or `("unicycle", (speed, angular_speed))` (m/s, rad/s).
pub fn command_tuple(command: Command) -> (&'static str, (f64, f64)) {
    let kind = command.kind();
    match command {
        Command::Velocity(v) | Command::Acceleration(v) => (kind, (v.x, v.y)),
        Command::Brake => (kind, (0.0, 0.0)),
        Command::Unicycle {
            speed,
            angular_speed,
        } => (kind, (speed, angular_speed)),
    }
}

/// An `(N, 2)` float64 array of points.
pub fn points_array<'py>(
    py: Python<'py>,
    points: impl ExactSizeIterator<Item = DVec2>,
) -> Bound<'py, PyArray2<f64>> {
    let n = points.len();
    let flat: Vec<f64> = points.flat_map(|p| [p.x, p.y]).collect();
    // The length is 2 n by construction, so the shape always fits.
    Array2::from_shape_vec((n, 2), flat)
        .unwrap_or_else(|_| Array2::zeros((n, 2)))
        .into_pyarray(py)
}

/// Threads to plan on: `0` means one per core.
pub fn threads(threads: usize) -> usize {
    if threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        threads
    }
}
