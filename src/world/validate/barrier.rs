//! The `safety_filter` section: the barrier filter's settings, resolved against the
//! plant (docs/model.md, "Barrier safety filter", derives each default).
//!
//! Not covered: the filter itself (`crate::safety::BarrierFilter`).

use super::Validator;
use crate::error::{num, Bound, Result};
use crate::safety::{box_of, capsule_of, BarrierLevel, BarrierMode, BarrierParams, HullBound, ThrustParams};
use crate::world::{BarrierSpec, Disturbance, Plant, Safety, SafetyFilterSpec, WorldFile};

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
const BRAKE: Bound = Bound::closed(1e-2, 1e2, "a", "m/s², the assumed braking of a closing speed");
/// Default braking of the thrust level (m/s²), of a pair's closing speed: about what one
/// HUSTER-0.3 gets astern from both motors at rest (2 N · l₃ = 1.8 m/s²), the pair
/// together twice that; 1 m/s² held the formed lemniscate-b platoon at the barrier
/// (68 % of steps active, no platoon), 2 left both lemniscates alone once formed.
const DEFAULT_BRAKE: f64 = 2.0;
/// Default gain of the thrust level (1/s): h_b already holds the braking, so γ only
/// sets how fast h_b may fall; 5 kept pool-lemniscate-b from forming, 20 did not.
const DEFAULT_THRUST_GAIN: f64 = 20.0;

/// `safety_filter.Barrier.<name>`, the field path of a filter setting in errors.
fn field(name: &str) -> String {
    format!("safety_filter.Barrier.{name}")
}

/// What the plant gives the filter's defaults: its guidance tick (s), the lag of its
/// velocity tracking (s), its speed bound (m/s, none for single integrators), and the
/// bounds of each robot's velocity error and of the difference of two robots' errors
/// (m/s; terms alike on every robot cancel in the difference).
struct PlantResponse {
    tick: f64,
    lag: f64,
    max_speed: Option<f64>,
    water: f64,
    water_rel: f64,
}

