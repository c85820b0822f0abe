//! The barrier filter on a pool vessel's own dynamics (`safety_filter: Barrier(level:
//! Thrust)`; docs/model.md, "Barrier safety filter"; an experiment of issue 19).
//!
//! The velocity-level filter ([`super::BarrierFilter`]) bounds each hull by a disc about
//! a look-ahead point and acts on the commanded velocity at the guidance tick. This one
//! acts at every physics step on the tracker's wrench (τ₁, τ₂), below the tracker, and
//! bounds each hull by the disc about its centre (radius ρ: the hull's half diagonal).
//! Per pair, with d the centres' distance, ḋ its rate and h = d − (2ρ + m):
//!
//! ```text
//!   closing (ḋ < 0):  h_b = h + T ḋ − ḋ²/(2a)     (the clearance left if both start
//!                                                 braking at a after a lag T)
//!   otherwise:        h_b = h
//!   ḣ_b ≥ −γ h_b  ⟺  ḧ ≥ (−ḋ − γ h_b)/(T − ḋ/a)    (closing pairs only)
//!   ḧ = (‖ΔV‖² − ḋ²)/d + n̂ᵀ(Aᵢ − Aⱼ),   Aᵢ = A⁰ᵢ + l₃ τ₁ᵢ (cos ψᵢ, sin ψᵢ)
//! ```
//!
//! with ΔV the hulls' relative velocity over ground, A the acceleration over ground of
//! the identified model (u̇ = l₁u + l₂vr + l₃τ₁, v̇ = l₆v + l₇ur, turned into the world
//! frame: a uniform current adds none) and A⁰ its part without thrust. Only the surge
//! force enters ḧ (yaw moment acts a derivative later), so the filter brakes or drives
//! along each hull's axis; τ₂ enters only through the motors' limits (a braking hull may
//! give up some of its turn to get astern thrust on both motors).
//!
//! Walls (the pool's sides) take the same row with h = nᵀx − c − ρ − m, ḋ = nᵀV and
//! ḧ = nᵀA, the whole of it on the vessel.
//!
//! Decentralised: each working vessel solves its own program, min ½ΔT_L² + ½ΔT_R² (the
//! change of the motor thrusts, = ½Δτ₁² + Δτ₂²/(2b²)) subject to its rows and the motor
//! limits. A pair of working vessels splits the thrust part of its row, what ḧ needs
//! beyond both hulls' drift, in proportion to each hull's leverage |n̂ᵀ(cos ψ, sin ψ)|
//! (+ 0.05); against a vessel that does not work, the whole row, its drift taken as its
//! acceleration. The nominal wrench stands whenever it meets every row. An infeasible
//! program gets one slack (weight [`super::SLACK_WEIGHT`] against 1 per N²).
//!
//! Not a proof: the motors lag the command (the lag T is in h_b, but the row is met by
//! the command, not the thrust), the braking a is assumed, and a hull side-on to n̂ has
//! no leverage at all. What it does is measured by the hull clearance monitor.
//!
//! Covered: the rows, the program, its statistics. Not covered: where the states come
//! from (`sim::pool`), what the motors do with the wrench.

use super::barrier::{BarrierParams, BarrierReport, BarrierSample};
use super::{Walls, SLACK_WEIGHT};
use crate::qp::{Constraints, QpFailure, QpSolver};
use serde::{Deserialize, Serialize};

/// Where the barrier filter acts (`safety_filter: Barrier(level: ..)`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum BarrierLevel {
    /// On the commanded velocity at each guidance tick (the default).
    #[default]
    Velocity,
    /// On each pool vessel's wrench at each physics step ([`ThrustBarrier`]).
    Thrust,
}

/// The thrust-level settings beyond [`BarrierParams`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ThrustParams {
    /// a (m/s²): the rate at which the pair's closing speed is assumed to be braked.
    pub brake: f64,
    /// T (s): the lag before braking acts (the motors' time constant and a physics step).
    pub lag: f64,
}

/// One vessel's state as the filter reads it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HullState {
    /// Centre (m) and velocity over ground (m/s).
    pub pos: [f64; 2],
    /// See `pos`.
    pub vel: [f64; 2],
    /// Heading ψ (rad).
    pub psi: f64,
    /// Surge, sway (m/s) and yaw rate (rad/s) through the water.
    pub u: f64,
    /// See `u`.
    pub v: f64,
    /// See `u`.
    pub r: f64,
}

/// The vessel's identified model and motors, as far as the filter needs them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HullModel {
    /// l₁, l₂, l₃, l₆, l₇ of the identified model.
    pub l1: f64,
    /// See `l1`.
    pub l2: f64,
    /// See `l1`.
    pub l3: f64,
    /// See `l1`.
    pub l6: f64,
    /// See `l1`.
    pub l7: f64,
    /// Propeller offset b (m), and each motor's thrust limits (N).
    pub b: f64,
    /// See `b`.
    pub min_thrust: f64,
    /// See `b`.
    pub max_thrust: f64,
}

