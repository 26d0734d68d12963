//! MountainCarContinuous-v0's physics, as Gymnasium 1.1.1 defines it
//! (`gymnasium/envs/classic_control/continuous_mountain_car.py`, `Continuous_MountainCarEnv`),
//! with its constructor argument.
//!
//! Its arithmetic mixes float32, float64 and Python floats under NumPy 2's promotion rules
//! (NEP 50), and the result depends on which: `reset` (and `set_state`) leave a float64 state,
//! every step stores a float32 one. On a float32 state, `3 * position` is float32; adding a
//! Python float (the clipped `force` makes one; so do the speed and wall clips) to a float32
//! rounds it to float32 and adds in float32; adding a float64 (an in-range action) gives
//! float64; comparing a float32 with a Python float compares in float32. [`Num`] carries that
//! type along each expression. The reward is of the *unclipped* action.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

// The same constants: `step`'s literal `0.0025` is MountainCar-v0's `self.gravity`.
use super::mountain_car::{
    GRAVITY, MAX_POSITION, MAX_SPEED, MIN_POSITION, MountainCarArgs, RESET_POSITION,
};
use super::{Physics, float32, pow2, uniform};
use crate::envs::{Action, ActionSpace, EnvError, EnvSpec};

/// `self.min_action`.
const MIN_ACTION: f64 = -1.0;
/// `self.max_action`.
const MAX_ACTION: f64 = 1.0;
/// `self.goal_position`.
const GOAL_POSITION: f64 = 0.45;
/// `self.power`: the acceleration of a unit force.
const POWER: f64 = 0.0015;
/// The reward of reaching the goal.
const GOAL_REWARD: f64 = 100.0;

/// MountainCarContinuous's state `[position, velocity]` and whether NumPy holds it as float32.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MountainCarContinuousPhysics {
    position: f64,
    velocity: f64,
    float32: bool,
}

/// The Python type of a value in `step`: it decides the precision of what it takes part in.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// `np.float32`.
    F32,
    /// `np.float64`.
    F64,
    /// A Python float (float64, but "weak": it takes the other operand's type).
    Py,
}

/// A value with its [`Kind`].
#[derive(Debug, Clone, Copy)]
struct Num(f64, Kind);

impl Num {
    /// `self + other` under NEP 50.
    fn add(self, other: Num) -> Num {
        match (self.1, other.1) {
            (Kind::F32, Kind::F32 | Kind::Py) | (Kind::Py, Kind::F32) => {
                Num((self.0 as f32 + other.0 as f32) as f64, Kind::F32)
            }
            (Kind::Py, Kind::Py) => Num(self.0 + other.0, Kind::Py),
            _ => Num(self.0 + other.0, Kind::F64),
        }
    }

    /// `self > c` (`sign` 1) or `self < c` (`sign` -1) for a Python float `c`.
    fn beyond(self, c: f64, sign: f64) -> bool {
        let c = if self.1 == Kind::F32 { c as f32 as f64 } else { c };
        sign * self.0 > sign * c
    }

    /// A Python float `c` as `self == c` and `self >= c` compare it: rounded to float32 when
    /// `self` is one.
    fn at(self, c: f64) -> f64 {
        if self.1 == Kind::F32 { c as f32 as f64 } else { c }
    }
}

impl MountainCarContinuousPhysics {
    /// Gymnasium's `step` up to `self.state = np.array([position, velocity], dtype=np.float32)`:
    /// the new position and velocity and whether the goal is reached.
    fn advance(&self, goal_velocity: f64, action: f64) -> (f64, f64, bool) {
        let kind = if self.float32 { Kind::F32 } else { Kind::F64 };
        let (position, velocity) = (Num(self.position, kind), Num(self.velocity, kind));
        // `min(max(action[0], -1.0), 1.0)` returns the Python bound only when it clips.
        let clipped = !(MIN_ACTION..=MAX_ACTION).contains(&action);
        let force =
            Num(action.clamp(MIN_ACTION, MAX_ACTION), if clipped { Kind::Py } else { Kind::F64 });
        let three_position =
            if self.float32 { (3.0 * position.0 as f32) as f64 } else { 3.0 * position.0 };
        let increment = Num(force.0 * POWER - GRAVITY * three_position.cos(), force.1);
        let mut velocity = velocity.add(increment);
        if velocity.beyond(MAX_SPEED, 1.0) {
            velocity = Num(MAX_SPEED, Kind::Py);
        }
        if velocity.beyond(-MAX_SPEED, -1.0) {
            velocity = Num(-MAX_SPEED, Kind::Py);
        }
        let mut position = position.add(velocity);
        if position.beyond(MAX_POSITION, 1.0) {
            position = Num(MAX_POSITION, Kind::Py);
        }
        if position.beyond(MIN_POSITION, -1.0) {
            position = Num(MIN_POSITION, Kind::Py);
        }
        // The left wall is inelastic (`velocity = 0`, compared with the integer 0: exact).
        if position.0 == position.at(MIN_POSITION) && velocity.0 < 0.0 {
            velocity = Num(0.0, Kind::Py);
        }
        let terminated =
            position.0 >= position.at(GOAL_POSITION) && velocity.0 >= velocity.at(goal_velocity);
        (position.0, velocity.0, terminated)
    }
}

impl Physics for MountainCarContinuousPhysics {
    const ID: &'static str = "MountainCarContinuous-v0";
    const MAX_EPISODE_STEPS: usize = 999;
    const OBS_DIM: usize = 2;
    const STATE: &'static str = "[position, velocity]";
    const STATE_DIM: usize = 2;
    type Action = f64;
    type Args = MountainCarArgs;

    fn reset(rng: &mut ChaCha8Rng) -> Self {
        let [position] = uniform(rng, RESET_POSITION.0, RESET_POSITION.1);
        MountainCarContinuousPhysics { position, velocity: 0.0, float32: false }
    }

    fn set_state(&mut self, state: &[f64]) {
        (self.position, self.velocity, self.float32) = (state[0], state[1], false);
    }

    fn state(&self) -> Vec<f64> {
        vec![self.position, self.velocity]
    }

    fn obs(&self) -> Vec<f64> {
        float32(&self.state())
    }

    fn step(&mut self, args: &MountainCarArgs, action: f64) -> (f64, bool) {
        let (position, velocity, terminated) = self.advance(args.goal_velocity, action);
        let base = if terminated { GOAL_REWARD } else { 0.0 };
        // `math.pow(action[0], 2) * 0.1` of the action as given, not the clipped force.
        let reward = base - pow2(action) * 0.1;
        (self.position, self.velocity, self.float32) =
            (position as f32 as f64, velocity as f32 as f64, true);
        (reward, terminated)
    }

    fn action_space() -> ActionSpace {
        ActionSpace::Box { low: vec![MIN_ACTION], high: vec![MAX_ACTION] }
    }

    fn decode(spec: &EnvSpec, action: Action<'_>) -> Result<f64, EnvError> {
        Ok(spec.box_action(action)?[0])
    }
}
