//! What a study records of a trial: its state, parameters and intermediate values.

use serde::{Deserialize, Serialize};

/// A trial's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrialState {
    /// A worker is running it.
    Running,
    /// Every seed ran to its end: the trial has its value.
    Complete,
    /// A pruner stopped it at an evaluation.
    Pruned,
    /// It failed (or was interrupted: see [`Trial::interrupted`]).
    Failed,
}

impl TrialState {
    /// Its name in the database and on screen.
    pub fn name(self) -> &'static str {
        match self {
            TrialState::Running => "running",
            TrialState::Complete => "complete",
            TrialState::Pruned => "pruned",
            TrialState::Failed => "failed",
        }
    }

    /// The state named `name`.
    pub fn from_name(name: &str) -> Option<TrialState> {
        [TrialState::Running, TrialState::Complete, TrialState::Pruned, TrialState::Failed]
            .into_iter()
            .find(|s| s.name() == name)
    }
}

/// One intermediate value: a run's evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The run's seed.
    pub seed: u64,
    /// Which evaluation of the run, from 1.
    pub eval_index: u32,
    /// Env steps trained at it.
    pub env_steps: u64,
    /// Its mean return.
    pub value: f64,
}

/// A parameter's value in a trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamValue {
    /// The config key.
    pub key: String,
    /// The sampler's internal value (the log for `loguniform`, the index for `choice`).
    pub internal: f64,
    /// The config value, TOML text.
    pub value: String,
}

/// A trial as the study database holds it.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// Its number, from 0.
    pub number: u64,
    /// Its state.
    pub state: TrialState,
    /// The objective (complete trials).
    pub value: Option<f64>,
    /// Why it failed.
    pub error: Option<String>,
    /// Failed by being stopped (Ctrl-C, or its worker killed) rather than by an error: such a
    /// trial does not count towards the study's number of trials, so another takes its place.
    pub interrupted: bool,
    /// Which worker ran it.
    pub worker: String,
    /// When it started and ended (UTC, `YYYY-MM-DD HH:MM:SS`).
    pub started_at: String,
    /// When it ended.
    pub finished_at: Option<String>,
    /// Its parameters, in the space's order.
    pub params: Vec<ParamValue>,
    /// Its intermediate values, in the order reported.
    pub reports: Vec<Report>,
}

impl Trial {
    /// Whether it counts towards the study's number of trials (all but the interrupted).
    pub fn counts(&self) -> bool {
        !self.interrupted
    }
}
