//! Range checks of config sections and the error they produce: kept apart from [`crate::config`]
//! so that each section's owner (agents, networks) validates its own keys without a module cycle.

use std::fmt;
use std::path::PathBuf;

/// A configuration problem, said in one line.
#[derive(Debug, Clone, PartialEq)]
pub enum ConfigError {
    /// The file could not be read.
    Read { path: PathBuf, reason: String },
    /// TOML syntax or type error.
    Parse { source: String, line: Option<usize>, message: String },
    /// A `--set` override that is not `section.key=value`.
    BadOverride { arg: String, reason: String },
    /// Sizes whose buffers cannot fit in the memory available.
    TooLarge { what: String, need_bytes: u64, available_bytes: u64 },
    /// A value outside its allowed range.
    Invalid { source: String, key: String, value: String, allowed: String },
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::Read { path, reason } => write!(f, "{}: {reason}", path.display()),
            ConfigError::Parse { source, line: Some(line), message } => {
                write!(f, "{source}:{line}: {message}")
            }
            ConfigError::Parse { source, line: None, message } => write!(f, "{source}: {message}"),
            ConfigError::BadOverride { arg, reason } => write!(f, "--set {arg:?}: {reason}"),
            ConfigError::TooLarge { what, need_bytes, available_bytes } => {
                let gib = |b: &u64| *b as f64 / (1u64 << 30) as f64;
                write!(
                    f,
                    "{what} need about {:.1} GiB of buffers, more than the {:.1} GiB of memory \
                     available; use fewer env copies or a shorter n_steps",
                    gib(need_bytes),
                    gib(available_bytes)
                )
            }
            ConfigError::Invalid { source, key, value, allowed } => {
                write!(f, "{source}: {key} = {value} is not allowed (allowed: {allowed})")
            }
        }
    }
}

impl std::error::Error for ConfigError {}

/// Collects range checks for one section; `check` records a failure, and every key's allowed
/// range (which the config reference prints, so that it says what validation enforces).
pub struct Checks<'a> {
    source: &'a str,
    section: &'a str,
    errors: Vec<ConfigError>,
    ranges: Vec<(String, String)>,
}

impl<'a> Checks<'a> {
    /// Checks for keys of `[section]` read from `source`.
    pub fn new(source: &'a str, section: &'a str) -> Self {
        Checks { source, section, errors: Vec::new(), ranges: Vec::new() }
    }

    /// Records an error for `key` unless `ok`.
    pub fn check(&mut self, ok: bool, key: &str, value: impl fmt::Debug, allowed: &str) {
        self.ranges.push((format!("{}.{key}", self.section), allowed.to_string()));
        if !ok {
            self.errors.push(ConfigError::Invalid {
                source: self.source.to_string(),
                key: format!("{}.{key}", self.section),
                value: format!("{value:?}"),
                allowed: allowed.to_string(),
            });
        }
    }

    /// The first problem recorded, if any.
    pub fn into_result(self) -> Result<(), ConfigError> {
        match self.errors.into_iter().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    pub(crate) fn finish(self, all: &mut Vec<ConfigError>, ranges: &mut Vec<(String, String)>) {
        all.extend(self.errors);
        ranges.extend(self.ranges);
    }
}
