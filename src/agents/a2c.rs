//! A2C: synchronous advantage actor-critic (Mnih et al. 2016, arXiv 1602.01783), with the
//! TD-error advantage of the one-step actor-critic (Sutton & Barto 2018, §13.5):
//!
//! δ_t = r_t + γ·V(s_{t+1}) − V(s_t)      (V(s_{t+1}) = 0 on termination; V(final obs) on
//!                                          truncation)
//! L_actor  = −mean_t[ log π(a_t|s_t) · δ_t ]   (δ_t a constant: no gradient through it)
//! L_critic = mean_t[ δ_t² ]                    (the target r_t + γ·V(s_{t+1}) held fixed)
//! L = L_actor + vf_coef · L_critic − ent_coef · H[π]
//!
//! One gradient step per rollout of `n_steps` × `n_envs` transitions. With `n_step_returns`
//! the advantage is the n-step return to the rollout's end minus V(s_t) (GAE with λ = 1),
//! as in the A2C paper and Stable-Baselines3.

use burn::tensor::Tensor;
use serde::{Deserialize, Serialize};

use super::core::{check_common, check_lr_schedule, loss_stats, scheduled_lr, standardize};
use super::{
    Agent, AgentCore, AgentError, AgentSeeds, AlgoConfig, CoreAlgorithm, OptimizerKind,
    OptimizerSettings, UpdateStats,
};
use crate::buffer::Rollout;
use crate::checks::Checks;
use crate::envs::EnvSpec;
use crate::gae::{Advantages, gae};
use crate::nn::NetConfig;

/// `[agent]` with `algo = "a2c"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct A2CConfig {
    /// Discount γ.
    pub gamma: f64,
    /// Steps per env between updates (|B| = n_steps × n_envs transitions per update).
    pub n_steps: usize,
    /// Learning rate.
    pub lr: f64,
    /// Anneal the learning rate linearly to 0 (or to `anneal_lr_to`) over the run.
    pub anneal_lr: bool,
    /// With `anneal_lr`: the learning rate at the end of the run, as a fraction of `lr` (0: to
    /// zero). A run that stops at a third of a schedule meant for three times as many steps,
    /// as Tianshou's MuJoCo settings at 1M steps, ends at 2/3.
    pub anneal_lr_to: f64,
    /// "rmsprop" (the A2C paper's) or "adam".
    pub optimizer: OptimizerKind,
    /// Optimiser ε (1e-5, as OpenAI Baselines and Stable-Baselines3).
    pub optimizer_eps: f64,
    /// Weight of the critic loss (the loss carries no ½).
    pub vf_coef: f64,
    /// Weight of the entropy bonus.
    pub ent_coef: f64,
    /// Clip the global gradient norm to this (none if absent).
    pub max_grad_norm: Option<f64>,
    /// Use n-step returns to the rollout's end instead of the one-step TD error.
    pub n_step_returns: bool,
    /// GAE λ for the advantages and value targets, overriding `n_step_returns` (which is
    /// λ = 1, else λ = 0) when set.
    pub gae_lambda: Option<f64>,
    /// Standardise the advantages of each batch (Stable-Baselines3's `normalize_advantage`).
    pub normalize_advantage: bool,
}

impl Default for A2CConfig {
    fn default() -> Self {
        // Stable-Baselines3's A2C defaults, but for the advantage: the one-step TD error (λ = 0)
        // by design, where SB3 uses n-step returns (gae_lambda = 1).
        A2CConfig {
            gamma: 0.99,
            n_steps: 5,
            lr: 7e-4,
            anneal_lr: false,
            anneal_lr_to: 0.0,
            optimizer: OptimizerKind::Rmsprop,
            optimizer_eps: 1e-5,
            vf_coef: 0.5,
            ent_coef: 0.0,
            max_grad_norm: Some(0.5),
            n_step_returns: false,
            gae_lambda: None,
            normalize_advantage: false,
        }
    }
}

