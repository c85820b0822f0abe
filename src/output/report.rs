//! Reports: the readable text, the summary JSON, and the output directory
//! (`trajectory.csv`, `summary.json`, `world.ron`), each written to a temporary file
//! and renamed, so an output is whole or absent.
//!
//! Not covered: computing the metrics (`analysis`), putting directories in place
//! (`output::outdir`), and reading the files back (`output::rundir`).

use crate::analysis::metrics::Metrics;
use crate::engine::integrator::Stats;
use crate::error::Result;
use crate::number::{self, Style};
use crate::sim::trajectory::Trajectory;
use crate::world::conditions::Assessment;
use crate::world::{Controller, World};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// Version of the output files' contract, written as `schema_version` in summary.json.
pub const SCHEMA_VERSION: u32 = 1;

/// The object printed by `--json` and written to `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Version of the output contract (docs/outputs.md, docs/summary.schema.json):
    /// it changes when a key or a column changes name, meaning or type.
    pub schema_version: u32,
    /// The world's name.
    pub world: String,
    /// The seed the run used.
    pub seed: u64,
    /// Number of robots.
    pub robots: usize,
    /// Dimension of the path (2 or 3).
    pub dim: usize,
    /// `dgvf` or `fixed-ordering`.
    pub controller: &'static str,
    /// Safety radius r (in ω).
    pub safety_radius: f64,
    /// Sensing radius R (in ω).
    pub sensing_radius: f64,
    /// End of the simulated time (s).
    pub t_end: f64,
    /// Definition 2's claims and the measured values (flattened into the object).
    #[serde(flatten)]
    pub metrics: Metrics,
    /// When the run stopped before t_end: {t, reason}.
    pub stopped: Option<Stopped>,
    /// The integrator's work.
    pub solver: Stats,
    /// `single-integrator` or `pool`.
    pub plant: &'static str,
    /// Hull clearance (worlds with hulls).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub safety: Option<crate::safety::SafetyReport>,
    /// What the barrier safety filter did (worlds with `safety_filter`); its per-tick
    /// series is in barrier.csv.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub safety_filter: Option<crate::safety::BarrierReport>,
    /// Path crossings the final platoon is long enough to occupy twice at once.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub crossing_warnings: Vec<String>,
    /// Tank runs: the working vehicles' attitude over the recorded samples.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub attitude: Option<AttitudeReport>,
    /// Pool and tank runs: per vessel.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub vessels: Vec<VesselReport>,
    /// A recorded experiment judged by `platoon assess` (absent for a simulated run):
    /// the log, what it has, what could not be judged, and the reader's warnings.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<crate::log::Source>,
}

/// Tilt above which a tank vehicle counts as off level in the report (deg).
pub const TILT_LIMIT_DEG: f64 = 10.0;

/// The attitude of a tank run's working vehicles: tilt = acos(cos φ cos θ), the angle
/// between the body and world z axes, over the recorded samples while alive (record at
/// the physics rate, `time.sample_rate_hz`, to see every step).
#[derive(Clone, Debug, Serialize)]
pub struct AttitudeReport {
    /// Largest tilt (deg).
    pub max_tilt_deg: f64,
    /// The vehicle (from 1) of it.
    pub max_tilt_robot: usize,
    /// Time of the largest tilt (s).
    pub max_tilt_t_s: f64,
    /// Fraction of the working vehicles' samples tilted above [`TILT_LIMIT_DEG`].
    pub above_10deg_fraction: f64,
}

