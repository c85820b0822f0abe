//! Whether a path fits the vehicle, as `platoon check` reports it: the speed and turn
//! rate the path asks for along its length at the target's rate ν, against the steady
//! envelope of the pool vessel or tank vehicle (`crate::vessel::envelope`) and the
//! tracker's caps.
//!
//! On the path (φ = 0, ω̇ = ν): speed V = ν|f′|, turn rate r = ν (f′ × f″)_z/|f′_h|²
//! (the planar path, or the horizontal part of a 3D one: a vehicle's yaw follows its
//! horizontal motion) and, in a tank, vertical speed w = ν f′_z. Each sample gets a
//! capacity: the largest factor by which its speed and turn rate can grow together
//! with the steady motion still within the thrust limits and the tracker's caps. The
//! worst sample decides; capacity < 1 means the path asks for more than the vehicle
//! gives, and ν·capacity is the rate at which it would fit there.
//!
//! The geometry is checked too: a radius of curvature below half the hull's length
//! turns the hull about a point inside itself, and its ends sweep outside the path
//! whatever the thrust.
//!
//! Currents: each sample's motion is taken through the water, ν f′ − V(f, t), at the
//! times each gust peaks (and t = 0), the worst of them; and the vehicle must be able
//! to hold station against the water at every sample (C5 uses that, `hold`).
//!
//! Not covered: transients (yaw and surge acceleration, the guidance hold), the
//! correction −Kφ off the path, the crab angle a cross-current takes; a run measures
//! those.

use crate::error::num4;
use crate::vessel::current::Current;
use crate::world::{Plant, World};

/// Samples of the path over one period (or over ω ∈ [−50, 50] for an open path).
pub const SAMPLES: usize = 4096;

/// The envelope the path is set against.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Envelope {
    /// Fastest steady straight-line speed of the model with the thrust limits (m/s).
    pub max_steady_speed_m_s: f64,
    /// Fastest steady yaw rate (rad/s): at the worst sample's surge (pool), or on the
    /// spot (tank).
    pub max_steady_yaw_rate_rad_s: f64,
    /// The tracker's speed cap (m/s): max_surge (pool), max_speed (tank).
    pub tracker_max_speed_m_s: f64,
    /// The tracker's yaw-rate cap (rad/s).
    pub tracker_max_yaw_rate_rad_s: f64,
}

/// The sample of the path with the smallest capacity.
#[derive(Clone, Debug, serde::Serialize)]
pub struct WorstPoint {
    /// Its ω.
    pub omega: f64,
    /// f(ω) (m).
    pub position: [f64; 3],
    /// Speed the path asks for there (m/s), through the water (over ground without
    /// currents).
    pub speed_m_s: f64,
    /// Vertical part of it (m/s); 0 on planar paths.
    pub vertical_speed_m_s: f64,
    /// Yaw rate the path asks for there (rad/s).
    pub yaw_rate_rad_s: f64,
    /// Steady surge that speed takes (m/s): less than the speed by the sideslip (pool)
    /// or the vertical part (tank).
    pub surge_m_s: f64,
    /// Steady sideslip of the turn (rad; pool: atan2(v, u), tank: 0, sway is actuated).
    pub sideslip_rad: f64,
    /// Fastest steady turn the vessel holds at that surge (rad/s; pool only, and absent
    /// when the surge itself is beyond the thrust).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub available_yaw_rate_rad_s: Option<f64>,
    /// Thrusts that hold the demanded motion (N; pool: left, right).
    pub thrust_n: Vec<f64>,
    /// Largest fraction of a thrust limit they use.
    pub thrust_usage: f64,
    /// Largest factor on speed and yaw rate there within every limit.
    pub capacity: f64,
    /// What sets the capacity: "thrust", "tracker speed cap" or "tracker yaw-rate cap".
    pub limited_by: &'static str,
}

