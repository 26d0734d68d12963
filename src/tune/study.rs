//! Running a study: `jobs` worker threads, each claiming the next trial through the storage,
//! sampling its values with TPE from the trials finished so far, training its seeds one after
//! another as ordinary run directories `DIR/trial_<n>/s<seed>/`, reporting each evaluation
//! (where the pruner may stop the trial) and recording how it ended; after each trial the best
//! one's config is written to `DIR/best.toml`.
//!
//! Workers in other processes, on this machine or others, may run the same study at once. Each
//! process keeps a heartbeat on its running trials; a trial whose worker is gone (a dead
//! process on this host, or no heartbeat for [`StudyOptions::stale_after`]) is marked failed
//! and interrupted before the next claim, and a new trial takes its place.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use super::TuneError;
use super::pruner::{Pruner, TrialReports};
use super::sampler::{Observation, Tpe, trial_rng};
use super::settings::StudySettings;
use super::storage::{Storage, TrialEnd};
use super::trial::{ParamValue, Report, Trial, TrialState};
use crate::observer::{Observed, Observer, ObserverError, Signal, StopReason};
use crate::run_dir::EvalRow;
use crate::train::{TrainError, TrainOptions, train};

/// The file holding the best trial's config.
pub const BEST_FILE: &str = "best.toml";

/// How a study is run.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// Run trials until this many count (complete, pruned or failed, not interrupted).
    pub n_trials: u64,
    /// Worker threads.
    pub jobs: usize,
    /// When set, every worker stops its trial after the current update (the trial is
    /// recorded failed and interrupted) and claims no more.
    pub stop: Option<Arc<AtomicBool>>,
    /// How often this process records that its trials are still running.
    pub heartbeat_every: Duration,
    /// A running trial without a heartbeat for this long has lost its worker (on another
    /// host: a dead process on this host is seen at once).
    pub stale_after: Duration,
    /// How often a worker with nothing left to claim looks again while other trials run.
    pub poll_every: Duration,
}

impl Default for StudyOptions {
    fn default() -> Self {
        StudyOptions {
            n_trials: 0,
            jobs: 1,
            stop: None,
            heartbeat_every: Duration::from_secs(10),
            stale_after: Duration::from_secs(60),
            poll_every: Duration::from_secs(1),
        }
    }
}

/// What a worker needs.
struct Ctx<'a> {
    dir: &'a Path,
    storage: &'a dyn Storage,
    settings: &'a StudySettings,
    options: &'a StudyOptions,
    /// The trials this process is running, kept alive by the heartbeat.
    active: Mutex<Vec<u64>>,
}

/// Seconds since the Unix epoch, by this machine's clock.
fn unix_now() -> f64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64())
}

/// This machine's name, as workers are named by it.
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty() && !h.contains(':'))
        .unwrap_or_else(|| "unknown-host".into())
}

/// Whether the worker named `worker` (`host:pid:thread`) is a process of this host that no
/// longer exists. Only Linux's `/proc` tells; elsewhere the heartbeat does.
fn worker_is_dead(worker: &str, host: &str) -> bool {
    let mut parts = worker.split(':');
    let (Some(h), Some(pid)) = (parts.next(), parts.next().and_then(|p| p.parse::<u32>().ok()))
    else {
        return false;
    };
    h == host
        && pid != std::process::id()
        && Path::new("/proc/self").exists()
        && !Path::new(&format!("/proc/{pid}")).exists()
}

/// Marks failed and interrupted the running trials whose workers are gone; returns how many.
fn reap_lost_trials(storage: &dyn Storage, stale_after: Duration) -> Result<usize, TuneError> {
    let (host, now) = (host_name(), unix_now());
    let lost: Vec<u64> = storage
        .running()?
        .into_iter()
        .filter(|r| {
            worker_is_dead(&r.worker, &host) || now - r.heartbeat > stale_after.as_secs_f64()
        })
        .map(|r| r.number)
        .collect();
    if lost.is_empty() {
        return Ok(0);
    }
    let n = storage.fail_interrupted(&lost, "interrupted: its worker is gone")?;
    if n > 0 {
        tracing::warn!("trials {lost:?}: their workers are gone; marked failed (interrupted)");
    }
    Ok(n)
}

/// The folder of trial `number`'s run with `seed`.
pub fn run_dir(dir: &Path, number: u64, seed: u64) -> PathBuf {
    dir.join(format!("trial_{number}")).join(format!("s{seed}"))
}

/// Runs the study in `dir` with `options.jobs` worker threads until `options.n_trials` trials
/// count or a stop is asked for. Other processes may run workers on the same study at once.
pub fn run_study(
    dir: &Path,
    storage: &dyn Storage,
    settings: &StudySettings,
    options: &StudyOptions,
) -> Result<(), TuneError> {
    let ctx = Ctx { dir, storage, settings, options, active: Mutex::new(Vec::new()) };
    let workers_done = AtomicBool::new(false);
    let host = host_name();
    let results: Vec<Result<(), TuneError>> = std::thread::scope(|scope| {
        let ctx = &ctx;
        let done = &workers_done;
        scope.spawn(move || heartbeat(ctx, done));
        let handles: Vec<_> = (0..options.jobs.max(1))
            .map(|w| {
                let name = format!("{host}:{}:{w}", std::process::id());
                scope.spawn(move || worker(ctx, &name))
            })
            .collect();
        let results = handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err(TuneError("a worker panicked".into()))))
            .collect();
        done.store(true, Ordering::Relaxed);
        results
    });
    results.into_iter().collect::<Result<Vec<()>, _>>()?;
    write_best(dir, storage, settings)?;
    Ok(())
}

