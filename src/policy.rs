//! A trained policy loaded from a checkpoint, for deployment and evaluation: raw observations
//! in (normalised with the run's frozen statistics), actions out.

use std::path::Path;

use crate::agents::Agent;
use crate::checkpoint::{Checkpoint, CheckpointError};
use crate::envs::{EnvError, EnvSpec, VecEnv, make_many};
use crate::eval::{EvalResult, evaluate};

/// The agent of a checkpoint with its observation normaliser.
pub struct Policy {
    checkpoint: Checkpoint,
    spec: EnvSpec,
    agent: Box<dyn Agent>,
}

impl Policy {
    /// Loads the checkpoint at `dir` (`RUN/best`, `RUN/last`, `RUN/checkpoints/step_N`) of a
    /// run on a built-in env.
    pub fn load(dir: &Path) -> Result<Policy, CheckpointError> {
        let checkpoint = Checkpoint::open(dir)?;
        let id = &checkpoint.meta.env_id;
        let env = make_many(id, 1).map_err(|e| {
            CheckpointError::Mismatch(format!(
                "{}: its env {id} cannot be built here ({e}); for an env of your own, use \
                 Policy::load_for with its spec",
                dir.display()
            ))
        })?;
        let spec = env[0].spec().clone();
        Self::from_checkpoint(checkpoint, spec)
    }

    /// Loads the checkpoint at `dir` of a run on an env like `spec` (e.g. one defined outside
    /// cinder).
    pub fn load_for(dir: &Path, spec: &EnvSpec) -> Result<Policy, CheckpointError> {
        Self::from_checkpoint(Checkpoint::open(dir)?, spec.clone())
    }

    fn from_checkpoint(checkpoint: Checkpoint, spec: EnvSpec) -> Result<Policy, CheckpointError> {
        let agent = checkpoint.load_agent(&spec)?;
        Ok(Policy { checkpoint, spec, agent })
    }

    /// Actions `[n, act_dim]` for raw observations `[n, obs_dim]`: the policy's mean if
    /// `deterministic`, else samples from it. Actions are not clipped (the env clips them).
    pub fn act(&mut self, obs: &[f64], deterministic: bool) -> Result<Vec<f64>, EnvError> {
        let obs_dim = self.spec.obs_dim;
        if obs.is_empty() || !obs.len().is_multiple_of(obs_dim) {
            return Err(EnvError::BadState(format!(
                "{} observation values are not a batch of {} observations of {obs_dim}",
                obs.len(),
                self.spec.id
            )));
        }
        let policy_obs: Vec<f32> = match &self.checkpoint.normalizers.obs {
            Some(norm) => norm.normalize(obs),
            None => obs.iter().map(|&x| x as f32).collect(),
        };
        Ok(self.agent.act(&policy_obs, deterministic).actions.into_iter().map(f64::from).collect())
    }

    /// Plays one deterministic episode on every copy of `venv`, reset from `seed`, as a run's
    /// own evaluations do.
    pub fn evaluate(&mut self, venv: &mut VecEnv, seed: u64) -> Result<EvalResult, EnvError> {
        let norm = self.checkpoint.normalizers.obs.as_ref();
        evaluate(self.agent.as_mut(), venv, norm, seed)
    }

    /// The checkpoint it was loaded from.
    pub fn checkpoint(&self) -> &Checkpoint {
        &self.checkpoint
    }

    /// The env it acts in.
    pub fn spec(&self) -> &EnvSpec {
        &self.spec
    }
}
