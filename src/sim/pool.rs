//! Pool vessels, the phases a [`PhysicsDriver`](crate::sim::physics::PhysicsDriver)
//! runs: what motion capture sees of a hull, the USV guidance law turning each tick's
//! velocity into body-frame references (and the barrier filter's velocity into a held
//! surge and yaw rate), the onboard trackers and motors at every physics step, the
//! rapier2d step, and the vessel columns of trajectory.csv.

use crate::engine::pool2d::PoolPhysics;
use crate::error::{Error, Result};
use crate::guidance::{path_turn, usv_reference, PathTurn, UsvReference};
use crate::safety::{HullModel, HullPose, HullState, ThrustBarrier};
use crate::sim::mocap::Fix;
use crate::sim::onboard::Onboard;
use crate::sim::physics::{Actuated, Filtered, Guided, PhysicsPhases};
use crate::sim::recorder::Recorder;
use crate::sim::shield::Shield;
use crate::sim::trajectory::VesselSample;
use crate::sim::{Command, State};
use crate::vessel::{track_surge_yaw_rate, Motors, Tracker, TurnReference};
use crate::world::{Pool, World};

/// Largest hull speed over ground a pool run accepts (m/s): Rapier clamps bodies at
/// 400 m/s, and no vessel or current within the file bounds comes near this.
const MAX_POOL_SPEED: f64 = 150.0;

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

/// The pool plant of a world: its rapier2d world and what each vessel holds onboard.
pub(crate) struct PoolVessels<'w> {
    world: &'w World,
    pool: &'w Pool,
    phys: PoolPhysics,
    refs: Vec<UsvReference>,
    /// The path's turn at each vessel's ω at the last tick, and the reference's turn since.
    held_turn: Vec<HeldTurn>,
    trackers: Vec<Tracker>,
    motors: Vec<Motors>,
    taus: Vec<(f64, f64)>,
    /// The thrust-level barrier filter (`safety_filter: Barrier(level: Thrust)`), with
    /// the hull states of the step under way and whether each vessel works.
    thrust: Option<ThrustBarrier>,
    hulls: Vec<HullState>,
    filtered: Vec<bool>,
    taus_filtered: Vec<(f64, f64)>,
}

impl<'w> PoolVessels<'w> {
    pub(crate) fn new(world: &'w World, pool: &'w Pool, rec: &mut Recorder<'w>) -> Result<Self> {
        let n = world.len();
        let starts: Vec<_> = (0..n)
            .map(|i| {
                (
                    pool.vessel.clone(),
                    [world.positions[i][0], world.positions[i][1], pool.headings[i]],
                )
            })
            .collect();
        let phys = PoolPhysics::try_new(
            pool.size,
            pool.center,
            pool.rates.physics_dt,
            pool.currents.clone(),
            starts,
        )?;
        rec.traj.vessels.reserve(rec.times.len() * n);
        Ok(PoolVessels {
            world,
            pool,
            phys,
            refs: vec![UsvReference::default(); n],
            held_turn: vec![HeldTurn::default(); n],
            trackers: vec![Tracker::default(); n],
            motors: vec![Motors::default(); n],
            taus: vec![(0.0, 0.0); n],
            thrust: match (&world.barrier, world.thrust_barrier) {
                (Some(p), Some(t)) => Some(ThrustBarrier::new(p.clone(), t, world.plant.walls())),
                _ => None,
            },
            hulls: vec![HullState::default(); n],
            filtered: vec![false; n],
            taus_filtered: vec![(0.0, 0.0); n],
        })
    }

