//! Underwater vehicles in a basin, the phases a
//! [`PhysicsDriver`](crate::sim::physics::PhysicsDriver) runs: what motion capture sees
//! of a vehicle (position and yaw; roll and pitch come from the onboard attitude
//! sensor), the held world-velocity reference with a yaw-rate feedforward (the USV law
//! on the horizontal part) from each tick's 3D DGVF velocity, the onboard tracker
//! (surge, sway, heave, yaw), thrust allocation and motor lag at every physics step,
//! the rapier3d step, and the vehicle columns of trajectory.csv.

use crate::engine::tank3d::{euler_zyx, qrot, qrot_t, TankPhysics};
use crate::error::{Error, Result};
use crate::guidance::{path_turn, usv_reference, PathTurn, UsvReference};
use crate::safety::{HullPose, Rotation};
use crate::sim::mocap::Fix;
use crate::sim::onboard::Onboard;
use crate::sim::physics::{Actuated, Filtered, Guided, PhysicsPhases};
use crate::sim::recorder::Recorder;
use crate::sim::shield::Shield;
use crate::sim::trajectory::VehicleSample;
use crate::sim::{Command, State};
use crate::vessel::rov::rov_track;
use crate::vessel::wrap;
use crate::world::{Tank, World};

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

/// The tank plant of a world: its rapier3d world and what each vehicle holds onboard.
pub(crate) struct TankVehicles<'w> {
    world: &'w World,
    tank: &'w Tank,
    phys: TankPhysics,
    /// Held world-velocity reference (3) and its yaw-rate feedforward.
    refs: Vec<([f64; 3], f64)>,
    held_turn: Vec<HeldTurn>,
    /// The reference at the current physics step: world velocity and yaw-rate feedforward.
    now_ref: Vec<([f64; 3], f64)>,
    /// The tracker's speed and yaw-rate caps within the steady envelope (m/s, rad/s).
    caps: (f64, f64),
    /// Actual thrusts per vehicle and thruster (N).
    thrust: Vec<Vec<f64>>,
    cmd: Vec<f64>,
    wrench: Vec<[f64; 6]>,
    /// Whether the last physics step's allocation clipped, per vehicle (recorded).
    clipped: Vec<bool>,
}

