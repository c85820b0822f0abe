//! The onboard virtual coordinates of physics-stepped plants (pool vessels, tank
//! vehicles): each robot's (ω, ω̂, ς̂) integrated over a guidance tick with its
//! position held at the motion-capture fix, breakdown events, the disturbance
//! observer, and the linear interpolation of ω between ticks that the recorder and the
//! state read (so the recorded ω̇ is exactly the tick's mean rate).

use crate::engine::integrator::{Ode23s, StiffSystem, Stop};
use crate::engine::kinematic::Kinematic;
use crate::error::{Error, Result};
use crate::guidance::Eso;
use crate::sim::recorder::Recorder;
use crate::world::World;

/// The robots' virtual coordinates over a run.
pub(crate) struct Onboard<'w> {
    world: &'w World,
    /// The guidance system with positions as parameters.
    pub(crate) guide: Kinematic<'w>,
    /// State at the end of the tick under way (at its start before it is integrated).
    pub(crate) y: Vec<f64>,
    /// Rates at the tick's start.
    pub(crate) f: Vec<f64>,
    pub(crate) ode: Ode23s,
    /// State, time and length of the tick under way.
    pub(crate) y_tick: Vec<f64>,
    pub(crate) t_tick: f64,
    pub(crate) tick_len: f64,
    /// Buffer for an interpolated state.
    pub(crate) y_rec: Vec<f64>,
    next_event: usize,
    pub(crate) eso: Option<Eso>,
}

impl<'w> Onboard<'w> {
    pub(crate) fn new(world: &'w World, rec: &mut Recorder<'w>) -> Self {
        let guide = Kinematic::guidance(world);
        let len = guide.len();
        let y = guide.initial_state();
        let h_max = world.time.max_step;
        let mut ode = Ode23s::new(len, world.time.rtol, world.time.atol, h_max);
        ode.max_steps = world.solver_step_budget();
        rec.segment(&guide.alive, &guide.order);
        Onboard {
            world,
            f: vec![0.0; len],
            y_tick: y.clone(),
            y_rec: y.clone(),
            y,
            guide,
            ode,
            t_tick: 0.0,
            tick_len: 0.0,
            next_event: 0,
            eso: world.observer.map(|(w0, dt)| Eso::new(world.len(), w0, dt)),
        }
    }

    /// Breakdowns due at time t (within half a physics step `dt`).
    pub(crate) fn events(&mut self, rec: &mut Recorder, t: f64, dt: f64) {
        while let Some((te, ids)) = self.world.breakdowns.get(self.next_event) {
            if *te > t + 0.5 * dt {
                break;
            }
            self.guide.break_down(ids, &self.y);
            self.ode.restart();
            rec.segment(&self.guide.alive, &self.guide.order);
            self.next_event += 1;
        }
    }

    /// The guidance's rates at the tick's start, with the fixes in place.
    pub(crate) fn rates(&mut self, t: f64) -> Result<()> {
        self.guide.rhs(t, &self.y, &mut self.f).map_err(|b| Error::Simulation {
            t,
            msg: format!(
                "robots {} and {} at or inside the safety radius",
                b.pair.0 + 1,
                b.pair.1 + 1
            ),
        })
    }

    /// Integrate the tick [t, t_next], the recorder watching the ω gaps; false when the
    /// run stops at the safety radius (recorded as such; `y` is where it stopped).
    pub(crate) fn integrate(&mut self, rec: &mut Recorder, t: f64, t_next: f64) -> Result<bool> {
        self.ode.restart();
        self.t_tick = t;
        self.y_tick.copy_from_slice(&self.y);
        let mut tg = t;
        let res = self
            .ode
            .advance(&mut self.guide, &mut tg, &mut self.y, t_next, |_, _, _, t1, y1, _| {
                rec.monitor(t1, y1);
                Ok(())
            });
        match res {
            Ok(()) => {}
            Err(Stop::SafetyRadius { t: ts, blocked }) => {
                rec.stop_at_safety_radius(ts, blocked);
                return Ok(false);
            }
            Err(Stop::Failure { t: ts, msg }) => return Err(Error::Simulation { t: ts, msg }),
        }
        // ω̇ recorded is the tick's mean rate: the recorded ω is linear over the tick
        // (interpolated between ticks), so this is exactly the rate of the recorded ω
        self.tick_len = t_next - t;
        if self.tick_len > 0.0 {
            let l = self.guide.layout;
            for i in 0..self.world.len() {
                rec.wdot[i] = (self.y[l.w(i)] - self.y_tick[l.w(i)]) / self.tick_len;
            }
        }
        Ok(true)
    }

    /// Weight of the tick's end state at time t.
    pub(crate) fn weight(&self, t: f64) -> f64 {
        if self.tick_len > 0.0 {
            ((t - self.t_tick) / self.tick_len).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }

    /// State component q interpolated with weight a.
    #[inline]
    pub(crate) fn at(&self, q: usize, a: f64) -> f64 {
        (1.0 - a) * self.y_tick[q] + a * self.y[q]
    }

    /// `y_rec` := the state interpolated with weight a.
    pub(crate) fn interpolate(&mut self, a: f64) {
        for q in 0..self.y.len() {
            self.y_rec[q] = (1.0 - a) * self.y_tick[q] + a * self.y[q];
        }
    }

    /// Robot i's (ω, ω̇, ω̂) at time t, as the recorder has them.
    pub(crate) fn virtual_state(&self, i: usize, t: f64) -> (f64, f64, f64) {
        let l = self.guide.layout;
        let a = self.weight(t);
        let hat = if self.guide.has_estimator_states() {
            self.at(l.hat(i), a)
        } else {
            self.world.omega_star0 + self.world.direction * t
        };
        let wdot = if self.tick_len > 0.0 {
            (self.y[l.w(i)] - self.y_tick[l.w(i)]) / self.tick_len
        } else {
            0.0
        };
        (self.at(l.w(i), a), wdot, hat)
    }
}
