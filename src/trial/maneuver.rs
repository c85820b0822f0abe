//! The manoeuvres, adapted to twin propellers: the common thrust T_c of the two motors
//! plays the engine order, the differential Δ = T_R − T_L the rudder (τ₂ = Δ b; Δ > 0
//! turns to port, counter-clockwise). What each one commands, step by step
//! ([`Driver::command`]), and the defaults and ranges of its parameters
//! ([`TrialSpec::resolve`]).

use crate::error::{num, Bound, Error, Result};
use crate::vessel::Vessel;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The manoeuvres of `platoon trial --maneuver KIND`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ManeuverKind {
    /// Approach straight, then hold a differential: advance, transfer, tactical and
    /// steady diameter, steady speed and yaw rate.
    TurningCircle,
    /// Differential switched at ±ψ thresholds of heading change: overshoots, period.
    Zigzag,
    /// Dieudonné spiral: differential stepped from +Δ to −Δ and back; steady yaw rates.
    Spiral,
    /// Bech reverse spiral: yaw rate commanded by the tracker, differential measured.
    ReverseSpiral,
    /// From rest, both motors ahead: time and distance to 50 % and 90 % of the final speed.
    Acceleration,
    /// From the steady approach, both motors to the stop thrust: time and distance to stop.
    Stopping,
    /// Motors off after a kick in surge, sway, then yaw: time constants of the decays.
    FreeDecay,
    /// Seeded random thrusts on both motors: rich excitation for `platoon identify`.
    Excitation,
}

impl ManeuverKind {
    /// Every manoeuvre, in the order of the docs.
    pub const ALL: [ManeuverKind; 8] = [
        ManeuverKind::TurningCircle,
        ManeuverKind::Zigzag,
        ManeuverKind::Spiral,
        ManeuverKind::ReverseSpiral,
        ManeuverKind::Acceleration,
        ManeuverKind::Stopping,
        ManeuverKind::FreeDecay,
        ManeuverKind::Excitation,
    ];

    /// The command-line name (`turning-circle`, …).
    pub fn name(self) -> &'static str {
        match self {
            ManeuverKind::TurningCircle => "turning-circle",
            ManeuverKind::Zigzag => "zigzag",
            ManeuverKind::Spiral => "spiral",
            ManeuverKind::ReverseSpiral => "reverse-spiral",
            ManeuverKind::Acceleration => "acceleration",
            ManeuverKind::Stopping => "stopping",
            ManeuverKind::FreeDecay => "free-decay",
            ManeuverKind::Excitation => "excitation",
        }
    }
}

impl std::str::FromStr for ManeuverKind {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let k = s.trim().to_ascii_lowercase().replace('_', "-");
        let alias = match k.as_str() {
            "zig-zag" => "zigzag",
            "prbs" => "excitation",
            "turning" | "turn" => "turning-circle",
            other => other,
        };
        ManeuverKind::ALL
            .into_iter()
            .find(|m| m.name() == alias)
            .ok_or_else(|| {
                let names: Vec<&str> = ManeuverKind::ALL.iter().map(|m| m.name()).collect();
                format!("`{s}` is not a manoeuvre; one of {} (or prbs)", names.join(", "))
            })
    }
}

/// Smallest |Δ| of a turn, as a fraction of the largest the motors allow about the
/// common thrust (the steady turn's diameter grows as 1/Δ).
pub const MIN_DIFFERENTIAL: f64 = 1e-3;