/// Tilt (deg) of ZYX Euler roll and pitch.
fn tilt_deg(attitude: &[f64; 3]) -> f64 {
    (attitude[0].cos() * attitude[1].cos())
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

/// Per vehicle the largest tilt while alive (deg), and the run's [`AttitudeReport`];
/// None without vehicle samples (pool and single-integrator runs).
fn attitude(traj: &Trajectory) -> Option<(Vec<f64>, AttitudeReport)> {
    let n = traj.robots;
    if traj.vehicles.is_empty() || n == 0 {
        return None;
    }
    let mut per = vec![0.0_f64; n];
    let mut worst = AttitudeReport {
        max_tilt_deg: 0.0,
        max_tilt_robot: 1,
        max_tilt_t_s: traj.times.first().copied().unwrap_or(0.0),
        above_10deg_fraction: 0.0,
    };
    let (mut above, mut rows) = (0usize, 0usize);
    for (j, (v, s)) in traj.vehicles.iter().zip(&traj.samples).enumerate() {
        if !s.alive {
            continue;
        }
        let (k, i) = (j / n, j % n);
        let t = tilt_deg(&v.attitude);
        per[i] = per[i].max(t);
        if t > worst.max_tilt_deg {
            worst.max_tilt_deg = t;
            worst.max_tilt_robot = i + 1;
            worst.max_tilt_t_s = traj.times[k];
        }
        above += usize::from(t > TILT_LIMIT_DEG);
        rows += 1;
    }
    worst.above_10deg_fraction = if rows > 0 { above as f64 / rows as f64 } else { 0.0 };
    Some((per, worst))
}

/// Per-vessel figures of a pool run.
#[derive(Clone, Debug, Serialize)]
pub struct VesselReport {
    /// Robot id (from 1).
    pub id: usize,
    /// Fraction of physics steps with a motor command clipped by its limits.
    pub saturated_fraction: f64,
    /// Tank vehicles: the largest tilt while working, over the recorded samples (deg).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_tilt_deg: Option<f64>,
}

/// Why and when a run stopped before t_end.
#[derive(Clone, Debug, Serialize)]
pub struct Stopped {
    /// Simulated time of the stop (s).
    pub t: f64,
    /// What stopped it.
    pub reason: String,
}

/// The controller's name in the summary: `dgvf` or `fixed-ordering`.
pub fn controller_name(w: &World) -> &'static str {
    match w.controller {
        Controller::Dgvf { .. } => "dgvf",
        Controller::FixedOrdering { .. } => "fixed-ordering",
    }
}

/// The summary of a finished run of `world` with its `metrics`.
pub fn summary(world: &World, run: &crate::sim::Run, metrics: Metrics) -> Summary {
    let traj = &run.trajectory;
    let spread: f64 = metrics.final_gaps.iter().sum();
    let att = attitude(traj);
    Summary {
        schema_version: SCHEMA_VERSION,
        world: world.name.clone(),
        seed: world.seed,
        robots: world.len(),
        dim: world.dim,
        controller: controller_name(world),
        safety_radius: world.safety_radius,
        sensing_radius: world.sensing_radius,
        t_end: world.time.t_end,
        metrics,
        stopped: traj.stopped.as_ref().map(|(t, r)| Stopped {
            t: *t,
            reason: r.clone(),
        }),
        solver: run.stats,
        plant: world.plant.label(),
        safety: run.safety.clone(),
        safety_filter: run.barrier.clone(),
        crossing_warnings: {
            crate::safety::crossings(&world.path, 1e-6)
                .into_iter()
                .filter(|c| spread >= c.span)
                .map(|c| {
                    format!(
                        "the final platoon spans {spread:.3} in ω ≥ {:.3}, the ω between the two passes through the crossing at ({:.3}, {:.3}, {:.3}): two robots can meet there",
                        c.span, c.position[0], c.position[1], c.position[2]
                    )
                })
                .collect()
        },
        vessels: run
            .saturated_fraction
            .iter()
            .enumerate()
            .map(|(i, &f)| VesselReport {
                id: i + 1,
                saturated_fraction: f,
                max_tilt_deg: att.as_ref().map(|(per, _)| per[i]),
            })
            .collect(),
        attitude: att.map(|(_, a)| a),
        source: None,
    }
}

/// The summary as pretty JSON (what `--json` prints and `summary.json` holds). A log's
/// summary has `null` for every claim and value it cannot judge (its `source` says why).
pub fn to_json(s: &Summary) -> String {
    let text = match s.source.as_ref().filter(|src| !src.not_judged.is_empty()) {
        None => serde_json::to_string_pretty(s),
        Some(src) => serde_json::to_value(s).and_then(|mut v| {
            unjudged(&mut v, src);
            serde_json::to_string_pretty(&v)
        }),
    };
    text.unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}

