//! World files (RON) and their validation into a [`World`] ready to simulate.
//!
//! Covered: a world names the path, the robots' start, the controller, the estimator
//! of ω*, disturbances, breakdown events, time and metric settings, and for pool
//! worlds the pool, its vessel and currents (the file structures in `schema`). Loading
//! ([`LoadOptions`], or [`load`] for the defaults) rejects unknown fields by name,
//! requires every number finite and within its documented range ([`world_bounds`]),
//! and reports every rule breach as an [`Error::Invalid`](crate::Error::Invalid)
//! naming the file and field (the checks in `validate`, the plant sections' field
//! paths from `fields`); `check` adds the paper's conditions C1–C5 ([`assess`]) and,
//! for vessels and vehicles, whether the path fits their steady envelope
//! ([`assess_feasibility`]). The commented example
//! `worlds/example.ron` documents every field.
//!
//! The [`World`]'s timing and platoon test are model types, [`Timing`] and
//! [`PlatoonTest`]: plain values with defaults resolved, converted from the file's
//! sections in validation (a pool's or tank's `mocap` is still the file's
//! [`MocapSpec`], a vessel keeps its file). The resolved file beside it ([`World::resolved_file`]) is
//! kept only to be written out (`world.ron`) and validated again for derived worlds.
//! The file schemas (`schema`) are all here, the `safety` section's included; the
//! vessel file's is `vessel`'s.
//!
//! Not covered: simulating a world (`sim`, `engine`), the vessel file's own fields
//! (`vessel`) and the path's equations and checks (`path`).

pub(crate) mod conditions;
pub mod faults;
pub(crate) mod feasibility;
pub(crate) mod fields;
mod load;
mod schema;
mod validate;
pub mod world_bounds;

pub use conditions::{assess, Assessment, Facts, HullGuarantee, Verdict};
pub use feasibility::{assess_feasibility, Envelope, Feasibility, WorstPoint};
pub use load::{load, LoadOptions};
pub use schema::{
    BarrierSpec, ControllerSpec, Direction, DisturbanceKind, DisturbanceSpec, EstimatorSpec, EventSpec, GraphSpec,
    HullSource, MetricsSpec, MocapSpec, ObserverSpec, PathSpec, PlantSpec, PoolSpec, RobotSelection, RobotStart,
    RobotsSpec, SafetyFilterSpec, SafetySpec, TankSpec, TargetSpec, TimeSpec, WorldFile, DEFAULT_NEAR_MISS_DISTANCE,
};

use crate::config::WorkLimits;
use crate::error::Result;
use crate::guidance::graph::Graph;
use crate::path::Path;
use std::path::PathBuf;

// ------------------------------------------------------------ validated world

/// The guidance law chosen by the world.
#[derive(Clone, Debug)]
pub enum Controller {
    /// The paper's DGVF guidance law (docs/model.md, "Guidance for single integrators").
    Dgvf {
        /// Path-convergence gains kⱼ (1/s), one per axis (0 beyond the path's dimension).
        k: [f64; 3],
        /// Coordination gain c (1/s).
        c: f64,
    },
    /// The fixed-ordering baseline of Yao et al.
    FixedOrdering {
        /// Path-convergence gains kⱼ (1/s), one per axis (0 beyond the path's dimension).
        k: [f64; 3],
        /// Consensus gain k_c (1/s).
        kc: f64,
        /// ω offset between consecutive ids.
        spacing: f64,
        /// The consensus graph.
        graph: Graph,
    },
}

/// How robots know ω*.
#[derive(Clone, Debug)]
pub enum Estimator {
    /// ω̂ᵢ = ω* for every robot.
    Exact,
    /// The distributed estimator (docs/model.md, "Estimator of the virtual target ω*").
    Distributed {
        /// γ₁ (1/s).
        gamma1: f64,
        /// γ₂ (1/s).
        gamma2: f64,
        /// The communication graph.
        graph: Graph,
        /// bᵢ: whether robot i hears ω*, by index.
        leaders: Vec<bool>,
        /// ω̂ᵢ(0) of every robot.
        omega_hat0: f64,
        /// ς̂ᵢ(0) of every robot (1/s).
        varsigma_hat0: f64,
    },
}

