//! PPO-Clip with GAE (Schulman et al. 2017, arXiv 1707.06347, Algorithm 1 and eqs. 7, 9):
//!
//! ρ_t(θ) = π_θ(a_t|s_t) / π_old(a_t|s_t) = exp(log π_θ − log π_old)
//! L^CLIP = mean_t[ min(ρ_t·Â_t, clip(ρ_t, 1−ε, 1+ε)·Â_t) ]
//! L^VF   = mean_t[ (V_θ(s_t) − R_t)² ]          (optionally clipped around V_old; no ½)
//! L      = −L^CLIP + vf_coef·L^VF − ent_coef·H[π_θ]
//!
//! Â_t is GAE(γ, λ) (see [`crate::gae`]), R_t = Â_t + V_old(s_t); each rollout is reused for
//! `n_epochs` passes of shuffled minibatches, with Â normalised per minibatch. With
//! `recompute_advantage`, V_old, Â and R are computed again from the current critic before every
//! pass after the first (Tianshou's `recompute_advantage`; "recompute advantages once per data
//! pass", Andrychowicz et al. 2021, arXiv 2006.05990). With `normalize_value_target`, the critic
//! learns R_t/σ, σ the running standard deviation of the returns, and V = σ·V_θ in GAE
//! (Tianshou's `reward_normalization`): the advantages stay on the rewards' scale.

use std::path::Path;

use burn::tensor::Tensor;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::core::{
    check_common, check_lr_schedule, load_json, loss_stats, save_json, scheduled_lr, standardize,
};
use super::{
    Agent, AgentCore, AgentError, AgentSeeds, AlgoConfig, CoreAlgorithm, OptimizerKind,
    OptimizerSettings, UpdateStats,
};
use crate::buffer::{Rollout, RolloutValues};
use crate::checks::Checks;
use crate::envs::EnvSpec;
use crate::gae::{Advantages, gae};
use crate::nn::NetConfig;
use crate::normalize::{EPS, RunningMeanStd};

/// `[agent]` with `algo = "ppo"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
    /// Anneal the learning rate linearly to 0 (or to `anneal_lr_to`) over the run (PPO paper,
    /// MuJoCo setting).
    pub anneal_lr: bool,
    /// With `anneal_lr`: the learning rate at the end of the run, as a fraction of `lr` (0: to
    /// zero). A run that stops at a third of a schedule meant for three times as many steps,
    /// as Tianshou's MuJoCo settings at 1M steps, ends at 2/3.
    pub anneal_lr_to: f64,
    /// Adam ε (1e-5, as OpenAI Baselines and CleanRL).
    pub adam_eps: f64,
    /// Clip range ε of the probability ratio (`inf`: no clipping, the plain surrogate ρ·Â).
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
    /// Recompute the advantages and value targets with the current critic before every epoch
    /// after the first (Tianshou's `recompute_advantage`).
    pub recompute_advantage: bool,
    /// Train the critic on the returns divided by their running standard deviation σ, and
    /// read its outputs times σ as state values (Tianshou's `reward_normalization`).
    pub normalize_value_target: bool,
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
            anneal_lr_to: 0.0,
            adam_eps: 1e-5,
            clip_range: 0.2,
            clip_range_vf: None,
            vf_coef: 0.5,
            ent_coef: 0.0,
            max_grad_norm: Some(0.5),
            target_kl: None,
            normalize_advantage: true,
            recompute_advantage: false,
            normalize_value_target: false,
        }
    }
}