/// Ranges of the numeric options of `platoon trial` and `platoon identify`.
pub mod trial_bounds {
    use crate::error::Bound;
    /// Simulated duration (s).
    pub const DURATION: Bound = Bound::closed(
        1.0,
        600.0,
        "duration",
        "s; at least 1 s (20 rows at the slowest rate) so every metric has samples, at most 10 min so the log stays below 600,000 rows",
    );
    /// Physics (and log) rate (Hz).
    pub const PHYSICS_HZ: Bound = Bound::closed(
        20.0,
        1000.0,
        "physics_hz",
        "Hz; the motor lag and tracker need ≥ 20 Hz, and the log stays bounded",
    );
    /// Zig-zag heading threshold (degrees).
    pub const ANGLE: Bound = Bound::above(
        0.0,
        90.0,
        "angle",
        "degrees of heading change at which the differential switches",
    );
    /// Hold of each spiral level (s).
    pub const HOLD: Bound = Bound::closed(
        0.5,
        60.0,
        "hold",
        "s per spiral level; long enough to settle, short enough to bound the run",
    );
    /// Straight approach before the manoeuvre (s).
    pub const APPROACH: Bound = Bound::closed(
        0.0,
        60.0,
        "approach",
        "s of straight running at the steady approach speed",
    );
    /// A uniform current's component (m/s).
    pub const CURRENT: Bound = Bound::sym(
        10.0,
        "v",
        "m/s; pool and lab currents are below 1 m/s, and f32 positions keep mm resolution over the trial's drift",
    );
    /// Motion-capture position noise σ (m).
    pub const POSITION_NOISE: Bound = Bound::closed(0.0, 1.0, "σ_p", "m, standard deviation of the logged x and y");
    /// Motion-capture heading noise σ (rad).
    pub const HEADING_NOISE: Bound = Bound::closed(0.0, 1.0, "σ_ψ", "rad, standard deviation of the logged heading");
    /// Width of the identification's velocity window (s).
    pub const SMOOTH: Bound = Bound::closed(
        0.005,
        2.0,
        "smooth",
        "s, the window of the velocity fit: wider smooths away the dynamics",
    );
    /// Width of the identification's equation kernel (s).
    pub const WINDOW: Bound = Bound::closed(
        0.05,
        20.0,
        "window",
        "s, the span of the equation filter: wider passes only the slowest dynamics",
    );
    /// Farthest distance from the start a trial may reach (m).
    pub const MAX_DISTANCE_M: f64 = 1e4;
}

/// What `platoon trial` was asked for; `None` takes the manoeuvre's default
/// ([`TrialSpec::resolve`]).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct TrialSpec {
    /// The manoeuvre.
    pub maneuver: ManeuverKind,
    /// Simulated time (s), [`trial_bounds::DURATION`].
    pub duration_s: Option<f64>,
    /// Common thrust per motor (N) of the approach, or of the acceleration; within the
    /// motor limits.
    pub thrust: Option<f64>,
    /// Differential T_R − T_L (N), |Δ| with both motors within their limits.
    pub differential: Option<f64>,
    /// Zig-zag threshold (degrees), [`trial_bounds::ANGLE`].
    pub angle_deg: Option<f64>,
    /// Thrust per motor after the stopping order (N), within the motor limits.
    pub stop_thrust: Option<f64>,
    /// Hold of each spiral level (s), [`trial_bounds::HOLD`]; default 10 s.
    pub hold_s: Option<f64>,
    /// Straight approach (s), [`trial_bounds::APPROACH`]; default 2 s.
    pub approach_s: Option<f64>,
    /// Uniform current (m/s), each component [`trial_bounds::CURRENT`].
    pub current: [f64; 2],
    /// Motion-capture noise σ on the logged x, y (m), [`trial_bounds::POSITION_NOISE`].
    pub position_noise_m: f64,
    /// Motion-capture noise σ on the logged heading (rad), [`trial_bounds::HEADING_NOISE`].
    pub heading_noise_rad: f64,
    /// Seed of the excitation and of the noise.
    pub seed: u64,
    /// Physics and log rate (Hz), [`trial_bounds::PHYSICS_HZ`].
    pub physics_hz: f64,
}

impl TrialSpec {
    /// A spec with every default: no current, no noise, seed 1, 200 Hz.
    pub fn new(maneuver: ManeuverKind) -> TrialSpec {
        TrialSpec {
            maneuver,
            duration_s: None,
            thrust: None,
            differential: None,
            angle_deg: None,
            stop_thrust: None,
            hold_s: None,
            approach_s: None,
            current: [0.0; 2],
            position_noise_m: 0.0,
            heading_noise_rad: 0.0,
            seed: 1,
            physics_hz: 200.0,
        }
    }
}

/// The parameters a trial ran with, every default resolved (written to trial.json).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Parameters {
    /// Simulated time (s).
    pub duration_s: f64,
    /// Physics step rate, and the log's sample rate (Hz).
    pub physics_hz: f64,
    /// Straight approach before the order (s); 0 for manoeuvres from rest.
    pub approach_s: f64,
    /// Common thrust per motor (N).
    pub thrust_n: f64,
    /// Differential T_R − T_L (N) of the turn, zig-zag and spiral (largest level).
    pub differential_n: f64,
    /// Zig-zag threshold (degrees).
    pub angle_deg: f64,
    /// Thrust per motor after the stopping order (N).
    pub stop_thrust_n: f64,
    /// Hold of each spiral level (s).
    pub hold_s: f64,
    /// Spiral levels (N of differential) or reverse-spiral yaw rates (rad/s).
    pub levels: Vec<f64>,
    /// Free decay: initial surge (m/s), sway (m/s) and yaw rate (rad/s) of the kicks.
    pub kicks: [f64; 3],
    /// Uniform current (m/s).
    pub current: [f64; 2],
    /// Motion-capture σ on x, y (m).
    pub position_noise_m: f64,
    /// Motion-capture σ on the heading (rad).
    pub heading_noise_rad: f64,
    /// Seed.
    pub seed: u64,
}

