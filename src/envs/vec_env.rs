//! N copies of an environment stepped as one batch, with auto-reset.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::{Action, ActionSpace, Env, EnvError, EnvSpec};
use crate::seeding::derive_seed;

/// A finished episode, as the env reported it (raw rewards, before any normalisation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeEnd {
    /// Which copy it ran in.
    pub env_index: usize,
    /// Undiscounted sum of rewards.
    pub episode_return: f64,
    /// Number of steps.
    pub length: usize,
}

/// The batch a [`VecEnv::step`] returns. Row `i` of every array belongs to env copy `i`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VecStep {
    /// `[n, obs_dim]` row-major: the next observation, i.e. the reset observation where an
    /// episode just ended.
    pub obs: Vec<f64>,
    /// `[n]` rewards.
    pub rewards: Vec<f64>,
    /// `[n]` episode ended in a terminal state.
    pub terminated: Vec<bool>,
    /// `[n]` episode was cut short (time limit or simulator trouble).
    pub truncated: Vec<bool>,
    /// `[n]` the true last observation of an episode that ended on this step (what a learner
    /// bootstraps from on truncation); `None` where the episode goes on.
    pub final_obs: Vec<Option<Vec<f64>>>,
    /// Episodes that ended on this step.
    pub episodes: Vec<EpisodeEnd>,
    /// `[n, Σ nvec]` the action masks of the next observations, if the env gives masks
    /// ([`Env::action_mask`]).
    pub masks: Option<Vec<bool>>,
}

/// One env copy's snapshot: its running episode statistics and [`Env::snapshot`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlotSnapshot {
    /// Return of the episode so far.
    pub episode_return: f64,
    /// Steps of the episode so far.
    pub episode_length: usize,
    /// The env's own state.
    pub env: serde_json::Value,
}

/// One env copy with its running episode statistics.
struct Slot {
    env: Box<dyn Env>,
    /// Which copy this is, for error messages.
    index: usize,
    episode_return: f64,
    episode_length: usize,
}

/// What stepping one copy produced, before it is laid into the batch.
struct SlotStep {
    obs: Vec<f64>,
    reward: f64,
    terminated: bool,
    truncated: bool,
    final_obs: Option<Vec<f64>>,
    episode: Option<(f64, usize)>,
    mask: Option<Vec<bool>>,
}

/// Checks that `obs`, from copy `slot` at episode step `step` (0: the reset), has the spec's
/// length and finite values.
fn check_observation(
    spec: &EnvSpec,
    slot: usize,
    step: usize,
    obs: &[f64],
) -> Result<(), EnvError> {
    let detail = if obs.len() != spec.obs_dim {
        format!("observation has {} values, obs_dim is {}", obs.len(), spec.obs_dim)
    } else if let Some(i) = obs.iter().position(|v| !v.is_finite()) {
        format!("observation[{i}] = {} is not finite", obs[i])
    } else {
        return Ok(());
    };
    Err(EnvError::BadObservation { env_id: spec.id.clone(), slot, step, detail })
}

impl Slot {
    /// Starts an episode (see [`Env::reset`]) and returns its checked first observation.
    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        self.episode_return = 0.0;
        self.episode_length = 0;
        let obs = self.env.reset(seed)?;
        check_observation(self.env.spec(), self.index, 0, &obs)?;
        Ok(obs)
    }

    /// The checked action mask of the current state, if the env gives one.
    fn mask(&self) -> Result<Option<Vec<bool>>, EnvError> {
        let Some(mask) = self.env.action_mask() else { return Ok(None) };
        let spec = self.env.spec();
        spec.action_space.check_mask(&mask).map_err(|detail| EnvError::BadMask {
            env_id: spec.id.clone(),
            slot: self.index,
            detail,
        })?;
        Ok(Some(mask))
    }

    /// Steps with `action` (a Box action already clipped), auto-resetting when the episode
    /// ends.
    fn step(&mut self, action: Action<'_>) -> Result<SlotStep, EnvError> {
        let step = self.env.step(action)?;
        self.episode_return += step.reward;
        self.episode_length += 1;
        check_observation(self.env.spec(), self.index, self.episode_length, &step.obs)?;
        let done = step.terminated || step.truncated;
        let (obs, final_obs, episode) = if done {
            let episode = (self.episode_return, self.episode_length);
            // The env continues its own random stream, as Gymnasium's vector envs do.
            (self.reset(None)?, Some(step.obs), Some(episode))
        } else {
            (step.obs, None, None)
        };
        Ok(SlotStep {
            mask: self.mask()?,
            obs,
            reward: step.reward,
            terminated: step.terminated,
            truncated: step.truncated,
            final_obs,
            episode,
        })
    }
}

