//! The statistics of `cinder report` beyond a group's own row (`cinder::stats`, rliable's
//! definitions): the probability that one setting improves on another (`--compare A B`) or
//! that each improves on a baseline (`--baseline B`), and normalised scores aggregated across
//! envs, per algorithm. Scores are each run's final evaluation return.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use cinder::stats::{self, Bootstrap, Normalization};

use crate::report::{RunCurve, RunGroup, interval_of, seeds, with_interval};

/// The env key of a run's config.
const ENV: &str = "env.id";

/// A config value without TOML's quotes (`"ppo"` → `ppo`), as group labels show it.
fn bare(value: &str) -> &str {
    value.trim_matches('"')
}

/// The runs `spec` names: a group's label exactly as `cinder report` prints it, or
/// `KEY=VALUE[,KEY=VALUE...]` selecting every run with those config values.
pub fn select<'a>(
    spec: &str,
    groups: &'a [RunGroup],
    flag: &str,
) -> Result<Vec<&'a RunCurve>, String> {
    if let Some(group) = groups.iter().find(|g| g.label == spec) {
        return Ok(group.runs.iter().collect());
    }
    let labels = || groups.iter().map(|g| format!("{:?}", g.label)).collect::<Vec<_>>().join(", ");
    if !spec.contains('=') {
        return Err(format!("{flag} {spec}: no group named {spec}; groups are {}", labels()));
    }
    let pairs: Vec<(&str, &str)> = spec
        .split(',')
        .map(|p| p.split_once('=').map(|(k, v)| (k.trim(), v.trim())))
        .collect::<Option<_>>()
        .ok_or_else(|| format!("{flag} {spec}: expected a group label or KEY=VALUE,..."))?;
    let matches = |r: &RunCurve| {
        pairs.iter().all(|(k, v)| r.config.get(*k).is_some_and(|have| bare(have) == bare(v)))
    };
    let runs: Vec<&RunCurve> = groups.iter().flat_map(|g| &g.runs).filter(|r| matches(r)).collect();
    if runs.is_empty() {
        return Err(format!("{flag} {spec}: no run has these values; groups are {}", labels()));
    }
    Ok(runs)
}

/// Per env (sorted), the final evaluation returns of `runs` on it.
fn finals_by_env(runs: &[&RunCurve]) -> BTreeMap<String, Vec<f64>> {
    let mut by_env: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for run in runs {
        let env = run.config.get(ENV).map_or("—", |v| bare(v)).to_string();
        by_env.entry(env).or_default().push(run.last().1);
    }
    by_env
}

/// The `runs × tasks` matrix of per-task scores (runs in seed order), every task cut to the
/// fewest runs any task has, as rliable's matrices need the same number per task; the note
/// says which tasks lost runs.
fn matrix(tasks: &[(String, Vec<f64>)]) -> (Vec<Vec<f64>>, Option<String>) {
    let n = tasks.iter().map(|(_, s)| s.len()).min().unwrap_or(0);
    let rows = (0..n).map(|i| tasks.iter().map(|(_, s)| s[i]).collect()).collect();
    let cut: Vec<String> = tasks
        .iter()
        .filter(|(_, s)| s.len() > n)
        .map(|(t, s)| format!("{t}: its first {n} of {} seeds", s.len()))
        .collect();
    let note =
        (!cut.is_empty()).then(|| format!("({}, as every env needs as many)", cut.join("; ")));
    (rows, note)
}

/// A group's final scores as a `runs × envs` matrix (one env unless the group pools envs),
/// normalised by `table` if given; an env without a normalisation is an error naming it.
pub fn group_scores(
    group: &RunGroup,
    table: Option<&BTreeMap<String, Normalization>>,
) -> Result<Vec<Vec<f64>>, String> {
    let mut tasks: Vec<(String, Vec<f64>)> =
        finals_by_env(&group.runs.iter().collect::<Vec<_>>()).into_iter().collect();
    if let Some(table) = table {
        for (env, scores) in &mut tasks {
            let norm = table.get(env.as_str()).ok_or_else(|| {
                format!("{env}: no reference score to normalise by (give --normalize FILE)")
            })?;
            scores.iter_mut().for_each(|s| *s = norm.normalize(*s));
        }
    }
    Ok(matrix(&tasks).0)
}

/// The probability that a run of one side scores above a run of the other, per env both have
/// runs on, averaged over those envs, with its interval and the sizes it was computed from.
struct Improvement {
    p: f64,
    ci: Option<stats::Interval>,
    x_runs: usize,
    y_runs: usize,
    envs: Vec<String>,
    notes: Vec<String>,
}

