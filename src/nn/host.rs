//! The actor-critic's forward pass as plain host code, with its policy head's sampling and
//! mode: the inference copy rollouts and evaluation act with.
//!
//! Why not the burn module without autodiff: a batch-1 forward of both Walker2d networks
//! (about 11k multiply-adds) is 8–9 µs through burn-flex, most of it per-op overhead, and a
//! million-step run makes a million of them; these loops take a fraction of that
//! (docs/benchmarks.md). The numbers agree with the module's forward to f32 rounding
//! (test below), not bit for bit: the sums run in another order.

use rand::Rng;

use super::actor_critic::ActorCritic;
use super::categorical::CategoricalError;
use super::gaussian::DiagGaussian;
use super::mlp::{Activation, DenseLayer};
use super::multi_categorical::MultiCategorical;
use super::sde::HostSde;
use super::tanh::tanh_f32;
use crate::avx2::with_avx2;

/// One MLP on the host: hidden layers with an activation each, then a linear output.
#[derive(Debug, Clone, PartialEq)]
struct HostMlp {
    layers: Vec<DenseLayer>,
    activation: Activation,
}

impl HostMlp {
    /// Outputs `[n, d_out]` of `x` (`[n, d_in]` row-major).
    fn forward(&self, x: &[f32]) -> Vec<f32> {
        self.forward_with_latent(x).1
    }

    /// The last hidden layer's activations `[n, width]` and the outputs `[n, d_out]`.
    fn forward_with_latent(&self, x: &[f32]) -> (Vec<f32>, Vec<f32>) {
        with_avx2(
            #[inline(always)]
            || self.forward_loops(x),
        )
    }

    #[inline(always)]
    fn forward_loops(&self, x: &[f32]) -> (Vec<f32>, Vec<f32>) {
        let (output, hidden) = self.layers.split_last().expect("an MLP has an output layer");
        let mut h = x.to_vec();
        for layer in hidden {
            h = dense(layer, &h);
            match self.activation {
                Activation::Tanh => h.iter_mut().for_each(|v| *v = tanh_f32(*v)),
                Activation::Relu => h.iter_mut().for_each(|v| *v = v.max(0.0)),
            }
        }
        let out = dense(output, &h);
        (h, out)
    }
}

/// `x·W + b` for every row of `x`, accumulated as rows of W scaled by x (contiguous in W's
/// row-major `[d_in, d_out]` layout, so the inner loop vectorises).
#[inline(always)]
fn dense(layer: &DenseLayer, x: &[f32]) -> Vec<f32> {
    let n = x.len() / layer.d_in;
    let mut y = Vec::with_capacity(n * layer.d_out);
    for _ in 0..n {
        y.extend_from_slice(&layer.bias);
    }
    for (row, out) in x.chunks_exact(layer.d_in).zip(y.chunks_exact_mut(layer.d_out)) {
        for (&xi, w_row) in row.iter().zip(layer.weight.chunks_exact(layer.d_out)) {
            out.iter_mut().zip(w_row).for_each(|(o, &w)| *o += xi * w);
        }
    }
    y
}

/// The actor's network with its head (log-std and mean squash, or the categoricals' sizes),
/// and the critic, as host data.
#[derive(Debug, Clone, PartialEq)]
pub struct HostActorCritic {
    mean: HostMlp,
    head: HostHead,
    value: HostMlp,
}

/// The actor's head on the host.
#[derive(Debug, Clone, PartialEq)]
enum HostHead {
    Gaussian {
        /// `(centre, half_width)` of the action box if the mean is squashed into it.
        squash: Option<(Vec<f32>, Vec<f32>)>,
        noise: GaussianNoise,
    },
    Categorical {
        nvec: Vec<usize>,
    },
}

/// How a Gaussian head explores.
#[derive(Debug, Clone, PartialEq)]
enum GaussianNoise {
    /// Independent noise of a state-independent σ = exp(log_std), `[act_dim]`.
    Diagonal { log_std: Vec<f32> },
    /// gSDE, with the exploration matrices it is playing.
    StateDependent(HostSde),
}

/// Actions `[n, act_dim]` (discrete: indices as whole numbers) and their log π `[n]`.
pub type HostActions = (Vec<f32>, Vec<f32>);

