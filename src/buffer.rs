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
    /// `[k, obs_dim]` the true final observations, as the policy saw them, of the `k` steps
    /// marked `truncated`, in step order: what `final_values` was computed from.
    pub final_obs: Vec<f32>,
    /// `[N, obs_dim]` the observations after the last step, as the policy saw them: what
    /// `last_values` was computed from.
    pub last_obs: Vec<f32>,
}

/// A rollout's state values under some critic, in the layout of [`Rollout::values`],
/// [`Rollout::final_values`] and [`Rollout::last_values`].
#[derive(Debug, Clone, PartialEq)]
pub struct RolloutValues {
    /// V(s_t), `[T, N]`.
    pub values: Vec<f32>,
    /// V(true final observation) where `truncated`, else 0.
    pub final_values: Vec<f32>,
    /// `[N]` V(s_T).
    pub last_values: Vec<f32>,
}

impl RolloutValues {
    /// Every value times `factor`.
    pub fn scaled(mut self, factor: f32) -> RolloutValues {
        for v in [&mut self.values, &mut self.final_values, &mut self.last_values] {
            v.iter_mut().for_each(|x| *x *= factor);
        }
        self
    }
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

    /// The values of this rollout's observations under `critic` (V of policy observations
    /// `[n, obs_dim]`), e.g. the critic as an update has changed it.
    pub fn values_under(&self, mut critic: impl FnMut(&[f32]) -> Vec<f32>) -> RolloutValues {
        let mut final_values = vec![0.0; self.len()];
        if !self.final_obs.is_empty() {
            let rows = (0..self.len()).filter(|&k| self.truncated[k]);
            for (k, v) in rows.zip(critic(&self.final_obs)) {
                final_values[k] = v;
            }
        }
        RolloutValues {
            values: critic(&self.obs),
            final_values,
            last_values: critic(&self.last_obs),
        }
    }

    /// A copy of the rollout's own values.
    pub fn own_values(&self) -> RolloutValues {
        RolloutValues {
            values: self.values.clone(),
            final_values: self.final_values.clone(),
            last_values: self.last_values.clone(),
        }
    }

    /// The rollout's rewards and flags with `values` in place of its own, as GAE reads them.
    pub fn gae_input_with<'a>(&'a self, values: &'a RolloutValues) -> GaeInput<'a> {
        GaeInput {
            values: &values.values,
            final_values: &values.final_values,
            last_values: &values.last_values,
            ..self.gae_input()
        }
    }
}
