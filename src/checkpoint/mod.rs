//! Checkpoints: a folder holding the agent's weights and optimiser state (`model.bpk`,
//! `optimizer.json`, `rng.json`), the normaliser statistics (`normalizers.json`), the run's
//! resolved `config.toml` and `meta.json` (algorithm, env, sizes, step count); `last/` also
//! holds `resume.json`, the rest of what continuing the run needs (see [`ResumeState`]).
//! Written into a temporary folder and renamed into place, so a reader never sees half a
//! checkpoint.

mod resume;

pub use crate::run_dir::{EvalPoint, EvalRow, TimeBreakdown};
pub use resume::{LoopState, ResumeState};

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::agents::{Agent, AgentError};
use crate::config::{Config, ConfigError};
use crate::envs::{ActionSpace, EnvSpec};
use crate::normalize::{ObsNormalizer, RewardScaler};

/// Format version of the folder layout. Format 1 (before cinder's fused optimiser) held
/// burn-optim's state in `optimizer.bpk`: its weights still evaluate, render and export, but
/// training cannot resume from it.
pub const FORMAT: u32 = 2;

/// The oldest format whose weights and normalisers this cinder reads.
pub const OLDEST_READABLE_FORMAT: u32 = 1;

/// The file of a checkpoint holding its [`ResumeState`].
pub const RESUME_FILE: &str = "resume.json";

/// `meta.json`: what a checkpoint is of.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckpointMeta {
    /// Layout version ([`FORMAT`]).
    pub format: u32,
    /// "a2c" or "ppo".
    pub algo: String,
    /// Env id.
    pub env_id: String,
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// The env's action space (absent in checkpoints of cinder before discrete actions, which
    /// were all of Box envs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub action_space: Option<ActionSpace>,
    /// Env steps trained when written.
    pub env_steps: u64,
    /// Updates done when written.
    pub updates: u64,
    /// Version of cinder that wrote it.
    pub cinder_version: String,
}

impl CheckpointMeta {
    /// Reads `meta.json` of the checkpoint at `dir`.
    pub fn read(dir: &Path) -> Result<CheckpointMeta, CheckpointError> {
        let path = dir.join("meta.json");
        let text = std::fs::read_to_string(&path).map_err(|e| io_err(&path, e))?;
        serde_json::from_str(&text).map_err(|e| invalid(&path, e))
    }
}

/// `normalizers.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Normalizers {
    /// Observation statistics, if observation normalisation is on.
    pub obs: Option<ObsNormalizer>,
    /// Reward scaling state, if reward scaling is on.
    pub reward: Option<RewardScaler>,
}

/// Why a checkpoint could not be written or read.
#[derive(Debug)]
pub enum CheckpointError {
    /// A file or folder could not be read or written.
    Io { path: PathBuf, source: std::io::Error },
    /// A file is there but does not say what a checkpoint must (bad JSON, wrong format,
    /// normalisers that do not fit the config).
    Invalid { path: PathBuf, reason: String },
    /// Its `config.toml` is not a valid config.
    Config(ConfigError),
    /// The agent could not save or load its part.
    Agent(AgentError),
    /// The checkpoint does not fit what it is used with (another env or algorithm).
    Mismatch(String),
}

impl fmt::Display for CheckpointError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CheckpointError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            CheckpointError::Invalid { path, reason } => write!(f, "{}: {reason}", path.display()),
            CheckpointError::Config(e) => write!(f, "{e}"),
            CheckpointError::Agent(e) => write!(f, "{e}"),
            CheckpointError::Mismatch(e) => f.write_str(e),
        }
    }
}

impl std::error::Error for CheckpointError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            CheckpointError::Io { source, .. } => Some(source),
            CheckpointError::Config(e) => Some(e),
            CheckpointError::Agent(e) => Some(e),
            CheckpointError::Invalid { .. } | CheckpointError::Mismatch(_) => None,
        }
    }
}

impl From<AgentError> for CheckpointError {
    fn from(e: AgentError) -> Self {
        CheckpointError::Agent(e)
    }
}

fn io_err(path: &Path, source: std::io::Error) -> CheckpointError {
    CheckpointError::Io { path: path.to_path_buf(), source }
}

