//! A bisection `tolerance: 1e-300` never ended: the bracket stops shrinking at float
//! precision. Such a tolerance is refused; the finest allowed one ends within 42 runs.

use crate::common::platoon;

fn sweep(dir: &std::path::Path, tol: &str) -> std::path::PathBuf {
    let base = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/si-circle.ron");
    let s = dir.join("s.ron");
    std::fs::write(
        &s,
        format!(
            "Sweep(name: \"t\", base: {:?}, current_speed: List([0.0]), thresholds: (max_speed: 1.0, tolerance: {tol}))",
            base.to_str().unwrap()
        ),
    )
    .unwrap();
    s
}

#[test]
fn a_tolerance_below_float_precision_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let s = sweep(d.path(), "1e-300");
    let o = platoon(&[
        "sweep",
        s.to_str().unwrap(),
        "--quiet",
        "--out",
        d.path().join("o").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("s.ron: thresholds.tolerance: 1e-300"), "{err}");
}

#[test]
fn the_finest_allowed_tolerance_ends() {
    let d = tempfile::tempdir().unwrap();
    // 2⁻⁴⁰ of the bracket, the documented least
    let s = sweep(d.path(), &format!("{:e}", 1.0 / 2f64.powi(40)));
    let sw = platoon::sweep::load(&s).unwrap();
    let t = std::time::Instant::now();
    let (v, runs) = sw.threshold(0, 0, 0.0).unwrap();
    assert!(runs <= 42, "{runs} runs");
    assert!((0.0..=1.0).contains(&v));
    println!(
        "threshold {v} m/s after {runs} runs in {:.2} s",
        t.elapsed().as_secs_f64()
    );
}
