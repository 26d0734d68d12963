//! What both built-in agents share: the actor-critic networks on the autodiff device, the
//! inference copy, the optimiser with torch-style global gradient clipping, the sampling RNG,
//! saving, and the small helpers of their losses. A user's own agent may build on it too.

use std::fmt;
use std::path::Path;

use burn::module::Module;
use burn::optim::GradientsParams;
use burn::store::ModuleRecord;
use burn::tensor::{Bool, Device, Tensor, TensorData};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::{AgentError, CorePolicy, PolicyStep};
use crate::checks::Checks;
use crate::envs::EnvSpec;
use crate::nn::{ActorCritic, CategoricalError, HostActorCritic, NetConfig};
use crate::optim::FusedOptimizer;
pub use crate::optim::OptimizerKind;

/// Optimiser settings shared by both algorithms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimizerSettings {
    /// Which optimiser.
    pub kind: OptimizerKind,
    /// ε added to the denominator (1e-5 in OpenAI Baselines and CleanRL, not PyTorch's 1e-8).
    pub eps: f64,
    /// Clip gradients to this global L2 norm over all parameters (None: no clipping).
    pub max_grad_norm: Option<f64>,
}

/// The actor-critic networks on an autodiff device, their optimiser, and the policy RNG.
pub struct AgentCore {
    model: ActorCritic,
    /// A host copy for rollouts and evaluation, refreshed after each update.
    inference: HostActorCritic,
    optimizer: FusedOptimizer,
    max_grad_norm: Option<f64>,
    rng: ChaCha8Rng,
    obs_dim: usize,
    act_dim: usize,
    device: Device,
}

/// The autodiff device training runs on: flex (or ndarray, with the `ndarray` feature).
pub fn training_device() -> Device {
    #[cfg(feature = "ndarray")]
    let device = Device::ndarray();
    #[cfg(not(feature = "ndarray"))]
    let device = Device::flex();
    device.autodiff()
}

impl AgentCore {
    /// Networks for an env of `spec` initialised from `init_seed`, sampling from
    /// `policy_seed`.
    pub fn new(
        spec: &EnvSpec,
        net: &NetConfig,
        settings: OptimizerSettings,
        init_seed: u64,
        policy_seed: u64,
    ) -> Self {
        let device = training_device();
        let mut init_rng = ChaCha8Rng::seed_from_u64(init_seed);
        let model = ActorCritic::new(spec, net, &device, &mut init_rng);
        let inference = HostActorCritic::from_model(&model);
        AgentCore {
            model,
            inference,
            optimizer: FusedOptimizer::new(settings.kind, settings.eps),
            max_grad_norm: settings.max_grad_norm,
            rng: ChaCha8Rng::seed_from_u64(policy_seed),
            obs_dim: spec.obs_dim,
            act_dim: spec.act_dim(),
            device,
        }
    }

    /// The networks being trained (on the autodiff device).
    pub fn model(&self) -> &ActorCritic {
        &self.model
    }

