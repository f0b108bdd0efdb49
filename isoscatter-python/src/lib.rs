//! # isoscatter-python
//!
//! The Python bindings of [`isoscatter`] (pyo3 + maturin): the extension module
//! `isoscatter._isoscatter`, wrapped by the pure-Python package `isoscatter`
//! (`python/isoscatter/__init__.py`), which converts the arrays, checks their shapes and
//! wraps the results in `Surface` and `Isolines` objects. Build and install it with
//! `pip install ./isoscatter-python` (maturin is the build backend); see `docs/PYTHON.md`.
//!
//! What this crate does on the Rust side:
//! - the method's keyword arguments into [`Params`] (same names and defaults; lengths such as
//!   `spacing` converted from the input's units with [`Normalization`]), unknown keywords
//!   refused with `TypeError`;
//! - the run with the GIL released, in a worker thread (optionally in a rayon pool of
//!   `threads` threads), while the calling thread checks for signals every 50 ms: Ctrl-C
//!   cancels the run through the facade's progress callback and raises `KeyboardInterrupt`;
//! - an optional Python progress callback, called with the GIL held; it cancels the run by
//!   returning `False` (raising `isoscatter.Cancelled`) or by raising (its exception is
//!   re-raised);
//! - the typed errors into `ValueError` (bad data or parameters) or `RuntimeError`, carrying
//!   the facade's message;
//! - the outputs as numpy arrays, one set per isovalue, and the report as JSON (parsed into a
//!   dict by the Python side).
//!
//! The crate is tested from Python (`isoscatter-python/tests`, run by `.ci/python`).

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Mutex};
use std::time::Duration;

use isoscatter::budget;
use isoscatter::contour::plane::IsolineError;
use isoscatter::contour::ContourError;
use isoscatter::contour::ProgressFn;
use isoscatter::plane::{Options2, PlaneError, Point2, ScatteredData2};
use isoscatter::{
    Domain, DuplicatePolicy, Error, FitProgress, FitProgressFn, HardyConstant, Normalization,
    Options, Params, Point3, Progress, ScatteredData, Surface,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

create_exception!(
    _isoscatter,
    Cancelled,
    pyo3::exceptions::PyRuntimeError,
    "The run was cancelled by the progress callback (it returned False)."
);

/// The keyword arguments of the method, by name (the fields of [`Params`], flattened as on
/// the command line, plus the data's duplicate policy and `allow_large`).
const PARAM_NAMES: &[&str] = &[
    "paper",
    "alpha",
    "hardy_c",
    "hardy_nn",
    "max_rbf_points",
    "min_rbf_points",
    "newton_tol",
    "newton_max_iterations",
    "binning_level",
    "binning_min_level",
    "max_points_per_cell",
    "max_cells",
    "stencil_width",
    "domain",
    "trust",
    "max_refinement",
    "duplicates",
    "allow_large",
];

/// The most threads per core without `allow_large` (as the CLI's `--threads`).
const THREADS_PER_CORE: usize = 4;

/// The most threads even with `allow_large` (as the CLI).
const MAX_THREADS: usize = 1 << 16;

/// The keyword arguments, read and type-checked, not yet applied.
#[derive(Default)]
struct Kwargs {
    paper: bool,
    alpha: Option<f64>,
    hardy_c: Option<f64>,
    hardy_nn: Option<f64>,
    max_rbf_points: Option<usize>,
    min_rbf_points: Option<usize>,
    newton_tol: Option<f64>,
    newton_max_iterations: Option<u32>,
    binning_level: Option<u8>,
    binning_min_level: Option<u8>,
    max_points_per_cell: Option<usize>,
    max_cells: Option<usize>,
    stencil_width: Option<usize>,
    domain: Option<Domain>,
    trust: Option<f64>,
    max_refinement: Option<u32>,
    duplicates: DuplicatePolicy,
    allow_large: bool,
}

/// `name`'s value in `d`, or `None` when absent or `None`.
fn item<'py>(d: &Bound<'py, PyDict>, name: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    Ok(d.get_item(name)?.filter(|v| !v.is_none()))
}

fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

