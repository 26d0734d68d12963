//! The actor (the policy: a Gaussian over Box actions, categoricals over discrete ones) and
//! the critic (state value), as separate networks.

use burn::module::{Module, Param};
use burn::tensor::{Bool, Device, Tensor, TensorData};
use rand::Rng;

use super::NetConfig;
use super::categorical::CategoricalError;
use super::gaussian::DiagGaussian;
use super::mlp::{Mlp, MlpConfig};
use super::multi_categorical::MultiCategorical;
use super::sde::StateDependentGaussian;
use super::tanh::tanh;
use crate::envs::{ActionSpace, EnvSpec};

/// π(a|s), with the head its action space asks for:
/// - Box: N(μ_θ(s), diag(exp(log_std))²), an MLP for the mean and a learned, state-independent
///   log-std vector. With `squash`, μ = c + h·tanh(MLP(s)) for the action box [c − h, c + h],
///   so that the mean cannot drift far outside the bounds, where clipped actions carry no
///   gradient signal.
/// - Box with gSDE (`sde`): the same mean, and a learned log-std matrix `[latent, act_dim]`
///   (flattened row-major in the `log_std` parameter) that scales noise linear in the last
///   hidden features z(s) ([`StateDependentGaussian`]).
/// - Discrete(n) and MultiDiscrete(nvec): the MLP's outputs are the logits of one categorical
///   per component (Σ nvec of them), with no log-std.
#[derive(Module, Debug)]
pub struct Actor {
    /// The policy network: the Gaussian's mean, or the categoricals' logits. (Named `mean`
    /// since checkpoints name its parameters so.)
    mean: Mlp,
    /// The Gaussian's log-std, `[act_dim]`, or with gSDE its σ matrix's, `[latent * act_dim]`;
    /// `None` for a discrete space.
    log_std: Option<Param<Tensor<1>>>,
    #[module(skip)]
    head: Head,
}

/// What the actor's outputs parameterise.
#[derive(Debug, Clone)]
enum Head {
    /// A Gaussian, its mean squashed into the action box or not, its noise state-independent
    /// or gSDE's.
    Gaussian { squash: Option<MeanSquash>, sde: Option<SdeShape> },
    /// Independent categoricals with these numbers of actions.
    Categorical(Vec<usize>),
}

/// gSDE's features and how often its exploration matrix is drawn.
#[derive(Debug, Clone, Copy)]
struct SdeShape {
    /// The width of the last hidden layer, z(s).
    latent_dim: usize,
    /// Every this many steps; `None`: once per rollout.
    sample_freq: Option<usize>,
}

/// Centre and half-width of the action box, per dimension.
#[derive(Debug, Clone)]
struct MeanSquash {
    centre: Vec<f32>,
    half_width: Vec<f32>,
}

/// A batch of π(·|s), of the kind the action space asks for.
#[derive(Debug, Clone)]
pub enum ActionDistribution {
    /// For a Box space.
    Gaussian(Box<DiagGaussian>),
    /// For a Box space, with gSDE.
    StateDependent(Box<StateDependentGaussian>),
    /// For a Discrete (one component) or MultiDiscrete space.
    Categorical(MultiCategorical),
}

impl ActionDistribution {
    /// log π(a|s).
    ///
    /// # Shapes
    /// - `actions`: `[batch, act_dim]` (discrete: each component's index, a whole number) →
    ///   `[batch]`
    pub fn log_prob(&self, actions: Tensor<2>) -> Tensor<1> {
        match self {
            ActionDistribution::Gaussian(dist) => dist.log_prob(actions),
            ActionDistribution::StateDependent(dist) => dist.log_prob(actions),
            ActionDistribution::Categorical(dist) => dist.log_prob(actions.int()),
        }
    }

    /// The entropy term of the losses, `[1]`: the Gaussian's, which is the same for every
    /// state, or the batch mean of the state-dependent ones' (gSDE's, the categoricals').
    pub fn mean_entropy(&self) -> Tensor<1> {
        match self {
            ActionDistribution::Gaussian(dist) => dist.entropy(),
            ActionDistribution::StateDependent(dist) => dist.entropy().mean(),
            ActionDistribution::Categorical(dist) => dist.entropy().mean(),
        }
    }
}

impl Actor {
    /// The policy network's outputs: the Gaussian mean μ(s) (squashed, if so configured) or
    /// the logits.
    ///
    /// # Shapes
    /// - `obs`: `[batch, obs_dim]` → `[batch, act_dim]` (Gaussian) or `[batch, Σ nvec]`
    pub fn mean(&self, obs: Tensor<2>) -> Tensor<2> {
        self.latent_and_mean(obs).1
    }

    /// The last hidden features z(s) and [`Actor::mean`].
    fn latent_and_mean(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let (latent, x) = self.mean.forward_with_latent(obs);
        let out = match &self.head {
            Head::Gaussian { squash: Some(box_), .. } => {
                let device = x.device();
                let row = |v: &[f32]| {
                    Tensor::<2>::from_data(TensorData::new(v.to_vec(), [1, v.len()]), &device)
                };
                tanh(x) * row(&box_.half_width) + row(&box_.centre)
            }
            Head::Gaussian { squash: None, .. } | Head::Categorical(_) => x,
        };
        (latent, out)
    }

