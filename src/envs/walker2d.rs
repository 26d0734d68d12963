//! Walker2d-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/walker2d_v4.py`), on
//! MuJoCo 3.17.0 through the [MuJoCo core](super::mujoco).
//!
//! The arithmetic follows Gymnasium's expression order in f64, so that a replay from the same
//! physical state matches its traces bit for bit (same MuJoCo build).

use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XProgress,
    obs_without_x, step_along_x, sum_of_squares, uniform_reset, x_progress_info,
};

const FORWARD_REWARD_WEIGHT: f64 = 1.0;
const CTRL_COST_WEIGHT: f64 = 1e-3;
const HEALTHY_REWARD: f64 = 1.0;
/// Healthy iff `HEALTHY_Z.0 < z < HEALTHY_Z.1` and likewise for the torso angle (open bounds).
const HEALTHY_Z: (f64, f64) = (0.8, 2.0);
const HEALTHY_ANGLE: (f64, f64) = (-1.0, 1.0);
/// Reset noise: U(-scale, scale) on every qpos and qvel entry.
const RESET_NOISE_SCALE: f64 = 5e-3;
/// Observed velocities are clipped to ±this.
const OBS_VELOCITY_CLIP: f64 = 10.0;

/// The Walker2d-v4 task: a planar biped rewarded for forward speed.
///
/// Observation (17): `qpos[1..9]` (torso height and angle, six joint angles) ++
/// `clip(qvel, ±10)`. Action (6): motor commands; the control cost uses the raw action. The
/// episode terminates when the torso leaves `0.8 < z < 2.0` or `-1 < angle < 1`, and is
/// truncated at the 1000th step. Info: `x_position`, `x_velocity`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Walker2dTask;

/// Walker2d-v4 as an [`Env`](super::Env).
pub type Walker2d = MujocoEnv<Walker2dTask>;

/// The Walker2d-v4 model (`walker2d.xml`), shared by all copies.
pub type Walker2dModel = MujocoModel<Walker2dTask>;

impl Walker2d {
    /// Walker2d-v4's health test on a qpos: torso height and angle inside their open ranges.
    pub fn is_healthy(qpos: &[f64]) -> bool {
        let (z, angle) = (qpos[1], qpos[2]);
        HEALTHY_Z.0 < z && z < HEALTHY_Z.1 && HEALTHY_ANGLE.0 < angle && angle < HEALTHY_ANGLE.1
    }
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

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, RESET_NOISE_SCALE)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_without_x(sim, OBS_VELOCITY_CLIP)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let (x_position, x_velocity) = step_along_x(sim, action);
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        let forward_reward = FORWARD_REWARD_WEIGHT * x_velocity;
        // The healthy reward is paid on every step, the terminating one included.
        let reward = (forward_reward + HEALTHY_REWARD) - ctrl_cost;
        let terminated = !Walker2d::is_healthy(sim.qpos());
        Transition { reward, terminated, info: (x_position, x_velocity) }
    }

    fn info(&self, info: &Self::Info) -> Vec<(&'static str, f64)> {
        x_progress_info(info)
    }
}