/// An action as a [`Cell`] holds it between batches.
enum OwnedAction {
    Box(Vec<f64>),
    Discrete(i64),
    MultiDiscrete(Vec<i64>),
}

impl OwnedAction {
    fn new(space: &ActionSpace) -> Self {
        match space {
            ActionSpace::Box { low, .. } => OwnedAction::Box(Vec::with_capacity(low.len())),
            ActionSpace::Discrete { .. } => OwnedAction::Discrete(0),
            ActionSpace::MultiDiscrete { nvec, .. } => {
                OwnedAction::MultiDiscrete(Vec::with_capacity(nvec.len()))
            }
        }
    }

    fn as_action(&self) -> Action<'_> {
        match self {
            OwnedAction::Box(values) => Action::Box(values),
            OwnedAction::Discrete(a) => Action::Discrete(*a),
            OwnedAction::MultiDiscrete(values) => Action::MultiDiscrete(values),
        }
    }

    /// Sets the env action of one row of policy actions: a Box's values clipped to its
    /// bounds (NaN passes through, so that the env rejects it by name), a discrete
    /// component's index `k` (a whole number in `0..n`) as the action `start + k`.
    fn set(&mut self, space: &ActionSpace, row: &[f64]) -> Result<(), String> {
        let index = |k: f64, n: usize| {
            (k.fract() == 0.0 && (0.0..n as f64).contains(&k)).then_some(k as i64).ok_or_else(
                || format!("the policy's action index {k} is not one of 0..{n} ({space})"),
            )
        };
        match (self, space) {
            (OwnedAction::Box(out), ActionSpace::Box { low, high }) => {
                out.clear();
                let clip =
                    |(d, &a): (usize, &f64)| if a.is_nan() { a } else { a.clamp(low[d], high[d]) };
                out.extend(row.iter().enumerate().map(clip));
            }
            (OwnedAction::Discrete(out), ActionSpace::Discrete { n, start }) => {
                *out = start + index(row[0], *n)?;
            }
            (OwnedAction::MultiDiscrete(out), ActionSpace::MultiDiscrete { nvec, start }) => {
                out.clear();
                for ((&k, &n), &s) in row.iter().zip(nvec).zip(start) {
                    out.push(s + index(k, n)?);
                }
            }
            _ => unreachable!("a cell's action is of its env's space"),
        }
        Ok(())
    }
}

/// A copy with its input and output for the batch in flight, locked by the thread stepping it.
struct Cell {
    slot: Slot,
    /// The env action of the batch.
    action: OwnedAction,
    /// What stepping with `action` produced; taken when the batch is assembled.
    result: Option<Result<SlotStep, StepFailure>>,
}

/// Why a copy produced no step.
enum StepFailure {
    Env(EnvError),
    /// The env panicked: the panic is resumed on the calling thread.
    Panic(Box<dyn Any + Send>),
}

/// Locks a cell or the barrier's sleep lock. Neither is held across code that can panic (a
/// cell's lock only around `Slot::step`, whose panics are caught), so neither is poisoned;
/// should one be, its data is still consistent.
fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Steps one copy with its action, keeping the result (or the panic) in the cell.
fn step_cell(cell: &Mutex<Cell>) {
    let cell = &mut *lock(cell);
    let Cell { slot, action, result } = cell;
    let outcome = catch_unwind(AssertUnwindSafe(|| slot.step(action.as_action())));
    *result = Some(match outcome {
        Ok(step) => step.map_err(StepFailure::Env),
        Err(payload) => Err(StepFailure::Panic(payload)),
    });
}