fn invalid(path: &Path, reason: impl fmt::Display) -> CheckpointError {
    CheckpointError::Invalid { path: path.to_path_buf(), reason: reason.to_string() }
}

/// Writes a checkpoint to `dir` atomically (replacing an older one there), with `resume`
/// as its [`RESUME_FILE`] if given.
pub fn save(
    dir: &Path,
    agent: &dyn Agent,
    meta: &CheckpointMeta,
    config: &Config,
    normalizers: &Normalizers,
    resume: Option<&ResumeState>,
) -> Result<(), CheckpointError> {
    stage(dir, agent, meta, config, normalizers, resume)?.commit()
}

/// A checkpoint written completely but not yet in place: the agent as it was when staged,
/// for a decision taken later (the training loop stages a `best/` candidate when an
/// evaluation starts and keeps it only if the evaluation's result is the best).
#[derive(Debug)]
#[must_use = "a staged checkpoint is committed or discarded"]
pub struct Staged {
    /// The temporary folder holding it (the one [`save`] writes into).
    tmp: PathBuf,
    /// Where it goes.
    dir: PathBuf,
}

/// Writes what [`save`] writes into a temporary folder beside `dir`, leaving `dir` as it is.
pub fn stage(
    dir: &Path,
    agent: &dyn Agent,
    meta: &CheckpointMeta,
    config: &Config,
    normalizers: &Normalizers,
    resume: Option<&ResumeState>,
) -> Result<Staged, CheckpointError> {
    let parent = dir.parent().unwrap_or(Path::new("."));
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    std::fs::create_dir_all(parent).map_err(|e| io_err(parent, e))?;
    let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(|e| io_err(&tmp, e))?;
    }
    std::fs::create_dir(&tmp).map_err(|e| io_err(&tmp, e))?;

    agent.save(&tmp)?;
    let write = |file: &str, text: String| {
        let path = tmp.join(file);
        std::fs::write(&path, text).map_err(|e| io_err(&path, e))
    };
    write("meta.json", serde_json::to_string_pretty(meta).expect("meta serialises"))?;
    write("normalizers.json", serde_json::to_string(normalizers).expect("normalizers serialise"))?;
    write("config.toml", config.to_toml())?;
    if let Some(state) = resume {
        let json = serde_json::to_string(state).map_err(|e| invalid(&tmp.join(RESUME_FILE), e))?;
        write(RESUME_FILE, json)?;
    }
    Ok(Staged { tmp, dir: dir.to_path_buf() })
}

impl Staged {
    /// Moves the checkpoint into place, replacing an older one there.
    pub fn commit(self) -> Result<(), CheckpointError> {
        let Staged { tmp, dir } = self;
        let parent = dir.parent().unwrap_or(Path::new("."));
        let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        // rename(2) cannot replace a non-empty folder: move the old one aside first.
        let old = parent.join(format!(".{name}.old-{}", std::process::id()));
        if dir.exists() {
            std::fs::rename(&dir, &old).map_err(|e| io_err(&dir, e))?;
        }
        std::fs::rename(&tmp, &dir).map_err(|e| io_err(&dir, e))?;
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(|e| io_err(&old, e))?;
        }
        Ok(())
    }

    /// Removes the checkpoint, leaving whatever is in place.
    pub fn discard(self) -> Result<(), CheckpointError> {
        std::fs::remove_dir_all(&self.tmp).map_err(|e| io_err(&self.tmp, e))
    }
}

