//! Cross-checks against computations written here from SPEC.md, independent of the
//! crate's code: a fixed-step RK4 integration of the DGVF equations, the estimator's
//! eigen-rate, hand-derived path derivatives, and the field on the path.

use platoon::engine::Kinematic;
use platoon::engine::StiffSystem;
use platoon::{evaluate, run_kinematic, LoadOptions};
use std::path::Path;

const RHO: f64 = 0.8;

fn world_text(estimator: &str, robots: &str, extra: &str) -> String {
    format!(
        r#"World(
    name: "x",
    path: Circle(radius: {RHO}),
    robots: Explicit([{robots}]),
    controller: Dgvf(k: [3.5, 2.5], c: 2.0, sensing_radius: 1.0, safety_radius: 0.7),
    estimator: {estimator},
    {extra}
    time: (t_end: 8.0, rtol: 1e-8, atol: 1e-10, sample_rate_hz: 10.0),
)"#
    )
}

const ROBOTS: &str =
    "(position: [1.5, -1.2], omega: 0.3), (position: [-1.4, 1.0], omega: 2.6), (position: [0.2, 1.7], omega: 1.4)";

/// SPEC §2 for n = 2 (s = +1) on the circle, state per robot (x, y, ω, ω̂, ς̂),
/// ring graph on 3 robots (= complete), robot 1 hears ω*, plus a constant disturbance.
fn reference_rhs(t: f64, y: &[f64], d: [f64; 2], dy: &mut [f64]) {
    let (k, c, r, big_r, g1, g2) = ([3.5, 2.5], 2.0, 0.7, 1.0, 20.0, 4.0);
    let n = y.len() / 5;
    let ws = t; // ω*(t) = 0 + s t
    for i in 0..n {
        let (x, yy, w, wh, sh) = (y[5 * i], y[5 * i + 1], y[5 * i + 2], y[5 * i + 3], y[5 * i + 4]);
        let f = [RHO * w.cos(), RHO * w.sin()];
        let fp = [-RHO * w.sin(), RHO * w.cos()];
        let phi = [x - f[0], yy - f[1]];
        let mut eta = 0.0;
        let mut e = if i == 0 { ws - wh } else { 0.0 };
        for j in 0..n {
            if j == i {
                continue;
            }
            let dw: f64 = w - y[5 * j + 2];
            let s = dw.abs();
            assert!(s > r, "reference run crossed r");
            if s < big_r {
                eta += (1.0 / (s - r) - 1.0 / (big_r - r)) * dw.signum();
            }
            e += y[5 * j + 3] - wh;
        }
        dy[5 * i] = fp[0] - k[0] * phi[0] + d[0];
        dy[5 * i + 1] = fp[1] - k[1] * phi[1] + d[1];
        dy[5 * i + 2] = 1.0 + k[0] * phi[0] * fp[0] + k[1] * phi[1] * fp[1] - c * (w - wh) + eta;
        dy[5 * i + 3] = g1 * e + sh;
        dy[5 * i + 4] = g1 * g2 * e;
    }
}

fn rk4(y0: &[f64], t_end: f64, dt: f64, d: [f64; 2], samples: &[f64]) -> Vec<Vec<f64>> {
    let n = y0.len();
    let mut y = y0.to_vec();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut out = Vec::new();
    let mut next = 0;
    let steps = (t_end / dt).round() as usize;
    for s in 0..=steps {
        let t = s as f64 * dt;
        while next < samples.len() && (samples[next] - t).abs() < 0.5 * dt {
            out.push(y.clone());
            next += 1;
        }
        if s == steps {
            break;
        }
        reference_rhs(t, &y, d, &mut k1);
        for q in 0..n {
            tmp[q] = y[q] + 0.5 * dt * k1[q];
        }
        reference_rhs(t + 0.5 * dt, &tmp, d, &mut k2);
        for q in 0..n {
            tmp[q] = y[q] + 0.5 * dt * k2[q];
        }
        reference_rhs(t + 0.5 * dt, &tmp, d, &mut k3);
        for q in 0..n {
            tmp[q] = y[q] + dt * k3[q];
        }
        reference_rhs(t + dt, &tmp, d, &mut k4);
        for q in 0..n {
            y[q] += dt / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q]);
        }
    }
    out
}

