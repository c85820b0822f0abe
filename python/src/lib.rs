//! `platoon._platoon`: the Rust core seen from Python. The Python package
//! (`python/platoon/__init__.py`) re-exports these names and adds pandas helpers and
//! the Gymnasium environment.
//!
//! Every error of the core becomes a Python exception carrying the CLI's message
//! (file, line or field, what is allowed); no panic crosses into Python (PyO3 turns
//! one into `PanicException`, and the core does not panic on any input).

mod convert;
mod env;
mod owned;
mod sim;

use numpy::PyArray1;
use platoon::Error;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};
use std::sync::Arc;

pyo3::create_exception!(
    _platoon,
    WorldError,
    PyValueError,
    "A world (file or text) that cannot be loaded: the message names the file, the line or field, what was wrong and what is allowed. Attributes: file (str or None), line and column (int, from 1, or None: for syntax and schema errors), field (str or None: the field, as a path into the file, for a value out of range), message (what was wrong and what is allowed, without the location)."
);
pyo3::create_exception!(
    _platoon,
    SimulationError,
    PyRuntimeError,
    "The simulation could not continue (the message says when and why)."
);
pyo3::create_exception!(
    _platoon,
    CommandError,
    PyValueError,
    "A command for Simulation.set_commands was refused (unknown robot, wrong kind, not finite)."
);

pyo3::create_exception!(
    _platoon,
    OutputError,
    PyOSError,
    "An output could not be written (Result.write): an OSError whose filename is the path and whose message says why."
);

/// A write error as [`OutputError`] (errno, message, path), without the CLI's flag names.
fn out_err(e: Error) -> PyErr {
    match e {
        Error::Write { path, source } => {
            let msg = format!("{}: cannot write: {source}", path.display());
            OutputError::new_err((source.raw_os_error().unwrap_or(0), msg, path.display().to_string()))
        }
        Error::Invalid { path, msg, .. } => {
            let text = format!("{}: {msg}", path.display());
            OutputError::new_err((0, text, path.display().to_string()))
        }
        e => py_err(e),
    }
}

pub(crate) fn py_err(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::Simulation { .. } => SimulationError::new_err(msg),
        Error::Command(_) => CommandError::new_err(msg),
        Error::Write { .. } => PyOSError::new_err(msg),
        e => world_error(&e, msg),
    }
}

/// The attributes of a WorldError: file, line, column, field, message.
type WorldErrorParts = (Option<String>, Option<usize>, Option<usize>, Option<String>, String);

fn world_error_parts(e: &Error, msg: String) -> WorldErrorParts {
    let file = |p: &Path| Some(p.display().to_string());
    match e {
        Error::Parse { path, line, col, msg } => (file(path), Some(*line), Some(*col), None, msg.clone()),
        Error::Invalid { path, field, msg } => (file(path), None, None, Some(field.clone()), msg.clone()),
        Error::Read { path, source } => (file(path), None, None, None, format!("cannot read: {source}")),
        Error::NotExcited { path, .. } => (file(path), None, None, None, msg),
        _ => (None, None, None, None, msg),
    }
}

/// A WorldError whose `str` is the CLI's message, with its parts as attributes.
fn world_error(e: &Error, msg: String) -> PyErr {
    let parts = world_error_parts(e, msg.clone());
    Python::attach(|py| {
        let err = WorldError::new_err(msg);
        let v = err.value(py);
        let (file, line, column, field, message) = parts;
        let set = || -> PyResult<()> {
            v.setattr("file", file)?;
            v.setattr("line", line)?;
            v.setattr("column", column)?;
            v.setattr("field", field)?;
            v.setattr("message", message)?;
            Ok(())
        };
        match set() {
            Ok(()) => err,
            Err(e) => e,
        }
    })
}

