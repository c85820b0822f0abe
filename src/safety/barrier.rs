//! The barrier safety filter (docs/model.md, "Barrier safety filter").
//!
//! Each guidance tick every working robot's commanded velocity u_nom is replaced by the
//! closest u (least squares) that keeps a smooth, conservative bound of every hull
//! clearance from shrinking faster than the barrier allows:
//!
//! ```text
//!   h_ij = ‖xᵢ − xⱼ‖ − (ρᵢ + ρⱼ + m)          pairs (ρ: radius of the disc or sphere
//!   h_iw = nᵀxᵢ − c − ρᵢ − m                   walls   that encloses the hull, m: margin)
//!   n̂ᵀ(uᵢ − uⱼ) ≥ −γ h_ij + δ_rel              n̂ = (xᵢ − xⱼ)/‖xᵢ − xⱼ‖
//!   nᵀuᵢ        ≥ −γ h_iw + δᵢ
//!   ‖uᵢ‖ ≤ v_max (a 16-gon inscribed in the disc; in 3D also |w| ≤ v_max)
//! ```
//!
//! with γ (1/s) the barrier gain, δ (m/s) a bound of each robot's velocity error
//! (disturbance, current, tracking) and δ_rel ≤ 2δ one of the difference of two
//! robots' errors (against a robot not controlled, 2δ). Why it holds: for any velocity history,
//! ‖Δx(t+τ)‖ ≥ n̂ᵀΔx(t+τ) = ‖Δx(t)‖ + ∫ n̂ᵀΔẋ, so if the robots move at u + e with
//! ‖e‖ ≤ δ over a tick of length T ≤ 1/γ, h(t+τ) ≥ (1 − γτ) h(t) ≥ 0. Single
//! integrators hold u over each tick (exact); vessels follow it through a tracker whose
//! lag the gain must respect (γ · lag ≤ 1/e, see [`BarrierParams::gain`]), and the margin
//! takes what remains.
//!
//! Decentralised (default): each robot solves its own program with half of each
//! constraint it shares with a working neighbour, and the whole of one with a robot
//! that is not controlled (broken down, drifting), whose measured velocity stands in
//! for uⱼ. Centralised: one program over every robot's u. A program that no u satisfies
//! gets one slack s ≥ 0 on its barrier rows (weight [`SLACK_WEIGHT`]), and the tick is
//! counted as infeasible.
//!
//! Covered: constraint assembly, the programs, activity, infeasibility and deadlock
//! statistics. Not covered: what the robots do with u (`sim`), the exact clearance that
//! judges the result ([`crate::safety::SafetyMonitor`]).

use super::monitor::Walls;
use crate::qp::{Constraints, QpFailure, QpSolver};
use serde::Serialize;

/// Weight of the slack that makes an infeasible program solvable, against 1 on each
/// velocity component (m²/s² per (m/s)²): a slack of 1 mm/s costs as much as a 0.1 m/s
/// change of u.
pub const SLACK_WEIGHT: f64 = 1e4;

/// Facets of the speed polygon (inscribed, so ‖u‖ ≤ v_max holds at its corners).
const SPEED_FACETS: usize = 16;

/// How the programs are split.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum BarrierMode {
    /// One program per robot (the paper's guidance is distributed).
    Decentralised,
    /// One program for the fleet.
    Centralised,
}