/// A barrier that spins briefly before it sleeps. A batch of env steps takes tens of µs, and
/// waking a sleeping thread costs about as much on this project's 2-vCPU VM (a round trip
/// through a futex measured 30 µs), so a `std::sync::Barrier` ate most of what a second
/// thread gained. Spinning is bounded by `SPIN`, so idle workers (during updates) sleep.
struct SpinBarrier {
    threads: usize,
    arrived: AtomicUsize,
    generation: AtomicUsize,
    lock: Mutex<()>,
    wake: Condvar,
}

impl SpinBarrier {
    const SPIN: Duration = Duration::from_micros(200);

    fn new(threads: usize) -> Self {
        SpinBarrier {
            threads,
            arrived: AtomicUsize::new(0),
            generation: AtomicUsize::new(0),
            lock: Mutex::new(()),
            wake: Condvar::new(),
        }
    }

    fn wait(&self) {
        let generation = self.generation.load(Ordering::Acquire);
        if self.arrived.fetch_add(1, Ordering::AcqRel) + 1 == self.threads {
            // The last to arrive opens the barrier; the store under the lock cannot slip
            // between a sleeper's check and its wait.
            self.arrived.store(0, Ordering::Relaxed);
            let _guard = lock(&self.lock);
            self.generation.store(generation.wrapping_add(1), Ordering::Release);
            self.wake.notify_all();
            return;
        }
        let start = Instant::now();
        let mut spins = 0u32;
        while self.generation.load(Ordering::Acquire) == generation {
            spins = spins.wrapping_add(1);
            if spins.is_multiple_of(64) && start.elapsed() > Self::SPIN {
                let mut guard = lock(&self.lock);
                while self.generation.load(Ordering::Acquire) == generation {
                    guard = self.wake.wait(guard).unwrap_or_else(PoisonError::into_inner);
                }
                return;
            }
            std::hint::spin_loop();
        }
    }
}

/// What the workers and the calling thread share.
struct Batch {
    cells: Arc<[Mutex<Cell>]>,
    /// Index of the next copy to claim in the batch in flight.
    next: AtomicUsize,
    /// Passed by the workers and the caller at the start and at the end of every batch.
    barrier: SpinBarrier,
    /// Tells the workers, waiting at the start barrier, to exit.
    stop: AtomicBool,
}

impl Batch {
    /// Claims and steps copies until every copy of the batch is claimed.
    fn work(&self) {
        loop {
            let i = self.next.fetch_add(1, Ordering::Relaxed);
            match self.cells.get(i) {
                Some(cell) => step_cell(cell),
                None => return,
            }
        }
    }
}

/// Worker threads that live as long as their VecEnv.
struct WorkerPool {
    batch: Arc<Batch>,
    workers: Vec<JoinHandle<()>>,
}

impl WorkerPool {
    fn spawn(cells: Arc<[Mutex<Cell>]>, workers: usize) -> Self {
        let batch = Arc::new(Batch {
            cells,
            next: AtomicUsize::new(0),
            barrier: SpinBarrier::new(workers + 1),
            stop: AtomicBool::new(false),
        });
        let workers = (0..workers)
            .map(|i| {
                let batch = Arc::clone(&batch);
                std::thread::Builder::new()
                    .name(format!("vec-env-{i}"))
                    .spawn(move || {
                        loop {
                            batch.barrier.wait();
                            if batch.stop.load(Ordering::Acquire) {
                                return;
                            }
                            batch.work();
                            batch.barrier.wait();
                        }
                    })
                    .expect("spawning a VecEnv worker thread")
            })
            .collect();
        WorkerPool { batch, workers }
    }

    /// Steps every copy once, on the workers and the calling thread.
    fn run_batch(&self) {
        // The barrier orders these writes and the cells' contents before the workers' reads.
        self.batch.next.store(0, Ordering::Relaxed);
        self.batch.barrier.wait();
        self.batch.work();
        self.batch.barrier.wait();
    }
}

impl Drop for WorkerPool {
    fn drop(&mut self) {
        self.batch.stop.store(true, Ordering::Release);
        self.batch.barrier.wait();
        for worker in self.workers.drain(..) {
            // A worker's panics are caught in `step_cell`, so joining cannot fail.
            let _ = worker.join();
        }
    }
}

