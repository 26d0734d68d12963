//! The local worker pool: each run is a child `cinder train` process (a re-exec of this binary),
//! so a run in a sweep is exactly the run one would start by hand, and a crash or a diverged run
//! takes down only itself. Children get their own process group: a terminal's Ctrl-C reaches
//! only the pool, which forwards one SIGINT to each child (each then writes `last/` and exits),
//! so a single Ctrl-C never becomes the "second Ctrl-C" that makes a run quit at once.

use std::fs::{File, OpenOptions};
use std::os::unix::process::CommandExt as _;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use super::progress::SweepProgress;
use super::spec::{RunSpec, SweepSpec};
use super::state::{self, LOG_FILE, RunState};

/// How a run is (re)started.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// A new run directory (an old unfinished one is removed first).
    Fresh,
    /// `train --resume` from `last/`.
    Resume,
}

/// A run the pool is to train.
#[derive(Debug, Clone)]
pub struct Job {
    /// Which run.
    pub run: RunSpec,
    /// Its directory.
    pub dir: PathBuf,
    /// How it starts.
    pub start: Start,
    /// Its state when the sweep planned it.
    pub planned: RunState,
}

impl Job {
    /// Why the job is no longer to run, if another process took the run since it was planned
    /// (two sweeps on one folder): it is done, or running. Starting it afresh would delete it.
    fn taken_since_planned(&self) -> Option<RunState> {
        let now = RunState::of(&self.dir);
        let taken = matches!(now, RunState::Done | RunState::Running { .. });
        (taken && now != self.planned).then_some(now)
    }
}

/// How the pool runs its jobs.
#[derive(Debug, Clone)]
pub struct PoolOptions {
    /// The resolved base config that every fresh run starts from.
    pub base_file: PathBuf,
    /// Runs at once.
    pub jobs: usize,
    /// Passed on to every run: stop (resumably) at this many env steps.
    pub stop_after_steps: Option<u64>,
    /// Runs of the whole sweep, for the progress display.
    pub total_runs: usize,
    /// Runs of the sweep finished before the pool started.
    pub done_before: usize,
}

/// How the pool ended.
#[derive(Debug, Default)]
pub struct PoolOutcome {
    /// Runs that failed, with their error lines.
    pub failed: Vec<(String, String)>,
    /// Runs stopped before their end (by a signal or --stop-after-steps).
    pub stopped: Vec<String>,
    /// Whether SIGINT or SIGTERM stopped the pool.
    pub interrupted: bool,
}

/// A child run in progress.
struct Active {
    job: Job,
    child: Child,
    log: File,
}

/// Trains `jobs` of `spec`, `options.jobs` at a time, until all ended or a signal came.
pub fn run_pool(
    spec: &SweepSpec,
    jobs: Vec<Job>,
    options: &PoolOptions,
) -> Result<PoolOutcome, String> {
    let signals = count_signals()?;
    let exe = std::env::current_exe().map_err(|e| format!("finding the cinder binary: {e}"))?;
    let display = SweepProgress::new(spec.total_steps, options.total_runs, options.done_before);
    let (mut queue, mut active) = (jobs.into_iter(), Vec::<Active>::new());
    let (mut outcome, mut forwarded) = (PoolOutcome::default(), 0);
    let mut done = options.done_before;
    loop {
        let stopping = signals.load(Ordering::Relaxed) > 0;
        while !stopping && active.len() < options.jobs.max(1) {
            let Some(job) = queue.next() else { break };
            if let Some(now) = job.taken_since_planned() {
                display.line(&format!("{}: {now} by another sweep; skipped", job.run.name()));
                done += usize::from(now == RunState::Done);
                continue;
            }
            let verb = if job.start == Start::Resume { "resumed" } else { "started" };
            display.line(&format!("{}: {verb}", job.run.name()));
            active.push(spawn(&exe, spec, job, options)?);
        }
        if active.is_empty() {
            break;
        }
        let wanted = signals.load(Ordering::Relaxed);
        if forwarded < wanted {
            active.iter().for_each(interrupt);
            forwarded = wanted;
        }
        std::thread::sleep(Duration::from_millis(100));
        let mut still = Vec::with_capacity(active.len());
        for mut a in active {
            match a.child.try_wait().map_err(|e| format!("waiting for a run: {e}"))? {
                None => still.push(a),
                Some(status) => {
                    state::log_exited(&mut a.log, status.code())
                        .map_err(|e| format!("{}: {e}", a.job.dir.join(LOG_FILE).display()))?;
                    done += record(&a.job, &mut outcome, &display, done + 1);
                }
            }
        }
        active = still;
        display.tick(active.iter().map(|a| a.job.dir.as_path()), done);
    }
    display.finish();
    // A signal between two runs stops the sweep as well, with no child to forward it to.
    outcome.interrupted = signals.load(Ordering::Relaxed) > 0;
    Ok(outcome)
}

