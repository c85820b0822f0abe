//! A recording judged as a run: its poses become a [`Trajectory`] that
//! `analysis::evaluate` reads as it reads a simulated one, and its hulls go through the
//! world's own [`crate::safety::SafetyMonitor`] (built by the same function the
//! simulation uses), one monitoring instant per logged instant.
//!
//! - φ = x − f(ω) with the logged ω; without ω, x − f(s*) with s* the closest point of
//!   a closed path (a table of 4096 points per period, refined by golden section), and
//!   claims 2–4, the ordering and the gaps are not judged.
//! - ω̇ is the logged `omega_dot`, else the central difference of the logged ω (one
//!   sided at the ends and next to a gap longer than twice the interpolation limit).
//! - Hull poses: pool worlds at z = 0 with the logged heading (as a run poses them);
//!   tank worlds with the logged position and attitude; single integrators with the
//!   logged heading when the log has one, else along the velocity (differences of the
//!   positions), as a run does. Velocities (impact speeds) are central differences.
//! - Claim 4 is judged on the logged instants only (the log has no steps between them).

use super::{Format, Recording};
use crate::error::{Error, Result};
use crate::safety::{HullPose, Rotation};
use crate::sim::trajectory::{RobotSample, Trajectory};
use crate::world::{Plant, World};

/// The claims a log without ω cannot judge (summary.json keys).
pub const NOT_JUDGED_WITHOUT_OMEGA: [&str; 3] = ["common_speed", "gaps_in_band", "no_overlap"];

/// A recording judged against a world.
pub struct Assessed {
    /// The recorded states as a run's trajectory (what `analysis::evaluate` reads).
    pub run: crate::sim::Run,
    /// Claims (summary keys) that the log cannot judge.
    pub not_judged: Vec<&'static str>,
    /// Where the log came from, for the summary's `source`.
    pub source: Source,
}

/// The `source` object of a log's summary.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Source {
    /// Always `log`: the summary judges a recorded experiment, not a simulation.
    pub kind: &'static str,
    /// `csv`, `motive` or `mcap`.
    pub format: &'static str,
    /// The log file.
    pub file: String,
    /// Robot i's name in the log (rigid body or robot id), 1-based order.
    pub names: Vec<String>,
    /// Logged instants judged.
    pub samples: usize,
    /// Whether the log has ω.
    pub omega_logged: bool,
    /// How ω̇ was had: `logged`, `differences of the logged ω`, or `none`.
    pub omega_dot: &'static str,
    /// Claims not judged (summary keys), with why.
    pub not_judged: Vec<&'static str>,
    /// Why they are not judged (empty when all are).
    pub not_judged_reason: String,
    /// Frame conversions made on reading.
    pub frame: Option<String>,
    /// Largest gap a pose was interpolated across (s).
    pub max_gap_s: f64,
    /// The reader's warnings.
    pub warnings: Vec<String>,
}

/// Closest path points of a closed path: a table over one period, then golden section.
struct Closest {
    period: f64,
    table: Vec<[f64; 3]>,
}

const TABLE: usize = 4096;

impl Closest {
    fn new(world: &World) -> Option<Closest> {
        let period = world.path.period()?;
        let table = (0..TABLE)
            .map(|i| world.path.eval(period * i as f64 / TABLE as f64).f)
            .collect();
        Some(Closest { period, table })
    }
    /// φ = x − f(s*) at the closest point s*.
    fn phi(&self, world: &World, x: &[f64; 3], dim: usize) -> [f64; 3] {
        let d2 = |p: &[f64; 3]| (0..dim).map(|j| (x[j] - p[j]).powi(2)).sum::<f64>();
        let (mut best, mut bd) = (0, f64::INFINITY);
        for (i, p) in self.table.iter().enumerate() {
            let d = d2(p);
            if d < bd {
                (best, bd) = (i, d);
            }
        }
        let h = self.period / TABLE as f64;
        let (mut a, mut b) = ((best as f64 - 1.0) * h, (best as f64 + 1.0) * h);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let f = |s: f64| d2(&world.path.eval(s).f);
        let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
        let (mut fc, mut fd) = (f(c), f(d));
        for _ in 0..60 {
            if fc < fd {
                (b, d, fd) = (d, c, fc);
                c = b - g * (b - a);
                fc = f(c);
            } else {
                (a, c, fc) = (c, d, fd);
                d = a + g * (b - a);
                fd = f(d);
            }
        }
        let s = if fc < fd { c } else { d };
        let p = world.path.eval(s).f;
        let mut phi = [0.0; 3];
        for j in 0..dim {
            phi[j] = x[j] - p[j];
        }
        phi
    }
}

