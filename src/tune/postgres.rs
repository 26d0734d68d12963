//! The study database on a PostgreSQL server, for workers on several machines (SQLite over a
//! network file system is not safe for that: its locks do not hold there). The same tables as
//! [`super::sqlite`]; one study per database. A trial is claimed under an exclusive lock on the
//! trials table, so that two workers never take the same number; the schema is created under
//! an advisory lock, so that workers starting together do not race on it.

use std::sync::Mutex;

use postgres::{Client, NoTls, Transaction};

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
    number BIGINT PRIMARY KEY,
    state TEXT NOT NULL CHECK (state IN ('running', 'complete', 'pruned', 'failed')),
    value DOUBLE PRECISION,
    error TEXT,
    interrupted BOOLEAN NOT NULL DEFAULT FALSE,
    worker TEXT NOT NULL,
    started_at TEXT NOT NULL,
    finished_at TEXT,
    heartbeat DOUBLE PRECISION NOT NULL
);
CREATE TABLE IF NOT EXISTS study_target (
    id INTEGER PRIMARY KEY CHECK (id = 0),
    n_trials BIGINT NOT NULL
);
CREATE TABLE IF NOT EXISTS params (
    trial BIGINT NOT NULL REFERENCES trials (number),
    position INTEGER NOT NULL,
    key TEXT NOT NULL,
    internal DOUBLE PRECISION NOT NULL,
    value TEXT NOT NULL,
    PRIMARY KEY (trial, key)
);
CREATE TABLE IF NOT EXISTS intermediate_values (
    trial BIGINT NOT NULL REFERENCES trials (number),
    seed BIGINT NOT NULL,
    eval_index INTEGER NOT NULL,
    env_steps BIGINT NOT NULL,
    value DOUBLE PRECISION NOT NULL,
    reported BIGSERIAL,
    PRIMARY KEY (trial, seed, eval_index)
);
";

/// UTC now as `YYYY-MM-DD HH:MM:SS`, as SQLite's `datetime('now')` gives it.
const NOW: &str = "to_char(now() AT TIME ZONE 'UTC', 'YYYY-MM-DD HH24:MI:SS')";

/// A study in a PostgreSQL database.
pub struct PostgresStorage {
    client: Mutex<Client>,
}

impl std::fmt::Debug for PostgresStorage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("PostgresStorage")
    }
}

fn err(what: &str) -> impl Fn(postgres::Error) -> StorageError + '_ {
    move |e| StorageError(format!("{what}: {e}"))
}

/// Numbers are unsigned here and signed in PostgreSQL; none comes near 2⁶³.
fn signed(n: u64) -> i64 {
    i64::try_from(n).unwrap_or(i64::MAX)
}

fn unsigned(n: i64) -> u64 {
    u64::try_from(n).unwrap_or(0)
}

