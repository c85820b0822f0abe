//! `platoon._platoon`: the Rust core seen from Python. The Python package
//! (`python/platoon/__init__.py`) re-exports these names and adds pandas helpers and
//! the Gymnasium environment.
//!
//! Every error of the core becomes a Python exception carrying the CLI's message
//! (file, line or field, what is allowed); no panic crosses into Python (PyO3 turns
//! one into `PanicException`, and the core does not panic on any input).

use numpy::{PyArray1, PyArrayMethods};
use platoon::{Command, Error};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};
use std::sync::Arc;

pyo3::create_exception!(
    _platoon,
    WorldError,
    PyValueError,
    "A world (file or text) that cannot be loaded: the message names the file, the line or field, what was wrong and what is allowed."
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

fn py_err(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::Simulation { .. } => SimulationError::new_err(msg),
        Error::Command(_) => CommandError::new_err(msg),
        Error::Write { .. } => PyOSError::new_err(msg),
        _ => WorldError::new_err(msg),
    }
}

/// Where a world came from, to load it again with another seed.
#[derive(Clone)]
enum Origin {
    File(PathBuf),
    Text(String),
}

/// A validated world, ready to run (immutable).
#[pyclass(module = "platoon._platoon", name = "World", frozen)]
struct PyWorld {
    inner: Arc<platoon::World>,
    origin: Origin,
}

fn load(origin: &Origin, seed: Option<u64>, checked: bool) -> PyResult<platoon::World> {
    let w = match origin {
        Origin::File(p) => platoon::load_unchecked(p, seed),
        Origin::Text(t) => platoon::parse_unchecked(t, Path::new("<string>"), seed),
    }
    .map_err(py_err)?;
    if checked {
        platoon::assess(&w).require().map_err(py_err)?;
    }
    Ok(w)
}

#[pymethods]
impl PyWorld {
    /// The world's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.file.name.clone()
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
    /// "single_integrator" or "pool".
    #[getter]
    fn plant(&self) -> &'static str {
        match self.inner.plant {
            platoon::world::Plant::SingleIntegrator => "single_integrator",
            platoon::world::Plant::Pool(_) => "pool",
            #[allow(unreachable_patterns)]
            _ => "other",
        }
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
        platoon::world::to_ron(&self.inner.file)
    }
    /// The same world loaded again with another seed (a barrier filter switched on by
    /// `with_safety_filter` stays on).
    #[pyo3(signature = (seed=None))]
    fn with_seed(&self, seed: Option<u64>) -> PyResult<PyWorld> {
        let mut w = load(&self.origin, seed, true)?;
        if self.inner.barrier.is_some() && w.barrier.is_none() {
            w = platoon::world::with_safety_filter(&w).map_err(py_err)?;
        }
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
        Ok(Origin::Text(source.to_string()))
    } else if source.contains('\n') || source.len() > 4096 {
        Err(WorldError::new_err(
            "<string>: not a world: RON text must start with `World(` (after comments)",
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
    let json = serde_json::to_string(&a).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    d.set_item("assessment", py.import("json")?.call_method1("loads", (json,))?)?;
    Ok(d)
}

/// A finished run: the summary (the keys of summary.json), the trajectory and
/// contacts as columns, the report text, and `write(dir)` for a run directory.
#[pyclass(module = "platoon._platoon", name = "Result", frozen)]
struct PyResult_ {
    world: Arc<platoon::World>,
    run: platoon::Run,
    summary: platoon::output::Summary,
}

fn finished(world: Arc<platoon::World>, run: platoon::Run) -> PyResult_ {
    let m = platoon::evaluate(
        &run.trajectory,
        &world.metrics,
        world.safety_radius,
        world.sensing_radius,
    );
    let summary = platoon::output::summary(&world, &run, m);
    PyResult_ { world, run, summary }
}

/// Integer columns of the output files (docs/outputs.md); every other number is float64.
const INT_COLUMNS: [&str; 5] = ["robot", "alive", "saturated", "a", "b"];
/// Text columns.
const STR_COLUMNS: [&str; 1] = ["kind"];

/// CSV text as columns, typed as docs/outputs.md says: int64, float64 (empty: NaN),
/// or lists of str.
fn columns<'py>(py: Python<'py>, csv: &str) -> PyResult<Bound<'py, PyDict>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let mut cols: Vec<Vec<&str>> = vec![Vec::new(); header.len()];
    for l in lines {
        for (c, v) in cols.iter_mut().zip(l.split(',')) {
            c.push(v);
        }
    }
    let d = PyDict::new(py);
    for (name, c) in header.iter().zip(cols) {
        if INT_COLUMNS.contains(name) {
            let ints: Option<Vec<i64>> = c.iter().map(|v| v.parse::<i64>().ok()).collect();
            if let Some(v) = ints {
                d.set_item(*name, PyArray1::from_vec(py, v))?;
                continue;
            }
        }
        if STR_COLUMNS.contains(name) {
            d.set_item(*name, PyList::new(py, c)?)?;
            continue;
        }
        // an empty field is "none": NaN, as pandas reads it
        let v: Vec<f64> = c.iter().map(|v| v.parse::<f64>().unwrap_or(f64::NAN)).collect();
        d.set_item(*name, PyArray1::from_vec(py, v))?;
    }
    Ok(d)
}

