//! Pendulum-v1, as Gymnasium 1.1.1 defines it (`gymnasium/envs/classic_control/pendulum.py`).
//!
//! Constants: g = 10 (the constructor argument `g`), m = l = 1, dt = 0.05, max torque 2, max
//! speed 8, 200-step time limit.
//! The arithmetic follows Gymnasium's expression order in f64 so that replays match its traces.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::classic_control::{float32, pow2};
use super::kwargs::{check_arg, parse_kwargs};
use super::{Action, ActionSpace, Env, EnvError, EnvKwargs, EnvSpec, Step, parse_snapshot};

const M: f64 = 1.0;
const L: f64 = 1.0;
const DT: f64 = 0.05;
const MAX_TORQUE: f64 = 2.0;
const MAX_SPEED: f64 = 8.0;
const MAX_EPISODE_STEPS: usize = 200;

/// Pendulum-v1's constructor argument (Gymnasium's name and default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PendulumArgs {
    /// The gravitational acceleration.
    pub g: f64,
}

impl Default for PendulumArgs {
    fn default() -> Self {
        PendulumArgs { g: 10.0 }
    }
}

/// The inverted pendulum swing-up: observation `[cos θ, sin θ, θ̇]` (f32 values), one torque.
#[derive(Debug, Clone)]
pub struct Pendulum {
    spec: EnvSpec,
    args: PendulumArgs,
    th: f64,
    thdot: f64,
    elapsed: usize,
    rng: ChaCha8Rng,
}

impl Default for Pendulum {
    fn default() -> Self {
        Self::new()
    }
}

impl Pendulum {
    /// A pendulum at its default arguments, at rest hanging down; call [`Env::reset`] before
    /// stepping.
    pub fn new() -> Self {
        Self::with_args(PendulumArgs::default())
    }

    /// The env with constructor arguments `args`, hanging down at rest.
    pub fn with_args(args: PendulumArgs) -> Self {
        Pendulum {
            args,
            spec: EnvSpec {
                id: "Pendulum-v1".into(),
                obs_dim: 3,
                action_space: ActionSpace::Box { low: vec![-MAX_TORQUE], high: vec![MAX_TORQUE] },
                max_episode_steps: MAX_EPISODE_STEPS,
            },
            th: std::f64::consts::PI,
            thdot: 0.0,
            elapsed: 0,
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    /// `n` copies with the constructor arguments `kwargs` (`g`), or why not.
    pub(crate) fn make_many(n: usize, kwargs: &EnvKwargs) -> Result<Vec<Box<dyn Env>>, EnvError> {
        let bad = |why: String| EnvError::BadKwargs(format!("env.kwargs of Pendulum-v1: {why}"));
        let args: PendulumArgs = parse_kwargs(kwargs).map_err(bad)?;
        check_arg(args.g.is_finite(), "g", args.g, "finite").map_err(bad)?;
        Ok((0..n).map(|_| Box::new(Self::with_args(args)) as Box<dyn Env>).collect())
    }

    /// The env's constructor arguments.
    pub fn args(&self) -> &PendulumArgs {
        &self.args
    }

    fn obs(&self) -> Vec<f64> {
        // Gymnasium builds the observation as float32 from f64 values.
        float32(&[self.th.cos(), self.th.sin(), self.thdot])
    }
}

/// What [`Env::snapshot`] records of a Pendulum.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PendulumSnapshot {
    th: f64,
    thdot: f64,
    elapsed: usize,
    rng: ChaCha8Rng,
}

/// Wraps an angle to [-π, π) as numpy's `((x + π) % 2π) - π` (floored modulo).
fn angle_normalize(x: f64) -> f64 {
    (x + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

impl Env for Pendulum {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.th = self.rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        self.thdot = self.rng.random_range(-1.0..1.0);
        self.elapsed = 0;
        Ok(self.obs())
    }

    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let action = self.spec.box_action(action)?;
        let u = action[0].clamp(-MAX_TORQUE, MAX_TORQUE);
        let (th, thdot) = (self.th, self.thdot);
        // The cost is of the state before the step.
        let cost = pow2(angle_normalize(th)) + 0.1 * pow2(thdot) + 0.001 * pow2(u);
        let g = self.args.g;
        let new_thdot = (thdot + (3.0 * g / (2.0 * L) * th.sin() + 3.0 / (M * L * L) * u) * DT)
            .clamp(-MAX_SPEED, MAX_SPEED);
        self.th = th + new_thdot * DT;
        self.thdot = new_thdot;
        self.elapsed += 1;
        Ok(Step {
            obs: self.obs(),
            reward: -cost,
            terminated: false,
            truncated: self.elapsed >= MAX_EPISODE_STEPS,
        })
    }

    fn state(&self) -> Vec<f64> {
        vec![self.th, self.thdot]
    }

    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        match state {
            [th, thdot] if th.is_finite() && thdot.is_finite() => {
                self.th = *th;
                self.thdot = *thdot;
                Ok(self.obs())
            }
            _ => Err(EnvError::BadState(format!(
                "Pendulum-v1 takes a finite [th, thdot], got {state:?}"
            ))),
        }
    }

