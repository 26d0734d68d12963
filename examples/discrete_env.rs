//! Training PPO on a discrete environment defined outside cinder, with MultiDiscrete actions
//! and an action mask, through the public API only.
//!
//! `Dials`: two dials of five positions each must be turned to the targets the observation
//! shows (one-hot, 5 + 5 values); each step pays minus the number of dials off target, and
//! redraws the targets. A dial's position next to a "stuck" one is masked out (the env says so
//! with [`Env::action_mask`]), so the target is never a masked action. Episodes last 10 steps:
//! a policy that always hits both targets scores 0, a uniform one about -16.
//! The example trains briefly and exits with an error unless the policy reaches -1.
//!
//! Run: `cargo run --release --example discrete_env`

use std::process::ExitCode;

use cinder::agents::PPOConfig;
use cinder::config::{AgentConfig, Config};
use cinder::envs::{Action, ActionSpace, Env, EnvError, EnvSpec, Step, VecEnv, parse_snapshot};
use cinder::policy::Policy;
use cinder::train::{TrainOptions, train_with};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const POSITIONS: usize = 5;

/// Two dials with targets, and one stuck position per dial that cannot be chosen.
struct Dials {
    spec: EnvSpec,
    targets: [usize; 2],
    stuck: [usize; 2],
    steps: usize,
    rng: ChaCha8Rng,
}

impl Dials {
    fn new() -> Self {
        Dials {
            spec: EnvSpec {
                id: "Dials".into(),
                obs_dim: 2 * POSITIONS,
                action_space: ActionSpace::multi_discrete(vec![POSITIONS; 2]),
                max_episode_steps: 10,
            },
            targets: [0; 2],
            stuck: [1; 2],
            steps: 0,
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    /// New targets, and a stuck position other than each target.
    fn draw(&mut self) -> Vec<f64> {
        for dial in 0..2 {
            self.targets[dial] = self.rng.random_range(0..POSITIONS);
            let offset = self.rng.random_range(1..POSITIONS);
            self.stuck[dial] = (self.targets[dial] + offset) % POSITIONS;
        }
        self.obs()
    }

    fn obs(&self) -> Vec<f64> {
        let mut obs = vec![0.0; 2 * POSITIONS];
        obs[self.targets[0]] = 1.0;
        obs[POSITIONS + self.targets[1]] = 1.0;
        obs
    }
}

impl Env for Dials {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.steps = 0;
        Ok(self.draw())
    }

    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let action = self.spec.multi_discrete_action(action)?;
        let off = (0..2).filter(|&d| action[d] as usize != self.targets[d]).count();
        self.steps += 1;
        Ok(Step {
            obs: self.draw(),
            reward: -(off as f64),
            terminated: false,
            truncated: self.steps >= self.spec.max_episode_steps,
        })
    }

    // One entry per position of each dial: all but the stuck one allowed.
    fn action_mask(&self) -> Option<Vec<bool>> {
        let dial = |d: usize| (0..POSITIONS).map(move |p| p != self.stuck[d]);
        Some(dial(0).chain(dial(1)).collect())
    }

    fn state(&self) -> Vec<f64> {
        self.targets.iter().chain(&self.stuck).map(|&v| v as f64).collect()
    }

    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        let ok =
            state.len() == 4 && state.iter().all(|&v| (0.0..5.0).contains(&v) && v.fract() == 0.0);
        if !ok {
            return Err(EnvError::BadState(format!(
                "Dials takes 4 positions in 0..5, got {state:?}"
            )));
        }
        self.targets = [state[0] as usize, state[1] as usize];
        self.stuck = [state[2] as usize, state[3] as usize];
        Ok(self.obs())
    }

    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        serde_json::to_value((self.targets, self.stuck, self.steps, &self.rng))
            .map_err(|e| EnvError::BadSnapshot(e.to_string()))
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        (self.targets, self.stuck, self.steps, self.rng) = parse_snapshot(&self.spec.id, snapshot)?;
        Ok(())
    }
}

fn copies(n: usize) -> VecEnv {
    VecEnv::new((0..n).map(|_| Box::new(Dials::new()) as Box<dyn Env>).collect(), 1)
        .expect("Dials copies share one valid spec")
}

fn main() -> ExitCode {
    let agent = AgentConfig::Ppo(PPOConfig {
        n_steps: 64,
        minibatch_size: 64,
        n_epochs: 4,
        lr: 1e-3,
        ..PPOConfig::default()
    });
    let mut config = Config { agent, ..Config::default() };
    config.train.total_steps = 20_000;
    config.eval.every = 5_000;
    config.eval.episodes = 10;

    let run_dir = std::env::temp_dir().join(format!("cinder-discrete-env-{}", std::process::id()));
    let (venv, eval_venv) = (copies(4), copies(config.eval.episodes));
    let mut agent = config.agent.build(venv.spec(), &config.nn, config.train.seed);
    let options = TrainOptions::new(&run_dir);
    let result = train_with(&config, &options, &mut [], agent.as_mut(), venv, eval_venv)
        .map_err(|e| e.to_string())
        .and_then(|summary| {
            // The trained policy, as a deployment loads it, under the env's masks.
            let mut policy = Policy::load_for(&run_dir.join("best"), &Dials::new().spec)
                .map_err(|e| e.to_string())?;
            let eval = policy.evaluate(&mut copies(20), 7).map_err(|e| e.to_string())?;
            Ok((summary, eval.mean()))
        });
    let _ = std::fs::remove_dir_all(&run_dir);
    match result {
        Ok((summary, mean)) => {
            println!(
                "Dials (MultiDiscrete([5 5]), masked), PPO, {} env steps in {:.1} s: best policy's \
                 mean return {mean:.2} over 20 episodes",
                summary.env_steps, summary.wall_s
            );
            if mean >= -1.0 {
                ExitCode::SUCCESS
            } else {
                eprintln!("discrete_env: the policy did not reach -1");
                ExitCode::FAILURE
            }
        }
        Err(e) => {
            eprintln!("discrete_env: {e}");
            ExitCode::FAILURE
        }
    }
}
