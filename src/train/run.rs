//! One run of the training loop, phase by phase: at an evaluation point take the last
//! evaluation's result, start the next evaluation and write the checkpoints due; collect a
//! rollout and learn from it; log; and finish with `summary.json`.
//!
//! An evaluation runs on its own thread (see [`Evaluation`]) from its evaluation point to the
//! next one (or the end of the run), beside the updates in between, and its result is taken
//! there, just before the next `last/` is written: at a fixed point of the loop, whatever the
//! timing, so that every log, checkpoint and resume state is the same from run to run (the
//! logs in the same order) and holds what evaluating inline would have written. A stop waits
//! for the evaluation under way and takes it into `last/`, whose resume state keeps its row for
//! the next evaluation point (see [`LoopState::unlogged_eval`]); a rollout or update that fails
//! takes and logs it first, so no evaluation is lost.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::error::{io, policy_failure};
use super::evaluation::Evaluation;
use super::{Summary, TrainError, TrainOptions, eval_seed};
use crate::agents::{Agent, UpdateStats};
use crate::checkpoint::{
    self, Checkpoint, CheckpointError, CheckpointMeta, LoopState, Normalizers, ResumeState,
};
use crate::collector::Collector;
use crate::config::Config;
use crate::envs::{EnvError, EpisodeEnd, VecEnv};
use crate::logger::RunLogger;
use crate::normalize::{ObsNormalizer, RewardScaler};
use crate::observer::{
    CheckpointSaved, Observed, Observer, RolloutEnd, RunStart, Signal, StopReason,
};
use crate::run_dir::{CheckpointKind, EvalPoint, EvalRow, RunDir, TrainRow};
use crate::seeding::{Stream, stream_seed};

/// An evaluation whose result the loop has not taken yet.
struct PendingEval {
    /// Env steps trained when it started.
    env_steps: u64,
    evaluation: Evaluation,
    /// `best/` with the agent as it was when the evaluation started, to put in place if the
    /// result is the best so far (by then the agent has trained on).
    best_candidate: checkpoint::Staged,
}

/// What the loop works with.
pub(super) struct Run<'a> {
    config: &'a Config,
    options: &'a TrainOptions,
    /// The run directory's files.
    dir: RunDir,
    agent: &'a mut dyn Agent,
    collector: Collector,
    /// The evaluation envs, `None` while an evaluation has them.
    eval_venv: Option<VecEnv>,
    /// The evaluation started at the last evaluation point, until its result is taken at the
    /// next one.
    pending: Option<PendingEval>,
    logger: RunLogger,
    /// Told of everything after the logger, in their order.
    observers: Vec<&'a mut dyn Observer>,
    /// The first stop an observer asked for, acted on at the next update boundary.
    stop_asked: Option<StopReason>,
    state: LoopState,
    /// `train.checkpoint_steps`, sorted and deduplicated.
    milestones: Vec<u64>,
    /// Where the last good checkpoint is, for the error of a diverged update.
    last_good: Option<PathBuf>,
    /// Whether the warning that the env cannot be snapshotted was given.
    warned_no_snapshot: bool,
    /// Wall time counts over all sessions of the run.
    session_start: Instant,
}

impl<'a> Run<'a> {
    /// A new run in `options.run_dir`.
    pub(super) fn start(
        config: &'a Config,
        options: &'a TrainOptions,
        agent: &'a mut dyn Agent,
        venv: VecEnv,
        eval_venv: VecEnv,
    ) -> Result<Self, TrainError> {
        let run_dir = &options.run_dir;
        let spec = venv.spec().clone();
        let obs_norm = config.train.normalize_obs.then(|| ObsNormalizer::new(spec.obs_dim));
        let reward_scaler =
            config.train.normalize_reward.then(|| RewardScaler::new(venv.len(), agent.gamma()));
        let seed = stream_seed(config.train.seed, Stream::TrainEnvs);
        let collector = Collector::new(venv, seed, obs_norm, reward_scaler)?;
        std::fs::create_dir_all(run_dir).map_err(io(&run_dir.display().to_string()))?;
        RunDir::new(run_dir).write_config(config)?;
        let logger = RunLogger::create(run_dir).map_err(io("creating logs"))?;
        Ok(Self::new(config, options, agent, collector, eval_venv, logger, LoopState::default()))
    }

