//! MountainCar-v0's physics, as Gymnasium 1.1.1 defines it
//! (`gymnasium/envs/classic_control/mountain_car.py`, `MountainCarEnv`), with its constructor argument.
//!
//! The state `(position, velocity)` stays float64 (`np.clip` of float64 scalars, `math.cos`);
//! the observation is its float32 cast.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Physics, float32, uniform};
use crate::envs::{Action, ActionSpace, EnvError, EnvSpec};

/// `self.min_position`.
pub(super) const MIN_POSITION: f64 = -1.2;
/// `self.max_position`.
pub(super) const MAX_POSITION: f64 = 0.6;
/// `self.max_speed`.
pub(super) const MAX_SPEED: f64 = 0.07;
/// `self.goal_position` (MountainCarContinuous-v0's is 0.45).
const GOAL_POSITION: f64 = 0.5;
/// `self.force`: the acceleration of actions 0 and 2.
const FORCE: f64 = 0.001;
/// `self.gravity`.
pub(super) const GRAVITY: f64 = 0.0025;
/// `reset`'s default bounds: position ~ U(-0.6, -0.4), velocity 0.
pub(super) const RESET_POSITION: (f64, f64) = (-0.6, -0.4);

/// The constructor argument of MountainCar-v0 and MountainCarContinuous-v0 (Gymnasium's name
/// and default).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MountainCarArgs {
    /// The goal is reached at the goal position with at least this velocity.
    pub goal_velocity: f64,
}

/// MountainCar's state `[position, velocity]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountainCarPhysics {
    position: f64,
    velocity: f64,
}

impl Physics for MountainCarPhysics {
    const ID: &'static str = "MountainCar-v0";
    const MAX_EPISODE_STEPS: usize = 200;
    const OBS_DIM: usize = 2;
    const STATE: &'static str = "[position, velocity]";
    const STATE_DIM: usize = 2;
    type Action = i64;
    type Args = MountainCarArgs;

    fn reset(rng: &mut ChaCha8Rng) -> Self {
        let [position] = uniform(rng, RESET_POSITION.0, RESET_POSITION.1);
        MountainCarPhysics { position, velocity: 0.0 }
    }

    fn set_state(&mut self, state: &[f64]) {
        (self.position, self.velocity) = (state[0], state[1]);
    }

    fn state(&self) -> Vec<f64> {
        vec![self.position, self.velocity]
    }

    fn obs(&self) -> Vec<f64> {
        float32(&self.state())
    }

    fn step(&mut self, args: &MountainCarArgs, action: i64) -> (f64, bool) {
        let velocity = self.velocity
            + ((action - 1) as f64 * FORCE + (3.0 * self.position).cos() * (-GRAVITY));
        let mut velocity = velocity.clamp(-MAX_SPEED, MAX_SPEED);
        let position = (self.position + velocity).clamp(MIN_POSITION, MAX_POSITION);
        // The left wall is inelastic.
        if position == MIN_POSITION && velocity < 0.0 {
            velocity = 0.0;
        }
        (self.position, self.velocity) = (position, velocity);
        (-1.0, position >= GOAL_POSITION && velocity >= args.goal_velocity)
    }

    fn action_space() -> ActionSpace {
        ActionSpace::discrete(3)
    }

    fn decode(spec: &EnvSpec, action: Action<'_>) -> Result<i64, EnvError> {
        spec.discrete_action(action)
    }
}