impl AlgoConfig for PPOConfig {
    fn algo(&self) -> &'static str {
        "ppo"
    }

    fn gamma(&self) -> f64 {
        self.gamma
    }

    fn n_steps(&self) -> usize {
        self.n_steps
    }

    fn build(&self, spec: &EnvSpec, net: &NetConfig, seeds: AgentSeeds) -> Box<dyn Agent> {
        Box::new(PPOAgent::new(spec, self.clone(), net, seeds))
    }

    fn validate(&self, checks: &mut Checks<'_>, n_envs: usize) {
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
        check_lr_schedule(checks, self.anneal_lr_to);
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
            (self.clip_range > 0.0 && self.clip_range < 1.0) || self.clip_range == f64::INFINITY,
            "clip_range",
            self.clip_range,
            "(0, 1), or inf for no clipping",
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
    /// The running mean and variance of the returns, with `normalize_value_target`.
    return_stats: Option<RunningMeanStd>,
}

impl PPOAgent {
    /// A fresh agent for an env of `spec`.
    pub fn new(spec: &EnvSpec, config: PPOConfig, net: &NetConfig, seeds: AgentSeeds) -> Self {
        let settings = OptimizerSettings {
            kind: OptimizerKind::Adam,
            eps: config.adam_eps,
            max_grad_norm: config.max_grad_norm,
        };
        let core = AgentCore::new(spec, net, settings, seeds.init, seeds.policy);
        let return_stats = config.normalize_value_target.then(|| RunningMeanStd::new(1));
        let shuffle_rng = ChaCha8Rng::seed_from_u64(seeds.shuffle);
        PPOAgent { core, config, shuffle_rng, return_stats }
    }

    /// Â and the critic's targets from `values`, the critic's outputs on the rollout (its own,
    /// if `None`). With `normalize_value_target`: V = σ·V_θ, the targets R/σ, and σ then
    /// updated with R (in that order, as Tianshou's `_compute_returns`).
    fn advantages(&mut self, rollout: &Rollout, values: Option<&RolloutValues>) -> Advantages {
        let (gamma, lambda) = (self.config.gamma as f32, self.config.gae_lambda as f32);
        let Some(stats) = self.return_stats.as_mut() else {
            let input = values.map_or_else(|| rollout.gae_input(), |v| rollout.gae_input_with(v));
            return gae(input, gamma, lambda);
        };
        let sigma = (stats.var[0] + EPS).sqrt() as f32;
        let scaled = values.cloned().unwrap_or_else(|| rollout.own_values()).scaled(sigma);
        let Advantages { advantages, mut returns } =
            gae(rollout.gae_input_with(&scaled), gamma, lambda);
        stats.update(&returns.iter().map(|&r| f64::from(r)).collect::<Vec<_>>());
        returns.iter_mut().for_each(|r| *r /= sigma);
        Advantages { advantages, returns }
    }
}

/// Where a checkpoint keeps the return statistics of `normalize_value_target`.
const RETURN_STATS_FILE: &str = "return_stats.json";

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

/// One minibatch's PPO loss and what it says about the update.
pub struct PpoLoss {
    /// −L^CLIP.
    pub actor_loss: Tensor<1>,
    /// L^VF.
    pub critic_loss: Tensor<1>,
    /// L = −L^CLIP + vf_coef·L^VF − ent_coef·H.
    pub loss: Tensor<1>,
    /// Schulman's k3 estimate of KL(π_old ‖ π_θ), mean of (ρ − 1) − log ρ.
    pub approx_kl: f64,
    /// The share of ratios outside [1 − ε, 1 + ε].
    pub clip_fraction: f64,
}

