//! Reacher-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/reacher_v4.py`), on the
//! [MuJoCo core](super::mujoco), with Gymnasium's expression order in f64 (bit for bit against
//! its traces on the same MuJoCo build).

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, norm, sum_of_squares,
    uniform_noise,
};

/// Reset noise of the arm's two joint angles: U(-scale, scale)...
const ARM_NOISE_SCALE: f64 = 0.1;
/// ...and of its two joint velocities.
const ARM_VELOCITY_NOISE_SCALE: f64 = 0.005;
/// The goal is drawn uniformly from the open disc of this radius around the arm's base
/// (rejection sampling from the square of half side this).
const GOAL_RADIUS: f64 = 0.2;
/// Bodies Gymnasium reads by name (`get_body_com`).
const FINGERTIP: usize = 3;
const TARGET: usize = 4;

/// The Reacher-v4 task: a two-joint planar arm that moves its fingertip to a random goal.
///
/// The goal is the position of the `target` body, set through the last two qpos entries (two
/// slide joints) at reset, and held there with zero velocity. Observation (11): `cos` and
/// `sin` of the two joint angles, the goal's `qpos[2..4]`, the joints' `qvel[0..2]`, and
/// fingertip minus target (3-D). Action (2): joint torques. The reward, computed *before* the
/// step's simulation from the kinematics as they were, is `-|fingertip - target| - |action|²`
/// (raw action). The episode never terminates; it is truncated at the 50th step. Info:
/// `reward_dist`, `reward_ctrl`.
#[derive(Debug, Clone, Copy, Default)]
pub struct ReacherTask;

/// Reacher-v4 as an [`Env`](super::Env).
pub type Reacher = MujocoEnv<ReacherTask>;

/// The Reacher-v4 model (`reacher.xml`), shared by all copies.
pub type ReacherModel = MujocoModel<ReacherTask>;

/// `xpos[fingertip] - xpos[target]`, as the kinematics are.
pub(super) fn fingertip_to_target(sim: &MujocoSim) -> [f64; 3] {
    let (tip, target) = (sim.body_xpos(FINGERTIP), sim.body_xpos(TARGET));
    [tip[0] - target[0], tip[1] - target[1], tip[2] - target[2]]
}

impl MujocoTask for ReacherTask {
    const ID: &'static str = "Reacher-v4";
    const MODEL_FILE: &'static str = "reacher.xml";
    /// 2 arm hinges and the target's 2 sliders; 2 motors.
    const SIZES: (usize, usize, usize) = (4, 4, 2);
    const FRAME_SKIP: usize = 2;
    const MAX_EPISODE_STEPS: usize = 50;
    const OBS_DIM: usize = 11;
    const CAMERA: CameraConfig = CameraConfig { trackbodyid: Some(0), ..CameraConfig::NONE };
    const BODIES: &'static [(&'static str, usize)] =
        &[("fingertip", FINGERTIP), ("target", TARGET)];

    /// `(reward_dist, reward_ctrl)`.
    type Info = (f64, f64);

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        let mut qpos = uniform_noise(rng, sim.init_qpos(), ARM_NOISE_SCALE);
        let goal = loop {
            let goal = [0, 1].map(|_| rng.random_range(-GOAL_RADIUS..GOAL_RADIUS));
            if norm(&goal) < GOAL_RADIUS {
                break goal;
            }
        };
        qpos[2..].copy_from_slice(&goal);
        let mut qvel = uniform_noise(rng, sim.init_qvel(), ARM_VELOCITY_NOISE_SCALE);
        qvel[2..].fill(0.0);
        (qpos, qvel)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        let (qpos, qvel) = (sim.qpos(), sim.qvel());
        let mut obs = Vec::with_capacity(Self::OBS_DIM);
        obs.extend(qpos[..2].iter().map(|a| a.cos()));
        obs.extend(qpos[..2].iter().map(|a| a.sin()));
        obs.extend_from_slice(&qpos[2..]);
        obs.extend_from_slice(&qvel[..2]);
        obs.extend(fingertip_to_target(sim));
        obs
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let reward_dist = -norm(&fingertip_to_target(sim));
        let reward_ctrl = -sum_of_squares(action);
        let reward = reward_dist + reward_ctrl;
        sim.do_simulation(action);
        Transition { reward, terminated: false, info: (reward_dist, reward_ctrl) }
    }

    fn info(&self, &(reward_dist, reward_ctrl): &Self::Info) -> Vec<(&'static str, f64)> {
        vec![("reward_dist", reward_dist), ("reward_ctrl", reward_ctrl)]
    }
}
