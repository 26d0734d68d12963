//! Environments behind one trait, [`Env`], the vectorised wrapper [`VecEnv`], and the
//! [`REGISTRY`] of the envs cinder knows by id.
//!
//! Observations are `f64` at this boundary, as Gymnasium passes them; learners convert to
//! `f32`. An environment whose observations are `f32` (Pendulum-v1) returns `f64` values that
//! hold its `f32` values exactly. Actions are of their env's [`ActionSpace`]: Box, Discrete or
//! MultiDiscrete ([`Action`]); a discrete env may also say which actions are allowed in its
//! current state ([`Env::action_mask`]). [`VecEnv`] checks what crosses the boundary: the specs
//! when it is built ([`EnvSpec::validate`]), every observation and mask as it arrives.
//!
//! # Cargo features
//!
//! The MuJoCo envs, Gymnasium 1.1.1's v4 suite on the [`mujoco`] core — Walker2d-v4, Hopper-v4,
//! HalfCheetah-v4, Swimmer-v4, InvertedPendulum-v4, InvertedDoublePendulum-v4, Reacher-v4,
//! Ant-v4, Humanoid-v4 and HumanoidStandup-v4 — and the v5 envs, Walker2d-v5, Hopper-v5,
//! HalfCheetah-v5, Swimmer-v5, InvertedPendulum-v5, InvertedDoublePendulum-v5, Reacher-v5,
//! Ant-v5, Humanoid-v5, HumanoidStandup-v5 and Pusher-v5, each with its constructor arguments
//! (`[env.kwargs]`), need the `mujoco` feature, on by default. It links MuJoCo 3.17.0 through mujoco-rs, whose build script finds the library in
//! `MUJOCO_DYNAMIC_LINK_DIR` (`scripts/setup_mujoco.sh` installs it into `.mujoco/lib` of this
//! crate, and this crate's `.cargo/config.toml` points there for builds inside it). With
//! `default-features = false` cinder needs no MuJoCo library and no environment variables:
//! Pendulum-v1, the classic-control envs and envs of your own.
//!
//! Drawing states as frames ([`render`]) needs the `render` feature, on by default: each
//! registry entry says how its env looks and which scene draws it.
//!
//! Any env Gymnasium can make, run in Python worker processes ([`gymnasium`]), needs the
//! `gymnasium` feature, on by default. It adds no crate and needs no Python to build; only a
//! run on such an env needs an interpreter with gymnasium installed.
//!
//! # Linking MuJoCo in a dependent crate
//!
//! cinder's own binaries find `libmujoco.so` through an rpath its build script embeds; an rpath
//! reaches only the package that sets it. Cargo hands the library folder to the build scripts
//! of direct dependents as `DEP_CINDER_MUJOCO_LIB_DIR` (cinder declares
//! `links = "cinder_mujoco"`), so a dependent embeds the same rpath with this `build.rs`:
//!
//! ```ignore
//! fn main() {
//!     if let Ok(dir) = std::env::var("DEP_CINDER_MUJOCO_LIB_DIR") {
//!         println!("cargo::rustc-link-arg=-Wl,-rpath,{dir}");
//!     }
//! }
//! ```
//!
//! and builds with `MUJOCO_DYNAMIC_LINK_DIR` set to the absolute path of the folder holding
//! `libmujoco.so.3.17.0` (e.g. `<cinder>/.mujoco/lib` after `scripts/setup_mujoco.sh`).
//! Without it set (a system-wide MuJoCo found by pkg-config) nothing is passed on.

