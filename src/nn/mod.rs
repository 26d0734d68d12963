//! Networks: the MLP, parameter init, the policy distributions (policy heads), and the actor and
//! critic modules.
//!
//! ### Policy heads
//!
//! - [`DiagGaussian`] for Box actions:
//!   log π(a|s) = Σ_d [ −(a_d − μ_d)² / (2σ_d²) − log σ_d − ½ log 2π ], H = Σ_d [ ½ + ½ log 2π + log σ_d ].
//! - [`StateDependentGaussian`] for Box actions with `sde = true` (gSDE): a = μ(s) + z(s)ᵀE
//!   with E_jd ~ N(0, σ_jd²) held over several steps, z(s) the last hidden features; a Gaussian
//!   of variance v_d(s) = Σ_j z_j² σ_jd² + ε, whose log π and H are the diagonal Gaussian's with
//!   σ_d² replaced by v_d(s).
//! - [`Categorical`] for Discrete(n), from logits z: log π(a|s) = z_a − log Σ_b exp z_b (a
//!   log-softmax), H = −Σ_a p_a log p_a with p = softmax(z).
//! - [`MultiCategorical`] for MultiDiscrete(nvec), independent categoricals over consecutive
//!   slices of the logits: log π(a|s) = Σ_i log π_i(a_i|s), H = Σ_i H_i.
//!
//! The actor's head follows the env's action space: [`DiagGaussian`] (or, with `sde`,
//! [`StateDependentGaussian`]) for Box, a [`MultiCategorical`] (one component for Discrete)
//! otherwise ([`ActionDistribution`]).
//!
//! Both categoricals take an optional action mask (`false` = not allowed): masked logits become
//! [`MASKED_LOGIT`] before the softmax, so masked actions have probability 0, are never the
//! mode, add 0 to the entropy and have log-probability −∞; a row allowing nothing is
//! [`CategoricalError::NothingAllowed`].
//!
//! Every tensor here lives on a burn [`Device`](burn::tensor::Device); training uses the flex
//! CPU backend under autodiff. Rollouts and evaluation act with a host copy of the parameters
//! ([`HostActorCritic`]).

mod actor_critic;
mod categorical;
mod gaussian;
mod host;
mod init;
mod mlp;
mod multi_categorical;
mod sde;
mod tanh;

pub use actor_critic::{ActionDistribution, Actor, ActorCritic, Critic};
pub use categorical::{Categorical, CategoricalError, MASKED_LOGIT};
pub use gaussian::DiagGaussian;
pub use host::HostActorCritic;
pub use init::{Init, orthogonal};
pub use mlp::{Activation, DenseLayer, Mlp, MlpConfig};
pub use multi_categorical::MultiCategorical;
pub use sde::{HostSde, SDE_EPSILON, StateDependentGaussian};
pub use tanh::{tanh, tanh_f32};

use serde::{Deserialize, Serialize};

use crate::checks::Checks;

/// `[nn]`: the actor and critic networks (separate, no shared trunk).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct NetConfig {
    /// Hidden layer widths of the actor's network (the Gaussian's mean, or the logits).
    pub actor_hidden: Vec<usize>,
    /// Hidden layer widths of the critic.
    pub critic_hidden: Vec<usize>,
    /// Hidden activation: "tanh" (default, as in the PPO paper) or "relu".
    pub activation: Activation,
    /// Weight init: "orthogonal" (gains √2 hidden, 0.01 policy head, 1.0 value head; the
    /// OpenAI Baselines / CleanRL practice) or "default" (U(±1/√fan_in), as burn and PyTorch).
    pub init: Init,
    /// Initial log standard deviation of the Gaussian policy (learned; with `sde`, of every
    /// entry of gSDE's σ matrix); Box actions only.
    pub log_std_init: f64,
    /// Bound the policy mean to the action box with a tanh (samples stay unclipped Gaussian);
    /// Box actions only.
    pub squash_mean: bool,
    /// Generalised state-dependent exploration (gSDE, Raffin et al. 2021): the noise is
    /// z(s)ᵀE, a learned σ matrix [last actor hidden width × act_dim] scaling an exploration
    /// matrix E held over several steps, instead of independent noise at every step; Box
    /// actions only.
    pub sde: bool,
    /// With `sde`: draw E every this many steps, or -1 for once per rollout (the default, as in
    /// Stable-Baselines3).
    pub sde_sample_freq: i64,
}

impl Default for NetConfig {
    fn default() -> Self {
        NetConfig {
            actor_hidden: vec![64, 64],
            critic_hidden: vec![64, 64],
            activation: Activation::Tanh,
            init: Init::Orthogonal,
            log_std_init: 0.0,
            squash_mean: false,
            sde: false,
            sde_sample_freq: -1,
        }
    }
}

impl NetConfig {
    /// Range checks for `[nn]`.
    pub fn validate(&self, checks: &mut Checks<'_>) {
        let widths_ok = |w: &[usize]| !w.is_empty() && w.iter().all(|&n| n >= 1);
        checks.check(
            widths_ok(&self.actor_hidden),
            "actor_hidden",
            &self.actor_hidden,
            "a non-empty list of widths >= 1",
        );
        checks.check(
            widths_ok(&self.critic_hidden),
            "critic_hidden",
            &self.critic_hidden,
            "a non-empty list of widths >= 1",
        );
        checks.check(
            self.log_std_init.is_finite() && (-20.0..=2.0).contains(&self.log_std_init),
            "log_std_init",
            self.log_std_init,
            "[-20, 2]",
        );
        checks.check(
            self.sde_sample_freq == -1 || self.sde_sample_freq >= 1,
            "sde_sample_freq",
            self.sde_sample_freq,
            "-1 (once per rollout) or >= 1 (steps)",
        );
    }

    /// With `sde`, how often gSDE draws its exploration matrix: every `Some(k)` steps, or
    /// `None` for once per rollout.
    pub fn sde_sample_freq(&self) -> Option<usize> {
        usize::try_from(self.sde_sample_freq).ok()
    }
}