/// Null the claims a log cannot judge, the verdict, and the values they rest on.
fn unjudged(v: &mut serde_json::Value, src: &crate::log::Source) {
    use serde_json::Value;
    for k in &src.not_judged {
        v["claims"][*k] = Value::Null;
    }
    v["platoon"] = Value::Null;
    if !src.omega_logged {
        for k in ["ordering", "final_gaps", "final_omega_dot"] {
            v[k] = Value::Array(Vec::new());
        }
        for k in [
            "window_omega_dot_spread",
            "window_min_abs_omega_dot",
            "window_min_gap",
            "window_max_gap",
            "min_virtual_gap",
        ] {
            v[k] = Value::Null;
        }
    }
    if src.not_judged.contains(&"path_convergence") {
        for k in ["convergence_time_s", "final_max_abs_phi", "window_max_abs_phi"] {
            v[k] = Value::Null;
        }
    }
}

/// The readable report of a recorded experiment (`platoon assess`): the source and its
/// warnings, then the claims as for a run, those the log cannot judge said so.
pub fn log_text(world: &World, s: &Summary) -> String {
    let mut o = String::new();
    // writing into a String cannot fail
    let _ = write_log_text(&mut o, world, s);
    o
}

fn write_log_text(o: &mut String, world: &World, s: &Summary) -> std::fmt::Result {
    let Some(src) = &s.source else {
        return write_text(o, world, s);
    };
    writeln!(
        o,
        "log {} ({}): {} robots ({}), {} instants over {:.3} s, judged against world {}",
        src.file,
        src.format,
        s.robots,
        src.names.join(", "),
        src.samples,
        s.metrics.t_final,
        s.world
    )?;
    if let Some(f) = &src.frame {
        writeln!(o, "frame: {f}")?;
    }
    writeln!(
        o,
        "ω: {}; ω̇: {}",
        if src.omega_logged { "logged" } else { "not logged" },
        src.omega_dot
    )?;
    for w in &src.warnings {
        writeln!(o, "warning: {w}")?;
    }
    if src.not_judged.is_empty() {
        write_claims(o, world, s)?;
        write_final(o, world, s)?;
    } else {
        write_unjudged(o, world, s, src)?;
    }
    if let Some(sf) = &s.safety {
        write_safety(o, sf)?;
    }
    Ok(())
}

/// Claims of a log without ω: claim 1 by the closest path point, the others not judged.
fn write_unjudged(o: &mut String, world: &World, s: &Summary, src: &crate::log::Source) -> std::fmt::Result {
    let m = &s.metrics;
    let ms = &world.metrics;
    writeln!(
        o,
        "Definition 2 over the final window [{:.2}, {:.2}] s:",
        m.window_start_s, m.t_final
    )?;
    if src.not_judged.contains(&"path_convergence") {
        writeln!(o, "  1 path convergence  not judged")?;
    } else {
        writeln!(
            o,
            "  1 path convergence  {}  max|φ| = {:.3e} m (tol {}), φ to the closest path point",
            yes(m.claims.path_convergence),
            m.window_max_abs_phi,
            ms.tol_phi
        )?;
        convergence_line(o, ms.tol_phi, m.convergence_time_s)?;
    }
    writeln!(o, "  2 common speed      not judged")?;
    writeln!(o, "  3 gaps in band      not judged")?;
    writeln!(o, "  4 no overlap        not judged")?;
    writeln!(
        o,
        "not judged: {} ({})",
        src.not_judged.join(", "),
        src.not_judged_reason
    )?;
    writeln!(
        o,
        "spontaneous-ordering platoon: not judged; ordering and gaps: not judged"
    )
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "NO "
    }
}

fn list_f(v: &[f64], prec: usize) -> String {
    v.iter().map(|x| format!("{x:.prec$}")).collect::<Vec<_>>().join(" ")
}

/// The readable report of a run.
pub fn text(world: &World, s: &Summary) -> String {
    let mut o = String::new();
    // writing into a String cannot fail
    let _ = write_text(&mut o, world, s);
    o
}