/// The PPO loss of one minibatch (eqs. 7 and 9 of the paper): the new log π_θ(a|s) `[n]`,
/// entropy H(π_θ) `[1]` and V_θ(s) `[n]`, against the rollout's log π_old, V_old, returns R
/// and advantages Â (`[n]`, already normalised if that is on).
#[allow(clippy::too_many_arguments)]
pub fn ppo_loss(
    log_prob: Tensor<1>,
    entropy: Tensor<1>,
    value: Tensor<1>,
    old_log_prob: Tensor<1>,
    old_value: Tensor<1>,
    ret: Tensor<1>,
    adv: Tensor<1>,
    c: &PPOConfig,
) -> PpoLoss {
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
            let clipped = old_value.clone() + (value.clone() - old_value).clamp(-eps_vf, eps_vf);
            let unclipped_loss = (value - ret.clone()).square();
            let clipped_loss = (clipped - ret).square();
            unclipped_loss.max_pair(clipped_loss).mean()
        }
    };
    let mut loss = actor_loss.clone() + critic_loss.clone().mul_scalar(c.vf_coef);
    // Without an entropy bonus the term is left out of the graph, which saves its backward
    // pass (subtracting 0·H would leave the loss and its gradient unchanged).
    if c.ent_coef != 0.0 {
        loss = loss - entropy.mul_scalar(c.ent_coef);
    }

    let (approx_kl, clip_fraction) = ratio_diagnostics(&to_host(log_ratio), c.clip_range);
    PpoLoss { actor_loss, critic_loss, loss, approx_kl, clip_fraction }
}

/// Approximate KL (k3: mean of (ρ − 1) − log ρ) and clip fraction (share of |ρ − 1| > ε) of
/// a minibatch's log-ratios, computed on the host from one read of log ρ rather than as ten
/// more tensor ops and two reads. The arithmetic is the backend's, step by step (f32, ρ
/// through the same `exp`, means as a sequential sum divided by n), so the numbers are the
/// same bits as the tensor version gave.
fn ratio_diagnostics(log_ratio: &[f32], clip_range: f64) -> (f64, f64) {
    let n = log_ratio.len() as f32;
    let eps = clip_range as f32;
    let ratio = log_ratio.iter().map(|lr| lr.exp());
    let kl: f32 = ratio.clone().zip(log_ratio).map(|(r, lr)| (r - 1.0) - lr).sum();
    let clipped: f32 = ratio.map(|r| if (r - 1.0).abs() > eps { 1.0 } else { 0.0 }).sum();
    ((kl / n) as f64, (clipped / n) as f64)
}

/// A detached tensor's values on the host.
fn to_host(t: Tensor<1>) -> Vec<f32> {
    t.detach().into_data().try_into_vec().expect("f32 tensors")
}

impl CoreAlgorithm for PPOAgent {
    const NAME: &'static str = "ppo";

    fn core(&self) -> &AgentCore {
        &self.core
    }

    fn core_mut(&mut self) -> &mut AgentCore {
        &mut self.core
    }

    fn n_steps(&self) -> usize {
        self.config.n_steps
    }

    fn gamma(&self) -> f64 {
        self.config.gamma
    }

    fn save_own(&self, dir: &Path) -> Result<(), AgentError> {
        if let Some(stats) = &self.return_stats {
            save_json(dir, RETURN_STATS_FILE, stats)?;
        }
        save_json(dir, "shuffle_rng.json", &self.shuffle_rng)
    }

    fn load_own(&mut self, dir: &Path) -> Result<(), AgentError> {
        if self.return_stats.is_some() {
            self.return_stats = Some(load_json(dir, RETURN_STATS_FILE)?);
        }
        self.shuffle_rng = load_json(dir, "shuffle_rng.json")?;
        Ok(())
    }