/// Judge the recording `rec` against `world`.
pub fn assess(rec: &Recording, world: &World, max_gap_s: f64) -> Result<Assessed> {
    if rec.robots != world.len() {
        return Err(Error::invalid(
            &rec.path,
            "robots",
            format!(
                "the log has {} robots ({}); the world {} has {}",
                rec.robots,
                rec.names.join(", "),
                world.name,
                world.len()
            ),
        ));
    }
    if matches!(world.plant, Plant::Pool(_)) && !rec.has_heading {
        return Err(Error::invalid(
            &rec.path,
            "heading",
            "a pool world's hulls are posed by their heading; the log has none (a `heading` column, or attitudes)",
        ));
    }
    let mut warnings = rec.warnings.clone();
    if world.dim == 3 && !rec.has_z {
        warnings.push("the world is 3D but the log has no z: z taken as 0".into());
    }
    let closest = if rec.has_omega { None } else { Closest::new(world) };
    let mut not_judged: Vec<&'static str> = Vec::new();
    let mut reason = String::new();
    if !rec.has_omega {
        not_judged.extend(NOT_JUDGED_WITHOUT_OMEGA);
        reason = "the log has no ω (a controller's virtual coordinate; it is not made up from the poses): claims 2–4, the ordering and the gaps need it".into();
        if closest.is_none() {
            not_judged.insert(0, "path_convergence");
            reason += "; claim 1 by the closest path point needs a closed path";
        }
    }
    let traj = trajectory(rec, world, closest.as_ref(), max_gap_s);
    let safety = safety(rec, world)?;
    let omega_dot = match (
        rec.has_omega,
        rec.poses.first().is_some_and(|p| p.omega_dot.is_finite()),
    ) {
        (true, true) => "logged",
        (true, false) => "differences of the logged ω",
        _ => "none",
    };
    Ok(Assessed {
        run: crate::sim::Run {
            trajectory: traj,
            stats: Default::default(),
            saturated_fraction: Vec::new(),
            safety,
            barrier: None,
        },
        source: Source {
            kind: "log",
            format: rec.format.name(),
            file: rec.path.display().to_string(),
            names: rec.names.clone(),
            samples: rec.times.len(),
            omega_logged: rec.has_omega,
            omega_dot,
            not_judged: not_judged.clone(),
            not_judged_reason: reason,
            frame: rec.frame_note.clone(),
            max_gap_s,
            warnings,
        },
        not_judged,
    })
}

/// Index pair of the central difference at k (one sided at the ends and next to a
/// gap longer than `2 · gap`).
fn diff_span(t: &[f64], k: usize, gap: f64) -> (usize, usize) {
    let n = t.len();
    let lo = if k > 0 && t[k] - t[k - 1] <= 2.0 * gap {
        k - 1
    } else {
        k
    };
    let hi = if k + 1 < n && t[k + 1] - t[k] <= 2.0 * gap {
        k + 1
    } else {
        k
    };
    if lo == hi {
        // isolated by gaps on both sides: the nearer neighbour
        match (k > 0, k + 1 < n) {
            (_, true) if k == 0 || t[k + 1] - t[k] <= t[k] - t[k - 1] => (k, k + 1),
            (true, _) => (k - 1, k),
            _ => (k, k),
        }
    } else {
        (lo, hi)
    }
}

/// The recorded states as a trajectory.
fn trajectory(rec: &Recording, world: &World, closest: Option<&Closest>, gap: f64) -> Trajectory {
    let (n, dim) = (rec.robots, world.dim);
    let mut traj = Trajectory::new(n, dim);
    traj.times = rec.times.clone();
    traj.samples.reserve(rec.poses.len());
    for k in 0..rec.times.len() {
        let (a, b) = diff_span(&rec.times, k, gap);
        let dt = rec.times[b] - rec.times[a];
        for (i, p) in rec.at(k).iter().enumerate() {
            let mut x = [0.0; 3];
            x[..dim].copy_from_slice(&p.x[..dim]);
            let (omega, phi) = if rec.has_omega {
                let f = world.path.eval(p.omega).f;
                let mut phi = [0.0; 3];
                for j in 0..dim {
                    phi[j] = x[j] - f[j];
                }
                (p.omega, phi)
            } else {
                let phi = closest.map_or([f64::NAN; 3], |c| c.phi(world, &x, dim));
                (f64::NAN, phi)
            };
            let omega_dot = if p.omega_dot.is_finite() {
                p.omega_dot
            } else if rec.has_omega && dt > 0.0 {
                (rec.at(b)[i].omega - rec.at(a)[i].omega) / dt
            } else {
                f64::NAN
            };
            traj.samples.push(RobotSample {
                x,
                omega,
                omega_hat: f64::NAN,
                phi,
                omega_dot,
                alive: p.alive,
            });
        }
        traj.min_gap_between.push(f64::INFINITY);
        if matches!(world.plant, Plant::Pool(_)) {
            // the heading is logged; the vessel's velocities and thrusts are not
            traj.vessels
                .extend(rec.at(k).iter().map(|p| crate::sim::trajectory::VesselSample {
                    heading: p.heading,
                    surge: f64::NAN,
                    sway: f64::NAN,
                    yaw_rate: f64::NAN,
                    tau1: f64::NAN,
                    tau2: f64::NAN,
                    thrust_left: f64::NAN,
                    thrust_right: f64::NAN,
                }));
        }
    }
    traj
}

