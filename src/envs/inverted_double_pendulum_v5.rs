//! InvertedDoublePendulum-v5, as Gymnasium 1.1.1 defines it
//! (`gymnasium/envs/mujoco/inverted_double_pendulum_v5.py`), on the
//! [MuJoCo core](super::mujoco), at its default constructor arguments.
//!
//! What changed from [InvertedDoublePendulum-v4](super::InvertedDoublePendulum) (the version
//! history in `inverted_double_pendulum_v5.py`): the observation keeps only the first entry of
//! `qfrc_constraint` (the other two are always 0), so it has 9 entries; the alive bonus is not
//! paid on the terminating step; the info holds the reward's terms; the default camera config
//! is empty.

use rand_chacha::ChaCha8Rng;

use super::inverted_double_pendulum::{InvertedDoublePendulumTask, Penalties, observe, penalties};
use super::mujoco::{CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition};

/// `healthy_reward`: paid while the tip is above y = 1.
const HEALTHY_REWARD: f64 = 10.0;

/// The InvertedDoublePendulum-v5 task: keep a two-link pole upright on a cart.
///
/// Observation (9): the cart's x, `sin` and `cos` of the hinge angles, `clip(qvel, ±10)`, and
/// `clip(qfrc_constraint[0], ±10)`. Action (1): the force on the cart. Reward: 10 while up,
/// minus the tip's distance and the hinges' velocity penalties; terminates when the tip is at
/// or below y = 1, truncated at the 1000th step. Info: `reward_survive`, `distance_penalty`,
/// `velocity_penalty`.
#[derive(Debug, Clone, Copy, Default)]
pub struct InvertedDoublePendulumV5Task;

/// InvertedDoublePendulum-v5 as an [`Env`](super::Env).
pub type InvertedDoublePendulumV5 = MujocoEnv<InvertedDoublePendulumV5Task>;

/// The InvertedDoublePendulum-v5 model (`inverted_double_pendulum.xml`), shared by all copies.
pub type InvertedDoublePendulumV5Model = MujocoModel<InvertedDoublePendulumV5Task>;

impl MujocoTask for InvertedDoublePendulumV5Task {
    const ID: &'static str = "InvertedDoublePendulum-v5";
    const MODEL_FILE: &'static str = "inverted_double_pendulum.xml";
    const SIZES: (usize, usize, usize) = InvertedDoublePendulumTask::SIZES;
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 9;
    /// `inverted_double_pendulum_v5.py` passes `{}`.
    const CAMERA: CameraConfig = CameraConfig::NONE;

    /// `(reward_survive, distance_penalty, velocity_penalty)`.
    type Info = [f64; 3];

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        InvertedDoublePendulumTask.initial_state(sim, rng)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        observe(sim, 1)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        sim.do_simulation(action);
        let Penalties { dist, vel, fallen } = penalties(sim);
        let alive_bonus = if fallen { 0.0 } else { HEALTHY_REWARD };
        let reward = alive_bonus - dist - vel;
        Transition { reward, terminated: fallen, info: [alive_bonus, -dist, -vel] }
    }

    fn info(&self, &[survive, dist, vel]: &Self::Info) -> Vec<(&'static str, f64)> {
        vec![("reward_survive", survive), ("distance_penalty", dist), ("velocity_penalty", vel)]
    }
}
