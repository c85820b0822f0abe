//! `platoon.Simulation`: a world stepped one guidance tick at a time, from any thread
//! (one at a time: a second thread meanwhile gets a SimulationError).

use crate::owned::OwnedSim;
use crate::{finished, py_err, world_arg, CommandError, PyResult_, SimulationError};
use numpy::{PyArray1, PyArrayMethods};
use platoon::Command;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Mutex, MutexGuard, TryLockError};

/// The simulation and the buffer its state is read into.
pub(crate) struct Inner {
    pub(crate) sim: OwnedSim,
    pub(crate) buf: platoon::State,
}

/// A lock on `m`, or a SimulationError when another thread holds it (`what` names
/// the object in the message).
pub(crate) fn lock<'a, T>(m: &'a Mutex<T>, what: &str) -> PyResult<MutexGuard<'a, T>> {
    match m.try_lock() {
        Ok(g) => Ok(g),
        // nothing panics while holding the lock; a poisoned one is still consistent
        Err(TryLockError::Poisoned(p)) => Ok(p.into_inner()),
        Err(TryLockError::WouldBlock) => Err(SimulationError::new_err(format!(
            "this {what} is in use by another thread: use it from one thread at a time (or make one per thread)"
        ))),
    }
}

pub(crate) fn finished_err() -> PyErr {
    SimulationError::new_err("the simulation is finished")
}

impl Inner {
    pub(crate) fn with<R>(
        &mut self,
        f: impl FnOnce(&mut platoon::Simulation<'_>) -> platoon::Result<R>,
    ) -> PyResult<R> {
        match self.sim.with_mut(f) {
            Some(r) => r.map_err(py_err),
            None => Err(finished_err()),
        }
    }
}

/// A world being simulated one guidance tick at a time. Robots are numbered from 0
/// (the rows of `state()`); commands replace chosen robots' guidance for one tick.
/// Usable from any thread, one thread at a time: `step` and `advance_to` release the
/// GIL, and a call from another thread meanwhile raises SimulationError.
#[pyclass(module = "platoon._platoon", name = "Simulation", frozen)]
pub(crate) struct PySimulation {
    inner: Mutex<Inner>,
}

fn array2<'py>(py: Python<'py>, rows: &[impl AsRef<[f64]>], width: usize) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = rows.iter().flat_map(|r| r.as_ref().iter().copied()).collect();
    Ok(PyArray1::from_vec(py, flat).reshape([rows.len(), width])?.into_any())
}

/// The state as a dict of numpy arrays (see `Simulation.state`).
pub(crate) fn state_dict<'py>(py: Python<'py>, buf: &platoon::State) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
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
    Ok(d)
}

/// Commands of `kind` from rows of numbers (the kinds of `Simulation.set_commands`).
pub(crate) fn commands(kind: &str, rows: &[Vec<f64>]) -> PyResult<Vec<Command>> {
    let mut cmds = Vec::with_capacity(rows.len());
    for (k, row) in rows.iter().enumerate() {
        cmds.push(command(kind, row).map_err(|want| {
            CommandError::new_err(match want {
                Some(want) => format!("command {k}: kind {kind:?} takes {want} numbers, got {}", row.len()),
                None => {
                    format!("kind {kind:?}: must be \"velocity\", \"surge_yaw_rate\", \"wrench\" or \"body_velocity\"")
                }
            })
        })?);
    }
    Ok(cmds)
}

/// One command of `kind` from a row; Err(Some(count wanted)) or Err(None) for an
/// unknown kind.
pub(crate) fn command(kind: &str, row: &[f64]) -> Result<Command, Option<&'static str>> {
    Ok(match (kind, row.len()) {
        ("velocity", 2) => Command::Velocity([row[0], row[1], 0.0]),
        ("velocity", 3) => Command::Velocity([row[0], row[1], row[2]]),
        ("velocity", _) => return Err(Some("2 or 3")),
        ("surge_yaw_rate", 2) => Command::SurgeYawRate {
            surge: row[0],
            yaw_rate: row[1],
        },
        ("wrench", 2) => Command::Wrench {
            tau1: row[0],
            tau2: row[1],
        },
        ("surge_yaw_rate" | "wrench", _) => return Err(Some("2")),
        ("body_velocity", 4) => Command::BodyVelocity {
            surge: row[0],
            sway: row[1],
            heave: row[2],
            yaw_rate: row[3],
        },
        ("body_velocity", _) => return Err(Some("4")),
        _ => return Err(None),
    })
}

