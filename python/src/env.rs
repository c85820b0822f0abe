//! The core of `platoon.gym`: one environment's episode (reset with its seed rule,
//! clipped actions as commands, observation, default reward, termination) in Rust,
//! behind `PlatoonEnv` (`_Env`) and the vector env of `make_vec` (`_VecEnv`, which
//! steps many on a thread pool with the GIL released, into numpy buffers).

use crate::owned::OwnedSim;
use crate::sim::{command, finished_err, lock, state_dict};
use crate::{finished, load_core, py_err, Origin, PyResult_, PyWorld};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyReadwriteArrayDyn, PyUntypedArrayMethods};
use platoon::{Command, State, World};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Arc, Mutex};

/// Observation features per robot: position (3), velocity (3), ω, ω̇, |φ|.
pub const OBS_FEATURES: usize = 9;

/// What every environment of one configuration shares.
pub(crate) struct Spec {
    origin: Origin,
    filter: bool,
    base: Arc<World>,
    controlled: Vec<usize>,
    kind: String,
    /// Numbers per robot's action row.
    width: usize,
    low: Vec<f64>,
    high: Vec<f64>,
    max_steps: Option<u64>,
    margin: f64,
}

impl Spec {
    fn new(
        w: &PyWorld,
        controlled: Vec<usize>,
        kind: &str,
        low: Vec<f64>,
        high: Vec<f64>,
        max_steps: Option<u64>,
    ) -> PyResult<Spec> {
        let n = w.inner.len();
        if controlled.is_empty() || controlled.iter().any(|&i| i >= n) {
            return Err(PyValueError::new_err(format!(
                "controlled={controlled:?}: indices in 0..{}, at least one",
                n.saturating_sub(1)
            )));
        }
        let width = match kind {
            "velocity" => w.inner.dim,
            "surge_yaw_rate" | "wrench" => 2,
            "body_velocity" => 4,
            _ => return Err(PyValueError::new_err(format!("action {kind:?}: unknown kind"))),
        };
        let k = controlled.len() * width;
        if low.len() != k || high.len() != k {
            return Err(PyValueError::new_err(format!(
                "low and high need {k} numbers ({} robots × {width}), got {} and {}",
                controlled.len(),
                low.len(),
                high.len()
            )));
        }
        if let Some(j) = (0..k).find(|&j| low[j].is_nan() || high[j].is_nan() || low[j] > high[j]) {
            return Err(PyValueError::new_err(format!(
                "action bounds {j}: low {} must not exceed high {} (and neither be NaN)",
                low[j], high[j]
            )));
        }
        Ok(Spec {
            origin: w.origin.clone(),
            filter: w.inner.barrier.is_some(),
            base: w.inner.clone(),
            controlled,
            kind: kind.to_string(),
            width,
            low,
            high,
            max_steps,
            margin: w.inner.safety.as_ref().map_or(0.0, |s| s.margin),
        })
    }
}

/// The seed of episode `k` after a reset with seed `base` (SplitMix64 of both; episode
/// 0 is `base` itself).
pub fn episode_seed(base: u64, k: u64) -> u64 {
    if k == 0 {
        return base;
    }
    let mut z = base ^ k.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The world of an episode: `origin` loaded with `seed` and validated as a file is,
/// its start checked against C1 (ω gaps above r, distinct positions). The paper's
/// other conditions do not depend on the start and were checked on the world given;
/// `assess` costs tens of ms (the feasibility of the path), more than a short episode.
fn episode_world(origin: &Origin, seed: u64, filter: bool) -> platoon::Result<World> {
    let w = load_core(origin, Some(seed), false, filter)?;
    let n = w.len();
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| w.omegas[a].total_cmp(&w.omegas[b]));
    let bad = |field: &str, msg: String| Err(platoon::Error::invalid(&w.source, field, msg));
    for p in idx.windows(2) {
        let g = w.omegas[p[1]] - w.omegas[p[0]];
        if g <= w.safety_radius {
            return bad(
                "robots.omega",
                format!(
                    "with seed {seed}: robots {} and {} start with |ω₁ − ω₂| = {g} ≤ r = {} (C1)",
                    p[0] + 1,
                    p[1] + 1,
                    w.safety_radius
                ),
            );
        }
    }
    for a in 0..n {
        for b in a + 1..n {
            if w.positions[a] == w.positions[b] {
                return bad(
                    "robots.position",
                    format!(
                        "with seed {seed}: robots {} and {} start at the same position (C1)",
                        a + 1,
                        b + 1
                    ),
                );
            }
        }
    }
    Ok(w)
}