impl HullModel {
    /// Acceleration over ground without thrust (m/s², world frame).
    fn drift(&self, s: &HullState) -> [f64; 2] {
        let au = self.l1 * s.u + (self.l2 - 1.0) * s.v * s.r;
        let av = self.l6 * s.v + (self.l7 + 1.0) * s.u * s.r;
        let (sn, cs) = s.psi.sin_cos();
        [cs * au - sn * av, sn * au + cs * av]
    }

    /// τ₁ that the allocation keeps of (τ₁, τ₂) (yaw first, then the common thrust).
    fn allocated_surge(&self, tau1: f64, tau2: f64) -> f64 {
        let (lo, hi) = (self.min_thrust, self.max_thrust);
        let diff = (tau2 / self.b).clamp(-(hi - lo), hi - lo);
        let half = 0.5 * diff.abs();
        2.0 * (0.5 * tau1).max(lo + half).min(hi - half)
    }
}

/// The thrust-level filter of a pool world and its statistics.
pub struct ThrustBarrier {
    params: BarrierParams,
    walls: Option<Walls>,
    thrust: ThrustParams,
    solver: QpSolver,
    cons: Constraints,
    /// Per row of the vessel under way: leverage l₃ n̂ᵀe and the thrust part it needs.
    rows: Vec<(f64, f64)>,
    w: [f64; 3],
    x0: [f64; 3],
    x: [f64; 3],
    report: BarrierReport,
    sum_correction: f64,
    /// This step: vessels changed, largest change (N), smallest h_b (m) and its pair.
    step_active: usize,
    step_max: f64,
    step_min: f64,
    step_pair: (usize, usize),
}

impl ThrustBarrier {
    /// A filter with `params` (look-ahead 0, the centre disc's radius) and `thrust`.
    pub fn new(params: BarrierParams, thrust: ThrustParams, walls: Option<Walls>) -> Self {
        let mut report = BarrierReport::empty(params.clone());
        report.thrust = Some(thrust);
        ThrustBarrier {
            params,
            walls,
            thrust,
            solver: QpSolver::default(),
            cons: Constraints::default(),
            rows: Vec::new(),
            w: [1.0; 3],
            x0: [0.0; 3],
            x: [0.0; 3],
            report,
            sum_correction: 0.0,
            step_active: 0,
            step_max: 0.0,
            step_min: f64::INFINITY,
            step_pair: (0, 0),
        }
    }

