//! Where a run stands, read from its directory alone: `summary.json` (done), `last/` (resumable),
//! `eval.csv` (how far it got) and the sweep's log, whose `[sweep]` lines record who started the
//! run and how it exited.
//! Nothing else is kept, so `--status`, a second sweep process and `cinder report` all see the
//! same state, whether the runs were started by the local pool or by Slurm.

use std::fmt;
use std::io::Write as _;
use std::path::Path;

use cinder::checkpoint::{CheckpointMeta, RESUME_FILE};
use cinder::run_dir::{RunDir, RunDirError};

/// The file a sweep's child run writes its stdout and stderr to, in its run directory.
pub const LOG_FILE: &str = "sweep.log";

const STARTED: &str = "[sweep] started pid ";
const EXITED: &str = "[sweep] exited with status ";

/// The state of one run.
#[derive(Debug, Clone, PartialEq)]
pub enum RunState {
    /// Not started.
    Pending,
    /// A process is training it now (or, on another host, was last seen to).
    Running {
        /// The process id and host.
        by: String,
        /// Whether that host is another one, where the process cannot be checked.
        elsewhere: bool,
    },
    /// Stopped before its end; `resumable` if `last/` can continue it.
    Interrupted {
        /// `last/resume.json` exists.
        resumable: bool,
    },
    /// Exited with an error.
    Failed {
        /// The run's error line.
        error: String,
    },
    /// Finished (`summary.json` written).
    Done,
}

impl RunState {
    /// The state of the run in `dir`.
    pub fn of(dir: &Path) -> RunState {
        let run = RunDir::new(dir);
        if run.is_finished() {
            return RunState::Done;
        }
        let resumable = RunState::is_resumable(dir);
        let Ok(log) = std::fs::read_to_string(dir.join(LOG_FILE)) else {
            return match (resumable, dir.exists()) {
                (true, _) => RunState::Interrupted { resumable },
                (false, true) if dir.join("config.toml").exists() => {
                    RunState::Failed { error: "not finished, and no last/ to resume from".into() }
                }
                _ => RunState::Pending,
            };
        };
        let last = log.lines().rev().find(|l| l.starts_with("[sweep] "));
        if let Some(by) = last.and_then(|l| l.strip_prefix(STARTED)) {
            let elsewhere = by.split(" on ").nth(1).is_some_and(|h| h.trim() != host());
            return if elsewhere || process_alive(by) {
                RunState::Running { by: by.to_string(), elsewhere }
            } else {
                RunState::Interrupted { resumable }
            };
        }
        match last.and_then(|l| l.strip_prefix(EXITED)).map(str::trim) {
            // 0: stopped by --stop-after-steps; 130 and 143: by SIGINT or SIGTERM.
            Some("0" | "130" | "143" | "signal") | None => RunState::Interrupted { resumable },
            Some(status) => RunState::Failed { error: error_line(&log, status) },
        }
    }

    /// Whether the run in `dir` has a `last/` that continues it.
    pub fn is_resumable(dir: &Path) -> bool {
        RunDir::new(dir).last().join(RESUME_FILE).is_file()
    }

    /// Env steps reached: the later of the run's last evaluation (`eval.csv`) and its `last/`
    /// checkpoint (0 if it has neither yet); an error names a file that does not read.
    pub fn steps_in(dir: &Path) -> Result<u64, String> {
        let run = RunDir::new(dir);
        let evaluated = match run.read_eval() {
            Ok(rows) => rows.last().map_or(0, |r| r.point.env_steps),
            Err(RunDirError::Io { source, .. })
                if source.kind() == std::io::ErrorKind::NotFound =>
            {
                0
            }
            Err(e) => return Err(e.to_string()),
        };
        let last = run.last();
        let saved = match last.is_dir() {
            true => CheckpointMeta::read(&last).map_err(|e| e.to_string())?.env_steps,
            false => 0,
        };
        Ok(evaluated.max(saved))
    }
}

impl fmt::Display for RunState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunState::Pending => write!(f, "pending"),
            RunState::Running { by, .. } => write!(f, "running (pid {by})"),
            RunState::Interrupted { resumable: true } => write!(f, "interrupted (resumable)"),
            RunState::Interrupted { resumable: false } => {
                write!(f, "interrupted before its first checkpoint (starts over)")
            }
            RunState::Failed { error } => write!(f, "failed: {error}"),
            RunState::Done => write!(f, "done"),
        }
    }
}

/// The run's own error line (`cinder: ...`), else the exit status.
fn error_line(log: &str, status: &str) -> String {
    log.lines()
        .rev()
        .find_map(|l| l.strip_prefix("cinder: "))
        .map_or_else(|| format!("exit status {status}"), str::to_string)
}

/// This host's name, to tell whether a recorded pid is ours to check.
pub(super) fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map_or_else(|_| "localhost".into(), |h| h.trim().to_string())
}

/// Whether the process of `pid on host` (as a start line records it, host this one) runs.
fn process_alive(by: &str) -> bool {
    let pid = by.split(" on ").next().unwrap_or("").trim();
    !pid.is_empty() && Path::new("/proc").join(pid).exists()
}

/// Appends the start line of the child `pid` to the log.
pub fn log_started(log: &mut std::fs::File, pid: u32) -> std::io::Result<()> {
    writeln!(log, "{STARTED}{pid} on {}", host())
}

/// Appends the exit line (`status` None: killed by a signal) to the log.
pub fn log_exited(log: &mut std::fs::File, status: Option<i32>) -> std::io::Result<()> {
    let status = status.map_or("signal".to_string(), |s| s.to_string());
    writeln!(log, "{EXITED}{status}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_tells_the_state() {
        let dir = std::env::temp_dir().join(format!("cinder-state-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(RunState::of(&dir), RunState::Pending);
        std::fs::create_dir_all(&dir).unwrap();
        let write = |text: &str| std::fs::write(dir.join(LOG_FILE), text).unwrap();
        write(&format!("{STARTED}{} on {}\n", std::process::id(), host()));
        assert!(matches!(RunState::of(&dir), RunState::Running { .. }));
        write(&format!("{STARTED}{} on {}\n", u32::MAX, host()));
        assert_eq!(RunState::of(&dir), RunState::Interrupted { resumable: false });
        write(&format!(
            "{STARTED}1 on h\nINFO eval at 1024 steps: x\ncinder: bad thing\n{EXITED}1\n"
        ));
        assert_eq!(RunState::of(&dir), RunState::Failed { error: "bad thing".into() });
        assert_eq!(RunState::steps_in(&dir), Ok(0));
        let eval_csv = format!("{}\n0,-5,1,2\n1024,-1,1,2\n", cinder::run_dir::EvalRow::HEADER);
        std::fs::write(dir.join("eval.csv"), eval_csv).unwrap();
        assert_eq!(RunState::steps_in(&dir), Ok(1024));
        std::fs::write(dir.join("eval.csv"), "env_steps,return_mean,return_std,episodes\n1x\n")
            .unwrap();
        let damaged = RunState::steps_in(&dir).unwrap_err();
        assert!(damaged.contains("eval.csv: line 2, column env_steps"), "{damaged}");
        write(&format!("{STARTED}1 on h\n{EXITED}130\n"));
        assert_eq!(RunState::of(&dir), RunState::Interrupted { resumable: false });
        std::fs::write(dir.join("summary.json"), "{}").unwrap();
        assert_eq!(RunState::of(&dir), RunState::Done);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
