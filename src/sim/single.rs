//! Single integrators: the kinematic plant and its guidance integrated as one stiff
//! ODE (the guidance acts continuously, as in the paper), stepped one tick at a time.
//!
//! A tick is one sampling period. Without commands from outside, ticks do not shorten
//! the integrator's steps (a step may end past the tick; the state at the tick is read
//! from the step's cubic), so a stepped run is the same computation as a whole run.
//! With commands, each tick ends exactly at its end and the integrator restarts there,
//! because the commanded velocities jump.

use crate::engine::integrator::{hermite, hermite_dot, Ode23s, Stats, StiffSystem, Stop};
use crate::engine::kinematic::Kinematic;
use crate::error::{Error, Result};
use crate::guidance::{path_following, Eso};
use crate::safety::HullPose;
use crate::sim::recorder::Recorder;
use crate::sim::{Command, State, Stepper};
use crate::world::World;

/// The single-integrator plant of a world, ready to step.
pub(crate) struct SingleIntegrators<'w> {
    world: &'w World,
    sys: Kinematic<'w>,
    y: Vec<f64>,
    f: Vec<f64>,
    ode: Ode23s,
    t: f64,
    /// Ticks completed.
    ticks: u64,
    period: f64,
    /// Index of the next breakdown event.
    next_event: usize,
    /// Observer, its period and the index of its next update.
    eso: Option<(Eso, f64, usize)>,
    /// ∫(commanded velocity) dt per robot since the last observer update.
    moved: Vec<[f64; 3]>,
    /// End of the integration segment under way (next event, observer update or t_end).
    segment_stop: Option<f64>,
    done: bool,
    /// The last accepted step reaching the tick's end: (t0, y0, f0, t1, y1, f1), to read
    /// the state at the tick from its cubic.
    last: (f64, Vec<f64>, Vec<f64>, f64, Vec<f64>, Vec<f64>),
    /// Commands for the next tick, per robot.
    pending: Vec<Option<[f64; 3]>>,
    commanded: bool,
}

impl<'w> SingleIntegrators<'w> {
    pub(crate) fn new(world: &'w World, rec: &mut Recorder<'w>) -> Result<Self> {
        let sys = Kinematic::new(world);
        let y = sys.initial_state();
        let len = sys.len();
        let mut f = vec![0.0; len];
        let mut sys = sys;
        rec.segment(&sys.alive, &sys.order);
        sys.rhs(0.0, &y, &mut f).map_err(|b| Error::Simulation {
            t: 0.0,
            msg: format!(
                "robots {} and {} start at or inside the safety radius",
                b.pair.0 + 1,
                b.pair.1 + 1
            ),
        })?;
        rec.step(0.0, &y, &f, 0.0, &y, &f);
        let h_max = world.time.max_step;
        let mut ode = Ode23s::new(len, world.time.rtol, world.time.atol, h_max);
        ode.max_steps = world.solver_step_budget();
        let n = world.len();
        Ok(SingleIntegrators {
            world,
            last: (0.0, y.clone(), f.clone(), 0.0, y.clone(), f.clone()),
            sys,
            y,
            f,
            ode,
            t: 0.0,
            ticks: 0,
            period: 1.0 / world.time.sample_rate_hz,
            next_event: 0,
            eso: world.observer.map(|(w0, dt)| (Eso::new(n, w0, dt), dt, 0usize)),
            moved: vec![[0.0; 3]; n],
            segment_stop: None,
            done: world.time.t_end <= 0.0,
            pending: vec![None; n],
            commanded: false,
        })
    }

    /// Start a segment: observer update when due; the segment ends at the next event,
    /// observer update or t_end.
    fn open_segment(&mut self) -> f64 {
        let (world, t) = (self.world, self.t);
        if let Some((obs, dt, k)) = &mut self.eso {
            if t >= *k as f64 * *dt - 1e-9 {
                let l = self.sys.layout;
                for i in 0..world.len() {
                    if !self.sys.alive[i] {
                        continue;
                    }
                    let m = (*k > 0).then_some(&self.moved[i][..l.dim]);
                    self.sys.compensation[i] = obs.update(i, &self.y[l.x(i)..l.x(i) + l.dim], m);
                    self.moved[i] = [0.0; 3];
                }
                *k += 1;
                self.ode.restart();
            }
        }
        let next_obs = self.eso.as_ref().map_or(f64::INFINITY, |(_, dt, k)| *k as f64 * dt);
        world
            .breakdowns
            .get(self.next_event)
            .map_or(world.time.t_end, |e| e.0.clamp(t, world.time.t_end))
            .min(next_obs.max(t))
    }