/// The filter's settings, resolved for a world (docs/model.md, "Barrier safety filter").
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BarrierParams {
    /// γ (1/s), linear class-K gain: a clearance h may shrink at most at γ h.
    pub gain: f64,
    /// m (m): added to the enclosing radii.
    pub margin: f64,
    /// The velocity-tracking lag the gain respects (s): 0 for single integrators; for
    /// vessels the tracker's time constant, half a guidance tick and the latency.
    pub lag: f64,
    /// δ (m/s): bound of each robot's velocity error (disturbance, current), used on
    /// walls and on robots that are not controlled.
    pub disturbance: f64,
    /// δ_rel (m/s): bound of ‖eᵢ − eⱼ‖ for two controlled robots' velocity errors (2δ
    /// at most; 0 for a uniform current, which drifts every robot alike).
    pub relative_disturbance: f64,
    /// ρ (m): radius of the disc (2D) or sphere (3D) that encloses the hull.
    pub radius: f64,
    /// Speed bound of the filtered command (m/s); None: no bound (single integrators).
    pub max_speed: Option<f64>,
    /// ℓ (m): surface vessels are filtered at the point ℓ ahead of the hull's centre on
    /// its axis, p = x + ℓ (cos ψ, sin ψ), which moves at ṗ = R(ψ) (u, v + ℓ r): its
    /// velocity is set by surge and yaw rate, within |u| ≤ u_max and |ℓ r| ≤ ℓ r_max
    /// (the Robotarium's unicycle form). 0 for robots that move in any direction.
    pub look_ahead: f64,
    /// The tracker's yaw-rate bound (rad/s) when `look_ahead` > 0.
    pub max_yaw_rate: Option<f64>,
    /// Split of the programs.
    pub mode: BarrierMode,
    /// A robot whose filtered speed stays below this fraction of its nominal speed for
    /// `deadlock_time` seconds, while off the path, is in a deadlock.
    pub deadlock_fraction: f64,
    /// Seconds (see `deadlock_fraction`).
    pub deadlock_time: f64,
    /// Off the path: |φ| above this (m), the world's tol_φ.
    pub off_path: f64,
}

/// A deadlock: a robot held below `deadlock_fraction` of its nominal speed, off the
/// path, from `start` to `end` (s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Deadlock {
    /// Robot id (1-based).
    pub robot: usize,
    /// When it began and ended (s); the end of the run if it had not ended.
    pub start: f64,
    /// See `start`.
    pub end: f64,
}

/// One tick of the filter, for the figure.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BarrierSample {
    /// Time (s).
    pub t: f64,
    /// Robots whose command the filter changed.
    pub active: usize,
    /// Largest ‖u − u_nom‖ (m/s).
    pub max_correction: f64,
    /// Smallest barrier value h over pairs and walls within reach (m); +∞ if none.
    pub min_barrier: f64,
}

/// What the filter did over a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BarrierReport {
    /// The settings.
    pub params: BarrierParams,
    /// Guidance ticks filtered, and those in which it changed at least one command (a
    /// change is ‖u − u_nom‖ > 10⁻⁹ (1 + ‖u_nom‖)).
    pub ticks: u64,
    /// See `ticks`.
    pub active_ticks: u64,
    /// Robot-ticks (working robots) and those changed.
    pub robot_ticks: u64,
    /// See `robot_ticks`.
    pub active_robot_ticks: u64,
    /// Mean ‖u − u_nom‖ over all robot-ticks and over the changed ones (m/s).
    pub mean_correction: f64,
    /// See `mean_correction`.
    pub mean_active_correction: f64,
    /// Largest ‖u − u_nom‖ (m/s) and when (s).
    pub max_correction: f64,
    /// See `max_correction`.
    pub max_correction_t: f64,
    /// Programs no u satisfied (solved with the slack): robot-ticks (decentralised) or
    /// ticks (centralised), and the largest slack (m/s).
    pub infeasible: u64,
    /// See `infeasible`.
    pub max_slack: f64,
    /// Programs the solver gave up on (the nominal command was kept).
    pub solver_failures: u64,
    /// Smallest barrier value over the run (m), when, and what it was between (robot
    /// ids, 1-based; 0 for a wall).
    pub min_barrier: f64,
    /// See `min_barrier`.
    pub min_barrier_t: f64,
    /// See `min_barrier`.
    pub min_barrier_pair: (usize, usize),
    /// Deadlocks.
    pub deadlocks: Vec<Deadlock>,
    /// The thrust-level filter's own settings (`level: Thrust`; then ticks are physics
    /// steps and corrections the motors' thrust change in N); none for the velocity level.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thrust: Option<super::thrust::ThrustParams>,
    /// Per tick (barrier.csv of a run directory, not summary.json).
    #[serde(skip)]
    pub series: Vec<BarrierSample>,
}

