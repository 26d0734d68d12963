//! Reading runs back for `cinder report` and `cinder plot`: every run directory under the given
//! folders, grouped by what the runs are (algorithm, env, and the config values that differ
//! between runs), so that a sweep or a folder mixing algorithms is summarised per setting and
//! never averaged across settings. Unfinished and failed runs are listed, not read; so is a run
//! whose files do not read (damaged, or from an older cinder), with the file and line at fault.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use cinder::config::Config;
use cinder::run_dir::{RunDir, TrainLog};
use cinder::stats::{self, Bootstrap, Interval};

use crate::sweep::{RunState, flatten};

/// Keys that always name a group.
const IDENTITY: [&str; 2] = ["agent.algo", "env.id"];

/// Keys that tell seeds of one setting apart, never settings.
const PER_SEED: [&str; 1] = ["train.seed"];

/// One finished run directory.
#[derive(Debug, Clone, PartialEq)]
pub struct RunCurve {
    /// The run directory.
    pub dir: PathBuf,
    /// Seed (from `summary.json`).
    pub seed: u64,
    /// `(env_steps, return_mean)` rows of `eval.csv`.
    pub evals: Vec<(u64, f64)>,
    /// Wall time of the run.
    pub wall_s: f64,
    /// Its `config.toml` as `section.key → value`.
    pub config: BTreeMap<String, String>,
}

impl RunCurve {
    /// Reads `eval.csv`, `summary.json` and `config.toml` of `dir`.
    pub fn read(dir: &Path) -> Result<RunCurve, String> {
        let run = RunDir::new(dir);
        let rows = run.read_eval().map_err(|e| e.to_string())?;
        let evals: Vec<(u64, f64)> =
            rows.iter().map(|r| (r.point.env_steps, r.point.return_mean)).collect();
        if evals.is_empty() {
            return Err(format!("{}: no evaluations", run.eval_csv().display()));
        }
        let summary = run.read_summary().map_err(|e| e.to_string())?;
        let config_path = run.config_toml();
        let text = std::fs::read_to_string(&config_path)
            .map_err(|e| format!("{}: {e}", config_path.display()))?;
        // Parsed as a config, so that a key the run predates counts as its default (a run made
        // before the key existed groups with one made after at the same value).
        let config = Config::parse(&text, &config_path.display().to_string(), &[])
            .map(|config| flatten(&config))
            .map_err(|e| e.to_string())?;
        Ok(RunCurve {
            dir: dir.to_path_buf(),
            seed: summary.seed,
            evals,
            wall_s: summary.wall_s,
            config,
        })
    }

    /// First evaluation step with a return at or above `target`.
    pub fn first_at(&self, target: f64) -> Option<u64> {
        self.evals.iter().find(|(_, r)| *r >= target).map(|(s, _)| *s)
    }

    /// Best evaluation `(step, return)`.
    pub fn best(&self) -> (u64, f64) {
        self.evals
            .iter()
            .copied()
            .fold((0, f64::NEG_INFINITY), |b, e| if e.1 > b.1 { e } else { b })
    }

    /// Last evaluation `(step, return)`.
    pub fn last(&self) -> (u64, f64) {
        *self.evals.last().expect("read() refuses runs without evaluations")
    }

    /// The return of the last evaluation at or before `step`.
    pub fn at(&self, step: u64) -> Option<f64> {
        self.evals.iter().take_while(|(s, _)| *s <= step).last().map(|(_, r)| *r)
    }

    /// The area under the learning curve divided by its span: the mean evaluation return over
    /// the run (trapezoids, so extra evaluations at milestones do not weigh more).
    pub fn auc(&self) -> f64 {
        let span = (self.last().0 - self.evals[0].0) as f64;
        if span == 0.0 {
            return self.evals[0].1;
        }
        let area: f64 =
            self.evals.windows(2).map(|w| (w[1].0 - w[0].0) as f64 * (w[0].1 + w[1].1) / 2.0).sum();
        area / span
    }

    /// The run with its evaluations replaced by a training metric: column `column` of its
    /// `train.csv` (one row per update), averaged over each `window` consecutive updates and
    /// placed at the last one's env step, so that `aggregate` and the plots treat it as a curve.
    pub fn with_train_metric(mut self, column: &str, window: usize) -> Result<RunCurve, String> {
        let run = RunDir::new(&self.dir);
        let log = run.read_train().map_err(|e| e.to_string())?;
        self.evals = windowed_column(&log, column, window)
            .map_err(|e| format!("{}: {e}", run.train_csv().display()))?;
        Ok(self)
    }

