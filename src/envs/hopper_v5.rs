//! Hopper-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/hopper_v5.py`), on the
//! [MuJoCo core](super::mujoco), at its default constructor arguments.
//!
//! What changed from [Hopper-v4](super::Hopper) (the version history in `hopper_v5.py`): the
//! healthy reward is not paid on the terminating step; the info adds `z_distance_from_origin`
//! and the reward terms. The model (`hopper.xml`) is v4's.

use rand_chacha::ChaCha8Rng;

use super::hopper::{HopperTask, is_healthy as hopper_is_healthy};
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, WALKER_V5_INFO,
    WalkerV5Info, WalkerWeights, named, obs_without_x, uniform_reset, walker_v5_step,
};

const WEIGHTS: WalkerWeights = WalkerWeights { forward: 1.0, ctrl: 1e-3, healthy: 1.0 };
/// Reset noise: U(-scale, scale) on every qpos and qvel entry.
const RESET_NOISE_SCALE: f64 = 5e-3;
/// Observed velocities are clipped to ±this.
const OBS_VELOCITY_CLIP: f64 = 10.0;

/// The Hopper-v5 task: a planar one-legged hopper rewarded for forward speed.
///
/// Observation (11): `qpos[1..6]` ++ `clip(qvel, ±10)`, as v4. Action (3): motor commands.
/// Terminates when a state entry (x excluded) leaves ±100, the torso is at or below 0.7 or
/// tilted to ±0.2 rad or beyond; truncated at the 1000th step. Info: `x_position`,
/// `z_distance_from_origin`, `x_velocity`, `reward_forward`, `reward_ctrl`, `reward_survive`.
#[derive(Debug, Clone, Copy)]
pub struct HopperV5Task;

/// Hopper-v5 as an [`Env`](super::Env).
pub type HopperV5 = MujocoEnv<HopperV5Task>;

/// The Hopper-v5 model (`hopper.xml`), shared by all copies.
pub type HopperV5Model = MujocoModel<HopperV5Task>;

fn is_healthy(sim: &MujocoSim) -> bool {
    hopper_is_healthy(sim.qpos(), sim.qvel())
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
