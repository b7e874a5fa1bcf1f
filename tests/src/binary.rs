//! The `swarf` binary for the end-to-end tests: built in the profile of the test run.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tests/ lives in the workspace").to_path_buf()
}

/// Builds the `swarf` binary in the profile of the running test and returns its path.
pub fn swarf_binary() -> PathBuf {
    let status = Command::new(env!("CARGO"))
        .current_dir(root())
        .args(["build", "--quiet", "-p", "swarf", "--bin", "swarf"])
        .status()
        .expect("cargo runs");
    assert!(status.success(), "cargo build of the swarf binary failed");
    let exe = std::env::current_exe().expect("test executable path");
    let profile_dir = exe.parent().and_then(Path::parent).expect("target/<profile>/deps/test");
    profile_dir.join(format!("swarf{}", std::env::consts::EXE_SUFFIX))
}

/// `--set` arguments for a small cut of the built-in case: 8 particles over the height,
/// 0.1 mm of cut, four frames (seconds in the test profile).
pub const SMALL_CUT: &[&str] = &[
    "--set",
    "workpiece.particles_over_height=8",
    "--set",
    "workpiece.length=0.6e-3",
    "--set",
    "cut.distance=0.1e-3",
    "--set",
    "output.frames=4",
];
