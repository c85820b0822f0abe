//! The rapier3d tank plant against Fossen's 6-DOF equations written out here, for the
//! BlueROV2 Heavy (vessels/bluerov2-heavy.ron): a fixed-step RK4 of the model, the
//! small-angle roll period, the kinetic energy of a free tumble, the terminal speed.

use platoon::engine::TankPhysics;
use platoon::vessel::Vehicle;
use std::path::Path;

fn bluerov() -> Vehicle {
    Vehicle::load(Path::new("vessels/bluerov2-heavy.ron")).unwrap()
}

fn neutral(mut v: Vehicle) -> Vehicle {
    v.file.volume = v.file.mass / v.file.water_density;
    v
}

fn tank(v: Vehicle, yaw: f64) -> TankPhysics {
    TankPhysics::new(
        [200.0, 200.0, 100.0],
        [0.0, 0.0, -50.0],
        1.0 / 200.0,
        vec![],
        vec![(v, [0.0, 0.0, -50.0, yaw])],
    )
    .unwrap()
}

type V3 = [f64; 3];

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Rotation matrix of a unit quaternion (x, y, z, w): columns are the body axes.
fn matrix(q: [f64; 4]) -> [[f64; 3]; 3] {
    let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

fn mul(r: &[[f64; 3]; 3], v: V3) -> V3 {
    [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

fn mul_t(r: &[[f64; 3]; 3], v: V3) -> V3 {
    [0, 1, 2].map(|i| r[0][i] * v[0] + r[1][i] * v[1] + r[2][i] * v[2])
}

/// The 6-DOF model, body frame FLU, written from Fossen's equations: state
/// (p, q, ν) → its rate. No current.
fn rates(v: &Vehicle, s: &[f64; 13], tau: &[f64; 6]) -> [f64; 13] {
    let f = &v.file;
    let q = [s[3], s[4], s[5], s[6]];
    let r = matrix(q);
    let (lin, ang): (V3, V3) = ([s[7], s[8], s[9]], [s[10], s[11], s[12]]);
    let m = f.mass;
    let (ma, ia) = (f.added_mass, f.inertia);
    let mrb = [m, m, m, ia[0], ia[1], ia[2]];
    // M_RB ν̇ + C_RB ν + M_A ν̇ + C_A ν + D ν + g = τ
    let c_rb_l = cross(ang, [m * lin[0], m * lin[1], m * lin[2]]);
    let c_rb_a = cross(ang, [ia[0] * ang[0], ia[1] * ang[1], ia[2] * ang[2]]);
    let a1 = [ma[0] * lin[0], ma[1] * lin[1], ma[2] * lin[2]];
    let a2 = [ma[3] * ang[0], ma[4] * ang[1], ma[5] * ang[2]];
    let c_a_l = cross(ang, a1);
    let c_a_a = [0, 1, 2].map(|k| cross(lin, a1)[k] + cross(ang, a2)[k]);
    let w = m * f.gravity;
    let b = f.water_density * f.gravity * f.volume;
    let down_b = mul_t(&r, [0.0, 0.0, -1.0]);
    // restoring: weight at the CG, buoyancy at r_b, along the world vertical
    let fg = [0, 1, 2].map(|k| (w - b) * down_b[k]);
    let r_b = [
        f.center_of_buoyancy[0],
        -f.center_of_buoyancy[1],
        -f.center_of_buoyancy[2],
    ];
    let mg = cross(r_b, [-b * down_b[0], -b * down_b[1], -b * down_b[2]]);
    let nu = [lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]];
    let mut out = [0.0; 13];
    let pd = mul(&r, lin);
    out[..3].copy_from_slice(&pd);
    // q̇ = ½ q ⊗ (ω_b, 0)
    let (x, y, z, qw) = (q[0], q[1], q[2], q[3]);
    let (p_, q_, r_) = (ang[0], ang[1], ang[2]);
    out[3] = 0.5 * (qw * p_ + y * r_ - z * q_);
    out[4] = 0.5 * (qw * q_ + z * p_ - x * r_);
    out[5] = 0.5 * (qw * r_ + x * q_ - y * p_);
    out[6] = 0.5 * (-x * p_ - y * q_ - z * r_);
    for k in 0..6 {
        let cor = if k < 3 {
            c_rb_l[k] + c_a_l[k]
        } else {
            c_rb_a[k - 3] + c_a_a[k - 3]
        };
        let rest = if k < 3 { fg[k] } else { mg[k - 3] };
        let d = f.linear_damping[k] * nu[k] + f.quadratic_damping[k] * nu[k].abs() * nu[k];
        out[7 + k] = (tau[k] - cor - d + rest) / (mrb[k] + ma[k]);
    }
    out
}

fn rk4(v: &Vehicle, s: &mut [f64; 13], tau: impl Fn(f64) -> [f64; 6], t: f64, h: f64) {
    let add = |a: &[f64; 13], k: &[f64; 13], c: f64| -> [f64; 13] { std::array::from_fn(|i| a[i] + c * k[i]) };
    let k1 = rates(v, s, &tau(t));
    let k2 = rates(v, &add(s, &k1, 0.5 * h), &tau(t + 0.5 * h));
    let k3 = rates(v, &add(s, &k2, 0.5 * h), &tau(t + 0.5 * h));
    let k4 = rates(v, &add(s, &k3, h), &tau(t + h));
    for i in 0..13 {
        s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    let n = (s[3] * s[3] + s[4] * s[4] + s[5] * s[5] + s[6] * s[6]).sqrt();
    s[3..7].iter_mut().for_each(|x| *x /= n);
}

/// Angle between two attitudes (rad).
fn angle(a: [f64; 4], b: [f64; 4]) -> f64 {
    let d = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]).abs().min(1.0);
    2.0 * d.acos()
}

#[test]
fn a_force_profile_moves_the_body_as_rk4_of_the_model() {
    let v = bluerov();
    let tau = |t: f64| {
        [
            20.0 * (0.5 * t).sin(),
            10.0 * (0.3 * t).cos(),
            15.0 * (0.7 * t + 1.0).sin(),
            0.5 * (0.9 * t).sin(),
            0.4 * (1.1 * t).cos(),
            1.0 * (0.4 * t).sin(),
        ]
    };
    let mut phys = tank(v.clone(), 0.3);
    let s0 = phys.state(0);
    let mut s = [0.0; 13];
    s[..3].copy_from_slice(&s0.pos);
    s[3..7].copy_from_slice(&s0.quat);
    let dt = phys.dt;
    let (mut worst_p, mut worst_q) = (0.0f64, 0.0f64);
    for k in 0..4000 {
        let t = k as f64 * dt;
        // the plant holds τ over a step: the reference integrates the same hold
        let held = tau(t);
        phys.step(&[held]);
        for sub in 0..4 {
            rk4(&v, &mut s, |_| held, t + sub as f64 * dt / 4.0, dt / 4.0);
        }
        let st = phys.state(0);
        let dp = (0..3).map(|i| (st.pos[i] - s[i]).powi(2)).sum::<f64>().sqrt();
        worst_p = worst_p.max(dp);
        worst_q = worst_q.max(angle(st.quat, [s[3], s[4], s[5], s[6]]));
    }
    let st = phys.state(0);
    let travel = (0..3).map(|i| (st.pos[i] - s0.pos[i]).powi(2)).sum::<f64>().sqrt();
    eprintln!(
        "RK4 match over 20 s: travel {travel:.3} m, worst position error {worst_p:.2e} m, attitude {worst_q:.2e} rad"
    );
    assert!(travel > 1.0, "the profile should move the vehicle: {travel} m");
    assert!(worst_p < 0.01, "position off by {worst_p} m");
    assert!(worst_q < 0.01, "attitude off by {worst_q} rad");
}

#[test]
fn released_heeled_it_rolls_with_the_small_angle_period_and_rights_itself() {
    let v = neutral(bluerov());
    let f = &v.file;
    let bg = -f.center_of_buoyancy[2]; // FRD z up is −z: 1 cm above
    let w = f.mass * f.gravity;
    let period = 2.0 * std::f64::consts::PI * ((f.inertia[0] + f.added_mass[3]) / (bg * w)).sqrt();
    let mut phys = tank(v, 0.0);
    let heel = 20f64.to_radians();
    phys.set_attitude(0, [(0.5 * heel).sin(), 0.0, 0.0, (0.5 * heel).cos()]);
    let dt = phys.dt;
    let roll = |q: [f64; 4]| {
        let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
        (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y))
    };
    let mut crossings = Vec::new();
    let mut prev = roll(phys.state(0).quat);
    let mut late_max = 0.0f64;
    for k in 1..=(240.0 / dt) as usize {
        phys.step(&[[0.0; 6]]);
        let r = roll(phys.state(0).quat);
        if prev > 0.0 && r <= 0.0 {
            crossings.push(k as f64 * dt - dt * r / (r - prev));
        }
        if k as f64 * dt > 200.0 {
            late_max = late_max.max(r.abs());
        }
        prev = r;
    }
    // small angles: the period of the last oscillations, when the amplitude has decayed
    let n = crossings.len();
    assert!(n > 10, "{crossings:?}");
    let measured = (crossings[n - 1] - crossings[n - 6]) / 5.0;
    eprintln!("roll period {measured:.4} s against {period:.4} s; |roll| after 200 s ≤ {late_max:.2e} rad");
    assert!(
        (measured - period).abs() < 0.05 * period,
        "period {measured} s, small-angle {period} s"
    );
    assert!(
        late_max < 20f64.to_radians() / 4.0,
        "still heeled {late_max} rad after 200 s"
    );
}