    fn new(
        config: &'a Config,
        options: &'a TrainOptions,
        agent: &'a mut dyn Agent,
        collector: Collector,
        eval_venv: VecEnv,
        logger: RunLogger,
        state: LoopState,
    ) -> Self {
        let mut milestones = config.train.checkpoint_steps.clone();
        milestones.sort_unstable();
        milestones.dedup();
        Run {
            config,
            options,
            dir: RunDir::new(&options.run_dir),
            agent,
            collector,
            eval_venv: Some(eval_venv),
            pending: None,
            logger,
            observers: Vec::new(),
            stop_asked: None,
            state,
            milestones,
            last_good: None,
            warned_no_snapshot: false,
            session_start: Instant::now(),
        }
    }

    /// The run in `options.run_dir`, as its `last/` checkpoint left it; its logs are cut back
    /// to it.
    pub(super) fn resume(
        config: &'a Config,
        options: &'a TrainOptions,
        agent: &'a mut dyn Agent,
        venv: VecEnv,
        eval_venv: VecEnv,
    ) -> Result<Self, TrainError> {
        let run_dir = &options.run_dir;
        let dir = RunDir::new(run_dir);
        let last = dir.last();
        let checkpoint = open_last(&last)?;
        check_resumable(config, &checkpoint, agent.name(), &venv)?;
        let resume = checkpoint.resume_state()?;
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
        // A session that quit at once (a second Ctrl-C) while a best/ candidate was staged
        // left it behind; resuming redoes its evaluation.
        checkpoint::remove_staged(&dir.best())?;
        agent.load(&last).map_err(CheckpointError::from)?;
        let Normalizers { obs, reward } = checkpoint.normalizers;
        let collector = Collector::restore(venv, resume.collector, obs, reward)?;
        let logger = RunLogger::resume(run_dir, &resume.logs).map_err(io("resuming logs"))?;
        // train.total_steps may have changed.
        dir.write_config(config)?;
        let mut run = Self::new(config, options, agent, collector, eval_venv, logger, state);
        run.last_good = Some(last);
        Ok(run)
    }

    /// Trains to `train.total_steps`, or until a stop is requested, telling `observers`.
    pub(super) fn run(
        mut self,
        observers: &'a mut [&mut dyn Observer],
    ) -> Result<Summary, TrainError> {
        self.observers = observers.iter_mut().map(|o| &mut **o as &mut dyn Observer).collect();
        let total = self.config.train.total_steps;
        // The loop ends at the first whole rollout at or past the budget.
        let batch = (self.agent.n_steps() * self.collector.venv().len()) as u64;
        let planned = total.div_ceil(batch) * batch;
        let rounded = if planned == total {
            String::new()
        } else {
            format!(" (train.total_steps = {total} rounded up to whole rollouts of {batch})")
        };
        tracing::info!(
            "{} {} on {} for {planned} env steps{rounded}, seed {}, in {}",
            if self.last_good.is_some() { "resuming" } else { "training" },
            self.agent.name(),
            self.collector.venv().spec().id,
            self.config.train.seed,
            self.options.run_dir.display()
        );
        let start = RunStart {
            run_dir: &self.options.run_dir,
            env_steps: self.state.env_steps,
            planned_steps: planned,
            resumed: self.last_good.is_some(),
        };
        self.notify(|o| o.on_start(&start))?;
        loop {
            if self.eval_due() {
                // The last evaluation has had the updates since its point to play its episodes.
                self.take_evaluation()?;
                self.start_evaluation()?;
            }
            if self.state.env_steps >= total {
                break;
            }
            let (stats, episodes) = match self.collect_and_learn() {
                Ok(learned) => learned,
                Err(e) => {
                    // The evaluation under way is of an earlier step: its row is logged (or
                    // its own failure, which came first, reported) before the error ends the
                    // run.
                    self.take_evaluation()?;
                    return Err(e);
                }
            };
            if self.state.updates.is_multiple_of(self.config.train.log_every as u64) {
                self.log_update(&stats, &episodes)?;
            }
            let asked = self.stop_asked.take();
            if let Some(reason) = asked.or_else(|| self.options.stop_reason(self.state.env_steps)) {
                return Err(self.stop(reason));
            }
        }
        // The final evaluation, started at this last evaluation point.
        self.take_evaluation()?;
        self.finish()
    }

    /// Wall time of the run over all its sessions.
    fn wall(&self) -> f64 {
        self.state.wall_s + self.session_start.elapsed().as_secs_f64()
    }

    /// Evaluate at step 0, every `eval.every` steps, at checkpoint milestones and at the end.
    fn eval_due(&self) -> bool {
        let s = &self.state;
        let at_milestone = self.milestones.get(s.next_milestone).is_some_and(|&m| s.env_steps >= m);
        s.env_steps >= s.next_eval || at_milestone || s.env_steps >= self.config.train.total_steps
    }