fn get_f64(d: &Bound<'_, PyDict>, name: &str) -> PyResult<Option<f64>> {
    let Some(v) = item(d, name)? else {
        return Ok(None);
    };
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected a number, got bool"
        )));
    }
    v.extract::<f64>().map(Some).map_err(|_| {
        PyTypeError::new_err(format!("{name}: expected a number, got {}", type_name(&v)))
    })
}

fn get_int<T: TryFrom<i64>>(d: &Bound<'_, PyDict>, name: &str) -> PyResult<Option<T>> {
    let Some(v) = item(d, name)? else {
        return Ok(None);
    };
    if v.is_instance_of::<pyo3::types::PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected an integer, got bool"
        )));
    }
    let i = v.extract::<i64>().map_err(|_| {
        PyTypeError::new_err(format!(
            "{name}: expected an integer, got {}",
            type_name(&v)
        ))
    })?;
    T::try_from(i).map(Some).map_err(|_| {
        PyValueError::new_err(format!(
            "{name} = {i}: out of range (a non-negative integer)"
        ))
    })
}

fn get_bool(d: &Bound<'_, PyDict>, name: &str) -> PyResult<bool> {
    let Some(v) = item(d, name)? else {
        return Ok(false);
    };
    v.extract::<bool>().map_err(|_| {
        PyTypeError::new_err(format!("{name}: expected a bool, got {}", type_name(&v)))
    })
}

fn get_str(d: &Bound<'_, PyDict>, name: &str) -> PyResult<Option<String>> {
    let Some(v) = item(d, name)? else {
        return Ok(None);
    };
    v.extract::<String>()
        .map(Some)
        .map_err(|_| PyTypeError::new_err(format!("{name}: expected a str, got {}", type_name(&v))))
}

