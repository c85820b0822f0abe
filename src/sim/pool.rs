//! Pool vessels: each guidance tick senses the hulls by motion capture (latency,
//! noise), runs DGVF on the vessels' virtual coordinates, turns it into body-frame
//! references (the USV guidance law), then runs the physics steps of the tick with the
//! onboard trackers and motors, checking hulls and recording at every physics step.

use crate::engine::integrator::Stats;
use crate::engine::pool2d::PoolPhysics;
use crate::error::{Error, Result};
use crate::guidance::{path_following, path_turn, usv_reference, PathTurn, UsvReference};
use crate::safety::HullPose;
use crate::sim::onboard::Onboard;
use crate::sim::recorder::Recorder;
use crate::sim::trajectory::VesselSample;
use crate::sim::{finite_command, physics_tick, saturated_fraction, Command, PhysicsPhases, State, Stepper};
use crate::vessel::{track_surge_yaw_rate, Motors, Tracker, TurnReference};
use crate::world::{Pool, World};
use rand::{Rng, SeedableRng};
use std::collections::VecDeque;

/// Largest hull speed over ground a pool run accepts (m/s): Rapier clamps bodies at
/// 400 m/s, and no vessel or current within the file bounds comes near this.
const MAX_POOL_SPEED: f64 = 150.0;

/// Motion capture: per physics step and vessel, x, y, ψ and the velocity through the
/// water (world frame), kept as long as the latency and one guidance period behind it
/// (the observer's input); fixes are `lag` steps old, with Gaussian noise.
struct MotionCapture {
    history: VecDeque<Vec<[f64; 5]>>,
    keep: usize,
    lag: usize,
    rng: rand_chacha::ChaCha8Rng,
    /// Dropouts and latency jitter: their own stream, so the noise draws stay the same.
    faults: rand_chacha::ChaCha8Rng,
    /// Largest extra lag (physics steps) of the latency jitter.
    jitter: usize,
    /// Per vessel this tick: the history index of its fix, and whether it was lost.
    fix_at: Vec<usize>,
    dropped: Vec<bool>,
    /// Per vessel: the last fix guidance had (x, y, ψ, with their noise).
    last: Vec<Option<[f64; 3]>>,
}

impl MotionCapture {
    fn new(world: &World, pool: &Pool) -> Self {
        let lag = pool.rates.delay_steps(pool.mocap.latency_s);
        let jitter = pool.rates.delay_steps(pool.mocap.latency_jitter_s);
        let keep = lag + jitter + pool.rates.guidance_every + 1;
        let n = world.len();
        MotionCapture {
            history: VecDeque::with_capacity(keep + 1),
            keep,
            lag,
            rng: rand_chacha::ChaCha8Rng::seed_from_u64(world.seed ^ 0x6d6f_6361_7000_0001),
            faults: rand_chacha::ChaCha8Rng::seed_from_u64(world.seed ^ 0x6472_6f70_0000_0001),
            jitter,
            fix_at: vec![0; n],
            dropped: vec![false; n],
            last: vec![None; n],
        }
    }

    /// Draw vessel i's fix for this tick: its age (latency plus jitter) and whether it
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

    /// Record the hulls' poses at this physics step (reusing the oldest buffer).
    fn observe(&mut self, phys: &PoolPhysics) {
        let n = phys.len();
        let mut poses = if self.history.len() >= self.keep {
            self.history.pop_front().unwrap_or_default()
        } else {
            vec![[0.0; 5]; n]
        };
        for (i, p) in poses.iter_mut().enumerate() {
            let s = phys.state(i);
            let (sn, cs) = s.psi.sin_cos();
            *p = [s.pos[0], s.pos[1], s.psi, cs * s.u - sn * s.v, sn * s.u + cs * s.v];
        }
        self.history.push_back(poses);
    }

    /// Index in `history` of the fix motion capture delivers now.
    fn fix_index(&self) -> usize {
        self.history.len().saturating_sub(1 + self.lag)
    }

