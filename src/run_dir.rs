//! A run directory's files and their formats, written and read back by this module alone:
//! `config.toml`, `train.csv` ([`TrainRow`]), `eval.csv` ([`EvalRow`]), `summary.json`
//! ([`Summary`]) and where its checkpoints go (`last/`, `best/`, `checkpoints/step_N`).
//!
//! A value that is undefined for an update (`ep_return` and `ep_length` when no episode ended
//! in it) is an empty cell in `train.csv`. A file that does not read as this cinder writes it
//! (damaged, or from an older cinder) is an error naming the file, the line and the column or
//! key, never a default.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::Config;

/// The folder of one run and the paths of its files.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunDir {
    path: PathBuf,
}

/// Which of a run's checkpoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CheckpointKind {
    /// `last/`: the latest, which the run resumes from.
    Last,
    /// `best/`: the agent of the best evaluation so far.
    Best,
    /// `checkpoints/step_N`: the milestone of `train.checkpoint_steps` at N env steps.
    Milestone(u64),
}

impl RunDir {
    /// The run directory at `path` (nothing is read or created).
    pub fn new(path: impl Into<PathBuf>) -> Self {
        RunDir { path: path.into() }
    }

    /// The folder itself.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `config.toml`: the resolved config the run was trained with.
    pub fn config_toml(&self) -> PathBuf {
        self.path.join("config.toml")
    }

    /// `train.csv`: one [`TrainRow`] per logged update.
    pub fn train_csv(&self) -> PathBuf {
        self.path.join("train.csv")
    }

    /// `eval.csv`: one [`EvalRow`] per evaluation.
    pub fn eval_csv(&self) -> PathBuf {
        self.path.join("eval.csv")
    }

    /// `summary.json`, written when the run has finished.
    pub fn summary_json(&self) -> PathBuf {
        self.path.join("summary.json")
    }

    /// The folder of a checkpoint.
    pub fn checkpoint(&self, kind: CheckpointKind) -> PathBuf {
        match kind {
            CheckpointKind::Last => self.path.join("last"),
            CheckpointKind::Best => self.path.join("best"),
            CheckpointKind::Milestone(step) => {
                self.path.join("checkpoints").join(format!("step_{step}"))
            }
        }
    }

    /// `last/`.
    pub fn last(&self) -> PathBuf {
        self.checkpoint(CheckpointKind::Last)
    }

    /// `best/`.
    pub fn best(&self) -> PathBuf {
        self.checkpoint(CheckpointKind::Best)
    }

    /// Writes `config.toml`.
    pub fn write_config(&self, config: &Config) -> Result<(), RunDirError> {
        let path = self.config_toml();
        std::fs::write(&path, config.to_toml()).map_err(|source| RunDirError::Io { path, source })
    }

    /// Whether `summary.json` is there (the run has finished).
    pub fn is_finished(&self) -> bool {
        self.summary_json().is_file()
    }

    /// Writes `summary.json`.
    pub fn write_summary(&self, summary: &Summary) -> Result<(), RunDirError> {
        let path = self.summary_json();
        // A struct of numbers, strings and options always serialises.
        let json = serde_json::to_string_pretty(summary).unwrap_or_default();
        std::fs::write(&path, json + "\n").map_err(|source| RunDirError::Io { path, source })
    }

    /// Reads `summary.json`.
    pub fn read_summary(&self) -> Result<Summary, RunDirError> {
        let path = self.summary_json();
        let text = read(&path)?;
        serde_json::from_str(&text).map_err(|source| RunDirError::Json { path, source })
    }

    /// Reads `eval.csv`.
    pub fn read_eval(&self) -> Result<Vec<EvalRow>, RunDirError> {
        let path = self.eval_csv();
        let text = read(&path)?;
        let mut lines = text.lines();
        let header = lines.next().unwrap_or("");
        if header != EvalRow::HEADER {
            let reason = format!("the header is {header:?}, expected {:?}", EvalRow::HEADER);
            return Err(RunDirError::Csv { path, line: 1, column: None, reason });
        }
        lines
            .enumerate()
            .map(|(i, line)| EvalRow::from_cells(Cells::new(&path, i + 2, line)))
            .collect()
    }

    /// Reads `train.csv`.
    pub fn read_train(&self) -> Result<TrainLog, RunDirError> {
        let path = self.train_csv();
        let text = read(&path)?;
        let mut lines = text.lines();
        let columns: Vec<String> =
            lines.next().unwrap_or("").split(',').map(String::from).collect();
        let stats = TrainRow::stat_columns(&columns).ok_or_else(|| RunDirError::Csv {
            path: path.clone(),
            line: 1,
            column: None,
            reason: format!(
                "the columns are {}, expected env_steps,wall_s,sps,...,ep_return,ep_length",
                columns.join(",")
            ),
        })?;
        let rows = lines
            .enumerate()
            .map(|(i, line)| TrainRow::from_cells(Cells::new(&path, i + 2, line), stats))
            .collect::<Result<_, _>>()?;
        Ok(TrainLog { columns, rows })
    }
}