/// The text of [`text`] into `o`.
fn write_text(o: &mut String, world: &World, s: &Summary) -> std::fmt::Result {
    write_claims(o, world, s)?;
    write_final(o, world, s)?;
    if let Some(sf) = &s.safety {
        write_safety(o, sf)?;
    }
    if let Some(b) = &s.safety_filter {
        write_barrier(o, b)?;
    }
    for wmsg in &s.crossing_warnings {
        writeln!(o, "warning: {wmsg}")?;
    }
    if let Some(a) = &s.attitude {
        writeln!(
            o,
            "attitude: largest tilt of a working vehicle {:.2}° (vehicle {} at t = {:.3} s), {:.2} % of the working samples above {TILT_LIMIT_DEG}°",
            a.max_tilt_deg,
            a.max_tilt_robot,
            a.max_tilt_t_s,
            100.0 * a.above_10deg_fraction
        )?;
    }
    for v in &s.vessels {
        write!(
            o,
            "vessel {}: motors saturated {:.1} % of the time",
            v.id,
            100.0 * v.saturated_fraction
        )?;
        match v.max_tilt_deg {
            Some(t) => writeln!(o, ", largest tilt {t:.2}°")?,
            None => writeln!(o)?,
        }
    }
    writeln!(
        o,
        "solver: {} steps ({} rejected), {} f-evals, {} Jacobians",
        s.solver.steps, s.solver.rejected, s.solver.rhs_evals, s.solver.jacobians
    )
}

/// The header, a stop, and Definition 2's four claims with the overlaps.
fn write_claims(o: &mut String, world: &World, s: &Summary) -> std::fmt::Result {
    let m = &s.metrics;
    writeln!(
        o,
        "world {} (seed {}): {} robots in {}D, {}, t_end {} s",
        s.world, s.seed, s.robots, s.dim, s.controller, s.t_end
    )?;
    if let Some(st) = &s.stopped {
        writeln!(o, "STOPPED at t = {:.6} s: {}", st.t, st.reason)?;
    }
    let ms = &world.metrics;
    writeln!(
        o,
        "Definition 2 over the final window [{:.2}, {:.2}] s, alive robots {:?}:",
        m.window_start_s, m.t_final, m.alive
    )?;
    writeln!(
        o,
        "  1 path convergence  {}  max|φ| = {:.3e} m (tol {})",
        yes(m.claims.path_convergence),
        m.window_max_abs_phi,
        ms.tol_phi
    )?;
    writeln!(
        o,
        "  2 common speed      {}  max|ω̇ᵢ−ω̇ₖ| = {:.3e} (tol {}), min|ω̇| = {:.4} (≥ {})",
        yes(m.claims.common_speed),
        m.window_omega_dot_spread,
        ms.tol_omega_dot,
        m.window_min_abs_omega_dot,
        ms.min_speed
    )?;
    if ms.rate_window_s > 0.0 {
        writeln!(
            o,
            "                          (ω̇ as the mean rate over {} s)",
            ms.rate_window_s
        )?;
    }
    let gaps = match (m.window_min_gap, m.window_max_gap) {
        (Some(lo), Some(hi)) => format!("adjacent gaps in [{lo:.4}, {hi:.4}]"),
        _ => "no gaps: fewer than two robots alive".to_string(),
    };
    writeln!(
        o,
        "  3 gaps in ({}, {})  {}  {gaps}",
        s.safety_radius,
        s.sensing_radius,
        yes(m.claims.gaps_in_band),
    )?;
    writeln!(
        o,
        "  4 no overlap        {}  min |ωᵢ−ωₖ| over the run = {} (r = {})",
        yes(m.claims.no_overlap),
        m.min_virtual_gap.map_or("n/a".into(), |g| format!("{g:.6}")),
        s.safety_radius
    )?;
    for ov in m.overlaps.iter().take(10) {
        writeln!(
            o,
            "    overlap: robots {} and {} at t = {:.4} s, |Δω| = {:.6}",
            ov.pair.0, ov.pair.1, ov.t, ov.gap
        )?;
    }
    if m.overlaps.len() > 10 {
        writeln!(o, "    … {} overlap onsets in all", m.overlaps.len())?;
    }
    Ok(())
}