/// One environment.
pub(crate) struct EnvCore {
    spec: Arc<Spec>,
    sim: Option<OwnedSim>,
    buf: State,
    ticks: u64,
    seed_base: u64,
    episode: u64,
    resets: u64,
    cmds: Vec<Command>,
    row: Vec<f64>,
    omega: Vec<f64>,
}

/// What one step gives besides the observation.
#[derive(Clone, Copy, Default)]
pub(crate) struct Outcome {
    reward: f64,
    terminated: bool,
    truncated: bool,
}

impl EnvCore {
    fn new(spec: Arc<Spec>) -> Self {
        EnvCore {
            seed_base: spec.base.seed,
            spec,
            sim: None,
            buf: State::default(),
            ticks: 0,
            episode: 0,
            resets: 0,
            cmds: Vec::new(),
            row: Vec::new(),
            omega: Vec::new(),
        }
    }

    /// A new episode: with `seed`, the world loaded with that seed; without, the world
    /// as given at the first reset, then episode k's seed after the last seed given.
    fn reset(&mut self, seed: Option<u64>) -> platoon::Result<()> {
        let sp = &self.spec;
        let world = match seed {
            Some(s) => {
                self.seed_base = s;
                self.episode = 0;
                if s == sp.base.seed {
                    sp.base.clone()
                } else {
                    Arc::new(episode_world(&sp.origin, s, sp.filter)?)
                }
            }
            None if self.resets == 0 => sp.base.clone(),
            None => {
                self.episode += 1;
                let s = episode_seed(self.seed_base, self.episode);
                Arc::new(episode_world(&sp.origin, s, sp.filter)?)
            }
        };
        self.resets += 1;
        self.sim = None;
        let sim = OwnedSim::new(world)?;
        sim.state_into(&mut self.buf);
        self.sim = Some(sim);
        self.ticks = 0;
        Ok(())
    }

    fn sim(&mut self) -> platoon::Result<&mut OwnedSim> {
        match &mut self.sim {
            Some(s) if !s.finished() => Ok(s),
            _ => Err(platoon::Error::Command(
                "call reset() first (the episode is not started or was finished)".into(),
            )),
        }
    }

    /// One step with `action` (controlled robots × width, row-major), clipped to the
    /// bounds.
    fn step(&mut self, action: &[f64]) -> platoon::Result<Outcome> {
        let sp = self.spec.clone();
        if action.len() != sp.low.len() {
            return Err(platoon::Error::Command(format!(
                "the action has {} numbers; it takes {} ({} robots × {})",
                action.len(),
                sp.low.len(),
                sp.controlled.len(),
                sp.width
            )));
        }
        self.cmds.clear();
        for (r, chunk) in action.chunks(sp.width).enumerate() {
            self.row.clear();
            let at = r * sp.width;
            for (j, &a) in chunk.iter().enumerate() {
                if a.is_nan() {
                    return Err(platoon::Error::Command(format!(
                        "robot {}: action[{j}] is NaN (±inf is clipped to the bounds, NaN is refused)",
                        sp.controlled[r]
                    )));
                }
                self.row.push(a.max(sp.low[at + j]).min(sp.high[at + j]));
            }
            let c = command(&sp.kind, &self.row)
                .map_err(|_| platoon::Error::Command(format!("action kind {:?}", sp.kind)))?;
            self.cmds.push(c);
        }
        let cmds = std::mem::take(&mut self.cmds);
        let sim = self.sim()?;
        let r = sim
            .with_mut(|s| {
                s.set_commands(&sp.controlled, &cmds)?;
                s.step()
            })
            .unwrap_or(Ok(()));
        self.cmds = cmds;
        r?;
        self.ticks += 1;
        let sim = self.sim.as_ref().expect("checked above");
        sim.state_into(&mut self.buf);
        let done = sim.done();
        let t_end = sim.world().time.t_end;
        let touched = self.buf.clearance.iter().any(|&c| c <= sp.margin);
        let stopped = done && self.buf.t < t_end - 1e-9;
        let terminated = touched || stopped;
        let truncated = !terminated && (done || sp.max_steps.is_some_and(|m| self.ticks >= m));
        Ok(Outcome {
            reward: self.default_reward(),
            terminated,
            truncated,
        })
    }

