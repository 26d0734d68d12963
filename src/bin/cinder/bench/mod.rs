//! Benchmarks behind `cinder bench` (benchmarks, not tests: they time, they assert nothing).
//!
//! - [`env_bench`]: what a MuJoCo env's step costs (Walker2d-v4 by default), raw and vectorised.
//! - [`gymnasium_bench`]: what a Gymnasium env run in Python costs per step, and what the bridge
//!   adds.
//! - [`learner_bench`]: what policy inference and one PPO minibatch update cost.
//! - [`train_bench`]: a fixed-size end-to-end training run, with its time breakdown.

#[cfg(feature = "mujoco")]
mod env;
#[cfg(feature = "gymnasium")]
mod gymnasium;
mod learner;
mod train;

#[cfg(feature = "mujoco")]
pub use env::{EnvBenchOptions, env_bench};
#[cfg(feature = "gymnasium")]
pub use gymnasium::gymnasium_bench;
pub use learner::learner_bench;
pub use train::train_bench;
