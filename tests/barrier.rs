//! The barrier safety filter, decided by independent computations: the QP solver
//! against an enumeration of every active set, the head-on pair against its closed
//! form, and 10,000 random starts of two disturbed single integrators integrated
//! exactly, tick by tick, in this file.

#![allow(clippy::needless_range_loop)]

use platoon::qp::{Constraints, QpFailure, QpSolver};
use platoon::safety::{BarrierFilter, BarrierInput, BarrierMode, BarrierParams};
use rand::{Rng, SeedableRng};

/// Weighted projection of x0 onto {x : a_k x = b_k, k in set}: minimise Σ w (x − x0)²
/// by the normal equations of the Lagrangian, solved by Gaussian elimination.
fn project_on(w: &[f64], x0: &[f64], rows: &[(Vec<f64>, f64)], set: &[usize]) -> Option<Vec<f64>> {
    let n = x0.len();
    let q = set.len();
    // x = x0 − W⁻¹ Aᵀ λ with (A W⁻¹ Aᵀ) λ = A x0 − b
    let mut m = vec![vec![0.0; q + 1]; q];
    for (r, &i) in set.iter().enumerate() {
        for (c, &j) in set.iter().enumerate() {
            m[r][c] = (0..n).map(|k| rows[i].0[k] * rows[j].0[k] / w[k]).sum();
        }
        m[r][q] = (0..n).map(|k| rows[i].0[k] * x0[k]).sum::<f64>() - rows[i].1;
    }
    for col in 0..q {
        let piv = (col..q).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if m[piv][col].abs() < 1e-10 {
            return None; // dependent normals
        }
        m.swap(col, piv);
        for r in 0..q {
            if r != col {
                let f = m[r][col] / m[col][col];
                for c in col..=q {
                    m[r][c] -= f * m[col][c];
                }
            }
        }
    }
    let lam: Vec<f64> = (0..q).map(|r| m[r][q] / m[r][r]).collect();
    Some(
        (0..n)
            .map(|k| x0[k] - set.iter().zip(&lam).map(|(&i, l)| rows[i].0[k] * l).sum::<f64>() / w[k])
            .collect(),
    )
}

/// The optimum by brute force: the best feasible projection onto every subset of at
/// most n constraints (the optimum is one of them); None if none is feasible.
fn brute_force(w: &[f64], x0: &[f64], rows: &[(Vec<f64>, f64)]) -> Option<Vec<f64>> {
    let (n, m) = (x0.len(), rows.len());
    let mut best: Option<(f64, Vec<f64>)> = None;
    for mask in 0u32..(1 << m) {
        if mask.count_ones() as usize > n {
            continue;
        }
        let set: Vec<usize> = (0..m).filter(|i| mask & (1 << i) != 0).collect();
        let Some(x) = project_on(w, x0, rows, &set) else {
            continue;
        };
        // met to rounding, relative to the size of the terms
        let xn = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let feasible = rows.iter().all(|(a, b)| {
            let an = a.iter().map(|v| v * v).sum::<f64>().sqrt();
            (0..n).map(|k| a[k] * x[k]).sum::<f64>() <= b + 1e-9 * (1.0 + b.abs() + an * xn)
        });
        if !feasible {
            continue;
        }
        let f: f64 = (0..n).map(|k| w[k] * (x[k] - x0[k]).powi(2)).sum();
        if best.as_ref().is_none_or(|(g, _)| f < *g) {
            best = Some((f, x));
        }
    }
    best.map(|b| b.1)
}