/// A WorldError for a text that is not a world at all.
fn not_a_world(msg: &str) -> PyErr {
    let e = Error::Invalid {
        path: PathBuf::from("<string>"),
        field: String::new(),
        msg: msg.to_string(),
    };
    let full = format!("<string>: {msg}");
    let mut err = world_error(&e, full);
    Python::attach(|py| {
        if let Err(e) = err.value(py).setattr("field", py.None()) {
            err = e;
        }
    });
    err
}

/// Where a world came from, to load it again with another seed.
#[derive(Clone, Debug)]
pub(crate) enum Origin {
    File(PathBuf),
    /// RON text, and the path that names it and resolves its relative files
    /// (`<string>`: the working directory).
    Text(String, PathBuf),
}

/// A validated world, ready to run (immutable).
#[pyclass(module = "platoon._platoon", name = "World", frozen)]
pub(crate) struct PyWorld {
    pub(crate) inner: Arc<platoon::World>,
    pub(crate) origin: Origin,
}

/// `origin` loaded with `seed` (None: the file's), checked against the paper's
/// conditions when `checked`, and with the barrier filter when `filter`.
pub(crate) fn load_core(
    origin: &Origin,
    seed: Option<u64>,
    checked: bool,
    filter: bool,
) -> platoon::Result<platoon::World> {
    let options = platoon::LoadOptions::new().seed(seed).check(checked);
    let mut w = match origin {
        Origin::File(p) => options.load(p),
        Origin::Text(t, p) => options.parse(t, p),
    }?;
    if filter && w.barrier.is_none() {
        w = platoon::world::with_safety_filter(&w)?;
    }
    Ok(w)
}

fn load(origin: &Origin, seed: Option<u64>, checked: bool) -> PyResult<platoon::World> {
    load_core(origin, seed, checked, false).map_err(py_err)
}

/// What `World.__reduce__` hands `_restore_world`: RON text, its path, seed, filter.
type RestoreArgs = (String, PathBuf, u64, bool);

/// A World again from what `World.__reduce__` gave (pickle, copy).
#[pyfunction]
fn _restore_world(text: String, path: PathBuf, seed: u64, safety_filter: bool) -> PyResult<PyWorld> {
    let origin = Origin::Text(text, path);
    let inner = load_core(&origin, Some(seed), true, safety_filter).map_err(py_err)?;
    Ok(PyWorld {
        inner: Arc::new(inner),
        origin,
    })
}

