//! World files (RON) and their validation into a [`World`] ready to simulate.
//!
//! A world names the path, the robots' start, the controller, the estimator of ω*,
//! disturbances, breakdown events, time and metric settings. Unknown fields are
//! rejected by name; every number must be finite; every rule breach is an
//! [`Error::Invalid`] naming the file and field. The commented example
//! `worlds/example.ron` documents every field.

pub(crate) mod conditions;
pub use conditions::{assess, Assessment, Facts, HullGuarantee, Verdict};

use crate::config::WorkLimits;
use crate::error::{num, Bound, Error, Result};
use crate::guidance::graph::Graph;
use crate::path::expr::Expr;
use crate::path::{Path, PeriodicSpline};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path as FsPath, PathBuf};

// ------------------------------------------------------------------ bounds

/// Documented ranges of the world file's numeric fields, checked at load (the error
/// names the field, the allowed range and the reason). They keep every product and
/// square finite, keep Rapier's f32 meaningful in pool worlds, and keep the work
/// bounded; `worlds/example.ron` repeats them beside each field.
pub mod bounds {
    use crate::error::Bound;

    /// Largest number of robots (Explicit or Random): state, sorting and the
    /// per-step work grow with N.
    pub const MAX_ROBOTS: usize = 100_000;
    /// Largest platoon span N·R (in ω): `check` integrates arc lengths over it.
    pub const MAX_PLATOON_SPAN: f64 = 1e4;
    /// Tries per robot of the random start before the box counts as too small.
    pub const RANDOM_TRIES: usize = 1000;

    pub const POSITION: Bound = Bound::sym(
        1e6,
        "x",
        "metres; beyond 10⁶ m squared distances and path errors lose the precision the controller needs",
    );
    pub const OMEGA: Bound = Bound::sym(
        1e6,
        "ω",
        "the virtual coordinate; beyond 10⁶ its rounding error grows past what the integrator's tolerances resolve and the step size collapses",
    );
    pub const GAIN_K: Bound = Bound::closed(
        1e-6,
        1e3,
        "k",
        "1/s, the path-convergence gain; below 10⁻⁶ 1/s convergence takes longer than any run, above 10³ 1/s the system is too stiff to integrate",
    );
    pub const GAIN_C: Bound = Bound::closed(
        1e-6,
        1e4,
        "c",
        "1/s, the coordination gain multiplies ω errors; larger values make the system too stiff to integrate",
    );
    pub const GAIN_KC: Bound = GAIN_C.named("kc");
    pub const SPACING: Bound = Bound::sym(
        1e3,
        "spacing",
        "ω offset between consecutive ids; offsets (i − j)·spacing must stay in the ω range",
    );
    pub const SENSING_RADIUS: Bound = Bound::above(
        0.0,
        1e3,
        "R",
        "in ω; the platoon span N·R must stay at most 10⁴ for check's arc lengths",
    );
    pub const SAFETY_RADIUS: Bound = Bound::closed(
        1e-6,
        1e3,
        "r",
        "in ω; below 10⁻⁶ the band (r, R) around a robot is finer than the integrator resolves",
    );
    pub const GAMMA1: Bound = Bound::closed(
        1e-6,
        1e3,
        "γ₁",
        "1/s, estimator gain; γ₁·λ(L+B) sets the fastest mode, larger values make the system too stiff to integrate",
    );
    pub const GAMMA2: Bound = GAMMA1.named("γ₂");
    pub const VARSIGMA: Bound = Bound::sym(1e3, "ς̂₀", "1/s, the initial estimate of dω*/dt (which is ±1)");
    pub const DISTURBANCE: Bound = Bound::sym(
        1e3,
        "d",
        "m/s; a drift of more than 10³ m/s leaves any path within a fraction of a second",
    );
    pub const FREQUENCY: Bound = Bound::closed(0.0, 1e3, "f", "Hz; each period costs the integrator several steps");
    pub const PHASE: Bound = Bound::sym(1e6, "phase", "rad; sin loses precision beyond");
    pub const T_END: Bound = Bound::closed(
        1e-3,
        1e5,
        "t_end",
        "s; the run's work grows with it (see also --max-steps)",
    );
    pub const RTOL: Bound = Bound::closed(
        1e-10,
        0.1,
        "rtol",
        "below 10⁻¹⁰ rounding errors dominate the error estimate and the step size collapses; above 0.1 the solution is not resolved",
    );
    pub const ATOL: Bound = Bound::closed(
        1e-12,
        1.0,
        "atol",
        "below 10⁻¹² rounding errors dominate the error estimate and the step size underflows; above 1 small states are not resolved",
    );
    pub const SAMPLE_RATE: Bound = Bound::closed(1e-3, 1e4, "sample_rate_hz", "Hz; the trajectory is kept in memory");
    pub const MAX_STEP: Bound = Bound::closed(1e-6, 1e5, "max_step", "s; each step costs work (see also --max-steps)");
    pub const WINDOW: Bound = Bound::above(0.0, 1e5, "final_window_s", "s; at most time.t_end");
    pub const TOLERANCE: Bound = Bound::closed(1e-9, 1e6, "tol", "a tolerance of the platoon test");
    pub const MIN_SPEED: Bound = Bound::closed(0.0, 1e6, "min_speed", "1/s, the smallest |ω̇| counted as moving");
    pub const BREAKDOWN_T: Bound = Bound::closed(0.0, 1e5, "t", "s, within the largest t_end");
    pub const OBSERVER_BANDWIDTH: Bound = Bound::closed(1e-6, 1e4, "ω₀", "1/s, the observer's error poles");
    pub const OBSERVER_RATE: Bound = Bound::closed(1e-3, 1e4, "rate_hz", "Hz; each tick restarts the integrator");
    pub const POOL_SIZE: Bound = Bound::closed(
        0.1,
        2e3,
        "size",
        "m; the walls must lie within ±1000 m of the origin, where Rapier's f32 still resolves 0.1 mm",
    );
    pub const POOL_CENTER: Bound = Bound::sym(
        1e3,
        "center",
        "m; the walls must lie within ±1000 m of the origin (f32 resolution)",
    );
    /// Largest |coordinate| of a pool wall (m).
    pub const POOL_EXTENT: f64 = 1e3;
    pub const PHYSICS_HZ: Bound = Bound::closed(
        1.0,
        2000.0,
        "physics_hz",
        "Hz; above 2 kHz a hull moves less per step than Rapier's f32 resolves across the pool, and the work grows with the rate",
    );
    pub const GUIDANCE_HZ: Bound = Bound::closed(0.01, 2000.0, "guidance_hz", "Hz, at most physics_hz");
    pub const POSITION_NOISE: Bound = Bound::closed(
        0.0,
        10.0,
        "position_noise_m",
        "m; larger noise makes −Kφ command speeds far beyond any vessel and collapses the guidance step size",
    );
    pub const HEADING_NOISE: Bound = Bound::closed(
        0.0,
        std::f64::consts::PI,
        "heading_noise_rad",
        "rad; at most a half turn",
    );
    pub const LATENCY: Bound = Bound::closed(0.0, 10.0, "latency_s", "s; the fixes of the latency are kept in memory");
    pub const HEADING: Bound = Bound::sym(100.0, "ψ", "rad; Rapier's f32 rotation loses precision beyond");
}

/// Bytes per recorded robot sample, in memory plus its line of trajectory.csv.
const SAMPLE_BYTES: f64 = 300.0;
/// The same for a pool vessel (vessel state columns too).
const POOL_SAMPLE_BYTES: f64 = 520.0;

// ---------------------------------------------------------------- file schema