#[cfg(feature = "mujoco")]
mod ant;
#[cfg(feature = "mujoco")]
mod ant_v5;
mod classic_control;
#[cfg(feature = "gymnasium")]
pub mod gymnasium;
#[cfg(feature = "mujoco")]
mod half_cheetah;
#[cfg(feature = "mujoco")]
mod half_cheetah_v5;
#[cfg(feature = "mujoco")]
mod hopper;
#[cfg(feature = "mujoco")]
mod hopper_v5;
#[cfg(feature = "mujoco")]
mod humanoid;
#[cfg(feature = "mujoco")]
mod humanoid_standup;
#[cfg(feature = "mujoco")]
mod humanoid_standup_v5;
#[cfg(feature = "mujoco")]
mod humanoid_v5;
#[cfg(feature = "mujoco")]
mod inverted_double_pendulum;
#[cfg(feature = "mujoco")]
mod inverted_double_pendulum_v5;
#[cfg(feature = "mujoco")]
mod inverted_pendulum;
#[cfg(feature = "mujoco")]
mod inverted_pendulum_v5;
mod kwargs;
#[cfg(feature = "mujoco")]
pub mod mujoco;
mod pendulum;
#[cfg(feature = "mujoco")]
mod pusher_v5;
#[cfg(feature = "mujoco")]
mod reacher;
#[cfg(feature = "mujoco")]
mod reacher_v5;
pub mod render;
mod space;
#[cfg(feature = "mujoco")]
mod swimmer;
#[cfg(feature = "mujoco")]
mod swimmer_v5;
mod vec_env;
#[cfg(feature = "mujoco")]
mod walker2d;
#[cfg(feature = "mujoco")]
mod walker2d_v5;

#[cfg(feature = "mujoco")]
pub use ant::{Ant, AntModel, AntTask};
#[cfg(feature = "mujoco")]
pub use ant_v5::{AntV5, AntV5Model, AntV5Task, BodyRef};
pub use classic_control::{
    Acrobot, AcrobotPhysics, CartPole, CartPoleArgs, CartPolePhysics, ClassicEnv, MountainCar,
    MountainCarArgs, MountainCarContinuous, MountainCarContinuousPhysics, MountainCarPhysics,
    NoArgs, Physics,
};
#[cfg(feature = "mujoco")]
pub use half_cheetah::{HalfCheetah, HalfCheetahModel, HalfCheetahTask};
#[cfg(feature = "mujoco")]
pub use half_cheetah_v5::{HalfCheetahV5, HalfCheetahV5Model, HalfCheetahV5Task};
#[cfg(feature = "mujoco")]
pub use hopper::{Hopper, HopperModel, HopperTask};
#[cfg(feature = "mujoco")]
pub use hopper_v5::{HopperV5, HopperV5Model, HopperV5Task};
#[cfg(feature = "mujoco")]
pub use humanoid::{Humanoid, HumanoidModel, HumanoidTask};
#[cfg(feature = "mujoco")]
pub use humanoid_standup::{HumanoidStandup, HumanoidStandupModel, HumanoidStandupTask};
#[cfg(feature = "mujoco")]
pub use humanoid_standup_v5::{HumanoidStandupV5, HumanoidStandupV5Model, HumanoidStandupV5Task};
#[cfg(feature = "mujoco")]
pub use humanoid_v5::{HumanoidV5, HumanoidV5Model, HumanoidV5Task};
#[cfg(feature = "mujoco")]
pub use inverted_double_pendulum::{
    InvertedDoublePendulum, InvertedDoublePendulumModel, InvertedDoublePendulumTask,
};
#[cfg(feature = "mujoco")]
pub use inverted_double_pendulum_v5::{
    InvertedDoublePendulumV5, InvertedDoublePendulumV5Model, InvertedDoublePendulumV5Task,
};
#[cfg(feature = "mujoco")]
pub use inverted_pendulum::{InvertedPendulum, InvertedPendulumModel, InvertedPendulumTask};
#[cfg(feature = "mujoco")]
pub use inverted_pendulum_v5::{
    InvertedPendulumV5, InvertedPendulumV5Model, InvertedPendulumV5Task,
};
pub use pendulum::{Pendulum, PendulumArgs};
#[cfg(feature = "mujoco")]
pub use pusher_v5::{PusherV5, PusherV5Model, PusherV5Task};
#[cfg(feature = "mujoco")]
pub use reacher::{Reacher, ReacherModel, ReacherTask};
#[cfg(feature = "mujoco")]
pub use reacher_v5::{ReacherV5, ReacherV5Model, ReacherV5Task};
pub use space::{Action, ActionSpace};
#[cfg(feature = "mujoco")]
pub use swimmer::{Swimmer, SwimmerModel, SwimmerTask};
#[cfg(feature = "mujoco")]
pub use swimmer_v5::{SwimmerV5, SwimmerV5Model, SwimmerV5Task};
pub use vec_env::{EpisodeEnd, SlotSnapshot, VecEnv, VecStep};
#[cfg(feature = "mujoco")]
pub use walker2d::{Walker2d, Walker2dModel, Walker2dTask};
#[cfg(feature = "mujoco")]
pub use walker2d_v5::{Walker2dV5, Walker2dV5Model, Walker2dV5Task};