/// Action bounds per robot from the world's vehicle: (low, high) of one row of the
/// command kind, or None when the plant leaves them to the caller (single-integrator
/// velocities).
pub(crate) fn action_bounds(w: &platoon::World, kind: &str) -> PyResult<Option<(Vec<f64>, Vec<f64>)>> {
    use platoon::world::Plant;
    let refuse = |what: &str| {
        Err(PyValueError::new_err(format!(
            "action {kind:?} is not for {what}; {}",
            match &w.plant {
                Plant::SingleIntegrator => "single integrators take \"velocity\"",
                Plant::Pool(_) => "pool vessels take \"velocity\", \"surge_yaw_rate\" or \"wrench\"",
                Plant::Tank(_) =>
                    "tank vehicles take \"velocity\", \"surge_yaw_rate\", \"wrench\" or \"body_velocity\"",
            }
        )))
    };
    let sym = |v: &[f64]| (v.iter().map(|x| -x).collect::<Vec<_>>(), v.to_vec());
    match (&w.plant, kind) {
        (_, k) if !["velocity", "surge_yaw_rate", "wrench", "body_velocity"].contains(&k) => {
            Err(PyValueError::new_err(format!(
                "action {kind:?}: one of \"velocity\", \"surge_yaw_rate\", \"wrench\", \"body_velocity\""
            )))
        }
        (Plant::SingleIntegrator, "velocity") => Ok(None),
        (Plant::SingleIntegrator, _) => refuse("single integrators"),
        (Plant::Pool(p), k) => {
            let v = &p.vessel.file;
            let (g, th) = (&v.tracker, &v.thrusters);
            let reverse = th.min_thrust < 0.0;
            match k {
                "velocity" => Ok(Some(sym(&vec![g.max_surge; w.dim]))),
                "surge_yaw_rate" => Ok(Some((
                    vec![if reverse { -g.max_surge } else { 0.0 }, -g.max_yaw_rate],
                    vec![g.max_surge, g.max_yaw_rate],
                ))),
                // τ₁ = T_L + T_R, τ₂ = (T_R − T_L)·b, each T within [min, max]
                "wrench" => {
                    let m = (th.max_thrust - th.min_thrust) * th.lateral_offset;
                    Ok(Some((vec![2.0 * th.min_thrust, -m], vec![2.0 * th.max_thrust, m])))
                }
                _ => refuse("pool vessels"),
            }
        }
        (Plant::Tank(t), k) => {
            let v = &t.vehicle;
            let g = &v.file.tracker;
            // the tracker's caps within what the thrusters hold steady, as the plant uses them
            let within = |cap: f64, steady: f64| if steady > 0.0 { cap.min(steady) } else { cap };
            let speed = within(g.max_speed, v.max_steady_surge());
            let yaw = within(g.max_yaw_rate, v.max_steady_yaw_rate());
            match k {
                "velocity" => Ok(Some(sym(&vec![speed; w.dim]))),
                "surge_yaw_rate" => Ok(Some(sym(&[speed, yaw]))),
                "body_velocity" => Ok(Some(sym(&[speed, speed, speed, yaw]))),
                // surge force τ₁ and yaw moment τ₆ (N, N·m): each thruster's share at
                // its forward or reverse limit, whichever adds
                "wrench" => {
                    let (fwd, rev) = (v.file.limits.max_forward, v.file.limits.max_reverse);
                    let (mut lo, mut hi) = ([0.0; 2], [0.0; 2]);
                    for col in &v.config {
                        for (j, &row) in [0usize, 5].iter().enumerate() {
                            let (a, b) = (col[row] * fwd, -col[row] * rev);
                            hi[j] += a.max(b);
                            lo[j] += a.min(b);
                        }
                    }
                    Ok(Some((lo.to_vec(), hi.to_vec())))
                }
                _ => unreachable!("kinds checked above"),
            }
        }
    }
}

