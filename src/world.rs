//! World files (RON) and their validation into a [`World`] ready to simulate.
//!
//! A world names the path, the robots' start, the controller, the estimator of ω*,
//! disturbances, breakdown events, time and metric settings. Unknown fields are
//! rejected by name; every number must be finite; every rule breach is an
//! [`Error::Invalid`] naming the file and field. The commented example
//! `worlds/example.ron` documents every field.

use crate::error::{Error, Result};
use crate::expr::Expr;
use crate::graph::Graph;
use crate::path::{Path, PeriodicSpline};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path as FsPath, PathBuf};

// ---------------------------------------------------------------- file schema

/// The world file as written by users (and as `world.ron` is written back, with the
/// robots' start resolved).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
#[serde(rename = "World")]
pub struct WorldFile {
    pub name: String,
    #[serde(default)]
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
    pub vessel_overrides: Option<crate::vessel::VesselOverrides>,
    /// Pool size (m), walls at ±size/2 around `center`.
    #[serde(default = "d_pool_size")]
    pub size: (f64, f64),
    #[serde(default)]
    pub center: (f64, f64),
    /// Physics rate (Hz).
    #[serde(default = "d_physics_hz")]
    pub physics_hz: f64,
    /// Guidance rate (Hz), a divisor of physics_hz; references held between ticks.
    #[serde(default = "d_guidance_hz")]
    pub guidance_hz: f64,
    #[serde(default)]
    pub mocap: MocapSpec,
    #[serde(default)]
    pub currents: Vec<crate::current::CurrentSpec>,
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
    /// ω₀ (1/s)
    pub bandwidth: f64,
    #[serde(default = "d_guidance_hz")]
    pub rate_hz: f64,
}

/// Motion-capture measurements fed to guidance: Gaussian noise (seeded) and latency.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields, rename = "Mocap")]
pub struct MocapSpec {
    #[serde(default)]
    pub position_noise_m: f64,
    #[serde(default)]
    pub heading_noise_rad: f64,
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
    Random {
        count: usize,
        box_min: Vec<f64>,
        box_max: Vec<f64>,
        omega_min: f64,
        omega_max: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        min_gap: Option<f64>,
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        near_path: bool,
    },
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Robot")]
pub struct RobotStart {
    pub position: Vec<f64>,
    pub omega: f64,
    /// Initial heading ψ (rad) of a pool vessel; default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum ControllerSpec {
    /// The paper's DGVF (eq. desired_law): gains k (one per axis), c, sensing radius R,
    /// safety radius r.
    Dgvf {
        k: Vec<f64>,
        c: f64,
        sensing_radius: f64,
        safety_radius: f64,
    },
    /// Yao et al. fixed-ordering baseline: consensus on offsets ω*ᵢ = (i−1)·spacing
    /// over a fixed graph with gain kc. R and r only define the platoon band measured.
    FixedOrdering {
        k: Vec<f64>,
        kc: f64,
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
        gamma1: f64,
        gamma2: f64,
        graph: GraphSpec,
        /// 1-based ids of the robots with bᵢ = 1.
        leaders: Vec<usize>,
        /// ω̂ᵢ(0); default ω*(0).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        omega_hat0: Option<f64>,
        /// ς̂ᵢ(0), the estimate of ω̇*; default 0.
        #[serde(default)]
        varsigma_hat0: f64,
    },
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields, rename = "Target")]
pub struct TargetSpec {
    /// ω*(0)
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
    /// dᵢ = value (m/s, one per axis).
    Constant(Vec<f64>),
    /// dᵢ = offset + amplitude · sin(2π frequency_hz t + phase).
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
    /// The robots stop moving at t and leave every interaction (sensing and graphs).
    Breakdown { t: f64, robots: Vec<usize> },
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Time")]
pub struct TimeSpec {
    pub t_end: f64,
    #[serde(default = "d_rtol")]
    pub rtol: f64,
    #[serde(default = "d_atol")]
    pub atol: f64,
    #[serde(default = "d_rate")]
    pub sample_rate_hz: f64,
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
    #[serde(default = "d_window")]
    pub final_window_s: f64,
    #[serde(default = "d_tol_phi")]
    pub tol_phi: f64,
    #[serde(default = "d_tol_wdot")]
    pub tol_omega_dot: f64,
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
    pub vessel: crate::vessel::Vessel,
    pub size: [f64; 2],
    pub center: [f64; 2],
    pub physics_dt: f64,
    /// Physics steps per guidance tick.
    pub guidance_every: usize,
    pub mocap: MocapSpec,
    pub currents: Vec<crate::current::Current>,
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
}

/// Read and parse a world file without checking the paper's conditions C1–C5
/// (`platoon check` reports those); `seed` overrides the file's seed.
pub fn load_unchecked(path: &FsPath, seed: Option<u64>) -> Result<World> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_unchecked(&text, path, seed)
}

