//! A run's logs, as an [`Observer`] of its training: `train.csv` and `eval.csv` (their rows
//! as [`crate::run_dir`] writes them) and TensorBoard scalars of both (`train/<name>`,
//! `eval/<name>`); a value undefined for an update is no scalar in TensorBoard. The training
//! loop also asks it for its files' lengths, which a resumed run cuts them back to.

pub mod tensorboard;

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use tensorboard::EventWriter;

use crate::observer::{Observed, Observer, ObserverError, Signal};
use crate::run_dir::{EvalRow, RunDir, TrainRow};

/// Writes a run's CSV and TensorBoard logs.
pub struct RunLogger {
    train_csv: BufWriter<File>,
    /// The header of `train.csv`, once written.
    train_header: Option<String>,
    eval_csv: BufWriter<File>,
    events: EventWriter,
}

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
        let run = RunDir::new(dir);
        let train_csv = File::create(run.train_csv()).map(BufWriter::new)?;
        let mut eval_csv = File::create(run.eval_csv()).map(BufWriter::new)?;
        writeln!(eval_csv, "{}", EvalRow::HEADER)?;
        Ok(RunLogger { train_csv, train_header: None, eval_csv, events: EventWriter::create(dir)? })
    }

    /// Reopens the logs of a run in `dir` to append to them, first cut back to `lengths`.
    pub fn resume(dir: &Path, lengths: &LogLengths) -> io::Result<Self> {
        let run = RunDir::new(dir);
        let reopen = |path: PathBuf, len: u64| -> io::Result<File> {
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
        let train_csv = reopen(run.train_csv(), lengths.train_csv)?;
        let eval_csv = reopen(run.eval_csv(), lengths.eval_csv)?;
        let events = reopen(dir.join(&lengths.events_file), lengths.events)?;
        let header = std::fs::read_to_string(run.train_csv())?.lines().next().map(String::from);
        Ok(RunLogger {
            train_csv: BufWriter::new(train_csv),
            train_header: header,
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

    /// Logs one update's row (the first row fixes the CSV's columns).
    pub fn train(&mut self, row: &TrainRow) -> io::Result<()> {
        let header = row.header();
        match &self.train_header {
            None => {
                writeln!(self.train_csv, "{header}")?;
                self.train_header = Some(header);
            }
            Some(existing) if *existing != header => {
                return Err(io::Error::other(format!(
                    "train.csv columns changed: {existing} vs {header}"
                )));
            }
            Some(_) => {}
        }
        writeln!(self.train_csv, "{}", row.to_csv())?;
        let scalars: Vec<(String, f64)> = row
            .values()
            .into_iter()
            .filter_map(|(k, v)| Some((format!("train/{k}"), v?)))
            .collect();
        self.events.scalars(row.env_steps, &scalars)
    }

    /// Logs one evaluation.
    pub fn eval(&mut self, row: &EvalRow) -> io::Result<()> {
        writeln!(self.eval_csv, "{}", row.to_csv())?;
        let p = &row.point;
        self.events.scalars(
            p.env_steps,
            &[("eval/return_mean".into(), p.return_mean), ("eval/return_std".into(), p.return_std)],
        )
    }

    /// Flushes all files.
    pub fn flush(&mut self) -> io::Result<()> {
        self.train_csv.flush()?;
        self.eval_csv.flush()?;
        self.events.flush()
    }
}

impl Observer for RunLogger {
    fn on_update(&mut self, row: &TrainRow) -> Observed {
        self.train(row).map_err(|e| ObserverError::new("train.csv", e))?;
        Ok(Signal::Continue)
    }

    /// Flushed at once, so that a reader of a run under way sees every evaluation so far.
    fn on_eval(&mut self, row: &EvalRow) -> Observed {
        self.eval(row).map_err(|e| ObserverError::new("eval.csv", e))?;
        self.flush().map_err(|e| ObserverError::new("logs", e))?;
        Ok(Signal::Continue)
    }
}
