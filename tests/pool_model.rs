//! The Rapier hull obeys the identified model (SPEC §3) on the water-relative velocity:
//! checked against an RK4 integration of the model written here.

use platoon::engine::PoolPhysics;
use platoon::vessel::Current;
use platoon::vessel::Vessel;
use std::path::Path;

fn vessel() -> Vessel {
    Vessel::load(Path::new("vessels/huster-0.3.ron"), None, Path::new("w.ron")).unwrap()
}

/// Prescribed τ₁(t), τ₂(t): steps and sinusoids.
fn tau(t: f64) -> (f64, f64) {
    let t1 = if t < 5.0 {
        0.6
    } else if t < 12.0 {
        1.2 + 0.4 * (1.3 * t).sin()
    } else {
        0.3
    };
    let t2 = if t < 3.0 {
        0.0
    } else if t < 9.0 {
        0.012
    } else {
        0.015 * (0.8 * t).sin()
    };
    (t1, t2)
}

/// State (x, y, ψ, u, v, r) of the model with kinematics ẋ = u cos ψ − v sin ψ + Vc, …
fn model_rhs(v: &Vessel, t: f64, s: &[f64; 6], vc: [f64; 2]) -> [f64; 6] {
    let l = v.model();
    let (tau1, tau2) = tau(t);
    let (psi, u, vv, r) = (s[2], s[3], s[4], s[5]);
    [
        u * psi.cos() - vv * psi.sin() + vc[0],
        u * psi.sin() + vv * psi.cos() + vc[1],
        r,
        l.l1 * u + l.l2 * vv * r + l.l3 * tau1,
        l.l6 * vv + l.l7 * u * r,
        l.l4 * r + l.l5 * tau2,
    ]
}

