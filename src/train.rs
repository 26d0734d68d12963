//! The training loop both algorithms share (as Stable-Baselines3's `OnPolicyAlgorithm.learn`):
//! collect a rollout, let the agent learn from it, log, evaluate, checkpoint; repeat.

use std::fmt;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::agents::{A2CAgent, Agent, AgentError, PPOAgent};
use crate::checkpoint::{self, Checkpoint, CheckpointError, CheckpointMeta, Normalizers};
use crate::config::{AgentConfig, Config};
use crate::envs::{EnvError, EnvSpec, VecEnv, make_many};
use crate::eval::{EvalResult, evaluate};
use crate::logger::{LogLengths, RunLogger};
use crate::normalize::{ObsNormalizer, RewardScaler};
use crate::rollout::{Collector, CollectorState};
use crate::seeding::{Stream, stream_seed};

/// Why training stopped early.
#[derive(Debug)]
pub enum TrainError {
    /// The environment failed.
    Env(EnvError),
    /// An update failed (e.g. NaN), with where the last good checkpoint is.
    Agent { error: AgentError, env_steps: u64, last_good: Option<PathBuf> },
    /// A checkpoint could not be written or read.
    Checkpoint(CheckpointError),
    /// A log or summary file could not be written.
    Io(String),
    /// The run cannot be resumed as asked (finished, or its config or env differ).
    Resume(String),
    /// A stop was requested ([`TrainOptions::stop`], [`TrainOptions::stop_after_steps`]): the
    /// run stopped at an update boundary after writing `checkpoint`, from which it resumes.
    Stopped { env_steps: u64, checkpoint: PathBuf },
}

impl fmt::Display for TrainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrainError::Env(e) => write!(f, "environment error: {e}"),
            TrainError::Agent { error, env_steps, last_good } => {
                write!(f, "{error} at env step {env_steps}")?;
                match last_good {
                    Some(dir) => write!(f, "; last good checkpoint: {}", dir.display()),
                    None => write!(f, "; no checkpoint was written yet"),
                }
            }
            TrainError::Checkpoint(e) => write!(f, "checkpoint: {e}"),
            TrainError::Io(e) => f.write_str(e),
            TrainError::Resume(e) => write!(f, "cannot resume: {e}"),
            TrainError::Stopped { env_steps, checkpoint } => {
                write!(f, "stopped at env step {env_steps}; checkpoint: {}", checkpoint.display())
            }
        }
    }
}

impl std::error::Error for TrainError {}

impl From<EnvError> for TrainError {
    fn from(e: EnvError) -> Self {
        TrainError::Env(e)
    }
}

impl From<CheckpointError> for TrainError {
    fn from(e: CheckpointError) -> Self {
        TrainError::Checkpoint(e)
    }
}

fn io(what: &str) -> impl Fn(std::io::Error) -> TrainError + '_ {
    move |e| TrainError::Io(format!("{what}: {e}"))
}

/// Builds the agent `config` names for an env of `spec`, seeded from `config.train.seed`.
pub fn build_agent(config: &Config, spec: &EnvSpec) -> Box<dyn Agent> {
    let seed = config.train.seed;
    let (init, policy) = (stream_seed(seed, Stream::Init), stream_seed(seed, Stream::Policy));
    match &config.agent {
        AgentConfig::A2c(c) => Box::new(A2CAgent::new(spec, c.clone(), &config.nn, init, policy)),
        AgentConfig::Ppo(c) => Box::new(PPOAgent::new(
            spec,
            c.clone(),
            &config.nn,
            init,
            policy,
            stream_seed(seed, Stream::Shuffle),
        )),
    }
}

/// Builds `n` copies of the configured env as a [`VecEnv`].
pub fn build_venv(config: &Config, n: usize) -> Result<VecEnv, EnvError> {
    VecEnv::new(make_many(&config.env.id, n)?, config.env.resolved_threads())
}

/// The evaluation seed of a run.
pub fn eval_seed(config: &Config) -> u64 {
    stream_seed(config.train.seed, Stream::EvalEnvs)
}

/// Seconds spent in each part of training.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct TimeBreakdown {
    /// Stepping the training envs.
    pub env_s: f64,
    /// Policy inference during rollouts (and normalisation, bookkeeping).
    pub inference_s: f64,
    /// Gradient updates.
    pub update_s: f64,
    /// Evaluation episodes.
    pub eval_s: f64,
    /// Checkpoints and logs.
    pub io_s: f64,
}