/// Holding station against the water at the path's samples (worlds with currents).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Hold {
    /// Largest water speed at a path sample (m/s).
    pub max_current_at_path_m_s: f64,
    /// Largest water speed anywhere in the pool or basin (m/s).
    pub max_current_m_s: f64,
    /// The sample where holding station takes the most thrust: its ω.
    pub omega: f64,
    /// f(ω) (m).
    pub position: [f64; 3],
    /// Water speed there (m/s).
    pub current_m_s: f64,
    /// Largest factor on that water speed the thrust still holds station against
    /// (< 1: the vehicle is carried away there, whatever the guidance does).
    pub capacity: f64,
}

/// The path against the vehicle (pool and tank worlds).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Feasibility {
    /// The vessel's or vehicle's name.
    pub vehicle: String,
    /// The target's rate ν (ω̇* = s ν).
    pub rate: f64,
    /// Path samples checked.
    pub samples: usize,
    /// Largest speed the path asks for (m/s).
    pub max_speed_m_s: f64,
    /// Largest |yaw rate| the path asks for (rad/s).
    pub max_yaw_rate_rad_s: f64,
    /// The envelope.
    pub envelope: Envelope,
    /// The worst sample.
    pub worst: WorstPoint,
    /// capacity − 1 at the worst sample: the fraction ν could grow (negative: shrink).
    pub margin: f64,
    /// Whether every sample is within the envelope (margin ≥ 0).
    pub feasible: bool,
    /// Smallest radius of curvature of the path (m; of its horizontal part in 3D);
    /// absent for a straight path.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_radius_m: Option<f64>,
    /// Half the hull's length (m).
    pub hull_half_length_m: f64,
    /// Tank vehicles: the tracker's caps set above the steady envelope, as warnings
    /// naming the vehicle file and field.
    #[serde(skip)]
    pub cap_warnings: Vec<String>,
    /// Holding station against the currents; absent without currents.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hold: Option<Hold>,
}

impl Feasibility {
    /// The warnings `check` prints: beyond the envelope, or tighter than the hull.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = self.cap_warnings.clone();
        let w = &self.worst;
        if !self.feasible {
            let why = match (w.limited_by, w.available_yaw_rate_rad_s) {
                ("thrust", Some(a)) => format!(
                    "{} turns at most {} rad/s at the surge {} m/s that speed takes (motors at {:.0} % of their limits for the demand)",
                    self.vehicle,
                    num4(a),
                    num4(w.surge_m_s),
                    100.0 * w.thrust_usage
                ),
                ("thrust", None) => format!(
                    "{} needs {:.0} % of its thrust limits to hold that motion",
                    self.vehicle,
                    100.0 * w.thrust_usage
                ),
                ("tracker speed cap", _) => format!(
                    "the tracker asks for at most {} m/s",
                    num4(self.envelope.tracker_max_speed_m_s)
                ),
                _ => format!(
                    "the tracker asks for at most {} rad/s",
                    num4(self.envelope.tracker_max_yaw_rate_rad_s)
                ),
            };
            out.push(format!(
                "the path asks for more than {} can give at ν = {}: at ω = {:.4} ({:.3}, {:.3}, {:.3}) it needs {} m/s turning at {} rad/s, and {why}; margin {:+.1} %, it fits up to ν ≈ {}",
                self.vehicle,
                self.rate,
                w.omega,
                w.position[0],
                w.position[1],
                w.position[2],
                num4(w.speed_m_s),
                num4(w.yaw_rate_rad_s),
                100.0 * self.margin,
                num4(self.rate * w.capacity)
            ));
        }
        if let Some(r) = self.min_radius_m.filter(|&r| r < self.hull_half_length_m) {
            out.push(format!(
                "the path's smallest radius of curvature {} m is below half the hull's length ({} m): the hull turns about a point inside itself and its ends sweep outside the path",
                num4(r),
                num4(self.hull_half_length_m)
            ));
        }
        let e = &self.envelope;
        if e.tracker_max_speed_m_s > 2.0 * e.max_steady_speed_m_s {
            out.push(format!(
                "the tracker's speed cap {} m/s is more than twice {}'s fastest steady speed {} m/s: the cap never acts, and the tracker saturates the thrusters instead",
                num4(e.tracker_max_speed_m_s),
                self.vehicle,
                num4(e.max_steady_speed_m_s)
            ));
        }
        if let Some(h) = &self.hold {
            if h.max_current_m_s >= self.envelope.max_steady_speed_m_s && h.capacity >= 1.0 {
                out.push(format!(
                    "the currents reach {} m/s in the water, at or above {}'s fastest steady speed {} m/s: a vehicle that leaves the path there is carried away",
                    num4(h.max_current_m_s),
                    self.vehicle,
                    num4(self.envelope.max_steady_speed_m_s)
                ));
            }
        }
        out
    }
}

