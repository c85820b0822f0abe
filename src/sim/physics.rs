//! The one driver of every physics-stepped plant (pool vessels, tank vehicles), after
//! rapier's `PhysicsPipeline`: [`PhysicsDriver`] owns what every such plant has (the
//! step counters, the done flag, the command buffers, the onboard virtual coordinates,
//! the motion capture, the nominal velocities, the saturation counts) and splits a
//! guidance tick into phases; the plant, passed into [`PhysicsDriver::tick`], answers
//! the few questions that differ through [`PhysicsPhases`] (what motion capture sees,
//! its reference law, its actuators and physics step, its recorded columns).
//! [`Physics`] pairs the two as the loop's [`Stepper`]. A new plant is one file with
//! its `PhysicsPhases`.
//!
//! A tick: sense (every physics step) → breakdowns → guidance (at the tick's first
//! step: fixes, DGVF with the observer, the barrier filter, the plant's references,
//! the virtual coordinates over the tick) → hull check and record → actuate and step,
//! from this tick's first physics step to the next tick's (the last step, at t_end, is
//! only observed).

use crate::engine::integrator::Stats;
use crate::error::Result;
use crate::guidance::path_following;
use crate::safety::HullPose;
use crate::sim::mocap::{Fix, MotionCapture};
use crate::sim::onboard::Onboard;
use crate::sim::recorder::Recorder;
use crate::sim::shield::Shield;
use crate::sim::{finite_command, Command, State, Stepper};
use crate::world::{MocapSpec, Rates, World};

/// What a plant makes of a velocity the barrier filter changed.
pub(crate) enum Filtered {
    /// Hold this command over the tick (in place of the robot's own).
    Command(Command),
    /// Take this velocity, held still over the tick as a command is.
    Velocity([f64; 3]),
}

/// What the driver lends a plant's phase about one body at a guidance tick.
pub(crate) struct Guided<'a, 'w> {
    /// The onboard virtual coordinates (positions at the tick's fixes).
    pub(crate) ob: &'a Onboard<'w>,
    /// The measured heading (rad), with its noise.
    pub(crate) psi_meas: f64,
    /// The body's velocity for the tick (world frame, m/s; 0 beyond the plant's `DIM`).
    pub(crate) u: [f64; 3],
    /// Whether `u` is held still over the tick (a command, or the filter's).
    pub(crate) commanded: bool,
}

/// What the driver lends a plant's phase about one body at a physics step.
pub(crate) struct Actuated<'a, 'w> {
    /// The onboard virtual coordinates.
    pub(crate) ob: &'a Onboard<'w>,
    /// Whether the body still works (a broken one's thrusters stop).
    pub(crate) alive: bool,
    /// The command held over the tick, if any.
    pub(crate) held: Option<Command>,
    /// Every body's held command (a plant that filters all bodies' actuators at once
    /// reads the others').
    pub(crate) held_all: &'a [Option<Command>],
    /// The motion capture (a plant's filter may read every body's latest fix).
    pub(crate) mocap: &'a MotionCapture,
}

/// The phases in which physics-stepped plants differ; the [`PhysicsDriver`] runs them.
pub(crate) trait PhysicsPhases {
    /// Position coordinates the bodies move in (2: planar; 3).
    const DIM: usize;
    /// Salt of the seed of the plant's motion-capture noise.
    const MOCAP_SALT: u64;
    /// The bodies.
    fn len(&self) -> usize;
    /// What motion capture sees of body i now.
    fn fix(&self, i: usize) -> Fix;
    /// The barrier filter's view of body i at the tick: the measured position of the
    /// point it steers, that point's velocity over ground, |φ| at the onboard ω.
    fn shield_view(&self, i: usize, ob: &Onboard, fix: &Fix, look_ahead: f64) -> ([f64; 3], [f64; 3], f64);
    /// What body i does with the velocity the filter gave it (in `sh.u[i]`).
    fn filtered(&self, sh: &Shield, i: usize) -> Filtered;
    /// Body i's references for the tick.
    fn reference(&mut self, i: usize, g: Guided);
    /// Body i's hull pose and velocity over ground now.
    fn hull(&self, i: usize) -> (HullPose, [f64; 3]);
    /// One sample at time t: the true positions with the virtual coordinates `y`, and
    /// the plant's own columns.
    fn record(&self, rec: &mut Recorder, y: &[f64], t: f64);
    /// Body i's tracker, allocation and motors at time t; whether the allocation
    /// clipped (false for a broken body).
    fn actuate(&mut self, i: usize, a: Actuated, t: f64) -> bool;
    /// One physics step from time t, refused when it left the plausible range.
    fn advance(&mut self, t: f64) -> Result<()>;
    /// Body i's part of the state now; `f` the path point at its ω.
    fn body_state(&self, i: usize, f: [f64; 3], out: &mut State);
    /// The run closes: leave what the plant kept for the report in `rec`.
    fn close(&mut self, _rec: &mut Recorder) {}
}

