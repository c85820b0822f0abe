//! The recorder: turns plant steps into trajectory samples, the ω-gap monitor of
//! Claim 4, and hull-clearance ticks of the safety monitor. Shared by every plant.

use crate::engine::integrator::{hermite, hermite_dot};
use crate::engine::kinematic::Layout;
use crate::error::{Error, Result};
use crate::safety::{HullPose, SafetyMonitor};
use crate::sim::trajectory::{Overlap, RobotSample, Trajectory};
use crate::world::{Controller, World};

/// Turns accepted integration steps into samples and the Claim 4 monitor.
pub(crate) struct Recorder<'a> {
    pub(crate) world: &'a World,
    pub(crate) l: Layout,
    pub(crate) has_est: bool,
    pub(crate) baseline: bool,
    pub(crate) times: Vec<f64>,
    pub(crate) next: usize,
    pub(crate) traj: Trajectory,
    pub(crate) buf: Vec<f64>,
    pub(crate) wdot: Vec<f64>,
    pub(crate) gap_since: f64,
    pub(crate) inside: Vec<(usize, usize)>,
    pub(crate) now_inside: Vec<(usize, usize)>,
    pub(crate) order: Vec<usize>,
    pub(crate) alive: Vec<bool>,
    pub(crate) safety: Option<SafetyMonitor>,
    /// Single integrators: hull monitoring period (s) and the next instant's index.
    pub(crate) monitor_dt: f64,
    pub(crate) next_monitor: u64,
    pub(crate) xdot: Vec<[f64; 3]>,
    pub(crate) poses: Vec<HullPose>,
    pub(crate) prev_attitude: Vec<crate::safety::Rotation>,
    pub(crate) omegas: Vec<f64>,
    /// The barrier safety filter, when the world has one.
    pub(crate) shield: Option<crate::sim::shield::Shield>,
    /// The thrust-level filter's report, left by the plant when the run closes.
    pub(crate) thrust_report: Option<crate::safety::BarrierReport>,
}

impl<'a> Recorder<'a> {
    pub(crate) fn new(world: &'a World, l: Layout, has_est: bool, times: Vec<f64>, traj: Trajectory) -> Self {
        let n = world.len();
        Recorder {
            world,
            l,
            has_est,
            baseline: matches!(world.controller, Controller::FixedOrdering { .. }),
            times,
            next: 0,
            buf: vec![0.0; n * l.stride],
            wdot: vec![0.0; n],
            gap_since: f64::INFINITY,
            inside: Vec::new(),
            now_inside: Vec::new(),
            order: Vec::with_capacity(n),
            alive: Vec::with_capacity(n),
            safety: safety_monitor(world),
            monitor_dt: world.safety.as_ref().map_or(f64::INFINITY, |sf| 1.0 / sf.rate_hz),
            next_monitor: 0,
            xdot: vec![[0.0; 3]; n],
            poses: Vec::with_capacity(n),
            prev_attitude: Vec::with_capacity(n),
            omegas: Vec::with_capacity(n),
            shield: crate::sim::shield::Shield::of(world),
            thrust_report: None,
            traj,
        }
    }

    /// The integrator found no step that keeps a pair above r: record Claim 4 and stop.
    pub(crate) fn stop_at_safety_radius(&mut self, ts: f64, blocked: crate::engine::integrator::Blocked) {
        let (a, b) = (blocked.pair.0.min(blocked.pair.1), blocked.pair.0.max(blocked.pair.1));
        self.traj.overlaps.push(Overlap {
            t: ts,
            pair: (a + 1, b + 1),
            gap: blocked.gap,
        });
        self.traj.stopped = Some((
            ts,
            format!(
                "robots {} and {} reach the safety radius r = {} (Claim 4 violated); α is singular there, so the run stops",
                a + 1,
                b + 1,
                self.world.safety_radius
            ),
        ));
    }

    pub(crate) fn segment(&mut self, alive: &[bool], order: &[usize]) {
        self.alive.clear();
        self.alive.extend_from_slice(alive);
        self.order.clear();
        self.order.extend_from_slice(order);
    }

