//! Where a study lives: the [`Storage`] trait, which the study's workers go through for every
//! read and write: [`super::sqlite::SqliteStorage`] (one machine) and
//! [`super::postgres::PostgresStorage`] (workers on several machines).

use std::fmt;

use super::settings::StudySettings;
use super::trial::{ParamValue, Report, Trial, TrialState};

/// A storage failure, as one line.
#[derive(Debug, Clone, PartialEq)]
pub struct StorageError(pub String);

impl fmt::Display for StorageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for StorageError {}

/// A study's database. Each call is one transaction; several workers (threads, or later
/// processes on several machines) may call at once.
pub trait Storage: Send + Sync {
    /// The study's settings, if the study exists.
    fn settings(&self) -> Result<Option<StudySettings>, StorageError>;

    /// Records a new study's settings.
    fn create_study(&self, settings: &StudySettings) -> Result<(), StorageError>;

    /// The number of trials the study is to have (the last command's `--trials`), if set.
    fn target(&self) -> Result<Option<u64>, StorageError>;

    /// Sets it.
    fn set_target(&self, n_trials: u64) -> Result<(), StorageError>;

    /// The running trials, with their workers and heartbeats.
    fn running(&self) -> Result<Vec<Running>, StorageError>;

    /// Marks those of `trials` still running failed and interrupted, with `why` (their workers
    /// are gone). Returns how many it marked.
    fn fail_interrupted(&self, trials: &[u64], why: &str) -> Result<usize, StorageError>;

    /// Records that `trials` are still being run, at `unix_time` (seconds).
    fn heartbeat(&self, trials: &[u64], unix_time: f64) -> Result<(), StorageError>;

    /// Starts the next trial, as `worker` at `unix_time`, if fewer than `n_trials` trials count
    /// (see [`Trial::counts`]) or run; returns its number.
    fn claim_trial(
        &self,
        n_trials: u64,
        worker: &str,
        unix_time: f64,
    ) -> Result<Option<u64>, StorageError>;

    /// Records a trial's parameters.
    fn set_params(&self, trial: u64, params: &[ParamValue]) -> Result<(), StorageError>;

    /// Records an intermediate value.
    fn report(&self, trial: u64, report: &Report) -> Result<(), StorageError>;

    /// Ends a trial in `state` (complete, pruned or failed) if it is still running; false if
    /// it is not (marked lost meanwhile, and replaced), which leaves it as it is.
    fn finish(&self, trial: u64, end: &TrialEnd) -> Result<bool, StorageError>;

    /// Every trial, by number, with its parameters and intermediate values.
    fn trials(&self) -> Result<Vec<Trial>, StorageError>;
}

/// How a trial ended.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialEnd {
    /// Complete, pruned or failed.
    pub state: TrialState,
    /// The objective.
    pub value: Option<f64>,
    /// Why it failed.
    pub error: Option<String>,
    /// Whether it was stopped rather than failing.
    pub interrupted: bool,
}

/// A running trial, as [`Storage::running`] gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct Running {
    /// Its number.
    pub number: u64,
    /// Its worker, `host:pid:thread`.
    pub worker: String,
    /// Its last heartbeat (Unix seconds, by its worker's clock).
    pub heartbeat: f64,
}

/// The settings as the rows of a key/value table (each value JSON), as both databases keep them.
pub(super) fn settings_rows(
    settings: &StudySettings,
) -> Result<Vec<(String, String)>, StorageError> {
    match serde_json::to_value(settings) {
        Ok(serde_json::Value::Object(object)) => {
            Ok(object.into_iter().map(|(k, v)| (k, v.to_string())).collect())
        }
        _ => Err(StorageError("the study's settings do not serialise".into())),
    }
}

/// The settings from those rows; `None` for none (no study yet).
pub(super) fn settings_from_rows(
    rows: Vec<(String, String)>,
) -> Result<Option<StudySettings>, StorageError> {
    if rows.is_empty() {
        return Ok(None);
    }
    let mut object = serde_json::Map::new();
    for (key, value) in rows {
        let value = serde_json::from_str(&value)
            .map_err(|j| StorageError(format!("study setting {key}: {j}")))?;
        object.insert(key, value);
    }
    serde_json::from_value(serde_json::Value::Object(object))
        .map(Some)
        .map_err(|j| StorageError(format!("the study's settings: {j}")))
}

/// Puts each trial's parameters (in position order) and intermediate values (in the order
/// reported) into `trials` (sorted by number).
pub(super) fn assemble(
    trials: &mut [Trial],
    params: Vec<(u64, ParamValue)>,
    reports: Vec<(u64, Report)>,
) {
    let index =
        |trials: &[Trial], number: u64| trials.binary_search_by_key(&number, |t| t.number).ok();
    for (number, p) in params {
        if let Some(i) = index(trials, number) {
            trials[i].params.push(p);
        }
    }
    for (number, r) in reports {
        if let Some(i) = index(trials, number) {
            trials[i].reports.push(r);
        }
    }
}

/// The trial state stored as `name` (the schemas allow only the four names).
pub(super) fn state_named(name: &str) -> TrialState {
    TrialState::from_name(name).unwrap_or(TrialState::Failed)
}