    /// π(·|s) of a batch, under an action mask for a discrete space.
    ///
    /// # Shapes
    /// - `obs`: `[batch, obs_dim]`; `mask`: `[batch, Σ nvec]`, `true` = allowed
    ///
    /// # Errors
    /// A mask row that allows no action of a component, a mask of the wrong shape, or a mask
    /// for a Gaussian policy.
    pub fn forward(
        &self,
        obs: Tensor<2>,
        mask: Option<Tensor<2, Bool>>,
    ) -> Result<ActionDistribution, CategoricalError> {
        let (latent, out) = self.latent_and_mean(obs);
        match (&self.head, &self.log_std) {
            (Head::Gaussian { sde, .. }, Some(log_std)) => match mask {
                None => Ok(match sde {
                    None => {
                        let dist = DiagGaussian { mean: out, log_std: log_std.val() };
                        ActionDistribution::Gaussian(Box::new(dist))
                    }
                    Some(shape) => {
                        let act_dim = out.dims()[1];
                        let matrix = log_std.val().reshape([shape.latent_dim, act_dim]);
                        let dist = StateDependentGaussian::new(out, latent, matrix);
                        ActionDistribution::StateDependent(Box::new(dist))
                    }
                }),
                Some(_) => {
                    Err(CategoricalError::Shape("a Gaussian policy takes no action mask".into()))
                }
            },
            (Head::Categorical(nvec), _) => {
                Ok(ActionDistribution::Categorical(MultiCategorical::new(out, nvec, mask)?))
            }
            (Head::Gaussian { .. }, None) => unreachable!("a Gaussian actor has a log-std"),
        }
    }

    /// The policy network (before the squash, if any).
    pub fn mean_network(&self) -> &Mlp {
        &self.mean
    }

    /// With `squash_mean`, the centre and half-width of the action box per dimension:
    /// μ = centre + half_width · tanh(network output).
    pub fn mean_squash(&self) -> Option<(&[f32], &[f32])> {
        match &self.head {
            Head::Gaussian { squash: Some(s), .. } => {
                Some((s.centre.as_slice(), s.half_width.as_slice()))
            }
            _ => None,
        }
    }

    /// The Gaussian's log-std vector, `[act_dim]` (with gSDE its σ matrix's, `[latent *
    /// act_dim]` row-major); `None` for a discrete space.
    pub fn log_std(&self) -> Option<Tensor<1>> {
        self.log_std.as_ref().map(Param::val)
    }

    /// With gSDE, the width of the features z(s) and how often the exploration matrix is drawn
    /// (every `Some(k)` steps, or once per rollout).
    pub fn sde(&self) -> Option<(usize, Option<usize>)> {
        match &self.head {
            Head::Gaussian { sde: Some(s), .. } => Some((s.latent_dim, s.sample_freq)),
            _ => None,
        }
    }

    /// The categorical components' sizes (`[n]` for Discrete(n)); `None` for a Gaussian.
    pub fn nvec(&self) -> Option<&[usize]> {
        match &self.head {
            Head::Categorical(nvec) => Some(nvec),
            Head::Gaussian { .. } => None,
        }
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
        let obs_dim = spec.obs_dim;
        let mlp = |hidden: &[usize], d_output, output_gain| MlpConfig {
            d_input: obs_dim,
            hidden: hidden.to_vec(),
            d_output,
            activation: config.activation,
            init: config.init,
            output_gain,
        };
        let (head, d_output) = match &spec.action_space {
            ActionSpace::Box { low, high } => {
                let squash = config.squash_mean.then(|| MeanSquash {
                    centre: low.iter().zip(high).map(|(l, h)| ((l + h) / 2.0) as f32).collect(),
                    half_width: low.iter().zip(high).map(|(l, h)| ((h - l) / 2.0) as f32).collect(),
                });
                let sde = config.sde.then(|| SdeShape {
                    latent_dim: *config.actor_hidden.last().expect("validated non-empty"),
                    sample_freq: config.sde_sample_freq(),
                });
                (Head::Gaussian { squash, sde }, low.len())
            }
            discrete => {
                let nvec = discrete.nvec().expect("a discrete space has components");
                let width = nvec.iter().sum();
                (Head::Categorical(nvec), width)
            }
        };
        // Output gains 0.01 (policy) and 1.0 (value): near-uniform initial actions and
        // unit-scale values (Andrychowicz et al. 2021, "What matters in on-policy RL").
        let mean = mlp(&config.actor_hidden, d_output, 0.01).init(device, rng);
        let value = mlp(&config.critic_hidden, 1, 1.0).init(device, rng);
        let log_std = match &head {
            Head::Gaussian { sde, .. } => {
                let n = d_output * sde.map_or(1, |s| s.latent_dim);
                let init = vec![config.log_std_init as f32; n];
                Some(Param::from_data(TensorData::new(init, [n]), device))
            }
            Head::Categorical(_) => None,
        };
        ActorCritic { actor: Actor { mean, log_std, head }, critic: Critic { value } }
    }

    /// log π(a|s) `[batch]`, the entropy term `[1]` ([`ActionDistribution::mean_entropy`])
    /// and V(s) `[batch]` of a batch, with autodiff: what both algorithms' losses are made of.
    ///
    /// # Shapes
    /// - `obs`: `[batch, obs_dim]`, `actions`: `[batch, act_dim]`, `mask`: `[batch, Σ nvec]`
    ///
    /// # Errors
    /// As [`Actor::forward`].
    pub fn evaluate(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
        mask: Option<Tensor<2, Bool>>,
    ) -> Result<(Tensor<1>, Tensor<1>, Tensor<1>), CategoricalError> {
        let dist = self.actor.forward(obs.clone(), mask)?;
        Ok((dist.log_prob(actions), dist.mean_entropy(), self.critic.forward(obs)))
    }
}