    /// The default reward of `platoon.gym.default_reward` on the current state.
    fn default_reward(&mut self) -> f64 {
        let s = &self.buf;
        let sp = &self.spec;
        let mut phi2 = 0.0;
        for &i in &sp.controlled {
            for x in s.phi[i] {
                phi2 += x * x;
            }
        }
        let mut r = -phi2;
        self.omega.clear();
        self.omega
            .extend(s.omega.iter().zip(&s.alive).filter(|(_, &a)| a).map(|(&w, _)| w));
        self.omega.sort_by(f64::total_cmp);
        if self.omega.len() > 1 {
            let (small, big) = (sp.base.safety_radius, sp.base.sensing_radius);
            let mut band = 0.0;
            for w in self.omega.windows(2) {
                let g = w[1] - w[0];
                band += (small - g).max(0.0) + (g - big).max(0.0);
            }
            r -= band;
        }
        if !s.clearance.is_empty() {
            let touches = s.clearance.iter().filter(|&&c| c <= sp.margin).count();
            r -= 10.0 * touches as f64;
        }
        r
    }

    /// The observation (robots × 9, row-major) into `out`.
    fn observe(&self, out: &mut [f64]) {
        let s = &self.buf;
        if s.positions.len() * OBS_FEATURES != out.len() {
            // no episode (a reset that failed): zeros
            out.iter_mut().for_each(|x| *x = 0.0);
            return;
        }
        for (i, o) in out.chunks_mut(OBS_FEATURES).enumerate() {
            o[..3].copy_from_slice(&s.positions[i]);
            o[3..6].copy_from_slice(&s.velocities[i]);
            o[6] = s.omega[i];
            o[7] = s.omega_dot[i];
            let p = s.phi[i];
            o[8] = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        }
    }

    fn robots(&self) -> usize {
        self.spec.base.len()
    }
}

fn obs_array<'py>(py: Python<'py>, core: &EnvCore) -> PyResult<Bound<'py, PyAny>> {
    let mut v = vec![0.0; core.robots() * OBS_FEATURES];
    core.observe(&mut v);
    Ok(PyArray1::from_vec(py, v)
        .reshape([core.robots(), OBS_FEATURES])?
        .into_any())
}

/// The Rust side of `platoon.gym.PlatoonEnv`: one environment.
#[pyclass(module = "platoon._platoon", name = "_Env", frozen)]
pub(crate) struct PyEnv {
    core: Mutex<EnvCore>,
}

impl PyEnv {
    fn lock(&self) -> PyResult<std::sync::MutexGuard<'_, EnvCore>> {
        lock(&self.core, "environment")
    }
}

