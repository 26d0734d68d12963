//! Ant-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/ant_v4.py`) with its
//! constructor arguments (by default without contact forces), on the
//! [MuJoCo core](super::mujoco), with Gymnasium's expression order in f64 (bit for bit against
//! its traces on the same MuJoCo build).

use mujoco_rs::prelude::MjModel;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XyProgress,
    check_body_count, check_noise_scale, check_range, check_weights, parse_kwargs, step_in_plane,
    sum_of_squares, uniform_normal_reset, v4_healthy_reward, xy_progress_info,
};

/// Healthy iff the state is finite and `HEALTHY_Z.0 <= z <= HEALTHY_Z.1` (closed bounds), by
/// default.
pub(super) const HEALTHY_Z: (f64, f64) = (0.2, 1.0);
/// The body whose frame Gymnasium tracks (`get_body_com("torso")`).
const TORSO: usize = 1;

/// The Ant-v4 task, a four-legged robot on a free joint rewarded for speed along x, with its
/// constructor arguments (Gymnasium's names and defaults).
///
/// Observation (27): `qpos[2..15]` (torso height and orientation, eight joint angles) ++ `qvel`,
/// not clipped (`qpos[0..2]` too when `exclude_current_positions_from_observation` is false;
/// with `use_contact_forces`, then `clip(cfrc_ext, contact_force_range)` of every body, the
/// world's included, and their cost). Action (8): motor commands; the control cost uses the raw
/// action. The progress is the torso frame's `xpos`, read as the last `mj_step` left the
/// kinematics (an RK4 stage, not the final qpos). Unhealthy when the state is not finite or the
/// torso's height leaves `healthy_z_range` (closed): then the episode terminates if
/// `terminate_when_unhealthy`; the healthy reward follows v4's rule (every step but the
/// unhealthy ones of an env that does not terminate). Truncated at the 1000th step. Info:
/// `reward_forward`, `reward_ctrl` (Gymnasium's v4 puts minus the contact cost there when
/// `use_contact_forces`), `reward_survive`, `x_position`, `y_position`, `distance_from_origin`,
/// `x_velocity`, `y_velocity`, `forward_reward`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AntTask {
    /// The model: a name in `.mujoco/` or a path of your own (`/`, `./` or `~/`).
    pub xml_file: String,
    /// Weight of the squared action.
    pub ctrl_cost_weight: f64,
    /// Observe the clipped contact forces and charge for them.
    pub use_contact_forces: bool,
    /// Weight of the squared clipped contact forces (with `use_contact_forces`).
    pub contact_cost_weight: f64,
    /// Reward of a step (see above for which).
    pub healthy_reward: f64,
    /// End the episode on the first unhealthy step.
    pub terminate_when_unhealthy: bool,
    /// Healthy torso heights (closed).
    pub healthy_z_range: (f64, f64),
    /// The contact forces are clipped to this.
    pub contact_force_range: (f64, f64),
    /// Reset noise: U(-scale, scale) on every qpos entry (the root quaternion's too, which is
    /// not normalised again), N(0, scale²) on every qvel entry.
    pub reset_noise_scale: f64,
    /// Leave `qpos[0..2]` (x, y) out of the observation.
    pub exclude_current_positions_from_observation: bool,
}

impl Default for AntTask {
    fn default() -> Self {
        AntTask {
            xml_file: Self::MODEL_FILE.into(),
            ctrl_cost_weight: 0.5,
            use_contact_forces: false,
            contact_cost_weight: 5e-4,
            healthy_reward: 1.0,
            terminate_when_unhealthy: true,
            healthy_z_range: HEALTHY_Z,
            contact_force_range: (-1.0, 1.0),
            reset_noise_scale: 0.1,
            exclude_current_positions_from_observation: true,
        }
    }
}

/// Ant-v4 as an [`Env`](super::Env).
pub type Ant = MujocoEnv<AntTask>;

/// The Ant-v4 model (`ant.xml`, or `xml_file`), shared by all copies.
pub type AntModel = MujocoModel<AntTask>;

/// The torso frame's position in the plane.
fn torso_xy(sim: &MujocoSim) -> [f64; 2] {
    let [x, y, _] = sim.body_xpos(TORSO);
    [x, y]
}

/// Ant's health test: a finite state with the torso's height in the closed range `healthy_z`
/// (Ant-v4's is [`HEALTHY_Z`] by default).
pub(super) fn is_healthy(qpos: &[f64], qvel: &[f64], healthy_z: (f64, f64)) -> bool {
    let z = qpos[2];
    qpos.iter().chain(qvel).all(|v| v.is_finite()) && healthy_z.0 <= z && z <= healthy_z.1
}