/// A disturbance term resolved to the robots it acts on:
/// d(t) = offset + amplitude · sin(omega t + phase).
#[derive(Clone, Debug)]
pub struct Disturbance {
    /// Whether it acts on robot i, by index.
    pub robots: Vec<bool>,
    /// Constant part (m/s), per axis.
    pub offset: [f64; 3],
    /// Amplitude of the sinusoid (m/s), per axis; 0 for a constant term.
    pub amplitude: [f64; 3],
    /// Angular frequency (rad/s).
    pub omega: f64,
    /// Phase (rad).
    pub phase: f64,
}

impl Disturbance {
    /// d(t) and ḋ(t).
    #[inline]
    pub fn at(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let (s, c) = (self.omega * t + self.phase).sin_cos();
        let mut d = [0.0; 3];
        let mut dd = [0.0; 3];
        for j in 0..3 {
            d[j] = self.offset[j] + self.amplitude[j] * s;
            dd[j] = self.amplitude[j] * self.omega * c;
        }
        (d, dd)
    }
    /// sup |d| over time (Euclidean, bound).
    pub fn bound(&self) -> f64 {
        let v: f64 = (0..3)
            .map(|j| (self.offset[j].abs() + self.amplitude[j].abs()).powi(2))
            .sum();
        v.sqrt()
    }
}

/// A pool plant, validated.
#[derive(Clone, Debug)]
pub struct Pool {
    /// The vessel every robot is, with the world's overrides applied.
    pub vessel: crate::vessel::model::Vessel,
    /// Pool size (m) along x and y.
    pub size: [f64; 2],
    /// Pool centre (m).
    pub center: [f64; 2],
    /// Physics step and guidance ticks.
    pub rates: Rates,
    /// Noise and latency of the motion capture.
    pub mocap: MocapSpec,
    /// Water currents, added up.
    pub currents: Vec<crate::vessel::current::Current>,
    /// Initial heading ψ (rad) of each vessel.
    pub headings: Vec<f64>,
    /// Impulsive pushes, drawn from the seed.
    pub pushes: Vec<faults::Push>,
    /// A motor fault, drawn from the seed.
    pub motor_fault: Option<faults::MotorFault>,
}

impl Pool {
    /// The pool's walls: the box center ± size/2 (m).
    pub fn walls(&self) -> crate::safety::Walls {
        walls_around(self.center, self.size)
    }
}

/// The walls of a pool of `size` around `center`: center ± size/2 (m).
pub(crate) fn walls_around(center: [f64; 2], size: [f64; 2]) -> crate::safety::Walls {
    crate::safety::Walls {
        lo: [center[0] - 0.5 * size[0], center[1] - 0.5 * size[1]],
        hi: [center[0] + 0.5 * size[0], center[1] + 0.5 * size[1]],
        floor_surface: None,
    }
}

/// A tank plant, validated.
#[derive(Clone, Debug)]
pub struct Tank {
    /// The vehicle every robot is.
    pub vehicle: crate::vessel::rov::Vehicle,
    /// Basin size (x, y, depth), m.
    pub size: [f64; 3],
    /// Basin centre (m).
    pub center: [f64; 3],
    /// Physics step and guidance ticks.
    pub rates: Rates,
    /// Noise and latency of the motion capture.
    pub mocap: MocapSpec,
    /// Water currents, added up.
    pub currents: Vec<crate::vessel::current::Current>,
    /// Initial yaw (rad) of each vehicle.
    pub headings: Vec<f64>,
}

impl Tank {
    /// The basin's sides, floor and surface.
    pub fn walls(&self) -> crate::safety::Walls {
        let mut w = walls_around([self.center[0], self.center[1]], [self.size[0], self.size[1]]);
        w.floor_surface = Some([self.center[2] - 0.5 * self.size[2], self.center[2] + 0.5 * self.size[2]]);
        w
    }
}

/// Hull clearance settings, validated (docs/model.md, "Hull clearance").
#[derive(Clone, Debug)]
pub struct Safety {
    /// The hull every robot has, as the clearance checks pose it.
    pub hull: crate::safety::HullShape,
    /// Plan-view outline of the hull (body frame, m), for figures.
    pub outline: Vec<[f64; 2]>,
    /// A contact is a clearance at most this (m).
    pub margin: f64,
    /// Clearances are reported within this distance (m).
    pub report_distance: f64,
    /// Near-miss band (m), ≥ margin.
    pub near_miss_distance: f64,
    /// Monitoring rate of single-integrator hulls (Hz); pool worlds use the physics rate.
    pub rate_hz: f64,
}