#[pymethods]
impl PyEnv {
    #[new]
    #[pyo3(signature = (world, controlled, kind, low, high, max_steps=None))]
    fn new(
        world: &PyWorld,
        controlled: Vec<usize>,
        kind: &str,
        low: Vec<f64>,
        high: Vec<f64>,
        max_steps: Option<u64>,
    ) -> PyResult<Self> {
        let spec = Arc::new(Spec::new(world, controlled, kind, low, high, max_steps)?);
        Ok(PyEnv {
            core: Mutex::new(EnvCore::new(spec)),
        })
    }
    /// Start an episode (see `PlatoonEnv.reset` for what the seed does); the
    /// observation.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyAny>> {
        let mut c = self.lock()?;
        c.reset(seed).map_err(py_err)?;
        obs_array(py, &c)
    }
    /// One step: (observation, default reward, terminated, truncated).
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<(Bound<'py, PyAny>, f64, bool, bool)> {
        let mut c = self.lock()?;
        let a = action.as_slice()?;
        let o = c.step(a).map_err(py_err)?;
        Ok((obs_array(py, &c)?, o.reward, o.terminated, o.truncated))
    }
    /// t, omega_hat, alive; clearance with hulls; attitude for tank vehicles.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.lock()?;
        let s = &c.buf;
        let d = PyDict::new(py);
        d.set_item("t", s.t)?;
        d.set_item("omega_hat", PyArray1::from_slice(py, &s.omega_hat))?;
        d.set_item("alive", PyArray1::from_slice(py, &s.alive))?;
        if !s.clearance.is_empty() {
            d.set_item("clearance", PyArray1::from_slice(py, &s.clearance))?;
        }
        if !s.attitude.is_empty() {
            let flat: Vec<f64> = s.attitude.iter().flatten().copied().collect();
            d.set_item("attitude", PyArray1::from_vec(py, flat).reshape([s.attitude.len(), 3])?)?;
        }
        Ok(d)
    }
    /// The state as `Simulation.state` gives it.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.lock()?;
        if c.sim.as_ref().is_none_or(|s| s.finished()) {
            return Err(finished_err());
        }
        state_dict(py, &c.buf)
    }
    /// Whether the episode's run has ended.
    #[getter]
    fn done(&self) -> PyResult<bool> {
        Ok(self.lock()?.sim.as_ref().is_none_or(|s| s.done()))
    }
    /// Ticks stepped in this episode.
    #[getter]
    fn ticks(&self) -> PyResult<u64> {
        Ok(self.lock()?.ticks)
    }
    /// The world of the current episode (None before the first reset).
    #[getter]
    fn world(&self) -> PyResult<Option<PyWorld>> {
        let c = self.lock()?;
        Ok(c.sim.as_ref().map(|s| PyWorld {
            inner: s.world().clone(),
            origin: c.spec.origin.clone(),
        }))
    }
    /// End the episode and return its Result.
    fn finish(&self) -> PyResult<PyResult_> {
        let mut c = self.lock()?;
        let sim = c.sim.as_mut().ok_or_else(finished_err)?;
        let run = sim.finish().ok_or_else(finished_err)?.map_err(py_err)?;
        Ok(finished(sim.world().clone(), run))
    }
}

/// The Rust side of `platoon.gym.make_vec`: many environments stepped together.
#[pyclass(module = "platoon._platoon", name = "_VecEnv", frozen)]
pub(crate) struct PyVecEnv {
    envs: Mutex<Vec<EnvCore>>,
    /// Environments to reset at the next step (next-step autoreset).
    pending: Mutex<Vec<bool>>,
    /// `threads` − 1 workers beside the calling thread; None for one thread.
    pool: Option<rayon::ThreadPool>,
}

impl PyVecEnv {
    /// Threads that step: the workers and the calling thread.
    fn threads(&self) -> usize {
        self.pool.as_ref().map_or(1, |p| p.current_num_threads() + 1)
    }

    /// Run `f` on every share: the first on the calling thread, share k + 1 on worker
    /// k. Each worker takes the same contiguous share every step, so an environment's
    /// physics stays in one core's cache (rayon's work stealing moved environments
    /// between cores and gave 1.4–1.5× on two cores), and the calling thread works
    /// instead of waiting, so no idle worker competes with Python between steps.
    fn on_shares<T: Send>(&self, shares: &[Mutex<T>], f: impl Fn(&mut T) + Sync) {
        let one = |m: &Mutex<T>| f(&mut m.lock().unwrap_or_else(|p| p.into_inner()));
        match &self.pool {
            // one share (one thread, or one environment): no worker to wake
            Some(pool) if shares.len() > 1 => pool.in_place_scope(|s| {
                s.spawn_broadcast(|_, ctx| {
                    if let Some(m) = shares.get(ctx.index() + 1) {
                        one(m)
                    }
                });
                if let Some(m) = shares.first() {
                    one(m)
                }
            }),
            _ => shares.iter().for_each(one),
        }
    }
}

