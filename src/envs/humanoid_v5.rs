//! Humanoid-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/humanoid_v5.py`), on the
//! [MuJoCo core](super::mujoco), at its default constructor arguments.
//!
//! What changed from [Humanoid-v4](super::Humanoid) (the version history in
//! `humanoid_v5.py`): the observation leaves out the world body's `cinert`, `cvel` and
//! `cfrc_ext` and the free joint's `qfrc_actuator`, all always 0, so it has 348 entries; the
//! contact forces are charged for (`contact_cost_weight` 5e-7, the cost at most 10); the
//! healthy reward is not paid on the terminating step; the info adds the tendons' lengths and
//! velocities, its `x_position` and `y_position` are the root's `qpos[0..2]` (v4: the centre
//! of mass), and its reward terms are renamed.

use rand_chacha::ChaCha8Rng;

use super::humanoid::{HumanoidTask, mass_center};
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, named,
    obs_state_and_body_dynamics_v5, root_xy_info, step_in_plane, sum_of_squares, uniform_reset,
};

const FORWARD_REWARD_WEIGHT: f64 = 1.25;
const CTRL_COST_WEIGHT: f64 = 0.1;
const CONTACT_COST_WEIGHT: f64 = 5e-7;
/// `contact_cost_range`'s upper end (its lower end is -inf).
const MAX_CONTACT_COST: f64 = 10.0;
const HEALTHY_REWARD: f64 = 5.0;
/// Healthy iff the torso's z is strictly inside this range.
const HEALTHY_Z: (f64, f64) = (1.0, 2.0);
/// Reset noise: U(-scale, scale) on every qpos and qvel entry.
const RESET_NOISE_SCALE: f64 = 1e-2;

/// The info's names in Gymnasium's order, the two tendons' arrays flattened.
const INFO: [&str; 13] = [
    "x_position",
    "y_position",
    "tendon_length[0]",
    "tendon_length[1]",
    "tendon_velocity[0]",
    "tendon_velocity[1]",
    "distance_from_origin",
    "x_velocity",
    "y_velocity",
    "reward_survive",
    "reward_forward",
    "reward_ctrl",
    "reward_contact",
];

/// The Humanoid-v5 task: a 3-D humanoid rewarded for running along x without falling.
///
/// Observation (348): `qpos[2..]`, `qvel`, and `cinert`, `cvel`, `qfrc_actuator` and
/// `cfrc_ext` without their always-zero parts. Action (17): joint torques. Reward: 1.25 × the
/// centre of mass's speed along x, plus 5 while healthy, minus the control and contact costs;
/// terminates when the torso's z leaves (1, 2); truncated at the 1000th step.
#[derive(Debug, Clone, Copy, Default)]
pub struct HumanoidV5Task;

/// Humanoid-v5 as an [`Env`](super::Env).
pub type HumanoidV5 = MujocoEnv<HumanoidV5Task>;

/// The Humanoid-v5 model (`humanoid.xml`), shared by all copies.
pub type HumanoidV5Model = MujocoModel<HumanoidV5Task>;

/// `[tendon_length ++ tendon_velocity]` of the two tendons.
fn tendons(sim: &MujocoSim) -> [f64; 4] {
    let (length, velocity) = (sim.ten_length(), sim.ten_velocity());
    [length[0], length[1], velocity[0], velocity[1]]
}

impl MujocoTask for HumanoidV5Task {
    const ID: &'static str = "Humanoid-v5";
    const MODEL_FILE: &'static str = "humanoid.xml";
    const SIZES: (usize, usize, usize) = HumanoidTask::SIZES;
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 348;
    const CAMERA: CameraConfig = HumanoidTask::CAMERA;

    /// The info's values, in Gymnasium's order (`INFO` names them).
    type Info = [f64; 13];

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, RESET_NOISE_SCALE)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_and_body_dynamics_v5(sim)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let progress = step_in_plane(sim, action, mass_center);
        let [x_velocity, y_velocity] = progress.velocity;
        let z = sim.qpos()[2];
        let healthy = HEALTHY_Z.0 < z && z < HEALTHY_Z.1;
        let forward_reward = FORWARD_REWARD_WEIGHT * x_velocity;
        let healthy_reward = if healthy { HEALTHY_REWARD } else { 0.0 };
        // Gymnasium squares `data.ctrl`, which holds the raw action.
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        let contact_cost = CONTACT_COST_WEIGHT * sum_of_squares(sim.cfrc_ext());
        let contact_cost =
            if MAX_CONTACT_COST < contact_cost { MAX_CONTACT_COST } else { contact_cost };
        let reward = (forward_reward + healthy_reward) - (ctrl_cost + contact_cost);
        let [x, y, distance] = root_xy_info(sim);
        let [l0, l1, v0, v1] = tendons(sim);
        let info = [
            x,
            y,
            l0,
            l1,
            v0,
            v1,
            distance,
            x_velocity,
            y_velocity,
            healthy_reward,
            forward_reward,
            -ctrl_cost,
            -contact_cost,
        ];
        Transition { reward, terminated: !healthy, info }
    }

    fn info(&self, info: &Self::Info) -> Vec<(&'static str, f64)> {
        named(&INFO, info)
    }
}