use std::fmt;

/// Static facts about an environment: sizes, action space and time limit.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvSpec {
    /// Gymnasium id, e.g. `"Pendulum-v1"`.
    pub id: String,
    /// Length of an observation vector.
    pub obs_dim: usize,
    /// What the env's actions are.
    pub action_space: ActionSpace,
    /// Steps after which an episode is truncated (the time limit).
    pub max_episode_steps: usize,
}

impl EnvSpec {
    /// Values a policy emits per action ([`ActionSpace::act_dim`]).
    pub fn act_dim(&self) -> usize {
        self.action_space.act_dim()
    }

    /// Checks that the spec describes an env a learner can drive: `obs_dim` at least 1, a
    /// time limit of at least one step, and a well-formed action space (a Box of finite
    /// bounds with `low <= high`, discrete components of at least one action).
    pub fn validate(&self) -> Result<(), EnvError> {
        let bad = |detail: String| Err(EnvError::BadSpec { env_id: self.id.clone(), detail });
        if self.obs_dim == 0 {
            return bad("obs_dim is 0".into());
        }
        if self.max_episode_steps == 0 {
            return bad("max_episode_steps is 0".into());
        }
        match self.action_space.problem() {
            Some(problem) => bad(problem),
            None => Ok(()),
        }
    }

    /// The first field in which `other` differs from `self`, as `"field is <other's>, not
    /// <self's>"`.
    pub(crate) fn difference(&self, other: &EnvSpec) -> Option<String> {
        let fields = [
            ("id", format!("{:?}", self.id), format!("{:?}", other.id)),
            ("obs_dim", self.obs_dim.to_string(), other.obs_dim.to_string()),
            ("action_space", self.action_space.to_string(), other.action_space.to_string()),
            (
                "max_episode_steps",
                self.max_episode_steps.to_string(),
                other.max_episode_steps.to_string(),
            ),
        ];
        fields
            .into_iter()
            .find(|(_, a, b)| a != b)
            .map(|(field, a, b)| format!("{field} is {b}, not {a}"))
    }
}

/// What one call to [`Env::step`] returns.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Observation after the step.
    pub obs: Vec<f64>,
    /// Reward for the step.
    pub reward: f64,
    /// The episode ended inside the MDP (a terminal state: no bootstrap from `obs`).
    pub terminated: bool,
    /// The episode was cut short from outside the MDP (time limit, simulator instability):
    /// learners bootstrap from V(`obs`).
    pub truncated: bool,
}

