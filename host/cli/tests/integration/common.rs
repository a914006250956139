//! Shared by the tests that run a `vibro` command writing files into a directory.

use std::path::PathBuf;
use std::process::Command;

/// Runs `vibro ARGS --out DIR` into a fresh temporary directory named after `tag`,
/// asserts that it succeeded (printing its stderr if not), and returns the directory.
#[allow(dead_code)] // not every test binary that includes this module calls it
pub fn run_into_temp_dir(tag: &str, args: &[&str]) -> PathBuf {
    // One directory per call: tests of one tag may run at once (`--include-ignored`).
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("vibro-{tag}-{}-{call}", std::process::id()));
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

/// Runs `vibro ARGS` and returns its exit status, stdout and stderr.
#[allow(dead_code)] // not every test binary that includes this module calls it
pub fn vibro(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_vibro"))
        .args(args)
        .output()
        .expect("vibro runs");
    (
        out.status.code(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// The JSON of panel `name` in `dir`, after checking that no point of its curves lies
/// under its legend.
pub fn panel_json(dir: &std::path::Path, name: &str) -> serde_json::Value {
    let data: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{name}.json"))).unwrap())
            .unwrap();
    assert_eq!(
        data["legend"]["points_under"], 0,
        "{name}: {}",
        data["legend"]
    );
    data
}