/// Puts back a checkpoint whose [`save`] was interrupted between its two renames (e.g. by a
/// second Ctrl-C), which leaves no `dir` but the new version as `.NAME.tmp-PID` and the old one
/// as `.NAME.old-PID`. The old folder is only moved aside once the new one is complete, so the
/// new one wins when both are there. Returns whether anything was restored. Only for the
/// writer's side (resuming): a reader could race a save in progress.
pub fn recover_interrupted_save(dir: &Path) -> Result<bool, CheckpointError> {
    if dir.exists() {
        return Ok(false);
    }
    let parent = dir.parent().unwrap_or(Path::new("."));
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Ok(false);
    };
    let old_prefix = format!(".{name}.old-");
    let mut olds: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(&old_prefix))
        .map(|e| e.path())
        .collect();
    olds.sort();
    let Some(old) = olds.pop() else {
        return Ok(false);
    };
    let pid = old.file_name().unwrap_or_default().to_string_lossy()[old_prefix.len()..].to_string();
    let new = parent.join(format!(".{name}.tmp-{pid}"));
    if new.is_dir() {
        std::fs::rename(&new, dir).map_err(|e| io_err(dir, e))?;
        std::fs::remove_dir_all(&old).map_err(|e| io_err(&old, e))?;
    } else {
        std::fs::rename(&old, dir).map_err(|e| io_err(dir, e))?;
    }
    Ok(true)
}

/// Removes checkpoints [`stage`]d beside `dir` and neither committed nor discarded (their
/// process quit at once), after putting back a commit interrupted between its renames (see
/// [`recover_interrupted_save`]). Only for the writer's side, as that.
pub fn remove_staged(dir: &Path) -> Result<(), CheckpointError> {
    recover_interrupted_save(dir)?;
    let parent = dir.parent().unwrap_or(Path::new("."));
    let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Ok(());
    };
    let tmp_prefix = format!(".{name}.tmp-");
    for entry in entries.filter_map(|e| e.ok()) {
        if entry.file_name().to_string_lossy().starts_with(&tmp_prefix) {
            let path = entry.path();
            std::fs::remove_dir_all(&path).map_err(|e| io_err(&path, e))?;
        }
    }
    Ok(())
}

/// The normalisers must be those the config asks for, of the checkpoint's sizes.
fn check_normalizers(
    n: &Normalizers,
    meta: &CheckpointMeta,
    config: &Config,
) -> Result<(), String> {
    if n.obs.is_some() != config.train.normalize_obs {
        return Err(format!(
            "observation statistics are {}, but config.toml has train.normalize_obs = {}",
            if n.obs.is_some() { "present" } else { "missing" },
            config.train.normalize_obs
        ));
    }
    if n.reward.is_some() != config.train.normalize_reward {
        return Err(format!(
            "reward statistics are {}, but config.toml has train.normalize_reward = {}",
            if n.reward.is_some() { "present" } else { "missing" },
            config.train.normalize_reward
        ));
    }
    if let Some(obs) = &n.obs {
        let (m, v) = (obs.rms.mean.len(), obs.rms.var.len());
        if m != meta.obs_dim || v != meta.obs_dim {
            return Err(format!(
                "observation statistics have {m} means and {v} variances for obs_dim = {}",
                meta.obs_dim
            ));
        }
    }
    if let Some(reward) = &n.reward
        && (reward.rms.mean.len() != 1 || reward.rms.var.len() != 1)
    {
        return Err("reward statistics must hold one mean and one variance".into());
    }
    Ok(())
}

/// A checkpoint's description files, read and checked (weights are loaded by [`Agent::load`]).
#[derive(Debug, Clone)]
pub struct Checkpoint {
    /// Its folder.
    pub dir: PathBuf,
    /// `meta.json`.
    pub meta: CheckpointMeta,
    /// `config.toml`.
    pub config: Config,
    /// `normalizers.json`.
    pub normalizers: Normalizers,
}

impl Checkpoint {
    /// Reads the description files of the checkpoint at `dir`.
    pub fn open(dir: &Path) -> Result<Checkpoint, CheckpointError> {
        if !dir.join("meta.json").is_file() {
            return Err(invalid(
                dir,
                "not a checkpoint (no meta.json; expected a folder such as RUN/last, RUN/best or RUN/checkpoints/step_N)",
            ));
        }
        let read = |file: &str| {
            let path = dir.join(file);
            std::fs::read_to_string(&path).map_err(|e| io_err(&path, e))
        };
        let meta = CheckpointMeta::read(dir)?;
        if !(OLDEST_READABLE_FORMAT..=FORMAT).contains(&meta.format) {
            return Err(invalid(
                dir,
                format!(
                    "checkpoint format {} is not supported (this cinder reads \
                     {OLDEST_READABLE_FORMAT} to {FORMAT})",
                    meta.format
                ),
            ));
        }
        let config_path = dir.join("config.toml");
        // A run on a user's env has an id cinder does not know: that is not checked here.
        let config = Config::parse(&read("config.toml")?, &config_path.display().to_string(), &[])
            .map_err(CheckpointError::Config)?;
        let normalizers_path = dir.join("normalizers.json");
        let normalizers: Normalizers = serde_json::from_str(&read("normalizers.json")?)
            .map_err(|e| invalid(&normalizers_path, e))?;
        check_normalizers(&normalizers, &meta, &config)
            .map_err(|problem| invalid(&normalizers_path, problem))?;
        Ok(Checkpoint { dir: dir.to_path_buf(), meta, config, normalizers })
    }

