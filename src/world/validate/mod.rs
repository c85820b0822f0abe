//! The checks that turn a [`WorldFile`] into a [`World`]: every field within its
//! documented range ([`super::world_bounds`]), the rules between fields, the random start
//! drawn from the seed, and the run's work and memory within [`WorkLimits`].
//!
//! One helper per section of the world, called by [`Validator::world`] in the order a
//! user reads the file; the order of the checks (so the first error reported) and of
//! the random draws (so the resolved start) is part of the behaviour. The path's
//! checks are in `path`, the pool's in `pool`.
//!
//! Not covered: the paper's conditions C1–C5 (`conditions`), which `check` and `run`
//! add on top.

mod barrier;
mod path;
mod pool;
mod tank;

use super::fields::{POOL, TANK};
use super::{
    world_bounds, Controller, ControllerSpec, Direction, Disturbance, DisturbanceKind, DisturbanceSpec, Estimator,
    EstimatorSpec, EventSpec, GraphSpec, MetricsSpec, ObserverSpec, Plant, PlantSpec, PlatoonTest, Rates,
    RobotSelection, RobotStart, RobotsSpec, Safety, TimeSpec, Timing, World, WorldFile,
};
use crate::config::WorkLimits;
use crate::error::{num, Bound, Error, Result};
use crate::guidance::graph::Graph;
use crate::path::Path;
use rand::{Rng, SeedableRng};
use std::path::Path as FsPath;

/// Bytes per recorded robot sample, in memory plus its line of trajectory.csv.
const SAMPLE_BYTES: f64 = 300.0;
/// The same for a pool vessel (vessel state columns too).
const POOL_SAMPLE_BYTES: f64 = 520.0;

/// Validates one world file against the given limits; errors name `path`.
pub(super) struct Validator<'a> {
    /// The world file: names errors and resolves relative files.
    pub(super) path: &'a FsPath,
    /// `time.sample_rate_hz` as written, for the pool's check against physics_hz.
    pub(super) sample_rate: f64,
    /// The work limits the world must stay within.
    pub(super) limits: WorkLimits,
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

/// Fewest guidance ticks a pool or tank run's t_end may hold.
pub const MIN_GUIDANCE_TICKS: f64 = 5.0;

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

/// The controller's gains and radii, checked before the robots (a random start needs r).
struct Radii {
    k: [f64; 3],
    sensing_radius: f64,
    safety_radius: f64,
    /// The controller's variant, for field names.
    variant: &'static str,
}

impl Radii {
    fn field(&self, name: &str) -> String {
        format!("controller.{}.{name}", self.variant)
    }
}

/// The robots' start, before a pool places the hulls.
struct Start {
    positions: Vec<[f64; 3]>,
    omegas: Vec<f64>,
    headings: Vec<f64>,
    /// The stream a pool redraws overlapping hulls from (random starts only).
    random: Option<RandomDraw>,
}