impl AlgoConfig for A2CConfig {
    fn algo(&self) -> &'static str {
        "a2c"
    }

    fn gamma(&self) -> f64 {
        self.gamma
    }

    fn n_steps(&self) -> usize {
        self.n_steps
    }

    fn build(&self, spec: &EnvSpec, net: &NetConfig, seeds: AgentSeeds) -> Box<dyn Agent> {
        Box::new(A2CAgent::new(spec, self.clone(), net, seeds))
    }

    fn validate(&self, checks: &mut Checks<'_>, _n_envs: usize) {
        check_common(
            checks,
            self.gamma,
            self.lr,
            self.n_steps,
            self.vf_coef,
            self.ent_coef,
            self.max_grad_norm,
        );
        check_lr_schedule(checks, self.anneal_lr_to);
        checks.check(self.optimizer_eps > 0.0, "optimizer_eps", self.optimizer_eps, "> 0");
        if let Some(l) = self.gae_lambda {
            checks.check((0.0..=1.0).contains(&l), "gae_lambda", l, "[0, 1]");
        }
    }
}

/// A2C on the shared actor-critic core.
pub struct A2CAgent {
    core: AgentCore,
    config: A2CConfig,
}

impl A2CAgent {
    /// A fresh agent for an env of `spec`.
    pub fn new(spec: &EnvSpec, config: A2CConfig, net: &NetConfig, seeds: AgentSeeds) -> Self {
        let settings = OptimizerSettings {
            kind: config.optimizer,
            eps: config.optimizer_eps,
            max_grad_norm: config.max_grad_norm,
        };
        let core = AgentCore::new(spec, net, settings, seeds.init, seeds.policy);
        A2CAgent { core, config }
    }
}

/// A2C's loss from the policy's log π(a_t|s_t) `[n]`, its entropy H[π] `[1]` and V(s_t) `[n]`
/// on the batch, the advantages δ_t and the value targets `[n]`: (L_actor, L_critic, L).
pub fn a2c_loss(
    log_prob: Tensor<1>,
    entropy: Tensor<1>,
    value: Tensor<1>,
    advantage: Tensor<1>,
    target: Tensor<1>,
    vf_coef: f64,
    ent_coef: f64,
) -> (Tensor<1>, Tensor<1>, Tensor<1>) {
    let actor_loss = (log_prob * advantage).mean().neg();
    let critic_loss = (target - value).square().mean();
    let loss =
        actor_loss.clone() + critic_loss.clone().mul_scalar(vf_coef) - entropy.mul_scalar(ent_coef);
    (actor_loss, critic_loss, loss)
}

impl CoreAlgorithm for A2CAgent {
    const NAME: &'static str = "a2c";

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