impl BarrierReport {
    /// Nothing done yet.
    pub(crate) fn empty(params: BarrierParams) -> Self {
        BarrierReport {
            params,
            ticks: 0,
            active_ticks: 0,
            robot_ticks: 0,
            active_robot_ticks: 0,
            mean_correction: 0.0,
            mean_active_correction: 0.0,
            max_correction: 0.0,
            max_correction_t: 0.0,
            infeasible: 0,
            max_slack: 0.0,
            solver_failures: 0,
            min_barrier: f64::INFINITY,
            min_barrier_t: 0.0,
            min_barrier_pair: (0, 0),
            deadlocks: Vec::new(),
            thrust: None,
            series: Vec::new(),
        }
    }

    /// Fraction of ticks in which the filter changed a command.
    pub fn active_fraction(&self) -> f64 {
        if self.ticks == 0 {
            0.0
        } else {
            self.active_ticks as f64 / self.ticks as f64
        }
    }
}

/// What the filter reads of the robots at a tick (one entry per robot).
pub struct BarrierInput<'a> {
    /// Time (s).
    pub t: f64,
    /// 2 or 3.
    pub dim: usize,
    /// Measured positions (m).
    pub positions: &'a [[f64; 3]],
    /// Measured velocities over ground (m/s): a robot not controlled moves at its own;
    /// a pair of controlled robots split their constraint about their mean.
    pub velocities: &'a [[f64; 3]],
    /// Whether the filter sets the robot's velocity (working and commanded by velocity).
    pub controlled: &'a [bool],
    /// |φ| of each robot (m), for the deadlock test.
    pub phi: &'a [f64],
    /// Headings ψ (rad), for the look-ahead form.
    pub headings: &'a [f64],
    /// The walls (pool sides; a basin's floor and surface), if any.
    pub walls: Option<Walls>,
}

/// A neighbour within reach: index, n̂ (from the neighbour to the robot), h.
#[derive(Clone, Copy, Debug)]
struct Near {
    j: usize,
    n: [f64; 3],
    h: f64,
}

/// The filter and its work space (nothing is allocated per tick once it has grown).
pub struct BarrierFilter {
    params: BarrierParams,
    solver: QpSolver,
    cons: Constraints,
    order: Vec<usize>,
    near: Vec<Vec<Near>>,
    x0: Vec<f64>,
    w: Vec<f64>,
    x: Vec<f64>,
    nominal: Vec<[f64; 3]>,
    entries: Vec<(usize, f64)>,
    /// The reach speed of the round under way (m/s).
    reach: f64,
    /// Per robot: since when it has been slow and off the path.
    slow_since: Vec<Option<f64>>,
    report: BarrierReport,
    sum_correction: f64,
}

impl BarrierFilter {
    /// A filter for `n` robots.
    pub fn new(params: BarrierParams, n: usize) -> Self {
        BarrierFilter {
            report: BarrierReport::empty(params.clone()),
            params,
            solver: QpSolver::default(),
            cons: Constraints::default(),
            order: Vec::with_capacity(n),
            near: vec![Vec::new(); n],
            x0: Vec::new(),
            w: Vec::new(),
            x: Vec::new(),
            nominal: vec![[0.0; 3]; n],
            entries: Vec::with_capacity(8),
            reach: 0.0,
            slow_since: vec![None; n],
            sum_correction: 0.0,
        }
    }

    /// The settings.
    pub fn params(&self) -> &BarrierParams {
        &self.params
    }

