//! InvertedPendulum-v4, as Gymnasium 1.1.1 defines it
//! (`gymnasium/envs/mujoco/inverted_pendulum_v4.py`), on the [MuJoCo core](super::mujoco).

use rand_chacha::ChaCha8Rng;

use super::mujoco::{
    CameraConfig, MujocoEnv, MujocoModel, MujocoSim, MujocoTask, Transition, uniform_reset,
};

/// Reward of every step, the terminating one included.
const ALIVE_REWARD: f64 = 1.0;
/// The episode terminates once the pole's angle leaves ±this (rad, open)...
const MAX_POLE_ANGLE: f64 = 0.2;
/// Reset noise: U(-scale, scale) on every qpos and qvel entry.
const RESET_NOISE_SCALE: f64 = 0.01;

/// The InvertedPendulum-v4 task: keep a pole upright on a cart that slides along x.
///
/// Observation (4): `qpos` (cart position, pole angle) ++ `qvel`. Action (1): the force on the
/// cart, within ±3. Reward 1 per step. The episode terminates when the observation is not
/// finite or the pole's angle is beyond ±0.2 rad, and is truncated at the 1000th step. No info.
#[derive(Debug, Clone, Copy, Default)]
pub struct InvertedPendulumTask;

/// InvertedPendulum-v4 as an [`Env`](super::Env).
pub type InvertedPendulum = MujocoEnv<InvertedPendulumTask>;

/// The InvertedPendulum-v4 model (`inverted_pendulum.xml`), shared by all copies.
pub type InvertedPendulumModel = MujocoModel<InvertedPendulumTask>;

/// ...or the observation is not finite.
pub(super) fn has_fallen(obs: &[f64]) -> bool {
    !obs.iter().all(|v| v.is_finite()) || obs[1].abs() > MAX_POLE_ANGLE
}

impl MujocoTask for InvertedPendulumTask {
    const ID: &'static str = "InvertedPendulum-v4";
    const MODEL_FILE: &'static str = "inverted_pendulum.xml";
    /// The cart's slider and the pole's hinge; 1 motor.
    const SIZES: (usize, usize, usize) = (2, 2, 1);
    const FRAME_SKIP: usize = 2;
    const MAX_EPISODE_STEPS: usize = 1000;
    const OBS_DIM: usize = 4;
    const CAMERA: CameraConfig =
        CameraConfig { trackbodyid: Some(0), distance: Some(2.04), ..CameraConfig::NONE };

    type Info = ();

    fn initial_state(&self, sim: &MujocoSim, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>) {
        uniform_reset(sim, rng, RESET_NOISE_SCALE)
    }

    fn observe(&self, sim: &MujocoSim) -> Vec<f64> {
        [sim.qpos(), sim.qvel()].concat()
    }

    fn step(&self, sim: &mut MujocoSim, action: &[f64]) -> Transition<Self::Info> {
        sim.do_simulation(action);
        let terminated = has_fallen(&self.observe(sim));
        Transition { reward: ALIVE_REWARD, terminated, info: () }
    }

    fn info(&self, _: &Self::Info) -> Vec<(&'static str, f64)> {
        Vec::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pole_falls_beyond_its_angle_or_when_not_finite() {
        assert!(!has_fallen(&[5.0, 0.2, -30.0, 30.0]), "±0.2 itself is still upright");
        assert!(!has_fallen(&[0.0, -0.2, 0.0, 0.0]));
        assert!(has_fallen(&[0.0, 0.2000001, 0.0, 0.0]));
        assert!(has_fallen(&[0.0, -0.2000001, 0.0, 0.0]));
        assert!(has_fallen(&[0.0, 0.0, f64::NAN, 0.0]));
        assert!(has_fallen(&[f64::INFINITY, 0.0, 0.0, 0.0]));
    }
}