/// The hull-clearance report of the logged poses (None without hulls).
fn safety(rec: &Recording, world: &World) -> Result<Option<crate::safety::SafetyReport>> {
    let Some(mut m) = crate::sim::recorder::safety_monitor(world) else {
        return Ok(None);
    };
    let n = rec.robots;
    let mut poses: Vec<HullPose> = Vec::with_capacity(n);
    let mut vels: Vec<[f64; 3]> = vec![[0.0; 3]; n];
    let mut omegas: Vec<f64> = vec![f64::NAN; n];
    let mut prev: Vec<Option<Rotation>> = vec![None; n];
    for k in 0..rec.times.len() {
        let (a, b) = diff_span(&rec.times, k, f64::INFINITY);
        let dt = rec.times[b] - rec.times[a];
        poses.clear();
        for (i, p) in rec.at(k).iter().enumerate() {
            let (pa, pb) = (rec.at(a)[i].x, rec.at(b)[i].x);
            for j in 0..3 {
                vels[i][j] = if dt > 0.0 { (pb[j] - pa[j]) / dt } else { 0.0 };
            }
            let pose = match &world.plant {
                Plant::Pool(_) => HullPose::planar(p.x[0], p.x[1], p.heading),
                Plant::Tank(_) => HullPose {
                    p: p.x,
                    q: Rotation::from_xyzw(p.q[1], p.q[2], p.q[3], p.q[0]),
                },
                Plant::SingleIntegrator => {
                    let mut x = [0.0; 3];
                    x[..world.dim].copy_from_slice(&p.x[..world.dim]);
                    if rec.has_heading {
                        HullPose {
                            p: x,
                            q: Rotation::from_xyzw(p.q[1], p.q[2], p.q[3], p.q[0]),
                        }
                    } else {
                        let mut v = vels[i];
                        v[world.dim..].iter_mut().for_each(|c| *c = 0.0);
                        HullPose::along(x, v, prev[i])
                    }
                }
            };
            prev[i] = Some(pose.q);
            poses.push(pose);
            omegas[i] = p.omega;
        }
        if matches!(world.plant, Plant::Pool(_)) {
            vels.iter_mut().for_each(|v| v[2] = 0.0);
        }
        m.tick(rec.times[k], &poses, &vels, &omegas);
    }
    if let Some((t, e)) = m.failure() {
        return Err(Error::Simulation {
            t: *t,
            msg: format!("hull clearance of the logged poses could not be measured: {e}"),
        });
    }
    Ok(Some(m.finish()))
}

/// `world` started from the log's first poses (and ω when logged; else the world's own
/// ω), validated and checked (C1–C5) as a world file's start.
pub fn start_world(rec: &Recording, world: &World) -> Result<World> {
    if rec.robots != world.len() {
        return Err(Error::invalid(
            &rec.path,
            "robots",
            format!(
                "the log has {} robots; the world {} has {}",
                rec.robots,
                world.name,
                world.len()
            ),
        ));
    }
    let mut file = world.resolved_file.clone();
    let first = rec.at(0);
    let pool = matches!(world.plant, Plant::Pool(_));
    file.robots = crate::world::RobotsSpec::Explicit(
        first
            .iter()
            .enumerate()
            .map(|(i, p)| crate::world::RobotStart {
                position: p.x[..world.dim].to_vec(),
                omega: if rec.has_omega { p.omega } else { world.omegas[i] },
                heading: (pool && rec.has_heading).then_some(p.heading),
            })
            .collect(),
    );
    crate::world::LoadOptions::new()
        .seed(world.seed)
        .limits(world.limits)
        .from_file(file, &world.source)
}

impl Format {
    /// Whether the format can carry ω.
    pub fn carries_omega(self) -> bool {
        !matches!(self, Format::Motive)
    }
}
