//! The world file's schema: the serde structures a world file (RON) is read into and
//! `world.ron` is written back from, with each field's default, unit and range.
//!
//! Not covered: checking the values (`validate`, which turns a [`WorldFile`] into a
//! [`super::World`]) and what they mean in the model (docs/model.md).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The world file as written by users (and as `world.ron` is written back, with the
/// robots' start resolved).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[serde(rename = "World")]
pub struct WorldFile {
    /// Name of the world, repeated in the reports. Required.
    pub name: String,
    /// Seed of the random start and of any other randomness: an integer
    /// 0 ≤ seed ≤ 2⁶⁴ − 1, default 0.
    #[serde(default, deserialize_with = "seed_de")]
    pub seed: u64,
    /// The path the platoon follows. Required.
    pub path: PathSpec,
    /// The robots' start: explicit or drawn from the seed. Required.
    pub robots: RobotsSpec,
    /// The guidance law and its gains. Required.
    pub controller: ControllerSpec,
    /// How robots know ω*. Default `Exact`.
    #[serde(default)]
    pub estimator: EstimatorSpec,
    /// The virtual target ω*: its start and direction. Default ω*(0) = 0, `Auto`.
    #[serde(default)]
    pub target: TargetSpec,
    /// Disturbance velocities dᵢ of single integrators. Default none.
    #[serde(default)]
    pub disturbances: Vec<DisturbanceSpec>,
    /// Breakdown events. Default none.
    #[serde(default)]
    pub events: Vec<EventSpec>,
    /// Duration, integrator tolerances and sampling rate. Required.
    pub time: TimeSpec,
    /// Settings of the platoon test (docs/model.md, "Definition 2, measured").
    /// Default [`MetricsSpec::default`].
    #[serde(default)]
    pub metrics: MetricsSpec,
    /// What the robots are: single integrators (default) or pool vessels on rapier2d.
    #[serde(default)]
    pub plant: PlantSpec,
    /// Disturbance observer feeding d̂ of the guidance law (docs/model.md, "Guidance
    /// for single integrators"; beyond the paper). Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observer: Option<ObserverSpec>,
    /// Hull clearance checks (pool worlds: on by default with the vessel's hull).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety: Option<SafetySpec>,
    /// A safety filter between guidance and the plant (docs/model.md, "Barrier safety
    /// filter"; beyond the paper). Default none; `platoon run --safety-filter` sets
    /// `Barrier()` for any world.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_filter: Option<SafetyFilterSpec>,
}

/// A safety filter (`safety_filter: Barrier(..)`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum SafetyFilterSpec {
    /// Barrier certificates on the commanded velocities (Wang, Ames, Egerstedt 2017).
    Barrier(BarrierSpec),
}