#[test]
fn qp_matches_an_enumeration_of_active_sets_on_random_programs() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
    let mut solver = QpSolver::default();
    let mut cons = Constraints::default();
    let (mut solved, mut infeasible) = (0, 0);
    for case in 0..3000 {
        let n = rng.random_range(1..=4);
        let m = rng.random_range(0..=9);
        // weights over six orders of magnitude (the slack's weight is 10⁴)
        let w: Vec<f64> = (0..n).map(|_| 10f64.powf(rng.random_range(-1.0..5.0))).collect();
        let x0: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
        let mut rows = Vec::new();
        for k in 0..m {
            let mut a: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            if k > 0 && rng.random::<f64>() < 0.15 {
                // parallel and repeated normals, the degenerate cases
                let s = rng.random_range(-2.0..2.0);
                a = rows.iter().map(|r: &(Vec<f64>, f64)| r.0.clone()).next_back().unwrap();
                a.iter_mut().for_each(|x| *x *= s);
            }
            let b = rng.random_range(-1.0..1.0);
            rows.push((a, b));
        }
        cons.reset(n);
        for (a, b) in &rows {
            cons.push(a, *b);
        }
        let mut x = vec![0.0; n];
        let got = solver.solve(&w, &x0, &cons, &mut x);
        match (got, brute_force(&w, &x0, &rows)) {
            (Ok(()), Some(want)) => {
                let scale = 1.0 + want.iter().map(|v| v.abs()).fold(0.0, f64::max);
                for k in 0..n {
                    assert!((x[k] - want[k]).abs() < 1e-6 * scale, "case {case}: {x:?} vs {want:?}");
                }
                solved += 1;
            }
            (Err(QpFailure::Infeasible), None) => infeasible += 1,
            (g, b) => {
                let res: Vec<f64> = rows
                    .iter()
                    .map(|(a, bb)| (0..n).map(|k| a[k] * x[k]).sum::<f64>() - bb)
                    .collect();
                panic!("case {case}: solver {g:?} x {x:?} residuals {res:?}, brute force {b:?}, rows {rows:?}")
            }
        }
    }
    assert!(
        solved > 1500 && infeasible > 100,
        "{solved} solved, {infeasible} infeasible"
    );
}

fn params(gain: f64, disturbance: f64) -> BarrierParams {
    BarrierParams {
        gain,
        margin: 0.0,
        lag: 0.0,
        disturbance,
        relative_disturbance: 2.0 * disturbance,
        radius: 0.15,
        max_speed: None,
        look_ahead: 0.0,
        max_yaw_rate: None,
        mode: BarrierMode::Decentralised,
        deadlock_fraction: 0.1,
        deadlock_time: 2.0,
        off_path: 0.1,
    }
}

/// Two robots head-on at ±d/2 on x, commanded toward each other at v: each takes half
/// of ḣ ≥ −γh, so each may close at min(v, γh/2); filtered over ticks of T with the
/// velocities held, h_k = h₀ (1 − γT)^k once the barrier binds (closed form).
#[test]
fn head_on_pair_follows_the_closed_form() {
    let (gain, t_tick, v) = (4.0, 0.05, 1.0);
    for mode in [BarrierMode::Decentralised, BarrierMode::Centralised] {
        let mut p = params(gain, 0.0);
        p.mode = mode;
        let mut f = BarrierFilter::new(p, 2);
        let mut x = [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]];
        let d_hull = 0.3;
        let mut changed = Vec::new();
        let mut bound_ticks = 0u64;
        let (mut h_min, mut max_change) = (f64::INFINITY, 0.0f64);
        for k in 0..200 {
            let h = (x[1][0] - x[0][0]) - d_hull;
            h_min = h_min.min(h);
            let mut u = [[v, 0.0, 0.0], [-v, 0.0, 0.0]];
            // measured velocities: symmetric, so the split is at 0
            let vel = [[u[0][0], 0.0, 0.0], [u[1][0], 0.0, 0.0]];
            let inp = BarrierInput {
                t: k as f64 * t_tick,
                dim: 2,
                positions: &x,
                velocities: &vel,
                controlled: &[true, true],
                phi: &[1.0, 1.0],
                headings: &[0.0, std::f64::consts::PI],
                walls: None,
            };
            f.filter(&inp, &mut u, &mut changed);
            let want = v.min(0.5 * gain * h);
            assert!(
                (u[0][0] - want).abs() < 1e-9 && (u[1][0] + want).abs() < 1e-9,
                "{mode:?} tick {k}: {u:?}"
            );
            assert!(u[0][1].abs() < 1e-12 && u[1][1].abs() < 1e-12);
            x[0][0] += t_tick * u[0][0];
            x[1][0] += t_tick * u[1][0];
            let h_next = (x[1][0] - x[0][0]) - d_hull;
            if 0.5 * gain * h < v {
                // counted as a change above 1e-9 (1 + ‖u_nom‖), as the report documents
                bound_ticks += u64::from(v - 0.5 * gain * h > 1e-9 * (1.0 + v));
                max_change = max_change.max(v - 0.5 * gain * h);
                assert!(
                    (h_next - h * (1.0 - gain * t_tick)).abs() < 1e-9 * (1.0 + h),
                    "{mode:?} tick {k}"
                );
            }
            assert!(h_next > 0.0);
        }
        assert!(bound_ticks > 150, "{bound_ticks}");
        let r = f.finish(10.0);
        // the report's figures against this test's own bookkeeping
        assert_eq!(r.ticks, 200);
        assert_eq!(r.active_ticks, bound_ticks, "{mode:?}");
        assert_eq!(r.active_robot_ticks, 2 * bound_ticks);
        assert!((r.min_barrier - h_min).abs() < 1e-12 && r.min_barrier > 0.0, "{r:?}");
        assert!(
            (r.max_correction - max_change).abs() < 1e-9,
            "{} vs {max_change}",
            r.max_correction
        );
        assert_eq!((r.infeasible, r.solver_failures), (0, 0));
    }
}

