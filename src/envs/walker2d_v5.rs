//! Walker2d-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/walker2d_v5.py`), on the
//! [MuJoCo core](super::mujoco), with its constructor arguments.
//!
//! What changed from [Walker2d-v4](super::Walker2d) (the version history in `walker2d_v5.py`):
//! the model is `walker2d_v5.xml`, whose two feet both have friction 1.9 (v4's left foot has
//! 0.9); the healthy reward is not paid on the terminating step; the info adds
//! `z_distance_from_origin` and the reward terms.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, WALKER_V5_INFO,
    WalkerV5Info, WalkerWeights, check_common_args, check_range, check_weights, mujoco_env_args,
    named, obs_walker, parse_kwargs, uniform_reset, walker_v5_reset_info, walker_v5_step,
};
use super::walker2d::{Walker2dTask, walker_is_healthy};

/// Observed velocities are clipped to ±this.
const OBS_VELOCITY_CLIP: f64 = 10.0;

/// The Walker2d-v5 task, a planar biped rewarded for forward speed, with its constructor
/// arguments (Gymnasium's names and defaults).
///
/// Observation (17): `qpos[1..9]` ++ `clip(qvel, ±10)` (18 with `qpos[0]` when
/// `exclude_current_positions_from_observation` is false). Action (6): motor commands.
/// Unhealthy when the torso's z or angle leaves its open range; then the healthy reward is 0
/// and, if `terminate_when_unhealthy`, the episode terminates; truncated at the 1000th step.
/// Info: `x_position`, `z_distance_from_origin`, `x_velocity`, `reward_forward`,
/// `reward_ctrl`, `reward_survive`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Walker2dV5Task {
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
    /// Reward of a healthy step.
    pub healthy_reward: f64,
    /// End the episode on the first unhealthy step.
    pub terminate_when_unhealthy: bool,
    /// Healthy torso heights (open).
    pub healthy_z_range: (f64, f64),
    /// Healthy torso angles (open).
    pub healthy_angle_range: (f64, f64),
    /// Reset noise: U(-scale, scale) on every qpos and qvel entry.
    pub reset_noise_scale: f64,
    /// Leave `qpos[0]` (x) out of the observation.
    pub exclude_current_positions_from_observation: bool,
}

impl Default for Walker2dV5Task {
    fn default() -> Self {
        Walker2dV5Task {
            xml_file: Self::MODEL_FILE.into(),
            frame_skip: Self::FRAME_SKIP,
            default_camera_config: Self::CAMERA,
            forward_reward_weight: 1.0,
            ctrl_cost_weight: 1e-3,
            healthy_reward: 1.0,
            terminate_when_unhealthy: true,
            healthy_z_range: (0.8, 2.0),
            healthy_angle_range: (-1.0, 1.0),
            reset_noise_scale: 5e-3,
            exclude_current_positions_from_observation: true,
        }
    }
}

/// Walker2d-v5 as an [`Env`](super::Env).
pub type Walker2dV5 = MujocoEnv<Walker2dV5Task>;

/// The Walker2d-v5 model (`walker2d_v5.xml`, or `xml_file`), shared by all copies.
pub type Walker2dV5Model = MujocoModel<Walker2dV5Task>;

impl Walker2dV5Task {
    fn is_healthy(&self, sim: &MujocoSim) -> bool {
        walker_is_healthy(sim.qpos(), self.healthy_z_range, self.healthy_angle_range)
    }
}

impl MujocoTask for Walker2dV5Task {
    const ID: &'static str = "Walker2d-v5";
    const MODEL_FILE: &'static str = "walker2d_v5.xml";
    const SIZES: (usize, usize, usize) = Walker2dTask::SIZES;
    const FRAME_SKIP: usize = 4;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 17;
    const CAMERA: CameraConfig = Walker2dTask::CAMERA;

    type Info = WalkerV5Info;

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_common_args(task.frame_skip, task.reset_noise_scale)?;
        check_weights(&[
            ("forward_reward_weight", task.forward_reward_weight),
            ("ctrl_cost_weight", task.ctrl_cost_weight),
            ("healthy_reward", task.healthy_reward),
        ])?;
        check_range("healthy_z_range", task.healthy_z_range)?;
        check_range("healthy_angle_range", task.healthy_angle_range)?;
        Ok(task)
    }

    mujoco_env_args!();

    fn obs_dim(&self) -> usize {
        Self::OBS_DIM + usize::from(!self.exclude_current_positions_from_observation)
    }

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, self.reset_noise_scale)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_walker(
            sim,
            OBS_VELOCITY_CLIP,
            usize::from(self.exclude_current_positions_from_observation),
        )
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let weights = WalkerWeights {
            forward: self.forward_reward_weight,
            ctrl: self.ctrl_cost_weight,
            healthy: self.healthy_reward,
        };
        walker_v5_step(
            sim,
            action,
            weights,
            |sim| self.is_healthy(sim),
            self.terminate_when_unhealthy,
        )
    }

    fn info(&self, info: &Self::Info) -> Vec<(&'static str, f64)> {
        named(&WALKER_V5_INFO, info)
    }

    fn reset_info(&self, sim: &MujocoSim) -> Vec<(&'static str, f64)> {
        walker_v5_reset_info(sim)
    }
}