/// The barrier filter's settings; every field optional (docs/model.md, "Barrier safety
/// filter", gives the defaults' derivation).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields, rename = "Barrier")]
pub struct BarrierSpec {
    /// γ (1/s): a clearance h may shrink at most at γ h. Default: single integrators
    /// min(5, f_s) with f_s the sampling rate (the guarantee needs γ/f_s ≤ 1); vessels
    /// 1/lag. Range 10⁻³ ≤ γ ≤ 10³, and γ ≤ f_s for single integrators.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain: Option<f64>,
    /// Margin m (m) added to the enclosing radii. Default 0.02; 0 ≤ m ≤ 10.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
    /// The velocity-tracking lag (s) the default gain respects. Default: 0 for single
    /// integrators; for vessels the tracker's slowest time constant plus the motor lag,
    /// half a guidance period and the motion-capture latency. 0 ≤ lag ≤ 100.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lag: Option<f64>,
    /// ℓ (m), pool vessels only: the filtered point lies ℓ ahead of the hull's centre
    /// on its axis, so that surge and yaw rate move it in any direction (the
    /// Robotarium's unicycle form). Default 0.1; 0 < ℓ ≤ 10.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub look_ahead: Option<f64>,
    /// δ (m/s): bound of each robot's velocity error. Default: the world's disturbance
    /// bound (single integrators) or the currents' summed top speed (vessels);
    /// 0 ≤ δ ≤ 100.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disturbance: Option<f64>,
    /// δ_rel (m/s): bound of the difference of two robots' velocity errors, used on the
    /// pairs of robots the filter steers. Default: 2δ when `disturbance` is given;
    /// otherwise what the world's disturbances give: 0 for a term that acts alike on
    /// every robot (a uniform current or gust, a disturbance on `All`), twice its bound
    /// for any other. 0 ≤ δ_rel ≤ 200.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative_disturbance: Option<f64>,
    /// One program for the fleet instead of one per robot. Default false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub centralised: bool,
    /// Deadlock: filtered speed below this fraction of the nominal one. Default 0.1;
    /// 0 ≤ f ≤ 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deadlock_fraction: Option<f64>,
    /// Deadlock: for at least this long (s). Default 2; 0 < T ≤ 10⁶.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deadlock_time_s: Option<f64>,
    /// Where the filter acts: `Velocity` (the commanded velocity at each guidance tick;
    /// the default for single integrators and tank vehicles) or `Thrust` (pool vessels
    /// only, and their default: each vessel's wrench at each physics step, on the disc
    /// about the hull's centre; `crate::safety::ThrustBarrier`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level: Option<crate::safety::BarrierLevel>,
    /// a (m/s²), `level: Thrust` only: the braking of a pair's closing speed assumed by
    /// the barrier. Default 2; 10⁻² ≤ a ≤ 10².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub brake: Option<f64>,
    /// What bounds a hull for pairs, `level: Thrust` only: `Disc` (about its centre, the
    /// default) or `Capsule` (along its axis, radius 1.25 × the half width).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bound: Option<crate::safety::HullBound>,
}

/// What the robots are. Default `SingleIntegrator`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub enum PlantSpec {
    /// ẋᵢ = uᵢ + dᵢ (docs/model.md, "Guidance for single integrators").
    #[default]
    SingleIntegrator,
    /// USV hulls in a pool (docs/model.md, "Pool vessels").
    Pool(Box<PoolSpec>),
    /// Underwater vehicles in a basin on rapier3d (docs/model.md, "Underwater vehicles").
    Tank(Box<TankSpec>),
}

/// A basin of underwater vehicles simulated on rapier3d.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Tank")]
pub struct TankSpec {
    /// Vehicle file (`Vehicle(..)`), relative to the world file. Required.
    pub vehicle: String,
    /// Basin size (x, y, depth) in m; default (40, 20, 10); each in [0.1, 2000] m.
    #[serde(default = "default_tank_size")]
    pub size: (f64, f64, f64),
    /// Basin centre (m); default (0, 0, 0), so the surface is at z = depth/2;
    /// |center| ≤ 1000 m.
    #[serde(default)]
    pub center: (f64, f64, f64),
    /// Physics rate (Hz); default 200; 1 ≤ physics_hz ≤ 2000, a multiple of guidance_hz.
    #[serde(default = "default_physics_hz")]
    pub physics_hz: f64,
    /// Guidance rate (Hz); default 10.
    #[serde(default = "default_guidance_hz")]
    pub guidance_hz: f64,
    /// Noise and latency of the motion capture (position noise on x, y, z; heading
    /// noise on yaw). Default exact, no delay.
    #[serde(default)]
    pub mocap: MocapSpec,
    /// Water currents, added up (at most 16): the planar kinds act horizontally at every
    /// depth; `Uniform(.., vertical)`, `DepthShear` and 3D grids use the third
    /// dimension. Default none. Their summed top speed over the basin plus the tracker's
    /// max_speed must keep the quadratic damping resolved, D_q |ν_r| / M · dt ≤ 0.5
    /// (about 8.5 m/s for the BlueROV2 at 200 Hz).
    #[serde(default)]
    pub currents: Vec<crate::vessel::current::CurrentSpec>,
}

fn default_tank_size() -> (f64, f64, f64) {
    (40.0, 20.0, 10.0)
}