#[test]
fn a_free_tumble_keeps_its_kinetic_energy() {
    let mut v = bluerov();
    v.file.linear_damping = [0.0; 6];
    v.file.quadratic_damping = [0.0; 6];
    v.file.gravity = 0.0;
    let mut phys = tank(v.clone(), 0.0);
    phys.set_velocity(0, [0.3, -0.2, 0.1], [0.5, -0.7, 0.9]);
    let ke = |p: &TankPhysics| v.kinetic_energy(&p.state(0).nu);
    let e0 = ke(&phys);
    let mut worst = 0.0f64;
    for _ in 0..4000 {
        phys.step(&[[0.0; 6]]);
        worst = worst.max((ke(&phys) - e0).abs() / e0);
    }
    let w = phys.state(0).nu;
    assert!(w[3].abs() + w[4].abs() + w[5].abs() > 0.1, "still tumbling");
    eprintln!("tumble: kinetic energy within {worst:.2e} (relative) over 20 s");
    assert!(worst < 1e-4, "kinetic energy drifted by {worst:e} (relative)");
}

#[test]
fn constant_surge_thrust_reaches_the_damping_balance() {
    let v = neutral(bluerov());
    let (xl, xq) = (v.file.linear_damping[0], v.file.quadratic_damping[0]);
    let thrust = 60.0;
    let exact = (-xl + (xl * xl + 4.0 * xq * thrust).sqrt()) / (2.0 * xq);
    let mut phys = tank(v, 0.0);
    for _ in 0..(30.0 / phys.dt) as usize {
        phys.step(&[[thrust, 0.0, 0.0, 0.0, 0.0, 0.0]]);
    }
    let u = phys.state(0).nu[0];
    eprintln!("terminal surge {u:.5} m/s, damping balance {exact:.5} m/s");
    assert!(
        (u - exact).abs() < 0.01 * exact,
        "terminal surge {u} m/s, damping balance {exact} m/s"
    );
}