/// How a physics-stepped plant (pool, tank) advances in time, after rapier's
/// `IntegrationParameters`: the fields as validated from the world file, the values
/// derived from them as methods (computed in one place, so every user rounds alike).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    /// Physics step (s): 1 / `physics_hz` of the world file. Default 1/200 s.
    pub physics_dt: f64,
    /// Physics steps per guidance tick, ≥ 1: `physics_hz / guidance_hz`, a whole number.
    /// Default 20 (200 Hz / 10 Hz).
    pub guidance_every: usize,
}

impl Default for Rates {
    fn default() -> Self {
        Rates {
            physics_dt: 1.0 / 200.0,
            guidance_every: 20,
        }
    }
}

impl Rates {
    /// Seconds between guidance ticks: `guidance_every × physics_dt`.
    pub fn tick_period(&self) -> f64 {
        self.guidance_every as f64 * self.physics_dt
    }

    /// Physics rate (Hz): 1 / `physics_dt`.
    pub fn physics_hz(&self) -> f64 {
        1.0 / self.physics_dt
    }

    /// Physics steps covering `t` seconds, rounded up (as a float, for budgets).
    pub fn steps_covering(&self, t: f64) -> f64 {
        (t / self.physics_dt).ceil()
    }

    /// A delay of `s` seconds in whole physics steps (nearest).
    pub fn delay_steps(&self, s: f64) -> usize {
        (s / self.physics_dt).round() as usize
    }
}

/// How a run advances in time and what it records, after rapier's
/// `IntegrationParameters`: the world file's `time` section ([`TimeSpec`]) validated,
/// its defaults resolved, so every field is a plain value within its range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// Simulated duration (s): the run covers [0, `t_end`]. Required in the file;
    /// 10⁻³ ≤ `t_end` ≤ 10⁵.
    pub t_end: f64,
    /// Relative tolerance of the single integrators' ODE solver (dimensionless).
    /// Default 10⁻⁵; 10⁻¹⁰ ≤ `rtol` ≤ 0.1.
    pub rtol: f64,
    /// Absolute tolerance of the same solver (in each state's own unit). Default 10⁻⁶;
    /// 10⁻¹² ≤ `atol` ≤ 1.
    pub atol: f64,
    /// Recorded samples per second (Hz); single integrators are also guided at this
    /// rate. Default 20; 10⁻³ ≤ `sample_rate_hz` ≤ 10⁴, and the trajectory within
    /// [`WorkLimits::max_memory_bytes`].
    pub sample_rate_hz: f64,
    /// Largest step of the ODE solver (s). Default `f64::INFINITY` (no limit: the file
    /// sets none); otherwise 10⁻⁶ ≤ `max_step` ≤ 10⁵, and t_end / max_step × N within
    /// [`WorkLimits::max_steps`].
    pub max_step: f64,
}

impl From<&TimeSpec> for Timing {
    /// The file's section as the model holds it: no `max_step` becomes `f64::INFINITY`.
    fn from(t: &TimeSpec) -> Self {
        Timing {
            t_end: t.t_end,
            rtol: t.rtol,
            atol: t.atol,
            sample_rate_hz: t.sample_rate_hz,
            max_step: t.max_step.unwrap_or(f64::INFINITY),
        }
    }
}

