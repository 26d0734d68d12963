//! Hyper-parameter search (the `tune` feature): a study samples config values from a search
//! space ([`space`]) with TPE ([`sampler`]), trains each trial's seeds as ordinary runs,
//! scores them by their evaluations ([`objective`]), stops poor trials early ([`pruner`]) and
//! keeps everything in a database behind the [`storage::Storage`] trait ([`sqlite`] on one
//! machine, [`postgres`] for workers on several); [`study`] runs it with several workers, in
//! one process or many.
//!
//! A study from Rust, as `cinder tune` runs it (`no_run`: it trains 20 trials):
//!
//! ```no_run
//! use std::path::Path;
//! use cinder::tune::{Objective, Pruner, StudyOptions, StudySettings, open_storage, run_study, space};
//!
//! let base = std::fs::read_to_string("configs/ppo_pendulum_no_sde.toml")?;
//! let args = ["agent.lr=loguniform:1e-4:3e-3".to_string()];
//! let space = space::parse_space(&args, &[])?;
//! space::validate_space(&base, "configs/ppo_pendulum_no_sde.toml", &[], &space)?;
//! let settings = StudySettings {
//!     cinder_version: env!("CARGO_PKG_VERSION").into(),
//!     base_config_path: "configs/ppo_pendulum_no_sde.toml".into(),
//!     base_config: base,
//!     space,
//!     seeds: vec![0, 1],
//!     total_steps: 40_000,
//!     stop_after_steps: None,
//!     objective: Objective::Final,
//!     pruner: Pruner::parse("median")?,
//!     sampler_seed: 0,
//!     n_startup_trials: 10,
//! };
//! let dir = Path::new("runs/tune-from-rust");
//! std::fs::create_dir_all(dir)?;
//! let storage = open_storage("runs/tune-from-rust/study.sqlite")?;
//! if storage.settings()?.is_none() {
//!     storage.create_study(&settings)?;
//! }
//! let options = StudyOptions { n_trials: 20, jobs: 2, ..StudyOptions::default() };
//! run_study(dir, storage.as_ref(), &settings, &options)?;
//! let trials = storage.trials()?;
//! println!("best: {:?}", cinder::tune::best_trial(&trials).map(|t| &t.params));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
pub mod objective;
pub mod postgres;
pub mod pruner;
pub mod sampler;
pub mod settings;
pub mod space;
pub mod sqlite;
pub mod storage;
pub mod study;
pub mod trial;

use std::fmt;

pub use objective::Objective;
pub use postgres::PostgresStorage;
pub use pruner::Pruner;
pub use settings::StudySettings;
pub use space::{Dist, Param};
pub use sqlite::SqliteStorage;
pub use storage::{Storage, StorageError};
pub use study::{BEST_FILE, StudyOptions, best_trial, run_study};
pub use trial::{Trial, TrialState};

/// The database file in a study's folder.
pub const DATABASE_FILE: &str = "study.sqlite";

/// Opens the study database at `location`: a PostgreSQL URL (`postgres://…` or
/// `postgresql://…`), or else an SQLite file (an optional `sqlite:` prefix is dropped).
pub fn open_storage(location: &str) -> Result<Box<dyn Storage>, StorageError> {
    if location.starts_with("postgres://") || location.starts_with("postgresql://") {
        return Ok(Box::new(PostgresStorage::open(location)?));
    }
    let path = location.strip_prefix("sqlite:").unwrap_or(location);
    Ok(Box::new(SqliteStorage::open(std::path::Path::new(path))?))
}

/// A study that cannot go on, as one line.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneError(pub String);

impl fmt::Display for TuneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for TuneError {}

impl From<StorageError> for TuneError {
    fn from(e: StorageError) -> Self {
        TuneError(e.0)
    }
}
