//! Training PPO on an environment defined outside cinder, through the public API only.
//!
//! `PointMass`: a point on the plane pushed by a bounded force towards the origin. Reward is
//! the negative distance to the origin minus a small control cost; episodes last 50 steps.
//! The example trains briefly and exits with an error unless the evaluation return improved.
//!
//! Run: `cargo run --release --example custom_env`

use std::process::ExitCode;

use cinder::agents::PPOConfig;
use cinder::config::{AgentConfig, Config};
use cinder::envs::{Action, ActionSpace, Env, EnvError, EnvSpec, Step, VecEnv, parse_snapshot};
use cinder::run_dir::RunDir;
use cinder::train::{TrainOptions, train_with};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const DT: f64 = 0.1;

/// A unit point mass with position and velocity in 2D; the action is a force in [-1, 1]².
struct PointMass {
    spec: EnvSpec,
    state: [f64; 4], // x, y, vx, vy
    steps: usize,
    rng: ChaCha8Rng,
}

impl PointMass {
    fn new() -> Self {
        PointMass {
            spec: EnvSpec {
                id: "PointMass".into(),
                obs_dim: 4,
                action_space: ActionSpace::Box { low: vec![-1.0; 2], high: vec![1.0; 2] },
                max_episode_steps: 50,
            },
            state: [0.0; 4],
            steps: 0,
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }
}

impl Env for PointMass {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.state = [self.rng.random_range(-1.0..1.0), self.rng.random_range(-1.0..1.0), 0.0, 0.0];
        self.steps = 0;
        Ok(self.state.to_vec())
    }

    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let action = self.spec.box_action(action)?;
        let [x, y, vx, vy] = self.state;
        let (fx, fy) = (action[0].clamp(-1.0, 1.0), action[1].clamp(-1.0, 1.0));
        // Semi-implicit Euler with a little damping.
        let (vx, vy) = (0.95 * vx + fx * DT, 0.95 * vy + fy * DT);
        self.state = [x + vx * DT, y + vy * DT, vx, vy];
        self.steps += 1;
        let distance = (self.state[0].powi(2) + self.state[1].powi(2)).sqrt();
        Ok(Step {
            obs: self.state.to_vec(),
            reward: -distance - 0.01 * (fx * fx + fy * fy),
            terminated: false,
            truncated: self.steps >= self.spec.max_episode_steps,
        })
    }

    fn state(&self) -> Vec<f64> {
        self.state.to_vec()
    }

    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        self.state =
            state.try_into().map_err(|_| EnvError::BadState("PointMass takes 4 values".into()))?;
        Ok(self.state.to_vec())
    }

    // Optional: resuming a run (`TrainOptions::resume`) needs the whole state, RNG included.
    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        serde_json::to_value((self.state, self.steps, &self.rng))
            .map_err(|e| EnvError::BadSnapshot(e.to_string()))
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        (self.state, self.steps, self.rng) = parse_snapshot(&self.spec.id, snapshot)?;
        Ok(())
    }
}

fn copies(n: usize) -> VecEnv {
    VecEnv::new((0..n).map(|_| Box::new(PointMass::new()) as Box<dyn Env>).collect(), 1)
        .expect("PointMass copies share one valid spec")
}

fn main() -> ExitCode {
    let agent = AgentConfig::Ppo(PPOConfig {
        n_steps: 128,
        minibatch_size: 64,
        gamma: 0.95,
        lr: 1e-3,
        ..PPOConfig::default()
    });
    let mut config = Config { agent, ..Config::default() };
    config.train.total_steps = 30_000;
    config.eval.every = 10_000;
    config.eval.episodes = 10;

    let run_dir = std::env::temp_dir().join(format!("cinder-custom-env-{}", std::process::id()));
    let options = TrainOptions::new(&run_dir);
    let (venv, eval_venv) = (copies(4), copies(config.eval.episodes));
    let mut agent = config.agent.build(venv.spec(), &config.nn, config.train.seed);
    let summary = match train_with(&config, &options, &mut [], agent.as_mut(), venv, eval_venv) {
        Ok(summary) => summary,
        Err(e) => {
            eprintln!("custom_env: {e}");
            return ExitCode::FAILURE;
        }
    };
    let evals = RunDir::new(&run_dir).read_eval();
    let _ = std::fs::remove_dir_all(&run_dir);
    let returns: Vec<f64> = match evals {
        Ok(rows) => rows.iter().map(|row| row.point.return_mean).collect(),
        Err(e) => {
            eprintln!("custom_env: {e}");
            return ExitCode::FAILURE;
        }
    };
    let (first, last) = (returns[0], *returns.last().expect("at least two evaluations"));
    println!(
        "PointMass, PPO, {} env steps in {:.1} s: eval return {first:.2} -> {last:.2}",
        summary.env_steps, summary.wall_s
    );
    if last > first + 5.0 {
        ExitCode::SUCCESS
    } else {
        eprintln!("custom_env: the return did not improve enough ({first:.2} -> {last:.2})");
        ExitCode::FAILURE
    }
}
