//! The low-level tracker of a pool vessel (SPEC §3, src/tracker.rs): feedback
//! linearisation makes the surge-speed and yaw-rate errors decay at the designed rates,
//! the twin-thruster allocation reproduces the wrench inside the limits and keeps yaw
//! first beyond them, and `wrap` maps angles into (−π, π].
//!
//! The step responses run on the real rapier2d hull (`PoolPhysics`) at 1000 Hz with the
//! motor lag removed, so the only differences from the closed form are the zero-order
//! hold of one physics step and Rapier's f32 state.

use platoon::engine::PoolPhysics;
use platoon::vessel::Vessel;
use platoon::vessel::{track, wrap, Motors, Tracker, TurnReference};
use std::f64::consts::PI;
use std::path::Path;

fn huster() -> Vessel {
    Vessel::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("vessels/huster-0.3.ron"),
        None,
        Path::new("tracker-test.ron"),
    )
    .expect("vessels/huster-0.3.ron loads")
}

/// HUSTER-0.3 with motors that follow their command without lag.
fn lagless() -> Vessel {
    let mut v = huster();
    v.file.thrusters.time_constant = 0.0;
    v
}

const HZ: f64 = 1000.0;

/// One sample of a closed-loop run.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t: f64,
    psi: f64,
    u: f64,
    v: f64,
    r: f64,
}

/// Run one vessel from rest at heading 0 in a 40 × 40 m pool for `t_end` s; each physics
/// step asks `reference(psi)` for (V_d, r_ff), tracks it, allocates (asserting no clipping)
/// and applies the motors' wrench. Returns the samples after every step (and at t = 0).
fn closed_loop(v: &Vessel, t_end: f64, reference: impl Fn(f64, f64) -> ([f64; 2], f64)) -> Vec<Sample> {
    let dt = 1.0 / HZ;
    let mut pool = PoolPhysics::new([40.0, 40.0], [0.0, 0.0], dt, vec![], vec![(v.clone(), [0.0, 0.0, 0.0])]);
    let mut motors = Motors::default();
    let steps = (t_end * HZ).round() as usize;
    let mut out = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let s = pool.state(0);
        let t = k as f64 * dt;
        out.push(Sample {
            t,
            psi: s.psi,
            u: s.u,
            v: s.v,
            r: s.r,
        });
        if k == steps {
            break;
        }
        let (vd, r_ff) = reference(t, s.psi);
        let (tau1, tau2) = track(v, vd, r_ff, s.psi, s.u, s.v, s.r);
        let (cmd, saturated) = Motors::allocate(v, tau1, tau2);
        assert!(
            !saturated,
            "the step must stay within the thrust limits: t = {t}, τ = ({tau1}, {tau2}), cmd = {cmd:?}"
        );
        motors.step(v, cmd, dt);
        assert_eq!(motors.thrust, cmd, "without lag the motors give their command");
        pool.step(&[motors.wrench(v)]);
    }
    out
}

/// Least-squares slope of ln|e(t)| over the samples with t in [t0, t1].
fn log_slope(samples: &[Sample], t0: f64, t1: f64, e: impl Fn(&Sample) -> f64) -> f64 {
    let pts: Vec<(f64, f64)> = samples
        .iter()
        .filter(|s| s.t >= t0 - 1e-9 && s.t <= t1 + 1e-9)
        .map(|s| (s.t, e(s).abs().ln()))
        .collect();
    assert!(pts.len() > 100, "test bug: too few samples in [{t0}, {t1}]");
    let n = pts.len() as f64;
    let (mt, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mt) * (p.0 - mt)).sum();
    sxy / sxx
}

// ------------------------------------------------------------ surge step