impl HostActorCritic {
    /// A copy of `model`'s current parameters.
    pub fn from_model(model: &ActorCritic) -> Self {
        let actor = &model.actor;
        let mean_net = actor.mean_network();
        let value_net = model.critic.value_network();
        let head = match (actor.nvec(), actor.log_std()) {
            (Some(nvec), _) => HostHead::Categorical { nvec: nvec.to_vec() },
            (None, Some(log_std)) => {
                let log_std = log_std.into_data().try_into_vec().expect("f32 log-std");
                HostHead::Gaussian {
                    squash: actor.mean_squash().map(|(c, h)| (c.to_vec(), h.to_vec())),
                    noise: match actor.sde() {
                        None => GaussianNoise::Diagonal { log_std },
                        Some((latent_dim, freq)) => {
                            GaussianNoise::StateDependent(HostSde::new(log_std, latent_dim, freq))
                        }
                    },
                }
            }
            (None, None) => unreachable!("an actor is Gaussian or categorical"),
        };
        HostActorCritic {
            mean: HostMlp { layers: mean_net.dense_layers(), activation: mean_net.activation() },
            head,
            value: HostMlp { layers: value_net.dense_layers(), activation: value_net.activation() },
        }
    }

    /// The policy network's outputs for `obs` (`[n, obs_dim]` row-major): Gaussian means
    /// `[n, act_dim]` (squashed, if so configured), or logits `[n, Σ nvec]`.
    pub fn means(&self, obs: &[f32]) -> Vec<f32> {
        self.latent_and_means(obs).1
    }

    /// The last hidden features of the actor and [`HostActorCritic::means`].
    fn latent_and_means(&self, obs: &[f32]) -> (Vec<f32>, Vec<f32>) {
        let (latent, mut mean) = self.mean.forward_with_latent(obs);
        if let HostHead::Gaussian { squash: Some((centre, half_width)), .. } = &self.head {
            let act_dim = centre.len();
            for row in mean.chunks_exact_mut(act_dim) {
                for ((m, &c), &h) in row.iter_mut().zip(centre).zip(half_width) {
                    *m = c + h * tanh_f32(*m);
                }
            }
        }
        (latent, mean)
    }

    /// Samples an action for each row of `obs`, under `masks` (`[n, Σ nvec]`, discrete spaces
    /// only): a = μ + σ·ε, with gSDE a = μ + zᵀE (row i of `obs` playing env copy i's E), or
    /// one draw per categorical component.
    ///
    /// # Errors
    /// A mask row allowing no action of a component, or a mask of the wrong size.
    pub fn sample(
        &mut self,
        obs: &[f32],
        masks: Option<&[bool]>,
        rng: &mut impl Rng,
    ) -> Result<HostActions, CategoricalError> {
        let (latent, out) = self.latent_and_means(obs);
        match &mut self.head {
            HostHead::Gaussian { noise, .. } => {
                no_mask(masks)?;
                Ok(match noise {
                    GaussianNoise::Diagonal { log_std } => {
                        DiagGaussian::host_sample(&out, log_std, rng)
                    }
                    GaussianNoise::StateDependent(sde) => sde.sample(&out, &latent, rng),
                })
            }
            HostHead::Categorical { nvec } => {
                let (actions, log_probs) = MultiCategorical::host_sample(&out, nvec, masks, rng)?;
                Ok((actions.into_iter().map(|a| a as f32).collect(), log_probs))
            }
        }
    }

    /// The mode of π for each row of `obs`, under `masks`: the Gaussian's mean, or each
    /// component's most likely allowed action.
    ///
    /// # Errors
    /// As [`HostActorCritic::sample`].
    pub fn mode(
        &self,
        obs: &[f32],
        masks: Option<&[bool]>,
    ) -> Result<HostActions, CategoricalError> {
        let (latent, out) = self.latent_and_means(obs);
        match &self.head {
            HostHead::Gaussian { noise, .. } => {
                no_mask(masks)?;
                let log_probs = match noise {
                    GaussianNoise::Diagonal { log_std } => {
                        DiagGaussian::host_log_prob(&out, &out, log_std)
                    }
                    GaussianNoise::StateDependent(sde) => sde.log_prob(&out, &out, &latent),
                };
                Ok((out, log_probs))
            }
            HostHead::Categorical { nvec } => {
                let actions = MultiCategorical::host_mode(&out, nvec, masks)?;
                let log_probs = MultiCategorical::host_log_prob(&actions, &out, nvec, masks)?;
                Ok((actions.into_iter().map(|a| a as f32).collect(), log_probs))
            }
        }
    }