impl std::fmt::Display for Feasibility {
    /// The lines of the `check` report ("implied" section).
    fn fmt(&self, o: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (w, e) = (&self.worst, &self.envelope);
        writeln!(
            o,
            "  feasibility at ν = {} ({}): path asks up to {} m/s and {} rad/s; steady envelope {} m/s straight, tracker caps {} m/s and {} rad/s",
            self.rate,
            self.vehicle,
            num4(self.max_speed_m_s),
            num4(self.max_yaw_rate_rad_s),
            num4(e.max_steady_speed_m_s),
            num4(e.tracker_max_speed_m_s),
            num4(e.tracker_max_yaw_rate_rad_s)
        )?;
        let avail = w
            .available_yaw_rate_rad_s
            .map(|a| format!(", vessel turns up to {} rad/s at that surge", num4(a)))
            .unwrap_or_default();
        writeln!(
            o,
            "  feasibility worst at ω = {:.4} ({:.3}, {:.3}, {:.3}): {} m/s at {} rad/s (surge {} m/s, sideslip {:.1}°){avail}; thrust {:.0} % of the limits; margin {:+.1} % ({}), {}",
            w.omega,
            w.position[0],
            w.position[1],
            w.position[2],
            num4(w.speed_m_s),
            num4(w.yaw_rate_rad_s),
            num4(w.surge_m_s),
            w.sideslip_rad.to_degrees(),
            100.0 * w.thrust_usage,
            100.0 * self.margin,
            w.limited_by,
            if self.feasible { "feasible" } else { "NOT feasible" }
        )?;
        if let Some(h) = &self.hold {
            writeln!(
                o,
                "  currents up to {} m/s at the path ({} m/s in the water), counted in the speeds above; station kept against {}× the water at worst (ω = {:.4}, {} m/s)",
                num4(h.max_current_at_path_m_s),
                num4(h.max_current_m_s),
                crate::error::fixed(h.capacity, 2),
                h.omega,
                num4(h.current_m_s)
            )?;
        }
        match self.min_radius_m {
            Some(r) => writeln!(
                o,
                "  smallest radius of curvature {} m (hull half-length {} m)",
                num4(r),
                num4(self.hull_half_length_m)
            ),
            None => writeln!(o, "  straight path"),
        }
    }
}

/// What the path asks for at one sample (on the path, ω̇ = ν in the direction of travel).
#[derive(Clone, Copy, Debug)]
struct Demand {
    omega: f64,
    position: [f64; 3],
    /// Horizontal speed (m/s), vertical speed (m/s), yaw rate (rad/s).
    horizontal: f64,
    vertical: f64,
    yaw_rate: f64,
    /// Curvature of the horizontal part (1/m).
    curvature: f64,
    /// The water's velocity at the sample, at the time that makes the demand worst.
    current: [f64; 3],
}

/// The world's currents (empty for single integrators), and whether they are a tank's.
fn currents_of(w: &World) -> (&[Current], bool) {
    (w.plant.currents(), matches!(w.plant, Plant::Tank(_)))
}

/// The times at which the water is sampled: 0 and each gust's two peaks.
fn water_times(currents: &[Current]) -> Vec<f64> {
    let mut t = vec![0.0];
    for c in currents {
        if let Current::Gust { w, phase, .. } = c {
            if *w > 0.0 {
                let h = std::f64::consts::FRAC_PI_2;
                t.push((h - phase).rem_euclid(std::f64::consts::TAU) / w);
                t.push((3.0 * h - phase).rem_euclid(std::f64::consts::TAU) / w);
            }
        }
    }
    t
}

