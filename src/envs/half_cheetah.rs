//! HalfCheetah-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/half_cheetah_v4.py`),
//! on the [MuJoCo core](super::mujoco), with Gymnasium's expression order in f64 (bit for bit
//! against its traces on the same MuJoCo build).

use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XProgress,
    normal_noise, obs_state_from, step_along_x, sum_of_squares, uniform_noise, x_progress_info,
};

const FORWARD_REWARD_WEIGHT: f64 = 1.0;
const CTRL_COST_WEIGHT: f64 = 0.1;
/// Reset noise: U(-scale, scale) on every qpos entry, N(0, scale²) on every qvel entry.
const RESET_NOISE_SCALE: f64 = 0.1;

/// The HalfCheetah-v4 task: a planar two-legged cat rewarded for forward speed.
///
/// Observation (17): `qpos[1..9]` (torso height and angle, six joint angles) ++ `qvel`, not
/// clipped. Action (6): motor commands; the control cost uses the raw action. The episode never
/// terminates; it is truncated at the 1000th step. Info: `x_position`, `x_velocity`,
/// `reward_run`, `reward_ctrl`.
#[derive(Debug, Clone, Copy, Default)]
pub struct HalfCheetahTask;

/// HalfCheetah-v4 as an [`Env`](super::Env).
pub type HalfCheetah = MujocoEnv<HalfCheetahTask>;

/// The HalfCheetah-v4 model (`half_cheetah.xml`), shared by all copies.
pub type HalfCheetahModel = MujocoModel<HalfCheetahTask>;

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

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        let qpos = uniform_noise(rng, sim.init_qpos(), RESET_NOISE_SCALE);
        let qvel = normal_noise(rng, sim.init_qvel(), RESET_NOISE_SCALE);
        (qpos, qvel)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_from(sim, 1)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let progress = step_along_x(sim, action);
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        let forward_reward = FORWARD_REWARD_WEIGHT * progress.1;
        let reward = forward_reward - ctrl_cost;
        Transition { reward, terminated: false, info: (progress, ctrl_cost) }
    }

    fn info(&self, (progress, ctrl_cost): &Self::Info) -> Vec<(&'static str, f64)> {
        let mut info = x_progress_info(progress);
        info.extend([
            ("reward_run", FORWARD_REWARD_WEIGHT * progress.1),
            ("reward_ctrl", -ctrl_cost),
        ]);
        info
    }
}