    /// Standard normal draw (Box–Muller).
    fn gaussian(&mut self) -> f64 {
        let u1: f64 = self.rng.random::<f64>().max(1e-300);
        let u2: f64 = self.rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// A vessel's reference between guidance ticks: the tick's path turn (subtracted from
/// the path's turn at the onboard ω as it moves on) and the angle the reference has
/// turned since the tick.
#[derive(Clone, Copy, Debug, Default)]
struct HeldTurn {
    /// The path's turn at the tick's ω; None when a command holds the reference still.
    at_tick: Option<PathTurn>,
    /// Angle turned since the tick (rad) and the turn rate at the last physics step.
    angle: f64,
    last_rate: f64,
    started: bool,
}

/// The pool plant of a world, ready to step.
pub(crate) struct PoolVessels<'w> {
    world: &'w World,
    pool: &'w Pool,
    phys: PoolPhysics,
    /// The vessels' onboard virtual coordinates.
    ob: Onboard<'w>,
    total: usize,
    step: usize,
    mocap: MotionCapture,
    refs: Vec<UsvReference>,
    /// Each vessel's velocity for the tick and whether it is held still (a command).
    nominal: Vec<([f64; 2], bool)>,
    /// The path's turn at each vessel's ω at the last tick, and the reference's turn since.
    held_turn: Vec<HeldTurn>,
    trackers: Vec<Tracker>,
    motors: Vec<Motors>,
    taus: Vec<(f64, f64)>,
    sat: Vec<u64>,
    alive_steps: Vec<u64>,
    done: bool,
    /// Commands for the next tick, and those held during the tick under way.
    pending: Vec<Option<Command>>,
    held: Vec<Option<Command>>,
}

impl<'w> PoolVessels<'w> {
    pub(crate) fn new(world: &'w World, pool: &'w Pool, rec: &mut Recorder<'w>) -> Result<Self> {
        let n = world.len();
        let dt = pool.rates.physics_dt;
        let starts: Vec<_> = (0..n)
            .map(|i| {
                (
                    pool.vessel.clone(),
                    [world.positions[i][0], world.positions[i][1], pool.headings[i]],
                )
            })
            .collect();
        let phys = PoolPhysics::try_new(pool.size, pool.center, dt, pool.currents.clone(), starts)?;
        rec.traj.vessels.reserve(rec.times.len() * n);
        let ob = Onboard::new(world, rec);
        Ok(PoolVessels {
            world,
            pool,
            phys,
            ob,
            total: (world.time.t_end / dt).round() as usize,
            step: 0,
            mocap: MotionCapture::new(world, pool),
            refs: vec![UsvReference::default(); n],
            nominal: vec![([0.0; 2], false); n],
            held_turn: vec![HeldTurn::default(); n],
            trackers: vec![Tracker::default(); n],
            motors: vec![Motors::default(); n],
            taus: vec![(0.0, 0.0); n],
            sat: vec![0; n],
            alive_steps: vec![0; n],
            done: false,
            pending: vec![None; n],
            held: vec![None; n],
        })
    }

    /// Breakdowns due at time t: the vessels' thrusters stop.
    fn events(&mut self, rec: &mut Recorder, t: f64) {
        self.ob.events(rec, t, self.pool.rates.physics_dt);
    }

    /// The guidance tick at time t: fixes into the virtual state, DGVF and the USV
    /// guidance law per vessel, then the virtual coordinates over the tick.
    /// Returns false when the run stops at the safety radius.
    fn guide_tick(&mut self, rec: &mut Recorder, t: f64) -> Result<bool> {
        let (world, pool, n) = (self.world, self.pool, self.world.len());
        let l = self.ob.guide.layout;
        let meas_at = self.mocap.fix_index();
        let faulty = pool.mocap.dropout_probability > 0.0 || pool.mocap.latency_jitter_s > 0.0;
        for i in 0..n {
            if !self.ob.guide.alive[i] {
                continue;
            }
            if faulty {
                self.mocap.draw_fix(i, pool.mocap.dropout_probability);
            } else {
                self.mocap.fix_at[i] = meas_at;
            }
            let p = match (self.mocap.dropped[i], self.mocap.last[i]) {
                (true, Some(h)) => [h[0], h[1]],
                _ => {
                    let meas = self.mocap.history[self.mocap.fix_at[i]][i];
                    [
                        meas[0] + pool.mocap.position_noise_m * self.mocap.gaussian(),
                        meas[1] + pool.mocap.position_noise_m * self.mocap.gaussian(),
                    ]
                }
            };
            self.ob.guide.set_position(&mut self.ob.y, i, &p);
        }
        self.ob.rates(t)?;
        for i in 0..n {
            rec.wdot[i] = self.ob.f[l.w(i)];
            if self.ob.guide.alive[i] {
                let (u, commanded) = self.nominal_velocity(i, self.mocap.fix_at[i]);
                self.nominal[i] = (u, commanded);
            }
        }
        if let Some(sh) = &mut rec.shield {
            self.shield_inputs(sh);
            sh.apply(t);
            let (ell, g) = (sh.look_ahead(), &pool.vessel.file.tracker);
            for i in 0..n {
                if sh.changed[i] {
                    // the look-ahead point's velocity as surge and yaw rate, held over
                    // the tick as a command is
                    let (sn, cs) = sh.headings[i].sin_cos();
                    let mu = sh.u[i];
                    let surge = (cs * mu[0] + sn * mu[1]).clamp(-g.max_surge, g.max_surge);
                    let yaw_rate = ((-sn * mu[0] + cs * mu[1]) / ell).clamp(-g.max_yaw_rate, g.max_yaw_rate);
                    self.held[i] = Some(Command::SurgeYawRate { surge, yaw_rate });
                    self.nominal[i].1 = true;
                }
            }
        }
        for i in 0..n {
            if self.ob.guide.alive[i] {
                let (u, hold) = self.nominal[i];
                self.vessel_reference(i, self.mocap.fix_at[i], u, hold);
            }
        }
        let t_next = (t + pool.rates.tick_period()).min(world.time.t_end);
        if !self.ob.integrate(rec, t, t_next)? {
            record(rec, &self.phys, &self.motors, &self.ob.y, t);
            return Ok(false);
        }
        Ok(true)
    }