/// The water's velocity at p and t (m/s; planar worlds: z component 0).
fn water(currents: &[Current], tank: bool, p: [f64; 3], t: f64) -> [f64; 3] {
    if tank {
        crate::vessel::current::sum_currents3(currents, p, t, [0.0; 3]).0
    } else {
        let v = crate::vessel::current::sum_currents(currents, [p[0], p[1]], t, [0.0; 2]).0;
        [v[0], v[1], 0.0]
    }
}

/// The samples of the path's demand at ω̇ = `rate` (signed: the direction of travel),
/// through the water: the worst over [`water_times`] of ν f′ − V.
fn demands(w: &World, rate: f64) -> Vec<Demand> {
    let (lo, hi) = w.path.period().map_or((-50.0, 50.0), |t| (0.0, t));
    let (currents, tank) = currents_of(w);
    let times = water_times(currents);
    (0..SAMPLES)
        .map(|k| {
            let omega = lo + (hi - lo) * k as f64 / SAMPLES as f64;
            let p = w.path.eval(omega);
            let h2 = p.df[0] * p.df[0] + p.df[1] * p.df[1];
            let cross = p.df[0] * p.ddf[1] - p.df[1] * p.ddf[0];
            let (yaw, curvature) = if h2 > 1e-24 {
                (cross / h2 * rate, cross.abs() / h2.powf(1.5))
            } else {
                (0.0, 0.0)
            };
            let mut d = Demand {
                omega,
                position: p.f,
                horizontal: h2.sqrt() * rate.abs(),
                vertical: p.df[2] * rate,
                yaw_rate: yaw,
                curvature,
                current: [0.0; 3],
            };
            if !currents.is_empty() {
                let ground = [p.df[0] * rate, p.df[1] * rate, p.df[2] * rate];
                let mut worst = -1.0;
                for &t in &times {
                    let v = water(currents, tank, p.f, t);
                    let rel = [ground[0] - v[0], ground[1] - v[1], ground[2] - v[2]];
                    let n = rel[0].hypot(rel[1]).hypot(rel[2]);
                    if n > worst {
                        worst = n;
                        d.horizontal = rel[0].hypot(rel[1]);
                        d.vertical = rel[2];
                        d.current = v;
                    }
                }
            }
            d
        })
        .collect()
}

/// Holding station against the water at each sample, by `capacity` of the water's
/// (horizontal, vertical) speed; None without currents.
fn hold(w: &World, samples: &[Demand], capacity: impl Fn(f64, f64) -> f64) -> Option<Hold> {
    if currents_of(w).0.is_empty() {
        return None;
    }
    let speed = |v: &[f64; 3]| v[0].hypot(v[1]).hypot(v[2]);
    let mut h = Hold {
        max_current_at_path_m_s: 0.0,
        max_current_m_s: 0.0,
        omega: samples[0].omega,
        position: samples[0].position,
        current_m_s: 0.0,
        capacity: f64::INFINITY,
    };
    for d in samples {
        let s = speed(&d.current);
        h.max_current_at_path_m_s = h.max_current_at_path_m_s.max(s);
        let c = if s > 0.0 {
            capacity(d.current[0].hypot(d.current[1]), d.current[2])
        } else {
            f64::INFINITY
        };
        if c < h.capacity {
            (h.omega, h.position, h.current_m_s, h.capacity) = (d.omega, d.position, s, c);
        }
    }
    h.max_current_m_s = match &w.plant {
        Plant::Tank(t) => {
            let (lo, hi) = (
                [0, 1, 2].map(|k| t.center[k] - 0.5 * t.size[k]),
                [0, 1, 2].map(|k| t.center[k] + 0.5 * t.size[k]),
            );
            t.currents.iter().map(|c| c.bound3(lo, hi)).sum()
        }
        Plant::Pool(p) => {
            let (lo, hi) = (
                [0, 1].map(|k| p.center[k] - 0.5 * p.size[k]),
                [0, 1].map(|k| p.center[k] + 0.5 * p.size[k]),
            );
            p.currents.iter().map(|c| c.bound(lo, hi)).sum()
        }
        Plant::SingleIntegrator => 0.0,
    };
    Some(h)
}

