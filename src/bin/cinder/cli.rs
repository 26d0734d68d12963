//! The `cinder` command line: `train` (also the bare `cinder --config FILE`), `eval`, `report`,
//! `plot`, `bench`, `render`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::Ordering;

use clap::{Args, Parser, Subcommand};

use crate::plot::{EVAL_RETURN, learning_curves, performance_profiles};
use crate::report::{RunGroup, Skipped, common_target, find_runs, group_runs};
use crate::signals::{INTERRUPTED_EXIT, stop_on_signals};
use crate::statistics::{across_envs, against_baseline, compare, normalizations};
use cinder::config::Config;
use cinder::export::ExportOptions;
use cinder::policy::Policy;
use cinder::stats::{Bootstrap, DEFAULT_PROFILE_REPS, DEFAULT_REPS};
use cinder::train::{LogLines, Observer, TrainError, TrainOptions, train};

/// On-policy deep RL (A2C, PPO) in Rust: train, evaluate and benchmark agents.
#[derive(Debug, Parser)]
#[command(name = "cinder", version, args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Without a subcommand: train (`cinder --config FILE` = `cinder train --config FILE`).
    #[command(flatten)]
    train: Option<TrainArgs>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Train an agent from a TOML config.
    Train(TrainArgs),
    /// Evaluate a checkpoint with its deterministic policy.
    Eval(crate::eval::EvalArgs),
    /// Results of finished runs as Markdown tables, per setting (and per seed for one).
    Report(ReportArgs),
    /// Speed benchmarks (a benchmark, not a test: run it on an idle machine).
    Bench(BenchArgs),
    /// Learning curves of groups of runs (mean and min–max over seeds) as an SVG or PNG.
    Plot(PlotArgs),
    /// Train many runs (grid points × seeds) at once, locally or as a Slurm job array.
    Sweep(crate::sweep::SweepArgs),
    /// Search hyper-parameters: TPE sampling, pruning, a study database (SQLite or PostgreSQL)
    /// shared by workers, locally or on Slurm.
    Tune(crate::tune::TuneArgs),
    /// Write a checkpoint's deterministic policy as an ONNX model.
    Export(ExportArgs),
    /// The config reference: every key with its default, allowed values and meaning.
    Config(ConfigArgs),
    /// Watch checkpoints' evaluation episodes: a GIF, an MP4 or PNG frames, tiled and labelled.
    Render(crate::render::RenderArgs),
}

#[derive(Debug, Args)]
struct ConfigArgs {
    /// Print the reference as a complete, commented TOML config (the defaults).
    #[arg(long, required = true)]
    defaults: bool,
    /// As the Markdown page docs/reference/config.md.
    #[arg(long)]
    markdown: bool,
}

#[derive(Debug, Args)]
struct ExportArgs {
    /// A checkpoint folder: RUN/last, RUN/best or RUN/checkpoints/step_N.
    #[arg(long, value_name = "PATH")]
    checkpoint: PathBuf,
    /// The ONNX file to write.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    output: PathBuf,
}

#[derive(Debug, Args)]
struct BenchArgs {
    #[command(subcommand)]
    what: BenchWhat,
}

#[derive(Debug, Subcommand)]
enum BenchWhat {
    /// MuJoCo `mj_step`, one env step, and VecEnv throughput on 1 and 2 threads.
    #[cfg(feature = "mujoco")]
    Env {
        /// The MuJoCo env to time (a registry id, e.g. Ant-v4).
        #[arg(long, value_name = "ID", default_value = "Walker2d-v4")]
        env: String,
    },
    /// A Gymnasium env run in Python: its own step time, the same driven by cinder (the
    /// bridge's overhead), and VecEnv throughput on 1 and 2 threads.
    #[cfg(feature = "gymnasium")]
    Gymnasium {
        /// A config with `env.backend = "gymnasium"`.
        #[arg(long, value_name = "FILE", default_value = "configs/ppo_lunarlander.toml")]
        config: PathBuf,
        /// Steps of each measurement.
        #[arg(long, value_name = "N", default_value_t = 20_000)]
        steps: u64,
        /// Override a config value, as for `train` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
    },
    /// Policy inference and one PPO minibatch update, at Walker2d-v4's sizes.
    Learner {
        /// Repetitions of each measurement (the fastest is reported).
        #[arg(long, default_value_t = 10)]
        rounds: usize,
    },
    /// A fixed-size training run (evaluation only at the start and end, timed apart) with its
    /// time breakdown and env steps per second.
    Train {
        /// The config to train.
        #[arg(long, value_name = "FILE", default_value = "configs/ppo_walker.toml")]
        config: PathBuf,
        /// Env steps to train.
        #[arg(long, value_name = "N", default_value_t = 100_000)]
        steps: u64,
        /// Override a config value, as for `train` (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
    },
}