    /// Filter the commands `u` of the controlled robots in place (others untouched).
    /// Returns per robot whether its command changed, in `changed`.
    pub fn filter(&mut self, inp: &BarrierInput, u: &mut [[f64; 3]], changed: &mut Vec<bool>) {
        let n = u.len();
        changed.clear();
        changed.resize(n, false);
        // what the tracker will do anyway: faster commands scaled down, direction kept
        if let Some(vm) = self.params.max_speed {
            for i in 0..n {
                let s = norm(u[i]);
                if inp.controlled[i] && s > vm {
                    u[i].iter_mut().for_each(|x| *x *= vm / s);
                }
            }
        }
        self.nominal.copy_from_slice(u);
        let mut reach_speed = self.reach_speed(inp, u);
        let mut min_h = f64::INFINITY;
        let mut min_pair = (0, 0);
        for _round in 0..4 {
            (min_h, min_pair) = self.neighbours(inp, reach_speed);
            self.reach = reach_speed;
            u.copy_from_slice(&self.nominal);
            match self.params.mode {
                BarrierMode::Decentralised => {
                    for i in 0..n {
                        if inp.controlled[i] {
                            self.solve_one(inp, i, u);
                        }
                    }
                }
                BarrierMode::Centralised => self.solve_all(inp, u),
            }
            // every constraint a solution could violate was within reach
            let speed = self.reach_speed(inp, u);
            if speed <= reach_speed * (1.0 + 1e-12) {
                break;
            }
            reach_speed = speed;
        }
        self.account(inp, u, changed, min_h, min_pair);
    }

    /// The report so far; deadlocks still open end at `t_end`.
    pub fn finish(mut self, t_end: f64) -> BarrierReport {
        for (i, s) in self.slow_since.iter().enumerate() {
            if let Some(t0) = s {
                if t_end - t0 >= self.params.deadlock_time {
                    self.report.deadlocks.push(Deadlock {
                        robot: i + 1,
                        start: *t0,
                        end: t_end,
                    });
                }
            }
        }
        self.report
            .deadlocks
            .sort_by(|a, b| a.start.total_cmp(&b.start).then(a.robot.cmp(&b.robot)));
        let rt = self.report.robot_ticks.max(1) as f64;
        self.report.mean_correction = self.sum_correction / rt;
        self.report.mean_active_correction /= self.report.active_robot_ticks.max(1) as f64;
        self.report
    }

    /// Largest speed a robot can have in a constraint: the commands' and, for robots
    /// not controlled, their measured speed.
    fn reach_speed(&self, inp: &BarrierInput, u: &[[f64; 3]]) -> f64 {
        let mut s: f64 = 0.0;
        for i in 0..u.len() {
            let v = if inp.controlled[i] { u[i] } else { inp.velocities[i] };
            s = s.max(norm(v));
        }
        s
    }

    /// Pairs within reach: a constraint n̂ᵀ(uᵢ − uⱼ) ≥ −γh + 2δ can bind only if
    /// γh − 2δ < 2 s_max, so pairs farther than that are skipped (sort and sweep along x,
    /// O(N log N + K)). Returns the smallest h and its pair.
    fn neighbours(&mut self, inp: &BarrierInput, speed: f64) -> (f64, (usize, usize)) {
        let p = &self.params;
        let n = inp.positions.len();
        let reach = 2.0 * p.radius
            + p.margin
            + (2.0 * speed + (2.0 * p.disturbance).max(p.relative_disturbance)) / p.gain
            + 1e-9;
        self.order.clear();
        self.order.extend(0..n);
        let xs = inp.positions;
        self.order
            .sort_by(|&a, &b| xs[a][0].total_cmp(&xs[b][0]).then(a.cmp(&b)));
        self.near.iter_mut().for_each(Vec::clear);
        let d_hull = 2.0 * p.radius + p.margin;
        let (mut min_h, mut min_pair) = (f64::INFINITY, (0, 0));
        for a in 0..n {
            let i = self.order[a];
            for b in a + 1..n {
                let j = self.order[b];
                if xs[j][0] - xs[i][0] > reach {
                    break;
                }
                if !(inp.controlled[i] || inp.controlled[j]) {
                    continue;
                }
                let mut d = [0.0; 3];
                for k in 0..inp.dim {
                    d[k] = xs[i][k] - xs[j][k];
                }
                let dist = norm(d);
                if dist > reach {
                    continue;
                }
                let h = dist - d_hull;
                let nh = if dist > 1e-12 {
                    [d[0] / dist, d[1] / dist, d[2] / dist]
                } else {
                    // coincident centres: separate along x by index
                    if i < j {
                        [1.0, 0.0, 0.0]
                    } else {
                        [-1.0, 0.0, 0.0]
                    }
                };
                if h < min_h {
                    min_h = h;
                    min_pair = (i.min(j) + 1, i.max(j) + 1);
                }
                self.near[i].push(Near { j, n: nh, h });
                self.near[j].push(Near {
                    j: i,
                    n: [-nh[0], -nh[1], -nh[2]],
                    h,
                });
            }
        }
        // deterministic order of each robot's rows, whatever the sweep visited first
        for v in &mut self.near {
            v.sort_by_key(|e| e.j);
        }
        if let Some(w) = &inp.walls {
            let (planes, k) = w.planes();
            for i in 0..n {
                if !inp.controlled[i] {
                    continue;
                }
                for (nv, c) in &planes[..k] {
                    let h = dot(*nv, xs[i]) - c - p.radius - p.margin;
                    if h < min_h {
                        min_h = h;
                        min_pair = (i + 1, 0);
                    }
                }
            }
        }
        (min_h, min_pair)
    }

