//! A user-defined env trained with PPO through cinder's public API, in a build without MuJoCo.
//!
//! `Line`: a point on a line moved by a bounded push, rewarded for staying near 0. The program
//! fails unless training improves the evaluation return, and unless cinder's registry says that
//! Walker2d-v4 needs the `mujoco` feature.

use std::process::ExitCode;

use cinder::agents::PPOConfig;
use cinder::config::{AgentConfig, Config};
use cinder::envs::{Action, ActionSpace, Env, EnvError, EnvSpec, Step, VecEnv, make_many};
use cinder::run_dir::RunDir;
use cinder::train::{Summary, TrainError, TrainOptions, train_with};

/// How far one step moves the point at full push.
const STEP_SIZE: f64 = 0.2;

/// The point's position `x` in the observation `[x]`, the push in [-1, 1], reward `-|x|`.
struct Line {
    spec: EnvSpec,
    x: f64,
    steps: usize,
    /// splitmix64 state: the initial positions.
    rng: u64,
}

impl Line {
    fn new() -> Self {
        Line {
            spec: EnvSpec {
                id: "Line-v0".into(),
                obs_dim: 1,
                action_space: ActionSpace::Box { low: vec![-1.0], high: vec![1.0] },
                max_episode_steps: 25,
            },
            x: 0.0,
            steps: 0,
            rng: 0,
        }
    }

    /// A uniform draw from [-1, 1) (splitmix64).
    fn uniform(&mut self) -> f64 {
        self.rng = self.rng.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.rng;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

impl Env for Line {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        if let Some(seed) = seed {
            self.rng = seed;
        }
        self.x = self.uniform();
        self.steps = 0;
        Ok(vec![self.x])
    }

    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let action = self.spec.box_action(action)?;
        self.x += STEP_SIZE * action[0].clamp(-1.0, 1.0);
        self.steps += 1;
        Ok(Step {
            obs: vec![self.x],
            reward: -self.x.abs(),
            terminated: false,
            truncated: self.steps >= self.spec.max_episode_steps,
        })
    }

    fn state(&self) -> Vec<f64> {
        vec![self.x]
    }

    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        match state {
            [x] if x.is_finite() => {
                self.x = *x;
                Ok(vec![self.x])
            }
            _ => Err(EnvError::BadState(format!("Line-v0 takes one finite value, got {state:?}"))),
        }
    }
}

fn copies(n: usize) -> Result<VecEnv, EnvError> {
    VecEnv::new((0..n).map(|_| Box::new(Line::new()) as Box<dyn Env>).collect(), 1)
}

/// The one call into cinder's training API.
fn train(config: &Config, options: &TrainOptions) -> Result<Summary, TrainError> {
    let (venv, eval_venv) = (copies(4)?, copies(config.eval.episodes)?);
    let mut agent = config.agent.build(venv.spec(), &config.nn, config.train.seed);
    train_with(config, options, &mut [], agent.as_mut(), venv, eval_venv)
}

fn main() -> ExitCode {
    match make_many("Walker2d-v4", 1) {
        Err(EnvError::FeatureDisabled { feature: "mujoco", .. }) => {}
        Err(e) => return fail(&format!("Walker2d-v4 without the mujoco feature: {e}")),
        Ok(_) => return fail("Walker2d-v4 was built without the mujoco feature"),
    }

    let agent = AgentConfig::Ppo(PPOConfig {
        n_steps: 128,
        minibatch_size: 64,
        gamma: 0.95,
        lr: 1e-3,
        ..PPOConfig::default()
    });
    let mut config = Config { agent, ..Config::default() };
    config.train.total_steps = 20_000;
    config.eval.every = 10_000;
    config.eval.episodes = 10;

    let run_dir = std::env::temp_dir().join(format!("cinder-downstream-{}", std::process::id()));
    let result = train(&config, &TrainOptions::new(&run_dir));
    // The first evaluation, at step 0, is of the untrained policy (read back as cinder wrote it).
    let evals = RunDir::new(&run_dir).read_eval();
    let _ = std::fs::remove_dir_all(&run_dir);
    let summary = match result {
        Ok(summary) => summary,
        Err(e) => return fail(&format!("training: {e}")),
    };
    let evals = match evals {
        Ok(evals) => evals,
        Err(e) => return fail(&format!("reading the run's evaluations: {e}")),
    };
    let untrained = evals.first().map(|row| row.point.return_mean);
    let (Some(first), Some(last)) = (untrained, summary.final_eval.map(|e| e.return_mean)) else {
        return fail("no evaluation at step 0 and at the end");
    };
    println!(
        "Line-v0, PPO, {} env steps in {:.1} s: eval return {first:.2} -> {last:.2}",
        summary.env_steps, summary.wall_s
    );
    if last > first + 3.0 {
        ExitCode::SUCCESS
    } else {
        fail(&format!("the eval return did not improve enough ({first:.2} -> {last:.2})"))
    }
}

fn fail(why: &str) -> ExitCode {
    eprintln!("cinder_downstream_custom_env: {why}");
    ExitCode::FAILURE
}