/// 10,000 random starts of two single integrators, each disturbed by a sinusoid of
/// amplitude ≤ δ (random frequency and phase), with random nominal commands aimed at
/// each other; the filtered command is held over each tick and the motion integrated
/// in closed form. The enclosing discs must never overlap, checked 20 times per tick.
#[test]
fn robust_barrier_keeps_disturbed_pairs_apart_from_ten_thousand_starts() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2017);
    let (t_tick, gain, delta, rho) = (0.05, 10.0, 0.2, 0.15);
    let mut f_params = params(gain, delta);
    f_params.radius = rho;
    let mut changed = Vec::new();
    let mut worst = f64::INFINITY;
    for case in 0..10_000 {
        let mut filt = BarrierFilter::new(f_params.clone(), 2);
        // start outside the discs, some near-touching
        let dist = 2.0 * rho
            + if case % 4 == 0 {
                rng.random_range(0.0..0.01)
            } else {
                rng.random_range(0.0..1.5)
            };
        let th: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let mut x = [[0.0, 0.0, 0.0], [dist * th.cos(), dist * th.sin(), 0.0]];
        let dist_params: Vec<(f64, f64, f64, f64)> = (0..2)
            .map(|_| {
                (
                    rng.random_range(0.0..delta),
                    rng.random_range(0.1..20.0),
                    rng.random_range(0.0..std::f64::consts::TAU),
                    rng.random_range(0.0..std::f64::consts::TAU),
                )
            })
            .collect();
        // d(t) = a (cos(ωt + φ) (cos β, sin β)): |d| ≤ a ≤ δ; ∫ d exactly
        let disp = |i: usize, t0: f64, t1: f64| {
            let (a, w, ph, be) = dist_params[i];
            let s = a * ((w * t1 + ph).sin() - (w * t0 + ph).sin()) / w;
            [s * be.cos(), s * be.sin()]
        };
        let speed = rng.random_range(0.1..3.0);
        let mut vel = [[0.0; 3]; 2];
        for k in 0..60 {
            let t0 = k as f64 * t_tick;
            let d = [x[1][0] - x[0][0], x[1][1] - x[0][1]];
            let n = d[0].hypot(d[1]).max(1e-12);
            let jitter = rng.random_range(-0.5..0.5);
            let mut u = [
                [speed * (d[0] / n) + jitter, speed * (d[1] / n), 0.0],
                [-speed * (d[0] / n), -speed * (d[1] / n) - jitter, 0.0],
            ];
            let inp = BarrierInput {
                t: t0,
                dim: 2,
                positions: &x,
                velocities: &vel,
                controlled: &[true, true],
                phi: &[1.0, 1.0],
                headings: &[0.0, 0.0],
                walls: None,
            };
            filt.filter(&inp, &mut u, &mut changed);
            let start = x;
            for s in 1..=20 {
                let t = t0 + t_tick * s as f64 / 20.0;
                let mut p = start;
                for i in 0..2 {
                    let e = disp(i, t0, t);
                    p[i][0] += (t - t0) * u[i][0] + e[0];
                    p[i][1] += (t - t0) * u[i][1] + e[1];
                }
                let gap = (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]) - 2.0 * rho;
                worst = worst.min(gap);
                assert!(gap >= -1e-12, "case {case} tick {k}: discs overlap by {gap}");
                if s == 20 {
                    x = p;
                }
            }
            for i in 0..2 {
                vel[i] = [(x[i][0] - start[i][0]) / t_tick, (x[i][1] - start[i][1]) / t_tick, 0.0];
            }
        }
        let r = filt.finish(3.0);
        assert_eq!(r.solver_failures, 0);
    }
    // the test reaches the boundary: it would fail a filter that ignored δ
    assert!(worst < 0.01, "closest approach {worst}");
}

