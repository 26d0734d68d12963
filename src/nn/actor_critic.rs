//! The actor (Gaussian policy) and the critic (state value), as separate networks.

use burn::module::{Module, Param};
use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;

use super::NetConfig;
use super::gaussian::DiagGaussian;
use super::mlp::{Mlp, MlpConfig};
use super::tanh::tanh;
use crate::envs::EnvSpec;

/// π(a|s) = N(μ_θ(s), diag(exp(log_std))²): an MLP for the mean and a learned,
/// state-independent log-std vector. With `squash`, μ = c + h·tanh(MLP(s)) for the action box
/// [c − h, c + h], so that the mean cannot drift far outside the bounds, where clipped actions
/// carry no gradient signal.
#[derive(Module, Debug)]
pub struct Actor {
    mean: Mlp,
    log_std: Param<Tensor<1>>,
    #[module(skip)]
    squash: Option<MeanSquash>,
}

/// Centre and half-width of the action box, per dimension.
#[derive(Debug, Clone)]
struct MeanSquash {
    centre: Vec<f32>,
    half_width: Vec<f32>,
}

impl Actor {
    /// The policy mean μ(s).
    ///
    /// # Shapes
    /// - `obs`: `[batch, obs_dim]` → `[batch, act_dim]`
    pub fn mean(&self, obs: Tensor<2>) -> Tensor<2> {
        let x = self.mean.forward(obs);
        match &self.squash {
            None => x,
            Some(box_) => {
                let device = x.device();
                let row = |v: &[f32]| {
                    Tensor::<2>::from_data(TensorData::new(v.to_vec(), [1, v.len()]), &device)
                };
                tanh(x) * row(&box_.half_width) + row(&box_.centre)
            }
        }
    }

    /// # Shapes
    /// - `obs`: `[batch, obs_dim]` → a Gaussian over `[batch, act_dim]`
    pub fn forward(&self, obs: Tensor<2>) -> DiagGaussian {
        DiagGaussian { mean: self.mean(obs), log_std: self.log_std.val() }
    }

    /// The network of the mean (before the squash, if any).
    pub fn mean_network(&self) -> &Mlp {
        &self.mean
    }

    /// With `squash_mean`, the centre and half-width of the action box per dimension:
    /// μ = centre + half_width · tanh(network output).
    pub fn mean_squash(&self) -> Option<(&[f32], &[f32])> {
        self.squash.as_ref().map(|s| (s.centre.as_slice(), s.half_width.as_slice()))
    }

    /// The log-std vector, `[act_dim]`.
    pub fn log_std(&self) -> Tensor<1> {
        self.log_std.val()
    }
}

/// V_φ(s): an MLP with one output.
#[derive(Module, Debug)]
pub struct Critic {
    value: Mlp,
}

impl Critic {
    /// # Shapes
    /// - `obs`: `[batch, obs_dim]` → `[batch]`
    pub fn forward(&self, obs: Tensor<2>) -> Tensor<1> {
        self.value.forward(obs).squeeze_dim::<1>(1)
    }

    /// The value network.
    pub fn value_network(&self) -> &Mlp {
        &self.value
    }
}

/// The actor and the critic, trained together by one optimiser (so that gradient clipping
/// sees the global norm over both, as `clip_grad_norm_` over all parameters does).
#[derive(Module, Debug)]
pub struct ActorCritic {
    /// The policy.
    pub actor: Actor,
    /// The value function.
    pub critic: Critic,
}

impl ActorCritic {
    /// Builds both networks for `spec` on `device` from `config`, drawing weights from `rng`.
    pub fn new(spec: &EnvSpec, config: &NetConfig, device: &Device, rng: &mut impl Rng) -> Self {
        let (obs_dim, act_dim) = (spec.obs_dim, spec.act_dim);
        let mlp = |hidden: &[usize], d_output, output_gain| MlpConfig {
            d_input: obs_dim,
            hidden: hidden.to_vec(),
            d_output,
            activation: config.activation,
            init: config.init,
            output_gain,
        };
        // Output gains 0.01 (policy) and 1.0 (value): near-uniform initial actions and
        // unit-scale values (Andrychowicz et al. 2021, "What matters in on-policy RL").
        let mean = mlp(&config.actor_hidden, act_dim, 0.01).init(device, rng);
        let value = mlp(&config.critic_hidden, 1, 1.0).init(device, rng);
        let log_std = Param::from_data(
            TensorData::new(vec![config.log_std_init as f32; act_dim], [act_dim]),
            device,
        );
        let squash = config.squash_mean.then(|| MeanSquash {
            centre: spec
                .action_low
                .iter()
                .zip(&spec.action_high)
                .map(|(l, h)| ((l + h) / 2.0) as f32)
                .collect(),
            half_width: spec
                .action_low
                .iter()
                .zip(&spec.action_high)
                .map(|(l, h)| ((h - l) / 2.0) as f32)
                .collect(),
        });
        ActorCritic { actor: Actor { mean, log_std, squash }, critic: Critic { value } }
    }

    /// log π(a|s) `[batch]`, entropy `[1]` and V(s) `[batch]` of a batch, with autodiff: what
    /// both algorithms' losses are made of.
    ///
    /// # Shapes
    /// - `obs`: `[batch, obs_dim]`, `actions`: `[batch, act_dim]`
    pub fn evaluate(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
    ) -> (Tensor<1>, Tensor<1>, Tensor<1>) {
        let dist = self.actor.forward(obs.clone());
        (dist.log_prob(actions), dist.entropy(), self.critic.forward(obs))
    }
}