/// Errors an environment reports instead of simulating garbage.
#[derive(Debug, Clone, PartialEq)]
pub enum EnvError {
    /// An action does not fit the env's action space (kind, length, range, a non-finite
    /// value); `detail` names the space and the value.
    BadAction { env_id: String, detail: String },
    /// A Box action held NaN or an infinity (a diverged policy, when it is a learner's).
    NonFiniteAction { env_id: String, index: usize, value: f64 },
    /// Copy `slot` of a VecEnv returned an action mask that does not fit its space, or one
    /// that allows nothing.
    BadMask { env_id: String, slot: usize, detail: String },
    /// A state passed to [`Env::set_state`] had the wrong length or a non-finite value.
    BadState(String),
    /// The environment could not be built (missing model file, bad model...).
    Setup(String),
    /// The env's constructor arguments (`[env.kwargs]`) were refused: an unknown name, a
    /// value of the wrong type or out of range; the message names the env and what it takes.
    BadKwargs(String),
    /// The environment (named by its id) does not implement [`Env::snapshot`].
    NoSnapshot(String),
    /// A snapshot passed to [`Env::restore`] is not one this environment wrote.
    BadSnapshot(String),
    /// An [`EnvSpec`] failed [`EnvSpec::validate`].
    BadSpec { env_id: String, detail: String },
    /// A [`VecEnv`] was given no envs.
    NoEnvs,
    /// Copy `copy` of a [`VecEnv`] has a spec other than copy 0's (`detail` names the field).
    SpecMismatch { copy: usize, detail: String },
    /// Copy `slot` of a VecEnv returned an observation of the wrong length or with a non-finite
    /// value, from `reset` (`step` 0) or from the `step`-th step of an episode.
    BadObservation { env_id: String, slot: usize, step: usize, detail: String },
    /// A Gymnasium env's Python worker failed: the env raised an exception (its type, message
    /// and innermost frame), the worker died, or it did not answer in time and was stopped.
    Python { env_id: String, detail: String },
    /// [`make_many`] was given an id the [`REGISTRY`] does not hold.
    UnknownEnv { id: String, known: Vec<&'static str> },
    /// The env is registered but needs a cargo feature this build was compiled without.
    FeatureDisabled { id: String, feature: &'static str },
}

impl fmt::Display for EnvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EnvError::BadKwargs(message) => f.write_str(message),
            EnvError::BadAction { env_id, detail } => write!(f, "{env_id}: bad action: {detail}"),
            EnvError::NonFiniteAction { env_id, index, value } => {
                write!(f, "{env_id}: bad action: action[{index}] = {value} is not finite")
            }
            EnvError::BadMask { env_id, slot, detail } => {
                write!(f, "{env_id}, env copy {slot}: bad action mask: {detail}")
            }
            EnvError::BadState(msg) => write!(f, "bad state: {msg}"),
            EnvError::Setup(msg) => write!(f, "{msg}"),
            EnvError::NoSnapshot(id) => {
                write!(
                    f,
                    "{id} does not support snapshots (Env::snapshot), so its runs cannot be resumed"
                )
            }
            EnvError::BadSnapshot(msg) => write!(f, "bad env snapshot: {msg}"),
            EnvError::BadSpec { env_id, detail } => write!(f, "{env_id}: bad env spec: {detail}"),
            EnvError::NoEnvs => write!(f, "a VecEnv needs at least one env"),
            EnvError::SpecMismatch { copy, detail } => {
                write!(f, "env copy {copy}'s spec differs from copy 0's: {detail}")
            }
            EnvError::BadObservation { env_id, slot, step, detail } => {
                let at = if *step == 0 { "reset".into() } else { format!("episode step {step}") };
                write!(f, "{env_id}, env copy {slot}, {at}: {detail}")
            }
            EnvError::Python { env_id, detail } => write!(f, "{env_id}: {detail}"),
            EnvError::UnknownEnv { id, known } => {
                write!(f, "unknown env {id:?} (known in this build: {})", known.join(", "))
            }
            EnvError::FeatureDisabled { id, feature } => write!(
                f,
                "{id} needs cinder's cargo feature {feature:?}, which this build does not have \
                 (enable it: cinder-rl = {{ features = [\"{feature}\"] }})"
            ),
        }
    }
}

impl std::error::Error for EnvError {}

/// An episodic environment with Gymnasium's step semantics.
///
/// Time limits set `truncated`, never `terminated`. `reset(Some(seed))` reseeds the env's own
/// random stream; `reset(None)` draws the next initial state from the stream it has.
pub trait Env: Send {
    /// Sizes, bounds and time limit.
    fn spec(&self) -> &EnvSpec;

    /// Starts an episode and returns its first observation. Built-in envs always succeed; an
    /// env that runs elsewhere (a Gymnasium env in a Python worker) reports its failure.
    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError>;

    /// Applies `action`, of the kind of the spec's [`ActionSpace`] (a Box action unclipped:
    /// the env clips or clamps as its definition says). Read it with
    /// [`EnvSpec::box_action`], [`EnvSpec::discrete_action`] or
    /// [`EnvSpec::multi_discrete_action`], which refuse an action that does not fit.
    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError>;