/// The platoon test's settings (docs/model.md, "Definition 2, measured"): the world
/// file's `metrics` section ([`MetricsSpec`]) validated, its defaults resolved. The
/// default is the file's defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlatoonTest {
    /// Length W_f of the final window (s) over which claims 1–3 are judged. Default 5;
    /// 0 < `final_window_s` ≤ t_end.
    pub final_window_s: f64,
    /// Path-convergence tolerance (m): claim 1 holds if every |φ| in the final window is
    /// at most this. Default 0.1; 10⁻⁹ ≤ `tol_phi` ≤ 10⁶.
    pub tol_phi: f64,
    /// Common-speed tolerance (1/s): claim 2 needs the spread of ω̇ in the final window
    /// at most this. Default 0.05; 10⁻⁹ ≤ `tol_omega_dot` ≤ 10⁶.
    pub tol_omega_dot: f64,
    /// Smallest |ω̇| counted as moving (1/s), for claim 2. Default 0.5;
    /// 0 ≤ `min_speed` ≤ 10⁶ and at most the target's rate ν.
    pub min_speed: f64,
    /// Span W (s) of the mean rate (ω(t) − ω(t − W))/W claim 2 uses in place of the
    /// sampled ω̇; 0 for the sampled ω̇ (as the paper). Default 0;
    /// 0 ≤ `rate_window_s` ≤ `final_window_s`.
    pub rate_window_s: f64,
}

impl From<&MetricsSpec> for PlatoonTest {
    fn from(m: &MetricsSpec) -> Self {
        PlatoonTest {
            final_window_s: m.final_window_s,
            tol_phi: m.tol_phi,
            tol_omega_dot: m.tol_omega_dot,
            min_speed: m.min_speed,
            rate_window_s: m.rate_window_s,
        }
    }
}

impl Default for PlatoonTest {
    fn default() -> Self {
        PlatoonTest::from(&MetricsSpec::default())
    }
}

/// What the robots are, validated.
#[derive(Clone, Debug)]
pub enum Plant {
    /// ẋᵢ = uᵢ + dᵢ.
    SingleIntegrator,
    /// Vessels in a pool.
    Pool(Box<Pool>),
    /// Underwater vehicles in a basin.
    Tank(Box<Tank>),
}

impl Plant {
    /// The physics rates of a pool or tank; none for single integrators.
    pub fn rates(&self) -> Option<&Rates> {
        match self {
            Plant::SingleIntegrator => None,
            Plant::Pool(p) => Some(&p.rates),
            Plant::Tank(t) => Some(&t.rates),
        }
    }

    /// Seconds between guidance ticks: the rates' tick for pools and tanks; single
    /// integrators are guided at every sample, 1 / `sample_rate_hz`.
    pub fn tick_period(&self, sample_rate_hz: f64) -> f64 {
        self.rates().map_or(1.0 / sample_rate_hz, Rates::tick_period)
    }

    /// The walls of a pool or tank; none for single integrators (open plane).
    pub fn walls(&self) -> Option<crate::safety::Walls> {
        match self {
            Plant::SingleIntegrator => None,
            Plant::Pool(p) => Some(p.walls()),
            Plant::Tank(t) => Some(t.walls()),
        }
    }

    /// Initial heading (rad) of each vessel or vehicle; none for single integrators.
    pub fn headings(&self) -> &[f64] {
        match self {
            Plant::SingleIntegrator => &[],
            Plant::Pool(p) => &p.headings,
            Plant::Tank(t) => &t.headings,
        }
    }

    /// The water's currents (none for single integrators).
    pub fn currents(&self) -> &[crate::vessel::current::Current] {
        match self {
            Plant::SingleIntegrator => &[],
            Plant::Pool(p) => &p.currents,
            Plant::Tank(t) => &t.currents,
        }
    }

    /// The plant's section of the world file, for the field paths errors name; none
    /// for single integrators.
    pub(crate) fn fields(&self) -> Option<fields::Section> {
        match self {
            Plant::SingleIntegrator => None,
            Plant::Pool(_) => Some(fields::POOL),
            Plant::Tank(_) => Some(fields::TANK),
        }
    }

    /// The plant as summary.json names it: "single-integrator", "pool", "tank".
    pub fn label(&self) -> &'static str {
        match self {
            Plant::SingleIntegrator => "single-integrator",
            Plant::Pool(_) => "pool",
            Plant::Tank(_) => "tank",
        }
    }
}

