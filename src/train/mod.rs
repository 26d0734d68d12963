//! The training loop both algorithms share (as Stable-Baselines3's `OnPolicyAlgorithm.learn`):
//! collect a rollout, let the agent learn from it, log, evaluate, checkpoint; repeat.
//!
//! [`train`] runs a config on the built-in env and agent it names; [`train_with`] runs any
//! [`Agent`] on any env copies. Both tell what happens to [`Observer`]s, which may stop the run.

mod error;
mod evaluation;
mod run;

pub use crate::observer::{
    CheckpointSaved, LogLines, Observed, Observer, ObserverError, RolloutEnd, RunStart, Signal,
    StopAtReturn, StopReason,
};
pub use crate::run_dir::Summary;
pub use error::TrainError;

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::agents::Agent;
use crate::buffer::Rollout;
use crate::checks::Checks;
use crate::config::{Config, ConfigError};
use crate::envs::{EnvError, EnvSpec, VecEnv};
use crate::seeding::{Stream, stream_seed};
use run::Run;

/// Builds `n` copies of the configured built-in env as a [`VecEnv`].
pub fn build_venv(config: &Config, n: usize) -> Result<VecEnv, EnvError> {
    VecEnv::new(config.env.make_copies(n)?, config.env.resolved_threads())
}

/// The threads stepping a run's evaluation copies: evaluation in the background runs beside
/// training, so it gets the threads of `env.threads` that the training copies leave (a copy is
/// stepped by one thread at a time), and at least one; inline, it has them all. Results do not
/// depend on it.
fn eval_threads(config: &Config) -> usize {
    let threads = config.env.resolved_threads();
    if !config.eval.background {
        return threads;
    }
    threads.saturating_sub(threads.min(config.env.n_envs)).max(1)
}

/// The evaluation seed of a run: every evaluation of the run, and `cinder eval` of its
/// checkpoints, plays the episodes this seed starts.
pub fn eval_seed(config: &Config) -> u64 {
    stream_seed(config.train.seed, Stream::EvalEnvs)
}

/// How a run is carried out.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// The run directory (created if missing; must hold no earlier run unless `resume`).
    pub run_dir: PathBuf,
    /// Continue the run in `run_dir` from its `last/` checkpoint. The config must be the one
    /// the run was trained with, except `train.total_steps`, which may grow.
    pub resume: bool,
    /// Stop at the first update boundary at or after this many env steps, as on `stop`.
    pub stop_after_steps: Option<u64>,
    /// Checked once per update: when set, training stops after waiting for the evaluation
    /// under way and writing `last/` ([`TrainError::Stopped`]). A Ctrl-C handler sets it.
    pub stop: Option<Arc<AtomicBool>>,
}

impl TrainOptions {
    /// A new run in `run_dir`, trained to its end.
    pub fn new(run_dir: impl Into<PathBuf>) -> Self {
        TrainOptions { run_dir: run_dir.into(), resume: false, stop_after_steps: None, stop: None }
    }

    /// Why the run should stop at `env_steps`, if it should.
    fn stop_reason(&self, env_steps: u64) -> Option<StopReason> {
        if self.stop.as_ref().is_some_and(|flag| flag.load(Ordering::Relaxed)) {
            return Some(StopReason::Requested);
        }
        self.stop_after_steps.filter(|&n| env_steps >= n).map(StopReason::StepLimit)
    }
}

/// Trains per `config` on the built-in env and agent it names, writing logs, checkpoints and
/// `summary.json` into the run directory, and telling `observers` (after the run's own logs,
/// in their order) what happens; any of them may stop the run.
pub fn train(
    config: &Config,
    options: &TrainOptions,
    observers: &mut [&mut dyn Observer],
) -> Result<Summary, TrainError> {
    config.validate("config")?;
    config.check_builtin_env("config")?;
    // One copy first: its spec sizes the buffers, which are checked before the rest is built.
    let spec = config.env.make_copies(1)?.remove(0).spec().clone();
    check_net_fits(config, &spec, "config")?;
    check_memory(config.agent.n_steps(), config.env.n_envs, config.eval.episodes, &spec)?;
    let venv = build_venv(config, config.env.n_envs)?;
    let eval_venv =
        VecEnv::new(config.env.make_copies(config.eval.episodes)?, eval_threads(config))?;
    let mut agent = config.agent.build(&spec, &config.nn, config.train.seed);
    run_checked(config, options, observers, agent.as_mut(), venv, eval_venv)
}

