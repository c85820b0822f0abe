//! The stepping API (`Simulation`): stepping without commands is the same computation
//! as `run`; commands from outside move the robots as their own closed forms say.

use platoon::output::{contacts_csv, trajectory_csv};
use platoon::{run, Command, Error, LoadOptions, Simulation, World};
use std::path::Path;

fn world(file: &str, edit: impl Fn(String) -> String) -> World {
    let text = std::fs::read_to_string(file).unwrap();
    LoadOptions::new()
        .check(false)
        .parse(&edit(text), Path::new(file))
        .unwrap()
}

fn short(t_end: f64) -> impl Fn(String) -> String {
    move |s| s.replace("t_end: 60.0", &format!("t_end: {t_end}"))
}

/// Stepped tick by tick, reading the state at every tick, against one `run`.
fn same_as_run(w: &World) {
    let whole = run(w, &mut |_| {}).unwrap();
    let mut sim = Simulation::new(w).unwrap();
    let mut ticks = 0;
    let mut last = -1.0;
    while !sim.done() {
        sim.step().unwrap();
        let s = sim.state();
        assert!(s.t > last, "time must advance: {} after {last}", s.t);
        last = s.t;
        assert!(s.positions.iter().flatten().chain(&s.omega).all(|x| x.is_finite()));
        ticks += 1;
    }
    let stepped = sim.finish().unwrap();
    assert!(ticks > 10);
    assert_eq!(trajectory_csv(&stepped.trajectory), trajectory_csv(&whole.trajectory));
    assert_eq!(stepped.trajectory.overlaps, whole.trajectory.overlaps);
    assert_eq!(stepped.saturated_fraction, whole.saturated_fraction);
    match (&stepped.safety, &whole.safety) {
        (Some(a), Some(b)) => assert_eq!(contacts_csv(a), contacts_csv(b)),
        (None, None) => {}
        _ => panic!("one run has a safety report and the other not"),
    }
}

#[test]
fn stepping_single_integrators_reproduces_run() {
    same_as_run(&world("worlds/si-circle.ron", short(20.0)));
    same_as_run(&world("worlds/contact-crossing.ron", |s| s));
}

#[test]
fn stepping_pool_vessels_reproduces_run() {
    same_as_run(&world("worlds/pool-circle.ron", short(8.0)));
    same_as_run(&world("worlds/pool-breakdown.ron", |s| s));
}

#[test]
fn advance_to_lands_on_the_tick_grid() {
    let w = world("worlds/si-circle.ron", short(5.0));
    let mut sim = Simulation::new(&w).unwrap();
    assert_eq!(sim.tick_period(), 1.0 / w.time.sample_rate_hz);
    sim.advance_to(1.25).unwrap();
    let s = sim.state();
    let k = (1.25 * w.time.sample_rate_hz).ceil();
    assert!((s.t - k / w.time.sample_rate_hz).abs() < 1e-12, "{}", s.t);
    // the state read between ticks is the recorded sample at that time
    sim.advance_to(5.0).unwrap();
    assert!(sim.done());
    let run = sim.finish().unwrap();
    let j = run
        .trajectory
        .times
        .iter()
        .position(|&t| (t - s.t).abs() < 1e-12)
        .unwrap();
    for i in 0..w.len() {
        let r = run.trajectory.samples[j * w.len() + i];
        for d in 0..2 {
            assert!((r.x[d] - s.positions[i][d]).abs() < 1e-12);
        }
        assert!((r.omega - s.omega[i]).abs() < 1e-12);
        assert!((r.omega_hat - s.omega_hat[i]).abs() < 1e-12);
    }
}