#[derive(Debug, Args)]
struct ReportArgs {
    /// Run directories, or folders holding them at any depth (a sweep, a mix of settings).
    #[arg(required = true, value_name = "RUN")]
    runs: Vec<PathBuf>,
    /// Report the first env step at which the evaluation return reached this [default: the
    /// runs' train.target_return, if they agree].
    #[arg(long, value_name = "RETURN", allow_negative_numbers = true)]
    target: Option<f64>,
    /// Group by this config key alone (e.g. agent.lr), averaging over everything else
    /// [default: by algorithm, env and every key that differs between runs].
    #[arg(long, value_name = "KEY")]
    group_by: Option<String>,
    /// The probability that a run of A ends above a run of B, with its 95 % interval: each a
    /// group label as the table prints it, or `KEY=VALUE[,KEY=VALUE...]` selecting runs.
    #[arg(long, num_args = 2, value_names = ["A", "B"])]
    compare: Vec<String>,
    /// For every other group, the probability that a run of it ends above a run of this one,
    /// with its 95 % interval: a group label, or `KEY=VALUE[,KEY=VALUE...]` selecting runs.
    #[arg(long, value_name = "B")]
    baseline: Option<String>,
    #[command(flatten)]
    stats: StatsArgs,
}

/// The bootstrap and normalisation of `report` and `plot --profile` (docs/guide/statistics.md).
#[derive(Debug, Args)]
struct StatsArgs {
    /// Seed of the bootstrap's resampling.
    #[arg(long, value_name = "N", default_value_t = 0)]
    seed: u64,
    /// Bootstrap repetitions [default: 50000, rliable's; 2000 for --profile, rliable's too].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    reps: Option<u64>,
    /// Random and reference scores per env, overriding and extending the built-in ones: a TOML
    /// table per env id, e.g. `[Walker2d-v4]` with `random = 2.6` and `reference = 3589`.
    #[arg(long, value_name = "FILE")]
    normalize: Option<PathBuf>,
}

impl StatsArgs {
    fn bootstrap(&self, default_reps: usize) -> Bootstrap {
        let reps = self.reps.map_or(default_reps, |r| r as usize);
        Bootstrap { reps, seed: self.seed, ..Bootstrap::default() }
    }
}

#[derive(Debug, Args)]
struct PlotArgs {
    /// Folders of runs, grouped as `cinder report` groups them (one curve per group).
    #[arg(value_name = "RUN", conflicts_with = "groups")]
    runs: Vec<PathBuf>,
    /// With RUN folders: group by this config key alone (as for `report`).
    #[arg(long, value_name = "KEY", requires = "runs")]
    group_by: Option<String>,
    /// A curve: `LABEL=FOLDER`, the folder holding one run directory per seed (repeatable).
    #[arg(long = "group", value_name = "LABEL=FOLDER", required_unless_present = "runs")]
    groups: Vec<String>,
    /// Output file, `.svg` or `.png`.
    // Required in run_plot: as a conditional here, clap names it after --group when both are
    // missing, the order `cinder plot` alone has always reported.
    #[arg(long, value_name = "FILE", required_unless_present = "runs")]
    out: Option<PathBuf>,
    /// Title above the plot.
    #[arg(long, default_value = "")]
    title: String,
    /// Draw a dashed line at this return [default: the runs' train.target_return, if they
    /// agree].
    #[arg(long, value_name = "RETURN", allow_negative_numbers = true)]
    target: Option<f64>,
    /// Plot this column of the runs' train.csv instead of the evaluation return: entropy,
    /// approx_kl, clip_fraction, actor_loss, critic_loss, explained_variance, lr, ... (no
    /// target line unless --target is given).
    #[arg(long, value_name = "COLUMN")]
    metric: Option<String>,
    /// With --metric: average the column over this many consecutive updates.
    #[arg(long, value_name = "UPDATES", default_value_t = 10, requires = "metric")]
    window: usize,
    /// Performance profiles instead of learning curves: per group, the fraction of runs whose
    /// final evaluation is above each threshold, with 95 % bootstrap bands (normalised scores
    /// when the groups span several envs).
    #[arg(long, conflicts_with = "metric")]
    profile: bool,
    #[command(flatten)]
    stats: StatsArgs,
}