    /// Robot i's own program (its share of each pair).
    fn solve_one(&mut self, inp: &BarrierInput, i: usize, u: &mut [[f64; 3]]) {
        let (p, dim) = (&self.params, inp.dim);
        let nv = dim + 1; // u and the slack
        self.cons.reset(nv);
        let mut row = [0.0; 4];
        let mut barrier_rows = 0;
        let ui = self.nominal[i];
        for e in &self.near[i] {
            // n̂ᵀuᵢ ≥ share, as −n̂ᵀuᵢ − s ≤ −share
            let share = if inp.controlled[e.j] {
                // split about the mean of the measured closing speeds, which both robots
                // see: the two shares still sum to the joint constraint
                let mut v = [0.0; 3];
                for k in 0..dim {
                    v[k] = inp.velocities[i][k] + inp.velocities[e.j][k];
                }
                0.5 * dot(e.n, v) + 0.5 * (-p.gain * e.h + p.relative_disturbance)
            } else {
                dot(e.n, inp.velocities[e.j]) - p.gain * e.h + 2.0 * p.disturbance
            };
            for k in 0..dim {
                row[k] = -e.n[k];
            }
            row[dim] = -1.0;
            self.cons.push(&row[..nv], -share);
            barrier_rows += 1;
        }
        let (walls, nw_count) = self.wall_needs(inp, i);
        for (nw, need) in &walls[..nw_count] {
            for kk in 0..dim {
                row[kk] = -nw[kk];
            }
            row[dim] = -1.0;
            self.cons.push(&row[..nv], -need);
            barrier_rows += 1;
        }
        if barrier_rows == 0 {
            return;
        }
        // the nominal command already meets every barrier row: nothing to do
        if (0..self.cons.len()).all(|r| {
            let (a, b) = self.cons.row(r);
            (0..dim).map(|k| a[k] * ui[k]).sum::<f64>() <= b
        }) {
            return;
        }
        self.push_speed(dim, 0, inp.headings[i]);
        self.x0.clear();
        self.x0.extend_from_slice(&ui[..dim]);
        if self.solve_with_slack(nv) {
            u[i][..dim].copy_from_slice(&self.x[..dim]);
        }
    }