/// N copies of one environment stepped together, on one or several threads.
///
/// Copy `i` is first reset with the seed `derive_seed(seed, i)`, so the copies are independent
/// and the whole batch is a function of one seed. The results do not depend on the number of
/// threads: each copy is stepped by exactly one thread, and the batch is assembled in order.
///
/// With `threads > 1`, `threads - 1` worker threads live as long as the VecEnv and the calling
/// thread works too: per batch, every thread claims the next unstepped copy until none is left,
/// which balances copies of uneven cost without a thread spawn per step.
pub struct VecEnv {
    cells: Arc<[Mutex<Cell>]>,
    spec: EnvSpec,
    pool: Option<WorkerPool>,
    /// Whether the env gives action masks, once its first masks (or none) were seen.
    masked: Option<bool>,
}

impl VecEnv {
    /// Wraps `envs` (all of one kind), stepping them on `threads` threads (at least 1).
    ///
    /// Errors if `envs` is empty, if copy 0's spec fails [`EnvSpec::validate`], or if another
    /// copy's spec differs from it.
    ///
    /// # Panics
    /// If a worker thread cannot be spawned.
    pub fn new(envs: Vec<Box<dyn Env>>, threads: usize) -> Result<Self, EnvError> {
        let spec = envs.first().ok_or(EnvError::NoEnvs)?.spec().clone();
        spec.validate()?;
        let mismatch = envs.iter().enumerate().skip(1).find_map(|(copy, env)| {
            spec.difference(env.spec()).map(|detail| EnvError::SpecMismatch { copy, detail })
        });
        if let Some(mismatch) = mismatch {
            return Err(mismatch);
        }
        let cells: Arc<[Mutex<Cell>]> = envs
            .into_iter()
            .enumerate()
            .map(|(index, env)| {
                Mutex::new(Cell {
                    slot: Slot { env, index, episode_return: 0.0, episode_length: 0 },
                    action: OwnedAction::new(&spec.action_space),
                    result: None,
                })
            })
            .collect();
        let threads = threads.clamp(1, cells.len());
        let pool = (threads > 1).then(|| WorkerPool::spawn(Arc::clone(&cells), threads - 1));
        Ok(VecEnv { cells, spec, pool, masked: None })
    }

    /// Number of env copies.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Always false: a VecEnv holds at least one env.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The spec shared by all copies.
    pub fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    /// Resets every copy from seeds derived from `seed`; returns `[n, obs_dim]` observations.
    /// Errors on an observation that does not fit the spec (see [`EnvError::BadObservation`]).
    pub fn reset(&mut self, seed: u64) -> Result<Vec<f64>, EnvError> {
        let mut obs = Vec::with_capacity(self.len() * self.spec.obs_dim);
        for (i, cell) in self.cells.iter().enumerate() {
            obs.extend(lock(cell).slot.reset(Some(derive_seed(seed, i as u64)))?);
        }
        Ok(obs)
    }

    /// `[n, Σ nvec]` action masks of the copies' current states, if the env gives masks
    /// ([`Env::action_mask`]). Errors on a mask that does not fit the space or allows
    /// nothing, and if some copies give masks and others none.
    pub fn masks(&mut self) -> Result<Option<Vec<bool>>, EnvError> {
        let masks =
            self.cells.iter().map(|cell| lock(cell).slot.mask()).collect::<Result<_, _>>()?;
        self.join_masks(masks)
    }

    /// The copies' masks as one batch, checking that all copies, always, give masks or none.
    fn join_masks(&mut self, masks: Vec<Option<Vec<bool>>>) -> Result<Option<Vec<bool>>, EnvError> {
        let masked = *self.masked.get_or_insert(masks[0].is_some());
        if let Some(slot) = masks.iter().position(|m| m.is_some() != masked) {
            let (gives, but) =
                if masked { ("no", "gave masks before") } else { ("a", "gave none before") };
            let detail = format!(
                "the env returned {gives} mask, but {but} (an env gives masks always or never)"
            );
            return Err(EnvError::BadMask { env_id: self.spec.id.clone(), slot, detail });
        }
        Ok(masked.then(|| masks.into_iter().flatten().flatten().collect()))
    }