/// Notes how `job` ended; 1 if it finished, else 0.
fn record(job: &Job, outcome: &mut PoolOutcome, display: &SweepProgress, n: usize) -> usize {
    let name = job.run.name();
    match RunState::of(&job.dir) {
        RunState::Done => {
            display.line(&format!("{name}: done ({n} of {} runs)", display.total_runs()));
            return 1;
        }
        RunState::Failed { error } => {
            display.line(&format!("{name}: failed: {error}"));
            outcome.failed.push((name, error));
        }
        other => {
            display.line(&format!("{name}: {other}"));
            outcome.stopped.push(name);
        }
    }
    0
}

/// Starts `job` as a child `cinder train`, its output appended to the run's log.
fn spawn(
    exe: &std::path::Path,
    spec: &SweepSpec,
    job: Job,
    options: &PoolOptions,
) -> Result<Active, String> {
    let dir_err = |e: std::io::Error| format!("{}: {e}", job.dir.display());
    let mut args: Vec<String> = vec!["train".into()];
    match job.start {
        Start::Fresh => {
            if job.dir.exists() {
                std::fs::remove_dir_all(&job.dir).map_err(dir_err)?;
            }
            args.extend(["--config".into(), options.base_file.display().to_string()]);
            for o in spec.overrides(&job.run) {
                args.extend(["--set".into(), o]);
            }
            args.extend(["--run-dir".into(), job.dir.display().to_string()]);
        }
        Start::Resume => args.extend(["--resume".into(), job.dir.display().to_string()]),
    }
    args.push("--quiet".into());
    if let Some(n) = options.stop_after_steps {
        args.extend(["--stop-after-steps".into(), n.to_string()]);
    }
    std::fs::create_dir_all(&job.dir).map_err(dir_err)?;
    let mut log = OpenOptions::new()
        .create(true)
        .append(true)
        .open(job.dir.join(LOG_FILE))
        .map_err(dir_err)?;
    let out = log.try_clone().map_err(dir_err)?;
    let err = log.try_clone().map_err(dir_err)?;
    let child = Command::new(exe)
        .args(&args)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .process_group(0)
        .spawn()
        .map_err(|e| format!("starting {}: {e}", exe.display()))?;
    state::log_started(&mut log, child.id()).map_err(dir_err)?;
    Ok(Active { job, child, log })
}

/// Sends SIGINT to a child run (it then stops after its current update and writes `last/`).
fn interrupt(active: &Active) {
    let pid = nix::unistd::Pid::from_raw(active.child.id() as i32);
    // The child may have exited already; then there is nothing to stop.
    let _ = nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGINT);
}

/// Counts SIGINT and SIGTERM; the pool forwards each to its children.
fn count_signals() -> Result<Arc<AtomicUsize>, String> {
    let count = Arc::new(AtomicUsize::new(0));
    let handler_count = Arc::clone(&count);
    ctrlc::set_handler(move || {
        if handler_count.fetch_add(1, Ordering::Relaxed) == 0 {
            eprintln!(
                "cinder sweep: stopping every run after its current update (again to quit at once)"
            );
        }
    })
    .map_err(|e| format!("installing the Ctrl-C handler: {e}"))?;
    Ok(count)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_another_sweep_took_since_the_plan_is_not_started() {
        let dir = std::env::temp_dir().join(format!("cinder-pool-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let run = RunSpec { point: "base".into(), overrides: Vec::new(), seed: 0 };
        let job = Job { run, dir: dir.clone(), start: Start::Fresh, planned: RunState::of(&dir) };
        assert_eq!(job.planned, RunState::Pending);
        assert_eq!(job.taken_since_planned(), None, "still pending: start it");
        std::fs::create_dir_all(&dir).unwrap();
        let log = format!("[sweep] started pid {} on {}\n", std::process::id(), state::host());
        std::fs::write(dir.join(LOG_FILE), log).unwrap();
        assert!(matches!(job.taken_since_planned(), Some(RunState::Running { .. })));
        std::fs::write(dir.join("summary.json"), "{}").unwrap();
        assert_eq!(job.taken_since_planned(), Some(RunState::Done), "done: never start it over");
        // A run whose state has not changed since the plan is started as planned (as a Slurm
        // task takes over a run it saw running on another host).
        let over = Job { planned: RunState::Done, ..job };
        assert_eq!(over.taken_since_planned(), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
