//! Deterministic evaluation: the policy's mode (the Gaussian's mean, the most likely allowed
//! discrete action), one episode on each of K env copies
//! reset from seeds derived from one evaluation seed (so every evaluation of a run, and
//! `cinder eval` with the same seed, starts from the same K states).

use serde::Serialize;

use crate::agents::{Agent, PolicySnapshot};
use crate::envs::{EnvError, VecEnv};
use crate::normalize::ObsNormalizer;

/// Returns of the evaluation episodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalResult {
    /// Undiscounted return of each episode, in env-copy order.
    pub returns: Vec<f64>,
    /// Length of each episode.
    pub lengths: Vec<usize>,
}

impl EvalResult {
    /// Mean return.
    pub fn mean(&self) -> f64 {
        self.returns.iter().sum::<f64>() / self.returns.len() as f64
    }

    /// Population standard deviation of the returns.
    pub fn std(&self) -> f64 {
        let m = self.mean();
        (self.returns.iter().map(|r| (r - m).powi(2)).sum::<f64>() / self.returns.len() as f64)
            .sqrt()
    }
}

/// Plays one deterministic episode on every copy of `venv` (reset from `seed`), with
/// observations normalised by the frozen `obs_norm`; an episode ends at the latest after the
/// spec's `max_episode_steps`.
pub fn evaluate(
    agent: &mut dyn Agent,
    venv: &mut VecEnv,
    obs_norm: Option<&ObsNormalizer>,
    seed: u64,
) -> Result<EvalResult, EnvError> {
    play(venv, obs_norm, seed, |obs, masks| agent.act(obs, masks, true).actions)
}

/// As [`evaluate`], with a snapshot of an agent's policy (e.g. on a thread other than the
/// agent's): the same returns as the agent had when the snapshot was taken.
pub fn evaluate_snapshot(
    policy: &mut dyn PolicySnapshot,
    venv: &mut VecEnv,
    obs_norm: Option<&ObsNormalizer>,
    seed: u64,
) -> Result<EvalResult, EnvError> {
    play(venv, obs_norm, seed, |obs, masks| policy.mode(obs, masks))
}

/// The episodes of [`evaluate`], with `mode` giving the actions for policy observations
/// under the env's action masks.
fn play(
    venv: &mut VecEnv,
    obs_norm: Option<&ObsNormalizer>,
    seed: u64,
    mut mode: impl FnMut(&[f32], Option<&[bool]>) -> Vec<f32>,
) -> Result<EvalResult, EnvError> {
    let n = venv.len();
    let mut obs = venv.reset(seed)?;
    let mut masks = venv.masks()?;
    let mut returns = vec![0.0; n];
    let mut lengths = vec![0usize; n];
    let mut done = vec![false; n];
    while done.iter().any(|d| !d) {
        let policy_obs: Vec<f32> = match obs_norm {
            Some(norm) => norm.normalize(&obs),
            None => obs.iter().map(|&x| x as f32).collect(),
        };
        let actions: Vec<f64> =
            mode(&policy_obs, masks.as_deref()).iter().map(|&a| a as f64).collect();
        // Finished copies are stepped on (auto-reset) but no longer counted.
        let step = venv.step(&actions)?;
        for i in 0..n {
            if !done[i] {
                returns[i] += step.rewards[i];
                lengths[i] += 1;
                // The spec's time limit also ends episodes of envs that do not truncate
                // themselves (a user's env), so that evaluation always ends.
                done[i] = step.terminated[i]
                    || step.truncated[i]
                    || lengths[i] >= venv.spec().max_episode_steps;
            }
        }
        obs = step.obs;
        masks = step.masks;
    }
    Ok(EvalResult { returns, lengths })
}
