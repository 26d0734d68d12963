//! The library boundary: bad input from a library user is an error, not a panic, and a run
//! on an env cinder does not know resumes and evaluates when the caller supplies the env.

use cinder::agents::{AgentConfig, PPOConfig};
use cinder::checkpoint::Checkpoint;
use cinder::config::{Config, ConfigError};
use cinder::envs::{Action, ActionSpace, Env, EnvError, EnvSpec, Step, VecEnv, parse_snapshot};
use cinder::eval::evaluate;
use cinder::train::{TrainError, TrainOptions, eval_seed, train, train_with};

/// Drive x to 0 on a line: reward −|x|; a deterministic start from the reset seed.
pub struct Line {
    spec: EnvSpec,
    x: f64,
    t: usize,
    next_start: u64,
}

impl Line {
    pub fn new() -> Self {
        let spec = EnvSpec {
            id: "Line-v0".into(),
            obs_dim: 1,
            action_space: ActionSpace::Box { low: vec![-1.0], high: vec![1.0] },
            max_episode_steps: 16,
        };
        Line { spec, x: 0.0, t: 0, next_start: 0 }
    }
}

impl Env for Line {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        if let Some(seed) = seed {
            self.next_start = seed;
        }
        self.x = (self.next_start % 100) as f64 / 50.0 - 1.0;
        self.next_start = self.next_start.wrapping_mul(6364136223846793005).wrapping_add(1);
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
    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        Ok(serde_json::json!([self.x, self.t, self.next_start]))
    }
    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        (self.x, self.t, self.next_start) = parse_snapshot(&self.spec.id, snapshot)?;
        Ok(())
    }
}

pub fn copies(n: usize) -> VecEnv {
    VecEnv::new((0..n).map(|_| Box::new(Line::new()) as Box<dyn Env>).collect(), 1).unwrap()
}

pub fn config() -> Config {
    let mut config = Config {
        agent: AgentConfig::Ppo(PPOConfig {
            n_steps: 32,
            minibatch_size: 16,
            n_epochs: 2,
            ..PPOConfig::default()
        }),
        ..Config::default()
    };
    config.env.id = "Line-v0".into();
    config.train.total_steps = 256;
    config.eval.every = 64;
    config.eval.episodes = 2;
    config
}

pub fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("cinder-lib-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run_with(config: &Config, options: &TrainOptions) -> Result<cinder::Summary, TrainError> {
    let (venv, eval_venv) = (copies(2), copies(config.eval.episodes.max(1)));
    let mut agent = config.agent.build(venv.spec(), &config.nn, config.train.seed);
    train_with(config, options, &mut [], agent.as_mut(), venv, eval_venv)
}

#[test]
fn train_with_validates_the_config() {
    for (key, edit) in [
        (
            "agent.minibatch_size",
            Box::new(|c: &mut Config| {
                c.agent = AgentConfig::Ppo(PPOConfig { minibatch_size: 0, ..PPOConfig::default() })
            }) as Box<dyn Fn(&mut Config)>,
        ),
        ("train.log_every", Box::new(|c: &mut Config| c.train.log_every = 0)),
        ("eval.episodes", Box::new(|c: &mut Config| c.eval.episodes = 0)),
    ] {
        let mut config = config();
        edit(&mut config);
        let dir = scratch("invalid");
        let error = run_with(&config, &TrainOptions::new(&dir)).unwrap_err();
        assert!(matches!(error, TrainError::Config(ConfigError::Invalid { .. })), "{error}");
        assert!(error.to_string().contains(key), "{key}: {error}");
        assert!(!dir.exists(), "nothing written for a refused config");
    }
}

#[test]
fn a_custom_env_id_resumes_and_evaluates() {
    let config = config();
    let dir = scratch("resume");
    // Stopped half-way, then resumed: the same as a run never stopped.
    let options = TrainOptions { stop_after_steps: Some(128), ..TrainOptions::new(&dir) };
    assert!(matches!(run_with(&config, &options), Err(TrainError::Stopped { .. })));
    let resumed = run_with(&config, &TrainOptions { resume: true, ..TrainOptions::new(&dir) })
        .unwrap_or_else(|e| panic!("{e}"));
    let whole_dir = scratch("whole");
    let whole = run_with(&config, &TrainOptions::new(&whole_dir)).unwrap();
    assert_eq!(resumed.final_eval.unwrap().return_mean, whole.final_eval.unwrap().return_mean);
    let eval_csv = |d: &std::path::Path| std::fs::read_to_string(d.join("eval.csv")).unwrap();
    assert_eq!(eval_csv(&dir), eval_csv(&whole_dir));

    // The checkpoint opens although cinder does not know Line-v0, and evaluates the same.
    let checkpoint = Checkpoint::open(&dir.join("last")).unwrap_or_else(|e| panic!("{e}"));
    let mut venv = copies(config.eval.episodes);
    let mut agent = checkpoint.load_agent(venv.spec()).unwrap();
    let norm = checkpoint.normalizers.obs.as_ref();
    let result = evaluate(agent.as_mut(), &mut venv, norm, eval_seed(&config)).unwrap();
    assert_eq!(result.mean(), whole.final_eval.unwrap().return_mean);
    for d in [dir, whole_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn a_checkpoint_refuses_another_env() {
    let config = config();
    let dir = scratch("other_env");
    run_with(&config, &TrainOptions::new(&dir)).unwrap();
    let checkpoint = Checkpoint::open(&dir.join("best")).unwrap();
    let mut other = Line::new().spec().clone();
    other.obs_dim = 3;
    let error = checkpoint.load_agent(&other).err().expect("another env is refused");
    let want = "is for Line-v0 (1 observation values → Box(-1.0, 1.0, (1,))), the envs given \
                are Line-v0 (3 observation values → Box(-1.0, 1.0, (1,)))";
    assert!(error.to_string().contains(want), "{error}");
    // Another action space, same sizes: refused too.
    let mut discrete = Line::new().spec().clone();
    discrete.action_space = cinder::envs::ActionSpace::discrete(1);
    let error = checkpoint.load_agent(&discrete).err().expect("another action space is refused");
    assert!(
        error
            .to_string()
            .contains("the envs given are Line-v0 (1 observation values → Discrete(1))"),
        "{error}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn buffers_too_large_for_memory_are_refused_before_allocating() {
    let mut config = Config::default();
    config.env.n_envs = 100_000_000;
    let dir = scratch("huge");
    let start = std::time::Instant::now();
    let error = train(&config, &TrainOptions::new(&dir), &mut []).unwrap_err();
    assert!(matches!(error, TrainError::Config(ConfigError::TooLarge { .. })), "{error}");
    let message = error.to_string();
    assert!(
        message.contains("100000000 copies of Pendulum-v1") && message.contains("GiB"),
        "{message}"
    );
    assert!(start.elapsed().as_secs() < 5, "refused up front, not after allocating");
    assert!(!dir.exists());
}