    /// The barrier filter's view of the tick: fixes, velocities over ground, |φ|, and
    /// which vessels it steers (working, on DGVF or a velocity command).
    fn shield_inputs(&self, sh: &mut crate::sim::shield::Shield) {
        let l = self.ob.guide.layout;
        let y = &self.ob.y;
        for i in 0..self.world.len() {
            let s = self.phys.state(i);
            // the look-ahead point ℓ ahead on the axis, and its velocity
            let (ell, psi) = (sh.look_ahead(), self.mocap.history[self.mocap.fix_at[i]][i][2]);
            let (sn, cs) = psi.sin_cos();
            sh.positions[i] = [y[l.x(i)] + ell * cs, y[l.x(i) + 1] + ell * sn, 0.0];
            sh.velocities[i] = [s.vel[0] - ell * s.r * sn, s.vel[1] + ell * s.r * cs, 0.0];
            sh.headings[i] = psi;
            let f = self.world.path.eval(y[l.w(i)]).f;
            sh.phi[i] = (y[l.x(i)] - f[0]).hypot(y[l.x(i) + 1] - f[1]);
            sh.controlled[i] = self.ob.guide.alive[i]
                && !matches!(
                    self.held[i],
                    Some(Command::SurgeYawRate { .. } | Command::Wrench { .. })
                );
            let u = self.nominal[i].0;
            sh.u[i] = [u[0], u[1], 0.0];
        }
    }