/// Capacity of one sample against the tracker's caps, and what sets it.
fn caps(speed: f64, yaw: f64, max_speed: f64, max_yaw: f64) -> (f64, &'static str) {
    let s = if speed > 0.0 { max_speed / speed } else { f64::INFINITY };
    let r = if yaw.abs() > 0.0 {
        max_yaw / yaw.abs()
    } else {
        f64::INFINITY
    };
    if s <= r {
        (s, "tracker speed cap")
    } else {
        (r, "tracker yaw-rate cap")
    }
}

/// The path against the world's vessel or vehicle; None for single integrators.
pub fn assess_feasibility(w: &World) -> Option<Feasibility> {
    let rate = w.direction;
    let samples = demands(w, rate);
    let kappa = samples.iter().map(|d| d.curvature).fold(0.0, f64::max);
    let min_radius = (kappa > 1e-12).then(|| 1.0 / kappa);
    let mut f = match &w.plant {
        Plant::SingleIntegrator => return None,
        Plant::Pool(pool) => {
            let mut f = pool_feasibility(&pool.vessel, &samples);
            // bow into the water: a straight run at the water's speed
            f.hold = hold(w, &samples, |h, _| pool.vessel.turn_capacity(h, 0.0));
            f
        }
        Plant::Tank(tank) => {
            let mut f = tank_feasibility(&tank.vehicle, &samples);
            f.hold = hold(w, &samples, |h, v| tank.vehicle.motion_capacity(h, v, 0.0));
            f
        }
    };
    f.rate = rate.abs();
    f.min_radius_m = min_radius;
    Some(f)
}

