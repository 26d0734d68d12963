//! [`CorePolicy`], the policy snapshot of agents built on [`super::AgentCore`].

use super::PolicySnapshot;
use crate::nn::HostActorCritic;

/// A copy of an [`super::AgentCore`]'s host inference networks: its deterministic actions are
/// those of the core it was taken from, at the time it was taken (later updates replace the
/// core's inference copy, not this one).
#[derive(Debug, Clone)]
pub struct CorePolicy {
    inference: HostActorCritic,
}

impl CorePolicy {
    /// A snapshot of `inference`, the core's host copy of the networks.
    pub(super) fn new(inference: HostActorCritic) -> Self {
        CorePolicy { inference }
    }
}

impl PolicySnapshot for CorePolicy {
    fn mode(&mut self, obs: &[f32], masks: Option<&[bool]>) -> Vec<f32> {
        // As AgentCore::act with `deterministic`.
        super::core::checked(self.inference.mode(obs, masks)).0
    }
}