    /// Vessel i's velocity for the tick: DGVF from its fix with the observer's estimate
    /// subtracted, or the command given from outside (then true).
    fn nominal_velocity(&mut self, i: usize, meas_at: usize) -> ([f64; 2], bool) {
        let (world, pool) = (self.world, self.pool);
        let l = self.ob.guide.layout;
        let (y, dt, history) = (&self.ob.y, pool.rates.physics_dt, &self.mocap.history);
        let p = world.path.eval(y[l.w(i)]);
        let pf = path_following(&p, &y[l.x(i)..l.x(i) + 2], &world.gains(), world.direction, 2);
        // disturbance observer: the hull's own motion through the water (onboard speed
        // log and heading) is the known input, so d̂ is the current's drift
        let mut u = [pf.u[0], pf.u[1]];
        if let Some(obs) = &mut self.ob.eso {
            // motion through the water between the last two (delayed) fixes
            let (cur, ge) = (meas_at, pool.rates.guidance_every);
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
        match self.held[i] {
            Some(Command::Velocity(v)) => ([v[0], v[1]], true),
            _ => (u, false),
        }
    }

    /// Vessel i's references for the tick from its velocity `u` by the USV guidance law;
    /// `commanded`: u is held still over the tick (a command, or the filter's).
    fn vessel_reference(&mut self, i: usize, meas_at: usize, u: [f64; 2], commanded: bool) {
        let (world, pool) = (self.world, self.pool);
        let l = self.ob.guide.layout;
        let y = &self.ob.y;
        let p = world.path.eval(y[l.w(i)]);
        let psi_meas = match (self.mocap.dropped[i], self.mocap.last[i]) {
            (true, Some(h)) => h[2],
            _ => {
                let psi = self.mocap.history[meas_at][i][2] + pool.mocap.heading_noise_rad * self.mocap.gaussian();
                let q = l.x(i);
                self.mocap.last[i] = Some([y[q], y[q + 1], psi]);
                psi
            }
        };
        let s = self.phys.state(i);
        self.refs[i] = usv_reference(
            u,
            &p,
            self.ob.f[l.w(i)],
            s.vel,
            &world.gains(),
            world.direction,
            psi_meas,
            s.psi,
        );
        if commanded {
            // a command holds still over the tick: the path's turn rate is not its own
            self.refs[i].turn_rate = 0.0;
        }
        self.held_turn[i] = HeldTurn {
            at_tick: (!commanded).then(|| path_turn(&world.path, y[l.w(i)], self.ob.f[l.w(i)])),
            ..HeldTurn::default()
        };
    }

    /// Vessel i's tracker reference at time t within the tick: the held velocity turned
    /// by the angle its turn rate has swept since the tick, with the turn rate and speed
    /// moved on by the path's change at the onboard ω (docs/model.md, "Guidance of a
    /// vessel"), their rates fed forward.
    fn turn_reference(&mut self, i: usize, t: f64) -> TurnReference {
        let r = self.refs[i];
        let h = &mut self.held_turn[i];
        let Some(p0) = h.at_tick else {
            return TurnReference {
                velocity: r.velocity,
                ..TurnReference::default()
            };
        };
        let q = self.ob.guide.layout.w(i);
        let now = path_turn(&self.world.path, self.ob.at(q, self.ob.weight(t)), self.ob.f[q]);
        let rate = r.turn_rate + now.turn_rate - p0.turn_rate;
        if h.started {
            // trapezoidal sum of the turn rate over the last physics step
            h.angle += 0.5 * self.pool.rates.physics_dt * (h.last_rate + rate);
        }
        h.started = true;
        h.last_rate = rate;
        let vd = r.velocity;
        let n = vd[0].hypot(vd[1]);
        let scale = if n > 1e-12 {
            (n + now.speed - p0.speed).max(0.0) / n
        } else {
            1.0
        };
        let (sn, cs) = h.angle.sin_cos();
        TurnReference {
            velocity: [scale * (cs * vd[0] - sn * vd[1]), scale * (sn * vd[0] + cs * vd[1])],
            turn_rate: rate,
            turn_accel: now.turn_accel,
            speed_rate: now.speed_rate,
        }
    }

    /// Safety and recording at physics step `step` (time t), on the recorded poses.
    fn check_and_record(&mut self, rec: &mut Recorder, t: f64) {
        let n = self.world.len();
        let l = self.ob.guide.layout;
        let dt = self.pool.rates.physics_dt;
        // the virtual state between ticks, interpolated from the tick's integration
        let a = self.ob.weight(t);
        if rec.safety.is_some() {
            // hull clearance at every physics step, on the poses the trajectory records
            rec.poses.clear();
            rec.omegas.clear();
            rec.xdot.clear();
            for i in 0..n {
                let s = self.phys.state(i);
                rec.poses.push(HullPose::planar(s.pos[0], s.pos[1], s.psi));
                rec.xdot.push([s.vel[0], s.vel[1], 0.0]);
                let q = l.w(i);
                rec.omegas.push(self.ob.at(q, a));
            }
            if let Some(m) = &mut rec.safety {
                m.tick(t, &rec.poses, &rec.xdot, &rec.omegas);
            }
        }
        if rec.next < rec.times.len() && t >= rec.times[rec.next] - 0.5 * dt {
            self.ob.interpolate(a);
            record(rec, &self.phys, &self.motors, &self.ob.y_rec, t);
            rec.next += 1;
        }
    }

    /// Trackers and motors, then one physics step from time t.
    fn drive(&mut self, t: f64) -> Result<()> {
        let dt = self.pool.rates.physics_dt;
        for i in 0..self.world.len() {
            let cmd = if self.ob.guide.alive[i] {
                let (t1, t2) = self.demand(i, t);
                let (cmd, clipped) = Motors::allocate(self.phys.vessel(i), t1, t2);
                self.alive_steps[i] += 1;
                self.sat[i] += u64::from(clipped);
                cmd
            } else {
                [0.0, 0.0]
            };
            let cmd = match self.pool.motor_fault {
                Some(f) if f.vessel == i && t >= f.t0 => {
                    let th = &self.phys.vessel(i).file.thrusters;
                    let mut c = cmd;
                    c[f.motor] = c[f.motor].clamp(f.scale * th.min_thrust, f.scale * th.max_thrust);
                    c
                }
                _ => cmd,
            };
            let ves = self.phys.vessel(i);
            self.motors[i].step(ves, cmd, dt);
            self.taus[i] = self.motors[i].wrench(ves);
        }
        if !self.pool.pushes.is_empty() {
            for i in 0..self.world.len() {
                let mut f = [0.0; 2];
                for p in self
                    .pool
                    .pushes
                    .iter()
                    .filter(|p| p.vessel == i && t >= p.t0 && t < p.t1)
                {
                    f[0] += p.force[0];
                    f[1] += p.force[1];
                }
                self.phys.set_push(i, f);
            }
        }
        self.phys.step(&self.taus);
        plausible(&self.phys, self.pool, t + dt)
    }

    /// The wrench (τ₁, τ₂) vessel i asks for at time t: a command's, or its tracker's.
    fn demand(&mut self, i: usize, t: f64) -> (f64, f64) {
        match self.held[i] {
            Some(Command::Wrench { tau1, tau2 }) => (tau1, tau2),
            Some(Command::SurgeYawRate { surge, yaw_rate }) => {
                let s = self.phys.state(i);
                track_surge_yaw_rate(self.phys.vessel(i), surge, yaw_rate, s.u, s.v, s.r)
            }
            _ => {
                let reference = self.turn_reference(i, t);
                let s = self.phys.state(i);
                let dt = self.pool.rates.physics_dt;
                self.trackers[i].track(self.phys.vessel(i), &reference, s.psi, s.u, s.v, s.r, dt)
            }
        }
    }
}

impl PhysicsPhases for PoolVessels<'_> {
    fn steps(&self) -> (f64, usize, usize) {
        (self.pool.rates.physics_dt, self.pool.rates.guidance_every, self.total)
    }
    fn step_index(&mut self) -> &mut usize {
        &mut self.step
    }
    fn done_flag(&mut self) -> &mut bool {
        &mut self.done
    }
    fn commands(&mut self) -> (&mut Vec<Option<Command>>, &mut Vec<Option<Command>>) {
        (&mut self.pending, &mut self.held)
    }
    fn sense(&mut self) {
        self.mocap.observe(&self.phys);
    }
    fn apply_events(&mut self, rec: &mut Recorder, t: f64) {
        self.events(rec, t);
    }
    fn guidance_tick(&mut self, rec: &mut Recorder, t: f64) -> Result<bool> {
        self.guide_tick(rec, t)
    }
    fn observe(&mut self, rec: &mut Recorder, t: f64) {
        self.check_and_record(rec, t);
    }
    fn actuate(&mut self, t: f64) -> Result<()> {
        self.drive(t)
    }
}

impl Stepper for PoolVessels<'_> {
    fn time(&self) -> f64 {
        self.step.min(self.total) as f64 * self.pool.rates.physics_dt
    }

