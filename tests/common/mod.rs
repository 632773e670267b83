//! Helpers shared by the end-to-end tests.

use std::process::{Command, Output};

/// Runs the `hrigym` binary from the repository root.
pub fn hrigym(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hrigym"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("the hrigym binary runs")
}
