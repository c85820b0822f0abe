//! Running a world: integrate between events, apply breakdowns, record samples.

use crate::error::{Error, Result};
use crate::integrator::{hermite, hermite_dot, Ode23s, Stats, StiffSystem, Stop};
use crate::kinematic::{Kinematic, Layout};
use crate::pool::PoolPhysics;
use crate::safety::{HullPose, SafetyMonitor, Walls};
use crate::trajectory::VesselSample;
use crate::trajectory::{Overlap, RobotSample, Trajectory};
use crate::world::{Controller, Plant, Pool, World};
use rand::{Rng, SeedableRng};

/// A finished run.
#[derive(Clone, Debug)]
pub struct Run {
    pub trajectory: Trajectory,
    pub stats: Stats,
    /// Pool runs: per vessel, the fraction of physics steps (while alive) with a motor
    /// command clipped by its thrust limits.
    pub saturated_fraction: Vec<f64>,
    /// Hull clearance, when the world has hulls.
    pub safety: Option<crate::safety::SafetyReport>,
}

/// Run a world on its plant.
pub fn run(world: &World, progress: &mut dyn FnMut(f64)) -> Result<Run> {
    match &world.plant {
        Plant::SingleIntegrator => run_kinematic(world, progress),
        Plant::Pool(p) => run_pool(world, p, progress),
    }
}

/// Sample times k/rate for k = 0… up to t_end, with t_end itself always included.
pub fn sample_times(t_end: f64, rate: f64) -> Vec<f64> {
    let k_max = (t_end * rate + 1e-9).floor() as usize;
    let mut v: Vec<f64> = (0..=k_max).map(|k| k as f64 / rate).filter(|&t| t <= t_end).collect();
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
    safety: Option<SafetyMonitor>,
    /// Single integrators: hull monitoring period (s) and the next instant's index.
    monitor_dt: f64,
    next_monitor: u64,
    xdot: Vec<[f64; 3]>,
    poses: Vec<HullPose>,
    prev_attitude: Vec<crate::safety::Rotation>,
    omegas: Vec<f64>,
}

