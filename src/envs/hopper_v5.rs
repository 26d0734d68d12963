//! Hopper-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/hopper_v5.py`), on the
//! [MuJoCo core](super::mujoco), with its constructor arguments.
//!
//! What changed from [Hopper-v4](super::Hopper) (the version history in `hopper_v5.py`): the
//! healthy reward is not paid on the terminating step; the info adds `z_distance_from_origin`
//! and the reward terms. The model (`hopper.xml`) is v4's.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::hopper::{HopperTask, hopper_is_healthy};
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, WALKER_V5_INFO,
    WalkerV5Info, WalkerWeights, check_common_args, check_range, check_weights, mujoco_env_args,
    named, obs_walker, parse_kwargs, uniform_reset, walker_v5_reset_info, walker_v5_step,
};

/// Observed velocities are clipped to ±this.
const OBS_VELOCITY_CLIP: f64 = 10.0;

/// The Hopper-v5 task, a planar one-legged hopper rewarded for forward speed, with its
/// constructor arguments (Gymnasium's names and defaults).
///
/// Observation (11): `qpos[1..6]` ++ `clip(qvel, ±10)` (12 with `qpos[0]` when
/// `exclude_current_positions_from_observation` is false). Action (3): motor commands.
/// Unhealthy when a state entry (x and z excluded) leaves `healthy_state_range`, or the
/// torso's z or angle its range (all open); then the healthy reward is 0 and, if
/// `terminate_when_unhealthy`, the episode terminates; truncated at the 1000th step. Info:
/// `x_position`, `z_distance_from_origin`, `x_velocity`, `reward_forward`, `reward_ctrl`,
/// `reward_survive`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HopperV5Task {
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
    /// Healthy values of `(qpos ++ qvel)[2..]` (open).
    pub healthy_state_range: (f64, f64),
    /// Healthy torso heights (open).
    pub healthy_z_range: (f64, f64),
    /// Healthy torso angles (open).
    pub healthy_angle_range: (f64, f64),
    /// Reset noise: U(-scale, scale) on every qpos and qvel entry.
    pub reset_noise_scale: f64,
    /// Leave `qpos[0]` (x) out of the observation.
    pub exclude_current_positions_from_observation: bool,
}

impl Default for HopperV5Task {
    fn default() -> Self {
        HopperV5Task {
            xml_file: Self::MODEL_FILE.into(),
            frame_skip: Self::FRAME_SKIP,
            default_camera_config: Self::CAMERA,
            forward_reward_weight: 1.0,
            ctrl_cost_weight: 1e-3,
            healthy_reward: 1.0,
            terminate_when_unhealthy: true,
            healthy_state_range: (-100.0, 100.0),
            healthy_z_range: (0.7, f64::INFINITY),
            healthy_angle_range: (-0.2, 0.2),
            reset_noise_scale: 5e-3,
            exclude_current_positions_from_observation: true,
        }
    }
}

/// Hopper-v5 as an [`Env`](super::Env).
pub type HopperV5 = MujocoEnv<HopperV5Task>;

/// The Hopper-v5 model (`hopper.xml`, or `xml_file`), shared by all copies.
pub type HopperV5Model = MujocoModel<HopperV5Task>;

impl HopperV5Task {
    fn is_healthy(&self, sim: &MujocoSim) -> bool {
        let (state, z, angle) =
            (self.healthy_state_range, self.healthy_z_range, self.healthy_angle_range);
        hopper_is_healthy(sim.qpos(), sim.qvel(), state, z, angle)
    }
}

impl MujocoTask for HopperV5Task {
    const ID: &'static str = "Hopper-v5";
    const MODEL_FILE: &'static str = "hopper.xml";
    const SIZES: (usize, usize, usize) = HopperTask::SIZES;
    const FRAME_SKIP: usize = 4;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 11;
    const CAMERA: CameraConfig = HopperTask::CAMERA;

    type Info = WalkerV5Info;

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_common_args(task.frame_skip, task.reset_noise_scale)?;
        check_weights(&[
            ("forward_reward_weight", task.forward_reward_weight),
            ("ctrl_cost_weight", task.ctrl_cost_weight),
            ("healthy_reward", task.healthy_reward),
        ])?;
        check_range("healthy_state_range", task.healthy_state_range)?;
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
