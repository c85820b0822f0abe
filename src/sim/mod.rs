//! The simulation loop, one for every plant, and the stepping API on top of it.
//!
//! Each guidance tick: sense (motion capture, with noise and latency, for vessels) →
//! guidance (the laws of [`crate::guidance`]) → plant steps (the ODE of single
//! integrators, or physics steps of vessels) → safety (hull clearance at every plant
//! step) → record (samples at the world's sampling rate). [`run`] is that loop to the
//! end; [`Simulation`] lets a caller drive it a tick at a time, read the [`State`] and
//! give chosen robots its own [`Command`]s.
//!
//! Covered: stepping, sensing, recording, the Claim 4 gap monitor. Not covered: the
//! laws (`guidance`), the engines (`engine`), the metrics of a finished run (`analysis`).
//!
//! The plants: `single.rs` steps single integrators (one ODE of plant and guidance).
//! The physics-stepped plants share one driver, `physics.rs` (step counters, commands,
//! the onboard virtual coordinates of `onboard.rs`, the motion capture of `mocap.rs`,
//! guidance, hull checks, recording); `pool.rs` and `tank.rs` are only their phases
//! (what motion capture sees, reference law, actuators, physics step, recorded columns).
//! A new physics-stepped plant is one such file. `recorder.rs` turns plant steps into
//! samples, `shield.rs` is the barrier filter in the loop, `trajectory.rs` the samples.
//!
//! ```
//! use platoon::{Command, Simulation};
//! let world = platoon::load_world(std::path::Path::new("worlds/si-circle.ron"), None)?;
//! let mut sim = Simulation::new(&world)?;
//! sim.advance_to(2.0)?;
//! let s = sim.state();
//! assert!((s.t - 2.0).abs() < 1e-9 && s.omega.len() == world.len());
//! // robot 1 drives itself toward the origin for one tick, the others keep DGVF
//! let x = s.positions[0];
//! sim.set_commands(&[0], &[Command::Velocity([-x[0], -x[1], 0.0])])?;
//! sim.step()?;
//! let run = sim.finish()?;
//! assert_eq!(run.trajectory.robots, world.len());
//! # Ok::<(), platoon::Error>(())
//! ```

pub(crate) mod mocap;
pub(crate) mod onboard;
pub(crate) mod physics;
pub(crate) mod pool;
pub(crate) mod recorder;
pub(crate) mod shield;
pub(crate) mod single;
pub(crate) mod tank;
pub(crate) mod trajectory;
pub use trajectory::{Overlap, RobotSample, Trajectory, VehicleSample, VesselSample};

use crate::engine::integrator::Stats;
use crate::engine::kinematic::Kinematic;
use crate::error::{Error, Result};
use crate::world::World;
use recorder::Recorder;

/// A finished run.
#[derive(Clone, Debug)]
pub struct Run {
    /// The recorded samples.
    pub trajectory: Trajectory,
    /// Work of the ODE integrator (single integrators: the whole system; vessels: the
    /// onboard virtual coordinates).
    pub stats: Stats,
    /// Pool runs: per vessel, the fraction of physics steps (while alive) with a motor
    /// command clipped by its thrust limits.
    pub saturated_fraction: Vec<f64>,
    /// Hull clearance, when the world has hulls.
    pub safety: Option<crate::safety::SafetyReport>,
    /// What the barrier safety filter did, when the world has one.
    pub barrier: Option<crate::safety::BarrierReport>,
}

/// Run a world on its plant to the end; `progress(t)` after each guidance tick.
pub fn run(world: &World, progress: &mut dyn FnMut(f64)) -> Result<Run> {
    let mut sim = Simulation::new(world)?;
    while !sim.done() {
        sim.step()?;
        progress(sim.time());
    }
    sim.finish()
}

/// [`run`] for a single-integrator world (kept for callers of earlier versions).
pub fn run_kinematic(world: &World, progress: &mut dyn FnMut(f64)) -> Result<Run> {
    run(world, progress)
}

