//! SPEC §4, single-integrator rows: what the paper states, asserted on our runs.

use platoon::{evaluate, load_world, run_kinematic, Metrics, Trajectory, World};
use std::path::Path;

fn run(name: &str) -> (World, Trajectory, Metrics) {
    let w = load_world(Path::new(&format!("worlds/{name}.ron")), None).unwrap();
    let r = run_kinematic(&w, &mut |_| {}).unwrap();
    let m = evaluate(&r.trajectory, &w.metrics, w.safety_radius, w.sensing_radius);
    (w, r.trajectory, m)
}

/// Adjacent gaps of the alive robots at every sample from `t0` on lie in (lo, hi).
fn gaps_in_band_from(traj: &Trajectory, t0: f64, lo: f64, hi: f64) -> bool {
    (0..traj.len()).filter(|&k| traj.times[k] >= t0).all(|k| {
        let mut w: Vec<f64> = traj.at(k).iter().filter(|s| s.alive).map(|s| s.omega).collect();
        w.sort_by(f64::total_cmp);
        w.windows(2).all(|p| p[1] - p[0] > lo && p[1] - p[0] < hi)
    })
}

#[test]
fn pool_circle_single_integrators_form_the_platoon() {
    let (_, traj, m) = run("si-circle");
    assert!(m.platoon, "{m:?}");
    // paper: |φ| ≤ 0.1 m after 40 s; gaps in (0.7, 1.0)
    assert!(m.convergence_time_s.unwrap() <= 40.0);
    assert!(gaps_in_band_from(&traj, 40.0, 0.7, 1.0));
    assert!((0..traj.len())
        .filter(|&k| traj.times[k] >= 40.0)
        .all(|k| traj.at(k).iter().all(|s| s.max_abs_phi() <= 0.1)));
}

#[test]
fn pool_lemniscate_single_integrators_form_the_platoon() {
    let (_, traj, m) = run("si-lemniscate");
    assert!(m.platoon, "{m:?}");
    // paper: |φ| ≤ 0.1 m after 26 s; gaps in (0.7, 1.0) after 16 s
    assert!(m.convergence_time_s.unwrap() <= 26.0);
    assert!(gaps_in_band_from(&traj, 16.0, 0.7, 1.0));
}

#[test]
fn lissajous_two_starts_two_orderings() {
    let (wa, _, a) = run("lissajous3d");
    let (_, _, b) = run("lissajous3d-b");
    for m in [&a, &b] {
        assert!(m.platoon, "{m:?}");
        // φ → 0 after about 17 s
        assert!(m.convergence_time_s.unwrap() <= 20.0, "{:?}", m.convergence_time_s);
        assert!(m.final_max_abs_phi < 0.05);
        // |ω̇| → 1, here with s = (−1)³ = −1 (SPEC §5)
        assert!(
            m.final_omega_dot.iter().all(|v| (v - wa.direction).abs() < 0.01),
            "{:?}",
            m.final_omega_dot
        );
        assert!(m.final_gaps.iter().all(|g| *g > 0.4 && *g < 0.6));
        assert_eq!(m.ordering.len(), 10);
    }
    assert_ne!(a.ordering, b.ordering, "two starts must give two orderings");
}

#[test]
fn breakdown_dgvf_keeps_a_six_robot_platoon_fixed_ordering_does_not() {
    let (_, _, d) = run("lissajous3d-breakdown");
    assert_eq!(d.alive, vec![1, 6, 7, 8, 9, 10]);
    assert!(d.platoon, "{d:?}");
    let (_, _, f) = run("lissajous3d-breakdown-fixed");
    assert_eq!(f.alive, vec![1, 6, 7, 8, 9, 10]);
    assert!(!f.platoon);
    // The hole left by robots 2–5 stays open: an adjacent gap far outside (r, R).
    assert!(!f.claims.gaps_in_band);
    assert!(f.final_gaps.iter().any(|g| *g > 1.5), "{:?}", f.final_gaps);
}

#[test]
fn fixed_ordering_without_breakdown_holds_its_band() {
    // Control for the comparison above: nothing broken, claims 1–3 hold; the baseline has
    // no repulsion, so its transient may still overlap (claim 4 is reported as found).
    let (_, _, m) = run("lissajous3d-fixed");
    assert!(
        m.claims.path_convergence && m.claims.common_speed && m.claims.gaps_in_band,
        "{m:?}"
    );
    assert_eq!(m.ordering, (1..=10).collect::<Vec<_>>());
}

#[test]
fn constant_disturbances_small_keeps_medium_offsets_large_breaks() {
    let (w, small_traj, small) = run("lissajous3d-disturbance-0.1");
    assert!(small.platoon, "{small:?}");
    let (_, medium_traj, medium) = run("lissajous3d-disturbance-1");
    // platoon-like: ordered gaps in band, no overlap, but off the path
    assert!(medium.claims.gaps_in_band && medium.claims.no_overlap);
    assert!(!medium.claims.path_convergence);
    // With f′ frozen, φ̇ = d − kφ − f′(ω̇ − s) and the estimator pins ω̇ to s, so the
    // offset settles at d/k per axis: |φ| = √3·|d|/k. f′ turns as fast as k relaxes,
    // so over the last Lissajous period (4π s) each robot's mean |φ| stays within
    // 0.6–1.25 of it and its maximum within 1.6, for d = 0.1 and d = 1 alike (linear in d).
    let k = w.gains()[0];
    for (traj, d) in [(&small_traj, 0.1), (&medium_traj, 1.0)] {
        let reference = 3f64.sqrt() * d / k;
        let t_end = traj.times[traj.len() - 1];
        for i in 0..traj.robots {
            let norms: Vec<f64> = (0..traj.len())
                .filter(|&j| traj.times[j] >= t_end - 4.0 * std::f64::consts::PI)
                .map(|j| traj.at(j)[i].phi.iter().map(|x| x * x).sum::<f64>().sqrt())
                .collect();
            let mean = norms.iter().sum::<f64>() / norms.len() as f64 / reference;
            let max = norms.iter().fold(0.0f64, |m, x| m.max(*x)) / reference;
            assert!(
                (0.6..1.25).contains(&mean) && max < 1.6,
                "d = {d}, robot {}: mean |φ| {mean:.3} and max {max:.3} × √3|d|/k",
                i + 1
            );
        }
    }
    let (_, _, large) = run("lissajous3d-disturbance-3");
    assert!(!large.claims.path_convergence || !large.claims.common_speed);
    assert!(!large.platoon);
}