    /// The autodiff device.
    pub fn device(&self) -> &Device {
        &self.device
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Acts on policy observations `[n, obs_dim]` under `masks` (discrete spaces): samples
    /// from π, or plays its mode (the Gaussian's mean, the most likely allowed actions) if
    /// `deterministic`.
    ///
    /// # Panics
    /// If `masks` does not fit (wrong size, a component with nothing allowed, a mask for a
    /// Gaussian policy): [`Agent::act`](super::Agent::act) takes masks `VecEnv` checked.
    pub fn act(&mut self, obs: &[f32], masks: Option<&[bool]>, deterministic: bool) -> PolicyStep {
        let values = self.inference.values(obs);
        let acted = if deterministic {
            self.inference.mode(obs, masks)
        } else {
            self.inference.sample(obs, masks, &mut self.rng)
        };
        let (actions, log_probs) = checked(acted);
        debug_assert_eq!(actions.len(), values.len() * self.act_dim);
        PolicyStep { actions, log_probs, values }
    }

    /// V(s) of policy observations `[n, obs_dim]`.
    pub fn values(&self, obs: &[f32]) -> Vec<f32> {
        self.inference.values(obs)
    }

    /// The deterministic policy as it is now, for evaluation on another thread.
    pub fn policy_snapshot(&self) -> CorePolicy {
        CorePolicy::new(self.inference.clone())
    }

    /// Builds `[rows, width]` tensors on the training device from host rows.
    pub fn tensor2(&self, data: Vec<f32>, width: usize) -> Tensor<2> {
        let rows = data.len() / width;
        Tensor::from_data(TensorData::new(data, [rows, width]), &self.device)
    }

    /// Builds a `[n]` tensor on the training device.
    pub fn tensor1(&self, data: Vec<f32>) -> Tensor<1> {
        let n = data.len();
        Tensor::from_data(TensorData::new(data, [n]), &self.device)
    }

    /// log π(a|s) `[batch]`, the entropy term `[1]` and V(s) `[batch]` of rows of a rollout
    /// (observations `[batch, obs_dim]`, actions `[batch, act_dim]` and, for an env that gives
    /// masks, their masks `[batch, Σ nvec]`), with autodiff.
    pub fn evaluate(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
        masks: Option<Vec<bool>>,
    ) -> Result<(Tensor<1>, Tensor<1>, Tensor<1>), AgentError> {
        let masks = masks.map(|m| {
            let rows = obs.dims()[0];
            let width = m.len() / rows.max(1);
            Tensor::<2, Bool>::from_data(TensorData::new(m, [rows, width]), &self.device)
        });
        self.model.evaluate(obs, actions, masks).map_err(|e| AgentError::Masks(e.to_string()))
    }

    /// Backpropagates `loss`, clips the gradient to the global norm, and takes one optimiser
    /// step at learning rate `lr`. Returns the gradient norm before clipping.
    pub fn step(&mut self, loss: Tensor<1>, lr: f64) -> Result<f64, AgentError> {
        let grads = GradientsParams::from_grads(loss.backward(), &self.model);
        let (model, report) = self
            .optimizer
            .step(&self.model, grads, lr, self.max_grad_norm)
            .map_err(|norm| AgentError::NonFinite(format!("gradient norm is {norm}")))?;
        self.model = model;
        Ok(report.grad_norm)
    }

    /// Refreshes the inference copy after the updates of one rollout, checking that every
    /// parameter is still finite.
    pub fn sync_inference(&mut self) -> Result<(), AgentError> {
        self.inference = HostActorCritic::from_model(&self.model);
        match self.inference.first_non_finite() {
            Some(what) => Err(AgentError::NonFinite(what)),
            None => Ok(()),
        }
    }

    /// Writes weights (`model.bpk`), optimiser state (`optimizer.json`) and the sampling RNG
    /// (`rng.json`) into `dir`.
    pub fn save(&self, dir: &Path) -> Result<(), AgentError> {
        let io = |what: &str, e: &dyn fmt::Display| {
            AgentError::Checkpoint(format!("writing {what} in {}: {e}", dir.display()))
        };
        self.model
            .clone()
            .into_record()
            .save(dir.join("model.bpk"))
            .map_err(|e| io("model.bpk", &e))?;
        save_json(dir, OPTIMIZER_FILE, &self.optimizer)?;
        save_json(dir, "rng.json", &self.rng)
    }

    /// Restores what [`AgentCore::save`] wrote.
    pub fn load(&mut self, dir: &Path) -> Result<(), AgentError> {
        let bad = |what: &str, e: &dyn fmt::Display| {
            AgentError::Checkpoint(format!("{}: {what}: {e}", dir.display()))
        };
        self.model = load_model(self.model.clone(), dir)?;
        if dir.join(OPTIMIZER_FILE).exists() || !dir.join(FORMAT_1_OPTIMIZER_FILE).exists() {
            let optimizer: FusedOptimizer = load_json(dir, OPTIMIZER_FILE)?;
            if !optimizer.fits(&self.optimizer) {
                return Err(bad(
                    OPTIMIZER_FILE,
                    &"written by another optimiser (Adam or RMSprop, ε)",
                ));
            }
            self.optimizer = optimizer;
        } else {
            // A format-1 checkpoint: burn-optim's state, which this optimiser cannot read. Its
            // weights still act, evaluate and export; the trainer refuses to resume from it.
            tracing::warn!(
                "{}: optimiser state of an older cinder ({FORMAT_1_OPTIMIZER_FILE}) not loaded; \
                 the optimiser starts afresh",
                dir.display()
            );
        }
        self.rng = load_json(dir, "rng.json")?;
        self.sync_inference()
    }
}

/// The actor-critic networks (without optimiser) a checkpoint in `dir` holds, for an env of
/// `spec` with the networks `net` describes.
pub fn load_networks(
    dir: &Path,
    spec: &EnvSpec,
    net: &NetConfig,
) -> Result<ActorCritic, AgentError> {
    let device = training_device();
    // The weights drawn here are all replaced by the checkpoint's.
    let model = ActorCritic::new(spec, net, &device, &mut ChaCha8Rng::seed_from_u64(0));
    Ok(load_model(model, dir)?.valid())
}

/// `model` with the weights of `dir/model.bpk`.
fn load_model(model: ActorCritic, dir: &Path) -> Result<ActorCritic, AgentError> {
    let bad = |what: &str, e: &dyn fmt::Display| {
        AgentError::Checkpoint(format!("{}: {what}: {e}", dir.display()))
    };
    let record = ModuleRecord::load(dir.join("model.bpk")).map_err(|e| bad("model.bpk", &e))?;
    model
        .try_load_record(record)
        .map_err(|e| bad("model.bpk does not fit this network (architecture differs)", &e))
}

/// The actions of a host sample or mode, whose masks `VecEnv` checked.
pub(super) fn checked<T>(acted: Result<T, CategoricalError>) -> T {
    acted.unwrap_or_else(|e| panic!("{e}: an agent acts under masks VecEnv checked"))
}

/// The file of a checkpoint holding the optimiser state.
pub const OPTIMIZER_FILE: &str = "optimizer.json";
/// Where checkpoint format 1 held burn-optim's optimiser state.
const FORMAT_1_OPTIMIZER_FILE: &str = "optimizer.bpk";

/// Checks shared by both algorithms' configs.
pub(super) fn check_common(
    checks: &mut Checks<'_>,
    gamma: f64,
    lr: f64,
    n_steps: usize,
    vf_coef: f64,
    ent_coef: f64,
    max_grad_norm: Option<f64>,
) {
    checks.check(gamma > 0.0 && gamma <= 1.0, "gamma", gamma, "(0, 1]");
    checks.check(lr > 0.0 && lr.is_finite(), "lr", lr, "> 0");
    checks.check(n_steps >= 1, "n_steps", n_steps, ">= 1");
    checks.check(vf_coef >= 0.0 && vf_coef.is_finite(), "vf_coef", vf_coef, ">= 0");
    checks.check(ent_coef.is_finite(), "ent_coef", ent_coef, "a finite number");
    if let Some(m) = max_grad_norm {
        checks.check(m > 0.0, "max_grad_norm", m, "> 0");
    }
}

/// Checks `anneal_lr_to`, the annealed learning rate's end as a fraction of `lr`.
pub(super) fn check_lr_schedule(checks: &mut Checks<'_>, anneal_to: f64) {
    checks.check((0.0..=1.0).contains(&anneal_to), "anneal_lr_to", anneal_to, "[0, 1]");
}

/// The learning rate at `progress` ∈ [0, 1] of the run: constant, or annealed linearly from
/// `lr` to `anneal_to`·`lr`.
pub(super) fn scheduled_lr(lr: f64, anneal: bool, anneal_to: f64, progress: f64) -> f64 {
    if anneal { lr * (1.0 - progress * (1.0 - anneal_to)).max(0.0) } else { lr }
}

/// Reads the three losses to the host, failing if any is not finite.
pub(super) fn loss_stats(
    actor_loss: &Tensor<1>,
    critic_loss: &Tensor<1>,
    entropy: &Tensor<1>,
) -> Result<Vec<(&'static str, f64)>, AgentError> {
    let read = |t: &Tensor<1>| t.clone().into_scalar::<f32>() as f64;
    let values = vec![
        ("actor_loss", read(actor_loss)),
        ("critic_loss", read(critic_loss)),
        ("entropy", read(entropy)),
    ];
    match values.iter().find(|(_, v)| !v.is_finite()) {
        Some((name, v)) => Err(AgentError::NonFinite(format!("{name} is {v}"))),
        None => Ok(values),
    }
}

/// (x − mean) / (std + 1e-8) in place (std with Bessel's correction, as torch.std).
pub(super) fn standardize(x: &mut [f32]) {
    let n = x.len() as f64;
    let mean = x.iter().map(|&v| v as f64).sum::<f64>() / n;
    let var = x.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    let std = var.sqrt();
    for v in x.iter_mut() {
        *v = ((*v as f64 - mean) / (std + 1e-8)) as f32;
    }
}

/// Writes `value` as `dir/file` (JSON): for agent state outside burn's records, e.g. RNGs.
pub(super) fn save_json(dir: &Path, file: &str, value: &impl Serialize) -> Result<(), AgentError> {
    let path = dir.join(file);
    let text = serde_json::to_string(value).expect("agent state serialises");
    std::fs::write(&path, text)
        .map_err(|e| AgentError::Checkpoint(format!("writing {}: {e}", path.display())))
}

/// Reads what [`save_json`] wrote.
pub(super) fn load_json<T: serde::de::DeserializeOwned>(
    dir: &Path,
    file: &str,
) -> Result<T, AgentError> {
    let path = dir.join(file);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| AgentError::Checkpoint(format!("{}: {e}", path.display())))?;
    serde_json::from_str(&text)
        .map_err(|e| AgentError::Checkpoint(format!("{}: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::scheduled_lr;

    #[test]
    fn the_learning_rate_anneals_linearly_to_its_end_fraction() {
        let lr = 3e-4;
        for (progress, to_zero, to_two_thirds) in
            [(0.0, 3e-4, 3e-4), (0.5, 1.5e-4, 2.5e-4), (1.0, 0.0, 2e-4)]
        {
            assert!((scheduled_lr(lr, true, 0.0, progress) - to_zero).abs() < 1e-15);
            let got = scheduled_lr(lr, true, 2.0 / 3.0, progress);
            assert!((got - to_two_thirds).abs() < 1e-15, "at {progress}: {got}");
            assert_eq!(scheduled_lr(lr, false, 2.0 / 3.0, progress), lr);
        }
        // To zero, the schedule is the one of before the end fraction, bit for bit.
        for k in 0..=1000 {
            let progress = k as f64 / 1000.0 * 1.1;
            let before = lr * (1.0 - progress).max(0.0);
            assert_eq!(scheduled_lr(lr, true, 0.0, progress).to_bits(), before.to_bits());
        }
    }
}