/// One evaluation point.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct EvalPoint {
    /// Env steps trained.
    pub env_steps: u64,
    /// Mean return.
    pub return_mean: f64,
    /// Std of the returns.
    pub return_std: f64,
}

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
    /// Wall time of the run so far, over all its sessions.
    pub wall_s: f64,
    /// Where that time went.
    pub time: TimeBreakdown,
}

impl LoopState {
    /// Whether the run has trained its `total_steps` and evaluated the result.
    fn is_finished(&self, total_steps: u64) -> bool {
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

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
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
    /// Env steps per second of wall time, evaluation excluded.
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

/// How a run is carried out.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// The run directory (created if missing; must hold no earlier run unless `resume`).
    pub run_dir: PathBuf,
    /// Show a progress bar (else tracing lines).
    pub progress_bar: bool,
    /// Continue the run in `run_dir` from its `last/` checkpoint. The config must be the one
    /// the run was trained with, except `train.total_steps`, which may grow.
    pub resume: bool,
    /// Stop at the first update boundary at or after this many env steps, as on `stop`.
    pub stop_after_steps: Option<u64>,
    /// Checked once per update: when set, training stops after writing `last/`
    /// ([`TrainError::Stopped`]). A Ctrl-C handler sets it.
    pub stop: Option<Arc<AtomicBool>>,
}

impl TrainOptions {
    /// A new run in `run_dir`, without progress bar, trained to its end.
    pub fn new(run_dir: impl Into<PathBuf>) -> Self {
        TrainOptions {
            run_dir: run_dir.into(),
            progress_bar: false,
            resume: false,
            stop_after_steps: None,
            stop: None,
        }
    }

    fn stop_requested(&self, env_steps: u64) -> bool {
        self.stop.as_ref().is_some_and(|flag| flag.load(Ordering::Relaxed))
            || self.stop_after_steps.is_some_and(|n| env_steps >= n)
    }
}

/// Trains per `config` on the env it names, writing logs, checkpoints and `summary.json`
/// into the run directory.
pub fn train(config: &Config, options: &TrainOptions) -> Result<Summary, TrainError> {
    let venv = build_venv(config, config.env.n_envs)?;
    let eval_venv = build_venv(config, config.eval.episodes)?;
    train_on(config, options, venv, eval_venv)
}

/// What the loop works with.
struct Run {
    agent: Box<dyn Agent>,
    collector: Collector,
    logger: RunLogger,
    state: LoopState,
    /// Where the last good checkpoint is, for the error of a diverged update.
    last_good: Option<PathBuf>,
    /// Whether the warning that the env cannot be snapshotted was given.
    warned_no_snapshot: bool,
}

impl Run {
    /// A new run in `run_dir`.
    fn start(config: &Config, run_dir: &Path, venv: VecEnv) -> Result<Run, TrainError> {
        let spec = venv.spec().clone();
        let agent = build_agent(config, &spec);
        let obs_norm = config.train.normalize_obs.then(|| ObsNormalizer::new(spec.obs_dim));
        let reward_scaler = config
            .train
            .normalize_reward
            .then(|| RewardScaler::new(venv.len(), config.agent.gamma()));
        let seed = stream_seed(config.train.seed, Stream::TrainEnvs);
        let collector = Collector::new(venv, seed, obs_norm, reward_scaler)?;
        std::fs::create_dir_all(run_dir).map_err(io(&run_dir.display().to_string()))?;
        std::fs::write(run_dir.join("config.toml"), config.to_toml()).map_err(io("config.toml"))?;
        let logger = RunLogger::create(run_dir).map_err(io("creating logs"))?;
        let state = LoopState::default();
        Ok(Run { agent, collector, logger, state, last_good: None, warned_no_snapshot: false })
    }