    /// Snapshots every copy (see [`Env::snapshot`]), in copy order.
    pub fn snapshot(&self) -> Result<Vec<SlotSnapshot>, EnvError> {
        self.cells
            .iter()
            .map(|cell| {
                let slot = &lock(cell).slot;
                Ok(SlotSnapshot {
                    episode_return: slot.episode_return,
                    episode_length: slot.episode_length,
                    env: slot.env.snapshot()?,
                })
            })
            .collect()
    }

    /// Restores every copy from what [`VecEnv::snapshot`] returned.
    pub fn restore(&mut self, snapshots: &[SlotSnapshot]) -> Result<(), EnvError> {
        if snapshots.len() != self.len() {
            return Err(EnvError::BadSnapshot(format!(
                "{} env snapshots for {} env copies",
                snapshots.len(),
                self.len()
            )));
        }
        for (cell, snapshot) in self.cells.iter().zip(snapshots) {
            let slot = &mut lock(cell).slot;
            slot.env.restore(&snapshot.env)?;
            slot.episode_return = snapshot.episode_return;
            slot.episode_length = snapshot.episode_length;
        }
        Ok(())
    }

    /// Steps every copy with its row of policy `actions` (`[n, act_dim]`). A Box row is
    /// clipped to the bounds first (learners keep the unclipped sample, the env sees the
    /// clipped one); a discrete row holds each component's index `k` in `0..n` (a whole
    /// number), which the env gets as the action `start + k`.
    /// Errors on a row that is no action of the space, on what an env reports, and on an
    /// observation or mask (of the step, or of the reset that follows an episode's end) that
    /// does not fit the spec.
    pub fn step(&mut self, actions: &[f64]) -> Result<VecStep, EnvError> {
        let act_dim = self.spec.act_dim();
        if actions.len() != self.len() * act_dim {
            let detail = format!(
                "{} action values for {} env copies of {act_dim} ({})",
                actions.len(),
                self.len(),
                self.spec.action_space
            );
            return Err(EnvError::BadAction { env_id: self.spec.id.clone(), detail });
        }
        for (i, (cell, row)) in self.cells.iter().zip(actions.chunks(act_dim)).enumerate() {
            lock(cell).action.set(&self.spec.action_space, row).map_err(|detail| {
                EnvError::BadAction {
                    env_id: self.spec.id.clone(),
                    detail: format!("env copy {i}: {detail}"),
                }
            })?;
        }

        for cell in self.cells.iter() {
            let Cell { slot, action, .. } = &mut *lock(cell);
            slot.env.send_step(action.as_action())?;
        }
        match &self.pool {
            None => self.cells.iter().for_each(step_cell),
            Some(pool) => pool.run_batch(),
        }
        let results = self.cells.iter().map(|cell| match lock(cell).result.take() {
            Some(Ok(result)) => Ok(result),
            Some(Err(StepFailure::Env(e))) => Err(e),
            Some(Err(StepFailure::Panic(payload))) => std::panic::resume_unwind(payload),
            None => unreachable!("every copy is stepped once per batch"),
        });

        let n = self.len();
        let mut out = VecStep {
            obs: Vec::with_capacity(n * self.spec.obs_dim),
            rewards: Vec::with_capacity(n),
            terminated: Vec::with_capacity(n),
            truncated: Vec::with_capacity(n),
            final_obs: Vec::with_capacity(n),
            episodes: Vec::new(),
            masks: None,
        };
        let mut masks = Vec::with_capacity(n);
        for (env_index, result) in results.enumerate() {
            let s = result?;
            masks.push(s.mask);
            out.obs.extend(s.obs);
            out.rewards.push(s.reward);
            out.terminated.push(s.terminated);
            out.truncated.push(s.truncated);
            out.final_obs.push(s.final_obs);
            if let Some((episode_return, length)) = s.episode {
                out.episodes.push(EpisodeEnd { env_index, episode_return, length });
            }
        }
        out.masks = self.join_masks(masks)?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::{Pendulum, Step};

    /// A bad observation an env returns in one episode, at one episode step (0: the reset).
    #[derive(Clone, Copy)]
    struct Fault {
        episode: usize,
        step: usize,
        kind: FaultKind,
    }

    #[derive(Clone, Copy)]
    enum FaultKind {
        TooShort,
        Nan,
    }

    /// A two-value observation that stays `[0.5, 0.5]`, but for its fault; 4-step episodes.
    struct Faulty {
        spec: EnvSpec,
        fault: Option<Fault>,
        episode: usize,
        t: usize,
    }

    impl Faulty {
        fn new(fault: Option<Fault>) -> Self {
            let spec = EnvSpec {
                id: "Faulty-v0".into(),
                obs_dim: 2,
                action_space: ActionSpace::Box { low: vec![-1.0], high: vec![1.0] },
                max_episode_steps: 4,
            };
            Faulty { spec, fault, episode: 0, t: 0 }
        }

        fn obs(&self) -> Vec<f64> {
            let mut obs = vec![0.5; 2];
            match self.fault {
                Some(Fault { episode, step, kind })
                    if (episode, step) == (self.episode, self.t) =>
                {
                    match kind {
                        FaultKind::TooShort => obs.truncate(1),
                        FaultKind::Nan => obs[1] = f64::NAN,
                    }
                }
                _ => {}
            }
            obs
        }
    }

    impl Env for Faulty {
        fn spec(&self) -> &EnvSpec {
            &self.spec
        }
        fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
            if seed.is_some() {
                self.episode = 0;
            } else {
                self.episode += 1;
            }
            self.t = 0;
            Ok(self.obs())
        }
        fn step(&mut self, _action: Action<'_>) -> Result<Step, EnvError> {
            self.t += 1;
            let truncated = self.t == self.spec.max_episode_steps;
            Ok(Step { obs: self.obs(), reward: 0.0, terminated: false, truncated })
        }
        fn state(&self) -> Vec<f64> {
            vec![]
        }
        fn set_state(&mut self, _state: &[f64]) -> Result<Vec<f64>, EnvError> {
            Ok(self.obs())
        }
    }

