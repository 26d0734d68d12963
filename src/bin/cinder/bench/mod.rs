//! Benchmarks behind `cinder bench` (benchmarks, not tests: they time, they assert nothing).
//!
//! - [`env_bench`]: what a MuJoCo env's step costs (Walker2d-v4 by default), raw and vectorised.
//! - [`learner_bench`]: what policy inference and one PPO minibatch update cost.
//! - [`train_bench`]: a fixed-size end-to-end training run, with its time breakdown.

#[cfg(feature = "mujoco")]
mod env;
mod learner;
mod train;

#[cfg(feature = "mujoco")]
pub use env::{EnvBenchOptions, env_bench};
pub use learner::learner_bench;
pub use train::train_bench;