    /// One program over every controlled robot's u.
    fn solve_all(&mut self, inp: &BarrierInput, u: &mut [[f64; 3]]) {
        let (p, dim) = (&self.params, inp.dim);
        let n = u.len();
        let nv = n * dim + 1;
        let s = n * dim;
        self.cons.reset(nv);
        let mut entries = std::mem::take(&mut self.entries);
        let mut any_violated = false;
        let nominal = &self.nominal;
        for i in 0..n {
            for e in &self.near[i] {
                let j = e.j;
                if inp.controlled[i] && inp.controlled[j] && j < i {
                    continue; // the pair's row was written from j
                }
                if !inp.controlled[i] {
                    continue; // written from the controlled side
                }
                entries.clear();
                // n̂ᵀ(uᵢ − uⱼ) ≥ −γh + δ_rel  →  −n̂ᵀuᵢ + n̂ᵀuⱼ − s ≤ γh − δ_rel
                let mut rhs = p.gain * e.h - p.relative_disturbance;
                let mut lhs = 0.0;
                for k in 0..dim {
                    entries.push((i * dim + k, -e.n[k]));
                    lhs -= e.n[k] * nominal[i][k];
                }
                if inp.controlled[j] {
                    for k in 0..dim {
                        entries.push((j * dim + k, e.n[k]));
                        lhs += e.n[k] * nominal[j][k];
                    }
                } else {
                    rhs -= dot(e.n, inp.velocities[j]) + 2.0 * p.disturbance - p.relative_disturbance;
                }
                entries.push((s, -1.0));
                any_violated |= lhs > rhs;
                self.cons.push_sparse(&entries, rhs);
            }
            if !inp.controlled[i] {
                continue;
            }
            let (walls, nw_count) = self.wall_needs(inp, i);
            for (nw, need) in &walls[..nw_count] {
                entries.clear();
                for kk in 0..dim {
                    entries.push((i * dim + kk, -nw[kk]));
                }
                entries.push((s, -1.0));
                any_violated |= -dot(*nw, nominal[i]) > -need;
                self.cons.push_sparse(&entries, -need);
            }
        }
        self.entries = entries;
        if !any_violated {
            return;
        }
        // robots not controlled are in no row: their unknowns stay at their commands
        for i in 0..n {
            if inp.controlled[i] {
                self.push_speed(dim, i * dim, inp.headings[i]);
            }
        }
        self.x0.clear();
        for i in 0..n {
            self.x0.extend_from_slice(&self.nominal[i][..dim]);
        }
        if self.solve_with_slack(nv) {
            for i in 0..n {
                if inp.controlled[i] {
                    u[i][..dim].copy_from_slice(&self.x[i * dim..(i + 1) * dim]);
                }
            }
        }
    }

    /// Solve the program in `self.cons` about `self.x0` (the velocities; the slack, the
    /// last of `nv` unknowns, is added here): first with the slack pinned at 0, then, if
    /// that is infeasible, with s ≥ 0 at [`SLACK_WEIGHT`], counted. The solution is in
    /// `self.x`; false if the solver gave up (the nominal commands stand).
    fn solve_with_slack(&mut self, nv: usize) -> bool {
        let s = nv - 1;
        self.cons.push_sparse(&[(s, -1.0)], 0.0); // s ≥ 0
        self.cons.push_sparse(&[(s, 1.0)], 0.0); // s ≤ 0: the hard program
        self.x0.push(0.0);
        self.w.clear();
        self.w.resize(s, 1.0);
        self.w.push(SLACK_WEIGHT);
        self.x.resize(nv, 0.0);
        let hard = self.solver.solve(&self.w, &self.x0, &self.cons, &mut self.x);
        let result = match hard {
            Ok(()) => Ok(()),
            Err(QpFailure::Infeasible) => {
                // drop the pin (the last row): the slack takes what no u can
                self.cons.pop();
                self.solver.solve(&self.w, &self.x0, &self.cons, &mut self.x)
            }
            Err(e) => Err(e),
        };
        match result {
            Ok(()) => {
                if hard.is_err() {
                    self.report.infeasible += 1;
                    self.report.max_slack = self.report.max_slack.max(self.x[s]);
                }
                true
            }
            Err(_) => {
                self.report.solver_failures += 1;
                false
            }
        }
    }

    /// Robot i's wall rows nᵀuᵢ ≥ need = −γh + δ (n into the water), those that can
    /// bind: need > −(the round's reach speed).
    fn wall_needs(&self, inp: &BarrierInput, i: usize) -> ([([f64; 3], f64); 6], usize) {
        let mut out = [([0.0; 3], 0.0); 6];
        let mut k = 0;
        if let Some(w) = &inp.walls {
            let p = &self.params;
            let (planes, count) = w.planes();
            for (nw, c) in &planes[..count] {
                let h = dot(*nw, inp.positions[i]) - c - p.radius - p.margin;
                let need = -p.gain * h + p.disturbance;
                if need > -self.reach {
                    out[k] = (*nw, need);
                    k += 1;
                }
            }
        }
        (out, k)
    }

