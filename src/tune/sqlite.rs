//! The study database as an SQLite file (`DIR/study.sqlite`, in WAL mode so that readers such
//! as `--status` never wait for a writer): the settings as key/value rows, one row per trial,
//! its parameters and its intermediate values. Every call is one transaction; a trial is
//! claimed in an `IMMEDIATE` one, so that two workers (threads here, processes later) never
//! take the same number.

use std::path::Path;
use std::sync::Mutex;

use rusqlite::{Connection, TransactionBehavior, params};

use super::settings::StudySettings;
use super::storage::{
    Running, Storage, StorageError, TrialEnd, assemble, settings_from_rows, settings_rows,
    state_named,
};
use super::trial::{ParamValue, Report, Trial};

const SCHEMA: &str = "
CREATE TABLE IF NOT EXISTS study_settings (
    key TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS trials (
    number INTEGER PRIMARY KEY,
    state TEXT NOT NULL CHECK (state IN ('running', 'complete', 'pruned', 'failed')),
    value REAL,
    error TEXT,
    interrupted INTEGER NOT NULL DEFAULT 0,
    worker TEXT NOT NULL,
    started_at TEXT NOT NULL,
    finished_at TEXT,
    heartbeat REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS study_target (
    id INTEGER PRIMARY KEY CHECK (id = 0),
    n_trials INTEGER NOT NULL
);
CREATE TABLE IF NOT EXISTS params (
    trial INTEGER NOT NULL REFERENCES trials (number),
    position INTEGER NOT NULL,
    key TEXT NOT NULL,
    internal REAL NOT NULL,
    value TEXT NOT NULL,
    PRIMARY KEY (trial, key)
);
CREATE TABLE IF NOT EXISTS intermediate_values (
    trial INTEGER NOT NULL REFERENCES trials (number),
    seed INTEGER NOT NULL,
    eval_index INTEGER NOT NULL,
    env_steps INTEGER NOT NULL,
    value REAL NOT NULL,
    PRIMARY KEY (trial, seed, eval_index)
);
";

/// A study in an SQLite file.
#[derive(Debug)]
pub struct SqliteStorage {
    conn: Mutex<Connection>,
}

fn err(what: &str) -> impl Fn(rusqlite::Error) -> StorageError + '_ {
    move |e| StorageError(format!("{what}: {e}"))
}

impl SqliteStorage {
    /// Opens (creating if missing) the database at `path`.
    pub fn open(path: &Path) -> Result<SqliteStorage, StorageError> {
        let what = path.display().to_string();
        let conn = Connection::open(path).map_err(err(&what))?;
        // WAL: `--status` reads while workers write; the busy timeout lets writers queue.
        conn.pragma_update(None, "journal_mode", "WAL").map_err(err(&what))?;
        conn.busy_timeout(std::time::Duration::from_secs(30)).map_err(err(&what))?;
        conn.execute_batch(SCHEMA).map_err(err(&what))?;
        Ok(SqliteStorage { conn: Mutex::new(conn) })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Connection> {
        // A worker that panicked mid-call left no transaction open (rusqlite rolls back on
        // drop), so the connection is still good.
        self.conn.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

impl Storage for SqliteStorage {
    fn settings(&self) -> Result<Option<StudySettings>, StorageError> {
        let conn = self.lock();
        let e = err("reading the study's settings");
        let mut stmt = conn.prepare("SELECT key, value FROM study_settings").map_err(&e)?;
        let rows = stmt.query_map([], |r| Ok((r.get(0)?, r.get(1)?))).map_err(&e)?;
        settings_from_rows(rows.collect::<rusqlite::Result<_>>().map_err(&e)?)
    }

    fn create_study(&self, settings: &StudySettings) -> Result<(), StorageError> {
        let mut conn = self.lock();
        let e = err("recording the study's settings");
        let tx = conn.transaction().map_err(&e)?;
        for (key, value) in settings_rows(settings)? {
            tx.execute(
                "INSERT INTO study_settings (key, value) VALUES (?1, ?2)",
                params![key, value],
            )
            .map_err(&e)?;
        }
        tx.commit().map_err(&e)
    }

    fn target(&self) -> Result<Option<u64>, StorageError> {
        let conn = self.lock();
        let mut stmt = conn
            .prepare("SELECT n_trials FROM study_target WHERE id = 0")
            .map_err(err("reading the study's number of trials"))?;
        let mut rows = stmt.query_map([], |r| r.get(0)).map_err(err("reading the target"))?;
        rows.next().transpose().map_err(err("reading the study's number of trials"))
    }

    fn set_target(&self, n_trials: u64) -> Result<(), StorageError> {
        self.lock()
            .execute(
                "INSERT OR REPLACE INTO study_target (id, n_trials) VALUES (0, ?1)",
                params![n_trials],
            )
            .map(|_| ())
            .map_err(err("recording the study's number of trials"))
    }

    fn running(&self) -> Result<Vec<Running>, StorageError> {
        let conn = self.lock();
        let e = err("reading the running trials");
        let mut stmt = conn
            .prepare("SELECT number, worker, heartbeat FROM trials WHERE state = 'running'")
            .map_err(&e)?;
        let rows = stmt
            .query_map([], |r| {
                Ok(Running { number: r.get(0)?, worker: r.get(1)?, heartbeat: r.get(2)? })
            })
            .map_err(&e)?;
        rows.collect::<rusqlite::Result<_>>().map_err(&e)
    }

    fn fail_interrupted(&self, trials: &[u64], why: &str) -> Result<usize, StorageError> {
        let mut conn = self.lock();
        let e = err("marking interrupted trials failed");
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate).map_err(&e)?;
        let mut marked = 0;
        for &number in trials {
            marked += tx
                .execute(
                    "UPDATE trials SET state = 'failed', interrupted = 1, error = ?2,
                     finished_at = datetime('now') WHERE number = ?1 AND state = 'running'",
                    params![number, why],
                )
                .map_err(&e)?;
        }
        tx.commit().map_err(&e)?;
        Ok(marked)
    }

    fn heartbeat(&self, trials: &[u64], unix_time: f64) -> Result<(), StorageError> {
        let mut conn = self.lock();
        let e = err("recording a heartbeat");
        let tx = conn.transaction().map_err(&e)?;
        for &number in trials {
            tx.execute(
                "UPDATE trials SET heartbeat = ?2 WHERE number = ?1 AND state = 'running'",
                params![number, unix_time],
            )
            .map_err(&e)?;
        }
        tx.commit().map_err(&e)
    }

    fn claim_trial(
        &self,
        n_trials: u64,
        worker: &str,
        unix_time: f64,
    ) -> Result<Option<u64>, StorageError> {
        let mut conn = self.lock();
        let e = err("claiming a trial");
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate).map_err(&e)?;
        let taken: u64 = tx
            .query_row("SELECT COUNT(*) FROM trials WHERE interrupted = 0", [], |r| r.get(0))
            .map_err(&e)?;
        if taken >= n_trials {
            return Ok(None);
        }
        let number: u64 = tx
            .query_row("SELECT COALESCE(MAX(number) + 1, 0) FROM trials", [], |r| r.get(0))
            .map_err(&e)?;
        tx.execute(
            "INSERT INTO trials (number, state, worker, started_at, heartbeat)
             VALUES (?1, 'running', ?2, datetime('now'), ?3)",
            params![number, worker, unix_time],
        )
        .map_err(&e)?;
        tx.commit().map_err(&e)?;
        Ok(Some(number))
    }

    fn set_params(&self, trial: u64, values: &[ParamValue]) -> Result<(), StorageError> {
        let mut conn = self.lock();
        let e = err("recording a trial's parameters");
        let tx = conn.transaction().map_err(&e)?;
        for (i, p) in values.iter().enumerate() {
            tx.execute(
                "INSERT INTO params (trial, position, key, internal, value)
                 VALUES (?1, ?2, ?3, ?4, ?5)",
                params![trial, i as u64, p.key, p.internal, p.value],
            )
            .map_err(&e)?;
        }
        tx.commit().map_err(&e)
    }

    fn report(&self, trial: u64, r: &Report) -> Result<(), StorageError> {
        self.lock()
            .execute(
                "INSERT OR REPLACE INTO intermediate_values
                 (trial, seed, eval_index, env_steps, value) VALUES (?1, ?2, ?3, ?4, ?5)",
                params![trial, r.seed, r.eval_index, r.env_steps, r.value],
            )
            .map(|_| ())
            .map_err(err("recording an intermediate value"))
    }

    fn finish(&self, trial: u64, end: &TrialEnd) -> Result<bool, StorageError> {
        self.lock()
            .execute(
                "UPDATE trials SET state = ?2, value = ?3, error = ?4, interrupted = ?5,
                 finished_at = datetime('now') WHERE number = ?1 AND state = 'running'",
                params![trial, end.state.name(), end.value, end.error, end.interrupted],
            )
            .map(|n| n == 1)
            .map_err(err("ending a trial"))
    }

    fn trials(&self) -> Result<Vec<Trial>, StorageError> {
        let mut conn = self.lock();
        let e = err("reading the trials");
        // One read transaction: a consistent picture while workers write.
        let tx = conn.transaction().map_err(&e)?;
        let (mut trials, params, reports) = read_all(&tx).map_err(&e)?;
        assemble(&mut trials, params, reports);
        Ok(trials)
    }
}

type Rows = (Vec<Trial>, Vec<(u64, ParamValue)>, Vec<(u64, Report)>);

fn read_all(conn: &Connection) -> rusqlite::Result<Rows> {
    let mut stmt = conn.prepare(
        "SELECT number, state, value, error, interrupted, worker, started_at, finished_at
         FROM trials ORDER BY number",
    )?;
    let trials = stmt.query_map([], |r| {
        Ok(Trial {
            number: r.get(0)?,
            state: state_named(&r.get::<_, String>(1)?),
            value: r.get(2)?,
            error: r.get(3)?,
            interrupted: r.get(4)?,
            worker: r.get(5)?,
            started_at: r.get(6)?,
            finished_at: r.get(7)?,
            params: Vec::new(),
            reports: Vec::new(),
        })
    })?;
    let trials = trials.collect::<rusqlite::Result<_>>()?;
    let mut stmt =
        conn.prepare("SELECT trial, key, internal, value FROM params ORDER BY trial, position")?;
    let params = stmt.query_map([], |r| {
        Ok((r.get(0)?, ParamValue { key: r.get(1)?, internal: r.get(2)?, value: r.get(3)? }))
    })?;
    let params = params.collect::<rusqlite::Result<_>>()?;
    let mut stmt = conn.prepare(
        "SELECT trial, seed, eval_index, env_steps, value FROM intermediate_values
         ORDER BY trial, rowid",
    )?;
    let reports = stmt.query_map([], |r| {
        let report = Report {
            seed: r.get(1)?,
            eval_index: r.get(2)?,
            env_steps: r.get(3)?,
            value: r.get(4)?,
        };
        Ok((r.get(0)?, report))
    })?;
    Ok((trials, params, reports.collect::<rusqlite::Result<_>>()?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tune::objective::Objective;
    use crate::tune::pruner::Pruner;
    use crate::tune::space::Param;
    use crate::tune::trial::TrialState;

    fn settings() -> StudySettings {
        StudySettings {
            cinder_version: "0.1.0".into(),
            base_config_path: "configs/x.toml".into(),
            base_config: "[env]\nid = \"Pendulum-v1\"\n".into(),
            space: vec![Param::parse("agent.lr=loguniform:1e-4:1e-2").unwrap()],
            seeds: vec![0, 1],
            total_steps: 2048,
            stop_after_steps: None,
            objective: Objective::Auc,
            pruner: Pruner::parse("median").unwrap(),
            sampler_seed: 7,
            n_startup_trials: 10,
        }
    }

    #[test]
    fn a_study_round_trips_through_sqlite() {
        let dir = std::env::temp_dir().join(format!("cinder-tune-sqlite-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("study.sqlite");
        let db = SqliteStorage::open(&path).unwrap();
        assert_eq!(db.settings().unwrap(), None);
        db.create_study(&settings()).unwrap();
        assert_eq!(db.target().unwrap(), None);
        db.set_target(2).unwrap();
        db.set_target(3).unwrap();
        assert_eq!(db.target().unwrap(), Some(3));
        assert_eq!(db.claim_trial(2, "w0", 100.0).unwrap(), Some(0));
        assert_eq!(db.claim_trial(2, "w1", 100.0).unwrap(), Some(1));
        assert_eq!(db.claim_trial(2, "w0", 100.0).unwrap(), None, "two trials at most");
        db.heartbeat(&[1], 150.0).unwrap();
        let p = ParamValue { key: "agent.lr".into(), internal: -6.9, value: "0.001".into() };
        db.set_params(0, std::slice::from_ref(&p)).unwrap();
        let r = Report { seed: 1, eval_index: 1, env_steps: 1024, value: -900.5 };
        db.report(0, &r).unwrap();
        let end = TrialEnd {
            state: TrialState::Complete,
            value: Some(-900.5),
            error: None,
            interrupted: false,
        };
        assert!(db.finish(0, &end).unwrap());
        drop(db);
        // Reopened: the same study; the trial left running counts until marked interrupted.
        let db = SqliteStorage::open(&path).unwrap();
        assert_eq!(db.settings().unwrap(), Some(settings()));
        let running = db.running().unwrap();
        assert_eq!(running, [Running { number: 1, worker: "w1".into(), heartbeat: 150.0 }]);
        assert_eq!(db.fail_interrupted(&[0, 1], "interrupted").unwrap(), 1, "0 is complete");
        let trials = db.trials().unwrap();
        assert_eq!(trials.len(), 2);
        assert_eq!((trials[0].state, trials[0].value), (TrialState::Complete, Some(-900.5)));
        assert_eq!((trials[0].params.clone(), trials[0].reports.clone()), (vec![p], vec![r]));
        assert_eq!(trials[0].worker, "w0");
        assert!(trials[0].finished_at.is_some());
        assert_eq!((trials[1].state, trials[1].interrupted), (TrialState::Failed, true));
        // Its worker, paused until then, ends it: too late, it stays failed (and replaced).
        assert!(!db.finish(1, &end).unwrap(), "a trial marked lost is not finished again");
        let trials = db.trials().unwrap();
        assert_eq!((trials[1].state, trials[1].value), (TrialState::Failed, None));
        assert_eq!(
            db.claim_trial(2, "w0", 200.0).unwrap(),
            Some(2),
            "the interrupted one is replaced"
        );
        let mode: String = db.lock().query_row("PRAGMA journal_mode", [], |r| r.get(0)).unwrap();
        assert_eq!(mode, "wal");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
