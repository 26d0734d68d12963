//! InvertedPendulum-v5, as Gymnasium 1.1.1 defines it
//! (`gymnasium/envs/mujoco/inverted_pendulum_v5.py`), on the [MuJoCo core](super::mujoco), with
//! its constructor arguments.
//!
//! What changed from [InvertedPendulum-v4](super::InvertedPendulum): the terminating step is
//! rewarded 0 (v4: 1), and the info holds that reward as `reward_survive`.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::inverted_pendulum::{InvertedPendulumTask, has_fallen};
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, check_common_args,
    mujoco_env_args, parse_kwargs, uniform_reset,
};

/// The InvertedPendulum-v5 task: keep a pole upright on a cart that slides along x.
///
/// Observation (4): `qpos` ++ `qvel`. Action (1): the force on the cart, within ±3. Reward 1
/// per step while the pole is up, 0 on the step it falls (its angle beyond ±0.2 rad, or the
/// observation not finite), which terminates; truncated at the 1000th step. Its fields are
/// its constructor arguments (Gymnasium's names and defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InvertedPendulumV5Task {
    /// The model: a name in `.mujoco/` or a path of your own (`/`, `./` or `~/`).
    pub xml_file: String,
    /// `mj_step` calls per env step.
    pub frame_skip: usize,
    /// The free camera's fields for rendered frames.
    pub default_camera_config: CameraConfig,
    /// Reset noise: U(-scale, scale) on every qpos and qvel entry.
    pub reset_noise_scale: f64,
}

impl Default for InvertedPendulumV5Task {
    fn default() -> Self {
        InvertedPendulumV5Task {
            xml_file: Self::MODEL_FILE.into(),
            frame_skip: Self::FRAME_SKIP,
            default_camera_config: Self::CAMERA,
            reset_noise_scale: 0.01,
        }
    }
}

/// InvertedPendulum-v5 as an [`Env`](super::Env).
pub type InvertedPendulumV5 = MujocoEnv<InvertedPendulumV5Task>;

/// The InvertedPendulum-v5 model (`inverted_pendulum.xml`, or `xml_file`), shared by all copies.
pub type InvertedPendulumV5Model = MujocoModel<InvertedPendulumV5Task>;

impl MujocoTask for InvertedPendulumV5Task {
    const ID: &'static str = "InvertedPendulum-v5";
    const MODEL_FILE: &'static str = "inverted_pendulum.xml";
    const SIZES: (usize, usize, usize) = InvertedPendulumTask::SIZES;
    const FRAME_SKIP: usize = 2;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 4;
    const CAMERA: CameraConfig = InvertedPendulumTask::CAMERA;

    /// The step's reward, `reward_survive`.
    type Info = f64;

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_common_args(task.frame_skip, task.reset_noise_scale)?;
        Ok(task)
    }

    mujoco_env_args!();

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, self.reset_noise_scale)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        InvertedPendulumTask.observe(sim)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        sim.do_simulation(action);
        let terminated = has_fallen(&self.observe(sim));
        let reward = if terminated { 0.0 } else { 1.0 };
        Transition { reward, terminated, info: reward }
    }

    fn info(&self, &reward: &Self::Info) -> Vec<(&'static str, f64)> {
        vec![("reward_survive", reward)]
    }
}