    /// The run in `run_dir`, as its `last/` checkpoint left it; its logs are cut back to it.
    fn resume(config: &Config, run_dir: &Path, venv: VecEnv) -> Result<Run, TrainError> {
        let last = run_dir.join("last");
        if checkpoint::recover_interrupted_save(&last)? {
            tracing::warn!("{}: restored from a save that was interrupted", last.display());
        }
        if !last.is_dir() {
            return Err(TrainError::Resume(format!(
                "{} is missing: the run wrote no checkpoint to resume from",
                last.display()
            )));
        }
        let checkpoint = Checkpoint::open(&last)?;
        let resume = checkpoint.resume_state()?;
        let mut trained_with = checkpoint.config.clone();
        trained_with.train.total_steps = config.train.total_steps;
        // Results do not depend on the number of stepping threads (tested), so it may change.
        trained_with.env.threads = config.env.threads;
        if trained_with != *config {
            return Err(TrainError::Resume(format!(
                "the config differs from {}/config.toml, the one the run was trained with \
                 (only train.total_steps and env.threads may change)",
                last.display()
            )));
        }
        let spec = venv.spec().clone();
        let meta = &checkpoint.meta;
        if (meta.env_id.as_str(), meta.obs_dim, meta.act_dim)
            != (spec.id.as_str(), spec.obs_dim, spec.act_dim)
        {
            return Err(TrainError::Resume(format!(
                "{} is for {} ({} → {}), the envs given are {} ({} → {})",
                last.display(),
                meta.env_id,
                meta.obs_dim,
                meta.act_dim,
                spec.id,
                spec.obs_dim,
                spec.act_dim
            )));
        }
        let state = resume.loop_state;
        let total = config.train.total_steps;
        if state.is_finished(total) {
            return Err(TrainError::Resume(format!(
                "{} is finished ({} env steps); give a larger total_steps to train on",
                run_dir.display(),
                state.env_steps
            )));
        }
        if state.env_steps > total {
            return Err(TrainError::Resume(format!(
                "the run has trained {} env steps, more than total_steps = {total}",
                state.env_steps
            )));
        }
        let mut agent = build_agent(config, &spec);
        agent.load(&last).map_err(CheckpointError::from)?;
        let Normalizers { obs, reward } = checkpoint.normalizers;
        let collector = Collector::restore(venv, resume.collector, obs, reward)?;
        let logger = RunLogger::resume(run_dir, &resume.logs).map_err(io("resuming logs"))?;
        // train.total_steps may have changed.
        std::fs::write(run_dir.join("config.toml"), config.to_toml()).map_err(io("config.toml"))?;
        Ok(Run {
            agent,
            collector,
            logger,
            state,
            last_good: Some(last),
            warned_no_snapshot: false,
        })
    }

    fn normalizers(&self) -> Normalizers {
        Normalizers {
            obs: self.collector.obs_norm.clone(),
            reward: self.collector.reward_scaler.clone(),
        }
    }

    /// Records the time spent so far into the loop state.
    fn record_time(&mut self, wall_s: f64) {
        let timing = self.collector.timing();
        self.state.wall_s = wall_s;
        self.state.time.env_s = timing.env.as_secs_f64();
        self.state.time.inference_s = timing.policy.as_secs_f64();
    }

