//! `cinder tune`: a hyper-parameter study (TPE sampling, pruning, a study database) from the
//! command line. Thin: it parses the arguments, checks them before anything is created, and
//! hands the study to `cinder::tune`; `--worker` joins a study from another process, `--emit
//! slurm` writes a job array of such workers, `--status` reads the database.

mod plots;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Duration;

use clap::{Args, ValueEnum};

use cinder::config::Config;
use cinder::tune::{
    BEST_FILE, DATABASE_FILE, Objective, Pruner, Storage, StudyOptions, StudySettings, Trial,
    TrialState, best_trial, open_storage, postgres::redact, run_study, space,
};

use crate::signals::{INTERRUPTED_EXIT, stop_on_signals};

/// `cinder tune` arguments.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// The base config of every trial.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["status", "worker"])]
    config: Option<PathBuf>,
    /// A searched config key and its distribution: `KEY=uniform:A:B`, `loguniform:A:B`,
    /// `int:A:B` or `choice:V1,V2,...` (e.g. `nn.actor_hidden=choice:[64,64],[256,256]`;
    /// repeatable).
    #[arg(long = "space", value_name = "KEY=DIST")]
    space: Vec<String>,
    /// Override a base config value for every trial, as for `train` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    overrides: Vec<String>,
    /// Run the study until it has N trials (complete, pruned or failed; interrupted ones are
    /// replaced). The same command again continues it; a larger N adds trials. With
    /// --worker [default: the N of the command that made or last continued the study].
    #[arg(long, value_name = "N", required_unless_present_any = ["status", "worker"])]
    trials: Option<u64>,
    /// Each trial's seeds, run one after another: `0-2` or `0,3,7` [default: the base config's
    /// train.seed].
    #[arg(long, value_name = "SEEDS")]
    seeds: Option<String>,
    /// Trials at once, each in a worker thread [default: available cores / env.threads]; with
    /// --emit slurm, the number of worker tasks in the job array [default: 4].
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u64).range(1..))]
    jobs: Option<u64>,
    /// Env steps of every run [default: the base config's train.total_steps].
    #[arg(long, value_name = "N")]
    total_steps: Option<u64>,
    /// Stop every run at the first update boundary at or after N env steps and score it by
    /// its evaluation there, its schedules still spanning --total-steps: a trial then sees the
    /// first N steps of a full run (the learning rate annealed over all of it), not a run of N
    /// steps annealed to zero. A multiple of eval.every [default: runs train to --total-steps].
    #[arg(long, value_name = "N")]
    stop_after_steps: Option<u64>,
    /// Stop poor trials at an evaluation: `none`, `median` (Optuna's MedianPruner: 5 startup
    /// trials, never at a run's first evaluation) or `halving` (successive halving, rungs at
    /// 1, 3, 9, ... evaluations).
    #[arg(long, value_name = "P", default_value = "median")]
    pruner: String,
    /// What a trial is scored by, from its runs' evaluations averaged over its seeds: `final`
    /// (the last evaluation), `auc` (the mean over evaluation points) or `best`.
    #[arg(long, value_name = "O", default_value = "final")]
    objective: String,
    /// The sampler's seed: a study with one worker samples the same trials again.
    #[arg(long, value_name = "N", default_value_t = 0)]
    sampler_seed: u64,
    /// Random trials before TPE takes over (Optuna's n_startup_trials).
    #[arg(long, value_name = "N", default_value_t = 10)]
    startup_trials: usize,
    /// The study folder: the runs `DIR/trial_<n>/s<seed>/`, `DIR/best.toml`, the plots, and
    /// the database `DIR/study.sqlite` unless --storage puts it elsewhere.
    #[arg(long, value_name = "DIR", required_unless_present_any = ["status", "worker"])]
    out: Option<PathBuf>,
    /// The study database: `postgres://USER@HOST:PORT/DATABASE` (one study per database; for
    /// workers on several machines) or an SQLite file [default: DIR/study.sqlite]. Recorded in
    /// DIR/storage, where --worker and --status find it; give it to them on a machine without
    /// that file.
    #[arg(long, value_name = "URL")]
    storage: Option<String>,
    /// Join the study in DIR as one more worker process (on this machine or another that sees
    /// the study's storage), and run its trials until the study has its number of trials.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["config", "out", "space", "overrides", "emit"])]
    worker: Option<PathBuf>,
    /// A running trial whose worker has sent no heartbeat for this many seconds counts as lost
    /// (failed, interrupted, and replaced); a dead process on this host is seen at once.
    #[arg(long, value_name = "SECS", default_value_t = 60.0)]
    stale_after: f64,
    /// Instead of running: create the study and write DIR/tune.sbatch, a Slurm job array of
    /// --jobs workers that share it.
    #[arg(long, value_name = "WHAT")]
    emit: Option<Emit>,
    /// With --emit slurm: the time limit of each worker task (`#SBATCH --time`, editable later).
    #[arg(long, value_name = "D-HH:MM:SS", default_value = "04:00:00")]
    time: String,
    /// Print the study in DIR (its trials, the best one), write its plots, and exit.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["config", "trials", "out", "worker", "emit"])]
    status: Option<PathBuf>,
}