/// Without the robust term the same disturbances do bring discs into contact: the
/// previous test is not passing for want of trying.
#[test]
fn without_the_disturbance_bound_disturbed_pairs_touch() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (t_tick, gain, delta, rho) = (0.05, 10.0, 0.2, 0.15);
    let mut touched = 0;
    let mut changed = Vec::new();
    for _case in 0..200 {
        let mut filt = BarrierFilter::new(params(gain, 0.0), 2);
        let th: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let dist = 2.0 * rho + 0.5;
        let mut x = [[0.0, 0.0, 0.0], [dist * th.cos(), dist * th.sin(), 0.0]];
        let mut hit = false;
        for k in 0..60 {
            let d = [x[1][0] - x[0][0], x[1][1] - x[0][1]];
            let n = d[0].hypot(d[1]);
            let mut u = [[d[0] / n, d[1] / n, 0.0], [-d[0] / n, -d[1] / n, 0.0]];
            let inp = BarrierInput {
                t: k as f64 * t_tick,
                dim: 2,
                positions: &x,
                velocities: &[[0.0; 3]; 2],
                controlled: &[true, true],
                phi: &[1.0, 1.0],
                headings: &[0.0, 0.0],
                walls: None,
            };
            filt.filter(&inp, &mut u, &mut changed);
            // the worst disturbance: each pushed toward the other at δ
            for i in 0..2 {
                let s = if i == 0 { 1.0 } else { -1.0 };
                x[i][0] += t_tick * (u[i][0] + s * delta * d[0] / n);
                x[i][1] += t_tick * (u[i][1] + s * delta * d[1] / n);
            }
            hit |= (x[1][0] - x[0][0]).hypot(x[1][1] - x[0][1]) < 2.0 * rho;
        }
        touched += usize::from(hit);
    }
    assert_eq!(touched, 200);
}

fn platoon(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_platoon"))
        .args(args)
        .output()
        .expect("runs")
}

/// contact-self-intersection: five single integrators whose platoon is longer than the
/// loop meet at the crossing (9 contacts, 166 mm deep, without the filter); with
/// `--safety-filter` the exact clearance at every monitoring instant never reaches 0.
#[test]
fn self_intersection_has_no_contact_with_the_filter() {
    for (flag, contacts_expected) in [(None, false), (Some("--safety-filter"), true)] {
        let mut args = vec!["run", "worlds/contact-self-intersection.ron", "--json", "-q"];
        args.extend(flag);
        let out = platoon(&args);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let contacts = s["safety"]["hull_contacts"].as_u64().unwrap();
        let min = s["safety"]["min_hull_clearance_m"].as_f64().unwrap();
        if contacts_expected {
            assert_eq!(contacts, 0, "{s}");
            assert!(min > 0.0);
            assert!(s["safety_filter"]["active_ticks"].as_u64().unwrap() > 0);
            assert_eq!(s["safety_filter"]["infeasible"].as_u64(), Some(0));
        } else {
            assert!(contacts > 0 && s.get("safety_filter").is_none());
        }
    }
}

