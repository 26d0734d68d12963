//! Ant-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/ant_v5.py`), on the
//! [MuJoCo core](super::mujoco), with its constructor arguments.
//!
//! What changed from [Ant-v4](super::Ant) (the version history in `ant_v5.py`): the
//! observation includes the contact forces (`clip(cfrc_ext, ±1)` of every body but the world),
//! so it has 105 entries, and they are charged for (`contact_cost_weight` 5e-4); the healthy
//! reward is not paid on the terminating step; the info's `x_position` and `y_position` are the
//! root's `qpos[0..2]` (v4: the torso's `xpos`) and its reward terms are renamed.

use mujoco_rs::prelude::{MjModel, MjtObjBase};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::ant::{AntTask, HEALTHY_Z, clipped_contact_forces, is_healthy};
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, check_body_count,
    check_common_args, check_range, check_weights, mujoco_env_args, named, parse_kwargs,
    root_xy_info, root_xy_reset_info, step_in_plane, sum_of_squares, uniform_normal_reset,
};

/// Bodies of Ant's model, the world included: the observed contact forces are theirs.
const NBODY: usize = 14;

/// The info's names, in Gymnasium's order.
const INFO: [&str; 9] = [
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

/// A body of the model, as Gymnasium's `data.body(...)` takes it: its index or its name.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(untagged)]
pub enum BodyRef {
    /// The body's index in the model (0 is the world).
    Index(usize),
    /// The body's name in the model.
    Name(String),
}

impl<'de> Deserialize<'de> for BodyRef {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct BodyRefVisitor;
        impl serde::de::Visitor<'_> for BodyRefVisitor {
            type Value = BodyRef;

            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a body's index (an integer >= 0) or its name (a string)")
            }

            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<BodyRef, E> {
                usize::try_from(v).map(BodyRef::Index).map_err(E::custom)
            }

            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<BodyRef, E> {
                let index = usize::try_from(v);
                index
                    .map(BodyRef::Index)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Signed(v), &self))
            }

            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<BodyRef, E> {
                Ok(BodyRef::Name(v.to_owned()))
            }
        }
        d.deserialize_any(BodyRefVisitor)
    }
}

/// The Ant-v5 task, a four-legged robot rewarded for speed along x, with its constructor
/// arguments (Gymnasium's names and defaults).
///
/// Observation (105): `qpos[2..15]` ++ `qvel` ++ `clip(cfrc_ext, contact_force_range)` of
/// bodies 1-13 (`qpos[0..2]` too when `exclude_current_positions_from_observation` is false;
/// no contact forces when `include_cfrc_ext_in_observation` is false). Action (8): hip and
/// ankle torques. Reward: forward speed of `main_body` plus the healthy reward while healthy,
/// minus the control and contact costs; unhealthy when the state is not finite or the torso's
/// z leaves `healthy_z_range` (closed), which terminates if `terminate_when_unhealthy`;
/// truncated at the 1000th step. Info: `x_position`, `y_position`, `distance_from_origin`,
/// `x_velocity`, `y_velocity`, `reward_forward`, `reward_ctrl`, `reward_contact`,
/// `reward_survive`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AntV5Task {
    /// The model: a name in `.mujoco/` or a path of your own (`/`, `./` or `~/`).
    pub xml_file: String,
    /// `mj_step` calls per env step.
    pub frame_skip: usize,
    /// The free camera's fields for rendered frames.
    pub default_camera_config: CameraConfig,
    /// Weight of the forward speed.
    pub forward_reward_weight: f64,
    /// Weight of the squared action.
    pub ctrl_cost_weight: f64,
    /// Weight of the squared clipped contact forces.
    pub contact_cost_weight: f64,
    /// Reward of a healthy step.
    pub healthy_reward: f64,
    /// The body whose planar speed is rewarded.
    pub main_body: BodyRef,
    /// End the episode on the first unhealthy step.
    pub terminate_when_unhealthy: bool,
    /// Healthy torso heights (closed).
    pub healthy_z_range: (f64, f64),
    /// The contact forces are clipped to this, in the observation and the cost.
    pub contact_force_range: (f64, f64),
    /// Reset noise: U(-scale, scale) on every qpos entry, N(0, scale²) on every qvel entry.
    pub reset_noise_scale: f64,
    /// Leave `qpos[0..2]` (x, y) out of the observation.
    pub exclude_current_positions_from_observation: bool,
    /// Observe the clipped contact forces.
    pub include_cfrc_ext_in_observation: bool,
}