/// What `--emit` writes.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum Emit {
    /// `DIR/tune.sbatch`, a Slurm job array of workers.
    Slurm,
}

/// The file in a study folder naming its database when that is not `DIR/study.sqlite`.
const STORAGE_FILE: &str = "storage";
/// The batch script `--emit slurm` writes.
const SBATCH_FILE: &str = "tune.sbatch";

/// Runs `cinder tune`; the error is one line for the user.
pub fn run(args: TuneArgs) -> Result<(), String> {
    if let Some(dir) = &args.status {
        return print_status(dir, args.storage.as_deref());
    }
    if !(args.stale_after.is_finite() && args.stale_after > 0.0) {
        return Err(format!(
            "--stale-after {}: must be a positive number of seconds",
            args.stale_after
        ));
    }
    let (out, storage, settings, threads, n_trials) = match &args.worker {
        Some(dir) => {
            let storage = open_study_storage(dir, args.storage.as_deref())?;
            let settings = storage
                .settings()
                .map_err(|e| e.to_string())?
                .ok_or_else(|| format!("{}: the study database holds no study", dir.display()))?;
            let n_trials = match args.trials {
                Some(n) => n,
                None => storage.target().map_err(|e| e.to_string())?.ok_or_else(|| {
                    format!(
                        "{}: the study records no number of trials; give --trials N",
                        dir.display()
                    )
                })?,
            };
            let threads = settings.trial_config(&[], settings.seeds[0])?.env.resolved_threads();
            (dir.clone(), storage, settings, threads, n_trials)
        }
        None => {
            let (settings, threads) = settings_from_args(&args)?;
            let out = args.out.clone().ok_or("give --out DIR")?;
            let n_trials = args.trials.ok_or("give --trials N")?;
            let storage = create_or_check_study(&out, args.storage.as_deref(), &settings)?;
            storage.set_target(n_trials).map_err(|e| e.to_string())?;
            (out, storage, settings, threads, n_trials)
        }
    };
    if let Some(Emit::Slurm) = args.emit {
        let workers = args.jobs.unwrap_or(4) as usize;
        return emit_slurm(&out, workers, threads, &args.time, args.stale_after);
    }
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    // Each running trial stops after its current update and is recorded as interrupted.
    let stop = stop_on_signals("stopping the running trials after this update")?;
    let options = StudyOptions {
        n_trials,
        jobs: args.jobs.map_or((cores / threads).max(1), |j| j as usize),
        stop: Some(Arc::clone(&stop)),
        stale_after: Duration::from_secs_f64(args.stale_after),
        ..StudyOptions::default()
    };
    run_study(&out, storage.as_ref(), &settings, &options).map_err(|e| e.to_string())?;
    print_status(&out, args.storage.as_deref())?;
    if stop.load(Ordering::Relaxed) {
        let again: Vec<String> = std::env::args().skip(1).collect();
        println!("stopped; continue with `cinder {}`", again.join(" "));
        std::process::exit(INTERRUPTED_EXIT);
    }
    Ok(())
}