    /// The run's `train.target_return`, if it has one.
    fn target(&self) -> Option<f64> {
        self.config.get("train.target_return").and_then(|v| v.parse().ok())
    }
}

/// `(env_steps, mean of column)` over each `window` consecutive rows of a `train.csv` (a last,
/// shorter window included). Undefined values (`ep_return` before the first finished episode)
/// are left out of the means; a window with none is left out.
fn windowed_column(log: &TrainLog, column: &str, window: usize) -> Result<Vec<(u64, f64)>, String> {
    if window == 0 {
        return Err("the window must be at least 1 update".into());
    }
    let values = &log.columns[1.min(log.columns.len())..];
    if !values.iter().any(|c| c == column) {
        return Err(format!("no column {column:?}; the columns are {}", values.join(", ")));
    }
    let rows: Vec<(u64, Option<f64>)> =
        log.rows.iter().map(|r| (r.env_steps, r.get(column))).collect();
    Ok(rows
        .chunks(window)
        .filter_map(|chunk| {
            let values: Vec<f64> = chunk.iter().filter_map(|r| r.1).collect();
            let last_step = chunk.last().map(|r| r.0)?;
            (!values.is_empty()).then(|| (last_step, mean(&values)))
        })
        .collect())
}

/// A run left out of a report, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Skipped {
    /// The run directory.
    pub dir: PathBuf,
    /// Why (its state, or what could not be read).
    pub why: String,
}

/// Every run directory (a folder with `config.toml`) at or under `paths`: the finished ones
/// read, the others listed with their state.
pub fn find_runs(paths: &[PathBuf]) -> Result<(Vec<RunCurve>, Vec<Skipped>), String> {
    let (mut runs, mut skipped) = (Vec::new(), Vec::new());
    for path in paths {
        if !path.is_dir() {
            return Err(format!("{}: no such folder", path.display()));
        }
        let (before_runs, before_skipped) = (runs.len(), skipped.len());
        walk(path, &mut runs, &mut skipped)?;
        if runs.len() == before_runs && skipped.len() == before_skipped {
            return Err(format!("{}: holds no run directory (no config.toml)", path.display()));
        }
    }
    runs.sort_by(|a, b| a.dir.cmp(&b.dir));
    Ok((runs, skipped))
}

fn walk(dir: &Path, runs: &mut Vec<RunCurve>, skipped: &mut Vec<Skipped>) -> Result<(), String> {
    if dir.join("config.toml").is_file() {
        let skip = |why: String| Skipped { dir: dir.to_path_buf(), why };
        match RunState::of(dir) {
            RunState::Done => match RunCurve::read(dir) {
                Ok(run) => runs.push(run),
                Err(e) => skipped.push(skip(e)),
            },
            state => skipped.push(skip(state.to_string())),
        }
        return Ok(());
    }
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut children: Vec<PathBuf> =
        entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_dir()).collect();
    children.sort();
    for child in children {
        walk(&child, runs, skipped)?;
    }
    Ok(())
}

/// Several seeds of one setting.
#[derive(Debug, Clone, PartialEq)]
pub struct RunGroup {
    /// Legend label.
    pub label: String,
    /// The values that make the group, `(key, value)`.
    pub columns: Vec<(String, String)>,
    /// The runs, by seed.
    pub runs: Vec<RunCurve>,
}

/// Groups `runs` by algorithm, env and the config values that differ between runs of the same
/// algorithm and env (seed aside), or, with `by`, by that key alone (averaging over the rest).
pub fn group_runs(runs: Vec<RunCurve>, by: Option<&str>) -> Result<Vec<RunGroup>, String> {
    let keys: Vec<String> = match by {
        Some(key) if runs.iter().any(|r| r.config.contains_key(key)) => vec![key.to_string()],
        Some(key) => {
            let known = runs.first().map(|r| r.config.keys().cloned().collect::<Vec<_>>());
            let known = known.map_or("no runs".into(), |k| k.join(", "));
            return Err(format!("--group-by {key}: no run has this key (keys: {known})"));
        }
        None => grouping_keys(&runs),
    };
    let value = |run: &RunCurve, key: &str| run.config.get(key).cloned().unwrap_or("—".into());
    let mut groups: Vec<RunGroup> = Vec::new();
    for run in runs {
        let columns: Vec<(String, String)> =
            keys.iter().map(|k| (k.clone(), value(&run, k))).collect();
        match groups.iter_mut().find(|g| g.columns == columns) {
            Some(group) => group.runs.push(run),
            None => {
                let label = label(&columns);
                groups.push(RunGroup { label, columns, runs: vec![run] });
            }
        }
    }
    for group in &mut groups {
        group.runs.sort_by_key(|r| r.seed);
    }
    Ok(groups)
}

