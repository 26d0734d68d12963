//! Walker2d-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/walker2d_v5.py`), on the
//! [MuJoCo core](super::mujoco), at its default constructor arguments.
//!
//! What changed from [Walker2d-v4](super::Walker2d) (the version history in `walker2d_v5.py`):
//! the model is `walker2d_v5.xml`, whose two feet both have friction 1.9 (v4's left foot has
//! 0.9); the healthy reward is not paid on the terminating step; the info adds
//! `z_distance_from_origin` and the reward terms.

use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, WALKER_V5_INFO,
    WalkerV5Info, WalkerWeights, named, obs_without_x, uniform_reset, walker_v5_step,
};
use super::walker2d::Walker2dTask;

const WEIGHTS: WalkerWeights = WalkerWeights { forward: 1.0, ctrl: 1e-3, healthy: 1.0 };
/// Reset noise: U(-scale, scale) on every qpos and qvel entry.
const RESET_NOISE_SCALE: f64 = 5e-3;
/// Observed velocities are clipped to ±this.
const OBS_VELOCITY_CLIP: f64 = 10.0;

/// The Walker2d-v5 task: a planar biped rewarded for forward speed.
///
/// Observation (17): `qpos[1..9]` ++ `clip(qvel, ±10)`, as v4. Action (6): motor commands.
/// Terminates when the torso leaves `0.8 < z < 2.0` or `-1 < angle < 1`; truncated at the
/// 1000th step. Info: `x_position`, `z_distance_from_origin`, `x_velocity`, `reward_forward`,
/// `reward_ctrl`, `reward_survive`.
#[derive(Debug, Clone, Copy)]
pub struct Walker2dV5Task;

/// Walker2d-v5 as an [`Env`](super::Env).
pub type Walker2dV5 = MujocoEnv<Walker2dV5Task>;

/// The Walker2d-v5 model (`walker2d_v5.xml`), shared by all copies.
pub type Walker2dV5Model = MujocoModel<Walker2dV5Task>;

fn is_healthy(sim: &MujocoSim) -> bool {
    super::Walker2d::is_healthy(sim.qpos())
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

    fn initial_state(sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, RESET_NOISE_SCALE)
    }

    fn observe(sim: &MujocoSim) -> Vec<f64> {
        obs_without_x(sim, OBS_VELOCITY_CLIP)
    }

    fn step(sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        walker_v5_step(sim, action, WEIGHTS, is_healthy)
    }

    fn info(info: &Self::Info) -> Vec<(&'static str, f64)> {
        named(&WALKER_V5_INFO, info)
    }
}