/// Records, every `heartbeat_every`, that this process's trials still run, until `done`.
fn heartbeat(ctx: &Ctx<'_>, done: &AtomicBool) {
    let mut last = Instant::now();
    while !done.load(Ordering::Relaxed) {
        std::thread::sleep(Duration::from_millis(50));
        if last.elapsed() < ctx.options.heartbeat_every {
            continue;
        }
        last = Instant::now();
        let active = ctx.active.lock().map(|a| a.clone()).unwrap_or_default();
        if let Err(e) = ctx.storage.heartbeat(&active, unix_now()) {
            // A missed beat is not fatal: the next one may get through before the trials count
            // as lost.
            tracing::warn!("the study's heartbeat: {e}");
        }
    }
}

fn stopped(options: &StudyOptions) -> bool {
    options.stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed))
}

/// Sleeps for `time`, or less if a stop is asked for.
fn wait_while_not_stopped(options: &StudyOptions, time: Duration) {
    let start = Instant::now();
    while start.elapsed() < time && !stopped(options) {
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// One worker: claims and runs trials until there are none left or a stop is asked for.
fn worker(ctx: &Ctx<'_>, name: &str) -> Result<(), TuneError> {
    while !stopped(ctx.options) {
        reap_lost_trials(ctx.storage, ctx.options.stale_after)?;
        let Some(number) = ctx.storage.claim_trial(ctx.options.n_trials, name, unix_now())? else {
            // Every trial is taken. While some still run elsewhere, wait: if their worker dies,
            // the reap above frees their places and this worker runs the replacements; leaving
            // now would leave the study short for good.
            if ctx.storage.running()?.is_empty() {
                break;
            }
            wait_while_not_stopped(ctx.options, ctx.options.poll_every);
            continue;
        };
        set_active(ctx, number, true);
        let result = run_trial(ctx, number);
        set_active(ctx, number, false);
        let end = match result {
            Ok(end) => end,
            Err(e) => TrialEnd {
                state: TrialState::Failed,
                value: None,
                error: Some(e.to_string()),
                interrupted: false,
            },
        };
        if !ctx.storage.finish(number, &end)? {
            // Another worker saw no heartbeat for --stale-after (this process was paused:
            // SIGSTOP, a suspended job) and replaced the trial; keeping this result too would
            // give the study one trial more than asked.
            tracing::warn!(
                "trial {number}: marked lost while this worker was paused (no heartbeat for \
                 over {:?}) and replaced; its result is dropped",
                ctx.options.stale_after
            );
            continue;
        }
        let how = match (end.state, end.value, &end.error) {
            (TrialState::Complete, Some(v), _) => format!("complete, value {v:.2}"),
            (_, _, Some(e)) => format!("{}: {e}", end.state.name()),
            (state, ..) => state.name().to_string(),
        };
        tracing::info!("trial {number}: {how}");
        write_best(ctx.dir, ctx.storage, ctx.settings)?;
    }
    Ok(())
}

fn set_active(ctx: &Ctx<'_>, number: u64, running: bool) {
    let mut active = ctx.active.lock().unwrap_or_else(|p| p.into_inner());
    active.retain(|&n| n != number);
    if running {
        active.push(number);
    }
}

/// The finished trials as the sampler sees them, in trial order.
fn history(trials: &[Trial], n_params: usize) -> Vec<Observation> {
    trials
        .iter()
        .filter(|t| matches!(t.state, TrialState::Complete | TrialState::Pruned))
        .filter(|t| t.params.len() == n_params)
        .map(|t| Observation {
            params: t.params.iter().map(|p| p.internal).collect(),
            value: if t.state == TrialState::Complete { t.value } else { None },
        })
        .collect()
}

/// Samples trial `number`'s values, trains its seeds and says how it ended.
fn run_trial(ctx: &Ctx<'_>, number: u64) -> Result<TrialEnd, TuneError> {
    let space = &ctx.settings.space;
    let trials = ctx.storage.trials()?;
    let tpe = Tpe { n_startup_trials: ctx.settings.n_startup_trials, ..Tpe::default() };
    let mut rng = trial_rng(ctx.settings.sampler_seed, number);
    let internal = tpe.sample(space, &history(&trials, space.len()), &mut rng);
    let values: Vec<ParamValue> = space
        .iter()
        .zip(&internal)
        .map(|(p, &x)| ParamValue { key: p.key.clone(), internal: x, value: p.dist.toml_value(x) })
        .collect();
    ctx.storage.set_params(number, &values)?;
    let overrides: Vec<String> = values.iter().map(|p| format!("{}={}", p.key, p.value)).collect();
    let mut dirs = Vec::new();
    let mut own = Vec::new();
    for &seed in &ctx.settings.seeds {
        let config = ctx.settings.trial_config(&overrides, seed).map_err(TuneError)?;
        let dir = run_dir(ctx.dir, number, seed);
        let mut watch = Watch { ctx, number, seed, evals: 0, own: &mut own, pruned: false };
        let options = TrainOptions {
            stop: ctx.options.stop.clone(),
            stop_after_steps: ctx.settings.run_stop(&config),
            ..TrainOptions::new(&dir)
        };
        let result = train(&config, &options, &mut [&mut watch]);
        let pruned = watch.pruned;
        let failed = |error: String, interrupted| TrialEnd {
            state: TrialState::Failed,
            value: None,
            error: Some(error),
            interrupted,
        };
        match result {
            // A run stopped at the study's step budget has its evaluation there: it is done.
            Ok(_) | Err(TrainError::Stopped { reason: StopReason::StepLimit(_), .. }) => {
                dirs.push(dir)
            }
            Err(TrainError::Stopped { .. }) if pruned => {
                return Ok(TrialEnd {
                    state: TrialState::Pruned,
                    value: None,
                    error: None,
                    interrupted: false,
                });
            }
            Err(TrainError::Stopped { reason: StopReason::Requested, .. }) => {
                return Ok(failed("interrupted: a stop was requested".into(), true));
            }
            Err(e) => return Ok(failed(format!("seed {seed}: {e}"), false)),
        }
    }
    let paths: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
    let value = ctx.settings.objective.of_runs(&paths).map_err(TuneError)?;
    Ok(TrialEnd {
        state: TrialState::Complete,
        value: Some(value),
        error: None,
        interrupted: false,
    })
}

/// The observer of a trial's run: reports each evaluation and asks the pruner.
struct Watch<'a, 'c> {
    ctx: &'a Ctx<'c>,
    number: u64,
    seed: u64,
    evals: u32,
    own: &'a mut Vec<Report>,
    pruned: bool,
}

impl Observer for Watch<'_, '_> {
    fn on_eval(&mut self, row: &EvalRow) -> Observed {
        self.evals += 1;
        let report = Report {
            seed: self.seed,
            eval_index: self.evals,
            env_steps: row.point.env_steps,
            value: row.point.return_mean,
        };
        let failed = |e: super::storage::StorageError| ObserverError::new("the study database", e);
        self.ctx.storage.report(self.number, &report).map_err(failed)?;
        self.own.push(report);
        if self.ctx.settings.pruner == Pruner::None {
            return Ok(Signal::Continue);
        }
        let others: Vec<TrialReports> = self
            .ctx
            .storage
            .trials()
            .map_err(failed)?
            .into_iter()
            .filter(|t| t.number != self.number)
            .map(|t| TrialReports { state: t.state, reports: t.reports })
            .collect();
        if self.ctx.settings.pruner.should_prune(&self.own[..], &others) {
            self.pruned = true;
            let why = format!("pruned at {} env steps", report.env_steps);
            return Ok(Signal::Stop(StopReason::Other(why)));
        }
        Ok(Signal::Continue)
    }
}

/// The complete trial of the highest value, if any.
pub fn best_trial(trials: &[Trial]) -> Option<&Trial> {
    trials
        .iter()
        .filter(|t| t.state == TrialState::Complete && t.value.is_some())
        .max_by(|a, b| a.value.unwrap_or(f64::NAN).total_cmp(&b.value.unwrap_or(f64::NAN)))
}

/// Writes the best trial's config (with the study's first seed) to `dir/best.toml`, as an
/// ordinary config file; nothing without a complete trial.
pub fn write_best(
    dir: &Path,
    storage: &dyn Storage,
    settings: &StudySettings,
) -> Result<(), TuneError> {
    let trials = storage.trials()?;
    let Some(best) = best_trial(&trials) else { return Ok(()) };
    let overrides: Vec<String> =
        best.params.iter().map(|p| format!("{}={}", p.key, p.value)).collect();
    let config = settings.trial_config(&overrides, settings.seeds[0]).map_err(TuneError)?;
    let header = format!(
        "# The best trial of this study: trial {} ({} {:.4}), {}.\n",
        best.number,
        settings.objective.name(),
        best.value.unwrap_or(f64::NAN),
        overrides.join(" ")
    );
    let path = dir.join(BEST_FILE);
    // Written aside and renamed: two workers may write it at once, in one process or in
    // several (whose thread ids repeat, so the name has the process id too).
    let worker = format!("{}.{:?}", std::process::id(), std::thread::current().id());
    let tmp = dir.join(format!("{BEST_FILE}.{worker}.tmp"));
    let io = |e: std::io::Error| TuneError(format!("{}: {e}", path.display()));
    std::fs::write(&tmp, header + &config.to_toml()).map_err(io)?;
    std::fs::rename(&tmp, &path).map_err(io)
}