    fn learn(&mut self, rollout: &Rollout, progress: f64) -> Result<UpdateStats, AgentError> {
        let c = &self.config;
        // λ = 0: Â_t = δ_t, the TD error; λ = 1: n-step return − V(s_t).
        let lambda = c.gae_lambda.unwrap_or(if c.n_step_returns { 1.0 } else { 0.0 });
        let Advantages { mut advantages, returns } =
            gae(rollout.gae_input(), c.gamma as f32, lambda as f32);
        if c.normalize_advantage {
            standardize(&mut advantages);
        }

        let core = &self.core;
        let obs = core.tensor2(rollout.obs.clone(), rollout.obs_dim);
        let actions = core.tensor2(rollout.actions.clone(), rollout.act_dim);
        let delta = core.tensor1(advantages);
        let target = core.tensor1(returns);

        let (log_prob, entropy, value) = core.evaluate(obs, actions, rollout.masks_of(None))?;
        let (actor_loss, critic_loss, loss) =
            a2c_loss(log_prob, entropy.clone(), value, delta, target, c.vf_coef, c.ent_coef);

        let lr = scheduled_lr(c.lr, c.anneal_lr, c.anneal_lr_to, progress);
        let stats = loss_stats(&actor_loss, &critic_loss, &entropy)?;
        let grad_norm = self.core.step(loss, lr)?;
        self.core.sync_inference()?;
        let mut values = stats;
        values.extend([("grad_norm", grad_norm), ("lr", lr)]);
        Ok(UpdateStats { values })
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::{Device, TensorData};

    use super::*;

    fn t(values: &[f32], device: &Device) -> Tensor<1> {
        Tensor::from_data(TensorData::new(values.to_vec(), [values.len()]), device)
    }

    /// The loss at (log π, H, V) with the fixed δ and R of the test.
    fn loss_at(log_prob: &[f32], entropy: f32, value: &[f32], device: &Device) -> f64 {
        let (_, _, loss) = a2c_loss(
            t(log_prob, device),
            t(&[entropy], device),
            t(value, device),
            t(&[2.0, -1.0], device),
            t(&[1.0, 1.0], device),
            0.5,
            0.1,
        );
        loss.into_scalar::<f32>() as f64
    }

    #[test]
    fn loss_and_its_gradient_match_hand_computation_and_finite_differences() {
        let device = Device::flex().autodiff();
        let (lp, h, v) = ([-1.0f32, -2.0], 1.5f32, [0.5f32, -0.5]);
        let log_prob = t(&lp, &device).require_grad();
        let entropy = t(&[h], &device).require_grad();
        let value = t(&v, &device).require_grad();
        let (actor, critic, loss) = a2c_loss(
            log_prob.clone(),
            entropy.clone(),
            value.clone(),
            t(&[2.0, -1.0], &device),
            t(&[1.0, 1.0], &device),
            0.5,
            0.1,
        );
        let read = |t: Tensor<1>| t.into_scalar::<f32>() as f64;
        // L_actor = −mean(log π · δ) = −(−2 + 2) / 2 = 0; L_critic = (0.25 + 2.25) / 2.
        assert!(read(actor).abs() < 1e-6);
        assert!((read(critic) - 1.25).abs() < 1e-6);
        assert!((read(loss.clone()) - (0.625 - 0.15)).abs() < 1e-6);
        let grads = loss.backward();
        let host = |t: Tensor<1>| t.into_data().try_into_vec::<f32>().unwrap();
        let (g_lp, g_h, g_v) = (
            host(log_prob.grad(&grads).unwrap()),
            host(entropy.grad(&grads).unwrap()),
            host(value.grad(&grads).unwrap()),
        );
        let close = |got: &[f32], want: &[f64], what: &str| {
            let ok = got.iter().zip(want).all(|(&g, w)| (g as f64 - w).abs() < 1e-4);
            assert!(ok && got.len() == want.len(), "{what}: {got:?} vs {want:?}");
        };
        // Closed form: ∂L/∂log π = −δ / n; ∂L/∂H = −ent_coef; ∂L/∂V = vf_coef · 2(V − R) / n.
        close(&g_lp, &[-1.0, 0.5], "∂L/∂log π");
        close(&g_h, &[-0.1], "∂L/∂H");
        close(&g_v, &[-0.25, -0.75], "∂L/∂V");
        // Central differences of the loss itself (exact up to rounding: L is quadratic).
        let eps = 1e-2;
        let diff = |plus: f64, minus: f64| (plus - minus) / (2.0 * eps as f64);
        let bump = |x: &[f32], i: usize, d: f32| {
            let mut y = x.to_vec();
            y[i] += d;
            y
        };
        let fd_lp: Vec<f64> = (0..2)
            .map(|i| {
                let f = |d| loss_at(&bump(&lp, i, d), h, &v, &device);
                diff(f(eps), f(-eps))
            })
            .collect();
        let fd_v: Vec<f64> = (0..2)
            .map(|i| {
                let f = |d| loss_at(&lp, h, &bump(&v, i, d), &device);
                diff(f(eps), f(-eps))
            })
            .collect();
        let fd_h = diff(loss_at(&lp, h + eps, &v, &device), loss_at(&lp, h - eps, &v, &device));
        close(&g_lp, &fd_lp, "∂L/∂log π by differences");
        close(&g_h, &[fd_h], "∂L/∂H by differences");
        close(&g_v, &fd_v, "∂L/∂V by differences");
    }
}