#[test]
fn reachable_surge_step_decays_at_the_designed_surge_rate() {
    let v = lagless();
    let lambda = v.file.tracker.surge_rate;
    let ud = 0.4;
    assert!(ud < v.file.tracker.max_surge, "test bug: the step must be reachable");
    let run = closed_loop(&v, 2.0, |_, _| ([ud, 0.0], 0.0));

    // log-slope of |u − u_d| between 0.2 s and 1.5 s
    let slope = log_slope(&run, 0.2, 1.5, |s| s.u - ud);
    let rel = (-slope - lambda).abs() / lambda;
    println!(
        "surge: measured decay rate {:.4} 1/s, designed {lambda} 1/s ({:.3} %)",
        -slope,
        100.0 * rel
    );
    assert!(rel < 0.05, "decay rate {} 1/s, designed {lambda} 1/s", -slope);

    // the closed form u(t) = u_d (1 − e^{−λt})
    let mut worst = 0.0_f64;
    for s in &run {
        let exact = ud * (1.0 - (-lambda * s.t).exp());
        worst = worst.max((s.u - exact).abs());
    }
    println!("surge: max |u − u_d(1 − e^(−λt))| = {worst:.3e} m/s");
    assert!(worst < 2e-3, "u departs from the closed form by {worst} m/s");

    // a straight run: no turn, no sideslip
    for s in &run {
        assert!(s.r.abs() < 1e-4 && s.v.abs() < 1e-4 && s.psi.abs() < 1e-4, "{s:?}");
    }
    let last = run.last().unwrap();
    assert!((last.u - ud).abs() < ud * 0.01, "after 2 s u = {}", last.u);
}

// ------------------------------------------------------------ yaw-rate step

#[test]
fn yaw_rate_step_decays_at_the_designed_yaw_rate_rate() {
    let v = lagless();
    let g = v.file.tracker;
    let lambda = g.yaw_rate_rate;
    // The reference velocity stays e0 to port of the current heading, so the desired
    // rate r_d = k_ψ e0 is constant: a small turn well below max_yaw_rate.
    let (speed, e0) = (0.3, 0.1);
    let rd = g.heading_gain * e0;
    assert!(rd < 0.5 * g.max_yaw_rate, "test bug: r_d must not saturate");
    let run = closed_loop(&v, 1.5, |_, psi| {
        let th = psi + e0;
        ([speed * th.cos(), speed * th.sin()], 0.0)
    });

    let slope = log_slope(&run, 0.05, 0.6, |s| s.r - rd);
    let rel = (-slope - lambda).abs() / lambda;
    println!(
        "yaw rate: measured decay rate {:.4} 1/s, designed {lambda} 1/s ({:.3} %)",
        -slope,
        100.0 * rel
    );
    assert!(rel < 0.05, "decay rate {} 1/s, designed {lambda} 1/s", -slope);

    // closed forms: r(t) = r_d (1 − e^{−λt}), ψ(t) = r_d (t − (1 − e^{−λt})/λ)
    let (mut wr, mut wpsi) = (0.0_f64, 0.0_f64);
    for s in &run {
        let e = (-lambda * s.t).exp();
        wr = wr.max((s.r - rd * (1.0 - e)).abs());
        wpsi = wpsi.max((s.psi - rd * (s.t - (1.0 - e) / lambda)).abs());
    }
    println!("yaw rate: max |r − r_d(1 − e^(−λt))| = {wr:.3e} rad/s, heading {wpsi:.3e} rad");
    assert!(wr < 0.01 * rd, "r departs from the closed form by {wr} rad/s");
    assert!(wpsi < 1e-3, "ψ departs from the closed form by {wpsi} rad");
}

#[test]
fn heading_step_follows_the_closed_form_of_the_two_loops() {
    // With r_ff = 0 the loops are ė = −r (e the heading error), ṙ = −λ_r (r − k_ψ e):
    // e'' + λ_r e' + λ_r k_ψ e = 0. From rest, e(0) = e₀, e'(0) = 0, with roots −a ± ib,
    // e(t) = e₀ e^{−at} (cos bt + (a/b) sin bt). Run on the real hull and compare.
    let v = lagless();
    let g = v.file.tracker;
    let (lr, k) = (g.yaw_rate_rate, g.heading_gain);
    let disc = lr * lr - 4.0 * lr * k;
    assert!(disc < 0.0, "test bug: the HUSTER gains give an underdamped pair");
    let (a, b) = (0.5 * lr, 0.5 * (-disc).sqrt());
    let e0: f64 = 0.1;
    let samples = closed_loop(&v, 3.0, |_, _| ([0.2 * e0.cos(), 0.2 * e0.sin()], 0.0));
    let mut worst = 0.0f64;
    for s in &samples {
        let want = e0 * (-a * s.t).exp() * ((b * s.t).cos() + a / b * (b * s.t).sin());
        worst = worst.max((wrap(e0 - s.psi) - want).abs());
    }
    assert!(
        worst < 0.02 * e0,
        "heading error departs from the closed form by {worst} rad"
    );
}