    /// Three Faulty copies, copy 1 with `fault`.
    fn faulty(fault: Fault) -> Vec<Box<dyn Env>> {
        (0..3).map(|i| Box::new(Faulty::new((i == 1).then_some(fault))) as Box<dyn Env>).collect()
    }

    /// Steps a VecEnv of [`faulty`] copies through three episodes; returns the first error.
    fn first_error(fault: Fault, threads: usize) -> EnvError {
        let mut venv = VecEnv::new(faulty(fault), threads).unwrap();
        if let Err(e) = venv.reset(1) {
            return e;
        }
        for _ in 0..12 {
            if let Err(e) = venv.step(&[0.0; 3]) {
                return e;
            }
        }
        panic!("no error in three episodes")
    }

    #[test]
    fn a_short_reset_observation_is_an_error_naming_env_copy_and_step() {
        let fault = Fault { episode: 0, step: 0, kind: FaultKind::TooShort };
        let err = first_error(fault, 1);
        assert_eq!(
            err.to_string(),
            "Faulty-v0, env copy 1, reset: observation has 1 values, obs_dim is 2"
        );
        assert!(matches!(err, EnvError::BadObservation { slot: 1, step: 0, .. }), "{err:?}");
    }

    #[test]
    fn a_nan_in_a_step_observation_is_an_error_on_any_thread_count() {
        let fault = Fault { episode: 1, step: 3, kind: FaultKind::Nan };
        for threads in [1, 2] {
            let err = first_error(fault, threads);
            assert_eq!(
                err.to_string(),
                "Faulty-v0, env copy 1, episode step 3: observation[1] = NaN is not finite"
            );
        }
        let fault = Fault { episode: 0, step: 2, kind: FaultKind::TooShort };
        let err = first_error(fault, 1);
        assert_eq!(
            err,
            EnvError::BadObservation {
                env_id: "Faulty-v0".into(),
                slot: 1,
                step: 2,
                detail: "observation has 1 values, obs_dim is 2".into()
            }
        );
    }

    #[test]
    fn a_bad_observation_from_an_auto_reset_is_an_error() {
        let fault = Fault { episode: 2, step: 0, kind: FaultKind::Nan };
        let err = first_error(fault, 1);
        assert_eq!(
            err.to_string(),
            "Faulty-v0, env copy 1, reset: observation[1] = NaN is not finite"
        );
    }