/// Trains `agent` on given env copies: `venv` for training (its length is the number of envs
/// used, whatever `config.env` says) and `eval_venv` for evaluation (one episode per copy).
/// This is the entry point for agents and environments defined outside cinder: of `config`,
/// the `[train]` and `[eval]` sections are read, `[env]` and `[agent]` are only recorded in
/// the run's `config.toml` (the rollout length and γ come from the agent). Resuming
/// (`options.resume`) loads `agent` from the run's `last/` and needs envs that implement
/// [`crate::envs::Env::snapshot`]. `observers` are told what happens, as by [`train`].
pub fn train_with(
    config: &Config,
    options: &TrainOptions,
    observers: &mut [&mut dyn Observer],
    agent: &mut dyn Agent,
    venv: VecEnv,
    eval_venv: VecEnv,
) -> Result<Summary, TrainError> {
    let source = "config given to train_with";
    let mut as_run = config.clone();
    as_run.env.n_envs = venv.len();
    as_run.validate(source)?;
    if eval_venv.spec() != venv.spec() {
        return Err(TrainError::Env(EnvError::Setup(format!(
            "the evaluation envs ({}) differ from the training envs ({})",
            eval_venv.spec().id,
            venv.spec().id
        ))));
    }
    check_net_fits(config, venv.spec(), source)?;
    check_memory(agent.n_steps(), venv.len(), eval_venv.len(), venv.spec())?;
    run_checked(config, options, observers, agent, venv, eval_venv)
}

/// Refuses `[nn]` keys that only a Gaussian policy has, for an env of discrete actions.
fn check_net_fits(config: &Config, spec: &EnvSpec, source: &str) -> Result<(), ConfigError> {
    let mut nn = Checks::new(source, "nn");
    if spec.action_space.is_discrete() {
        let allowed = format!(
            "false (a key of Box actions; {}'s actions are {})",
            spec.id, spec.action_space
        );
        nn.check(!config.nn.squash_mean, "squash_mean", config.nn.squash_mean, &allowed);
        nn.check(!config.nn.sde, "sde", config.nn.sde, &allowed);
    }
    nn.into_result()
}

/// Starts or resumes the run, once the config, envs and sizes have been checked.
fn run_checked(
    config: &Config,
    options: &TrainOptions,
    observers: &mut [&mut dyn Observer],
    agent: &mut dyn Agent,
    venv: VecEnv,
    eval_venv: VecEnv,
) -> Result<Summary, TrainError> {
    let run = if options.resume {
        Run::resume(config, options, agent, venv, eval_venv)?
    } else {
        Run::start(config, options, agent, venv, eval_venv)?
    };
    run.run(observers)
}

/// Refuses a run whose rollout buffers cannot fit in the memory available, before anything
/// of that size is allocated.
fn check_memory(
    n_steps: usize,
    n_envs: usize,
    eval_envs: usize,
    spec: &EnvSpec,
) -> Result<(), ConfigError> {
    // Each env copy holds at least its observations and the VecEnv's per-copy state.
    let per_copy = (spec.obs_dim as u64 * 8 * 4).saturating_add(1024);
    let need = Rollout::bytes_needed(
        n_steps,
        n_envs,
        spec.obs_dim,
        spec.act_dim(),
        spec.action_space.mask_len().unwrap_or(0),
    )
    .saturating_add(per_copy.saturating_mul(n_envs.saturating_add(eval_envs) as u64));
    let Some(available) = crate::memory::available_bytes() else {
        return Ok(());
    };
    if need <= available {
        return Ok(());
    }
    Err(ConfigError::TooLarge {
        what: format!(
            "{n_envs} copies of {} (plus {eval_envs} for evaluation) × n_steps = {n_steps}",
            spec.id
        ),
        need_bytes: need,
        available_bytes: available,
    })
}
