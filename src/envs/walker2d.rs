//! Walker2d-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/walker2d_v4.py`), on
//! MuJoCo 3.17.0 through the [MuJoCo core](super::mujoco).
//!
//! The arithmetic follows Gymnasium's expression order in f64, so that a replay from the same
//! physical state matches its traces bit for bit (same MuJoCo build).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XProgress,
    check_noise_scale, check_range, check_weights, obs_walker, parse_kwargs, step_along_x,
    sum_of_squares, uniform_reset, v4_healthy_reward, x_progress_info,
};

/// Observed velocities are clipped to ±this.
const OBS_VELOCITY_CLIP: f64 = 10.0;

/// The Walker2d-v4 task, a planar biped rewarded for forward speed, with its constructor
/// arguments (Gymnasium's names and defaults).
///
/// Observation (17): `qpos[1..9]` (torso height and angle, six joint angles) ++
/// `clip(qvel, ±10)` (18 with `qpos[0]` when `exclude_current_positions_from_observation` is
/// false). Action (6): motor commands; the control cost uses the raw action. Unhealthy when
/// the torso leaves `healthy_z_range` or `healthy_angle_range` (open); then the episode
/// terminates if `terminate_when_unhealthy`, and the healthy reward is paid on every step but
/// the unhealthy ones of an env that does not terminate (v4's rule); truncated at the 1000th
/// step. Info: `x_position`, `x_velocity`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Walker2dTask {
    /// Weight of the forward speed.
    pub forward_reward_weight: f64,
    /// Weight of the squared action.
    pub ctrl_cost_weight: f64,
    /// Reward of a step (see above for which).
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

impl Default for Walker2dTask {
    fn default() -> Self {
        Walker2dTask {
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

/// Walker2d-v4 as an [`Env`](super::Env).
pub type Walker2d = MujocoEnv<Walker2dTask>;

/// The Walker2d-v4 model (`walker2d.xml`), shared by all copies.
pub type Walker2dModel = MujocoModel<Walker2dTask>;

/// A planar walker's health test on a qpos: torso height (`qpos[1]`) and angle (`qpos[2]`)
/// inside their open ranges (Walker2d-v4 and -v5).
pub(super) fn walker_is_healthy(qpos: &[f64], z_range: (f64, f64), angle: (f64, f64)) -> bool {
    let inside = |(low, high): (f64, f64), v: f64| low < v && v < high;
    inside(z_range, qpos[1]) && inside(angle, qpos[2])
}

/// Checks the arguments Walker2d-v4 and Hopper-v4 share (the v4 walkers take no model, frame
/// skip or camera).
pub(super) fn check_v4_walker_args(
    weights: [(&str, f64); 3],
    reset_noise_scale: f64,
    ranges: &[(&str, (f64, f64))],
) -> Result<(), String> {
    check_weights(&weights)?;
    check_noise_scale(reset_noise_scale)?;
    ranges.iter().try_for_each(|&(name, range)| check_range(name, range))
}

impl MujocoTask for Walker2dTask {
    const ID: &'static str = "Walker2d-v4";
    const MODEL_FILE: &'static str = "walker2d.xml";
    /// rootx, rootz, rooty and 6 hinges; 6 motors.
    const SIZES: (usize, usize, usize) = (9, 9, 6);
    const FRAME_SKIP: usize = 4;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 17;
    const CAMERA: CameraConfig = CameraConfig {
        trackbodyid: Some(2),
        distance: Some(4.0),
        lookat: Some([0.0, 0.0, 1.15]),
        elevation: Some(-20.0),
        azimuth: None,
    };

    type Info = XProgress;

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_v4_walker_args(
            [
                ("forward_reward_weight", task.forward_reward_weight),
                ("ctrl_cost_weight", task.ctrl_cost_weight),
                ("healthy_reward", task.healthy_reward),
            ],
            task.reset_noise_scale,
            &[
                ("healthy_z_range", task.healthy_z_range),
                ("healthy_angle_range", task.healthy_angle_range),
            ],
        )?;
        Ok(task)
    }

    fn obs_dim(&self) -> usize {
        Self::OBS_DIM + usize::from(!self.exclude_current_positions_from_observation)
    }

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, self.reset_noise_scale)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        let skip = usize::from(self.exclude_current_positions_from_observation);
        obs_walker(sim, OBS_VELOCITY_CLIP, skip)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let (x_position, x_velocity) = step_along_x(sim, action);
        let ctrl_cost = self.ctrl_cost_weight * sum_of_squares(action);
        let forward_reward = self.forward_reward_weight * x_velocity;
        let healthy = walker_is_healthy(sim.qpos(), self.healthy_z_range, self.healthy_angle_range);
        let healthy_reward =
            v4_healthy_reward(healthy, self.terminate_when_unhealthy, self.healthy_reward);
        let reward = (forward_reward + healthy_reward) - ctrl_cost;
        let terminated = !healthy && self.terminate_when_unhealthy;
        Transition { reward, terminated, info: (x_position, x_velocity) }
    }

    fn info(&self, info: &Self::Info) -> Vec<(&'static str, f64)> {
        x_progress_info(info)
    }
}
