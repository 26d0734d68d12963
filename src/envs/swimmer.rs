//! Swimmer-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/swimmer_v4.py`), on the
//! [MuJoCo core](super::mujoco), with Gymnasium's expression order in f64 (bit for bit against
//! its traces on the same MuJoCo build).

use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XyProgress, obs_state_from,
    step_in_plane, sum_of_squares, uniform_reset, xy_progress_info,
};

const FORWARD_REWARD_WEIGHT: f64 = 1.0;
const CTRL_COST_WEIGHT: f64 = 1e-4;
/// Reset noise: U(-scale, scale) on every qpos and qvel entry.
const RESET_NOISE_SCALE: f64 = 0.1;

/// The Swimmer-v4 task: a three-link swimmer in a viscous fluid, rewarded for speed along x.
///
/// Observation (8): `qpos[2..5]` (the front tip's angle and two joint angles) ++ `qvel`. Action
/// (2): motor commands; the control cost uses the raw action. The episode never terminates; it
/// is truncated at the 1000th step. Info: `reward_fwd`, `reward_ctrl`, `x_position`,
/// `y_position`, `distance_from_origin`, `x_velocity`, `y_velocity`, `forward_reward`; the
/// position is the front tip's `qpos[0..2]`.
#[derive(Debug, Clone, Copy, Default)]
pub struct SwimmerTask;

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

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, RESET_NOISE_SCALE)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_from(sim, 2)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let progress = step_in_plane(sim, action, front_tip);
        let forward_reward = FORWARD_REWARD_WEIGHT * progress.velocity[0];
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        let reward = forward_reward - ctrl_cost;
        Transition { reward, terminated: false, info: (progress, ctrl_cost) }
    }

    fn info(&self, (progress, ctrl_cost): &Self::Info) -> Vec<(&'static str, f64)> {
        let forward_reward = FORWARD_REWARD_WEIGHT * progress.velocity[0];
        let mut info = vec![("reward_fwd", forward_reward), ("reward_ctrl", -ctrl_cost)];
        info.extend(xy_progress_info(progress));
        info.push(("forward_reward", forward_reward));
        info
    }
}
