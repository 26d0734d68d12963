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
    check_frame_skip, mujoco_env_args, parse_kwargs, x_progress_info,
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
        let v4 = HalfCheetahTask::default();
        HalfCheetahV5Task {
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

/// HalfCheetah-v5 as an [`Env`](super::Env).
pub type HalfCheetahV5 = MujocoEnv<HalfCheetahV5Task>;

/// The HalfCheetah-v5 model (`half_cheetah.xml`, or `xml_file`), shared by all copies.
pub type HalfCheetahV5Model = MujocoModel<HalfCheetahV5Task>;

impl HalfCheetahV5Task {
    /// HalfCheetah-v4 with these arguments: v5 steps, observes and resets as v4 does.
    fn v4(&self) -> HalfCheetahTask {
        HalfCheetahTask {
            forward_reward_weight: self.forward_reward_weight,
            ctrl_cost_weight: self.ctrl_cost_weight,
            reset_noise_scale: self.reset_noise_scale,
            exclude_current_positions_from_observation: self
                .exclude_current_positions_from_observation,
        }
    }
}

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
        // v4's step; only the info's names differ.
        self.v4().step(sim, action)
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
