//! The tank plant on rapier3d: one never-sleeping rigid body per underwater vehicle
//! in a basin (four walls, a floor and the free surface as fixed colliders), and the
//! force and moment that make each body obey its vehicle's 6-DOF model (see
//! [`crate::vessel::rov`]). Knows nothing of DGVF.
//!
//! How the model is imposed: each step the model's ν̇ is evaluated at the predicted
//! mid-step state (ν and the attitude advanced by dt/2: explicit midpoint, second
//! order in ν), giving ν' = ν + dt ν̇ at the step's end. The body is given the
//! world-frame velocities that Rapier's own pose update (R' = exp(dt ω') R,
//! x' = x + dt v') turns into exactly ν' in the body frame: ω' = R ν'_ang and
//! v' = R' ν'_lin. This is the impulse m Δv, I Δω of the model's forces over the step,
//! applied at its start; gyroscopic forces are off, so Rapier adds no C_RB of its own,
//! and contacts act on top. Added mass enters through the mass matrix M_RB + M_A (an
//! effective mass: the ν̇-dependent added-mass force is moved to the left-hand side),
//! so no acceleration lags by a step. Forces instead of velocities would rotate the
//! frame with the step's start ω and drift the energy of a tumble by 0.6 % in 20 s.
//!
//! Physics in f32 (Rapier), the model in f64.

use super::PhysicsError;
use crate::vessel::current::Current;
use crate::vessel::rov::Vehicle;
use rapier3d::prelude::*;

/// Coefficient of restitution of hulls and walls.
pub const TANK_RESTITUTION: f64 = 0.2;
/// Coulomb friction of hulls and walls.
pub const TANK_FRICTION: f64 = 0.3;

/// One vehicle's state read from the physics (f64).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VehicleState {
    /// Position of the centre of gravity (m, world).
    pub pos: [f64; 3],
    /// Attitude as a unit quaternion (x, y, z, w), body to world.
    pub quat: [f64; 4],
    /// Velocity over ground (m/s, world).
    pub vel: [f64; 3],
    /// Angular velocity (rad/s, world).
    pub angvel: [f64; 3],
    /// ν: body-frame linear and angular velocity.
    pub nu: [f64; 6],
    /// The water's velocity at the vehicle, in the body frame (m/s).
    pub nu_c: [f64; 3],
}

/// Rotate `v` by the quaternion q = (x, y, z, w).
#[inline]
pub fn qrot(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
    // v + 2w (u × v) + 2 u × (u × v), u = (x, y, z)
    let t = [
        2.0 * (y * v[2] - z * v[1]),
        2.0 * (z * v[0] - x * v[2]),
        2.0 * (x * v[1] - y * v[0]),
    ];
    [
        v[0] + w * t[0] + (y * t[2] - z * t[1]),
        v[1] + w * t[1] + (z * t[0] - x * t[2]),
        v[2] + w * t[2] + (x * t[1] - y * t[0]),
    ]
}

/// Rotate `v` by the inverse of q.
#[inline]
pub fn qrot_t(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    qrot([-q[0], -q[1], -q[2], q[3]], v)
}

/// Roll, pitch, yaw (rad) of the unit quaternion q = (x, y, z, w), body to world: the
/// ZYX Euler angles, R = R_z(yaw) R_y(pitch) R_x(roll). Yaw is the heading of the body
/// x axis (as `qrot(q, e_x)` gives it); pitch in [−π/2, π/2], finite at gimbal lock.
pub fn euler_zyx(q: [f64; 4]) -> [f64; 3] {
    let bx = qrot(q, [1.0, 0.0, 0.0]);
    let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
    // R₂₁ and R₂₂: the world z components of the body y and z axes
    let r21 = 2.0 * (y * z + w * x);
    let r22 = 1.0 - 2.0 * (x * x + y * y);
    [r21.atan2(r22), (-bx[2]).clamp(-1.0, 1.0).asin(), bx[1].atan2(bx[0])]
}

/// q advanced by the world angular velocity ω over dt (first order, renormalised).
#[inline]
fn qadvance(q: [f64; 4], w: [f64; 3], dt: f64) -> [f64; 4] {
    // q̇ = ½ (ω, 0) ⊗ q with ω in the world frame
    let (x, y, z, s) = (q[0], q[1], q[2], q[3]);
    let h = 0.5 * dt;
    let d = [
        h * (w[0] * s + w[1] * z - w[2] * y),
        h * (w[1] * s + w[2] * x - w[0] * z),
        h * (w[2] * s + w[0] * y - w[1] * x),
        h * (-w[0] * x - w[1] * y - w[2] * z),
    ];
    let n = [x + d[0], y + d[1], z + d[2], s + d[3]];
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2] + n[3] * n[3]).sqrt();
    [n[0] / l, n[1] / l, n[2] / l, n[3] / l]
}

