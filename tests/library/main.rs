//! The library through its public API, as another crate uses it: training, its observers,
//! checkpoints, run directories, evaluation, configs, learning on Pendulum-v1, the Pendulum
//! yardstick, the hyper-parameter sampler, and the shape of the source.

#[path = "../support.rs"]
mod support;

mod api;
mod architecture;
mod background_eval;
mod checkpoint;
mod config;
mod config_keys;
mod eval;
mod learning;
mod masks;
mod multi_discrete;
mod observer;
mod rollout;
mod run_dir;
#[cfg(feature = "tune")]
mod tune;
mod yardstick;
