//! The low-level velocity tracker and the twin-thruster actuator of a pool vessel.
//!
//! Sway is not actuated, so the tracker steers the heading toward the desired world
//! velocity V_d (from guidance) and regulates surge. Two forms share the gains:
//! - [`track`], stateless: ψ_d = atan2(V_d) − β_ff with β_ff = atan2(l₇ u_d ψ̇_d / (−l₆), u_d)
//!   the steady sideslip of the commanded turn, speed_d = min(|V_d|, u_max) (direction
//!   kept), u_d = speed_d · max(cos(ψ_d − ψ), 0), r_d = sat(k_ψ (ψ_d − ψ) + ψ̇_d, r_max)
//!   (ψ̇_d is the turn rate of V_d given by guidance as a feedforward).
//! - [`Tracker::track`], what the pool runs: the same law on a reference that also
//!   carries the rates of its turn rate and speed ([`TurnReference`]), fed forward,
//!   and with the sideslip predicted by the model as the turn builds up rather than
//!   its steady value. With the heading ψ = χ_d − β of a hull moving at speed s along
//!   the course χ_d (v = s sin β), the model's sway v̇ = l₆v + l₇ur with r = χ̇_d − β̇
//!   gives β̇ = (l₆ tan β + l₇ χ̇_d)/(1 + l₇): the sideslip the hull will have, from the
//!   reference alone (feeding back the measured v made the heading loop oscillate).
//!   Its rate enters r_d (r_d = k_ψ e + χ̇_d − β̇) and the surge asked is s cos β.
//!   1 + l₇ = 1 − m₁₁/m₂₂ > 0 for any hull whose sway added mass exceeds its surge
//!   added mass; below [`MIN_SWAY_MARGIN`] the steady sideslip is used.
//!
//! The tracker cancels the identified model by feedback linearisation:
//! τ₁ = (u̇_ff − λ_u (u − u_d) − l₁u − l₂vr)/l₃, τ₂ = (ṙ_ff − λ_r (r − r_d) − l₄r)/l₅,
//! so that, without saturation or motor lag, u − u_d and r − r_d decay as e^{−λt}
//! (u̇_ff = ṙ_ff = 0 for [`track`]; the rates of u_d and r_d for [`Tracker::track`],
//! which removes the lag error ṙ_d/λ_r that a ramp in the turn rate otherwise leaves).
//! Thrust allocation: T_R − T_L = τ₂/b (yaw first), T_L + T_R = τ₁, each motor within
//! [T_min, T_max], then a first-order lag Ṫ = (T_cmd − T)/τ_m. See docs/model.md,
//! "Tracker".
//!
//! Not covered: where V_d comes from (`crate::guidance`) and how the thrusts move the
//! hull (`crate::engine`).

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
    track_surge_yaw_rate_ff(vessel, [ud, rd], [0.0, 0.0], u, v, r)
}

/// [`track_surge_yaw_rate`] with the rates of the references fed forward:
/// `want` = (u_d, r_d), `rates` = (u̇_d, ṙ_d).
#[inline]
pub fn track_surge_yaw_rate_ff(vessel: &Vessel, want: [f64; 2], rates: [f64; 2], u: f64, v: f64, r: f64) -> (f64, f64) {
    let g = &vessel.file.tracker;
    let l = vessel.model();
    let tau1 = (rates[0] - g.surge_rate * (u - want[0]) - l.l1 * u - l.l2 * v * r) / l.l3;
    let tau2 = (rates[1] - g.yaw_rate_rate * (r - want[1]) - l.l4 * r) / l.l5;
    (tau1, tau2)
}

/// Smallest 1 + l₇ = 1 − m₁₁/m₂₂ for which [`Tracker`] predicts the sideslip's build-up;
/// nearer 0 the prediction turns stiff (its rate is −l₆/(1 + l₇)) and then the steady
/// sideslip is used.
pub const MIN_SWAY_MARGIN: f64 = 0.1;