/// A command from outside for one robot, replacing its built-in guidance for the next
/// tick (give it again each tick to keep control).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// Desired velocity over ground (m/s, world frame): a single integrator moves at
    /// it (plus the world's disturbance); a vessel takes it in place of the DGVF
    /// velocity, through the USV guidance law and its tracker.
    Velocity([f64; 3]),
    /// Vessels: desired surge (m/s) and yaw rate (rad/s), held by the onboard tracker.
    SurgeYawRate {
        /// Surge speed (m/s).
        surge: f64,
        /// Yaw rate (rad/s, counter-clockwise).
        yaw_rate: f64,
    },
    /// Vessels: the generalised forces themselves, through thrust allocation and the
    /// motors (N, N·m).
    Wrench {
        /// Surge force τ₁ (N).
        tau1: f64,
        /// Yaw moment τ₂ (N·m).
        tau2: f64,
    },
    /// Tank vehicles: body-frame velocity through the water (FLU: surge forward, sway
    /// to port, heave up, m/s) and yaw rate (rad/s, counter-clockwise), held by the
    /// vehicle's tracker; roll and pitch are levelled as always.
    BodyVelocity {
        /// Surge u (m/s).
        surge: f64,
        /// Sway v (m/s, to port).
        sway: f64,
        /// Heave w (m/s, up).
        heave: f64,
        /// Yaw rate r (rad/s).
        yaw_rate: f64,
    },
}

/// What a [`Simulation`] shows of its robots at the current time (one entry per robot,
/// in the world's order; 2D worlds have z = 0).
#[derive(Clone, Debug, Default)]
pub struct State {
    /// Time (s).
    pub t: f64,
    /// Positions (m).
    pub positions: Vec<[f64; 3]>,
    /// Velocities over ground (m/s).
    pub velocities: Vec<[f64; 3]>,
    /// Headings (rad): a vessel's ψ; for single integrators the direction of the
    /// velocity in the x–y plane (0 at rest).
    pub headings: Vec<f64>,
    /// Virtual path coordinates ω.
    pub omega: Vec<f64>,
    /// Their rates ω̇ (1/s).
    pub omega_dot: Vec<f64>,
    /// Estimates ω̂ of the virtual target's ω*.
    pub omega_hat: Vec<f64>,
    /// Path errors φ = x − f(ω) (m).
    pub phi: Vec<[f64; 3]>,
    /// Whether each robot still works (not broken down).
    pub alive: Vec<bool>,
    /// Vessels: surge, sway (m/s) and yaw rate (rad/s) through the water; empty for
    /// single integrators.
    pub body_velocity: Vec<[f64; 3]>,
    /// Vessels: motor thrusts, left and right (N); empty for single integrators.
    pub thrusts: Vec<[f64; 2]>,
    /// Tank vehicles: roll, pitch, yaw (rad; ZYX Euler angles of body to world, as in
    /// trajectory.csv); empty for other plants.
    pub attitude: Vec<[f64; 3]>,
    /// Smallest hull clearance of each robot to another hull or a wall (m, negative
    /// when they overlap; +∞ alone in open water), when the world has hulls; empty
    /// otherwise.
    pub clearance: Vec<f64>,
    /// Hull poses behind `clearance`.
    poses: Vec<crate::safety::HullPose>,
}

impl State {
    fn clear(&mut self, t: f64, n: usize) {
        self.t = t;
        for v in [
            &mut self.positions,
            &mut self.velocities,
            &mut self.phi,
            &mut self.body_velocity,
            &mut self.attitude,
        ] {
            v.clear();
            v.reserve(n);
        }
        for v in [
            &mut self.headings,
            &mut self.omega,
            &mut self.omega_dot,
            &mut self.omega_hat,
            &mut self.clearance,
        ] {
            v.clear();
            v.reserve(n);
        }
        self.alive.clear();
        self.thrusts.clear();
        self.poses.clear();
    }
}

/// What the loop asks of a plant: single integrators implement it themselves, the
/// physics-stepped plants through their one driver, [`physics::Physics`]. A plant owns
/// its engine and its sensing; it hands every plant step to the [`Recorder`] (safety,
/// samples).
pub(crate) trait Stepper {
    /// Current time (s).
    fn time(&self) -> f64;
    /// Whether the run has ended (t_end, or a stop at the safety radius).
    fn done(&self) -> bool;
    /// One guidance tick: sense, guide, step the plant to the next tick.
    fn tick(&mut self, rec: &mut Recorder) -> Result<()>;
    /// The robots at [`Stepper::time`].
    fn state(&self, rec: &Recorder, out: &mut State);
    /// Replace robot `robot`'s guidance for the next tick.
    fn command(&mut self, robot: usize, cmd: Command) -> Result<()>;
    /// Called once by [`Simulation::finish`]: a run ended before its end checks and
    /// records the current instant (plants whose steps already did, nothing).
    fn close(&mut self, _rec: &mut Recorder) {}
    /// The integrator's work and the per-vessel saturated fractions.
    fn finish(&self) -> (Stats, Vec<f64>);
}

