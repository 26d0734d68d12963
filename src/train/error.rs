//! Why training stopped early, with the error of the layer below as its source.

use std::fmt;
use std::path::PathBuf;

use crate::agents::AgentError;
use crate::checkpoint::CheckpointError;
use crate::config::ConfigError;
use crate::envs::EnvError;
use crate::observer::{ObserverError, StopReason};
use crate::run_dir::RunDirError;

/// Why training stopped early.
#[derive(Debug)]
pub enum TrainError {
    /// The config does not fit the run (a value out of range, or buffers too large to fit).
    Config(ConfigError),
    /// The environment could not be built or started.
    Env(EnvError),
    /// The environment failed during training (a Python env raised, its worker died), with
    /// where the last good checkpoint is.
    EnvFailed { error: EnvError, env_steps: u64, last_good: Option<PathBuf> },
    /// An update failed (e.g. NaN), with where the last good checkpoint is.
    Agent { error: AgentError, env_steps: u64, last_good: Option<PathBuf> },
    /// A checkpoint could not be written or read.
    Checkpoint(CheckpointError),
    /// A log or summary file could not be written.
    Io { what: String, source: std::io::Error },
    /// A file of the run directory could not be written.
    RunDir(RunDirError),
    /// An observer failed (the run's own logs are one).
    Observer(ObserverError),
    /// The run cannot be resumed as asked (finished, or its config or env differ).
    Resume(String),
    /// A stop was requested ([`super::TrainOptions::stop`],
    /// [`super::TrainOptions::stop_after_steps`], an [`super::Observer`]): the run stopped at
    /// an update boundary after writing `checkpoint`, from which it resumes.
    Stopped { env_steps: u64, checkpoint: PathBuf, reason: StopReason },
}

impl fmt::Display for TrainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrainError::Config(e) => write!(f, "{e}"),
            TrainError::Env(e) => write!(f, "environment error: {e}"),
            TrainError::Agent { error, env_steps, last_good } => {
                write!(f, "{error} at env step {env_steps}")?;
                write_last_good(f, last_good)
            }
            TrainError::EnvFailed { error, env_steps, last_good } => {
                write!(f, "environment error at env step {env_steps}: {error}")?;
                write_last_good(f, last_good)
            }
            TrainError::Checkpoint(e) => write!(f, "checkpoint: {e}"),
            TrainError::Io { what, source } => write!(f, "{what}: {source}"),
            TrainError::RunDir(e) => write!(f, "{e}"),
            TrainError::Observer(e) => write!(f, "{e}"),
            TrainError::Resume(e) => write!(f, "cannot resume: {e}"),
            TrainError::Stopped { env_steps, checkpoint, reason } => write!(
                f,
                "stopped at env step {env_steps} ({reason}); checkpoint: {}",
                checkpoint.display()
            ),
        }
    }
}

fn write_last_good(f: &mut fmt::Formatter<'_>, last_good: &Option<PathBuf>) -> fmt::Result {
    match last_good {
        Some(dir) => write!(f, "; last good checkpoint: {}", dir.display()),
        None => write!(f, "; no checkpoint was written yet"),
    }
}

impl std::error::Error for TrainError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            TrainError::Config(e) => Some(e),
            TrainError::Env(e) | TrainError::EnvFailed { error: e, .. } => Some(e),
            TrainError::Agent { error, .. } => Some(error),
            TrainError::Checkpoint(e) => Some(e),
            TrainError::Io { source, .. } => Some(source),
            TrainError::RunDir(e) => Some(e),
            TrainError::Observer(e) => Some(e),
            TrainError::Resume(_) | TrainError::Stopped { .. } => None,
        }
    }
}

impl From<EnvError> for TrainError {
    fn from(e: EnvError) -> Self {
        TrainError::Env(e)
    }
}

impl From<CheckpointError> for TrainError {
    fn from(e: CheckpointError) -> Self {
        TrainError::Checkpoint(e)
    }
}

impl From<RunDirError> for TrainError {
    fn from(e: RunDirError) -> Self {
        TrainError::RunDir(e)
    }
}

impl From<ObserverError> for TrainError {
    fn from(e: ObserverError) -> Self {
        TrainError::Observer(e)
    }
}

impl From<ConfigError> for TrainError {
    fn from(e: ConfigError) -> Self {
        TrainError::Config(e)
    }
}

/// Maps an I/O error on `what` (a file or folder) to [`TrainError::Io`].
pub(super) fn io(what: &str) -> impl Fn(std::io::Error) -> TrainError + '_ {
    move |source| TrainError::Io { what: what.to_string(), source }
}

/// An env error during training, or a divergence where the policy (with finite but huge weights) produced a
/// NaN action, which the env refused.
pub(super) fn policy_failure(
    error: EnvError,
    env_steps: u64,
    last_good: &Option<PathBuf>,
) -> TrainError {
    match error {
        EnvError::NonFiniteAction { index, value, .. } => TrainError::Agent {
            error: AgentError::NonFinite(format!("the policy's action[{index}] is {value}")),
            env_steps,
            last_good: last_good.clone(),
        },
        error => TrainError::EnvFailed { error, env_steps, last_good: last_good.clone() },
    }
}