/// A world ready to simulate: validated, with the robots' start resolved.
#[derive(Clone, Debug)]
pub struct World {
    /// The world file it was read from (names errors, resolves relative files).
    pub source: PathBuf,
    /// The world's name, as the file gives it (summary.json, reports, progress).
    pub name: String,
    /// The world file as resolved by validation: the start made `Explicit`, the seed
    /// the one used, relative files absolute. Not part of the model (every value a run
    /// uses is a field above or below): it is kept only to be written out, as
    /// `world.ron` ([`to_ron`]) and Python's `World.to_ron`, and to validate derived
    /// worlds again from it ([`with_safety_filter`], a log's start).
    pub resolved_file: WorldFile,
    /// The path f(ω).
    pub path: Path,
    /// The path's dimension, 2 or 3.
    pub dim: usize,
    /// xᵢ(0) (m), 0 beyond `dim`.
    pub positions: Vec<[f64; 3]>,
    /// ωᵢ(0).
    pub omegas: Vec<f64>,
    /// The guidance law.
    pub controller: Controller,
    /// How robots know ω*.
    pub estimator: Estimator,
    /// R, in ω.
    pub sensing_radius: f64,
    /// r, in ω.
    pub safety_radius: f64,
    /// s ν: the propagation sign s = ±1 times the target's rate ν (1 in the paper), so
    /// ω̇* = `direction`.
    pub direction: f64,
    /// ω*(0).
    pub omega_star0: f64,
    /// Disturbance terms, each resolved to its robots.
    pub disturbances: Vec<Disturbance>,
    /// (t, robot indices), ascending t
    pub breakdowns: Vec<(f64, Vec<usize>)>,
    /// Duration, solver tolerances and sampling.
    pub time: Timing,
    /// The platoon test's settings.
    pub metrics: PlatoonTest,
    /// The seed used (the file's, or the one given on the command line).
    pub seed: u64,
    /// What the robots are.
    pub plant: Plant,
    /// Hull clearance checks, if any.
    pub safety: Option<Safety>,
    /// The barrier safety filter, resolved (docs/model.md, "Barrier safety filter").
    pub barrier: Option<crate::safety::BarrierParams>,
    /// With `level: Thrust`: the thrust-level settings (then `barrier` holds the rest,
    /// and the filter runs in the pool plant, not at the guidance tick).
    pub thrust_barrier: Option<crate::safety::ThrustParams>,
    /// (ω₀, period) of the disturbance observer.
    pub observer: Option<(f64, f64)>,
    /// The work limits the world was validated against; the solver's step budget.
    pub limits: WorkLimits,
}

impl World {
    /// dᵢ(t): the sum of the disturbances acting on robot i.
    pub fn disturbance_at(&self, i: usize, t: f64) -> [f64; 3] {
        let mut v = [0.0; 3];
        for d in self.disturbances.iter().filter(|d| d.robots[i]) {
            let (a, _) = d.at(t);
            for j in 0..3 {
                v[j] += a[j];
            }
        }
        v
    }

    /// Number of robots.
    pub fn len(&self) -> usize {
        self.omegas.len()
    }
    /// Whether there are no robots (never, for a validated world).
    pub fn is_empty(&self) -> bool {
        self.omegas.is_empty()
    }
    /// The path-convergence gains kⱼ (1/s) of either controller.
    pub fn gains(&self) -> [f64; 3] {
        match &self.controller {
            Controller::Dgvf { k, .. } | Controller::FixedOrdering { k, .. } => *k,
        }
    }

    /// Integrator steps (accepted and rejected) this run may take: `limits.max_steps`
    /// shared among the robots.
    pub fn solver_step_budget(&self) -> u64 {
        (self.limits.max_steps / self.len().max(1) as u64).max(1)
    }
}
/// The same world with the default barrier safety filter (`safety_filter: Barrier()`),
/// or unchanged if it has a filter already (`run --safety-filter`).
pub fn with_safety_filter(w: &World) -> Result<World> {
    if w.barrier.is_some() {
        return Ok(w.clone());
    }
    let mut file = w.resolved_file.clone();
    file.safety_filter = Some(SafetyFilterSpec::Barrier(BarrierSpec::default()));
    LoadOptions::new()
        .seed(w.seed)
        .limits(w.limits)
        .check(false)
        .from_file(file, &w.source)
}

/// Serialise the resolved world file.
pub fn to_ron(file: &WorldFile) -> String {
    let cfg = ron::ser::PrettyConfig::new().depth_limit(4).struct_names(true);
    crate::config::ron_options()
        .to_string_pretty(file, cfg)
        .unwrap_or_else(|e| format!("// cannot serialise: {e}\n"))
}