/// A single integrator given a constant velocity moves on the straight line
/// x₀ + v t (no disturbance in this world), exactly up to rounding, while the others
/// keep following DGVF; afterwards it rejoins the path.
#[test]
fn commanded_single_integrator_moves_on_its_closed_form() {
    let w = world("worlds/si-circle.ron", short(30.0));
    let v = [0.2, -0.1, 0.0];
    let x0 = w.positions[0];
    let mut sim = Simulation::new(&w).unwrap();
    while sim.time() < 1.0 - 1e-9 {
        sim.set_commands(&[0], &[Command::Velocity(v)]).unwrap();
        sim.step().unwrap();
        let s = sim.state();
        for d in 0..2 {
            let exact = x0[d] + v[d] * s.t;
            assert!(
                (s.positions[0][d] - exact).abs() < 1e-9,
                "t = {}: {} vs {exact}",
                s.t,
                s.positions[0][d]
            );
            assert!((s.velocities[0][d] - v[d]).abs() < 1e-9);
        }
    }
    sim.advance_to(30.0).unwrap();
    let run = sim.finish().unwrap();
    // the samples over the commanded second are on the line too
    for (k, &t) in run.trajectory.times.iter().enumerate().filter(|(_, &t)| t <= 1.0) {
        let r = run.trajectory.samples[k * w.len()];
        assert!((r.x[0] - (x0[0] + v[0] * t)).abs() < 1e-9);
        assert!((r.x[1] - (x0[1] + v[1] * t)).abs() < 1e-9);
    }
    let last = &run.trajectory.samples[run.trajectory.samples.len() - w.len()..];
    assert!(last.iter().all(|r| r.max_abs_phi() < 0.05), "{last:?}");
}