    fn learn(&mut self, rollout: &Rollout, progress: f64) -> Result<UpdateStats, AgentError> {
        let c = self.config.clone();
        let Advantages { mut advantages, mut returns } = self.advantages(rollout, None);
        let explained = explained_variance(&rollout.values, &returns);
        // The critic's values as the last pass left it, once recomputed.
        let mut recomputed: Option<RolloutValues> = None;
        let lr = scheduled_lr(c.lr, c.anneal_lr, c.anneal_lr_to, progress);

        let mut order: Vec<usize> = (0..rollout.len()).collect();
        let mut sums = MinibatchStats::default();
        let mut epochs_run = 0usize;
        for _ in 0..c.n_epochs {
            if c.recompute_advantage && epochs_run > 0 {
                // V_old, Â and R from the critic as the last pass left it.
                self.core.sync_inference()?;
                let now = rollout.values_under(|obs| self.core.values(obs));
                Advantages { advantages, returns } = self.advantages(rollout, Some(&now));
                recomputed = Some(now);
            }
            let old_values = recomputed.as_ref().map_or(&rollout.values, |v| &v.values);
            epochs_run += 1;
            order.shuffle(&mut self.shuffle_rng);
            let mut epoch = MinibatchStats::default();
            for idx in order.chunks(c.minibatch_size) {
                let batch = Minibatch {
                    rollout,
                    old_values,
                    advantages: &advantages,
                    returns: &returns,
                    idx,
                };
                let stats = self.minibatch_step(&batch, lr)?;
                sums.add(&stats);
                epoch.add(&stats);
            }
            if c.target_kl.is_some_and(|target| epoch.mean().approx_kl > target) {
                break;
            }
        }
        self.core.sync_inference()?;

        let mean = sums.mean();
        Ok(UpdateStats {
            values: vec![
                ("actor_loss", mean.actor_loss),
                ("critic_loss", mean.critic_loss),
                ("entropy", mean.entropy),
                ("approx_kl", mean.approx_kl),
                ("clip_fraction", mean.clip_fraction),
                ("grad_norm", mean.grad_norm),
                ("explained_variance", explained),
                ("epochs", epochs_run as f64),
                ("lr", lr),
            ],
        })
    }
}

/// The rows `idx` of a rollout, its values V_old (the collecting critic's, or the recomputed
/// ones), advantages and returns.
struct Minibatch<'a> {
    rollout: &'a Rollout,
    old_values: &'a [f32],
    advantages: &'a [f32],
    returns: &'a [f32],
    idx: &'a [usize],
}

/// Sums (or means) of one or more minibatches' diagnostics (summed in minibatch order).
#[derive(Debug, Clone, Copy, Default)]
struct MinibatchStats {
    actor_loss: f64,
    critic_loss: f64,
    entropy: f64,
    approx_kl: f64,
    clip_fraction: f64,
    grad_norm: f64,
    minibatches: usize,
}

impl MinibatchStats {
    fn add(&mut self, other: &MinibatchStats) {
        self.actor_loss += other.actor_loss;
        self.critic_loss += other.critic_loss;
        self.entropy += other.entropy;
        self.approx_kl += other.approx_kl;
        self.clip_fraction += other.clip_fraction;
        self.grad_norm += other.grad_norm;
        self.minibatches += other.minibatches;
    }

    fn mean(&self) -> MinibatchStats {
        let n = self.minibatches as f64;
        MinibatchStats {
            actor_loss: self.actor_loss / n,
            critic_loss: self.critic_loss / n,
            entropy: self.entropy / n,
            approx_kl: self.approx_kl / n,
            clip_fraction: self.clip_fraction / n,
            grad_norm: self.grad_norm / n,
            minibatches: 1,
        }
    }
}

