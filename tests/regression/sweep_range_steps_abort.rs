//! A sweep `Range` over `current_direction_deg` with 2³¹ steps aborted allocating 17 GB;
//! 10⁶ steps ran for minutes. Both are refused at load, naming the field.

use crate::common::platoon;

#[test]
fn a_range_of_two_to_the_31_steps_is_refused_at_once() {
    let d = tempfile::tempdir().unwrap();
    let base = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds/pool-circle.ron");
    for steps in ["2147483648", "1000000", "18446744073709551615"] {
        let s = d.path().join("s.ron");
        std::fs::write(
            &s,
            format!(
                "Sweep(name: \"t\", base: {:?}, current_direction_deg: Range(start: 0.0, stop: 315.0, steps: {steps}))",
                base.to_str().unwrap()
            ),
        )
        .unwrap();
        let t = std::time::Instant::now();
        let o = platoon(&[
            "sweep",
            s.to_str().unwrap(),
            "--quiet",
            "--out",
            d.path().join("o").to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains("s.ron: current_direction_deg.Range.steps"), "{err}");
        assert!(t.elapsed().as_secs_f64() < 2.0);
        assert!(!d.path().join("o").exists());
    }
}