impl Kwargs {
    /// Reads `d`; an unknown keyword is a `TypeError` naming `function`.
    fn read(d: Option<&Bound<'_, PyDict>>, function: &str) -> PyResult<Self> {
        let Some(d) = d else {
            return Ok(Self::default());
        };
        for key in d.keys() {
            let k: String = key.extract().unwrap_or_else(|_| format!("{key}"));
            if !PARAM_NAMES.contains(&k.as_str()) {
                return Err(PyTypeError::new_err(format!(
                    "{function}() got an unexpected keyword argument '{k}' (the method's \
                     parameters: {})",
                    PARAM_NAMES.join(", ")
                )));
            }
        }
        let hardy_c = get_f64(d, "hardy_c")?;
        let hardy_nn = get_f64(d, "hardy_nn")?;
        if hardy_c.is_some() && hardy_nn.is_some() {
            return Err(PyValueError::new_err(
                "hardy_c and hardy_nn: give one of the two (a fixed c, or a factor of the \
                 local point spacing)",
            ));
        }
        let domain = match get_str(d, "domain")? {
            None => None,
            Some(s) => Some(match s.to_ascii_lowercase().as_str() {
                "data" => Domain::DataBox,
                "covered" => Domain::CoveredBox,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "domain = {other:?}: expected 'data' or 'covered'"
                    )))
                }
            }),
        };
        let duplicates = match get_str(d, "duplicates")? {
            None => DuplicatePolicy::Average,
            Some(s) => match s.to_ascii_lowercase().as_str() {
                "average" => DuplicatePolicy::Average,
                "first" => DuplicatePolicy::KeepFirst,
                "error" => DuplicatePolicy::Error,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "duplicates = {other:?}: expected 'average', 'first' or 'error'"
                    )))
                }
            },
        };
        Ok(Self {
            paper: get_bool(d, "paper")?,
            alpha: get_f64(d, "alpha")?,
            hardy_c,
            hardy_nn,
            max_rbf_points: get_int(d, "max_rbf_points")?,
            min_rbf_points: get_int(d, "min_rbf_points")?,
            newton_tol: get_f64(d, "newton_tol")?,
            newton_max_iterations: get_int(d, "newton_max_iterations")?,
            binning_level: get_int(d, "binning_level")?,
            binning_min_level: get_int(d, "binning_min_level")?,
            max_points_per_cell: get_int(d, "max_points_per_cell")?,
            max_cells: get_int(d, "max_cells")?,
            stencil_width: get_int(d, "stencil_width")?,
            domain,
            trust: get_f64(d, "trust")?,
            max_refinement: get_int(d, "max_refinement")?,
            duplicates,
            allow_large: get_bool(d, "allow_large")?,
        })
    }

    /// The runaway limits the CLI applies unless `--allow-large` (a dense solve per node
    /// grows as N³; more than 8³-cell stencils are no longer local).
    fn check_limits(&self) -> PyResult<()> {
        if self.allow_large {
            return Ok(());
        }
        let large = "; allow_large=True to go on";
        let err = |m: String| Err(PyValueError::new_err(m));
        if let Some(a) = self.alpha.filter(|a| *a > 4.0) {
            return err(format!(
                "alpha = {a}: spheres of more than 4 node diagonals hold most of the data at \
                 every level{large}"
            ));
        }
        for (name, n) in [
            ("max_rbf_points", self.max_rbf_points),
            ("min_rbf_points", self.min_rbf_points),
        ] {
            if let Some(n) = n.filter(|n| *n > 2000) {
                return err(format!(
                    "{name} = {n}: a dense local solve of more than 2000 points (O(N³) \
                     each){large}"
                ));
            }
        }
        if let Some(w) = self.stencil_width.filter(|w| *w > 8) {
            return err(format!(
                "stencil_width = {w}: stencils of more than 8³ cells are no longer local{large}"
            ));
        }
        Ok(())
    }

    /// The [`Params`]: `Params::default()` (or `Params::paper()` with `paper=True`) with
    /// the keywords given applied; `spacing` (input units) converted with `scale` (unit-cube
    /// lengths per input length).
    fn params(&self, spacing: Option<f64>, scale: f64) -> PyResult<Params> {
        let mut p = if self.paper {
            Params::paper()
        } else {
            Params::default()
        };
        if let Some(v) = self.alpha {
            p.alpha = v;
        }
        if let Some(f) = self.hardy_nn {
            p.hardy_c = HardyConstant::NearestNeighbour(f);
        } else if let Some(c) = self.hardy_c {
            p.hardy_c = HardyConstant::Fixed(c);
        }
        if let Some(v) = self.max_rbf_points {
            p.max_rbf_points = v;
        }
        if let Some(v) = self.min_rbf_points {
            p.min_rbf_points = v;
        }
        if let Some(v) = self.newton_tol {
            p.newton_tol = v;
        }
        if let Some(v) = self.newton_max_iterations {
            if v == 0 {
                return Err(PyValueError::new_err(
                    "newton_max_iterations = 0: at least 1",
                ));
            }
            p.newton_max_iterations = v;
        }
        if let Some(v) = self.binning_level {
            p.binning.level = Some(v);
        }
        if let Some(v) = self.binning_min_level {
            p.binning.min_level = v;
        }
        if let Some(v) = self.max_points_per_cell {
            if v == 0 {
                return Err(PyValueError::new_err("max_points_per_cell = 0: at least 1"));
            }
            p.binning.max_points_per_cell = v;
        }
        if let Some(v) = self.max_cells {
            if v == 0 || v > 1 << 31 {
                return Err(PyValueError::new_err(format!(
                    "max_cells = {v}: from 1 to 2^31"
                )));
            }
            p.binning.max_cells = v;
        }
        if let Some(v) = self.stencil_width {
            p.stencil_width = v;
        }
        if let Some(h) = spacing {
            if !(h.is_finite() && h > 0.0) {
                return Err(PyValueError::new_err(format!(
                    "spacing = {h}: a positive number (in the input's units)"
                )));
            }
            p.spacing = Some(h * scale);
        }
        if let Some(d) = self.domain {
            p.domain = d;
        }
        if let Some(k) = self.trust {
            p.trust = Some(k);
        }
        if let Some(r) = self.max_refinement {
            p.max_refinement = r;
        }
        p.validate()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(p)
    }
}

