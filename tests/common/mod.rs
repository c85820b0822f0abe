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