#[pymethods]
impl PyWorld {
    /// The world's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    /// Number of robots.
    #[getter]
    fn robots(&self) -> usize {
        self.inner.len()
    }
    /// Dimension of the space (2 or 3).
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim
    }
    /// The seed the world was loaded with.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }
    /// End time (s).
    #[getter]
    fn t_end(&self) -> f64 {
        self.inner.time.t_end
    }
    /// "single_integrator", "pool" or "tank".
    #[getter]
    fn plant(&self) -> &'static str {
        match self.inner.plant {
            platoon::world::Plant::SingleIntegrator => "single_integrator",
            platoon::world::Plant::Pool(_) => "pool",
            platoon::world::Plant::Tank(_) => "tank",
        }
    }
    /// The bounds of one robot's command of `kind` ("velocity", "surge_yaw_rate",
    /// "wrench" or, for tank vehicles, "body_velocity") from the world's vehicle, as
    /// (low, high) lists: pool vessels' tracker caps and motor limits, tank vehicles'
    /// tracker caps within what their thrusters hold steady and the thrusters' limits
    /// (wrench: surge force τ₁ N, yaw moment N·m). None for single-integrator
    /// velocities (they have no vehicle). Raises ValueError for a kind the plant
    /// does not take.
    fn action_bounds(&self, kind: &str) -> PyResult<Option<(Vec<f64>, Vec<f64>)>> {
        action_bounds(&self.inner, kind)
    }
    /// Pickling (and copy.deepcopy) rebuilds the world from its RON text: the text
    /// it was read from (for a file, the file's text with its path, so relative files
    /// still resolve), its seed and its safety filter.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, RestoreArgs)> {
        let (text, path) = match &self.origin {
            Origin::Text(t, p) => (t.clone(), p.clone()),
            Origin::File(p) => (
                platoon::config::read_text(p).map_err(py_err)?,
                std::path::absolute(p).unwrap_or_else(|_| p.clone()),
            ),
        };
        let f = py.import("platoon._platoon")?.getattr("_restore_world")?;
        Ok((f, (text, path, self.inner.seed, self.inner.barrier.is_some())))
    }
    /// Safety radius r and sensing radius R of the repulsion on ω.
    #[getter]
    fn radii(&self) -> (f64, f64) {
        (self.inner.safety_radius, self.inner.sensing_radius)
    }
    /// Hull margin that counts as a touch (m), or None without hulls.
    #[getter]
    fn contact_margin(&self) -> Option<f64> {
        self.inner.safety.as_ref().map(|s| s.margin)
    }
    /// The file it was read from ("<string>" for text).
    #[getter]
    fn source(&self) -> String {
        self.inner.source.display().to_string()
    }
    /// The world with the start resolved, as RON (what `world.ron` holds).
    fn to_ron(&self) -> String {
        platoon::world::to_ron(&self.inner.resolved_file)
    }
    /// The same world loaded again with another seed (a barrier filter switched on by
    /// `with_safety_filter` stays on).
    #[pyo3(signature = (seed=None))]
    fn with_seed(&self, seed: Option<u64>) -> PyResult<PyWorld> {
        let w = load_core(&self.origin, seed, true, self.inner.barrier.is_some()).map_err(py_err)?;
        Ok(PyWorld {
            inner: Arc::new(w),
            origin: self.origin.clone(),
        })
    }
    /// The same world with the default barrier safety filter (`safety_filter:
    /// Barrier()`, docs/model.md): every velocity command, the built-in guidance's or
    /// one given with `Simulation.set_commands(..., kind="velocity")`, is filtered so
    /// that hulls keep apart; a shield for a learning controller.
    fn with_safety_filter(&self) -> PyResult<PyWorld> {
        Ok(PyWorld {
            inner: Arc::new(platoon::world::with_safety_filter(&self.inner).map_err(py_err)?),
            origin: self.origin.clone(),
        })
    }
    /// Vehicle physics steps per guidance tick (pool and tank worlds), or None for
    /// single integrators (their ODE takes the steps it needs).
    #[getter]
    fn physics_steps_per_tick(&self) -> Option<usize> {
        self.inner.plant.rates().map(|r| r.guidance_every)
    }
    /// Whether the world has a barrier safety filter.
    #[getter]
    fn safety_filter(&self) -> bool {
        self.inner.barrier.is_some()
    }
    fn __repr__(&self) -> String {
        format!(
            "World(name={:?}, robots={}, dim={}, plant={:?}, seed={}, t_end={})",
            self.name(),
            self.robots(),
            self.dim(),
            self.plant(),
            self.seed(),
            self.t_end()
        )
    }
}

/// Load a world from a file path, or from RON text (anything that starts with
/// `World(` after comments and blanks), and require the paper's conditions, as
/// `platoon run` does. Relative paths inside text resolve against the working
/// directory. Raises WorldError.
#[pyfunction]
#[pyo3(signature = (source, seed=None))]
fn load_world(source: &str, seed: Option<u64>) -> PyResult<PyWorld> {
    let origin = origin_of(source)?;
    Ok(PyWorld {
        inner: Arc::new(load(&origin, seed, true)?),
        origin,
    })
}

fn origin_of(source: &str) -> PyResult<Origin> {
    let body: String = source
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    if body.starts_with("World(") || body.starts_with("#![") {
        Ok(Origin::Text(source.to_string(), PathBuf::from("<string>")))
    } else if source.contains('\n') || source.len() > 4096 {
        Err(not_a_world(
            "not a world: RON text must start with `World(` (after comments)",
        ))
    } else {
        Ok(Origin::File(PathBuf::from(source)))
    }
}