/// A pool of vessels simulated on rapier2d.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Pool")]
pub struct PoolSpec {
    /// Vessel file, relative to the world file. Required.
    pub vessel: String,
    /// Fields of the vessel file replaced for this world. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vessel_overrides: Option<crate::vessel::model::VesselOverrides>,
    /// Pool size (m), walls at ±size/2 around `center`; default (4, 4); each side in
    /// [0.1, 2000] m with the walls within ±1000 m of the origin (f32 resolution).
    #[serde(default = "default_pool_size")]
    pub size: (f64, f64),
    /// Pool centre (m); default (0, 0); |center| ≤ 1000 m.
    #[serde(default)]
    pub center: (f64, f64),
    /// Physics rate (Hz); default 200; 1 ≤ physics_hz ≤ 2000, ≥ guidance_hz, and fast
    /// enough that the vessel's rates (|l₁|, |l₄|, |l₆|, tracker rates) × dt ≤ 0.5.
    #[serde(default = "default_physics_hz")]
    pub physics_hz: f64,
    /// Guidance rate (Hz), a divisor of physics_hz; references held between ticks;
    /// default 10; 0.01 ≤ guidance_hz ≤ physics_hz.
    #[serde(default = "default_guidance_hz")]
    pub guidance_hz: f64,
    /// Noise and latency of the motion capture guidance sees. Default exact, no delay.
    #[serde(default)]
    pub mocap: MocapSpec,
    /// Water currents, added up. Default none (still water).
    #[serde(default)]
    pub currents: Vec<crate::vessel::current::CurrentSpec>,
    /// Impulsive pushes on vessels drawn from the seed. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pushes: Option<crate::world::faults::PushSpec>,
    /// One motor of one vessel with its thrust limits scaled. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_fault: Option<crate::world::faults::MotorFaultSpec>,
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

fn default_pool_size() -> (f64, f64) {
    (4.0, 4.0)
}
fn default_physics_hz() -> f64 {
    200.0
}
fn default_guidance_hz() -> f64 {
    10.0
}
fn default_observer_rate_hz() -> f64 {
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
    #[serde(default = "default_observer_rate_hz")]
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
    /// Pool worlds: probability that a vessel's fix is lost at a guidance tick (guidance
    /// then holds the last fix it had); default 0; 0 ≤ p ≤ 0.99. Drawn from the seed.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub dropout_probability: f64,
    /// Pool worlds: each tick's fix per vessel is older by a further U[0, jitter] s
    /// (rounded to physics steps); default 0; 0 ≤ jitter ≤ 1. Drawn from the seed.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub latency_jitter_s: f64,
}

/// The path f(ω) (docs/model.md, "Paths"); sizes in m, ω dimensionless.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum PathSpec {
    /// f = center + radius (cos 2πω/T, sin 2πω/T); T = `period`, default 2π.
    Circle {
        /// Radius ρ (m). Required.
        radius: f64,
        /// Centre (m). Default (0, 0).
        #[serde(default)]
        center: (f64, f64),
        /// Period T in ω. Default 2π.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        period: Option<f64>,
    },
    /// f = scale (cos ω, sin ω cos ω)/(1 + a sin²ω).
    Lemniscate {
        /// Scale a₀ (m). Default 0.8.
        #[serde(default = "default_lemniscate_scale")]
        scale: f64,
        /// Shape a (dimensionless). Default 0.3.
        #[serde(default = "default_lemniscate_a")]
        a: f64,
    },
    /// f = (ax cos(ω/2), ay cos(ω + π/2), az cos ω).
    Lissajous3d {
        /// Amplitude along x (m). Default 16.
        #[serde(default = "default_lissajous_ax")]
        ax: f64,
        /// Amplitude along y (m). Default 6.
        #[serde(default = "default_lissajous_ay")]
        ay: f64,
        /// Amplitude along z (m). Default 2.
        #[serde(default = "default_lissajous_az")]
        az: f64,
    },
    /// One expression in `w` per coordinate; `period` declares the path closed.
    Expression {
        /// x(w) (m). Required.
        x: String,
        /// y(w) (m). Required.
        y: String,
        /// z(w) (m); default none (a planar path).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        z: Option<String>,
        /// Period in w of a closed path; default none (an open path).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        period: Option<f64>,
        /// Named constants the expressions may use (not w, pi, e). Default none.
        #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
        params: BTreeMap<String, f64>,
    },
    /// Closed waterway through waypoints (2 or 3 coordinates each), ω ∈ [0, period).
    Waypoints {
        /// The waypoints (m), 3 to 10,000 of them. Required.
        points: Vec<Vec<f64>>,
        /// Period in ω. Default 2π.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        period: Option<f64>,
    },
}

