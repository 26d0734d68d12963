//! Run configuration: one serde struct per TOML section, unknown keys rejected, every field
//! defaulted and validated with an error that names the key, the value and the allowed range.
//!
//! ```toml
//! [env]      # which environment, how many copies
//! [agent]    # algo = "a2c" | "ppo", then that algorithm's hyper-parameters
//! [nn]       # actor and critic networks
//! [train]    # seed, budget, normalisation, checkpoints
//! [eval]     # evaluation cadence and episodes
//! ```

use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};

mod reference;

pub use reference::{reference_markdown, reference_toml};

pub use crate::agents::AgentConfig;
pub use crate::checks::{Checks, ConfigError};
use crate::envs::{EnvError, REGISTRY};
use crate::nn::NetConfig;

/// A whole run's configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Environment section.
    pub env: EnvConfig,
    /// Algorithm section.
    pub agent: AgentConfig,
    /// Network section.
    pub nn: NetConfig,
    /// Training-loop section.
    pub train: TrainConfig,
    /// Evaluation section.
    pub eval: EvalConfig,
}

/// `[env]`: the environment and its copies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// Gymnasium id. With `backend = "cinder"`: one of [`crate::envs::REGISTRY`]
    /// ("Pendulum-v1", "Walker2d-v4", ...); with `"gymnasium"`: any id `gymnasium.make` takes,
    /// `module:Env-v0` included.
    pub id: String,
    /// Who runs the env: "cinder" (its own ports, bit for bit with Gymnasium 1.1.1) or
    /// "gymnasium" (Gymnasium itself, in Python worker processes, one per copy).
    pub backend: EnvBackend,
    /// With `backend = "gymnasium"`: the Python interpreter that has gymnasium and the env's
    /// packages, e.g. ".venv/bin/python" (relative to the working directory). Unset: `python3`
    /// on the PATH.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub python: Option<std::path::PathBuf>,
    /// With `backend = "gymnasium"`: seconds a worker may take to answer one request (a
    /// reset, a step) before it is stopped and the run ends with an error. Making the env gets
    /// at least 120 s (imports are slow on a busy machine).
    pub python_timeout: f64,
    /// Env copies stepped as one batch.
    pub n_envs: usize,
    /// Threads stepping the copies (0 = all available cores). Training's evaluation copies,
    /// stepped beside training, get those the training copies leave (at least one).
    pub threads: usize,
    /// The env's constructor arguments, with Gymnasium's names and defaults (e.g.
    /// `terminate_when_unhealthy = false` for Walker2d-v5): an unknown name is an error listing
    /// the ones the env takes. Empty: Gymnasium's defaults.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    #[schemars(with = "serde_json::Map<String, serde_json::Value>")]
    pub kwargs: crate::envs::EnvKwargs,
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            id: "Pendulum-v1".into(),
            backend: EnvBackend::Cinder,
            python: None,
            python_timeout: 60.0,
            n_envs: 8,
            threads: 1,
            kwargs: Default::default(),
        }
    }
}

/// `env.backend`: who runs the env.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum EnvBackend {
    /// cinder's own ports ([`crate::envs::REGISTRY`]).
    #[default]
    Cinder,
    /// Gymnasium in Python worker processes ([`crate::envs::gymnasium`], the `gymnasium`
    /// feature).
    Gymnasium,
}

impl EnvConfig {
    /// `n` copies of the env, with its constructor arguments.
    pub fn make_copies(&self, n: usize) -> Result<Vec<Box<dyn crate::envs::Env>>, EnvError> {
        match self.backend {
            EnvBackend::Cinder => crate::envs::make_many_with(&self.id, &self.kwargs, n),
            #[cfg(feature = "gymnasium")]
            EnvBackend::Gymnasium => {
                crate::envs::gymnasium::GymnasiumEnv::make_many(&self.gymnasium_source(), n)
            }
            #[cfg(not(feature = "gymnasium"))]
            EnvBackend::Gymnasium => {
                Err(EnvError::FeatureDisabled { id: self.id.clone(), feature: "gymnasium" })
            }
        }
    }

    /// What a Gymnasium worker runs, for `backend = "gymnasium"`.
    #[cfg(feature = "gymnasium")]
    pub fn gymnasium_source(&self) -> crate::envs::gymnasium::GymnasiumSource {
        crate::envs::gymnasium::GymnasiumSource {
            python: self.python.clone().unwrap_or_else(|| "python3".into()),
            id: self.id.clone(),
            kwargs: self.kwargs.clone(),
            // A bad value is refused by validation; unchecked, it means no limit.
            timeout: std::time::Duration::try_from_secs_f64(self.python_timeout)
                .unwrap_or(std::time::Duration::MAX),
        }
    }

    /// The number of stepping threads, with 0 resolved to the available cores.
    pub fn resolved_threads(&self) -> usize {
        if self.threads == 0 {
            std::thread::available_parallelism().map_or(1, usize::from)
        } else {
            self.threads
        }
    }
}

