//! HumanoidStandup-v5, as Gymnasium 1.1.1 defines it
//! (`gymnasium/envs/mujoco/humanoidstandup_v5.py`), on the [MuJoCo core](super::mujoco), at its
//! default constructor arguments.
//!
//! What changed from [HumanoidStandup-v4](super::HumanoidStandup) (the version history in
//! `humanoidstandup_v5.py`): the observation leaves out the world body's `cinert`, `cvel` and
//! `cfrc_ext` and the free joint's `qfrc_actuator`, all always 0, so it has 348 entries; the
//! info adds the root's position, `z_distance_from_origin` and the tendons' lengths and
//! velocities. Reward and dynamics are v4's.

use rand_chacha::ChaCha8Rng;

use super::humanoid_standup::HumanoidStandupTask;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, named,
    obs_state_and_body_dynamics_v5, sum_of_squares,
};

const CTRL_COST_WEIGHT: f64 = 0.1;
const IMPACT_COST_WEIGHT: f64 = 0.5e-6;
/// `impact_cost_range`'s upper end (its lower end is -inf).
const MAX_IMPACT_COST: f64 = 10.0;
/// Added to every step's reward.
const ALIVE_REWARD: f64 = 1.0;

/// The info's names in Gymnasium's order, the two tendons' arrays flattened.
const INFO: [&str; 10] = [
    "x_position",
    "y_position",
    "z_distance_from_origin",
    "tendon_length[0]",
    "tendon_length[1]",
    "tendon_velocity[0]",
    "tendon_velocity[1]",
    "reward_linup",
    "reward_quadctrl",
    "reward_impact",
];

/// The HumanoidStandup-v5 task: a 3-D humanoid lying on the ground, rewarded for height.
///
/// Observation (348): as Humanoid-v5's. Action (17): joint torques. Reward: the torso's z over
/// the timestep, minus the control and impact costs, plus 1. Never terminates; truncated at
/// the 1000th step.
#[derive(Debug, Clone, Copy, Default)]
pub struct HumanoidStandupV5Task;

/// HumanoidStandup-v5 as an [`Env`](super::Env).
pub type HumanoidStandupV5 = MujocoEnv<HumanoidStandupV5Task>;

/// The HumanoidStandup-v5 model (`humanoidstandup.xml`), shared by all copies.
pub type HumanoidStandupV5Model = MujocoModel<HumanoidStandupV5Task>;

impl MujocoTask for HumanoidStandupV5Task {
    const ID: &'static str = "HumanoidStandup-v5";
    const MODEL_FILE: &'static str = "humanoidstandup.xml";
    const SIZES: (usize, usize, usize) = HumanoidStandupTask::SIZES;
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 348;
    const CAMERA: CameraConfig = HumanoidStandupTask::CAMERA;

    /// The info's values, in Gymnasium's order (`INFO` names them).
    type Info = [f64; 10];

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        HumanoidStandupTask.initial_state(sim, rng)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_and_body_dynamics_v5(sim)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        sim.do_simulation(action);
        let qpos = sim.qpos();
        // Gymnasium 1.1.1 stores `uph_cost_weight` but never applies it.
        let uph_cost = (qpos[2] - 0.0) / sim.timestep();
        let quad_ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        let impact = IMPACT_COST_WEIGHT * sum_of_squares(sim.cfrc_ext());
        let quad_impact_cost = if MAX_IMPACT_COST < impact { MAX_IMPACT_COST } else { impact };
        let reward = uph_cost - quad_ctrl_cost - quad_impact_cost + ALIVE_REWARD;
        let (length, velocity) = (sim.ten_length(), sim.ten_velocity());
        let info = [
            qpos[0],
            qpos[1],
            qpos[2] - sim.init_qpos()[2],
            length[0],
            length[1],
            velocity[0],
            velocity[1],
            uph_cost,
            -quad_ctrl_cost,
            -quad_impact_cost,
        ];
        Transition { reward, terminated: false, info }
    }

    fn info(&self, info: &Self::Info) -> Vec<(&'static str, f64)> {
        named(&INFO, info)
    }
}