impl Validator<'_> {
    /// The barrier filter of a world, if it has one. Settings are checked in the
    /// order of the section, so the first error names the first bad field.
    pub(super) fn barrier(
        &self,
        file: &WorldFile,
        plant: &Plant,
        safety: Option<&Safety>,
        disturbances: &[Disturbance],
        dim: usize,
    ) -> Result<(Option<BarrierParams>, Option<ThrustParams>)> {
        let Some(SafetyFilterSpec::Barrier(spec)) = &file.safety_filter else {
            return Ok((None, None));
        };
        // pool vessels default to the thrust level: on every shipped pool world it keeps
        // hulls apart with the platoon formed, which the velocity level does not
        let thrust_level = match spec.level {
            Some(level) => level == BarrierLevel::Thrust,
            None => matches!(plant, Plant::Pool(_)),
        };
        let Some(safety) = safety else {
            return Err(self.err(
                "safety_filter",
                "the barrier filter keeps hulls apart: give the robots a hull with safety: (hull: ..)",
            ));
        };
        let thrust = match (thrust_level, plant) {
            (false, _) if spec.brake.is_some() => {
                return Err(self.err(field("brake"), "brake is a setting of level: Thrust"))
            }
            (false, _) if spec.bound.is_some() => {
                return Err(self.err(field("bound"), "bound is a setting of level: Thrust"))
            }
            (false, _) => None,
            (true, Plant::Pool(p)) => {
                if spec.look_ahead.is_some() {
                    return Err(self.err(
                        field("look_ahead"),
                        "level: Thrust (the pool's default) bounds each hull by the disc about its centre, with no look-ahead point; give level: Velocity to filter a look-ahead point",
                    ));
                }
                Some(ThrustParams {
                    brake: self.within(&field("brake"), spec.brake.unwrap_or(DEFAULT_BRAKE), &BRAKE)?,
                    lag: p.vessel.file.thrusters.time_constant + p.rates.physics_dt,
                    capsule: match spec.bound.unwrap_or_default() {
                        HullBound::Disc => None,
                        HullBound::Capsule => Some(capsule_of(&safety.outline)),
                    },
                    bound: spec.bound.unwrap_or_default(),
                    hull_box: box_of(&safety.outline),
                })
            }
            (true, _) => return Err(self.err(field("level"), "level: Thrust is for pool vessels")),
        };
        let look_ahead = if thrust.is_some() {
            0.0
        } else {
            self.look_ahead(spec, plant)?
        };
        let radius = enclosing_radius(safety, look_ahead, dim);
        let response = plant_response(plant, file, disturbances);
        let lag = match spec.lag {
            Some(l) => self.within(&field("lag"), l, &LAG)?,
            None => response.lag,
        };
        let gain = match (thrust, spec.gain) {
            (Some(_), None) => DEFAULT_THRUST_GAIN,
            _ => self.gain(spec, plant, lag, response.tick)?,
        };
        let margin = self.within(&field("margin"), spec.margin.unwrap_or(DEFAULT_MARGIN), &MARGIN)?;
        let (disturbance, relative_disturbance) = self.disturbance_bounds(spec, &response)?;
        let deadlock_fraction = self.within(
            &field("deadlock_fraction"),
            spec.deadlock_fraction.unwrap_or(0.1),
            &FRACTION,
        )?;
        let deadlock_time = self.within(
            &field("deadlock_time_s"),
            spec.deadlock_time_s.unwrap_or(2.0),
            &DEADLOCK_TIME,
        )?;
        Ok((
            Some(BarrierParams {
                gain,
                margin,
                lag,
                disturbance,
                relative_disturbance,
                radius,
                max_speed: response.max_speed,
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
            }),
            thrust,
        ))
    }

    /// The look-ahead ℓ (m) of the filtered point: a pool vessel's, by default
    /// [`DEFAULT_LOOK_AHEAD`]; refused for plants that can move sideways.
    fn look_ahead(&self, spec: &BarrierSpec, plant: &Plant) -> Result<f64> {
        Ok(match plant {
            Plant::Pool(_) => match spec.look_ahead {
                Some(l) => self.within(&field("look_ahead"), l, &LOOK_AHEAD)?,
                None => DEFAULT_LOOK_AHEAD,
            },
            _ if spec.look_ahead.is_some() => {
                return Err(self.err(
                    field("look_ahead"),
                    "the look-ahead point is for surface vessels, which cannot move sideways; single integrators and tank vehicles are filtered at their centre",
                ))
            }
            _ => 0.0,
        })
    }

    /// The barrier gain γ (1/s), by default 1/lag. Single integrators hold the filtered
    /// velocity over a tick, so for them the barrier holds only for γ · tick ≤ 1.
    fn gain(&self, spec: &BarrierSpec, plant: &Plant, lag: f64, tick: f64) -> Result<f64> {
        let gain = match spec.gain {
            Some(g) => self.within(&field("gain"), g, &GAIN)?,
            // 1/(e · lag) keeps a first-order lag from overshooting but filtered the pool
            // worlds' every tick; 1/lag is what let pool-circle form its platoon
            None if lag > 0.0 => (1.0 / lag).clamp(GAIN.lo, GAIN.hi),
            None => (1.0 / tick).min(5.0).clamp(GAIN.lo, GAIN.hi),
        };
        if matches!(plant, Plant::SingleIntegrator) && gain * tick > 1.0 + 1e-12 {
            return Err(self.err(
                field("gain"),
                format!(
                    "γ = {} 1/s with a tick of {} s: single integrators hold the filtered velocity over a tick, and the barrier holds only for γ · tick ≤ 1; use γ ≤ {} or raise time.sample_rate_hz",
                    num(gain),
                    num(tick),
                    num(1.0 / tick)
                ),
            ));
        }
        Ok(gain)
    }

    /// δ and δ_rel (m/s): as given, else the water's bounds; a given δ alone sets
    /// δ_rel = 2δ, since two robots' errors may point apart.
    fn disturbance_bounds(&self, spec: &BarrierSpec, response: &PlantResponse) -> Result<(f64, f64)> {
        let disturbance = match spec.disturbance {
            Some(d) => self.within(&field("disturbance"), d, &DISTURBANCE)?,
            None => response.water.min(DISTURBANCE.hi),
        };
        let relative = match (spec.relative_disturbance, spec.disturbance) {
            (Some(d), _) => self.within(&field("relative_disturbance"), d, &RELATIVE)?,
            (None, Some(_)) => 2.0 * disturbance,
            (None, None) => response.water_rel.min(2.0 * disturbance),
        };
        Ok((disturbance, relative))
    }
}

/// The radius (m) of the disc about the filtered point that encloses the hull: in the
/// plane, of the outline seen from the look-ahead point; in 3D, the hull's own.
fn enclosing_radius(safety: &Safety, look_ahead: f64, dim: usize) -> f64 {
    if dim == 2 {
        safety
            .outline
            .iter()
            .map(|p| (p[0] - look_ahead).hypot(p[1]))
            .fold(0.0, f64::max)
    } else {
        safety.hull.radius
    }
}

/// The plant's tick, tracker lag, speed bound and error bounds from disturbances dᵢ
/// or water ([`PlantResponse`]); the lag sums the tracker's slowest loop, the motors'
/// time constant, half a tick of hold and the motion capture's latency.
fn plant_response(plant: &Plant, file: &WorldFile, disturbances: &[Disturbance]) -> PlantResponse {
    let (tick, lag, max_speed, (water, water_rel)) = match plant {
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
    PlantResponse {
        tick,
        lag,
        max_speed,
        water,
        water_rel,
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