#[derive(Debug, Args)]
struct TrainArgs {
    /// The run's TOML config (see configs/); required unless --resume.
    // Not `required_unless_present`: that would make the bare `cinder` a usage error.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Continue the run in DIR from its last/ checkpoint, with its own config.toml; only
    /// --total-steps may change (to extend a run). Logs past the checkpoint are cut off.
    #[arg(
        long,
        value_name = "DIR",
        conflicts_with_all = ["config", "seed", "run_dir", "overrides"]
    )]
    resume: Option<PathBuf>,
    /// Seed of every random stream (overrides train.seed).
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Env steps to train for (overrides train.total_steps).
    #[arg(long, value_name = "N")]
    total_steps: Option<u64>,
    /// Run directory [default: runs/<config>-s<seed>-<UTC time>]; must not hold a run.
    #[arg(long, value_name = "DIR")]
    run_dir: Option<PathBuf>,
    /// Override a config value, e.g. `--set agent.lr=1e-3` (repeatable; TOML values).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    overrides: Vec<String>,
    /// Stop as Ctrl-C does at the first update boundary at or after N env steps, and exit with
    /// status 0: the evaluation under way (evaluations run beside training, each until the next
    /// evaluation point) is waited for, and last/ is written at that boundary, which the run
    /// resumes from (`--resume`), logging as if it had never stopped.
    #[arg(long, value_name = "N")]
    stop_after_steps: Option<u64>,
    /// No progress bar, plain log lines only.
    #[arg(long)]
    quiet: bool,
}

/// Runs the parsed command line; the error is one line for the user.
pub fn run(cli: Cli) -> Result<(), String> {
    match (cli.command, cli.train) {
        (Some(Command::Train(args)), _) | (None, Some(args)) => run_train(args),
        (Some(Command::Eval(args)), _) => crate::eval::run(args),
        (Some(Command::Report(args)), _) => run_report(args),
        (Some(Command::Bench(args)), _) => run_bench(args),
        (Some(Command::Plot(args)), _) => run_plot(args),
        (Some(Command::Sweep(args)), _) => crate::sweep::run(args),
        (Some(Command::Tune(args)), _) => crate::tune::run(args),
        (Some(Command::Export(args)), _) => run_export(args),
        (Some(Command::Config(args)), _) => {
            let reference = if args.markdown {
                cinder::config::reference_markdown()
            } else {
                cinder::config::reference_toml()
            };
            print!("{reference}");
            Ok(())
        }
        (Some(Command::Render(args)), _) => crate::render::run(args),
        (None, None) => Err("nothing to do: give --config FILE, or see `cinder --help`".into()),
    }
}

fn run_train(args: TrainArgs) -> Result<(), String> {
    let (config, run_dir) = match (&args.resume, &args.config) {
        (Some(dir), _) => (resumed_config(dir, args.total_steps)?, dir.clone()),
        (None, Some(path)) => {
            // Flags are overrides too, so that they go through the same validation.
            let mut overrides = Vec::new();
            if let Some(seed) = args.seed {
                overrides.push(format!("train.seed={seed}"));
            }
            if let Some(steps) = args.total_steps {
                overrides.push(format!("train.total_steps={steps}"));
            }
            overrides.extend(args.overrides);
            let config = Config::load(path, &overrides).map_err(|e| e.to_string())?;
            let run_dir = args.run_dir.unwrap_or_else(|| default_run_dir(path, config.train.seed));
            check_fresh_run_dir(&run_dir)?;
            (config, run_dir)
        }
        (None, None) => return Err("give --config FILE, or --resume RUN to continue a run".into()),
    };
    let resume = args.resume.is_some();
    let interrupted = stop_on_signals("stopping after this update, then writing last/")?;
    let options = TrainOptions {
        run_dir: run_dir.clone(),
        resume,
        stop_after_steps: args.stop_after_steps,
        stop: Some(Arc::clone(&interrupted)),
    };
    // A bar on a terminal, else a log line per evaluation (which sweeps' logs keep).
    let (mut bar, mut lines) = (crate::progress::ProgressBar::default(), LogLines);
    let shown: &mut dyn Observer =
        if !args.quiet && std::io::stderr().is_terminal() { &mut bar } else { &mut lines };
    let result = train(&config, &options, &mut [shown]);
    drop(bar);
    let summary = match result {
        Ok(summary) => summary,
        Err(TrainError::Stopped { env_steps, checkpoint, .. }) => {
            let (run, checkpoint) = (run_dir.display(), checkpoint.display());
            println!(
                "{run}: stopped at {env_steps} env steps, {checkpoint} written; \
                 continue with `{} train --resume {run}`",
                invocation()
            );
            if interrupted.load(Ordering::Relaxed) {
                // Everything is written and flushed; the status tells scripts it was interrupted.
                std::process::exit(INTERRUPTED_EXIT);
            }
            return Ok(());
        }
        Err(e) => return Err(e.to_string()),
    };
    let best = summary
        .best_eval
        .map_or("none".into(), |b| format!("{:.1} at {} steps", b.return_mean, b.env_steps));
    let last = summary.final_eval.map_or("none".into(), |b| format!("{:.1}", b.return_mean));
    let run = run_dir.display();
    println!(
        "{run}: {} env steps in {:.1} s ({:.0} steps/s without eval); final eval {last}, best {best}",
        summary.env_steps, summary.wall_s, summary.train_sps
    );
    let bin = invocation();
    println!(
        "next: `{bin} eval --checkpoint {run}/best`, \
         `{bin} plot --group {}={run} --out {run}/curve.svg`",
        summary.algo
    );
    Ok(())
}

