//! Regression: `cos(w)+0*w+0*w+…` (10⁵ terms) or `cos(w)*1*1*…` (5·10⁴ factors) aborted
//! the process with a stack overflow (the tree was built, folded, evaluated and dropped
//! recursively). Now the engine is iterative and the size limit gives a clear error.

use crate::common::platoon;

fn world(x: &str) -> String {
    include_str!("../../worlds/si-circle.ron").replace(
        "path: Circle(radius: 0.8),",
        &format!("path: Expression(x: \"{x}\", y: \"sin(w)\", period: 6.283185307179586),"),
    )
}

#[test]
fn long_chains_are_refused_by_size_not_by_a_crash() {
    let dir = tempfile::tempdir().expect("tempdir");
    for x in [
        format!("cos(w){}", "+0*w".repeat(100_000)),
        format!("cos(w){}", "*1".repeat(50_000)),
    ] {
        let file = dir.path().join("chain.ron");
        std::fs::write(&file, world(&x)).expect("write");
        let t = std::time::Instant::now();
        let out = platoon(&["run", file.to_str().expect("utf-8"), "--quiet"]);
        assert!(t.elapsed().as_secs_f64() < 3.0, "{:?}", t.elapsed());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "killed by a signal? {out:?}");
        assert!(err.contains("chain.ron: path.Expression.x"), "{err}");
        assert!(
            err.contains(&format!("more than {} tokens", platoon::path::MAX_TOKENS)),
            "{err}"
        );
        assert!(err.len() < 600);
    }
}

#[test]
fn chains_within_the_limit_evaluate_exactly() {
    // x = cos(w) + 0.25 w·n is not closed, so take the open path and compare the jets
    let n = (platoon::path::MAX_TOKENS - 4) / 4;
    let e = platoon::path::Expr::parse(&format!("cos(w){}", "+0.25*w".repeat(n)), &Default::default())
        .expect("within the limit");
    for w in [-3.0_f64, 0.0, 0.7, 20.0] {
        let j = e.eval(w);
        let k = 0.25 * n as f64;
        assert!((j.v - (w.cos() + k * w)).abs() < 1e-10 * (1.0 + k * w.abs()));
        assert!((j.d - (k - w.sin())).abs() < 1e-10 * (1.0 + k));
        assert!((j.dd + w.cos()).abs() < 1e-12);
    }
}