/// What every physics-stepped plant keeps over a run.
pub(crate) struct PhysicsDriver<'w> {
    world: &'w World,
    rates: Rates,
    /// The robots' onboard virtual coordinates.
    ob: Onboard<'w>,
    mocap: MotionCapture,
    /// The physics step under way, and the run's number of them.
    step: usize,
    total: usize,
    done: bool,
    /// Commands for the next tick, and those held during the tick under way.
    pending: Vec<Option<Command>>,
    held: Vec<Option<Command>>,
    /// Each body's velocity for the tick and whether it is held still (a command).
    nominal: Vec<([f64; 3], bool)>,
    /// Per body: physics steps with a clipped allocation, and working physics steps.
    sat: Vec<u64>,
    alive_steps: Vec<u64>,
}

impl<'w> PhysicsDriver<'w> {
    /// A run of `world` at `rates` with motion capture `mocap` (its noise seeded with
    /// `salt`) at t = 0.
    pub(crate) fn new(world: &'w World, rates: Rates, mocap: &MocapSpec, salt: u64, rec: &mut Recorder<'w>) -> Self {
        let n = world.len();
        PhysicsDriver {
            world,
            rates,
            ob: Onboard::new(world, rec),
            mocap: MotionCapture::new(world, &rates, mocap, salt),
            step: 0,
            total: (world.time.t_end / rates.physics_dt).round() as usize,
            done: false,
            pending: vec![None; n],
            held: vec![None; n],
            nominal: vec![([0.0; 3], false); n],
            sat: vec![0; n],
            alive_steps: vec![0; n],
        }
    }

    /// Current time (s).
    pub(crate) fn time(&self) -> f64 {
        self.step.min(self.total) as f64 * self.rates.physics_dt
    }

    /// One guidance tick of `plant`, from this tick's first physics step to the next
    /// tick's.
    pub(crate) fn tick<P: PhysicsPhases>(&mut self, plant: &mut P, rec: &mut Recorder) -> Result<()> {
        let (dt, ge, total) = (self.rates.physics_dt, self.rates.guidance_every, self.total);
        std::mem::swap(&mut self.held, &mut self.pending);
        self.pending.iter_mut().for_each(|c| *c = None);
        while !self.done {
            let step = self.step;
            let t = step as f64 * dt;
            self.mocap.observe(plant.len(), |i| plant.fix(i));
            self.ob.events(rec, t, dt);
            if step.is_multiple_of(ge) && step < total && !self.guide(plant, rec, t)? {
                self.done = true;
                break;
            }
            self.observe(plant, rec, t);
            if step == total {
                self.done = true;
                break;
            }
            self.actuate(plant, t)?;
            self.step += 1;
            if self.step.is_multiple_of(ge) && self.step < total {
                break;
            }
        }
        Ok(())
    }