/// Checks `threads` against the machine (at most 4 per core unless `allow_large`).
fn check_threads(threads: Option<usize>, allow_large: bool) -> PyResult<()> {
    let Some(n) = threads else { return Ok(()) };
    if n == 0 {
        return Err(PyValueError::new_err("threads = 0: at least 1"));
    }
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let soft = THREADS_PER_CORE * cores;
    if n > MAX_THREADS {
        return Err(PyValueError::new_err(format!(
            "threads = {n}: at most {MAX_THREADS}"
        )));
    }
    if n > soft && !allow_large {
        return Err(PyValueError::new_err(format!(
            "threads = {n}: more than {THREADS_PER_CORE} per core ({cores} cores: at most \
             {soft}); allow_large=True to go on"
        )));
    }
    Ok(())
}

/// Runs `f` in a rayon pool of `threads` threads, or in the global pool.
fn with_threads<R: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> R + Send,
) -> Result<R, String> {
    match threads {
        None => Ok(f()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| format!("{n} threads: {e}"))?;
            Ok(pool.install(f))
        }
    }
}

/// How a run ended when it did not return its result.
enum Stop {
    /// A Python exception: Ctrl-C (`KeyboardInterrupt`) or the callback's own.
    Python(PyErr),
    /// The callback returned `False`.
    Cancelled,
}

/// Runs `job` with the GIL released, in a worker thread, handing it progress functions for
/// the contouring and the local fits that call `callback` (with the GIL) and cancel on
/// Ctrl-C, which the calling thread checks every 50 ms. Returns the job's result and how it
/// was stopped, if it was.
fn run_detached<R: Send>(
    py: Python<'_>,
    threads: Option<usize>,
    callback: Option<Py<PyAny>>,
    job: impl FnOnce(&mut ProgressFn<'_>, &mut FitProgressFn<'_>) -> R + Send,
) -> PyResult<(R, Option<Stop>)> {
    let cancel = AtomicBool::new(false);
    let stop: Mutex<Option<Stop>> = Mutex::new(None);
    let set_stop = |s: Stop| {
        if let Ok(mut g) = stop.lock() {
            g.get_or_insert(s);
        }
        cancel.store(true, Ordering::SeqCst);
    };
    let result = py.detach(|| {
        std::thread::scope(|scope| {
            let (tx, rx) = mpsc::channel::<()>();
            let (cancel, set_stop, callback) = (&cancel, &set_stop, &callback);
            let worker = scope.spawn(move || {
                // One report to the callback: `fill` writes its dict.
                let tick = |fill: &dyn Fn(&Bound<'_, PyDict>) -> PyResult<()>| {
                    if cancel.load(Ordering::SeqCst) {
                        return ControlFlow::Break(());
                    }
                    let Some(cb) = &callback else {
                        return ControlFlow::Continue(());
                    };
                    let verdict = Python::attach(|py| -> Result<bool, Stop> {
                        let info = PyDict::new(py);
                        fill(&info).map_err(Stop::Python)?;
                        let r = cb.call1(py, (info,)).map_err(Stop::Python)?;
                        let r = r.bind(py);
                        if r.is_none() {
                            return Ok(true);
                        }
                        r.is_truthy().map_err(Stop::Python)
                    });
                    match verdict {
                        // Ctrl-C may have come while the callback ran.
                        Ok(true) if cancel.load(Ordering::SeqCst) => ControlFlow::Break(()),
                        Ok(true) => ControlFlow::Continue(()),
                        Ok(false) => {
                            set_stop(Stop::Cancelled);
                            ControlFlow::Break(())
                        }
                        Err(s) => {
                            set_stop(s);
                            ControlFlow::Break(())
                        }
                    }
                };
                let mut progress = |p: &Progress| {
                    tick(&|info| {
                        info.set_item("stage", "contouring")?;
                        info.set_item("done", p.stencils_done)?;
                        info.set_item("total", p.stencils_total)?;
                        info.set_item("stencils_done", p.stencils_done)?;
                        info.set_item("stencils_total", p.stencils_total)?;
                        info.set_item("points", p.points)
                    })
                };
                let mut fits = |p: &FitProgress| {
                    tick(&|info| {
                        info.set_item("stage", "local fits")?;
                        info.set_item("done", p.done)?;
                        info.set_item("total", p.total)
                    })
                };
                let r = with_threads(threads, || job(&mut progress, &mut fits));
                let _ = tx.send(());
                r
            });
            while let Err(mpsc::RecvTimeoutError::Timeout) =
                rx.recv_timeout(Duration::from_millis(50))
            {
                if let Err(e) = Python::attach(|py| py.check_signals()) {
                    set_stop(Stop::Python(e));
                }
            }
            worker.join()
        })
    });
    let result = match result {
        Ok(Ok(r)) => r,
        Ok(Err(e)) => return Err(PyRuntimeError::new_err(e)),
        Err(_) => {
            return Err(PyRuntimeError::new_err(
                "internal error: the run panicked (please report it)",
            ))
        }
    };
    let stop = stop.into_inner().ok().flatten();
    Ok((result, stop))
}

