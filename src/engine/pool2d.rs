//! The pool plant on rapier2d: one dynamic rigid body per hull, four fixed walls,
//! and the hydrodynamic force that makes each body obey its vessel's identified
//! model on the velocity relative to the water (docs/model.md, "Pool vessels"; see
//! [`crate::vessel::model`]).
//!
//! Covered: building the pool, stepping the physics with given (τ₁, τ₂), reading and
//! setting vessel states, contacts as Rapier resolves them. Not covered: guidance,
//! trackers and motors (`sim`, `vessel`), measured clearance (`safety`).
//!
//! Physics in f32 (Rapier), forces computed in f64. Rapier integrates
//! v ← v + dt F/m over n substeps and moves the body with the substeps' velocities,
//! so positions and heading lead the trapezoid integral of the velocities by dt/(2n)
//! (n = 4: an eighth of a step); the body velocities (u, v) are taken in the heading
//! less that lead ([`PoolPhysics::position_lead`]), the frame that keeps the model's
//! coupling terms exact. The force of each step is evaluated at the model's predicted
//! mid-step state (u, v, r, ψ, p advanced by dt/2), which makes the velocity update
//! second order, so a vessel follows the identified model to well under a centimetre
//! at the default 200 Hz (tests/pool_model.rs) and a trial's log obeys its l₁…l₇ to
//! 10⁻⁴ (tests/identify.rs). `open_water` builds the same plant without walls.
//! Knows nothing of DGVF.

use super::PhysicsError;
use crate::vessel::current::Current;
use crate::vessel::model::Vessel;
use rapier2d::prelude::*;

/// Coefficient of restitution of hulls and walls (Rapier combines two by their mean):
/// the normal relative speed after an impact is this fraction of the speed before.
/// A light plastic hull bounces little; tests/contact_physics.rs measures it.
pub const HULL_RESTITUTION: f64 = 0.2;

/// Coulomb friction coefficient of hulls and walls (wet plastic on plastic or tile).
pub const HULL_FRICTION: f64 = 0.3;

/// One vessel's state read from the physics (f64).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VesselState {
    /// Position of the body origin (m).
    pub pos: [f64; 2],
    /// Heading ψ (rad), Rapier's rotation (in (−π, π]).
    pub psi: f64,
    /// World-frame velocity over ground (m/s).
    pub vel: [f64; 2],
    /// Yaw rate r (rad/s).
    pub r: f64,
    /// Surge relative to the water (m/s), in the frame of
    /// [`PoolPhysics::position_lead`]'s trapezoid heading.
    pub u: f64,
    /// Sway relative to the water (m/s), in that frame.
    pub v: f64,
}

/// The pool: walls, hulls, currents.
pub struct PoolPhysics {
    world: PhysicsWorld,
    bodies: Vec<RigidBodyHandle>,
    /// Rapier colliders of the hulls, one per vessel.
    pub hull_colliders: Vec<ColliderHandle>,
    /// Rapier colliders of the four walls.
    pub wall_colliders: Vec<ColliderHandle>,
    vessels: Vec<Vessel>,
    currents: Vec<Current>,
    /// Physics step (s).
    pub dt: f64,
    /// Simulated time (s).
    t: f64,
    /// External forces per vessel (N, world frame); empty: none.
    push: Vec<[f64; 2]>,
    /// Each vessel's [`VesselState`], refreshed whenever a body or `t` changes: a tick
    /// reads it about five times per vessel and physics step, and each read would
    /// otherwise redo two rotations and a current lookup.
    states: Vec<VesselState>,
}

#[inline]
fn rot(psi: f64, x: [f64; 2]) -> [f64; 2] {
    let (s, c) = psi.sin_cos();
    [c * x[0] - s * x[1], s * x[0] + c * x[1]]
}

#[inline]
fn rot_t(psi: f64, x: [f64; 2]) -> [f64; 2] {
    let (s, c) = psi.sin_cos();
    [c * x[0] + s * x[1], -s * x[0] + c * x[1]]
}

impl PoolPhysics {
    /// A pool of `size` (m) centred at `center`, with vessels at poses (x, y, ψ).
    ///
    /// Panics if a hull outline spans no polygon in f32; validated vessels never do
    /// (their outlines are convex, non-degenerate and at least a millimetre across).
    /// Runs use [`PoolPhysics::try_new`].
    pub fn new(
        size: [f64; 2],
        center: [f64; 2],
        dt: f64,
        currents: Vec<Current>,
        vessels: Vec<(Vessel, [f64; 3])>,
    ) -> Self {
        match Self::try_new(size, center, dt, currents, vessels) {
            Ok(p) => p,
            Err(e) => panic!("{e}"),
        }
    }