/// exp(dt ω) ⊗ q: q turned about the world axis ω by dt|ω|.
#[inline]
fn qexp(q: [f64; 4], w: [f64; 3], dt: f64) -> [f64; 4] {
    let n = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    if n * dt < 1e-12 {
        return q;
    }
    let (sn, c) = (0.5 * n * dt).sin_cos();
    let a = [sn * w[0] / n, sn * w[1] / n, sn * w[2] / n, c];
    // a ⊗ q
    [
        a[3] * q[0] + a[0] * q[3] + a[1] * q[2] - a[2] * q[1],
        a[3] * q[1] - a[0] * q[2] + a[1] * q[3] + a[2] * q[0],
        a[3] * q[2] + a[0] * q[1] - a[1] * q[0] + a[2] * q[3],
        a[3] * q[3] - a[0] * q[0] - a[1] * q[1] - a[2] * q[2],
    ]
}

#[inline]
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The basin: walls, floor, surface, vehicles, currents.
pub struct TankPhysics {
    world: PhysicsWorld,
    bodies: Vec<RigidBodyHandle>,
    vehicles: Vec<Vehicle>,
    currents: Vec<Current>,
    /// Physics step (s).
    pub dt: f64,
    /// Simulated time (s).
    t: f64,
    /// Each vehicle's [`VehicleState`], refreshed whenever a body or `t` changes (a
    /// tick reads it several times per vehicle and physics step).
    states: Vec<VehicleState>,
}