#[test]
fn bad_vehicle_files_are_refused_naming_the_field() {
    let text = std::fs::read_to_string("vessels/bluerov2-heavy.ron").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("mass: 13.5", "mass: -1.0", "mass"),
        ("hull: (0.457, 0.575, 0.254)", "hull: (0.457, 0.0, 0.254)", "hull[1]"),
    ];
    for (from, to, field) in cases {
        let p = dir.path().join("v.ron");
        std::fs::write(&p, text.replace(from, to)).unwrap();
        let e = Vehicle::load(&p).unwrap_err().to_string();
        assert!(e.contains(field) && e.contains("v.ron"), "{e}");
    }
    // no vertical thrusters: heave cannot be produced
    let mut flat = String::new();
    for l in text.lines() {
        if !(l.contains("direction: (0.0, 0.0,")) {
            flat.push_str(l);
            flat.push('\n');
        }
    }
    let p = dir.path().join("flat.ron");
    std::fs::write(&p, flat).unwrap();
    let e = Vehicle::load(&p).unwrap_err().to_string();
    assert!(e.contains("thrusters") && e.contains("heave"), "{e}");
    // a basin smaller than the hull
    let e = TankPhysics::new(
        [0.3, 0.3, 0.3],
        [0.0, 0.0, -0.15],
        0.005,
        vec![],
        vec![(bluerov(), [0.0, 0.0, -0.15, 0.0])],
    )
    .err()
    .unwrap();
    assert!(
        matches!(e, platoon::engine::PhysicsError::DoesNotFit { vehicle: 1, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("does not fit"), "{e}");
}

/// With `tracker.level_rate` λ the tracker holds roll level: released at 20° of heel
/// and asked for no motion, the roll follows the critically damped φ₀(1 + λt)e^{−λt}
/// (the wrench applied directly, no allocation or motor lag; for a pure roll φ̇ = p).
#[test]
fn the_levelling_loop_rights_a_heeled_vehicle_critically_damped() {
    let mut v = neutral(bluerov());
    let lam = 1.5;
    v.file.tracker.level_rate = lam;
    let mut phys = tank(v.clone(), 0.0);
    let heel = 20f64.to_radians();
    phys.set_attitude(0, [(0.5 * heel).sin(), 0.0, 0.0, (0.5 * heel).cos()]);
    let dt = phys.dt;
    let mut worst = 0.0f64;
    for k in 1..=(8.0 / dt) as usize {
        let s = phys.state(0);
        let up = mul_t(&matrix(s.quat), [0.0, 0.0, 1.0]);
        let tau = platoon::vessel::rov_track(&v, &s.nu, [0.0; 4], s.nu_c, [0.0; 3], up);
        phys.step(&[tau]);
        let q = phys.state(0).quat;
        let roll = (2.0 * (q[3] * q[0] + q[1] * q[2])).atan2(1.0 - 2.0 * (q[0] * q[0] + q[1] * q[1]));
        let t = k as f64 * dt;
        let want = heel * (1.0 + lam * t) * (-lam * t).exp();
        worst = worst.max((roll - want).abs());
    }
    eprintln!("levelling: roll within {worst:.2e} rad of the critically damped response");
    assert!(worst < 0.02 * heel, "roll off by {worst} rad");
}