/// How to run this binary again, as the user did: `cargo run --release --` when `cargo run`
/// started it (its parent process is cargo), else the command it was started as.
fn invocation() -> String {
    let parent =
        std::fs::read_to_string(format!("/proc/{}/comm", std::os::unix::process::parent_id()));
    if parent.is_ok_and(|comm| comm.trim() == "cargo") {
        return "cargo run --release --".into();
    }
    std::env::args().next().unwrap_or_else(|| "cinder".into())
}

/// The config of the run in `dir`, with `total_steps` changed if given.
fn resumed_config(dir: &Path, total_steps: Option<u64>) -> Result<Config, String> {
    let path = cinder::run_dir::RunDir::new(dir).config_toml();
    if !path.is_file() {
        return Err(format!("{}: not a run directory (no config.toml)", dir.display()));
    }
    let overrides: Vec<String> =
        total_steps.map(|n| format!("train.total_steps={n}")).into_iter().collect();
    Config::load(&path, &overrides).map_err(|e| e.to_string())
}

/// The default run directory: `runs/<config stem>-s<seed>-<UTC timestamp>`.
fn default_run_dir(config_path: &Path, seed: u64) -> PathBuf {
    let stem = config_path.file_stem().map_or("run".into(), |s| s.to_string_lossy().into_owned());
    let now = jiff::Timestamp::now().strftime("%Y%m%d-%H%M%S");
    PathBuf::from("runs").join(format!("{stem}-s{seed}-{now}"))
}

/// A run directory must be new or empty (but for the log a sweep opened for the run): an
/// earlier run's files are never overwritten.
fn check_fresh_run_dir(dir: &Path) -> Result<(), String> {
    let not_log = |e: &std::fs::DirEntry| e.file_name() != crate::sweep::LOG_FILE;
    match std::fs::read_dir(dir).map(|entries| entries.flatten().any(|e| not_log(&e))) {
        Ok(true) => Err(format!(
            "{}: run directory already holds files; pick another --run-dir",
            dir.display()
        )),
        Ok(false) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(format!("{}: {e}", dir.display())),
    }
}

/// Says which runs a report or plot leaves out, and why.
fn tell_skipped(skipped: &[Skipped]) {
    for skip in skipped {
        eprintln!("cinder: skipped {}: {}", skip.dir.display(), skip.why);
    }
}

fn run_report(args: ReportArgs) -> Result<(), String> {
    let (runs, skipped) = find_runs(&args.runs)?;
    tell_skipped(&skipped);
    if runs.is_empty() {
        return Err("no finished run to report".into());
    }
    let groups = group_runs(runs, args.group_by.as_deref())?;
    let target = args.target.or_else(|| common_target(&groups));
    let boot = args.stats.bootstrap(DEFAULT_REPS);
    print!("{}", crate::report::groups_table(&groups, target, &boot));
    if let [group] = &groups[..] {
        print!("\n{}", crate::report::seeds_table(group, target));
    }
    let table = normalizations(args.stats.normalize.as_deref())?;
    if let Some(across) = across_envs(&groups, &table, &boot) {
        print!("\n{across}");
    }
    if let [a, b] = &args.compare[..] {
        print!("\n{}", compare(a, b, &groups, &boot)?);
    }
    if let Some(baseline) = &args.baseline {
        print!("\n{}", against_baseline(baseline, &groups, &boot)?);
    }
    Ok(())
}

