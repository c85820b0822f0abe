//! `sweep --threads 1000000` aborted starting threads; it is refused with the limit.

use crate::common::platoon;

#[test]
fn a_million_threads_is_refused_with_the_limit() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("o");
    let o = platoon(&[
        "sweep",
        "worlds/sweep-si-disturbance.ron",
        "--quiet",
        "--threads",
        "1000000",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--threads: 1000000") && err.contains("at most 256"),
        "{err}"
    );
    assert!(!out.exists());
}
