//! Underwater vehicles in a basin: each guidance tick senses the vehicles by motion
//! capture (position and yaw, with latency and noise; roll and pitch from the onboard
//! attitude sensor), runs the 3D DGVF on their virtual coordinates and turns it into a
//! held world-velocity reference with a yaw-rate feedforward (the USV law on the
//! horizontal part); then the physics steps of the tick run the onboard tracker
//! (surge, sway, heave, yaw), thrust allocation and motor lag, checking hulls and
//! recording at every step.

use crate::engine::integrator::Stats;
use crate::engine::tank3d::{euler_zyx, qrot, qrot_t, TankPhysics};
use crate::error::{Error, Result};
use crate::guidance::{path_following, path_turn, usv_reference, PathTurn, UsvReference};
use crate::safety::{HullPose, Rotation};
use crate::sim::onboard::Onboard;
use crate::sim::recorder::Recorder;
use crate::sim::trajectory::VehicleSample;
use crate::sim::{finite_command, physics_tick, saturated_fraction, Command, PhysicsPhases, State, Stepper};
use crate::vessel::rov::rov_track;
use crate::vessel::wrap;
use crate::world::{Tank, World};
use rand::{Rng, SeedableRng};
use std::collections::VecDeque;

/// Largest speed over ground a tank run accepts (m/s).
const MAX_TANK_SPEED: f64 = 150.0;

/// Yaw of an attitude (rad): the heading of the body x axis projected on the
/// horizontal plane.
fn yaw(q: [f64; 4]) -> f64 {
    let x = qrot(q, [1.0, 0.0, 0.0]);
    x[1].atan2(x[0])
}

/// A vehicle's reference between guidance ticks, as the pool's: the path's turn and
/// speed at the tick's ω (their change at the onboard ω since is added to the held
/// reference), the angle turned since the tick and the last step's turn rate.
#[derive(Clone, Copy, Debug, Default)]
struct HeldTurn {
    /// The path's horizontal turn at the tick's ω and its f′_z ω̇; None when a command
    /// holds the reference still.
    at_tick: Option<(PathTurn, f64)>,
    angle: f64,
    last_rate: f64,
    started: bool,
}

/// The tank plant of a world, ready to step.
pub(crate) struct TankVehicles<'w> {
    world: &'w World,
    tank: &'w Tank,
    phys: TankPhysics,
    /// The vehicles' onboard virtual coordinates.
    ob: Onboard<'w>,
    total: usize,
    step: usize,
    /// Per physics step and vehicle: x, y, z, yaw, and the velocity through the water
    /// (world frame, 3).
    history: VecDeque<Vec<[f64; 7]>>,
    keep: usize,
    lag: usize,
    rng: rand_chacha::ChaCha8Rng,
    /// Held world-velocity reference (3) and its yaw-rate feedforward.
    refs: Vec<([f64; 3], f64)>,
    /// Each vehicle's velocity for the tick and whether it is held still (a command).
    nominal: Vec<([f64; 3], bool)>,
    held_turn: Vec<HeldTurn>,
    /// The reference at the current physics step: world velocity and yaw-rate feedforward.
    now_ref: Vec<([f64; 3], f64)>,
    /// The tracker's speed and yaw-rate caps within the steady envelope (m/s, rad/s).
    caps: (f64, f64),
    /// Actual thrusts per vehicle and thruster (N).
    thrust: Vec<Vec<f64>>,
    cmd: Vec<f64>,
    wrench: Vec<[f64; 6]>,
    sat: Vec<u64>,
    /// Whether the last physics step's allocation clipped, per vehicle (recorded).
    clipped: Vec<bool>,
    alive_steps: Vec<u64>,
    done: bool,
    pending: Vec<Option<Command>>,
    held: Vec<Option<Command>>,
}

