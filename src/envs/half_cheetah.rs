//! HalfCheetah-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/half_cheetah_v4.py`),
//! on the [MuJoCo core](super::mujoco), with Gymnasium's expression order in f64 (bit for bit
//! against its traces on the same MuJoCo build).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XProgress,
    check_noise_scale, check_weights, obs_state_from, parse_kwargs, step_along_x, sum_of_squares,
    uniform_normal_reset, x_progress_info,
};

/// The HalfCheetah-v4 task, a planar two-legged cat rewarded for forward speed, with its
/// constructor arguments (Gymnasium's names and defaults).
///
/// Observation (17): `qpos[1..9]` (torso height and angle, six joint angles) ++ `qvel`, not
/// clipped (18 with `qpos[0]` when `exclude_current_positions_from_observation` is false).
/// Action (6): motor commands; the control cost uses the raw action. The episode never
/// terminates; it is truncated at the 1000th step. Info: `x_position`, `x_velocity`,
/// `reward_run`, `reward_ctrl`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HalfCheetahTask {
    /// Weight of the forward speed.
    pub forward_reward_weight: f64,
    /// Weight of the squared action.
    pub ctrl_cost_weight: f64,
    /// Reset noise: U(-scale, scale) on every qpos entry, N(0, scale²) on every qvel entry.
    pub reset_noise_scale: f64,
    /// Leave `qpos[0]` (x) out of the observation.
    pub exclude_current_positions_from_observation: bool,
}

impl Default for HalfCheetahTask {
    fn default() -> Self {
        HalfCheetahTask {
            forward_reward_weight: 1.0,
            ctrl_cost_weight: 0.1,
            reset_noise_scale: 0.1,
            exclude_current_positions_from_observation: true,
        }
    }
}

/// HalfCheetah-v4 as an [`Env`](super::Env).
pub type HalfCheetah = MujocoEnv<HalfCheetahTask>;

/// The HalfCheetah-v4 model (`half_cheetah.xml`), shared by all copies.
pub type HalfCheetahModel = MujocoModel<HalfCheetahTask>;

impl HalfCheetahTask {
    /// Checks the arguments (HalfCheetah-v4's; v5 adds the model, frame skip and camera).
    pub(super) fn check(&self) -> Result<(), String> {
        check_noise_scale(self.reset_noise_scale)?;
        check_weights(&[
            ("forward_reward_weight", self.forward_reward_weight),
            ("ctrl_cost_weight", self.ctrl_cost_weight),
        ])
    }
}

impl MujocoTask for HalfCheetahTask {
    const ID: &'static str = "HalfCheetah-v4";
    const MODEL_FILE: &'static str = "half_cheetah.xml";
    /// rootx, rootz, rooty and 6 hinges; 6 motors.
    const SIZES: (usize, usize, usize) = (9, 9, 6);
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 17;
    const CAMERA: CameraConfig = CameraConfig { distance: Some(4.0), ..CameraConfig::NONE };

    /// The step's progress along x and its control cost.
    type Info = (XProgress, f64);

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        task.check()?;
        Ok(task)
    }

    fn obs_dim(&self) -> usize {
        Self::OBS_DIM + usize::from(!self.exclude_current_positions_from_observation)
    }

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_normal_reset(sim, rng, self.reset_noise_scale)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_from(sim, usize::from(self.exclude_current_positions_from_observation))
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let progress = step_along_x(sim, action);
        let ctrl_cost = self.ctrl_cost_weight * sum_of_squares(action);
        let forward_reward = self.forward_reward_weight * progress.1;
        let reward = forward_reward - ctrl_cost;
        Transition { reward, terminated: false, info: (progress, ctrl_cost) }
    }

    fn info(&self, (progress, ctrl_cost): &Self::Info) -> Vec<(&'static str, f64)> {
        let mut info = x_progress_info(progress);
        info.extend([
            ("reward_run", self.forward_reward_weight * progress.1),
            ("reward_ctrl", -ctrl_cost),
        ]);
        info
    }
}
