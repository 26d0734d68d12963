//! An agent of your own, trained by cinder's loop: a linear Gaussian policy and a linear
//! critic (burn modules of this file, not cinder's networks), learning by the one-step
//! actor-critic update, on a task where a linear policy is optimal: steering a point on a line
//! to 0. Only the public API is used; the example exits with an error unless the evaluation
//! return improved.
//!
//! Run: `cargo run --release --example custom_agent`

use std::path::Path;
use std::process::ExitCode;

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::store::ModuleRecord;
use burn::tensor::{Device, Tensor, TensorData};
use cinder::gae::{Advantages, gae};
use cinder::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// x ← x + 0.2·clip(a, −1, 1); reward −|x|; 32 steps from x ~ U(−1, 1).
struct Line {
    spec: EnvSpec,
    x: f64,
    t: usize,
    rng: ChaCha8Rng,
}

impl Line {
    fn new() -> Self {
        let spec = EnvSpec {
            id: "Line-v0".into(),
            obs_dim: 1,
            action_space: ActionSpace::Box { low: vec![-1.0], high: vec![1.0] },
            max_episode_steps: 32,
        };
        Line { spec, x: 0.0, t: 0, rng: ChaCha8Rng::seed_from_u64(0) }
    }
}

impl Env for Line {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.x = rand::Rng::random_range(&mut self.rng, -1.0..1.0);
        self.t = 0;
        Ok(vec![self.x])
    }

    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let action = self.spec.box_action(action)?;
        self.x += 0.2 * action[0].clamp(-1.0, 1.0);
        self.t += 1;
        let truncated = self.t >= self.spec.max_episode_steps;
        Ok(Step { obs: vec![self.x], reward: -self.x.abs(), terminated: false, truncated })
    }

    fn state(&self) -> Vec<f64> {
        vec![self.x]
    }

    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        self.x = state[0];
        Ok(vec![self.x])
    }
}

/// μ(s) = w·s + b with a learned state-independent log σ, and V(s) = w'·s + b'.
#[derive(Module, Debug)]
struct LinearNets {
    mean: Linear,
    log_std: Param<Tensor<1>>,
    value: Linear,
}

/// One-step actor-critic on [`LinearNets`]: Â = δ = r + γV(s') − V(s), one Adam step per
/// rollout on −mean(log π(a|s)·Â) + mean(δ²).
struct LinearAgent {
    nets: LinearNets,
    optimizer: ModuleOptimizer,
    rng: ChaCha8Rng,
    device: Device,
}

impl LinearAgent {
    const GAMMA: f64 = 0.9;
    const N_STEPS: usize = 16;
    const LR: f64 = 3e-2;

    fn new(seed: u64) -> Self {
        let device = Device::flex().autodiff();
        // Zero weights: a deterministic start (burn's own initialisers draw from its global RNG).
        let zero = || Linear {
            weight: Param::from_data(TensorData::new(vec![0.0f32], [1, 1]), &device),
            bias: Some(Param::from_data(TensorData::new(vec![0.0f32], [1]), &device)),
        };
        let nets = LinearNets {
            mean: zero(),
            log_std: Param::from_data(TensorData::new(vec![-0.5f32], [1]), &device),
            value: zero(),
        };
        let optimizer = AdamConfig::new().init();
        LinearAgent { nets, optimizer, rng: ChaCha8Rng::seed_from_u64(seed), device }
    }

    fn obs_tensor(&self, obs: &[f32]) -> Tensor<2> {
        Tensor::from_data(TensorData::new(obs.to_vec(), [obs.len(), 1]), &self.device)
    }

    fn host(t: Tensor<2>) -> Vec<f32> {
        t.into_data().try_into_vec().expect("f32 tensor")
    }
}

impl Agent for LinearAgent {
    fn name(&self) -> &str {
        "linear-ac"
    }

    fn n_steps(&self) -> usize {
        Self::N_STEPS
    }

    fn gamma(&self) -> f64 {
        Self::GAMMA
    }

    fn act(&mut self, obs: &[f32], _masks: Option<&[bool]>, deterministic: bool) -> PolicyStep {
        // A Box env gives no action masks.
        let nets = self.nets.valid();
        let x = self.obs_tensor(obs).inner();
        let mean = Self::host(nets.mean.forward(x.clone()));
        let values = Self::host(nets.value.forward(x));
        let log_std = nets.log_std.val().into_scalar::<f32>();
        let actions: Vec<f32> = if deterministic {
            mean.clone()
        } else {
            let noise = |rng: &mut ChaCha8Rng| -> f32 { StandardNormal.sample(rng) };
            mean.iter().map(|m| m + log_std.exp() * noise(&mut self.rng)).collect::<Vec<f32>>()
        };
        // log N(a; μ, σ) = −(a − μ)²/(2σ²) − log σ − ½ log 2π
        let log_probs = actions
            .iter()
            .zip(&mean)
            .map(|(a, m)| {
                -(a - m).powi(2) / (2.0 * (2.0 * log_std).exp())
                    - log_std
                    - 0.5 * (2.0 * std::f32::consts::PI).ln()
            })
            .collect();
        PolicyStep { actions, log_probs, values }
    }