    /// Gap monitor at a state: smallest ω-consecutive gap, and onsets of gaps ≤ r.
    pub(crate) fn monitor(&mut self, t: f64, y: &[f64]) {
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

    pub(crate) fn step(&mut self, t0: f64, y0: &[f64], f0: &[f64], t1: f64, y1: &[f64], f1: &[f64]) {
        self.monitor(t1, y1);
        let l = self.l;
        while self.next < self.times.len() && self.times[self.next] <= t1 + 1e-12 {
            let ts = self.times[self.next].min(t1);
            for q in 0..y1.len() {
                self.buf[q] = hermite(t0, y0[q], f0[q], t1, y1[q], f1[q], ts);
            }
            // ω̇ from the derivative of the same cubic
            for i in 0..self.traj.robots {
                let q = l.w(i);
                self.wdot[i] = hermite_dot(t0, y0[q], f0[q], t1, y1[q], f1[q], ts);
            }
            let buf = std::mem::take(&mut self.buf);
            self.sample(ts, &buf);
            self.buf = buf;
            self.next += 1;
        }
        if self.safety.is_some() {
            self.monitor_hulls(t0, y0, f0, t1, y1, f1);
        }
    }

    /// Single integrators stopped at the safety radius: one last hull check at the stop
    /// (hulls along the field's velocity when it is defined there, else as they were).
    pub(crate) fn monitor_stop(&mut self, ts: f64, y: &[f64], ydot: Option<&[f64]>) {
        let l = self.l;
        if self.safety.is_none() {
            return;
        }
        self.poses.clear();
        self.omegas.clear();
        for i in 0..self.traj.robots {
            let mut p = [0.0; 3];
            let mut v = [0.0; 3];
            for j in 0..l.dim {
                p[j] = y[l.x(i) + j];
                v[j] = ydot.map_or(0.0, |d| d[l.x(i) + j]);
            }
            self.xdot[i] = v;
            let prev = self.prev_attitude.get(i).copied();
            self.poses.push(HullPose::along(p, v, prev));
            self.omegas.push(y[l.w(i)]);
        }
        if let Some(m) = &mut self.safety {
            m.tick(ts, &self.poses, &self.xdot, &self.omegas);
        }
    }

    /// Single integrators: hull clearance at every monitoring instant k·Δ in (t0, t1]
    /// (and at 0), hulls on the step's cubic, body x axis along the velocity (kept at rest).
    pub(crate) fn monitor_hulls(&mut self, t0: f64, y0: &[f64], f0: &[f64], t1: f64, y1: &[f64], f1: &[f64]) {
        let l = self.l;
        loop {
            let ts = self.next_monitor as f64 * self.monitor_dt;
            if ts > t1 + 1e-12 {
                break;
            }
            let ts = ts.min(t1);
            self.poses.clear();
            self.omegas.clear();
            for i in 0..self.traj.robots {
                let mut p = [0.0; 3];
                for j in 0..l.dim {
                    let q = l.x(i) + j;
                    p[j] = hermite(t0, y0[q], f0[q], t1, y1[q], f1[q], ts);
                    self.xdot[i][j] = hermite_dot(t0, y0[q], f0[q], t1, y1[q], f1[q], ts);
                }
                let prev = self.prev_attitude.get(i).copied();
                let pose = HullPose::along(p, self.xdot[i], prev);
                self.poses.push(pose);
                let q = l.w(i);
                self.omegas.push(hermite(t0, y0[q], f0[q], t1, y1[q], f1[q], ts));
            }
            self.prev_attitude.clear();
            self.prev_attitude.extend(self.poses.iter().map(|p| p.q));
            if let Some(m) = &mut self.safety {
                m.tick(ts, &self.poses, &self.xdot, &self.omegas);
            }
            self.next_monitor += 1;
        }
    }

    pub(crate) fn sample(&mut self, t: f64, y: &[f64]) {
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

/// The hull-clearance monitor of `world` (None without hulls): its hull, walls, margin
/// and bands, and for pool and tank worlds the resolution of their f32 positions. A
/// recorded experiment (`log::assess`) is judged by the same monitor.
pub(crate) fn safety_monitor(world: &World) -> Option<SafetyMonitor> {
    world.safety.as_ref().map(|sf| {
        let walls = world.plant.walls();
        let monitor = SafetyMonitor::new(
            sf.hull.clone(),
            walls,
            world.safety_radius,
            sf.margin,
            sf.near_miss_distance,
            sf.report_distance,
        );
        match walls {
            // Rapier's f32 positions: a few ulps of the largest coordinate in the pool
            Some(w) => {
                let z = w.floor_surface.unwrap_or([0.0; 2]);
                let extent = w.lo.iter().chain(&w.hi).chain(&z).fold(1.0f64, |m, x| m.max(x.abs()));
                monitor.with_resolution(4.0 * f32::EPSILON as f64 * extent)
            }
            None => monitor,
        }
    })
}

/// The safety report, or the first clearance query that failed.
pub(crate) fn finish_safety(rec: &mut Recorder) -> Result<Option<crate::safety::SafetyReport>> {
    let Some(m) = rec.safety.take() else { return Ok(None) };
    if let Some((t, e)) = m.failure() {
        return Err(Error::Simulation {
            t: *t,
            msg: format!("hull clearance could not be measured: {e}"),
        });
    }
    Ok(Some(m.finish()))
}
