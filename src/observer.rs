//! Observers of training: what the loop tells at each rollout, logged update, evaluation and
//! checkpoint, with the numbers it logs, and how an observer asks the run to stop. The run's
//! own logs ([`crate::logger::RunLogger`]), the app's progress display and a user's observers
//! all see the same calls; [`StopAtReturn`] stops a run at a target return and [`LogLines`]
//! tells each evaluation as a log line.

use std::fmt;
use std::path::Path;

use crate::envs::EpisodeEnd;
use crate::run_dir::{CheckpointKind, EvalPoint, EvalRow, TrainRow};

/// A run starting (or resuming).
#[derive(Debug, Clone, Copy)]
pub struct RunStart<'a> {
    /// The run directory.
    pub run_dir: &'a Path,
    /// Env steps already trained (0 unless resumed).
    pub env_steps: u64,
    /// Env steps the run ends at: `train.total_steps` rounded up to whole rollouts.
    pub planned_steps: u64,
    /// Whether it continues from `last/`.
    pub resumed: bool,
}

/// A rollout collected, before the agent learns from it.
#[derive(Debug, Clone, Copy)]
pub struct RolloutEnd<'a> {
    /// Env steps trained once the agent has learnt from it.
    pub env_steps: u64,
    /// The episodes that ended in it.
    pub episodes: &'a [EpisodeEnd],
}

/// A checkpoint written (and in place).
#[derive(Debug, Clone, Copy)]
pub struct CheckpointSaved<'a> {
    /// Which one.
    pub kind: CheckpointKind,
    /// Its folder.
    pub path: &'a Path,
    /// Env steps trained by the agent it holds.
    pub env_steps: u64,
}

/// What an observer wants of the run.
#[derive(Debug, Clone, PartialEq)]
pub enum Signal {
    /// Go on.
    Continue,
    /// Stop at the next update boundary, as `TrainOptions::stop_after_steps` does: wait for
    /// the evaluation under way, write `last/` and return [`crate::TrainError::Stopped`].
    Stop(StopReason),
}

/// Why a run stopped before its end.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// `TrainOptions::stop` was set (by Ctrl-C in the app).
    Requested,
    /// `TrainOptions::stop_after_steps` was reached.
    StepLimit(u64),
    /// An evaluation reached the target return of [`StopAtReturn`].
    TargetReturn {
        /// The target.
        target: f64,
        /// The evaluation that reached it.
        point: EvalPoint,
    },
    /// An observer's own reason.
    Other(String),
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::Requested => write!(f, "a stop was requested"),
            StopReason::StepLimit(n) => write!(f, "stop after {n} env steps"),
            StopReason::TargetReturn { target, point } => write!(
                f,
                "the evaluation at {} env steps returned {} ≥ target {target}",
                point.env_steps, point.return_mean
            ),
            StopReason::Other(why) => f.write_str(why),
        }
    }
}

/// An observer that failed (its log could not be written, say): the run ends with
/// [`crate::TrainError::Observer`].
#[derive(Debug)]
pub struct ObserverError {
    /// What it was doing (a file it writes, for one).
    pub what: String,
    /// Why it failed.
    pub source: Box<dyn std::error::Error + Send + Sync>,
}

impl ObserverError {
    /// A failure at `what`.
    pub fn new(
        what: impl Into<String>,
        source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        ObserverError { what: what.into(), source: source.into() }
    }
}

impl fmt::Display for ObserverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.what, self.source)
    }
}

impl std::error::Error for ObserverError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&*self.source)
    }
}

/// What an observer's call gives back.
pub type Observed = Result<Signal, ObserverError>;

/// Watches a run of the training loop. Every method does nothing by default; each is called on
/// the training thread, in the order the run logs (resuming a stopped run, the evaluation the
/// stop waited for is told again where an uninterrupted run tells it).
pub trait Observer {
    /// The run starts or resumes.
    fn on_start(&mut self, _run: &RunStart<'_>) -> Observed {
        Ok(Signal::Continue)
    }

    /// A rollout was collected; the agent learns from it next.
    fn on_rollout(&mut self, _rollout: &RolloutEnd<'_>) -> Observed {
        Ok(Signal::Continue)
    }

    /// An update was logged (every `train.log_every` updates): its `train.csv` row.
    fn on_update(&mut self, _row: &TrainRow) -> Observed {
        Ok(Signal::Continue)
    }

    /// An evaluation was logged: its `eval.csv` row.
    fn on_eval(&mut self, _row: &EvalRow) -> Observed {
        Ok(Signal::Continue)
    }

    /// A checkpoint was written.
    fn on_checkpoint(&mut self, _saved: &CheckpointSaved<'_>) -> Observed {
        Ok(Signal::Continue)
    }
}

/// Stops the run at the first evaluation whose mean return is at or above a target (such as
/// the config's `train.target_return`, which on its own only records the step it is reached).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopAtReturn {
    target: f64,
}

impl StopAtReturn {
    /// Stops at `target`.
    pub fn new(target: f64) -> Self {
        StopAtReturn { target }
    }
}

impl Observer for StopAtReturn {
    fn on_eval(&mut self, row: &EvalRow) -> Observed {
        Ok(if row.point.return_mean >= self.target {
            Signal::Stop(StopReason::TargetReturn { target: self.target, point: row.point })
        } else {
            Signal::Continue
        })
    }
}

/// Tells each evaluation as a `tracing` info line: `eval at N steps: return M ± S over E
/// episodes`.
#[derive(Debug, Clone, Copy, Default)]
pub struct LogLines;

impl Observer for LogLines {
    fn on_eval(&mut self, row: &EvalRow) -> Observed {
        let EvalRow { point, episodes } = row;
        tracing::info!(
            "eval at {} steps: return {:.1} ± {:.1} over {episodes} episodes",
            point.env_steps,
            point.return_mean,
            point.return_std,
        );
        Ok(Signal::Continue)
    }
}