fn default_lemniscate_scale() -> f64 {
    0.8
}
fn default_lemniscate_a() -> f64 {
    0.3
}
fn default_lissajous_ax() -> f64 {
    16.0
}
fn default_lissajous_ay() -> f64 {
    6.0
}
fn default_lissajous_az() -> f64 {
    2.0
}

/// The robots' start.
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
        /// Number of robots, 1 ≤ count ≤ 100,000. Required.
        count: usize,
        /// Lower corner of the box (m), one per axis, each |x| ≤ 10⁶. Required.
        box_min: Vec<f64>,
        /// Upper corner of the box (m), one per axis, each |x| ≤ 10⁶ and ≥ box_min.
        /// Required.
        box_max: Vec<f64>,
        /// Lowest ω(0), |ω| ≤ 10⁶. Required.
        omega_min: f64,
        /// Highest ω(0), |ω| ≤ 10⁶, with omega_max − omega_min ≥ min_gap·(count − 1).
        /// Required.
        omega_max: f64,
        /// Smallest ω gap between two robots, > r; default 1.1 r.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        min_gap: Option<f64>,
        /// Whether the box is an offset from f(ωᵢ) rather than absolute. Default false.
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        near_path: bool,
    },
}

/// One robot's start.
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

/// The guidance law (docs/model.md, "Guidance for single integrators").
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum ControllerSpec {
    /// The paper's DGVF guidance law: gains k (one per axis), c, sensing radius R,
    /// safety radius r.
    Dgvf {
        /// 1/s, one per axis, each in [10⁻⁶, 10³]. Required.
        k: Vec<f64>,
        /// 1/s, in [10⁻⁶, 10⁴]. Required.
        c: f64,
        /// R in ω, 0 < R ≤ 10³, with N·R ≤ 10⁴. Required.
        sensing_radius: f64,
        /// r in ω, 10⁻⁶ ≤ r < R, R − r ≥ 10⁻⁶·R. Required.
        safety_radius: f64,
    },
    /// Yao et al. fixed-ordering baseline: consensus on offsets ω*ᵢ = (i−1)·spacing
    /// over a fixed graph with gain kc. R and r only define the platoon band measured.
    FixedOrdering {
        /// 1/s, one per axis, each in [10⁻⁶, 10³]. Required.
        k: Vec<f64>,
        /// 1/s, in [10⁻⁶, 10⁴]. Required.
        kc: f64,
        /// ω offset between consecutive ids, |spacing| ≤ 10³. Required.
        spacing: f64,
        /// The consensus graph. Required.
        graph: GraphSpec,
        /// R in ω of the measured platoon band, as for `Dgvf`. Required.
        sensing_radius: f64,
        /// r in ω of the measured platoon band, as for `Dgvf`. Required.
        safety_radius: f64,
    },
}

/// A fixed undirected graph on the robots.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum GraphSpec {
    /// Each robot joined to the next, the last to the first.
    Ring,
    /// Each robot joined to the next.
    Chain,
    /// Every pair joined.
    Complete,
    /// 1-based robot id pairs.
    Edges(Vec<(usize, usize)>),
}

/// How robots know ω* (docs/model.md, "Estimator of the virtual target ω*").
/// Default `Exact`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub enum EstimatorSpec {
    /// ω̂ᵢ = ω* for every robot.
    #[default]
    Exact,
    /// The distributed estimator of the Remark on C3.
    Distributed {
        /// 1/s, in [10⁻⁶, 10³]. Required.
        gamma1: f64,
        /// 1/s, in [10⁻⁶, 10³]. Required.
        gamma2: f64,
        /// The communication graph. Required.
        graph: GraphSpec,
        /// 1-based ids of the robots with bᵢ = 1. Required.
        leaders: Vec<usize>,
        /// ω̂ᵢ(0); default ω*(0); |ω̂ᵢ(0)| ≤ 10⁶.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        omega_hat0: Option<f64>,
        /// ς̂ᵢ(0), the estimate of ω̇* (1/s); default 0; |ς̂ᵢ(0)| ≤ 10³.
        #[serde(default)]
        varsigma_hat0: f64,
    },
}

