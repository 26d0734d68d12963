//! Evaluation on its own thread: a run whose agent gives a policy snapshot (evaluated beside
//! training) writes exactly what the same run evaluated on the training thread writes, and its
//! `best/` and milestone checkpoints are the agent as it was at their evaluations; an
//! evaluation's result is taken at the next evaluation point, after the updates in between.

use std::path::{Path, PathBuf};

use cinder::Rollout;
use cinder::agents::{Agent, AgentError, PolicySnapshot, PolicyStep, UpdateStats};
use cinder::collector::Collector;
use cinder::config::Config;
use cinder::logger::tensorboard::read_scalars;
use cinder::policy::Policy;
use cinder::train::{TrainOptions, build_venv, eval_seed, train_with};

/// PPO on Pendulum with normalised observations (so that evaluation needs the normaliser as it
/// was at the evaluation point), evaluations off the batch grid and two milestones.
const CONFIG: &str = r#"
[env]
id = "Pendulum-v1"
n_envs = 4
[agent]
algo = "ppo"
n_steps = 64
n_epochs = 4
minibatch_size = 64
lr = 1e-3
anneal_lr = true
[train]
seed = 11
total_steps = 3072
normalize_obs = true
normalize_reward = true
checkpoint_steps = [1024, 2048]
[eval]
every = 500
episodes = 3
"#;

/// A built-in agent without a policy snapshot, so that the loop evaluates it on the training
/// thread through `act`.
struct Inline(Box<dyn Agent>);

impl Agent for Inline {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn n_steps(&self) -> usize {
        self.0.n_steps()
    }
    fn gamma(&self) -> f64 {
        self.0.gamma()
    }
    fn act(&mut self, obs: &[f32], masks: Option<&[bool]>, deterministic: bool) -> PolicyStep {
        self.0.act(obs, masks, deterministic)
    }
    fn values(&mut self, obs: &[f32]) -> Vec<f32> {
        self.0.values(obs)
    }
    fn learn(&mut self, rollout: &Rollout, progress: f64) -> Result<UpdateStats, AgentError> {
        self.0.learn(rollout, progress)
    }
    fn save(&self, dir: &Path) -> Result<(), AgentError> {
        self.0.save(dir)
    }
    fn load(&mut self, dir: &Path) -> Result<(), AgentError> {
        self.0.load(dir)
    }
}

fn config() -> Config {
    Config::parse(CONFIG, "test config", &[]).unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cinder-bgeval-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&read(path)).unwrap()
}

/// Trains the config's agent (wrapped in [`Inline`] if `inline`) into `dir`.
fn train(dir: &Path, inline: bool) -> serde_json::Value {
    train_config(dir, inline, &config())
}

fn train_config(dir: &Path, inline: bool, config: &Config) -> serde_json::Value {
    let config = config.clone();
    let venv = build_venv(&config, config.env.n_envs).unwrap();
    let eval_venv = build_venv(&config, config.eval.episodes).unwrap();
    let agent = config.agent.build(venv.spec(), &config.nn, config.train.seed);
    let mut agent = if inline { Box::new(Inline(agent)) } else { agent };
    assert_eq!(agent.policy_snapshot().is_some(), !inline);
    train_with(&config, &TrainOptions::new(dir), &mut [], agent.as_mut(), venv, eval_venv)
        .unwrap_or_else(|e| panic!("{e}"));
    json(&dir.join("summary.json"))
}

/// `summary.json` or `resume.json`'s loop state without its timings.
fn without_timings(mut value: serde_json::Value) -> serde_json::Value {
    let map = value.as_object_mut().unwrap();
    for key in ["wall_s", "train_sps", "time"] {
        map.remove(key);
    }
    value
}

fn train_csv_without_wall_clock(dir: &Path) -> Vec<Vec<String>> {
    read(&dir.join("train.csv"))
        .lines()
        .map(|l| l.split(',').enumerate().filter(|(i, _)| ![1, 2].contains(i)))
        .map(|cells| cells.map(|(_, c)| c.to_string()).collect())
        .collect()
}