impl Improvement {
    /// `x` (named `a`) over `y` (named `b`); `what` names the comparison in the error when no
    /// env has runs of both.
    fn of(
        (a, x): (&str, &[&RunCurve]),
        (b, y): (&str, &[&RunCurve]),
        boot: &Bootstrap,
        what: &str,
    ) -> Result<Self, String> {
        let (x, y) = (finals_by_env(x), finals_by_env(y));
        let common: Vec<&String> = x.keys().filter(|env| y.contains_key(*env)).collect();
        if common.is_empty() {
            let envs =
                |m: &BTreeMap<String, Vec<f64>>| m.keys().cloned().collect::<Vec<_>>().join(", ");
            return Err(format!(
                "{what}: no env has runs of both ({a}: {}; {b}: {})",
                envs(&x),
                envs(&y)
            ));
        }
        let side = |m: &BTreeMap<String, Vec<f64>>| {
            matrix(&common.iter().map(|e| ((*e).clone(), m[*e].clone())).collect::<Vec<_>>())
        };
        let ((xs, x_note), (ys, y_note)) = (side(&x), side(&y));
        let ci = (xs.len() > 1 || ys.len() > 1).then(|| boot.improvement_interval(&xs, &ys));
        Ok(Improvement {
            p: stats::probability_of_improvement(&xs, &ys),
            ci,
            x_runs: xs.len(),
            y_runs: ys.len(),
            envs: common.into_iter().cloned().collect(),
            notes: [x_note.map(|n| format!("A {n}")), y_note.map(|n| format!("B {n}"))]
                .into_iter()
                .flatten()
                .collect(),
        })
    }
}

/// `--compare A B`: the probability that a run of A scores above a run of B, per env both have
/// runs on, averaged over those envs, with its interval.
pub fn compare(a: &str, b: &str, groups: &[RunGroup], boot: &Bootstrap) -> Result<String, String> {
    let (x, y) = (select(a, groups, "--compare")?, select(b, groups, "--compare")?);
    let found = Improvement::of((a, &x), (b, &y), boot, &format!("--compare {a} {b}"))?;
    let mut out = format!(
        "P({a} > {b}) = {} (95 % CI, stratified bootstrap of {} reps, seed {}; {} of A, {} of B, \
         on {})\n",
        with_interval(found.p, found.ci, 2),
        boot.reps,
        boot.seed,
        seeds(found.x_runs),
        seeds(found.y_runs),
        found.envs.join(", ")
    );
    for note in found.notes {
        let _ = writeln!(out, "{note}");
    }
    Ok(out)
}

/// `--baseline B`: per group other than B's runs, the probability that one of its runs scores
/// above a run of B, with its interval (as `--compare GROUP B`), as a Markdown table.
pub fn against_baseline(
    baseline: &str,
    groups: &[RunGroup],
    boot: &Bootstrap,
) -> Result<String, String> {
    let y = select(baseline, groups, "--baseline")?;
    let in_baseline = |r: &RunCurve| y.iter().any(|b| b.dir == r.dir);
    let mut out = format!(
        "Against the baseline {baseline} (final eval; 95 % CIs, stratified bootstrap of {} reps, \
         seed {}):\n\n| setting | seeds | P(setting > baseline) |\n|---|---:|---:|\n",
        boot.reps, boot.seed
    );
    let what = format!("--baseline {baseline}");
    let mut notes = Vec::new();
    for group in groups.iter().filter(|g| !g.runs.iter().all(in_baseline)) {
        let x: Vec<&RunCurve> = group.runs.iter().collect();
        match Improvement::of((&group.label, &x), (baseline, &y), boot, &what) {
            Ok(found) => {
                let _ = writeln!(
                    out,
                    "| {} | {} | {} |",
                    group.label,
                    found.x_runs,
                    with_interval(found.p, found.ci, 2)
                );
                notes.extend(found.notes.into_iter().map(|n| format!("{}: {n}", group.label)));
            }
            Err(why) => notes.push(why),
        }
    }
    for note in notes {
        let _ = writeln!(out, "{note}");
    }
    Ok(out)
}