/// Largest sideslip the prediction takes (rad): tan β stays finite.
const MAX_SIDESLIP: f64 = 1.2;

/// What the tracker follows at one physics step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TurnReference {
    /// Desired velocity over ground V_d in the vessel's onboard frame (m/s).
    pub velocity: [f64; 2],
    /// Turn rate of V_d, χ̇_d (rad/s).
    pub turn_rate: f64,
    /// Rate of the turn rate, χ̈_d (rad/s²), fed forward.
    pub turn_accel: f64,
    /// Rate of |V_d| (m/s²), fed forward.
    pub speed_rate: f64,
}

/// The tracker of one vessel with its memory: the sideslip its reference turn is
/// predicted to give.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tracker {
    /// Predicted sideslip β (rad): the angle from the heading to the course.
    pub sideslip: f64,
}

impl Tracker {
    /// (τ₁, τ₂) that track `reference` given heading ψ and water-relative (u, v, r);
    /// advances the predicted sideslip by `dt` (s).
    #[allow(clippy::too_many_arguments)]
    pub fn track(
        &mut self,
        vessel: &Vessel,
        reference: &TurnReference,
        psi: f64,
        u: f64,
        v: f64,
        r: f64,
        dt: f64,
    ) -> (f64, f64) {
        let g = &vessel.file.tracker;
        let vd = reference.velocity;
        let speed = vd[0].hypot(vd[1]);
        if !(speed > 1e-9) {
            self.sideslip = 0.0;
            return track_surge_yaw_rate(vessel, 0.0, 0.0, u, v, r);
        }
        let s = speed.min(g.max_surge);
        let (beta, beta_rate) = self.advance_sideslip(vessel, s, reference.turn_rate, dt);
        let e = wrap(vd[1].atan2(vd[0]) - beta - psi);
        let ahead = e.cos().max(0.0);
        let ud = s * beta.cos() * ahead;
        let want_r = g.heading_gain * e + reference.turn_rate - beta_rate;
        let rd = want_r.clamp(-g.max_yaw_rate, g.max_yaw_rate);
        // rates fed forward only where the references follow them (not capped)
        let ud_rate = if speed < g.max_surge {
            reference.speed_rate * beta.cos() * ahead
        } else {
            0.0
        };
        let rd_rate = if want_r.abs() <= g.max_yaw_rate {
            reference.turn_accel
        } else {
            0.0
        };
        track_surge_yaw_rate_ff(vessel, [ud, rd], [ud_rate, rd_rate], u, v, r)
    }

    /// The sideslip β for this step and its rate β̇, and β advanced by `dt` (an
    /// exponential Euler step of β̇ = (l₆ tan β + l₇ χ̇)/(1 + l₇), stable at any dt).
    fn advance_sideslip(&mut self, vessel: &Vessel, speed: f64, turn: f64, dt: f64) -> (f64, f64) {
        let l = vessel.model();
        let margin = 1.0 + l.l7;
        if margin < MIN_SWAY_MARGIN {
            // steady sideslip of the turn, v = l₇ u r/(−l₆)
            self.sideslip = (l.l7 * speed * turn / -l.l6).atan2(speed);
            return (self.sideslip, 0.0);
        }
        let b = self.sideslip;
        let (sn, cs) = b.sin_cos();
        let rate = (l.l6 * sn / cs + l.l7 * turn) / margin;
        // linearised decay rate of β̇ about β: −l₆/((1 + l₇) cos²β) > 0
        let lambda = -l.l6 / (margin * cs * cs);
        let step = if lambda * dt > 1e-9 {
            (1.0 - (-lambda * dt).exp()) / lambda
        } else {
            dt
        };
        self.sideslip = (b + rate * step).clamp(-MAX_SIDESLIP, MAX_SIDESLIP);
        (b, rate)
    }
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