    /// The guidance tick at time t: fixes into the virtual state, DGVF (with the
    /// observer's estimate subtracted) per body, the barrier filter, the plant's
    /// references, then the virtual coordinates over the tick. Returns false when the
    /// run stops at the safety radius.
    fn guide<P: PhysicsPhases>(&mut self, plant: &mut P, rec: &mut Recorder, t: f64) -> Result<bool> {
        let n = self.world.len();
        let l = self.ob.guide.layout;
        for i in 0..n {
            if self.ob.guide.alive[i] {
                let p = self.mocap.position(i, P::DIM);
                self.ob.guide.set_position(&mut self.ob.y, i, &p);
            }
        }
        self.ob.rates(t)?;
        for i in 0..n {
            rec.wdot[i] = self.ob.f[l.w(i)];
            if self.ob.guide.alive[i] {
                self.nominal[i] = self.nominal_velocity::<P>(i);
            }
        }
        if let Some(sh) = &mut rec.shield {
            self.filter(plant, sh, t);
        }
        for i in 0..n {
            if self.ob.guide.alive[i] {
                let q = l.x(i);
                let psi_meas = self.mocap.heading(i, &self.ob.y[q..q + P::DIM]);
                let (u, commanded) = self.nominal[i];
                let g = Guided {
                    ob: &self.ob,
                    psi_meas,
                    u,
                    commanded,
                };
                plant.reference(i, g);
            }
        }
        let t_next = (t + self.rates.tick_period()).min(self.world.time.t_end);
        if !self.ob.integrate(rec, t, t_next)? {
            plant.record(rec, &self.ob.y, t);
            return Ok(false);
        }
        Ok(true)
    }

    /// Body i's velocity for the tick: DGVF from its fix with the observer's estimate
    /// subtracted, or the command given from outside (then true).
    fn nominal_velocity<P: PhysicsPhases>(&mut self, i: usize) -> ([f64; 3], bool) {
        let (world, dim) = (self.world, P::DIM);
        let l = self.ob.guide.layout;
        let y = &self.ob.y;
        let p = world.path.eval(y[l.w(i)]);
        let pf = path_following(&p, &y[l.x(i)..l.x(i) + dim], &world.gains(), world.direction, dim);
        let mut u = pf.u;
        if let Some(obs) = &mut self.ob.eso {
            // disturbance observer: the body's own motion through the water (its
            // onboard log and heading) is the known input, so d̂ is the current's drift
            let moved = self
                .mocap
                .moved(i, self.rates.guidance_every, self.rates.physics_dt, dim);
            let d = obs.update(i, &y[l.x(i)..l.x(i) + dim], moved.as_ref().map(|m| &m[..dim]));
            for j in 0..dim {
                u[j] -= d[j];
            }
        }
        match self.held[i] {
            Some(Command::Velocity(v)) => {
                let mut v = v;
                v[dim..].iter_mut().for_each(|x| *x = 0.0);
                (v, true)
            }
            _ => (u, false),
        }
    }

    /// The barrier filter at time t: its view of the tick (the plant's measured points,
    /// headings, the nominal velocities of the bodies it steers: working, on DGVF or a
    /// velocity command), then what each body makes of a velocity it changed.
    fn filter<P: PhysicsPhases>(&mut self, plant: &P, sh: &mut Shield, t: f64) {
        let ell = sh.look_ahead();
        for i in 0..self.world.len() {
            let fix = self.mocap.fix(i);
            let (position, velocity, phi) = plant.shield_view(i, &self.ob, fix, ell);
            sh.positions[i] = position;
            sh.velocities[i] = velocity;
            sh.headings[i] = fix.yaw;
            sh.phi[i] = phi;
            sh.controlled[i] = self.ob.guide.alive[i]
                && !matches!(
                    self.held[i],
                    Some(Command::SurgeYawRate { .. } | Command::Wrench { .. } | Command::BodyVelocity { .. })
                );
            sh.u[i] = self.nominal[i].0;
        }
        sh.apply(t);
        for i in 0..self.world.len() {
            if sh.changed[i] {
                match plant.filtered(sh, i) {
                    Filtered::Command(c) => {
                        self.held[i] = Some(c);
                        self.nominal[i].1 = true;
                    }
                    Filtered::Velocity(u) => self.nominal[i] = (u, true),
                }
            }
        }
    }

