//! PPO-Clip with GAE (Schulman et al. 2017, arXiv 1707.06347, Algorithm 1 and eqs. 7, 9):
//!
//! ρ_t(θ) = π_θ(a_t|s_t) / π_old(a_t|s_t) = exp(log π_θ − log π_old)
//! L^CLIP = mean_t[ min(ρ_t·Â_t, clip(ρ_t, 1−ε, 1+ε)·Â_t) ]
//! L^VF   = mean_t[ (V_θ(s_t) − R_t)² ]          (optionally clipped around V_old; no ½)
//! L      = −L^CLIP + vf_coef·L^VF − ent_coef·H[π_θ]
//!
//! Â_t is GAE(γ, λ) (see [`crate::gae`]), R_t = Â_t + V_old(s_t); each rollout is reused for
//! `n_epochs` passes of shuffled minibatches, with Â normalised per minibatch.

use std::path::Path;

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{
    Agent, AgentCore, AgentError, OptimizerKind, OptimizerSettings, UpdateStats, check_common,
    load_json, loss_stats, save_json, scheduled_lr, standardize,
};
use crate::config::Checks;
use crate::envs::EnvSpec;
use crate::gae::{Advantages, gae};
use crate::nn::NetConfig;
use crate::rollout::Rollout;

/// `[agent]` with `algo = "ppo"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PPOConfig {
    /// Discount γ.
    pub gamma: f64,
    /// GAE λ.
    pub gae_lambda: f64,
    /// Rollout length T per env (the batch is n_steps × n_envs).
    pub n_steps: usize,
    /// Passes over each rollout.
    pub n_epochs: usize,
    /// Transitions per gradient step.
    pub minibatch_size: usize,
    /// Learning rate (Adam).
    pub lr: f64,
    /// Anneal the learning rate linearly to 0 over the run (PPO paper, MuJoCo setting).
    pub anneal_lr: bool,
    /// Adam ε (1e-5, as OpenAI Baselines and CleanRL).
    pub adam_eps: f64,
    /// Clip range ε of the probability ratio.
    pub clip_range: f64,
    /// Clip the value prediction to V_old ± this (none if absent).
    pub clip_range_vf: Option<f64>,
    /// Weight of the value loss.
    pub vf_coef: f64,
    /// Weight of the entropy bonus.
    pub ent_coef: f64,
    /// Clip the global gradient norm to this (none if absent).
    pub max_grad_norm: Option<f64>,
    /// Stop an update's epochs early once the approximate KL exceeds this (none if absent).
    pub target_kl: Option<f64>,
    /// Normalise advantages per minibatch.
    pub normalize_advantage: bool,
}

impl Default for PPOConfig {
    fn default() -> Self {
        // The PPO paper's MuJoCo setting (Table 3), with lr annealing and grad-norm clipping
        // at 0.5 as in OpenAI Baselines' ppo2 and CleanRL (the paper's table has neither).
        PPOConfig {
            gamma: 0.99,
            gae_lambda: 0.95,
            n_steps: 2048,
            n_epochs: 10,
            minibatch_size: 64,
            lr: 3e-4,
            anneal_lr: true,
            adam_eps: 1e-5,
            clip_range: 0.2,
            clip_range_vf: None,
            vf_coef: 0.5,
            ent_coef: 0.0,
            max_grad_norm: Some(0.5),
            target_kl: None,
            normalize_advantage: true,
        }
    }
}

impl PPOConfig {
    /// Range checks (keys of `[agent]`).
    pub fn validate(&self, checks: &mut Checks<'_>, n_envs: usize) {
        check_common(
            checks,
            self.gamma,
            self.lr,
            self.n_steps,
            self.vf_coef,
            self.ent_coef,
            self.max_grad_norm,
        );
        checks.check(
            (0.0..=1.0).contains(&self.gae_lambda),
            "gae_lambda",
            self.gae_lambda,
            "[0, 1]",
        );
        checks.check(self.n_epochs >= 1, "n_epochs", self.n_epochs, ">= 1");
        // Every minibatch has the same size: a ragged last one would take a full optimiser
        // step on a few, noisy samples.
        match self.n_steps.checked_mul(n_envs) {
            Some(batch) => checks.check(
                self.minibatch_size >= 2 && batch.is_multiple_of(self.minibatch_size),
                "minibatch_size",
                self.minibatch_size,
                &format!("a divisor >= 2 of n_steps * n_envs = {batch}"),
            ),
            None => checks.check(false, "n_steps", self.n_steps, "n_steps * n_envs < 2^64"),
        }
        checks.check(self.adam_eps > 0.0, "adam_eps", self.adam_eps, "> 0");
        checks.check(
            self.clip_range > 0.0 && self.clip_range < 1.0,
            "clip_range",
            self.clip_range,
            "(0, 1)",
        );
        if let Some(c) = self.clip_range_vf {
            checks.check(c > 0.0, "clip_range_vf", c, "> 0");
        }
        if let Some(k) = self.target_kl {
            checks.check(k > 0.0, "target_kl", k, "> 0");
        }
    }
}