/// The Python exception of a stopped run: the callback's or Ctrl-C's, or `Cancelled` with
/// the facade's message. A run that was asked to stop raises even if it got to its end first
/// (a Ctrl-C is never swallowed).
fn stop_error(stop: Stop, message: String) -> PyErr {
    match stop {
        Stop::Python(e) => e,
        Stop::Cancelled => Cancelled::new_err(message),
    }
}

/// Whether a contour error is the caller's fault (a parameter or an isovalue).
fn contour_is_input(e: &ContourError) -> bool {
    matches!(
        e,
        ContourError::InvalidParameter { .. } | ContourError::NonFiniteIsovalue { .. }
    )
}

/// The facade's error as a Python exception: `ValueError` for bad data or parameters,
/// `RuntimeError` for the rest, with the facade's message and its cause chain.
fn error_3d(e: &Error) -> PyErr {
    let msg = message(e);
    match e {
        Error::Data(_) => PyValueError::new_err(msg),
        Error::Contour(c) if contour_is_input(c) => PyValueError::new_err(msg),
        _ => PyRuntimeError::new_err(msg),
    }
}

/// As [`error_3d`] for the plane.
fn error_2d(e: &PlaneError) -> PyErr {
    let msg = message(e);
    match e {
        PlaneError::Data(_) => PyValueError::new_err(msg),
        PlaneError::Contour(IsolineError::Contour(c)) if contour_is_input(c) => {
            PyValueError::new_err(msg)
        }
        _ => PyRuntimeError::new_err(msg),
    }
}

/// `e` and its causes, each once (a cause whose text is already in the message is skipped).
fn message(e: &dyn std::error::Error) -> String {
    let mut msg = e.to_string();
    let mut cur = e.source();
    while let Some(s) = cur {
        let t = s.to_string();
        if !msg.contains(&t) {
            msg.push_str(": ");
            msg.push_str(&t);
        }
        cur = s.source();
    }
    msg
}

/// The rows of `a`, which must have `cols` columns (`name` for the error).
fn rows<const D: usize>(a: &PyReadonlyArray2<'_, f64>, name: &str) -> PyResult<Vec<[f64; D]>> {
    let v = a.as_array();
    if v.ncols() != D {
        return Err(PyValueError::new_err(format!(
            "{name}: expected an array of shape (N, {D}), got shape {:?}",
            v.shape()
        )));
    }
    Ok(v.rows()
        .into_iter()
        .map(|r| std::array::from_fn(|k| r[k]))
        .collect())
}

fn values_of(a: &PyReadonlyArray1<'_, f64>, n: usize) -> PyResult<Vec<f64>> {
    let v = a.as_array();
    if v.len() != n {
        return Err(PyValueError::new_err(format!(
            "values: expected {n} values (one per point), got {}",
            v.len()
        )));
    }
    Ok(v.iter().copied().collect())
}

fn check_isovalues(iso: &[f64]) -> PyResult<()> {
    if iso.is_empty() {
        return Err(PyValueError::new_err("iso: at least one isovalue"));
    }
    if let Some(v) = iso.iter().find(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "iso: {v} is not a finite number"
        )));
    }
    Ok(())
}

/// An (n, D) float64 array from rows.
fn array2<'py, const D: usize>(py: Python<'py>, rows: Vec<[f64; D]>) -> Bound<'py, PyAny> {
    let n = rows.len();
    let flat: Vec<f64> = rows.into_iter().flatten().collect();
    match Array2::from_shape_vec((n, D), flat) {
        Ok(a) => a.into_pyarray(py).into_any(),
        // Unreachable: the length is n × D by construction.
        Err(_) => py.None().into_bound(py),
    }
}