/// `agent.algo`, `env.id`, then every key whose values differ among runs of one algorithm and
/// env.
fn grouping_keys(runs: &[RunCurve]) -> Vec<String> {
    let identity = |r: &RunCurve| IDENTITY.map(|k| r.config.get(k).cloned());
    let mut keys: Vec<String> = IDENTITY.map(String::from).to_vec();
    let all: std::collections::BTreeSet<&String> =
        runs.iter().flat_map(|r| r.config.keys()).collect();
    for key in all {
        if IDENTITY.contains(&key.as_str()) || PER_SEED.contains(&key.as_str()) {
            continue;
        }
        let varies = runs.iter().any(|a| {
            runs.iter()
                .any(|b| identity(a) == identity(b) && a.config.get(key) != b.config.get(key))
        });
        if varies {
            keys.push(key.clone());
        }
    }
    keys
}

/// `ppo · Pendulum-v1 · agent.lr=0.001`: identity values bare, the others as `key=value`.
fn label(columns: &[(String, String)]) -> String {
    let parts: Vec<String> = columns
        .iter()
        .map(|(k, v)| if IDENTITY.contains(&k.as_str()) { v.clone() } else { format!("{k}={v}") })
        .collect();
    parts.join(" · ").replace('"', "")
}

/// The runs' own `train.target_return`, if they all have the same one.
pub fn common_target(groups: &[RunGroup]) -> Option<f64> {
    let mut targets = groups.iter().flat_map(|g| &g.runs).map(RunCurve::target);
    let first = targets.next()??;
    targets.all(|t| t == Some(first)).then_some(first)
}

/// A curve aggregated over a group's runs: at each evaluation step of the first run,
/// `(step, mean, min, max)` of the runs' returns at that step.
pub fn aggregate(group: &RunGroup) -> Vec<(u64, f64, f64, f64)> {
    let Some(first) = group.runs.first() else { return Vec::new() };
    first
        .evals
        .iter()
        .filter_map(|&(step, _)| {
            let values: Vec<f64> = group.runs.iter().filter_map(|r| r.at(step)).collect();
            (values.len() == group.runs.len()).then(|| {
                let (min, max) = min_max(&values);
                (step, mean(&values), min, max)
            })
        })
        .collect()
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len().max(1) as f64
}

fn min_max(values: &[f64]) -> (f64, f64) {
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    (min, values.iter().copied().fold(f64::NEG_INFINITY, f64::max))
}

/// Population standard deviation (0 for one value).
fn std_dev(values: &[f64]) -> f64 {
    let m = mean(values);
    (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / values.len().max(1) as f64).sqrt()
}

/// `n seed` or `n seeds`.
pub fn seeds(n: usize) -> String {
    format!("{n} {}", if n == 1 { "seed" } else { "seeds" })
}

/// Seconds with enough digits that a short run does not show as 0.
fn seconds(s: f64) -> String {
    match s {
        s if s < 10.0 => format!("{s:.2}"),
        s if s < 100.0 => format!("{s:.1}"),
        s => format!("{s:.0}"),
    }
}

/// `0.84 [0.60, 1.00]`, or the estimate alone with why there is no interval when there is one
/// run per task (every resample is the same).
pub fn with_interval(estimate: f64, interval: Option<Interval>, digits: usize) -> String {
    match interval {
        Some(ci) => format!("{estimate:.digits$} [{:.digits$}, {:.digits$}]", ci.lo, ci.hi),
        None => format!("{estimate:.digits$} (CI undefined: 1 seed)"),
    }
}

