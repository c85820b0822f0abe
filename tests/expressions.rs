//! The expression engine through its public API: grammar and precedence, jets against
//! closed-form derivatives, the size limit at its boundary, and error columns.

use platoon::path::{Expr, MAX_DEPTH, MAX_TOKENS};
use std::collections::BTreeMap;

fn p(s: &str) -> Expr {
    Expr::parse(s, &BTreeMap::new()).unwrap_or_else(|e| panic!("{s}: {e}"))
}

#[test]
fn precedence_follows_the_grammar() {
    for (s, v) in [
        ("-2^2", -4.0),
        ("2^-2", 0.25),
        ("2^3^2", 512.0),
        ("2^-1^2", 0.5),
        ("-2*3+4", -2.0),
        ("2*-3", -6.0),
        ("8/2/2", 2.0),
        ("1-2-3", -4.0),
        ("2--3", 5.0),
        ("+-+2", -2.0),
        ("(1+2)*3", 9.0),
        ("2^(1+1)*3", 12.0),
        ("-(-(-(2)))", -2.0),
    ] {
        assert_eq!(p(s).eval(0.0).v, v, "{s}");
    }
}

#[test]
fn a_fourier_series_matches_its_closed_form_derivatives() {
    let mut src = String::from("0");
    for k in 1..=20 {
        src += &format!(" + {}*cos({k}*w) - {}*sin({k}*w)", 1.0 / k as f64, 0.5 / (k * k) as f64);
    }
    let e = p(&src);
    for w in [0.0, 0.4, 2.5, -7.0] {
        let j = e.eval(w);
        let (mut v, mut d, mut dd) = (0.0_f64, 0.0_f64, 0.0_f64);
        for k in 1..=20 {
            let (a, b, kf) = (1.0 / k as f64, 0.5 / (k * k) as f64, k as f64);
            let (s, c) = (kf * w).sin_cos();
            v += a * c - b * s;
            d += -a * kf * s - b * kf * c;
            dd += -a * kf * kf * c + b * kf * kf * s;
        }
        assert!(
            (j.v - v).abs() < 1e-12 && (j.d - d).abs() < 1e-11 && (j.dd - dd).abs() < 1e-10,
            "{w}"
        );
    }
}

#[test]
fn variable_exponents_and_quotients() {
    let w = 0.8_f64;
    // d/dw w^w = w^w (ln w + 1); d²/dw² = w^w ((ln w + 1)² + 1/w)
    let j = p("w^w").eval(w);
    let f = w.powf(w);
    assert!((j.d - f * (w.ln() + 1.0)).abs() < 1e-13);
    assert!((j.dd - f * ((w.ln() + 1.0).powi(2) + 1.0 / w)).abs() < 1e-12);
    // (sin/cos)' = 1/cos², (tan)'' = 2 tan/cos²
    let (a, b) = (p("sin(w)/cos(w)").eval(w), p("tan(w)").eval(w));
    assert!((a.d - b.d).abs() < 1e-13 && (a.dd - b.dd).abs() < 1e-12);
    assert!((b.dd - 2.0 * w.tan() / w.cos().powi(2)).abs() < 1e-12);
}

#[test]
fn the_size_limit_is_exact() {
    // "w" then pairs "+w": 2k + 1 tokens
    let k = (MAX_TOKENS - 1) / 2;
    let ok = format!("w{}", "+w".repeat(k));
    assert_eq!(p(&ok).eval(1.0).v, (k + 1) as f64);
    let too_many = format!("w{}", "+w".repeat(k + 1));
    let e = Expr::parse(&too_many, &BTreeMap::new()).expect_err("over the limit");
    assert!(e.msg.contains(&format!("more than {MAX_TOKENS} tokens")), "{}", e.msg);
    // nesting: MAX_DEPTH parentheses are fine, one more is not
    let deep = |n: usize| format!("{}w{}", "(".repeat(n), ")".repeat(n));
    assert_eq!(p(&deep(MAX_DEPTH)).eval(3.0).v, 3.0);
    let e = Expr::parse(&deep(MAX_DEPTH + 1), &BTreeMap::new()).expect_err("too deep");
    assert_eq!(e.col, MAX_DEPTH + 1);
}

#[test]
fn errors_name_what_and_where() {
    let cases = [
        ("", 1, "empty"),
        ("cos(w", 6, "expected ')' closing cos( at column 1"),
        ("(w", 3, "expected ')' closing the '(' at column 1"),
        ("w)", 2, "unmatched ')'"),
        ("w w", 3, "unexpected 'w' after 'w'"),
        ("2 *", 4, "ends after '*'"),
        ("* 2", 1, "unexpected '*'"),
        ("abs(w)", 1, "C²"),
        ("foo(w)", 1, "unknown function 'foo'"),
        ("w + q", 5, "unknown name 'q'"),
        ("w # 2", 3, "unexpected character '#'"),
        ("2 + ω", 5, "unexpected character 'ω'"),
        ("1..2", 1, "'1..2' is not a number"),
    ];
    for (s, col, part) in cases {
        let e = Expr::parse(s, &BTreeMap::new()).expect_err(s);
        assert_eq!(e.col, col, "{s}: {e}");
        assert!(e.msg.contains(part), "{s}: {e}");
    }
}
