//! Motion capture of the physics-stepped plants (pool vessels, tank vehicles): what it
//! sees of every body at each physics step, kept as long as the latency, the jitter and
//! one guidance period behind it (the observer's input); the fixes guidance gets at a
//! tick are that old, with Gaussian noise, and (pools) sometimes lost.

use crate::world::{MocapSpec, Rates, World};
use rand::{Rng, SeedableRng};
use std::collections::VecDeque;

/// What motion capture sees of one body at one physics step.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Fix {
    /// Position (m; z = 0 in a pool).
    pub(crate) position: [f64; 3],
    /// Heading (rad): the body x axis projected on the horizontal plane.
    pub(crate) yaw: f64,
    /// Velocity through the water, world frame (m/s; z = 0 in a pool).
    pub(crate) water_velocity: [f64; 3],
}

/// Motion capture over a run: per physics step and body a [`Fix`]; fixes are `lag`
/// steps old (plus the jitter), with Gaussian noise.
pub(crate) struct MotionCapture {
    spec: MocapSpec,
    history: VecDeque<Vec<Fix>>,
    keep: usize,
    lag: usize,
    rng: rand_chacha::ChaCha8Rng,
    /// Dropouts and latency jitter: their own stream, so the noise draws stay the same.
    faults: rand_chacha::ChaCha8Rng,
    /// Largest extra lag (physics steps) of the latency jitter.
    jitter: usize,
    /// Per body this tick: the history index of its fix, and whether it was lost.
    fix_at: Vec<usize>,
    dropped: Vec<bool>,
    /// Per body: the last fix guidance had (position and heading, with their noise).
    last: Vec<Option<([f64; 3], f64)>>,
}

impl MotionCapture {
    /// The motion capture of `spec` at `rates`; its noise stream is seeded by the
    /// world's seed with `salt` (one per plant).
    pub(crate) fn new(world: &World, rates: &Rates, spec: &MocapSpec, salt: u64) -> Self {
        let lag = rates.delay_steps(spec.latency_s);
        let jitter = rates.delay_steps(spec.latency_jitter_s);
        let keep = lag + jitter + rates.guidance_every + 1;
        let n = world.len();
        MotionCapture {
            spec: spec.clone(),
            history: VecDeque::with_capacity(keep + 1),
            keep,
            lag,
            rng: rand_chacha::ChaCha8Rng::seed_from_u64(world.seed ^ salt),
            faults: rand_chacha::ChaCha8Rng::seed_from_u64(world.seed ^ 0x6472_6f70_0000_0001),
            jitter,
            fix_at: vec![0; n],
            dropped: vec![false; n],
            last: vec![None; n],
        }
    }

    /// Record the bodies at this physics step (reusing the oldest buffer).
    pub(crate) fn observe(&mut self, n: usize, fix: impl Fn(usize) -> Fix) {
        let mut row = if self.history.len() >= self.keep {
            self.history.pop_front().unwrap_or_default()
        } else {
            vec![Fix::default(); n]
        };
        for (i, p) in row.iter_mut().enumerate() {
            *p = fix(i);
        }
        self.history.push_back(row);
    }

    /// Draw body i's fix for this tick: its age (latency plus jitter) and whether it
    /// is lost (then guidance holds the last one, if there is one).
    fn draw_fix(&mut self, i: usize, p_drop: f64) {
        let extra = if self.jitter > 0 {
            self.faults.random_range(0..=self.jitter)
        } else {
            0
        };
        self.fix_at[i] = self.history.len().saturating_sub(1 + self.lag + extra);
        self.dropped[i] = p_drop > 0.0 && self.faults.random::<f64>() < p_drop && self.last[i].is_some();
    }

    /// The position guidance gets for working body i at this tick (its first `dim`
    /// coordinates; the rest 0): the fix drawn for it with noise, or the last one held
    /// when it is lost.
    pub(crate) fn position(&mut self, i: usize, dim: usize) -> [f64; 3] {
        let m = &self.spec;
        if m.dropout_probability > 0.0 || m.latency_jitter_s > 0.0 {
            self.draw_fix(i, m.dropout_probability);
        } else {
            self.fix_at[i] = self.history.len().saturating_sub(1 + self.lag);
        }
        match (self.dropped[i], self.last[i]) {
            (true, Some((p, _))) => p,
            _ => {
                let (meas, sd) = (self.history[self.fix_at[i]][i].position, self.spec.position_noise_m);
                let mut p = [0.0; 3];
                for j in 0..dim {
                    p[j] = meas[j] + sd * self.gaussian();
                }
                p
            }
        }
    }