fn reference(v: &Vessel, t_end: f64, vc: [f64; 2], s0: [f64; 6]) -> Vec<(f64, [f64; 6])> {
    let dt = 1e-4;
    let mut s = s0;
    let mut out = vec![(0.0, s)];
    let n = (t_end / dt).round() as usize;
    for k in 0..n {
        let t = k as f64 * dt;
        let add = |a: &[f64; 6], b: &[f64; 6], h: f64| std::array::from_fn::<f64, 6, _>(|i| a[i] + h * b[i]);
        let k1 = model_rhs(v, t, &s, vc);
        let k2 = model_rhs(v, t + 0.5 * dt, &add(&s, &k1, 0.5 * dt), vc);
        let k3 = model_rhs(v, t + 0.5 * dt, &add(&s, &k2, 0.5 * dt), vc);
        let k4 = model_rhs(v, t + dt, &add(&s, &k3, dt), vc);
        for i in 0..6 {
            s[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if (k + 1) % 1000 == 0 {
            out.push(((k + 1) as f64 * dt, s));
        }
    }
    out
}

fn simulate(
    v: &Vessel,
    hz: f64,
    t_end: f64,
    currents: Vec<Current>,
    start: [f64; 3],
    drive: bool,
) -> Vec<(f64, [f64; 6])> {
    let dt = 1.0 / hz;
    let mut p = PoolPhysics::new([40.0, 40.0], [0.0, 0.0], dt, currents, vec![(v.clone(), start)]);
    let mut out = Vec::new();
    let steps = (t_end * hz).round() as usize;
    let every = (0.1 * hz).round() as usize;
    let mut psi_unwrapped = start[2];
    let mut last = start[2];
    for k in 0..=steps {
        let s = p.state(0);
        let d = platoon::vessel::wrap(s.psi - last);
        psi_unwrapped += d;
        last = s.psi;
        if k % every == 0 {
            out.push((k as f64 * dt, [s.pos[0], s.pos[1], psi_unwrapped, s.u, s.v, s.r]));
        }
        let t = k as f64 * dt;
        let tq = if drive { tau(t) } else { (0.0, 0.0) };
        p.step(&[tq]);
    }
    out
}

fn worst(a: &[(f64, [f64; 6])], b: &[(f64, [f64; 6])]) -> (f64, f64) {
    let (mut dp, mut dpsi) = (0.0_f64, 0.0_f64);
    for (x, y) in a.iter().zip(b) {
        assert!((x.0 - y.0).abs() < 1e-9);
        dp = dp.max((x.1[0] - y.1[0]).hypot(x.1[1] - y.1[1]));
        dpsi = dpsi.max((x.1[2] - y.1[2]).abs());
    }
    (dp, dpsi)
}

#[test]
fn hull_follows_the_identified_model_within_a_centimetre() {
    let v = vessel();
    let reference = reference(&v, 20.0, [0.0, 0.0], [-10.0, -5.0, 0.3, 0.0, 0.0, 0.0]);
    let sim = simulate(&v, 200.0, 20.0, vec![], [-10.0, -5.0, 0.3], true);
    let (dp, dpsi) = worst(&sim, &reference);
    println!("200 Hz: max position error {dp:.3e} m, heading {dpsi:.3e} rad");
    assert!(dp < 0.01 && dpsi < 0.01, "position {dp} m, heading {dpsi} rad");
}

#[test]
fn hull_follows_the_model_in_a_uniform_current_and_drifts_with_the_water() {
    let v = vessel();
    let vc = [0.12, -0.05];
    // the hull starts at rest over ground, so its water-relative velocity is −V_c
    let (s, c) = 0.3f64.sin_cos();
    let (u0, v0) = (-(c * vc[0] + s * vc[1]), -(-s * vc[0] + c * vc[1]));
    let reference = reference(&v, 20.0, vc, [-10.0, -5.0, 0.3, u0, v0, 0.0]);
    let sim = simulate(&v, 200.0, 20.0, vec![Current::Uniform(vc)], [-10.0, -5.0, 0.3], true);
    let (dp, dpsi) = worst(&sim, &reference);
    assert!(dp < 0.01 && dpsi < 0.01, "position {dp} m, heading {dpsi} rad");
    // no thrust: the hull ends up moving with the water
    let sim = simulate(&v, 200.0, 20.0, vec![Current::Uniform(vc)], [0.0, 0.0, 1.0], false);
    let (t0, a) = sim[sim.len() - 11];
    let (t1, b) = sim[sim.len() - 1];
    let vel = [(b[0] - a[0]) / (t1 - t0), (b[1] - a[1]) / (t1 - t0)];
    assert!(
        (vel[0] - vc[0]).abs() < 1e-4 && (vel[1] - vc[1]).abs() < 1e-4,
        "{vel:?}"
    );
    assert!(
        b[3].abs() < 1e-4 && b[4].abs() < 1e-4,
        "relative velocity {} {}",
        b[3],
        b[4]
    );
}

/// The state read back is the body's at the current time: after steps in a gust
/// (a current that changes with time) and a velocity set by hand, the water-relative
/// surge and sway are the set velocity less the gust at that moment, in the hull frame.
#[test]
fn state_reads_the_body_and_the_current_at_the_present_time() {
    let v = vessel();
    let (base, amp, w, phase) = ([0.05, -0.02], [0.1, 0.08], 1.7, 0.3);
    let gust = Current::Gust { base, amp, w, phase };
    let mut p = PoolPhysics::open_water(0.005, vec![gust], vec![(v, [0.0, 0.0, 0.7])]).unwrap();
    for k in 0..3 {
        for _ in 0..37 {
            p.step(&[(0.8, 0.004)]);
        }
        let vel = [0.25 - 0.1 * k as f64, 0.125];
        p.set_velocity(0, vel, 0.0);
        let s = p.state(0);
        let t = p.t();
        let c = [
            base[0] + amp[0] * (w * t + phase).sin(),
            base[1] + amp[1] * (w * t + phase).sin(),
        ];
        // set in f32: the velocity read back is the set one to f32 rounding
        assert!(
            (s.vel[0] - vel[0]).abs() < 1e-7 && (s.vel[1] - vel[1]).abs() < 1e-7,
            "{s:?}"
        );
        assert_eq!(s.r, 0.0);
        let (sn, cs) = s.psi.sin_cos();
        let rel = [s.vel[0] - c[0], s.vel[1] - c[1]];
        let (u, sway) = (cs * rel[0] + sn * rel[1], -sn * rel[0] + cs * rel[1]);
        assert!(
            (s.u - u).abs() < 1e-12 && (s.v - sway).abs() < 1e-12,
            "t = {t}: {s:?} against u {u}, v {sway}"
        );
        assert!((t - 0.005 * 37.0 * (k + 1) as f64).abs() < 1e-9);
    }
}