impl<'w> TankVehicles<'w> {
    pub(crate) fn new(world: &'w World, tank: &'w Tank, rec: &mut Recorder<'w>) -> Result<Self> {
        let n = world.len();
        let starts: Vec<_> = (0..n)
            .map(|i| {
                let p = world.positions[i];
                (tank.vehicle.clone(), [p[0], p[1], p[2], tank.headings[i]])
            })
            .collect();
        let phys = TankPhysics::new(
            tank.size,
            tank.center,
            tank.rates.physics_dt,
            tank.currents.clone(),
            starts,
        )?;
        rec.traj.vehicles.reserve(rec.times.len() * n);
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
            refs: vec![([0.0; 3], 0.0); n],
            held_turn: vec![HeldTurn::default(); n],
            now_ref: vec![([0.0; 3], 0.0); n],
            caps,
            thrust: vec![vec![0.0; m]; n],
            cmd: vec![0.0; m],
            wrench: vec![[0.0; 6]; n],
            clipped: vec![false; n],
        })
    }

    /// Vehicle i's reference at time t within the tick (docs/model.md, "Underwater
    /// vehicles"): the held velocity's horizontal part turned by the angle its turn rate
    /// has swept since the tick, turn rate and horizontal speed moved on by the path's
    /// change at the onboard ω, the vertical part by the change of f′_z ω̇ there.
    fn turn_reference(&mut self, i: usize, ob: &Onboard, t: f64) -> ([f64; 3], f64) {
        let (v, r_ff) = self.refs[i];
        let h = &mut self.held_turn[i];
        let Some((p0, vz0)) = h.at_tick else {
            return (v, r_ff);
        };
        let q = ob.guide.layout.w(i);
        let (w, wd) = (ob.at(q, ob.weight(t)), ob.f[q]);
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

    /// One sample: true positions with the virtual coordinates, and the vehicle states.
    fn record_sample(&self, rec: &mut Recorder, y: &[f64], t: f64) {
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
    fn tracker(&self, i: usize, held: Option<Command>) -> [f64; 6] {
        let veh = self.phys.vehicle(i);
        let g = &veh.file.tracker;
        let (max_speed, max_yaw_rate) = self.caps;
        let s = self.phys.state(i);
        let up = qrot_t(s.quat, [0.0, 0.0, 1.0]);
        let psi = yaw(s.quat);
        let (ud, rd) = match held {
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
    const DIM: usize = 3;
    const MOCAP_SALT: u64 = 0x7461_6e6b_0000_0001;

    fn len(&self) -> usize {
        self.phys.len()
    }

    /// x, y, z, yaw, and the velocity through the water (world frame).
    fn fix(&self, i: usize) -> Fix {
        let s = self.phys.state(i);
        let vr = qrot(s.quat, [s.nu[0] - s.nu_c[0], s.nu[1] - s.nu_c[1], s.nu[2] - s.nu_c[2]]);
        Fix {
            position: s.pos,
            yaw: yaw(s.quat),
            water_velocity: vr,
        }
    }

    /// The vehicle's fix itself and its velocity over ground.
    fn shield_view(&self, i: usize, ob: &Onboard, _fix: &Fix, _ell: f64) -> ([f64; 3], [f64; 3], f64) {
        let l = ob.guide.layout;
        let y = &ob.y;
        let s = self.phys.state(i);
        let f = self.world.path.eval(y[l.w(i)]).f;
        let d = [y[l.x(i)] - f[0], y[l.x(i) + 1] - f[1], y[l.x(i) + 2] - f[2]];
        (
            [y[l.x(i)], y[l.x(i) + 1], y[l.x(i) + 2]],
            s.vel,
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(),
        )
    }

    /// A filtered velocity is held still over the tick, as a command is.
    fn filtered(&self, sh: &Shield, i: usize) -> Filtered {
        Filtered::Velocity(sh.u[i])
    }

    /// The USV law on the horizontal part of the tick's velocity, its vertical part
    /// held; a velocity held still over the tick keeps no turn rate of the path's.
    fn reference(&mut self, i: usize, g: Guided) {
        let (world, ob, u) = (self.world, g.ob, g.u);
        let l = ob.guide.layout;
        let p = world.path.eval(ob.y[l.w(i)]);
        let s = self.phys.state(i);
        let r: UsvReference = usv_reference(
            [u[0], u[1]],
            &p,
            ob.f[l.w(i)],
            [s.vel[0], s.vel[1]],
            &world.gains(),
            world.direction,
            g.psi_meas,
            yaw(s.quat),
        );
        self.refs[i] = (
            [r.velocity[0], r.velocity[1], u[2]],
            if g.commanded { 0.0 } else { r.turn_rate },
        );
        let w = ob.y[l.w(i)];
        self.held_turn[i] = HeldTurn {
            at_tick: (!g.commanded).then(|| (path_turn(&world.path, w, ob.f[l.w(i)]), p.df[2] * ob.f[l.w(i)])),
            ..HeldTurn::default()
        };
    }

    fn hull(&self, i: usize) -> (HullPose, [f64; 3]) {
        let s = self.phys.state(i);
        let q = Rotation::from_xyzw(s.quat[0], s.quat[1], s.quat[2], s.quat[3]);
        (HullPose { p: s.pos, q }, s.vel)
    }

    fn record(&self, rec: &mut Recorder, y: &[f64], t: f64) {
        self.record_sample(rec, y, t);
    }

    /// The tracker's wrench (or a command's) through allocation and the motors' lag; a
    /// broken vehicle's thrusters stop (it drifts and rises or sinks).
    fn actuate(&mut self, i: usize, a: Actuated, t: f64) -> bool {
        let dt = self.tank.rates.physics_dt;
        let tm = self.phys.vehicle(i).file.limits.time_constant;
        let clipped = if a.alive {
            self.now_ref[i] = self.turn_reference(i, a.ob, t);
            let tau = self.tracker(i, a.held);
            let clipped = self.phys.vehicle(i).allocate(&tau, &mut self.cmd);
            // first-order motor lag, exact over the step for a held command
            let k = if tm > 0.0 { 1.0 - (-dt / tm).exp() } else { 1.0 };
            for (f, c) in self.thrust[i].iter_mut().zip(&self.cmd) {
                *f += k * (c - *f);
            }
            clipped
        } else {
            self.thrust[i].iter_mut().for_each(|f| *f = 0.0);
            false
        };
        self.clipped[i] = clipped;
        self.wrench[i] = self.phys.vehicle(i).wrench(&self.thrust[i]);
        clipped
    }

    /// One rapier3d step.
    fn advance(&mut self, t: f64) -> Result<()> {
        self.phys.step(&self.wrench);
        self.plausible(t + self.tank.rates.physics_dt)
    }

    fn body_state(&self, i: usize, f: [f64; 3], out: &mut State) {
        let s = self.phys.state(i);
        out.positions.push(s.pos);
        out.velocities.push(s.vel);
        out.headings.push(yaw(s.quat));
        out.attitude.push(euler_zyx(s.quat));
        out.phi.push([s.pos[0] - f[0], s.pos[1] - f[1], s.pos[2] - f[2]]);
        out.body_velocity
            .push([s.nu[0] - s.nu_c[0], s.nu[1] - s.nu_c[1], s.nu[5]]);
        let q = Rotation::from_xyzw(s.quat[0], s.quat[1], s.quat[2], s.quat[3]);
        out.poses.push(HullPose { p: s.pos, q });
    }
}
