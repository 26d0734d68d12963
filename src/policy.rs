//! A trained policy loaded from a checkpoint, for deployment and evaluation: raw observations
//! in (normalised with the run's frozen statistics), actions out.

use std::path::Path;

use crate::agents::Agent;
use crate::checkpoint::{Checkpoint, CheckpointError};
use crate::envs::{EnvError, EnvSpec, VecEnv};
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
        let env = checkpoint.config.env.make_copies(1).map_err(|e| {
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

    /// Actions `[n, act_dim]` for raw observations `[n, obs_dim]`: the policy's mode if
    /// `deterministic`, else samples from it. Box actions are not clipped (the env clips
    /// them); discrete ones are each component's index `0..n` (the env's action is
    /// `start + index`). For an env that gives action masks, `masks` holds one per
    /// observation (`[n, Σ nvec]`, `true` = allowed), and masked actions are never chosen.
    /// A gSDE policy samples as in a rollout: one exploration matrix per row, held until
    /// `sde_sample_freq` calls have used it (with -1, for as long as the batch size stays).
    pub fn act(
        &mut self,
        obs: &[f64],
        masks: Option<&[bool]>,
        deterministic: bool,
    ) -> Result<Vec<f64>, EnvError> {
        let obs_dim = self.spec.obs_dim;
        if obs.is_empty() || !obs.len().is_multiple_of(obs_dim) {
            return Err(EnvError::BadState(format!(
                "{} observation values are not a batch of {} observations of {obs_dim}",
                obs.len(),
                self.spec.id
            )));
        }
        if let Some(masks) = masks {
            self.check_masks(masks, obs.len() / obs_dim)?;
        }
        let policy_obs: Vec<f32> = match &self.checkpoint.normalizers.obs {
            Some(norm) => norm.normalize(obs),
            None => obs.iter().map(|&x| x as f32).collect(),
        };
        let step = self.agent.act(&policy_obs, masks, deterministic);
        Ok(step.actions.into_iter().map(f64::from).collect())
    }

    /// Checks a batch of `rows` action masks against the env's space.
    fn check_masks(&self, masks: &[bool], rows: usize) -> Result<(), EnvError> {
        let space = &self.spec.action_space;
        let bad = |slot: usize, detail: String| EnvError::BadMask {
            env_id: self.spec.id.clone(),
            slot,
            detail,
        };
        let width = space.mask_len().ok_or_else(|| bad(0, format!("{space} takes no mask")))?;
        if masks.len() != rows * width {
            let detail = format!("{} mask entries for {rows} observations of {space}", masks.len());
            return Err(bad(0, detail));
        }
        for (row, mask) in masks.chunks(width).enumerate() {
            space.check_mask(mask).map_err(|detail| bad(row, detail))?;
        }
        Ok(())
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
