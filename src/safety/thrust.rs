//! The barrier filter on a pool vessel's own dynamics (`safety_filter: Barrier(level:
//! Thrust)`, the default for pool vessels; docs/model.md, "Barrier safety filter").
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
//! Pairs whose discs overlap (h < 0, where the disc cannot see a hull turning into its
//! neighbour) keep that row and add one per hull corner against the other hull's box
//! ([`ThrustParams::hull_box`]; [`box_rates`]): yaw rates enter ḣ and τ₂ enters ḧ
//! through r' = l₄r + l₅τ₂, and each such row brakes at [`BOX_BRAKE_SHARE`] of what the
//! pair's leverage on its normal can give (≥ [`BOX_BRAKE_MIN`], ≤ a), not at a.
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

use super::barrier::{BarrierMode, BarrierParams, BarrierReport, BarrierSample};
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
    /// The capsule that bounds a hull in place of its centre disc, for pairs (`bound:
    /// Capsule`): half the length of its axis segment and its radius (m). Walls keep the
    /// disc.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub capsule: Option<(f64, f64)>,
    /// Which bound pairs use.
    pub bound: HullBound,
    /// The box (half length, half beam, m) that holds the plan outline: pairs whose centre
    /// discs overlap take, beside the discs' row, a row for each corner against the
    /// other box, which sees the hulls' yaw (and τ₂). Disc bound only.
    #[serde(skip)]
    pub hull_box: (f64, f64),
}

/// The box (half length, half beam) that holds a plan outline.
pub fn box_of(outline: &[[f64; 2]]) -> (f64, f64) {
    (
        outline.iter().map(|p| p[0].abs()).fold(0.0, f64::max),
        outline.iter().map(|p| p[1].abs()).fold(0.0, f64::max),
    )
}

/// The corners of a box of half extents (hx, hy) at (pos, ψ), counter-clockwise.
fn corners(pos: [f64; 2], psi: f64, hx: f64, hy: f64) -> [[f64; 2]; 4] {
    let (sn, cs) = psi.sin_cos();
    let at = |x: f64, y: f64| [pos[0] + cs * x - sn * y, pos[1] + sn * x + cs * y];
    [at(hx, hy), at(-hx, hy), at(-hx, -hy), at(hx, -hy)]
}

/// The point of a box of half extents (hx, hy) at (pos, ψ) nearest p and its distance;
/// None if p is inside.
fn to_box(p: [f64; 2], pos: [f64; 2], psi: f64, hx: f64, hy: f64) -> Option<([f64; 2], f64)> {
    let (sn, cs) = psi.sin_cos();
    let (dx, dy) = (p[0] - pos[0], p[1] - pos[1]);
    let (x, y) = (cs * dx + sn * dy, -sn * dx + cs * dy);
    if x.abs() < hx && y.abs() < hy {
        return None;
    }
    let (qx, qy) = (x.clamp(-hx, hx), y.clamp(-hy, hy));
    let q = [pos[0] + cs * qx - sn * qy, pos[1] + sn * qx + cs * qy];
    Some((q, (x - qx).hypot(y - qy)))
}

/// As [`capsule_rates`], for one corner of one hull's box (`which` 0–3: of i, 4–7: of j)
/// against the other's box (half extents (hx, hy)): h (their distance less `margin`), ḣ
/// (both points moving with their hulls, yaw included) and ḧ = free + k·(τ₁ᵢ, τ₂ᵢ, τ₁ⱼ,
/// τ₂ⱼ) by finite differences of the predicted distance; None if the corner is inside.
/// A row per corner, not one for the nearest pair of points: the nearest feature jumps
/// when hulls turn, and a corner swinging in fast is seen before it is the nearest.
fn box_rates(
    si: &HullState,
    sj: &HullState,
    (hx, hy): (f64, f64),
    margin: f64,
    model: &HullModel,
    which: usize,
) -> Option<(f64, f64, f64, [f64; 4])> {
    // (the point on i, the point on j, their distance)
    let feature = |a: [f64; 2], ap: f64, b: [f64; 2], bp: f64| -> Option<([f64; 2], [f64; 2], f64)> {
        if which < 4 {
            let c = corners(a, ap, hx, hy)[which];
            let (q, d) = to_box(c, b, bp, hx, hy)?;
            Some((c, q, d))
        } else {
            let c = corners(b, bp, hx, hy)[which - 4];
            let (q, d) = to_box(c, a, ap, hx, hy)?;
            Some((q, c, d))
        }
    };
    predicted_rates(si, sj, margin, model, feature)
}

