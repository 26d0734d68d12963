//! CartPole-v1's physics, as Gymnasium 1.1.1 defines it
//! (`gymnasium/envs/classic_control/cartpole.py`, `CartPoleEnv`), with its constructor argument.
//!
//! The state is float64 (`np.array(..., dtype=np.float64)`), the observation its float32 cast.
//! Euler integration (`kinematics_integrator = "euler"`), Gymnasium's expression order.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Physics, float32, uniform};
use crate::envs::{Action, ActionSpace, EnvError, EnvSpec};

/// `self.gravity`.
const GRAVITY: f64 = 9.8;
/// `self.masscart`.
const MASSCART: f64 = 1.0;
/// `self.masspole`.
const MASSPOLE: f64 = 0.1;
/// `self.total_mass = self.masspole + self.masscart`.
const TOTAL_MASS: f64 = MASSPOLE + MASSCART;
/// `self.length`: half the pole's length.
const LENGTH: f64 = 0.5;
/// `self.polemass_length = self.masspole * self.length`.
const POLEMASS_LENGTH: f64 = MASSPOLE * LENGTH;
/// `self.force_mag`.
const FORCE_MAG: f64 = 10.0;
/// `self.tau`: seconds per step.
const TAU: f64 = 0.02;
/// `self.theta_threshold_radians = 12 * 2 * math.pi / 360`.
const THETA_THRESHOLD_RADIANS: f64 = 12.0 * 2.0 * std::f64::consts::PI / 360.0;
/// `self.x_threshold`.
const X_THRESHOLD: f64 = 2.4;
/// `reset`'s default bound: each state component ~ U(-0.05, 0.05).
const RESET_BOUND: f64 = 0.05;

/// CartPole-v1's constructor arguments (Gymnasium's names and defaults).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CartPoleArgs {
    /// Sutton and Barto's reward: 0 per step, -1 on termination and after it (Gymnasium's
    /// default pays 1 per step, the terminating one included, and 0 after it).
    pub sutton_barto_reward: bool,
}

/// CartPole's state `[x, x_dot, theta, theta_dot]` and `steps_beyond_terminated`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CartPolePhysics {
    state: [f64; 4],
    /// Steps taken after the terminating one (`None` before it): they are paid 0, not 1.
    steps_beyond_terminated: Option<u64>,
}

impl Physics for CartPolePhysics {
    const ID: &'static str = "CartPole-v1";
    const MAX_EPISODE_STEPS: usize = 500;
    const OBS_DIM: usize = 4;
    const STATE: &'static str = "[x, x_dot, theta, theta_dot]";
    const STATE_DIM: usize = 4;
    type Action = i64;
    type Args = CartPoleArgs;

    fn reset(rng: &mut ChaCha8Rng) -> Self {
        let state = uniform(rng, -RESET_BOUND, RESET_BOUND);
        CartPolePhysics { state, steps_beyond_terminated: None }
    }

    fn set_state(&mut self, state: &[f64]) {
        self.state.copy_from_slice(state);
    }

    fn state(&self) -> Vec<f64> {
        self.state.to_vec()
    }

    fn obs(&self) -> Vec<f64> {
        float32(&self.state)
    }

    fn step(&mut self, args: &CartPoleArgs, action: i64) -> (f64, bool) {
        let [x, x_dot, theta, theta_dot] = self.state;
        let force = if action == 1 { FORCE_MAG } else { -FORCE_MAG };
        let (costheta, sintheta) = (theta.cos(), theta.sin());
        // `np.square` multiplies; it is not `pow`.
        let temp = (force + POLEMASS_LENGTH * (theta_dot * theta_dot) * sintheta) / TOTAL_MASS;
        let thetaacc = (GRAVITY * sintheta - costheta * temp)
            / (LENGTH * (4.0 / 3.0 - MASSPOLE * (costheta * costheta) / TOTAL_MASS));
        let xacc = temp - POLEMASS_LENGTH * thetaacc * costheta / TOTAL_MASS;
        let [x, theta] = [x + TAU * x_dot, theta + TAU * theta_dot];
        self.state = [x, x_dot + TAU * xacc, theta, theta_dot + TAU * thetaacc];
        let terminated = !(-X_THRESHOLD..=X_THRESHOLD).contains(&x)
            || !(-THETA_THRESHOLD_RADIANS..=THETA_THRESHOLD_RADIANS).contains(&theta);
        let sutton_barto = args.sutton_barto_reward;
        let reward = match (terminated, self.steps_beyond_terminated) {
            (false, _) => {
                if sutton_barto {
                    0.0
                } else {
                    1.0
                }
            }
            (true, None) => {
                self.steps_beyond_terminated = Some(0);
                if sutton_barto { -1.0 } else { 1.0 }
            }
            (true, Some(n)) => {
                self.steps_beyond_terminated = Some(n + 1);
                if sutton_barto { -1.0 } else { 0.0 }
            }
        };
        (reward, terminated)
    }

    fn action_space() -> ActionSpace {
        ActionSpace::discrete(2)
    }

    fn decode(spec: &EnvSpec, action: Action<'_>) -> Result<i64, EnvError> {
        spec.discrete_action(action)
    }
}
