//! A run's logs: `train.csv` (one row per logged update), `eval.csv`
//! (`env_steps,return_mean,return_std,episodes`) and TensorBoard scalars of both
//! (`train/<name>`, `eval/<name>`). A value that is undefined for an update (`ep_return` and
//! `ep_length` when no episode ended in it) is an empty cell in `train.csv` and no scalar in
//! TensorBoard.

pub mod tensorboard;

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};
use tensorboard::EventWriter;

/// Writes a run's CSV and TensorBoard logs.
pub struct RunLogger {
    train_csv: BufWriter<File>,
    train_columns: Option<Vec<String>>,
    eval_csv: BufWriter<File>,
    events: EventWriter,
}

/// Header of `eval.csv`.
pub const EVAL_HEADER: &str = "env_steps,return_mean,return_std,episodes";

/// How long each log file was at a checkpoint, so that a resumed run cuts off what was logged
/// after it (an interrupted run may have logged evaluations past its last checkpoint).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogLengths {
    /// Bytes of `train.csv`.
    pub train_csv: u64,
    /// Bytes of `eval.csv`.
    pub eval_csv: u64,
    /// The TensorBoard event file's name in the run directory.
    pub events_file: String,
    /// Its bytes.
    pub events: u64,
}

impl RunLogger {
    /// Creates the log files of a new run in `dir`.
    pub fn create(dir: &Path) -> io::Result<Self> {
        let create = |name: &str| File::create(dir.join(name)).map(BufWriter::new);
        let train_csv = create("train.csv")?;
        let mut eval_csv = create("eval.csv")?;
        writeln!(eval_csv, "{EVAL_HEADER}")?;
        Ok(RunLogger {
            train_csv,
            train_columns: None,
            eval_csv,
            events: EventWriter::create(dir)?,
        })
    }

    /// Reopens the logs of a run in `dir` to append to them, first cut back to `lengths`.
    pub fn resume(dir: &Path, lengths: &LogLengths) -> io::Result<Self> {
        let reopen = |name: &str, len: u64| -> io::Result<File> {
            let path = dir.join(name);
            let file = std::fs::OpenOptions::new()
                .append(true)
                .open(&path)
                .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
            let found = file.metadata()?.len();
            if found < len {
                return Err(io::Error::other(format!(
                    "{} is shorter ({found} bytes) than at the checkpoint ({len} bytes): \
                     it is not this run's log",
                    path.display()
                )));
            }
            file.set_len(len)?;
            Ok(file)
        };
        let train_csv = reopen("train.csv", lengths.train_csv)?;
        let eval_csv = reopen("eval.csv", lengths.eval_csv)?;
        let events = reopen(&lengths.events_file, lengths.events)?;
        let header =
            std::fs::read_to_string(dir.join("train.csv"))?.lines().next().map(String::from);
        Ok(RunLogger {
            train_csv: BufWriter::new(train_csv),
            train_columns: header.map(|h| h.split(',').map(String::from).collect()),
            eval_csv: BufWriter::new(eval_csv),
            events: EventWriter::append(dir.join(&lengths.events_file), events),
        })
    }

    /// Flushes the logs and returns their lengths, for a checkpoint.
    pub fn lengths(&mut self) -> io::Result<LogLengths> {
        self.flush()?;
        let events = self.events.path();
        Ok(LogLengths {
            train_csv: self.train_csv.get_ref().metadata()?.len(),
            eval_csv: self.eval_csv.get_ref().metadata()?.len(),
            events_file: events
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            events: std::fs::metadata(events)?.len(),
        })
    }

    /// Logs one update's values (the first call fixes the CSV's columns).
    pub fn train(&mut self, env_steps: u64, values: &[(&str, f64)]) -> io::Result<()> {
        let columns: Vec<String> = std::iter::once("env_steps".to_string())
            .chain(values.iter().map(|(k, _)| k.to_string()))
            .collect();
        match &self.train_columns {
            None => {
                writeln!(self.train_csv, "{}", columns.join(","))?;
                self.train_columns = Some(columns);
            }
            Some(existing) if *existing != columns => {
                return Err(io::Error::other(format!(
                    "train.csv columns changed: {} vs {}",
                    existing.join(","),
                    columns.join(",")
                )));
            }
            Some(_) => {}
        }
        let row: Vec<String> = std::iter::once(env_steps.to_string())
            .chain(values.iter().map(|(_, v)| fmt_f64(*v)))
            .collect();
        writeln!(self.train_csv, "{}", row.join(","))?;
        let scalars: Vec<(String, f64)> = values
            .iter()
            .filter(|(_, v)| !v.is_nan())
            .map(|(k, v)| (format!("train/{k}"), *v))
            .collect();
        self.events.scalars(env_steps, &scalars)
    }

    /// Logs one evaluation.
    pub fn eval(&mut self, env_steps: u64, mean: f64, std: f64, episodes: usize) -> io::Result<()> {
        writeln!(self.eval_csv, "{env_steps},{},{},{episodes}", fmt_f64(mean), fmt_f64(std))?;
        self.events.scalars(
            env_steps,
            &[("eval/return_mean".into(), mean), ("eval/return_std".into(), std)],
        )
    }

    /// Flushes all files.
    pub fn flush(&mut self) -> io::Result<()> {
        self.train_csv.flush()?;
        self.eval_csv.flush()?;
        self.events.flush()
    }
}

/// Shortest round-trip text of a value (Rust's `Display` for f64); an undefined value (NaN:
/// e.g. `ep_return` of an update in which no episode ended) is an empty cell.
fn fmt_f64(v: f64) -> String {
    if v.is_nan() { String::new() } else { format!("{v}") }
}