/// The world file as written by users (and as `world.ron` is written back, with the
/// robots' start resolved).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[serde(rename = "World")]
pub struct WorldFile {
    pub name: String,
    /// Seed of the random start and of any other randomness: an integer
    /// 0 ≤ seed ≤ 2⁶⁴ − 1, default 0.
    #[serde(default, deserialize_with = "seed_de")]
    pub seed: u64,
    pub path: PathSpec,
    pub robots: RobotsSpec,
    pub controller: ControllerSpec,
    #[serde(default)]
    pub estimator: EstimatorSpec,
    #[serde(default)]
    pub target: TargetSpec,
    #[serde(default)]
    pub disturbances: Vec<DisturbanceSpec>,
    #[serde(default)]
    pub events: Vec<EventSpec>,
    pub time: TimeSpec,
    #[serde(default)]
    pub metrics: MetricsSpec,
    /// What the robots are: single integrators (default) or pool vessels on rapier2d.
    #[serde(default)]
    pub plant: PlantSpec,
    /// Disturbance observer feeding d̂ of eq. desired_law (beyond the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observer: Option<ObserverSpec>,
    /// Hull clearance checks (pool worlds: on by default with the vessel's hull).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety: Option<crate::safety::SafetySpec>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub enum PlantSpec {
    /// ẋᵢ = uᵢ + dᵢ (eq. kinetic_F).
    #[default]
    SingleIntegrator,
    /// USV hulls in a pool (SPEC §3).
    Pool(Box<PoolSpec>),
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Pool")]
pub struct PoolSpec {
    /// Vessel file, relative to the world file.
    pub vessel: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vessel_overrides: Option<crate::vessel::model::VesselOverrides>,
    /// Pool size (m), walls at ±size/2 around `center`; default (4, 4); each side in
    /// [0.1, 2000] m with the walls within ±1000 m of the origin (f32 resolution).
    #[serde(default = "d_pool_size")]
    pub size: (f64, f64),
    /// Pool centre (m); default (0, 0); |center| ≤ 1000 m.
    #[serde(default)]
    pub center: (f64, f64),
    /// Physics rate (Hz); default 200; 1 ≤ physics_hz ≤ 2000, ≥ guidance_hz, and fast
    /// enough that the vessel's rates (|l₁|, |l₄|, |l₆|, tracker rates) × dt ≤ 0.5.
    #[serde(default = "d_physics_hz")]
    pub physics_hz: f64,
    /// Guidance rate (Hz), a divisor of physics_hz; references held between ticks;
    /// default 10; 0.01 ≤ guidance_hz ≤ physics_hz.
    #[serde(default = "d_guidance_hz")]
    pub guidance_hz: f64,
    #[serde(default)]
    pub mocap: MocapSpec,
    #[serde(default)]
    pub currents: Vec<crate::vessel::current::CurrentSpec>,
}

/// The seed as a non-negative integer, with a message that says so (not "Expected comma").
fn seed_de<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<u64, D::Error> {
    struct V;
    impl serde::de::Visitor<'_> for V {
        type Value = u64;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("the seed: a non-negative integer (0 ≤ seed ≤ 2⁶⁴ − 1)")
        }
        fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<u64, E> {
            Ok(v)
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<u64, E> {
            u64::try_from(v).map_err(|_| {
                E::custom(format!(
                    "seed: {v}: the seed must be a non-negative integer (0 ≤ seed ≤ 2⁶⁴ − 1)"
                ))
            })
        }
        fn visit_u128<E: serde::de::Error>(self, v: u128) -> std::result::Result<u64, E> {
            u64::try_from(v).map_err(|_| {
                E::custom(format!(
                    "seed: {v}: the seed must be a non-negative integer (0 ≤ seed ≤ 2⁶⁴ − 1)"
                ))
            })
        }
        fn visit_i128<E: serde::de::Error>(self, v: i128) -> std::result::Result<u64, E> {
            u64::try_from(v).map_err(|_| {
                E::custom(format!(
                    "seed: {v}: the seed must be a non-negative integer (0 ≤ seed ≤ 2⁶⁴ − 1)"
                ))
            })
        }
        fn visit_f64<E: serde::de::Error>(self, v: f64) -> std::result::Result<u64, E> {
            // an integral float such as 7.0 is still a seed; 1.5 or 1e30 is not
            if v.fract() == 0.0 && (0.0..=9_007_199_254_740_992.0).contains(&v) {
                Ok(v as u64)
            } else {
                Err(E::custom(format!(
                    "seed: {}: the seed must be a non-negative integer (0 ≤ seed ≤ 2⁶⁴ − 1)",
                    crate::error::num(v)
                )))
            }
        }
    }
    d.deserialize_any(V)
}

fn d_pool_size() -> (f64, f64) {
    (4.0, 4.0)
}
fn d_physics_hz() -> f64 {
    200.0
}
fn d_guidance_hz() -> f64 {
    10.0
}

/// Extended state observer per robot: from measured positions x̃ and the commanded
/// velocity u it estimates the disturbance velocity d in ẋ = u + d,
/// x̂̇ = u + d̂ + 2ω₀(x̃ − x̂), d̂̇ = ω₀²(x̃ − x̂) (error poles at −ω₀, double), run at
/// `rate_hz` (Euler); guidance then commands u − d̂.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Observer")]
pub struct ObserverSpec {
    /// ω₀ (1/s), required; 10⁻⁶ ≤ ω₀ ≤ 10⁴ and ω₀·T ≤ 0.5 for the update period T.
    pub bandwidth: f64,
    /// Update rate (Hz) of single-integrator worlds (pool: the guidance rate); default
    /// 10; 10⁻³ ≤ rate_hz ≤ 10⁴.
    #[serde(default = "d_guidance_hz")]
    pub rate_hz: f64,
}

