//! Regression: `(cos(w))^0.5` was refused as "not closed … by 9.672e-9", hiding the
//! cause: a fractional power of a negative base over part of the period. Now f, f', f''
//! are checked finite over the whole period first, naming the operation and its column.

fn error(x: &str) -> String {
    let text = include_str!("../../worlds/si-circle.ron").replace(
        "path: Circle(radius: 0.8),",
        &format!("path: Expression(x: \"{x}\", y: \"sin(w)\", period: 6.283185307179586),"),
    );
    platoon::LoadOptions::new()
        .check(false)
        .parse(&text, std::path::Path::new("d.ron"))
        .expect_err("outside its domain")
        .to_string()
}

#[test]
fn the_domain_problem_is_named() {
    let e = error("(cos(w))^0.5");
    assert!(e.starts_with("d.ron: path.Expression.x: \"(cos(w))^0.5\": "), "{e}");
    assert!(e.contains("fractional power (0.5) of a negative base"), "{e}");
    assert!(e.contains("column 9"), "{e}");
    assert!(!e.contains("not closed"), "{e}");
    // the reported ω is where cos < 0: (π/2, 3π/2)
    let w: f64 = e
        .split("at w = ")
        .nth(1)
        .and_then(|s| s.split(',').next())
        .and_then(|s| s.parse().ok())
        .expect("w");
    assert!(w.cos() < 0.0, "{w}");
    assert!(error("sqrt(cos(w)) + 1").contains("sqrt of a negative number"));
    assert!(error("ln(sin(w) + 0.5)").contains("ln of a negative number"));
    assert!(
        error("1/(cos(w) - cos(w))").contains("division by zero")
            || error("1/(cos(w) - cos(w))").contains("not finite")
    );
    assert!(error("exp(1000*cos(w))").contains("overflows"));
}
