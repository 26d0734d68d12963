//! Ant-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/ant_v4.py`) with its default
//! kwargs (no contact forces), on the [MuJoCo core](super::mujoco), with Gymnasium's expression
//! order in f64 (bit for bit against its traces on the same MuJoCo build).

use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XyProgress,
    normal_noise, obs_state_from, step_in_plane, sum_of_squares, uniform_noise, xy_progress_info,
};

const CTRL_COST_WEIGHT: f64 = 0.5;
const HEALTHY_REWARD: f64 = 1.0;
/// Healthy iff the state is finite and `HEALTHY_Z.0 <= z <= HEALTHY_Z.1` (closed bounds).
pub(super) const HEALTHY_Z: (f64, f64) = (0.2, 1.0);
/// Reset noise: U(-scale, scale) on every qpos entry (the root quaternion's too, which is not
/// normalised again), N(0, scale²) on every qvel entry.
const RESET_NOISE_SCALE: f64 = 0.1;
/// The body whose frame Gymnasium tracks (`get_body_com("torso")`).
const TORSO: usize = 1;

/// The Ant-v4 task: a four-legged robot on a free joint, rewarded for speed along x.
///
/// Observation (27): `qpos[2..15]` (torso height and orientation, eight joint angles) ++ `qvel`,
/// not clipped. Action (8): motor commands; the control cost uses the raw action. The progress
/// is the torso frame's `xpos`, read as the last `mj_step` left the kinematics (an RK4 stage,
/// not the final qpos). The episode terminates when the state is not finite or the torso's
/// height leaves `[0.2, 1.0]`, and is truncated at the 1000th step. Info: `reward_forward`,
/// `reward_ctrl`, `reward_survive`, `x_position`, `y_position`, `distance_from_origin`,
/// `x_velocity`, `y_velocity`, `forward_reward`.
#[derive(Debug, Clone, Copy, Default)]
pub struct AntTask;

/// Ant-v4 as an [`Env`](super::Env).
pub type Ant = MujocoEnv<AntTask>;

/// The Ant-v4 model (`ant.xml`), shared by all copies.
pub type AntModel = MujocoModel<AntTask>;

/// The torso frame's position in the plane.
fn torso_xy(sim: &MujocoSim) -> [f64; 2] {
    let [x, y, _] = sim.body_xpos(TORSO);
    [x, y]
}

/// Ant's health test: a finite state with the torso's height in the closed range `healthy_z`
/// (Ant-v4's is [`HEALTHY_Z`]).
pub(super) fn is_healthy(qpos: &[f64], qvel: &[f64], healthy_z: (f64, f64)) -> bool {
    let z = qpos[2];
    qpos.iter().chain(qvel).all(|v| v.is_finite()) && healthy_z.0 <= z && z <= healthy_z.1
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

    /// The step's progress in the plane and its control cost.
    type Info = (XyProgress, f64);

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        let qpos = uniform_noise(rng, sim.init_qpos(), RESET_NOISE_SCALE);
        let qvel = normal_noise(rng, sim.init_qvel(), RESET_NOISE_SCALE);
        (qpos, qvel)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_from(sim, 2)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let progress = step_in_plane(sim, action, torso_xy);
        let forward_reward = progress.velocity[0];
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        // Gymnasium's `float(is_healthy or terminate_when_unhealthy)`: paid on every step.
        let reward = (forward_reward + HEALTHY_REWARD) - ctrl_cost;
        let terminated = !is_healthy(sim.qpos(), sim.qvel(), HEALTHY_Z);
        Transition { reward, terminated, info: (progress, ctrl_cost) }
    }

    fn info(&self, (progress, ctrl_cost): &Self::Info) -> Vec<(&'static str, f64)> {
        let forward_reward = progress.velocity[0];
        let mut info = vec![
            ("reward_forward", forward_reward),
            ("reward_ctrl", -ctrl_cost),
            ("reward_survive", HEALTHY_REWARD),
        ];
        info.extend(xy_progress_info(progress));
        info.push(("forward_reward", forward_reward));
        info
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