impl PPOAgent {
    /// One gradient step on a minibatch.
    fn minibatch_step(&mut self, b: &Minibatch<'_>, lr: f64) -> Result<MinibatchStats, AgentError> {
        let (c, core, r) = (&self.config, &self.core, b.rollout);
        let (obs_dim, act_dim) = (r.obs_dim, r.act_dim);
        let obs = core.tensor2(gather(&r.obs, obs_dim, b.idx), obs_dim);
        let actions = core.tensor2(gather(&r.actions, act_dim, b.idx), act_dim);
        let old_log_prob = core.tensor1(gather(&r.log_probs, 1, b.idx));
        let old_value = core.tensor1(gather(b.old_values, 1, b.idx));
        let ret = core.tensor1(gather(b.returns, 1, b.idx));
        let mut adv = gather(b.advantages, 1, b.idx);
        if c.normalize_advantage {
            standardize(&mut adv);
        }
        let adv = core.tensor1(adv);

        let (log_prob, entropy, value) = core.evaluate(obs, actions, r.masks_of(Some(b.idx)))?;
        let PpoLoss { actor_loss, critic_loss, loss, approx_kl, clip_fraction } =
            ppo_loss(log_prob, entropy.clone(), value, old_log_prob, old_value, ret, adv, c);
        let losses = loss_stats(&actor_loss, &critic_loss, &entropy)?;
        let grad_norm = self.core.step(loss, lr)?;
        Ok(MinibatchStats {
            actor_loss: losses[0].1,
            critic_loss: losses[1].1,
            entropy: losses[2].1,
            approx_kl,
            clip_fraction,
            grad_norm,
            minibatches: 1,
        })
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::{Device, TensorData};

    use super::*;

    fn t(values: &[f64], device: &Device) -> Tensor<1> {
        let data: Vec<f32> = values.iter().map(|&v| v as f32).collect();
        Tensor::from_data(TensorData::new(data, [values.len()]), device)
    }

    fn host(t: Tensor<1>) -> Vec<f64> {
        t.into_data().try_into_vec::<f32>().unwrap().into_iter().map(f64::from).collect()
    }

    /// Ratios inside and outside [1 − ε, 1 + ε] with both signs of advantage, against the
    /// clipped surrogate by hand, and its gradient with respect to log π_θ: ρ·Â / n where the
    /// unclipped term is the minimum, 0 where the clip is active.
    #[test]
    fn clipped_surrogate_matches_hand_computation() {
        let device = Device::flex().autodiff();
        let c = PPOConfig { clip_range: 0.2, vf_coef: 0.0, ent_coef: 0.0, ..PPOConfig::default() };
        // ρ = 0.5, 0.9, 1.1, 1.5 with Â = +1 and −1 each.
        let ratios = [0.5, 0.9, 1.1, 1.5, 0.5, 0.9, 1.1, 1.5];
        let adv = [1.0, 1.0, 1.0, 1.0, -1.0, -1.0, -1.0, -1.0];
        let old_lp = [-1.0; 8];
        let new_lp: Vec<f64> = ratios.iter().map(|r: &f64| -1.0 + r.ln()).collect();
        let log_prob = t(&new_lp, &device).require_grad();
        let zeros = t(&[0.0; 8], &device);
        let out = ppo_loss(
            log_prob.clone(),
            t(&[0.0], &device),
            zeros.clone(),
            t(&old_lp, &device),
            zeros.clone(),
            zeros,
            t(&adv, &device),
            &c,
        );
        // min(ρÂ, clip(ρ)Â): Â > 0: 0.5, 0.9, 1.1, 1.2; Â < 0: −0.8, −0.9, −1.1, −1.5.
        let surrogate = [0.5, 0.9, 1.1, 1.2, -0.8, -0.9, -1.1, -1.5];
        let want = -surrogate.iter().sum::<f64>() / 8.0;
        let got = host(out.actor_loss)[0];
        assert!((got - want).abs() < 1e-6, "actor loss {got}, by hand {want}");
        // Clipped (zero gradient): ρ = 1.5 with Â > 0 and ρ = 0.5 with Â < 0.
        let clipped = [false, false, false, true, true, false, false, false];
        let grads = out.loss.backward();
        let grad = host(log_prob.grad(&grads).unwrap());
        for i in 0..8 {
            // d(−ρÂ/n)/d log π = −ρÂ/n.
            let want = if clipped[i] { 0.0 } else { -ratios[i] * adv[i] / 8.0 };
            assert!((grad[i] - want).abs() < 1e-6, "grad[{i}] = {}, want {want}", grad[i]);
        }
        assert!((out.clip_fraction - 4.0 / 8.0).abs() < 1e-9, "{}", out.clip_fraction);
        // k3: mean((ρ − 1) − log ρ).
        let kl = ratios.iter().map(|r| (r - 1.0) - r.ln()).sum::<f64>() / 8.0;
        assert!((out.approx_kl - kl).abs() < 1e-6, "{} vs {kl}", out.approx_kl);
    }

    /// `clip_range = inf` is the unclipped surrogate: −mean(ρ·Â), whatever ρ, no clip counted.
    #[test]
    fn infinite_clip_range_is_the_plain_surrogate() {
        let device = Device::flex();
        let c = PPOConfig {
            clip_range: f64::INFINITY,
            vf_coef: 0.0,
            ent_coef: 0.0,
            ..PPOConfig::default()
        };
        let ratios = [0.1, 0.9, 1.1, 5.0];
        let adv = [1.0, -1.0, 2.0, 1.0];
        let new_lp: Vec<f64> = ratios.iter().map(|r: &f64| r.ln()).collect();
        let zeros = t(&[0.0; 4], &device);
        let out = ppo_loss(
            t(&new_lp, &device),
            t(&[0.0], &device),
            zeros.clone(),
            zeros.clone(),
            zeros.clone(),
            zeros,
            t(&adv, &device),
            &c,
        );
        let want = -ratios.iter().zip(adv).map(|(r, a)| r * a).sum::<f64>() / 4.0;
        let got = host(out.actor_loss)[0];
        assert!((got - want).abs() < 1e-5, "actor loss {got}, want {want}");
        assert_eq!(out.clip_fraction, 0.0);
    }

    #[test]
    fn value_loss_and_entropy_term_match_hand_computation() {
        let device = Device::flex();
        let value = [1.0, 2.0, -1.0];
        let old_value = [0.5, 2.5, -1.0];
        let ret = [2.0, 1.0, 0.0];
        let zeros = [0.0; 3];
        let loss = |c: &PPOConfig| {
            ppo_loss(
                t(&zeros, &device),
                t(&[0.7], &device),
                t(&value, &device),
                t(&zeros, &device),
                t(&old_value, &device),
                t(&ret, &device),
                t(&zeros, &device),
                c,
            )
        };
        let c = PPOConfig { vf_coef: 0.5, ent_coef: 0.01, ..PPOConfig::default() };
        let out = loss(&c);
        // L^VF = mean((V − R)²) = (1 + 1 + 1) / 3; Â = 0 so L^CLIP = 0.
        assert!((host(out.critic_loss)[0] - 1.0).abs() < 1e-6);
        // L = 0 + 0.5·1 − 0.01·0.7
        assert!((host(out.loss)[0] - (0.5 - 0.007)).abs() < 1e-6);

        // Clipped around V_old ± 0.2: V_clip = 0.7, 2.3, −1.0; max of the squared errors:
        // max(1, 1.69), max(1, 1.69), max(1, 1) → mean 4.38 / 3.
        let c = PPOConfig { clip_range_vf: Some(0.2), ..c };
        let got = host(loss(&c).critic_loss)[0];
        assert!((got - 4.38 / 3.0).abs() < 1e-5, "clipped value loss {got}");
    }

    /// The host diagnostics give the bits the tensor ops gave (what `train.csv` logged).
    #[test]
    fn ratio_diagnostics_match_the_tensor_version_bit_for_bit() {
        let device = Device::flex();
        let log_ratio: Vec<f64> = (0..64).map(|k| 0.3 * (k as f64 * 0.77).sin()).collect();
        let lr = t(&log_ratio, &device);
        let ratio = lr.clone().exp();
        let kl = ((ratio.clone() - 1.0) - lr).mean().into_scalar::<f32>() as f64;
        let clip = (ratio - 1.0).abs().greater_elem(0.2).float().mean().into_scalar::<f32>() as f64;
        let host: Vec<f32> = log_ratio.iter().map(|&v| v as f32).collect();
        let (got_kl, got_clip) = ratio_diagnostics(&host, 0.2);
        assert_eq!((got_kl.to_bits(), got_clip.to_bits()), (kl.to_bits(), clip.to_bits()));
    }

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
