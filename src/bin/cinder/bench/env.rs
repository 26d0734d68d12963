//! What an environment step costs.
//!
//! [`env_bench`] times a MuJoCo env (Walker2d-v4 by default, any of [`BENCHED`]) three ways: a
//! raw `mj_step`, one env step (frame skip × `mj_step`, `mj_rnePostConstraint`, reward,
//! observation) and batched steps of a [`VecEnv`] on 1..n threads. The raw and the env loop
//! follow the same trajectories (same reset states, same actions; an untimed copy of the env
//! tells the raw loop where episodes end), so their ratio is the env's own overhead. Each measurement is split into rounds,
//! the competing loops alternate round by round, and the fastest round is reported: that is the
//! cost without interference from other processes, which only ever add time.

use std::fmt;
use std::sync::Arc;
use std::time::{Duration, Instant};

use mujoco_rs::prelude::{MjData, MjModel};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use cinder::envs::mujoco::{MujocoEnv, MujocoModel, MujocoTask};
use cinder::envs::{
    Action, AntTask, AntV5Task, Env, EnvError, HalfCheetahTask, HalfCheetahV5Task, HopperTask,
    HopperV5Task, HumanoidStandupTask, HumanoidStandupV5Task, HumanoidTask, HumanoidV5Task,
    InvertedDoublePendulumTask, InvertedDoublePendulumV5Task, InvertedPendulumTask,
    InvertedPendulumV5Task, PusherV5Task, ReacherTask, ReacherV5Task, SwimmerTask, SwimmerV5Task,
    VecEnv, Walker2dTask, Walker2dV5Task,
};

/// A benchmark of one task.
type TaskBench = fn(&EnvBenchOptions) -> Result<EnvBenchReport, EnvError>;

/// The envs [`env_bench`] times, by id: every MuJoCo task of the registry.
pub const BENCHED: &[(&str, TaskBench)] = &[
    (Walker2dTask::ID, bench_task::<Walker2dTask>),
    (HopperTask::ID, bench_task::<HopperTask>),
    (HalfCheetahTask::ID, bench_task::<HalfCheetahTask>),
    (SwimmerTask::ID, bench_task::<SwimmerTask>),
    (InvertedPendulumTask::ID, bench_task::<InvertedPendulumTask>),
    (InvertedDoublePendulumTask::ID, bench_task::<InvertedDoublePendulumTask>),
    (ReacherTask::ID, bench_task::<ReacherTask>),
    (AntTask::ID, bench_task::<AntTask>),
    (HumanoidTask::ID, bench_task::<HumanoidTask>),
    (HumanoidStandupTask::ID, bench_task::<HumanoidStandupTask>),
    (Walker2dV5Task::ID, bench_task::<Walker2dV5Task>),
    (HopperV5Task::ID, bench_task::<HopperV5Task>),
    (HalfCheetahV5Task::ID, bench_task::<HalfCheetahV5Task>),
    (SwimmerV5Task::ID, bench_task::<SwimmerV5Task>),
    (InvertedPendulumV5Task::ID, bench_task::<InvertedPendulumV5Task>),
    (InvertedDoublePendulumV5Task::ID, bench_task::<InvertedDoublePendulumV5Task>),
    (ReacherV5Task::ID, bench_task::<ReacherV5Task>),
    (AntV5Task::ID, bench_task::<AntV5Task>),
    (HumanoidV5Task::ID, bench_task::<HumanoidV5Task>),
    (HumanoidStandupV5Task::ID, bench_task::<HumanoidStandupV5Task>),
    (PusherV5Task::ID, bench_task::<PusherV5Task>),
];
/// Untimed steps before each measurement (caches, CPU clock).
const WARMUP_STEPS: usize = 200;

/// How much [`env_bench`] measures.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvBenchOptions {
    /// Timed raw `mj_step` calls per round.
    pub mj_steps: usize,
    /// Timed single-env steps per round.
    pub env_steps: usize,
    /// Timed batched steps per VecEnv configuration and round.
    pub vec_batches: usize,
    /// Rounds of every measurement (the fastest is reported).
    pub rounds: usize,
    /// Numbers of env copies in the VecEnv runs.
    pub env_counts: Vec<usize>,
    /// Numbers of threads in the VecEnv runs.
    pub thread_counts: Vec<usize>,
    /// Seed of the resets and the random actions.
    pub seed: u64,
}

impl Default for EnvBenchOptions {
    fn default() -> Self {
        EnvBenchOptions {
            // Many short rounds: on a shared machine some of them run undisturbed.
            mj_steps: 2_000,
            env_steps: 500,
            vec_batches: 25,
            rounds: 40,
            env_counts: vec![8, 16],
            thread_counts: vec![1, 2],
            seed: 0,
        }
    }
}

