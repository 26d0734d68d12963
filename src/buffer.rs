//! The rollout buffer: what one round of collection hands the learner (as Stable-Baselines3's
//! `RolloutBuffer`, without the advantage computation, which is [`crate::gae`]'s).

use crate::gae::GaeInput;

/// One rollout of `n_steps` × `n_envs` transitions; per-step arrays are `[T, N]` row-major
/// (index `t * n_envs + i`), with a trailing feature dimension where noted.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Rollout {
    /// T.
    pub n_steps: usize,
    /// N.
    pub n_envs: usize,
    /// Observation width.
    pub obs_dim: usize,
    /// Action width: values per action ([`EnvSpec::act_dim`](crate::envs::EnvSpec::act_dim)).
    pub act_dim: usize,
    /// Action mask width (Σ nvec), or 0 if the env gives no masks.
    pub mask_dim: usize,
    /// `[T, N, obs_dim]` observations as the policy saw them (normalised if enabled).
    pub obs: Vec<f32>,
    /// `[T, N, act_dim]` sampled actions: Box actions before clipping to the env's bounds,
    /// discrete ones as each component's index (a whole number, exact in f32 below 2^24).
    pub actions: Vec<f32>,
    /// `[T, N, mask_dim]` the action masks the actions were sampled under (`true` =
    /// allowed); empty if the env gives no masks.
    pub masks: Vec<bool>,
    /// log π_old(a_t|s_t).
    pub log_probs: Vec<f32>,
    /// V_old(s_t).
    pub values: Vec<f32>,
    /// Rewards as the learner sees them (scaled if enabled).
    pub rewards: Vec<f32>,
    /// Terminal state reached at step t.
    pub terminated: Vec<bool>,
    /// Episode cut short at step t.
    pub truncated: Vec<bool>,
    /// V(true final observation) where `truncated`, else 0.
    pub final_values: Vec<f32>,
    /// `[N]` V(s_T) of the observations after the last step.
    pub last_values: Vec<f32>,
}

impl Rollout {
    /// Transitions held: T × N.
    pub fn len(&self) -> usize {
        self.n_steps * self.n_envs
    }

    /// About how many bytes a rollout of `n_steps` × `n_envs` transitions takes, with the
    /// learner's copies of it (advantages, returns, and the observations, actions and masks
    /// as tensors).
    pub fn bytes_needed(
        n_steps: usize,
        n_envs: usize,
        obs_dim: usize,
        act_dim: usize,
        mask_dim: usize,
    ) -> u64 {
        let transitions = (n_steps as u64).saturating_mul(n_envs as u64);
        // obs and actions twice (buffer and tensors), 6 scalars of f32, 2 flags, masks twice.
        let per_transition =
            (obs_dim as u64 + act_dim as u64) * 4 * 2 + 6 * 4 + 2 + mask_dim as u64 * 2;
        transitions.saturating_mul(per_transition)
    }

    /// The masks of rows `idx` (all rows if `None`), `[rows, mask_dim]`; `None` if the env
    /// gives no masks.
    pub fn masks_of(&self, idx: Option<&[usize]>) -> Option<Vec<bool>> {
        let width = self.mask_dim;
        if width == 0 {
            return None;
        }
        Some(match idx {
            None => self.masks.clone(),
            Some(idx) => {
                idx.iter().flat_map(|&k| &self.masks[k * width..(k + 1) * width]).copied().collect()
            }
        })
    }

    /// Whether it holds no transition.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The rollout's arrays as GAE reads them.
    pub fn gae_input(&self) -> GaeInput<'_> {
        GaeInput {
            rewards: &self.rewards,
            values: &self.values,
            terminated: &self.terminated,
            truncated: &self.truncated,
            final_values: &self.final_values,
            last_values: &self.last_values,
        }
    }
}