    /// V(s) `[n]` of `obs` (`[n, obs_dim]` row-major).
    pub fn values(&self, obs: &[f32]) -> Vec<f32> {
        self.value.forward(obs)
    }

    /// The Gaussian policy's log-std, `[act_dim]` (with gSDE its σ matrix's, `[latent *
    /// act_dim]` row-major); `None` for a categorical one.
    pub fn log_std(&self) -> Option<&[f32]> {
        match &self.head {
            HostHead::Gaussian { noise: GaussianNoise::Diagonal { log_std }, .. } => Some(log_std),
            HostHead::Gaussian { noise: GaussianNoise::StateDependent(sde), .. } => {
                Some(sde.log_std())
            }
            HostHead::Categorical { .. } => None,
        }
    }

    /// Which parameter, if any, is not finite (a diverged update).
    pub fn first_non_finite(&self) -> Option<String> {
        let nets = [("actor", &self.mean), ("critic", &self.value)];
        for (name, net) in nets {
            for (k, layer) in net.layers.iter().enumerate() {
                let bad = layer.weight.iter().chain(&layer.bias).find(|v| !v.is_finite());
                if let Some(v) = bad {
                    return Some(format!("a parameter of the {name}'s layer {k} holds {v}"));
                }
            }
        }
        self.log_std()?
            .iter()
            .find(|v| !v.is_finite())
            .map(|v| format!("the policy's log-std holds {v}"))
    }
}