    /// Checks that the checkpoint is of an env like `spec` (same id, sizes and action space).
    pub fn check_env(&self, spec: &EnvSpec) -> Result<(), CheckpointError> {
        let meta = &self.meta;
        let space = meta.action_space.as_ref().map(ToString::to_string);
        let space_fits = space.as_ref().is_none_or(|s| *s == spec.action_space.to_string());
        if (meta.env_id.as_str(), meta.obs_dim, meta.act_dim)
            == (spec.id.as_str(), spec.obs_dim, spec.act_dim())
            && space_fits
        {
            return Ok(());
        }
        let space = space.unwrap_or_else(|| format!("{} action values", meta.act_dim));
        Err(CheckpointError::Mismatch(format!(
            "{} is for {} ({} observation values → {space}), the envs given are {} ({} \
             observation values → {})",
            self.dir.display(),
            meta.env_id,
            meta.obs_dim,
            spec.id,
            spec.obs_dim,
            spec.action_space
        )))
    }

    /// The built-in agent its config names, for an env like `spec`, with the checkpoint's
    /// weights, optimiser state and RNGs loaded.
    pub fn load_agent(&self, spec: &EnvSpec) -> Result<Box<dyn Agent>, CheckpointError> {
        self.check_env(spec)?;
        let mut agent = self.config.agent.build(spec, &self.config.nn, self.config.train.seed);
        agent.load(&self.dir)?;
        Ok(agent)
    }

    /// Reads the checkpoint's [`RESUME_FILE`].
    pub fn resume_state(&self) -> Result<ResumeState, CheckpointError> {
        let path = self.dir.join(RESUME_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => invalid(
                &path,
                "missing, so this checkpoint cannot be resumed (its env does not support \
                 snapshots, or it was not written as a run's last/)",
            ),
            _ => io_err(&path, e),
        })?;
        serde_json::from_str(&text).map_err(|e| invalid(&path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("cinder-recover-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn folder_with(path: &Path, text: &str) {
        std::fs::create_dir_all(path).unwrap();
        std::fs::write(path.join("meta.json"), text).unwrap();
    }

    #[test]
    fn an_interrupted_save_is_put_back() {
        // Interrupted between the renames: the new version wins, the old one goes.
        let first = scratch("both");
        let run = first.clone();
        folder_with(&run.join(".last.old-42"), "old");
        folder_with(&run.join(".last.tmp-42"), "new");
        assert!(recover_interrupted_save(&run.join("last")).unwrap());
        assert_eq!(std::fs::read_to_string(run.join("last/meta.json")).unwrap(), "new");
        assert!(!run.join(".last.old-42").exists() && !run.join(".last.tmp-42").exists());

        // Only the old one (another PID's unfinished temp folder is not taken).
        let run = scratch("old");
        folder_with(&run.join(".last.old-7"), "old");
        folder_with(&run.join(".last.tmp-8"), "unfinished");
        assert!(recover_interrupted_save(&run.join("last")).unwrap());
        assert_eq!(std::fs::read_to_string(run.join("last/meta.json")).unwrap(), "old");

        // Nothing to do when the checkpoint is there, or was never written.
        assert!(!recover_interrupted_save(&run.join("last")).unwrap());
        assert!(!recover_interrupted_save(&run.join("best")).unwrap());
        for dir in [first, run] {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
}