/// Gymnasium's `contact_forces`: `clip(cfrc_ext, range)`, flattened, world body included
/// (Ant-v4 and -v5).
pub(super) fn clipped_contact_forces(sim: &MujocoSim, (low, high): (f64, f64)) -> Vec<f64> {
    sim.cfrc_ext().iter().map(|f| f.clamp(low, high)).collect()
}

/// What an Ant-v4 step reports: its progress in the plane, control cost, healthy reward and,
/// with `use_contact_forces`, contact cost.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AntV4Info {
    progress: XyProgress,
    ctrl_cost: f64,
    healthy_reward: f64,
    contact_cost: Option<f64>,
}

impl MujocoTask for AntTask {
    const ID: &'static str = "Ant-v4";
    const MODEL_FILE: &'static str = "ant.xml";
    /// A free joint (7 qpos, 6 qvel) and 8 hinges; 8 motors.
    const SIZES: (usize, usize, usize) = (15, 14, 8);
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 27;
    const CAMERA: CameraConfig = CameraConfig { distance: Some(4.0), ..CameraConfig::NONE };
    const BODIES: &'static [(&'static str, usize)] = &[("torso", TORSO)];

    type Info = AntV4Info;

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_noise_scale(task.reset_noise_scale)?;
        check_weights(&[
            ("ctrl_cost_weight", task.ctrl_cost_weight),
            ("contact_cost_weight", task.contact_cost_weight),
            ("healthy_reward", task.healthy_reward),
        ])?;
        check_range("healthy_z_range", task.healthy_z_range)?;
        check_range("contact_force_range", task.contact_force_range)?;
        Ok(task)
    }

    fn model_file(&self) -> &str {
        &self.xml_file
    }

    fn check_model(&self, model: &MjModel) -> Result<(), String> {
        match self.use_contact_forces {
            true => check_body_count(model, Self::ID, 14),
            false => Ok(()),
        }
    }

    fn obs_dim(&self) -> usize {
        // 14 bodies' 6 contact-force entries each, the world's included.
        Self::OBS_DIM
            + 2 * usize::from(!self.exclude_current_positions_from_observation)
            + 84 * usize::from(self.use_contact_forces)
    }

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_normal_reset(sim, rng, self.reset_noise_scale)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        let skip = 2 * usize::from(self.exclude_current_positions_from_observation);
        let mut obs = [&sim.qpos()[skip..], sim.qvel()].concat();
        if self.use_contact_forces {
            obs.extend(clipped_contact_forces(sim, self.contact_force_range));
        }
        obs
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let progress = step_in_plane(sim, action, torso_xy);
        let forward_reward = progress.velocity[0];
        let healthy = is_healthy(sim.qpos(), sim.qvel(), self.healthy_z_range);
        let healthy_reward =
            v4_healthy_reward(healthy, self.terminate_when_unhealthy, self.healthy_reward);
        let rewards = forward_reward + healthy_reward;
        let ctrl_cost = self.ctrl_cost_weight * sum_of_squares(action);
        let contact_cost = self.use_contact_forces.then(|| {
            let forces = clipped_contact_forces(sim, self.contact_force_range);
            self.contact_cost_weight * sum_of_squares(&forces)
        });
        let costs = match contact_cost {
            Some(contact_cost) => ctrl_cost + contact_cost,
            None => ctrl_cost,
        };
        let terminated = !healthy && self.terminate_when_unhealthy;
        let info = AntV4Info { progress, ctrl_cost, healthy_reward, contact_cost };
        Transition { reward: rewards - costs, terminated, info }
    }

    fn info(&self, info: &Self::Info) -> Vec<(&'static str, f64)> {
        let forward_reward = info.progress.velocity[0];
        // Gymnasium 1.1.1's Ant-v4 overwrites `reward_ctrl` with the contact cost.
        let reward_ctrl = -info.contact_cost.unwrap_or(info.ctrl_cost);
        let mut named = vec![
            ("reward_forward", forward_reward),
            ("reward_ctrl", reward_ctrl),
            ("reward_survive", info.healthy_reward),
        ];
        named.extend(xy_progress_info(&info.progress));
        named.push(("forward_reward", forward_reward));
        named
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn health_bounds_are_inclusive_and_need_a_finite_state() {
        let qpos = [0.0, 0.0, 0.75, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let qvel = [0.0; 14];
        let with = |i: usize, v: f64| {
            let mut state = [&qpos[..], &qvel[..]].concat();
            state[i] = v;
            is_healthy(&state[..15], &state[15..], HEALTHY_Z)
        };
        assert!(with(2, 0.75));
        assert!(with(2, 0.2) && with(2, 1.0), "z = 0.2 and z = 1.0 are healthy");
        assert!(!with(2, 0.19999) && !with(2, 1.00001));
        assert!(with(0, 1e9) && with(20, -1e9), "no bound on other entries");
        assert!(!with(0, f64::NAN) && !with(28, f64::INFINITY), "a non-finite entry");
    }
}