    /// End a segment: apply the breakdowns due.
    fn close_segment(&mut self, rec: &mut Recorder) {
        while let Some((te, ids)) = self.world.breakdowns.get(self.next_event) {
            if *te > self.t {
                break;
            }
            self.sys.break_down(ids, &self.y);
            self.ode.restart();
            self.next_event += 1;
        }
        rec.segment(&self.sys.alive, &self.sys.order);
    }

    /// The integrator found no step that keeps a pair above r: record it and stop.
    fn stop_at_safety_radius(&mut self, rec: &mut Recorder, ts: f64, blocked: crate::guidance::Blocked) {
        rec.stop_at_safety_radius(ts, blocked);
        // at r the repulsion is singular and the field may be undefined there:
        // then the last recorded rates stand for the final sample
        let field = self.sys.rhs(ts, &self.y, &mut self.f).is_ok();
        if field {
            let l = self.sys.layout;
            rec.wdot.iter_mut().enumerate().for_each(|(i, v)| *v = self.f[l.w(i)]);
        }
        rec.sample(ts, &self.y);
        // the closest moment of the run gets its hull check too
        rec.monitor_stop(ts, &self.y, field.then_some(&self.f[..]));
        self.last = (ts, self.y.clone(), self.f.clone(), ts, self.y.clone(), self.f.clone());
        self.t = ts;
        self.done = true;
    }

    /// Advance within the open segment to `pause` (or the segment's end).
    fn advance(&mut self, rec: &mut Recorder, stop: f64, pause: f64) -> Result<()> {
        let world = self.world;
        let observing = self.eso.is_some();
        let (moved, last) = (&mut self.moved, &mut self.last);
        let res = self.ode.advance_until(
            &mut self.sys,
            &mut self.t,
            &mut self.y,
            stop,
            pause,
            |t0, y0, f0, t1, y1, f1| {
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
                if t1 >= pause || t1 >= stop {
                    last.0 = t0;
                    last.1.copy_from_slice(y0);
                    last.2.copy_from_slice(f0);
                    last.3 = t1;
                    last.4.copy_from_slice(y1);
                    last.5.copy_from_slice(f1);
                }
                Ok(())
            },
        );
        match res {
            Ok(()) => Ok(()),
            Err(Stop::SafetyRadius { t: ts, blocked }) => {
                self.stop_at_safety_radius(rec, ts, blocked);
                Ok(())
            }
            Err(Stop::Failure { t: ts, msg }) => Err(Error::Simulation { t: ts, msg }),
        }
    }

    /// The barrier filter at the tick: every working robot's velocity (DGVF at the state
    /// now, or its command) filtered and held over the tick as a command (docs/model.md,
    /// "Barrier safety filter": exact for single integrators).
    fn shield(&mut self, sh: &mut crate::sim::shield::Shield) {
        let (w, l) = (self.world, self.sys.layout);
        for i in 0..w.len() {
            let x = &self.y[l.x(i)..l.x(i) + l.dim];
            let p = w.path.eval(self.y[l.w(i)]);
            let pf = path_following(&p, x, &w.gains(), w.direction, l.dim);
            let mut pos = [0.0; 3];
            pos[..l.dim].copy_from_slice(x);
            sh.positions[i] = pos;
            // the velocity now, from the last accepted step (0 at the start)
            let mut v = [0.0; 3];
            if self.last.3 == self.t {
                for j in 0..l.dim {
                    v[j] = self.last.5[l.x(i) + j];
                }
            }
            sh.velocities[i] = v;
            sh.phi[i] = pf.phi.iter().map(|v| v * v).sum::<f64>().sqrt();
            sh.controlled[i] = self.sys.alive[i];
            let mut u = [0.0; 3];
            for j in 0..l.dim {
                u[j] = pf.u[j] - self.sys.compensation[i][j];
            }
            sh.u[i] = self.pending[i].unwrap_or(u);
        }
        sh.apply(self.t);
        for i in 0..w.len() {
            if self.sys.alive[i] {
                self.pending[i] = Some(sh.u[i]);
            }
        }
    }

