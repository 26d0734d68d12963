//! An observer of one's own that watches training and stops it, then the stopped run resumed
//! to its end, through the public API only.
//!
//! `Line`: steer a point on a line to 0 (reward −|x|, 20 steps an episode). The observer prints
//! every evaluation (a log of its own, beside the run's `eval.csv`) and stops the run at the
//! first one at or above a target return; the run stops as on Ctrl-C, writing `last/`, and
//! `train_with` with `resume` continues it to `train.total_steps`. The example exits with an
//! error unless the observer stopped the run and the resumed run finished.
//!
//! Run: `cargo run --release --example stop_at_target`

use std::process::ExitCode;

use cinder::envs::parse_snapshot;
use cinder::prelude::*;

/// Stop once the deterministic policy's mean return reaches this.
const TARGET: f64 = -3.0;

/// A point on a line, started from a pseudo-random position the reset seed picks.
struct Line {
    spec: EnvSpec,
    x: f64,
    t: usize,
    next_start: u64,
}

impl Env for Line {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        if let Some(seed) = seed {
            self.next_start = seed;
        }
        self.x = (self.next_start % 200) as f64 / 100.0 - 1.0;
        self.next_start = self.next_start.wrapping_mul(6364136223846793005).wrapping_add(1442695);
        self.t = 0;
        Ok(vec![self.x])
    }
    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let action = self.spec.box_action(action)?;
        self.x += 0.1 * action[0].clamp(-1.0, 1.0);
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
    // Resuming needs the whole state, the start generator included.
    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        Ok(serde_json::json!([self.x, self.t, self.next_start]))
    }
    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        (self.x, self.t, self.next_start) = parse_snapshot(&self.spec.id, snapshot)?;
        Ok(())
    }
}

fn copies(n: usize) -> VecEnv {
    let spec = EnvSpec {
        id: "Line".into(),
        obs_dim: 1,
        action_space: ActionSpace::Box { low: vec![-1.0], high: vec![1.0] },
        max_episode_steps: 20,
    };
    let line =
        || Box::new(Line { spec: spec.clone(), x: 0.0, t: 0, next_start: 0 }) as Box<dyn Env>;
    VecEnv::new((0..n).map(|_| line()).collect(), 1).expect("copies of one valid spec")
}

/// Prints each evaluation and stops the run at the first that reaches `target`.
struct StopAtTarget {
    target: f64,
    /// The evaluation that reached it.
    reached: Option<EvalRow>,
}

impl Observer for StopAtTarget {
    fn on_eval(&mut self, row: &EvalRow) -> Observed {
        let p = row.point;
        println!("  eval at {:>6} env steps: return {:8.3}", p.env_steps, p.return_mean);
        if p.return_mean < self.target || self.reached.is_some() {
            return Ok(Signal::Continue);
        }
        self.reached = Some(*row);
        let why = format!("return {:.3} reached the target {}", p.return_mean, self.target);
        Ok(Signal::Stop(StopReason::Other(why)))
    }
}

fn train_line(
    config: &Config,
    options: &TrainOptions,
    observers: &mut [&mut dyn Observer],
) -> Result<Summary, TrainError> {
    let (venv, eval_venv) = (copies(4), copies(config.eval.episodes));
    let mut agent = config.agent.build(venv.spec(), &config.nn, config.train.seed);
    train_with(config, options, observers, agent.as_mut(), venv, eval_venv)
}

fn main() -> ExitCode {
    let agent = AgentConfig::Ppo(PPOConfig {
        n_steps: 64,
        minibatch_size: 64,
        gamma: 0.95,
        lr: 1e-3,
        ..PPOConfig::default()
    });
    let mut config = Config { agent, ..Config::default() };
    config.train.total_steps = 20_000;
    config.eval.every = 1_024;
    config.eval.episodes = 8;
    let run_dir =
        std::env::temp_dir().join(format!("cinder-stop-at-target-{}", std::process::id()));
    let result = run(&config, &run_dir);
    let _ = std::fs::remove_dir_all(&run_dir);
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("stop_at_target: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Trains until the observer stops the run, then resumes it to its end.
fn run(config: &Config, run_dir: &std::path::Path) -> Result<(), String> {
    let mut observer = StopAtTarget { target: TARGET, reached: None };
    println!("training PPO on Line until an evaluation returns {TARGET} or more:");
    let stopped_at = match train_line(config, &TrainOptions::new(run_dir), &mut [&mut observer]) {
        Err(TrainError::Stopped { env_steps, checkpoint, reason }) => {
            println!(
                "stopped at {env_steps} env steps ({reason}); {} written",
                checkpoint.display()
            );
            env_steps
        }
        Ok(summary) => {
            return Err(format!("the run ended at {} env steps without a stop", summary.env_steps));
        }
        Err(e) => return Err(e.to_string()),
    };
    let resume = TrainOptions { resume: true, ..TrainOptions::new(run_dir) };
    let summary = train_line(config, &resume, &mut []).map_err(|e| e.to_string())?;
    let evals = RunDir::new(run_dir).read_eval().map_err(|e| e.to_string())?;
    let last = evals.last().map(|row| row.point);
    println!(
        "resumed from {stopped_at} to {} env steps: final eval {:.3}, {} evaluations in eval.csv",
        summary.env_steps,
        last.map_or(f64::NAN, |p| p.return_mean),
        evals.len()
    );
    if summary.env_steps < config.train.total_steps
        || last.map(|p| p.env_steps) != Some(summary.env_steps)
    {
        return Err("the resumed run did not reach its end".into());
    }
    Ok(())
}
