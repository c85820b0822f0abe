//! Regression: deeply nested expressions overflowed the stack (parser, folding and
//! evaluation recurse); now a clear error with the column.

#[test]
fn nesting_beyond_the_limit_is_an_error_not_a_crash() {
    let deep = format!("{}w{}", "(".repeat(5000), ")".repeat(5000));
    let text = format!(
        "World(name: \"x\", path: Expression(x: \"{deep}\", y: \"w\"), robots: Explicit([(position: [0.0, 0.0], omega: 0.0)]), controller: Dgvf(k: [1.0, 1.0], c: 1.0, sensing_radius: 1.0, safety_radius: 0.5), time: (t_end: 10.0))"
    );
    let e = platoon::LoadOptions::new()
        .check(false)
        .parse(&text, std::path::Path::new("deep.ron"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("path.Expression.x") && e.contains("nested deeper than"),
        "{}",
        &e[..e.len().min(200)]
    );
    assert!(e.len() < 400, "the message quotes at most the start of the expression");
}
