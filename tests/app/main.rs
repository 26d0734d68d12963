//! The `cinder` app as a user runs it: the command line, sweeps (local and Slurm), rendering,
//! ONNX export checked in onnxruntime, statistics checked against rliable, stop and resume, the Pendulum yardstick.

#[path = "../support.rs"]
mod support;

mod cli;
mod onnx;
mod render;
#[cfg(feature = "mujoco")]
mod resume;
mod stats;
mod sweep;
mod yardstick;