/// The verdict, convergence time, ordering and final values.
fn write_final(o: &mut String, world: &World, s: &Summary) -> std::fmt::Result {
    let m = &s.metrics;
    let ms = &world.metrics;
    writeln!(
        o,
        "spontaneous-ordering platoon: {}",
        if m.platoon { "yes" } else { "no" }
    )?;
    convergence_line(o, ms.tol_phi, m.convergence_time_s)?;
    let ord: Vec<String> = m.ordering.iter().map(|i| i.to_string()).collect();
    writeln!(o, "ordering (ascending ω): {{{}}}", ord.join(","))?;
    writeln!(o, "final gaps: {}", list_f(&m.final_gaps, 4))?;
    writeln!(o, "final ω̇ (robots {:?}): {}", m.alive, list_f(&m.final_omega_dot, 4))?;
    writeln!(o, "final max|φ|: {:.3e} m", m.final_max_abs_phi)
}

/// Hull clearance and contacts.
fn write_safety(o: &mut String, sf: &crate::safety::SafetyReport) -> std::fmt::Result {
    let f = |x: Option<f64>| x.map_or("n/a".to_string(), |v| format!("{v:.4} m"));
    writeln!(
        o,
        "hull clearance ({}, {} instants): min hull–hull {}{}, min hull–wall {}",
        sf.hull,
        sf.ticks,
        f(sf.min_hull_clearance_m),
        match (sf.min_hull_clearance_pair, sf.min_hull_clearance_t) {
            (Some(p), Some(t)) => format!(" (robots {} and {} at t = {t:.3} s)", p.0, p.1),
            _ => String::new(),
        },
        f(sf.min_wall_clearance_m)
    )?;
    writeln!(
        o,
        "contacts (clearance ≤ {} m): {} hull–hull, {} hull–wall; near misses (≤ {} m, no touch): {}; virtually safe but in contact: {} moments",
        sf.margin_m,
        sf.hull_contacts,
        sf.wall_contacts,
        sf.near_miss_distance_m,
        sf.near_misses,
        sf.virtual_safe_physically_unsafe
    )?;
    for c in sf.contacts.iter().take(10) {
        let who = if c.kind == "wall" {
            format!("vessel {} and a wall", c.a)
        } else {
            format!("robots {} and {}", c.a, c.b)
        };
        writeln!(
            o,
            "    contact: {who} from t = {:.3} s to {}, deepest penetration {:.4} m, impact at {:.3} m/s",
            c.start,
            c.end.map_or("the end".to_string(), |e| format!("{e:.3} s")),
            c.max_penetration_m,
            c.impact_speed_m_s
        )?;
    }
    if sf.contacts.len() > 10 {
        writeln!(o, "    … {} contacts in all (contacts.csv)", sf.contacts.len())?;
    }
    Ok(())
}

/// The thrust-level barrier filter's activity (ticks are physics steps).
fn write_thrust_barrier(
    o: &mut String,
    b: &crate::safety::BarrierReport,
    th: &crate::safety::ThrustParams,
    pct: impl Fn(u64, u64) -> f64,
) -> std::fmt::Result {
    let p = &b.params;
    writeln!(
        o,
        "safety filter: barrier on the thrust, {} (γ = {:.3} 1/s, braking {} m/s² after {:.3} s, margin {} m, {})",
        match p.mode {
            crate::safety::BarrierMode::Decentralised => "decentralised",
            crate::safety::BarrierMode::Centralised => "centralised",
        },
        p.gain,
        th.brake,
        th.lag,
        p.margin,
        match th.capsule {
            Some((l, rc)) => format!(
                "capsules of half axis {l:.4} m and radius {rc:.4} m, walls by the centre disc of radius {:.4} m",
                p.radius
            ),
            None => format!("centre disc radius {:.4} m", p.radius),
        }
    )?;
    let units = ActivityUnits {
        ticks: "physics steps",
        robot_ticks: "vessel-steps",
        change: "motor thrust change",
        unit: "N",
        barrier: "barrier value h_b",
        none: "none",
    };
    write_activity(o, b, &units, pct)
}

/// Names and units of the barrier report's two activity lines: the velocity level's
/// corrections are speeds per guidance tick, the thrust level's thrusts per step.
struct ActivityUnits {
    ticks: &'static str,
    robot_ticks: &'static str,
    change: &'static str,
    unit: &'static str,
    barrier: &'static str,
    none: &'static str,
}

