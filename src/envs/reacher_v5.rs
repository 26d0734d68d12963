//! Reacher-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/reacher_v5.py`), on the
//! [MuJoCo core](super::mujoco), at its default constructor arguments.
//!
//! What changed from [Reacher-v4](super::Reacher) (the version history in `reacher_v5.py`):
//! the reward is computed after the step's simulation (v4: before), and the observation drops
//! the fingertip-to-target z, which is always 0, so it has 10 entries.

use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, norm, sum_of_squares,
};
use super::reacher::{ReacherTask, fingertip_to_target};

/// `reward_dist_weight` and `reward_control_weight`.
const REWARD_DIST_WEIGHT: f64 = 1.0;
const REWARD_CONTROL_WEIGHT: f64 = 1.0;

/// The Reacher-v5 task: a two-joint planar arm that moves its fingertip to a random goal.
///
/// Observation (10): `cos` and `sin` of the two joint angles, the goal's `qpos[2..4]`, the
/// joints' `qvel[0..2]`, and fingertip minus target in the plane. Action (2): joint torques.
/// Reward, after the step: `-|fingertip - target| - |action|²`. Never terminates; truncated at
/// the 50th step. Info: `reward_dist`, `reward_ctrl`.
#[derive(Debug, Clone, Copy, Default)]
pub struct ReacherV5Task;

/// Reacher-v5 as an [`Env`](super::Env).
pub type ReacherV5 = MujocoEnv<ReacherV5Task>;

/// The Reacher-v5 model (`reacher.xml`), shared by all copies.
pub type ReacherV5Model = MujocoModel<ReacherV5Task>;

impl MujocoTask for ReacherV5Task {
    const ID: &'static str = "Reacher-v5";
    const MODEL_FILE: &'static str = "reacher.xml";
    const SIZES: (usize, usize, usize) = ReacherTask::SIZES;
    const FRAME_SKIP: usize = 2;
    const MAX_EPISODE_STEPS: usize = 50;
    const OBS_DIM: usize = 10;
    const CAMERA: CameraConfig = ReacherTask::CAMERA;
    const BODIES: &'static [(&'static str, usize)] = ReacherTask::BODIES;

    /// `(reward_dist, reward_ctrl)`.
    type Info = (f64, f64);

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        ReacherTask.initial_state(sim, rng)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        let mut obs = ReacherTask.observe(sim);
        obs.pop();
        obs
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        sim.do_simulation(action);
        let reward_dist = -norm(&fingertip_to_target(sim)) * REWARD_DIST_WEIGHT;
        let reward_ctrl = -sum_of_squares(action) * REWARD_CONTROL_WEIGHT;
        let reward = reward_dist + reward_ctrl;
        Transition { reward, terminated: false, info: (reward_dist, reward_ctrl) }
    }

    fn info(&self, &(reward_dist, reward_ctrl): &Self::Info) -> Vec<(&'static str, f64)> {
        vec![("reward_dist", reward_dist), ("reward_ctrl", reward_ctrl)]
    }
}