/// A Gaussian policy takes no action mask.
fn no_mask(masks: Option<&[bool]>) -> Result<(), CategoricalError> {
    match masks {
        None => Ok(()),
        Some(_) => Err(CategoricalError::Shape("a Gaussian policy takes no action mask".into())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::{ActionSpace, EnvSpec};
    use crate::nn::NetConfig;
    use burn::tensor::{Device, Tensor, TensorData};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn spec() -> EnvSpec {
        let mut spec = crate::envs::make_many("Pendulum-v1", 1).unwrap()[0].spec().clone();
        spec.obs_dim = 5;
        spec.action_space = ActionSpace::Box { low: vec![-2.0, -0.5], high: vec![2.0, 1.5] };
        spec
    }

    /// The host forward equals the burn module's, to f32 rounding, with and without the mean
    /// squash and for both activations.
    #[test]
    fn host_forward_matches_the_module() {
        let device = Device::flex();
        let obs: Vec<f32> = (0..35).map(|k| 1.7 * (k as f32 * 0.61).sin()).collect();
        for (activation, squash) in
            [(Activation::Tanh, false), (Activation::Tanh, true), (Activation::Relu, false)]
        {
            let config = NetConfig {
                actor_hidden: vec![16, 8],
                critic_hidden: vec![12],
                activation,
                squash_mean: squash,
                log_std_init: -0.3,
                ..NetConfig::default()
            };
            let model =
                ActorCritic::new(&spec(), &config, &device, &mut ChaCha8Rng::seed_from_u64(4));
            let host = HostActorCritic::from_model(&model);
            let x = Tensor::<2>::from_data(TensorData::new(obs.clone(), [7, 5]), &device);
            let mean: Vec<f32> = model.actor.mean(x.clone()).into_data().try_into_vec().unwrap();
            let value: Vec<f32> = model.critic.forward(x).into_data().try_into_vec().unwrap();
            let close = |a: &[f32], b: &[f32]| {
                a.len() == b.len() && a.iter().zip(b).all(|(a, b)| (a - b).abs() < 1e-5)
            };
            assert!(close(&host.means(&obs), &mean), "{activation:?} squash {squash}");
            assert!(close(&host.values(&obs), &value), "{activation:?} squash {squash}");
            assert_eq!(host.log_std(), Some(&[-0.3, -0.3][..]));
            assert_eq!(host.first_non_finite(), None);
        }
    }

    /// A discrete actor's host samples and modes are allowed actions, and their log π is the
    /// module's, under a mask.
    #[test]
    fn host_categorical_head_matches_the_module() {
        let device = Device::flex();
        let mut spec = spec();
        spec.action_space = ActionSpace::multi_discrete(vec![3, 2]);
        let model = ActorCritic::new(
            &spec,
            &NetConfig::default(),
            &device,
            &mut ChaCha8Rng::seed_from_u64(1),
        );
        let mut host = HostActorCritic::from_model(&model);
        let obs: Vec<f32> = (0..20).map(|k| 2.0 * (k as f32 * 0.37).cos()).collect();
        // Component 0 may not take action 1; component 1 may take both.
        let masks: Vec<bool> = (0..20).map(|k| k % 5 != 1).collect();
        let sampled = host.sample(&obs, Some(&masks), &mut ChaCha8Rng::seed_from_u64(2)).unwrap();
        let mode = host.mode(&obs, Some(&masks)).unwrap();
        for (actions, log_probs) in [sampled, mode] {
            assert!(
                actions.chunks(2).all(|a| a[0] != 1.0 && a[0] < 3.0 && a[1] < 2.0),
                "{actions:?}"
            );
            let x = Tensor::<2>::from_data(TensorData::new(obs.clone(), [4, 5]), &device);
            let a = Tensor::<2>::from_data(TensorData::new(actions, [4, 2]), &device);
            let m = Tensor::<2, burn::tensor::Bool>::from_data(
                TensorData::new(masks.clone(), [4, 5]),
                &device,
            );
            let (module_lp, entropy, _) = model.evaluate(x, a, Some(m)).unwrap();
            let module_lp: Vec<f32> = module_lp.into_data().try_into_vec().unwrap();
            assert!(
                log_probs.iter().zip(&module_lp).all(|(a, b)| (a - b).abs() < 1e-5),
                "{log_probs:?} {module_lp:?}"
            );
            assert_eq!(entropy.dims(), [1]);
        }
        assert_eq!(host.log_std(), None);
        assert!(host.sample(&obs, Some(&masks[..5]), &mut ChaCha8Rng::seed_from_u64(2)).is_err());
        let gaussian = ActorCritic::new(
            &super::tests::spec(),
            &NetConfig::default(),
            &device,
            &mut ChaCha8Rng::seed_from_u64(1),
        );
        let gaussian = HostActorCritic::from_model(&gaussian);
        assert!(gaussian.mode(&obs[..10], Some(&[true; 4])).is_err(), "a Gaussian takes no mask");
    }

    /// With gSDE, the host's samples and modes have the module's log π, each row plays its own
    /// exploration matrix, and an update (a new host copy) draws new ones.
    #[test]
    fn host_sde_head_matches_the_module() {
        let device = Device::flex();
        let config = NetConfig {
            actor_hidden: vec![16, 8],
            sde: true,
            log_std_init: -0.7,
            ..NetConfig::default()
        };
        let model = ActorCritic::new(&spec(), &config, &device, &mut ChaCha8Rng::seed_from_u64(5));
        assert_eq!(model.actor.log_std().unwrap().dims(), [8 * 2]);
        let mut host = HostActorCritic::from_model(&model);
        let obs: Vec<f32> = (0..20).map(|k| 1.3 * (k as f32 * 0.71).sin()).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        let sampled = host.sample(&obs, None, &mut rng).unwrap();
        let again = host.sample(&obs, None, &mut rng).unwrap();
        assert_eq!(sampled, again, "the exploration matrices are held within a rollout");
        for (actions, log_probs) in [sampled.clone(), host.mode(&obs, None).unwrap()] {
            let x = Tensor::<2>::from_data(TensorData::new(obs.clone(), [4, 5]), &device);
            let a = Tensor::<2>::from_data(TensorData::new(actions, [4, 2]), &device);
            let (module_lp, _, _) = model.evaluate(x, a, None).unwrap();
            let module_lp: Vec<f32> = module_lp.into_data().try_into_vec().unwrap();
            assert!(
                log_probs.iter().zip(&module_lp).all(|(a, b)| (a - b).abs() < 1e-4),
                "{log_probs:?} {module_lp:?}"
            );
        }
        // A fresh copy (as after an update) draws new matrices from the same RNG state that
        // the old copy, holding its own, ignores.
        let mut refreshed = HostActorCritic::from_model(&model);
        let mut same_rng = rng.clone();
        assert_eq!(host.sample(&obs, None, &mut rng).unwrap(), sampled);
        assert_ne!(refreshed.sample(&obs, None, &mut same_rng).unwrap().0, sampled.0);
    }
}