    fn snapshot(&self) -> Result<serde_json::Value, EnvError> {
        let snapshot = PendulumSnapshot {
            th: self.th,
            thdot: self.thdot,
            elapsed: self.elapsed,
            rng: self.rng.clone(),
        };
        serde_json::to_value(snapshot)
            .map_err(|e| EnvError::BadSnapshot(format!("Pendulum-v1: {e}")))
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), EnvError> {
        let PendulumSnapshot { th, thdot, elapsed, rng } = parse_snapshot(&self.spec.id, snapshot)?;
        self.set_state(&[th, thdot])?;
        self.elapsed = elapsed;
        self.rng = rng;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angle_normalize_matches_floored_modulo() {
        let pi = std::f64::consts::PI;
        assert_eq!(angle_normalize(0.0), 0.0);
        assert!((angle_normalize(3.0 * pi / 2.0) + pi / 2.0).abs() < 1e-12);
        assert!((angle_normalize(-3.0 * pi / 2.0) - pi / 2.0).abs() < 1e-12);
        assert!((angle_normalize(7.0) - (7.0 - 2.0 * pi)).abs() < 1e-12);
    }

    #[test]
    fn a_restored_snapshot_continues_bit_for_bit() {
        let mut env = Pendulum::new();
        env.reset(Some(5)).unwrap();
        let action = |t: usize| [((t as f64) * 0.7).sin() * 2.5];
        for t in 0..150 {
            env.step(Action::Box(&action(t))).unwrap();
        }
        // Through JSON text, as a checkpoint stores it.
        let text = serde_json::to_string(&env.snapshot().unwrap()).unwrap();
        let mut copy = Pendulum::new();
        copy.restore(&serde_json::from_str(&text).unwrap()).unwrap();
        // 150 steps in: the time limit and the next reset's draws are covered too.
        for t in 150..600 {
            let (a, b) = (
                env.step(Action::Box(&action(t))).unwrap(),
                copy.step(Action::Box(&action(t))).unwrap(),
            );
            assert_eq!(a, b, "step {t}");
            if a.truncated {
                assert_eq!(env.reset(None).unwrap(), copy.reset(None).unwrap());
            }
        }
        assert!(copy.restore(&serde_json::json!({"th": 1.0})).is_err());
    }

    #[test]
    fn rejects_bad_actions() {
        let mut env = Pendulum::new();
        env.reset(Some(0)).unwrap();
        let message = |action| env.clone().step(action).unwrap_err().to_string();
        assert_eq!(
            message(Action::Box(&[f64::NAN])),
            "Pendulum-v1: bad action: action[0] = NaN is not finite"
        );
        assert_eq!(
            message(Action::Box(&[f64::INFINITY])),
            "Pendulum-v1: bad action: action[0] = inf is not finite"
        );
        assert_eq!(
            message(Action::Box(&[0.0, 1.0])),
            "Pendulum-v1: bad action: Box(-2.0, 2.0, (1,)) takes 1 action values, got 2 ([0.0, 1.0])"
        );
        assert!(message(Action::Discrete(1)).contains("takes a Box action, got a Discrete one"));
    }
}