fn read(path: &Path) -> Result<String, RunDirError> {
    std::fs::read_to_string(path).map_err(|source| RunDirError::Io { path: path.into(), source })
}

/// Why a run directory's file could not be read or written.
#[derive(Debug)]
pub enum RunDirError {
    /// The file could not be read or written.
    Io { path: PathBuf, source: std::io::Error },
    /// A CSV line does not read as its row: `line` counts from 1 (the header), `column` names
    /// the cell where one is at fault.
    Csv { path: PathBuf, line: usize, column: Option<String>, reason: String },
    /// `summary.json` does not read as a [`Summary`] (the error names the line, column and key).
    Json { path: PathBuf, source: serde_json::Error },
}

impl fmt::Display for RunDirError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunDirError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            RunDirError::Csv { path, line, column: Some(column), reason } => {
                write!(f, "{}: line {line}, column {column}: {reason}", path.display())
            }
            RunDirError::Csv { path, line, column: None, reason } => {
                write!(f, "{}: line {line}: {reason}", path.display())
            }
            RunDirError::Json { path, source } => write!(f, "{}: {source}", path.display()),
        }
    }
}

impl std::error::Error for RunDirError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            RunDirError::Io { source, .. } => Some(source),
            RunDirError::Json { source, .. } => Some(source),
            RunDirError::Csv { .. } => None,
        }
    }
}

/// The cells of one CSV line, read in order, with where they are for errors.
struct Cells<'a> {
    path: &'a Path,
    line: usize,
    cells: std::str::Split<'a, char>,
}

impl<'a> Cells<'a> {
    fn new(path: &'a Path, line: usize, text: &'a str) -> Self {
        Cells { path, line, cells: text.split(',') }
    }

    fn error(&self, column: Option<&str>, reason: String) -> RunDirError {
        let (path, line, column) = (self.path.to_path_buf(), self.line, column.map(String::from));
        RunDirError::Csv { path, line, column, reason }
    }

    /// The next cell, named `column`, parsed as `T`.
    fn next<T: std::str::FromStr>(&mut self, column: &str) -> Result<T, RunDirError> {
        let cell = self.cells.next().ok_or_else(|| self.error(Some(column), "missing".into()))?;
        cell.parse().map_err(|_| self.error(Some(column), format!("{cell:?} is not a number")))
    }

    /// The next cell as a value that may be undefined (an empty cell).
    fn next_value(&mut self, column: &str) -> Result<Option<f64>, RunDirError> {
        match self.cells.clone().next() {
            Some("") => {
                self.cells.next();
                Ok(None)
            }
            _ => self.next(column).map(Some),
        }
    }

    /// Ends the line: no cell may be left.
    fn end(mut self, columns: usize) -> Result<(), RunDirError> {
        match self.cells.next() {
            None => Ok(()),
            Some(_) => Err(self.error(None, format!("more than the header's {columns} cells"))),
        }
    }
}

/// Shortest round-trip text of a value (Rust's `Display` for f64); an undefined value is an
/// empty cell.
fn cell(v: Option<f64>) -> String {
    v.filter(|v| !v.is_nan()).map_or(String::new(), |v| format!("{v}"))
}

/// One evaluation point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EvalPoint {
    /// Env steps trained.
    pub env_steps: u64,
    /// Mean return.
    pub return_mean: f64,
    /// Std of the returns.
    pub return_std: f64,
}

/// An evaluation's `eval.csv` row.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalRow {
    /// Its step and returns.
    pub point: EvalPoint,
    /// Episodes played.
    pub episodes: usize,
}

impl EvalRow {
    /// The header of `eval.csv`.
    pub const HEADER: &str = "env_steps,return_mean,return_std,episodes";

    /// The row as an `eval.csv` line (without its newline).
    pub fn to_csv(&self) -> String {
        let p = &self.point;
        let (mean, std) = (cell(Some(p.return_mean)), cell(Some(p.return_std)));
        format!("{},{mean},{std},{}", p.env_steps, self.episodes)
    }

    fn from_cells(mut cells: Cells<'_>) -> Result<Self, RunDirError> {
        let env_steps = cells.next("env_steps")?;
        let return_mean = cells.next_value("return_mean")?.unwrap_or(f64::NAN);
        let return_std = cells.next_value("return_std")?.unwrap_or(f64::NAN);
        let episodes = cells.next("episodes")?;
        cells.end(4)?;
        Ok(EvalRow { point: EvalPoint { env_steps, return_mean, return_std }, episodes })
    }
}

