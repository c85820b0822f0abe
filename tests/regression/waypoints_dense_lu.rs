//! Regression: 20 000 waypoints made `check` build and factor a dense 20 000² matrix
//! (3.2 GB, minutes). The cyclic system is now solved in O(m), and the waypoint count is
//! bounded (WAYPOINTS_MAX) so that the sampled checks stay linear.

use platoon::path::{PeriodicSpline, WAYPOINTS_MAX};
use std::f64::consts::PI;

fn ellipse(n: usize) -> Vec<[f64; 3]> {
    (0..n)
        .map(|k| {
            let t = 2.0 * PI * k as f64 / n as f64;
            [2.0 * t.cos(), t.sin(), 0.0]
        })
        .collect()
}

#[test]
fn the_largest_allowed_spline_is_fast_and_right() {
    let t = std::time::Instant::now();
    let s = PeriodicSpline::new(&ellipse(WAYPOINTS_MAX), 2, 2.0 * PI).expect("spline");
    assert!(t.elapsed().as_secs_f64() < 0.5, "{:?}", t.elapsed());
    let p = platoon::Path::Spline(s);
    // knots at cumulative chord length (independent of the spline code)
    let pts = ellipse(WAYPOINTS_MAX);
    let n = pts.len();
    let chord: Vec<f64> = (0..n)
        .map(|i| (pts[(i + 1) % n][0] - pts[i][0]).hypot(pts[(i + 1) % n][1] - pts[i][1]))
        .collect();
    let total: f64 = chord.iter().sum();
    let mut knot = 0.0;
    for k in 0..n {
        if k % 997 == 0 {
            let w = 2.0 * PI * knot / total;
            let f = p.eval(w).f;
            assert!((f[0] - pts[k][0]).hypot(f[1] - pts[k][1]) < 1e-9, "waypoint {k}");
            // curvature of the ellipse (a, b) = (2, 1): κ = ab/(a²sin²θ + b²cos²θ)^{3/2}
            let th = 2.0 * PI * k as f64 / n as f64;
            let kappa = 2.0 / (4.0 * th.sin().powi(2) + th.cos().powi(2)).powf(1.5);
            assert!(
                (p.curvature(w) - kappa).abs() < 1e-3 * kappa,
                "{k}: {} vs {kappa}",
                p.curvature(w)
            );
        }
        knot += chord[k];
    }
}

#[test]
fn twenty_thousand_waypoints_are_refused_at_once() {
    let pts: Vec<String> = ellipse(20_000)
        .iter()
        .map(|p| format!("[{:?}, {:?}]", p[0], p[1]))
        .collect();
    let text = include_str!("../../worlds/si-circle.ron").replace(
        "path: Circle(radius: 0.8),",
        &format!("path: Waypoints(points: [{}]),", pts.join(", ")),
    );
    let t = std::time::Instant::now();
    let e = platoon::LoadOptions::new()
        .check(false)
        .parse(&text, std::path::Path::new("many.ron"))
        .expect_err("too many")
        .to_string();
    assert!(t.elapsed().as_secs_f64() < 1.0);
    assert!(
        e.starts_with("many.ron: path.Waypoints.points: ") && e.contains("got 20000"),
        "{e}"
    );
}
