//! Humanoid-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/humanoid_v5.py`), on the
//! [MuJoCo core](super::mujoco), with its constructor arguments.
//!
//! What changed from [Humanoid-v4](super::Humanoid) (the version history in
//! `humanoid_v5.py`): the observation leaves out the world body's `cinert`, `cvel` and
//! `cfrc_ext` and the free joint's `qfrc_actuator`, all always 0, so it has 348 entries; the
//! contact forces are charged for (`contact_cost_weight` 5e-7, the cost at most 10); the
//! healthy reward is not paid on the terminating step; the info adds the tendons' lengths and
//! velocities, its `x_position` and `y_position` are the root's `qpos[0..2]` (v4: the centre
//! of mass), and its reward terms are renamed.

use mujoco_rs::prelude::MjModel;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::humanoid::{HumanoidTask, mass_center};
use super::mujoco::{
    BodyDynamicsParts, CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition,
    check_body_count, check_common_args, check_range, check_weights, clip_to, mujoco_env_args,
    named, obs_state_and_body_dynamics_v5, parse_kwargs, root_xy_info, step_in_plane,
    sum_of_squares, uniform_reset,
};

/// Bodies of the humanoid's model, the world included.
pub(super) const HUMANOID_NBODY: usize = 14;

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

/// The Humanoid-v5 task, a 3-D humanoid rewarded for running along x without falling, with
/// its constructor arguments (Gymnasium's names and defaults).
///
/// Observation (348): `qpos[2..]`, `qvel`, and `cinert`, `cvel`, `qfrc_actuator` and
/// `cfrc_ext` without their always-zero parts (each `include_*_in_observation` argument drops
/// its part; `exclude_current_positions_from_observation` false adds `qpos[0..2]`). Action
/// (17): joint torques. Reward: the forward weight × the centre of mass's speed along x, plus
/// the healthy reward while healthy, minus the control cost and the contact cost (clipped to
/// `contact_cost_range`); unhealthy when the torso's z leaves `healthy_z_range` (open), which
/// terminates if `terminate_when_unhealthy`; truncated at the 1000th step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HumanoidV5Task {
    /// The model: a name in `.mujoco/` or a path of your own (`/`, `./` or `~/`).
    pub xml_file: String,
    /// `mj_step` calls per env step.
    pub frame_skip: usize,
    /// The free camera's fields for rendered frames.
    pub default_camera_config: CameraConfig,
    /// Weight of the centre of mass's speed along x.
    pub forward_reward_weight: f64,
    /// Weight of the squared action.
    pub ctrl_cost_weight: f64,
    /// Weight of the squared contact forces.
    pub contact_cost_weight: f64,
    /// The contact cost is clipped to this.
    pub contact_cost_range: (f64, f64),
    /// Reward of a healthy step.
    pub healthy_reward: f64,
    /// End the episode on the first unhealthy step.
    pub terminate_when_unhealthy: bool,
    /// Healthy torso heights (open).
    pub healthy_z_range: (f64, f64),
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

impl Default for HumanoidV5Task {
    fn default() -> Self {
        HumanoidV5Task {
            xml_file: Self::MODEL_FILE.into(),
            frame_skip: Self::FRAME_SKIP,
            default_camera_config: Self::CAMERA,
            forward_reward_weight: 1.25,
            ctrl_cost_weight: 0.1,
            contact_cost_weight: 5e-7,
            contact_cost_range: (f64::NEG_INFINITY, 10.0),
            healthy_reward: 5.0,
            terminate_when_unhealthy: true,
            healthy_z_range: (1.0, 2.0),
            reset_noise_scale: 1e-2,
            exclude_current_positions_from_observation: true,
            include_cinert_in_observation: true,
            include_cvel_in_observation: true,
            include_qfrc_actuator_in_observation: true,
            include_cfrc_ext_in_observation: true,
        }
    }
}

/// Humanoid-v5 as an [`Env`](super::Env).
pub type HumanoidV5 = MujocoEnv<HumanoidV5Task>;

/// The Humanoid-v5 model (`humanoid.xml`, or `xml_file`), shared by all copies.
pub type HumanoidV5Model = MujocoModel<HumanoidV5Task>;

/// `[tendon_length ++ tendon_velocity]` of the two tendons.
fn tendons(sim: &MujocoSim) -> [f64; 4] {
    let (length, velocity) = (sim.ten_length(), sim.ten_velocity());
    [length[0], length[1], velocity[0], velocity[1]]
}

impl HumanoidV5Task {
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

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_common_args(task.frame_skip, task.reset_noise_scale)?;
        check_weights(&[
            ("forward_reward_weight", task.forward_reward_weight),
            ("ctrl_cost_weight", task.ctrl_cost_weight),
            ("contact_cost_weight", task.contact_cost_weight),
            ("healthy_reward", task.healthy_reward),
        ])?;
        check_range("contact_cost_range", task.contact_cost_range)?;
        check_range("healthy_z_range", task.healthy_z_range)?;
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
        let progress = step_in_plane(sim, action, mass_center);
        let [x_velocity, y_velocity] = progress.velocity;
        let z = sim.qpos()[2];
        let (min_z, max_z) = self.healthy_z_range;
        let healthy = min_z < z && z < max_z;
        let forward_reward = self.forward_reward_weight * x_velocity;
        // Gymnasium's `is_healthy * healthy_reward` (-0.0 for a negative weight when unhealthy).
        let healthy_reward = f64::from(u8::from(healthy)) * self.healthy_reward;
        // Gymnasium squares `data.ctrl`, which holds the raw action.
        let ctrl_cost = self.ctrl_cost_weight * sum_of_squares(action);
        let contact_cost = clip_to(
            self.contact_cost_weight * sum_of_squares(sim.cfrc_ext()),
            self.contact_cost_range,
        );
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
        Transition { reward, terminated: !healthy && self.terminate_when_unhealthy, info }
    }

    fn info(&self, info: &Self::Info) -> Vec<(&'static str, f64)> {
        named(&INFO, info)
    }

    fn reset_info(&self, sim: &MujocoSim) -> Vec<(&'static str, f64)> {
        let [x, y, distance] = root_xy_info(sim);
        let [l0, l1, v0, v1] = tendons(sim);
        named(&INFO[..7], &[x, y, l0, l1, v0, v1, distance])
    }
}
