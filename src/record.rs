//! Playing a policy's deterministic evaluation episodes and keeping what each step looked like,
//! so that they can be drawn ([`crate::envs::render::Scene`]) or inspected.
//!
//! The episodes are [`Policy::evaluate`] on env copies wrapped in a recorder: recording wraps
//! the evaluation loop instead of copying it (as Stable-Baselines3's `VecVideoRecorder` does),
//! so the returns are exactly those of `cinder eval`, and an env's action masks apply as they
//! do in evaluation.

use std::sync::{Arc, Mutex, PoisonError};

use crate::envs::{Action, Env, EnvError, EnvSpec, Step, VecEnv};
use crate::eval::EvalResult;
use crate::policy::Policy;

/// What one step of an episode left behind: enough to draw it.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedStep {
    /// The env's physical state after the step ([`Env::state`]).
    pub state: Vec<f64>,
    /// The (clipped) action the env was stepped with; `None` for the reset frame.
    pub action: Option<Vec<f64>>,
    /// Steps taken so far in the episode (0 for the reset frame).
    pub step: usize,
    /// Undiscounted return so far.
    pub return_so_far: f64,
}

/// The episodes an env copy started, in order; the first one is its evaluation episode.
type Log = Arc<Mutex<Vec<Vec<RecordedStep>>>>;

/// An env that forwards everything to `env` and appends every reset and step to `log`.
struct Recorder {
    env: Box<dyn Env>,
    log: Log,
}

impl Recorder {
    fn log(&self) -> std::sync::MutexGuard<'_, Vec<Vec<RecordedStep>>> {
        // The log is only pushed to; a poisoned lock still holds whole frames.
        self.log.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

impl Env for Recorder {
    fn spec(&self) -> &EnvSpec {
        self.env.spec()
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        let obs = self.env.reset(seed)?;
        let frame =
            RecordedStep { state: self.env.state(), action: None, step: 0, return_so_far: 0.0 };
        self.log().push(vec![frame]);
        Ok(obs)
    }

    fn send_step(&mut self, action: Action<'_>) -> Result<(), EnvError> {
        self.env.send_step(action)
    }

    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let step = self.env.step(action)?;
        let state = self.env.state();
        if let Some(episode) = self.log().last_mut() {
            let (steps, ret) = episode.last().map_or((0, 0.0), |f| (f.step, f.return_so_far));
            episode.push(RecordedStep {
                state,
                action: Some(action.values()),
                step: steps + 1,
                return_so_far: ret + step.reward,
            });
        }
        Ok(step)
    }

    fn action_mask(&self) -> Option<Vec<bool>> {
        self.env.action_mask()
    }

    fn state(&self) -> Vec<f64> {
        self.env.state()
    }

    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        self.env.set_state(state)
    }

    fn info(&self) -> Vec<(&'static str, f64)> {
        self.env.info()
    }

    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        self.env.snapshot()
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        self.env.restore(snapshot)
    }
}

/// A policy's evaluation episodes with their steps.
#[derive(Debug, Clone)]
pub struct Played {
    /// What [`Policy::evaluate`] reports for the same episodes and seed.
    pub result: EvalResult,
    /// Per episode, its reset and one record per step (`length + 1` records).
    pub episodes: Vec<Vec<RecordedStep>>,
}

/// Plays one deterministic evaluation episode of `policy` on each of `envs` (stepped on
/// `threads` threads) from `seed`, exactly as [`Policy::evaluate`] does, recording every step.
pub fn play(
    policy: &mut Policy,
    envs: Vec<Box<dyn Env>>,
    threads: usize,
    seed: u64,
) -> Result<Played, EnvError> {
    let logs: Vec<Log> = envs.iter().map(|_| Log::default()).collect();
    let envs = envs
        .into_iter()
        .zip(&logs)
        .map(|(env, log)| Box::new(Recorder { env, log: Arc::clone(log) }) as Box<dyn Env>)
        .collect();
    let mut venv = VecEnv::new(envs, threads)?;
    let result = policy.evaluate(&mut venv, seed)?;
    drop(venv);
    let episodes = logs
        .iter()
        .zip(&result.lengths)
        .map(|(log, &length)| {
            let mut log = log.lock().unwrap_or_else(PoisonError::into_inner);
            let mut steps = log.first_mut().map(std::mem::take).unwrap_or_default();
            // `evaluate` may end an episode at the time limit that the env itself runs past.
            steps.truncate(length + 1);
            steps
        })
        .collect();
    Ok(Played { result, episodes })
}
