//! The `safety_filter` section: the barrier filter's settings, resolved against the
//! plant (docs/model.md, "Barrier safety filter", derives each default).
//!
//! Not covered: the filter itself (`crate::safety::BarrierFilter`).

use super::Validator;
use crate::error::{num, Bound, Result};
use crate::safety::{BarrierMode, BarrierParams};
use crate::world::{Disturbance, Plant, Safety, SafetyFilterSpec, WorldFile};

const GAIN: Bound = Bound::closed(
    1e-3,
    1e3,
    "γ",
    "1/s; below 10⁻³ the filter never lets a clearance shrink in a run, above 10³ it acts only at contact",
);
const MARGIN: Bound = Bound::closed(0.0, 10.0, "m", "metres added to the enclosing radii");
const LAG: Bound = Bound::closed(0.0, 100.0, "lag", "seconds of velocity-tracking lag");
const DISTURBANCE: Bound = Bound::closed(0.0, 100.0, "δ", "m/s, a bound of each robot's velocity error");
const RELATIVE: Bound = Bound::closed(
    0.0,
    200.0,
    "δ_rel",
    "m/s, a bound of the difference of two robots' velocity errors",
);
const FRACTION: Bound = Bound::closed(0.0, 1.0, "f", "a fraction of the nominal speed");
const DEADLOCK_TIME: Bound = Bound::above(0.0, 1e6, "T", "seconds");
const LOOK_AHEAD: Bound = Bound::above(0.0, 10.0, "ℓ", "metres ahead of the hull's centre on its axis");
/// Default look-ahead (m): a third of the 0.30 m hull; the point moves sideways at
/// up to ℓ r_max (0.3 m/s for the HUSTER-0.3) and its disc grows by about ℓ.
const DEFAULT_LOOK_AHEAD: f64 = 0.1;
/// Default margin (m): a few motion-capture noise levels and the f32 plant's resolution.
const DEFAULT_MARGIN: f64 = 0.02;