impl PostgresStorage {
    /// Connects to `url` (`postgres://user@host:port/database`, libpq's URL form) and creates
    /// the tables if missing.
    pub fn open(url: &str) -> Result<PostgresStorage, StorageError> {
        let shown = redact(url);
        let mut client = Client::connect(url, NoTls)
            .map_err(|e| StorageError(format!("{shown}: cannot connect: {e}")))?;
        let e = err(&shown);
        let mut tx = client.transaction().map_err(&e)?;
        // Any constant: it only serialises the schema's creation between workers.
        tx.execute("SELECT pg_advisory_xact_lock(7151062)", &[]).map_err(&e)?;
        // Without the server's notice of each table that already exists.
        tx.batch_execute("SET LOCAL client_min_messages = warning").map_err(&e)?;
        tx.batch_execute(SCHEMA).map_err(&e)?;
        tx.commit().map_err(&e)?;
        Ok(PostgresStorage { client: Mutex::new(client) })
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Client> {
        // A transaction left by a panicking caller was rolled back on drop.
        self.client.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// `url` with its password, if any, replaced by `***`, for messages.
pub fn redact(url: &str) -> String {
    let Some((scheme, rest)) = url.split_once("://") else { return url.to_string() };
    let Some((auth, host)) = rest.split_once('@') else { return url.to_string() };
    match auth.split_once(':') {
        Some((user, _)) => format!("{scheme}://{user}:***@{host}"),
        None => url.to_string(),
    }
}

impl Storage for PostgresStorage {
    fn settings(&self) -> Result<Option<StudySettings>, StorageError> {
        let e = err("reading the study's settings");
        let rows = self.lock().query("SELECT key, value FROM study_settings", &[]).map_err(&e)?;
        settings_from_rows(rows.iter().map(|r| (r.get(0), r.get(1))).collect())
    }

    fn create_study(&self, settings: &StudySettings) -> Result<(), StorageError> {
        let mut client = self.lock();
        let e = err("recording the study's settings");
        let mut tx = client.transaction().map_err(&e)?;
        for (key, value) in settings_rows(settings)? {
            tx.execute("INSERT INTO study_settings (key, value) VALUES ($1, $2)", &[&key, &value])
                .map_err(&e)?;
        }
        tx.commit().map_err(&e)
    }

    fn target(&self) -> Result<Option<u64>, StorageError> {
        let rows = self
            .lock()
            .query("SELECT n_trials FROM study_target WHERE id = 0", &[])
            .map_err(err("reading the study's number of trials"))?;
        Ok(rows.first().map(|r| unsigned(r.get(0))))
    }

    fn set_target(&self, n_trials: u64) -> Result<(), StorageError> {
        self.lock()
            .execute(
                "INSERT INTO study_target (id, n_trials) VALUES (0, $1)
                 ON CONFLICT (id) DO UPDATE SET n_trials = EXCLUDED.n_trials",
                &[&signed(n_trials)],
            )
            .map(|_| ())
            .map_err(err("recording the study's number of trials"))
    }

    fn running(&self) -> Result<Vec<Running>, StorageError> {
        let rows = self
            .lock()
            .query("SELECT number, worker, heartbeat FROM trials WHERE state = 'running'", &[])
            .map_err(err("reading the running trials"))?;
        Ok(rows
            .iter()
            .map(|r| Running { number: unsigned(r.get(0)), worker: r.get(1), heartbeat: r.get(2) })
            .collect())
    }

    fn fail_interrupted(&self, trials: &[u64], why: &str) -> Result<usize, StorageError> {
        let mut client = self.lock();
        let e = err("marking interrupted trials failed");
        let mut tx = client.transaction().map_err(&e)?;
        let mut marked = 0;
        for &number in trials {
            marked += tx
                .execute(
                    &format!(
                        "UPDATE trials SET state = 'failed', interrupted = TRUE, error = $2,
                         finished_at = {NOW} WHERE number = $1 AND state = 'running'"
                    ),
                    &[&signed(number), &why],
                )
                .map_err(&e)?;
        }
        tx.commit().map_err(&e)?;
        Ok(marked as usize)
    }

    fn heartbeat(&self, trials: &[u64], unix_time: f64) -> Result<(), StorageError> {
        let mut client = self.lock();
        let e = err("recording a heartbeat");
        let mut tx = client.transaction().map_err(&e)?;
        for &number in trials {
            tx.execute(
                "UPDATE trials SET heartbeat = $2 WHERE number = $1 AND state = 'running'",
                &[&signed(number), &unix_time],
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
        let mut client = self.lock();
        let e = err("claiming a trial");
        let mut tx = client.transaction().map_err(&e)?;
        // Readers go on; a second claimer waits here until this one commits.
        tx.batch_execute("LOCK TABLE trials IN EXCLUSIVE MODE").map_err(&e)?;
        let taken: i64 = tx
            .query_one("SELECT COUNT(*) FROM trials WHERE NOT interrupted", &[])
            .map_err(&e)?
            .get(0);
        if unsigned(taken) >= n_trials {
            return Ok(None);
        }
        let number: i64 = tx
            .query_one("SELECT COALESCE(MAX(number) + 1, 0) FROM trials", &[])
            .map_err(&e)?
            .get(0);
        tx.execute(
            &format!(
                "INSERT INTO trials (number, state, worker, started_at, heartbeat)
                 VALUES ($1, 'running', $2, {NOW}, $3)"
            ),
            &[&number, &worker, &unix_time],
        )
        .map_err(&e)?;
        tx.commit().map_err(&e)?;
        Ok(Some(unsigned(number)))
    }

    fn set_params(&self, trial: u64, values: &[ParamValue]) -> Result<(), StorageError> {
        let mut client = self.lock();
        let e = err("recording a trial's parameters");
        let mut tx = client.transaction().map_err(&e)?;
        for (i, p) in values.iter().enumerate() {
            tx.execute(
                "INSERT INTO params (trial, position, key, internal, value)
                 VALUES ($1, $2, $3, $4, $5)",
                &[&signed(trial), &(i as i32), &p.key, &p.internal, &p.value],
            )
            .map_err(&e)?;
        }
        tx.commit().map_err(&e)
    }

    fn report(&self, trial: u64, r: &Report) -> Result<(), StorageError> {
        self.lock()
            .execute(
                "INSERT INTO intermediate_values (trial, seed, eval_index, env_steps, value)
                 VALUES ($1, $2, $3, $4, $5)
                 ON CONFLICT (trial, seed, eval_index)
                 DO UPDATE SET env_steps = EXCLUDED.env_steps, value = EXCLUDED.value",
                &[
                    &signed(trial),
                    &signed(r.seed),
                    &(r.eval_index as i32),
                    &signed(r.env_steps),
                    &r.value,
                ],
            )
            .map(|_| ())
            .map_err(err("recording an intermediate value"))
    }

    fn finish(&self, trial: u64, end: &TrialEnd) -> Result<bool, StorageError> {
        self.lock()
            .execute(
                &format!(
                    "UPDATE trials SET state = $2, value = $3, error = $4, interrupted = $5,
                     finished_at = {NOW} WHERE number = $1 AND state = 'running'"
                ),
                &[&signed(trial), &end.state.name(), &end.value, &end.error, &end.interrupted],
            )
            .map(|n| n == 1)
            .map_err(err("ending a trial"))
    }

    fn trials(&self) -> Result<Vec<Trial>, StorageError> {
        let mut client = self.lock();
        let e = err("reading the trials");
        // One repeatable-read transaction: a consistent picture while workers write.
        let mut tx = client
            .build_transaction()
            .isolation_level(postgres::IsolationLevel::RepeatableRead)
            .read_only(true)
            .start()
            .map_err(&e)?;
        let (mut trials, params, reports) = read_all(&mut tx).map_err(&e)?;
        tx.commit().map_err(&e)?;
        assemble(&mut trials, params, reports);
        Ok(trials)
    }
}

type Rows = (Vec<Trial>, Vec<(u64, ParamValue)>, Vec<(u64, Report)>);

fn read_all(tx: &mut Transaction<'_>) -> Result<Rows, postgres::Error> {
    let trials = tx
        .query(
            "SELECT number, state, value, error, interrupted, worker, started_at, finished_at
             FROM trials ORDER BY number",
            &[],
        )?
        .iter()
        .map(|r| Trial {
            number: unsigned(r.get(0)),
            state: state_named(r.get(1)),
            value: r.get(2),
            error: r.get(3),
            interrupted: r.get(4),
            worker: r.get(5),
            started_at: r.get(6),
            finished_at: r.get(7),
            params: Vec::new(),
            reports: Vec::new(),
        })
        .collect();
    let params = tx
        .query("SELECT trial, key, internal, value FROM params ORDER BY trial, position", &[])?
        .iter()
        .map(|r| {
            (unsigned(r.get(0)), ParamValue { key: r.get(1), internal: r.get(2), value: r.get(3) })
        })
        .collect();
    let reports = tx
        .query(
            "SELECT trial, seed, eval_index, env_steps, value FROM intermediate_values
             ORDER BY trial, reported",
            &[],
        )?
        .iter()
        .map(|r| {
            let report = Report {
                seed: unsigned(r.get(1)),
                eval_index: u32::try_from(r.get::<_, i32>(2)).unwrap_or(0),
                env_steps: unsigned(r.get(3)),
                value: r.get(4),
            };
            (unsigned(r.get(0)), report)
        })
        .collect();
    Ok((trials, params, reports))
}

#[cfg(test)]
mod tests {
    use super::redact;

    #[test]
    fn passwords_stay_out_of_messages() {
        assert_eq!(redact("postgres://me:secret@db:5432/s"), "postgres://me:***@db:5432/s");
        assert_eq!(redact("postgres://me@db/s"), "postgres://me@db/s");
        assert_eq!(redact("postgres:///s?host=/tmp"), "postgres:///s?host=/tmp");
    }
}