#[pymethods]
impl PyResult_ {
    /// The summary as a dict: the same keys and values as summary.json.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (platoon::output::to_json(&self.summary),))
    }
    /// The trajectory as a dict of columns (the columns of trajectory.csv: `robot`,
    /// `alive` and, for tank runs, `saturated` int64; the others float64).
    #[getter]
    fn trajectory<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        columns(py, &platoon::output::trajectory_csv(&self.run.trajectory))
    }
    /// Hull contacts and near misses as a dict of columns (those of contacts.csv), or
    /// None when the world has no hulls.
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.run
            .safety
            .as_ref()
            .map(|s| columns(py, &platoon::output::contacts_csv(s)))
            .transpose()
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
            self.world.file.name,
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

fn world_arg(world: &Bound<'_, PyAny>, seed: Option<u64>) -> PyResult<Arc<platoon::World>> {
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

type Sim<'a> = Option<platoon::Simulation<'a>>;

self_cell::self_cell!(
    struct SimCell {
        owner: Arc<platoon::World>,
        #[not_covariant]
        dependent: Sim,
    }
);

/// A [`SimCell`] bound to the thread that made it: a Simulation is not thread-safe
/// (its plant is not `Send`), and pyo3's `unsendable` would answer another thread
/// with a `PanicException`; this answers with a SimulationError instead.
struct OnThread {
    owner: std::thread::ThreadId,
    cell: std::mem::ManuallyDrop<SimCell>,
}

// SAFETY: the cell is reached only through `get`/`get_mut`, which check that the
// caller is on `owner`, and dropped only there (elsewhere it is leaked, as pyo3 does
// for an `unsendable` class): it never leaves its thread.
unsafe impl Send for OnThread {}
// SAFETY: as above; shared access also happens only on `owner`.
unsafe impl Sync for OnThread {}

impl OnThread {
    fn check(&self) -> PyResult<()> {
        let here = std::thread::current().id();
        if here == self.owner {
            Ok(())
        } else {
            Err(SimulationError::new_err(format!(
                "this Simulation was made on thread {:?} and is used from thread {here:?}: a Simulation is stepped from the thread that made it (make one per thread)",
                self.owner
            )))
        }
    }
    fn get(&self) -> PyResult<&SimCell> {
        self.check()?;
        Ok(&self.cell)
    }
    fn get_mut(&mut self) -> PyResult<&mut SimCell> {
        self.check()?;
        Ok(&mut self.cell)
    }
}

impl Drop for OnThread {
    fn drop(&mut self) {
        if std::thread::current().id() == self.owner {
            // SAFETY: dropped once, here, on its own thread
            unsafe { std::mem::ManuallyDrop::drop(&mut self.cell) }
        }
    }
}

/// A world being simulated one guidance tick at a time. Robots are numbered from 0
/// (the rows of `state()`); commands replace chosen robots' guidance for one tick.
#[pyclass(module = "platoon._platoon", name = "Simulation")]
struct PySimulation {
    cell: OnThread,
    buf: platoon::State,
}

impl PySimulation {
    fn with<R>(&mut self, f: impl FnOnce(&mut platoon::Simulation) -> platoon::Result<R>) -> PyResult<R> {
        self.cell.get_mut()?.with_dependent_mut(|_, s| match s {
            Some(s) => f(s).map_err(py_err),
            None => Err(SimulationError::new_err("the simulation is finished")),
        })
    }
}

fn array2<'py>(py: Python<'py>, rows: &[impl AsRef<[f64]>], width: usize) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = rows.iter().flat_map(|r| r.as_ref().iter().copied()).collect();
    Ok(PyArray1::from_vec(py, flat).reshape([rows.len(), width])?.into_any())
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (world, seed=None))]
    fn new(world: &Bound<'_, PyAny>, seed: Option<u64>) -> PyResult<Self> {
        let w = world_arg(world, seed)?;
        let cell = SimCell::try_new(w, |w| platoon::Simulation::new(w).map(Some)).map_err(py_err)?;
        Ok(PySimulation {
            cell: OnThread {
                owner: std::thread::current().id(),
                cell: std::mem::ManuallyDrop::new(cell),
            },
            buf: platoon::State::default(),
        })
    }
    /// Current time (s).
    #[getter]
    fn time(&mut self) -> PyResult<f64> {
        self.with(|s| Ok(s.time()))
    }
    /// Whether the run has ended (t_end, or stopped at the safety radius).
    #[getter]
    fn done(&mut self) -> PyResult<bool> {
        Ok(self
            .cell
            .get()?
            .with_dependent(|_, s| s.as_ref().is_none_or(|s| s.done())))
    }
    /// Seconds between ticks (guidance period for vessels, sampling period for
    /// single integrators).
    #[getter]
    fn tick_period(&mut self) -> PyResult<f64> {
        self.with(|s| Ok(s.tick_period()))
    }
    /// Advance one guidance tick.
    fn step(&mut self) -> PyResult<()> {
        self.with(|s| s.step())
    }
    /// Advance tick by tick to time t (s), or to the end.
    fn advance_to(&mut self, t: f64) -> PyResult<()> {
        if !t.is_finite() {
            return Err(CommandError::new_err(format!("advance_to: t = {t} must be finite")));
        }
        self.with(|s| s.advance_to(t))
    }
    /// The robots now, as a dict of numpy arrays (one row per robot): t, positions
    /// (N×3, m), velocities (N×3, m/s over ground), headings (rad), omega,
    /// omega_dot, omega_hat, phi (N×3, m), alive (bool); vessels also body_velocity
    /// (N×3: surge, sway m/s, yaw rate rad/s) and thrusts (N×2, N); tank vehicles
    /// attitude (N×3: roll, pitch, yaw rad, as in trajectory.csv); worlds with hulls
    /// clearance (m, smallest to another hull or a wall).
    fn state<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut buf = std::mem::take(&mut self.buf);
        self.with(|s| {
            s.state_into(&mut buf);
            Ok(())
        })?;
        let d = PyDict::new(py);
        let n = buf.omega.len();
        d.set_item("t", buf.t)?;
        d.set_item("positions", array2(py, &buf.positions, 3)?)?;
        d.set_item("velocities", array2(py, &buf.velocities, 3)?)?;
        d.set_item("phi", array2(py, &buf.phi, 3)?)?;
        for (k, v) in [
            ("headings", &buf.headings),
            ("omega", &buf.omega),
            ("omega_dot", &buf.omega_dot),
            ("omega_hat", &buf.omega_hat),
        ] {
            d.set_item(k, PyArray1::from_slice(py, v))?;
        }
        d.set_item("alive", PyArray1::from_slice(py, &buf.alive))?;
        if !buf.body_velocity.is_empty() {
            d.set_item("body_velocity", array2(py, &buf.body_velocity, 3)?)?;
            d.set_item("thrusts", array2(py, &buf.thrusts, 2)?)?;
        }
        if !buf.attitude.is_empty() {
            d.set_item("attitude", array2(py, &buf.attitude, 3)?)?;
        }
        if !buf.clearance.is_empty() {
            d.set_item("clearance", PyArray1::from_slice(py, &buf.clearance))?;
        }
        debug_assert_eq!(buf.positions.len(), n);
        self.buf = buf;
        Ok(d)
    }
    /// Replace the guidance of `robots` (0-based) for the next tick. `commands` is a
    /// sequence of rows (a 2D numpy array works): kind "velocity" rows are desired
    /// velocities (2 or 3 numbers, m/s, world frame); "surge_yaw_rate" rows are
    /// (surge m/s, yaw rate rad/s) and "wrench" rows (τ₁ N, τ₂ N·m), for vessels.
    #[pyo3(signature = (robots, commands, kind="velocity"))]
    fn set_commands(&mut self, robots: Vec<usize>, commands: Vec<Vec<f64>>, kind: &str) -> PyResult<()> {
        let mut cmds = Vec::with_capacity(commands.len());
        for (k, row) in commands.iter().enumerate() {
            let bad = |want: &str| {
                CommandError::new_err(format!(
                    "command {k}: kind {kind:?} takes {want} numbers, got {}",
                    row.len()
                ))
            };
            cmds.push(match kind {
                "velocity" => match row.len() {
                    2 => Command::Velocity([row[0], row[1], 0.0]),
                    3 => Command::Velocity([row[0], row[1], row[2]]),
                    _ => return Err(bad("2 or 3")),
                },
                "surge_yaw_rate" if row.len() == 2 => Command::SurgeYawRate {
                    surge: row[0],
                    yaw_rate: row[1],
                },
                "wrench" if row.len() == 2 => Command::Wrench {
                    tau1: row[0],
                    tau2: row[1],
                },
                "surge_yaw_rate" | "wrench" => return Err(bad("2")),
                _ => {
                    return Err(CommandError::new_err(format!(
                        "kind {kind:?}: must be \"velocity\", \"surge_yaw_rate\" or \"wrench\""
                    )))
                }
            });
        }
        self.with(|s| s.set_commands(&robots, &cmds))
    }
    /// End the run here (or at its end) and return the same Result as `run`.
    fn finish(&mut self) -> PyResult<PyResult_> {
        let run = self
            .cell
            .get_mut()?
            .with_dependent_mut(|_, s| s.take().map(|s| s.finish()))
            .ok_or_else(|| SimulationError::new_err("the simulation is finished"))?
            .map_err(py_err)?;
        Ok(finished(self.cell.get()?.borrow_owner().clone(), run))
    }
}

/// Set the largest input file platoon reads, in MiB (default 1024; the command line's
/// `--max-input-mb`). Inputs must be regular files; devices and FIFOs are refused.
#[pyfunction]
fn set_max_input_mb(mb: u64) {
    platoon::config::set_max_input_mb(mb);
}

/// The Rust core of the `platoon` package.
#[pymodule]
fn _platoon(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyWorld>()?;
    m.add_class::<PyResult_>()?;
    m.add_class::<PySimulation>()?;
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