    /// The heading guidance gets for body i at this tick, after [`Self::position`]:
    /// the fix's with noise (kept with `position`, guidance's position of it, as the last
    /// fix), or the last one's when the fix is lost.
    pub(crate) fn heading(&mut self, i: usize, position: &[f64]) -> f64 {
        match (self.dropped[i], self.last[i]) {
            (true, Some((_, psi))) => psi,
            _ => {
                let psi = self.fix(i).yaw + self.spec.heading_noise_rad * self.gaussian();
                let mut p = [0.0; 3];
                p[..position.len()].copy_from_slice(position);
                self.last[i] = Some((p, psi));
                psi
            }
        }
    }

    /// Body i's latest fix that has arrived (the motion capture's latency old, without
    /// noise), at any physics step.
    pub(crate) fn latest(&self, i: usize) -> &Fix {
        &self.history[self.history.len().saturating_sub(1 + self.lag)][i]
    }

    /// Body i's fix at this tick (without noise).
    pub(crate) fn fix(&self, i: usize) -> &Fix {
        &self.history[self.fix_at[i]][i]
    }

    /// Body i's motion through the water (first `dim` coordinates, m) over the guidance
    /// period of `every` steps of `dt` before its fix, None before a whole one.
    pub(crate) fn moved(&self, i: usize, every: usize, dt: f64, dim: usize) -> Option<[f64; 3]> {
        let cur = self.fix_at[i];
        (cur >= every).then(|| {
            let mut m = [0.0; 3];
            for e in self.history.range(cur + 1 - every..=cur) {
                for j in 0..dim {
                    m[j] += dt * e[i].water_velocity[j];
                }
            }
            m
        })
    }

    /// Standard normal draw (Box–Muller).
    fn gaussian(&mut self) -> f64 {
        let u1: f64 = self.rng.random::<f64>().max(1e-300);
        let u2: f64 = self.rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dropout and jitter draws of the motion capture as the run makes them: the
    /// observed dropout frequency against its probability, the extra lag uniform over
    /// 0..=jitter steps.
    #[test]
    fn dropouts_happen_at_their_probability_and_jitter_is_uniform() {
        let mut world = crate::world::load(std::path::Path::new("worlds/pool-circle.ron"), None).unwrap();
        let crate::world::Plant::Pool(pool) = &mut world.plant else {
            panic!("a pool world")
        };
        pool.mocap.dropout_probability = 0.2;
        pool.mocap.latency_jitter_s = 0.02; // 4 steps at 200 Hz
        let pool = pool.as_ref().clone();
        let mut m = MotionCapture::new(&world, &pool.rates, &pool.mocap, 0x6d6f_6361_7000_0001);
        assert_eq!(m.jitter, 4);
        for _ in 0..m.keep {
            m.history.push_back(vec![Fix::default(); world.len()]);
        }
        m.last = vec![Some(([0.0; 3], 0.0)); world.len()];
        let draws = 200_000;
        let (mut dropped, mut lags) = (0usize, [0usize; 5]);
        for k in 0..draws {
            let i = k % world.len();
            m.draw_fix(i, 0.2);
            dropped += usize::from(m.dropped[i]);
            lags[m.history.len() - 1 - m.lag - m.fix_at[i]] += 1;
        }
        let f = dropped as f64 / draws as f64;
        // binomial standard error √(p(1 − p)/n) ≈ 0.0009: within 4 of them
        assert!((f - 0.2).abs() < 4.0 * (0.2f64 * 0.8 / draws as f64).sqrt(), "{f}");
        for (k, &c) in lags.iter().enumerate() {
            let q = c as f64 / draws as f64;
            assert!((q - 0.2).abs() < 0.005, "extra lag {k}: {q}");
        }
    }
}
