//! Action masks end to end: an env whose invalid actions end the episode, and which says which
//! actions are valid only through its mask. A masked PPO or A2C agent learns it; the same agent
//! without the mask (the env's mask hidden) cannot. The masked run also resumes bit for bit,
//! and its checkpoint evaluates, acts and is drawn (recorded episodes through a scene) under
//! masks.

use cinder::agents::{A2CConfig, AgentConfig, PPOConfig};
use cinder::config::Config;
use cinder::envs::render::{Frame, RenderError, Scene};
use cinder::envs::{Action, ActionSpace, Env, EnvError, EnvSpec, Step, VecEnv, parse_snapshot};
use cinder::eval::evaluate;
use cinder::policy::Policy;
use cinder::run_dir::RunDir;
use cinder::train::{TrainError, TrainOptions, train_with};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Four actions; at each step one even and one odd action are valid (drawn at random, shown
/// only by the mask), and the observation is a cue, one-hot of 0 or 1. A valid action pays 1 if
/// its parity is the cue's, else 0; an invalid action ends the episode (terminated, reward 0).
/// Episodes last at most 20 steps, so a masked policy that follows the cue scores 20; a random
/// masked one scores 10; an unmasked one stays valid with probability 1/2 a step.
struct CueParity {
    spec: EnvSpec,
    cue: usize,
    valid: [usize; 2],
    t: usize,
    rng: ChaCha8Rng,
    give_mask: bool,
}

impl CueParity {
    fn new(give_mask: bool) -> Self {
        let spec = EnvSpec {
            id: "CueParity-v0".into(),
            obs_dim: 2,
            action_space: ActionSpace::discrete(4),
            max_episode_steps: 20,
        };
        let rng = ChaCha8Rng::seed_from_u64(0);
        CueParity { spec, cue: 0, valid: [0, 1], t: 0, rng, give_mask }
    }

    fn draw(&mut self) -> Vec<f64> {
        self.cue = self.rng.random_range(0..2);
        self.valid = [2 * self.rng.random_range(0..2), 2 * self.rng.random_range(0..2) + 1];
        let mut obs = vec![0.0; 2];
        obs[self.cue] = 1.0;
        obs
    }
}

impl Env for CueParity {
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
        let a = self.spec.discrete_action(action)? as usize;
        self.t += 1;
        let valid = self.valid.contains(&a);
        let reward = if valid && a % 2 == self.cue { 1.0 } else { 0.0 };
        let obs = self.draw();
        let truncated = self.t >= self.spec.max_episode_steps;
        Ok(Step { obs, reward, terminated: !valid, truncated })
    }

    fn action_mask(&self) -> Option<Vec<bool>> {
        self.give_mask.then(|| (0..4).map(|a| self.valid.contains(&a)).collect())
    }

    fn state(&self) -> Vec<f64> {
        vec![self.cue as f64, self.valid[0] as f64, self.valid[1] as f64]
    }

    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        (self.cue, self.valid) = (state[0] as usize, [state[1] as usize, state[2] as usize]);
        let mut obs = vec![0.0; 2];
        obs[self.cue] = 1.0;
        Ok(obs)
    }

    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        Ok(serde_json::to_value((self.cue, self.valid, self.t, &self.rng)).unwrap())
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        (self.cue, self.valid, self.t, self.rng) = parse_snapshot(&self.spec.id, snapshot)?;
        Ok(())
    }
}

fn copies(n: usize, masked: bool) -> VecEnv {
    let envs = (0..n).map(|_| Box::new(CueParity::new(masked)) as Box<dyn Env>).collect();
    VecEnv::new(envs, 1).unwrap()
}

fn config(agent: AgentConfig, total_steps: u64) -> Config {
    let mut config = Config { agent, ..Config::default() };
    config.env.n_envs = 4;
    config.train.total_steps = total_steps;
    config.train.seed = 3;
    config.eval.every = 2_000;
    config.eval.episodes = 8;
    config
}