/// Check a world like `platoon check`: conditions C1–C5 and what the world implies.
/// Returns a dict with `valid` (bool), `text` (the report) and `assessment` (as
/// `platoon check --json` prints it). A world that cannot be loaded raises WorldError.
#[pyfunction]
#[pyo3(signature = (world, seed=None))]
fn check<'py>(py: Python<'py>, world: &Bound<'py, PyAny>, seed: Option<u64>) -> PyResult<Bound<'py, PyDict>> {
    let w = match world.cast::<PyWorld>() {
        Ok(w) => w.get().inner.clone(),
        Err(_) => {
            let s: String = world.extract()?;
            Arc::new(load(&origin_of(&s)?, seed, false)?)
        }
    };
    let a = platoon::assess(&w);
    let d = PyDict::new(py);
    d.set_item("valid", a.ok())?;
    d.set_item("text", platoon::output::check_text(&w, &a))?;
    d.set_item("assessment", convert::to_py(py, &a)?)?;
    Ok(d)
}

/// A finished run: the summary (the keys of summary.json), the trajectory and
/// contacts as columns, the report text, and `write(dir)` for a run directory.
#[pyclass(module = "platoon._platoon", name = "Result", frozen)]
pub(crate) struct PyResult_ {
    world: Arc<platoon::World>,
    run: platoon::Run,
    summary: platoon::output::Summary,
}

pub(crate) fn finished(world: Arc<platoon::World>, run: platoon::Run) -> PyResult_ {
    let m = platoon::evaluate(
        &run.trajectory,
        &world.metrics,
        world.safety_radius,
        world.sensing_radius,
    );
    let summary = platoon::output::summary(&world, &run, m);
    PyResult_ { world, run, summary }
}

/// A float column.
fn fcol<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, v).into_any()
}
/// An int64 column.
fn icol<'py>(py: Python<'py>, v: Vec<i64>) -> Bound<'py, PyAny> {
    PyArray1::from_vec(py, v).into_any()
}

/// The trajectory as the columns of trajectory.csv (docs/outputs.md), straight from
/// the recorded samples: `robot`, `alive` and `saturated` int64, the others float64.
fn trajectory_columns<'py>(py: Python<'py>, tr: &platoon::Trajectory) -> PyResult<Bound<'py, PyDict>> {
    let (n, d) = (tr.robots, tr.dim);
    let rows = tr.samples.len();
    let d_out = PyDict::new(py);
    let t: Vec<f64> = tr.times.iter().flat_map(|&t| std::iter::repeat_n(t, n)).collect();
    d_out.set_item("t", fcol(py, t))?;
    d_out.set_item(
        "robot",
        icol(py, (0..rows).map(|k| (k % n.max(1)) as i64 + 1).collect()),
    )?;
    d_out.set_item(
        "alive",
        icol(py, tr.samples.iter().map(|s| i64::from(s.alive)).collect()),
    )?;
    let axes = ["x", "y", "z"];
    for (j, a) in axes[..d].iter().enumerate() {
        d_out.set_item(*a, fcol(py, tr.samples.iter().map(|s| s.x[j]).collect()))?;
    }
    d_out.set_item("omega", fcol(py, tr.samples.iter().map(|s| s.omega).collect()))?;
    d_out.set_item("omega_hat", fcol(py, tr.samples.iter().map(|s| s.omega_hat).collect()))?;
    for (j, a) in axes[..d].iter().enumerate() {
        d_out.set_item(
            format!("phi_{a}"),
            fcol(py, tr.samples.iter().map(|s| s.phi[j]).collect()),
        )?;
    }
    d_out.set_item("omega_dot", fcol(py, tr.samples.iter().map(|s| s.omega_dot).collect()))?;
    if !tr.vessels.is_empty() {
        type Get = fn(&platoon::sim::VesselSample) -> f64;
        let cols: [(&str, Get); 8] = [
            ("heading", |v| v.heading),
            ("surge", |v| v.surge),
            ("sway", |v| v.sway),
            ("yaw_rate", |v| v.yaw_rate),
            ("tau1", |v| v.tau1),
            ("tau2", |v| v.tau2),
            ("thrust_left", |v| v.thrust_left),
            ("thrust_right", |v| v.thrust_right),
        ];
        for (name, get) in cols {
            d_out.set_item(name, fcol(py, tr.vessels.iter().map(get).collect()))?;
        }
    }
    if !tr.vehicles.is_empty() {
        // attitude and body velocities: the first nine of trajectory.csv's tank columns
        let names = platoon::output::TANK_COLUMNS.trim_start_matches(',').split(',').take(9);
        for (j, name) in names.enumerate() {
            let col = tr
                .vehicles
                .iter()
                .map(|v| if j < 3 { v.attitude[j] } else { v.nu[j - 3] })
                .collect();
            d_out.set_item(name, fcol(py, col))?;
        }
        d_out.set_item(
            "thrust_total",
            fcol(py, tr.vehicles.iter().map(|v| v.thrust_total).collect()),
        )?;
        d_out.set_item(
            "saturated",
            icol(py, tr.vehicles.iter().map(|v| i64::from(v.saturated)).collect()),
        )?;
    }
    Ok(d_out)
}