/// What bounds a hull in the thrust-level barrier (`safety_filter: Barrier(bound: ..)`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum HullBound {
    /// The disc about the hull's centre that holds the hull at any heading.
    #[default]
    Disc,
    /// A capsule along the hull's axis (a segment swept by a disc) that holds the hull.
    Capsule,
}

/// The capsule (half segment L, radius ρ_c, m) along the body x axis that holds a plan
/// outline: ρ_c = 1.25 max |y| (so that the segment is shorter than the hull), L the
/// least with every point within ρ_c of the segment.
pub fn capsule_of(outline: &[[f64; 2]]) -> (f64, f64) {
    let rc = 1.25 * outline.iter().map(|p| p[1].abs()).fold(0.0, f64::max);
    let l = outline
        .iter()
        .map(|p| p[0].abs() - (rc * rc - p[1] * p[1]).max(0.0).sqrt())
        .fold(0.0, f64::max);
    (l, rc)
}

/// Closest points of segments [p1, q1] and [p2, q2] in the plane (Ericson, Real-Time
/// Collision Detection, 5.1.9) and their distance.
fn segments(p1: [f64; 2], q1: [f64; 2], p2: [f64; 2], q2: [f64; 2]) -> ([f64; 2], [f64; 2], f64) {
    let d1 = [q1[0] - p1[0], q1[1] - p1[1]];
    let d2 = [q2[0] - p2[0], q2[1] - p2[1]];
    let r = [p1[0] - p2[0], p1[1] - p2[1]];
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    let (a, e, f) = (dot(d1, d1), dot(d2, d2), dot(d2, r));
    let (s, t);
    if a <= 1e-18 && e <= 1e-18 {
        s = 0.0;
        t = 0.0;
    } else if a <= 1e-18 {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = dot(d1, r);
        if e <= 1e-18 {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = dot(d1, d2);
            let den = a * e - b * b;
            let mut ss = if den > 1e-18 {
                ((b * f - c * e) / den).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut tt = (b * ss + f) / e;
            if tt < 0.0 {
                tt = 0.0;
                ss = (-c / a).clamp(0.0, 1.0);
            } else if tt > 1.0 {
                tt = 1.0;
                ss = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = ss;
            t = tt;
        }
    }
    let c1 = [p1[0] + d1[0] * s, p1[1] + d1[1] * s];
    let c2 = [p2[0] + d2[0] * t, p2[1] + d2[1] * t];
    (c1, c2, (c1[0] - c2[0]).hypot(c1[1] - c2[1]))
}

/// The capsules' clearance h (axes' distance less `reach`), its rate ḣ (the closest
/// points moving with their hulls), and ḧ = free + k·(τ₁ᵢ, τ₂ᵢ, τ₁ⱼ, τ₂ⱼ) from the
/// clearance of the poses predicted [`PREDICT`] ahead (second order: the prediction's
/// h(δ) = h + ḣδ + ½ḧδ², by finite differences of the thrust); None if the axes cross.
fn capsule_rates(
    si: &HullState,
    sj: &HullState,
    l: f64,
    reach: f64,
    model: &HullModel,
) -> Option<(f64, f64, f64, [f64; 4])> {
    let feature = |a: [f64; 2], ap: f64, b: [f64; 2], bp: f64| {
        let (p1, q1) = axis(a, ap, l);
        let (p2, q2) = axis(b, bp, l);
        Some(segments(p1, q1, p2, q2))
    };
    predicted_rates(si, sj, reach, model, feature)
}

/// h (the distance of the two points `feature` gives, on hull i and on hull j, less
/// `less`), ḣ (both points moving with their hulls) and ḧ = free + k·(τ₁ᵢ, τ₂ᵢ, τ₁ⱼ,
/// τ₂ⱼ) by finite differences of that distance for the poses predicted [`PREDICT`]
/// ahead; None when the points coincide or `feature` has none.
fn predicted_rates(
    si: &HullState,
    sj: &HullState,
    less: f64,
    model: &HullModel,
    feature: impl Fn([f64; 2], f64, [f64; 2], f64) -> Option<([f64; 2], [f64; 2], f64)>,
) -> Option<(f64, f64, f64, [f64; 4])> {
    let (ci, cj, dist) = feature(si.pos, si.psi, sj.pos, sj.psi)?;
    if !(dist > 1e-9) {
        return None;
    }
    let nn = [(ci[0] - cj[0]) / dist, (ci[1] - cj[1]) / dist];
    let point_vel =
        |s: &HullState, c: [f64; 2]| [s.vel[0] - s.r * (c[1] - s.pos[1]), s.vel[1] + s.r * (c[0] - s.pos[0])];
    let (vi, vj) = (point_vel(si, ci), point_vel(sj, cj));
    let dd = nn[0] * (vi[0] - vj[0]) + nn[1] * (vi[1] - vj[1]);
    let dt = PREDICT;
    let gap = |ti: (f64, f64), tj: (f64, f64)| {
        let (a, ap) = model.predict(si, ti.0, ti.1, dt);
        let (b, bp) = model.predict(sj, tj.0, tj.1, dt);
        feature(a, ap, b, bp).map_or(0.0, |(_, _, d)| d)
    };
    let g0 = gap((0.0, 0.0), (0.0, 0.0));
    let scale = 2.0 / (dt * dt);
    let free = scale * (g0 - dist - dd * dt);
    let (u1, u2) = (1.0, model.b);
    let k = [
        scale * (gap((u1, 0.0), (0.0, 0.0)) - g0) / u1,
        scale * (gap((0.0, u2), (0.0, 0.0)) - g0) / u2,
        scale * (gap((0.0, 0.0), (u1, 0.0)) - g0) / u1,
        scale * (gap((0.0, 0.0), (0.0, u2)) - g0) / u2,
    ];
    Some((dist - less, dd, free, k))
}

/// The share of the braking its leverage gives that a box row assumes, and the least
/// braking it assumes (m/s²).
const BOX_BRAKE_SHARE: f64 = 0.5;
const BOX_BRAKE_MIN: f64 = 0.2;

/// The prediction horizon of [`capsule_rates`] (s): a few physics steps.
const PREDICT: f64 = 0.02;

/// The axis segment of a capsule of half length l at (pos, ψ).
fn axis(pos: [f64; 2], psi: f64, l: f64) -> ([f64; 2], [f64; 2]) {
    let (sn, cs) = psi.sin_cos();
    ([pos[0] - l * cs, pos[1] - l * sn], [pos[0] + l * cs, pos[1] + l * sn])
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
    /// l₄, l₅ of the identified model (yaw), for the capsule.
    pub l4: f64,
    /// See `l4`.
    pub l5: f64,
}

impl HullModel {
    /// Acceleration over ground without thrust (m/s², world frame).
    fn drift(&self, s: &HullState) -> [f64; 2] {
        let au = self.l1 * s.u + (self.l2 - 1.0) * s.v * s.r;
        let av = self.l6 * s.v + (self.l7 + 1.0) * s.u * s.r;
        let (sn, cs) = s.psi.sin_cos();
        [cs * au - sn * av, sn * au + cs * av]
    }

    /// The pose after `dt` under thrust (τ₁, τ₂) held, to second order.
    fn predict(&self, s: &HullState, tau1: f64, tau2: f64, dt: f64) -> ([f64; 2], f64) {
        let a0 = self.drift(s);
        let (sn, cs) = s.psi.sin_cos();
        let a = [a0[0] + self.l3 * tau1 * cs, a0[1] + self.l3 * tau1 * sn];
        let rdot = self.l4 * s.r + self.l5 * tau2;
        (
            [
                s.pos[0] + s.vel[0] * dt + 0.5 * a[0] * dt * dt,
                s.pos[1] + s.vel[1] * dt + 0.5 * a[1] * dt * dt,
            ],
            s.psi + s.r * dt + 0.5 * rdot * dt * dt,
        )
    }

    /// The yaw moment the allocation keeps of τ₂.
    fn allocated_yaw(&self, tau2: f64) -> f64 {
        let (lo, hi) = (self.min_thrust, self.max_thrust);
        (tau2 / self.b).clamp(-(hi - lo), hi - lo) * self.b
    }

    /// τ₁ that the allocation keeps of (τ₁, τ₂) (yaw first, then the common thrust).
    fn allocated_surge(&self, tau1: f64, tau2: f64) -> f64 {
        let (lo, hi) = (self.min_thrust, self.max_thrust);
        let diff = (tau2 / self.b).clamp(-(hi - lo), hi - lo);
        let half = 0.5 * diff.abs();
        2.0 * (0.5 * tau1).max(lo + half).min(hi - half)
    }
}

/// One pair's (or wall's) row: Σ kᵥ τ₁ᵥ ≥ need over its (at most two) filtered vessels.
#[derive(Clone, Copy, Debug)]
struct Row {
    /// (vessel, coefficient of its τ₁, of its τ₂); `usize::MAX` for none. The disc:
    /// l₃ n̂ᵀeᵥ with the pair's sign, and 0.
    a: (usize, f64, f64),
    b: (usize, f64, f64),
    /// What the filtered vessels' surge forces must give (beyond drift, and the wrenches
    /// of the vessels the filter does not set).
    need: f64,
    /// The vessels' shares of `need` in the decentralised split.
    share_a: f64,
}

const NONE: usize = usize::MAX;

/// The thrust-level filter of a pool world and its statistics.
pub struct ThrustBarrier {
    params: BarrierParams,
    walls: Option<Walls>,
    thrust: ThrustParams,
    solver: QpSolver,
    cons: Constraints,
    rows: Vec<Row>,
    /// (sin ψ, cos ψ) and the drift (acceleration without thrust) of each vessel, once
    /// per step rather than once per pair.
    trig: Vec<(f64, f64)>,
    drifts: Vec<[f64; 2]>,
    /// Vessels sorted by x, and the candidate pairs (i < j, sorted) near enough in x.
    order: Vec<usize>,
    pairs: Vec<(usize, usize)>,
    /// Per vessel: its cluster (union-find parent) and its index among the unknowns.
    parent: Vec<usize>,
    slot: Vec<usize>,
    members: Vec<usize>,
    w: Vec<f64>,
    x0: Vec<f64>,
    x: Vec<f64>,
    a: Vec<f64>,
    violated: Vec<bool>,
    report: BarrierReport,
    sum_correction: f64,
    /// This step: vessels changed, largest change (N), smallest h_b (m) and its pair.
    step_active: usize,
    step_max: f64,
    step_min: f64,
    step_pair: (usize, usize),
}

impl ThrustBarrier {
    /// A filter with `params` (look-ahead 0, the centre disc's radius), `thrust` and the
    /// pool's walls.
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
            trig: Vec::new(),
            drifts: Vec::new(),
            order: Vec::new(),
            pairs: Vec::new(),
            parent: Vec::new(),
            slot: Vec::new(),
            members: Vec::new(),
            w: Vec::new(),
            x0: Vec::new(),
            x: Vec::new(),
            a: Vec::new(),
            violated: Vec::new(),
            report,
            sum_correction: 0.0,
            step_active: 0,
            step_max: 0.0,
            step_min: f64::INFINITY,
            step_pair: (0, 0),
        }
    }

    /// The braking barrier's need of ḧ for a closing rate ḋ < 0 and h_b.
    fn need(&self, dd: f64, hb: f64) -> f64 {
        self.need_at(dd, hb, self.thrust.brake)
    }

    /// [`Self::need`] for a braking rate a.
    fn need_at(&self, dd: f64, hb: f64, a: f64) -> f64 {
        let (g, lag) = (self.params.gain, self.thrust.lag);
        (-dd - g * hb) / (lag - dd / a)
    }

    /// h_b of a clearance h closing at ḋ.
    fn braking(&self, h: f64, dd: f64) -> f64 {
        self.braking_at(h, dd, self.thrust.brake)
    }

    /// [`Self::braking`] for a braking rate a.
    fn braking_at(&self, h: f64, dd: f64, a: f64) -> f64 {
        if dd < 0.0 {
            h + self.thrust.lag * dd - dd * dd / (2.0 * a)
        } else {
            h
        }
    }

    /// Every vessel's wrench `taus` filtered in place, given the states, whether each
    /// vessel works (its drift and thrust move it) and whether the filter sets its
    /// wrench (`filtered`; others keep theirs, a broken one's is (0, 0)).
    pub fn filter(&mut self, states: &[HullState], filtered: &[bool], model: &HullModel, taus: &mut [(f64, f64)]) {
        let n = states.len();
        let p = &self.params;
        let reach = 2.0 * p.radius + p.margin;
        // the most any row's left side can give: both motors at their largest |thrust|
        let most = 2.0 * model.max_thrust.max(-model.min_thrust) * model.l3;
        self.rows.clear();
        self.trig.clear();
        self.trig.extend(states.iter().map(|s| s.psi.sin_cos()));
        self.drifts.clear();
        self.drifts.extend(states.iter().map(|s| model.drift(s)));
        // pairs farther apart than this are skipped; the squared test, with room for
        // its rounding, skips only pairs that the exact one below would skip too
        let far = reach + 5.0;
        let far2 = far * far * (1.0 + 1e-9);
        // candidate pairs by a sweep along x (O(N log N + pairs) in place of all N²
        // pairs), a superset of what the exact tests below keep for either bound, taken
        // in the order of the loop over all pairs (i, then j > i) so rows stay in order
        let cull = match self.thrust.capsule {
            None => far,
            Some((l, rc)) => far.max(2.0 * (l + rc) + p.margin + 5.0),
        } * (1.0 + 1e-9);
        self.order.clear();
        self.order.extend(0..n);
        self.order
            .sort_unstable_by(|&a, &b| states[a].pos[0].total_cmp(&states[b].pos[0]));
        self.pairs.clear();
        for (k, &a) in self.order.iter().enumerate() {
            for &b in &self.order[k + 1..] {
                if !(states[b].pos[0] - states[a].pos[0] <= cull) {
                    break;
                }
                self.pairs.push((a.min(b), a.max(b)));
            }
        }
        self.pairs.sort_unstable();
        let mut next = 0;
        for i in 0..n {
            let si = &states[i];
            let (sni, csi) = self.trig[i];
            let ai0 = self.drifts[i];
            while next < self.pairs.len() && self.pairs[next].0 == i {
                let j = self.pairs[next].1;
                next += 1;
                if !(filtered[i] || filtered[j]) {
                    continue;
                }
                let sj = &states[j];
                // (h, ḣ, ḧ without thrust, ∂ḧ/∂(τ₁ᵢ, τ₂ᵢ, τ₁ⱼ, τ₂ⱼ))
                let geometry = match self.thrust.capsule {
                    None => {
                        let d = [si.pos[0] - sj.pos[0], si.pos[1] - sj.pos[1]];
                        if d[0] * d[0] + d[1] * d[1] > far2 {
                            continue;
                        }
                        let (snj, csj) = self.trig[j];
                        let dist = d[0].hypot(d[1]);
                        if !(dist > 1e-9) || dist > far {
                            continue;
                        }
                        let nn = [d[0] / dist, d[1] / dist];
                        let dv = [si.vel[0] - sj.vel[0], si.vel[1] - sj.vel[1]];
                        let dd = nn[0] * dv[0] + nn[1] * dv[1];
                        let aj0 = self.drifts[j];
                        let geo = (dv[0] * dv[0] + dv[1] * dv[1] - dd * dd) / dist;
                        let free = geo + nn[0] * (ai0[0] - aj0[0]) + nn[1] * (ai0[1] - aj0[1]);
                        let ki = model.l3 * (nn[0] * csi + nn[1] * sni);
                        let kj = -model.l3 * (nn[0] * csj + nn[1] * snj);
                        let disc = (dist - reach, dd, free, [ki, 0.0, kj, 0.0], self.thrust.brake);
                        // the disc's row, then at most one per corner: no allocation per pair
                        let mut rows = [disc; 9];
                        let mut count = 1;
                        if disc.0 < 0.0 {
                            // the discs overlap: rows of the boxes' clearance (each
                            // corner against the other box), braked at what the hulls'
                            // leverage on its normal can give (a share of it)
                            for f in 0..8 {
                                if let Some((h, dd, free, k)) =
                                    box_rates(si, sj, self.thrust.hull_box, p.margin, model, f)
                                {
                                    let astern = -2.0 * model.min_thrust;
                                    let yaw = 0.5 * model.b * (model.max_thrust - model.min_thrust);
                                    let mut give = 0.0;
                                    if filtered[i] {
                                        give += k[0].abs() * astern + k[1].abs() * yaw;
                                    }
                                    if filtered[j] {
                                        give += k[2].abs() * astern + k[3].abs() * yaw;
                                    }
                                    let brake = (BOX_BRAKE_SHARE * give).clamp(BOX_BRAKE_MIN, self.thrust.brake);
                                    rows[count] = (h, dd, free, k, brake);
                                    count += 1;
                                }
                            }
                        }
                        (rows, count)
                    }
                    Some((l, rc)) => {
                        if (si.pos[0] - sj.pos[0]).hypot(si.pos[1] - sj.pos[1]) > 2.0 * (l + rc) + p.margin + 5.0 {
                            continue;
                        }
                        match capsule_rates(si, sj, l, 2.0 * rc + p.margin, model) {
                            Some((h, dd, free, k)) => ([(h, dd, free, k, self.thrust.brake); 9], 1),
                            None => continue,
                        }
                    }
                };
                let (rows, count) = geometry;
                for (g, &(h, dd, free, k, brake)) in rows[..count].iter().enumerate() {
                    let hb = self.braking_at(h, dd, brake);
                    // the smallest h_b reported is the bound's (disc or capsule), not the boxes'
                    if g == 0 && hb < self.step_min {
                        self.step_min = hb;
                        self.step_pair = (i + 1, j + 1);
                    }
                    if dd >= 0.0 {
                        continue;
                    }
                    // ḧ = free + k·(τ₁ᵢ, τ₂ᵢ, τ₁ⱼ, τ₂ⱼ) ≥ need
                    let mut need = self.need_at(dd, hb, brake) - free;
                    let most2 = model.b * (model.max_thrust - model.min_thrust);
                    let mut room = 0.0;
                    let a = if filtered[i] {
                        room += k[0].abs() * most / model.l3 + k[1].abs() * most2;
                        (i, k[0], k[1])
                    } else {
                        need -=
                            k[0] * model.allocated_surge(taus[i].0, taus[i].1) + k[1] * model.allocated_yaw(taus[i].1);
                        (NONE, 0.0, 0.0)
                    };
                    let b = if filtered[j] {
                        room += k[2].abs() * most / model.l3 + k[3].abs() * most2;
                        (j, k[2], k[3])
                    } else {
                        need -=
                            k[2] * model.allocated_surge(taus[j].0, taus[j].1) + k[3] * model.allocated_yaw(taus[j].1);
                        (NONE, 0.0, 0.0)
                    };
                    if need < -room - 1e-9 {
                        continue; // no thrust within the limits can break it
                    }
                    let ci = k[0].abs() * most / model.l3 + k[1].abs() * most2 + 0.05 * most;
                    let cj = k[2].abs() * most / model.l3 + k[3].abs() * most2 + 0.05 * most;
                    let share_a = match (a.0, b.0) {
                        (NONE, _) => 0.0,
                        (_, NONE) => 1.0,
                        _ => ci / (ci + cj),
                    };
                    self.rows.push(Row { a, b, need, share_a });
                }
            }
            if !filtered[i] {
                continue;
            }
            if let Some(w) = &self.walls {
                // a wall: h = nᵀx − c − ρ − m, ḋ = nᵀV, ḧ = nᵀA; the whole row is i's
                let (planes, count) = w.planes();
                for (nw, c) in &planes[..count.min(4)] {
                    let h = nw[0] * si.pos[0] + nw[1] * si.pos[1] - c - p.radius - p.margin;
                    let dd = nw[0] * si.vel[0] + nw[1] * si.vel[1];
                    let hb = self.braking(h, dd);
                    if hb < self.step_min {
                        self.step_min = hb;
                        self.step_pair = (i + 1, 0);
                    }
                    if dd >= 0.0 {
                        continue;
                    }
                    let k = model.l3 * (nw[0] * csi + nw[1] * sni);
                    let need = self.need(dd, hb) - (nw[0] * ai0[0] + nw[1] * ai0[1]);
                    if need < -k.abs() * most - 1e-9 {
                        continue;
                    }
                    self.rows.push(Row {
                        a: (i, k, 0.0),
                        b: (NONE, 0.0, 0.0),
                        need,
                        share_a: 1.0,
                    });
                }
            }
        }
        for i in 0..n {
            if filtered[i] {
                self.report.robot_ticks += 1;
            }
        }
        match self.params.mode {
            BarrierMode::Decentralised => {
                for i in 0..n {
                    if filtered[i] {
                        self.solve_own(i, model, taus);
                    }
                }
            }
            BarrierMode::Centralised => self.solve_clusters(n, model, taus),
        }
    }

    /// Vessel i's own program (the decentralised split).
    fn solve_own(&mut self, i: usize, model: &HullModel, taus: &mut [(f64, f64)]) {
        let tau = taus[i];
        let t1 = model.allocated_surge(tau.0, tau.1);
        let tol = 1e-9 * (1.0 + tau.0.abs());
        self.cons.reset(3);
        let mut violated = false;
        let t2 = model.allocated_yaw(tau.1);
        for r in &self.rows {
            let (k1, k2, need) = if r.a.0 == i {
                (r.a.1, r.a.2, r.share_a * r.need)
            } else if r.b.0 == i {
                (r.b.1, r.b.2, (1.0 - r.share_a) * r.need)
            } else {
                continue;
            };
            violated |= k1 * t1 + k2 * t2 < need - tol;
            self.cons.push(&[-k1, -k2, -1.0], -need);
        }
        if !violated {
            return;
        }
        self.members.clear();
        self.members.push(i);
        self.slot.resize(taus.len(), NONE);
        self.slot[i] = 0;
        self.solve_members(model, taus);
    }

    /// The centralised program, one per cluster of vessels joined by rows, solved where
    /// a row is broken.
    fn solve_clusters(&mut self, n: usize, model: &HullModel, taus: &mut [(f64, f64)]) {
        self.parent.clear();
        self.parent.extend(0..n);
        fn root(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        self.violated.clear();
        self.violated.resize(n, false);
        for r in &self.rows {
            let mut lhs = 0.0;
            for (v, k1, k2) in [r.a, r.b] {
                if v != NONE {
                    lhs += k1 * model.allocated_surge(taus[v].0, taus[v].1) + k2 * model.allocated_yaw(taus[v].1);
                }
            }
            let first = if r.a.0 != NONE { r.a.0 } else { r.b.0 };
            if r.a.0 != NONE && r.b.0 != NONE {
                let (x, y) = (root(&mut self.parent, r.a.0), root(&mut self.parent, r.b.0));
                self.parent[x] = y;
            }
            if lhs < r.need - 1e-9 * (1.0 + r.need.abs()) {
                self.violated[first] = true;
            }
        }
        for i in 0..n {
            if self.violated[i] {
                let ri = root(&mut self.parent, i);
                self.violated[i] = false;
                self.violated[ri] = true;
            }
        }
        self.slot.clear();
        self.slot.resize(n, NONE);
        for c in 0..n {
            if !self.violated[c] || root(&mut self.parent, c) != c {
                continue;
            }
            self.members.clear();
            for i in 0..n {
                if root(&mut self.parent, i) == c {
                    self.slot[i] = self.members.len();
                    self.members.push(i);
                }
            }
            let m = self.members.len();
            let nv = 2 * m + 1;
            self.cons.reset(nv);
            for r in &self.rows {
                let v = if r.a.0 != NONE { r.a.0 } else { r.b.0 };
                if root(&mut self.parent, v) != c {
                    continue;
                }
                self.a.clear();
                self.a.resize(nv, 0.0);
                for (v, k1, k2) in [r.a, r.b] {
                    if v != NONE {
                        self.a[2 * self.slot[v]] = -k1;
                        self.a[2 * self.slot[v] + 1] = -k2;
                    }
                }
                self.a[nv - 1] = -1.0;
                self.cons.push(&self.a, -r.need);
            }
            self.solve_members(model, taus);
        }
    }

    /// Solve the program in `self.cons` (its rows written, on the members' (τ₁, τ₂) and
    /// a slack last) with the motor limits added; the members' wrenches are replaced.
    fn solve_members(&mut self, model: &HullModel, taus: &mut [(f64, f64)]) {
        let m = self.members.len();
        let nv = 2 * m + 1;
        let (lo, hi, ib) = (model.min_thrust, model.max_thrust, 0.5 / model.b);
        for s in 0..m {
            for (c1, c2, b) in [(0.5, -ib, hi), (-0.5, ib, -lo), (0.5, ib, hi), (-0.5, -ib, -lo)] {
                self.a.clear();
                self.a.resize(nv, 0.0);
                self.a[2 * s] = c1;
                self.a[2 * s + 1] = c2;
                self.cons.push(&self.a, b);
            }
        }
        self.a.clear();
        self.a.resize(nv, 0.0);
        self.a[nv - 1] = -1.0;
        self.cons.push(&self.a, 0.0);
        self.a[nv - 1] = 1.0;
        self.cons.push(&self.a, 0.0);
        // ½ΔT_L² + ½ΔT_R² = ½Δτ₁² + Δτ₂²/(2b²)
        self.w.clear();
        self.x0.clear();
        for &v in &self.members {
            self.w.extend_from_slice(&[0.5, 0.5 / (model.b * model.b)]);
            self.x0.extend_from_slice(&[taus[v].0, taus[v].1]);
        }
        self.w.push(SLACK_WEIGHT);
        self.x0.push(0.0);
        self.x.resize(nv, 0.0);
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
                    r.max_slack = r.max_slack.max(self.x[nv - 1]);
                }
            }
            Err(_) => {
                r.solver_failures += 1;
                return;
            }
        }
        for (s, &v) in self.members.iter().enumerate() {
            let out = (self.x[2 * s], self.x[2 * s + 1]);
            let tau = taus[v];
            // the change of the motor thrusts (N)
            let (d1, d2) = (out.0 - tau.0, (out.1 - tau.1) / model.b);
            let c = (0.5 * (d1 * d1 + d2 * d2)).sqrt();
            if c > 1e-9 * (1.0 + tau.0.abs() + tau.1.abs() / model.b) {
                r.active_robot_ticks += 1;
                r.mean_active_correction += c;
                self.sum_correction += c;
                self.step_active += 1;
                self.step_max = self.step_max.max(c);
            }
            taus[v] = out;
        }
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