/// How often the barrier filter acted and by how much, and its programs' health.
fn write_activity(
    o: &mut String,
    b: &crate::safety::BarrierReport,
    u: &ActivityUnits,
    pct: impl Fn(u64, u64) -> f64,
) -> std::fmt::Result {
    writeln!(
        o,
        "  active in {:.1} % of {} {} ({:.1} % of {}); {} mean {:.4} {unit} ({:.4} when active), max {:.4} {unit} at t = {:.3} s",
        pct(b.active_ticks, b.ticks),
        b.ticks,
        u.ticks,
        pct(b.active_robot_ticks, b.robot_ticks),
        u.robot_ticks,
        u.change,
        b.mean_correction,
        b.mean_active_correction,
        b.max_correction,
        b.max_correction_t,
        unit = u.unit
    )?;
    let h = if b.min_barrier.is_finite() {
        let who = match b.min_barrier_pair {
            (i, 0) => format!("robot {i} and a wall"),
            (i, j) => format!("robots {i} and {j}"),
        };
        format!("{:.4} m ({who} at t = {:.3} s)", b.min_barrier, b.min_barrier_t)
    } else {
        u.none.to_string()
    };
    writeln!(
        o,
        "  infeasible programs {} (largest slack {:.4} {}), solver failures {}; smallest {} {h}",
        b.infeasible, b.max_slack, u.unit, b.solver_failures, u.barrier
    )
}

/// The barrier filter's activity.
fn write_barrier(o: &mut String, b: &crate::safety::BarrierReport) -> std::fmt::Result {
    let p = &b.params;
    let pct = |a: u64, n: u64| if n == 0 { 0.0 } else { 100.0 * a as f64 / n as f64 };
    if let Some(th) = &b.thrust {
        return write_thrust_barrier(o, b, th, pct);
    }
    writeln!(
        o,
        "safety filter: barrier, {} (γ = {:.3} 1/s, margin {} m, enclosing radius {:.4} m, δ = {} m/s, lag {:.3} s{})",
        match p.mode {
            crate::safety::BarrierMode::Decentralised => "decentralised",
            crate::safety::BarrierMode::Centralised => "centralised",
        },
        p.gain,
        p.margin,
        p.radius,
        p.disturbance,
        p.lag,
        p.max_speed.map_or(String::new(), |v| format!(", speed ≤ {v} m/s"))
    )?;
    let units = ActivityUnits {
        ticks: "ticks",
        robot_ticks: "robot-ticks",
        change: "‖u − u_nom‖",
        unit: "m/s",
        barrier: "barrier value",
        none: "none within reach",
    };
    write_activity(o, b, &units, pct)?;
    if b.deadlocks.is_empty() {
        writeln!(
            o,
            "  deadlocks (speed < {} of nominal for ≥ {} s, off the path): none",
            p.deadlock_fraction, p.deadlock_time
        )?;
    } else {
        writeln!(
            o,
            "  deadlocks (speed < {} of nominal for ≥ {} s, off the path): {}",
            p.deadlock_fraction,
            p.deadlock_time,
            b.deadlocks
                .iter()
                .take(10)
                .map(|d| format!("robot {} {:.2}–{:.2} s", d.robot, d.start, d.end))
                .collect::<Vec<_>>()
                .join(", ")
        )?;
    }
    Ok(())
}

/// The readable report of `platoon check`.
pub fn check_text(world: &World, a: &Assessment) -> String {
    let mut o = String::new();
    // writing into a String cannot fail
    let _ = write_check_text(&mut o, world, a);
    o
}

