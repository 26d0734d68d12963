//! The [`Agent`] trait the training loop drives, and the registry of built-in algorithms
//! ([`AgentConfig`]). `A2CAgent` and `PPOAgent` share [`AgentCore`] (networks, optimiser,
//! sampling, saving) and differ only in how they learn from a rollout.
//!
//! Adding an algorithm: one file with its config (implementing [`AlgoConfig`]) and its agent
//! (implementing [`CoreAlgorithm`] to reuse the shared networks, or [`Agent`] directly), and one
//! variant in [`AgentConfig`] with its arm in [`AgentConfig::algo_config`].

mod a2c;
mod core;
mod ppo;
mod snapshot;

pub use self::core::{AgentCore, OptimizerKind, OptimizerSettings, load_networks, training_device};
pub use a2c::{A2CAgent, A2CConfig};
pub use ppo::{PPOAgent, PPOConfig, PpoLoss, ppo_loss};
pub use snapshot::CorePolicy;

use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::buffer::Rollout;
use crate::checks::Checks;
use crate::envs::EnvSpec;
use crate::nn::NetConfig;
use crate::seeding::{Stream, stream_seed};

/// What the policy did for a batch of observations.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PolicyStep {
    /// `[n, act_dim]` actions (sampled, unclipped; or the mode when deterministic). Discrete
    /// actions are each component's index `0..n` as a whole number.
    pub actions: Vec<f32>,
    /// `[n]` log π(a|s) of those actions.
    pub log_probs: Vec<f32>,
    /// `[n]` V(s).
    pub values: Vec<f32>,
}

/// Diagnostics of one update, as logged to `train.csv` and TensorBoard.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UpdateStats {
    /// Named values in a fixed order (e.g. `actor_loss`, `critic_loss`, `entropy`, `lr`).
    pub values: Vec<(&'static str, f64)>,
}

impl UpdateStats {
    /// The value named `key`, if logged.
    pub fn get(&self, key: &str) -> Option<f64> {
        self.values.iter().find(|(k, _)| *k == key).map(|(_, v)| *v)
    }
}

/// Why an update or a checkpoint operation failed.
#[derive(Debug, Clone, PartialEq)]
pub enum AgentError {
    /// A loss or a parameter became NaN or infinite.
    NonFinite(String),
    /// A checkpoint could not be written or read, or does not fit this agent.
    Checkpoint(String),
    /// A rollout's action masks do not fit the policy.
    Masks(String),
}

impl fmt::Display for AgentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AgentError::NonFinite(msg) => write!(f, "training diverged: {msg}"),
            AgentError::Checkpoint(msg) => write!(f, "{msg}"),
            AgentError::Masks(msg) => write!(f, "the rollout's action masks: {msg}"),
        }
    }
}

impl std::error::Error for AgentError {}

/// An on-policy agent, as the training loop drives it: it acts, values states, learns from
/// a rollout, and saves and restores itself. Implement it for an algorithm or networks of
/// your own and train it with [`crate::train::train_with`].
pub trait Agent {
    /// The algorithm's name, recorded in checkpoints (`"a2c"`, `"ppo"`, or a user's own).
    fn name(&self) -> &str;
    /// Steps per env copy between two updates (the rollout length T).
    fn n_steps(&self) -> usize;
    /// Discount γ, which reward scaling also uses.
    fn gamma(&self) -> f64;
    /// Acts on policy observations `[n, obs_dim]`: samples from π, or plays its mode if
    /// `deterministic`. For an env that gives action masks, `masks` holds them (`[n, Σ nvec]`,
    /// `true` = allowed, checked by [`VecEnv`](crate::envs::VecEnv): each component allows
    /// something), and a masked action must have probability 0.
    fn act(&mut self, obs: &[f32], masks: Option<&[bool]>, deterministic: bool) -> PolicyStep;
    /// V(s) of policy observations `[n, obs_dim]`.
    fn values(&mut self, obs: &[f32]) -> Vec<f32>;
    /// Updates from one rollout; `progress` ∈ [0, 1] is the share of the training budget
    /// already spent (for schedules). A non-finite loss or parameter is an error, and the
    /// loop then stops with the last good checkpoint kept.
    fn learn(&mut self, rollout: &Rollout, progress: f64) -> Result<UpdateStats, AgentError>;
    /// Writes everything its future depends on (weights, optimiser state, RNGs) into `dir`.
    fn save(&self, dir: &Path) -> Result<(), AgentError>;
    /// Restores what [`Agent::save`] wrote.
    fn load(&mut self, dir: &Path) -> Result<(), AgentError>;
    /// A copy of the deterministic policy as it is now, which the training loop evaluates on
    /// another thread while the agent trains on. `None` (the default) has the loop evaluate on
    /// its own thread through [`Agent::act`] instead: the same results, only slower.
    fn policy_snapshot(&self) -> Option<Box<dyn PolicySnapshot>> {
        None
    }
}

/// A frozen copy of an agent's deterministic policy that can move to another thread, so that
/// evaluation does not hold up training ([`Agent::policy_snapshot`]).
pub trait PolicySnapshot: Send {
    /// The actions `[n, act_dim]` for policy observations `[n, obs_dim]` (under `masks`)
    /// that `Agent::act(obs, masks, true)` returned when the snapshot was taken.
    fn mode(&mut self, obs: &[f32], masks: Option<&[bool]>) -> Vec<f32>;
}