/// The interval of `stat` over the runs of `scores`, none with a single run.
pub fn interval_of(
    boot: &Bootstrap,
    scores: &[Vec<f64>],
    stat: fn(&[Vec<f64>]) -> f64,
) -> Option<Interval> {
    (scores.len() > 1).then(|| boot.interval(scores, stat))
}

/// One Markdown row per group: final eval (mean, min–max, std over seeds; IQM and mean with
/// their 95 % stratified-bootstrap intervals by `boot`), best eval, AUC, first step at `target`
/// and how many seeds reach it, the largest drop from best to final, and wall time.
pub fn groups_table(groups: &[RunGroup], target: Option<f64>, boot: &Bootstrap) -> String {
    let Some(first) = groups.first() else { return String::new() };
    let keys: Vec<&str> = first.columns.iter().map(|(k, _)| k.as_str()).collect();
    let target_col = target.map_or(String::new(), |t| format!(" first step ≥ {t} (seeds) |"));
    let mut out = String::new();
    let _ = writeln!(
        out,
        "| {} | seeds | final eval: mean [min, max] | final std | final IQM [95 % CI] | \
         final mean [95 % CI] |{target_col} best eval (mean) | AUC (mean eval) | \
         largest drop best→final | wall s (mean) |",
        keys.join(" | ")
    );
    let aligns = keys.len() + 9 + usize::from(target.is_some());
    let _ = writeln!(out, "|{}", "---|".repeat(keys.len()) + &"---:|".repeat(aligns - keys.len()));
    for group in groups {
        let _ = writeln!(out, "{}", group_row(group, target, boot));
    }
    out
}

fn group_row(group: &RunGroup, target: Option<f64>, boot: &Bootstrap) -> String {
    let values: Vec<&str> = group.columns.iter().map(|(_, v)| v.as_str()).collect();
    let runs = &group.runs;
    let finals: Vec<f64> = runs.iter().map(|r| r.last().1).collect();
    let bests: Vec<f64> = runs.iter().map(|r| r.best().1).collect();
    let aucs: Vec<f64> = runs.iter().map(RunCurve::auc).collect();
    let walls: Vec<f64> = runs.iter().map(|r| r.wall_s).collect();
    let drop = runs.iter().map(|r| r.best().1 - r.last().1).fold(0.0, f64::max);
    let (lo, hi) = min_max(&finals);
    let hit = target.map_or(String::new(), |t| {
        let steps: Vec<f64> = runs.iter().filter_map(|r| r.first_at(t)).map(|s| s as f64).collect();
        let n = format!("{} of {}", steps.len(), runs.len());
        match steps.is_empty() {
            true => format!(" not reached ({n}) |"),
            false => format!(" {:.0} ({n}) |", mean(&steps)),
        }
    });
    let scores: Vec<Vec<f64>> = finals.iter().map(|&f| vec![f]).collect();
    let cell = |stat: fn(&[Vec<f64>]) -> f64| {
        with_interval(stat(&scores), interval_of(boot, &scores, stat), 1)
    };
    format!(
        "| {} | {} | {:.1} [{lo:.1}, {hi:.1}] | {:.1} | {} | {} |{hit} {:.1} | {:.1} | {drop:.1} \
         | {} |",
        values.join(" | "),
        runs.len(),
        mean(&finals),
        std_dev(&finals),
        cell(stats::aggregate_iqm),
        cell(stats::aggregate_mean),
        mean(&bests),
        mean(&aucs),
        seconds(mean(&walls))
    )
}