    /// Vessel i's tracker reference at time t within the tick: the held velocity turned
    /// by the angle its turn rate has swept since the tick, with the turn rate and speed
    /// moved on by the path's change at the onboard ω (docs/model.md, "Guidance of a
    /// vessel"), their rates fed forward.
    fn turn_reference(&mut self, i: usize, ob: &Onboard, t: f64) -> TurnReference {
        let r = self.refs[i];
        let h = &mut self.held_turn[i];
        let Some(p0) = h.at_tick else {
            return TurnReference {
                velocity: r.velocity,
                ..TurnReference::default()
            };
        };
        let q = ob.guide.layout.w(i);
        let now = path_turn(&self.world.path, ob.at(q, ob.weight(t)), ob.f[q]);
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

    /// The wrench (τ₁, τ₂) vessel i asks for at time t: a command's, or its tracker's.
    fn demand(&mut self, i: usize, ob: &Onboard, held: Option<Command>, t: f64) -> (f64, f64) {
        match held {
            Some(Command::Wrench { tau1, tau2 }) => (tau1, tau2),
            Some(Command::SurgeYawRate { surge, yaw_rate }) => {
                let s = self.phys.state(i);
                track_surge_yaw_rate(self.phys.vessel(i), surge, yaw_rate, s.u, s.v, s.r)
            }
            _ => {
                let reference = self.turn_reference(i, ob, t);
                let s = self.phys.state(i);
                let dt = self.pool.rates.physics_dt;
                self.trackers[i].track(self.phys.vessel(i), &reference, s.psi, s.u, s.v, s.r, dt)
            }
        }
    }
}

impl PoolVessels<'_> {
    /// The thrust-level barrier filter (`safety_filter: Barrier(level: Thrust)`) at time
    /// t, once per physics step at its first vessel, on the poses of the latest fixes: every vessel's wrench (its tracker's
    /// or command's; (0, 0) when broken) filtered together into `taus_filtered`. A
    /// wrench given by command passes as given.
    fn thrust_step(&mut self, a: &Actuated, t: f64) {
        if self.thrust.is_none() {
            return;
        }
        let n = self.world.len();
        for j in 0..n {
            let s = self.phys.state(j);
            // poses as motion capture has them (its latency old, no noise); velocities
            // as the onboard log has them (the true ones, as the velocity level's)
            let fix = a.mocap.latest(j);
            self.hulls[j] = HullState {
                pos: [fix.position[0], fix.position[1]],
                vel: s.vel,
                psi: fix.yaw,
                u: s.u,
                v: s.v,
                r: s.r,
            };
            let alive = a.ob.guide.alive[j];
            let held = a.held_all[j];
            self.taus_filtered[j] = if alive {
                self.demand(j, a.ob, held, t)
            } else {
                (0.0, 0.0)
            };
            self.filtered[j] = alive && !matches!(held, Some(Command::Wrench { .. }));
        }
        let v = self.phys.vessel(0);
        let (l, th) = (v.model(), &v.file.thrusters);
        let model = HullModel {
            l1: l.l1,
            l2: l.l2,
            l3: l.l3,
            l6: l.l6,
            l7: l.l7,
            b: th.lateral_offset,
            min_thrust: th.min_thrust,
            max_thrust: th.max_thrust,
            l4: l.l4,
            l5: l.l5,
        };
        if let Some(tb) = &mut self.thrust {
            tb.filter(&self.hulls, &self.filtered, &model, &mut self.taus_filtered);
        }
    }
}

