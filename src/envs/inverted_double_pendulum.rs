//! InvertedDoublePendulum-v4, as Gymnasium 1.1.1 defines it
//! (`gymnasium/envs/mujoco/inverted_double_pendulum_v4.py`), on the
//! [MuJoCo core](super::mujoco), with Gymnasium's expression order in f64 (bit for bit against
//! its traces on the same MuJoCo build).

use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, clipped,
    uniform_normal_reset,
};

/// Reward for staying up, before the penalties.
const ALIVE_BONUS: f64 = 10.0;
/// Weight of the tip's squared x in the distance penalty.
const TIP_X_WEIGHT: f64 = 0.01;
/// The tip's target height (the distance penalty is `(y - this)²`).
const TIP_Y_TARGET: f64 = 2.0;
/// Weights of the two hinges' squared velocities.
const VELOCITY_WEIGHTS: (f64, f64) = (1e-3, 5e-3);
/// The episode terminates once the tip is at or below this height.
const MIN_TIP_Y: f64 = 1.0;
/// Reset noise: U(-scale, scale) on every qpos entry, N(0, scale²) on every qvel entry.
const RESET_NOISE_SCALE: f64 = 0.1;
/// Observed velocities and constraint forces are clipped to ±this.
const OBS_CLIP: f64 = 10.0;
/// The site at the top of the second pole ("tip"), read by index as Gymnasium does.
const TIP_SITE: usize = 0;

/// The InvertedDoublePendulum-v4 task: keep two stacked poles upright on a sliding cart.
///
/// Observation (11): the cart's position, `sin` and `cos` of the two hinge angles,
/// `clip(qvel, ±10)` and `clip(qfrc_constraint, ±10)`. Action (1): the force on the cart. The
/// reward is 10 minus a penalty on the tip's distance from `(0, 2)` (x weighted 0.01) and on the
/// hinge velocities. The episode terminates when the tip is at or below height 1 (read from the
/// kinematics as the last `mj_step` left them), and is truncated at the 1000th step. No info.
#[derive(Debug, Clone, Copy, Default)]
pub struct InvertedDoublePendulumTask;

/// InvertedDoublePendulum-v4 as an [`Env`](super::Env).
pub type InvertedDoublePendulum = MujocoEnv<InvertedDoublePendulumTask>;

/// The InvertedDoublePendulum-v4 model (`inverted_double_pendulum.xml`), shared by all copies.
pub type InvertedDoublePendulumModel = MujocoModel<InvertedDoublePendulumTask>;

/// The cart's x, `sin` and `cos` of the two hinge angles, `clip(qvel, ±10)` and the first
/// `constraint_forces` entries of `clip(qfrc_constraint, ±10)` (v4: all 3, v5: 1).
pub(super) fn observe(sim: &MujocoSim, constraint_forces: usize) -> Vec<f64> {
    let (cart, angles) = sim.qpos().split_first().expect("nq = 3");
    let mut obs = Vec::with_capacity(6 + sim.qvel().len());
    obs.push(*cart);
    obs.extend(angles.iter().map(|a| a.sin()));
    obs.extend(angles.iter().map(|a| a.cos()));
    obs.extend(clipped(sim.qvel(), OBS_CLIP));
    obs.extend(clipped(&sim.qfrc_constraint()[..constraint_forces], OBS_CLIP));
    obs
}

/// A step's penalties, from the state it reached.
pub(super) struct Penalties {
    /// `0.01 x² + (y - 2)²` of the tip.
    pub dist: f64,
    /// `1e-3 v1² + 5e-3 v2²` of the hinges.
    pub vel: f64,
    /// The tip is at or below y = 1: the episode terminates.
    pub fallen: bool,
}

/// The tip's distance penalty, the hinges' velocity penalty and whether it fell.
pub(super) fn penalties(sim: &MujocoSim) -> Penalties {
    let [x, _, y] = sim.site_xpos(TIP_SITE);
    let dist = TIP_X_WEIGHT * (x * x) + (y - TIP_Y_TARGET) * (y - TIP_Y_TARGET);
    let (v1, v2) = (sim.qvel()[1], sim.qvel()[2]);
    let vel = VELOCITY_WEIGHTS.0 * (v1 * v1) + VELOCITY_WEIGHTS.1 * (v2 * v2);
    Penalties { dist, vel, fallen: y <= MIN_TIP_Y }
}

impl MujocoTask for InvertedDoublePendulumTask {
    const ID: &'static str = "InvertedDoublePendulum-v4";
    const MODEL_FILE: &'static str = "inverted_double_pendulum.xml";
    /// The cart's slider and 2 hinges; 1 motor.
    const SIZES: (usize, usize, usize) = (3, 3, 1);
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 11;
    const CAMERA: CameraConfig = CameraConfig {
        trackbodyid: Some(0),
        distance: Some(4.1225),
        lookat: Some([0.0, 0.0, 0.12250000000000005]),
        elevation: None,
        azimuth: None,
    };

    type Info = ();

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_normal_reset(sim, rng, RESET_NOISE_SCALE)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        observe(sim, 3)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        sim.do_simulation(action);
        let Penalties { dist, vel, fallen } = penalties(sim);
        let reward = ALIVE_BONUS - dist - vel;
        Transition { reward, terminated: fallen, info: () }
    }

    fn info(&self, _: &Self::Info) -> Vec<(&'static str, f64)> {
        Vec::new()
    }
}