impl Validator<'_> {
    /// The barrier filter of a world, if it has one.
    pub(super) fn barrier(
        &self,
        file: &WorldFile,
        plant: &Plant,
        safety: Option<&Safety>,
        disturbances: &[Disturbance],
        dim: usize,
    ) -> Result<Option<BarrierParams>> {
        let Some(SafetyFilterSpec::Barrier(spec)) = &file.safety_filter else {
            return Ok(None);
        };
        let f = |name: &str| format!("safety_filter.Barrier.{name}");
        let Some(safety) = safety else {
            return Err(self.err(
                "safety_filter",
                "the barrier filter keeps hulls apart: give the robots a hull with safety: (hull: ..)",
            ));
        };
        let look_ahead = match plant {
            Plant::Pool(_) => match spec.look_ahead {
                Some(l) => self.within(&f("look_ahead"), l, &LOOK_AHEAD)?,
                None => DEFAULT_LOOK_AHEAD,
            },
            _ if spec.look_ahead.is_some() => {
                return Err(self.err(
                    f("look_ahead"),
                    "the look-ahead point is for surface vessels, which cannot move sideways; single integrators and tank vehicles are filtered at their centre",
                ))
            }
            _ => 0.0,
        };
        // the disc about the filtered point that encloses the hull's outline
        let radius = if dim == 2 {
            safety
                .outline
                .iter()
                .map(|p| (p[0] - look_ahead).hypot(p[1]))
                .fold(0.0, f64::max)
        } else {
            safety.hull.radius
        };
        // the plant's tick, tracker lag, speed bound, and water: each robot's error bound
        // and that of the difference of two robots' errors (terms alike on every robot
        // cancel in the difference)
        let (tick, lag0, max_speed, (water, water_rel)) = match plant {
            Plant::SingleIntegrator => {
                let d = disturbances.iter().map(|d| d.bound()).fold(0.0, f64::max);
                let rel = disturbances
                    .iter()
                    .filter(|d| !d.robots.iter().all(|&on| on))
                    .map(|d| 2.0 * d.bound())
                    .fold(0.0, |a, b| a + b);
                (1.0 / file.time.sample_rate_hz, 0.0, None, (d, rel.min(2.0 * d)))
            }
            Plant::Pool(p) => {
                let v = &p.vessel.file;
                let g = &v.tracker;
                let tick = p.rates.tick_period();
                let slowest = (1.0 / g.surge_rate).max(1.0 / g.heading_gain);
                let lag = slowest + v.thrusters.time_constant + 0.5 * tick + p.mocap.latency_s;
                let (lo, hi) = (p.walls().lo, p.walls().hi);
                (
                    tick,
                    lag,
                    Some(g.max_surge),
                    water_bounds(&p.currents, |c| c.bound(lo, hi)),
                )
            }
            Plant::Tank(t) => {
                let v = &t.vehicle.file;
                let g = &v.tracker;
                let tick = t.rates.tick_period();
                let slowest = (1.0 / g.velocity_rate).max(1.0 / g.heading_gain);
                let lag = slowest + v.limits.time_constant + 0.5 * tick + t.mocap.latency_s;
                let lo = [
                    t.center[0] - 0.5 * t.size[0],
                    t.center[1] - 0.5 * t.size[1],
                    t.center[2] - 0.5 * t.size[2],
                ];
                let hi = [
                    t.center[0] + 0.5 * t.size[0],
                    t.center[1] + 0.5 * t.size[1],
                    t.center[2] + 0.5 * t.size[2],
                ];
                (
                    tick,
                    lag,
                    Some(g.max_speed),
                    water_bounds(&t.currents, |c| c.bound3(lo, hi)),
                )
            }
        };
        let lag = match spec.lag {
            Some(l) => self.within(&f("lag"), l, &LAG)?,
            None => lag0,
        };
        let gain = match spec.gain {
            Some(g) => self.within(&f("gain"), g, &GAIN)?,
            // 1/(e · lag) keeps a first-order lag from overshooting but filtered the pool
            // worlds' every tick; 1/lag is what let pool-circle form its platoon
            None if lag > 0.0 => (1.0 / lag).clamp(GAIN.lo, GAIN.hi),
            None => (1.0 / tick).min(5.0).clamp(GAIN.lo, GAIN.hi),
        };
        if matches!(plant, Plant::SingleIntegrator) && gain * tick > 1.0 + 1e-12 {
            return Err(self.err(
                f("gain"),
                format!(
                    "γ = {} 1/s with a tick of {} s: single integrators hold the filtered velocity over a tick, and the barrier holds only for γ · tick ≤ 1; use γ ≤ {} or raise time.sample_rate_hz",
                    num(gain),
                    num(tick),
                    num(1.0 / tick)
                ),
            ));
        }
        let margin = self.within(&f("margin"), spec.margin.unwrap_or(DEFAULT_MARGIN), &MARGIN)?;
        let disturbance = match spec.disturbance {
            Some(d) => self.within(&f("disturbance"), d, &DISTURBANCE)?,
            None => water.min(DISTURBANCE.hi),
        };
        let relative_disturbance = match (spec.relative_disturbance, spec.disturbance) {
            (Some(d), _) => self.within(&f("relative_disturbance"), d, &RELATIVE)?,
            (None, Some(_)) => 2.0 * disturbance,
            (None, None) => water_rel.min(2.0 * disturbance),
        };
        let deadlock_fraction = self.within(
            &f("deadlock_fraction"),
            spec.deadlock_fraction.unwrap_or(0.1),
            &FRACTION,
        )?;
        let deadlock_time = self.within(
            &f("deadlock_time_s"),
            spec.deadlock_time_s.unwrap_or(2.0),
            &DEADLOCK_TIME,
        )?;
        Ok(Some(BarrierParams {
            gain,
            margin,
            lag,
            disturbance,
            relative_disturbance,
            radius,
            max_speed,
            look_ahead,
            max_yaw_rate: match plant {
                Plant::Pool(p) => Some(p.vessel.file.tracker.max_yaw_rate),
                _ => None,
            },
            mode: if spec.centralised {
                BarrierMode::Centralised
            } else {
                BarrierMode::Decentralised
            },
            deadlock_fraction,
            deadlock_time,
            off_path: file.metrics.tol_phi,
        }))
    }
}

/// δ and δ_rel of a plant's currents: their summed top speeds, and twice those of the
/// currents that are not the same everywhere (a uniform current drifts all alike).
fn water_bounds(currents: &[crate::vessel::Current], bound: impl Fn(&crate::vessel::Current) -> f64) -> (f64, f64) {
    let water = currents.iter().map(&bound).fold(0.0, |a, b| a + b);
    let rel = currents
        .iter()
        .filter(|c| !c.is_uniform())
        .map(|c| 2.0 * bound(c))
        .fold(0.0, |a, b| a + b);
    (water, rel)
}