/// The virtual target ω*, with ω̇* = s ν.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Target")]
pub struct TargetSpec {
    /// ω*(0); default 0; |ω*(0)| ≤ 10⁶.
    #[serde(default)]
    pub omega0: f64,
    /// s: Auto is (−1)ⁿ as in the paper. Default `Auto`.
    #[serde(default)]
    pub direction: Direction,
    /// ν: the target's rate, ω̇* = s ν (1/s), which scales the guidance's feedforward
    /// terms with it, so a path can be followed at a speed a vehicle has. Default 1
    /// (the paper's); 10⁻³ ≤ ν ≤ 100. With ν < 1 set `metrics.min_speed` ≤ ν too.
    #[serde(default = "default_rate", skip_serializing_if = "is_paper_rate")]
    pub rate: f64,
}

impl Default for TargetSpec {
    fn default() -> Self {
        TargetSpec {
            omega0: 0.0,
            direction: Direction::Auto,
            rate: default_rate(),
        }
    }
}

fn default_rate() -> f64 {
    1.0
}

// the paper's rate is left out of a written world.ron (as the file had it)
fn is_paper_rate(r: &f64) -> bool {
    *r == 1.0
}

/// The propagation direction s = ±1 of ω*.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Default)]
pub enum Direction {
    /// (−1)ⁿ for an n-dimensional path, as in the paper.
    #[default]
    Auto,
    /// s = +1.
    Increasing,
    /// s = −1.
    Decreasing,
}

/// A disturbance velocity term dᵢ(t) acting on some robots.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Disturbance")]
pub struct DisturbanceSpec {
    /// The robots it acts on. Default `All`.
    #[serde(default)]
    pub robots: RobotSelection,
    /// Its form over time. Required.
    pub kind: DisturbanceKind,
}

/// A set of robots.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
pub enum RobotSelection {
    /// Every robot.
    #[default]
    All,
    /// 1-based ids.
    Only(Vec<usize>),
}

/// The form of a disturbance over time.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum DisturbanceKind {
    /// dᵢ = value (m/s, one per axis, each |d| ≤ 10³).
    Constant(Vec<f64>),
    /// dᵢ = offset + amplitude · sin(2π frequency_hz t + phase): amplitude and offset
    /// m/s (each |·| ≤ 10³), 0 ≤ frequency_hz ≤ 10³ Hz, |phase| ≤ 10⁶ rad (default 0).
    Sinusoid {
        /// m/s, one per axis. Required.
        amplitude: Vec<f64>,
        /// Hz. Required.
        frequency_hz: f64,
        /// rad. Default 0.
        #[serde(default)]
        phase: f64,
        /// m/s, one per axis. Default zero.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        offset: Option<Vec<f64>>,
    },
}

/// Something that happens during the run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum EventSpec {
    /// The robots stop moving at t (s, 0 ≤ t ≤ 10⁵) and leave every interaction
    /// (sensing and graphs); ids 1 … N.
    Breakdown {
        /// s. Required.
        t: f64,
        /// 1-based ids. Required.
        robots: Vec<usize>,
    },
}

/// Duration, integrator settings and sampling of a run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Time")]
pub struct TimeSpec {
    /// Simulated duration (s), required; 10⁻³ ≤ t_end ≤ 10⁵.
    pub t_end: f64,
    /// Relative tolerance; default 10⁻⁵; 10⁻¹⁰ ≤ rtol ≤ 0.1.
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Absolute tolerance; default 10⁻⁶; 10⁻¹² ≤ atol ≤ 1.
    #[serde(default = "default_atol")]
    pub atol: f64,
    /// Recorded samples per second (Hz); default 20; 10⁻³ ≤ rate ≤ 10⁴, and the
    /// trajectory within [`crate::config::WorkLimits::max_memory_bytes`].
    #[serde(default = "default_sample_rate_hz")]
    pub sample_rate_hz: f64,
    /// Largest integrator step (s); default none; 10⁻⁶ ≤ max_step ≤ 10⁵, and
    /// t_end / max_step × N within [`crate::config::WorkLimits::max_steps`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_step: Option<f64>,
}

