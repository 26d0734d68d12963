//! Both algorithms on a MultiDiscrete space: `MultiCue`, whose observation is a cue, one-hot of
//! 0, 1 or 2, and whose action is two components of three choices; each component pays 1 when
//! it names its cue-given choice (the cue, and the cue plus one, mod 3). Ten steps an episode:
//! 20 is every step's reward, a uniform policy scores about 6.7.

use cinder::agents::{A2CConfig, AgentConfig, PPOConfig};
use cinder::config::Config;
use cinder::envs::{Action, ActionSpace, Env, EnvError, EnvSpec, Step, VecEnv, parse_snapshot};
use cinder::train::{TrainOptions, train_with};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

struct MultiCue {
    spec: EnvSpec,
    cue: usize,
    t: usize,
    rng: ChaCha8Rng,
}

impl MultiCue {
    fn new() -> Self {
        let spec = EnvSpec {
            id: "MultiCue-v0".into(),
            obs_dim: 3,
            action_space: ActionSpace::multi_discrete(vec![3, 3]),
            max_episode_steps: 10,
        };
        MultiCue { spec, cue: 0, t: 0, rng: ChaCha8Rng::seed_from_u64(0) }
    }

    fn draw(&mut self) -> Vec<f64> {
        self.cue = self.rng.random_range(0..3);
        (0..3).map(|k| if k == self.cue { 1.0 } else { 0.0 }).collect()
    }
}

impl Env for MultiCue {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.t = 0;
        Ok(self.draw())
    }

    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let a = self.spec.multi_discrete_action(action)?;
        let hits = (a[0] as usize == self.cue) as u8 + (a[1] as usize == (self.cue + 1) % 3) as u8;
        self.t += 1;
        let truncated = self.t >= self.spec.max_episode_steps;
        Ok(Step { obs: self.draw(), reward: hits as f64, terminated: false, truncated })
    }

    fn state(&self) -> Vec<f64> {
        vec![self.cue as f64]
    }

    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        self.cue = state[0] as usize;
        Ok((0..3).map(|k| if k == self.cue { 1.0 } else { 0.0 }).collect())
    }

    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        Ok(serde_json::to_value((self.cue, self.t, &self.rng)).unwrap())
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        (self.cue, self.t, self.rng) = parse_snapshot(&self.spec.id, snapshot)?;
        Ok(())
    }
}

fn copies(n: usize) -> VecEnv {
    VecEnv::new((0..n).map(|_| Box::new(MultiCue::new()) as Box<dyn Env>).collect(), 1).unwrap()
}

#[test]
fn ppo_and_a2c_learn_a_multi_discrete_env() {
    let agents = [
        (
            "ppo",
            AgentConfig::Ppo(PPOConfig {
                n_steps: 64,
                minibatch_size: 64,
                n_epochs: 4,
                lr: 1e-3,
                ..PPOConfig::default()
            }),
        ),
        ("a2c", AgentConfig::A2c(A2CConfig { n_steps: 8, lr: 3e-3, ..A2CConfig::default() })),
    ];
    for (name, agent) in agents {
        let mut config = Config { agent, ..Config::default() };
        config.env.n_envs = 4;
        config.train.total_steps = 20_000;
        config.eval.every = 5_000;
        config.eval.episodes = 8;
        let dir = std::env::temp_dir().join(format!("cinder-multi-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let (venv, eval_venv) = (copies(4), copies(8));
        let mut agent = config.agent.build(venv.spec(), &config.nn, config.train.seed);
        let summary =
            train_with(&config, &TrainOptions::new(&dir), &mut [], agent.as_mut(), venv, eval_venv)
                .unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let best = summary.best_eval.unwrap().return_mean;
        eprintln!("{name}: best {best:.2}");
        assert!(best >= 19.0, "{name} on MultiDiscrete([3 3]): best return {best}");
    }
}