#[test]
fn matches_a_direct_rk4_integration_with_estimator_and_disturbance() {
    let text = world_text(
        "Distributed(gamma1: 20.0, gamma2: 4.0, graph: Ring, leaders: [1])",
        ROBOTS,
        "disturbances: [(robots: All, kind: Constant([0.05, -0.08]))],",
    );
    let w = LoadOptions::new()
        .check(false)
        .parse(&text, Path::new("x.ron"))
        .unwrap();
    let run = run_kinematic(&w, &mut |_| {}).unwrap();
    let tr = &run.trajectory;
    let y0: Vec<f64> = vec![
        1.5, -1.2, 0.3, 0.0, 0.0, -1.4, 1.0, 2.6, 0.0, 0.0, 0.2, 1.7, 1.4, 0.0, 0.0,
    ];
    let reference = rk4(&y0, 8.0, 1e-4, [0.05, -0.08], &tr.times);
    assert_eq!(reference.len(), tr.len());
    let mut worst = 0.0_f64;
    for (k, yref) in reference.iter().enumerate() {
        for (i, s) in tr.at(k).iter().enumerate() {
            for (a, b) in [
                (s.x[0], yref[5 * i]),
                (s.x[1], yref[5 * i + 1]),
                (s.omega, yref[5 * i + 2]),
                (s.omega_hat, yref[5 * i + 3]),
            ] {
                worst = worst.max((a - b).abs());
            }
        }
    }
    assert!(worst < 1e-5, "largest deviation from RK4: {worst:e}");
}

#[test]
fn estimator_error_decays_at_the_rate_of_its_slowest_eigenvalue() {
    // Chain 1–2–3, robot 1 hears ω*: L + B = [[2,−1,0],[−1,2,−1],[0,−1,1]].
    let m = nalgebra::Matrix3::new(2.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 1.0);
    let lam = m
        .symmetric_eigen()
        .eigenvalues
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    // s² + γ₁λ s + γ₁γ₂λ = 0 with γ₁ = 20, γ₂ = 4: complex roots when 400λ² < 320λ.
    let (g1, g2) = (20.0, 4.0);
    let disc = (g1 * lam) * (g1 * lam) - 4.0 * g1 * g2 * lam;
    let rate = if disc < 0.0 {
        0.5 * g1 * lam
    } else {
        0.5 * (g1 * lam - disc.sqrt())
    };
    let robots =
        "(position: [0.8, 0.0], omega: 0.0), (position: [-0.8, 0.0], omega: 3.0), (position: [0.0, 0.8], omega: 1.5)";
    let text = world_text(
        "Distributed(gamma1: 20.0, gamma2: 4.0, graph: Chain, leaders: [1], omega_hat0: 1.0, varsigma_hat0: 0.0)",
        robots,
        "",
    )
    .replace("sample_rate_hz: 10.0", "sample_rate_hz: 200.0");
    let w = LoadOptions::new()
        .check(false)
        .parse(&text, Path::new("x.ron"))
        .unwrap();
    let run = run_kinematic(&w, &mut |_| {}).unwrap();
    let tr = &run.trajectory;
    // envelope: largest |ω̂ᵢ − ω*| over a window longer than the oscillation period
    let period = 2.0 * std::f64::consts::PI / (0.5 * (-disc).max(0.0).sqrt()).max(1e-9);
    let env = |t0: f64| {
        (0..tr.len())
            .filter(|&k| tr.times[k] >= t0 && tr.times[k] < t0 + period)
            .flat_map(|k| {
                let t = tr.times[k];
                tr.at(k).iter().map(move |s| (s.omega_hat - t).abs())
            })
            .fold(0.0_f64, f64::max)
    };
    let (t1, t2) = (2.0, 6.0);
    let measured = (env(t1) / env(t2)).ln() / (t2 - t1);
    assert!(
        (measured - rate).abs() < 0.1 * rate,
        "measured {measured}, eigenvalue rate {rate}"
    );
}

