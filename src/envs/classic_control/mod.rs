//! Gymnasium 1.1.1's classic-control envs with Discrete or one-dimensional Box actions
//! (`gymnasium/envs/classic_control/`): CartPole-v1, Acrobot-v1, MountainCar-v0 and
//! MountainCarContinuous-v0. Each file holds one env's [`Physics`]; [`ClassicEnv`] drives any of
//! them: time limit, reset stream, `set_state`, snapshots and the [`Env`] adapter. Also the
//! float32 and `pow` helpers these envs share with Pendulum-v1.
//!
//! The Discrete envs take [`Action::Discrete`] and MountainCarContinuous-v0 [`Action::Box`];
//! anything else is an [`EnvError::BadAction`].

mod acrobot;
mod cartpole;
mod continuous_mountain_car;
mod mountain_car;

pub use acrobot::AcrobotPhysics;
pub use cartpole::{CartPoleArgs, CartPolePhysics};
pub use continuous_mountain_car::MountainCarContinuousPhysics;
pub use mountain_car::{MountainCarArgs, MountainCarPhysics};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::kwargs::parse_kwargs;
use super::{Action, ActionSpace, Env, EnvError, EnvKwargs, EnvSpec, Step, parse_snapshot};

/// CartPole-v1 (`cartpole.py`): push the cart left (0) or right (1).
pub type CartPole = ClassicEnv<CartPolePhysics>;
/// Acrobot-v1 (`acrobot.py`): torque -1 (0), 0 (1) or +1 (2) on the second joint.
pub type Acrobot = ClassicEnv<AcrobotPhysics>;
/// MountainCar-v0 (`mountain_car.py`): accelerate left (0), not at all (1) or right (2).
pub type MountainCar = ClassicEnv<MountainCarPhysics>;
/// MountainCarContinuous-v0 (`continuous_mountain_car.py`): one force, clipped to [-1, 1].
pub type MountainCarContinuous = ClassicEnv<MountainCarContinuousPhysics>;

/// One classic-control env's state and equations; [`ClassicEnv`] does the rest.
pub trait Physics: Clone + Send + Serialize + DeserializeOwned + 'static {
    /// Gymnasium id.
    const ID: &'static str;
    /// The `max_episode_steps` Gymnasium registers.
    const MAX_EPISODE_STEPS: usize;
    /// Length of an observation.
    const OBS_DIM: usize;
    /// The state's components, for `set_state` errors: `"[x, x_dot, theta, theta_dot]"`.
    const STATE: &'static str;
    /// Length of [`Physics::state`].
    const STATE_DIM: usize;
    /// What a step takes: an action index, or a force.
    type Action: Copy;
    /// The env's constructor arguments (Gymnasium's keyword arguments, [`Default`] being
    /// Gymnasium's defaults; [`NoArgs`] for an env that takes none).
    type Args: Clone + Default + std::fmt::Debug + Send + Sync + DeserializeOwned + 'static;
    /// Whether [`Self::Args`] has any field (building the env from `[env.kwargs]` refuses any
    /// argument otherwise, saying so).
    const TAKES_ARGS: bool = true;

    /// The initial state Gymnasium's `reset` draws, drawn from `rng`.
    fn reset(rng: &mut ChaCha8Rng) -> Self;
    /// Sets the state to `state` (`STATE_DIM` finite values), as assigning Gymnasium's
    /// `env.unwrapped.state` a float64 array does.
    fn set_state(&mut self, state: &[f64]);
    /// The state as a flat vector.
    fn state(&self) -> Vec<f64>;
    /// The observation of the state (float32 values).
    fn obs(&self) -> Vec<f64>;
    /// One step under the env's arguments: `(reward, terminated)`.
    fn step(&mut self, args: &Self::Args, action: Self::Action) -> (f64, bool);
    /// Gymnasium's `action_space` of the env.
    fn action_space() -> ActionSpace;
    /// The typed action of an [`Env::step`] action, or the error saying why it does not fit.
    fn decode(spec: &EnvSpec, action: Action<'_>) -> Result<Self::Action, EnvError>;
}

/// A classic-control env: a [`Physics`] with its time limit and own ChaCha8 reset stream
/// (Gymnasium's NumPy stream is not reproduced; the reset distribution is).
#[derive(Debug, Clone)]
pub struct ClassicEnv<P: Physics> {
    spec: EnvSpec,
    args: P::Args,
    physics: P,
    elapsed: usize,
    rng: ChaCha8Rng,
}

/// The arguments of a classic env that takes none.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoArgs {}

