//! Running a world: integrate between events, apply breakdowns, record samples.

use crate::error::{Error, Result};
use crate::integrator::{hermite, Ode23s, Stats, StiffSystem, Stop};
use crate::kinematic::{Kinematic, Layout};
use crate::trajectory::{Overlap, RobotSample, Trajectory};
use crate::world::{Controller, World};

/// A finished run.
#[derive(Clone, Debug)]
pub struct Run {
    pub trajectory: Trajectory,
    pub stats: Stats,
}

/// Sample times k/rate for k = 0… up to t_end, with t_end itself always included.
pub fn sample_times(t_end: f64, rate: f64) -> Vec<f64> {
    let k_max = (t_end * rate + 1e-9).floor() as usize;
    let mut v: Vec<f64> = (0..=k_max)
        .map(|k| k as f64 / rate)
        .filter(|&t| t <= t_end)
        .collect();
    if v.last().is_none_or(|&t| t_end - t > 1e-9 * t_end.max(1.0)) {
        v.push(t_end);
    }
    v
}

/// Turns accepted integration steps into samples and the Claim 4 monitor.
struct Recorder<'a> {
    world: &'a World,
    l: Layout,
    has_est: bool,
    baseline: bool,
    times: Vec<f64>,
    next: usize,
    traj: Trajectory,
    buf: Vec<f64>,
    wdot: Vec<f64>,
    gap_since: f64,
    inside: Vec<(usize, usize)>,
    now_inside: Vec<(usize, usize)>,
    order: Vec<usize>,
    alive: Vec<bool>,
}

impl Recorder<'_> {
    fn segment(&mut self, alive: &[bool], order: &[usize]) {
        self.alive.clear();
        self.alive.extend_from_slice(alive);
        self.order.clear();
        self.order.extend_from_slice(order);
    }

    /// Gap monitor at a state: smallest ω-consecutive gap, and onsets of gaps ≤ r.
    fn monitor(&mut self, t: f64, y: &[f64]) {
        let l = self.l;
        if self.baseline {
            self.order
                .sort_unstable_by(|&a, &b| y[l.w(a)].total_cmp(&y[l.w(b)]).then(a.cmp(&b)));
        }
        let r = self.world.safety_radius;
        self.now_inside.clear();
        for p in self.order.windows(2) {
            let g = y[l.w(p[1])] - y[l.w(p[0])];
            self.gap_since = self.gap_since.min(g);
            if g <= r {
                let key = (p[0].min(p[1]), p[0].max(p[1]));
                self.now_inside.push(key);
                if !self.inside.contains(&key) && self.traj.overlaps.len() < 10_000 {
                    self.traj.overlaps.push(Overlap {
                        t,
                        pair: (key.0 + 1, key.1 + 1),
                        gap: g,
                    });
                }
            }
        }
        std::mem::swap(&mut self.inside, &mut self.now_inside);
    }

    fn step(&mut self, t0: f64, y0: &[f64], f0: &[f64], t1: f64, y1: &[f64], f1: &[f64]) {
        self.monitor(t1, y1);
        let l = self.l;
        let h = t1 - t0;
        while self.next < self.times.len() && self.times[self.next] <= t1 + 1e-12 {
            let ts = self.times[self.next].min(t1);
            let s = if h > 0.0 { (ts - t0) / h } else { 1.0 };
            for q in 0..y1.len() {
                self.buf[q] = hermite(t0, y0[q], f0[q], t1, y1[q], f1[q], ts);
            }
            // ω̇ from the derivative of the same cubic
            for i in 0..self.traj.robots {
                let q = l.w(i);
                self.wdot[i] = if h > 0.0 {
                    ((6.0 * s * s - 6.0 * s) * (y0[q] - y1[q])) / h
                        + (3.0 * s * s - 4.0 * s + 1.0) * f0[q]
                        + (3.0 * s * s - 2.0 * s) * f1[q]
                } else {
                    f1[q]
                };
            }
            let buf = std::mem::take(&mut self.buf);
            self.sample(ts, &buf);
            self.buf = buf;
            self.next += 1;
        }
    }

    fn sample(&mut self, t: f64, y: &[f64]) {
        let l = self.l;
        let w = self.world;
        for i in 0..self.traj.robots {
            let mut x = [0.0; 3];
            x[..l.dim].copy_from_slice(&y[l.x(i)..l.x(i) + l.dim]);
            let omega = y[l.w(i)];
            let p = w.path.eval(omega);
            let mut phi = [0.0; 3];
            for j in 0..l.dim {
                phi[j] = x[j] - p.f[j];
            }
            let omega_hat = if self.has_est {
                y[l.hat(i)]
            } else {
                w.omega_star0 + w.direction * t
            };
            self.traj.samples.push(RobotSample {
                x,
                omega,
                omega_hat,
                phi,
                omega_dot: self.wdot[i],
                alive: self.alive[i],
            });
        }
        self.traj.times.push(t);
        self.traj.min_gap_between.push(self.gap_since);
        self.gap_since = f64::INFINITY;
    }
}