/// The built-in normalisations (`cinder::stats::REFERENCES`), overridden and extended by
/// `file`: a TOML table per env id, `[Walker2d-v4]` with `random = ...` and `reference = ...`.
pub fn normalizations(file: Option<&Path>) -> Result<BTreeMap<String, Normalization>, String> {
    let mut table: BTreeMap<String, Normalization> =
        stats::REFERENCES.iter().map(|r| (r.env.to_string(), r.scores)).collect();
    let Some(path) = file else { return Ok(table) };
    let fail = |e: String| format!("--normalize {}: {e}", path.display());
    let text = std::fs::read_to_string(path).map_err(|e| fail(e.to_string()))?;
    let parsed: toml::Table = toml::from_str(&text).map_err(|e| fail(e.message().to_string()))?;
    for (env, value) in parsed {
        let score = |key: &str| {
            let v = value.get(key).and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)));
            v.ok_or_else(|| fail(format!("[{env}] needs a number `{key}`")))
        };
        let scores = Normalization { random: score("random")?, reference: score("reference")? };
        if scores.random == scores.reference {
            return Err(fail(format!("[{env}]: random and reference are equal")));
        }
        table.insert(env, scores);
    }
    Ok(table)
}

/// Per algorithm, normalised final scores across the envs it ran on (each env's runs one
/// group), aggregated as IQM, median, mean and optimality gap with their intervals; `None`
/// when the runs are all on one env.
pub fn across_envs(
    groups: &[RunGroup],
    table: &BTreeMap<String, Normalization>,
    boot: &Bootstrap,
) -> Option<String> {
    let runs: Vec<&RunCurve> = groups.iter().flat_map(|g| &g.runs).collect();
    if finals_by_env(&runs).len() < 2 {
        return None;
    }
    let mut rows = String::new();
    let mut notes = Vec::new();
    let algos: std::collections::BTreeSet<&str> =
        runs.iter().filter_map(|r| r.config.get("agent.algo").map(|v| bare(v))).collect();
    for algo in algos {
        match algo_row(algo, groups, table, boot) {
            Ok((row, note)) => {
                rows.push_str(&row);
                notes.extend(note);
            }
            Err(why) => notes.push(format!("{algo}: {why}")),
        }
    }
    let mut out = String::new();
    if !rows.is_empty() {
        out.push_str(
            "Across envs, normalised final eval (0 = random policy, 1 = reference; 95 % CIs):\n\n\
             | algo | envs | seeds per env | IQM | median | mean | optimality gap |\n\
             |---|---|---:|---:|---:|---:|---:|\n",
        );
        out.push_str(&rows);
    }
    for note in notes {
        let _ = writeln!(out, "Across envs: {note}");
    }
    Some(out)
}

/// One algorithm's row of [`across_envs`], and a note on envs left out or cut.
fn algo_row(
    algo: &str,
    groups: &[RunGroup],
    table: &BTreeMap<String, Normalization>,
    boot: &Bootstrap,
) -> Result<(String, Option<String>), String> {
    let of_algo =
        |g: &&RunGroup| g.runs[0].config.get("agent.algo").is_some_and(|v| bare(v) == algo);
    let mut by_env: BTreeMap<String, &RunGroup> = BTreeMap::new();
    let mut unknown = Vec::new();
    for group in groups.iter().filter(of_algo) {
        let env = group.runs[0].config.get(ENV).map_or("—", |v| bare(v)).to_string();
        if !table.contains_key(&env) {
            unknown.push(env);
        } else if by_env.insert(env.clone(), group).is_some() {
            return Err(format!("several settings on {env}; report one setting per env"));
        }
    }
    if by_env.is_empty() {
        return Err(format!(
            "no reference score for {} (give --normalize FILE)",
            unknown.join(", ")
        ));
    }
    let tasks: Vec<(String, Vec<f64>)> = by_env
        .iter()
        .map(|(env, g)| {
            (env.clone(), g.runs.iter().map(|r| table[env].normalize(r.last().1)).collect())
        })
        .collect();
    let (scores, cut) = matrix(&tasks);
    let cell = |stat: fn(&[Vec<f64>]) -> f64| {
        with_interval(stat(&scores), interval_of(boot, &scores, stat), 3)
    };
    let envs: Vec<&str> = by_env.keys().map(String::as_str).collect();
    let row = format!(
        "| {algo} | {} | {} | {} | {} | {} | {} |\n",
        envs.join(", "),
        scores.len(),
        cell(stats::aggregate_iqm),
        cell(stats::aggregate_median),
        cell(stats::aggregate_mean),
        cell(|s| stats::aggregate_optimality_gap(s, 1.0)),
    );
    let skipped = (!unknown.is_empty()).then(|| {
        format!(
            "{algo}: left out {} (no reference score; give --normalize FILE)",
            unknown.join(", ")
        )
    });
    let note = match (cut.map(|c| format!("{algo} {c}")), skipped) {
        (Some(a), Some(b)) => Some(format!("{a}\n{b}")),
        (a, b) => a.or(b),
    };
    Ok((row, note))
}