    #[test]
    fn new_refuses_no_envs_bad_specs_and_mixed_specs() {
        assert_eq!(VecEnv::new(Vec::new(), 1).err(), Some(EnvError::NoEnvs));

        let mut bad = Faulty::new(None);
        bad.spec.action_space = ActionSpace::Box { low: vec![2.0], high: vec![1.0] };
        let err = VecEnv::new(vec![Box::new(bad)], 1).err().unwrap();
        assert_eq!(err.to_string(), "Faulty-v0: bad env spec: action low[0] = 2 > high[0] = 1");

        let mut longer = Faulty::new(None);
        longer.spec.max_episode_steps = 5;
        let envs: Vec<Box<dyn Env>> =
            vec![Box::new(Faulty::new(None)), Box::new(Faulty::new(None)), Box::new(longer)];
        let err = VecEnv::new(envs, 1).err().unwrap();
        assert_eq!(
            err.to_string(),
            "env copy 2's spec differs from copy 0's: max_episode_steps is 5, not 4"
        );

        let envs: Vec<Box<dyn Env>> = vec![Box::new(Faulty::new(None)), Box::new(Pendulum::new())];
        let err = VecEnv::new(envs, 1).err().unwrap();
        assert_eq!(
            err,
            EnvError::SpecMismatch {
                copy: 1,
                detail: r#"id is "Pendulum-v1", not "Faulty-v0""#.into()
            }
        );
    }

    /// A `Discrete(3, start = -1)` env that records the action it got and allows, at episode
    /// step t, the actions its `mask` function gives; 5-step episodes.
    struct Masked {
        spec: EnvSpec,
        mask: fn(usize) -> Option<Vec<bool>>,
        t: usize,
        got: Option<i64>,
    }

    impl Masked {
        fn boxed(mask: fn(usize) -> Option<Vec<bool>>) -> Box<dyn Env> {
            let spec = EnvSpec {
                id: "Masked-v0".into(),
                obs_dim: 1,
                action_space: ActionSpace::Discrete { n: 3, start: -1 },
                max_episode_steps: 5,
            };
            Box::new(Masked { spec, mask, t: 0, got: None })
        }
    }

