//! Ant-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/ant_v5.py`), on the
//! [MuJoCo core](super::mujoco), at its default constructor arguments.
//!
//! What changed from [Ant-v4](super::Ant) (the version history in `ant_v5.py`): the
//! observation includes the contact forces (`clip(cfrc_ext, ±1)` of every body but the world),
//! so it has 105 entries, and they are charged for (`contact_cost_weight` 5e-4); the healthy
//! reward is not paid on the terminating step; the info's `x_position` and `y_position` are the
//! root's `qpos[0..2]` (v4: the torso's `xpos`) and its reward terms are renamed.

use rand_chacha::ChaCha8Rng;

use super::ant::{AntTask, is_healthy, torso_xy};
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, named, obs_state_from,
    root_xy_info, step_in_plane, sum_of_squares,
};

const FORWARD_REWARD_WEIGHT: f64 = 1.0;
const CTRL_COST_WEIGHT: f64 = 0.5;
const CONTACT_COST_WEIGHT: f64 = 5e-4;
const HEALTHY_REWARD: f64 = 1.0;
/// `contact_force_range`: the contact forces are clipped to it, in the observation and cost.
const CONTACT_FORCE_RANGE: (f64, f64) = (-1.0, 1.0);

/// The Ant-v5 task: a four-legged robot rewarded for speed along x.
///
/// Observation (105): `qpos[2..15]` ++ `qvel` ++ `clip(cfrc_ext, ±1)` of bodies 1-13. Action
/// (8): hip and ankle torques. Reward: forward speed of the torso plus 1 while healthy, minus
/// the control and contact costs; terminates when the state is not finite or the torso's z
/// leaves [0.2, 1.0]; truncated at the 1000th step. Info: `x_position`, `y_position`,
/// `distance_from_origin`, `x_velocity`, `y_velocity`, `reward_forward`, `reward_ctrl`,
/// `reward_contact`, `reward_survive`.
#[derive(Debug, Clone, Copy, Default)]
pub struct AntV5Task;

/// Ant-v5 as an [`Env`](super::Env).
pub type AntV5 = MujocoEnv<AntV5Task>;

/// The Ant-v5 model (`ant.xml`), shared by all copies.
pub type AntV5Model = MujocoModel<AntV5Task>;

/// Gymnasium's `contact_forces`: `clip(cfrc_ext, range)`, flattened, world body included.
fn contact_forces(sim: &MujocoSim) -> Vec<f64> {
    let (low, high) = CONTACT_FORCE_RANGE;
    sim.cfrc_ext().iter().map(|f| f.clamp(low, high)).collect()
}

impl MujocoTask for AntV5Task {
    const ID: &'static str = "Ant-v5";
    const MODEL_FILE: &'static str = "ant.xml";
    const SIZES: (usize, usize, usize) = AntTask::SIZES;
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 105;
    const CAMERA: CameraConfig = AntTask::CAMERA;
    const BODIES: &'static [(&'static str, usize)] = AntTask::BODIES;

    /// The info's values in order.
    type Info = [f64; 9];

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        AntTask.initial_state(sim, rng)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        let mut obs = obs_state_from(sim, 2);
        // The world body's row (the first 6) is always 0.
        obs.extend_from_slice(&contact_forces(sim)[6..]);
        obs
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let progress = step_in_plane(sim, action, torso_xy);
        let healthy = is_healthy(sim.qpos(), sim.qvel());
        let [x_velocity, y_velocity] = progress.velocity;
        let forward_reward = x_velocity * FORWARD_REWARD_WEIGHT;
        let healthy_reward = if healthy { HEALTHY_REWARD } else { 0.0 };
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        let contact_cost = CONTACT_COST_WEIGHT * sum_of_squares(&contact_forces(sim));
        let reward = (forward_reward + healthy_reward) - (ctrl_cost + contact_cost);
        let [x, y, distance] = root_xy_info(sim);
        let info = [
            x,
            y,
            distance,
            x_velocity,
            y_velocity,
            forward_reward,
            -ctrl_cost,
            -contact_cost,
            healthy_reward,
        ];
        Transition { reward, terminated: !healthy, info }
    }

    fn info(&self, info: &Self::Info) -> Vec<(&'static str, f64)> {
        const NAMES: [&str; 9] = [
            "x_position",
            "y_position",
            "distance_from_origin",
            "x_velocity",
            "y_velocity",
            "reward_forward",
            "reward_ctrl",
            "reward_contact",
            "reward_survive",
        ];
        named(&NAMES, info)
    }
}
