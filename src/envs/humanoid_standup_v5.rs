//! HumanoidStandup-v5, as Gymnasium 1.1.1 defines it
//! (`gymnasium/envs/mujoco/humanoidstandup_v5.py`), on the [MuJoCo core](super::mujoco), with its
//! constructor arguments.
//!
//! What changed from [HumanoidStandup-v4](super::HumanoidStandup) (the version history in
//! `humanoidstandup_v5.py`): the observation leaves out the world body's `cinert`, `cvel` and
//! `cfrc_ext` and the free joint's `qfrc_actuator`, all always 0, so it has 348 entries; the
//! info adds the root's position, `z_distance_from_origin` and the tendons' lengths and
//! velocities. Reward and dynamics are v4's.

use mujoco_rs::prelude::MjModel;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::humanoid_standup::HumanoidStandupTask;
use super::humanoid_v5::HUMANOID_NBODY;
use super::mujoco::{
    BodyDynamicsParts, CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition,
    check_body_count, check_common_args, check_range, check_weights, clip_to, mujoco_env_args,
    named, obs_state_and_body_dynamics_v5, parse_kwargs, sum_of_squares, uniform_reset,
};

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

/// The HumanoidStandup-v5 task, a 3-D humanoid lying on the ground rewarded for height, with
/// its constructor arguments (Gymnasium's names and defaults).
///
/// Observation (348): as Humanoid-v5's, with the same arguments. Action (17): joint torques.
/// Reward: the torso's z over the timestep, minus the control cost and the impact cost
/// (clipped to `impact_cost_range`), plus 1. Never terminates; truncated at the 1000th step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HumanoidStandupV5Task {
    /// The model: a name in `.mujoco/` or a path of your own (`/`, `./` or `~/`).
    pub xml_file: String,
    /// `mj_step` calls per env step.
    pub frame_skip: usize,
    /// The free camera's fields for rendered frames.
    pub default_camera_config: CameraConfig,
    /// Accepted and stored, and never applied, as in Gymnasium 1.1.1.
    pub uph_cost_weight: f64,
    /// Weight of the squared action.
    pub ctrl_cost_weight: f64,
    /// Weight of the squared contact forces.
    pub impact_cost_weight: f64,
    /// The impact cost is clipped to this.
    pub impact_cost_range: (f64, f64),
    /// Reset noise: U(-scale, scale) on every qpos and qvel entry.
    pub reset_noise_scale: f64,
    /// Leave `qpos[0..2]` (x, y) out of the observation.
    pub exclude_current_positions_from_observation: bool,
    /// Observe `cinert`.
    pub include_cinert_in_observation: bool,
    /// Observe `cvel`.
    pub include_cvel_in_observation: bool,
    /// Observe `qfrc_actuator`.
    pub include_qfrc_actuator_in_observation: bool,
    /// Observe `cfrc_ext`.
    pub include_cfrc_ext_in_observation: bool,
}

impl Default for HumanoidStandupV5Task {
    fn default() -> Self {
        HumanoidStandupV5Task {
            xml_file: Self::MODEL_FILE.into(),
            frame_skip: Self::FRAME_SKIP,
            default_camera_config: Self::CAMERA,
            uph_cost_weight: 1.0,
            ctrl_cost_weight: 0.1,
            impact_cost_weight: 0.5e-6,
            impact_cost_range: (f64::NEG_INFINITY, 10.0),
            reset_noise_scale: 1e-2,
            exclude_current_positions_from_observation: true,
            include_cinert_in_observation: true,
            include_cvel_in_observation: true,
            include_qfrc_actuator_in_observation: true,
            include_cfrc_ext_in_observation: true,
        }
    }
}

impl HumanoidStandupV5Task {
    fn parts(&self) -> BodyDynamicsParts {
        BodyDynamicsParts {
            exclude_xy: self.exclude_current_positions_from_observation,
            cinert: self.include_cinert_in_observation,
            cvel: self.include_cvel_in_observation,
            qfrc_actuator: self.include_qfrc_actuator_in_observation,
            cfrc_ext: self.include_cfrc_ext_in_observation,
        }
    }
}

/// HumanoidStandup-v5 as an [`Env`](super::Env).
pub type HumanoidStandupV5 = MujocoEnv<HumanoidStandupV5Task>;

/// The HumanoidStandup-v5 model (`humanoidstandup.xml`, or `xml_file`), shared by all copies.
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

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_common_args(task.frame_skip, task.reset_noise_scale)?;
        check_weights(&[
            ("uph_cost_weight", task.uph_cost_weight),
            ("ctrl_cost_weight", task.ctrl_cost_weight),
            ("impact_cost_weight", task.impact_cost_weight),
        ])?;
        check_range("impact_cost_range", task.impact_cost_range)?;
        Ok(task)
    }

    mujoco_env_args!();

    fn obs_dim(&self) -> usize {
        let (nq, nv, _) = Self::SIZES;
        self.parts().obs_dim((nq, nv), HUMANOID_NBODY)
    }

    fn check_model(&self, model: &MjModel) -> Result<(), String> {
        match self.parts().per_body() {
            true => check_body_count(model, Self::ID, HUMANOID_NBODY),
            false => Ok(()),
        }
    }

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, self.reset_noise_scale)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_and_body_dynamics_v5(sim, self.parts())
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        sim.do_simulation(action);
        let qpos = sim.qpos();
        // Gymnasium 1.1.1 stores `uph_cost_weight` but never applies it.
        let uph_cost = (qpos[2] - 0.0) / sim.timestep();
        let quad_ctrl_cost = self.ctrl_cost_weight * sum_of_squares(action);
        let quad_impact_cost = clip_to(
            self.impact_cost_weight * sum_of_squares(sim.cfrc_ext()),
            self.impact_cost_range,
        );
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

    fn reset_info(&self, sim: &MujocoSim) -> Vec<(&'static str, f64)> {
        let (qpos, length, velocity) = (sim.qpos(), sim.ten_length(), sim.ten_velocity());
        let z_distance = qpos[2] - sim.init_qpos()[2];
        let values = [qpos[0], qpos[1], z_distance, length[0], length[1], velocity[0], velocity[1]];
        named(&INFO[..7], &values)
    }
}
