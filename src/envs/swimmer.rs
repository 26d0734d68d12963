//! Swimmer-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/swimmer_v4.py`), on the
//! [MuJoCo core](super::mujoco), with Gymnasium's expression order in f64 (bit for bit against
//! its traces on the same MuJoCo build).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XyProgress,
    check_noise_scale, check_weights, obs_state_from, parse_kwargs, step_in_plane, sum_of_squares,
    uniform_reset, xy_progress_info,
};

/// The Swimmer-v4 task, a three-link swimmer in a viscous fluid rewarded for speed along x,
/// with its constructor arguments (Gymnasium's names and defaults).
///
/// Observation (8): `qpos[2..5]` (the front tip's angle and two joint angles) ++ `qvel` (10
/// with `qpos[0..2]` when `exclude_current_positions_from_observation` is false). Action (2):
/// motor commands; the control cost uses the raw action. The episode never terminates; it is
/// truncated at the 1000th step. Info: `reward_fwd`, `reward_ctrl`, `x_position`,
/// `y_position`, `distance_from_origin`, `x_velocity`, `y_velocity`, `forward_reward`; the
/// position is the front tip's `qpos[0..2]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SwimmerTask {
    /// The free camera's fields for rendered frames (Swimmer-v4 alone of the v4 classes passes
    /// this argument of Gymnasium's `MujocoEnv` through).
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

impl Default for SwimmerTask {
    fn default() -> Self {
        SwimmerTask {
            default_camera_config: CameraConfig::NONE,
            forward_reward_weight: 1.0,
            ctrl_cost_weight: 1e-4,
            reset_noise_scale: 0.1,
            exclude_current_positions_from_observation: true,
        }
    }
}

impl SwimmerTask {
    /// Checks the arguments (Swimmer-v4's; v5 adds the model, frame skip and camera).
    pub(super) fn check(&self) -> Result<(), String> {
        check_noise_scale(self.reset_noise_scale)?;
        check_weights(&[
            ("forward_reward_weight", self.forward_reward_weight),
            ("ctrl_cost_weight", self.ctrl_cost_weight),
        ])
    }
}

/// Swimmer-v4 as an [`Env`](super::Env).
pub type Swimmer = MujocoEnv<SwimmerTask>;

/// The Swimmer-v4 model (`swimmer.xml`), shared by all copies.
pub type SwimmerModel = MujocoModel<SwimmerTask>;

/// Where Swimmer-v4 measures its progress: the slide joints `qpos[0..2]`.
fn front_tip(sim: &MujocoSim) -> [f64; 2] {
    [sim.qpos()[0], sim.qpos()[1]]
}

impl MujocoTask for SwimmerTask {
    const ID: &'static str = "Swimmer-v4";
    const MODEL_FILE: &'static str = "swimmer.xml";
    /// slider x, slider y, the front hinge and 2 joints; 2 motors.
    const SIZES: (usize, usize, usize) = (5, 5, 2);
    const FRAME_SKIP: usize = 4;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 8;

    /// The step's progress in the plane and its control cost.
    type Info = (XyProgress, f64);

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        task.check()?;
        Ok(task)
    }

    fn camera(&self) -> CameraConfig {
        self.default_camera_config
    }

    fn obs_dim(&self) -> usize {
        Self::OBS_DIM + 2 * usize::from(!self.exclude_current_positions_from_observation)
    }

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, self.reset_noise_scale)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_from(sim, 2 * usize::from(self.exclude_current_positions_from_observation))
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let progress = step_in_plane(sim, action, front_tip);
        let forward_reward = self.forward_reward_weight * progress.velocity[0];
        let ctrl_cost = self.ctrl_cost_weight * sum_of_squares(action);
        let reward = forward_reward - ctrl_cost;
        Transition { reward, terminated: false, info: (progress, ctrl_cost) }
    }

    fn info(&self, (progress, ctrl_cost): &Self::Info) -> Vec<(&'static str, f64)> {
        let forward_reward = self.forward_reward_weight * progress.velocity[0];
        let mut info = vec![("reward_fwd", forward_reward), ("reward_ctrl", -ctrl_cost)];
        info.extend(xy_progress_info(progress));
        info.push(("forward_reward", forward_reward));
        info
    }
}