/// `[train]`: the training loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Seed of every random stream of the run (envs, init, sampling, shuffling).
    pub seed: u64,
    /// Environment steps (summed over copies) to train for.
    pub total_steps: u64,
    /// Normalise observations by running mean and variance (clipped to ±10).
    pub normalize_obs: bool,
    /// Scale rewards by the running std of the discounted return (clipped to ±10).
    pub normalize_reward: bool,
    /// Env steps at which to keep a checkpoint under `checkpoints/step_<N>/`.
    pub checkpoint_steps: Vec<u64>,
    /// Evaluation return that counts as solved; `summary.json` records when it is first reached.
    pub target_return: Option<f64>,
    /// Log a `train.csv` row every this many updates.
    pub log_every: usize,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            seed: 0,
            total_steps: 200_000,
            normalize_obs: true,
            normalize_reward: true,
            checkpoint_steps: Vec::new(),
            target_return: None,
            log_every: 1,
        }
    }
}

/// `[eval]`: deterministic evaluation on separate env copies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct EvalConfig {
    /// Evaluate every this many env steps (0 = only at the end).
    pub every: u64,
    /// Episodes per evaluation, each on its own env copy with its own seed.
    pub episodes: usize,
    /// Play each evaluation on a thread of its own, beside the training up to the next
    /// evaluation point (false: on the training thread, with all of `env.threads`). Results
    /// are the same either way; off can be faster where two busy cores slow each other down
    /// (docs/benchmarks.md).
    pub background: bool,
}

impl Default for EvalConfig {
    fn default() -> Self {
        EvalConfig { every: 10_000, episodes: 20, background: true }
    }
}

impl Config {
    /// Reads `path`, applies `overrides` (`section.key=value`, value in TOML syntax or a bare
    /// string), and validates the result.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Config, ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ConfigError::Read { path: path.to_path_buf(), reason: e.to_string() })?;
        Config::from_toml_str(&text, &path.display().to_string(), overrides)
    }

    /// Parses `text` (named `source` in errors), applies `overrides` and validates, `env.id`
    /// included: it must name a built-in env.
    pub fn from_toml_str(
        text: &str,
        source: &str,
        overrides: &[String],
    ) -> Result<Config, ConfigError> {
        let config = Config::parse(text, source, overrides)?;
        config.check_builtin_env(source)?;
        Ok(config)
    }

    /// As [`Config::from_toml_str`], for a run on an env defined outside cinder: `env.id` may
    /// be any name.
    pub fn parse(text: &str, source: &str, overrides: &[String]) -> Result<Config, ConfigError> {
        let mut table: toml::Table =
            toml::from_str(text).map_err(|e| parse_error(source, text, &e))?;
        // Parsed straight from the text first, so that a bad key in the file gets its line.
        let mut config: Config = toml::from_str(text).map_err(|e| parse_error(source, text, &e))?;
        if !overrides.is_empty() {
            for arg in overrides {
                apply_override(&mut table, arg)?;
            }
            config = Config::deserialize(toml::Value::Table(table)).map_err(|e| {
                let message = format!("with --set {}: {}", overrides.join(" --set "), one_line(&e));
                ConfigError::Parse { source: source.to_string(), line: None, message }
            })?;
        }
        config.validate(source)?;
        Ok(config)
    }

    /// The resolved configuration as TOML (what a run directory's `config.toml` holds), with
    /// every key: unset optional ones as comments.
    pub fn to_toml(&self) -> String {
        reference::resolved_toml(self)
    }

    /// Checks that `env.id` names a built-in env ([`crate::envs::make_many`] builds it) and
    /// that the env takes `env.kwargs`.
    pub fn check_builtin_env(&self, source: &str) -> Result<(), ConfigError> {
        if self.env.backend == EnvBackend::Gymnasium {
            // Gymnasium checks its own ids and arguments, when the workers make the env.
            return Ok(());
        }
        let mut env = Checks::new(source, "env");
        // Every registered id: one whose cargo feature is off fails later, saying so.
        let ids: Vec<&str> = REGISTRY.iter().map(|entry| entry.id).collect();
        env.check(ids.contains(&self.env.id.as_str()), "id", &self.env.id, &ids.join(", "));
        env.into_result()?;
        // No copies: the arguments are parsed and checked (a MuJoCo env's model loaded).
        match crate::envs::make_many_with(&self.env.id, &self.env.kwargs, 0) {
            Err(crate::envs::EnvError::BadKwargs(message)) => {
                Err(ConfigError::Parse { source: source.to_string(), line: None, message })
            }
            _ => Ok(()),
        }
    }

    /// Checks every range but whether `env.id` is a built-in env; the first problem is
    /// returned.
    pub fn validate(&self, source: &str) -> Result<(), ConfigError> {
        match self.run_checks(source).0.into_iter().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Each checked key (`section.key`) with its allowed range, as validation enforces it for
    /// this config's algorithm.
    pub fn allowed_ranges(&self) -> Vec<(String, String)> {
        self.run_checks("").1
    }

    /// Every section's checks: the problems found, and each key's allowed range.
    fn run_checks(&self, source: &str) -> (Vec<ConfigError>, Vec<(String, String)>) {
        let (mut errors, mut ranges) = (Vec::new(), Vec::new());

        let mut env = Checks::new(source, "env");
        env.check(self.env.n_envs >= 1, "n_envs", self.env.n_envs, ">= 1");
        let timeout = self.env.python_timeout;
        env.check(timeout > 0.0 && timeout.is_finite(), "python_timeout", timeout, "> 0 seconds");
        let bridged = self.env.backend == EnvBackend::Gymnasium;
        let python = self.env.python.as_ref().map(|p| p.display().to_string());
        env.check(
            bridged || python.is_none(),
            "python",
            python.unwrap_or_default(),
            "unset unless backend = \"gymnasium\"",
        );
        env.finish(&mut errors, &mut ranges);

        let mut agent = Checks::new(source, "agent");
        self.agent.algo_config().validate(&mut agent, self.env.n_envs);
        agent.finish(&mut errors, &mut ranges);

        let mut nn = Checks::new(source, "nn");
        self.nn.validate(&mut nn);
        nn.finish(&mut errors, &mut ranges);

        let mut train = Checks::new(source, "train");
        train.check(self.train.total_steps >= 1, "total_steps", self.train.total_steps, ">= 1");
        train.check(self.train.log_every >= 1, "log_every", self.train.log_every, ">= 1");
        train.check(
            self.train.checkpoint_steps.iter().all(|&s| s >= 1),
            "checkpoint_steps",
            &self.train.checkpoint_steps,
            "env steps >= 1",
        );
        if let Some(t) = self.train.target_return {
            train.check(t.is_finite(), "target_return", t, "a finite number");
        }
        train.finish(&mut errors, &mut ranges);

        let mut eval = Checks::new(source, "eval");
        eval.check(self.eval.episodes >= 1, "episodes", self.eval.episodes, ">= 1");
        eval.finish(&mut errors, &mut ranges);

        (errors, ranges)
    }
}