fn run_plot(args: PlotArgs) -> Result<(), String> {
    let mut groups: Vec<RunGroup> = Vec::new();
    for spec in &args.groups {
        let (label, folder) = spec
            .split_once('=')
            .ok_or_else(|| format!("--group {spec:?}: expected LABEL=FOLDER"))?;
        let (mut runs, skipped) = find_runs(&[PathBuf::from(folder)])?;
        tell_skipped(&skipped);
        runs.sort_by_key(|r| r.seed);
        groups.push(RunGroup { label: label.to_string(), columns: Vec::new(), runs });
    }
    if !args.runs.is_empty() {
        let (runs, skipped) = find_runs(&args.runs)?;
        tell_skipped(&skipped);
        groups = group_runs(runs, args.group_by.as_deref())?;
    }
    groups.retain(|g| !g.runs.is_empty());
    if groups.is_empty() {
        return Err("no finished run to plot".into());
    }
    let out = args.out.ok_or("give --out FILE (.svg or .png)")?;
    if args.profile {
        let table = normalizations(args.stats.normalize.as_deref())?;
        let boot = args.stats.bootstrap(DEFAULT_PROFILE_REPS);
        performance_profiles(&out, &args.title, &groups, &table, &boot)?;
        println!("wrote {}", out.display());
        return Ok(());
    }
    let (y_label, target) = match &args.metric {
        Some(column) => {
            for group in &mut groups {
                let runs = std::mem::take(&mut group.runs);
                group.runs = runs
                    .into_iter()
                    .map(|r| r.with_train_metric(column, args.window))
                    .collect::<Result<_, _>>()?;
            }
            (format!("{column} (train.csv, mean of {} updates)", args.window), args.target)
        }
        None => (EVAL_RETURN.to_string(), args.target.or_else(|| common_target(&groups))),
    };
    learning_curves(&out, &args.title, &y_label, &groups, target)?;
    println!("wrote {}", out.display());
    Ok(())
}

fn run_export(args: ExportArgs) -> Result<(), String> {
    if args.output.extension().is_none_or(|e| e != "onnx") {
        return Err(format!("{}: the output must be an .onnx file", args.output.display()));
    }
    let policy = Policy::load(&args.checkpoint).map_err(|e| e.to_string())?;
    let ckpt = policy.checkpoint();
    // An env that gives action masks gets a graph that takes them.
    let mut env = ckpt.config.env.make_copies(1).map_err(|e| e.to_string())?;
    env[0].reset(Some(0)).map_err(|e| e.to_string())?;
    let options = ExportOptions { action_mask: env[0].action_mask().is_some() };
    let out = cinder::export::export_onnx(ckpt, policy.spec(), &args.output, options)
        .map_err(|e| e.to_string())?;
    let inputs = match out.action_mask {
        true => format!(", action_mask bool [batch, {}]", out.logits_dim.unwrap_or(0)),
        false => String::new(),
    };
    let outputs = match out.logits_dim {
        None => format!("action float32 [batch, {}] (mean, unclipped)", out.act_dim),
        Some(width) => format!(
            "logits float32 [batch, {width}], action int64 [batch, {}] (most likely)",
            out.act_dim
        ),
    };
    println!(
        "{}: {} policy for {} ({} env steps), opset {}: input obs float64 [batch, {}] (raw{}){inputs}, \
         output {outputs}; {} bytes",
        args.output.display(),
        ckpt.meta.algo,
        ckpt.meta.env_id,
        ckpt.meta.env_steps,
        cinder::export::OPSET,
        out.obs_dim,
        if out.normalizes_obs { "; normalisation in the graph" } else { "" },
        out.bytes
    );
    Ok(())
}

fn run_bench(args: BenchArgs) -> Result<(), String> {
    match args.what {
        #[cfg(feature = "mujoco")]
        BenchWhat::Env { env } => {
            let options = crate::bench::EnvBenchOptions::default();
            let report = crate::bench::env_bench(&env, &options).map_err(|e| e.to_string())?;
            print!("{report}");
        }
        #[cfg(feature = "gymnasium")]
        BenchWhat::Gymnasium { config, steps, overrides } => {
            print!("{}", crate::bench::gymnasium_bench(&config, steps, &overrides)?)
        }
        BenchWhat::Learner { rounds } => {
            print!("{}", crate::bench::learner_bench(rounds).map_err(|e| e.to_string())?)
        }
        BenchWhat::Train { config, steps, overrides } => {
            print!("{}", crate::bench::train_bench(&config, steps, &overrides)?)
        }
    }
    Ok(())
}