/// Hull contacts as the columns of contacts.csv: `kind` a list of str, `a`, `b` int64,
/// the others float64 (`end` NaN for a contact still on at the end).
fn contact_columns<'py>(py: Python<'py>, sf: &platoon::safety::SafetyReport) -> PyResult<Bound<'py, PyDict>> {
    let c = &sf.contacts;
    let d = PyDict::new(py);
    d.set_item("kind", PyList::new(py, c.iter().map(|c| c.kind))?)?;
    d.set_item("a", icol(py, c.iter().map(|c| c.a as i64).collect()))?;
    d.set_item("b", icol(py, c.iter().map(|c| c.b as i64).collect()))?;
    d.set_item("start", fcol(py, c.iter().map(|c| c.start).collect()))?;
    d.set_item("end", fcol(py, c.iter().map(|c| c.end.unwrap_or(f64::NAN)).collect()))?;
    d.set_item(
        "min_clearance_m",
        fcol(py, c.iter().map(|c| c.min_clearance_m).collect()),
    )?;
    for (j, a) in ["x", "y", "z"].iter().enumerate() {
        d.set_item(format!("{a}_a"), fcol(py, c.iter().map(|c| c.position_a[j]).collect()))?;
    }
    for (j, a) in ["x", "y", "z"].iter().enumerate() {
        d.set_item(format!("{a}_b"), fcol(py, c.iter().map(|c| c.position_b[j]).collect()))?;
    }
    d.set_item(
        "max_penetration_m",
        fcol(py, c.iter().map(|c| c.max_penetration_m).collect()),
    )?;
    d.set_item(
        "impact_speed_m_s",
        fcol(py, c.iter().map(|c| c.impact_speed_m_s).collect()),
    )?;
    Ok(d)
}

