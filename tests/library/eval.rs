//! Evaluation always ends: an env that never ends its episodes by itself is stopped at its
//! spec's time limit.

use cinder::config::Config;
use cinder::envs::{Action, ActionSpace, Env, EnvError, EnvSpec, Step, VecEnv};
use cinder::eval::evaluate;

/// A 1-D env whose episodes never terminate or truncate on their own.
struct Endless {
    spec: EnvSpec,
    x: f64,
}

impl Env for Endless {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }
    fn reset(&mut self, _seed: Option<u64>) -> Result<Vec<f64>, EnvError> {
        self.x = 0.0;
        Ok(vec![self.x])
    }
    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let action = self.spec.box_action(action)?;
        self.x += action[0];
        Ok(Step { obs: vec![self.x], reward: 1.0, terminated: false, truncated: false })
    }
    fn state(&self) -> Vec<f64> {
        vec![self.x]
    }
    fn set_state(&mut self, state: &[f64]) -> Result<Vec<f64>, EnvError> {
        self.x = state[0];
        Ok(vec![self.x])
    }
}

#[test]
fn evaluation_stops_at_the_time_limit() {
    let spec = EnvSpec {
        id: "Endless".into(),
        obs_dim: 1,
        action_space: ActionSpace::Box { low: vec![-1.0], high: vec![1.0] },
        max_episode_steps: 7,
    };
    let envs = (0..3).map(|_| Box::new(Endless { spec: spec.clone(), x: 0.0 }) as Box<dyn Env>);
    let mut venv = VecEnv::new(envs.collect(), 1).unwrap();
    let mut agent = Config::default().agent.build(&spec, &Config::default().nn, 0);
    let result = evaluate(agent.as_mut(), &mut venv, None, 0).unwrap();
    assert_eq!(result.lengths, vec![7, 7, 7]);
    assert_eq!(result.returns, vec![7.0, 7.0, 7.0]);
}