/// The study the command line describes, checked against the base config (every searched
/// value's edges load), and the most `env.threads` a trial uses.
fn settings_from_args(args: &TuneArgs) -> Result<(StudySettings, usize), String> {
    let path = args.config.as_ref().ok_or("give --config FILE (the base config)")?;
    let base = Config::load(path, &args.overrides).map_err(|e| e.to_string())?;
    let space = space::parse_space(&args.space, &args.overrides)?;
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let source = path.display().to_string();
    space::validate_space(&text, &source, &args.overrides, &space)?;
    let seeds = match &args.seeds {
        Some(s) => crate::sweep::parse_seeds(s)?,
        None => vec![base.train.seed],
    };
    let settings = StudySettings {
        cinder_version: env!("CARGO_PKG_VERSION").into(),
        base_config_path: source,
        base_config: base.to_toml(),
        space,
        seeds,
        total_steps: args.total_steps.unwrap_or(base.train.total_steps),
        stop_after_steps: args.stop_after_steps,
        objective: Objective::parse(&args.objective)?,
        pruner: Pruner::parse(&args.pruner)?,
        sampler_seed: args.sampler_seed,
        n_startup_trials: args.startup_trials,
    };
    // The base config as the study stores it must load, with a seed and the step budget.
    settings.trial_config(&[], settings.seeds[0])?;
    settings.check_stop()?;
    Ok((settings, base.env.resolved_threads()))
}

/// Where the study in `dir` keeps its database: DIR/storage's URL, or DIR/study.sqlite.
fn storage_location(dir: &Path) -> Result<Option<String>, String> {
    let file = dir.join(STORAGE_FILE);
    if file.is_file() {
        let text =
            std::fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))?;
        return Ok(Some(text.trim().to_string()));
    }
    let db = dir.join(DATABASE_FILE);
    Ok(db.is_file().then(|| db.display().to_string()))
}

/// Opens the database of the study in `dir`: at `storage` if given (a worker or `--status` on
/// a machine without the study folder's `storage` file), else where the folder says.
fn open_study_storage(dir: &Path, storage: Option<&str>) -> Result<Box<dyn Storage>, String> {
    let location = match storage {
        Some(url) => url.to_string(),
        None => storage_location(dir)?.ok_or_else(|| {
            format!(
                "{}: no study here (no {DATABASE_FILE}, no {STORAGE_FILE}; give --storage URL)",
                dir.display()
            )
        })?,
    };
    open_storage(&location).map_err(|e| e.to_string())
}

/// Opens the study in `out` (its database at `storage`, or DIR/study.sqlite), creating it, or
/// checks that the study there is this one.
fn create_or_check_study(
    out: &Path,
    storage: Option<&str>,
    settings: &StudySettings,
) -> Result<Box<dyn Storage>, String> {
    let recorded = storage_location(out)?;
    if recorded.is_none() && std::fs::read_dir(out).is_ok_and(|mut e| e.next().is_some()) {
        return Err(format!(
            "{}: exists and holds no study ({DATABASE_FILE} or {STORAGE_FILE}); pick another --out",
            out.display()
        ));
    }
    let location = match (storage, &recorded) {
        (Some(given), Some(had)) if out.join(STORAGE_FILE).is_file() && given != had => {
            return Err(format!(
                "{}: the study's database is {}, not {}",
                out.display(),
                redact(had),
                redact(given)
            ));
        }
        (Some(given), _) => given.to_string(),
        (None, Some(had)) => had.clone(),
        (None, None) => out.join(DATABASE_FILE).display().to_string(),
    };
    let created = !out.exists();
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let db = match open_storage(&location) {
        Ok(db) => db,
        Err(e) => {
            if created {
                // Nothing is left behind by a study that could not start.
                let _ = std::fs::remove_dir_all(out);
            }
            return Err(e.to_string());
        }
    };
    if let Some(given) = storage {
        write_private(&out.join(STORAGE_FILE), &format!("{given}\n"))?;
    }
    match db.settings().map_err(|e| e.to_string())? {
        Some(recorded) => match settings.difference(&recorded) {
            Some(diff) => Err(format!("{} holds another study: {diff}", redact(&location))),
            None => Ok(db),
        },
        None => {
            db.create_study(settings).map_err(|e| e.to_string())?;
            Ok(db)
        }
    }
}