impl<'w> TankVehicles<'w> {
    pub(crate) fn new(world: &'w World, tank: &'w Tank, rec: &mut Recorder<'w>) -> Result<Self> {
        let n = world.len();
        let dt = tank.rates.physics_dt;
        let starts: Vec<_> = (0..n)
            .map(|i| {
                let p = world.positions[i];
                (tank.vehicle.clone(), [p[0], p[1], p[2], tank.headings[i]])
            })
            .collect();
        let phys = TankPhysics::new(tank.size, tank.center, dt, tank.currents.clone(), starts)?;
        rec.traj.vehicles.reserve(rec.times.len() * n);
        let ob = Onboard::new(world, rec);
        let lag = tank.rates.delay_steps(tank.mocap.latency_s);
        let keep = lag + tank.rates.guidance_every + 1;
        let m = tank.vehicle.thrusters.len();
        let (v, g) = (&tank.vehicle, &tank.vehicle.file.tracker);
        // a cap above what the thrusters hold steady only saturates them (`check` warns)
        let within = |cap: f64, steady: f64| if steady > 0.0 { cap.min(steady) } else { cap };
        let caps = (
            within(g.max_speed, v.max_steady_surge()),
            within(g.max_yaw_rate, v.max_steady_yaw_rate()),
        );
        Ok(TankVehicles {
            world,
            tank,
            phys,
            ob,
            total: (world.time.t_end / dt).round() as usize,
            step: 0,
            history: VecDeque::with_capacity(keep + 1),
            keep,
            lag,
            rng: rand_chacha::ChaCha8Rng::seed_from_u64(world.seed ^ 0x7461_6e6b_0000_0001),
            refs: vec![([0.0; 3], 0.0); n],
            nominal: vec![([0.0; 3], false); n],
            held_turn: vec![HeldTurn::default(); n],
            now_ref: vec![([0.0; 3], 0.0); n],
            caps,
            thrust: vec![vec![0.0; m]; n],
            cmd: vec![0.0; m],
            wrench: vec![[0.0; 6]; n],
            sat: vec![0; n],
            clipped: vec![false; n],
            alive_steps: vec![0; n],
            done: false,
            pending: vec![None; n],
            held: vec![None; n],
        })
    }