    /// The speed polygon of the unknowns at `at..at + dim`.
    fn push_speed(&mut self, dim: usize, at: usize, heading: f64) {
        let Some(vm) = self.params.max_speed else { return };
        if let (true, Some(rm)) = (self.params.look_ahead > 0.0, self.params.max_yaw_rate) {
            // the look-ahead point: surge along the axis, ℓ r across it
            let (sn, cs) = heading.sin_cos();
            let side = self.params.look_ahead * rm;
            self.cons.push_sparse(&[(at, cs), (at + 1, sn)], vm);
            self.cons.push_sparse(&[(at, -cs), (at + 1, -sn)], vm);
            self.cons.push_sparse(&[(at, -sn), (at + 1, cs)], side);
            self.cons.push_sparse(&[(at, sn), (at + 1, -cs)], side);
            return;
        }
        // inscribed in the disc (2D) or the sphere (3D: horizontal corners at 0.9 v_max,
        // |w| ≤ 0.43 v_max), so the tracker's cap never scales a filtered command down
        let (horizontal, vertical) = if dim == 3 {
            (0.9 * vm, (1.0f64 - 0.81).sqrt() * vm)
        } else {
            (vm, 0.0)
        };
        let facet = horizontal * (std::f64::consts::PI / SPEED_FACETS as f64).cos();
        for k in 0..SPEED_FACETS {
            let th = std::f64::consts::TAU * k as f64 / SPEED_FACETS as f64;
            let (sn, cs) = th.sin_cos();
            self.cons.push_sparse(&[(at, cs), (at + 1, sn)], facet);
        }
        if dim == 3 {
            self.cons.push_sparse(&[(at + 2, 1.0)], vertical);
            self.cons.push_sparse(&[(at + 2, -1.0)], vertical);
        }
    }

    /// Activity, minima and deadlocks of this tick.
    fn account(&mut self, inp: &BarrierInput, u: &[[f64; 3]], changed: &mut [bool], min_h: f64, pair: (usize, usize)) {
        let p = &self.params;
        let r = &mut self.report;
        r.ticks += 1;
        let (mut active, mut max_c) = (0, 0.0f64);
        for i in 0..u.len() {
            if !inp.controlled[i] {
                self.slow_since[i] = None;
                continue;
            }
            r.robot_ticks += 1;
            let mut d = [0.0; 3];
            for k in 0..inp.dim {
                d[k] = u[i][k] - self.nominal[i][k];
            }
            let c = norm(d);
            self.sum_correction += c;
            let scale = 1.0 + norm(self.nominal[i]);
            if c > 1e-9 * scale {
                changed[i] = true;
                active += 1;
                r.active_robot_ticks += 1;
                r.mean_active_correction += c; // a sum until finish
            }
            max_c = max_c.max(c);
            if c > r.max_correction {
                r.max_correction = c;
                r.max_correction_t = inp.t;
            }
            let slow = norm(u[i]) < p.deadlock_fraction * norm(self.nominal[i]) && inp.phi[i] > p.off_path;
            match (slow, self.slow_since[i]) {
                (true, None) => self.slow_since[i] = Some(inp.t),
                (false, Some(t0)) => {
                    if inp.t - t0 >= p.deadlock_time {
                        r.deadlocks.push(Deadlock {
                            robot: i + 1,
                            start: t0,
                            end: inp.t,
                        });
                    }
                    self.slow_since[i] = None;
                }
                _ => {}
            }
        }
        if active > 0 {
            r.active_ticks += 1;
        }
        if min_h < r.min_barrier {
            r.min_barrier = min_h;
            r.min_barrier_t = inp.t;
            r.min_barrier_pair = pair;
        }
        r.series.push(BarrierSample {
            t: inp.t,
            active,
            max_correction: max_c,
            min_barrier: min_h,
        });
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