/// A filter without a hull to keep apart is refused, naming the field.
#[test]
fn a_filter_needs_a_hull() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string("worlds/si-circle.ron").unwrap();
    let text = text.replacen("time:", "safety_filter: Barrier(gain: 2.0),\n    time:", 1);
    let p = dir.path().join("w.ron");
    std::fs::write(&p, text).unwrap();
    let out = platoon(&["run", p.to_str().unwrap(), "-q"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("safety_filter") && err.contains("hull"), "{err}");
}

/// The default disturbance bounds: a uniform current drifts every vessel alike, so it
/// bounds each robot's error (walls, obstacles) but not the difference of two (pairs);
/// a vortex varies across the pool, so pairs take twice its bound; a given δ makes
/// δ_rel = 2δ. Checked against the currents' speeds, computed here.
#[test]
fn default_disturbance_bounds_follow_the_currents() {
    let dir = tempfile::tempdir().unwrap();
    let vessel = std::fs::canonicalize("vessels/huster-0.3.ron").unwrap();
    let base = std::fs::read_to_string("worlds/pool-circle.ron")
        .unwrap()
        .replace("../vessels/huster-0.3.ron", vessel.to_str().unwrap());
    let world = |currents: &str, filter: &str| {
        let text = base
            .replace(
                "        mocap:",
                &format!("        currents: [{currents}],\n        mocap:"),
            )
            .replacen("time:", &format!("safety_filter: Barrier({filter}),\n    time:"), 1);
        let p = dir.path().join("w.ron");
        std::fs::write(&p, text).unwrap();
        platoon::world::load(&p, None).unwrap().barrier.unwrap()
    };
    let b = world("Uniform(velocity: (0.12, -0.05))", "");
    assert!((b.disturbance - 0.13).abs() < 1e-12, "{}", b.disturbance);
    assert_eq!(b.relative_disturbance, 0.0);
    let b = world("Uniform(velocity: (0.12, -0.05))", "disturbance: 0.04");
    assert_eq!((b.disturbance, b.relative_disturbance), (0.04, 0.08));
    let b = world("Uniform(velocity: (0.12, -0.05))", "relative_disturbance: 0.01");
    assert_eq!(b.relative_disturbance, 0.01);
    // a Lamb–Oseen vortex peaks at 0.0640 Γ / ρ_c at r ≈ 1.1209 ρ_c, inside the pool
    let b = world("Vortex(center: (0.0, 0.0), circulation: 0.5, core_radius: 0.5)", "");
    let peak = 0.5 / (2.0 * std::f64::consts::PI * 1.1209 * 0.5) * (1.0 - (-1.1209f64 * 1.1209).exp());
    assert!(
        (b.disturbance - peak).abs() < 2e-3 * peak,
        "{} vs {peak}",
        b.disturbance
    );
    assert!((b.relative_disturbance - 2.0 * b.disturbance).abs() < 1e-12);
}

/// `--plot` draws the filter's figure from barrier.csv (and only with a filter).
#[test]
fn the_filter_figure_comes_from_barrier_csv() {
    let dir = tempfile::tempdir().unwrap();
    let (with, without) = (dir.path().join("with"), dir.path().join("without"));
    for (out, flag) in [(&with, Some("--safety-filter")), (&without, None)] {
        let mut args = vec![
            "run",
            "worlds/contact-crossing.ron",
            "-q",
            "--plot",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(flag);
        let r = platoon(&args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    let svg = std::fs::read_to_string(with.join("barrier.svg")).unwrap();
    // one point per physics step on each line (the pool's thrust level): 20 s at 200 Hz
    let rows = std::fs::read_to_string(with.join("barrier.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(rows, 4000);
    assert!(
        svg.contains("smallest barrier value") && svg.contains("<polyline"),
        "{svg:.300}"
    );
    assert!(with.join("barrier.png").exists());
    assert!(!without.join("barrier.svg").exists() && !without.join("barrier.csv").exists());
}