fn ppo() -> AgentConfig {
    AgentConfig::Ppo(PPOConfig {
        n_steps: 64,
        minibatch_size: 64,
        n_epochs: 4,
        lr: 1e-3,
        ..PPOConfig::default()
    })
}

fn a2c() -> AgentConfig {
    AgentConfig::A2c(A2CConfig { n_steps: 8, lr: 3e-3, ..A2CConfig::default() })
}

/// Trains in `dir` and returns the best evaluation's mean return.
fn best_return(config: &Config, masked: bool, dir: &std::path::Path) -> f64 {
    let _ = std::fs::remove_dir_all(dir);
    let (venv, eval_venv) =
        (copies(config.env.n_envs, masked), copies(config.eval.episodes, masked));
    let mut agent = config.agent.build(venv.spec(), &config.nn, config.train.seed);
    let options = TrainOptions::new(dir);
    let summary = train_with(config, &options, &mut [], agent.as_mut(), venv, eval_venv).unwrap();
    summary.best_eval.unwrap().return_mean
}

fn temp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("cinder-masks-{}-{name}", std::process::id()))
}

#[test]
fn masked_agents_learn_what_unmasked_ones_cannot() {
    for (name, agent) in [("ppo", ppo()), ("a2c", a2c())] {
        let config = config(agent, 20_000);
        let masked = best_return(&config, true, &temp(&format!("{name}-masked")));
        let unmasked = best_return(&config, false, &temp(&format!("{name}-unmasked")));
        eprintln!("{name}: masked {masked:.2}, unmasked {unmasked:.2}");
        // 20 is every step's reward; a masked random policy gets 10, an unmasked one about 1.
        assert!(masked >= 19.0, "{name}: the masked agent's best return is {masked}");
        assert!(unmasked < 5.0, "{name}: the unmasked agent's best return is {unmasked}");
        for which in ["masked", "unmasked"] {
            std::fs::remove_dir_all(temp(&format!("{name}-{which}"))).unwrap();
        }
    }
}

/// A run stopped half way and resumed writes the eval.csv and train.csv of an uninterrupted
/// one; its checkpoint then evaluates and acts under masks, never choosing a masked action.
#[test]
fn a_masked_run_resumes_bit_for_bit_and_its_policy_respects_masks() {
    let config = config(ppo(), 4_096);
    let whole = temp("whole");
    best_return(&config, true, &whole);

    let parts = temp("parts");
    let _ = std::fs::remove_dir_all(&parts);
    let run = |options: TrainOptions| {
        let (venv, eval_venv) = (copies(4, true), copies(8, true));
        let mut agent = config.agent.build(venv.spec(), &config.nn, config.train.seed);
        train_with(&config, &options, &mut [], agent.as_mut(), venv, eval_venv)
    };
    let mut first = TrainOptions::new(&parts);
    first.stop_after_steps = Some(2_048);
    assert!(matches!(run(first), Err(TrainError::Stopped { .. })));
    let mut resumed = TrainOptions::new(&parts);
    resumed.resume = true;
    run(resumed).unwrap();
    let read_eval = |d: &std::path::Path| RunDir::new(d).read_eval().unwrap();
    assert_eq!(read_eval(&parts), read_eval(&whole), "eval.csv");
    let without_wall = |d: &std::path::Path| {
        let mut rows = RunDir::new(d).read_train().unwrap().rows;
        rows.iter_mut().for_each(|r| (r.wall_s, r.sps) = (0.0, 0.0));
        rows
    };
    assert_eq!(without_wall(&parts), without_wall(&whole), "train.csv");

    let spec = CueParity::new(true).spec().clone();
    let mut policy = Policy::load_for(&whole.join("last"), &spec).unwrap();
    let result = policy.evaluate(&mut copies(8, true), 11).unwrap();
    assert!(result.lengths.iter().all(|&l| l == 20), "masked episodes never end early: {result:?}");
    // Any cue, any valid pair: the deterministic and the sampled action are allowed ones.
    let obs = [1.0, 0.0, 0.0, 1.0];
    let masks = [true, false, false, true, false, true, true, false];
    for deterministic in [true, false] {
        for _ in 0..20 {
            let actions = policy.act(&obs, Some(&masks), deterministic).unwrap();
            assert!(masks[actions[0] as usize] && masks[4 + actions[1] as usize], "{actions:?}");
        }
    }
    let err = policy.act(&obs, Some(&[false; 8]), true).unwrap_err();
    assert_eq!(
        err.to_string(),
        "CueParity-v0, env copy 0: bad action mask: the action mask allows no action"
    );
    assert!(policy.act(&obs, Some(&masks[..4]), true).is_err(), "one mask for two observations");
    let evaluated = evaluate_unmasked(&whole, &spec);
    assert!(evaluated < 20.0, "without masks the same policy loses episodes: {evaluated}");
    std::fs::remove_dir_all(&whole).unwrap();
    std::fs::remove_dir_all(&parts).unwrap();
}