    /// Writes `last/` (so that resuming from it redoes this evaluation), starts evaluating
    /// the deterministic policy, stages its `best/` candidate and writes the milestone
    /// checkpoints now due.
    fn start_evaluation(&mut self) -> Result<(), TrainError> {
        debug_assert!(self.pending.is_none(), "the last evaluation's result was taken");
        let t = Instant::now();
        self.save_last()?;
        self.state.time.io_s += t.elapsed().as_secs_f64();
        let env_steps = self.state.env_steps;
        let venv = self.eval_venv.take().expect("the evaluation envs are back");
        let obs_norm = self.collector.obs_norm.clone();
        let seed = eval_seed(self.config);
        // Its time is the evaluation's, not io_s (an agent without a policy snapshot evaluates
        // right here).
        let background = self.config.eval.background;
        let evaluation = Evaluation::start(&mut *self.agent, venv, obs_norm, seed, background)
            .map_err(io("starting the evaluation thread"))?;

        // While the evaluation plays, the checkpoints of the agent as it is now.
        let t = Instant::now();
        let first_milestone = self.state.next_milestone;
        while self.milestones.get(self.state.next_milestone).is_some_and(|&m| env_steps >= m) {
            self.state.next_milestone += 1;
        }
        let meta = self.meta();
        let norms = self.normalizers();
        let agent = &*self.agent;
        let best_candidate =
            checkpoint::stage(&self.dir.best(), agent, &meta, self.config, &norms, None)?;
        for i in first_milestone..self.state.next_milestone {
            let kind = CheckpointKind::Milestone(self.milestones[i]);
            let path = self.dir.checkpoint(kind);
            checkpoint::save(&path, &*self.agent, &meta, self.config, &norms, None)?;
            let saved = CheckpointSaved { kind, path: &path, env_steps };
            self.notify(|o| o.on_checkpoint(&saved))?;
        }
        let s = &mut self.state;
        while s.next_eval <= s.env_steps {
            s.next_eval = match self.config.eval.every {
                0 => u64::MAX,
                every => s.next_eval + every,
            };
        }
        self.pending = Some(PendingEval { env_steps, evaluation, best_candidate });
        self.state.time.io_s += t.elapsed().as_secs_f64();
        Ok(())
    }

    /// Takes the result of the evaluation under way, if any, and logs it (or the one a stop
    /// took before the run was resumed).
    fn take_evaluation(&mut self) -> Result<(), TrainError> {
        self.settle_evaluation()?;
        self.log_evaluation()
    }

    /// Waits for the evaluation under way, if any, records its result in the loop state (to be
    /// logged by [`Run::log_evaluation`]) and puts its `best/` candidate in place if it is the
    /// best so far.
    fn settle_evaluation(&mut self) -> Result<(), TrainError> {
        let Some(PendingEval { env_steps, evaluation, best_candidate }) = self.pending.take()
        else {
            return Ok(());
        };
        let (outcome, held_up) = evaluation.join();
        self.eval_venv = Some(outcome.venv);
        self.state.time.eval_s += outcome.compute.as_secs_f64();
        self.state.time.eval_wait_s += held_up.as_secs_f64();
        let result = match outcome.result {
            Ok(result) => result,
            Err(e) => {
                // The evaluation's error is the one to report; its candidate is of no use.
                let _ = best_candidate.discard();
                return Err(policy_failure(e, env_steps, &self.last_good));
            }
        };
        let point = EvalPoint { env_steps, return_mean: result.mean(), return_std: result.std() };
        let t = Instant::now();
        if self.record_eval(point) {
            best_candidate.commit()?;
            let path = self.dir.best();
            let saved = CheckpointSaved { kind: CheckpointKind::Best, path: &path, env_steps };
            self.notify(|o| o.on_checkpoint(&saved))?;
        } else {
            best_candidate.discard()?;
        }
        self.state.unlogged_eval = Some(EvalRow { point, episodes: result.returns.len() });
        self.state.time.io_s += t.elapsed().as_secs_f64();
        Ok(())
    }

    /// Writes the row of the evaluation taken last, if it is not logged yet.
    fn log_evaluation(&mut self) -> Result<(), TrainError> {
        let Some(row) = self.state.unlogged_eval.take() else {
            return Ok(());
        };
        let t = Instant::now();
        self.notify(|o| o.on_eval(&row))?;
        self.state.time.io_s += t.elapsed().as_secs_f64();
        Ok(())
    }