/// Turns a TOML error into one line with its line number.
fn parse_error(source: &str, text: &str, e: &toml::de::Error) -> ConfigError {
    let message = one_line(&e.message());
    // Inside `[agent]` (an internally tagged enum) serde loses the key's position: find an
    // unknown key's own line instead.
    let unknown_key_line = message
        .strip_prefix("unknown field `")
        .and_then(|rest| rest.split('`').next())
        .and_then(|key| {
            text.lines().position(|l| {
                l.trim_start().strip_prefix(key).is_some_and(|r| r.trim_start().starts_with('='))
            })
        })
        .map(|i| i + 1);
    let span_line = e.span().map(|span| text[..span.start.min(text.len())].lines().count().max(1));
    ConfigError::Parse { source: source.to_string(), line: unknown_key_line.or(span_line), message }
}

/// Serde's multi-line messages folded into one line.
fn one_line(e: &impl fmt::Display) -> String {
    e.to_string().split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Applies `section.key=value` to the parsed table.
fn apply_override(table: &mut toml::Table, arg: &str) -> Result<(), ConfigError> {
    let bad =
        |reason: &str| ConfigError::BadOverride { arg: arg.to_string(), reason: reason.into() };
    let (key, raw) = arg.split_once('=').ok_or_else(|| bad("expected section.key=value"))?;
    let (section, field) =
        key.trim().split_once('.').ok_or_else(|| bad("expected section.key=value"))?;
    if section.is_empty() || field.is_empty() || field.contains('.') {
        return Err(bad("expected section.key=value"));
    }
    // A value is TOML (`3e-4`, `true`, `[1, 2]`, `"x"`); anything else is taken as a string.
    let raw = raw.trim();
    let value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()));
    let entry =
        table.entry(section.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let toml::Value::Table(section_table) = entry else {
        return Err(bad(&format!("{section} is not a section")));
    };
    section_table.insert(field.to_string(), value);
    Ok(())
}

/// A comma-separated list of override values (a sweep's `--grid`, a study's `choice:`), each
/// trimmed: commas inside brackets, braces or quotes belong to the value (`[64,64],[256,256]`).
pub fn split_values(list: &str) -> Vec<String> {
    let (mut pieces, mut current, mut depth, mut quote) = (Vec::new(), String::new(), 0i32, None);
    for c in list.chars() {
        match (c, quote) {
            ('"' | '\'', None) => quote = Some(c),
            (q, Some(open)) if q == open => quote = None,
            ('[' | '{', None) => depth += 1,
            (']' | '}', None) => depth -= 1,
            (',', None) if depth == 0 => {
                pieces.push(std::mem::take(&mut current).trim().to_string());
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    pieces.push(current.trim().to_string());
    pieces
}
