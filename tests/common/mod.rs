//! Shared by the integration tests: run the `platoon` binary from the crate root.

use std::process::{Command, Output};

/// Run `platoon ARGS` in the crate root, without backtraces, and collect its output.
pub fn platoon(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_platoon"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("run the platoon binary")
}

/// Write `edit` of the shipped world `worlds/NAME.ron` (its vessel path made absolute)
/// to a temporary file and assert that `check` (exit 1) and `run` (exit 2) both refuse
/// it within 2 s, with stderr containing every string of `expect` and no panic.
#[allow(dead_code)]
pub fn refused_by_check_and_run(name: &str, edit: impl Fn(String) -> String, expect: &[&str]) {
    let root = env!("CARGO_MANIFEST_DIR");
    let dir = tempfile::tempdir().expect("a temporary directory");
    let text = std::fs::read_to_string(format!("{root}/worlds/{name}.ron"))
        .expect("a shipped world")
        .replace(
            "\"../vessels/huster-0.3.ron\"",
            &format!("\"{root}/vessels/huster-0.3.ron\""),
        );
    let file = dir.path().join("w.ron");
    std::fs::write(&file, edit(text)).expect("write the edited world");
    for (cmd, code) in [("check", 1), ("run", 2)] {
        let started = std::time::Instant::now();
        let out = platoon(&[cmd, file.to_str().expect("a UTF-8 path")]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{cmd}: {err}");
        for e in expect {
            assert!(err.contains(e), "{cmd}: {err} lacks {e:?}");
        }
        assert!(!err.contains("panicked"), "{err}");
        assert!(
            started.elapsed().as_secs_f64() < 2.0,
            "{cmd} took {:?}",
            started.elapsed()
        );
    }
}