fn scalars(dir: &Path) -> Vec<(String, i64, u32)> {
    let events = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.file_name().unwrap().to_string_lossy().starts_with("events.out.tfevents"))
        .unwrap();
    read_scalars(&events)
        .unwrap()
        .into_iter()
        .filter(|s| !s.tag.ends_with("wall_s") && !s.tag.ends_with("sps"))
        .map(|s| (s.tag, s.step, s.value.to_bits()))
        .collect()
}

/// Asserts that two checkpoints hold the same agent, written with the same config.
fn assert_same_checkpoint(a: &Path, b: &Path) {
    let config = |dir: &Path| read(&dir.join("config.toml"));
    assert_eq!(config(a), config(b), "{}", b.join("config.toml").display());
    crate::support::assert_same_checkpoint(a, b);
}

/// `eval.csv` rows as (env_steps, return_mean).
fn eval_rows(dir: &Path) -> Vec<(u64, f64)> {
    read(&dir.join("eval.csv"))
        .lines()
        .skip(1)
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            (cells[0].parse().unwrap(), cells[1].parse().unwrap())
        })
        .collect()
}

#[test]
fn evaluation_on_its_own_thread_writes_what_inline_evaluation_does() {
    let (background, inline) = (scratch("background"), scratch("inline"));
    let summary_bg = train(&background, false);
    let summary_inline = train(&inline, true);

    let steps: Vec<u64> = eval_rows(&background).iter().map(|r| r.0).collect();
    assert_eq!(steps, [0, 512, 1024, 1536, 2048, 2560, 3072]);
    assert_eq!(read(&background.join("eval.csv")), read(&inline.join("eval.csv")), "eval.csv");
    assert_eq!(train_csv_without_wall_clock(&background), train_csv_without_wall_clock(&inline));
    // In order too: both take an evaluation's result at the next evaluation point (the inline
    // one only plays it at its own).
    assert_eq!(scalars(&background), scalars(&inline), "TensorBoard scalars, in order");
    assert_eq!(without_timings(summary_bg.clone()), without_timings(summary_inline.clone()));
    // Wall-clock values aside: timings, train.csv's length (its wall_s cells vary in width)
    // and the event file's name (a timestamp).
    let resume_state = |dir: &Path| {
        let mut state = json(&dir.join("last/resume.json"));
        state["loop_state"] = without_timings(state["loop_state"].take());
        state["collector"].as_object_mut().unwrap().remove("timing");
        let logs = state["logs"].as_object_mut().unwrap();
        logs.remove("train_csv");
        logs.remove("events_file");
        state
    };
    assert_eq!(resume_state(&background), resume_state(&inline), "last/resume.json");
    for checkpoint in ["best", "last", "checkpoints/step_1024", "checkpoints/step_2048"] {
        assert_same_checkpoint(&background.join(checkpoint), &inline.join(checkpoint));
    }
    // Nothing staged is left behind.
    let names = |dir: &Path| -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| !n.starts_with("events.out.tfevents"))
            .collect();
        names.sort();
        names
    };
    assert_eq!(names(&background), names(&inline));
    assert!(names(&background).iter().all(|n| !n.starts_with('.')), "{:?}", names(&background));

    // Evaluated on the training thread, all of the evaluation held training up.
    let time = &summary_inline["time"];
    assert_eq!(time["eval_wait_s"], time["eval_s"]);
    assert!(summary_bg["time"]["eval_s"].as_f64().unwrap() > 0.0);

    // `eval.background = false` evaluates a built-in agent on the training thread: the same.
    let off = scratch("off");
    let config_off = Config::parse(CONFIG, "test config", &["eval.background=false".into()]);
    let summary_off = train_config(&off, false, &config_off.unwrap());
    assert_eq!(read(&off.join("eval.csv")), read(&inline.join("eval.csv")), "eval.csv");
    assert_eq!(train_csv_without_wall_clock(&off), train_csv_without_wall_clock(&inline));
    assert_eq!(scalars(&off), scalars(&inline), "TensorBoard scalars, in order");
    assert_eq!(summary_off["time"]["eval_wait_s"], summary_off["time"]["eval_s"]);
    for dir in [background, inline, off] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn an_evaluation_is_logged_at_the_next_evaluation_point() {
    let dir = scratch("order");
    train(&dir, false);
    let evals: Vec<i64> = eval_rows(&dir).iter().map(|r| r.0 as i64).collect();
    let scalars = scalars(&dir);
    let train_steps = |range: &[(String, i64, u32)]| -> Vec<i64> {
        range.iter().filter(|s| s.0.starts_with("train/")).map(|s| s.1).collect()
    };
    let mut logged = Vec::new();
    for (i, (_, step, _)) in scalars.iter().enumerate().filter(|(_, s)| s.0 == "eval/return_mean") {
        // Every update up to the next evaluation point (the end, for the last) and none after
        // it came before: the evaluation had all of them to play its episodes beside.
        let next = evals.iter().copied().find(|&e| e > *step).unwrap_or(*step);
        assert_eq!(train_steps(&scalars[..i]).into_iter().max(), Some(next), "eval at {step}");
        assert!(train_steps(&scalars[i..]).iter().all(|&s| s > next), "eval at {step}");
        logged.push(*step);
    }
    assert_eq!(logged, evals);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn best_and_milestone_checkpoints_are_the_agent_at_their_evaluation() {
    let dir = scratch("checkpoints");
    let summary = train(&dir, false);
    let config = config();
    let rows = eval_rows(&dir);
    let best = &summary["best_eval"];
    let best_step = best["env_steps"].as_u64().unwrap();
    // The best is the highest row, the first of them if several are equal.
    let highest = rows.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(rows.iter().find(|r| r.1 == highest).unwrap().0, best_step);

    // Each checkpoint, evaluated again, gives the row of its own step (an agent saved after
    // the evaluation, once training went on, would not).
    for checkpoint in ["best", "checkpoints/step_1024", "checkpoints/step_2048", "last"] {
        let mut policy = Policy::load(&dir.join(checkpoint)).unwrap();
        let step = policy.checkpoint().meta.env_steps;
        let mut venv = build_venv(&config, config.eval.episodes).unwrap();
        let mean = policy.evaluate(&mut venv, eval_seed(&config)).unwrap().mean();
        let row = rows.iter().find(|r| r.0 == step).unwrap_or_else(|| panic!("no row at {step}"));
        assert_eq!(mean, row.1, "{checkpoint} at step {step}");
        if checkpoint == "best" {
            assert_eq!(step, best_step);
        }
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_policy_snapshot_keeps_the_actions_of_its_time() {
    let config = config();
    let venv = build_venv(&config, config.env.n_envs).unwrap();
    let spec = venv.spec().clone();
    let mut agent = config.agent.build(&spec, &config.nn, config.train.seed);
    let obs: Vec<f32> = (0..5 * spec.obs_dim).map(|i| (i as f32 * 0.61).cos()).collect();
    let mut snapshot: Box<dyn PolicySnapshot> = agent.policy_snapshot().unwrap();
    let before = agent.act(&obs, None, true).actions;
    assert_eq!(snapshot.mode(&obs, None), before);

    let mut collector = Collector::new(venv, 3, None, None).unwrap();
    let (rollout, _) = collector.collect(agent.as_mut(), config.agent.n_steps()).unwrap();
    agent.learn(&rollout, 0.0).unwrap();
    let after = agent.act(&obs, None, true).actions;
    assert_ne!(after, before, "the update changed the policy");
    // On another thread, as the training loop uses it.
    let kept = std::thread::spawn(move || snapshot.mode(&obs, None)).join().unwrap();
    assert_eq!(kept, before);
}