    /// As [`PoolPhysics::new`], with an error naming the vessel whose outline Rapier
    /// cannot turn into a convex collider.
    pub fn try_new(
        size: [f64; 2],
        center: [f64; 2],
        dt: f64,
        currents: Vec<Current>,
        vessels: Vec<(Vessel, [f64; 3])>,
    ) -> Result<Self, PhysicsError> {
        Self::build(Some((size, center)), dt, currents, vessels)
    }

    /// Vessels in open water: the same bodies and forces as [`PoolPhysics::try_new`],
    /// without walls (manoeuvring trials, `crate::trial`).
    pub fn open_water(dt: f64, currents: Vec<Current>, vessels: Vec<(Vessel, [f64; 3])>) -> Result<Self, PhysicsError> {
        Self::build(None, dt, currents, vessels)
    }

    fn build(
        walls: Option<([f64; 2], [f64; 2])>,
        dt: f64,
        currents: Vec<Current>,
        vessels: Vec<(Vessel, [f64; 3])>,
    ) -> Result<Self, PhysicsError> {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters = IntegrationParameters {
            dt: dt as f32,
            ..Default::default()
        };
        let mut wall_colliders = Vec::new();
        if let Some((size, center)) = walls {
            let (hx, hy) = (0.5 * size[0], 0.5 * size[1]);
            let th = 0.5_f64;
            for (cx, cy, ex, ey) in [
                (center[0], center[1] + hy + th, hx + 2.0 * th, th),
                (center[0], center[1] - hy - th, hx + 2.0 * th, th),
                (center[0] + hx + th, center[1], th, hy + 2.0 * th),
                (center[0] - hx - th, center[1], th, hy + 2.0 * th),
            ] {
                let c = ColliderBuilder::cuboid(ex as f32, ey as f32)
                    .translation(Vector::new(cx as f32, cy as f32))
                    .friction(HULL_FRICTION as f32)
                    .restitution(HULL_RESTITUTION as f32)
                    .build();
                wall_colliders.push(world.colliders.insert(c));
            }
        }
        let mut bodies = Vec::new();
        let mut hull_colliders = Vec::new();
        let mut vs = Vec::new();
        for (k, (v, pose)) in vessels.into_iter().enumerate() {
            let rb = RigidBodyBuilder::dynamic()
                .translation(Vector::new(pose[0] as f32, pose[1] as f32))
                .rotation(pose[2] as f32)
                .can_sleep(false)
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    v.file.mass as f32,
                    v.file.yaw_inertia as f32,
                ))
                .build();
            let h = world.bodies.insert(rb);
            let pts: Vec<Vector> = v
                .outline
                .iter()
                .map(|p| Vector::new(p[0] as f32, p[1] as f32))
                .collect();
            let builder = ColliderBuilder::convex_hull(&pts).ok_or_else(|| PhysicsError::Outline {
                vessel: k + 1,
                name: v.file.name.clone(),
                outline: v.outline.clone(),
            })?;
            let c = builder
                .density(0.0)
                .friction(HULL_FRICTION as f32)
                .restitution(HULL_RESTITUTION as f32)
                .user_data(k as u128)
                .build();
            let ch = world.colliders.insert_with_parent(c, h, &mut world.bodies);
            bodies.push(h);
            hull_colliders.push(ch);
            vs.push(v);
        }
        let mut phys = PoolPhysics {
            world,
            bodies,
            hull_colliders,
            wall_colliders,
            vessels: vs,
            currents,
            dt,
            t: 0.0,
            push: Vec::new(),
            states: Vec::new(),
        };
        phys.refresh();
        Ok(phys)
    }

    /// Simulated time (s).
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Number of vessels.
    pub fn len(&self) -> usize {
        self.bodies.len()
    }
    /// Whether the pool has no vessel.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// Fraction of a step by which the bodies' positions and headings lead the trapezoid
    /// integral of their velocities: Rapier applies a step's force over n substeps, so
    /// x advances by dt ((n − 1)/(2n) v(t) + (n + 1)/(2n) v(t + dt)), 1/(2n) of a step
    /// beyond the trapezoid rule (n = 4 by default: 1/8).
    pub fn position_lead(&self) -> f64 {
        0.5 / self.world.integration_parameters.num_solver_iterations.max(1) as f64
    }

    /// The heading in whose frame the body's velocities are taken (and the model's rates
    /// applied): Rapier's heading less its lead over the trapezoid integral of the yaw
    /// rate ([`PoolPhysics::position_lead`]). In Rapier's own heading the coupling terms
    /// were off by l₆ dt/8 in l₇ (0.3 % at 200 Hz); in this frame a trial's log obeys
    /// the model to 10⁻⁵ (tests/identify.rs).
    #[inline]
    fn velocity_frame(&self, psi: f64, r: f64) -> f64 {
        psi - self.position_lead() * self.dt * r
    }

    /// Vessel i's model, hull and tracker.
    pub fn vessel(&self, i: usize) -> &Vessel {
        &self.vessels[i]
    }

    /// Sum of the currents: velocity and material acceleration for a point moving at `pdot`.
    #[inline]
    pub fn current(&self, p: [f64; 2], t: f64, pdot: [f64; 2]) -> ([f64; 2], [f64; 2]) {
        crate::vessel::current::sum_currents(&self.currents, p, t, pdot)
    }

    /// Vessel i's state.
    pub fn state(&self, i: usize) -> VesselState {
        self.states[i]
    }

    /// Recompute every vessel's state from its body and `t`.
    fn refresh(&mut self) {
        self.states.clear();
        for i in 0..self.bodies.len() {
            let s = self.compute_state(i);
            self.states.push(s);
        }
    }

    fn compute_state(&self, i: usize) -> VesselState {
        let rb = &self.world.bodies[self.bodies[i]];
        let p = rb.translation();
        let v = rb.linvel();
        let pos = [p.x as f64, p.y as f64];
        let vel = [v.x as f64, v.y as f64];
        let psi = rb.rotation().angle() as f64;
        let (vc, _) = self.current(pos, self.t, vel);
        let rel = rot_t(
            self.velocity_frame(psi, rb.angvel() as f64),
            [vel[0] - vc[0], vel[1] - vc[1]],
        );
        VesselState {
            pos,
            psi,
            vel,
            r: rb.angvel() as f64,
            u: rel[0],
            v: rel[1],
        }
    }

    /// Set vessel i's velocity over ground (m/s, world frame) and yaw rate (rad/s), e.g.
    /// to start a trial or an impact test at speed.
    pub fn set_velocity(&mut self, i: usize, vel: [f64; 2], r: f64) {
        let rb = &mut self.world.bodies[self.bodies[i]];
        rb.set_linvel(Vector::new(vel[0] as f32, vel[1] as f32), true);
        rb.set_angvel(r as f32, true);
        self.states[i] = self.compute_state(i);
    }

    /// An external force on vessel i (N, world frame, at its centre), applied at every
    /// step until changed: an impulsive push.
    pub fn set_push(&mut self, i: usize, force: [f64; 2]) {
        if self.push.len() < self.bodies.len() {
            self.push.resize(self.bodies.len(), [0.0; 2]);
        }
        if let Some(p) = self.push.get_mut(i) {
            *p = force;
        }
    }

    /// Apply (τ₁, τ₂) to every vessel for one step and advance the physics by dt.
    pub fn step(&mut self, taus: &[(f64, f64)]) {
        let (dt, t) = (self.dt, self.t);
        for i in 0..self.bodies.len() {
            let s = self.state(i);
            let ves = &self.vessels[i];
            let (tau1, tau2) = taus[i];
            // model state predicted to mid-step
            let d = ves.model_rates(s.u, s.v, s.r, tau1, tau2);
            let (um, vm, rm) = (s.u + 0.5 * dt * d[0], s.v + 0.5 * dt * d[1], s.r + 0.5 * dt * d[2]);
            let psim = self.velocity_frame(s.psi, s.r) + 0.5 * dt * s.r;
            let pm = [s.pos[0] + 0.5 * dt * s.vel[0], s.pos[1] + 0.5 * dt * s.vel[1]];
            let (vc, _) = self.current(pm, t + 0.5 * dt, s.vel);
            let wm = rot(psim, [um, vm]);
            let velm = [wm[0] + vc[0], wm[1] + vc[1]];
            let (_, ac) = self.current(pm, t + 0.5 * dt, velm);
            let f = ves.body_force(um, vm, rm, tau1, tau2);
            let m = ves.file.mass;
            let acb = rot_t(psim, ac);
            let fw = rot(psim, [f[0] + m * acb[0], f[1] + m * acb[1]]);
            let rb = &mut self.world.bodies[self.bodies[i]];
            rb.reset_forces(true);
            rb.reset_torques(true);
            let fw = match self.push.get(i) {
                Some(p) => [fw[0] + p[0], fw[1] + p[1]],
                None => fw,
            };
            rb.add_force(Vector::new(fw[0] as f32, fw[1] as f32), true);
            rb.add_torque(f[2] as f32, true);
        }
        // contacts are measured exactly by the safety monitor: Rapier's collision events
        // start at its prediction distance, not at a touch
        self.world.step();
        self.t += dt;
        self.refresh();
    }
}
