//! # cinder
//!
//! On-policy deep reinforcement learning in Rust on [burn]: A2C and PPO-Clip with GAE, with
//! Gaussian policies for Box actions and categorical ones (with action masks) for Discrete
//! and MultiDiscrete actions, trained through burn's autodiff, on environments behind one
//! [`Env`] trait (Pendulum-v1 and classic control in pure Rust; Gymnasium's MuJoCo v4 suite
//! with the `mujoco` feature, on by default), each matching Gymnasium 1.1.1 exactly.
//!
//! The few types most programs need are in the [`prelude`]:
//! - [`Env`], [`EnvSpec`], [`ActionSpace`], [`Action`], [`Step`]: an environment of your own;
//!   [`VecEnv`] steps copies of it.
//! - [`Config`]: a run's settings (the TOML files of `configs/` parse into it).
//! - [`train()`] trains the built-in env and agent a config names; [`train_with`] any
//!   [`Agent`] (such as [`PPOAgent`], [`A2CAgent`], or one of your own) on any env copies.
//! - [`Policy`] loads a checkpoint and acts on raw observations; [`evaluate`] plays the
//!   deterministic policy on env copies; [`Checkpoint`] reads what a run saved.
//!
//! PPO on an environment of your own, through the public API only:
//!
//! ```
//! use cinder::prelude::*;
//!
//! /// Steer a point on a line to 0: reward −|x|, 20 steps an episode.
//! struct Line { spec: EnvSpec, x: f64, t: usize }
//!
//! impl Env for Line {
//!     fn spec(&self) -> &EnvSpec { &self.spec }
//!     fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
//!         self.x = seed.map_or(1.0, |s| (s % 200) as f64 / 100.0 - 1.0);
//!         self.t = 0;
//!         Ok(vec![self.x])
//!     }
//!     fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
//!         let action = self.spec.box_action(action)?;
//!         self.x += 0.1 * action[0].clamp(-1.0, 1.0);
//!         self.t += 1;
//!         let truncated = self.t >= self.spec.max_episode_steps;
//!         Ok(Step { obs: vec![self.x], reward: -self.x.abs(), terminated: false, truncated })
//!     }
//!     fn state(&self) -> Vec<f64> { vec![self.x] }
//!     fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
//!         self.x = state[0];
//!         Ok(vec![self.x])
//!     }
//! }
//!
//! fn copies(n: usize) -> VecEnv {
//!     let spec = EnvSpec {
//!         id: "Line".into(), obs_dim: 1,
//!         action_space: ActionSpace::Box { low: vec![-1.0], high: vec![1.0] },
//!         max_episode_steps: 20,
//!     };
//!     let envs = (0..n)
//!         .map(|_| Box::new(Line { spec: spec.clone(), x: 0.0, t: 0 }) as Box<dyn Env>)
//!         .collect();
//!     VecEnv::new(envs, 1).expect("copies of one env")
//! }
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut config = Config::default();
//! config.agent = AgentConfig::Ppo(PPOConfig { n_steps: 64, minibatch_size: 32, ..Default::default() });
//! config.train.total_steps = 512;
//! config.eval.episodes = 2;
//! let (venv, eval_venv) = (copies(2), copies(config.eval.episodes));
//! let mut agent = config.agent.build(venv.spec(), &config.nn, config.train.seed);
//! let run_dir = std::env::temp_dir().join(format!("cinder-doc-{}", std::process::id()));
//! let summary = train_with(&config, &TrainOptions::new(&run_dir), &mut [], agent.as_mut(), venv, eval_venv)?;
//! assert_eq!(summary.env_steps, 512);
//!
//! // Deploy: the best checkpoint with its normalisers, acting on raw observations.
//! let mut policy = Policy::load_for(&run_dir.join("best"), copies(1).spec())?;
//! assert_eq!(policy.act(&[0.5], None, true)?.len(), 1);
//! # std::fs::remove_dir_all(&run_dir)?;
//! # Ok(())
//! # }
//! ```
//!
//! [burn]: https://burn.dev

pub mod agents;
pub mod checkpoint;
pub mod collector;
pub mod config;
pub mod envs;
pub mod eval;
pub mod export;
pub mod gae;
pub mod logger;
pub mod nn;
pub mod normalize;
pub mod observer;
pub mod optim;
pub mod policy;
pub mod record;
pub mod run_dir;
pub mod seeding;
pub mod stats;
pub mod train;
#[cfg(feature = "tune")]
pub mod tune;
pub mod yardstick;

mod avx2;
mod buffer;
mod checks;
mod memory;

pub use agents::{A2CAgent, A2CConfig, Agent, AgentConfig, AgentError, PPOAgent, PPOConfig};
pub use buffer::{Rollout, RolloutValues};
pub use checkpoint::{Checkpoint, CheckpointError};
pub use config::{Config, ConfigError};
pub use envs::{Action, ActionSpace, Env, EnvError, EnvSpec, Step, VecEnv};
pub use eval::{EvalResult, evaluate};
pub use policy::Policy;
pub use run_dir::{RunDir, RunDirError};
pub use train::{Observer, Summary, TrainError, TrainOptions, train, train_with};

/// Everything a typical program uses, in one import: `use cinder::prelude::*;`.
pub mod prelude {
    pub use crate::agents::{
        A2CAgent, A2CConfig, Agent, AgentConfig, AgentError, PPOAgent, PPOConfig, PolicyStep,
        UpdateStats,
    };
    pub use crate::buffer::Rollout;
    pub use crate::checkpoint::Checkpoint;
    pub use crate::config::Config;
    pub use crate::envs::{Action, ActionSpace, Env, EnvError, EnvSpec, Step, VecEnv};
    pub use crate::eval::{EvalResult, evaluate};
    pub use crate::observer::{Observed, Observer, Signal, StopAtReturn, StopReason};
    pub use crate::policy::Policy;
    pub use crate::run_dir::{EvalRow, RunDir, TrainRow};
    pub use crate::train::{Summary, TrainError, TrainOptions, train, train_with};
}
