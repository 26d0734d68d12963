//! Pusher-v5, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/pusher_v5.py`), on the
//! [MuJoCo core](super::mujoco), with its constructor arguments.
//!
//! There is no Pusher-v4 in cinder: Gymnasium 1.1.1's own Pusher-v4 refuses MuJoCo 3 (its
//! model needs MuJoCo below 3.0), and v5 comes with its own model, `pusher_v5.xml`.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::EnvKwargs;
use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, check_frame_skip,
    check_weights, mujoco_env_args, norm, parse_kwargs, sum_of_squares, uniform_noise,
};
/// The object starts uniform in `[-0.3, 0) × [-0.2, 0.2)`, redrawn until it is farther than
/// this from the goal, which is always at the origin.
const OBJECT_X: (f64, f64) = (-0.3, 0.0);
const OBJECT_Y: (f64, f64) = (-0.2, 0.2);
const MIN_OBJECT_TO_GOAL: f64 = 0.17;
/// Reset noise of the arm's joint velocities: U(-scale, scale).
const VELOCITY_NOISE_SCALE: f64 = 0.005;
/// Bodies Gymnasium reads by name (`get_body_com`).
const TIPS_ARM: usize = 10;
const OBJECT: usize = 11;
const GOAL: usize = 12;

/// The Pusher-v5 task: a seven-joint arm that pushes a cylinder to a goal on the table.
///
/// The last four qpos entries are the object's and the goal's slide joints. Observation (23):
/// the arm's `qpos[0..7]` and `qvel[0..7]`, then the positions (`xpos`) of the arm's tip, the
/// object and the goal. Action (7): joint torques within ±2. Reward, after the step:
/// `-|object - goal| - 0.1 |action|² - 0.5 |object - tip|`. Never terminates; truncated at
/// the 100th step. Info: `reward_dist`, `reward_ctrl`, `reward_near`. Its fields are its
/// constructor arguments (Gymnasium's names and defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PusherV5Task {
    /// The model: a name in `.mujoco/` or a path of your own (`/`, `./` or `~/`).
    pub xml_file: String,
    /// `mj_step` calls per env step.
    pub frame_skip: usize,
    /// The free camera's fields for rendered frames.
    pub default_camera_config: CameraConfig,
    /// Weight of the arm tip's distance to the object.
    pub reward_near_weight: f64,
    /// Weight of the object's distance to the goal.
    pub reward_dist_weight: f64,
    /// Weight of the squared action.
    pub reward_control_weight: f64,
}

impl Default for PusherV5Task {
    fn default() -> Self {
        PusherV5Task {
            xml_file: Self::MODEL_FILE.into(),
            frame_skip: Self::FRAME_SKIP,
            default_camera_config: Self::CAMERA,
            reward_near_weight: 0.5,
            reward_dist_weight: 1.0,
            reward_control_weight: 0.1,
        }
    }
}

/// Pusher-v5 as an [`Env`](super::Env).
pub type PusherV5 = MujocoEnv<PusherV5Task>;

/// The Pusher-v5 model (`pusher_v5.xml`, or `xml_file`), shared by all copies.
pub type PusherV5Model = MujocoModel<PusherV5Task>;

/// `xpos[a] - xpos[b]`, as the kinematics are.
fn between(sim: &MujocoSim, a: usize, b: usize) -> [f64; 3] {
    let (a, b) = (sim.body_xpos(a), sim.body_xpos(b));
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

impl MujocoTask for PusherV5Task {
    const ID: &'static str = "Pusher-v5";
    const MODEL_FILE: &'static str = "pusher_v5.xml";
    /// Seven arm hinges and the object's and goal's two slides each; 7 motors.
    const SIZES: (usize, usize, usize) = (11, 11, 7);
    const FRAME_SKIP: usize = 5;
    const MAX_EPISODE_STEPS: usize = 100;
    const OBS_DIM: usize = 23;
    const CAMERA: CameraConfig =
        CameraConfig { trackbodyid: Some(-1), distance: Some(4.0), ..CameraConfig::NONE };
    const BODIES: &'static [(&'static str, usize)] =
        &[("tips_arm", TIPS_ARM), ("object", OBJECT), ("goal", GOAL)];

    /// `(reward_dist, reward_ctrl, reward_near)`.
    type Info = [f64; 3];

    fn from_kwargs(kwargs: &EnvKwargs) -> Result<Self, String> {
        let task: Self = parse_kwargs(kwargs)?;
        check_frame_skip(task.frame_skip)?;
        check_weights(&[
            ("reward_near_weight", task.reward_near_weight),
            ("reward_dist_weight", task.reward_dist_weight),
            ("reward_control_weight", task.reward_control_weight),
        ])?;
        Ok(task)
    }

    mujoco_env_args!();

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        // The arm starts exactly at `init_qpos`; Gymnasium's reset writes the object and goal
        // into `init_qpos` itself (it aliases it), which no later reset reads.
        let mut qpos = sim.init_qpos().to_vec();
        let object = loop {
            let x = rng.random_range(OBJECT_X.0..OBJECT_X.1);
            let y = rng.random_range(OBJECT_Y.0..OBJECT_Y.1);
            if norm(&[x, y]) > MIN_OBJECT_TO_GOAL {
                break [x, y];
            }
        };
        let n = qpos.len();
        qpos[n - 4..n - 2].copy_from_slice(&object);
        qpos[n - 2..].fill(0.0);
        let mut qvel = uniform_noise(rng, sim.init_qvel(), VELOCITY_NOISE_SCALE);
        qvel[n - 4..].fill(0.0);
        (qpos, qvel)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        let mut obs = Vec::with_capacity(Self::OBS_DIM);
        obs.extend_from_slice(&sim.qpos()[..7]);
        obs.extend_from_slice(&sim.qvel()[..7]);
        for body in [TIPS_ARM, OBJECT, GOAL] {
            obs.extend(sim.body_xpos(body));
        }
        obs
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        sim.do_simulation(action);
        let reward_near = -norm(&between(sim, OBJECT, TIPS_ARM)) * self.reward_near_weight;
        let reward_dist = -norm(&between(sim, OBJECT, GOAL)) * self.reward_dist_weight;
        let reward_ctrl = -sum_of_squares(action) * self.reward_control_weight;
        let reward = reward_dist + reward_ctrl + reward_near;
        Transition { reward, terminated: false, info: [reward_dist, reward_ctrl, reward_near] }
    }

    fn info(&self, &[dist, ctrl, near]: &Self::Info) -> Vec<(&'static str, f64)> {
        vec![("reward_dist", dist), ("reward_ctrl", ctrl), ("reward_near", near)]
    }
}
