//! HalfCheetah-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/half_cheetah_v5.py`),
//! on the [MuJoCo core](super::mujoco), at its default constructor arguments.
//!
//! What changed from [HalfCheetah-v4](super::HalfCheetah) for these arguments: the info's
//! reward terms are named `reward_forward` and `reward_ctrl` (v4: `reward_run`). Dynamics,
//! reward and observation are v4's.

use rand_chacha::ChaCha8Rng;

use super::half_cheetah::HalfCheetahTask;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XProgress,
    obs_state_from, x_progress_info,
};

const FORWARD_REWARD_WEIGHT: f64 = 1.0;

/// The HalfCheetah-v5 task: a planar two-legged cat rewarded for forward speed.
///
/// Observation (17): `qpos[1..9]` ++ `qvel`. Action (6): motor commands. Never terminates;
/// truncated at the 1000th step. Info: `x_position`, `x_velocity`, `reward_forward`,
/// `reward_ctrl`.
#[derive(Debug, Clone, Copy, Default)]
pub struct HalfCheetahV5Task;

/// HalfCheetah-v5 as an [`Env`](super::Env).
pub type HalfCheetahV5 = MujocoEnv<HalfCheetahV5Task>;

/// The HalfCheetah-v5 model (`half_cheetah.xml`), shared by all copies.
pub type HalfCheetahV5Model = MujocoModel<HalfCheetahV5Task>;

impl MujocoTask for HalfCheetahV5Task {
    const ID: &'static str = "HalfCheetah-v5";
    const MODEL_FILE: &'static str = "half_cheetah.xml";
    const SIZES: (usize, usize, usize) = HalfCheetahTask::SIZES;
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 17;
    const CAMERA: CameraConfig = HalfCheetahTask::CAMERA;

    type Info = (XProgress, f64);

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        HalfCheetahTask.initial_state(sim, rng)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_from(sim, 1)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        // v4's step; only the info's names differ.
        HalfCheetahTask.step(sim, action)
    }

    fn info(&self, (progress, ctrl_cost): &Self::Info) -> Vec<(&'static str, f64)> {
        let mut info = x_progress_info(progress);
        info.extend([
            ("reward_forward", FORWARD_REWARD_WEIGHT * progress.1),
            ("reward_ctrl", -ctrl_cost),
        ]);
        info
    }
}