/// The surface of isovalue number `k` as a dict of numpy arrays.
fn surface_dict<'py>(
    py: Python<'py>,
    s: &Surface,
    k: u32,
    iso: f64,
    mesh: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let pts: Vec<_> = s.points_of(k).collect();
    let d = PyDict::new(py);
    d.set_item("iso", iso)?;
    d.set_item(
        "points",
        array2(py, pts.iter().map(|p| p.position.coords.into()).collect()),
    )?;
    d.set_item(
        "normals",
        array2(py, pts.iter().map(|p| p.normal.into()).collect()),
    )?;
    d.set_item(
        "radius",
        pts.iter()
            .map(|p| p.radius)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("values", vec![iso; pts.len()].into_pyarray(py))?;
    if mesh {
        let faces: Vec<u32> = s
            .faces
            .iter()
            .filter(|f| f.iso == k)
            .flat_map(|f| f.vertices)
            .collect();
        let m = faces.len() / 3;
        let arr = Array2::from_shape_vec((m, 3), faces)
            .map_err(|e| PyRuntimeError::new_err(format!("internal error: faces: {e}")))?;
        d.set_item("faces", arr.into_pyarray(py))?;
    }
    Ok(d)
}

/// `_extract(points, values, isovalues, spacing, mesh, threads, progress, params)`: the
/// backend of `isoscatter.extract`. Returns `(surfaces, report_json)`, one dict of arrays per
/// isovalue.
#[pyfunction]
#[pyo3(signature = (points, values, isovalues, spacing=None, mesh=false, threads=None, progress=None, params=None))]
#[allow(clippy::too_many_arguments)]
fn _extract<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    values: PyReadonlyArray1<'py, f64>,
    isovalues: Vec<f64>,
    spacing: Option<f64>,
    mesh: bool,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    params: Option<Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyList>, String)> {
    let kw = Kwargs::read(params.as_ref(), "extract")?;
    kw.check_limits()?;
    check_threads(threads, kw.allow_large)?;
    check_isovalues(&isovalues)?;
    let xyz = rows::<3>(&points, "points")?;
    let vals = values_of(&values, xyz.len())?;
    let positions: Vec<Point3> = xyz.iter().map(|p| Point3::from(*p)).collect();
    let data = ScatteredData::with_policy(positions, vals, kw.duplicates)
        .map_err(|e| PyValueError::new_err(message(&e)))?;
    let norm = Normalization::fit(&data.bounds());
    let p = kw.params(spacing, norm.scale)?;
    if let (Some(h), false) = (p.spacing, kw.allow_large) {
        let e = norm.to_unit(&data.bounds().max).coords;
        let r = p.max_refinement;
        budget::check_spacing([e.x, e.y, e.z], h, r).map_err(|e| {
            PyValueError::new_err(e.message(
                &format!("spacing = {}", spacing.unwrap_or(h)),
                &format!("max_refinement={r}"),
                "allow_large=True",
            ))
        })?;
    }
    let (result, stop) = run_detached(py, threads, progress, |progress, fits| {
        let mut surface = Surface::new();
        let mut options = Options::default();
        options.mesh = mesh;
        options.progress = Some(progress);
        options.fit_progress = Some(fits);
        isoscatter::extract_into(&data, &isovalues, &p, &mut surface, options)
            .map(|report| (surface, report))
    })?;
    let (surface, report) = match (result, stop) {
        (Ok(_), Some(stop)) => return Err(stop_error(stop, "cancelled at the end".into())),
        (Ok(r), None) => r,
        (Err(e), Some(stop)) => return Err(stop_error(stop, message(&e))),
        (Err(e), None) => return Err(error_3d(&e)),
    };
    let json = serde_json::to_string(&report)
        .map_err(|e| PyRuntimeError::new_err(format!("the report as JSON: {e}")))?;
    let out = PyList::empty(py);
    for (k, iso) in isovalues.iter().enumerate() {
        out.append(surface_dict(py, &surface, k as u32, *iso, mesh)?)?;
    }
    Ok((out, json))
}