/// One thread's contiguous share of a vector step: its environments, their slices of
/// the batch buffers, and the first error among them.
struct Share<'a> {
    envs: &'a mut [EnvCore],
    pending: &'a mut [bool],
    actions: &'a [f64],
    obs: &'a mut [f64],
    rew: &'a mut [f64],
    term: &'a mut [bool],
    trunc: &'a mut [bool],
    t: &'a mut [f64],
    err: Option<platoon::Error>,
}

impl Share<'_> {
    /// Step (or, after an ending, reset) each environment of the share. A failed
    /// environment ends; the batch raises.
    fn step(&mut self, width: usize, per: usize) {
        for (k, env) in self.envs.iter_mut().enumerate() {
            let out = if self.pending[k] {
                env.reset(None).map(|_| Outcome::default())
            } else {
                env.step(&self.actions[k * width..(k + 1) * width])
            };
            let res = out.unwrap_or_else(|e| {
                self.err.get_or_insert(e);
                Outcome {
                    reward: 0.0,
                    terminated: true,
                    truncated: false,
                }
            });
            env.observe(&mut self.obs[k * per..(k + 1) * per]);
            self.t[k] = env.buf.t;
            self.rew[k] = res.reward;
            self.term[k] = res.terminated;
            self.trunc[k] = res.truncated;
            self.pending[k] = res.terminated || res.truncated;
        }
    }
}

/// One thread's share of a vector reset.
struct ResetShare<'a> {
    envs: &'a mut [EnvCore],
    seeds: &'a [Option<u64>],
    obs: &'a mut [f64],
    t: &'a mut [f64],
    err: Option<platoon::Error>,
}

impl ResetShare<'_> {
    fn reset(&mut self, per: usize) {
        for (k, env) in self.envs.iter_mut().enumerate() {
            if let Err(e) = env.reset(self.seeds[k]) {
                self.err.get_or_insert(e);
            }
            env.observe(&mut self.obs[k * per..(k + 1) * per]);
            self.t[k] = env.buf.t;
        }
    }
}

fn slice_mut<'a, T: numpy::Element>(
    a: &'a mut PyReadwriteArrayDyn<'_, T>,
    len: usize,
    what: &str,
) -> PyResult<&'a mut [T]> {
    let s = a
        .as_slice_mut()
        .map_err(|_| PyValueError::new_err(format!("{what}: a C-contiguous array")))?;
    if s.len() != len {
        return Err(PyValueError::new_err(format!(
            "{what}: {len} elements, got {}",
            s.len()
        )));
    }
    Ok(s)
}

/// The first error in environment order.
fn first_error(errs: impl Iterator<Item = Option<platoon::Error>>) -> PyResult<()> {
    match errs.flatten().next() {
        Some(e) => Err(py_err(e)),
        None => Ok(()),
    }
}

