//! Hyper-parameter search (the `tune` feature): a study samples config values from a search
//! space ([`space`]) with TPE ([`sampler`]), trains each trial's seeds as ordinary runs,
//! scores them by their evaluations ([`objective`]), stops poor trials early ([`pruner`]) and
//! keeps everything in a database behind the [`storage::Storage`] trait ([`sqlite`] on one
//! machine, [`postgres`] for workers on several); [`study`] runs it with several workers, in
//! one process or many.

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
