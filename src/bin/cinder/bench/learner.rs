//! What the learner costs on a Box and a Discrete env's sizes: Walker2d-v4 (17 → 6, a Gaussian
//! policy) and CartPole-v1 (4 → Discrete(2), a categorical one), 64-64 tanh actor and critic:
//! policy inference for a batch of observations, and one PPO minibatch update (forward, loss,
//! backward, global-norm clipping, Adam) at the PPO paper's minibatch of 64.

use std::fmt;
use std::time::Instant;

use cinder::Rollout;
use cinder::agents::{Agent, AgentSeeds, PPOAgent, PPOConfig};
use cinder::envs::{EnvError, EnvSpec, make_many};
use cinder::nn::NetConfig;

/// The envs whose sizes are timed.
const BENCHED: [&str; 2] = ["Walker2d-v4", "CartPole-v1"];

/// What [`learner_bench`] measured, per env (fastest of several rounds, µs).
#[derive(Debug, Clone, PartialEq)]
pub struct LearnerBenchReport {
    /// One entry per benched env.
    pub envs: Vec<EnvLearnerBench>,
}

/// The learner's costs at one env's sizes.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvLearnerBench {
    /// The env's id, sizes and action space, as printed.
    pub env: String,
    /// `(batch, µs)` of one inference (`Agent::act`, sampling included).
    pub inference_us: Vec<(usize, f64)>,
    /// One minibatch-64 update, µs (from a 10-epoch pass over a 2048-step rollout).
    pub minibatch_update_us: f64,
}

impl fmt::Display for LearnerBenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for bench in &self.envs {
            writeln!(f, "PPO learner, {} (64-64 tanh)", bench.env)?;
            for (batch, us) in &bench.inference_us {
                writeln!(f, "  inference, batch {batch:5}   {us:10.1} µs")?;
            }
            writeln!(f, "  minibatch-64 update     {:10.1} µs", bench.minibatch_update_us)?;
        }
        Ok(())
    }
}

/// A rollout of `n` transitions with smooth, non-degenerate made-up values.
fn synthetic_rollout(n: usize, spec: &EnvSpec) -> Rollout {
    let wave = |k: usize, f: f32| (k as f32 * f).sin();
    Rollout {
        n_steps: n,
        n_envs: 1,
        obs_dim: spec.obs_dim,
        act_dim: spec.act_dim(),
        mask_dim: 0,
        obs: (0..n * spec.obs_dim).map(|k| wave(k, 0.37)).collect(),
        actions: (0..n * spec.act_dim()).map(|k| action(k, spec)).collect(),
        masks: Vec::new(),
        log_probs: (0..n).map(|k| -5.0 + 0.1 * wave(k, 0.7)).collect(),
        values: (0..n).map(|k| wave(k, 0.05)).collect(),
        rewards: (0..n).map(|k| 1.0 + 0.5 * wave(k, 0.3)).collect(),
        terminated: (0..n).map(|k| k % 500 == 499).collect(),
        truncated: vec![false; n],
        final_values: vec![0.0; n],
        last_values: vec![0.5],
        final_obs: Vec::new(),
        last_obs: (0..spec.obs_dim).map(|k| wave(k, 0.11)).collect(),
    }
}

/// Action value `k` of a synthetic rollout: a smooth wave for a Box, an index cycling through
/// each component's actions for a discrete space.
fn action(k: usize, spec: &EnvSpec) -> f32 {
    match spec.action_space.nvec() {
        None => (k as f32 * 0.11).sin(),
        Some(nvec) => ((k * 7 + k / 5) % nvec[k % nvec.len()]) as f32,
    }
}

/// Times inference at a few batch sizes and the PPO minibatch update at each benched env's
/// sizes; `rounds` repetitions each, fastest reported.
pub fn learner_bench(rounds: usize) -> Result<LearnerBenchReport, EnvError> {
    let envs = BENCHED.iter().map(|id| bench_env(id, rounds)).collect::<Result<_, _>>()?;
    Ok(LearnerBenchReport { envs })
}

fn bench_env(id: &str, rounds: usize) -> Result<EnvLearnerBench, EnvError> {
    let spec = make_many(id, 1)?[0].spec().clone();
    let config =
        PPOConfig { n_steps: 2048, n_epochs: 1, minibatch_size: 64, ..PPOConfig::default() };
    let mut agent = PPOAgent::new(
        &spec,
        config,
        &NetConfig::default(),
        AgentSeeds { init: 1, policy: 2, shuffle: 3 },
    );
    let rounds = rounds.max(1);

    let mut inference_us = Vec::new();
    for batch in [1usize, 8, 2048] {
        let obs: Vec<f32> = (0..batch * spec.obs_dim).map(|k| (k as f32 * 0.1).cos()).collect();
        let reps = (4096 / batch).max(4);
        let mut best = f64::INFINITY;
        for _ in 0..rounds {
            let t = Instant::now();
            for _ in 0..reps {
                std::hint::black_box(agent.act(&obs, None, false));
            }
            best = best.min(t.elapsed().as_secs_f64() / reps as f64);
        }
        inference_us.push((batch, best * 1e6));
    }

    let rollout = synthetic_rollout(2048, &spec);
    let minibatches = 2048 / 64;
    let mut best = f64::INFINITY;
    for _ in 0..rounds {
        let t = Instant::now();
        agent.learn(&rollout, 0.0).expect("finite synthetic data");
        best = best.min(t.elapsed().as_secs_f64() / minibatches as f64);
    }
    let env = format!("{id} sizes ({} → {})", spec.obs_dim, spec.action_space);
    Ok(EnvLearnerBench { env, inference_us, minibatch_update_us: best * 1e6 })
}
