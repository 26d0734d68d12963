//! Hopper-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/hopper_v4.py`), on the
//! [MuJoCo core](super::mujoco), with Gymnasium's expression order in f64 (bit for bit against
//! its traces on the same MuJoCo build).

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XProgress, obs_walker,
    parse_kwargs, step_along_x, sum_of_squares, uniform_reset, v4_healthy_reward, x_progress_info,
};
use super::walker2d::check_v4_walker_args;

/// Observed velocities are clipped to ±this.
const OBS_VELOCITY_CLIP: f64 = 10.0;

/// The Hopper-v4 task, a planar one-legged hopper rewarded for forward speed, with its
/// constructor arguments (Gymnasium's names and defaults).
///
/// Observation (11): `qpos[1..6]` (torso height and angle, three joint angles) ++
/// `clip(qvel, ±10)` (12 with `qpos[0]` when `exclude_current_positions_from_observation` is
/// false). Action (3): motor commands; the control cost uses the raw action. Unhealthy when a
/// state entry (x and z excluded) leaves `healthy_state_range`, or the torso's z or angle its
/// range (all open); then the episode terminates if `terminate_when_unhealthy`, and the healthy
/// reward is paid on every step but the unhealthy ones of an env that does not terminate (v4's
/// rule); truncated at the 1000th step. Info: `x_position`, `x_velocity`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HopperTask {
    /// Weight of the forward speed.
    pub forward_reward_weight: f64,
    /// Weight of the squared action.
    pub ctrl_cost_weight: f64,
    /// Reward of a step (see above for which).
    pub healthy_reward: f64,
    /// End the episode on the first unhealthy step.
    pub terminate_when_unhealthy: bool,
    /// Healthy values of `(qpos ++ qvel)[2..]` (open).
    pub healthy_state_range: (f64, f64),
    /// Healthy torso heights (open).
    pub healthy_z_range: (f64, f64),
    /// Healthy torso angles (open).
    pub healthy_angle_range: (f64, f64),
    /// Reset noise: U(-scale, scale) on every qpos and qvel entry.
    pub reset_noise_scale: f64,
    /// Leave `qpos[0]` (x) out of the observation.
    pub exclude_current_positions_from_observation: bool,
}

impl Default for HopperTask {
    fn default() -> Self {
        HopperTask {
            forward_reward_weight: 1.0,
            ctrl_cost_weight: 1e-3,
            healthy_reward: 1.0,
            terminate_when_unhealthy: true,
            healthy_state_range: (-100.0, 100.0),
            healthy_z_range: (0.7, f64::INFINITY),
            healthy_angle_range: (-0.2, 0.2),
            reset_noise_scale: 5e-3,
            exclude_current_positions_from_observation: true,
        }
    }
}

/// Hopper-v4 as an [`Env`](super::Env).
pub type Hopper = MujocoEnv<HopperTask>;

/// The Hopper-v4 model (`hopper.xml`), shared by all copies.
pub type HopperModel = MujocoModel<HopperTask>;

/// The hopper's health test (strict bounds everywhere): every entry of `(qpos ++ qvel)[2..]`
/// inside `state`, the torso's z and angle inside theirs (Hopper-v4 and -v5).
pub(super) fn hopper_is_healthy(
    qpos: &[f64],
    qvel: &[f64],
    state: (f64, f64),
    z: (f64, f64),
    angle: (f64, f64),
) -> bool {
    let inside = |(low, high): (f64, f64), v: f64| low < v && v < high;
    qpos[2..].iter().chain(qvel).all(|&v| inside(state, v))
        && inside(z, qpos[1])
        && inside(angle, qpos[2])
}

impl HopperTask {
    fn is_healthy(&self, qpos: &[f64], qvel: &[f64]) -> bool {
        let (state, z, angle) =
            (self.healthy_state_range, self.healthy_z_range, self.healthy_angle_range);
        hopper_is_healthy(qpos, qvel, state, z, angle)
    }
}

impl MujocoTask for HopperTask {
    const ID: &'static str = "Hopper-v4";
    const MODEL_FILE: &'static str = "hopper.xml";
    /// rootx, rootz, rooty and 3 hinges; 3 motors.
    const SIZES: (usize, usize, usize) = (6, 6, 3);
    const FRAME_SKIP: usize = 4;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 11;
    const CAMERA: CameraConfig = CameraConfig {
        trackbodyid: Some(2),
        distance: Some(3.0),
        lookat: Some([0.0, 0.0, 1.15]),
        elevation: Some(-20.0),
        azimuth: None,
    };

    type Info = XProgress;

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_v4_walker_args(
            [
                ("forward_reward_weight", task.forward_reward_weight),
                ("ctrl_cost_weight", task.ctrl_cost_weight),
                ("healthy_reward", task.healthy_reward),
            ],
            task.reset_noise_scale,
            &[
                ("healthy_state_range", task.healthy_state_range),
                ("healthy_z_range", task.healthy_z_range),
                ("healthy_angle_range", task.healthy_angle_range),
            ],
        )?;
        Ok(task)
    }

    fn obs_dim(&self) -> usize {
        Self::OBS_DIM + usize::from(!self.exclude_current_positions_from_observation)
    }

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, self.reset_noise_scale)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        let skip = usize::from(self.exclude_current_positions_from_observation);
        obs_walker(sim, OBS_VELOCITY_CLIP, skip)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let (x_position, x_velocity) = step_along_x(sim, action);
        let ctrl_cost = self.ctrl_cost_weight * sum_of_squares(action);
        let forward_reward = self.forward_reward_weight * x_velocity;
        let healthy = self.is_healthy(sim.qpos(), sim.qvel());
        let healthy_reward =
            v4_healthy_reward(healthy, self.terminate_when_unhealthy, self.healthy_reward);
        let reward = (forward_reward + healthy_reward) - ctrl_cost;
        let terminated = !healthy && self.terminate_when_unhealthy;
        Transition { reward, terminated, info: (x_position, x_velocity) }
    }

    fn info(&self, info: &Self::Info) -> Vec<(&'static str, f64)> {
        x_progress_info(info)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn health_bounds_are_strict() {
        let qpos = [0.0, 1.25, 0.0, 0.0, 0.0, 0.0];
        let qvel = [0.0; 6];
        let task = HopperTask::default();
        assert!(task.is_healthy(&qpos, &qvel));
        let with = |i: usize, v: f64| {
            let mut state = [qpos, qvel].concat();
            state[i] = v;
            task.is_healthy(&state[..6], &state[6..])
        };
        assert!(!with(1, 0.7), "z = 0.7 is not above 0.7");
        assert!(with(1, 0.700001));
        assert!(!with(2, 0.2) && !with(2, -0.2), "angle at ±0.2");
        assert!(!with(5, 100.0) && !with(11, -100.0), "a joint or a velocity at ±100");
        assert!(with(0, 1e6) && with(1, 1e6), "x and z are not held to ±100");
        assert!(!with(6, 100.0), "the x velocity is");
        assert!(!with(1, f64::INFINITY), "z < inf");
    }
}
