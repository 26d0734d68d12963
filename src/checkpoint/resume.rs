//! What a run's `last/` checkpoint holds beyond the agent: the loop's counters and records,
//! the training envs' states and the log lengths, so that a resumed run continues exactly as
//! if it had never stopped.

use serde::{Deserialize, Serialize};

use crate::collector::CollectorState;
use crate::logger::LogLengths;
use crate::run_dir::{EvalPoint, EvalRow, TimeBreakdown};

/// Where the training loop is, between two updates.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoopState {
    /// Env steps trained.
    pub env_steps: u64,
    /// Updates done.
    pub updates: u64,
    /// The next periodic evaluation runs at the first update boundary at or after this step.
    pub next_eval: u64,
    /// Index, in the sorted `train.checkpoint_steps`, of the next milestone to write.
    pub next_milestone: usize,
    /// Best evaluation so far.
    pub best_eval: Option<EvalPoint>,
    /// Last evaluation.
    pub last_eval: Option<EvalPoint>,
    /// Env step of the first evaluation at or above the target.
    pub first_step_at_target: Option<u64>,
    /// An evaluation taken (recorded in the fields above, its `best/` decided) whose row is not
    /// logged yet: a stop takes the evaluation under way, and the resumed run logs its row at
    /// the next evaluation point, where an uninterrupted run logs it. (Absent when none.)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unlogged_eval: Option<EvalRow>,
    /// Wall time of the run so far, over all its sessions.
    pub wall_s: f64,
    /// Where that time went.
    pub time: TimeBreakdown,
}

impl LoopState {
    /// Whether the run has trained its `total_steps` and evaluated the result.
    pub(crate) fn is_finished(&self, total_steps: u64) -> bool {
        self.env_steps >= total_steps
            && self.last_eval.is_some_and(|e| e.env_steps == self.env_steps)
    }
}

/// `resume.json` of `last/`: with the agent and normalisers, everything a resumed run needs to
/// continue exactly as if it had never stopped.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResumeState {
    /// The loop's counters and records.
    pub loop_state: LoopState,
    /// The training envs and their current observations.
    pub collector: CollectorState,
    /// The log lengths to cut back to (rows logged after the checkpoint are dropped).
    pub logs: LogLengths,
}