/// PPO on the shared actor-critic core.
pub struct PPOAgent {
    core: AgentCore,
    config: PPOConfig,
    shuffle_rng: ChaCha8Rng,
}

impl PPOAgent {
    /// A fresh agent for an env of `spec`; minibatches are shuffled from `shuffle_seed`.
    pub fn new(
        spec: &EnvSpec,
        config: PPOConfig,
        net: &NetConfig,
        init_seed: u64,
        policy_seed: u64,
        shuffle_seed: u64,
    ) -> Self {
        let settings = OptimizerSettings {
            kind: OptimizerKind::Adam,
            eps: config.adam_eps,
            max_grad_norm: config.max_grad_norm,
        };
        let core = AgentCore::new(spec, net, settings, init_seed, policy_seed);
        PPOAgent { core, config, shuffle_rng: ChaCha8Rng::seed_from_u64(shuffle_seed) }
    }
}

/// Rows `idx` of a `[len, width]` row-major array.
fn gather(data: &[f32], width: usize, idx: &[usize]) -> Vec<f32> {
    idx.iter().flat_map(|&k| &data[k * width..(k + 1) * width]).copied().collect()
}

/// 1 − Var(R − V) / Var(R): how much of the returns' variance the critic explains.
fn explained_variance(values: &[f32], returns: &[f32]) -> f64 {
    let var = |x: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = x.collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / v.len() as f64
    };
    let var_r = var(&mut returns.iter().map(|&r| r as f64));
    let var_res = var(&mut returns.iter().zip(values).map(|(&r, &v)| (r - v) as f64));
    if var_r == 0.0 { f64::NAN } else { 1.0 - var_res / var_r }
}

impl Agent for PPOAgent {
    fn core(&self) -> &AgentCore {
        &self.core
    }

    fn core_mut(&mut self) -> &mut AgentCore {
        &mut self.core
    }

    fn save(&self, dir: &Path) -> Result<(), AgentError> {
        self.core.save(dir)?;
        save_json(dir, "shuffle_rng.json", &self.shuffle_rng)
    }

    fn load(&mut self, dir: &Path) -> Result<(), AgentError> {
        self.core.load(dir)?;
        self.shuffle_rng = load_json(dir, "shuffle_rng.json")?;
        Ok(())
    }

