//! Regression: `atan(tan(w))` (discontinuous at π/2 + kπ) and `sqrt(cos(w)^2)` (= |cos w|,
//! a kink at π/2 + kπ) passed as paths. Now a sampled check against the exact jets
//! refuses a jump in f, f' or f'', naming the derivative and where.

fn error(y: &str) -> String {
    let text = include_str!("../../worlds/si-circle.ron").replace(
        "path: Circle(radius: 0.8),",
        &format!("path: Expression(x: \"cos(w)\", y: \"{y}\", period: 6.283185307179586),"),
    );
    platoon::LoadOptions::new()
        .check(false)
        .parse(&text, std::path::Path::new("c.ron"))
        .expect_err("not C²")
        .to_string()
}

/// The ω in "… at w ≈ 1.570796327: …".
fn at(e: &str) -> f64 {
    e.split("w ≈ ")
        .nth(1)
        .and_then(|s| s.split(':').next())
        .and_then(|s| s.parse().ok())
        .expect(e)
}

/// Distance from ω to the nearest π/2 + kπ.
fn off_pole(w: f64) -> f64 {
    let r = (w - std::f64::consts::FRAC_PI_2).rem_euclid(std::f64::consts::PI);
    r.min(std::f64::consts::PI - r)
}

#[test]
fn a_jump_in_f_is_refused_where_it_is() {
    let e = error("atan(tan(w))");
    assert!(
        e.starts_with("c.ron: path.Expression.y: \"atan(tan(w))\": f of y jumps by 3.1416"),
        "{e}"
    );
    assert!(off_pole(at(&e)) < 1e-9, "{e}");
}

#[test]
fn a_kink_is_refused_where_it_is() {
    let e = error("sqrt(cos(w)^2)");
    assert!(e.contains("f' of y jumps by 2.0000") && e.contains("kink"), "{e}");
    assert!(off_pole(at(&e)) < 1e-9, "{e}");
}

#[test]
fn a_curvature_jump_is_refused() {
    // cos·|cos| is C¹; its second derivative jumps by 4 where cos w = 0
    let e = error("cos(w)*sqrt(cos(w)^2)");
    assert!(e.contains("f'' of y jumps by 4.0"), "{e}");
    assert!(off_pole(at(&e)) < 1e-6, "{e}");
}

#[test]
fn smooth_paths_with_sharp_features_pass() {
    for y in [
        "sin(w)",
        "sin(w)/(1 + 50*cos(w)^2)",
        "sin(w) + 0.01*sin(40*w)",
        "sqrt(cos(w)^2 + 0.01)*sin(w)",
    ] {
        let text = include_str!("../../worlds/si-circle.ron").replace(
            "path: Circle(radius: 0.8),",
            &format!("path: Expression(x: \"cos(w)\", y: \"{y}\", period: 6.283185307179586),"),
        );
        if let Err(e) = platoon::LoadOptions::new()
            .check(false)
            .parse(&text, std::path::Path::new("ok.ron"))
        {
            panic!("{y}: {e}");
        }
    }
}
