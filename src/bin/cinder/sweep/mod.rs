//! `cinder sweep`: many ordinary runs (grid points × seeds) from one command, run by a local pool
//! of child processes or by a Slurm job array. Each run is a normal run directory
//! `DIR/<point>/s<seed>/`, so `eval`, `report`, `plot` and `train --resume` work on it as on any
//! other; the sweep itself only adds `DIR/sweep.toml` (what was asked, to refuse a different
//! sweep in the same folder), `DIR/base.toml` (the resolved base config every run starts from,
//! so that editing or moving the config file while the sweep runs changes none of its runs) and
//! a `sweep.log` per run (its output and exit, from which `--status` and a second invocation
//! tell what is left to do).

mod pool;
mod progress;
mod slurm;
mod spec;
mod state;

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use crate::signals::INTERRUPTED_EXIT;
use cinder::config::Config;
use pool::{Job, PoolOptions, Start};
pub use spec::flatten;
pub use spec::parse_seeds;
use spec::{Grid, SweepSpec};
pub use state::{LOG_FILE, RunState};

/// `cinder sweep` arguments.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The base config of every run.
    #[arg(long, value_name = "FILE", required_unless_present_any = ["status", "task"])]
    config: Option<PathBuf>,
    /// A config key and its values, e.g. `agent.lr=1e-3,3e-4` (repeatable: the runs are the
    /// cartesian product of all grids and the seeds).
    #[arg(long = "grid", value_name = "KEY=V1,V2,...")]
    grids: Vec<String>,
    /// Override a base config value for every run, as for `train` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    overrides: Vec<String>,
    /// Seeds: a range `0-4` or a list `0,3,7` [default: the base config's train.seed].
    #[arg(long, value_name = "SEEDS")]
    seeds: Option<String>,
    /// Runs at once [default: available cores / env.threads]; with --emit slurm, the array's
    /// %M limit [default: all].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    jobs: Option<u64>,
    /// Env steps of every run [default: the base config's train.total_steps].
    #[arg(long, value_name = "N")]
    total_steps: Option<u64>,
    /// The sweep folder [default: runs/sweep-<config stem>].
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Start failed runs over (otherwise they are left as they are and reported).
    #[arg(long)]
    retry_failed: bool,
    /// Stop every run resumably at this many env steps (as `train --stop-after-steps`).
    #[arg(long, value_name = "N")]
    stop_after_steps: Option<u64>,
    /// Instead of running: write DIR/sweep.sbatch, a Slurm job array of the runs.
    #[arg(long, value_name = "WHAT")]
    emit: Option<Emit>,
    /// With --emit slurm: the time limit of each task (`#SBATCH --time`, editable later).
    #[arg(long, value_name = "D-HH:MM:SS", default_value = "01:00:00")]
    time: String,
    /// Print the state of every run of the sweep in DIR, and exit.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["config", "task", "emit", "overrides"])]
    status: Option<PathBuf>,
    /// Train only run number I of the sweep in DIR (what a Slurm array task does).
    #[arg(long, value_name = "I", requires = "dir", conflicts_with_all = ["config", "emit", "overrides"])]
    task: Option<usize>,
    /// With --task: the sweep folder.
    #[arg(value_name = "DIR", requires = "task")]
    dir: Option<PathBuf>,
}

/// What `--emit` writes.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum Emit {
    /// `DIR/sweep.sbatch`, a Slurm job array.
    Slurm,
}

/// The file recording a sweep in its folder.
const SWEEP_FILE: &str = "sweep.toml";

/// The resolved base config in the sweep folder, which every run of the sweep starts from.
const BASE_FILE: &str = "base.toml";

/// Runs `cinder sweep`; the error is one line for the user.
pub fn run(args: SweepArgs) -> Result<(), String> {
    if let Some(dir) = &args.status {
        return print_status(dir);
    }
    if let (Some(task), Some(dir)) = (args.task, &args.dir) {
        let spec = read_record(dir)?;
        write_base(dir, &spec)?;
        let runs = spec.runs();
        let run = runs.get(task).ok_or_else(|| {
            format!(
                "--task {task}: {} has {} runs (0-{})",
                dir.display(),
                runs.len(),
                runs.len() - 1
            )
        })?;
        let job = plan(dir, std::slice::from_ref(run), args.retry_failed, true);
        return run_jobs(&spec, dir, job, 1, &args);
    }
    let spec = spec_from_args(&args)?;
    let threads = spec.validate()?;
    let out = args.out.clone().unwrap_or_else(|| default_out(&spec.base_config));
    open_sweep_dir(&out, &spec)?;
    if let Some(Emit::Slurm) = args.emit {
        return emit_slurm(&spec, &out, args.jobs, threads, &args.time);
    }
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let jobs = args.jobs.map_or((cores / threads).max(1), |j| j as usize);
    let todo = plan(&out, &spec.runs(), args.retry_failed, false);
    run_jobs(&spec, &out, todo, jobs, &args)
}