/// The text of [`check_text`] into `o`.
fn write_check_text(o: &mut String, world: &World, a: &Assessment) -> std::fmt::Result {
    let f = &a.facts;
    writeln!(
        o,
        "world {} ({}): {} robots in {}D, {}",
        world.name,
        world.source.display(),
        f.robots,
        f.dim,
        controller_name(world)
    )?;
    for v in &a.verdicts {
        writeln!(
            o,
            "  {} {}  [{}] {}",
            v.name,
            if v.ok { "ok  " } else { "FAIL" },
            v.field,
            v.detail
        )?;
    }
    writeln!(o, "implied:")?;
    match (f.period, f.path_length_m) {
        (Some(t), Some(l)) => {
            writeln!(o, "  path period {t:.6} in ω, length {l:.4} m")?;
        }
        _ => {
            writeln!(o, "  open path")?;
        }
    }
    writeln!(
        o,
        "  platoon span N·R = {:.4} (arc length up to {:.4} m)",
        f.platoon_span, f.platoon_arc_m
    )?;
    writeln!(
        o,
        "  max |f'| = {:.4} m, max |f''| = {:.4} m",
        f.max_abs_df, f.max_abs_ddf
    )?;
    if let Some(e) = &f.estimator {
        writeln!(o, "  estimator eigenvalues of L+B: {}", list_f(&e.eigenvalues, 4))?;
        writeln!(
            o,
            "  estimator slowest decay rate: {} 1/s (time constant {} s)",
            crate::error::num4(e.slowest_rate),
            crate::error::fixed(1.0 / e.slowest_rate, 3)
        )?;
    }
    for c in &f.crossings {
        writeln!(
            o,
            "  self-intersection at ({:.4}, {:.4}, {:.4}): ω = {:.4} and {:.4} (span {:.4})",
            c.position[0], c.position[1], c.position[2], c.omega.0, c.omega.1, c.span
        )?;
    }
    if let Some(g) = &f.hull_guarantee {
        writeln!(
            o,
            "  hull clearance guaranteed by r: {:.4} m (worst: hulls tangent at ω = {:.4} and ω + {:.4}; spacings r to {:.4} checked)",
            g.clearance_m, g.at_omega, g.spacing, g.span
        )?;
    }
    if let Some(fz) = &f.feasibility {
        write!(o, "{fz}")?;
    }
    for wmsg in &f.warnings {
        writeln!(o, "warning: {wmsg}")?;
    }
    writeln!(o, "valid: {}", if a.ok() { "yes" } else { "no" })
}

/// A float as every output file writes it: [`crate::number::text`] in
/// [`Style::RoundTrip`] (docs/outputs.md).
pub fn float_text(x: f64) -> String {
    number::text(x, Style::RoundTrip)
}

/// The columns tank runs add to trajectory.csv (docs/outputs.md), after `omega_dot`.
pub const TANK_COLUMNS: &str = ",roll,pitch,yaw,surge,sway,heave,roll_rate,pitch_rate,yaw_rate,thrust_total,saturated";

/// The trajectory as CSV: one row per sample and robot.
pub fn trajectory_csv(traj: &Trajectory) -> String {
    let mut o = String::with_capacity(traj.samples.len() * 120);
    // writing into a String cannot fail
    let _ = write_trajectory_csv(&mut o, traj);
    o
}

/// The text of [`trajectory_csv`] into `o`.
fn write_trajectory_csv(o: &mut String, traj: &Trajectory) -> std::fmt::Result {
    let d = traj.dim;
    let axes = ["x", "y", "z"];
    o.push_str("t,robot,alive");
    for a in &axes[..d] {
        write!(o, ",{a}")?;
    }
    o.push_str(",omega,omega_hat");
    for a in &axes[..d] {
        write!(o, ",phi_{a}")?;
    }
    o.push_str(",omega_dot");
    let pool = !traj.vessels.is_empty();
    if pool {
        o.push_str(",heading,surge,sway,yaw_rate,tau1,tau2,thrust_left,thrust_right");
    }
    let tank = !traj.vehicles.is_empty();
    if tank {
        o.push_str(TANK_COLUMNS);
    }
    o.push('\n');
    for k in 0..traj.len() {
        let t = traj.times[k];
        for (i, s) in traj.at(k).iter().enumerate() {
            number::write(o, t, Style::RoundTrip);
            write!(o, ",{},{}", i + 1, u8::from(s.alive))?;
            // a value the run does not have (a log's ω̂) is an empty field, never NaN
            let put = |o: &mut String, x: f64| {
                o.push(',');
                if x.is_finite() {
                    number::write(o, x, Style::RoundTrip);
                }
            };
            for j in 0..d {
                put(o, s.x[j]);
            }
            put(o, s.omega);
            put(o, s.omega_hat);
            for j in 0..d {
                put(o, s.phi[j]);
            }
            put(o, s.omega_dot);
            if pool {
                let v = &traj.vessels[k * traj.robots + i];
                for x in [
                    v.heading,
                    v.surge,
                    v.sway,
                    v.yaw_rate,
                    v.tau1,
                    v.tau2,
                    v.thrust_left,
                    v.thrust_right,
                ] {
                    put(o, x);
                }
            }
            if tank {
                let v = &traj.vehicles[k * traj.robots + i];
                for &x in v.attitude.iter().chain(&v.nu) {
                    put(o, x);
                }
                put(o, v.thrust_total);
                write!(o, ",{}", u8::from(v.saturated))?;
            }
            o.push('\n');
        }
    }
    Ok(())
}

