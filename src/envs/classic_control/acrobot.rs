//! Acrobot-v1's physics, as Gymnasium 1.1.1 defines it
//! (`gymnasium/envs/classic_control/acrobot.py`, `AcrobotEnv`: the "book" dynamics, no torque
//! noise).
//!
//! One step is Gymnasium's `rk4` over `[0, dt]` of the state augmented with the torque, in
//! float64 and its expression order (`**` is C's `pow`); then `wrap` of both angles to [-π, π]
//! and `bound` of both speeds. The state after a step is float64. After `reset` it is float32
//! (`.astype(np.float32)`), and Gymnasium takes that observation's cos/sin with NumPy's float32
//! kernel, which is within 1.5 ulp but not always correctly rounded; this file rounds the
//! float64 cos/sin, so that one observation can differ from Gymnasium's in the last float32
//! bit (about 1 value in 2000 over the reset range), never the dynamics.

use std::f64::consts::PI;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{NoArgs, Physics, float32, pow2, uniform};
use crate::envs::{Action, ActionSpace, EnvError, EnvSpec};

/// `dt`: seconds per step, one RK4 step.
const DT: f64 = 0.2;
/// `LINK_LENGTH_1`.
const L1: f64 = 1.0;
/// `LINK_MASS_1`.
const M1: f64 = 1.0;
/// `LINK_MASS_2`.
const M2: f64 = 1.0;
/// `LINK_COM_POS_1`.
const LC1: f64 = 0.5;
/// `LINK_COM_POS_2`.
const LC2: f64 = 0.5;
/// `LINK_MOI`, both links.
const I1: f64 = 1.0;
const I2: f64 = 1.0;
/// `g` in `_dsdt`.
const G: f64 = 9.8;
/// `MAX_VEL_1 = 4 * pi`.
const MAX_VEL_1: f64 = 4.0 * PI;
/// `MAX_VEL_2 = 9 * pi`.
const MAX_VEL_2: f64 = 9.0 * PI;
/// `AVAIL_TORQUE`, indexed by the action.
const AVAIL_TORQUE: [f64; 3] = [-1.0, 0.0, 1.0];
/// `reset`'s default bound: each state component ~ U(-0.1, 0.1), then float32.
const RESET_BOUND: f64 = 0.1;

/// Acrobot's state `[theta1, theta2, dtheta1, dtheta2]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AcrobotPhysics {
    state: [f64; 4],
}

/// `_dsdt` of the state augmented with the torque `s[4]`, "book" dynamics.
fn dsdt(s: [f64; 5]) -> [f64; 5] {
    let [theta1, theta2, dtheta1, dtheta2, a] = s;
    // Python's `lc1**2` etc. of exact constants are exact products.
    let d1 =
        M1 * (LC1 * LC1) + M2 * (L1 * L1 + LC2 * LC2 + 2.0 * L1 * LC2 * theta2.cos()) + I1 + I2;
    let d2 = M2 * (LC2 * LC2 + L1 * LC2 * theta2.cos()) + I2;
    let phi2 = M2 * LC2 * G * (theta1 + theta2 - PI / 2.0).cos();
    let phi1 = -M2 * L1 * LC2 * pow2(dtheta2) * theta2.sin()
        - 2.0 * M2 * L1 * LC2 * dtheta2 * dtheta1 * theta2.sin()
        + (M1 * LC1 + M2 * L1) * G * (theta1 - PI / 2.0).cos()
        + phi2;
    let ddtheta2 = (a + d2 / d1 * phi1 - M2 * L1 * LC2 * pow2(dtheta1) * theta2.sin() - phi2)
        / (M2 * (LC2 * LC2) + I2 - pow2(d2) / d1);
    let ddtheta1 = -(d2 * ddtheta2 + phi1) / d1;
    [dtheta1, dtheta2, ddtheta1, ddtheta2, 0.0]
}

/// `y + h * k`, elementwise.
fn axpy(y: [f64; 5], h: f64, k: [f64; 5]) -> [f64; 5] {
    std::array::from_fn(|i| y[i] + h * k[i])
}

/// Gymnasium's `rk4(derivs, y0, [0, dt])`: one classic Runge–Kutta step.
fn rk4(y0: [f64; 5]) -> [f64; 5] {
    let (dt, dt2) = (DT, DT / 2.0);
    let k1 = dsdt(y0);
    let k2 = dsdt(axpy(y0, dt2, k1));
    let k3 = dsdt(axpy(y0, dt2, k2));
    let k4 = dsdt(axpy(y0, dt, k3));
    let sum: [f64; 5] = std::array::from_fn(|i| k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    axpy(y0, dt / 6.0, sum)
}

/// Gymnasium's `wrap(x, -pi, pi)`: shifts by 2π until in range.
fn wrap(mut x: f64) -> f64 {
    let diff = PI - -PI;
    while x > PI {
        x -= diff;
    }
    while x < -PI {
        x += diff;
    }
    x
}

impl Physics for AcrobotPhysics {
    const ID: &'static str = "Acrobot-v1";
    const MAX_EPISODE_STEPS: usize = 500;
    const OBS_DIM: usize = 6;
    const STATE: &'static str = "[theta1, theta2, dtheta1, dtheta2]";
    const STATE_DIM: usize = 4;
    type Action = i64;
    type Args = NoArgs;
    const TAKES_ARGS: bool = false;

    fn reset(rng: &mut ChaCha8Rng) -> Self {
        let drawn: [f64; 4] = uniform(rng, -RESET_BOUND, RESET_BOUND);
        AcrobotPhysics { state: drawn.map(|v| v as f32 as f64) }
    }

    fn set_state(&mut self, state: &[f64]) {
        self.state.copy_from_slice(state);
    }

    fn state(&self) -> Vec<f64> {
        self.state.to_vec()
    }

    fn obs(&self) -> Vec<f64> {
        let [theta1, theta2, dtheta1, dtheta2] = self.state;
        float32(&[theta1.cos(), theta1.sin(), theta2.cos(), theta2.sin(), dtheta1, dtheta2])
    }

    fn step(&mut self, _args: &NoArgs, action: i64) -> (f64, bool) {
        let [theta1, theta2, dtheta1, dtheta2] = self.state;
        let ns = rk4([theta1, theta2, dtheta1, dtheta2, AVAIL_TORQUE[action as usize]]);
        self.state = [
            wrap(ns[0]),
            wrap(ns[1]),
            ns[2].clamp(-MAX_VEL_1, MAX_VEL_1),
            ns[3].clamp(-MAX_VEL_2, MAX_VEL_2),
        ];
        let [theta1, theta2, ..] = self.state;
        // `_terminal`: the tip above the bar.
        let terminated = -theta1.cos() - (theta2 + theta1).cos() > 1.0;
        (if terminated { 0.0 } else { -1.0 }, terminated)
    }

    fn action_space() -> ActionSpace {
        ActionSpace::discrete(3)
    }

    fn decode(spec: &EnvSpec, action: Action<'_>) -> Result<i64, EnvError> {
        spec.discrete_action(action)
    }
}
