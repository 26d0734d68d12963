//! Reacher-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/reacher_v5.py`), on the
//! [MuJoCo core](super::mujoco), with its constructor arguments.
//!
//! What changed from [Reacher-v4](super::Reacher) (the version history in `reacher_v5.py`):
//! the reward is computed after the step's simulation (v4: before), and the observation drops
//! the fingertip-to-target z, which is always 0, so it has 10 entries.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, check_frame_skip,
    check_weights, mujoco_env_args, norm, parse_kwargs, sum_of_squares,
};
use super::reacher::{ReacherTask, fingertip_to_target};

/// The Reacher-v5 task: a two-joint planar arm that moves its fingertip to a random goal.
///
/// Observation (10): `cos` and `sin` of the two joint angles, the goal's `qpos[2..4]`, the
/// joints' `qvel[0..2]`, and fingertip minus target in the plane. Action (2): joint torques.
/// Reward, after the step: `-|fingertip - target| - |action|²`. Never terminates; truncated at
/// the 50th step. Info: `reward_dist`, `reward_ctrl`. Its fields are its constructor
/// arguments (Gymnasium's names and defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReacherV5Task {
    /// The model: a name in `.mujoco/` or a path of your own (`/`, `./` or `~/`).
    pub xml_file: String,
    /// `mj_step` calls per env step.
    pub frame_skip: usize,
    /// The free camera's fields for rendered frames.
    pub default_camera_config: CameraConfig,
    /// Weight of the fingertip's distance to the target.
    pub reward_dist_weight: f64,
    /// Weight of the squared action.
    pub reward_control_weight: f64,
}

impl Default for ReacherV5Task {
    fn default() -> Self {
        ReacherV5Task {
            xml_file: Self::MODEL_FILE.into(),
            frame_skip: Self::FRAME_SKIP,
            default_camera_config: Self::CAMERA,
            reward_dist_weight: 1.0,
            reward_control_weight: 1.0,
        }
    }
}

/// Reacher-v5 as an [`Env`](super::Env).
pub type ReacherV5 = MujocoEnv<ReacherV5Task>;

/// The Reacher-v5 model (`reacher.xml`, or `xml_file`), shared by all copies.
pub type ReacherV5Model = MujocoModel<ReacherV5Task>;

impl MujocoTask for ReacherV5Task {
    const ID: &'static str = "Reacher-v5";
    const MODEL_FILE: &'static str = "reacher.xml";
    const SIZES: (usize, usize, usize) = ReacherTask::SIZES;
    const FRAME_SKIP: usize = 2;
    const MAX_EPISODE_STEPS: usize = 50;
    const OBS_DIM: usize = 10;
    const CAMERA: CameraConfig = ReacherTask::CAMERA;
    const BODIES: &'static [(&'static str, usize)] = ReacherTask::BODIES;

    /// `(reward_dist, reward_ctrl)`.
    type Info = (f64, f64);

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_frame_skip(task.frame_skip)?;
        check_weights(&[
            ("reward_dist_weight", task.reward_dist_weight),
            ("reward_control_weight", task.reward_control_weight),
        ])?;
        Ok(task)
    }

    mujoco_env_args!();

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        ReacherTask.initial_state(sim, rng)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        let mut obs = ReacherTask.observe(sim);
        obs.pop();
        obs
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        sim.do_simulation(action);
        let reward_dist = -norm(&fingertip_to_target(sim)) * self.reward_dist_weight;
        let reward_ctrl = -sum_of_squares(action) * self.reward_control_weight;
        let reward = reward_dist + reward_ctrl;
        Transition { reward, terminated: false, info: (reward_dist, reward_ctrl) }
    }

    fn info(&self, &(reward_dist, reward_ctrl): &Self::Info) -> Vec<(&'static str, f64)> {
        vec![("reward_dist", reward_dist), ("reward_ctrl", reward_ctrl)]
    }
}