#[test]
fn on_the_path_the_field_reduces_to_s_times_f_prime() {
    for (path, dim, s) in [("Circle(radius: 0.8)", 2usize, 1.0), ("Lissajous3d()", 3, -1.0)] {
        let robots: String = (0..4)
            .map(|i| {
                let w = 0.3 + 2.0 * i as f64;
                let p = if dim == 2 {
                    format!("[{}, {}]", 0.8 * w.cos(), 0.8 * w.sin())
                } else {
                    format!("[{}, {}, {}]", 16.0 * (0.5 * w).cos(), -6.0 * w.sin(), 2.0 * w.cos())
                };
                format!("(position: {p}, omega: {w}),")
            })
            .collect();
        let k = if dim == 2 { "[1.0, 2.0]" } else { "[1.0, 2.0, 3.0]" };
        let text = format!(
            "World(name: \"x\", path: {path}, robots: Explicit([{robots}]), controller: Dgvf(k: {k}, c: 2.0, sensing_radius: 1.0, safety_radius: 0.7), time: (t_end: 10.0))"
        );
        let w = LoadOptions::new()
            .check(false)
            .parse(&text, Path::new("x.ron"))
            .unwrap();
        let mut sys = Kinematic::new(&w);
        let y = sys.initial_state();
        let mut dy = vec![0.0; y.len()];
        sys.rhs(0.0, &y, &mut dy).unwrap();
        let l = sys.layout;
        for i in 0..4 {
            let wi = y[l.w(i)];
            let fp: Vec<f64> = if dim == 2 {
                vec![-0.8 * wi.sin(), 0.8 * wi.cos()]
            } else {
                vec![-8.0 * (0.5 * wi).sin(), -6.0 * wi.cos(), -2.0 * wi.sin()]
            };
            for j in 0..dim {
                assert!((dy[l.x(i) + j] - s * fp[j]).abs() < 1e-12, "robot {i} axis {j}");
            }
        }
    }
}

#[test]
fn expression_paths_have_the_hand_derived_derivatives() {
    // x = 0.8 cos w / D, y = 0.8 sin w cos w / D, D = 1 + 0.3 sin² w
    let text = "World(name: \"x\", path: Expression(x: \"s*cos(w)/(1 + a*sin(w)^2)\", y: \"s*sin(w)*cos(w)/(1+a*sin(w)^2)\", period: 6.283185307179586, params: {\"s\": 0.8, \"a\": 0.3}), robots: Explicit([(position: [0.0, 0.0], omega: 0.0)]), controller: Dgvf(k: [1.0, 1.0], c: 1.0, sensing_radius: 1.0, safety_radius: 0.5), time: (t_end: 10.0))";
    let w = LoadOptions::new().check(false).parse(text, Path::new("x.ron")).unwrap();
    for k in 0..50 {
        let t = -3.0 + 0.13 * k as f64;
        let (s, c) = t.sin_cos();
        let d = 1.0 + 0.3 * s * s;
        let dp = 0.6 * s * c;
        let dpp = 0.6 * (c * c - s * s);
        // x = 0.8 c / d
        let x1 = 0.8 * (-s * d - c * dp) / (d * d);
        let num2 = (-c * d - s * dp + s * dp - c * dpp) * d * d - (-s * d - c * dp) * 2.0 * d * dp;
        let x2 = 0.8 * num2 / d.powi(4);
        // y = 0.4 sin 2t / d
        let (s2, c2) = (2.0 * t).sin_cos();
        let y1 = 0.4 * (2.0 * c2 * d - s2 * dp) / (d * d);
        let u = 2.0 * c2 * d - s2 * dp;
        let up = -4.0 * s2 * d + 2.0 * c2 * dp - 2.0 * c2 * dp - s2 * dpp;
        let y2 = 0.4 * (up * d - 2.0 * u * dp) / (d * d * d);
        let p = w.path.eval(t);
        for (a, b) in [(p.df[0], x1), (p.ddf[0], x2), (p.df[1], y1), (p.ddf[1], y2)] {
            assert!((a - b).abs() < 1e-12, "t = {t}: {a} vs {b}");
        }
    }
}

#[test]
fn a_squeezed_platoon_never_steps_through_r() {
    // c = 2000 pulls every ω onto ω̂ from both sides: gaps settle ~1e-4 above r, where α is
    // extremely stiff. The run must end with finite states and every gap above r.
    let robots =
        "(position: [0.8, 0.0], omega: -2.5), (position: [-0.8, 0.0], omega: 2.5), (position: [0.0, 0.8], omega: 0.0)";
    let text = world_text("Exact", robots, "")
        .replace("c: 2.0", "c: 2000.0")
        .replace("rtol: 1e-8, atol: 1e-10", "rtol: 1e-5, atol: 1e-6");
    let w = LoadOptions::new()
        .check(false)
        .parse(&text, Path::new("x.ron"))
        .unwrap();
    let run = run_kinematic(&w, &mut |_| {}).unwrap();
    let m = evaluate(&run.trajectory, &w.metrics, w.safety_radius, w.sensing_radius);
    assert!(run
        .trajectory
        .samples
        .iter()
        .all(|s| s.omega.is_finite() && s.x.iter().all(|v| v.is_finite())));
    assert!(m.claims.no_overlap, "{m:?}");
    let g = m.min_virtual_gap.unwrap();
    assert!(g > 0.7 && g < 0.71, "min gap {g}");
}