    /// Hull check (on the poses the trajectory records) and recording at time t.
    fn observe<P: PhysicsPhases>(&mut self, plant: &P, rec: &mut Recorder, t: f64) {
        let l = self.ob.guide.layout;
        // the virtual state between ticks, interpolated from the tick's integration
        let a = self.ob.weight(t);
        if rec.safety.is_some() {
            rec.poses.clear();
            rec.omegas.clear();
            rec.xdot.clear();
            for i in 0..self.world.len() {
                let (pose, velocity) = plant.hull(i);
                rec.poses.push(pose);
                rec.xdot.push(velocity);
                rec.omegas.push(self.ob.at(l.w(i), a));
            }
            if let Some(m) = &mut rec.safety {
                m.tick(t, &rec.poses, &rec.xdot, &rec.omegas);
            }
        }
        if rec.next < rec.times.len() && t >= rec.times[rec.next] - 0.5 * self.rates.physics_dt {
            self.ob.interpolate(a);
            plant.record(rec, &self.ob.y_rec, t);
            rec.next += 1;
        }
    }

    /// Every body's actuators (counting the working steps and the clipped ones), then
    /// one physics step from time t.
    fn actuate<P: PhysicsPhases>(&mut self, plant: &mut P, t: f64) -> Result<()> {
        for i in 0..self.world.len() {
            let alive = self.ob.guide.alive[i];
            let a = Actuated {
                ob: &self.ob,
                alive,
                held: self.held[i],
                held_all: &self.held,
                mocap: &self.mocap,
            };
            let clipped = plant.actuate(i, a, t);
            if alive {
                self.alive_steps[i] += 1;
                self.sat[i] += u64::from(clipped);
            }
        }
        plant.advance(t)
    }
}

/// A physics-stepped plant and its driver: the loop's [`Stepper`].
pub(crate) struct Physics<'w, P> {
    driver: PhysicsDriver<'w>,
    plant: P,
}

impl<'w, P: PhysicsPhases> Physics<'w, P> {
    /// `plant` driven at `rates` with motion capture `mocap`, at t = 0.
    pub(crate) fn new(world: &'w World, plant: P, rates: Rates, mocap: &MocapSpec, rec: &mut Recorder<'w>) -> Self {
        Physics {
            driver: PhysicsDriver::new(world, rates, mocap, P::MOCAP_SALT, rec),
            plant,
        }
    }
}

impl<P: PhysicsPhases> Stepper for Physics<'_, P> {
    fn time(&self) -> f64 {
        self.driver.time()
    }

    fn done(&self) -> bool {
        self.driver.done
    }

    fn tick(&mut self, rec: &mut Recorder) -> Result<()> {
        self.driver.tick(&mut self.plant, rec)
    }

    fn state(&self, _rec: &Recorder, out: &mut State) {
        let d = &self.driver;
        let n = d.world.len();
        let t = d.time();
        out.clear(t, n);
        for i in 0..n {
            let (omega, wdot, hat) = d.ob.virtual_state(i, t);
            self.plant.body_state(i, d.world.path.eval(omega).f, out);
            out.omega.push(omega);
            out.omega_dot.push(wdot);
            out.omega_hat.push(hat);
            out.alive.push(d.ob.guide.alive[i]);
        }
    }

    fn command(&mut self, robot: usize, cmd: Command) -> Result<()> {
        self.driver.pending[robot] = Some(finite_command(robot, cmd)?);
        Ok(())
    }

    fn close(&mut self, rec: &mut Recorder) {
        if !self.driver.done {
            // a run finished between ticks: its current instant is checked and recorded
            let t = self.driver.time();
            self.driver.observe(&self.plant, rec, t);
        }
        self.plant.close(rec);
    }

    fn finish(&self) -> (Stats, Vec<f64>) {
        let d = &self.driver;
        (d.ob.ode.stats, saturated_fraction(&d.sat, &d.alive_steps))
    }
}

/// Per body, the fraction of its working physics steps with a clipped actuator command.
fn saturated_fraction(sat: &[u64], alive_steps: &[u64]) -> Vec<f64> {
    sat.iter()
        .zip(alive_steps)
        .map(|(&s, &a)| if a > 0 { s as f64 / a as f64 } else { 0.0 })
        .collect()
}