/// The mean return of the checkpoint's policy on the env with its mask hidden.
fn evaluate_unmasked(dir: &std::path::Path, spec: &EnvSpec) -> f64 {
    let checkpoint = cinder::checkpoint::Checkpoint::open(&dir.join("last")).unwrap();
    let mut agent = checkpoint.load_agent(spec).unwrap();
    let norm = checkpoint.normalizers.obs.as_ref();
    evaluate(agent.as_mut(), &mut copies(8, false), norm, 11).unwrap().mean()
}

/// Draws a CueParity state as a 5 × 1 frame: white where an action is valid, then the cue and
/// the action in red.
struct CueScene;

impl Scene for CueScene {
    fn draw(
        &mut self,
        state: &[f64],
        action: Option<&[f64]>,
        out: &mut Frame,
    ) -> Result<(), RenderError> {
        if state.len() != 3 {
            return Err(RenderError::State { env: "CueParity-v0", expected: 3, got: state.len() });
        }
        out.rgb.fill(0);
        for valid in [state[1], state[2]] {
            out.rgb[3 * valid as usize..3 * valid as usize + 3].fill(255);
        }
        out.rgb[12] = 100 + 100 * state[0] as u8 + action.map_or(0, |a| a[0] as u8);
        Ok(())
    }
}

/// The masked policy's recorded evaluation episodes, drawn: every step's action was one the
/// previous state's mask allowed, and the returns are the evaluation's.
#[test]
fn a_masked_policys_episodes_are_recorded_and_drawn() {
    let dir = temp("drawn");
    best_return(&config(ppo(), 2_048), true, &dir);
    let spec = CueParity::new(true).spec().clone();
    let mut policy = Policy::load_for(&dir.join("last"), &spec).unwrap();
    let envs: Vec<Box<dyn Env>> =
        (0..3).map(|_| Box::new(CueParity::new(true)) as Box<dyn Env>).collect();
    let played = cinder::record::play(&mut policy, envs, 1, 11).unwrap();
    let evaluated = policy.evaluate(&mut copies(3, true), 11).unwrap();
    assert_eq!(played.result, evaluated);
    let mut scene = CueScene;
    let mut frame = Frame::new(5, 1);
    for (episode, length) in played.episodes.iter().zip(&evaluated.lengths) {
        assert_eq!(episode.len(), length + 1);
        for pair in episode.windows(2) {
            let (before, after) = (&pair[0], &pair[1]);
            let action = after.action.as_ref().unwrap()[0];
            assert!(action == before.state[1] || action == before.state[2], "{action} was masked");
            scene.draw(&after.state, after.action.as_deref(), &mut frame).unwrap();
            assert_eq!(
                frame.rgb.iter().filter(|&&v| v == 255).count(),
                6,
                "two valid actions drawn"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