/// The worst of the samples by `capacity` (the first one on ties).
fn worst_of(samples: &[Demand], capacity: impl Fn(&Demand) -> (f64, &'static str)) -> (Demand, f64, &'static str) {
    let mut best = (samples[0], f64::INFINITY, "thrust");
    for d in samples {
        let (c, by) = capacity(d);
        if c < best.1 {
            best = (*d, c, by);
        }
    }
    best
}

/// A Feasibility with the fields both plants share.
fn summary(name: &str, samples: &[Demand], envelope: Envelope, worst: WorstPoint, half_length: f64) -> Feasibility {
    let speed = |d: &Demand| d.horizontal.hypot(d.vertical);
    Feasibility {
        vehicle: name.to_string(),
        rate: 0.0,
        samples: samples.len(),
        max_speed_m_s: samples.iter().map(speed).fold(0.0, f64::max),
        max_yaw_rate_rad_s: samples.iter().map(|d| d.yaw_rate.abs()).fold(0.0, f64::max),
        envelope,
        margin: worst.capacity - 1.0,
        feasible: worst.capacity >= 1.0,
        worst,
        min_radius_m: None,
        hull_half_length_m: half_length,
        cap_warnings: Vec::new(),
        hold: None,
    }
}

/// A pool vessel: the steady turn (with its sideslip) at each sample.
fn pool_feasibility(v: &crate::vessel::Vessel, samples: &[Demand]) -> Feasibility {
    let g = &v.file.tracker;
    let capacity = |d: &Demand| {
        let thrust = v.turn_capacity(d.horizontal, d.yaw_rate);
        let (cap, by) = caps(d.horizontal, d.yaw_rate, g.max_surge, g.max_yaw_rate);
        if thrust <= cap {
            (thrust, "thrust")
        } else {
            (cap, by)
        }
    };
    let (d, c, by) = worst_of(samples, capacity);
    let u = v.surge_at_speed(d.horizontal, d.yaw_rate);
    let turn = v.steady_turn(u, d.yaw_rate);
    let available = v.max_turn_rate(u).map(|t| t.yaw_rate);
    let worst = WorstPoint {
        omega: d.omega,
        position: d.position,
        speed_m_s: d.horizontal,
        vertical_speed_m_s: 0.0,
        yaw_rate_rad_s: d.yaw_rate,
        surge_m_s: u,
        sideslip_rad: turn.sideslip(),
        available_yaw_rate_rad_s: available,
        thrust_n: turn.thrust.to_vec(),
        thrust_usage: v.thrust_usage(&turn),
        capacity: c,
        limited_by: by,
    };
    let envelope = Envelope {
        max_steady_speed_m_s: v.max_steady_surge(),
        max_steady_yaw_rate_rad_s: available.unwrap_or(0.0),
        tracker_max_speed_m_s: g.max_surge,
        tracker_max_yaw_rate_rad_s: g.max_yaw_rate,
    };
    let (lo, hi) = v.extent();
    summary(&v.file.name, samples, envelope, worst, hi[0].max(-lo[0]))
}

/// A tank vehicle: the steady wrench of surge, heave and yaw rate at each sample.
fn tank_feasibility(v: &crate::vessel::Vehicle, samples: &[Demand]) -> Feasibility {
    let g = &v.file.tracker;
    let capacity = |d: &Demand| {
        let thrust = v.motion_capacity(d.horizontal, d.vertical, d.yaw_rate);
        let (cap, by) = caps(d.horizontal.hypot(d.vertical), d.yaw_rate, g.max_speed, g.max_yaw_rate);
        if thrust <= cap {
            (thrust, "thrust")
        } else {
            (cap, by)
        }
    };
    let (d, c, by) = worst_of(samples, capacity);
    let m = v.steady_motion(d.horizontal, d.vertical, d.yaw_rate);
    let worst = WorstPoint {
        omega: d.omega,
        position: d.position,
        speed_m_s: d.horizontal.hypot(d.vertical),
        vertical_speed_m_s: d.vertical,
        yaw_rate_rad_s: d.yaw_rate,
        surge_m_s: d.horizontal,
        sideslip_rad: 0.0,
        available_yaw_rate_rad_s: None,
        thrust_n: m.thrust,
        thrust_usage: m.usage,
        capacity: c,
        limited_by: by,
    };
    let envelope = Envelope {
        max_steady_speed_m_s: v.max_steady_surge(),
        max_steady_yaw_rate_rad_s: v.max_steady_yaw_rate(),
        tracker_max_speed_m_s: g.max_speed,
        tracker_max_yaw_rate_rad_s: g.max_yaw_rate,
    };
    let mut f = summary(&v.file.name, samples, envelope, worst, 0.5 * v.file.hull[0]);
    f.cap_warnings = tank_cap_warnings(v, &f.envelope);
    f
}

/// A tank vehicle's tracker caps against its steady envelope: a cap above what the
/// thrusters hold level in still water asks for a motion the vehicle cannot keep, so
/// the allocation saturates and the lowest priorities (surge and sway, then yaw) give.
fn tank_cap_warnings(v: &crate::vessel::Vehicle, e: &Envelope) -> Vec<String> {
    let mut out = Vec::new();
    let file = v.source.display();
    if e.tracker_max_speed_m_s > e.max_steady_speed_m_s {
        out.push(format!(
            "{file}: tracker.max_speed = {} m/s is above the fastest steady speed the thrusters hold, {} m/s (level, still water): the tracker asks for more than {} can give and saturates; at most {} m/s, less the currents' speed (the run caps it there)",
            num4(e.tracker_max_speed_m_s),
            num4(e.max_steady_speed_m_s),
            v.file.name,
            num4(e.max_steady_speed_m_s)
        ));
    }
    if e.tracker_max_yaw_rate_rad_s > e.max_steady_yaw_rate_rad_s {
        out.push(format!(
            "{file}: tracker.max_yaw_rate = {} rad/s is above the fastest steady yaw rate the thrusters hold, {} rad/s (on the spot, holding depth): the tracker asks for more than {} can give and saturates; at most {} rad/s (the run caps it there)",
            num4(e.tracker_max_yaw_rate_rad_s),
            num4(e.max_steady_yaw_rate_rad_s),
            v.file.name,
            num4(e.max_steady_yaw_rate_rad_s)
        ));
    }
    out
}