#[pymethods]
impl PyVecEnv {
    #[new]
    #[pyo3(signature = (world, num_envs, controlled, kind, low, high, max_steps=None, threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        world: &PyWorld,
        num_envs: usize,
        controlled: Vec<usize>,
        kind: &str,
        low: Vec<f64>,
        high: Vec<f64>,
        max_steps: Option<u64>,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        let spec = Arc::new(Spec::new(world, controlled, kind, low, high, max_steps)?);
        let threads = match threads {
            Some(0) => return Err(PyValueError::new_err("threads must be at least 1")),
            Some(n) => n,
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        let pool = match threads {
            1 => None,
            n => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n - 1)
                    .build()
                    .map_err(|e| PyValueError::new_err(e.to_string()))?,
            ),
        };
        Ok(PyVecEnv {
            envs: Mutex::new((0..num_envs).map(|_| EnvCore::new(spec.clone())).collect()),
            pending: Mutex::new(vec![false; num_envs]),
            pool,
        })
    }
    /// Reset every environment (seeds: one per environment, or None) into `obs`
    /// (num_envs × robots × 9) and `t` (num_envs); the GIL is released.
    fn reset(
        &self,
        py: Python<'_>,
        seeds: Vec<Option<u64>>,
        mut obs: PyReadwriteArrayDyn<'_, f64>,
        mut t: PyReadwriteArrayDyn<'_, f64>,
    ) -> PyResult<()> {
        let mut envs = lock(&self.envs, "vector environment")?;
        let mut pending = lock(&self.pending, "vector environment")?;
        let e = envs.len();
        if seeds.len() != e {
            return Err(PyValueError::new_err(format!(
                "{} seeds for {e} environments",
                seeds.len()
            )));
        }
        let per = envs[0].robots() * OBS_FEATURES;
        let obs = slice_mut(&mut obs, e * per, "obs")?;
        let t = slice_mut(&mut t, e, "t")?;
        let chunk = e.div_ceil(self.threads());
        let shares: Vec<Mutex<ResetShare<'_>>> = envs
            .chunks_mut(chunk)
            .zip(seeds.chunks(chunk))
            .zip(obs.chunks_mut(chunk * per).zip(t.chunks_mut(chunk)))
            .map(|((envs, seeds), (obs, t))| {
                Mutex::new(ResetShare {
                    envs,
                    seeds,
                    obs,
                    t,
                    err: None,
                })
            })
            .collect();
        py.detach(|| self.on_shares(&shares, |s| s.reset(per)));
        pending.iter_mut().for_each(|p| *p = false);
        first_error(shares.into_iter().map(|s| s.into_inner().ok()?.err))
    }
    /// Step every environment with `actions` (num_envs × controlled × width) into the
    /// buffers; an environment that ended at the previous step is reset instead
    /// (reward 0, not terminated or truncated: gymnasium's next-step autoreset). The
    /// GIL is released while the environments step on the thread pool.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &self,
        py: Python<'_>,
        actions: PyReadonlyArrayDyn<'_, f64>,
        mut obs: PyReadwriteArrayDyn<'_, f64>,
        mut rewards: PyReadwriteArrayDyn<'_, f64>,
        mut terminated: PyReadwriteArrayDyn<'_, bool>,
        mut truncated: PyReadwriteArrayDyn<'_, bool>,
        mut t: PyReadwriteArrayDyn<'_, f64>,
    ) -> PyResult<()> {
        let mut envs = lock(&self.envs, "vector environment")?;
        let mut pending = lock(&self.pending, "vector environment")?;
        let e = envs.len();
        let per = envs[0].robots() * OBS_FEATURES;
        let width = envs[0].spec.low.len();
        let a = actions
            .as_slice()
            .map_err(|_| PyValueError::new_err("actions: a C-contiguous array"))?;
        if a.len() != e * width || actions.ndim() == 0 {
            return Err(PyValueError::new_err(format!(
                "actions: {e} × {width} numbers, got {}",
                a.len()
            )));
        }
        let obs = slice_mut(&mut obs, e * per, "obs")?;
        let rew = slice_mut(&mut rewards, e, "rewards")?;
        let term = slice_mut(&mut terminated, e, "terminated")?;
        let trunc = slice_mut(&mut truncated, e, "truncated")?;
        let t = slice_mut(&mut t, e, "t")?;
        let chunk = e.div_ceil(self.threads());
        // one small Vec per batch step (≤ threads entries, borrowing this call's
        // buffers), against num_envs environment steps
        let shares: Vec<Mutex<Share<'_>>> = envs
            .chunks_mut(chunk)
            .zip(pending.chunks_mut(chunk))
            .zip(a.chunks(chunk * width))
            .zip(obs.chunks_mut(chunk * per))
            .zip(rew.chunks_mut(chunk).zip(term.chunks_mut(chunk)))
            .zip(trunc.chunks_mut(chunk).zip(t.chunks_mut(chunk)))
            .map(|(((((envs, pending), actions), obs), (rew, term)), (trunc, t))| {
                Mutex::new(Share {
                    envs,
                    pending,
                    actions,
                    obs,
                    rew,
                    term,
                    trunc,
                    t,
                    err: None,
                })
            })
            .collect();
        py.detach(|| self.on_shares(&shares, |s| s.step(width, per)));
        first_error(shares.into_iter().map(|s| s.into_inner().ok()?.err))
    }
    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> PyResult<usize> {
        Ok(lock(&self.envs, "vector environment")?.len())
    }
}
