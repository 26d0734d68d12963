//! Swimmer-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/swimmer_v5.py`), on the
//! [MuJoCo core](super::mujoco), with its constructor arguments.
//!
//! What changed from [Swimmer-v4](super::Swimmer) at the default arguments: the info is
//! `x_position`, `y_position`, `distance_from_origin`, `x_velocity`, `y_velocity`,
//! `reward_forward`, `reward_ctrl` (v4 also had `reward_fwd` and `forward_reward`, first and
//! last). Dynamics, reward and observation are v4's.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XyProgress,
    check_frame_skip, mujoco_env_args, parse_kwargs, root_xy_reset_info, xy_progress_info,
};
use super::swimmer::SwimmerTask;

/// The Swimmer-v5 task, a three-link swimmer in a viscous fluid rewarded for speed along x,
/// with its constructor arguments (Gymnasium's names and defaults).
///
/// Observation (8): `qpos[2..5]` ++ `qvel` (10 with `qpos[0..2]` when
/// `exclude_current_positions_from_observation` is false). Action (2): joint torques. Never
/// terminates; truncated at the 1000th step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SwimmerV5Task {
    /// The model: a name in `.mujoco/` or a path of your own (`/`, `./` or `~/`).
    pub xml_file: String,
    /// `mj_step` calls per env step.
    pub frame_skip: usize,
    /// The free camera's fields for rendered frames.
    pub default_camera_config: CameraConfig,
    /// Weight of the speed along x.
    pub forward_reward_weight: f64,
    /// Weight of the squared action.
    pub ctrl_cost_weight: f64,
    /// Reset noise: U(-scale, scale) on every qpos and qvel entry.
    pub reset_noise_scale: f64,
    /// Leave `qpos[0..2]` (x, y) out of the observation.
    pub exclude_current_positions_from_observation: bool,
}

impl Default for SwimmerV5Task {
    fn default() -> Self {
        let v4 = SwimmerTask::default();
        SwimmerV5Task {
            xml_file: Self::MODEL_FILE.into(),
            frame_skip: Self::FRAME_SKIP,
            default_camera_config: Self::CAMERA,
            forward_reward_weight: v4.forward_reward_weight,
            ctrl_cost_weight: v4.ctrl_cost_weight,
            reset_noise_scale: v4.reset_noise_scale,
            exclude_current_positions_from_observation: v4
                .exclude_current_positions_from_observation,
        }
    }
}

/// Swimmer-v5 as an [`Env`](super::Env).
pub type SwimmerV5 = MujocoEnv<SwimmerV5Task>;

/// The Swimmer-v5 model (`swimmer.xml`, or `xml_file`), shared by all copies.
pub type SwimmerV5Model = MujocoModel<SwimmerV5Task>;

impl SwimmerV5Task {
    /// Swimmer-v4 with these arguments: v5 steps, observes and resets as v4 does.
    fn v4(&self) -> SwimmerTask {
        SwimmerTask {
            default_camera_config: self.default_camera_config,
            forward_reward_weight: self.forward_reward_weight,
            ctrl_cost_weight: self.ctrl_cost_weight,
            reset_noise_scale: self.reset_noise_scale,
            exclude_current_positions_from_observation: self
                .exclude_current_positions_from_observation,
        }
    }
}

impl MujocoTask for SwimmerV5Task {
    const ID: &'static str = "Swimmer-v5";
    const MODEL_FILE: &'static str = "swimmer.xml";
    const SIZES: (usize, usize, usize) = SwimmerTask::SIZES;
    const FRAME_SKIP: usize = 4;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 8;
    /// `swimmer_v5.py` passes `{}`.
    const CAMERA: CameraConfig = CameraConfig::NONE;

    /// The step's progress in the plane and its control cost.
    type Info = (XyProgress, f64);

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_frame_skip(task.frame_skip)?;
        task.v4().check()?;
        Ok(task)
    }

    mujoco_env_args!();

    fn obs_dim(&self) -> usize {
        self.v4().obs_dim()
    }

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        self.v4().initial_state(sim, rng)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        self.v4().observe(sim)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        // v4's step; only the info differs.
        self.v4().step(sim, action)
    }

    fn info(&self, (progress, ctrl_cost): &Self::Info) -> Vec<(&'static str, f64)> {
        let mut info = xy_progress_info(progress).to_vec();
        info.extend([
            ("reward_forward", self.forward_reward_weight * progress.velocity[0]),
            ("reward_ctrl", -ctrl_cost),
        ]);
        info
    }

    fn reset_info(&self, sim: &MujocoSim) -> Vec<(&'static str, f64)> {
        root_xy_reset_info(sim)
    }
}