impl Default for AntV5Task {
    fn default() -> Self {
        AntV5Task {
            xml_file: Self::MODEL_FILE.into(),
            frame_skip: Self::FRAME_SKIP,
            default_camera_config: Self::CAMERA,
            forward_reward_weight: 1.0,
            ctrl_cost_weight: 0.5,
            contact_cost_weight: 5e-4,
            healthy_reward: 1.0,
            main_body: BodyRef::Index(1),
            terminate_when_unhealthy: true,
            healthy_z_range: HEALTHY_Z,
            contact_force_range: (-1.0, 1.0),
            reset_noise_scale: 0.1,
            exclude_current_positions_from_observation: true,
            include_cfrc_ext_in_observation: true,
        }
    }
}

/// Ant-v5 as an [`Env`](super::Env).
pub type AntV5 = MujocoEnv<AntV5Task>;

/// The Ant-v5 model (`ant.xml`, or `xml_file`), shared by all copies.
pub type AntV5Model = MujocoModel<AntV5Task>;

impl AntV5Task {
    /// The index of `main_body` in `model`, if it has it.
    fn main_body_index(&self, model: &MjModel) -> Option<usize> {
        match &self.main_body {
            &BodyRef::Index(i) => (i < model.ffi().nbody as usize).then_some(i),
            BodyRef::Name(name) => model.name_to_id(MjtObjBase::mjOBJ_BODY, name),
        }
    }
}

impl MujocoTask for AntV5Task {
    const ID: &'static str = "Ant-v5";
    const MODEL_FILE: &'static str = "ant.xml";
    const SIZES: (usize, usize, usize) = AntTask::SIZES;
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 105;
    const CAMERA: CameraConfig = AntTask::CAMERA;

    /// The info's values in order (`INFO` names them).
    type Info = [f64; 9];

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_common_args(task.frame_skip, task.reset_noise_scale)?;
        check_weights(&[
            ("forward_reward_weight", task.forward_reward_weight),
            ("ctrl_cost_weight", task.ctrl_cost_weight),
            ("contact_cost_weight", task.contact_cost_weight),
            ("healthy_reward", task.healthy_reward),
        ])?;
        check_range("healthy_z_range", task.healthy_z_range)?;
        check_range("contact_force_range", task.contact_force_range)?;
        Ok(task)
    }

    mujoco_env_args!();

    fn obs_dim(&self) -> usize {
        let (nq, nv, _) = Self::SIZES;
        nq - 2 * usize::from(self.exclude_current_positions_from_observation)
            + nv
            + 6 * (NBODY - 1) * usize::from(self.include_cfrc_ext_in_observation)
    }

    fn check_model(&self, model: &MjModel) -> Result<(), String> {
        if self.main_body_index(model).is_none() {
            let body = match &self.main_body {
                BodyRef::Index(i) => i.to_string(),
                BodyRef::Name(name) => format!("{name:?}"),
            };
            return Err(format!("`main_body` = {body}: the model has no such body"));
        }
        match self.include_cfrc_ext_in_observation {
            true => check_body_count(model, Self::ID, NBODY),
            false => Ok(()),
        }
    }

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_normal_reset(sim, rng, self.reset_noise_scale)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        let skip = 2 * usize::from(self.exclude_current_positions_from_observation);
        let mut obs = [&sim.qpos()[skip..], sim.qvel()].concat();
        if self.include_cfrc_ext_in_observation {
            // Without the world body's row (the first 6): its raw forces are always 0.
            obs.extend_from_slice(&clipped_contact_forces(sim, self.contact_force_range)[6..]);
        }
        obs
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let body = self.main_body_index(sim.model()).expect("checked when the model was loaded");
        let progress = step_in_plane(sim, action, |sim| {
            let [x, y, _] = sim.body_xpos(body);
            [x, y]
        });
        let [x_velocity, y_velocity] = progress.velocity;
        let healthy = is_healthy(sim.qpos(), sim.qvel(), self.healthy_z_range);
        let forward_reward = x_velocity * self.forward_reward_weight;
        // Gymnasium's `is_healthy * healthy_reward` (-0.0 for a negative weight when unhealthy).
        let healthy_reward = f64::from(u8::from(healthy)) * self.healthy_reward;
        let ctrl_cost = self.ctrl_cost_weight * sum_of_squares(action);
        let contact_cost = self.contact_cost_weight
            * sum_of_squares(&clipped_contact_forces(sim, self.contact_force_range));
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
        Transition { reward, terminated: !healthy && self.terminate_when_unhealthy, info }
    }

    fn info(&self, info: &Self::Info) -> Vec<(&'static str, f64)> {
        named(&INFO, info)
    }

    fn reset_info(&self, sim: &MujocoSim) -> Vec<(&'static str, f64)> {
        root_xy_reset_info(sim)
    }
}