/// Each contact: kind, pair, start, end, deepest clearance, positions at the start.
pub fn contacts_csv(sf: &crate::safety::SafetyReport) -> String {
    let mut o =
        String::from("kind,a,b,start,end,min_clearance_m,x_a,y_a,z_a,x_b,y_b,z_b,max_penetration_m,impact_speed_m_s\n");
    for c in &sf.contacts {
        o.push_str(&format!("{},{},{},", c.kind, c.a, c.b));
        number::write(&mut o, c.start, Style::RoundTrip);
        o.push(',');
        if let Some(e) = c.end {
            number::write(&mut o, e, Style::RoundTrip);
        }
        for x in std::iter::once(c.min_clearance_m)
            .chain(c.position_a)
            .chain(c.position_b)
            .chain([c.max_penetration_m, c.impact_speed_m_s])
        {
            o.push(',');
            number::write(&mut o, x, Style::RoundTrip);
        }
        o.push('\n');
    }
    o
}

/// The barrier filter per guidance tick: t, robots changed, largest ‖u − u_nom‖, the
/// smallest barrier value (empty when nothing was within reach).
pub fn barrier_csv(b: &crate::safety::BarrierReport) -> String {
    let mut o = String::from("t,active,max_correction_m_s,min_barrier_m\n");
    for e in &b.series {
        number::write(&mut o, e.t, Style::RoundTrip);
        o.push_str(&format!(",{},", e.active));
        number::write(&mut o, e.max_correction, Style::RoundTrip);
        o.push(',');
        if e.min_barrier.is_finite() {
            number::write(&mut o, e.min_barrier, Style::RoundTrip);
        }
        o.push('\n');
    }
    o
}

/// Write the run's outputs into `dir`, whole (see `output::outdir`).
pub fn write_outputs(dir: &Path, world: &World, traj: &Trajectory, s: &Summary) -> Result<()> {
    let mut st = crate::output::outdir::Staging::new(dir, "run")?;
    stage_outputs(&mut st, world, traj, s)?;
    st.commit()
}

/// Stage the run's files (trajectory.csv, world.ron, contacts.csv, barrier.csv,
/// summary.json).
pub fn stage_outputs(
    st: &mut crate::output::outdir::Staging,
    world: &World,
    traj: &Trajectory,
    s: &Summary,
) -> Result<()> {
    st.write("trajectory.csv", "run", trajectory_csv(traj).as_bytes())?;
    st.write(
        "world.ron",
        "run",
        crate::world::to_ron(&world.resolved_file).as_bytes(),
    )?;
    if let Some(sf) = &s.safety {
        st.write("contacts.csv", "run", contacts_csv(sf).as_bytes())?;
    }
    if let Some(b) = &s.safety_filter {
        st.write("barrier.csv", "run", barrier_csv(b).as_bytes())?;
    }
    st.write("summary.json", "run", (to_json(s) + "\n").as_bytes())
}

/// "convergence time (max|φ| ≤ tol to the end): …", in both report forms.
fn convergence_line(o: &mut impl std::fmt::Write, tol_phi: f64, t: Option<f64>) -> std::fmt::Result {
    writeln!(
        o,
        "convergence time (max|φ| ≤ {} to the end): {}",
        tol_phi,
        t.map_or("never".into(), |t| format!("{t:.2} s"))
    )
}