impl Validator<'_> {
    fn err(&self, field: impl Into<String>, msg: impl Into<String>) -> Error {
        Error::invalid(self.path, field, msg)
    }
    /// The world file's directory, which relative files are resolved against.
    fn dir(&self) -> &FsPath {
        self.path.parent().unwrap_or(FsPath::new("."))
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

    /// The whole world, section by section in the order of the file.
    pub(super) fn world(&self, mut file: WorldFile, seed: Option<u64>) -> Result<World> {
        let seed = seed.unwrap_or(file.seed);
        file.seed = seed;
        let path = self.path(&file.path)?;
        let dim = path.dim();
        let radii = self.radii(&file.controller, dim)?;
        let Start {
            mut positions,
            omegas,
            mut headings,
            mut random,
        } = self.start(&file.robots, &path, dim, seed, radii.safety_radius)?;
        let n = omegas.len();
        self.platoon_span(&radii, n)?;
        let controller = self.controller(&file.controller, radii.k, n)?;
        let omega_star0 = self.within(
            "target.omega0",
            file.target.omega0,
            &world_bounds::OMEGA.named("omega0"),
        )?;
        let estimator = self.estimator(&file.estimator, n, omega_star0)?;
        let rate = self.within("target.rate", file.target.rate, &world_bounds::TARGET_RATE)?;
        // ω̇* = s ν: every place the law uses s takes s ν (ν = 1 leaves s exactly)
        let direction = direction(file.target.direction, dim) * rate;
        let disturbances = self.disturbances(&file.disturbances, n, dim)?;
        let time = self.time(&file.time)?;
        let metrics = self.metrics(&file.metrics, &time, rate)?;
        let breakdowns = self.events(&file.events, n)?;
        let mut plant = self.plant(&file, dim, &mut positions, &mut headings, random.as_mut())?;
        self.seeded_disturbances(&mut plant, &file, seed, n)?;
        file.robots = resolved_start(&file.plant, &positions, &omegas, &headings, dim);
        let safety = self.safety(&file, &plant, dim)?;
        let (barrier, thrust_barrier) = self.barrier(&file, &plant, safety.as_ref(), &disturbances, dim)?;
        let observer = self.observer(file.observer.as_ref(), &plant)?;
        self.budget(&time, &plant, n, &disturbances, observer)?;
        self.absolute_paths(&mut file)?;
        Ok(World {
            source: self.path.to_path_buf(),
            name: file.name.clone(),
            path,
            dim,
            positions,
            omegas,
            controller,
            estimator,
            sensing_radius: radii.sensing_radius,
            safety_radius: radii.safety_radius,
            direction,
            omega_star0,
            disturbances,
            breakdowns,
            time,
            metrics,
            seed,
            plant,
            safety,
            barrier,
            thrust_barrier,
            observer,
            limits: self.limits,
            resolved_file: file,
        })
    }

    /// The plant, after the guidance sections: a pool or tank places the hulls of the
    /// start (`positions`, `headings`; a random start redraws one that overlaps).
    /// Disturbances dᵢ are refused there first: water, not dᵢ, moves hulls.
    fn plant(
        &self,
        file: &WorldFile,
        dim: usize,
        positions: &mut [[f64; 3]],
        headings: &mut [f64],
        random: Option<&mut RandomDraw>,
    ) -> Result<Plant> {
        Ok(match &file.plant {
            PlantSpec::SingleIntegrator => Plant::SingleIntegrator,
            PlantSpec::Pool(p) => {
                if !file.disturbances.is_empty() {
                    return Err(self.err(
                        "disturbances",
                        "disturbances dᵢ act on single integrators; in a pool, water moves the hulls: use plant.Pool.currents",
                    ));
                }
                Plant::Pool(Box::new(self.pool(p, dim, positions, headings, random)?))
            }
            PlantSpec::Tank(p) => {
                if !file.disturbances.is_empty() {
                    return Err(self.err(
                        "disturbances",
                        "disturbances dᵢ act on single integrators; in a tank, water moves the vehicles: use plant.Tank.currents",
                    ));
                }
                Plant::Tank(Box::new(self.tank(p, dim, positions, headings, random)?))
            }
        })
    }

    /// The plant's seeded disturbances, which need the seed and t_end and so come
    /// after the plant itself: turbulence series, and a pool's pushes and motor faults
    /// (a tank's motion capture has no dropout or jitter to draw).
    fn seeded_disturbances(&self, plant: &mut Plant, file: &WorldFile, seed: u64, n: usize) -> Result<()> {
        match (plant, &file.plant) {
            (Plant::Pool(p), PlantSpec::Pool(spec)) => {
                crate::vessel::current::realise_turbulence(
                    &mut p.currents,
                    seed,
                    file.time.t_end,
                    self.path,
                    &POOL.currents(),
                )?;
                (p.pushes, p.motor_fault) = crate::world::faults::resolve(
                    spec.pushes.as_ref(),
                    spec.motor_fault.as_ref(),
                    n,
                    seed,
                    file.time.t_end,
                    self.path,
                )?;
            }
            (Plant::Tank(t), _) if t.mocap.dropout_probability > 0.0 || t.mocap.latency_jitter_s > 0.0 => {
                return Err(self.err(
                    TANK.field("mocap"),
                    "dropout_probability and latency_jitter_s are for pool worlds (leave them 0 in a tank)",
                ))
            }
            (Plant::Tank(t), _) => crate::vessel::current::realise_turbulence(
                &mut t.currents,
                seed,
                file.time.t_end,
                self.path,
                &TANK.currents(),
            )?,
            _ => {}
        }
        Ok(())
    }

    /// The controller's gains k and its radii R and r (the other gains come after the
    /// robots, which the fixed-ordering graph needs).
    fn radii(&self, spec: &ControllerSpec, dim: usize) -> Result<Radii> {
        let (kv, sensing_radius, safety_radius, variant) = match spec {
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
        let f = |s: &str| format!("controller.{variant}.{s}");
        let k = self.vector_within(&f("k"), kv, dim, &world_bounds::GAIN_K)?;
        let big = self.within(&f("sensing_radius"), sensing_radius, &world_bounds::SENSING_RADIUS)?;
        let small = self.within(&f("safety_radius"), safety_radius, &world_bounds::SAFETY_RADIUS)?;
        if small >= big {
            return Err(self.err(
                f("safety_radius"),
                format!(
                    "r = {} must be smaller than sensing_radius R = {}",
                    num(small),
                    num(big)
                ),
            ));
        }
        if big - small < 1e-6 * big {
            return Err(self.err(
                f("safety_radius"),
                format!(
                    "r = {} and R = {}: the band R − r must be at least 10⁻⁶·R for α = 1/(σ − r) − 1/(R − r) to be resolved",
                    num(small),
                    num(big)
                ),
            ));
        }
        Ok(Radii {
            k,
            sensing_radius: big,
            safety_radius: small,
            variant,
        })
    }

    /// The robots' start: explicit, or drawn from `seed`.
    fn start(&self, spec: &RobotsSpec, path: &Path, dim: usize, seed: u64, safety_radius: f64) -> Result<Start> {
        match spec {
            RobotsSpec::Explicit(list) => self.explicit_start(list, dim),
            RobotsSpec::Random {
                count,
                box_min,
                box_max,
                omega_min,
                omega_max,
                min_gap,
                near_path,
            } => {
                self.random_count(*count)?;
                let lo = self.vector_within("robots.Random.box_min", box_min, dim, &world_bounds::POSITION)?;
                let hi = self.vector_within("robots.Random.box_max", box_max, dim, &world_bounds::POSITION)?;
                for j in 0..dim {
                    if hi[j] < lo[j] {
                        return Err(self.err(
                            format!("robots.Random.box_max[{j}]"),
                            format!("{} is below box_min {}", num(hi[j]), num(lo[j])),
                        ));
                    }
                }
                let wlo = self.within(
                    "robots.Random.omega_min",
                    *omega_min,
                    &world_bounds::OMEGA.named("omega_min"),
                )?;
                let whi = self.within(
                    "robots.Random.omega_max",
                    *omega_max,
                    &world_bounds::OMEGA.named("omega_max"),
                )?;
                let gap = self.random_gap(*min_gap, *count, wlo, whi, safety_radius)?;
                let (mut p, w, h, rng) = random_start(seed, *count, dim, lo, hi, wlo, whi, gap);
                let offsets = near_path.then(|| shift_to_path(&mut p, &w, path, dim));
                self.random_positions(&p, dim)?;
                Ok(Start {
                    positions: p,
                    omegas: w,
                    headings: h,
                    random: Some(RandomDraw {
                        rng,
                        lo,
                        hi,
                        count: *count,
                        near_path: offsets,
                    }),
                })
            }
        }
    }

    fn explicit_start(&self, list: &[RobotStart], dim: usize) -> Result<Start> {
        if list.is_empty() {
            return Err(self.err("robots.Explicit", "needs at least one robot"));
        }
        let mut p = Vec::with_capacity(list.len());
        let mut w = Vec::with_capacity(list.len());
        let mut h = Vec::with_capacity(list.len());
        if list.len() > world_bounds::MAX_ROBOTS {
            return Err(self.err(
                "robots.Explicit",
                format!(
                    "{} robots: at most {} are allowed (state and per-step work grow with N)",
                    list.len(),
                    world_bounds::MAX_ROBOTS
                ),
            ));
        }
        for (i, r) in list.iter().enumerate() {
            let fp = format!("robots.Explicit[{i}].position");
            p.push(self.vector_within(&fp, &r.position, dim, &world_bounds::POSITION)?);
            w.push(self.within(&format!("robots.Explicit[{i}].omega"), r.omega, &world_bounds::OMEGA)?);
            h.push(self.within(
                &format!("robots.Explicit[{i}].heading"),
                r.heading.unwrap_or(0.0),
                &world_bounds::HEADING,
            )?);
        }
        Ok(Start {
            positions: p,
            omegas: w,
            headings: h,
            random: None,
        })
    }

    fn random_count(&self, count: usize) -> Result<()> {
        if count == 0 {
            return Err(self.err("robots.Random.count", "must be ≥ 1"));
        }
        if count > world_bounds::MAX_ROBOTS {
            return Err(self.err(
                "robots.Random.count",
                format!(
                    "{count} is out of range; allowed 1 ≤ count ≤ {} (state and per-step work grow with N)",
                    world_bounds::MAX_ROBOTS
                ),
            ));
        }
        Ok(())
    }

    /// The smallest ω gap of a random start (default 1.1 r), which [wlo, whi] must hold.
    fn random_gap(&self, min_gap: Option<f64>, count: usize, wlo: f64, whi: f64, safety_radius: f64) -> Result<f64> {
        let gap = match min_gap {
            Some(g) => self.within("robots.Random.min_gap", g, &world_bounds::OMEGA.named("min_gap"))?,
            None => 1.1 * safety_radius,
        };
        if gap <= safety_radius {
            return Err(self.err(
                "robots.Random.min_gap",
                format!(
                    "{} must exceed the safety radius r = {} (C1)",
                    num(gap),
                    num(safety_radius)
                ),
            ));
        }
        let need = gap * (count as f64 - 1.0);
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
        Ok(gap)
    }

    /// Every coordinate of a random start within range (a `near_path` offset can push
    /// a robot out).
    fn random_positions(&self, p: &[[f64; 3]], dim: usize) -> Result<()> {
        for (i, q) in p.iter().enumerate() {
            for (j, x) in q.iter().take(dim).enumerate() {
                if let Some(m) = world_bounds::POSITION.complaint(*x) {
                    return Err(self.err(
                        "robots.Random.near_path",
                        format!("robot {}'s start f(ωᵢ) + offset has coordinate {j} = {m}", i + 1),
                    ));
                }
            }
        }
        Ok(())
    }

    /// N·R within [`world_bounds::MAX_PLATOON_SPAN`].
    fn platoon_span(&self, radii: &Radii, n: usize) -> Result<()> {
        let big = radii.sensing_radius;
        if n as f64 * big > world_bounds::MAX_PLATOON_SPAN {
            return Err(self.err(
                radii.field("sensing_radius"),
                format!(
                    "the platoon span N·R = {n}·{} = {} exceeds {} (check integrates arc lengths over it); use fewer robots or a smaller R",
                    num(big),
                    num(n as f64 * big),
                    num(world_bounds::MAX_PLATOON_SPAN)
                ),
            ));
        }
        Ok(())
    }

    /// The controller's remaining gains (and the baseline's graph), given k.
    fn controller(&self, spec: &ControllerSpec, k: [f64; 3], n: usize) -> Result<Controller> {
        Ok(match spec {
            ControllerSpec::Dgvf { c, .. } => Controller::Dgvf {
                k,
                c: self.within("controller.Dgvf.c", *c, &world_bounds::GAIN_C)?,
            },
            ControllerSpec::FixedOrdering { kc, spacing, graph, .. } => Controller::FixedOrdering {
                k,
                kc: self.within("controller.FixedOrdering.kc", *kc, &world_bounds::GAIN_KC)?,
                spacing: self.within("controller.FixedOrdering.spacing", *spacing, &world_bounds::SPACING)?,
                graph: self.graph("controller.FixedOrdering.graph", graph, n)?,
            },
        })
    }

    /// The estimator of ω*; ω̂(0) defaults to ω*(0).
    fn estimator(&self, spec: &EstimatorSpec, n: usize, omega_star0: f64) -> Result<Estimator> {
        Ok(match spec {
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
                    gamma1: self.within("estimator.Distributed.gamma1", *gamma1, &world_bounds::GAMMA1)?,
                    gamma2: self.within("estimator.Distributed.gamma2", *gamma2, &world_bounds::GAMMA2)?,
                    graph: g,
                    leaders: b,
                    omega_hat0: match omega_hat0 {
                        Some(v) => self.within(
                            "estimator.Distributed.omega_hat0",
                            *v,
                            &world_bounds::OMEGA.named("omega_hat0"),
                        )?,
                        None => omega_star0,
                    },
                    varsigma_hat0: self.within(
                        "estimator.Distributed.varsigma_hat0",
                        *varsigma_hat0,
                        &world_bounds::VARSIGMA,
                    )?,
                }
            }
        })
    }

    /// Each disturbance term resolved to its robots, in the order of the file.
    fn disturbances(&self, specs: &[DisturbanceSpec], n: usize, dim: usize) -> Result<Vec<Disturbance>> {
        let mut disturbances = Vec::new();
        for (k, d) in specs.iter().enumerate() {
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
                    offset: self.vector_within(&f("kind.Constant"), v, dim, &world_bounds::DISTURBANCE)?,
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
                        Some(o) => {
                            self.vector_within(&f("kind.Sinusoid.offset"), o, dim, &world_bounds::DISTURBANCE)?
                        }
                        None => [0.0; 3],
                    },
                    amplitude: self.vector_within(
                        &f("kind.Sinusoid.amplitude"),
                        amplitude,
                        dim,
                        &world_bounds::DISTURBANCE,
                    )?,
                    omega: 2.0
                        * std::f64::consts::PI
                        * self.within(
                            &f("kind.Sinusoid.frequency_hz"),
                            *frequency_hz,
                            &world_bounds::FREQUENCY,
                        )?,
                    phase: self.within(&f("kind.Sinusoid.phase"), *phase, &world_bounds::PHASE)?,
                },
            };
            disturbances.push(dist);
        }
        Ok(disturbances)
    }

    /// The run's timing: each field within its range.
    fn time(&self, time: &TimeSpec) -> Result<Timing> {
        self.within("time.t_end", time.t_end, &world_bounds::T_END)?;
        self.within("time.rtol", time.rtol, &world_bounds::RTOL)?;
        self.within("time.atol", time.atol, &world_bounds::ATOL)?;
        self.within("time.sample_rate_hz", time.sample_rate_hz, &world_bounds::SAMPLE_RATE)?;
        if let Some(h) = time.max_step {
            self.within("time.max_step", h, &world_bounds::MAX_STEP)?;
        }
        Ok(Timing::from(time))
    }

    /// The platoon test's settings, against the run's length and the target's rate ν.
    fn metrics(&self, m: &MetricsSpec, time: &Timing, rate: f64) -> Result<PlatoonTest> {
        self.within("metrics.final_window_s", m.final_window_s, &world_bounds::WINDOW)?;
        self.within("metrics.tol_phi", m.tol_phi, &world_bounds::TOLERANCE.named("tol_phi"))?;
        self.within(
            "metrics.tol_omega_dot",
            m.tol_omega_dot,
            &world_bounds::TOLERANCE.named("tol_omega_dot"),
        )?;
        self.within("metrics.min_speed", m.min_speed, &world_bounds::MIN_SPEED)?;
        self.within("metrics.rate_window_s", m.rate_window_s, &world_bounds::RATE_WINDOW)?;
        if m.rate_window_s > m.final_window_s {
            return Err(self.err(
                "metrics.rate_window_s",
                format!(
                    "{} exceeds metrics.final_window_s = {}",
                    num(m.rate_window_s),
                    num(m.final_window_s)
                ),
            ));
        }
        if m.min_speed > rate {
            return Err(self.err(
                "metrics.min_speed",
                format!(
                    "{} exceeds target.rate = {}: the platoon moves at ω̇ = ν, so claim 2 could never hold; set min_speed ≤ ν (e.g. ν/2)",
                    num(m.min_speed),
                    num(rate)
                ),
            ));
        }
        if m.final_window_s > time.t_end {
            return Err(self.err(
                "metrics.final_window_s",
                format!("{} exceeds time.t_end = {}", num(m.final_window_s), num(time.t_end)),
            ));
        }
        Ok(PlatoonTest::from(m))
    }

    /// Breakdowns as (t, robot indices), sorted by t (stable: ties keep file order).
    fn events(&self, events: &[EventSpec], n: usize) -> Result<Vec<(f64, Vec<usize>)>> {
        let mut breakdowns: Vec<(f64, Vec<usize>)> = Vec::new();
        for (k, e) in events.iter().enumerate() {
            let EventSpec::Breakdown { t, robots } = e;
            let t = self.within(&format!("events[{k}].Breakdown.t"), *t, &world_bounds::BREAKDOWN_T)?;
            let mut ids = Vec::new();
            for (m, id) in robots.iter().enumerate() {
                ids.push(self.robot_id(&format!("events[{k}].Breakdown.robots[{m}]"), *id, n)?);
            }
            breakdowns.push((t, ids));
        }
        breakdowns.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(breakdowns)
    }

    /// Hull clearance settings: the world's, or the defaults with the vessel's hull
    /// in a pool world; none for single integrators without `safety`.
    fn safety(&self, file: &WorldFile, plant: &Plant, dim: usize) -> Result<Option<Safety>> {
        use crate::world::SafetySpec;
        let spec = match (&file.safety, plant) {
            (None, Plant::SingleIntegrator) => return Ok(None),
            (None, Plant::Pool(_) | Plant::Tank(_)) => SafetySpec::default(),
            (Some(s), _) => s.clone(),
        };
        let margin = self.within("safety.margin", spec.margin, &world_bounds::MARGIN)?;
        let report_distance = self.within(
            "safety.report_distance",
            spec.report_distance,
            &world_bounds::REPORT_DISTANCE,
        )?;
        let near_miss = Bound {
            lo: margin,
            hi: report_distance.max(margin),
            ..world_bounds::NEAR_MISS_DISTANCE
        };
        let near_miss_distance = self.within(
            "safety.near_miss_distance",
            spec.near_miss_distance
                .unwrap_or(crate::world::DEFAULT_NEAR_MISS_DISTANCE.max(margin)),
            &near_miss,
        )?;
        let rate_hz = self.within("safety.rate_hz", spec.rate_hz, &world_bounds::SAFETY_RATE)?;
        let (hull, outline) = self.safety_hull(&spec, plant, dim)?;
        Ok(Some(Safety {
            hull,
            outline,
            margin,
            report_distance,
            near_miss_distance,
            rate_hz,
        }))
    }

    /// The hull the clearance checks pose, and its plan-view outline.
    fn safety_hull(
        &self,
        spec: &crate::world::SafetySpec,
        plant: &Plant,
        dim: usize,
    ) -> Result<(crate::safety::HullShape, Vec<[f64; 2]>)> {
        use crate::safety::HullShape;
        use crate::world::HullSource;
        let hull = match (&spec.hull, plant) {
            (Some(HullSource::Shape(h)), _) => h.clone(),
            (Some(HullSource::Vessel(f)), _) => {
                crate::vessel::model::Vessel::load(&self.dir().join(f), None, self.path)?
                    .file
                    .hull
            }
            (None, Plant::Pool(p)) => p.vessel.file.hull.clone(),
            (None, Plant::Tank(t)) => {
                let h = t.vehicle.file.hull;
                crate::vessel::model::Hull::Box {
                    length: h[0],
                    width: h[1],
                    height: h[2],
                }
            }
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
        .map_err(|e| self.err("safety.hull", e.to_string()))?;
        Ok((hull, outline))
    }

    /// (ω₀, update period) of the disturbance observer; a pool updates it at the
    /// guidance rate.
    fn observer(&self, spec: Option<&ObserverSpec>, plant: &Plant) -> Result<Option<(f64, f64)>> {
        let Some(o) = spec else {
            return Ok(None);
        };
        let w0 = self.within("observer.bandwidth", o.bandwidth, &world_bounds::OBSERVER_BANDWIDTH)?;
        let rate = self.within("observer.rate_hz", o.rate_hz, &world_bounds::OBSERVER_RATE)?;
        // the observer of single integrators runs at its own rate
        let period = plant.rates().map_or(1.0 / rate, Rates::tick_period);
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
        Ok(Some((w0, period)))
    }

    /// Work and memory of the run, estimated from the world (see [`WorkLimits`]).
    fn budget(
        &self,
        t: &Timing,
        plant: &Plant,
        n: usize,
        disturbances: &[Disturbance],
        observer: Option<(f64, f64)>,
    ) -> Result<()> {
        self.memory_budget(t, plant, n)?;
        self.guidance_ticks(t.t_end, plant)?;
        let (Some(rates), Some(section)) = (plant.rates(), plant.fields()) else {
            return self.integrator_budget(t, n, disturbances, observer);
        };
        let bodies = if matches!(plant, Plant::Tank(_)) {
            "vehicles"
        } else {
            "vessels"
        };
        self.work(
            &section.physics_hz(),
            &format!(
                "{} s at {} Hz for {n} {bodies} is",
                num(t.t_end),
                num(rates.physics_hz())
            ),
            rates.steps_covering(t.t_end) * n as f64,
            &format!("lower {} or time.t_end, or use fewer robots", section.physics_hz()),
        )
    }

    /// At least [`MIN_GUIDANCE_TICKS`] guidance ticks in t_end: with fewer the guidance
    /// acts once or never, and the run reports the start, not the platoon.
    fn guidance_ticks(&self, t_end: f64, plant: &Plant) -> Result<()> {
        let (Some(rates), Some(section)) = (plant.rates(), plant.fields()) else {
            return Ok(());
        };
        let period = rates.tick_period();
        let ticks = t_end / period;
        if ticks < MIN_GUIDANCE_TICKS * (1.0 - 1e-9) {
            return Err(self.err(
                section.guidance_hz(),
                format!(
                    "{} Hz gives {} guidance ticks in time.t_end = {} s; at least {MIN_GUIDANCE_TICKS} are needed for the guidance to steer (raise guidance_hz to ≥ {} Hz or t_end to ≥ {} s)",
                    num(1.0 / period),
                    crate::error::fixed(ticks, 2),
                    num(t_end),
                    num(MIN_GUIDANCE_TICKS / t_end),
                    num(MIN_GUIDANCE_TICKS * period)
                ),
            ));
        }
        Ok(())
    }

    /// The recorded trajectory and the motion-capture history within
    /// [`WorkLimits::max_memory_bytes`].
    fn memory_budget(&self, t: &Timing, plant: &Plant, n: usize) -> Result<()> {
        let nf = n as f64;
        let samples = t.t_end * t.sample_rate_hz + 2.0;
        let (per, history) = match plant {
            Plant::Pool(p) => {
                let lag = (p.mocap.latency_s / p.rates.physics_dt).round();
                (
                    POOL_SAMPLE_BYTES,
                    (lag + p.rates.guidance_every as f64 + 2.0) * nf * 40.0,
                )
            }
            Plant::Tank(p) => {
                let lag = (p.mocap.latency_s / p.rates.physics_dt).round();
                (
                    POOL_SAMPLE_BYTES,
                    (lag + p.rates.guidance_every as f64 + 2.0) * nf * 64.0,
                )
            }
            Plant::SingleIntegrator => (SAMPLE_BYTES, 0.0),
        };
        let traj = samples * nf * per;
        let max_mem = self.limits.max_memory_bytes as f64;
        let mb = |b: f64| num((b / 1e6).ceil());
        if traj + history > max_mem {
            let (field, change) = if history > traj {
                (
                    plant.fields().unwrap_or(POOL).mocap("latency_s"),
                    "lower the latency or physics_hz, or use fewer robots",
                )
            } else {
                (
                    "time.sample_rate_hz".to_string(),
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
        Ok(())
    }

    /// Lower bounds on a single-integrator run's solver steps, each from the field that
    /// forces it, within [`WorkLimits::max_steps`].
    fn integrator_budget(
        &self,
        t: &Timing,
        n: usize,
        disturbances: &[Disturbance],
        observer: Option<(f64, f64)>,
    ) -> Result<()> {
        let nf = n as f64;
        // no max_step in the file is an infinite one, which forces no steps
        if t.max_step.is_finite() {
            let h = t.max_step;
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
        Ok(())
    }

    /// world.ron is written elsewhere: make the files it refers to absolute. Each was
    /// read moments ago, so a failure here is a file that went away since; it is an
    /// error rather than a world.ron that names a file relative to the wrong place.
    fn absolute_paths(&self, file: &mut WorldFile) -> Result<()> {
        let dir = self.dir();
        let absolute = |f: &mut String| -> Result<()> {
            let joined = dir.join(&*f);
            let p = std::fs::canonicalize(&joined).map_err(|source| Error::Read { path: joined, source })?;
            *f = p.to_string_lossy().into_owned();
            Ok(())
        };
        let currents = match &mut file.plant {
            PlantSpec::Pool(p) => {
                absolute(&mut p.vessel)?;
                p.currents.iter_mut()
            }
            PlantSpec::Tank(t) => {
                absolute(&mut t.vehicle)?;
                t.currents.iter_mut()
            }
            PlantSpec::SingleIntegrator => [].iter_mut(),
        };
        for c in currents {
            if let crate::vessel::current::CurrentSpec::Grid { file } = c {
                absolute(file)?;
            }
        }
        if let Some(crate::world::SafetySpec {
            hull: Some(crate::world::HullSource::Vessel(f)),
            ..
        }) = &mut file.safety
        {
            absolute(f)?;
        }
        Ok(())
    }
}

/// s = ±1: `Auto` is (−1)ⁿ for an n-dimensional path.
fn direction(d: Direction, dim: usize) -> f64 {
    match d {
        Direction::Auto => {
            if dim.is_multiple_of(2) {
                1.0
            } else {
                -1.0
            }
        }
        Direction::Increasing => 1.0,
        Direction::Decreasing => -1.0,
    }
}

/// Move each robot of a `near_path` start by its own path point f(ωᵢ); the points,
/// which a redraw adds again.
fn shift_to_path(p: &mut [[f64; 3]], w: &[f64], path: &Path, dim: usize) -> Vec<[f64; 3]> {
    let mut fs = Vec::with_capacity(w.len());
    for (q, wi) in p.iter_mut().zip(w) {
        let f = path.eval(*wi).f;
        for j in 0..dim {
            q[j] += f[j];
        }
        fs.push(f);
    }
    fs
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

/// The start as resolved (drawn, moved clear of walls and hulls), written back into
/// the file so world.ron repeats the run exactly; pools and tanks keep headings.
fn resolved_start(
    plant: &PlantSpec,
    positions: &[[f64; 3]],
    omegas: &[f64],
    headings: &[f64],
    dim: usize,
) -> RobotsSpec {
    let hulls = matches!(plant, PlantSpec::Pool(_) | PlantSpec::Tank(_));
    RobotsSpec::Explicit(
        (0..omegas.len())
            .map(|i| RobotStart {
                position: positions[i][..dim].to_vec(),
                omega: omegas[i],
                heading: hulls.then_some(headings[i]),
            })
            .collect(),
    )
}