/// A command refused unless every number in it is finite.
pub(crate) fn finite_command(robot: usize, cmd: Command) -> Result<Command> {
    let finite = match cmd {
        Command::Velocity(v) => v.iter().all(|x| x.is_finite()),
        Command::SurgeYawRate { surge, yaw_rate } => surge.is_finite() && yaw_rate.is_finite(),
        Command::Wrench { tau1, tau2 } => tau1.is_finite() && tau2.is_finite(),
        Command::BodyVelocity {
            surge,
            sway,
            heave,
            yaw_rate,
        } => [surge, sway, heave, yaw_rate].iter().all(|x| x.is_finite()),
    };
    if finite {
        Ok(cmd)
    } else {
        Err(Error::Command(format!("robot {}: {cmd:?} is not finite", robot + 1)))
    }
}

/// A world being simulated, one guidance tick at a time. [`run`] and the sweeps use
/// it; a caller can read the state between ticks and replace the guidance of chosen
/// robots. The outputs of a run stepped without commands are those of [`run`].
pub struct Simulation<'w> {
    world: &'w World,
    rec: Recorder<'w>,
    plant: Box<dyn Stepper + Send + 'w>,
}

impl<'w> Simulation<'w> {
    /// Set up a world at t = 0 (the first sample and hull check are taken).
    pub fn new(world: &'w World) -> Result<Self> {
        let (layout, has_est) = Kinematic::layout_of(world);
        let times = sample_times(world.time.t_end, world.time.sample_rate_hz);
        let mut traj = Trajectory::new(world.len(), world.dim);
        traj.times.reserve(times.len());
        traj.samples.reserve(times.len() * world.len());
        let mut rec = Recorder::new(world, layout, has_est, times, traj);
        let plant: Box<dyn Stepper + Send + 'w> = match &world.plant {
            crate::world::Plant::SingleIntegrator => Box::new(single::SingleIntegrators::new(world, &mut rec)?),
            crate::world::Plant::Pool(p) => {
                let plant = pool::PoolVessels::new(world, p, &mut rec)?;
                Box::new(physics::Physics::new(world, plant, p.rates, &p.mocap, &mut rec))
            }
            crate::world::Plant::Tank(t) => {
                let plant = tank::TankVehicles::new(world, t, &mut rec)?;
                Box::new(physics::Physics::new(world, plant, t.rates, &t.mocap, &mut rec))
            }
        };
        Ok(Simulation { world, rec, plant })
    }

    /// The world simulated.
    pub fn world(&self) -> &'w World {
        self.world
    }

    /// Current time (s).
    pub fn time(&self) -> f64 {
        self.plant.time()
    }

    /// Whether the run has ended: t_end reached, or stopped at the safety radius.
    pub fn done(&self) -> bool {
        self.plant.done()
    }

    /// Seconds between guidance ticks: the guidance period of pool worlds, the
    /// sampling period of single-integrator worlds.
    pub fn tick_period(&self) -> f64 {
        self.world.plant.tick_period(self.world.time.sample_rate_hz)
    }

    /// Advance one guidance tick (nothing once [`Simulation::done`]).
    pub fn step(&mut self) -> Result<()> {
        if !self.plant.done() {
            self.plant.tick(&mut self.rec)?;
        }
        Ok(())
    }

    /// Advance tick by tick until the time reaches `t` (or the run ends).
    pub fn advance_to(&mut self, t: f64) -> Result<()> {
        while !self.done() && self.time() < t - 1e-9 * t.abs().max(1.0) {
            self.step()?;
        }
        Ok(())
    }

    /// The robots now.
    pub fn state(&self) -> State {
        let mut s = State::default();
        self.state_into(&mut s);
        s
    }

    /// [`Simulation::state`] into a buffer (no allocation once it has grown).
    pub fn state_into(&self, out: &mut State) {
        self.plant.state(&self.rec, out);
        if let Some(m) = &self.rec.safety {
            m.clearances(&out.poses, &mut out.clearance);
        }
    }

    /// Replace the guidance of `robots` (0-based) by `commands` for the next tick.
    pub fn set_commands(&mut self, robots: &[usize], commands: &[Command]) -> Result<()> {
        if robots.len() != commands.len() {
            return Err(Error::Command(format!(
                "{} robots but {} commands",
                robots.len(),
                commands.len()
            )));
        }
        for (k, &i) in robots.iter().enumerate() {
            if i >= self.world.len() {
                return Err(Error::Command(format!(
                    "robot index {i} is out of range: the world has {} robots (0-based indices)",
                    self.world.len()
                )));
            }
            if let Some(j) = robots[..k].iter().position(|&r| r == i) {
                return Err(Error::Command(format!(
                    "robot {i} is given twice (commands {j} and {k}): one command per robot and tick"
                )));
            }
            command_in_range(i, &commands[k])?;
            if matches!(commands[k], Command::BodyVelocity { .. })
                && !matches!(self.world.plant, crate::world::Plant::Tank(_))
            {
                return Err(Error::Command(format!(
                    "robot {i}: BodyVelocity is for tank vehicles; this world's robots take Velocity{}",
                    if matches!(self.world.plant, crate::world::Plant::Pool(_)) {
                        ", SurgeYawRate or Wrench"
                    } else {
                        ""
                    }
                )));
            }
        }
        for (&i, &c) in robots.iter().zip(commands) {
            self.plant.command(i, c)?;
        }
        Ok(())
    }

    /// End the run here (or at once, if done) and return what [`run`] returns.
    pub fn finish(mut self) -> Result<Run> {
        self.plant.close(&mut self.rec);
        let safety = recorder::finish_safety(&mut self.rec)?;
        let t_end = self.plant.time();
        let barrier = match self.rec.shield.take() {
            Some(s) => Some(s.finish(t_end)),
            None => self.rec.thrust_report.take(),
        };
        let (stats, saturated_fraction) = self.plant.finish();
        Ok(Run {
            trajectory: self.rec.traj,
            stats,
            saturated_fraction,
            safety,
            barrier,
        })
    }
}