impl PySimulation {
    fn lock(&self) -> PyResult<MutexGuard<'_, Inner>> {
        lock(&self.inner, "Simulation")
    }
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (world, seed=None))]
    fn new(world: &Bound<'_, PyAny>, seed: Option<u64>) -> PyResult<Self> {
        let w = world_arg(world, seed)?;
        Ok(PySimulation {
            inner: Mutex::new(Inner {
                sim: OwnedSim::new(w).map_err(py_err)?,
                buf: platoon::State::default(),
            }),
        })
    }
    /// Current time (s).
    #[getter]
    fn time(&self) -> PyResult<f64> {
        self.lock()?.with(|s| Ok(s.time()))
    }
    /// Whether the run has ended (t_end, or stopped at the safety radius).
    #[getter]
    fn done(&self) -> PyResult<bool> {
        Ok(self.lock()?.sim.done())
    }
    /// Seconds between ticks (guidance period for vessels, sampling period for
    /// single integrators).
    #[getter]
    fn tick_period(&self) -> PyResult<f64> {
        self.lock()?.with(|s| Ok(s.tick_period()))
    }
    /// Advance one guidance tick (the GIL is released meanwhile).
    fn step(&self, py: Python<'_>) -> PyResult<()> {
        let mut g = self.lock()?;
        let inner: &mut Inner = &mut g;
        py.detach(move || inner.with(|s| s.step()))
    }
    /// Advance tick by tick to time t (s), or to the end (the GIL is released).
    fn advance_to(&self, py: Python<'_>, t: f64) -> PyResult<()> {
        if !t.is_finite() {
            return Err(CommandError::new_err(format!("advance_to: t = {t} must be finite")));
        }
        let mut g = self.lock()?;
        let inner: &mut Inner = &mut g;
        py.detach(move || inner.with(|s| s.advance_to(t)))
    }
    /// The robots now, as a dict of numpy arrays (one row per robot): t, positions
    /// (N×3, m), velocities (N×3, m/s over ground), headings (rad), omega,
    /// omega_dot, omega_hat, phi (N×3, m), alive (bool); vessels also body_velocity
    /// (N×3: surge, sway m/s, yaw rate rad/s) and thrusts (N×2, N); tank vehicles
    /// attitude (N×3: roll, pitch, yaw rad, as in trajectory.csv); worlds with hulls
    /// clearance (m, smallest to another hull or a wall).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let mut g = self.lock()?;
        let Inner { sim, buf } = &mut *g;
        if !sim.state_into(buf) {
            return Err(finished_err());
        }
        state_dict(py, buf)
    }
    /// Replace the guidance of `robots` (0-based) for the next tick. `commands` is a
    /// sequence of rows (a 2D numpy array works): kind "velocity" rows are desired
    /// velocities (2 or 3 numbers, m/s, world frame); "surge_yaw_rate" rows are
    /// (surge m/s, yaw rate rad/s) and "wrench" rows (τ₁ N, τ₂ N·m), for vessels and
    /// tank vehicles (τ₂: the yaw moment); "body_velocity" rows (surge, sway, heave
    /// m/s in the body frame FLU, yaw rate rad/s), for tank vehicles.
    #[pyo3(signature = (robots, commands, kind="velocity"))]
    fn set_commands(&self, robots: Vec<usize>, commands: Vec<Vec<f64>>, kind: &str) -> PyResult<()> {
        let cmds = self::commands(kind, &commands)?;
        self.lock()?.with(|s| s.set_commands(&robots, &cmds))
    }
    /// End the run here (or at its end) and return the same Result as `run`.
    fn finish(&self) -> PyResult<PyResult_> {
        let mut g = self.lock()?;
        let run = g.sim.finish().ok_or_else(finished_err)?.map_err(py_err)?;
        Ok(finished(g.sim.world().clone(), run))
    }
}
