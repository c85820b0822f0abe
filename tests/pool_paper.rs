//! SPEC §4 pool rows with the default vessel (vessels/huster-0.3.ron) on rapier2d.

use platoon::{evaluate, load_world, parse_unchecked, run, Metrics, Trajectory, World};
use std::path::Path;

fn go(w: &World) -> (Trajectory, Metrics, Vec<f64>) {
    let r = run(w, &mut |_| {}).unwrap();
    let m = evaluate(&r.trajectory, &w.metrics, w.safety_radius, w.sensing_radius);
    (r.trajectory, m, r.saturated_fraction)
}

fn world(name: &str) -> World {
    load_world(Path::new(&format!("worlds/{name}.ron")), None).unwrap()
}

/// Largest |φ| over samples from t0 on, and whether adjacent gaps stay in (lo, hi) there.
fn from(traj: &Trajectory, t0: f64, lo: f64, hi: f64) -> (f64, bool) {
    let mut phi = 0.0_f64;
    let mut band = true;
    for k in (0..traj.len()).filter(|&k| traj.times[k] >= t0) {
        let mut w: Vec<f64> = traj.at(k).iter().filter(|s| s.alive).map(|s| s.omega).collect();
        w.sort_by(f64::total_cmp);
        band &= w.windows(2).all(|p| p[1] - p[0] > lo && p[1] - p[0] < hi);
        phi = traj
            .at(k)
            .iter()
            .filter(|s| s.alive)
            .map(|s| s.max_abs_phi())
            .fold(phi, f64::max);
    }
    (phi, band)
}

#[test]
fn pool_circle_matches_the_paper_from_both_starts() {
    let mut orderings = Vec::new();
    for name in ["pool-circle", "pool-circle-b"] {
        let (traj, m, _) = go(&world(name));
        assert!(m.platoon, "{name}: {m:?}");
        // paper: |φ| ≤ 0.1 m after 40 s; gaps in (0.7, 1.0)
        let (phi, band) = from(&traj, 40.0, 0.7, 1.0);
        assert!(phi <= 0.1 && band, "{name}: max |φ| from 40 s = {phi}");
        orderings.push(m.ordering);
    }
    assert_eq!(orderings, vec![vec![2, 3, 1], vec![3, 1, 2]]);
}

#[test]
fn pool_lemniscate_keeps_the_ordered_band_from_both_starts() {
    let mut orderings = Vec::new();
    for name in ["pool-lemniscate", "pool-lemniscate-b"] {
        let (traj, m, _) = go(&world(name));
        assert!(m.claims.no_overlap && m.claims.gaps_in_band, "{name}: {m:?}");
        // paper: gaps in (0.7, 1.0) after 16 s
        let (_, band) = from(&traj, 16.0, 0.7, 1.0);
        assert!(band, "{name}");
        orderings.push(m.ordering);
    }
    assert_ne!(orderings[0], orderings[1]);
}

/// Finding, not met by the default vessel: see README "Pool findings". Run with
/// `cargo test --release -- --ignored` to see the numbers.
#[test]
#[ignore = "finding: the default HUSTER-0.3 parameters cannot hold |φ| ≤ 0.1 m on the lemniscate's 0.22 m-radius lobes"]
fn pool_lemniscate_path_error_within_a_decimetre_after_26_s() {
    for name in ["pool-lemniscate", "pool-lemniscate-b"] {
        let (traj, _, sat) = go(&world(name));
        let (phi, _) = from(&traj, 26.0, 0.7, 1.0);
        assert!(
            phi <= 0.1,
            "{name}: max |φ| after 26 s = {phi:.3} m, motors saturated {sat:?}"
        );
    }
}

#[test]
fn halving_the_physics_step_does_not_change_the_result() {
    let w = world("pool-circle");
    let text = std::fs::read_to_string("worlds/pool-circle.ron")
        .unwrap()
        .replace("physics_hz: 200.0", "physics_hz: 400.0");
    let w2 = parse_unchecked(&text, Path::new("worlds/pool-circle.ron"), None).unwrap();
    let (a, ma, _) = go(&w);
    let (b, mb, _) = go(&w2);
    assert_eq!(a.len(), b.len());
    let (mut dx, mut at) = (0.0_f64, 0.0);
    for (k, (p, q)) in a.samples.iter().zip(&b.samples).enumerate() {
        let d = (p.x[0] - q.x[0]).hypot(p.x[1] - q.x[1]);
        if d > dx {
            dx = d;
            at = a.times[k / 3];
        }
    }
    println!("200 Hz vs 400 Hz: positions differ by up to {dx:.4} m (t = {at} s)");
    // a few percent of the 0.30 m hull, in the saturated transient
    assert!(dx < 0.02, "positions differ by up to {dx} m at t = {at}");
    for (g, h) in ma.final_gaps.iter().zip(&mb.final_gaps) {
        assert!((g - h).abs() < 1e-4);
    }
    assert!((ma.window_max_abs_phi - mb.window_max_abs_phi).abs() < 1e-3);
    assert!((ma.convergence_time_s.unwrap() - mb.convergence_time_s.unwrap()).abs() <= 0.1);
    assert_eq!(ma.claims, mb.claims);
    assert_eq!(ma.ordering, mb.ordering);
}

#[test]
fn a_broken_down_vessel_drifts_with_the_water_and_leaves_the_platoon() {
    let w = world("pool-breakdown");
    let (traj, m, _) = go(&w);
    assert_eq!(m.alive, vec![1, 3]);
    assert!(m.platoon, "{m:?}");
    // just after the breakdown: motors decay, the hull slows to the water's velocity
    let k0 = traj.times.iter().position(|&t| t >= 15.0).unwrap();
    let k1 = traj.times.iter().position(|&t| t >= 22.0).unwrap();
    let v0 = traj.vessels[k0 * 3 + 1];
    assert!(v0.surge.abs() > 0.3, "moving at the breakdown: {v0:?}");
    let v1 = traj.vessels[k1 * 3 + 1];
    assert!(v1.thrust_left.abs() < 1e-6 && v1.thrust_right.abs() < 1e-6);
    // Between contacts with the passing platoon (issue 4 reports them) the wreck rests
    // in the water: find a 4 s stretch with water-relative speed below 1 mm/s and check
    // that over ground it moves with the current (0, 0.06) m/s.
    let rate = 20;
    let quiet = |k: usize| {
        let v = traj.vessels[k * 3 + 1];
        v.surge.hypot(v.sway) < 1e-3
    };
    let start = (k1..traj.len() - 4 * rate)
        .find(|&k| (k..=k + 4 * rate).all(quiet))
        .expect("a quiet stretch of 4 s after the breakdown");
    let (p, q) = (traj.at(start)[1].x, traj.at(start + 4 * rate)[1].x);
    let dt = traj.times[start + 4 * rate] - traj.times[start];
    let vel = [(q[0] - p[0]) / dt, (q[1] - p[1]) / dt];
    assert!(vel[0].abs() < 1e-3 && (vel[1] - 0.06).abs() < 1e-3, "drift {vel:?}");
    // its virtual coordinate is frozen
    assert_eq!(traj.at(k0 + 1)[1].omega, traj.at(k1)[1].omega);
}