/// Largest |speed| of a command (m/s) and |yaw rate| (rad/s): the tracker caps a vessel
/// file may set; beyond them the physics' f32 overflows before any cap acts.
pub const MAX_COMMAND_SPEED: f64 = 100.0;
/// Largest |yaw rate| of a command (rad/s).
pub const MAX_COMMAND_YAW_RATE: f64 = 100.0;
/// Largest |τ₁| (N) or |τ₂| (N·m) of a wrench command: a motor's thrust limit.
pub const MAX_COMMAND_FORCE: f64 = 1e6;

/// A command's numbers finite and within the limits above, for every plant; the error
/// names the robot and the field.
fn command_in_range(i: usize, c: &Command) -> Result<()> {
    let fields: Vec<(&str, f64, f64, &str)> = match *c {
        Command::Velocity(v) => (0..3)
            .map(|k| {
                (
                    ["velocity[0]", "velocity[1]", "velocity[2]"][k],
                    v[k],
                    MAX_COMMAND_SPEED,
                    "m/s",
                )
            })
            .collect(),
        Command::SurgeYawRate { surge, yaw_rate } => vec![
            ("surge", surge, MAX_COMMAND_SPEED, "m/s"),
            ("yaw_rate", yaw_rate, MAX_COMMAND_YAW_RATE, "rad/s"),
        ],
        Command::Wrench { tau1, tau2 } => vec![
            ("tau1", tau1, MAX_COMMAND_FORCE, "N"),
            ("tau2", tau2, MAX_COMMAND_FORCE, "N·m"),
        ],
        Command::BodyVelocity {
            surge,
            sway,
            heave,
            yaw_rate,
        } => vec![
            ("surge", surge, MAX_COMMAND_SPEED, "m/s"),
            ("sway", sway, MAX_COMMAND_SPEED, "m/s"),
            ("heave", heave, MAX_COMMAND_SPEED, "m/s"),
            ("yaw_rate", yaw_rate, MAX_COMMAND_YAW_RATE, "rad/s"),
        ],
    };
    for (name, x, most, unit) in fields {
        if !x.is_finite() {
            return Err(Error::Command(format!(
                "robot {i}: {name} = {x} is not a finite number"
            )));
        }
        if x.abs() > most {
            return Err(Error::Command(format!(
                "robot {i}: {name} = {} {unit} is not allowed; |{name}| ≤ {} {unit} (the largest a tracker may ask for; beyond it the physics overflows)",
                crate::error::num(x),
                crate::error::num(most)
            )));
        }
    }
    Ok(())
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

// A Simulation moves between threads (the Python front steps many on a thread pool).
const _: fn() = || {
    fn is_send<T: Send>() {}
    is_send::<Simulation<'static>>();
};