    /// Vessel i's wrench `tau` filtered, at time t, given every vessel's state and
    /// whether it works.
    pub fn filter(
        &mut self,
        i: usize,
        states: &[HullState],
        working: &[bool],
        model: &HullModel,
        tau: (f64, f64),
    ) -> (f64, f64) {
        let p = &self.params;
        let (gain, a, lag) = (p.gain, self.thrust.brake, self.thrust.lag);
        let reach = 2.0 * p.radius + p.margin;
        let si = &states[i];
        let (sn, cs) = si.psi.sin_cos();
        let ai0 = model.drift(si);
        self.rows.clear();
        for (j, sj) in states.iter().enumerate() {
            if j == i {
                continue;
            }
            let d = [si.pos[0] - sj.pos[0], si.pos[1] - sj.pos[1]];
            let dist = d[0].hypot(d[1]);
            if !(dist > 1e-9) {
                continue;
            }
            let n = [d[0] / dist, d[1] / dist];
            let h = dist - reach;
            let dv = [si.vel[0] - sj.vel[0], si.vel[1] - sj.vel[1]];
            let dd = n[0] * dv[0] + n[1] * dv[1];
            let hb = if dd < 0.0 {
                h + lag * dd - dd * dd / (2.0 * a)
            } else {
                h
            };
            if i < j && hb < self.step_min {
                self.step_min = hb;
                self.step_pair = (i + 1, j + 1);
            }
            if dd >= 0.0 {
                continue;
            }
            let need = (-dd - gain * hb) / (lag - dd / a);
            let geo = (dv[0] * dv[0] + dv[1] * dv[1] - dd * dd) / dist;
            let aj0 = model.drift(sj);
            let ni_ai0 = n[0] * ai0[0] + n[1] * ai0[1];
            let ni_aj0 = n[0] * aj0[0] + n[1] * aj0[1];
            // what thrust must give of n̂ᵀ(Aᵢ − Aⱼ) beyond the drift
            let residual = need - geo - ni_ai0 + ni_aj0;
            let lev_i = n[0] * cs + n[1] * sn;
            let share = if working[j] {
                let (snj, csj) = sj.psi.sin_cos();
                let lev_j = -(n[0] * csj + n[1] * snj);
                let (ci, cj) = (lev_i.abs() + 0.05, lev_j.abs() + 0.05);
                ci / (ci + cj)
            } else {
                1.0
            };
            self.rows.push((model.l3 * lev_i, share * residual));
        }
        if let Some(w) = &self.walls {
            // a wall: h = nᵀx − c − ρ − m, ḋ = nᵀV, ḧ = nᵀA; the whole row is i's
            let (planes, count) = w.planes();
            for (nw, c) in &planes[..count.min(4)] {
                let h = nw[0] * si.pos[0] + nw[1] * si.pos[1] - c - p.radius - p.margin;
                let dd = nw[0] * si.vel[0] + nw[1] * si.vel[1];
                let hb = if dd < 0.0 {
                    h + lag * dd - dd * dd / (2.0 * a)
                } else {
                    h
                };
                if hb < self.step_min {
                    self.step_min = hb;
                    self.step_pair = (i + 1, 0);
                }
                if dd >= 0.0 {
                    continue;
                }
                let need = (-dd - gain * hb) / (lag - dd / a);
                let residual = need - (nw[0] * ai0[0] + nw[1] * ai0[1]);
                self.rows.push((model.l3 * (nw[0] * cs + nw[1] * sn), residual));
            }
        }
        let r = &mut self.report;
        r.robot_ticks += 1;
        let t1_eff = model.allocated_surge(tau.0, tau.1);
        let tol = 1e-9 * (1.0 + tau.0.abs());
        if self.rows.iter().all(|&(k, need)| k * t1_eff >= need - tol) {
            return tau;
        }
        // the program on (τ₁, τ₂, s): rows −k τ₁ − s ≤ −need, the motors' limits
        self.cons.reset(3);
        for &(k, need) in &self.rows {
            self.cons.push(&[-k, 0.0, -1.0], -need);
        }
        let (lo, hi, ib) = (model.min_thrust, model.max_thrust, 0.5 / model.b);
        self.cons.push(&[0.5, -ib, 0.0], hi);
        self.cons.push(&[-0.5, ib, 0.0], -lo);
        self.cons.push(&[0.5, ib, 0.0], hi);
        self.cons.push(&[-0.5, -ib, 0.0], -lo);
        self.cons.push(&[0.0, 0.0, -1.0], 0.0);
        self.cons.push(&[0.0, 0.0, 1.0], 0.0);
        self.w = [0.5, 0.5 * ib * ib * 4.0, SLACK_WEIGHT];
        self.x0 = [tau.0, tau.1, 0.0];
        let hard = self.solver.solve(&self.w, &self.x0, &self.cons, &mut self.x);
        let result = match hard {
            Err(QpFailure::Infeasible) => {
                self.cons.pop();
                self.solver.solve(&self.w, &self.x0, &self.cons, &mut self.x)
            }
            other => other,
        };
        let r = &mut self.report;
        match result {
            Ok(()) => {
                if hard.is_err() {
                    r.infeasible += 1;
                    r.max_slack = r.max_slack.max(self.x[2]);
                }
            }
            Err(_) => {
                r.solver_failures += 1;
                return tau;
            }
        }
        let out = (self.x[0], self.x[1]);
        // the change of the motor thrusts (N)
        let (d1, d2) = (out.0 - tau.0, (out.1 - tau.1) / model.b);
        let c = (0.5 * (d1 * d1 + d2 * d2)).sqrt();
        r.active_robot_ticks += 1;
        r.mean_active_correction += c;
        self.sum_correction += c;
        self.step_active += 1;
        self.step_max = self.step_max.max(c);
        out
    }

    /// Close the physics step at time t: activity and the smallest h_b.
    pub fn end_step(&mut self, t: f64) {
        let r = &mut self.report;
        r.ticks += 1;
        if self.step_active > 0 {
            r.active_ticks += 1;
        }
        if self.step_max > r.max_correction {
            r.max_correction = self.step_max;
            r.max_correction_t = t;
        }
        if self.step_min < r.min_barrier {
            r.min_barrier = self.step_min;
            r.min_barrier_t = t;
            r.min_barrier_pair = self.step_pair;
        }
        r.series.push(BarrierSample {
            t,
            active: self.step_active,
            max_correction: self.step_max,
            min_barrier: self.step_min,
        });
        self.step_active = 0;
        self.step_max = 0.0;
        self.step_min = f64::INFINITY;
    }

    /// The report: ticks are physics steps, corrections the motors' thrust change (N).
    pub fn finish(mut self) -> BarrierReport {
        let rt = self.report.robot_ticks.max(1) as f64;
        self.report.mean_correction = self.sum_correction / rt;
        self.report.mean_active_correction /= self.report.active_robot_ticks.max(1) as f64;
        self.report
    }
}