/// The sweep the command line describes (not yet validated against the config).
fn spec_from_args(args: &SweepArgs) -> Result<SweepSpec, String> {
    let path = args.config.as_ref().ok_or("give --config FILE (the base config)")?;
    let base = Config::load(path, &args.overrides).map_err(|e| e.to_string())?;
    let mut grid: Vec<Grid> = Vec::new();
    for arg in &args.grids {
        let g = Grid::parse(arg)?;
        if grid.iter().any(|other| other.key == g.key) {
            return Err(format!("--grid {}: the key is given twice", g.key));
        }
        grid.push(g);
    }
    let seeds = match &args.seeds {
        Some(s) => parse_seeds(s)?,
        None => vec![base.train.seed],
    };
    Ok(SweepSpec {
        cinder_version: env!("CARGO_PKG_VERSION").into(),
        base_config: std::path::absolute(path).map_err(|e| format!("{}: {e}", path.display()))?,
        set: args.overrides.clone(),
        total_steps: args.total_steps.unwrap_or(base.train.total_steps),
        seeds,
        grid,
        base,
    })
}

/// `runs/sweep-<config stem>`: the same command finds the same folder again.
fn default_out(config: &Path) -> PathBuf {
    let stem = config.file_stem().map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from("runs").join(format!("sweep-{stem}"))
}

/// Creates the sweep folder with its `sweep.toml` and `base.toml`, or checks that the sweep
/// already there is this one.
fn open_sweep_dir(out: &Path, spec: &SweepSpec) -> Result<(), String> {
    let file = out.join(SWEEP_FILE);
    if file.is_file() {
        let recorded = read_record(out)?;
        return match spec.difference(&recorded) {
            Some(diff) => Err(format!("{} holds another sweep: {diff}", out.display())),
            None => write_base(out, &recorded),
        };
    }
    if std::fs::read_dir(out).is_ok_and(|mut entries| entries.next().is_some()) {
        return Err(format!(
            "{}: exists and holds no {SWEEP_FILE}; pick another --out",
            out.display()
        ));
    }
    let text = toml::to_string(spec).map_err(|e| format!("{}: {e}", file.display()))?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    write_base(out, spec)?;
    std::fs::write(&file, text).map_err(|e| format!("{}: {e}", file.display()))
}

/// Writes `out/base.toml`, the base config `spec` records, unless it is there (a sweep made by
/// an older cinder has none). Atomically: Slurm tasks of one sweep may write it at once.
fn write_base(out: &Path, spec: &SweepSpec) -> Result<(), String> {
    let file = out.join(BASE_FILE);
    if file.is_file() {
        return Ok(());
    }
    let tmp = out.join(format!(".{BASE_FILE}.{}", std::process::id()));
    let io = |e: std::io::Error| format!("{}: {e}", file.display());
    std::fs::write(&tmp, spec.base.to_toml()).map_err(io)?;
    std::fs::rename(&tmp, &file).map_err(io)
}

/// The sweep recorded in `dir/sweep.toml`.
fn read_record(dir: &Path) -> Result<SweepSpec, String> {
    let file = dir.join(SWEEP_FILE);
    let text = std::fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))?;
    toml::from_str(&text).map_err(|e| format!("{}: {}", file.display(), e.message()))
}

/// What to do for each of `runs`: skip the done and running ones, resume the interrupted,
/// start the rest; a failed run is started over only if `retry_failed`. A Slurm task (`owner`)
/// takes over a run last seen running on another host: Slurm runs one task i at a time, so
/// that process is gone (a node failed, or the job was killed without time to record it).
fn plan(out: &Path, runs: &[spec::RunSpec], retry_failed: bool, owner: bool) -> Vec<Job> {
    let mut jobs = Vec::new();
    for run in runs {
        let dir = run.dir(out);
        let resumable = RunState::is_resumable(&dir);
        let planned = RunState::of(&dir);
        let start = match &planned {
            RunState::Running { elsewhere: true, .. } if owner && resumable => Start::Resume,
            RunState::Running { elsewhere: true, .. } if owner => Start::Fresh,
            RunState::Done | RunState::Running { .. } => continue,
            RunState::Interrupted { resumable: true } => Start::Resume,
            RunState::Failed { error } if !retry_failed => {
                eprintln!(
                    "cinder sweep: {} failed ({error}); skipped (--retry-failed starts it over)",
                    run.name()
                );
                continue;
            }
            RunState::Interrupted { resumable: false }
            | RunState::Pending
            | RunState::Failed { .. } => Start::Fresh,
        };
        jobs.push(Job { run: run.clone(), dir, start, planned });
    }
    jobs
}