impl<'a> Recorder<'a> {
    fn new(world: &'a World, l: Layout, has_est: bool, times: Vec<f64>, traj: Trajectory) -> Self {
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
            safety: world.safety.as_ref().map(|sf| {
                let walls = match &world.plant {
                    Plant::Pool(p) => Some(Walls {
                        lo: [p.center[0] - 0.5 * p.size[0], p.center[1] - 0.5 * p.size[1]],
                        hi: [p.center[0] + 0.5 * p.size[0], p.center[1] + 0.5 * p.size[1]],
                    }),
                    Plant::SingleIntegrator => None,
                };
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
                        let extent = w.lo.iter().chain(&w.hi).fold(1.0f64, |m, x| m.max(x.abs()));
                        monitor.with_resolution(4.0 * f32::EPSILON as f64 * extent)
                    }
                    None => monitor,
                }
            }),
            monitor_dt: world.safety.as_ref().map_or(f64::INFINITY, |sf| 1.0 / sf.rate_hz),
            next_monitor: 0,
            xdot: vec![[0.0; 3]; n],
            poses: Vec::with_capacity(n),
            prev_attitude: Vec::with_capacity(n),
            omegas: Vec::with_capacity(n),
            traj,
        }
    }

    /// The integrator found no step that keeps a pair above r: record Claim 4 and stop.
    fn stop_at_safety_radius(&mut self, ts: f64, blocked: crate::integrator::Blocked) {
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
    fn monitor_stop(&mut self, ts: f64, y: &[f64], ydot: Option<&[f64]>) {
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
    fn monitor_hulls(&mut self, t0: f64, y0: &[f64], f0: &[f64], t1: f64, y1: &[f64], f1: &[f64]) {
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
    let mut rec = Recorder::new(world, sys.layout, sys.has_estimator_states(), times, traj);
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
    ode.max_steps = world.solver_step_budget();
    let mut t = 0.0;
    let mut events = world.breakdowns.iter().peekable();
    let mut eso = world
        .observer
        .map(|(w0, dt)| (crate::observer::Eso::new(n, w0, dt), dt, 0usize));
    // ∫(commanded velocity) dt per robot since the last observer tick: the controller's
    // own output, i.e. ẋ minus the world's disturbance, trapezoidal over accepted steps
    let mut moved = vec![[0.0; 3]; n];
    while t < world.time.t_end {
        if let Some((obs, dt, k)) = &mut eso {
            if t >= *k as f64 * *dt - 1e-9 {
                let l = sys.layout;
                for i in 0..n {
                    if !sys.alive[i] {
                        continue;
                    }
                    let m = (*k > 0).then_some(&moved[i][..l.dim]);
                    sys.compensation[i] = obs.update(i, &y[l.x(i)..l.x(i) + l.dim], m);
                    moved[i] = [0.0; 3];
                }
                *k += 1;
                ode.restart();
            }
        }
        let next_obs = eso.as_ref().map_or(f64::INFINITY, |(_, dt, k)| *k as f64 * dt);
        let t_stop = events
            .peek()
            .map_or(world.time.t_end, |e| e.0.clamp(t, world.time.t_end))
            .min(next_obs.max(t));
        let observing = eso.is_some();
        let res = ode.advance(&mut sys, &mut t, &mut y, t_stop, |t0, y0, f0, t1, y1, f1| {
            rec.step(t0, y0, f0, t1, y1, f1);
            if observing {
                let l = rec.l;
                for (i, m) in moved.iter_mut().enumerate() {
                    let (d0, d1) = (world.disturbance_at(i, t0), world.disturbance_at(i, t1));
                    for j in 0..l.dim {
                        let q = l.x(i) + j;
                        m[j] += 0.5 * (t1 - t0) * ((f0[q] - d0[j]) + (f1[q] - d1[j]));
                    }
                }
            }
            progress(t1);
            Ok(())
        });
        match res {
            Ok(()) => {}
            Err(Stop::SafetyRadius { t: ts, blocked }) => {
                rec.stop_at_safety_radius(ts, blocked);
                // at r the repulsion is singular and the field may be undefined there:
                // then the last recorded rates stand for the final sample
                let field = sys.rhs(ts, &y, &mut f).is_ok();
                if field {
                    rec.wdot
                        .iter_mut()
                        .enumerate()
                        .for_each(|(i, v)| *v = f[sys.layout.w(i)]);
                }
                rec.sample(ts, &y);
                // the closest moment of the run gets its hull check too
                rec.monitor_stop(ts, &y, field.then_some(&f[..]));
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
    let safety = finish_safety(&mut rec)?;
    Ok(Run {
        trajectory: rec.traj,
        stats: ode.stats,
        saturated_fraction: vec![],
        safety,
    })
}

fn gaussian(rng: &mut rand_chacha::ChaCha8Rng) -> f64 {
    // Box–Muller
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Pool vessels on rapier2d: DGVF guidance at the guidance rate from motion capture
/// (noise, latency), references held between ticks, trackers and motors at the physics rate.
pub fn run_pool(world: &World, pool: &Pool, progress: &mut dyn FnMut(f64)) -> Result<Run> {
    let n = world.len();
    let dt = pool.physics_dt;
    let starts: Vec<_> = (0..n)
        .map(|i| {
            (
                pool.vessel.clone(),
                [world.positions[i][0], world.positions[i][1], pool.headings[i]],
            )
        })
        .collect();
    let mut phys = PoolPhysics::try_new(pool.size, pool.center, dt, pool.currents.clone(), starts)
        .map_err(|msg| Error::Simulation { t: 0.0, msg })?;
    let mut guide = Kinematic::guidance(world);
    let l = guide.layout;
    let len = guide.len();
    let mut y = guide.initial_state();
    let mut f = vec![0.0; len];
    let h_max = world.time.max_step.unwrap_or(f64::INFINITY);
    let mut ode = Ode23s::new(len, world.time.rtol, world.time.atol, h_max);
    ode.max_steps = world.solver_step_budget();
    let times = sample_times(world.time.t_end, world.time.sample_rate_hz);
    let mut traj = Trajectory::new(n, world.dim);
    traj.times.reserve(times.len());
    traj.samples.reserve(times.len() * n);
    traj.vessels.reserve(times.len() * n);
    let mut rec = Recorder::new(world, l, guide.has_estimator_states(), times, traj);
    rec.segment(&guide.alive, &guide.order);

    let total = (world.time.t_end / dt).round() as usize;
    let lag = (pool.mocap.latency_s / dt).round() as usize;
    // per physics step and vessel: x, y, ψ and the velocity through the water (world frame);
    // long enough for the latency and one guidance period behind it (the observer's input)
    let keep = lag + pool.guidance_every + 1;
    let mut history: std::collections::VecDeque<Vec<[f64; 5]>> = std::collections::VecDeque::with_capacity(keep + 1);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(world.seed ^ 0x6d6f_6361_7000_0001);
    let mut vd = vec![[0.0; 2]; n];
    let mut r_ff = vec![0.0; n];
    let mut t_tick = 0.0;
    let mut tick_len = 0.0;
    let mut y_tick = y.clone();
    let mut y_rec = y.clone();
    let mut motors = vec![crate::tracker::Motors::default(); n];
    let mut taus = vec![(0.0, 0.0); n];
    let mut sat = vec![0u64; n];
    let mut alive_steps = vec![0u64; n];
    let mut events = world.breakdowns.iter().peekable();
    let mut eso = world.observer.map(|(w0, dt)| crate::observer::Eso::new(n, w0, dt));
    for step in 0..=total {
        let t = step as f64 * dt;
        // motion-capture history: reuse the oldest buffer
        let mut poses = if history.len() >= keep {
            history.pop_front().unwrap_or_default()
        } else {
            vec![[0.0; 5]; n]
        };
        for (i, p) in poses.iter_mut().enumerate() {
            let s = phys.state(i);
            let (sn, cs) = s.psi.sin_cos();
            *p = [s.pos[0], s.pos[1], s.psi, cs * s.u - sn * s.v, sn * s.u + cs * s.v];
        }
        history.push_back(poses);
        // the fix motion capture delivers now: `lag` steps old
        let meas_at = history.len().saturating_sub(1 + lag);
        while let Some(&&(te, ref ids)) = events.peek() {
            if te > t + 0.5 * dt {
                break;
            }
            guide.break_down(ids, &y);
            ode.restart();
            rec.segment(&guide.alive, &guide.order);
            events.next();
        }
        if step % pool.guidance_every == 0 && step < total {
            // motion capture: the pose `lag` steps ago, plus noise
            let m = &pool.mocap;
            for i in 0..n {
                if !guide.alive[i] {
                    continue;
                }
                let meas = history[meas_at][i];
                let p = [
                    meas[0] + m.position_noise_m * gaussian(&mut rng),
                    meas[1] + m.position_noise_m * gaussian(&mut rng),
                ];
                guide.set_position(&mut y, i, &p);
            }
            guide.rhs(t, &y, &mut f).map_err(|b| Error::Simulation {
                t,
                msg: format!(
                    "robots {} and {} at or inside the safety radius",
                    b.pair.0 + 1,
                    b.pair.1 + 1
                ),
            })?;
            for i in 0..n {
                rec.wdot[i] = f[l.w(i)];
                if guide.alive[i] {
                    let p = world.path.eval(y[l.w(i)]);
                    let pf =
                        crate::guidance::path_following(&p, &y[l.x(i)..l.x(i) + 2], &world.gains(), world.direction, 2);
                    // disturbance observer: the hull's own motion through the water (onboard
                    // speed log and heading) is the known input, so d̂ is the current's drift
                    let mut u = [pf.u[0], pf.u[1]];
                    if let Some(obs) = &mut eso {
                        // motion through the water between the last two (delayed) fixes
                        let (cur, ge) = (meas_at, pool.guidance_every);
                        let moved = (cur >= ge).then(|| {
                            let mut m = [0.0; 2];
                            for e in history.range(cur + 1 - ge..=cur) {
                                m[0] += dt * e[i][3];
                                m[1] += dt * e[i][4];
                            }
                            m
                        });
                        let d = obs.update(i, &y[l.x(i)..l.x(i) + 2], moved.as_ref().map(|m| &m[..]));
                        u = [u[0] - d[0], u[1] - d[1]];
                    }
                    let pf = crate::guidance::PathFollowing {
                        u: [u[0], u[1], 0.0],
                        ..pf
                    };
                    // body-frame references εʳ, vʳ from the measured heading, held by the
                    // onboard tracker relative to its own heading at the tick
                    let psi_meas = history[meas_at][i][2] + pool.mocap.heading_noise_rad * gaussian(&mut rng);
                    let psi_now = phys.state(i).psi;
                    let (s, c) = (psi_meas - psi_now).sin_cos();
                    vd[i] = [c * pf.u[0] + s * pf.u[1], -s * pf.u[0] + c * pf.u[1]];
                    // turn rate of V_d = s f' − Kφ along the motion: V̇_d = s f'' ω̇ − K(ẋ − f' ω̇),
                    // ẋ the hull's velocity over ground (onboard navigation)
                    let k = world.gains();
                    let wd = f[l.w(i)];
                    let xd = phys.state(i).vel;
                    let vdot = [
                        world.direction * p.ddf[0] * wd - k[0] * (xd[0] - p.df[0] * wd),
                        world.direction * p.ddf[1] * wd - k[1] * (xd[1] - p.df[1] * wd),
                    ];
                    let n2 = pf.u[0] * pf.u[0] + pf.u[1] * pf.u[1];
                    r_ff[i] = if n2 > 1e-12 {
                        (pf.u[0] * vdot[1] - pf.u[1] * vdot[0]) / n2
                    } else {
                        0.0
                    };
                }
            }
            ode.restart();
            t_tick = t;
            y_tick.copy_from_slice(&y);
            let t_next = (t + pool.guidance_every as f64 * dt).min(world.time.t_end);
            let mut tg = t;
            let res = ode.advance(&mut guide, &mut tg, &mut y, t_next, |_, _, _, t1, y1, _| {
                rec.monitor(t1, y1);
                Ok(())
            });
            match res {
                Ok(()) => {}
                Err(Stop::SafetyRadius { t: ts, blocked }) => {
                    rec.stop_at_safety_radius(ts, blocked);
                    record_pool(&mut rec, &phys, &motors, &y, t);
                    break;
                }
                Err(Stop::Failure { t: ts, msg }) => return Err(Error::Simulation { t: ts, msg }),
            }
            // ω̇ recorded is the tick's mean rate: the recorded ω is linear over the tick
            // (interpolated below), so this is exactly the rate of the recorded ω
            tick_len = t_next - t;
            if tick_len > 0.0 {
                for i in 0..n {
                    rec.wdot[i] = (y[l.w(i)] - y_tick[l.w(i)]) / tick_len;
                }
            }
            progress(t);
        }
        // the virtual state between ticks, interpolated from the tick's integration
        let a = if tick_len > 0.0 {
            ((t - t_tick) / tick_len).clamp(0.0, 1.0)
        } else {
            0.0
        };
        if rec.safety.is_some() {
            // hull clearance at every physics step, on the poses the trajectory records
            rec.poses.clear();
            rec.omegas.clear();
            rec.xdot.clear();
            for i in 0..n {
                let s = phys.state(i);
                rec.poses.push(HullPose::planar(s.pos[0], s.pos[1], s.psi));
                rec.xdot.push([s.vel[0], s.vel[1], 0.0]);
                let q = l.w(i);
                rec.omegas.push((1.0 - a) * y_tick[q] + a * y[q]);
            }
            if let Some(m) = &mut rec.safety {
                m.tick(t, &rec.poses, &rec.xdot, &rec.omegas);
            }
        }
        if rec.next < rec.times.len() && t >= rec.times[rec.next] - 0.5 * dt {
            for q in 0..len {
                y_rec[q] = (1.0 - a) * y_tick[q] + a * y[q];
            }
            record_pool(&mut rec, &phys, &motors, &y_rec, t);
            rec.next += 1;
        }
        if step == total {
            break;
        }
        // trackers and motors at the physics rate
        for i in 0..n {
            let ves = phys.vessel(i);
            let cmd = if guide.alive[i] {
                let s = phys.state(i);
                // the held reference keeps turning at the feedforward rate
                let (sn, cs) = (r_ff[i] * (t - t_tick)).sin_cos();
                let v = [cs * vd[i][0] - sn * vd[i][1], sn * vd[i][0] + cs * vd[i][1]];
                let (t1, t2) = crate::tracker::track(ves, v, r_ff[i], s.psi, s.u, s.v, s.r);
                let (cmd, clipped) = crate::tracker::Motors::allocate(ves, t1, t2);
                alive_steps[i] += 1;
                sat[i] += u64::from(clipped);
                cmd
            } else {
                [0.0, 0.0]
            };
            motors[i].step(ves, cmd, dt);
            taus[i] = motors[i].wrench(ves);
        }
        phys.step(&taus);
        plausible(&phys, pool, t + dt)?;
    }
    let saturated_fraction = (0..n)
        .map(|i| {
            if alive_steps[i] > 0 {
                sat[i] as f64 / alive_steps[i] as f64
            } else {
                0.0
            }
        })
        .collect();
    let safety = finish_safety(&mut rec)?;
    Ok(Run {
        trajectory: rec.traj,
        stats: ode.stats,
        saturated_fraction,
        safety,
    })
}

/// Largest hull speed over ground a pool run accepts (m/s): Rapier clamps bodies at
/// 400 m/s, and no vessel or current within the file bounds comes near this.
const MAX_POOL_SPEED: f64 = 150.0;

/// Stop a pool run whose physics left the range where its numbers mean anything: a
/// non-finite state, a hull outside the pool (the walls did not hold it), or a speed no
/// vessel reaches. Rapier runs in f32, so such states would otherwise go on silently.
fn plausible(phys: &PoolPhysics, pool: &Pool, t: f64) -> Result<()> {
    let (half, c) = ([0.5 * pool.size[0], 0.5 * pool.size[1]], pool.center);
    for i in 0..phys.len() {
        let s = phys.state(i);
        let fail = |why: String| Error::Simulation {
            t,
            msg: format!("vessel {} {why}; the run stops here", i + 1),
        };
        if !(s.pos.iter().chain(&s.vel).all(|x| x.is_finite()) && s.psi.is_finite() && s.r.is_finite()) {
            return Err(fail("has a non-finite state (the physics overflowed f32)".into()));
        }
        let r = phys.vessel(i).bounding_radius();
        if (s.pos[0] - c[0]).abs() > half[0] + r || (s.pos[1] - c[1]).abs() > half[1] + r {
            return Err(fail(format!(
                "left the pool at ({:.3}, {:.3}) m: the walls did not hold it",
                s.pos[0], s.pos[1]
            )));
        }
        let speed = s.vel[0].hypot(s.vel[1]);
        if speed > MAX_POOL_SPEED {
            return Err(fail(format!(
                "moves at {speed:.1} m/s, beyond {MAX_POOL_SPEED} m/s that no vessel or current reaches"
            )));
        }
    }
    Ok(())
}

/// The safety report, or the first clearance query that failed.
fn finish_safety(rec: &mut Recorder) -> Result<Option<crate::safety::SafetyReport>> {
    let Some(m) = rec.safety.take() else { return Ok(None) };
    if let Some((t, e)) = m.failure() {
        return Err(Error::Simulation {
            t: *t,
            msg: format!("hull clearance could not be measured: {e}"),
        });
    }
    Ok(Some(m.finish()))
}

/// One pool sample: true positions with the virtual coordinates, and the vessel states.
fn record_pool(rec: &mut Recorder, phys: &PoolPhysics, motors: &[crate::tracker::Motors], y: &[f64], t: f64) {
    let l = rec.l;
    let mut buf = std::mem::take(&mut rec.buf);
    buf.copy_from_slice(y);
    for (i, m) in motors.iter().enumerate() {
        let s = phys.state(i);
        buf[l.x(i)] = s.pos[0];
        buf[l.x(i) + 1] = s.pos[1];
        let (tau1, tau2) = m.wrench(phys.vessel(i));
        rec.traj.vessels.push(VesselSample {
            heading: s.psi,
            surge: s.u,
            sway: s.v,
            yaw_rate: s.r,
            tau1,
            tau2,
            thrust_left: m.thrust[0],
            thrust_right: m.thrust[1],
        });
    }
    rec.sample(t, &buf);
    rec.buf = buf;
}
