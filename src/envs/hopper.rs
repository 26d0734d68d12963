//! Hopper-v4, as Gymnasium 1.1.1 defines it (`gymnasium/envs/mujoco/hopper_v4.py`), on the
//! [MuJoCo core](super::mujoco), with Gymnasium's expression order in f64 (bit for bit against
//! its traces on the same MuJoCo build).

use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, XProgress,
    obs_without_x, step_along_x, sum_of_squares, uniform_reset, x_progress_info,
};

const FORWARD_REWARD_WEIGHT: f64 = 1.0;
const CTRL_COST_WEIGHT: f64 = 1e-3;
const HEALTHY_REWARD: f64 = 1.0;
/// Healthy iff every entry of `(qpos ++ qvel)[2..]` (all but x and z) is strictly inside this
/// range...
const HEALTHY_STATE: (f64, f64) = (-100.0, 100.0);
/// ...and the torso height and angle are strictly inside these.
const HEALTHY_Z: (f64, f64) = (0.7, f64::INFINITY);
const HEALTHY_ANGLE: (f64, f64) = (-0.2, 0.2);
/// Reset noise: U(-scale, scale) on every qpos and qvel entry.
const RESET_NOISE_SCALE: f64 = 5e-3;
/// Observed velocities are clipped to ±this.
const OBS_VELOCITY_CLIP: f64 = 10.0;

/// The Hopper-v4 task: a planar one-legged hopper rewarded for forward speed.
///
/// Observation (11): `qpos[1..6]` (torso height and angle, three joint angles) ++
/// `clip(qvel, ±10)`. Action (3): motor commands; the control cost uses the raw action. The
/// episode terminates when the hopper is unhealthy: a state entry (x excluded) outside ±100, the
/// torso below 0.7 or tilted beyond ±0.2 rad; it is truncated at the 1000th step. Info:
/// `x_position`, `x_velocity`.
#[derive(Debug, Clone, Copy, Default)]
pub struct HopperTask;

/// Hopper-v4 as an [`Env`](super::Env).
pub type Hopper = MujocoEnv<HopperTask>;

/// The Hopper-v4 model (`hopper.xml`), shared by all copies.
pub type HopperModel = MujocoModel<HopperTask>;

/// Hopper-v4's health test (strict bounds everywhere).
fn is_healthy(qpos: &[f64], qvel: &[f64]) -> bool {
    let inside = |(low, high): (f64, f64), v: f64| low < v && v < high;
    let (z, angle) = (qpos[1], qpos[2]);
    qpos[2..].iter().chain(qvel).all(|&v| inside(HEALTHY_STATE, v))
        && inside(HEALTHY_Z, z)
        && inside(HEALTHY_ANGLE, angle)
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

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, RESET_NOISE_SCALE)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        obs_without_x(sim, OBS_VELOCITY_CLIP)
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        let (x_position, x_velocity) = step_along_x(sim, action);
        let ctrl_cost = CTRL_COST_WEIGHT * sum_of_squares(action);
        let forward_reward = FORWARD_REWARD_WEIGHT * x_velocity;
        // Gymnasium's `float(is_healthy or terminate_when_unhealthy)`: paid on every step.
        let reward = (forward_reward + HEALTHY_REWARD) - ctrl_cost;
        let terminated = !is_healthy(sim.qpos(), sim.qvel());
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
        assert!(is_healthy(&qpos, &qvel));
        let with = |i: usize, v: f64| {
            let mut state = [qpos, qvel].concat();
            state[i] = v;
            is_healthy(&state[..6], &state[6..])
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
