//! The `cinder` app as a user runs it: the command line, sweeps (local and Slurm), hyper-parameter
//! studies, rendering, ONNX export checked in onnxruntime, TensorBoard logs read by TensorBoard,
//! statistics checked against rliable, stop and resume, the Pendulum yardstick.

#[path = "../support.rs"]
mod support;

mod cli;
// It shares the stop-and-resume helpers of `resume`.
#[cfg(feature = "mujoco")]
mod discrete;
#[cfg(feature = "gymnasium")]
mod gymnasium;
mod onnx;
mod render;
#[cfg(feature = "mujoco")]
mod resume;
mod stats;
mod sweep;
mod tensorboard;
mod tune;
mod yardstick;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `cinder` binary with `args`.
fn cinder(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cinder")).args(args).output().expect("cinder runs")
}

/// A path under the temporary folder, unique to this process, test module `module` and
/// `name`, with anything left there by an earlier run removed.
fn fresh_tmp(module: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cinder-{module}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The pinned Python venv's python (`scripts/reference/venv.sh` makes it if needed).
fn venv_python() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new("bash").arg(root.join("scripts/reference/venv.sh")).output().unwrap();
    assert!(
        out.status.success(),
        "the Python venv could not be made: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    PathBuf::from(String::from_utf8(out.stdout).unwrap().trim())
}