/// Levels of a spiral: from +a to −a in `n` steps and back.
fn spiral_levels(a: f64, n: usize) -> Vec<f64> {
    // (n − 2k)/n: the middle level is exactly zero
    let level = |k: usize| a * (n as f64 - 2.0 * k as f64) / n as f64;
    (0..=n).chain((0..n).rev()).map(level).collect()
}

/// Steps from +a to −a of a spiral (17 levels in all).
const SPIRAL_STEPS: usize = 8;

fn arg(spec_path: &Path, flag: &str, x: f64, b: &Bound) -> Result<f64> {
    b.check(spec_path, flag, x)
}

impl TrialSpec {
    /// Every parameter, defaults taken from the vessel (its motor limits and model), each
    /// checked against its range; errors name the vessel file and the flag.
    pub fn resolve(&self, vessel: &Vessel) -> Result<Parameters> {
        let p = vessel.source.as_path();
        self.only_flags_that_apply(p)?;
        let physics_hz = arg(p, "--physics-hz", self.physics_hz, &trial_bounds::PHYSICS_HZ)?;
        for (k, c) in self.current.iter().enumerate() {
            arg(p, &format!("--current[{k}]"), *c, &trial_bounds::CURRENT)?;
        }
        arg(p, "--noise[0]", self.position_noise_m, &trial_bounds::POSITION_NOISE)?;
        arg(p, "--noise[1]", self.heading_noise_rad, &trial_bounds::HEADING_NOISE)?;
        let (thrust, differential, dmax, stop_thrust) = self.thrusts(vessel)?;
        let angle_deg = arg(p, "--angle", self.angle_deg.unwrap_or(20.0), &trial_bounds::ANGLE)?;
        let approach_default = match self.maneuver {
            ManeuverKind::Acceleration | ManeuverKind::FreeDecay | ManeuverKind::Excitation => 0.0,
            _ => 2.0,
        };
        let approach_s = arg(
            p,
            "--approach",
            self.approach_s.unwrap_or(approach_default),
            &trial_bounds::APPROACH,
        )?;
        let levels = self.levels(vessel, differential, dmax);
        let (duration_s, hold_s) = self.times(p, approach_s, levels.len())?;
        Ok(Parameters {
            duration_s,
            physics_hz,
            approach_s,
            thrust_n: thrust,
            differential_n: differential,
            angle_deg,
            stop_thrust_n: stop_thrust,
            hold_s,
            levels,
            kicks: kicks(vessel, thrust, dmax),
            current: self.current,
            position_noise_m: self.position_noise_m,
            heading_noise_rad: self.heading_noise_rad,
            seed: self.seed,
        })
    }