#[test]
fn in_a_steady_turn_the_course_follows_the_rotating_reference() {
    // The reference velocity turns at r_ff. The hull sideslips in the turn, so its
    // heading must lead the course; the course (direction of its velocity, measured)
    // has to settle on the reference direction, and the yaw rate on r_ff.
    let v = lagless();
    for (speed, r_ff) in [(0.3, 0.4), (0.3, -0.4), (0.2, 0.6)] {
        // speed and turn rate ramp up over 2 s so that the motors never saturate
        let ramp = |t: f64| (t / 2.0).min(1.0);
        let heading = move |t: f64| if t < 2.0 { r_ff * t * t / 4.0 } else { r_ff * (t - 1.0) };
        let samples = closed_loop(&v, 10.0, |t, _| {
            let th = heading(t);
            ([speed * ramp(t) * th.cos(), speed * ramp(t) * th.sin()], r_ff * ramp(t))
        });
        let last = samples.last().unwrap();
        let course = last.psi + last.v.atan2(last.u);
        let sideslip = last.v.atan2(last.u);
        assert!(
            wrap(heading(last.t) - course).abs() < 0.01,
            "speed {speed}, r_ff {r_ff}: course {course} vs reference {}",
            heading(last.t)
        );
        assert!((last.r - r_ff).abs() < 1e-3, "r = {}", last.r);
        assert!(sideslip.abs() > 1e-3, "a turning hull sideslips: {sideslip}");
        assert!(
            (last.u.hypot(last.v) - speed).abs() < 0.02 * speed,
            "speed {}",
            last.u.hypot(last.v)
        );
    }
}

/// A turn entry like a lemniscate lobe's, within the thrust limits: speed ramps to
/// 0.4 m/s over 1 s, then the turn rate ramps from 0 to 1.6 rad/s over 2 s (χ̈ = 0.8
/// rad/s²) and holds. Returns the course χ(t), the reference, and whether t is in a ramp.
fn lobe_entry(t: f64) -> (f64, TurnReference) {
    let (s, sr) = if t < 1.0 { (0.4 * t, 0.4) } else { (0.4, 0.0) };
    let (chi, rate, acc) = if t < 1.0 {
        (0.0, 0.0, 0.0)
    } else if t < 3.0 {
        (0.4 * (t - 1.0).powi(2), 0.8 * (t - 1.0), 0.8)
    } else {
        (1.6 + 1.6 * (t - 3.0), 1.6, 0.0)
    };
    let reference = TurnReference {
        velocity: [s * chi.cos(), s * chi.sin()],
        turn_rate: rate,
        turn_accel: acc,
        speed_rate: sr,
    };
    (chi, reference)
}

/// One step of a lobe entry: (t, course error, measured sideslip atan2(v, u),
/// predicted sideslip).
type LobeSample = (f64, f64, f64, f64);

/// Run the lobe entry on the real hull for 8 s, with the stateful tracker (`ff`) or the
/// stateless `track` on the same velocity and turn rate.
fn run_lobe_entry(v: &Vessel, ff: bool) -> Vec<LobeSample> {
    let dt = 1.0 / HZ;
    let mut pool = PoolPhysics::new([40.0, 40.0], [0.0, 0.0], dt, vec![], vec![(v.clone(), [0.0, 0.0, 0.0])]);
    let mut motors = Motors::default();
    let mut tracker = Tracker::default();
    let mut out = Vec::new();
    for k in 0..(8.0 * HZ) as usize {
        let t = k as f64 * dt;
        let s = pool.state(0);
        let (chi, r) = lobe_entry(t);
        let beta = s.v.atan2(s.u);
        out.push((t, wrap(chi - s.psi - beta), beta, tracker.sideslip));
        let (tau1, tau2) = if ff {
            tracker.track(v, &r, s.psi, s.u, s.v, s.r, dt)
        } else {
            track(v, r.velocity, r.turn_rate, s.psi, s.u, s.v, s.r)
        };
        let (cmd, saturated) = Motors::allocate(v, tau1, tau2);
        assert!(!saturated, "t = {t}: τ = ({tau1}, {tau2})");
        motors.step(v, cmd, dt);
        pool.step(&[motors.wrench(v)]);
    }
    out
}