/// A Markdown table of one group: per seed, the first step at `target`, best and final eval.
pub fn seeds_table(group: &RunGroup, target: Option<f64>) -> String {
    let mut out = String::new();
    let target_col = target.map_or(String::new(), |t| format!(" first step ≥ {t} |"));
    let _ = writeln!(out, "| seed |{target_col} best eval (step) | final eval (step) | wall s |");
    let _ = writeln!(out, "|---:|{}---:|---:|---:|", if target.is_some() { "---:|" } else { "" });
    for run in &group.runs {
        let (bs, br) = run.best();
        let (ls, lr) = run.last();
        let hit = target.map_or(String::new(), |t| {
            format!(" {} |", run.first_at(t).map_or("not reached".into(), |s| s.to_string()))
        });
        let wall = seconds(run.wall_s);
        let _ = writeln!(out, "| {} |{hit} {br:.1} ({bs}) | {lr:.1} ({ls}) | {wall} |", run.seed);
    }
    let n = group.runs.len();
    if let Some(t) = target {
        let reached = group.runs.iter().filter(|r| r.first_at(t).is_some()).count();
        let _ = writeln!(out, "\n{reached} of {} reach {t}.", seeds(n));
    }
    let finals: Vec<f64> = group.runs.iter().map(|r| r.last().1).collect();
    let _ = writeln!(out, "Mean final eval over {}: {:.1}.", seeds(n), mean(&finals));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(seed: u64, algo: &str, lr: &str, evals: &[(u64, f64)]) -> RunCurve {
        let config = [("agent.algo", algo), ("env.id", "Pendulum-v1"), ("agent.lr", lr)]
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .chain([("train.seed".to_string(), seed.to_string())])
            .collect();
        RunCurve {
            dir: PathBuf::from(format!("{algo}{lr}s{seed}")),
            seed,
            evals: evals.to_vec(),
            wall_s: 0.4,
            config,
        }
    }

    #[test]
    fn train_metric_is_averaged_over_windows_of_updates() {
        let row = |env_steps, entropy, ep_return| cinder::run_dir::TrainRow {
            env_steps,
            wall_s: 0.1,
            sps: 1.0,
            stats: vec![("entropy".into(), entropy)],
            ep_return,
            ep_length: ep_return,
        };
        let rows = vec![row(10, 1.0, None), row(20, 3.0, Some(5.0)), row(30, 5.0, None)];
        let columns = rows[0].header().split(',').map(String::from).collect();
        let log = TrainLog { columns, rows };
        assert_eq!(windowed_column(&log, "entropy", 2).unwrap(), [(20, 2.0), (30, 5.0)]);
        // Undefined values are left out, and a window of them with them.
        assert_eq!(windowed_column(&log, "ep_return", 1).unwrap(), [(20, 5.0)]);
        let err = windowed_column(&log, "kl", 2).unwrap_err();
        assert_eq!(
            err,
            "no column \"kl\"; the columns are wall_s, sps, entropy, ep_return, ep_length"
        );
        assert!(windowed_column(&log, "entropy", 0).is_err());
    }

    #[test]
    fn auc_is_the_trapezoid_mean() {
        let r = run(0, "ppo", "1", &[(0, -100.0), (10, 0.0), (30, 0.0)]);
        assert_eq!(r.auc(), (10.0 * -50.0) / 30.0);
    }

    #[test]
    fn groups_split_by_algo_and_varying_keys_not_by_seed() {
        let runs = vec![
            run(0, "ppo", "1", &[(0, -10.0), (10, -5.0)]),
            run(1, "ppo", "1", &[(0, -20.0), (10, -1.0)]),
            run(0, "ppo", "2", &[(0, -10.0)]),
            run(0, "a2c", "1", &[(0, -3.0)]),
        ];
        let groups = group_runs(runs.clone(), None).unwrap();
        let labels: Vec<&str> = groups.iter().map(|g| g.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "ppo · Pendulum-v1 · agent.lr=1",
                "ppo · Pendulum-v1 · agent.lr=2",
                "a2c · Pendulum-v1 · agent.lr=1"
            ]
        );
        assert_eq!(groups[0].runs.len(), 2);
        let by_algo = group_runs(runs.clone(), Some("agent.algo")).unwrap();
        assert_eq!(by_algo.len(), 2);
        assert_eq!(by_algo[0].runs.len(), 3);
        assert!(group_runs(runs, Some("agent.nope")).unwrap_err().contains("no run has this key"));
        let boot = Bootstrap { reps: 1000, ..Bootstrap::default() };
        let table = groups_table(&groups, Some(-4.0), &boot);
        assert!(
            table.contains(
                "| ppo | Pendulum-v1 | 1 | 2 | -3.0 [-5.0, -1.0] | 2.0 | -3.0 [-5.0, -1.0] |"
            ),
            "{table}"
        );
        assert!(table.contains("not reached (0 of 1)"), "{table}");
        assert!(table.contains("| -10.0 (CI undefined: 1 seed) |"), "{table}");
        assert!(seeds_table(&groups[1], None).contains("over 1 seed: -10.0"));
        assert!(seeds_table(&groups[1], None).contains("| 0.40 |"));
    }
}
