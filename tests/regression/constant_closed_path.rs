//! Regression: a constant closed path (`x: "1"`, `y: "1"` with a period) hung `check`
//! (every sample pair "crossed"). Now f' ≡ 0 is refused: a point is not a path.

#[test]
fn a_point_is_not_a_path() {
    let text = include_str!("../../worlds/si-circle.ron").replace(
        "path: Circle(radius: 0.8),",
        "path: Expression(x: \"1\", y: \"1\", period: 6.283185307179586),",
    );
    let t = std::time::Instant::now();
    let e = platoon::LoadOptions::new()
        .check(false)
        .parse(&text, std::path::Path::new("p.ron"))
        .expect_err("a point")
        .to_string();
    assert!(t.elapsed().as_secs_f64() < 1.0);
    assert!(e.starts_with("p.ron: path.Expression: f' ≡ 0"), "{e}");
    assert!(e.contains("single point (1, 1)"), "{e}");
    // and the crossing search on such a path returns at once, empty
    let e = |s: &str| platoon::path::Expr::parse(s, &Default::default()).expect("parse");
    let p = platoon::Path::Expression {
        coords: vec![e("1"), e("1")],
        period: Some(1.0),
    };
    assert!(platoon::path::crossings(&p, 1e-6).is_empty());
}
