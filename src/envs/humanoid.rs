//! Humanoid-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/humanoid_v4.py`), on the
//! [MuJoCo core](super::mujoco), with Gymnasium's expression order in f64 (bit for bit against
//! its traces on the same MuJoCo build).

use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XyProgress,
    obs_state_and_body_dynamics, pairwise_sum, step_in_plane, sum_of_squares, uniform_reset,
    xy_progress_info,
};

const FORWARD_REWARD_WEIGHT: f64 = 1.25;
const CTRL_COST_WEIGHT: f64 = 0.1;
const HEALTHY_REWARD: f64 = 5.0;
/// Healthy iff `HEALTHY_Z.0 < z < HEALTHY_Z.1` (open bounds) for the torso's height `qpos[2]`.
const HEALTHY_Z: (f64, f64) = (1.0, 2.0);
/// Reset noise: U(-scale, scale) on every qpos and qvel entry.
const RESET_NOISE_SCALE: f64 = 1e-2;

/// The Humanoid-v4 task: a 3-D humanoid on a free joint, rewarded for its centre of mass's
/// speed along x.
///
/// Observation (376): `qpos[2..]` (22) ++ `qvel` (23) ++ `cinert` (14 × 10) ++ `cvel`
/// (14 × 6) ++ `qfrc_actuator` (23) ++ `cfrc_ext` (14 × 6), as the last `mj_step` and
/// `mj_rnePostConstraint` left them (`cfrc_ext` is zero after a reset). Action (17): motor
/// commands within ±0.4; the control cost uses the raw action. v4 has no contact cost. The
/// episode terminates when the torso's height leaves `(1, 2)`, and is truncated at the 1000th
/// step. Info: `reward_linvel`, `reward_quadctrl`, `reward_alive`, `x_position`, `y_position`,
/// `distance_from_origin`, `x_velocity`, `y_velocity`, `forward_reward`, of the centre of mass.
#[derive(Debug, Clone, Copy, Default)]
pub struct HumanoidTask;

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

    /// The step's progress in the plane and its control cost.
    type Info = (XyProgress, f64);

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, RESET_NOISE_SCALE)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_state_and_body_dynamics(sim)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let progress = step_in_plane(sim, action, mass_center);
        // Gymnasium takes the cost of `data.ctrl`, which holds the raw action.
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        let forward_reward = FORWARD_REWARD_WEIGHT * progress.velocity[0];
        let reward = (forward_reward + HEALTHY_REWARD) - ctrl_cost;
        let z = sim.qpos()[2];
        let terminated = !(HEALTHY_Z.0 < z && z < HEALTHY_Z.1);
        Transition { reward, terminated, info: (progress, ctrl_cost) }
    }

    fn info(&self, (progress, ctrl_cost): &Self::Info) -> Vec<(&'static str, f64)> {
        let forward_reward = FORWARD_REWARD_WEIGHT * progress.velocity[0];
        let mut info = vec![
            ("reward_linvel", forward_reward),
            ("reward_quadctrl", -ctrl_cost),
            ("reward_alive", HEALTHY_REWARD),
        ];
        info.extend(xy_progress_info(progress));
        info.push(("forward_reward", forward_reward));
        info
    }
}
