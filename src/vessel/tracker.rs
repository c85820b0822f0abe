//! The low-level velocity tracker and the twin-thruster actuator of a pool vessel.
//!
//! Sway is not actuated, so the tracker steers the heading toward the desired world
//! velocity V_d (from guidance) and regulates surge:
//! ψ_d = atan2(V_d) − β_ff with β_ff = atan2(l₇ u_d ψ̇_d / (−l₆), u_d) the steady sideslip
//! of the commanded turn, speed_d = min(|V_d|, u_max) (direction kept),
//! u_d = speed_d · max(cos(ψ_d − ψ), 0), r_d = sat(k_ψ (ψ_d − ψ) + ψ̇_d, r_max)
//! (ψ̇_d is the turn rate of V_d given by guidance as a feedforward). The hull slides
//! outward in a turn (v̇ = l₆v + l₇ur); the sideslip is compensated by feedforward from
//! ψ̇_d only: feeding back the measured v made the heading loop oscillate.
//! The tracker cancels the identified model by feedback linearisation:
//! τ₁ = (−λ_u (u − u_d) − l₁u − l₂vr)/l₃, τ₂ = (−λ_r (r − r_d) − l₄r)/l₅,
//! so that, without saturation or motor lag, u − u_d and r − r_d decay as e^{−λt}.
//! Thrust allocation: T_R − T_L = τ₂/b (yaw first), T_L + T_R = τ₁, each motor within
//! [T_min, T_max], then a first-order lag Ṫ = (T_cmd − T)/τ_m. See docs/model.md,
//! "Tracker".
//!
//! Not covered: where V_d comes from (`crate::guidance`) and how the thrusts move the
//! hull (`crate::plant`).

use crate::vessel::model::Vessel;

/// Wrap an angle to (−π, π].
#[inline]
pub fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    let mut x = a.rem_euclid(t);
    if x > std::f64::consts::PI {
        x -= t;
    }
    x
}

/// (τ₁, τ₂) that track V_d (turning at `r_ff` rad/s) given heading ψ and water-relative (u, v, r).
#[inline]
pub fn track(vessel: &Vessel, vd: [f64; 2], r_ff: f64, psi: f64, u: f64, v: f64, r: f64) -> (f64, f64) {
    let g = &vessel.file.tracker;
    let l = vessel.model();
    let speed = vd[0].hypot(vd[1]);
    let (ud, rd) = if speed > 1e-9 {
        let s = speed.min(g.max_surge);
        // feedforward of the turn's steady sideslip, v = l₇ u r / (−l₆) at u = s, r = r_ff
        // (from guidance, not the measured r, so no loop closes through the sway)
        let beta = (l.l7 * s * r_ff / -l.l6).atan2(s);
        let e = wrap(vd[1].atan2(vd[0]) - beta - psi);
        (
            s * e.cos().max(0.0),
            (g.heading_gain * e + r_ff).clamp(-g.max_yaw_rate, g.max_yaw_rate),
        )
    } else {
        (0.0, 0.0)
    };
    track_surge_yaw_rate(vessel, ud, rd, u, v, r)
}

/// (τ₁, τ₂) that make surge u and yaw rate r follow u_d and r_d (feedback
/// linearisation of the model: the errors decay at the tracker's rates).
#[inline]
pub fn track_surge_yaw_rate(vessel: &Vessel, ud: f64, rd: f64, u: f64, v: f64, r: f64) -> (f64, f64) {
    let g = &vessel.file.tracker;
    let l = vessel.model();
    let tau1 = (-g.surge_rate * (u - ud) - l.l1 * u - l.l2 * v * r) / l.l3;
    let tau2 = (-g.yaw_rate_rate * (r - rd) - l.l4 * r) / l.l5;
    (tau1, tau2)
}

/// Twin propellers with saturation and lag.
#[derive(Clone, Copy, Debug, Default)]
pub struct Motors {
    /// Actual thrusts (N): left, right.
    pub thrust: [f64; 2],
}

impl Motors {
    /// Commanded motor thrusts for (τ₁, τ₂), yaw moment first; and whether clipped.
    pub fn allocate(vessel: &Vessel, tau1: f64, tau2: f64) -> ([f64; 2], bool) {
        let t = &vessel.file.thrusters;
        let (lo, hi) = (t.min_thrust, t.max_thrust);
        let want_diff = tau2 / t.lateral_offset;
        let diff = want_diff.clamp(-(hi - lo), hi - lo);
        let half = 0.5 * diff.abs();
        let want_common = 0.5 * tau1;
        // max then min, not clamp: rounding may leave lo + half a hair above hi − half
        let common = want_common.max(lo + half).min(hi - half);
        // clipped beyond rounding: a command exactly on a limit is not saturation
        let tol = 1e-9 * (hi - lo);
        let sat = (diff - want_diff).abs() > tol || (common - want_common).abs() > tol;
        ([common - 0.5 * diff, common + 0.5 * diff], sat)
    }

    /// Advance the motors by dt toward `cmd` (exact first-order lag).
    pub fn step(&mut self, vessel: &Vessel, cmd: [f64; 2], dt: f64) {
        let tau = vessel.file.thrusters.time_constant;
        let a = if tau > 0.0 { 1.0 - (-dt / tau).exp() } else { 1.0 };
        for k in 0..2 {
            self.thrust[k] += a * (cmd[k] - self.thrust[k]);
        }
    }

    /// (τ₁, τ₂) of the actual thrusts.
    pub fn wrench(&self, vessel: &Vessel) -> (f64, f64) {
        let b = vessel.file.thrusters.lateral_offset;
        (self.thrust[0] + self.thrust[1], (self.thrust[1] - self.thrust[0]) * b)
    }
}