    /// Sends `action` ahead, without waiting for its step, for an env that steps in another
    /// process (a Gymnasium env's worker): [`VecEnv`] sends every copy's action before it steps
    /// any, so that the copies compute at once, and the [`Env::step`] with the same action that
    /// follows collects the result. The default sends nothing: the step happens in `step`.
    fn send_step(&mut self, action: Action<'_>) -> Result<(), EnvError> {
        let _ = action;
        Ok(())
    }

    /// The actions allowed in the current state (after the last `reset` or `step`), for a
    /// Discrete or MultiDiscrete space: one entry per action of each component (Σ nvec),
    /// `true` = allowed. Masked actions get probability 0 in the policy. `None` (the default):
    /// every action is allowed. An env returns a mask always or never.
    fn action_mask(&self) -> Option<Vec<bool>> {
        None
    }

    /// The physical state as a flat vector (Pendulum: `[th, thdot]`; MuJoCo: qpos ++ qvel).
    fn state(&self) -> Vec<f64>;

    /// Sets the physical state (for replays and tests) and returns the observation of it.
    /// The episode's step counter is left as it is, as Gymnasium's `set_state` does.
    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError>;

    /// Extra values of the last step (Walker2d: `x_position`, `x_velocity`), or, before the
    /// first step of an episode, of its reset (Gymnasium's info of either).
    fn info(&self) -> Vec<(&'static str, f64)> {
        Vec::new()
    }

    /// Everything the env's future depends on (physical state, random stream, step counter),
    /// as JSON, so that [`Env::restore`] continues it bit for bit: resumed runs need it. Floats
    /// round-trip exactly through serde_json. The default reports [`EnvError::NoSnapshot`].
    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        Err(EnvError::NoSnapshot(self.spec().id.clone()))
    }

    /// Puts the env back into the state a [`Env::snapshot`] of it recorded.
    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        let _ = snapshot;
        Err(EnvError::NoSnapshot(self.spec().id.clone()))
    }
}

/// Reads a snapshot written by `serde_json::to_value` back into `T`, naming the env in errors.
pub fn parse_snapshot<T: serde::de::DeserializeOwned>(
    env_id: &str,
    snapshot: &serde_json::Value,
) -> Result<T, EnvError> {
    T::deserialize(snapshot).map_err(|e| EnvError::BadSnapshot(format!("{env_id}: {e}")))
}

/// An env's constructor arguments (`[env.kwargs]`): Gymnasium's keyword arguments by name, as
/// TOML values (which, unlike JSON, hold `inf`, e.g. Hopper-v5's `healthy_z_range`).
pub type EnvKwargs = toml::Table;

/// Builds `n` copies of an env with these constructor arguments.
pub type MakeEnvs = fn(usize, &EnvKwargs) -> Result<Vec<Box<dyn Env>>, EnvError>;