/// `_extract_isolines(points, values, isovalues, spacing, threads, progress, params)`: the
/// backend of `isoscatter.extract_isolines`. Returns `(isolines, report_json)`, one dict per
/// isovalue: `points` and `normals` (K, 2), `values` (K,), `polylines` (a list of index
/// arrays into this isovalue's points) and `closed` (a list of bools).
#[pyfunction]
#[pyo3(signature = (points, values, isovalues, spacing=None, threads=None, progress=None, params=None))]
#[allow(clippy::too_many_arguments)]
fn _extract_isolines<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    values: PyReadonlyArray1<'py, f64>,
    isovalues: Vec<f64>,
    spacing: Option<f64>,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
    params: Option<Bound<'py, PyDict>>,
) -> PyResult<(Bound<'py, PyList>, String)> {
    let kw = Kwargs::read(params.as_ref(), "extract_isolines")?;
    kw.check_limits()?;
    check_threads(threads, kw.allow_large)?;
    check_isovalues(&isovalues)?;
    let xy = rows::<2>(&points, "points")?;
    let vals = values_of(&values, xy.len())?;
    let positions: Vec<Point2> = xy.iter().map(|p| Point2::from(*p)).collect();
    let data = ScatteredData2::with_policy(positions, vals, kw.duplicates)
        .map_err(|e| PyValueError::new_err(message(&e)))?;
    let norm = isoscatter::plane::Normalization2::fit(&data.bounds());
    let p = kw.params(spacing, norm.scale)?;
    if let (Some(h), false) = (p.spacing, kw.allow_large) {
        budget::check_spacing_2d([1.0, 1.0], h).map_err(|e| {
            PyValueError::new_err(e.message(
                &format!("spacing = {}", spacing.unwrap_or(h)),
                "",
                "allow_large=True",
            ))
        })?;
    }
    let (result, stop) = run_detached(py, threads, progress, |progress, _fits| {
        let mut options = Options2::default();
        options.progress = Some(progress);
        isoscatter::plane::extract_isolines_with(&data, &isovalues, &p, options)
    })?;
    let (lines, report) = match (result, stop) {
        (Ok(_), Some(stop)) => return Err(stop_error(stop, "cancelled at the end".into())),
        (Ok(r), None) => r,
        (Err(e), Some(stop)) => return Err(stop_error(stop, message(&e))),
        (Err(e), None) => return Err(error_2d(&e)),
    };
    let json = serde_json::to_string(&report)
        .map_err(|e| PyRuntimeError::new_err(format!("the report as JSON: {e}")))?;
    // Each point's index among the points of its own isovalue.
    let mut count = vec![0u32; isovalues.len()];
    let local: Vec<u32> = lines
        .points
        .iter()
        .map(|p| {
            let c = &mut count[p.iso as usize];
            *c += 1;
            *c - 1
        })
        .collect();
    let out = PyList::empty(py);
    for (k, iso) in isovalues.iter().enumerate() {
        let k = k as u32;
        let pts: Vec<_> = lines.points.iter().filter(|p| p.iso == k).collect();
        let d = PyDict::new(py);
        d.set_item("iso", *iso)?;
        d.set_item(
            "points",
            array2(py, pts.iter().map(|p| p.position.coords.into()).collect()),
        )?;
        d.set_item(
            "normals",
            array2(py, pts.iter().map(|p| p.normal.into()).collect()),
        )?;
        d.set_item("values", vec![*iso; pts.len()].into_pyarray(py))?;
        let polylines = PyList::empty(py);
        let closed = PyList::empty(py);
        for l in lines.polylines.iter().filter(|l| l.iso == k) {
            let idx: Vec<u32> = l.points.iter().map(|&i| local[i as usize]).collect();
            polylines.append(idx.into_pyarray(py))?;
            closed.append(l.closed)?;
        }
        d.set_item("polylines", polylines)?;
        d.set_item("closed", closed)?;
        out.append(d)?;
    }
    Ok((out, json))
}

/// The extension module `isoscatter._isoscatter`.
#[pymodule]
fn _isoscatter(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_extract, m)?)?;
    m.add_function(wrap_pyfunction!(_extract_isolines, m)?)?;
    m.add("Cancelled", m.py().get_type::<Cancelled>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("PARAM_NAMES", PARAM_NAMES.to_vec())?;
    Ok(())
}
