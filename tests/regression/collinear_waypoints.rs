//! Regression: collinear waypoints were accepted, giving a "closed waterway" that runs
//! along a line and back, with f' = 0 at the turns. Now refused, scale-relatively.

fn error(points: &str) -> String {
    let text = include_str!("../../worlds/si-circle.ron").replace(
        "path: Circle(radius: 0.8),",
        &format!("path: Waypoints(points: {points}),"),
    );
    platoon::LoadOptions::new()
        .check(false)
        .parse(&text, std::path::Path::new("l.ron"))
        .expect_err("collinear")
        .to_string()
}

#[test]
fn points_on_a_line_are_refused_at_any_scale() {
    for s in [1e-3, 1.0, 3e3] {
        let e = error(&format!(
            "[[0.0, 0.0], [{s}, {s}], [{}, {}], [{}, {}]]",
            3.0 * s,
            3.0 * s,
            2.0 * s,
            2.0 * s
        ));
        assert!(
            e.starts_with("l.ron: path.Waypoints.points: the waypoints all lie on one line"),
            "{e}"
        );
    }
    let e = error("[[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [2.0, 4.0, 6.0]]");
    assert!(e.contains("one line"), "{e}");
}

#[test]
fn a_thin_but_genuine_triangle_is_accepted() {
    let text = include_str!("../../worlds/si-circle.ron").replace(
        "path: Circle(radius: 0.8),",
        "path: Waypoints(points: [[0.0, 0.0], [2.0, 0.0], [1.0, 0.05]]),",
    );
    assert!(platoon::LoadOptions::new()
        .check(false)
        .parse(&text, std::path::Path::new("t.ron"))
        .is_ok());
}