    fn values(&mut self, obs: &[f32]) -> Vec<f32> {
        let x = self.obs_tensor(obs).inner();
        Self::host(self.nets.valid().value.forward(x))
    }

    fn learn(&mut self, rollout: &Rollout, _progress: f64) -> Result<UpdateStats, AgentError> {
        // λ = 0: Â_t = δ_t, and the critic's target is r_t + γV(s_{t+1}).
        let Advantages { advantages, returns } = gae(rollout.gae_input(), Self::GAMMA as f32, 0.0);
        let n = rollout.len();
        let obs = self.obs_tensor(&rollout.obs);
        let actions = self.obs_tensor(&rollout.actions).reshape([n]);
        let vector = |v: Vec<f32>| Tensor::<1>::from_data(TensorData::new(v, [n]), &self.device);
        let (adv, target) = (vector(advantages), vector(returns));

        let mean = self.nets.mean.forward(obs.clone()).reshape([n]);
        let log_std = self.nets.log_std.val();
        let std = log_std.clone().exp();
        let z = (actions - mean) / std.clone().expand([n]);
        let log_prob = z.square().mul_scalar(-0.5) - log_std.expand([n]);
        let actor_loss = (log_prob * adv).mean().neg();
        let value = self.nets.value.forward(obs).reshape([n]);
        let critic_loss = (target - value).square().mean();
        let loss = actor_loss.clone() + critic_loss.clone();

        let read = |t: &Tensor<1>| t.clone().into_scalar::<f32>() as f64;
        let (actor, critic) = (read(&actor_loss), read(&critic_loss));
        if !(actor.is_finite() && critic.is_finite()) {
            return Err(AgentError::NonFinite(format!("losses {actor}, {critic}")));
        }
        let grads = GradientsParams::from_grads(loss.backward(), &self.nets);
        self.nets = self.optimizer.step(Self::LR, self.nets.clone(), grads);
        Ok(UpdateStats { values: vec![("actor_loss", actor), ("critic_loss", critic)] })
    }

    fn save(&self, dir: &Path) -> Result<(), AgentError> {
        let fail = |e: &dyn std::fmt::Display| AgentError::Checkpoint(e.to_string());
        self.nets.clone().into_record().save(dir.join("model.bpk")).map_err(|e| fail(&e))?;
        self.optimizer.save(dir.join("optimizer.bpk")).map_err(|e| fail(&e))
    }

    fn load(&mut self, dir: &Path) -> Result<(), AgentError> {
        let fail = |e: &dyn std::fmt::Display| AgentError::Checkpoint(e.to_string());
        let record = ModuleRecord::load(dir.join("model.bpk")).map_err(|e| fail(&e))?;
        self.nets = self.nets.clone().try_load_record(record).map_err(|e| fail(&e))?;
        self.optimizer =
            self.optimizer.clone().load(dir.join("optimizer.bpk")).map_err(|e| fail(&e))?;
        Ok(())
    }
}

fn copies(n: usize) -> VecEnv {
    VecEnv::new((0..n).map(|_| Box::new(Line::new()) as Box<dyn Env>).collect(), 1).unwrap()
}

fn main() -> ExitCode {
    let mut config = Config::default();
    config.env.id = "Line-v0".into();
    config.train.total_steps = 20_000;
    config.train.normalize_reward = false;
    config.eval.every = 5_000;
    config.eval.episodes = 16;

    let run_dir = std::env::temp_dir().join(format!("cinder-custom-agent-{}", std::process::id()));
    let mut agent = LinearAgent::new(1);
    let (venv, eval_venv) = (copies(8), copies(config.eval.episodes));
    let result =
        train_with(&config, &TrainOptions::new(&run_dir), &mut [], &mut agent, venv, eval_venv);
    let evals = RunDir::new(&run_dir).read_eval();
    let _ = std::fs::remove_dir_all(&run_dir);
    let (summary, rows) = match (result, evals) {
        (Ok(summary), Ok(rows)) => (summary, rows),
        (Err(e), _) => {
            eprintln!("custom_agent: {e}");
            return ExitCode::FAILURE;
        }
        (_, Err(e)) => {
            eprintln!("custom_agent: {e}");
            return ExitCode::FAILURE;
        }
    };
    let returns: Vec<f64> = rows.iter().map(|row| row.point.return_mean).collect();
    let (first, last) = (returns[0], *returns.last().expect("at least two evaluations"));
    println!(
        "Line-v0, linear actor-critic, {} env steps in {:.1} s: eval return {first:.2} -> {last:.2}",
        summary.env_steps, summary.wall_s
    );
    if last > first + 2.0 {
        ExitCode::SUCCESS
    } else {
        eprintln!("custom_agent: the return did not improve enough ({first:.2} -> {last:.2})");
        ExitCode::FAILURE
    }
}