/// A vessel from rest given a constant surge force τ₁ (τ₂ = 0) goes straight with
/// u̇ = l₁u + l₃τ(t), the motors lagging as τ̇ = (τ₁ − τ)/τ_m: integrated here by RK4.
#[test]
fn commanded_wrench_moves_a_vessel_as_the_model_says() {
    let w = world("worlds/pool-circle.ron", short(6.0));
    let platoon::world::Plant::Pool(pool) = &w.plant else {
        panic!()
    };
    let (m, th) = (*pool.vessel.model(), pool.vessel.file.thrusters);
    let tau1 = 0.6;
    let mut sim = Simulation::new(&w).unwrap();
    let start = sim.state();
    while sim.time() < 3.0 - 1e-9 {
        sim.set_commands(&[0], &[Command::Wrench { tau1, tau2: 0.0 }]).unwrap();
        sim.step().unwrap();
    }
    let s = sim.state();
    // independent: RK4 on (u, τ, distance)
    let f = |y: [f64; 3]| [m.l1 * y[0] + m.l3 * y[1], (tau1 - y[1]) / th.time_constant, y[0]];
    let (mut y, h) = ([0.0f64; 3], 1e-4);
    for _ in 0..(s.t / h).round() as usize {
        let k1 = f(y);
        let k2 = f(std::array::from_fn(|i| y[i] + 0.5 * h * k1[i]));
        let k3 = f(std::array::from_fn(|i| y[i] + 0.5 * h * k2[i]));
        let k4 = f(std::array::from_fn(|i| y[i] + h * k3[i]));
        y = std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    let u = s.body_velocity[0][0];
    assert!((u - y[0]).abs() < 0.01 * y[0], "surge {u} vs {}", y[0]);
    assert!(s.body_velocity[0][1].abs() < 1e-3 && s.body_velocity[0][2].abs() < 1e-3);
    let moved = (s.positions[0][0] - start.positions[0][0]).hypot(s.positions[0][1] - start.positions[0][1]);
    assert!((moved - y[2]).abs() < 0.01 * y[2], "distance {moved} vs {}", y[2]);
    let dir = (s.positions[0][1] - start.positions[0][1]).atan2(s.positions[0][0] - start.positions[0][0]);
    assert!(
        (dir - start.headings[0]).abs() < 1e-3,
        "heading kept: {dir} vs {}",
        start.headings[0]
    );
    assert_eq!(s.thrusts[0].len(), 2);
}

/// Surge and yaw rate commands are held by the onboard tracker: a steady turn.
#[test]
fn commanded_surge_and_yaw_rate_give_a_steady_turn() {
    let w = world("worlds/pool-circle.ron", short(10.0));
    let mut sim = Simulation::new(&w).unwrap();
    let (surge, yaw_rate) = (0.3, 0.6);
    while sim.time() < 6.0 - 1e-9 {
        sim.set_commands(&[0], &[Command::SurgeYawRate { surge, yaw_rate }])
            .unwrap();
        sim.step().unwrap();
    }
    let s = sim.state();
    let [u, _, r] = s.body_velocity[0];
    assert!((u - surge).abs() < 0.05 * surge, "surge {u}");
    assert!((r - yaw_rate).abs() < 0.05 * yaw_rate, "yaw rate {r}");
}

#[test]
fn hull_clearances_in_the_state_are_exact() {
    let w = world("worlds/pool-circle.ron", short(6.0));
    let mut sim = Simulation::new(&w).unwrap();
    sim.advance_to(1.0).unwrap();
    let s = sim.state();
    assert_eq!(s.clearance.len(), 3);
    let sf = w.safety.as_ref().unwrap();
    let poses: Vec<_> = (0..3)
        .map(|i| platoon::safety::HullPose::planar(s.positions[i][0], s.positions[i][1], s.headings[i]))
        .collect();
    for i in 0..3 {
        let mut best = f64::INFINITY;
        for j in 0..3 {
            if j != i {
                best = best.min(platoon::safety::hull_clearance(&sf.hull, &poses[i], &poses[j]).unwrap());
            }
        }
        // walls: the 4 m pool centred at the origin; the hull's corners from its outline
        for c in &sf.outline {
            let (sn, cs) = s.headings[i].sin_cos();
            let p = [
                s.positions[i][0] + cs * c[0] - sn * c[1],
                s.positions[i][1] + sn * c[0] + cs * c[1],
            ];
            best = best.min(2.0 - p[0].abs()).min(2.0 - p[1].abs());
        }
        assert!(
            (s.clearance[i] - best).abs() < 1e-9,
            "robot {i}: {} vs {best}",
            s.clearance[i]
        );
    }
}

#[test]
fn bad_commands_are_refused_with_a_reason() {
    let w = world("worlds/si-circle.ron", short(6.0));
    let mut sim = Simulation::new(&w).unwrap();
    let e = sim.set_commands(&[3], &[Command::Velocity([0.0; 3])]).unwrap_err();
    assert!(matches!(&e, Error::Command(m) if m.contains("out of range")), "{e}");
    let e = sim.set_commands(&[0, 1], &[Command::Velocity([0.0; 3])]).unwrap_err();
    assert!(e.to_string().contains("2 robots but 1 commands"), "{e}");
    let e = sim
        .set_commands(&[0], &[Command::Velocity([f64::NAN, 0.0, 0.0])])
        .unwrap_err();
    assert!(e.to_string().contains("finite"), "{e}");
    let e = sim
        .set_commands(&[0], &[Command::Wrench { tau1: 1.0, tau2: 0.0 }])
        .unwrap_err();
    assert!(e.to_string().contains("Velocity"), "{e}");
}

/// A tank vehicle held at a body-frame heave of 0.2 m/s rises by about that rate (the
/// tracker's first-order approach, ~1/velocity_rate s, costs a little at the start);
/// its surge and sway stay near zero. Pool vessels and single integrators refuse the
/// command, naming the plant that takes it.
#[test]
fn commanded_body_velocity_heaves_a_tank_vehicle() {
    let w = world("worlds/tank-lissajous3d.ron", |s| {
        s.replace("t_end: 60.0", "t_end: 6.0")
    });
    let mut sim = Simulation::new(&w).unwrap();
    let z0 = sim.state().positions[2][2];
    let up = Command::BodyVelocity {
        surge: 0.0,
        sway: 0.0,
        heave: 0.2,
        yaw_rate: 0.0,
    };
    while sim.time() < 4.0 - 1e-9 {
        sim.set_commands(&[2], &[up]).unwrap();
        sim.step().unwrap();
    }
    let s = sim.state();
    let rise = s.positions[2][2] - z0;
    // 4 s at 0.2 m/s is 0.8 m; the approach at rate 2/s loses about 0.2 · 0.5 s
    assert!(rise > 0.55 && rise < 0.85, "rose {rise} m");
    let v = s.body_velocity[2];
    assert!(v[0].abs() < 0.05 && v[1].abs() < 0.05, "surge, sway {v:?}");
    for f in ["worlds/pool-circle.ron", "worlds/si-circle.ron"] {
        let w = world(f, |s| s);
        let mut sim = Simulation::new(&w).unwrap();
        match sim.set_commands(&[0], &[up]) {
            Err(Error::Command(m)) => assert!(m.contains("for tank vehicles"), "{m}"),
            other => panic!("{f}: {other:?}"),
        }
    }
}