/// Parse world text; `path` is only used in messages.
pub fn parse_unchecked(text: &str, path: &FsPath, seed: Option<u64>) -> Result<World> {
    let file: WorldFile = ron_options().from_str(text).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        line: e.position.line,
        col: e.position.col,
        msg: e.code.to_string(),
    })?;
    Validator {
        path,
        sample_rate: file.time.sample_rate_hz,
    }
    .world(file, seed)
}

/// Validate a world file already in memory (`path` resolves relative files and names errors).
pub fn from_file(file: WorldFile, path: &FsPath, seed: Option<u64>) -> Result<World> {
    Validator {
        path,
        sample_rate: file.time.sample_rate_hz,
    }
    .world(file, seed)
}

/// Load a world and require the paper's conditions (the first failure is the error).
pub fn load(path: &FsPath, seed: Option<u64>) -> Result<World> {
    let w = load_unchecked(path, seed)?;
    crate::conditions::assess(&w).require()?;
    Ok(w)
}

/// RON options shared by every file the crate reads: `Some(..)` may be omitted.
pub fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(
        ron::extensions::Extensions::IMPLICIT_SOME | ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES,
    )
}

/// Serialise the resolved world file.
pub fn to_ron(file: &WorldFile) -> String {
    let cfg = ron::ser::PrettyConfig::new().depth_limit(4).struct_names(true);
    ron_options()
        .to_string_pretty(file, cfg)
        .unwrap_or_else(|e| format!("// cannot serialise: {e}\n"))
}