fn default_rtol() -> f64 {
    1e-5
}
fn default_atol() -> f64 {
    1e-6
}
fn default_sample_rate_hz() -> f64 {
    20.0
}

/// Settings of the platoon test (docs/model.md, "Definition 2, measured").
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Metrics")]
pub struct MetricsSpec {
    /// Final window (s); default 5; 0 < window ≤ t_end.
    #[serde(default = "default_final_window_s")]
    pub final_window_s: f64,
    /// Path convergence tolerance (m); default 0.1; 10⁻⁹ ≤ tol ≤ 10⁶.
    #[serde(default = "default_tol_phi")]
    pub tol_phi: f64,
    /// Common-speed tolerance (1/s); default 0.05; 10⁻⁹ ≤ tol ≤ 10⁶.
    #[serde(default = "default_tol_omega_dot")]
    pub tol_omega_dot: f64,
    /// Smallest |ω̇| counted as moving (1/s); default 0.5; 0 ≤ min_speed ≤ 10⁶.
    #[serde(default = "default_min_speed")]
    pub min_speed: f64,
    /// Claim 2 on the mean rate (ω(t) − ω(t − W))/W over this span W (s) instead of the
    /// sampled ω̇; default 0 (the sampled ω̇, as the paper); 0 ≤ W ≤ final_window_s.
    /// Noisy motion capture makes the per-tick ω̇ of physical plants jitter; a span of
    /// about 1 s measures the platoon's common speed rather than the noise.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub rate_window_s: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn default_final_window_s() -> f64 {
    5.0
}
fn default_tol_phi() -> f64 {
    0.1
}
fn default_tol_omega_dot() -> f64 {
    0.05
}
fn default_min_speed() -> f64 {
    0.5
}

impl Default for MetricsSpec {
    fn default() -> Self {
        MetricsSpec {
            final_window_s: default_final_window_s(),
            tol_phi: default_tol_phi(),
            tol_omega_dot: default_tol_omega_dot(),
            min_speed: default_min_speed(),
            rate_window_s: 0.0,
        }
    }
}

/// Hull clearance settings of a world (`safety: (..)`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Safety")]
pub struct SafetySpec {
    /// A hull given here, or `Vessel("file")` to take it from a vessel file. Pool worlds
    /// default to their vessel's hull; single integrators need one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hull: Option<HullSource>,
    /// Clearance (m) at or below which two hulls (or a hull and a wall) are in contact,
    /// and a virtually safe pair counts as physically unsafe. Default 0 (touching);
    /// range [0, 1] m.
    #[serde(default)]
    pub margin: f64,
    /// Pairs closer than this (m) are listed with their minimum. Default 0.5; range
    /// [0, 100] m (it sets the broad phase's reach, hence the work per instant).
    #[serde(default = "default_report_distance")]
    pub report_distance: f64,
    /// A pair that comes within this clearance (m) without touching is a near miss.
    /// Default max(0.02, margin) (0.02 m is Rapier's prediction distance at its default
    /// length unit); range [margin, report_distance].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub near_miss_distance: Option<f64>,
    /// Monitoring rate (Hz) of single-integrator hulls; pool worlds monitor at their
    /// physics rate. Default 200; range [1, 10⁴] Hz.
    #[serde(default = "default_rate_hz")]
    pub rate_hz: f64,
}

fn default_report_distance() -> f64 {
    0.5
}

/// The near-miss band when a world gives none (m).
pub const DEFAULT_NEAR_MISS_DISTANCE: f64 = 0.02;

fn default_rate_hz() -> f64 {
    200.0
}

impl Default for SafetySpec {
    fn default() -> Self {
        SafetySpec {
            hull: None,
            margin: 0.0,
            report_distance: default_report_distance(),
            near_miss_distance: None,
            rate_hz: default_rate_hz(),
        }
    }
}

/// Where a hull comes from.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub enum HullSource {
    /// A hull written in the world file.
    Shape(crate::vessel::model::Hull),
    /// Path of a vessel file, relative to the world file.
    Vessel(String),
}
