//! Shared by the tests that run a `vibro` command writing files into a directory.

use std::path::PathBuf;
use std::process::Command;

/// Runs `vibro ARGS --out DIR` into a fresh temporary directory named after `tag`,
/// asserts that it succeeded (printing its stderr if not), and returns the directory.
pub fn run_into_temp_dir(tag: &str, args: &[&str]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vibro-{tag}-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_vibro"))
        .args(args)
        .arg("--out")
        .arg(&dir)
        .output()
        .expect("vibro runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    dir
}