/// Motion-capture measurements fed to guidance: Gaussian noise (seeded) and latency.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields, rename = "Mocap")]
pub struct MocapSpec {
    /// Standard deviation of the position noise (m); default 0; 0 ≤ σ ≤ 10.
    #[serde(default)]
    pub position_noise_m: f64,
    /// Standard deviation of the heading noise (rad); default 0; 0 ≤ σ ≤ π.
    #[serde(default)]
    pub heading_noise_rad: f64,
    /// Latency of the fixes (s); default 0; 0 ≤ latency ≤ 10.
    #[serde(default)]
    pub latency_s: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum PathSpec {
    /// f = center + radius (cos 2πω/T, sin 2πω/T); T = `period`, default 2π.
    Circle {
        radius: f64,
        #[serde(default)]
        center: (f64, f64),
        #[serde(default, skip_serializing_if = "Option::is_none")]
        period: Option<f64>,
    },
    /// f = scale (cos ω, sin ω cos ω)/(1 + a sin²ω).
    Lemniscate {
        #[serde(default = "d_08")]
        scale: f64,
        #[serde(default = "d_03")]
        a: f64,
    },
    /// f = (ax cos(ω/2), ay cos(ω + π/2), az cos ω).
    Lissajous3d {
        #[serde(default = "d_16")]
        ax: f64,
        #[serde(default = "d_6")]
        ay: f64,
        #[serde(default = "d_2")]
        az: f64,
    },
    /// One expression in `w` per coordinate; `period` declares the path closed.
    Expression {
        x: String,
        y: String,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        z: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        period: Option<f64>,
        #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
        params: BTreeMap<String, f64>,
    },
    /// Closed waterway through waypoints (2 or 3 coordinates each), ω ∈ [0, period).
    Waypoints {
        points: Vec<Vec<f64>>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        period: Option<f64>,
    },
}

fn d_08() -> f64 {
    0.8
}
fn d_03() -> f64 {
    0.3
}
fn d_16() -> f64 {
    16.0
}
fn d_6() -> f64 {
    6.0
}
fn d_2() -> f64 {
    2.0
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum RobotsSpec {
    /// One entry per robot, ids 1, 2, … in this order.
    Explicit(Vec<RobotStart>),
    /// `count` robots, positions uniform in the box, ω uniform in [omega_min, omega_max]
    /// with every pair at least `min_gap` apart (default 1.1 r), so C1 holds. With
    /// `near_path: true` the box is an offset from each robot's own path point f(ωᵢ).
    /// Pool worlds redraw a robot whose hull would overlap another's or a wall (at
    /// most 1000 tries each; a start without overlaps is drawn as before).
    Random {
        /// 1 ≤ count ≤ 100,000.
        count: usize,
        /// m, one per axis, each |x| ≤ 10⁶; box_max ≥ box_min.
        box_min: Vec<f64>,
        box_max: Vec<f64>,
        /// |ω| ≤ 10⁶, with omega_max − omega_min ≥ min_gap·(count − 1).
        omega_min: f64,
        omega_max: f64,
        /// > r, default 1.1 r.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        min_gap: Option<f64>,
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        near_path: bool,
    },
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Robot")]
pub struct RobotStart {
    /// x_i(0) (m), one component per axis; each |x| ≤ 10⁶ m.
    pub position: Vec<f64>,
    /// ω_i(0), required; |ω| ≤ 10⁶.
    pub omega: f64,
    /// Initial heading ψ (rad) of a pool vessel; default 0; |ψ| ≤ 100 rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum ControllerSpec {
    /// The paper's DGVF (eq. desired_law): gains k (one per axis), c, sensing radius R,
    /// safety radius r.
    Dgvf {
        /// 1/s, one per axis, each in [10⁻⁶, 10³].
        k: Vec<f64>,
        /// 1/s, in [10⁻⁶, 10⁴].
        c: f64,
        /// R in ω, 0 < R ≤ 10³, with N·R ≤ 10⁴.
        sensing_radius: f64,
        /// r in ω, 10⁻⁶ ≤ r < R, R − r ≥ 10⁻⁶·R.
        safety_radius: f64,
    },
    /// Yao et al. fixed-ordering baseline: consensus on offsets ω*ᵢ = (i−1)·spacing
    /// over a fixed graph with gain kc. R and r only define the platoon band measured.
    FixedOrdering {
        /// 1/s, one per axis, each in [10⁻⁶, 10³].
        k: Vec<f64>,
        /// 1/s, in [10⁻⁶, 10⁴].
        kc: f64,
        /// ω offset between consecutive ids, |spacing| ≤ 10³.
        spacing: f64,
        graph: GraphSpec,
        sensing_radius: f64,
        safety_radius: f64,
    },
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum GraphSpec {
    Ring,
    Chain,
    Complete,
    /// 1-based robot id pairs.
    Edges(Vec<(usize, usize)>),
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub enum EstimatorSpec {
    /// ω̂ᵢ = ω* for every robot.
    #[default]
    Exact,
    /// The distributed estimator of the Remark on C3.
    Distributed {
        /// 1/s, in [10⁻⁶, 10³].
        gamma1: f64,
        /// 1/s, in [10⁻⁶, 10³].
        gamma2: f64,
        graph: GraphSpec,
        /// 1-based ids of the robots with bᵢ = 1.
        leaders: Vec<usize>,
        /// ω̂ᵢ(0); default ω*(0); |ω̂ᵢ(0)| ≤ 10⁶.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        omega_hat0: Option<f64>,
        /// ς̂ᵢ(0), the estimate of ω̇* (1/s); default 0; |ς̂ᵢ(0)| ≤ 10³.
        #[serde(default)]
        varsigma_hat0: f64,
    },
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields, rename = "Target")]
pub struct TargetSpec {
    /// ω*(0); default 0; |ω*(0)| ≤ 10⁶.
    #[serde(default)]
    pub omega0: f64,
    /// s: Auto is (−1)ⁿ as in the paper.
    #[serde(default)]
    pub direction: Direction,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Default)]
pub enum Direction {
    #[default]
    Auto,
    Increasing,
    Decreasing,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Disturbance")]
pub struct DisturbanceSpec {
    #[serde(default)]
    pub robots: RobotSelection,
    pub kind: DisturbanceKind,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
pub enum RobotSelection {
    #[default]
    All,
    /// 1-based ids.
    Only(Vec<usize>),
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum DisturbanceKind {
    /// dᵢ = value (m/s, one per axis, each |d| ≤ 10³).
    Constant(Vec<f64>),
    /// dᵢ = offset + amplitude · sin(2π frequency_hz t + phase): amplitude and offset
    /// m/s (each |·| ≤ 10³), 0 ≤ frequency_hz ≤ 10³ Hz, |phase| ≤ 10⁶ rad (default 0).
    Sinusoid {
        amplitude: Vec<f64>,
        frequency_hz: f64,
        #[serde(default)]
        phase: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        offset: Option<Vec<f64>>,
    },
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum EventSpec {
    /// The robots stop moving at t (s, 0 ≤ t ≤ 10⁵) and leave every interaction
    /// (sensing and graphs); ids 1 … N.
    Breakdown { t: f64, robots: Vec<usize> },
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Time")]
pub struct TimeSpec {
    /// Simulated duration (s), required; 10⁻³ ≤ t_end ≤ 10⁵.
    pub t_end: f64,
    /// Relative tolerance; default 10⁻⁵; 10⁻¹⁰ ≤ rtol ≤ 0.1.
    #[serde(default = "d_rtol")]
    pub rtol: f64,
    /// Absolute tolerance; default 10⁻⁶; 10⁻¹² ≤ atol ≤ 1.
    #[serde(default = "d_atol")]
    pub atol: f64,
    /// Recorded samples per second (Hz); default 20; 10⁻³ ≤ rate ≤ 10⁴, and the
    /// trajectory within [`WorkLimits::max_memory_bytes`].
    #[serde(default = "d_rate")]
    pub sample_rate_hz: f64,
    /// Largest integrator step (s); default none; 10⁻⁶ ≤ max_step ≤ 10⁵, and
    /// t_end / max_step × N within [`WorkLimits::max_steps`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_step: Option<f64>,
}

fn d_rtol() -> f64 {
    1e-5
}
fn d_atol() -> f64 {
    1e-6
}
fn d_rate() -> f64 {
    20.0
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Metrics")]
pub struct MetricsSpec {
    /// Final window (s); default 5; 0 < window ≤ t_end.
    #[serde(default = "d_window")]
    pub final_window_s: f64,
    /// Path convergence tolerance (m); default 0.1; 10⁻⁹ ≤ tol ≤ 10⁶.
    #[serde(default = "d_tol_phi")]
    pub tol_phi: f64,
    /// Common-speed tolerance (1/s); default 0.05; 10⁻⁹ ≤ tol ≤ 10⁶.
    #[serde(default = "d_tol_wdot")]
    pub tol_omega_dot: f64,
    /// Smallest |ω̇| counted as moving (1/s); default 0.5; 0 ≤ min_speed ≤ 10⁶.
    #[serde(default = "d_min_speed")]
    pub min_speed: f64,
}

fn d_window() -> f64 {
    5.0
}
fn d_tol_phi() -> f64 {
    0.1
}
fn d_tol_wdot() -> f64 {
    0.05
}
fn d_min_speed() -> f64 {
    0.5
}

impl Default for MetricsSpec {
    fn default() -> Self {
        MetricsSpec {
            final_window_s: d_window(),
            tol_phi: d_tol_phi(),
            tol_omega_dot: d_tol_wdot(),
            min_speed: d_min_speed(),
        }
    }
}

// ------------------------------------------------------------ validated world

/// The guidance law chosen by the world.
#[derive(Clone, Debug)]
pub enum Controller {
    Dgvf {
        k: [f64; 3],
        c: f64,
    },
    FixedOrdering {
        k: [f64; 3],
        kc: f64,
        spacing: f64,
        graph: Graph,
    },
}

/// How robots know ω*.
#[derive(Clone, Debug)]
pub enum Estimator {
    Exact,
    Distributed {
        gamma1: f64,
        gamma2: f64,
        graph: Graph,
        leaders: Vec<bool>,
        omega_hat0: f64,
        varsigma_hat0: f64,
    },
}

/// A disturbance term resolved to the robots it acts on.
#[derive(Clone, Debug)]
pub struct Disturbance {
    pub robots: Vec<bool>,
    pub offset: [f64; 3],
    pub amplitude: [f64; 3],
    /// rad/s
    pub omega: f64,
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
    pub vessel: crate::vessel::model::Vessel,
    pub size: [f64; 2],
    pub center: [f64; 2],
    pub physics_dt: f64,
    /// Physics steps per guidance tick.
    pub guidance_every: usize,
    pub mocap: MocapSpec,
    pub currents: Vec<crate::vessel::current::Current>,
    pub headings: Vec<f64>,
}

/// Hull clearance settings, validated.
#[derive(Clone, Debug)]
pub struct Safety {
    pub hull: crate::safety::HullShape,
    /// Plan-view outline of the hull (body frame, m), for figures.
    pub outline: Vec<[f64; 2]>,
    pub margin: f64,
    pub report_distance: f64,
    /// Near-miss band (m), ≥ margin.
    pub near_miss_distance: f64,
    /// Monitoring rate of single-integrator hulls (Hz); pool worlds use the physics rate.
    pub rate_hz: f64,
}

#[derive(Clone, Debug)]
pub enum Plant {
    SingleIntegrator,
    Pool(Box<Pool>),
}

/// A world ready to simulate: validated, with the robots' start resolved.
#[derive(Clone, Debug)]
pub struct World {
    pub source: PathBuf,
    /// The file with the start resolved to `Explicit` (what `world.ron` holds).
    pub file: WorldFile,
    pub path: Path,
    pub dim: usize,
    pub positions: Vec<[f64; 3]>,
    pub omegas: Vec<f64>,
    pub controller: Controller,
    pub estimator: Estimator,
    /// R and r
    pub sensing_radius: f64,
    pub safety_radius: f64,
    /// s = ±1
    pub direction: f64,
    pub omega_star0: f64,
    pub disturbances: Vec<Disturbance>,
    /// (t, robot indices), ascending t
    pub breakdowns: Vec<(f64, Vec<usize>)>,
    pub time: TimeSpec,
    pub metrics: MetricsSpec,
    pub seed: u64,
    pub plant: Plant,
    pub safety: Option<Safety>,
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

    pub fn len(&self) -> usize {
        self.omegas.len()
    }
    pub fn is_empty(&self) -> bool {
        self.omegas.is_empty()
    }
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

/// Read and parse a world file without checking the paper's conditions C1–C5
/// (`platoon check` reports those); `seed` overrides the file's seed. The default
/// [`WorkLimits`] apply, as for `run`.
pub fn load_unchecked(path: &FsPath, seed: Option<u64>) -> Result<World> {
    load_unchecked_with_limits(path, seed, &WorkLimits::default())
}

/// [`load_unchecked`] against the given work limits.
pub fn load_unchecked_with_limits(path: &FsPath, seed: Option<u64>, limits: &WorkLimits) -> Result<World> {
    if path.is_dir() {
        return Err(Error::Read {
            path: path.to_path_buf(),
            source: std::io::Error::other("is a directory, not a world file"),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_unchecked_with_limits(&text, path, seed, limits)
}

/// Parse world text; `path` is only used in messages.
pub fn parse_unchecked(text: &str, path: &FsPath, seed: Option<u64>) -> Result<World> {
    parse_unchecked_with_limits(text, path, seed, &WorkLimits::default())
}

/// [`parse_unchecked`] against the given work limits.
pub fn parse_unchecked_with_limits(text: &str, path: &FsPath, seed: Option<u64>, limits: &WorkLimits) -> Result<World> {
    let file: WorldFile = crate::config::parse_ron(text, path)?;
    from_file_with_limits(file, path, seed, limits)
}

/// Validate a world file already in memory (`path` resolves relative files and names errors).
pub fn from_file(file: WorldFile, path: &FsPath, seed: Option<u64>) -> Result<World> {
    from_file_with_limits(file, path, seed, &WorkLimits::default())
}

/// [`from_file`] against the given work limits.
pub fn from_file_with_limits(file: WorldFile, path: &FsPath, seed: Option<u64>, limits: &WorkLimits) -> Result<World> {
    Validator {
        path,
        sample_rate: file.time.sample_rate_hz,
        limits: *limits,
    }
    .world(file, seed)
}

/// Load a world and require the paper's conditions (the first failure is the error).
pub fn load(path: &FsPath, seed: Option<u64>) -> Result<World> {
    load_with_limits(path, seed, &WorkLimits::default())
}

/// [`load`] against the given work limits (`run --max-steps/--max-memory`).
pub fn load_with_limits(path: &FsPath, seed: Option<u64>, limits: &WorkLimits) -> Result<World> {
    let w = load_unchecked_with_limits(path, seed, limits)?;
    crate::world::conditions::assess(&w).require()?;
    Ok(w)
}

/// Serialise the resolved world file.
pub fn to_ron(file: &WorldFile) -> String {
    let cfg = ron::ser::PrettyConfig::new().depth_limit(4).struct_names(true);
    crate::config::ron_options()
        .to_string_pretty(file, cfg)
        .unwrap_or_else(|e| format!("// cannot serialise: {e}\n"))
}

struct Validator<'a> {
    path: &'a FsPath,
    sample_rate: f64,
    limits: WorkLimits,
}

/// What a random start needs to redraw a robot whose hull overlaps another's.
struct RandomDraw {
    rng: rand_chacha::ChaCha8Rng,
    lo: [f64; 3],
    hi: [f64; 3],
    count: usize,
    /// ω of each robot when the box is an offset from f(ωᵢ), else None.
    near_path: Option<Vec<[f64; 3]>>,
}

impl RandomDraw {
    /// A fresh position (and heading) for one robot, drawn from the same stream.
    fn redraw(&mut self, dim: usize) -> ([f64; 3], f64) {
        let mut p = [0.0; 3];
        for j in 0..dim {
            p[j] = self.lo[j] + (self.hi[j] - self.lo[j]) * self.rng.random::<f64>();
        }
        (p, std::f64::consts::PI * (2.0 * self.rng.random::<f64>() - 1.0))
    }
}

impl Validator<'_> {
    fn err(&self, field: impl Into<String>, msg: impl Into<String>) -> Error {
        Error::invalid(self.path, field, msg)
    }
    fn finite(&self, field: &str, x: f64) -> Result<f64> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(field, format!("{x} is not a finite number")))
        }
    }
    fn positive(&self, field: &str, x: f64) -> Result<f64> {
        self.finite(field, x)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(self.err(field, format!("{} must be > 0", num(x))))
        }
    }
    // kept for the path and safety checks, which other work is moving to ranges
    #[allow(dead_code)]
    fn non_negative(&self, field: &str, x: f64) -> Result<f64> {
        self.finite(field, x)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(self.err(field, format!("{} must be ≥ 0", num(x))))
        }
    }
    /// `x` within its documented range (the one helper every numeric field goes through).
    fn within(&self, field: &str, x: f64, b: &Bound) -> Result<f64> {
        b.check(self.path, field, x)
    }
    fn vector(&self, field: &str, v: &[f64], dim: usize) -> Result<[f64; 3]> {
        if v.len() != dim {
            return Err(self.err(
                field,
                format!("has {} components; the path is {dim}-dimensional", v.len()),
            ));
        }
        let mut out = [0.0; 3];
        for (j, x) in v.iter().enumerate() {
            out[j] = self.finite(&format!("{field}[{j}]"), *x)?;
        }
        Ok(out)
    }
    /// A vector whose every component lies in `b`.
    fn vector_within(&self, field: &str, v: &[f64], dim: usize, b: &Bound) -> Result<[f64; 3]> {
        let out = self.vector(field, v, dim)?;
        for (j, x) in out.iter().take(dim).enumerate() {
            self.within(&format!("{field}[{j}]"), *x, b)?;
        }
        Ok(out)
    }
    /// Refuse a run whose estimated work or memory exceeds the limits, naming the fields.
    fn work(&self, field: &str, what: &str, steps: f64, change: &str) -> Result<()> {
        let max = self.limits.max_steps as f64;
        if steps > max {
            return Err(self.err(
                field,
                format!(
                    "{what} ≈ {} solver steps × bodies, more than the limit {} (--max-steps); {change}",
                    num(steps.round()),
                    num(max)
                ),
            ));
        }
        Ok(())
    }
    fn robot_id(&self, field: &str, id: usize, n: usize) -> Result<usize> {
        if id == 0 || id > n {
            return Err(self.err(field, format!("robot id {id} is out of range; ids run from 1 to {n}")));
        }
        Ok(id - 1)
    }
    fn graph(&self, field: &str, g: &GraphSpec, n: usize) -> Result<Graph> {
        Ok(match g {
            GraphSpec::Ring => Graph::ring(n),
            GraphSpec::Chain => Graph::chain(n),
            GraphSpec::Complete => Graph::complete(n),
            GraphSpec::Edges(e) => {
                let mut edges = Vec::with_capacity(e.len());
                for (k, &(a, b)) in e.iter().enumerate() {
                    let f = format!("{field}.Edges[{k}]");
                    let (a, b) = (self.robot_id(&f, a, n)?, self.robot_id(&f, b, n)?);
                    if a == b {
                        return Err(self.err(f, format!("self-loop on robot {}; an edge joins two robots", a + 1)));
                    }
                    edges.push((a, b));
                }
                Graph::from_edges(n, &edges)
            }
        })
    }

    /// The path, every parameter within its documented range (bounds and reasons in
    /// [`crate::path`]: sizes in [LENGTH_MIN, LENGTH_MAX] m, periods in [PERIOD_MIN,
    /// PERIOD_MAX] and not so short that |f'| > DF_MAX or |f''| > DDF_MAX), then the
    /// sampled checks of [`crate::path::check`] (finite, closed, bounded, C² for
    /// expressions, not a point or a line). Work is O(samples), at most ~10⁵ evaluations.
    fn path(&self, spec: &PathSpec) -> Result<Path> {
        use crate::path as p;
        const TAU: f64 = 2.0 * std::f64::consts::PI;
        // at most the first 60 characters of an expression, quoted
        fn quote(src: &str) -> String {
            let shown: String = src.chars().take(60).collect();
            let more = if src.chars().count() > 60 { "…" } else { "" };
            format!("\"{shown}{more}\"")
        }
        let len = |field: &str, x: f64, why: &str| self.path_range(field, x, p::LENGTH_MIN, p::LENGTH_MAX, "m", why);
        let coord = |field: &str, x: f64| {
            self.path_range(
                field,
                x,
                -p::LENGTH_MAX,
                p::LENGTH_MAX,
                "m",
                "keeps squares finite and f32 positions at mm resolution",
            )
        };
        let period_of = |field: &str, t: Option<f64>, min: f64| -> Result<f64> {
            match t {
                Some(t) => self.path_range(
                    field,
                    t,
                    min.max(p::PERIOD_MIN),
                    p::PERIOD_MAX,
                    "(in w)",
                    "a shorter period makes |f'| or |f''| exceed their bounds; a longer one outgrows f64 resolution of w",
                ),
                None => Ok(TAU),
            }
        };
        let size_why = "smaller loses f32 resolution, larger overflows squares";
        let (path, variant, c2) = match spec {
            PathSpec::Circle { radius, center, period } => {
                let radius = len("path.Circle.radius", *radius, size_why)?;
                let center = [
                    coord("path.Circle.center.0", center.0)?,
                    coord("path.Circle.center.1", center.1)?,
                ];
                // |f'| = 2πρ/T ≤ DF_MAX and |f''| = ρ(2π/T)² ≤ DDF_MAX
                let tmin = (TAU * radius / p::DF_MAX).max(TAU * (radius / p::DDF_MAX).sqrt());
                let period = period_of("path.Circle.period", *period, tmin)?;
                (Path::Circle { radius, center, period }, "Circle", false)
            }
            PathSpec::Lemniscate { scale, a } => {
                let (alo, ahi) = p::LEMNISCATE_A;
                if *a <= -1.0 {
                    return Err(self.err(
                        "path.Lemniscate.a",
                        format!("{a} must be > −1 (the denominator 1 + a sin²ω vanishes); the allowed range is [{alo}, {ahi}]"),
                    ));
                }
                let a = self.path_range(
                    "path.Lemniscate.a",
                    *a,
                    alo,
                    ahi,
                    "",
                    "1 + a sin²w must stay ≥ 0.01, and the narrowest lobe (width ~1/√a) must be resolved",
                )?;
                let scale = len("path.Lemniscate.scale", *scale, size_why)?;
                (Path::Lemniscate { scale, a }, "Lemniscate", false)
            }
            PathSpec::Lissajous3d { ax, ay, az } => (
                Path::Lissajous3d {
                    ax: len("path.Lissajous3d.ax", *ax, size_why)?,
                    ay: len("path.Lissajous3d.ay", *ay, size_why)?,
                    az: len("path.Lissajous3d.az", *az, size_why)?,
                },
                "Lissajous3d",
                false,
            ),
            PathSpec::Expression {
                x,
                y,
                z,
                period,
                params,
            } => {
                for (k, v) in params {
                    self.finite(&format!("path.Expression.params.{k}"), *v)?;
                    if matches!(k.as_str(), "w" | "pi" | "e") {
                        return Err(self.err(
                            format!("path.Expression.params.{k}"),
                            "this name is reserved (w, pi, e)",
                        ));
                    }
                }
                let mut coords = Vec::new();
                for (name, src) in [("x", Some(x)), ("y", Some(y)), ("z", z.as_ref())] {
                    if let Some(src) = src {
                        let e = Expr::parse(src, params)
                            .map_err(|e| self.err(format!("path.Expression.{name}"), format!("{}: {e}", quote(src))))?;
                        coords.push(e);
                    }
                }
                let period = match period {
                    Some(t) => Some(period_of("path.Expression.period", Some(*t), 0.0)?),
                    None => None,
                };
                (Path::Expression { coords, period }, "Expression", true)
            }
            PathSpec::Waypoints { points, period } => {
                let field = "path.Waypoints.points";
                let n = points.len();
                if n < 3 {
                    return Err(self.err(
                        field,
                        format!("a closed waypoint path needs at least 3 points, got {n}"),
                    ));
                }
                if n > p::WAYPOINTS_MAX {
                    return Err(self.err(
                        field,
                        format!(
                            "a closed waypoint path takes at most {} points (the checks sample 8 per segment), got {n}",
                            p::WAYPOINTS_MAX
                        ),
                    ));
                }
                let dim = points[0].len();
                if dim != 2 && dim != 3 {
                    return Err(self.err(field, "each waypoint needs 2 or 3 coordinates"));
                }
                let mut pts = Vec::with_capacity(points.len());
                for (k, q) in points.iter().enumerate() {
                    let f = format!("{field}[{k}]");
                    let v = self.vector(&f, q, dim)?;
                    for j in 0..dim {
                        coord(&format!("{f}[{j}]"), v[j])?;
                    }
                    pts.push(v);
                }
                let period = period_of("path.Waypoints.period", *period, 0.0)?;
                let s = PeriodicSpline::new(&pts, dim, period).map_err(|m| self.err(field, m))?;
                (Path::Spline(s), "Waypoints", false)
            }
        };
        p::check(&path, c2).map_err(|e| {
            let field = match e.part {
                p::Part::Path => format!("path.{variant}"),
                p::Part::Period => format!("path.{variant}.period"),
                p::Part::Coord(j) => format!("path.Expression.{}", ["x", "y", "z"][j]),
            };
            let msg = match (e.part, spec) {
                (p::Part::Coord(j), PathSpec::Expression { x, y, z, .. }) => {
                    let src = [Some(x), Some(y), z.as_ref()][j].map_or("", |s| s.as_str());
                    format!("{}: {}", quote(src), e.msg)
                }
                _ => e.msg,
            };
            self.err(field, msg)
        })?;
        Ok(path)
    }

    /// `x` in [lo, hi] (finite), else an error naming the field, the range and why.
    fn path_range(&self, field: &str, x: f64, lo: f64, hi: f64, unit: &str, why: &str) -> Result<f64> {
        self.finite(field, x)?;
        if x >= lo && x <= hi {
            return Ok(x);
        }
        // plain digits for ordinary magnitudes, exponent form for extreme ones
        let num = |v: f64| {
            if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
                format!("{v}")
            } else {
                format!("{v:e}")
            }
        };
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        let what = if lo > 0.0 && x <= 0.0 {
            format!("{} must be > 0; the allowed range is", num(x))
        } else {
            format!("{} is outside the allowed range", num(x))
        };
        Err(self.err(field, format!("{what} [{}, {}]{unit} ({why})", num(lo), num(hi))))
    }

    fn world(&self, mut file: WorldFile, seed: Option<u64>) -> Result<World> {
        let seed = seed.unwrap_or(file.seed);
        file.seed = seed;
        let path = self.path(&file.path)?;
        let dim = path.dim();

        let (kv, r_big, r_small, cname) = match &file.controller {
            ControllerSpec::Dgvf {
                k,
                sensing_radius,
                safety_radius,
                ..
            } => (k, *sensing_radius, *safety_radius, "Dgvf"),
            ControllerSpec::FixedOrdering {
                k,
                sensing_radius,
                safety_radius,
                ..
            } => (k, *sensing_radius, *safety_radius, "FixedOrdering"),
        };
        let f = |s: &str| format!("controller.{cname}.{s}");
        let k = self.vector_within(&f("k"), kv, dim, &bounds::GAIN_K)?;
        let r_big = self.within(&f("sensing_radius"), r_big, &bounds::SENSING_RADIUS)?;
        let r_small = self.within(&f("safety_radius"), r_small, &bounds::SAFETY_RADIUS)?;
        if r_small >= r_big {
            return Err(self.err(
                f("safety_radius"),
                format!(
                    "r = {} must be smaller than sensing_radius R = {}",
                    num(r_small),
                    num(r_big)
                ),
            ));
        }
        if r_big - r_small < 1e-6 * r_big {
            return Err(self.err(
                f("safety_radius"),
                format!(
                    "r = {} and R = {}: the band R − r must be at least 10⁻⁶·R for α = 1/(σ − r) − 1/(R − r) to be resolved",
                    num(r_small),
                    num(r_big)
                ),
            ));
        }

        // robots
        let mut random: Option<RandomDraw> = None;
        let (mut positions, omegas, mut headings) = match &file.robots {
            RobotsSpec::Explicit(list) => {
                if list.is_empty() {
                    return Err(self.err("robots.Explicit", "needs at least one robot"));
                }
                let mut p = Vec::with_capacity(list.len());
                let mut w = Vec::with_capacity(list.len());
                let mut h = Vec::with_capacity(list.len());
                if list.len() > bounds::MAX_ROBOTS {
                    return Err(self.err(
                        "robots.Explicit",
                        format!(
                            "{} robots: at most {} are allowed (state and per-step work grow with N)",
                            list.len(),
                            bounds::MAX_ROBOTS
                        ),
                    ));
                }
                for (i, r) in list.iter().enumerate() {
                    let fp = format!("robots.Explicit[{i}].position");
                    p.push(self.vector_within(&fp, &r.position, dim, &bounds::POSITION)?);
                    w.push(self.within(&format!("robots.Explicit[{i}].omega"), r.omega, &bounds::OMEGA)?);
                    h.push(self.within(
                        &format!("robots.Explicit[{i}].heading"),
                        r.heading.unwrap_or(0.0),
                        &bounds::HEADING,
                    )?);
                }
                (p, w, h)
            }
            RobotsSpec::Random {
                count,
                box_min,
                box_max,
                omega_min,
                omega_max,
                min_gap,
                near_path,
            } => {
                if *count == 0 {
                    return Err(self.err("robots.Random.count", "must be ≥ 1"));
                }
                if *count > bounds::MAX_ROBOTS {
                    return Err(self.err(
                        "robots.Random.count",
                        format!(
                            "{count} is out of range; allowed 1 ≤ count ≤ {} (state and per-step work grow with N)",
                            bounds::MAX_ROBOTS
                        ),
                    ));
                }
                let lo = self.vector_within("robots.Random.box_min", box_min, dim, &bounds::POSITION)?;
                let hi = self.vector_within("robots.Random.box_max", box_max, dim, &bounds::POSITION)?;
                for j in 0..dim {
                    if hi[j] < lo[j] {
                        return Err(self.err(
                            format!("robots.Random.box_max[{j}]"),
                            format!("{} is below box_min {}", num(hi[j]), num(lo[j])),
                        ));
                    }
                }
                let wlo = self.within("robots.Random.omega_min", *omega_min, &bounds::OMEGA.named("omega_min"))?;
                let whi = self.within("robots.Random.omega_max", *omega_max, &bounds::OMEGA.named("omega_max"))?;
                let gap = match min_gap {
                    Some(g) => self.within("robots.Random.min_gap", *g, &bounds::OMEGA.named("min_gap"))?,
                    None => 1.1 * r_small,
                };
                if gap <= r_small {
                    return Err(self.err(
                        "robots.Random.min_gap",
                        format!("{} must exceed the safety radius r = {} (C1)", num(gap), num(r_small)),
                    ));
                }
                let need = gap * (*count as f64 - 1.0);
                if whi - wlo < need {
                    return Err(self.err(
                        "robots.Random.omega_max",
                        format!(
                            "[{}, {}] cannot hold {count} robots {} apart (C1 needs a span ≥ {})",
                            num(wlo),
                            num(whi),
                            num(gap),
                            num(need)
                        ),
                    ));
                }
                let (mut p, w, h, rng) = random_start(seed, *count, dim, lo, hi, wlo, whi, gap);
                let mut offsets = None;
                if *near_path {
                    let mut fs = Vec::with_capacity(w.len());
                    for (q, wi) in p.iter_mut().zip(&w) {
                        let f = path.eval(*wi).f;
                        for j in 0..dim {
                            q[j] += f[j];
                        }
                        fs.push(f);
                    }
                    offsets = Some(fs);
                }
                for (i, q) in p.iter().enumerate() {
                    for (j, x) in q.iter().take(dim).enumerate() {
                        if let Some(m) = bounds::POSITION.complaint(*x) {
                            return Err(self.err(
                                "robots.Random.near_path",
                                format!("robot {}'s start f(ωᵢ) + offset has coordinate {j} = {m}", i + 1),
                            ));
                        }
                    }
                }
                random = Some(RandomDraw {
                    rng,
                    lo,
                    hi,
                    count: *count,
                    near_path: offsets,
                });
                (p, w, h)
            }
        };
        let n = omegas.len();
        if n as f64 * r_big > bounds::MAX_PLATOON_SPAN {
            return Err(self.err(
                f("sensing_radius"),
                format!(
                    "the platoon span N·R = {n}·{} = {} exceeds {} (check integrates arc lengths over it); use fewer robots or a smaller R",
                    num(r_big),
                    num(n as f64 * r_big),
                    num(bounds::MAX_PLATOON_SPAN)
                ),
            ));
        }

        let controller = match &file.controller {
            ControllerSpec::Dgvf { c, .. } => Controller::Dgvf {
                k,
                c: self.within("controller.Dgvf.c", *c, &bounds::GAIN_C)?,
            },
            ControllerSpec::FixedOrdering { kc, spacing, graph, .. } => Controller::FixedOrdering {
                k,
                kc: self.within("controller.FixedOrdering.kc", *kc, &bounds::GAIN_KC)?,
                spacing: self.within("controller.FixedOrdering.spacing", *spacing, &bounds::SPACING)?,
                graph: self.graph("controller.FixedOrdering.graph", graph, n)?,
            },
        };

        let omega_star0 = self.within("target.omega0", file.target.omega0, &bounds::OMEGA.named("omega0"))?;
        let estimator = match &file.estimator {
            EstimatorSpec::Exact => Estimator::Exact,
            EstimatorSpec::Distributed {
                gamma1,
                gamma2,
                graph,
                leaders,
                omega_hat0,
                varsigma_hat0,
            } => {
                let g = self.graph("estimator.Distributed.graph", graph, n)?;
                let mut b = vec![false; n];
                for (k, id) in leaders.iter().enumerate() {
                    b[self.robot_id(&format!("estimator.Distributed.leaders[{k}]"), *id, n)?] = true;
                }
                Estimator::Distributed {
                    gamma1: self.within("estimator.Distributed.gamma1", *gamma1, &bounds::GAMMA1)?,
                    gamma2: self.within("estimator.Distributed.gamma2", *gamma2, &bounds::GAMMA2)?,
                    graph: g,
                    leaders: b,
                    omega_hat0: match omega_hat0 {
                        Some(v) => self.within(
                            "estimator.Distributed.omega_hat0",
                            *v,
                            &bounds::OMEGA.named("omega_hat0"),
                        )?,
                        None => omega_star0,
                    },
                    varsigma_hat0: self.within(
                        "estimator.Distributed.varsigma_hat0",
                        *varsigma_hat0,
                        &bounds::VARSIGMA,
                    )?,
                }
            }
        };
        let direction = match file.target.direction {
            Direction::Auto => {
                if dim % 2 == 0 {
                    1.0
                } else {
                    -1.0
                }
            }
            Direction::Increasing => 1.0,
            Direction::Decreasing => -1.0,
        };

        let mut disturbances = Vec::new();
        for (k, d) in file.disturbances.iter().enumerate() {
            let f = |s: &str| format!("disturbances[{k}].{s}");
            let mut robots = vec![false; n];
            match &d.robots {
                RobotSelection::All => robots.iter_mut().for_each(|r| *r = true),
                RobotSelection::Only(ids) => {
                    for (m, id) in ids.iter().enumerate() {
                        robots[self.robot_id(&format!("{}[{m}]", f("robots.Only")), *id, n)?] = true;
                    }
                }
            }
            let dist = match &d.kind {
                DisturbanceKind::Constant(v) => Disturbance {
                    robots,
                    offset: self.vector_within(&f("kind.Constant"), v, dim, &bounds::DISTURBANCE)?,
                    amplitude: [0.0; 3],
                    omega: 0.0,
                    phase: 0.0,
                },
                DisturbanceKind::Sinusoid {
                    amplitude,
                    frequency_hz,
                    phase,
                    offset,
                } => Disturbance {
                    robots,
                    offset: match offset {
                        Some(o) => self.vector_within(&f("kind.Sinusoid.offset"), o, dim, &bounds::DISTURBANCE)?,
                        None => [0.0; 3],
                    },
                    amplitude: self.vector_within(
                        &f("kind.Sinusoid.amplitude"),
                        amplitude,
                        dim,
                        &bounds::DISTURBANCE,
                    )?,
                    omega: 2.0
                        * std::f64::consts::PI
                        * self.within(&f("kind.Sinusoid.frequency_hz"), *frequency_hz, &bounds::FREQUENCY)?,
                    phase: self.within(&f("kind.Sinusoid.phase"), *phase, &bounds::PHASE)?,
                },
            };
            disturbances.push(dist);
        }

        let time = &file.time;
        self.within("time.t_end", time.t_end, &bounds::T_END)?;
        self.within("time.rtol", time.rtol, &bounds::RTOL)?;
        self.within("time.atol", time.atol, &bounds::ATOL)?;
        self.within("time.sample_rate_hz", time.sample_rate_hz, &bounds::SAMPLE_RATE)?;
        if let Some(h) = time.max_step {
            self.within("time.max_step", h, &bounds::MAX_STEP)?;
        }
        let m = &file.metrics;
        self.within("metrics.final_window_s", m.final_window_s, &bounds::WINDOW)?;
        self.within("metrics.tol_phi", m.tol_phi, &bounds::TOLERANCE.named("tol_phi"))?;
        self.within(
            "metrics.tol_omega_dot",
            m.tol_omega_dot,
            &bounds::TOLERANCE.named("tol_omega_dot"),
        )?;
        self.within("metrics.min_speed", m.min_speed, &bounds::MIN_SPEED)?;
        if m.final_window_s > time.t_end {
            return Err(self.err(
                "metrics.final_window_s",
                format!("{} exceeds time.t_end = {}", num(m.final_window_s), num(time.t_end)),
            ));
        }

        let mut breakdowns: Vec<(f64, Vec<usize>)> = Vec::new();
        for (k, e) in file.events.iter().enumerate() {
            let EventSpec::Breakdown { t, robots } = e;
            let t = self.within(&format!("events[{k}].Breakdown.t"), *t, &bounds::BREAKDOWN_T)?;
            let mut ids = Vec::new();
            for (m, id) in robots.iter().enumerate() {
                ids.push(self.robot_id(&format!("events[{k}].Breakdown.robots[{m}]"), *id, n)?);
            }
            breakdowns.push((t, ids));
        }
        breakdowns.sort_by(|a, b| a.0.total_cmp(&b.0));

        let plant = match &file.plant {
            PlantSpec::SingleIntegrator => Plant::SingleIntegrator,
            PlantSpec::Pool(p) => {
                if !file.disturbances.is_empty() {
                    return Err(self.err(
                        "disturbances",
                        "disturbances dᵢ act on single integrators; in a pool, water moves the hulls: use plant.Pool.currents",
                    ));
                }
                Plant::Pool(Box::new(self.pool(
                    p,
                    dim,
                    &mut positions,
                    &mut headings,
                    random.as_mut(),
                )?))
            }
        };
        // Resolve the start so world.ron repeats the run exactly.
        file.robots = RobotsSpec::Explicit(
            (0..n)
                .map(|i| RobotStart {
                    position: positions[i][..dim].to_vec(),
                    omega: omegas[i],
                    heading: matches!(file.plant, PlantSpec::Pool(_)).then_some(headings[i]),
                })
                .collect(),
        );

        let safety = self.safety(&file, &plant, dim)?;
        let observer = match &file.observer {
            None => None,
            Some(o) => {
                let w0 = self.within("observer.bandwidth", o.bandwidth, &bounds::OBSERVER_BANDWIDTH)?;
                let rate = self.within("observer.rate_hz", o.rate_hz, &bounds::OBSERVER_RATE)?;
                let period = match &plant {
                    Plant::Pool(p) => p.physics_dt * p.guidance_every as f64,
                    Plant::SingleIntegrator => 1.0 / rate,
                };
                if w0 * period > 0.5 {
                    return Err(self.err(
                        "observer.bandwidth",
                        format!(
                            "ω₀ = {} 1/s with a {} s update: ω₀·T must stay ≤ 0.5 for the discrete observer to be stable and accurate",
                            num(w0),
                            num(period)
                        ),
                    ));
                }
                Some((w0, period))
            }
        };
        self.budget(&file, &plant, n, &disturbances, observer)?;
        // world.ron is written elsewhere: make the files it refers to absolute.
        let dir = self.path.parent().unwrap_or(FsPath::new("."));
        let absolute = |f: &mut String| {
            if let Ok(p) = std::fs::canonicalize(dir.join(&*f)) {
                *f = p.to_string_lossy().into_owned();
            }
        };
        if let PlantSpec::Pool(p) = &mut file.plant {
            absolute(&mut p.vessel);
            for c in p.currents.iter_mut() {
                if let crate::vessel::current::CurrentSpec::Grid { file } = c {
                    absolute(file);
                }
            }
        }
        if let Some(crate::safety::SafetySpec {
            hull: Some(crate::safety::HullSource::Vessel(f)),
            ..
        }) = &mut file.safety
        {
            absolute(f);
        }
        Ok(World {
            source: self.path.to_path_buf(),
            path,
            dim,
            positions,
            omegas,
            controller,
            estimator,
            sensing_radius: r_big,
            safety_radius: r_small,
            direction,
            omega_star0,
            disturbances,
            breakdowns,
            time: file.time.clone(),
            metrics: file.metrics.clone(),
            seed,
            plant,
            safety,
            observer,
            limits: self.limits,
            file,
        })
    }

    fn safety(&self, file: &WorldFile, plant: &Plant, dim: usize) -> Result<Option<Safety>> {
        use crate::safety::{HullShape, HullSource, SafetySpec};
        let spec = match (&file.safety, plant) {
            (None, Plant::SingleIntegrator) => return Ok(None),
            (None, Plant::Pool(_)) => SafetySpec::default(),
            (Some(s), _) => s.clone(),
        };
        let range = |field: &str, x: f64, lo: f64, hi: f64, why: &str| {
            if x.is_finite() && (lo..=hi).contains(&x) {
                Ok(x)
            } else {
                Err(self.err(
                    format!("safety.{field}"),
                    format!("{x:e} is out of range; allowed {lo} ≤ {field} ≤ {hi} ({why})"),
                ))
            }
        };
        let margin = range(
            "margin",
            spec.margin,
            0.0,
            1.0,
            "m; a contact is a clearance at most this",
        )?;
        let report_distance = range(
            "report_distance",
            spec.report_distance,
            0.0,
            100.0,
            "m; it sets the broad phase's reach and so the work per instant",
        )?;
        let near_miss_distance = range(
            "near_miss_distance",
            spec.near_miss_distance
                .unwrap_or(crate::safety::DEFAULT_NEAR_MISS_DISTANCE.max(margin)),
            margin,
            report_distance.max(margin),
            "m; between the margin and the report distance",
        )?;
        let rate_hz = range(
            "rate_hz",
            spec.rate_hz,
            1.0,
            1e4,
            "Hz; single-integrator hulls are measured at this rate",
        )?;
        let hull = match (&spec.hull, plant) {
            (Some(HullSource::Shape(h)), _) => h.clone(),
            (Some(HullSource::Vessel(f)), _) => {
                let dir = self.path.parent().unwrap_or(FsPath::new("."));
                crate::vessel::model::Vessel::load(&dir.join(f), None, self.path)?
                    .file
                    .hull
            }
            (None, Plant::Pool(p)) => p.vessel.file.hull.clone(),
            (None, Plant::SingleIntegrator) => {
                return Err(self.err(
                    "safety.hull",
                    "single-integrator robots need a hull: Shape(Box(..)) or Vessel(\"file\")",
                ))
            }
        };
        if let crate::vessel::model::Hull::Box { length, width, height } = &hull {
            for (f, v) in [("length", length), ("width", width), ("height", height)] {
                self.positive(&format!("safety.hull.Box.{f}"), *v)?;
            }
        }
        let (outline, _) = crate::vessel::model::outline(&hull).map_err(|m| self.err("safety.hull", m))?;
        // planar worlds measure in the plane: a tall prism of the outline, so that the
        // penetration depth is the in-plane one (the height never separates coplanar hulls)
        let hull = if dim == 2 {
            HullShape::prism(&outline, &hull)
        } else {
            HullShape::new(&hull)
        }
        .map_err(|m| self.err("safety.hull", m))?;
        Ok(Some(Safety {
            hull,
            outline,
            margin,
            report_distance,
            near_miss_distance,
            rate_hz,
        }))
    }

    fn pool(
        &self,
        p: &PoolSpec,
        dim: usize,
        positions: &mut [[f64; 3]],
        headings: &mut [f64],
        random: Option<&mut RandomDraw>,
    ) -> Result<Pool> {
        if dim != 2 {
            return Err(self.err(
                "plant.Pool",
                format!("the pool is planar; the path is {dim}-dimensional"),
            ));
        }
        let dir = self.path.parent().unwrap_or(FsPath::new("."));
        if p.vessel.trim().is_empty() {
            return Err(self.err(
                "plant.Pool.vessel",
                "the vessel path is empty; give a vessel file relative to the world file, e.g. \"../vessels/huster-0.3.ron\"",
            ));
        }
        let vessel_path = dir.join(&p.vessel);
        if vessel_path.is_dir() {
            return Err(self.err(
                "plant.Pool.vessel",
                format!(
                    "\"{}\" is a directory; give a vessel file (RON) relative to the world file",
                    p.vessel
                ),
            ));
        }
        let vessel = crate::vessel::model::Vessel::load(&vessel_path, p.vessel_overrides.as_ref(), self.path)?;
        let size = [
            self.within("plant.Pool.size.0", p.size.0, &bounds::POOL_SIZE)?,
            self.within("plant.Pool.size.1", p.size.1, &bounds::POOL_SIZE)?,
        ];
        let center = [
            self.within("plant.Pool.center.0", p.center.0, &bounds::POOL_CENTER)?,
            self.within("plant.Pool.center.1", p.center.1, &bounds::POOL_CENTER)?,
        ];
        for j in 0..2 {
            let reach = center[j].abs() + 0.5 * size[j];
            if reach > bounds::POOL_EXTENT {
                return Err(self.err(
                    format!("plant.Pool.size.{j}"),
                    format!(
                        "walls at {} ± {} m reach {} m from the origin; at most {} m is allowed (Rapier's f32 resolution)",
                        num(center[j]),
                        num(0.5 * size[j]),
                        num(reach),
                        num(bounds::POOL_EXTENT)
                    ),
                ));
            }
        }
        let physics_hz = self.within("plant.Pool.physics_hz", p.physics_hz, &bounds::PHYSICS_HZ)?;
        let guidance_hz = self.within("plant.Pool.guidance_hz", p.guidance_hz, &bounds::GUIDANCE_HZ)?;
        if physics_hz < guidance_hz {
            return Err(self.err(
                "plant.Pool.physics_hz",
                format!(
                    "the physics step 1/{} s is longer than the guidance period 1/{} s; physics must run at least as fast as guidance",
                    num(physics_hz),
                    num(guidance_hz)
                ),
            ));
        }
        if self.sample_rate > physics_hz {
            return Err(self.err(
                "time.sample_rate_hz",
                format!(
                    "{} Hz: a pool world records at most once per physics step ({} Hz)",
                    num(self.sample_rate),
                    num(physics_hz)
                ),
            ));
        }
        let ratio = physics_hz / guidance_hz;
        if (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(self.err(
                "plant.Pool.guidance_hz",
                format!(
                    "{} Hz does not divide physics_hz = {} Hz; the guidance period must be a whole number of physics steps",
                    num(guidance_hz),
                    num(physics_hz)
                ),
            ));
        }
        // Rapier's step is explicit: the vessel's fastest rate times dt must stay small.
        let dt = 1.0 / physics_hz;
        let (l, g) = (&vessel.file.model, &vessel.file.tracker);
        for (name, rate) in [
            ("model.l1", -l.l1),
            ("model.l4", -l.l4),
            ("model.l6", -l.l6),
            ("tracker.surge_rate", g.surge_rate),
            ("tracker.yaw_rate_rate", g.yaw_rate_rate),
        ] {
            if rate * dt > 0.5 {
                return Err(self.err(
                    "plant.Pool.physics_hz",
                    format!(
                        "{} Hz is too slow for the vessel's {name} = {} 1/s: rate·dt = {} must stay ≤ 0.5 for Rapier's explicit step to be stable and accurate; raise physics_hz to at least {} Hz",
                        num(physics_hz),
                        num(rate),
                        num(rate * dt),
                        num((2.0 * rate).ceil())
                    ),
                ));
            }
        }
        let m = &p.mocap;
        self.within(
            "plant.Pool.mocap.position_noise_m",
            m.position_noise_m,
            &bounds::POSITION_NOISE,
        )?;
        self.within(
            "plant.Pool.mocap.heading_noise_rad",
            m.heading_noise_rad,
            &bounds::HEADING_NOISE,
        )?;
        self.within("plant.Pool.mocap.latency_s", m.latency_s, &bounds::LATENCY)?;
        let mut currents = Vec::new();
        let (wlo, whi) = (
            [center[0] - 0.5 * size[0], center[1] - 0.5 * size[1]],
            [center[0] + 0.5 * size[0], center[1] + 0.5 * size[1]],
        );
        for (k, c) in p.currents.iter().enumerate() {
            let field = format!("plant.Pool.currents[{k}]");
            let cur = crate::vessel::current::Current::from_spec(c, self.path, &field)?;
            // the water the hulls can meet: speeds the vessel model and f32 represent
            let top = cur.bound(wlo, whi);
            if let Some(msg) = crate::vessel::current::SPEED.complaint(top) {
                return Err(self.err(field, format!("the current's speed over the pool: {msg}")));
            }
            if let crate::vessel::current::Current::Gust { w, .. } = &cur {
                let f = w / (2.0 * std::f64::consts::PI);
                if f > 0.1 * physics_hz {
                    return Err(self.err(
                        format!("plant.Pool.currents[{k}].Gust.frequency_hz"),
                        format!(
                            "{} Hz is above a tenth of physics_hz = {} Hz: the physics would alias the gust",
                            num(f),
                            num(physics_hz)
                        ),
                    ));
                }
            }
            currents.push(cur);
        }
        // Geometry at the start: hull inside the pool, clear of the walls and of each other.
        let (lo, hi) = vessel.extent();
        if hi[0] - lo[0] >= size[0].min(size[1]) || hi[1] - lo[1] >= size[0].min(size[1]) {
            return Err(self.err(
                "plant.Pool.size",
                format!(
                    "the hull ({:.3} × {:.3} m) does not fit in the {} × {} m pool",
                    hi[0] - lo[0],
                    hi[1] - lo[1],
                    num(size[0]),
                    num(size[1])
                ),
            ));
        }
        self.place_hulls(&vessel, wlo, whi, positions, headings, random)?;
        Ok(Pool {
            vessel,
            size,
            center,
            physics_dt: dt,
            guidance_every: ratio.round() as usize,
            mocap: m.clone(),
            currents,
            headings: headings.to_vec(),
        })
    }

    /// Every hull inside the walls and clear of the others. A random start redraws a
    /// robot that fails (from the same stream, so a start without overlaps is drawn
    /// exactly as before); an explicit start is refused. A uniform grid of cells
    /// twice the hull's radius keeps this linear in the number of robots.
    fn place_hulls(
        &self,
        vessel: &crate::vessel::model::Vessel,
        wlo: [f64; 2],
        whi: [f64; 2],
        positions: &mut [[f64; 3]],
        headings: &mut [f64],
        mut random: Option<&mut RandomDraw>,
    ) -> Result<()> {
        let inside = |o: &[[f64; 2]]| {
            o.iter()
                .all(|q| q[0] > wlo[0] && q[0] < whi[0] && q[1] > wlo[1] && q[1] < whi[1])
        };
        let n = positions.len();
        if random.is_none() {
            // explicit: walls first, as the first error a user sees
            for i in 0..n {
                if !inside(&vessel.outline_at([positions[i][0], positions[i][1], headings[i]])) {
                    return Err(self.err(
                        format!("robots.Explicit[{i}].position"),
                        format!(
                            "vessel {} at ({:.3}, {:.3}) touches or crosses a wall of the pool [{}, {}] × [{}, {}]",
                            i + 1,
                            positions[i][0],
                            positions[i][1],
                            num(wlo[0]),
                            num(whi[0]),
                            num(wlo[1]),
                            num(whi[1])
                        ),
                    ));
                }
            }
        }
        let cell = (2.0 * vessel.bounding_radius()).max(1e-6);
        let key = |p: &[f64; 3]| ((p[0] / cell).floor() as i64, (p[1] / cell).floor() as i64);
        let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> = std::collections::HashMap::new();
        let mut outlines: Vec<Vec<[f64; 2]>> = Vec::with_capacity(n);
        for j in 0..n {
            let mut tries = 0;
            loop {
                let o = vessel.outline_at([positions[j][0], positions[j][1], headings[j]]);
                let (kx, ky) = key(&positions[j]);
                // the lowest id it overlaps, so messages do not depend on the grid
                let mut hit: Option<usize> = None;
                for dx in -1..=1 {
                    for dy in -1..=1 {
                        if let Some(v) = grid.get(&(kx + dx, ky + dy)) {
                            for &i in v {
                                if hit.is_none_or(|h| i < h) && crate::vessel::model::convex_overlap(&outlines[i], &o) {
                                    hit = Some(i);
                                }
                            }
                        }
                    }
                }
                let walls_ok = inside(&o);
                if walls_ok && hit.is_none() {
                    grid.entry((kx, ky)).or_default().push(j);
                    outlines.push(o);
                    break;
                }
                let Some(r) = random.as_deref_mut() else {
                    let i = hit.unwrap_or(0);
                    return Err(self.err(
                        format!("robots.Explicit[{j}].position"),
                        format!("vessels {} and {} start overlapping each other", i + 1, j + 1),
                    ));
                };
                tries += 1;
                if tries > bounds::RANDOM_TRIES {
                    return Err(self.err(
                        "robots.Random",
                        format!(
                            "could not place {} hulls clear of each other and of the walls in the box [{}, {}] × [{}, {}] ({} tries for robot {}); enlarge box_min/box_max or lower count",
                            r.count,
                            num(r.lo[0]),
                            num(r.hi[0]),
                            num(r.lo[1]),
                            num(r.hi[1]),
                            bounds::RANDOM_TRIES,
                            j + 1
                        ),
                    ));
                }
                let (mut q, h) = r.redraw(2);
                if let Some(f) = &r.near_path {
                    q[0] += f[j][0];
                    q[1] += f[j][1];
                }
                positions[j] = q;
                headings[j] = h;
            }
        }
        Ok(())
    }

    /// Work and memory of the run, estimated from the world (see [`WorkLimits`]).
    fn budget(
        &self,
        file: &WorldFile,
        plant: &Plant,
        n: usize,
        disturbances: &[Disturbance],
        observer: Option<(f64, f64)>,
    ) -> Result<()> {
        let t = &file.time;
        let nf = n as f64;
        let samples = t.t_end * t.sample_rate_hz + 2.0;
        let (per, history) = match plant {
            Plant::Pool(p) => {
                let lag = (p.mocap.latency_s / p.physics_dt).round();
                (POOL_SAMPLE_BYTES, (lag + p.guidance_every as f64 + 2.0) * nf * 40.0)
            }
            Plant::SingleIntegrator => (SAMPLE_BYTES, 0.0),
        };
        let traj = samples * nf * per;
        let max_mem = self.limits.max_memory_bytes as f64;
        let mb = |b: f64| num((b / 1e6).ceil());
        if traj + history > max_mem {
            let (field, change) = if history > traj {
                (
                    "plant.Pool.mocap.latency_s",
                    "lower the latency or physics_hz, or use fewer robots",
                )
            } else {
                (
                    "time.sample_rate_hz",
                    "lower time.sample_rate_hz or time.t_end, or use fewer robots",
                )
            };
            return Err(self.err(
                field,
                format!(
                    "the run would keep {} samples × {n} robots ({} MB{}) in memory, more than the limit {} MB (--max-memory); {change}",
                    num(samples.ceil()),
                    mb(traj),
                    if history > 0.0 {
                        format!(" plus {} MB of motion-capture history", mb(history))
                    } else {
                        String::new()
                    },
                    mb(max_mem)
                ),
            ));
        }
        match plant {
            Plant::Pool(p) => {
                let steps = (t.t_end / p.physics_dt).ceil() * nf;
                self.work(
                    "plant.Pool.physics_hz",
                    &format!(
                        "{} s at {} Hz for {n} vessels is",
                        num(t.t_end),
                        num(1.0 / p.physics_dt)
                    ),
                    steps,
                    "lower plant.Pool.physics_hz or time.t_end, or use fewer robots",
                )?;
            }
            Plant::SingleIntegrator => {
                // lower bounds on the integrator's steps, each from the field that forces it
                if let Some(h) = t.max_step {
                    self.work(
                        "time.max_step",
                        &format!("t_end / max_step = {} / {} for {n} robots is", num(t.t_end), num(h)),
                        (t.t_end / h).ceil() * nf,
                        "raise time.max_step or lower time.t_end",
                    )?;
                }
                for (k, d) in disturbances.iter().enumerate() {
                    // a sinusoid needs a few steps per period
                    let f = d.omega / (2.0 * std::f64::consts::PI);
                    self.work(
                        &format!("disturbances[{k}].kind.Sinusoid.frequency_hz"),
                        &format!(
                            "{} Hz over {} s (8 steps a period) for {n} robots is",
                            num(f),
                            num(t.t_end)
                        ),
                        8.0 * f * t.t_end * nf,
                        "lower the frequency or time.t_end",
                    )?;
                }
                if let Some((_, period)) = observer {
                    self.work(
                        "observer.rate_hz",
                        &format!("{} observer ticks for {n} robots is", num((t.t_end / period).ceil())),
                        (t.t_end / period).ceil() * nf,
                        "lower observer.rate_hz or time.t_end",
                    )?;
                }
            }
        }
        Ok(())
    }
}

/// Seeded start: positions uniform in the box; ω drawn uniformly among configurations
/// with all gaps ≥ `gap` (uniform order statistics shifted by k·gap), then shuffled so
/// the ordering is independent of the ids.
#[allow(clippy::too_many_arguments)]
fn random_start(
    seed: u64,
    n: usize,
    dim: usize,
    lo: [f64; 3],
    hi: [f64; 3],
    wlo: f64,
    whi: f64,
    gap: f64,
) -> (Vec<[f64; 3]>, Vec<f64>, Vec<f64>, rand_chacha::ChaCha8Rng) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let free = whi - wlo - gap * (n as f64 - 1.0);
    let mut w: Vec<f64> = (0..n).map(|_| wlo + free * rng.random::<f64>()).collect();
    w.sort_by(f64::total_cmp);
    for (k, v) in w.iter_mut().enumerate() {
        *v += gap * k as f64;
    }
    for i in (1..n).rev() {
        let j = rng.random_range(0..=i);
        w.swap(i, j);
    }
    let pos = (0..n)
        .map(|_| {
            let mut p = [0.0; 3];
            for j in 0..dim {
                p[j] = lo[j] + (hi[j] - lo[j]) * rng.random::<f64>();
            }
            p
        })
        .collect();
    let heading = (0..n)
        .map(|_| std::f64::consts::PI * (2.0 * rng.random::<f64>() - 1.0))
        .collect();
    (pos, w, heading, rng)
}
