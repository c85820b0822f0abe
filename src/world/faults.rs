//! Faults of a pool world drawn from its seed: impulsive pushes (a force pulse on a
//! random vessel at a random time, in a random direction) and a motor fault (one motor
//! of one vessel with its thrust limits scaled), as the world file writes them and as
//! the run applies them. Motion-capture dropouts and latency jitter are drawn during
//! the run (`sim::pool`); turbulence is a current (`vessel::current`).
//!
//! Not covered: applying them (`sim::pool`, `engine::PoolPhysics::set_push`).

use crate::error::{num, Error, Result};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Most pushes of a world.
pub const MAX_PUSHES: usize = 1000;
/// Largest push force (N): 100× a pool vessel's thrust.
pub const MAX_PUSH_FORCE_N: f64 = 1000.0;
/// Longest push (s).
pub const MAX_PUSH_DURATION_S: f64 = 10.0;

/// `count` pushes, each of `force_n` N for `duration_s` s on a vessel drawn uniformly,
/// starting at a time uniform in [start_s, end_s] (default the whole run), in a
/// direction uniform in [0, 2π).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Pushes")]
pub struct PushSpec {
    /// Number of pushes, 1 ≤ count ≤ 1000. Default 1.
    #[serde(default = "one")]
    pub count: usize,
    /// Force (N), 0 ≤ F ≤ 1000. Required.
    pub force_n: f64,
    /// Duration of each (s), 0 < d ≤ 10. Default 0.5.
    #[serde(default = "half")]
    pub duration_s: f64,
    /// Earliest start (s), default 0; ≥ 0.
    #[serde(default)]
    pub start_s: f64,
    /// Latest start (s), default t_end; start_s ≤ end_s ≤ t_end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_s: Option<f64>,
}

fn one() -> usize {
    1
}
fn half() -> f64 {
    0.5
}

/// One motor of one vessel whose thrust limits are scaled by `scale` from `t_s` on:
/// the vessel and the motor are drawn from the seed unless given.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "MotorFault")]
pub struct MotorFaultSpec {
    /// Factor on the motor's min and max thrust, 0 ≤ scale ≤ 1 (0: dead). Required.
    pub scale: f64,
    /// Onset (s), default 0; 0 ≤ t_s ≤ t_end.
    #[serde(default)]
    pub t_s: f64,
    /// 1-based vessel id; default drawn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vessel: Option<usize>,
    /// 0 left, 1 right; default drawn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor: Option<usize>,
}

/// A resolved push: vessel index, [t0, t1) (s), world-frame force (N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push {
    /// 0-based vessel.
    pub vessel: usize,
    /// Start (s).
    pub t0: f64,
    /// End (s).
    pub t1: f64,
    /// Force (N), world frame.
    pub force: [f64; 2],
}

/// A resolved motor fault.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorFault {
    /// 0-based vessel.
    pub vessel: usize,
    /// 0 left, 1 right.
    pub motor: usize,
    /// Factor on its thrust limits.
    pub scale: f64,
    /// Onset (s).
    pub t0: f64,
}

/// The pushes and motor fault of a pool of `n` vessels over [0, t_end], drawn from
/// `seed`; errors name `world`'s field.
pub fn resolve(
    pushes: Option<&PushSpec>,
    fault: Option<&MotorFaultSpec>,
    n: usize,
    seed: u64,
    t_end: f64,
    world: &Path,
) -> Result<(Vec<Push>, Option<MotorFault>)> {
    let bad = |f: &str, m: String| Error::invalid(world, super::fields::POOL.field(f), m);
    let range = |f: &str, x: f64, lo: f64, hi: f64, open_lo: bool, unit: &str| -> Result<f64> {
        let ok = x.is_finite() && x <= hi && if open_lo { x > lo } else { x >= lo };
        if ok {
            Ok(x)
        } else {
            Err(bad(
                f,
                format!(
                    "{} is outside the allowed {}{}, {}]{unit}",
                    num(x),
                    if open_lo { "(" } else { "[" },
                    num(lo),
                    num(hi)
                ),
            ))
        }
    };
    let mut out = Vec::new();
    if let Some(p) = pushes {
        if !(1..=MAX_PUSHES).contains(&p.count) {
            return Err(bad(
                "pushes.count",
                format!("{} is outside the allowed [1, {MAX_PUSHES}]", p.count),
            ));
        }
        let f = range("pushes.force_n", p.force_n, 0.0, MAX_PUSH_FORCE_N, false, " N")?;
        let d = range("pushes.duration_s", p.duration_s, 0.0, MAX_PUSH_DURATION_S, true, " s")?;
        let s0 = range("pushes.start_s", p.start_s, 0.0, t_end, false, " s (0 to t_end)")?;
        let s1 = range(
            "pushes.end_s",
            p.end_s.unwrap_or(t_end),
            s0,
            t_end,
            false,
            " s (start_s to t_end)",
        )?;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x7075_7368_0000_0001);
        for _ in 0..p.count {
            let vessel = rng.random_range(0..n);
            let t0 = s0 + (s1 - s0) * rng.random::<f64>();
            let th = std::f64::consts::TAU * rng.random::<f64>();
            out.push(Push {
                vessel,
                t0,
                t1: t0 + d,
                force: [f * th.cos(), f * th.sin()],
            });
        }
    }
    let mf = match fault {
        None => None,
        Some(m) => {
            let scale = range("motor_fault.scale", m.scale, 0.0, 1.0, false, "")?;
            let t0 = range("motor_fault.t_s", m.t_s, 0.0, t_end, false, " s (0 to t_end)")?;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x6661_756c_7400_0001);
            let (dv, dm) = (rng.random_range(0..n), rng.random_range(0..2usize));
            let vessel = match m.vessel {
                None => dv,
                Some(v) if (1..=n).contains(&v) => v - 1,
                Some(v) => return Err(bad("motor_fault.vessel", format!("{v}: the pool has vessels 1 to {n}"))),
            };
            let motor = match m.motor {
                None => dm,
                Some(k) if k < 2 => k,
                Some(k) => return Err(bad("motor_fault.motor", format!("{k}: 0 (left) or 1 (right)"))),
            };
            Some(MotorFault {
                vessel,
                motor,
                scale,
                t0,
            })
        }
    };
    Ok((out, mf))
}