    /// Writes `last/` with what resuming from it needs (unless the env cannot be snapshotted:
    /// then `last/` is still written, only without `resume.json`).
    fn save_last(
        &mut self,
        config: &Config,
        run_dir: &Path,
        wall_s: f64,
    ) -> Result<(), TrainError> {
        self.record_time(wall_s);
        let logs = self.logger.lengths().map_err(io("logs"))?;
        let resume = match self.collector.snapshot() {
            Ok(collector) => Some(ResumeState { loop_state: self.state.clone(), collector, logs }),
            Err(EnvError::NoSnapshot(id)) => {
                if !std::mem::replace(&mut self.warned_no_snapshot, true) {
                    tracing::warn!("{id} does not support snapshots: this run cannot be resumed");
                }
                None
            }
            Err(e) => return Err(e.into()),
        };
        let meta =
            meta(config, self.collector.venv().spec(), self.state.env_steps, self.state.updates);
        let dir = run_dir.join("last");
        checkpoint::save(
            &dir,
            self.agent.as_ref(),
            &meta,
            config,
            &self.normalizers(),
            resume.as_ref(),
        )?;
        self.last_good = Some(dir);
        Ok(())
    }
}

/// Trains on given env copies: `venv` for training (its length is the number of envs used,
/// whatever `config.env` says) and `eval_venv` for evaluation (one episode per copy). This is
/// the entry point for environments defined outside cinder; `config.env.id` is not read.
/// Resuming (`options.resume`) needs envs that implement [`crate::envs::Env::snapshot`].
pub fn train_on(
    config: &Config,
    options: &TrainOptions,
    venv: VecEnv,
    mut eval_venv: VecEnv,
) -> Result<Summary, TrainError> {
    let run_dir = &options.run_dir;
    let spec = venv.spec().clone();
    let mut run = if options.resume {
        Run::resume(config, run_dir, venv)?
    } else {
        Run::start(config, run_dir, venv)?
    };
    // Wall time counts over all sessions of the run.
    let (session_start, earlier_wall_s) = (Instant::now(), run.state.wall_s);
    let wall = || earlier_wall_s + session_start.elapsed().as_secs_f64();

    let n_steps = config.agent.n_steps();
    let batch = (n_steps * run.collector.venv().len()) as u64;
    let total = config.train.total_steps;
    let mut milestones: Vec<u64> = config.train.checkpoint_steps.clone();
    milestones.sort_unstable();
    milestones.dedup();
    let bar = progress_bar(options.progress_bar, total);
    if let Some(bar) = &bar {
        bar.set_position(run.state.env_steps.min(total));
    }

    loop {
        // Evaluate at step 0, every `eval.every` steps, at checkpoint milestones and at the end.
        let s = &mut run.state;
        let at_milestone =
            s.next_milestone < milestones.len() && s.env_steps >= milestones[s.next_milestone];
        let at_end = s.env_steps >= total;
        if s.env_steps >= s.next_eval || at_milestone || at_end {
            let t = Instant::now();
            let norm = run.collector.obs_norm.as_ref();
            let result = evaluate(run.agent.as_mut(), &mut eval_venv, norm, eval_seed(config))
                .map_err(|e| policy_failure(e, s.env_steps, &run.last_good))?;
            s.time.eval_s += t.elapsed().as_secs_f64();
            let point = EvalPoint {
                env_steps: s.env_steps,
                return_mean: result.mean(),
                return_std: result.std(),
            };
            let t = Instant::now();
            run.logger
                .eval(point.env_steps, point.return_mean, point.return_std, result.returns.len())
                .map_err(io("eval.csv"))?;
            run.logger.flush().map_err(io("logs"))?;
            report_eval(&bar, &point, &result);
            if let Some(target) = config.train.target_return
                && s.first_step_at_target.is_none()
                && point.return_mean >= target
            {
                s.first_step_at_target = Some(point.env_steps);
            }
            s.last_eval = Some(point);
            while s.next_eval <= s.env_steps {
                s.next_eval = match config.eval.every {
                    0 => u64::MAX,
                    every => s.next_eval + every,
                };
            }
            let improved = s.best_eval.is_none_or(|b| point.return_mean > b.return_mean);
            if improved {
                s.best_eval = Some(point);
            }
            let first_milestone = s.next_milestone;
            while s.next_milestone < milestones.len() && s.env_steps >= milestones[s.next_milestone]
            {
                s.next_milestone += 1;
            }

            let meta = meta(config, &spec, s.env_steps, s.updates);
            let norms = run.normalizers();
            if improved {
                checkpoint::save(
                    &run_dir.join("best"),
                    run.agent.as_ref(),
                    &meta,
                    config,
                    &norms,
                    None,
                )?;
            }
            for &step in &milestones[first_milestone..run.state.next_milestone] {
                let dir = run_dir.join("checkpoints").join(format!("step_{step}"));
                checkpoint::save(&dir, run.agent.as_ref(), &meta, config, &norms, None)?;
            }
            // Written last, with the loop state after this evaluation.
            run.save_last(config, run_dir, wall())?;
            run.state.time.io_s += t.elapsed().as_secs_f64();
        }
        if at_end {
            break;
        }

        let s = &mut run.state;
        let (rollout, episodes) = run
            .collector
            .collect(run.agent.as_mut(), n_steps)
            .map_err(|e| policy_failure(e, s.env_steps, &run.last_good))?;
        s.env_steps += batch;
        let t = Instant::now();
        let progress = (s.env_steps - batch) as f64 / total as f64;
        // A diverged update returns here, before anything is saved: `last/` stays good.
        let stats = run.agent.learn(&rollout, progress).map_err(|error| TrainError::Agent {
            error,
            env_steps: s.env_steps,
            last_good: run.last_good.clone(),
        })?;
        s.time.update_s += t.elapsed().as_secs_f64();
        s.updates += 1;

        if s.updates % config.train.log_every as u64 == 0 {
            let t = Instant::now();
            let wall_s = wall();
            let mut values: Vec<(&str, f64)> =
                vec![("wall_s", wall_s), ("sps", s.env_steps as f64 / wall_s)];
            values.extend(stats.values.iter().map(|(k, v)| (*k, *v)));
            let (ep_return, ep_length) = episode_means(&episodes);
            values.extend([("ep_return", ep_return), ("ep_length", ep_length)]);
            run.logger.train(s.env_steps, &values).map_err(io("train.csv"))?;
            s.time.io_s += t.elapsed().as_secs_f64();
        }
        if let Some(bar) = &bar {
            bar.set_position(s.env_steps.min(total));
        }
        if options.stop_requested(s.env_steps) {
            let t = Instant::now();
            run.save_last(config, run_dir, wall())?;
            run.state.time.io_s += t.elapsed().as_secs_f64();
            if let Some(bar) = &bar {
                bar.finish_and_clear();
            }
            return Err(TrainError::Stopped {
                env_steps: run.state.env_steps,
                checkpoint: run_dir.join("last"),
            });
        }
    }
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }

    run.record_time(wall());
    let LoopState {
        env_steps,
        updates,
        best_eval,
        last_eval,
        first_step_at_target,
        wall_s,
        time,
        ..
    } = run.state.clone();
    let summary = Summary {
        env: spec.id.clone(),
        algo: config.agent.algo().into(),
        seed: config.train.seed,
        env_steps,
        updates,
        wall_s,
        train_sps: env_steps as f64 / (wall_s - time.eval_s).max(1e-9),
        time,
        best_eval,
        final_eval: last_eval,
        target_return: config.train.target_return,
        first_step_at_target,
    };
    let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
    std::fs::write(run_dir.join("summary.json"), json + "\n").map_err(io("summary.json"))?;
    run.logger.flush().map_err(io("logs"))?;
    Ok(summary)
}

/// An env error, or a divergence where the policy (with finite but huge weights) produced a
/// NaN action, which the env refused.
fn policy_failure(error: EnvError, env_steps: u64, last_good: &Option<PathBuf>) -> TrainError {
    match error {
        EnvError::NonFiniteAction { index, value } => TrainError::Agent {
            error: AgentError::NonFinite(format!("the policy's action[{index}] is {value}")),
            env_steps,
            last_good: last_good.clone(),
        },
        other => TrainError::Env(other),
    }
}

fn meta(config: &Config, spec: &EnvSpec, env_steps: u64, updates: u64) -> CheckpointMeta {
    CheckpointMeta {
        format: checkpoint::FORMAT,
        algo: config.agent.algo().into(),
        env_id: spec.id.clone(),
        obs_dim: spec.obs_dim,
        act_dim: spec.act_dim,
        env_steps,
        updates,
        cinder_version: env!("CARGO_PKG_VERSION").into(),
    }
}

fn episode_means(episodes: &[crate::envs::EpisodeEnd]) -> (f64, f64) {
    if episodes.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = episodes.len() as f64;
    (
        episodes.iter().map(|e| e.episode_return).sum::<f64>() / n,
        episodes.iter().map(|e| e.length as f64).sum::<f64>() / n,
    )
}

fn progress_bar(wanted: bool, total: u64) -> Option<indicatif::ProgressBar> {
    if !wanted || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} steps ({per_sec}) {msg}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    Some(bar)
}

fn report_eval(bar: &Option<indicatif::ProgressBar>, point: &EvalPoint, result: &EvalResult) {
    let line = format!(
        "eval at {} steps: return {:.1} ± {:.1} over {} episodes",
        point.env_steps,
        point.return_mean,
        point.return_std,
        result.returns.len()
    );
    match bar {
        Some(bar) => bar.set_message(format!("last eval {:.1}", point.return_mean)),
        None => tracing::info!("{line}"),
    }
}

/// The default run directory: `runs/<config stem>-s<seed>-<UTC timestamp>`.
pub fn default_run_dir(config_path: &Path, seed: u64) -> PathBuf {
    let stem = config_path.file_stem().map_or("run".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("runs").join(format!("{stem}-s{seed}-{}", utc_timestamp()))
}

/// `YYYYmmdd-HHMMSS` in UTC, from the system clock.
fn utc_timestamp() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}{month:02}{day:02}-{:02}{:02}{:02}", rem / 3600, rem % 3600 / 60, rem % 60)
}
