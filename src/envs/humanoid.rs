//! Humanoid-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/humanoid_v4.py`), on the
//! [MuJoCo core](super::mujoco), with Gymnasium's expression order in f64 (bit for bit against
//! its traces on the same MuJoCo build).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XyProgress,
    check_noise_scale, check_range, check_weights, obs_state_and_body_dynamics, pairwise_sum,
    parse_kwargs, step_in_plane, sum_of_squares, uniform_reset, v4_healthy_reward,
    xy_progress_info,
};

/// The Humanoid-v4 task, a 3-D humanoid on a free joint rewarded for its centre of mass's
/// speed along x, with its constructor arguments (Gymnasium's names and defaults).
///
/// Observation (376): `qpos[2..]` (22; all 24 when `exclude_current_positions_from_observation`
/// is false) ++ `qvel` (23) ++ `cinert` (14 × 10) ++ `cvel` (14 × 6) ++ `qfrc_actuator` (23)
/// ++ `cfrc_ext` (14 × 6), as the last `mj_step` and `mj_rnePostConstraint` left them
/// (`cfrc_ext` is zero after a reset). Action (17): motor commands within ±0.4; the control
/// cost uses the raw action. v4 has no contact cost. Unhealthy when the torso's height leaves
/// `healthy_z_range` (open): then the episode terminates if `terminate_when_unhealthy`; the
/// healthy reward follows v4's rule (every step but the unhealthy ones of an env that does not
/// terminate). Truncated at the 1000th step. Info: `reward_linvel`, `reward_quadctrl`,
/// `reward_alive`, `x_position`, `y_position`, `distance_from_origin`, `x_velocity`,
/// `y_velocity`, `forward_reward`, of the centre of mass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HumanoidTask {
    /// Weight of the centre of mass's speed along x.
    pub forward_reward_weight: f64,
    /// Weight of the squared action.
    pub ctrl_cost_weight: f64,
    /// Reward of a step (see above for which).
    pub healthy_reward: f64,
    /// End the episode on the first unhealthy step.
    pub terminate_when_unhealthy: bool,
    /// Healthy torso heights (open).
    pub healthy_z_range: (f64, f64),
    /// Reset noise: U(-scale, scale) on every qpos and qvel entry.
    pub reset_noise_scale: f64,
    /// Leave `qpos[0..2]` (x, y) out of the observation.
    pub exclude_current_positions_from_observation: bool,
}

impl Default for HumanoidTask {
    fn default() -> Self {
        HumanoidTask {
            forward_reward_weight: 1.25,
            ctrl_cost_weight: 0.1,
            healthy_reward: 5.0,
            terminate_when_unhealthy: true,
            healthy_z_range: (1.0, 2.0),
            reset_noise_scale: 1e-2,
            exclude_current_positions_from_observation: true,
        }
    }
}

/// Humanoid-v4 as an [`Env`](super::Env).
pub type Humanoid = MujocoEnv<HumanoidTask>;

/// The Humanoid-v4 model (`humanoid.xml`), shared by all copies.
pub type HumanoidModel = MujocoModel<HumanoidTask>;

/// The centre of mass in the plane, Gymnasium's `mass_center`: `Σ mass_i xipos_i` (bodies in
/// order, the world's included) over `np.sum(mass)` (pairwise).
pub(super) fn mass_center(sim: &MujocoSim) -> [f64; 2] {
    let masses = sim.model().body_mass();
    let weighted = masses.iter().zip(sim.xipos()).map(|(m, p)| [m * p[0], m * p[1]]);
    let [x, y] = weighted.reduce(|s, w| [s[0] + w[0], s[1] + w[1]]).expect("the world body");
    let total = pairwise_sum(masses);
    [x / total, y / total]
}

impl MujocoTask for HumanoidTask {
    const ID: &'static str = "Humanoid-v4";
    const MODEL_FILE: &'static str = "humanoid.xml";
    /// A free joint (7 qpos, 6 qvel) and 17 hinges; 17 motors.
    const SIZES: (usize, usize, usize) = (24, 23, 17);
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 376;
    const CAMERA: CameraConfig = CameraConfig {
        trackbodyid: Some(1),
        distance: Some(4.0),
        lookat: Some([0.0, 0.0, 2.0]),
        elevation: Some(-20.0),
        azimuth: None,
    };

    /// The step's progress in the plane, its control cost and healthy reward.
    type Info = (XyProgress, f64, f64);

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_noise_scale(task.reset_noise_scale)?;
        check_weights(&[
            ("forward_reward_weight", task.forward_reward_weight),
            ("ctrl_cost_weight", task.ctrl_cost_weight),
            ("healthy_reward", task.healthy_reward),
        ])?;
        check_range("healthy_z_range", task.healthy_z_range)?;
        Ok(task)
    }

    fn obs_dim(&self) -> usize {
        Self::OBS_DIM + 2 * usize::from(!self.exclude_current_positions_from_observation)
    }

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, self.reset_noise_scale)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        let skip = 2 * usize::from(self.exclude_current_positions_from_observation);
        obs_state_and_body_dynamics(sim, skip)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let progress = step_in_plane(sim, action, mass_center);
        // Gymnasium takes the cost of `data.ctrl`, which holds the raw action.
        let ctrl_cost = self.ctrl_cost_weight * sum_of_squares(action);
        let forward_reward = self.forward_reward_weight * progress.velocity[0];
        let (low, high) = self.healthy_z_range;
        let z = sim.qpos()[2];
        let healthy = low < z && z < high;
        let healthy_reward =
            v4_healthy_reward(healthy, self.terminate_when_unhealthy, self.healthy_reward);
        let reward = (forward_reward + healthy_reward) - ctrl_cost;
        let terminated = !healthy && self.terminate_when_unhealthy;
        Transition { reward, terminated, info: (progress, ctrl_cost, healthy_reward) }
    }

    fn info(&self, (progress, ctrl_cost, healthy_reward): &Self::Info) -> Vec<(&'static str, f64)> {
        let forward_reward = self.forward_reward_weight * progress.velocity[0];
        let mut info = vec![
            ("reward_linvel", forward_reward),
            ("reward_quadctrl", -ctrl_cost),
            ("reward_alive", *healthy_reward),
        ];
        info.extend(xy_progress_info(progress));
        info.push(("forward_reward", forward_reward));
        info
    }
}