/// An update's `train.csv` row: `env_steps,wall_s,sps`, the agent's statistics in its order
/// ([`crate::agents::UpdateStats`]), then `ep_return,ep_length`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainRow {
    /// Env steps trained after the update.
    pub env_steps: u64,
    /// Wall time of the run so far, over all its sessions.
    pub wall_s: f64,
    /// Env steps per second of wall time.
    pub sps: f64,
    /// The agent's statistics of the update, by name (NaN when undefined).
    pub stats: Vec<(String, f64)>,
    /// Mean return of the episodes that ended in the rollout (None if none did).
    pub ep_return: Option<f64>,
    /// Their mean length.
    pub ep_length: Option<f64>,
}

/// `train.csv` as read back.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainLog {
    /// The header's column names, `env_steps` first.
    pub columns: Vec<String>,
    /// The rows.
    pub rows: Vec<TrainRow>,
}

impl TrainRow {
    /// The columns after `env_steps` with their values, in the file's order (None: undefined).
    pub fn values(&self) -> Vec<(&str, Option<f64>)> {
        let defined = |v: f64| Some(v).filter(|v| !v.is_nan());
        let mut values = vec![("wall_s", Some(self.wall_s)), ("sps", Some(self.sps))];
        values.extend(self.stats.iter().map(|(k, v)| (k.as_str(), defined(*v))));
        values.extend([("ep_return", self.ep_return), ("ep_length", self.ep_length)]);
        values
    }

    /// The value of `column` (None if undefined in this row, or no such column).
    pub fn get(&self, column: &str) -> Option<f64> {
        self.values().into_iter().find(|(k, _)| *k == column).and_then(|(_, v)| v)
    }

    /// The header line of a `train.csv` of rows like this one.
    pub fn header(&self) -> String {
        let names = self.values().into_iter().map(|(k, _)| k);
        std::iter::once("env_steps").chain(names).collect::<Vec<_>>().join(",")
    }

    /// The row as a `train.csv` line (without its newline).
    pub fn to_csv(&self) -> String {
        let cells = self.values().into_iter().map(|(_, v)| cell(v));
        std::iter::once(self.env_steps.to_string()).chain(cells).collect::<Vec<_>>().join(",")
    }

    /// The statistics' names of a `train.csv` header, if it is one.
    fn stat_columns(columns: &[String]) -> Option<&[String]> {
        let n = columns.len();
        let fixed = n >= 5
            && columns[..3] == ["env_steps", "wall_s", "sps"]
            && columns[n - 2..] == ["ep_return", "ep_length"];
        fixed.then(|| &columns[3..n - 2])
    }

    fn from_cells(mut cells: Cells<'_>, stat_names: &[String]) -> Result<Self, RunDirError> {
        let env_steps = cells.next("env_steps")?;
        let wall_s = cells.next("wall_s")?;
        let sps = cells.next("sps")?;
        let mut stats = Vec::with_capacity(stat_names.len());
        for name in stat_names {
            stats.push((name.clone(), cells.next_value(name)?.unwrap_or(f64::NAN)));
        }
        let ep_return = cells.next_value("ep_return")?;
        let ep_length = cells.next_value("ep_length")?;
        cells.end(stat_names.len() + 5)?;
        Ok(TrainRow { env_steps, wall_s, sps, stats, ep_return, ep_length })
    }
}

/// Seconds spent in each part of training.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TimeBreakdown {
    /// Stepping the training envs.
    pub env_s: f64,
    /// Policy inference during rollouts (and normalisation, bookkeeping).
    pub inference_s: f64,
    /// Gradient updates.
    pub update_s: f64,
    /// Evaluation episodes, on the evaluation thread (or the training thread, for an agent
    /// without [`crate::agents::Agent::policy_snapshot`]).
    pub eval_s: f64,
    /// Training held up by evaluation: waiting for the evaluation thread's result, or all of an
    /// evaluation run on the training thread. What evaluation still costs the run's wall time.
    /// (Absent from runs written before evaluation had its own thread.)
    #[serde(default)]
    pub eval_wait_s: f64,
    /// Checkpoints and logs.
    pub io_s: f64,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Env id.
    pub env: String,
    /// Algorithm.
    pub algo: String,
    /// Run seed.
    pub seed: u64,
    /// Env steps trained.
    pub env_steps: u64,
    /// Updates done.
    pub updates: u64,
    /// Wall time of the whole run.
    pub wall_s: f64,
    /// Env steps per second of wall time, less the time training was held up by evaluation
    /// (`time.eval_wait_s`).
    pub train_sps: f64,
    /// Where the time went.
    pub time: TimeBreakdown,
    /// Best evaluation.
    pub best_eval: Option<EvalPoint>,
    /// Last evaluation.
    pub final_eval: Option<EvalPoint>,
    /// The config's target return.
    pub target_return: Option<f64>,
    /// Env step of the first evaluation at or above the target.
    pub first_step_at_target: Option<u64>,
}