#[test]
fn the_tracker_predicts_the_sideslip_and_follows_a_turn_rate_ramp() {
    // Measured on the rapier2d hull: the predicted sideslip (from the reference and the
    // model's sway equation alone) is the sideslip the hull has, and with the rates fed
    // forward the course follows the ramp, where the stateless law lags by about
    // χ̈/(λ_r k_ψ) plus the sway's build-up.
    let v = lagless();
    let ff = run_lobe_entry(&v, true);
    let plain = run_lobe_entry(&v, false);
    let worst = |runs: &[LobeSample], f: &dyn Fn(&LobeSample) -> f64| {
        runs.iter().filter(|x| x.0 >= 1.5).map(f).fold(0.0_f64, f64::max)
    };
    let slip = worst(&ff, &|x| (x.2 - x.3).abs());
    let (course_ff, course_plain) = (worst(&ff, &|x| x.1.abs()), worst(&plain, &|x| x.1.abs()));
    let last = ff.last().unwrap();
    println!(
        "sideslip: measured {:.4} rad at 8 s, prediction off by up to {slip:.2e} rad; course error from 1.5 s: {course_ff:.2e} rad (fed forward) vs {course_plain:.2e} rad (stateless)",
        last.2
    );
    // steady state of the model's sway at r = 1.6: v/u = l₇ r/(−l₆)
    let l = v.model();
    let steady = (l.l7 * 1.6 / -l.l6).atan();
    assert!((last.2 - steady).abs() < 5e-3, "β = {} vs steady {steady}", last.2);
    assert!(slip < 0.1 * last.2.abs(), "predicted sideslip off by {slip} rad");
    assert!(course_ff < 0.25 * course_plain, "{course_ff} vs {course_plain}");
}

// ------------------------------------------------------------ thrust allocation

#[test]
fn allocation_inside_the_limits_reproduces_the_wrench_exactly() {
    let v = lagless();
    let t = v.file.thrusters;
    let b = t.lateral_offset;
    let n = 12;
    for i in 0..=n {
        for j in 0..=n {
            // motor thrusts on a grid strictly inside [min, max]
            let f = |k: usize| t.min_thrust + (t.max_thrust - t.min_thrust) * (0.02 + 0.96 * k as f64 / n as f64);
            let (tl, tr) = (f(i), f(j));
            let (tau1, tau2) = (tl + tr, (tr - tl) * b);
            let (cmd, saturated) = Motors::allocate(&v, tau1, tau2);
            assert!(!saturated, "({tau1}, {tau2}) is inside the limits: {cmd:?}");
            assert!(
                (cmd[0] - tl).abs() < 1e-12 && (cmd[1] - tr).abs() < 1e-12,
                "{cmd:?} vs {tl}, {tr}"
            );
            assert!((cmd[0] + cmd[1] - tau1).abs() < 1e-12);
            assert!(((cmd[1] - cmd[0]) * b - tau2).abs() < 1e-14);
            // and the motors (no lag) give that wrench back
            let mut m = Motors::default();
            m.step(&v, cmd, 1e-3);
            let (w1, w2) = m.wrench(&v);
            assert!((w1 - tau1).abs() < 1e-12 && (w2 - tau2).abs() < 1e-14, "({w1}, {w2})");
        }
    }
    // exactly on a limit is not clipping (cases whose arithmetic is exact in f64)
    for (tl, tr) in [
        (t.max_thrust, t.max_thrust),
        (t.min_thrust, t.min_thrust),
        (0.0, t.max_thrust),
        (t.max_thrust, 0.0),
    ] {
        let (tau1, tau2) = (tl + tr, (tr - tl) * b);
        let (cmd, saturated) = Motors::allocate(&v, tau1, tau2);
        assert!(!saturated, "({tl}, {tr}) is on the limits, not beyond: {cmd:?}");
        assert!((cmd[0] - tl).abs() < 1e-12 && (cmd[1] - tr).abs() < 1e-12, "{cmd:?}");
    }
}