/// Whether this build can make a registered env.
#[derive(Debug, Clone, Copy)]
pub enum EnvBuild {
    /// It can, with this function.
    Ready(MakeEnvs),
    /// It needs this cargo feature, which the build lacks.
    FeatureDisabled(&'static str),
}

/// An env [`make_many`] builds by id, with everything a program showing it needs to know.
#[derive(Debug, Clone, Copy)]
pub struct EnvEntry {
    /// Gymnasium id.
    pub id: &'static str,
    /// How this build makes it.
    pub build: EnvBuild,
    /// How it looks and what draws it; `None` for an env cinder cannot draw yet.
    pub render: Option<render::RenderEntry>,
}

/// The registry entry of a MuJoCo task (a [`mujoco::MujocoTask`] type) drawn at `$fps` frames
/// a second, which needs the `mujoco` feature: without it the task's path is never resolved.
macro_rules! mujoco_entry {
    ($id:literal, $task:ty, $fps:expr) => {
        EnvEntry {
            id: $id,
            #[cfg(feature = "mujoco")]
            build: EnvBuild::Ready(mujoco::MujocoEnv::<$task>::make_many),
            #[cfg(not(feature = "mujoco"))]
            build: EnvBuild::FeatureDisabled("mujoco"),
            render: render::render_entry!(
                480,
                480,
                $fps,
                "mujoco and render",
                all(feature = "render", feature = "mujoco"),
                render::mujoco::MujocoScene::<$task>::make
            ),
        }
    };
}

/// Every env cinder knows: adding one is a file with the env and an entry here.
pub const REGISTRY: &[EnvEntry] = &[
    EnvEntry {
        id: "Pendulum-v1",
        build: EnvBuild::Ready(Pendulum::make_many),
        // 500 × 500 at Gymnasium's render_fps 30.
        render: render::render_entry!(
            500,
            500,
            30.0,
            "render",
            feature = "render",
            render::pendulum::PendulumScene::make
        ),
    },
    EnvEntry {
        id: "CartPole-v1",
        build: EnvBuild::Ready(CartPole::make_many),
        // 600 × 400 at Gymnasium's render_fps 50.
        render: render::render_entry!(
            600,
            400,
            50.0,
            "render",
            feature = "render",
            render::cartpole::CartPoleScene::make
        ),
    },
    EnvEntry {
        id: "Acrobot-v1",
        build: EnvBuild::Ready(Acrobot::make_many),
        // 500 × 500 at Gymnasium's render_fps 15.
        render: render::render_entry!(
            500,
            500,
            15.0,
            "render",
            feature = "render",
            render::acrobot::AcrobotScene::make
        ),
    },
    EnvEntry {
        id: "MountainCar-v0",
        build: EnvBuild::Ready(MountainCar::make_many),
        // 600 × 400 at Gymnasium's render_fps 30.
        render: render::render_entry!(
            600,
            400,
            30.0,
            "render",
            feature = "render",
            render::mountain_car::MountainCarScene::make_discrete
        ),
    },
    EnvEntry {
        id: "MountainCarContinuous-v0",
        build: EnvBuild::Ready(MountainCarContinuous::make_many),
        // 600 × 400 at Gymnasium's render_fps 30; the flag at its own goal, 0.45.
        render: render::render_entry!(
            600,
            400,
            30.0,
            "render",
            feature = "render",
            render::mountain_car::MountainCarScene::make_continuous
        ),
    },
    // Gymnasium's MuJoCo frames are 480 × 480 at `render_fps`, one frame a step: 1 / (the
    // model's timestep × frame_skip), rounded (Humanoid: 1 / (0.003 s × 5) is 66.7, so 67).
    mujoco_entry!("Walker2d-v4", walker2d::Walker2dTask, 125.0),
    mujoco_entry!("Hopper-v4", hopper::HopperTask, 125.0),
    mujoco_entry!("HalfCheetah-v4", half_cheetah::HalfCheetahTask, 20.0),
    mujoco_entry!("Swimmer-v4", swimmer::SwimmerTask, 25.0),
    mujoco_entry!("InvertedPendulum-v4", inverted_pendulum::InvertedPendulumTask, 25.0),
    mujoco_entry!(
        "InvertedDoublePendulum-v4",
        inverted_double_pendulum::InvertedDoublePendulumTask,
        20.0
    ),
    mujoco_entry!("Reacher-v4", reacher::ReacherTask, 50.0),
    mujoco_entry!("Ant-v4", ant::AntTask, 20.0),
    mujoco_entry!("Humanoid-v4", humanoid::HumanoidTask, 67.0),
    mujoco_entry!("HumanoidStandup-v4", humanoid_standup::HumanoidStandupTask, 67.0),
    // Gymnasium's recommended versions.
    mujoco_entry!("Walker2d-v5", walker2d_v5::Walker2dV5Task, 125.0),
    mujoco_entry!("Hopper-v5", hopper_v5::HopperV5Task, 125.0),
    mujoco_entry!("HalfCheetah-v5", half_cheetah_v5::HalfCheetahV5Task, 20.0),
    mujoco_entry!("Swimmer-v5", swimmer_v5::SwimmerV5Task, 25.0),
    mujoco_entry!("InvertedPendulum-v5", inverted_pendulum_v5::InvertedPendulumV5Task, 25.0),
    mujoco_entry!(
        "InvertedDoublePendulum-v5",
        inverted_double_pendulum_v5::InvertedDoublePendulumV5Task,
        20.0
    ),
    mujoco_entry!("Reacher-v5", reacher_v5::ReacherV5Task, 50.0),
    mujoco_entry!("Ant-v5", ant_v5::AntV5Task, 20.0),
    mujoco_entry!("Humanoid-v5", humanoid_v5::HumanoidV5Task, 67.0),
    mujoco_entry!("HumanoidStandup-v5", humanoid_standup_v5::HumanoidStandupV5Task, 67.0),
    mujoco_entry!("Pusher-v5", pusher_v5::PusherV5Task, 20.0),
];

/// The registry entry of `id`, whether or not this build can make it.
pub fn find_env(id: &str) -> Option<&'static EnvEntry> {
    REGISTRY.iter().find(|entry| entry.id == id)
}