/// Integrate a single-integrator world to `t_end`; `progress(t)` after each step.
pub fn run_kinematic(world: &World, progress: &mut dyn FnMut(f64)) -> Result<Run> {
    let mut sys = Kinematic::new(world);
    let mut y = sys.initial_state();
    let n = world.len();
    let len = sys.len();
    let times = sample_times(world.time.t_end, world.time.sample_rate_hz);
    let mut traj = Trajectory::new(n, world.dim);
    traj.times.reserve(times.len());
    traj.samples.reserve(times.len() * n);
    let mut rec = Recorder {
        world,
        l: sys.layout,
        has_est: sys.has_estimator_states(),
        baseline: matches!(world.controller, Controller::FixedOrdering { .. }),
        times,
        next: 0,
        traj,
        buf: vec![0.0; len],
        wdot: vec![0.0; n],
        gap_since: f64::INFINITY,
        inside: Vec::new(),
        now_inside: Vec::new(),
        order: Vec::with_capacity(n),
        alive: Vec::with_capacity(n),
    };
    rec.segment(&sys.alive, &sys.order);

    let mut f = vec![0.0; len];
    sys.rhs(0.0, &y, &mut f).map_err(|b| Error::Simulation {
        t: 0.0,
        msg: format!(
            "robots {} and {} start at or inside the safety radius",
            b.pair.0 + 1,
            b.pair.1 + 1
        ),
    })?;
    rec.step(0.0, &y, &f, 0.0, &y, &f);

    let h_max = world.time.max_step.unwrap_or(f64::INFINITY);
    let mut ode = Ode23s::new(len, world.time.rtol, world.time.atol, h_max);
    let mut t = 0.0;
    let mut events = world.breakdowns.iter().peekable();
    while t < world.time.t_end {
        let t_stop = events
            .peek()
            .map_or(world.time.t_end, |e| e.0.clamp(t, world.time.t_end));
        let res = ode.advance(
            &mut sys,
            &mut t,
            &mut y,
            t_stop,
            |t0, y0, f0, t1, y1, f1| {
                rec.step(t0, y0, f0, t1, y1, f1);
                progress(t1);
                Ok(())
            },
        );
        match res {
            Ok(()) => {}
            Err(Stop::SafetyRadius { t: ts, blocked }) => {
                let (a, b) = (
                    blocked.pair.0.min(blocked.pair.1),
                    blocked.pair.0.max(blocked.pair.1),
                );
                rec.traj.overlaps.push(Overlap {
                    t: ts,
                    pair: (a + 1, b + 1),
                    gap: blocked.gap,
                });
                rec.traj.stopped = Some((
                    ts,
                    format!(
                        "robots {} and {} reach the safety radius r = {} (Claim 4 violated); α is singular there, so the run stops",
                        a + 1,
                        b + 1,
                        world.safety_radius
                    ),
                ));
                let _ = sys.rhs(ts, &y, &mut f);
                rec.wdot
                    .iter_mut()
                    .enumerate()
                    .for_each(|(i, v)| *v = f[sys.layout.w(i)]);
                rec.sample(ts, &y);
                break;
            }
            Err(Stop::Failure { t: ts, msg }) => return Err(Error::Simulation { t: ts, msg }),
        }
        while let Some(&&(te, ref ids)) = events.peek() {
            if te > t {
                break;
            }
            sys.break_down(ids, &y);
            ode.restart();
            events.next();
        }
        rec.segment(&sys.alive, &sys.order);
    }
    Ok(Run {
        trajectory: rec.traj,
        stats: ode.stats,
    })
}