/// Throughput of one VecEnv configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct VecEnvThroughput {
    /// Env copies.
    pub envs: usize,
    /// Stepping threads.
    pub threads: usize,
    /// Env steps per second (copies × batches / wall time).
    pub steps_per_sec: f64,
}

/// What [`env_bench`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvBenchReport {
    /// The env's id.
    pub env_id: &'static str,
    /// `mj_step` calls per env step.
    pub frame_skip: usize,
    /// Mean wall time of one raw `mj_step`, µs.
    pub mj_step_us: f64,
    /// Mean wall time of one env step, µs.
    pub env_step_us: f64,
    /// VecEnv throughputs, in the order of the options (env counts outer, threads inner).
    pub vec: Vec<VecEnvThroughput>,
}

impl EnvBenchReport {
    /// The env step's cost above its frame skip's `mj_step` calls, as a fraction of them.
    pub fn env_overhead(&self) -> f64 {
        self.env_step_us / (self.frame_skip as f64 * self.mj_step_us) - 1.0
    }

    /// Throughput with `threads` threads over throughput with one, for `envs` copies.
    pub fn thread_scaling(&self, envs: usize, threads: usize) -> Option<f64> {
        let rate = |threads| {
            self.vec
                .iter()
                .find(|v| v.envs == envs && v.threads == threads)
                .map(|v| v.steps_per_sec)
        };
        Some(rate(threads)? / rate(1)?)
    }
}

impl fmt::Display for EnvBenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{} (MuJoCo 3.17.0)", self.env_id)?;
        writeln!(f, "  raw mj_step   {:8.2} µs", self.mj_step_us)?;
        writeln!(
            f,
            "  env step      {:8.2} µs  ({} × mj_step {:+.2} %)",
            self.env_step_us,
            self.frame_skip,
            100.0 * self.env_overhead()
        )?;
        writeln!(f, "  VecEnv   envs  threads   steps/s  scaling")?;
        for v in &self.vec {
            let scaling = self.thread_scaling(v.envs, v.threads).unwrap_or(f64::NAN);
            writeln!(
                f,
                "         {:5}  {:7}  {:8.0}  {:6.2}×",
                v.envs, v.threads, v.steps_per_sec, scaling
            )?;
        }
        Ok(())
    }
}

/// Times the stepping of the env `env_id` (one of [`BENCHED`], its model from
/// [`MujocoModel::load_default`]); see the module doc.
pub fn env_bench(env_id: &str, options: &EnvBenchOptions) -> Result<EnvBenchReport, EnvError> {
    match BENCHED.iter().find(|(id, _)| *id == env_id) {
        Some((_, bench)) => bench(options),
        None => Err(EnvError::UnknownEnv {
            id: env_id.into(),
            known: BENCHED.iter().map(|(id, _)| *id).collect(),
        }),
    }
}

/// [`env_bench`] of one task.
fn bench_task<T: MujocoTask>(options: &EnvBenchOptions) -> Result<EnvBenchReport, EnvError> {
    let model = MujocoModel::<T>::load_default()?;
    let rounds = options.rounds.max(1);
    let frame_skip = T::FRAME_SKIP;

    let mut raw = RawStepper::new(&model, options.seed)?;
    let mut env = EnvStepper::new(&model, options.seed)?;
    raw.run(WARMUP_STEPS)?;
    env.run(WARMUP_STEPS)?;
    let (mut raw_best, mut env_best) = (f64::INFINITY, f64::INFINITY);
    let env_steps_per_round = options.mj_steps.div_ceil(frame_skip).max(1);
    for _ in 0..rounds {
        let raw_time = raw.run(env_steps_per_round)?;
        raw_best = raw_best.min(raw_time.as_secs_f64() / (env_steps_per_round * frame_skip) as f64);
        let env_time = env.run(options.env_steps.max(1))?;
        env_best = env_best.min(env_time.as_secs_f64() / options.env_steps.max(1) as f64);
    }

    let mut vec = Vec::new();
    for &envs in &options.env_counts {
        let mut steppers = options
            .thread_counts
            .iter()
            .map(|&threads| VecStepper::new(&model, envs, threads, options.seed))
            .collect::<Result<Vec<_>, _>>()?;
        let mut best = vec![Duration::MAX; steppers.len()];
        for _ in 0..rounds {
            for (stepper, best) in steppers.iter_mut().zip(&mut best) {
                *best = (*best).min(stepper.run(options.vec_batches.max(1))?);
            }
        }
        for (&threads, best) in options.thread_counts.iter().zip(best) {
            let steps = envs * options.vec_batches.max(1);
            vec.push(VecEnvThroughput {
                envs,
                threads,
                steps_per_sec: steps as f64 / best.as_secs_f64(),
            });
        }
    }
    Ok(EnvBenchReport {
        env_id: T::ID,
        frame_skip,
        mj_step_us: raw_best * 1e6,
        env_step_us: env_best * 1e6,
        vec,
    })
}