    fn done(&self) -> bool {
        self.done
    }

    fn tick(&mut self, rec: &mut Recorder) -> Result<()> {
        physics_tick(self, rec)
    }

    fn state(&self, _rec: &Recorder, out: &mut State) {
        let n = self.world.len();
        let t = self.time();
        out.clear(t, n);
        for i in 0..n {
            let s = self.phys.state(i);
            let (omega, wdot, hat) = self.ob.virtual_state(i, t);
            let p = self.world.path.eval(omega);
            out.positions.push([s.pos[0], s.pos[1], 0.0]);
            out.velocities.push([s.vel[0], s.vel[1], 0.0]);
            out.headings.push(s.psi);
            out.omega.push(omega);
            out.omega_dot.push(wdot);
            out.omega_hat.push(hat);
            out.phi.push([s.pos[0] - p.f[0], s.pos[1] - p.f[1], 0.0]);
            out.alive.push(self.ob.guide.alive[i]);
            out.body_velocity.push([s.u, s.v, s.r]);
            out.thrusts.push(self.motors[i].thrust);
            out.poses.push(HullPose::planar(s.pos[0], s.pos[1], s.psi));
        }
    }

    fn command(&mut self, robot: usize, cmd: Command) -> Result<()> {
        self.pending[robot] = Some(finite_command(robot, cmd)?);
        Ok(())
    }

    fn close(&mut self, rec: &mut Recorder) {
        if !self.done {
            // a run finished between ticks: its current instant is checked and recorded
            let t = self.time();
            self.check_and_record(rec, t);
        }
    }

    fn finish(&self) -> (Stats, Vec<f64>) {
        (self.ob.ode.stats, saturated_fraction(&self.sat, &self.alive_steps))
    }
}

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

/// One pool sample: true positions with the virtual coordinates, and the vessel states.
fn record(rec: &mut Recorder, phys: &PoolPhysics, motors: &[Motors], y: &[f64], t: f64) {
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
        let mut m = MotionCapture::new(&world, &pool);
        assert_eq!(m.jitter, 4);
        for _ in 0..m.keep {
            m.history.push_back(vec![[0.0; 5]; world.len()]);
        }
        m.last = vec![Some([0.0; 3]); world.len()];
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