    fn learn(&mut self, rollout: &Rollout, progress: f64) -> Result<UpdateStats, AgentError> {
        let c = self.config.clone();
        let Advantages { advantages, returns } =
            gae(rollout.gae_input(), c.gamma as f32, c.gae_lambda as f32);
        let lr = scheduled_lr(c.lr, c.anneal_lr, progress);
        let (obs_dim, act_dim) = (rollout.obs_dim, rollout.act_dim);

        let mut order: Vec<usize> = (0..rollout.len()).collect();
        let mut sums = [0.0f64; 6]; // actor, critic, entropy, approx_kl, clip_frac, grad_norm
        let mut minibatches = 0usize;
        let mut epochs_run = 0usize;
        'epochs: for _ in 0..c.n_epochs {
            epochs_run += 1;
            order.shuffle(&mut self.shuffle_rng);
            let mut epoch_kl = 0.0;
            let mut epoch_minibatches = 0usize;
            for idx in order.chunks(c.minibatch_size) {
                let core = &self.core;
                let obs = core.tensor2(gather(&rollout.obs, obs_dim, idx), obs_dim);
                let actions = core.tensor2(gather(&rollout.actions, act_dim, idx), act_dim);
                let old_log_prob = core.tensor1(gather(&rollout.log_probs, 1, idx));
                let old_value = core.tensor1(gather(&rollout.values, 1, idx));
                let ret = core.tensor1(gather(&returns, 1, idx));
                let mut adv = gather(&advantages, 1, idx);
                if c.normalize_advantage {
                    standardize(&mut adv);
                }
                let adv = core.tensor1(adv);

                let (log_prob, entropy, value) = core.model().evaluate(obs, actions);
                // ρ = exp(log π_θ − log π_old)
                let log_ratio = log_prob - old_log_prob;
                let ratio = log_ratio.clone().exp();
                // L^CLIP = mean(min(ρ·Â, clip(ρ, 1−ε, 1+ε)·Â))
                let surr1 = ratio.clone() * adv.clone();
                let surr2 = ratio.clone().clamp(1.0 - c.clip_range, 1.0 + c.clip_range) * adv;
                let actor_loss = surr1.min_pair(surr2).mean().neg();
                // L^VF, optionally with the prediction clipped to V_old ± ε_vf (max of both).
                let critic_loss = match c.clip_range_vf {
                    None => (value - ret).square().mean(),
                    Some(eps_vf) => {
                        let clipped =
                            old_value.clone() + (value.clone() - old_value).clamp(-eps_vf, eps_vf);
                        let unclipped_loss = (value - ret.clone()).square();
                        let clipped_loss = (clipped - ret).square();
                        unclipped_loss.max_pair(clipped_loss).mean()
                    }
                };
                let loss = actor_loss.clone() + critic_loss.clone().mul_scalar(c.vf_coef)
                    - entropy.clone().mul_scalar(c.ent_coef);

                // Diagnostics: approx KL (Schulman's k3 estimator, as CleanRL) and the share
                // of ratios outside the clip range; detached, so that they add no graph nodes.
                let (ratio, log_ratio) = (ratio.detach(), log_ratio.detach());
                let approx_kl =
                    ((ratio.clone() - 1.0) - log_ratio).mean().into_scalar::<f32>() as f64;
                let clip_frac = (ratio - 1.0)
                    .abs()
                    .greater_elem(c.clip_range)
                    .float()
                    .mean()
                    .into_scalar::<f32>() as f64;
                let losses = loss_stats(&actor_loss, &critic_loss, &entropy)?;
                let grad_norm = self.core.step(loss, lr)?;

                for (k, v) in losses
                    .iter()
                    .map(|(_, v)| *v)
                    .chain([approx_kl, clip_frac, grad_norm])
                    .enumerate()
                {
                    sums[k] += v;
                }
                minibatches += 1;
                epoch_kl += approx_kl;
                epoch_minibatches += 1;
            }
            if let Some(target) = c.target_kl
                && epoch_kl / epoch_minibatches as f64 > target
            {
                break 'epochs;
            }
        }
        self.core.sync_inference()?;

        let mean = |k: usize| sums[k] / minibatches as f64;
        Ok(UpdateStats {
            values: vec![
                ("actor_loss", mean(0)),
                ("critic_loss", mean(1)),
                ("entropy", mean(2)),
                ("approx_kl", mean(3)),
                ("clip_fraction", mean(4)),
                ("grad_norm", mean(5)),
                ("explained_variance", explained_variance(&rollout.values, &returns)),
                ("epochs", epochs_run as f64),
                ("lr", lr),
            ],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn explained_variance_of_perfect_and_useless_critics() {
        let returns = [1.0, 2.0, 3.0, 4.0];
        assert!((explained_variance(&returns, &returns) - 1.0).abs() < 1e-12);
        assert!(explained_variance(&[2.5; 4], &returns).abs() < 1e-12);
    }

    #[test]
    fn standardize_gives_zero_mean_unit_std() {
        let mut x = [1.0, 2.0, 3.0, 4.0, 10.0];
        standardize(&mut x);
        let m: f32 = x.iter().sum::<f32>() / 5.0;
        let v: f32 = x.iter().map(|a| (a - m).powi(2)).sum::<f32>() / 4.0;
        assert!(m.abs() < 1e-6 && (v - 1.0).abs() < 1e-5);
    }
}