/// Uniform random actions in ±1 (MuJoCo clamps them to the motors' range).
fn random_action(rng: &mut ChaCha8Rng, len: usize) -> Vec<f64> {
    (0..len).map(|_| rng.random_range(-1.0..1.0)).collect()
}

/// A bare `MjData` stepped frame skip × `mj_step` per action, on the trajectories
/// [`EnvStepper`] follows: an untimed env of the same task with the same seed supplies the reset
/// states and, stepped with the same actions, says where episodes end.
struct RawStepper<T: MujocoTask> {
    data: MjData<Arc<MjModel>>,
    shadow: MujocoEnv<T>,
    actions: ChaCha8Rng,
}

impl<T: MujocoTask> RawStepper<T> {
    fn new(model: &MujocoModel<T>, seed: u64) -> Result<Self, EnvError> {
        let mut shadow = MujocoEnv::new(model);
        shadow.reset(Some(seed))?;
        let mut data = MjData::new(model.shared());
        load_state(&mut data, &shadow.state());
        Ok(RawStepper { data, shadow, actions: ChaCha8Rng::seed_from_u64(seed) })
    }

    /// Wall time of `steps` × (set ctrl, frame skip × `mj_step`); the shadow env and episode
    /// restarts are not timed.
    fn run(&mut self, steps: usize) -> Result<Duration, EnvError> {
        let act_dim = self.shadow.spec().act_dim();
        let mut elapsed = Duration::ZERO;
        for _ in 0..steps {
            let action = random_action(&mut self.actions, act_dim);
            let start = Instant::now();
            self.data.ctrl_mut().copy_from_slice(&action);
            for _ in 0..T::FRAME_SKIP {
                self.data.step();
            }
            elapsed += start.elapsed();
            let out = self.shadow.step(Action::Box(&action))?;
            if out.terminated || out.truncated {
                self.shadow.reset(None)?;
                load_state(&mut self.data, &self.shadow.state());
            }
        }
        Ok(elapsed)
    }
}

/// Puts `data` into the state an env reset produced: what [`MujocoEnv`]'s reset does after
/// drawing the noise.
fn load_state(data: &mut MjData<Arc<MjModel>>, qpos_qvel: &[f64]) {
    let (qpos, qvel) = qpos_qvel.split_at(data.qpos().len());
    data.reset();
    data.qpos_mut().copy_from_slice(qpos);
    data.qvel_mut().copy_from_slice(qvel);
    data.forward();
}

/// One env stepped with random actions.
struct EnvStepper<T: MujocoTask> {
    env: MujocoEnv<T>,
    actions: ChaCha8Rng,
}

impl<T: MujocoTask> EnvStepper<T> {
    fn new(model: &MujocoModel<T>, seed: u64) -> Result<Self, EnvError> {
        let mut env = MujocoEnv::new(model);
        env.reset(Some(seed))?;
        Ok(EnvStepper { env, actions: ChaCha8Rng::seed_from_u64(seed) })
    }

    /// Wall time of `steps` env steps; resets are not timed.
    fn run(&mut self, steps: usize) -> Result<Duration, EnvError> {
        let act_dim = self.env.spec().act_dim();
        let mut elapsed = Duration::ZERO;
        for _ in 0..steps {
            let action = random_action(&mut self.actions, act_dim);
            let start = Instant::now();
            let out = self.env.step(Action::Box(&action))?;
            elapsed += start.elapsed();
            if out.terminated || out.truncated {
                self.env.reset(None)?;
            }
        }
        Ok(elapsed)
    }
}

/// A VecEnv of env copies stepped with random actions (auto-resets timed, as in training).
struct VecStepper {
    venv: VecEnv,
    /// Batches of actions drawn up front, so that the timed loop only steps.
    pool: Vec<Vec<f64>>,
    next: usize,
}

impl VecStepper {
    fn new<T: MujocoTask>(
        model: &MujocoModel<T>,
        envs: usize,
        threads: usize,
        seed: u64,
    ) -> Result<Self, EnvError> {
        let copies = (0..envs).map(|_| Box::new(MujocoEnv::new(model)) as Box<dyn Env>).collect();
        let mut venv = VecEnv::new(copies, threads)?;
        venv.reset(seed)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let batch = envs * venv.spec().act_dim();
        let pool = (0..64).map(|_| random_action(&mut rng, batch)).collect();
        let mut stepper = VecStepper { venv, pool, next: 0 };
        stepper.run(WARMUP_STEPS.div_ceil(envs))?;
        Ok(stepper)
    }

    /// Wall time of `batches` batched steps.
    fn run(&mut self, batches: usize) -> Result<Duration, EnvError> {
        let start = Instant::now();
        for _ in 0..batches {
            self.venv.step(&self.pool[self.next])?;
            self.next = (self.next + 1) % self.pool.len();
        }
        Ok(start.elapsed())
    }
}