/// Runs `todo` in the pool and says how the sweep stands; exits with status 130 when a signal
/// stopped it.
fn run_jobs(
    spec: &SweepSpec,
    out: &Path,
    todo: Vec<Job>,
    jobs: usize,
    args: &SweepArgs,
) -> Result<(), String> {
    let all = spec.runs();
    let done_before = all.iter().filter(|r| RunState::of(&r.dir(out)) == RunState::Done).count();
    let options = PoolOptions {
        base_file: out.join(BASE_FILE),
        jobs,
        stop_after_steps: args.stop_after_steps,
        total_runs: all.len(),
        done_before,
    };
    let outcome = pool::run_pool(spec, todo, &options)?;
    let done = all.iter().filter(|r| RunState::of(&r.dir(out)) == RunState::Done).count();
    println!("{}: {done} of {} runs done", out.display(), all.len());
    if outcome.interrupted {
        let again: Vec<String> = std::env::args().skip(1).map(|a| shell_quote(&a)).collect();
        println!("stopped; continue with `cinder {}`", again.join(" "));
        std::process::exit(INTERRUPTED_EXIT);
    }
    match outcome.failed.len() {
        0 => Ok(()),
        n => Err(format!(
            "{n} {} failed (see `cinder sweep --status {}`; --retry-failed starts {} over)",
            if n == 1 { "run" } else { "runs" },
            out.display(),
            if n == 1 { "it" } else { "them" }
        )),
    }
}

/// `arg` quoted for a POSIX shell if it needs it.
fn shell_quote(arg: &str) -> String {
    if arg.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=+,:@%".contains(c)) {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', r"'\''"))
    }
}

/// Writes `out/sweep.sbatch` and the folder its tasks write their output to.
fn emit_slurm(
    spec: &SweepSpec,
    out: &Path,
    jobs: Option<u64>,
    cpus: usize,
    time: &str,
) -> Result<(), String> {
    let out = std::path::absolute(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let exe = std::env::current_exe().map_err(|e| format!("finding the cinder binary: {e}"))?;
    let n = spec.runs().len();
    let at_once = jobs.map_or(n, |j| j as usize);
    let logs = out.join(slurm::OUTPUT_DIR);
    std::fs::create_dir_all(&logs).map_err(|e| format!("{}: {e}", logs.display()))?;
    let script = out.join("sweep.sbatch");
    std::fs::write(&script, slurm::sbatch_script(spec, &out, &exe, at_once, cpus, time))
        .map_err(|e| format!("{}: {e}", script.display()))?;
    println!(
        "wrote {} ({n} {}, at most {} at once); submit it with `sbatch {}`",
        script.display(),
        if n == 1 { "task" } else { "tasks" },
        at_once.min(n),
        script.display()
    );
    Ok(())
}

/// `--status`: one line per run, then the counts.
fn print_status(dir: &Path) -> Result<(), String> {
    let spec = read_record(dir)?;
    let runs = spec.runs();
    let width = runs.iter().map(|r| r.name().len()).max().unwrap_or(0);
    let mut counts = std::collections::BTreeMap::<&str, usize>::new();
    for run in &runs {
        let run_dir = run.dir(dir);
        let state = RunState::of(&run_dir);
        let steps = match state {
            RunState::Done => spec.total_steps,
            _ => RunState::steps_in(&run_dir)
                .map_err(|e| format!("{}: {e}", run.name()))?
                .min(spec.total_steps),
        };
        let word = match state {
            RunState::Pending => "pending",
            RunState::Running { .. } => "running",
            RunState::Interrupted { .. } => "interrupted",
            RunState::Failed { .. } => "failed",
            RunState::Done => "done",
        };
        *counts.entry(word).or_default() += 1;
        println!("{:<width$}  {:>9}/{} env steps  {state}", run.name(), steps, spec.total_steps);
    }
    let counts: Vec<String> = counts.iter().map(|(w, n)| format!("{n} {w}")).collect();
    let noun = if runs.len() == 1 { "run" } else { "runs" };
    println!("{} {noun}: {}", runs.len(), counts.join(", "));
    Ok(())
}