impl PhysicsPhases for PoolVessels<'_> {
    const DIM: usize = 2;
    const MOCAP_SALT: u64 = 0x6d6f_6361_7000_0001;

    fn len(&self) -> usize {
        self.world.len()
    }

    /// x, y, ψ and the velocity through the water (world frame).
    fn fix(&self, i: usize) -> Fix {
        let s = self.phys.state(i);
        let (sn, cs) = s.psi.sin_cos();
        Fix {
            position: [s.pos[0], s.pos[1], 0.0],
            yaw: s.psi,
            water_velocity: [cs * s.u - sn * s.v, sn * s.u + cs * s.v, 0.0],
        }
    }

    /// The look-ahead point ℓ ahead on the vessel's axis, and its velocity.
    fn shield_view(&self, i: usize, ob: &Onboard, fix: &Fix, ell: f64) -> ([f64; 3], [f64; 3], f64) {
        let l = ob.guide.layout;
        let y = &ob.y;
        let s = self.phys.state(i);
        let (sn, cs) = fix.yaw.sin_cos();
        let position = [y[l.x(i)] + ell * cs, y[l.x(i) + 1] + ell * sn, 0.0];
        let velocity = [s.vel[0] - ell * s.r * sn, s.vel[1] + ell * s.r * cs, 0.0];
        let f = self.world.path.eval(y[l.w(i)]).f;
        (position, velocity, (y[l.x(i)] - f[0]).hypot(y[l.x(i) + 1] - f[1]))
    }

    /// The look-ahead point's velocity as surge and yaw rate, held over the tick as a
    /// command is.
    fn filtered(&self, sh: &Shield, i: usize) -> Filtered {
        let (ell, g) = (sh.look_ahead(), &self.pool.vessel.file.tracker);
        let (sn, cs) = sh.headings[i].sin_cos();
        let mu = sh.u[i];
        let surge = (cs * mu[0] + sn * mu[1]).clamp(-g.max_surge, g.max_surge);
        let yaw_rate = ((-sn * mu[0] + cs * mu[1]) / ell).clamp(-g.max_yaw_rate, g.max_yaw_rate);
        Filtered::Command(Command::SurgeYawRate { surge, yaw_rate })
    }

    /// The USV guidance law on the tick's velocity; a velocity held still over the tick
    /// (a command, or the filter's) keeps no turn rate of the path's.
    fn reference(&mut self, i: usize, g: Guided) {
        let (world, ob) = (self.world, g.ob);
        let l = ob.guide.layout;
        let w = ob.y[l.w(i)];
        let p = world.path.eval(w);
        let s = self.phys.state(i);
        self.refs[i] = usv_reference(
            [g.u[0], g.u[1]],
            &p,
            ob.f[l.w(i)],
            s.vel,
            &world.gains(),
            world.direction,
            g.psi_meas,
            s.psi,
        );
        if g.commanded {
            // a command holds still over the tick: the path's turn rate is not its own
            self.refs[i].turn_rate = 0.0;
        }
        self.held_turn[i] = HeldTurn {
            at_tick: (!g.commanded).then(|| path_turn(&world.path, w, ob.f[l.w(i)])),
            ..HeldTurn::default()
        };
    }

    fn hull(&self, i: usize) -> (HullPose, [f64; 3]) {
        let s = self.phys.state(i);
        (HullPose::planar(s.pos[0], s.pos[1], s.psi), [s.vel[0], s.vel[1], 0.0])
    }

    fn record(&self, rec: &mut Recorder, y: &[f64], t: f64) {
        record(rec, &self.phys, &self.motors, y, t);
    }

    /// The vessel's wrench (tracker or command) through thrust allocation, a motor
    /// fault's limits and the motors' lag.
    fn actuate(&mut self, i: usize, a: Actuated, t: f64) -> bool {
        let dt = self.pool.rates.physics_dt;
        if i == 0 {
            self.thrust_step(&a, t);
        }
        let (cmd, clipped) = if a.alive {
            let (t1, t2) = if self.thrust.is_some() {
                self.taus_filtered[i]
            } else {
                self.demand(i, a.ob, a.held, t)
            };
            Motors::allocate(self.phys.vessel(i), t1, t2)
        } else {
            ([0.0, 0.0], false)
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
        clipped
    }

    /// The pushes due, then one rapier2d step.
    fn advance(&mut self, t: f64) -> Result<()> {
        if let Some(tb) = &mut self.thrust {
            tb.end_step(t);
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
        plausible(&self.phys, self.pool, t + self.pool.rates.physics_dt)
    }

    fn body_state(&self, i: usize, f: [f64; 3], out: &mut State) {
        let s = self.phys.state(i);
        out.positions.push([s.pos[0], s.pos[1], 0.0]);
        out.velocities.push([s.vel[0], s.vel[1], 0.0]);
        out.headings.push(s.psi);
        out.phi.push([s.pos[0] - f[0], s.pos[1] - f[1], 0.0]);
        out.body_velocity.push([s.u, s.v, s.r]);
        out.thrusts.push(self.motors[i].thrust);
        out.poses.push(HullPose::planar(s.pos[0], s.pos[1], s.psi));
    }

    fn close(&mut self, rec: &mut Recorder) {
        if let Some(tb) = self.thrust.take() {
            rec.thrust_report = Some(tb.finish());
        }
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
