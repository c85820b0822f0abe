//! The target's rate ν (ω̇* = s ν): the platoon settles at ω̇ = s ν and moves along the
//! path at ν times the paper's speed; ν = 1 is the paper's world exactly.

use platoon::output::trajectory_csv;
use platoon::{evaluate, run, LoadOptions};
use std::path::Path;

fn si_circle(edit: &str) -> String {
    std::fs::read_to_string("worlds/si-circle.ron")
        .unwrap()
        .replace("target: (omega0: 0.0),", edit)
}

#[test]
fn a_slower_target_gives_a_slower_platoon() {
    let nu = 0.25;
    let text = si_circle(&format!("target: (omega0: 0.0, rate: {nu}),"))
        .replace(
            "metrics: (final_window_s: 5.0,",
            "metrics: (min_speed: 0.125, final_window_s: 5.0,",
        )
        .replace("t_end: 60.0", "t_end: 120.0");
    let w = LoadOptions::new()
        .check(false)
        .parse(&text, Path::new("worlds/si-circle.ron"))
        .unwrap();
    let r = run(&w, &mut |_| {}).unwrap();
    let m = evaluate(&r.trajectory, &w.metrics, w.safety_radius, w.sensing_radius);
    assert!(m.platoon, "{m:?}");
    // 2D: s = +1; each robot's ω̇ is ν at the end, and its speed over ground ρ ν
    let n = w.len();
    let k = r.trajectory.len() - 1;
    let (t0, t1) = (r.trajectory.times[k - 1], r.trajectory.times[k]);
    for i in 0..n {
        let (a, b) = (r.trajectory.samples[(k - 1) * n + i], r.trajectory.samples[k * n + i]);
        assert!((b.omega_dot - nu).abs() < 1e-3, "robot {i}: ω̇ = {}", b.omega_dot);
        let v = (b.x[0] - a.x[0]).hypot(b.x[1] - a.x[1]) / (t1 - t0);
        assert!(
            (v - 0.8 * nu).abs() < 0.01 * 0.8 * nu,
            "robot {i}: speed {v} m/s, ρν = {}",
            0.8 * nu
        );
    }
}

#[test]
fn the_papers_rate_is_the_paper_exactly() {
    let a = LoadOptions::new()
        .check(false)
        .parse(&si_circle("target: (omega0: 0.0),"), Path::new("worlds/si-circle.ron"))
        .unwrap();
    let b = LoadOptions::new()
        .check(false)
        .parse(
            &si_circle("target: (omega0: 0.0, rate: 1.0),"),
            Path::new("worlds/si-circle.ron"),
        )
        .unwrap();
    let (ra, rb) = (run(&a, &mut |_| {}).unwrap(), run(&b, &mut |_| {}).unwrap());
    assert_eq!(trajectory_csv(&ra.trajectory), trajectory_csv(&rb.trajectory));
    assert_eq!(
        platoon::world::to_ron(&a.resolved_file),
        platoon::world::to_ron(&b.resolved_file)
    );
}

#[test]
fn a_rate_claim_2_cannot_meet_is_refused() {
    let e = LoadOptions::new()
        .check(false)
        .parse(&si_circle("target: (omega0: 0.0, rate: 0.2),"), Path::new("w.ron"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("metrics.min_speed") && e.contains("target.rate"), "{e}");
    let e = LoadOptions::new()
        .check(false)
        .parse(&si_circle("target: (omega0: 0.0, rate: 0.0),"), Path::new("w.ron"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("target.rate") && e.contains("ν"), "{e}");
}