    /// Time the current tick ends.
    fn tick_end(&self) -> f64 {
        ((self.ticks + 1) as f64 * self.period).min(self.world.time.t_end)
    }
}

impl Stepper for SingleIntegrators<'_> {
    fn time(&self) -> f64 {
        if self.done {
            self.t
        } else {
            (self.ticks as f64 * self.period).min(self.t)
        }
    }

    fn done(&self) -> bool {
        self.done
    }

    fn tick(&mut self, rec: &mut Recorder) -> Result<()> {
        let mut target = self.tick_end();
        if let Some(sh) = &mut rec.shield {
            self.shield(sh);
        }
        let commanded = self.pending.iter().any(Option::is_some);
        if commanded || self.commanded {
            // commanded velocities jump at tick boundaries: integrate exactly to them.
            // After a tick without commands the integrator may be past this tick's end:
            // the commands then hold from its time to the next tick boundary.
            while commanded && target <= self.t && target < self.world.time.t_end {
                self.ticks += 1;
                target = self.tick_end();
            }
            for i in 0..self.pending.len() {
                self.sys.set_command(i, self.pending[i].take());
            }
            self.ode.restart();
            self.commanded = commanded;
        }
        while !self.done && self.t < target {
            let stop = match self.segment_stop {
                Some(s) => s,
                None => {
                    let s = self.open_segment();
                    self.segment_stop = Some(s);
                    s
                }
            };
            let stop_here = if self.commanded { stop.min(target) } else { stop };
            self.advance(rec, stop_here, target)?;
            if self.done {
                break;
            }
            if self.t >= stop {
                self.close_segment(rec);
                self.segment_stop = None;
            }
            if self.t >= self.world.time.t_end {
                self.done = true;
            }
        }
        self.ticks += 1;
        if self.t >= self.world.time.t_end {
            self.done = true;
        }
        Ok(())
    }

    fn state(&self, rec: &Recorder, out: &mut State) {
        let l = self.sys.layout;
        let w = self.world;
        let t = self.time();
        let (t0, y0, f0, t1, y1, f1) = &self.last;
        let at = |q: usize| {
            if *t1 > *t0 {
                hermite(*t0, y0[q], f0[q], *t1, y1[q], f1[q], t)
            } else {
                y1[q]
            }
        };
        let rate = |q: usize| {
            if *t1 > *t0 {
                hermite_dot(*t0, y0[q], f0[q], *t1, y1[q], f1[q], t)
            } else {
                f1[q]
            }
        };
        out.clear(t, w.len());
        for i in 0..w.len() {
            let mut x = [0.0; 3];
            let mut v = [0.0; 3];
            for j in 0..l.dim {
                x[j] = at(l.x(i) + j);
                v[j] = rate(l.x(i) + j);
            }
            let omega = at(l.w(i));
            let p = w.path.eval(omega);
            let mut phi = [0.0; 3];
            for j in 0..l.dim {
                phi[j] = x[j] - p.f[j];
            }
            let hat = if self.sys.has_estimator_states() {
                at(l.hat(i))
            } else {
                w.omega_star0 + w.direction * t
            };
            out.positions.push(x);
            out.velocities.push(v);
            out.headings.push(v[1].atan2(v[0]));
            out.omega.push(omega);
            out.omega_dot.push(rate(l.w(i)));
            out.omega_hat.push(hat);
            out.phi.push(phi);
            out.alive.push(self.sys.alive[i]);
            out.poses.push(HullPose::along(x, v, rec.prev_attitude.get(i).copied()));
        }
    }

    fn command(&mut self, robot: usize, cmd: Command) -> Result<()> {
        match cmd {
            Command::Velocity(v) => {
                if !v.iter().all(|x| x.is_finite()) {
                    return Err(Error::Command(format!(
                        "robot {}: the velocity must be finite",
                        robot + 1
                    )));
                }
                self.pending[robot] = Some(v);
                Ok(())
            }
            other => Err(Error::Command(format!(
                "robot {}: single integrators take Velocity commands, not {other:?}",
                robot + 1
            ))),
        }
    }

    fn finish(&self) -> (Stats, Vec<f64>) {
        (self.ode.stats, vec![])
    }
}