#[test]
fn allocation_beyond_the_limits_keeps_yaw_first() {
    let v = lagless();
    let t = v.file.thrusters;
    let b = t.lateral_offset;
    let within = |c: [f64; 2]| {
        c.iter()
            .all(|&x| x >= t.min_thrust - 1e-12 && x <= t.max_thrust + 1e-12)
    };
    // too much surge (either way) with a yaw moment the motors can give: τ₂ kept, τ₁ reduced
    for &tau2 in &[0.0, 0.01, -0.02, 0.03] {
        // beyond the summed limits 2·T_max and 2·T_min, at any τ₂
        for tau1 in [
            5.0 * t.max_thrust,
            2.5 * t.max_thrust,
            6.0 * t.min_thrust,
            2.02 * t.min_thrust,
        ] {
            let (cmd, saturated) = Motors::allocate(&v, tau1, tau2);
            assert!(saturated, "({tau1}, {tau2}) is beyond the limits: {cmd:?}");
            assert!(
                within(cmd),
                "({tau1}, {tau2}) → {cmd:?} outside [{}, {}]",
                t.min_thrust,
                t.max_thrust
            );
            assert!(
                ((cmd[1] - cmd[0]) * b - tau2).abs() < 1e-14,
                "τ₂ = {tau2} not kept: {cmd:?}"
            );
            let got = cmd[0] + cmd[1];
            assert!(got.abs() < tau1.abs() && got * tau1 >= 0.0, "τ₁ {tau1} → {got}");
            // reduced only as far as the limits force: one motor sits on a limit
            let on_limit = cmd
                .iter()
                .any(|&x| (x - t.max_thrust).abs() < 1e-12 || (x - t.min_thrust).abs() < 1e-12);
            assert!(on_limit, "{cmd:?}");
        }
    }
    // a yaw moment beyond what the motors can give: clipped to full differential thrust
    let max_tau2 = (t.max_thrust - t.min_thrust) * b;
    for &tau2 in &[1.5 * max_tau2, -3.0 * max_tau2] {
        let (cmd, saturated) = Motors::allocate(&v, 0.3, tau2);
        assert!(saturated && within(cmd), "{cmd:?}");
        let got = (cmd[1] - cmd[0]) * b;
        assert!((got - max_tau2 * tau2.signum()).abs() < 1e-14, "τ₂ {tau2} → {got}");
    }
}

#[test]
fn motor_lag_is_an_exact_first_order_response() {
    let v = huster();
    let tau = v.file.thrusters.time_constant;
    assert!(tau > 0.0);
    let mut m = Motors::default();
    let cmd = [0.8, -0.3];
    let dt = 1e-3;
    for _ in 0..100 {
        m.step(&v, cmd, dt);
    }
    let a = 1.0 - (-0.1 / tau).exp();
    for (got, c) in m.thrust.iter().zip(cmd) {
        assert!((got - a * c).abs() < 1e-12, "{:?}", m.thrust);
    }
}

// ------------------------------------------------------------ wrap

#[test]
fn wrap_maps_angles_into_minus_pi_pi() {
    assert_eq!(wrap(0.0), 0.0);
    assert_eq!(wrap(PI), PI);
    assert_eq!(wrap(-PI), PI);
    assert!((wrap(2.0 * PI)).abs() < 1e-15);
    assert!((wrap(-PI / 2.0) + PI / 2.0).abs() < 1e-15);
    assert!((wrap(1.5 * PI) + 0.5 * PI).abs() < 1e-15);
    assert!((wrap(-1.5 * PI) - 0.5 * PI).abs() < 1e-15);
    assert!((wrap(PI + 1e-9) + PI - 1e-9).abs() < 1e-12);
    assert!((wrap(-PI + 1e-9) + PI - 1e-9).abs() < 1e-12);
    assert!((wrap(7.0 * PI) - PI).abs() < 1e-12 || (wrap(7.0 * PI) + PI).abs() < 1e-12);
    for k in -2000..=2000 {
        let a = k as f64 * 0.01731 - 3.0 * k as f64 * 1e-3;
        for x in [a, 1e3 * a, -1e-300, 1e-300] {
            let w = wrap(x);
            assert!(w > -PI && w <= PI, "wrap({x}) = {w}");
            // same angle: differs by a whole number of turns
            let turns = (x - w) / (2.0 * PI);
            assert!(
                (turns - turns.round()).abs() < 1e-9 * (1.0 + x.abs()),
                "wrap({x}) = {w}"
            );
        }
    }
}