struct Validator<'a> {
    path: &'a FsPath,
    sample_rate: f64,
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
            Err(self.err(field, format!("{x} must be > 0")))
        }
    }
    fn non_negative(&self, field: &str, x: f64) -> Result<f64> {
        self.finite(field, x)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(self.err(field, format!("{x} must be ≥ 0")))
        }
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

    fn path(&self, spec: &PathSpec) -> Result<Path> {
        Ok(match spec {
            PathSpec::Circle { radius, center, period } => {
                let period = match period {
                    Some(t) => self.positive("path.Circle.period", *t)?,
                    None => 2.0 * std::f64::consts::PI,
                };
                Path::Circle {
                    radius: self.positive("path.Circle.radius", *radius)?,
                    center: [
                        self.finite("path.Circle.center.0", center.0)?,
                        self.finite("path.Circle.center.1", center.1)?,
                    ],
                    period,
                }
            }
            PathSpec::Lemniscate { scale, a } => {
                let a = self.finite("path.Lemniscate.a", *a)?;
                if a <= -1.0 {
                    return Err(self.err(
                        "path.Lemniscate.a",
                        format!("{a} must be > −1 (the denominator 1 + a sin²ω vanishes)"),
                    ));
                }
                Path::Lemniscate {
                    scale: self.positive("path.Lemniscate.scale", *scale)?,
                    a,
                }
            }
            PathSpec::Lissajous3d { ax, ay, az } => Path::Lissajous3d {
                ax: self.positive("path.Lissajous3d.ax", *ax)?,
                ay: self.positive("path.Lissajous3d.ay", *ay)?,
                az: self.positive("path.Lissajous3d.az", *az)?,
            },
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
                        let e = Expr::parse(src, params).map_err(|e| {
                            self.err(format!("path.Expression.{name}"), {
                                let shown: String = src.chars().take(60).collect();
                                let more = if src.chars().count() > 60 { "…" } else { "" };
                                format!("\"{shown}{more}\": {e}")
                            })
                        })?;
                        coords.push(e);
                    }
                }
                let period = match period {
                    Some(t) => Some(self.positive("path.Expression.period", *t)?),
                    None => None,
                };
                let p = Path::Expression { coords, period };
                // Every coordinate must be finite where robots may go; a declared period must hold.
                let span = period.unwrap_or(20.0);
                for k in 0..=256 {
                    let w = span * k as f64 / 256.0;
                    let a = p.eval(w);
                    if !(a.f.iter().chain(&a.df).chain(&a.ddf)).all(|v| v.is_finite()) {
                        return Err(self.err("path.Expression", format!("f, f' or f'' is not finite at w = {w}")));
                    }
                    if let Some(t) = period {
                        let b = p.eval(w + t);
                        let gap = (0..3).map(|j| (a.f[j] - b.f[j]).abs()).fold(0.0, f64::max);
                        if gap > 1e-9 * (1.0 + crate::path::norm(&a.f)) {
                            return Err(self.err(
                                "path.Expression.period",
                                format!("f(w + {t}) differs from f(w) by {gap:.3e} at w = {w}: the path is not closed with this period"),
                            ));
                        }
                    }
                }
                p
            }
            PathSpec::Waypoints { points, period } => {
                if points.len() < 3 {
                    return Err(self.err(
                        "path.Waypoints.points",
                        format!("a closed waypoint path needs at least 3 points, got {}", points.len()),
                    ));
                }
                let dim = points[0].len();
                if dim != 2 && dim != 3 {
                    return Err(self.err("path.Waypoints.points", "each waypoint needs 2 or 3 coordinates"));
                }
                let mut pts = Vec::with_capacity(points.len());
                for (k, p) in points.iter().enumerate() {
                    pts.push(self.vector(&format!("path.Waypoints.points[{k}]"), p, dim)?);
                }
                let period = match period {
                    Some(t) => self.positive("path.Waypoints.period", *t)?,
                    None => 2.0 * std::f64::consts::PI,
                };
                Path::Spline(PeriodicSpline::new(&pts, dim, period).map_err(|m| self.err("path.Waypoints.points", m))?)
            }
        })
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
        let k = self.vector(&f("k"), kv, dim)?;
        for (j, kj) in k.iter().take(dim).enumerate() {
            self.positive(&format!("{}[{j}]", f("k")), *kj)?;
        }
        let r_big = self.positive(&f("sensing_radius"), r_big)?;
        let r_small = self.positive(&f("safety_radius"), r_small)?;
        if r_small >= r_big {
            return Err(self.err(
                f("safety_radius"),
                format!("r = {r_small} must be smaller than sensing_radius R = {r_big}"),
            ));
        }

        // robots
        let (positions, omegas, mut headings) = match &file.robots {
            RobotsSpec::Explicit(list) => {
                if list.is_empty() {
                    return Err(self.err("robots.Explicit", "needs at least one robot"));
                }
                let mut p = Vec::with_capacity(list.len());
                let mut w = Vec::with_capacity(list.len());
                let mut h = Vec::with_capacity(list.len());
                for (i, r) in list.iter().enumerate() {
                    p.push(self.vector(&format!("robots.Explicit[{i}].position"), &r.position, dim)?);
                    w.push(self.finite(&format!("robots.Explicit[{i}].omega"), r.omega)?);
                    h.push(self.finite(&format!("robots.Explicit[{i}].heading"), r.heading.unwrap_or(0.0))?);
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
                if *count > 10_000_000 {
                    return Err(self.err(
                        "robots.Random.count",
                        format!("{count}: at most 10⁷ robots are allowed"),
                    ));
                }
                let lo = self.vector("robots.Random.box_min", box_min, dim)?;
                let hi = self.vector("robots.Random.box_max", box_max, dim)?;
                for j in 0..dim {
                    if hi[j] < lo[j] {
                        return Err(self.err(
                            format!("robots.Random.box_max[{j}]"),
                            format!("{} is below box_min {}", hi[j], lo[j]),
                        ));
                    }
                }
                let wlo = self.finite("robots.Random.omega_min", *omega_min)?;
                let whi = self.finite("robots.Random.omega_max", *omega_max)?;
                let gap = match min_gap {
                    Some(g) => self.positive("robots.Random.min_gap", *g)?,
                    None => 1.1 * r_small,
                };
                if gap <= r_small {
                    return Err(self.err(
                        "robots.Random.min_gap",
                        format!("{gap} must exceed the safety radius r = {r_small} (C1)"),
                    ));
                }
                let need = gap * (*count as f64 - 1.0);
                if whi - wlo < need {
                    return Err(self.err(
                        "robots.Random.omega_max",
                        format!("[{wlo}, {whi}] cannot hold {count} robots {gap} apart (C1 needs a span ≥ {need})"),
                    ));
                }
                let (mut p, w, h) = random_start(seed, *count, dim, lo, hi, wlo, whi, gap);
                if *near_path {
                    for (q, wi) in p.iter_mut().zip(&w) {
                        let f = path.eval(*wi).f;
                        for j in 0..dim {
                            q[j] += f[j];
                        }
                    }
                }
                (p, w, h)
            }
        };
        let n = omegas.len();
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

        let controller = match &file.controller {
            ControllerSpec::Dgvf { c, .. } => Controller::Dgvf {
                k,
                c: self.positive("controller.Dgvf.c", *c)?,
            },
            ControllerSpec::FixedOrdering { kc, spacing, graph, .. } => Controller::FixedOrdering {
                k,
                kc: self.positive("controller.FixedOrdering.kc", *kc)?,
                spacing: self.finite("controller.FixedOrdering.spacing", *spacing)?,
                graph: self.graph("controller.FixedOrdering.graph", graph, n)?,
            },
        };

        let omega_star0 = self.finite("target.omega0", file.target.omega0)?;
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
                    gamma1: self.positive("estimator.Distributed.gamma1", *gamma1)?,
                    gamma2: self.positive("estimator.Distributed.gamma2", *gamma2)?,
                    graph: g,
                    leaders: b,
                    omega_hat0: match omega_hat0 {
                        Some(v) => self.finite("estimator.Distributed.omega_hat0", *v)?,
                        None => omega_star0,
                    },
                    varsigma_hat0: self.finite("estimator.Distributed.varsigma_hat0", *varsigma_hat0)?,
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
                    offset: self.vector(&f("kind.Constant"), v, dim)?,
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
                        Some(o) => self.vector(&f("kind.Sinusoid.offset"), o, dim)?,
                        None => [0.0; 3],
                    },
                    amplitude: self.vector(&f("kind.Sinusoid.amplitude"), amplitude, dim)?,
                    omega: 2.0
                        * std::f64::consts::PI
                        * self.non_negative(&f("kind.Sinusoid.frequency_hz"), *frequency_hz)?,
                    phase: self.finite(&f("kind.Sinusoid.phase"), *phase)?,
                },
            };
            disturbances.push(dist);
        }

        let time = &file.time;
        self.positive("time.t_end", time.t_end)?;
        self.positive("time.rtol", time.rtol)?;
        self.positive("time.atol", time.atol)?;
        self.positive("time.sample_rate_hz", time.sample_rate_hz)?;
        if let Some(h) = time.max_step {
            self.positive("time.max_step", h)?;
            if time.t_end / h > 1e9 {
                return Err(self.err(
                    "time.max_step",
                    format!("{h} s would take more than 10⁹ steps over t_end = {} s", time.t_end),
                ));
            }
        }
        // Recorded samples are kept in memory: bound them (≈ 80 bytes per robot and sample).
        let recorded = (time.t_end * time.sample_rate_hz + 1.0) * n as f64;
        if recorded > 5e7 {
            return Err(self.err(
                "time.sample_rate_hz",
                format!(
                    "{} Hz over {} s for {n} robots records {recorded:.3e} robot samples; at most 5·10⁷ are allowed (lower the rate)",
                    time.sample_rate_hz, time.t_end
                ),
            ));
        }
        let m = &file.metrics;
        self.positive("metrics.final_window_s", m.final_window_s)?;
        self.positive("metrics.tol_phi", m.tol_phi)?;
        self.positive("metrics.tol_omega_dot", m.tol_omega_dot)?;
        self.non_negative("metrics.min_speed", m.min_speed)?;
        if m.final_window_s > time.t_end {
            return Err(self.err(
                "metrics.final_window_s",
                format!("{} exceeds time.t_end = {}", m.final_window_s, time.t_end),
            ));
        }

        let mut breakdowns: Vec<(f64, Vec<usize>)> = Vec::new();
        for (k, e) in file.events.iter().enumerate() {
            let EventSpec::Breakdown { t, robots } = e;
            let t = self.non_negative(&format!("events[{k}].Breakdown.t"), *t)?;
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
                    &positions,
                    std::mem::take(&mut headings),
                )?))
            }
        };

        let safety = self.safety(&file, &plant, dim)?;
        let observer = match &file.observer {
            None => None,
            Some(o) => {
                let w0 = self.positive("observer.bandwidth", o.bandwidth)?;
                let rate = self.positive("observer.rate_hz", o.rate_hz)?;
                let period = match &plant {
                    Plant::Pool(p) => p.physics_dt * p.guidance_every as f64,
                    Plant::SingleIntegrator => 1.0 / rate,
                };
                if w0 * period > 0.5 {
                    return Err(self.err(
                        "observer.bandwidth",
                        format!("ω₀ = {w0} 1/s with a {period} s update: ω₀·T must stay ≤ 0.5 for the discrete observer to be stable and accurate"),
                    ));
                }
                Some((w0, period))
            }
        };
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
                if let crate::current::CurrentSpec::Grid { file } = c {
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
                crate::vessel::Vessel::load(&dir.join(f), None, self.path)?.file.hull
            }
            (None, Plant::Pool(p)) => p.vessel.file.hull.clone(),
            (None, Plant::SingleIntegrator) => {
                return Err(self.err(
                    "safety.hull",
                    "single-integrator robots need a hull: Shape(Box(..)) or Vessel(\"file\")",
                ))
            }
        };
        if let crate::vessel::Hull::Box { length, width, height } = &hull {
            for (f, v) in [("length", length), ("width", width), ("height", height)] {
                self.positive(&format!("safety.hull.Box.{f}"), *v)?;
            }
        }
        let (outline, _) = crate::vessel::outline(&hull).map_err(|m| self.err("safety.hull", m))?;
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

    fn pool(&self, p: &PoolSpec, dim: usize, positions: &[[f64; 3]], headings: Vec<f64>) -> Result<Pool> {
        if dim != 2 {
            return Err(self.err(
                "plant.Pool",
                format!("the pool is planar; the path is {dim}-dimensional"),
            ));
        }
        let dir = self.path.parent().unwrap_or(FsPath::new("."));
        let vessel = crate::vessel::Vessel::load(&dir.join(&p.vessel), p.vessel_overrides.as_ref(), self.path)?;
        let size = [
            self.positive("plant.Pool.size.0", p.size.0)?,
            self.positive("plant.Pool.size.1", p.size.1)?,
        ];
        let center = [
            self.finite("plant.Pool.center.0", p.center.0)?,
            self.finite("plant.Pool.center.1", p.center.1)?,
        ];
        let physics_hz = self.positive("plant.Pool.physics_hz", p.physics_hz)?;
        let guidance_hz = self.positive("plant.Pool.guidance_hz", p.guidance_hz)?;
        if physics_hz < guidance_hz {
            return Err(self.err(
                "plant.Pool.physics_hz",
                format!("the physics step 1/{physics_hz} s is longer than the guidance period 1/{guidance_hz} s; physics must run at least as fast as guidance"),
            ));
        }
        if self.sample_rate > physics_hz {
            return Err(self.err(
                "time.sample_rate_hz",
                format!(
                    "{} Hz: a pool world records at most once per physics step ({physics_hz} Hz)",
                    self.sample_rate
                ),
            ));
        }
        let ratio = physics_hz / guidance_hz;
        if (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(self.err(
                "plant.Pool.guidance_hz",
                format!("{guidance_hz} Hz does not divide physics_hz = {physics_hz} Hz; the guidance period must be a whole number of physics steps"),
            ));
        }
        let m = &p.mocap;
        for (f, v) in [
            ("position_noise_m", m.position_noise_m),
            ("heading_noise_rad", m.heading_noise_rad),
            ("latency_s", m.latency_s),
        ] {
            self.non_negative(&format!("plant.Pool.mocap.{f}"), v)?;
        }
        if m.latency_s > 10.0 {
            return Err(self.err(
                "plant.Pool.mocap.latency_s",
                format!("{} s: at most 10 s is allowed", m.latency_s),
            ));
        }
        let mut currents = Vec::new();
        for (k, c) in p.currents.iter().enumerate() {
            currents.push(crate::current::Current::from_spec(
                c,
                self.path,
                &format!("plant.Pool.currents[{k}]"),
            )?);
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
                    size[0],
                    size[1]
                ),
            ));
        }
        let outlines: Vec<Vec<[f64; 2]>> = (0..positions.len())
            .map(|i| vessel.outline_at([positions[i][0], positions[i][1], headings[i]]))
            .collect();
        let (x0, x1) = (center[0] - 0.5 * size[0], center[0] + 0.5 * size[0]);
        let (y0, y1) = (center[1] - 0.5 * size[1], center[1] + 0.5 * size[1]);
        for (i, o) in outlines.iter().enumerate() {
            if o.iter().any(|q| q[0] <= x0 || q[0] >= x1 || q[1] <= y0 || q[1] >= y1) {
                return Err(self.err(
                    format!("robots.Explicit[{i}].position"),
                    format!(
                        "vessel {} at ({:.3}, {:.3}) touches or crosses a wall of the pool [{x0}, {x1}] × [{y0}, {y1}]",
                        i + 1,
                        positions[i][0],
                        positions[i][1]
                    ),
                ));
            }
        }
        for i in 0..outlines.len() {
            for j in i + 1..outlines.len() {
                if crate::vessel::convex_overlap(&outlines[i], &outlines[j]) {
                    return Err(self.err(
                        format!("robots.Explicit[{j}].position"),
                        format!("vessels {} and {} start overlapping each other", i + 1, j + 1),
                    ));
                }
            }
        }
        Ok(Pool {
            vessel,
            size,
            center,
            physics_dt: 1.0 / physics_hz,
            guidance_every: ratio.round() as usize,
            mocap: m.clone(),
            currents,
            headings,
        })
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
) -> (Vec<[f64; 3]>, Vec<f64>, Vec<f64>) {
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
    (pos, w, heading)
}