    /// Records an evaluation in the loop state; returns whether it is the best so far.
    fn record_eval(&mut self, point: EvalPoint) -> bool {
        let s = &mut self.state;
        if let Some(target) = self.config.train.target_return
            && s.first_step_at_target.is_none()
            && point.return_mean >= target
        {
            s.first_step_at_target = Some(point.env_steps);
        }
        s.last_eval = Some(point);
        let improved = s.best_eval.is_none_or(|b| point.return_mean > b.return_mean);
        if improved {
            s.best_eval = Some(point);
        }
        improved
    }

    /// Collects one rollout and lets the agent learn from it.
    fn collect_and_learn(&mut self) -> Result<(UpdateStats, Vec<EpisodeEnd>), TrainError> {
        let env_steps = self.state.env_steps;
        let n_steps = self.agent.n_steps();
        let (rollout, episodes) = self
            .collector
            .collect(&mut *self.agent, n_steps)
            .map_err(|e| policy_failure(e, env_steps, &self.last_good))?;
        let batch = rollout.len() as u64;
        self.state.env_steps += batch;
        let collected = RolloutEnd { env_steps: self.state.env_steps, episodes: &episodes };
        self.notify(|o| o.on_rollout(&collected))?;
        let t = Instant::now();
        let progress = env_steps as f64 / self.config.train.total_steps as f64;
        // A diverged update returns here, before anything is saved: `last/` stays good.
        let stats = self.agent.learn(&rollout, progress).map_err(|error| TrainError::Agent {
            error,
            env_steps: self.state.env_steps,
            last_good: self.last_good.clone(),
        })?;
        self.state.time.update_s += t.elapsed().as_secs_f64();
        self.state.updates += 1;
        Ok((stats, episodes))
    }

    /// Tells the update's `train.csv` row (the logger writes it, and its TensorBoard scalars).
    fn log_update(
        &mut self,
        stats: &UpdateStats,
        episodes: &[EpisodeEnd],
    ) -> Result<(), TrainError> {
        let t = Instant::now();
        let wall_s = self.wall();
        let env_steps = self.state.env_steps;
        let (ep_return, ep_length) = episode_means(episodes).unzip();
        let row = TrainRow {
            env_steps,
            wall_s,
            sps: env_steps as f64 / wall_s,
            stats: stats.values.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
            ep_return,
            ep_length,
        };
        self.notify(|o| o.on_update(&row))?;
        self.state.time.io_s += t.elapsed().as_secs_f64();
        Ok(())
    }

    /// Takes the evaluation under way (waiting for it), writes `last/` at this step and
    /// returns the [`TrainError::Stopped`] that says where it is and why.
    fn stop(mut self, reason: StopReason) -> TrainError {
        if let Err(e) = self.settle_evaluation().and_then(|()| self.save_last()) {
            return e;
        }
        // Its row goes after the checkpoint, for whoever reads the stopped run's logs: resuming
        // cuts it off and logs it again at the next evaluation point, in the uninterrupted
        // run's order.
        if let Err(e) = self.log_evaluation() {
            return e;
        }
        TrainError::Stopped { env_steps: self.state.env_steps, checkpoint: self.dir.last(), reason }
    }

    /// Writes `last/` (with the final evaluation) and `summary.json`, and flushes the logs.
    fn finish(mut self) -> Result<Summary, TrainError> {
        let t = Instant::now();
        self.save_last()?;
        self.state.time.io_s += t.elapsed().as_secs_f64();
        self.record_time();
        let s = &self.state;
        let summary = Summary {
            env: self.collector.venv().spec().id.clone(),
            algo: self.agent.name().to_string(),
            seed: self.config.train.seed,
            env_steps: s.env_steps,
            updates: s.updates,
            wall_s: s.wall_s,
            train_sps: s.env_steps as f64 / (s.wall_s - s.time.eval_wait_s).max(1e-9),
            time: s.time.clone(),
            best_eval: s.best_eval,
            final_eval: s.last_eval,
            target_return: self.config.train.target_return,
            first_step_at_target: s.first_step_at_target,
        };
        self.dir.write_summary(&summary)?;
        self.logger.flush().map_err(io("logs"))?;
        Ok(summary)
    }

    fn normalizers(&self) -> Normalizers {
        Normalizers {
            obs: self.collector.obs_norm.clone(),
            reward: self.collector.reward_scaler.clone(),
        }
    }

