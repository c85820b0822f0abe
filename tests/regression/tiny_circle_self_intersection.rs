//! Regression: a 1e-4 m circle was reported as self-intersecting: the crossing search
//! used absolute tolerances (a 1e-14 determinant, a 1e-6 m gap) that a small path's
//! neighbouring samples met. Tolerances are now relative to the path's scale.

use platoon::path::crossings;
use platoon::Path;

#[test]
fn no_circle_crosses_itself() {
    for r in [1e-6, 1e-4, 1e-3, 0.8, 1e4] {
        let c = Path::Circle {
            radius: r,
            center: [0.5, -0.5],
            period: 2.0 * std::f64::consts::PI,
        };
        // the tolerances conditions, report and plot pass
        for tol in [1e-6, 1e-6 * (1.0 + r)] {
            assert!(crossings(&c, tol).is_empty(), "radius {r}");
        }
    }
}

#[test]
fn a_small_circle_world_has_no_crossing_warning() {
    let text = include_str!("../../worlds/si-circle.ron")
        .replace("path: Circle(radius: 0.8),", "path: Circle(radius: 0.001),");
    let w = platoon::LoadOptions::new()
        .check(false)
        .parse(&text, std::path::Path::new("tiny.ron"))
        .expect("valid path");
    let a = platoon::assess(&w);
    assert!(a.facts.crossings.is_empty(), "{:?}", a.facts.crossings);
}
