//! [`CorePolicy`], the policy snapshot of agents built on [`super::AgentCore`].

use super::PolicySnapshot;
use crate::nn::ActorCritic;

/// A copy of an [`super::AgentCore`]'s inference networks: its deterministic actions are those
/// of the core it was taken from, at the time it was taken (later updates replace the core's
/// inference copy, not this one).
#[derive(Debug, Clone)]
pub struct CorePolicy {
    inference: ActorCritic,
    obs_dim: usize,
}

impl CorePolicy {
    /// A snapshot of `inference`, the networks without autodiff, for observations of `obs_dim`.
    pub(super) fn new(inference: ActorCritic, obs_dim: usize) -> Self {
        CorePolicy { inference, obs_dim }
    }
}

impl PolicySnapshot for CorePolicy {
    fn mode(&mut self, obs: &[f32]) -> Vec<f32> {
        // As AgentCore::act with `deterministic`: the Gaussian's mean is its mode.
        self.inference.infer(obs, self.obs_dim).0
    }
}
