//! InvertedDoublePendulum-v5, as Gymnasium 1.1.1 defines it
//! (`gymnasium/envs/mujoco/inverted_double_pendulum_v5.py`), on the
//! [MuJoCo core](super::mujoco), with its constructor arguments.
//!
//! What changed from [InvertedDoublePendulum-v4](super::InvertedDoublePendulum) (the version
//! history in `inverted_double_pendulum_v5.py`): the observation keeps only the first entry of
//! `qfrc_constraint` (the other two are always 0), so it has 9 entries; the alive bonus is not
//! paid on the terminating step; the info holds the reward's terms; the default camera config
//! is empty.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::inverted_double_pendulum::{InvertedDoublePendulumTask, Penalties, observe, penalties};
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, check_common_args,
    check_weights, mujoco_env_args, parse_kwargs, uniform_normal_reset,
};

/// The InvertedDoublePendulum-v5 task: keep a two-link pole upright on a cart.
///
/// Observation (9): the cart's x, `sin` and `cos` of the hinge angles, `clip(qvel, ±10)`, and
/// `clip(qfrc_constraint[0], ±10)`. Action (1): the force on the cart. Reward: 10 while up,
/// minus the tip's distance and the hinges' velocity penalties; terminates when the tip is at
/// or below y = 1, truncated at the 1000th step. Info: `reward_survive`, `distance_penalty`,
/// `velocity_penalty`. Its fields are its constructor arguments (Gymnasium's names and
/// defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InvertedDoublePendulumV5Task {
    /// The model: a name in `.mujoco/` or a path of your own (`/`, `./` or `~/`).
    pub xml_file: String,
    /// `mj_step` calls per env step.
    pub frame_skip: usize,
    /// The free camera's fields for rendered frames.
    pub default_camera_config: CameraConfig,
    /// Paid on every step the tip stays above y = 1.
    pub healthy_reward: f64,
    /// Reset noise: U(-scale, scale) on every qpos entry, N(0, scale²) on every qvel entry.
    pub reset_noise_scale: f64,
}

impl Default for InvertedDoublePendulumV5Task {
    fn default() -> Self {
        InvertedDoublePendulumV5Task {
            xml_file: Self::MODEL_FILE.into(),
            frame_skip: Self::FRAME_SKIP,
            default_camera_config: Self::CAMERA,
            healthy_reward: 10.0,
            reset_noise_scale: 0.1,
        }
    }
}

/// InvertedDoublePendulum-v5 as an [`Env`](super::Env).
pub type InvertedDoublePendulumV5 = MujocoEnv<InvertedDoublePendulumV5Task>;

/// The InvertedDoublePendulum-v5 model (`inverted_double_pendulum.xml`, or `xml_file`), shared
/// by all copies.
pub type InvertedDoublePendulumV5Model = MujocoModel<InvertedDoublePendulumV5Task>;

impl MujocoTask for InvertedDoublePendulumV5Task {
    const ID: &'static str = "InvertedDoublePendulum-v5";
    const MODEL_FILE: &'static str = "inverted_double_pendulum.xml";
    const SIZES: (usize, usize, usize) = InvertedDoublePendulumTask::SIZES;
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 9;
    /// `inverted_double_pendulum_v5.py` passes `{}`.
    const CAMERA: CameraConfig = CameraConfig::NONE;

    /// `(reward_survive, distance_penalty, velocity_penalty)`.
    type Info = [f64; 3];

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_common_args(task.frame_skip, task.reset_noise_scale)?;
        check_weights(&[("healthy_reward", task.healthy_reward)])?;
        Ok(task)
    }

    mujoco_env_args!();

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_normal_reset(sim, rng, self.reset_noise_scale)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        observe(sim, 1)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        sim.do_simulation(action);
        let Penalties { dist, vel, fallen } = penalties(sim);
        // Gymnasium's `healthy_reward * int(not terminated)`.
        let alive_bonus = self.healthy_reward * f64::from(u8::from(!fallen));
        let reward = alive_bonus - dist - vel;
        Transition { reward, terminated: fallen, info: [alive_bonus, -dist, -vel] }
    }

    fn info(&self, &[survive, dist, vel]: &Self::Info) -> Vec<(&'static str, f64)> {
        vec![("reward_survive", survive), ("distance_penalty", dist), ("velocity_penalty", vel)]
    }
}
