//! HumanoidStandup-v4, as Gymnasium 1.1.1 defines it
//! (`gymnasium/envs/mujoco/humanoidstandup_v4.py`), on the [MuJoCo core](super::mujoco), with
//! Gymnasium's expression order in f64 (bit for bit against its traces on the same MuJoCo
//! build).

use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition,
    obs_state_and_body_dynamics, sum_of_squares, uniform_reset,
};

const CTRL_COST_WEIGHT: f64 = 0.1;
const IMPACT_COST_WEIGHT: f64 = 0.5e-6;
/// The impact cost is capped at this.
const MAX_IMPACT_COST: f64 = 10.0;
/// Added to every step's reward.
const ALIVE_REWARD: f64 = 1.0;
/// Reset noise: U(-scale, scale) on every qpos and qvel entry.
const RESET_NOISE_SCALE: f64 = 0.01;

/// The HumanoidStandup-v4 task: Humanoid-v4's body lying on the ground, rewarded for the
/// torso's height.
///
/// Observation (376): as Humanoid-v4's. Action (17): motor commands within ±0.4. The reward is
/// `qpos[2] / timestep` (the model's 0.003 s, not the env step's dt) minus `0.1 |action|²`
/// (raw action) minus `min(0.5e-6 |cfrc_ext|², 10)`, plus 1. The episode never terminates; it
/// is truncated at the 1000th step. Info: `reward_linup`, `reward_quadctrl`, `reward_impact`.
#[derive(Debug, Clone, Copy, Default)]
pub struct HumanoidStandupTask;

/// HumanoidStandup-v4 as an [`Env`](super::Env).
pub type HumanoidStandup = MujocoEnv<HumanoidStandupTask>;

/// The HumanoidStandup-v4 model (`humanoidstandup.xml`), shared by all copies.
pub type HumanoidStandupModel = MujocoModel<HumanoidStandupTask>;

impl MujocoTask for HumanoidStandupTask {
    const ID: &'static str = "HumanoidStandup-v4";
    const MODEL_FILE: &'static str = "humanoidstandup.xml";
    /// A free joint (7 qpos, 6 qvel) and 17 hinges; 17 motors.
    const SIZES: (usize, usize, usize) = (24, 23, 17);
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 376;
    const CAMERA: CameraConfig = CameraConfig {
        trackbodyid: Some(1),
        distance: Some(4.0),
        lookat: Some([0.0, 0.0, 0.8925]),
        elevation: Some(-20.0),
        azimuth: None,
    };

    /// `(reward_linup, quad_ctrl_cost, quad_impact_cost)`.
    type Info = (f64, f64, f64);

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, RESET_NOISE_SCALE)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_and_body_dynamics(sim, 2)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        sim.do_simulation(action);
        // Gymnasium's `(pos_after - 0) / timestep`; subtracting 0 changes no bits.
        let uph_cost = sim.qpos()[2] / sim.timestep();
        // Gymnasium takes the cost of `data.ctrl`, which holds the raw action.
        let quad_ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        let impact = IMPACT_COST_WEIGHT * sum_of_squares(sim.cfrc_ext());
        // Python's `min(impact, 10)`, which keeps a NaN (`f64::min` would not).
        let quad_impact_cost = if MAX_IMPACT_COST < impact { MAX_IMPACT_COST } else { impact };
        let reward = uph_cost - quad_ctrl_cost - quad_impact_cost + ALIVE_REWARD;
        Transition { reward, terminated: false, info: (uph_cost, quad_ctrl_cost, quad_impact_cost) }
    }

    fn info(
        &self,
        &(uph_cost, quad_ctrl_cost, quad_impact_cost): &Self::Info,
    ) -> Vec<(&'static str, f64)> {
        vec![
            ("reward_linup", uph_cost),
            ("reward_quadctrl", -quad_ctrl_cost),
            ("reward_impact", -quad_impact_cost),
        ]
    }
}
