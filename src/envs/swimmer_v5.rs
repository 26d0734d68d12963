//! Swimmer-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/swimmer_v5.py`), on the
//! [MuJoCo core](super::mujoco), at its default constructor arguments.
//!
//! What changed from [Swimmer-v4](super::Swimmer) for these arguments: the info is
//! `x_position`, `y_position`, `distance_from_origin`, `x_velocity`, `y_velocity`,
//! `reward_forward`, `reward_ctrl` (v4 also had `reward_fwd` and `forward_reward`, first and
//! last). Dynamics, reward and observation are v4's.

use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XyProgress,
    obs_state_from, uniform_reset, xy_progress_info,
};
use super::swimmer::SwimmerTask;

const FORWARD_REWARD_WEIGHT: f64 = 1.0;
/// Reset noise: U(-scale, scale) on every qpos and qvel entry.
const RESET_NOISE_SCALE: f64 = 0.1;

/// The Swimmer-v5 task: a three-link swimmer in a viscous fluid, rewarded for speed along x.
///
/// Observation (8): `qpos[2..5]` ++ `qvel`. Action (2): joint torques. Never terminates;
/// truncated at the 1000th step.
#[derive(Debug, Clone, Copy, Default)]
pub struct SwimmerV5Task;

/// Swimmer-v5 as an [`Env`](super::Env).
pub type SwimmerV5 = MujocoEnv<SwimmerV5Task>;

/// The Swimmer-v5 model (`swimmer.xml`), shared by all copies.
pub type SwimmerV5Model = MujocoModel<SwimmerV5Task>;

impl MujocoTask for SwimmerV5Task {
    const ID: &'static str = "Swimmer-v5";
    const MODEL_FILE: &'static str = "swimmer.xml";
    const SIZES: (usize, usize, usize) = SwimmerTask::SIZES;
    const FRAME_SKIP: usize = 4;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 8;
    /// `swimmer_v5.py` passes `{}`.
    const CAMERA: CameraConfig = CameraConfig::NONE;

    type Info = (XyProgress, f64);

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, RESET_NOISE_SCALE)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_from(sim, 2)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        // v4's step; only the info differs.
        SwimmerTask.step(sim, action)
    }

    fn info(&self, (progress, ctrl_cost): &Self::Info) -> Vec<(&'static str, f64)> {
        let mut info = xy_progress_info(progress).to_vec();
        info.extend([
            ("reward_forward", FORWARD_REWARD_WEIGHT * progress.velocity[0]),
            ("reward_ctrl", -ctrl_cost),
        ]);
        info
    }
}