/// What [`Env::snapshot`] records of a [`ClassicEnv`].
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields, bound = "P: Physics")]
struct Snapshot<P> {
    physics: P,
    elapsed: usize,
    rng: ChaCha8Rng,
}

impl<P: Physics> Default for ClassicEnv<P> {
    fn default() -> Self {
        Self::new()
    }
}

impl<P: Physics> ClassicEnv<P> {
    /// The env at its default arguments after `reset(Some(0))`.
    pub fn new() -> Self {
        Self::with_args(P::Args::default())
    }

    /// The env with constructor arguments `args`, after `reset(Some(0))`.
    pub fn with_args(args: P::Args) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        ClassicEnv {
            spec: EnvSpec {
                id: P::ID.into(),
                obs_dim: P::OBS_DIM,
                action_space: P::action_space(),
                max_episode_steps: P::MAX_EPISODE_STEPS,
            },
            args,
            physics: P::reset(&mut rng),
            elapsed: 0,
            rng,
        }
    }

    /// `n` copies with the constructor arguments `kwargs` (Gymnasium's names), or why not.
    pub(crate) fn make_many(n: usize, kwargs: &EnvKwargs) -> Result<Vec<Box<dyn Env>>, EnvError> {
        let bad = |why: String| EnvError::BadKwargs(format!("env.kwargs of {}: {why}", P::ID));
        let args: P::Args = match kwargs.keys().next() {
            Some(key) if !P::TAKES_ARGS => {
                return Err(bad(format!("it takes no constructor arguments (got `{key}`)")));
            }
            _ => parse_kwargs(kwargs).map_err(bad)?,
        };
        Ok((0..n).map(|_| Box::new(Self::with_args(args.clone())) as Box<dyn Env>).collect())
    }

    /// The env's constructor arguments.
    pub fn args(&self) -> &P::Args {
        &self.args
    }

    /// The physics, read only.
    pub fn physics(&self) -> &P {
        &self.physics
    }

    /// One step with a typed action (already valid).
    fn advance(&mut self, action: P::Action) -> Step {
        let (reward, terminated) = self.physics.step(&self.args, action);
        self.elapsed += 1;
        Step {
            obs: self.physics.obs(),
            reward,
            terminated,
            truncated: self.elapsed >= P::MAX_EPISODE_STEPS,
        }
    }
}

impl<P: Physics> Env for ClassicEnv<P> {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.physics = P::reset(&mut self.rng);
        self.elapsed = 0;
        Ok(self.physics.obs())
    }

    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let action = P::decode(&self.spec, action)?;
        Ok(self.advance(action))
    }

    fn state(&self) -> Vec<f64> {
        self.physics.state()
    }

    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        if state.len() != P::STATE_DIM || !state.iter().all(|v| v.is_finite()) {
            let (id, names) = (P::ID, P::STATE);
            return Err(EnvError::BadState(format!("{id} takes a finite {names}, got {state:?}")));
        }
        self.physics.set_state(state);
        Ok(self.physics.obs())
    }

    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        let snapshot = Snapshot {
            physics: self.physics.clone(),
            elapsed: self.elapsed,
            rng: self.rng.clone(),
        };
        serde_json::to_value(snapshot).map_err(|e| EnvError::BadSnapshot(format!("{}: {e}", P::ID)))
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        let Snapshot { physics, elapsed, rng } = parse_snapshot::<Snapshot<P>>(P::ID, snapshot)?;
        (self.physics, self.elapsed, self.rng) = (physics, elapsed, rng);
        Ok(())
    }
}

/// `n` draws of NumPy's `uniform(low, high)`, from cinder's stream.
fn uniform<const N: usize>(rng: &mut ChaCha8Rng, low: f64, high: f64) -> [f64; N] {
    std::array::from_fn(|_| rng.random_range(low..high))
}

/// `np.array(values, dtype=np.float32)` held in f64: each value rounded to the nearest f32.
pub(crate) fn float32(values: &[f64]) -> Vec<f64> {
    values.iter().map(|&v| v as f32 as f64).collect()
}

/// `x ** 2` as Python and NumPy compute it on a float64 scalar: C's `pow(x, 2.0)`, which glibc
/// does not always round like `x * x` (1 ulp apart in Gymnasium's traces). `black_box` keeps
/// the compiler from rewriting the call into `x * x`. Off glibc, the system `pow` may differ in
/// the last bit. (`np.square` is `x * x`.)
pub(crate) fn pow2(x: f64) -> f64 {
    x.powf(std::hint::black_box(2.0))
}