#[pymethods]
impl PyResult_ {
    /// The summary as a dict: the same keys and values as summary.json.
    #[getter]
    fn summary(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        convert::to_py(py, &self.summary)
    }
    /// The trajectory as a dict of columns (the columns of trajectory.csv: `robot`,
    /// `alive` and, for tank runs, `saturated` int64; the others float64).
    #[getter]
    fn trajectory<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        trajectory_columns(py, &self.run.trajectory)
    }
    /// Hull contacts and near misses as a dict of columns (those of contacts.csv), or
    /// None when the world has no hulls.
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.run.safety.as_ref().map(|s| contact_columns(py, s)).transpose()
    }
    /// The trajectory (or `what="contacts"`) as a pandas DataFrame (needs pandas).
    #[pyo3(signature = (what="trajectory"))]
    fn to_pandas<'py>(&self, py: Python<'py>, what: &str) -> PyResult<Bound<'py, PyAny>> {
        let cols = match what {
            "trajectory" => Some(self.trajectory(py)?),
            "contacts" => self.contacts(py)?,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "what={what:?}: \"trajectory\" or \"contacts\""
                )))
            }
        };
        let pd = py.import("pandas")?;
        match cols {
            Some(c) => pd.call_method1("DataFrame", (c,)),
            None => pd.call_method0("DataFrame"),
        }
    }
    /// The report `platoon run` prints.
    fn report(&self) -> String {
        platoon::output::text(&self.world, &self.summary)
    }
    /// Write the run directory (`trajectory.csv`, `contacts.csv`, `summary.json`,
    /// `world.ron`), whole or not at all, as `platoon run --out DIR` does.
    fn write(&self, dir: PathBuf) -> PyResult<()> {
        platoon::output::write_outputs(&dir, &self.world, &self.run.trajectory, &self.summary).map_err(out_err)
    }
    fn __repr__(&self) -> String {
        format!(
            "Result(world={:?}, samples={}, platoon={})",
            self.world.name,
            self.run.trajectory.times.len(),
            self.summary.metrics.platoon
        )
    }
}

/// Run a world to the end (the GIL is released meanwhile). Takes a World, or a path
/// or RON text as `load_world` does.
#[pyfunction]
#[pyo3(signature = (world, seed=None))]
fn run(py: Python<'_>, world: &Bound<'_, PyAny>, seed: Option<u64>) -> PyResult<PyResult_> {
    let w = world_arg(world, seed)?;
    let w2 = w.clone();
    let r = py.detach(move || platoon::run(&w2, &mut |_| {})).map_err(py_err)?;
    Ok(finished(w, r))
}

pub(crate) fn world_arg(world: &Bound<'_, PyAny>, seed: Option<u64>) -> PyResult<Arc<platoon::World>> {
    match world.cast::<PyWorld>() {
        Ok(w) => {
            let w = w.get();
            match seed {
                Some(_) => Ok(Arc::new(load(&w.origin, seed, true)?)),
                None => Ok(w.inner.clone()),
            }
        }
        Err(_) => {
            let s: String = world.extract()?;
            Ok(Arc::new(load(&origin_of(&s)?, seed, true)?))
        }
    }
}

// Simulation: python/src/sim.rs; the environments' core: python/src/env.rs

/// Set the largest input file platoon reads, in MiB (default 1024; the command line's
/// `--max-input-mb`). Inputs must be regular files; devices and FIFOs are refused.
#[pyfunction]
fn set_max_input_mb(mb: u64) {
    platoon::config::set_max_input_mb(mb);
}

/// The seed of episode k after a reset with seed `base` (episode 0: `base`): what an
/// environment reset without a seed loads its world with.
#[pyfunction]
fn episode_seed(base: u64, k: u64) -> u64 {
    env::episode_seed(base, k)
}

/// The Rust core of the `platoon` package.
#[pymodule]
fn _platoon(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyWorld>()?;
    m.add_class::<PyResult_>()?;
    m.add_class::<sim::PySimulation>()?;
    m.add_class::<env::PyEnv>()?;
    m.add_class::<env::PyVecEnv>()?;
    m.add_function(wrap_pyfunction!(_restore_world, m)?)?;
    m.add_function(wrap_pyfunction!(episode_seed, m)?)?;
    m.add("OBS_FEATURES", env::OBS_FEATURES)?;
    let we = m.py().get_type::<WorldError>();
    for a in ["file", "line", "column", "field", "message"] {
        we.setattr(a, m.py().None())?;
    }
    m.add_function(wrap_pyfunction!(load_world, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add("WorldError", m.py().get_type::<WorldError>())?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add("CommandError", m.py().get_type::<CommandError>())?;
    m.add("OutputError", m.py().get_type::<OutputError>())?;
    m.add_function(wrap_pyfunction!(set_max_input_mb, m)?)?;
    Ok(())
}