    /// A flag given for a manoeuvre that does not use it is refused by name (silently
    /// ignoring it would report a trial the user did not ask for).
    fn only_flags_that_apply(&self, p: &Path) -> Result<()> {
        use ManeuverKind::*;
        let flags: [(&str, bool, &[ManeuverKind], &str); 6] = [
            (
                "--thrust",
                self.thrust.is_some(),
                &[
                    TurningCircle,
                    Zigzag,
                    Spiral,
                    ReverseSpiral,
                    Acceleration,
                    Stopping,
                    FreeDecay,
                ],
                "the common thrust of the approach or run",
            ),
            (
                "--differential",
                self.differential.is_some(),
                &[TurningCircle, Zigzag, Spiral],
                "the rudder of a turn",
            ),
            (
                "--angle",
                self.angle_deg.is_some(),
                &[Zigzag],
                "the zig-zag's heading threshold",
            ),
            (
                "--stop-thrust",
                self.stop_thrust.is_some(),
                &[Stopping],
                "the thrust after the stopping order",
            ),
            (
                "--hold",
                self.hold_s.is_some(),
                &[Spiral, ReverseSpiral],
                "the hold of each spiral level",
            ),
            (
                "--approach",
                self.approach_s.is_some(),
                &[TurningCircle, Zigzag, Spiral, ReverseSpiral, Stopping],
                "the straight run before the order",
            ),
        ];
        for (flag, given, kinds, what) in flags {
            if given && !kinds.contains(&self.maneuver) {
                return Err(Error::invalid(
                    p,
                    flag,
                    format!(
                        "does not apply to --maneuver {} ({flag} sets {what}; it applies to {})",
                        self.maneuver.name(),
                        kinds.iter().map(|k| k.name()).collect::<Vec<_>>().join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// (common thrust, differential, largest differential about it, stop thrust), each
    /// within the motor limits.
    fn thrusts(&self, vessel: &Vessel) -> Result<(f64, f64, f64, f64)> {
        let p = vessel.source.as_path();
        let th = &vessel.file.thrusters;
        let (lo, hi) = (th.min_thrust, th.max_thrust);
        let motor = Bound::closed(
            lo,
            hi,
            "T",
            "N per motor, within the vessel's min_thrust and max_thrust",
        );
        let default_thrust = match self.maneuver {
            ManeuverKind::Acceleration | ManeuverKind::Stopping => hi,
            _ => (0.5 * hi).clamp(lo, hi),
        };
        let thrust = arg(p, "--thrust", self.thrust.unwrap_or(default_thrust), &motor)?;
        // the largest differential that keeps both motors within limits about `thrust`
        let dmax = 2.0 * (hi - thrust).min(thrust - lo);
        let differential = match self.differential {
            Some(d) => arg(
                p,
                "--differential",
                d,
                // + 0.0: a zero bracket prints as 0, not −0
                &Bound::closed(
                    -dmax + 0.0,
                    dmax,
                    "Δ",
                    "N, T_R − T_L with both motors within their limits about --thrust",
                ),
            )?,
            None => dmax,
        };
        let turns = matches!(
            self.maneuver,
            ManeuverKind::TurningCircle | ManeuverKind::Zigzag | ManeuverKind::Spiral
        );
        if differential == 0.0 && turns {
            let why = if dmax == 0.0 {
                "both motors on a limit leave none".to_string()
            } else {
                format!("give one within ±{} N", num(dmax))
            };
            return Err(Error::invalid(
                p,
                "--differential",
                format!(
                    "0 at --thrust {}: this manoeuvre needs a differential ({why})",
                    num(thrust)
                ),
            ));
        }
        if turns && differential.abs() < MIN_DIFFERENTIAL * dmax {
            return Err(Error::invalid(
                p,
                "--differential",
                format!(
                    "{} N is below {} of the largest ±{} N: the turn would be over a thousand times wider than at full differential and its metrics unbounded; give |Δ| ≥ {} N",
                    num(differential),
                    num(MIN_DIFFERENTIAL),
                    num(dmax),
                    num(MIN_DIFFERENTIAL * dmax)
                ),
            ));
        }
        let stop_thrust = arg(p, "--stop-thrust", self.stop_thrust.unwrap_or(lo), &motor)?;
        Ok((thrust, differential, dmax, stop_thrust))
    }

    /// (duration, hold of a spiral level): a spiral's duration is the approach and its
    /// levels; a given duration wins over a given hold.
    fn times(&self, p: &Path, approach_s: f64, levels: usize) -> Result<(f64, f64)> {
        let kind = self.maneuver;
        // ten times the slowest time constant of the default vessel's turning surge (1 s)
        let hold_default = 10.0;
        let n_levels = levels.max(1) as f64;
        let spiral = matches!(kind, ManeuverKind::Spiral | ManeuverKind::ReverseSpiral);
        let duration_default = match kind {
            ManeuverKind::TurningCircle | ManeuverKind::Excitation => 60.0,
            ManeuverKind::Zigzag => 40.0,
            ManeuverKind::Spiral | ManeuverKind::ReverseSpiral => {
                approach_s + n_levels * self.hold_s.unwrap_or(hold_default)
            }
            ManeuverKind::Acceleration => 20.0,
            ManeuverKind::Stopping => approach_s + 20.0,
            ManeuverKind::FreeDecay => 30.0,
        };
        let duration_s = arg(
            p,
            "--duration",
            self.duration_s.unwrap_or(duration_default),
            &trial_bounds::DURATION,
        )?;
        if duration_s <= approach_s && kind != ManeuverKind::Acceleration {
            return Err(Error::invalid(
                p,
                "--duration",
                format!(
                    "{} s leaves no time after the {} s approach",
                    num(duration_s),
                    num(approach_s)
                ),
            ));
        }
        let hold = if spiral {
            (duration_s - approach_s) / n_levels
        } else {
            self.hold_s.unwrap_or(hold_default)
        };
        Ok((duration_s, arg(p, "--hold", hold, &trial_bounds::HOLD)?))
    }

    /// Spiral differentials, or reverse-spiral yaw rates (80 % of the smaller of the
    /// tracker's cap and the steady rate at full differential).
    fn levels(&self, vessel: &Vessel, differential: f64, dmax: f64) -> Vec<f64> {
        match self.maneuver {
            ManeuverKind::Spiral => spiral_levels(differential.abs(), SPIRAL_STEPS),
            ManeuverKind::ReverseSpiral => {
                let r_full = steady_yaw_rate(vessel, dmax);
                let r = 0.8 * r_full.min(vessel.file.tracker.max_yaw_rate);
                spiral_levels(r, SPIRAL_STEPS)
            }
            _ => Vec::new(),
        }
    }
}

/// Steady yaw rate of the model at differential Δ: r = −l₅ Δ b / l₄ (rad/s).
fn steady_yaw_rate(vessel: &Vessel, diff: f64) -> f64 {
    let l = vessel.model();
    -l.l5 * diff * vessel.file.thrusters.lateral_offset / l.l4
}

/// Steady straight surge of the model at common thrust T per motor: u = −2 T l₃ / l₁.
pub(crate) fn steady_surge(vessel: &Vessel, thrust: f64) -> f64 {
    let l = vessel.model();
    -2.0 * thrust * l.l3 / l.l1
}

/// Free-decay kicks: the steady surge at the approach thrust, half of it in sway, and
/// the steady yaw rate at full differential (capped by the tracker's r_max).
fn kicks(vessel: &Vessel, thrust: f64, dmax: f64) -> [f64; 3] {
    let u = steady_surge(vessel, thrust.max(0.5 * vessel.file.thrusters.max_thrust));
    let r = steady_yaw_rate(vessel, dmax).min(vessel.file.tracker.max_yaw_rate);
    [u, 0.5 * u, r]
}

/// What the driver does at a step: motor commands, and optionally new body velocities
/// (u, v, r) through the water to start a decay.
pub(crate) struct Action {
    pub cmd: [f64; 2],
    pub kick: Option<[f64; 3]>,
}

/// The manoeuvre's program, step by step; it records the instants its metrics need.
pub(crate) struct Driver {
    kind: ManeuverKind,
    p: Parameters,
    /// Zig-zag: sign of the differential now.
    sign: f64,
    /// Zig-zag: times of the switches; free decay: phase starts; excitation: level changes.
    pub events: Vec<f64>,
    rng: rand_chacha::ChaCha8Rng,
    next_change: f64,
    held: [f64; 2],
    /// Heading at the order (rad, unwrapped).
    pub psi0: f64,
    /// Index of the next free-decay phase.
    phase: usize,
}

impl Driver {
    pub(crate) fn new(kind: ManeuverKind, p: &Parameters) -> Driver {
        Driver {
            kind,
            p: p.clone(),
            sign: 1.0,
            events: Vec::new(),
            rng: rand_chacha::ChaCha8Rng::seed_from_u64(p.seed ^ 0x7472_6961_6c00_0001),
            next_change: 0.0,
            held: [0.0; 2],
            psi0: f64::NAN,
            phase: 0,
        }
    }

    /// Initial body velocities (u, v, r) and motor thrusts: the steady approach, or rest.
    pub(crate) fn initial(&self, vessel: &Vessel) -> ([f64; 3], [f64; 2]) {
        match self.kind {
            ManeuverKind::Acceleration | ManeuverKind::FreeDecay | ManeuverKind::Excitation => ([0.0; 3], [0.0; 2]),
            _ => {
                let c = self.p.thrust_n;
                ([steady_surge(vessel, c), 0.0, 0.0], [c, c])
            }
        }
    }

    /// Both motors at c ± Δ/2.
    fn split(c: f64, d: f64) -> [f64; 2] {
        [c - 0.5 * d, c + 0.5 * d]
    }

    /// The command at time t, given the heading ψ (unwrapped) and the true yaw rate r.
    pub(crate) fn command(&mut self, vessel: &Vessel, t: f64, psi: f64, r: f64) -> Action {
        let p = &self.p;
        let (c, d) = (p.thrust_n, p.differential_n);
        let te = p.approach_s;
        let before = t < te - 1e-12;
        if !before && self.psi0.is_nan() {
            self.psi0 = psi;
        }
        let cmd = match self.kind {
            ManeuverKind::TurningCircle => {
                if before {
                    [c, c]
                } else {
                    Self::split(c, d)
                }
            }
            ManeuverKind::Zigzag => self.zigzag(t, psi, before),
            ManeuverKind::Spiral => {
                let k = if before {
                    0
                } else {
                    level_index(t - te, p.hold_s, p.levels.len())
                };
                if before {
                    [c, c]
                } else {
                    Self::split(c, p.levels[k])
                }
            }
            ManeuverKind::ReverseSpiral => {
                if before {
                    [c, c]
                } else {
                    let k = level_index(t - te, p.hold_s, p.levels.len());
                    let rd = p.levels[k];
                    reverse_spiral_command(vessel, c, rd, r)
                }
            }
            ManeuverKind::Acceleration => [c, c],
            ManeuverKind::Stopping => {
                if before {
                    [c, c]
                } else {
                    [p.stop_thrust_n; 2]
                }
            }
            ManeuverKind::FreeDecay => return self.free_decay(t),
            ManeuverKind::Excitation => self.excitation(vessel, t),
        };
        Action { cmd, kick: None }
    }

    /// Zig-zag: +Δ until the heading has changed by +α, then −Δ until −α, and so on.
    fn zigzag(&mut self, t: f64, psi: f64, before: bool) -> [f64; 2] {
        let (c, d) = (self.p.thrust_n, self.p.differential_n);
        if before {
            return [c, c];
        }
        let a = self.p.angle_deg.to_radians();
        // heading change in the direction of the first turn
        let change = (psi - self.psi0) * d.signum();
        if (self.sign > 0.0 && change >= a) || (self.sign < 0.0 && change <= -a) {
            self.sign = -self.sign;
            self.events.push(t);
        }
        Self::split(c, self.sign * d)
    }

    /// Free decay: motors off; at the start of each third of the run, a kick in surge,
    /// then in sway, then in yaw.
    fn free_decay(&mut self, t: f64) -> Action {
        let third = self.p.duration_s / 3.0;
        let mut kick = None;
        if self.phase < 3 && t >= self.phase as f64 * third - 1e-12 {
            let k = self.p.kicks;
            kick = Some(match self.phase {
                0 => [k[0], 0.0, 0.0],
                1 => [0.0, k[1], 0.0],
                _ => [0.0, 0.0, k[2]],
            });
            self.events.push(t);
            self.phase += 1;
        }
        Action { cmd: [0.0; 2], kick }
    }

    /// Excitation: each motor at a level drawn uniformly in [max(T_min, 0), T_max], held
    /// for a time drawn uniformly in [0.2, 1.2] s (a random multi-level sequence: broad
    /// spectrum, surge and turning at once, so every term of the model is excited).
    fn excitation(&mut self, vessel: &Vessel, t: f64) -> [f64; 2] {
        if t >= self.next_change - 1e-12 {
            let th = &vessel.file.thrusters;
            let lo = th.min_thrust.max(0.0).min(th.max_thrust);
            let hi = th.max_thrust;
            self.held = [self.rng.random_range(lo..=hi), self.rng.random_range(lo..=hi)];
            self.next_change = t + self.rng.random_range(0.2..=1.2);
            self.events.push(t);
        }
        self.held
    }
}

/// Index of the spiral level at time `s` after the order.
pub(crate) fn level_index(s: f64, hold: f64, n: usize) -> usize {
    ((s / hold).floor().max(0.0) as usize).min(n.saturating_sub(1))
}

/// Reverse spiral: the tracker's yaw-rate law τ₂ = (−λ_r (r − r_d) − l₄ r)/l₅ turned
/// into a differential about the common thrust c, within the motor limits.
fn reverse_spiral_command(vessel: &Vessel, c: f64, rd: f64, r: f64) -> [f64; 2] {
    let l = vessel.model();
    let g = &vessel.file.tracker;
    let th = &vessel.file.thrusters;
    let tau2 = (-g.yaw_rate_rate * (r - rd) - l.l4 * r) / l.l5;
    let dmax = 2.0 * (th.max_thrust - c).min(c - th.min_thrust);
    let d = (tau2 / th.lateral_offset).clamp(-dmax, dmax);
    Driver::split(c, d)
}