    fn gaussian(&mut self) -> f64 {
        let u1: f64 = self.rng.random::<f64>().max(1e-300);
        let u2: f64 = self.rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// Record the vehicles' poses at this physics step (reusing the oldest buffer).
    fn sense_bodies(&mut self) {
        let n = self.phys.len();
        let mut poses = if self.history.len() >= self.keep {
            self.history.pop_front().unwrap_or_default()
        } else {
            vec![[0.0; 7]; n]
        };
        for (i, p) in poses.iter_mut().enumerate() {
            let s = self.phys.state(i);
            let vr = qrot(s.quat, [s.nu[0] - s.nu_c[0], s.nu[1] - s.nu_c[1], s.nu[2] - s.nu_c[2]]);
            *p = [s.pos[0], s.pos[1], s.pos[2], yaw(s.quat), vr[0], vr[1], vr[2]];
        }
        self.history.push_back(poses);
    }

    fn events(&mut self, rec: &mut Recorder, t: f64) {
        self.ob.events(rec, t, self.tank.rates.physics_dt);
    }

    /// The guidance tick at time t; false when the run stops at the safety radius.
    fn guide_tick(&mut self, rec: &mut Recorder, t: f64) -> Result<bool> {
        let (world, tank, n) = (self.world, self.tank, self.world.len());
        let l = self.ob.guide.layout;
        let meas_at = self.history.len().saturating_sub(1 + self.lag);
        for i in 0..n {
            if !self.ob.guide.alive[i] {
                continue;
            }
            let meas = self.history[meas_at][i];
            let sd = tank.mocap.position_noise_m;
            let p = [
                meas[0] + sd * self.gaussian(),
                meas[1] + sd * self.gaussian(),
                meas[2] + sd * self.gaussian(),
            ];
            self.ob.guide.set_position(&mut self.ob.y, i, &p);
        }
        self.ob.rates(t)?;
        for i in 0..n {
            rec.wdot[i] = self.ob.f[l.w(i)];
            if self.ob.guide.alive[i] {
                self.nominal[i] = self.nominal_velocity(i, meas_at);
            }
        }
        if let Some(sh) = &mut rec.shield {
            self.shield_inputs(sh, meas_at);
            sh.apply(t);
            for i in 0..n {
                if sh.changed[i] {
                    // a filtered velocity is held still over the tick, as a command is
                    self.nominal[i] = (sh.u[i], true);
                }
            }
        }
        for i in 0..n {
            if self.ob.guide.alive[i] {
                let (u, hold) = self.nominal[i];
                self.vehicle_reference(i, meas_at, u, hold);
            }
        }
        let t_next = (t + tank.rates.tick_period()).min(world.time.t_end);
        if !self.ob.integrate(rec, t, t_next)? {
            let y = std::mem::take(&mut self.ob.y);
            self.record(rec, &y, t);
            self.ob.y = y;
            return Ok(false);
        }
        Ok(true)
    }

    /// Vehicle i's reference for the tick: 3D DGVF from its fix, the observer's
    /// estimate subtracted, the USV law on the horizontal part (or a command).
    /// The barrier filter's view of the tick: fixes, velocities over ground, |φ|, and
    /// which vehicles it steers (working, on DGVF or a velocity command).
    fn shield_inputs(&self, sh: &mut crate::sim::shield::Shield, meas_at: usize) {
        let l = self.ob.guide.layout;
        let y = &self.ob.y;
        for i in 0..self.world.len() {
            let s = self.phys.state(i);
            sh.positions[i] = [y[l.x(i)], y[l.x(i) + 1], y[l.x(i) + 2]];
            sh.velocities[i] = s.vel;
            sh.headings[i] = self.history[meas_at][i][3];
            let f = self.world.path.eval(y[l.w(i)]).f;
            let d = [y[l.x(i)] - f[0], y[l.x(i) + 1] - f[1], y[l.x(i) + 2] - f[2]];
            sh.phi[i] = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            sh.controlled[i] = self.ob.guide.alive[i]
                && !matches!(
                    self.held[i],
                    Some(Command::SurgeYawRate { .. } | Command::Wrench { .. } | Command::BodyVelocity { .. })
                );
            sh.u[i] = self.nominal[i].0;
        }
    }

    /// Vehicle i's velocity for the tick: DGVF from its fix with the observer's
    /// estimate subtracted, or the command given from outside (then true).
    fn nominal_velocity(&mut self, i: usize, meas_at: usize) -> ([f64; 3], bool) {
        let (world, tank) = (self.world, self.tank);
        let l = self.ob.guide.layout;
        let y = &self.ob.y;
        let p = world.path.eval(y[l.w(i)]);
        let pf = path_following(&p, &y[l.x(i)..l.x(i) + 3], &world.gains(), world.direction, 3);
        let mut u = pf.u;
        if let Some(obs) = &mut self.ob.eso {
            let (cur, ge, dt) = (meas_at, tank.rates.guidance_every, tank.rates.physics_dt);
            let moved = (cur >= ge).then(|| {
                let mut m = [0.0; 3];
                for e in self.history.range(cur + 1 - ge..=cur) {
                    for j in 0..3 {
                        m[j] += dt * e[i][4 + j];
                    }
                }
                m
            });
            let d = obs.update(i, &y[l.x(i)..l.x(i) + 3], moved.as_ref().map(|m| &m[..]));
            for j in 0..3 {
                u[j] -= d[j];
            }
        }
        match self.held[i] {
            Some(Command::Velocity(v)) => (v, true),
            _ => (u, false),
        }
    }

    /// Vehicle i's references for the tick from its velocity `u`; `commanded`: u is held
    /// still over the tick (a command, or the filter's).
    fn vehicle_reference(&mut self, i: usize, meas_at: usize, u: [f64; 3], commanded: bool) {
        let (world, tank) = (self.world, self.tank);
        let l = self.ob.guide.layout;
        let p = world.path.eval(self.ob.y[l.w(i)]);
        let psi_meas = self.history[meas_at][i][3] + tank.mocap.heading_noise_rad * self.gaussian();
        let s = self.phys.state(i);
        let r: UsvReference = usv_reference(
            [u[0], u[1]],
            &p,
            self.ob.f[l.w(i)],
            [s.vel[0], s.vel[1]],
            &world.gains(),
            world.direction,
            psi_meas,
            yaw(s.quat),
        );
        self.refs[i] = (
            [r.velocity[0], r.velocity[1], u[2]],
            if commanded { 0.0 } else { r.turn_rate },
        );
        let w = self.ob.y[l.w(i)];
        self.held_turn[i] = HeldTurn {
            at_tick: (!commanded).then(|| {
                (
                    path_turn(&world.path, w, self.ob.f[l.w(i)]),
                    p.df[2] * self.ob.f[l.w(i)],
                )
            }),
            ..HeldTurn::default()
        };
    }

    /// Vehicle i's reference at time t within the tick (docs/model.md, "Underwater
    /// vehicles"): the held velocity's horizontal part turned by the angle its turn rate
    /// has swept since the tick, turn rate and horizontal speed moved on by the path's
    /// change at the onboard ω, the vertical part by the change of f′_z ω̇ there.
    fn turn_reference(&mut self, i: usize, t: f64) -> ([f64; 3], f64) {
        let (v, r_ff) = self.refs[i];
        let h = &mut self.held_turn[i];
        let Some((p0, vz0)) = h.at_tick else {
            return (v, r_ff);
        };
        let q = self.ob.guide.layout.w(i);
        let (w, wd) = (self.ob.at(q, self.ob.weight(t)), self.ob.f[q]);
        let now = path_turn(&self.world.path, w, wd);
        let rate = r_ff + now.turn_rate - p0.turn_rate;
        if h.started {
            h.angle += 0.5 * self.tank.rates.physics_dt * (h.last_rate + rate);
        }
        h.started = true;
        h.last_rate = rate;
        let n = v[0].hypot(v[1]);
        let scale = if n > 1e-12 {
            (n + now.speed - p0.speed).max(0.0) / n
        } else {
            1.0
        };
        let vz = v[2] + self.world.path.eval(w).df[2] * wd - vz0;
        let (sn, cs) = h.angle.sin_cos();
        (
            [scale * (cs * v[0] - sn * v[1]), scale * (sn * v[0] + cs * v[1]), vz],
            rate,
        )
    }

    /// Hull check and recording at time t.
    fn check_and_record(&mut self, rec: &mut Recorder, t: f64) {
        let n = self.world.len();
        let l = self.ob.guide.layout;
        let a = self.ob.weight(t);
        if rec.safety.is_some() {
            rec.poses.clear();
            rec.omegas.clear();
            rec.xdot.clear();
            for i in 0..n {
                let s = self.phys.state(i);
                let q = Rotation::from_xyzw(s.quat[0], s.quat[1], s.quat[2], s.quat[3]);
                rec.poses.push(HullPose { p: s.pos, q });
                rec.xdot.push(s.vel);
                let k = l.w(i);
                rec.omegas.push(self.ob.at(k, a));
            }
            if let Some(m) = &mut rec.safety {
                m.tick(t, &rec.poses, &rec.xdot, &rec.omegas);
            }
        }
        if rec.next < rec.times.len() && t >= rec.times[rec.next] - 0.5 * self.tank.rates.physics_dt {
            self.ob.interpolate(a);
            let y = std::mem::take(&mut self.ob.y_rec);
            self.record(rec, &y, t);
            self.ob.y_rec = y;
            rec.next += 1;
        }
    }

    /// One sample: true positions with the virtual coordinates, and the vehicle states.
    fn record(&self, rec: &mut Recorder, y: &[f64], t: f64) {
        let l = rec.l;
        let mut buf = std::mem::take(&mut rec.buf);
        buf.copy_from_slice(y);
        for i in 0..self.phys.len() {
            let s = self.phys.state(i);
            buf[l.x(i)..l.x(i) + 3].copy_from_slice(&s.pos);
            let nu = s.nu;
            rec.traj.vehicles.push(VehicleSample {
                attitude: euler_zyx(s.quat),
                nu: [
                    nu[0] - s.nu_c[0],
                    nu[1] - s.nu_c[1],
                    nu[2] - s.nu_c[2],
                    nu[3],
                    nu[4],
                    nu[5],
                ],
                thrust_total: self.thrust[i].iter().map(|f| f.abs()).sum(),
                saturated: self.clipped[i],
            });
        }
        rec.sample(t, &buf);
        rec.buf = buf;
    }

    /// Vehicle i's generalised force from its tracker (or a command).
    fn tracker(&self, i: usize) -> [f64; 6] {
        let veh = self.phys.vehicle(i);
        let g = &veh.file.tracker;
        let (max_speed, max_yaw_rate) = self.caps;
        let s = self.phys.state(i);
        let up = qrot_t(s.quat, [0.0, 0.0, 1.0]);
        let psi = yaw(s.quat);
        let (ud, rd) = match self.held[i] {
            Some(Command::Wrench { tau1, tau2 }) => return [tau1, 0.0, 0.0, 0.0, 0.0, tau2],
            Some(Command::SurgeYawRate { surge, yaw_rate }) => ([surge, 0.0, 0.0], yaw_rate),
            Some(Command::BodyVelocity {
                surge,
                sway,
                heave,
                yaw_rate,
            }) => ([surge, sway, heave], yaw_rate),
            _ => {
                let (mut w, r_ff) = self.now_ref[i];
                let speed = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
                if speed > max_speed {
                    w.iter_mut().for_each(|x| *x *= max_speed / speed);
                }
                let horizontal = w[0].hypot(w[1]);
                let psi_d = if horizontal > 1e-3 * max_speed {
                    w[1].atan2(w[0])
                } else {
                    psi
                };
                let rd = (g.heading_gain * wrap(psi_d - psi) + r_ff).clamp(-max_yaw_rate, max_yaw_rate);
                // the reference over ground in the body frame (the tracker regulates ν)
                let vb = qrot_t(s.quat, w);
                (vb, rd)
            }
        };
        rov_track(veh, &s.nu, [ud[0], ud[1], ud[2], rd], s.nu_c, [0.0; 3], up)
    }

    /// Trackers, allocation, motor lag, then one physics step from time t.
    fn drive(&mut self, t: f64) -> Result<()> {
        let dt = self.tank.rates.physics_dt;
        for i in 0..self.world.len() {
            let veh = self.phys.vehicle(i);
            let tm = veh.file.limits.time_constant;
            if self.ob.guide.alive[i] {
                self.now_ref[i] = self.turn_reference(i, t);
                let tau = self.tracker(i);
                let veh = self.phys.vehicle(i);
                let clipped = veh.allocate(&tau, &mut self.cmd);
                self.alive_steps[i] += 1;
                self.sat[i] += u64::from(clipped);
                self.clipped[i] = clipped;
                // first-order motor lag, exact over the step for a held command
                let k = if tm > 0.0 { 1.0 - (-dt / tm).exp() } else { 1.0 };
                for (f, c) in self.thrust[i].iter_mut().zip(&self.cmd) {
                    *f += k * (c - *f);
                }
            } else {
                // a broken vehicle's thrusters stop: it drifts and rises or sinks
                self.thrust[i].iter_mut().for_each(|f| *f = 0.0);
                self.clipped[i] = false;
            }
            self.wrench[i] = self.phys.vehicle(i).wrench(&self.thrust[i]);
        }
        self.phys.step(&self.wrench);
        self.plausible(t + dt)
    }

    /// Stop a run whose physics left the range where its numbers mean anything.
    fn plausible(&self, t: f64) -> Result<()> {
        let (c, z) = (self.tank.center, self.tank.size);
        for i in 0..self.phys.len() {
            let s = self.phys.state(i);
            let fail = |why: String| Error::Simulation {
                t,
                msg: format!("vehicle {} {why}; the run stops here", i + 1),
            };
            if !s.pos.iter().chain(&s.vel).chain(&s.angvel).all(|x| x.is_finite()) {
                return Err(fail("has a non-finite state (the physics overflowed f32)".into()));
            }
            let h = self.phys.vehicle(i).file.hull;
            let r = 0.5 * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
            if (0..3).any(|j| (s.pos[j] - c[j]).abs() > 0.5 * z[j] + r) {
                return Err(fail(format!(
                    "left the basin at ({:.3}, {:.3}, {:.3}) m: its sides did not hold it",
                    s.pos[0], s.pos[1], s.pos[2]
                )));
            }
            let speed = (s.vel[0] * s.vel[0] + s.vel[1] * s.vel[1] + s.vel[2] * s.vel[2]).sqrt();
            if speed > MAX_TANK_SPEED {
                return Err(fail(format!("moves at {speed:.1} m/s, beyond {MAX_TANK_SPEED} m/s")));
            }
        }
        Ok(())
    }
}

impl PhysicsPhases for TankVehicles<'_> {
    fn steps(&self) -> (f64, usize, usize) {
        (self.tank.rates.physics_dt, self.tank.rates.guidance_every, self.total)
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
        self.sense_bodies();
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

impl Stepper for TankVehicles<'_> {
    fn time(&self) -> f64 {
        self.step.min(self.total) as f64 * self.tank.rates.physics_dt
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
            out.positions.push(s.pos);
            out.velocities.push(s.vel);
            out.headings.push(yaw(s.quat));
            out.attitude.push(euler_zyx(s.quat));
            out.omega.push(omega);
            out.omega_dot.push(wdot);
            out.omega_hat.push(hat);
            out.phi.push([s.pos[0] - p.f[0], s.pos[1] - p.f[1], s.pos[2] - p.f[2]]);
            out.alive.push(self.ob.guide.alive[i]);
            out.body_velocity
                .push([s.nu[0] - s.nu_c[0], s.nu[1] - s.nu_c[1], s.nu[5]]);
            let q = Rotation::from_xyzw(s.quat[0], s.quat[1], s.quat[2], s.quat[3]);
            out.poses.push(HullPose { p: s.pos, q });
        }
    }

    fn command(&mut self, robot: usize, cmd: Command) -> Result<()> {
        self.pending[robot] = Some(finite_command(robot, cmd)?);
        Ok(())
    }

    fn close(&mut self, rec: &mut Recorder) {
        if !self.done {
            let t = self.time();
            self.check_and_record(rec, t);
        }
    }

    fn finish(&self) -> (Stats, Vec<f64>) {
        (self.ob.ode.stats, saturated_fraction(&self.sat, &self.alive_steps))
    }
}