/// An algorithm on [`AgentCore`]'s networks: what it adds is its name, rollout shape, update and
/// any state of its own to save; acting, valuing and saving the core come with it, as an
/// [`Agent`]. `A2CAgent` and `PPOAgent` are such algorithms, and a user's may be too.
pub trait CoreAlgorithm {
    /// The algorithm's name, recorded in checkpoints.
    const NAME: &'static str;
    /// The shared networks, optimiser and sampling RNG.
    fn core(&self) -> &AgentCore;
    /// Mutable access to them.
    fn core_mut(&mut self) -> &mut AgentCore;
    /// Steps per env copy between two updates.
    fn n_steps(&self) -> usize;
    /// Discount γ.
    fn gamma(&self) -> f64;
    /// Updates from one rollout, as [`Agent::learn`].
    fn learn(&mut self, rollout: &Rollout, progress: f64) -> Result<UpdateStats, AgentError>;
    /// Writes the algorithm's own state beyond the core's (e.g. a shuffling RNG) into `dir`.
    fn save_own(&self, _dir: &Path) -> Result<(), AgentError> {
        Ok(())
    }
    /// Restores what [`CoreAlgorithm::save_own`] wrote.
    fn load_own(&mut self, _dir: &Path) -> Result<(), AgentError> {
        Ok(())
    }
}

impl<T: CoreAlgorithm> Agent for T {
    fn name(&self) -> &str {
        T::NAME
    }

    fn n_steps(&self) -> usize {
        CoreAlgorithm::n_steps(self)
    }

    fn gamma(&self) -> f64 {
        CoreAlgorithm::gamma(self)
    }

    fn act(&mut self, obs: &[f32], masks: Option<&[bool]>, deterministic: bool) -> PolicyStep {
        self.core_mut().act(obs, masks, deterministic)
    }

    fn values(&mut self, obs: &[f32]) -> Vec<f32> {
        self.core().values(obs)
    }

    fn learn(&mut self, rollout: &Rollout, progress: f64) -> Result<UpdateStats, AgentError> {
        CoreAlgorithm::learn(self, rollout, progress)
    }

    fn save(&self, dir: &Path) -> Result<(), AgentError> {
        self.core().save(dir)?;
        self.save_own(dir)
    }

    fn load(&mut self, dir: &Path) -> Result<(), AgentError> {
        self.core_mut().load(dir)?;
        self.load_own(dir)
    }

    fn policy_snapshot(&self) -> Option<Box<dyn PolicySnapshot>> {
        Some(Box::new(self.core().policy_snapshot()))
    }
}

/// The seeds an agent is built from, all derived from the run seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AgentSeeds {
    /// Parameter initialisation.
    pub init: u64,
    /// Action sampling.
    pub policy: u64,
    /// Minibatch shuffling.
    pub shuffle: u64,
}

impl AgentSeeds {
    /// The streams of a run seeded with `seed`.
    pub fn from_run_seed(seed: u64) -> Self {
        AgentSeeds {
            init: stream_seed(seed, Stream::Init),
            policy: stream_seed(seed, Stream::Policy),
            shuffle: stream_seed(seed, Stream::Shuffle),
        }
    }
}

/// What a built-in algorithm's `[agent]` section provides to the rest of cinder.
pub trait AlgoConfig {
    /// The `algo` value that selects it.
    fn algo(&self) -> &'static str;
    /// Discount γ.
    fn gamma(&self) -> f64;
    /// Steps per env copy between two updates.
    fn n_steps(&self) -> usize;
    /// Range checks of its keys, for a run of `n_envs` env copies.
    fn validate(&self, checks: &mut Checks<'_>, n_envs: usize);
    /// A fresh agent for an env of `spec`.
    fn build(&self, spec: &EnvSpec, net: &NetConfig, seeds: AgentSeeds) -> Box<dyn Agent>;
}

/// `[agent]`: `algo` picks the algorithm; the other keys are that algorithm's. This enum is
/// the registry of built-in algorithms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "algo", rename_all = "lowercase")]
pub enum AgentConfig {
    /// Advantage actor-critic (TD-error advantage, one gradient step per batch).
    A2c(A2CConfig),
    /// PPO-Clip with GAE.
    Ppo(PPOConfig),
}

impl Default for AgentConfig {
    fn default() -> Self {
        AgentConfig::A2c(A2CConfig::default())
    }
}

impl AgentConfig {
    /// The selected algorithm's config.
    pub fn algo_config(&self) -> &dyn AlgoConfig {
        match self {
            AgentConfig::A2c(c) => c,
            AgentConfig::Ppo(c) => c,
        }
    }

    /// The algorithm's name as the config spells it.
    pub fn algo(&self) -> &'static str {
        self.algo_config().algo()
    }

    /// Discount factor.
    pub fn gamma(&self) -> f64 {
        self.algo_config().gamma()
    }

    /// Steps per env between two updates (the rollout length T).
    pub fn n_steps(&self) -> usize {
        self.algo_config().n_steps()
    }

    /// A fresh agent for an env of `spec`, with the networks `net` describes, seeded from the
    /// run seed `seed`.
    pub fn build(&self, spec: &EnvSpec, net: &NetConfig, seed: u64) -> Box<dyn Agent> {
        self.algo_config().build(spec, net, AgentSeeds::from_run_seed(seed))
    }
}
