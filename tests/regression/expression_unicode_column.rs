//! Regression: `cos(ω)` was reported as "unexpected 'Ï'" (a byte shown as a character,
//! at a byte column). Errors now show the character and count columns in characters.

#[test]
fn a_non_ascii_character_is_named_at_its_character_column() {
    let text = include_str!("../../worlds/si-circle.ron").replace(
        "path: Circle(radius: 0.8),",
        "path: Expression(x: \"cos(ω)\", y: \"sin(w)\", period: 6.283185307179586),",
    );
    let e = platoon::LoadOptions::new()
        .check(false)
        .parse(&text, std::path::Path::new("u.ron"))
        .expect_err("ω is not a name")
        .to_string();
    assert!(e.starts_with("u.ron: path.Expression.x: "), "{e}");
    assert!(e.contains("at column 5: unexpected character 'ω'"), "{e}");
    assert!(e.contains("write w for ω"), "{e}");
    assert!(!e.contains('Ï'), "{e}");
}

#[test]
fn later_columns_count_characters_after_multibyte_ones() {
    let params = std::collections::BTreeMap::new();
    // 'é' is two bytes; the unknown name q is the 5th character
    let e = platoon::path::Expr::parse("é", &params).expect_err("not a name");
    assert_eq!(e.col, 1);
    let e = platoon::path::Expr::parse("w + ω", &params).expect_err("not a name");
    assert_eq!(e.col, 5);
    let e = platoon::path::Expr::parse("w  +  q", &params).expect_err("unknown");
    assert_eq!(e.col, 7);
}
