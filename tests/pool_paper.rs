//! SPEC §4 pool rows with the default vessel (vessels/huster-0.3.ron) on rapier2d.

use platoon::{evaluate, load_world, run, LoadOptions, Metrics, Trajectory, World};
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

/// The paper's lemniscate row, decided from the written trajectory.csv alone: the
/// columns t, robot, alive, x, y, omega are read back and φ = (x, y) − f(ω) is computed
/// here from the paper's parametrisation (not the program's φ columns or claims).
/// Paper: |φ| ≤ 0.1 m after 26 s; adjacent gaps in (0.7, 1.0) after 16 s.
#[test]
fn pool_lemniscate_path_error_within_a_decimetre_after_26_s() {
    let lemniscate = |w: f64| {
        let d = 1.0 + 0.3 * w.sin().powi(2);
        [0.8 * w.cos() / d, 0.8 * w.sin() * w.cos() / d]
    };
    for name in ["pool-lemniscate", "pool-lemniscate-b"] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_platoon"))
            .args(["run", &format!("worlds/{name}.ron"), "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
        let text = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |c: &str| header.iter().position(|h| *h == c).unwrap();
        let (ct, ca, cx, cy, cw) = (col("t"), col("alive"), col("x"), col("y"), col("omega"));
        // per sample time: the alive robots' ω, and the largest |φ|
        let mut by_t: std::collections::BTreeMap<u64, (Vec<f64>, f64)> = Default::default();
        for line in lines {
            let f: Vec<&str> = line.split(',').collect();
            let num = |k: usize| f[k].parse::<f64>().unwrap();
            if f[ca] != "1" {
                continue;
            }
            let (t, w) = (num(ct), num(cw));
            let p = lemniscate(w);
            let phi = (num(cx) - p[0]).hypot(num(cy) - p[1]);
            let e = by_t.entry((t * 1e6).round() as u64).or_default();
            e.0.push(w);
            e.1 = e.1.max(phi);
        }
        assert!(by_t.len() > 1000, "{name}: {} samples", by_t.len());
        let (mut phi, mut gaps) = (0.0_f64, (f64::INFINITY, 0.0_f64));
        for (t, (w, m)) in &mut by_t {
            let t = *t as f64 * 1e-6;
            if t >= 26.0 {
                phi = phi.max(*m);
            }
            if t >= 16.0 {
                w.sort_by(f64::total_cmp);
                assert_eq!(w.len(), 3, "{name}: three vessels alive at t = {t}");
                for g in w.windows(2).map(|p| p[1] - p[0]) {
                    gaps = (gaps.0.min(g), gaps.1.max(g));
                }
            }
        }
        println!(
            "{name}: max |φ| from 26 s = {phi:.4} m; adjacent gaps from 16 s in [{:.4}, {:.4}]",
            gaps.0, gaps.1
        );
        assert!(phi <= 0.1, "{name}: max |φ| from 26 s = {phi:.4} m");
        assert!(
            gaps.0 > 0.7 && gaps.1 < 1.0,
            "{name}: gaps from 16 s in [{}, {}]",
            gaps.0,
            gaps.1
        );
    }
}

#[test]
fn halving_the_physics_step_does_not_change_the_result() {
    let w = world("pool-circle");
    let text = std::fs::read_to_string("worlds/pool-circle.ron")
        .unwrap()
        .replace("physics_hz: 200.0", "physics_hz: 400.0");
    let w2 = LoadOptions::new()
        .check(false)
        .parse(&text, Path::new("worlds/pool-circle.ron"))
        .unwrap();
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
    // after the start's transient (from 10 s on)
    let k10 = a.times.iter().position(|&t| t >= 10.0).unwrap();
    let late = a.samples[3 * k10..]
        .iter()
        .zip(&b.samples[3 * k10..])
        .map(|(p, q)| (p.x[0] - q.x[0]).hypot(p.x[1] - q.x[1]))
        .fold(0.0_f64, f64::max);
    println!("200 Hz vs 400 Hz: positions differ by up to {dx:.4} m (t = {at} s), {late:.2e} m from 10 s on");
    // In the saturated start the hulls turn at full differential thrust and vessels 2
    // and 3 pass within a millimetre of each other (t ≈ 1.4 s): there the step's
    // zero-order hold moves the thrust switching instants and the two runs part by up
    // to 0.048 m (a sixth of the 0.30 m hull), first order in dt (400 vs 800 Hz:
    // 0.045, 800 vs 1600 Hz: 0.013). Once on the circle they agree to a millimetre.
    assert!(dx < 0.06, "positions differ by up to {dx} m at t = {at}");
    assert!(late < 2e-3, "positions differ by up to {late} m from 10 s on");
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