/// Ids of the envs whose entry says how they look (drawn in builds with their features).
pub fn drawable_ids() -> Vec<&'static str> {
    REGISTRY.iter().filter(|entry| entry.render.is_some()).map(|entry| entry.id).collect()
}

/// Ids [`make_many`] builds in this build (the [`REGISTRY`] minus envs of disabled features).
pub fn env_ids() -> Vec<&'static str> {
    REGISTRY
        .iter()
        .filter(|entry| matches!(entry.build, EnvBuild::Ready(_)))
        .map(|entry| entry.id)
        .collect()
}

/// Builds `n` copies of the env named `id` (one of [`env_ids`]) at its default constructor
/// arguments.
///
/// MuJoCo envs load their model once and share it between the copies.
pub fn make_many(id: &str, n: usize) -> Result<Vec<Box<dyn Env>>, EnvError> {
    make_many_with(id, &EnvKwargs::new(), n)
}

/// Builds `n` copies of the env named `id` with the constructor arguments `kwargs`
/// (Gymnasium's names and defaults; `[env.kwargs]` of a config).
pub fn make_many_with(
    id: &str,
    kwargs: &EnvKwargs,
    n: usize,
) -> Result<Vec<Box<dyn Env>>, EnvError> {
    let entry =
        find_env(id).ok_or_else(|| EnvError::UnknownEnv { id: id.into(), known: env_ids() })?;
    match entry.build {
        EnvBuild::Ready(make) => make(n, kwargs),
        EnvBuild::FeatureDisabled(feature) => {
            Err(EnvError::FeatureDisabled { id: id.into(), feature })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> EnvSpec {
        EnvSpec {
            id: "Test-v0".into(),
            obs_dim: 2,
            action_space: ActionSpace::Box { low: vec![-1.0, 0.0], high: vec![1.0, 0.0] },
            max_episode_steps: 10,
        }
    }

    fn set_box(s: &mut EnvSpec, low: Vec<f64>, high: Vec<f64>) {
        s.action_space = ActionSpace::Box { low, high };
    }

    /// Each broken spec is refused, with a message naming the env and the problem.
    #[test]
    fn validate_refuses_each_bad_spec() {
        assert_eq!(spec().validate(), Ok(()), "low == high is a valid (fixed) bound");
        type Corruption = fn(&mut EnvSpec);
        let cases: [(Corruption, &str); 7] = [
            (|s| s.obs_dim = 0, "obs_dim is 0"),
            (|s| s.max_episode_steps = 0, "max_episode_steps is 0"),
            (
                |s| set_box(s, vec![-1.0], vec![1.0, 1.0]),
                "the Box action space has 1 low and 2 high bounds",
            ),
            (
                |s| set_box(s, vec![-1.0, f64::NEG_INFINITY], vec![1.0; 2]),
                "action low[1] = -inf is not finite",
            ),
            (|s| set_box(s, vec![1.5, 0.0], vec![1.0; 2]), "action low[0] = 1.5 > high[0] = 1"),
            (|s| s.action_space = ActionSpace::discrete(0), "Discrete(0) has no action"),
            (|s| set_box(s, vec![], vec![]), "the Box action space has no dimension"),
        ];
        for (corrupt, message) in cases {
            let mut bad = spec();
            corrupt(&mut bad);
            let err = bad.validate().unwrap_err();
            assert_eq!(err.to_string(), format!("Test-v0: bad env spec: {message}"));
        }
    }

    #[test]
    fn difference_names_the_first_differing_field() {
        // An equal spec made apart (its vectors are other allocations) is no difference.
        let equal = EnvSpec { id: String::from("Test-v0"), ..spec() };
        assert_eq!(spec().difference(&equal), None);
        type Change = fn(&mut EnvSpec);
        let cases: [(Change, &str); 5] = [
            (|s| s.id = "Other-v0".into(), "id is \"Other-v0\", not \"Test-v0\""),
            (|s| s.obs_dim = 3, "obs_dim is 3, not 2"),
            (
                |s| s.action_space = ActionSpace::discrete(2),
                "action_space is Discrete(2), not Box([-1.0, 0.0], [1.0, 0.0], (2,))",
            ),
            (|s| s.max_episode_steps = 11, "max_episode_steps is 11, not 10"),
            // Two fields differ: the first is named.
            (|s| (s.obs_dim, s.max_episode_steps) = (5, 5), "obs_dim is 5, not 2"),
        ];
        for (change, message) in cases {
            let mut other = spec();
            change(&mut other);
            assert_eq!(spec().difference(&other).as_deref(), Some(message));
        }
    }

    #[test]
    fn every_buildable_registry_entry_makes_envs_with_its_id_and_a_valid_spec() {
        for id in env_ids() {
            let envs = match make_many(id, 2) {
                Ok(envs) => envs,
                // A MuJoCo env whose model is not installed fails to load, not to register.
                Err(EnvError::Setup(why)) => panic!("{id}: {why}"),
                Err(e) => panic!("{id}: {e}"),
            };
            assert_eq!(envs.len(), 2);
            for env in &envs {
                assert_eq!(env.spec().id, id);
                assert_eq!(env.spec().validate(), Ok(()), "{id}");
            }
        }
        let ids: Vec<&str> = REGISTRY.iter().map(|e| e.id).collect();
        let mut unique = ids.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), ids.len(), "registry ids are unique: {ids:?}");
    }

    #[test]
    fn unknown_ids_are_refused_with_the_known_ones() {
        let err = make_many("Foo-v0", 1).err().unwrap();
        assert_eq!(err, EnvError::UnknownEnv { id: "Foo-v0".into(), known: env_ids() });
        let known = env_ids().join(", ");
        assert_eq!(
            err.to_string(),
            format!("unknown env \"Foo-v0\" (known in this build: {known})")
        );
        assert!(known.starts_with("Pendulum-v1"), "{known}");
    }

    #[cfg(feature = "mujoco")]
    #[test]
    fn mujoco_envs_are_known_with_the_feature() {
        assert_eq!(
            env_ids(),
            [
                "Pendulum-v1",
                "CartPole-v1",
                "Acrobot-v1",
                "MountainCar-v0",
                "MountainCarContinuous-v0",
                "Walker2d-v4",
                "Hopper-v4",
                "HalfCheetah-v4",
                "Swimmer-v4",
                "InvertedPendulum-v4",
                "InvertedDoublePendulum-v4",
                "Reacher-v4",
                "Ant-v4",
                "Humanoid-v4",
                "HumanoidStandup-v4",
                "Walker2d-v5",
                "Hopper-v5",
                "HalfCheetah-v5",
                "Swimmer-v5",
                "InvertedPendulum-v5",
                "InvertedDoublePendulum-v5",
                "Reacher-v5",
                "Ant-v5",
                "Humanoid-v5",
                "HumanoidStandup-v5",
                "Pusher-v5",
            ]
        );
    }

    #[cfg(not(feature = "mujoco"))]
    #[test]
    fn mujoco_envs_ask_for_the_feature_without_it() {
        assert_eq!(
            env_ids(),
            [
                "Pendulum-v1",
                "CartPole-v1",
                "Acrobot-v1",
                "MountainCar-v0",
                "MountainCarContinuous-v0"
            ]
        );
        assert!(find_env("Walker2d-v4").is_some(), "registered in every build");
        let err = make_many("Walker2d-v4", 1).err().unwrap();
        assert_eq!(err, EnvError::FeatureDisabled { id: "Walker2d-v4".into(), feature: "mujoco" });
        assert!(err.to_string().contains(r#"features = ["mujoco"]"#), "{err}");
    }
}