/// Writes `text` to `path` readable by its owner only (a database URL may hold a password).
fn write_private(path: &Path, text: &str) -> Result<(), String> {
    use std::io::Write;
    let fail = |e: std::io::Error| format!("{}: {e}", path.display());
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create(true).truncate(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::mode(&mut options, 0o600);
    options.open(path).and_then(|mut f| f.write_all(text.as_bytes())).map_err(fail)
}

/// Writes `out/tune.sbatch`: a job array of `workers` tasks, each `cinder tune --worker DIR`.
fn emit_slurm(
    out: &Path,
    workers: usize,
    cpus: usize,
    time: &str,
    stale_after: f64,
) -> Result<(), String> {
    let out = std::path::absolute(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let exe = std::env::current_exe().map_err(|e| format!("finding the cinder binary: {e}"))?;
    let logs = out.join("slurm");
    std::fs::create_dir_all(&logs).map_err(|e| format!("{}: {e}", logs.display()))?;
    let quote = |p: &Path| format!("'{}'", p.display().to_string().replace('\'', r"'\''"));
    let name = out.file_name().map_or("tune".into(), |s| s.to_string_lossy().into_owned());
    let script = out.join(SBATCH_FILE);
    let text = format!(
        "#!/bin/bash\n\
         # Written by `cinder tune --emit slurm`: {workers} workers sharing the study in {dir}.\n\
         # Submit with `sbatch {script}`; follow with `cinder tune --status {dir}`.\n\
         # Each worker claims trials until the study has its number of trials; a worker that is\n\
         # killed loses only its trial in flight, which the others mark failed and replace.\n\
         # Submitting again continues the study. Workers on several nodes need the study on a\n\
         # PostgreSQL server (--storage postgres://...): SQLite's locks do not hold over NFS.\n\
         #SBATCH --job-name=cinder-{name}\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --time={time}\n\
         #SBATCH --output={logs}/worker_%a.out\n\
         set -euo pipefail\n\
         exec {exe} tune --worker {dir} --jobs 1 --stale-after {stale_after}\n",
        dir = quote(&out),
        script = script.display(),
        last = workers.max(1) - 1,
        logs = logs.display(),
        exe = quote(&exe),
    );
    std::fs::write(&script, text).map_err(|e| format!("{}: {e}", script.display()))?;
    println!(
        "wrote {} ({workers} worker {}); submit it with `sbatch {}`",
        script.display(),
        if workers == 1 { "task" } else { "tasks" },
        script.display()
    );
    Ok(())
}

/// `--status`: one line per trial, the counts and the best trial; writes the plots.
fn print_status(dir: &Path, storage: Option<&str>) -> Result<(), String> {
    let storage = open_study_storage(dir, storage)?;
    let settings = storage.settings().map_err(|e| e.to_string())?.ok_or("an empty study")?;
    let trials = storage.trials().map_err(|e| e.to_string())?;
    for t in &trials {
        println!("{}", trial_line(t));
    }
    let count = |s: TrialState| trials.iter().filter(|t| t.state == s).count();
    let interrupted = trials.iter().filter(|t| t.interrupted).count();
    let target = storage.target().map_err(|e| e.to_string())?;
    println!(
        "{}: {} trials{}: {} complete, {} pruned, {} failed ({interrupted} of them interrupted), {} running",
        dir.display(),
        trials.len(),
        target.map_or(String::new(), |n| format!(" (study of {n})")),
        count(TrialState::Complete),
        count(TrialState::Pruned),
        count(TrialState::Failed),
        count(TrialState::Running),
    );
    // Each run's steps to its last evaluation, summed over every trial's seeds.
    let mut last = std::collections::BTreeMap::<(u64, u64), u64>::new();
    for t in &trials {
        for r in &t.reports {
            let steps = last.entry((t.number, r.seed)).or_default();
            *steps = (*steps).max(r.env_steps);
        }
    }
    let steps: u64 = last.values().sum();
    println!("env steps trained (to each trial's last evaluation): {steps}");
    match best_trial(&trials) {
        Some(best) => println!(
            "best: trial {} ({} {:.4}): {} (config: {})",
            best.number,
            settings.objective.name(),
            best.value.unwrap_or(f64::NAN),
            params_text(best),
            dir.join(BEST_FILE).display()
        ),
        None => println!("best: none yet (no complete trial)"),
    }
    plots::write_plots(dir, &settings.space, &trials, settings.objective.name())
}

fn params_text(t: &Trial) -> String {
    t.params.iter().map(|p| format!("{}={}", p.key, p.value)).collect::<Vec<_>>().join(" ")
}

/// `trial 3  complete  -123.4567  agent.lr=0.001 ...`, with the error of a failed trial.
fn trial_line(t: &Trial) -> String {
    let value = t.value.map_or("-".to_string(), |v| format!("{v:.4}"));
    let last = t.reports.last().map_or(String::new(), |r| {
        format!("  (last eval {:.2} at {} env steps, seed {})", r.value, r.env_steps, r.seed)
    });
    let error = t.error.as_ref().map_or(String::new(), |e| format!("  [{e}]"));
    format!(
        "trial {:<4} {:<9} {:>12}  {}{last}{error}",
        t.number,
        t.state.name(),
        value,
        params_text(t)
    )
}