impl TankPhysics {
    /// A basin of `size` = (x, y, depth) m centred at `center`: the free surface at
    /// z = center.z + depth/2, the floor at center.z − depth/2, with vehicles at
    /// (x, y, z, yaw). Errors name a vehicle that does not fit.
    pub fn new(
        size: [f64; 3],
        center: [f64; 3],
        dt: f64,
        currents: Vec<Current>,
        vehicles: Vec<(Vehicle, [f64; 4])>,
    ) -> Result<Self, PhysicsError> {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters = IntegrationParameters {
            dt: dt as f32,
            ..Default::default()
        };
        let (hx, hy, d) = (0.5 * size[0], 0.5 * size[1], size[2]);
        let th = 0.5_f64;
        let (cx, cy, zc) = (center[0], center[1], center[2]);
        for (p, e) in [
            ([cx, cy + hy + th, zc], [hx + 2.0 * th, th, 0.5 * d + 2.0 * th]),
            ([cx, cy - hy - th, zc], [hx + 2.0 * th, th, 0.5 * d + 2.0 * th]),
            ([cx + hx + th, cy, zc], [th, hy + 2.0 * th, 0.5 * d + 2.0 * th]),
            ([cx - hx - th, cy, zc], [th, hy + 2.0 * th, 0.5 * d + 2.0 * th]),
            ([cx, cy, zc - 0.5 * d - th], [hx + 2.0 * th, hy + 2.0 * th, th]),
            ([cx, cy, zc + 0.5 * d + th], [hx + 2.0 * th, hy + 2.0 * th, th]),
        ] {
            let c = ColliderBuilder::cuboid(e[0] as f32, e[1] as f32, e[2] as f32)
                .translation(Vector::new(p[0] as f32, p[1] as f32, p[2] as f32))
                .friction(TANK_FRICTION as f32)
                .restitution(TANK_RESTITUTION as f32)
                .build();
            world.colliders.insert(c);
        }
        let mut bodies = Vec::new();
        let mut vs = Vec::new();
        for (k, (v, pose)) in vehicles.into_iter().enumerate() {
            let h = v.file.hull;
            let r = 0.5 * (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
            if r > hx.min(hy).min(0.5 * d) {
                return Err(PhysicsError::DoesNotFit {
                    vehicle: k + 1,
                    name: v.file.name.clone(),
                    hull: h,
                    basin: size,
                });
            }
            let i = v.file.inertia;
            let rb = RigidBodyBuilder::dynamic()
                .translation(Vector::new(pose[0] as f32, pose[1] as f32, pose[2] as f32))
                .rotation(Vector::new(0.0, 0.0, pose[3] as f32))
                .can_sleep(false)
                .gyroscopic_forces_enabled(false)
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    v.file.mass as f32,
                    Vector::new(i[0] as f32, i[1] as f32, i[2] as f32),
                ))
                .build();
            let bh = world.bodies.insert(rb);
            let c = ColliderBuilder::cuboid((0.5 * h[0]) as f32, (0.5 * h[1]) as f32, (0.5 * h[2]) as f32)
                .density(0.0)
                .friction(TANK_FRICTION as f32)
                .restitution(TANK_RESTITUTION as f32)
                .user_data(k as u128)
                .build();
            world.colliders.insert_with_parent(c, bh, &mut world.bodies);
            bodies.push(bh);
            vs.push(v);
        }
        let mut phys = TankPhysics {
            world,
            bodies,
            vehicles: vs,
            currents,
            dt,
            t: 0.0,
            states: Vec::new(),
        };
        phys.refresh();
        Ok(phys)
    }

    /// Simulated time (s).
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Recompute every vehicle's state from its body and `t`.
    fn refresh(&mut self) {
        self.states.clear();
        for i in 0..self.bodies.len() {
            let s = self.compute_state(i);
            self.states.push(s);
        }
    }

    /// Number of vehicles.
    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    /// Whether there is no vehicle.
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// Vehicle i.
    pub fn vehicle(&self, i: usize) -> &Vehicle {
        &self.vehicles[i]
    }

    /// The water's velocity and material acceleration at p (world frame; the planar
    /// kinds act horizontally at every depth).
    fn water(&self, p: [f64; 3], t: f64, vel: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        crate::vessel::current::sum_currents3(&self.currents, p, t, vel)
    }

    /// Vehicle i's state.
    pub fn state(&self, i: usize) -> VehicleState {
        self.states[i]
    }

    fn compute_state(&self, i: usize) -> VehicleState {
        let rb = &self.world.bodies[self.bodies[i]];
        let p = rb.translation();
        let q = rb.rotation();
        let v = rb.linvel();
        let w = rb.angvel();
        let pos = [p.x as f64, p.y as f64, p.z as f64];
        let quat = [q.x as f64, q.y as f64, q.z as f64, q.w as f64];
        let n = (quat.iter().map(|x| x * x).sum::<f64>()).sqrt();
        let quat = [quat[0] / n, quat[1] / n, quat[2] / n, quat[3] / n];
        let vel = [v.x as f64, v.y as f64, v.z as f64];
        let angvel = [w.x as f64, w.y as f64, w.z as f64];
        let vb = qrot_t(quat, vel);
        let wb = qrot_t(quat, angvel);
        let (vc, _) = self.water(pos, self.t, vel);
        VehicleState {
            pos,
            quat,
            vel,
            angvel,
            nu: [vb[0], vb[1], vb[2], wb[0], wb[1], wb[2]],
            nu_c: qrot_t(quat, vc),
        }
    }

    /// Set vehicle i's world velocity and angular velocity (tests, trials).
    pub fn set_velocity(&mut self, i: usize, vel: [f64; 3], angvel: [f64; 3]) {
        let rb = &mut self.world.bodies[self.bodies[i]];
        rb.set_linvel(Vector::new(vel[0] as f32, vel[1] as f32, vel[2] as f32), true);
        rb.set_angvel(Vector::new(angvel[0] as f32, angvel[1] as f32, angvel[2] as f32), true);
        self.states[i] = self.compute_state(i);
    }

    /// Set vehicle i's attitude (unit quaternion x, y, z, w).
    pub fn set_attitude(&mut self, i: usize, q: [f64; 4]) {
        let rb = &mut self.world.bodies[self.bodies[i]];
        rb.set_rotation(
            Rotation::from_xyzw(q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32).normalize(),
            true,
        );
        self.states[i] = self.compute_state(i);
    }

    /// The model's ν̇ for vehicle i at (ν, attitude q, position p, time t) under `tau`.
    fn model(&self, i: usize, nu: &[f64; 6], q: [f64; 4], p: [f64; 3], t: f64, tau: &[f64; 6]) -> [f64; 6] {
        let veh = &self.vehicles[i];
        let vel = qrot(q, [nu[0], nu[1], nu[2]]);
        let (vc, ac) = self.water(p, t, vel);
        let w = [nu[3], nu[4], nu[5]];
        let vcb = qrot_t(q, vc);
        // the water's velocity seen from the rotating body changes as Rᵀ DV/Dt − ω × v_c
        let acb = qrot_t(q, ac);
        let wxv = cross(w, vcb);
        let vcdot = [acb[0] - wxv[0], acb[1] - wxv[1], acb[2] - wxv[2]];
        veh.accel(nu, vcb, vcdot, qrot_t(q, [0.0, 0.0, 1.0]), tau)
    }

    /// Apply the thrust wrenches `taus` (body frame) and advance the physics by dt.
    pub fn step(&mut self, taus: &[[f64; 6]]) {
        let (dt, t) = (self.dt, self.t);
        for i in 0..self.bodies.len() {
            let s = self.state(i);
            let a0 = self.model(i, &s.nu, s.quat, s.pos, t, &taus[i]);
            let mut num = [0.0; 6];
            for k in 0..6 {
                num[k] = s.nu[k] + 0.5 * dt * a0[k];
            }
            let qm = qadvance(s.quat, s.angvel, 0.5 * dt);
            let pm = [
                s.pos[0] + 0.5 * dt * s.vel[0],
                s.pos[1] + 0.5 * dt * s.vel[1],
                s.pos[2] + 0.5 * dt * s.vel[2],
            ];
            let am = self.model(i, &num, qm, pm, t + 0.5 * dt, &taus[i]);
            // ν at the step's end, ν + dt·ν̇(mid); Rapier then moves the body at these
            // velocities: R' = exp(dt ω') R, x' = x + dt v'. With ω' = R ν'_ang (so that
            // R'ᵀω' = Rᵀω' = ν'_ang) and v' = R' ν'_lin, the body-frame velocity Rapier
            // ends with is exactly ν' (contacts act on top).
            let mut nu1 = [0.0; 6];
            for k in 0..6 {
                nu1[k] = s.nu[k] + dt * am[k];
            }
            let w1 = qrot(s.quat, [nu1[3], nu1[4], nu1[5]]);
            let q1 = qexp(s.quat, w1, dt);
            let v1 = qrot(q1, [nu1[0], nu1[1], nu1[2]]);
            let rb = &mut self.world.bodies[self.bodies[i]];
            rb.set_linvel(Vector::new(v1[0] as f32, v1[1] as f32, v1[2] as f32), true);
            rb.set_angvel(Vector::new(w1[0] as f32, w1[1] as f32, w1[2] as f32), true);
        }
        self.world.step();
        self.t += dt;
        self.refresh();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// q₁ ⊗ q₂ (x, y, z, w).
    fn qmul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        [
            a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1],
            a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0],
            a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3],
            a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2],
        ]
    }

    /// The angle about unit axis `k` (0, 1, 2) as a quaternion.
    fn axis(k: usize, a: f64) -> [f64; 4] {
        let mut q = [0.0, 0.0, 0.0, (0.5 * a).cos()];
        q[k] = (0.5 * a).sin();
        q
    }

    /// R_z(yaw) R_y(pitch) R_x(roll) composed from axis rotations gives back its angles,
    /// and a vector rotated by q is the one rotated by the three matrices in turn.
    #[test]
    fn euler_angles_round_trip() {
        for &(r, p, y) in &[
            (0.0, 0.0, 0.0),
            (0.3, -0.2, 1.0),
            (-2.9, 1.2, -3.0),
            (1.0, -1.5, 2.0),
            (0.1, 0.4, std::f64::consts::PI - 1e-9),
        ] {
            let q = qmul(axis(2, y), qmul(axis(1, p), axis(0, r)));
            let e = euler_zyx(q);
            for (a, b) in e.iter().zip([r, p, y]) {
                assert!((a - b).abs() < 1e-12, "{e:?} vs {:?}", [r, p, y]);
            }
            // R_x, then R_y, then R_z applied to a vector by hand
            let v = [0.3, -0.7, 0.5];
            let (sr, cr) = r.sin_cos();
            let (sp, cp) = p.sin_cos();
            let (sy, cy) = y.sin_cos();
            let v1 = [v[0], cr * v[1] - sr * v[2], sr * v[1] + cr * v[2]];
            let v2 = [cp * v1[0] + sp * v1[2], v1[1], -sp * v1[0] + cp * v1[2]];
            let v3 = [cy * v2[0] - sy * v2[1], sy * v2[0] + cy * v2[1], v2[2]];
            let w = qrot(q, v);
            for j in 0..3 {
                assert!((w[j] - v3[j]).abs() < 1e-12);
            }
        }
        // gimbal lock stays finite
        let e = euler_zyx(qmul(axis(2, 0.5), axis(1, std::f64::consts::FRAC_PI_2)));
        assert!(e.iter().all(|x| x.is_finite()) && (e[1] - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
    }
}
