//! HalfCheetah-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/half_cheetah_v5.py`),
//! on the [MuJoCo core](super::mujoco), with its constructor arguments.
//!
//! What changed from [HalfCheetah-v4](super::HalfCheetah) at the default arguments: the info's
//! reward terms are named `reward_forward` and `reward_ctrl` (v4: `reward_run`). Dynamics,
//! reward and observation are v4's.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::half_cheetah::HalfCheetahTask;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XProgress,
    check_common_args, check_weights, mujoco_env_args, normal_noise, obs_state_from, parse_kwargs,
    step_along_x, sum_of_squares, uniform_noise, x_progress_info,
};

/// The HalfCheetah-v5 task, a planar two-legged cat rewarded for forward speed, with its
/// constructor arguments (Gymnasium's names and defaults).
///
/// Observation (17): `qpos[1..9]` ++ `qvel` (18 with `qpos[0]` when
/// `exclude_current_positions_from_observation` is false). Action (6): motor commands. Never
/// terminates; truncated at the 1000th step. Info: `x_position`, `x_velocity`,
/// `reward_forward`, `reward_ctrl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HalfCheetahV5Task {
    /// The model: a name in `.mujoco/` or a path of your own (`/`, `./` or `~/`).
    pub xml_file: String,
    /// `mj_step` calls per env step.
    pub frame_skip: usize,
    /// The free camera's fields for rendered frames.
    pub default_camera_config: CameraConfig,
    /// Weight of the forward speed.
    pub forward_reward_weight: f64,
    /// Weight of the squared action.
    pub ctrl_cost_weight: f64,
    /// Reset noise: U(-scale, scale) on every qpos entry, N(0, scale²) on every qvel entry.
    pub reset_noise_scale: f64,
    /// Leave `qpos[0]` (x) out of the observation.
    pub exclude_current_positions_from_observation: bool,
}

impl Default for HalfCheetahV5Task {
    fn default() -> Self {
        HalfCheetahV5Task {
            xml_file: Self::MODEL_FILE.into(),
            frame_skip: Self::FRAME_SKIP,
            default_camera_config: Self::CAMERA,
            forward_reward_weight: 1.0,
            ctrl_cost_weight: 0.1,
            reset_noise_scale: 0.1,
            exclude_current_positions_from_observation: true,
        }
    }
}

/// HalfCheetah-v5 as an [`Env`](super::Env).
pub type HalfCheetahV5 = MujocoEnv<HalfCheetahV5Task>;

/// The HalfCheetah-v5 model (`half_cheetah.xml`, or `xml_file`), shared by all copies.
pub type HalfCheetahV5Model = MujocoModel<HalfCheetahV5Task>;

impl MujocoTask for HalfCheetahV5Task {
    const ID: &'static str = "HalfCheetah-v5";
    const MODEL_FILE: &'static str = "half_cheetah.xml";
    const SIZES: (usize, usize, usize) = HalfCheetahTask::SIZES;
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 17;
    const CAMERA: CameraConfig = HalfCheetahTask::CAMERA;

    /// The step's progress along x and its control cost.
    type Info = (XProgress, f64);

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_common_args(task.frame_skip, task.reset_noise_scale)?;
        check_weights(&[
            ("forward_reward_weight", task.forward_reward_weight),
            ("ctrl_cost_weight", task.ctrl_cost_weight),
        ])?;
        Ok(task)
    }

    mujoco_env_args!();

    fn obs_dim(&self) -> usize {
        Self::OBS_DIM + usize::from(!self.exclude_current_positions_from_observation)
    }

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        let qpos = uniform_noise(rng, sim.init_qpos(), self.reset_noise_scale);
        let qvel = normal_noise(rng, sim.init_qvel(), self.reset_noise_scale);
        (qpos, qvel)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_from(sim, usize::from(self.exclude_current_positions_from_observation))
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let progress = step_along_x(sim, action);
        let forward_reward = self.forward_reward_weight * progress.1;
        let ctrl_cost = self.ctrl_cost_weight * sum_of_squares(action);
        let reward = forward_reward - ctrl_cost;
        Transition { reward, terminated: false, info: (progress, ctrl_cost) }
    }

    fn info(&self, (progress, ctrl_cost): &Self::Info) -> Vec<(&'static str, f64)> {
        let mut info = x_progress_info(progress);
        info.extend([
            ("reward_forward", self.forward_reward_weight * progress.1),
            ("reward_ctrl", -ctrl_cost),
        ]);
        info
    }

    fn reset_info(&self, sim: &MujocoSim) -> Vec<(&'static str, f64)> {
        vec![("x_position", sim.qpos()[0])]
    }
}
