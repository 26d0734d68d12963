//! The collector: T steps of N env copies under the current policy, with observation
//! normalisation and reward scaling applied on the way in, into a [`Rollout`].

use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::agents::Agent;
use crate::buffer::Rollout;
use crate::envs::{EnvError, EpisodeEnd, SlotSnapshot, VecEnv};
use crate::normalize::{ObsNormalizer, RewardScaler};

/// Elapsed-time accumulators of a [`Collector`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct CollectTiming {
    /// In `VecEnv::step`.
    pub env: Duration,
    /// Everything else while collecting (inference, normalisation, bookkeeping).
    pub policy: Duration,
}

/// What a [`Collector`] needs to continue where it was (its normalisers are saved apart, in
/// `normalizers.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CollectorState {
    /// Raw observations of the copies' current states, `[N, obs_dim]`.
    pub obs: Vec<f64>,
    /// Every env copy, in order.
    pub envs: Vec<SlotSnapshot>,
    /// Time spent collecting so far.
    pub timing: CollectTiming,
}

/// Steps a [`VecEnv`] with an agent's stochastic policy and records what the learner needs.
pub struct Collector {
    venv: VecEnv,
    /// Raw observations of the copies' current states, `[N, obs_dim]`.
    obs: Vec<f64>,
    /// Action masks of the copies' current states, `[N, Σ nvec]`, if the env gives them.
    masks: Option<Vec<bool>>,
    /// Observation statistics (updated while collecting) or `None` if disabled.
    pub obs_norm: Option<ObsNormalizer>,
    /// Reward scaling (updated while collecting) or `None` if disabled.
    pub reward_scaler: Option<RewardScaler>,
    timing: CollectTiming,
}

impl Collector {
    /// Resets `venv` from `seed` and starts collecting from there.
    pub fn new(
        mut venv: VecEnv,
        seed: u64,
        obs_norm: Option<ObsNormalizer>,
        reward_scaler: Option<RewardScaler>,
    ) -> Result<Self, EnvError> {
        let obs = venv.reset(seed)?;
        let masks = venv.masks()?;
        let timing = CollectTiming::default();
        let mut collector = Collector { venv, obs, masks, obs_norm, reward_scaler, timing };
        collector.update_obs_stats();
        Ok(collector)
    }

    /// Continues from `state` (taken by [`Collector::snapshot`]) on `venv`, with the
    /// normalisers saved alongside it.
    pub fn restore(
        mut venv: VecEnv,
        state: CollectorState,
        obs_norm: Option<ObsNormalizer>,
        reward_scaler: Option<RewardScaler>,
    ) -> Result<Self, EnvError> {
        let expected = venv.len() * venv.spec().obs_dim;
        if state.obs.len() != expected {
            return Err(EnvError::BadSnapshot(format!(
                "{} observation values, {expected} expected ({} copies of {})",
                state.obs.len(),
                venv.len(),
                venv.spec().id
            )));
        }
        if let Some(scaler) = &reward_scaler
            && scaler.returns.len() != venv.len()
        {
            return Err(EnvError::BadSnapshot(format!(
                "the reward scaler has {} returns for {} env copies",
                scaler.returns.len(),
                venv.len()
            )));
        }
        venv.restore(&state.envs)?;
        // A mask is a function of the env's state, which the snapshot restored.
        let masks = venv.masks()?;
        let (obs, timing) = (state.obs, state.timing);
        Ok(Collector { venv, obs, masks, obs_norm, reward_scaler, timing })
    }

    /// Everything [`Collector::restore`] needs but the normalisers; fails if an env does not
    /// support snapshots.
    pub fn snapshot(&self) -> Result<CollectorState, EnvError> {
        Ok(CollectorState {
            obs: self.obs.clone(),
            envs: self.venv.snapshot()?,
            timing: self.timing,
        })
    }

    /// Time spent collecting so far.
    pub fn timing(&self) -> CollectTiming {
        self.timing
    }

    /// The env copies.
    pub fn venv(&self) -> &VecEnv {
        &self.venv
    }

    fn update_obs_stats(&mut self) {
        if let Some(norm) = &mut self.obs_norm {
            norm.rms.update(&self.obs);
        }
    }

    /// Observations as the policy sees them.
    fn policy_obs(&self, raw: &[f64]) -> Vec<f32> {
        match &self.obs_norm {
            Some(norm) => norm.normalize(raw),
            None => raw.iter().map(|&x| x as f32).collect(),
        }
    }

    /// Collects `n_steps` steps of every copy; returns the rollout and the episodes that ended.
    pub fn collect(
        &mut self,
        agent: &mut dyn Agent,
        n_steps: usize,
    ) -> Result<(Rollout, Vec<EpisodeEnd>), EnvError> {
        let spec = self.venv.spec().clone();
        let n = self.venv.len();
        let mut r = Rollout {
            n_steps,
            n_envs: n,
            obs_dim: spec.obs_dim,
            act_dim: spec.act_dim(),
            mask_dim: match self.masks {
                Some(_) => spec.action_space.mask_len().unwrap_or(0),
                None => 0,
            },
            ..Rollout::default()
        };
        let mut episodes = Vec::new();
        let started = Instant::now();
        let mut env_time = Duration::ZERO;
        for _ in 0..n_steps {
            let obs = self.policy_obs(&self.obs);
            let policy = agent.act(&obs, self.masks.as_deref(), false);
            let actions: Vec<f64> = policy.actions.iter().map(|&a| a as f64).collect();
            let t = Instant::now();
            let step = self.venv.step(&actions)?;
            env_time += t.elapsed();

            // A terminated episode is never also bootstrapped, even if the time limit hit too.
            let bootstrapped: Vec<bool> =
                (0..n).map(|i| step.truncated[i] && !step.terminated[i]).collect();
            // V(true final obs) of truncated episodes, in one batch.
            let mut final_values = vec![0.0f32; n];
            let truncated: Vec<usize> = (0..n).filter(|&i| bootstrapped[i]).collect();
            if !truncated.is_empty() {
                let finals: Vec<f64> = truncated
                    .iter()
                    .flat_map(|&i| {
                        step.final_obs[i].clone().expect("an ended episode has a final obs")
                    })
                    .collect();
                let finals = self.policy_obs(&finals);
                let values = agent.values(&finals);
                for (&i, v) in truncated.iter().zip(values) {
                    final_values[i] = v;
                }
                r.final_obs.extend(finals);
            }

            let rewards = match &mut self.reward_scaler {
                Some(scaler) => {
                    let done = (0..n).map(|i| step.terminated[i] || step.truncated[i]);
                    scaler.scale(&step.rewards, done)
                }
                None => step.rewards.iter().map(|&x| x as f32).collect(),
            };

            r.obs.extend(obs);
            r.actions.extend(policy.actions);
            if let Some(masks) = self.masks.take() {
                r.masks.extend(masks);
            }
            r.log_probs.extend(policy.log_probs);
            r.values.extend(policy.values);
            r.rewards.extend(rewards);
            r.terminated.extend(&step.terminated);
            r.truncated.extend(bootstrapped);
            r.final_values.extend(final_values);
            episodes.extend(step.episodes);
            self.obs = step.obs;
            self.masks = step.masks;
            self.update_obs_stats();
        }
        r.last_obs = self.policy_obs(&self.obs);
        r.last_values = agent.values(&r.last_obs);
        self.timing.env += env_time;
        self.timing.policy += started.elapsed() - env_time;
        Ok((r, episodes))
    }
}