    fn meta(&self) -> CheckpointMeta {
        let spec = self.collector.venv().spec();
        CheckpointMeta {
            format: checkpoint::FORMAT,
            algo: self.agent.name().to_string(),
            env_id: spec.id.clone(),
            obs_dim: spec.obs_dim,
            act_dim: spec.act_dim(),
            action_space: Some(spec.action_space.clone()),
            env_steps: self.state.env_steps,
            updates: self.state.updates,
            cinder_version: env!("CARGO_PKG_VERSION").into(),
        }
    }

    /// Records the time spent so far into the loop state.
    fn record_time(&mut self) {
        let wall_s = self.wall();
        self.session_start = Instant::now();
        let timing = self.collector.timing();
        self.state.wall_s = wall_s;
        self.state.time.env_s = timing.env.as_secs_f64();
        self.state.time.inference_s = timing.policy.as_secs_f64();
    }

    /// Writes `last/` with what resuming from it needs (unless the env cannot be snapshotted:
    /// then `last/` is still written, only without `resume.json`).
    fn save_last(&mut self) -> Result<(), TrainError> {
        self.record_time();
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
        let dir = self.dir.last();
        let (meta, norms) = (self.meta(), self.normalizers());
        checkpoint::save(&dir, &*self.agent, &meta, self.config, &norms, resume.as_ref())?;
        let (kind, env_steps) = (CheckpointKind::Last, self.state.env_steps);
        self.notify(|o| o.on_checkpoint(&CheckpointSaved { kind, path: &dir, env_steps }))?;
        self.last_good = Some(dir);
        Ok(())
    }

    /// Tells the run's logs, then the observers, of an event; keeps the first stop asked for.
    fn notify(
        &mut self,
        mut tell: impl FnMut(&mut dyn Observer) -> Observed,
    ) -> Result<(), TrainError> {
        let logger: &mut dyn Observer = &mut self.logger;
        let observers = self.observers.iter_mut().map(|o| &mut **o as &mut dyn Observer);
        for observer in std::iter::once(logger).chain(observers) {
            if let Signal::Stop(reason) = tell(observer)? {
                self.stop_asked.get_or_insert(reason);
            }
        }
        Ok(())
    }
}

/// Opens `last/`, first putting back a save that was interrupted between its renames.
fn open_last(last: &Path) -> Result<Checkpoint, TrainError> {
    if checkpoint::recover_interrupted_save(last)? {
        tracing::warn!("{}: restored from a save that was interrupted", last.display());
    }
    if !last.is_dir() {
        return Err(TrainError::Resume(format!(
            "{} is missing: the run wrote no checkpoint to resume from",
            last.display()
        )));
    }
    Ok(Checkpoint::open(last)?)
}

/// A run resumes with the config, agent and envs it was trained with (only
/// `train.total_steps` and `env.threads` may change).
fn check_resumable(
    config: &Config,
    checkpoint: &Checkpoint,
    agent: &str,
    venv: &VecEnv,
) -> Result<(), TrainError> {
    let last = checkpoint.dir.display();
    if checkpoint.meta.format != checkpoint::FORMAT {
        return Err(TrainError::Resume(format!(
            "{last} has checkpoint format {}, written by an older cinder whose optimiser state \
             this one cannot read (format {}): its policy can still be evaluated, rendered and \
             exported, but training cannot resume from it",
            checkpoint.meta.format,
            checkpoint::FORMAT
        )));
    }
    let mut trained_with = checkpoint.config.clone();
    trained_with.train.total_steps = config.train.total_steps;
    // Results do not depend on the number of stepping threads (tested), so it may change.
    trained_with.env.threads = config.env.threads;
    if trained_with != *config {
        return Err(TrainError::Resume(format!(
            "the config differs from {last}/config.toml, the one the run was trained with \
             (only train.total_steps and env.threads may change)"
        )));
    }
    if checkpoint.meta.algo != agent {
        return Err(TrainError::Resume(format!(
            "{last} was written by a {} agent, the agent given is {agent}",
            checkpoint.meta.algo
        )));
    }
    checkpoint.check_env(venv.spec()).map_err(|e| TrainError::Resume(e.to_string()))
}

/// Mean return and length of the episodes that ended (None if none did).
fn episode_means(episodes: &[EpisodeEnd]) -> Option<(f64, f64)> {
    if episodes.is_empty() {
        return None;
    }
    let n = episodes.len() as f64;
    Some((
        episodes.iter().map(|e| e.episode_return).sum::<f64>() / n,
        episodes.iter().map(|e| e.length as f64).sum::<f64>() / n,
    ))
}