    impl Env for Masked {
        fn spec(&self) -> &EnvSpec {
            &self.spec
        }
        fn reset(&mut self, _seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
            self.t = 0;
            Ok(vec![0.0])
        }
        fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
            self.got = Some(self.spec.discrete_action(action)?);
            self.t += 1;
            let obs = vec![self.got.unwrap() as f64];
            Ok(Step { obs, reward: 0.0, terminated: false, truncated: self.t == 5 })
        }
        fn action_mask(&self) -> Option<Vec<bool>> {
            (self.mask)(self.t)
        }
        fn state(&self) -> Vec<f64> {
            vec![]
        }
        fn set_state(&mut self, _state: &[f64]) -> Result<Vec<f64>, EnvError> {
            Ok(vec![0.0])
        }
    }

    /// Allows action t mod 3 (as an index) at episode step t.
    fn rotating(t: usize) -> Option<Vec<bool>> {
        Some((0..3).map(|k| k == t % 3).collect())
    }

    #[test]
    fn discrete_rows_are_indices_the_env_gets_as_start_plus_index() {
        let mut venv =
            VecEnv::new(vec![Masked::boxed(|_| None), Masked::boxed(|_| None)], 1).unwrap();
        venv.reset(0).unwrap();
        assert_eq!(venv.masks(), Ok(None));
        let step = venv.step(&[0.0, 2.0]).unwrap();
        assert_eq!(step.obs, [-1.0, 1.0], "index 0 is action -1, index 2 is action 1");
        assert_eq!(step.masks, None);
        for (bad, what) in [(1.5, "1.5"), (3.0, "3"), (-1.0, "-1")] {
            let err = venv.step(&[0.0, bad]).unwrap_err();
            assert_eq!(
                err.to_string(),
                format!(
                    "Masked-v0: bad action: env copy 1: the policy's action index {what} is not \
                     one of 0..3 (Discrete(3, start=-1))"
                )
            );
        }
        let err = venv.step(&[0.0]).unwrap_err();
        assert!(err.to_string().contains("1 action values for 2 env copies of 1"), "{err}");
    }

    #[test]
    fn masks_come_with_every_observation_auto_resets_included() {
        for threads in [1, 2] {
            let envs = vec![Masked::boxed(rotating), Masked::boxed(rotating)];
            let mut venv = VecEnv::new(envs, threads).unwrap();
            venv.reset(0).unwrap();
            assert_eq!(venv.masks().unwrap().unwrap(), [true, false, false, true, false, false]);
            for t in 1..=5 {
                let step = venv.step(&[0.0, 0.0]).unwrap();
                // After the fifth step, the auto-reset's state (t = 0) gives the mask.
                let allowed = if t == 5 { 0 } else { t % 3 };
                let row: Vec<bool> = (0..3).map(|k| k == allowed).collect();
                assert_eq!(step.masks.unwrap(), [row.clone(), row].concat(), "step {t}");
            }
        }
    }

    #[test]
    fn masks_that_allow_nothing_or_come_and_go_are_errors_naming_the_copy() {
        let nothing_at_2 = |t: usize| Some(vec![t != 2; 3]);
        let mut venv =
            VecEnv::new(vec![Masked::boxed(rotating), Masked::boxed(nothing_at_2)], 1).unwrap();
        venv.reset(0).unwrap();
        venv.step(&[0.0, 0.0]).unwrap();
        let err = venv.step(&[0.0, 0.0]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "Masked-v0, env copy 1: bad action mask: the action mask allows no action"
        );

        let some_none = |t: usize| (t < 1).then(|| vec![true; 3]);
        let mut venv = VecEnv::new(vec![Masked::boxed(some_none)], 1).unwrap();
        venv.reset(0).unwrap();
        assert!(venv.masks().unwrap().is_some());
        let err = venv.step(&[0.0]).unwrap_err();
        assert!(err.to_string().contains("returned no mask, but gave masks before"), "{err}");

        let short = |_| Some(vec![true; 2]);
        let mut venv = VecEnv::new(vec![Masked::boxed(short)], 1).unwrap();
        venv.reset(0).unwrap();
        let err = venv.masks().unwrap_err();
        assert!(
            err.to_string()
                .contains("the action mask has 2 entries, Discrete(3, start=-1) needs 3"),
            "{err}"
        );
    }

    fn pendulums(n: usize) -> Vec<Box<dyn Env>> {
        (0..n).map(|_| Box::new(Pendulum::new()) as Box<dyn Env>).collect()
    }

    #[test]
    fn auto_resets_and_keeps_final_obs() {
        let mut venv = VecEnv::new(pendulums(2), 1).unwrap();
        venv.reset(7).unwrap();
        let mut last = None;
        for t in 0..200 {
            let step = venv.step(&[0.5, -0.5]).unwrap();
            if t < 199 {
                assert!(step.final_obs.iter().all(Option::is_none));
                last = Some(step.obs.clone());
            } else {
                assert_eq!(step.truncated, vec![true, true]);
                assert_eq!(step.terminated, vec![false, false]);
                let final_obs = step.final_obs[0].clone().unwrap();
                // The final obs continues the trajectory; the batch obs is a fresh reset.
                assert_ne!(final_obs, step.obs[0..3].to_vec());
                assert_ne!(last.as_ref().unwrap()[0..3], final_obs[..]);
                assert_eq!(step.episodes.len(), 2);
                assert_eq!(step.episodes[0].length, 200);
            }
        }
    }

    #[test]
    fn threads_do_not_change_results() {
        let run = |threads| {
            let mut venv = VecEnv::new(pendulums(5), threads).unwrap();
            let mut trace = venv.reset(3).unwrap();
            for t in 0..450 {
                let a: Vec<f64> = (0..5).map(|i| ((t * 7 + i) as f64 * 0.37).sin() * 3.0).collect();
                let s = venv.step(&a).unwrap();
                trace.extend(s.obs);
                trace.extend(s.rewards);
            }
            trace
        };
        assert_eq!(run(1), run(2));
        assert_eq!(run(1), run(3));
    }

    #[test]
    fn copies_get_distinct_seeds() {
        let mut venv = VecEnv::new(pendulums(3), 1).unwrap();
        let obs = venv.reset(0).unwrap();
        assert_ne!(obs[0..3], obs[3..6]);
        assert_ne!(obs[3..6], obs[6..9]);
    }
}
