//! `cinder eval`: a checkpoint's deterministic policy played on the run's evaluation episodes
//! (or others), with its regret against a yardstick; and the seed choice and result line that
//! `cinder render` shares with it.

use std::path::{Path, PathBuf};

use clap::Args;

use cinder::checkpoint::Checkpoint;
use cinder::config::Config;
use cinder::envs::VecEnv;
use cinder::eval::EvalResult;
use cinder::policy::Policy;
use cinder::train::{build_venv, eval_seed};
use cinder::yardstick::{Yardstick, YardstickSet};

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// A checkpoint folder: RUN/last, RUN/best or RUN/checkpoints/step_N.
    #[arg(long, value_name = "PATH")]
    checkpoint: PathBuf,
    /// Episodes, each on its own env copy [default: the run's eval.episodes].
    #[arg(long, value_name = "N")]
    episodes: Option<usize>,
    /// Evaluation seed [default: the run's own, as in its eval.csv].
    #[arg(long, value_name = "N", conflicts_with = "episodes_of_run_seed")]
    seed: Option<u64>,
    /// Play the evaluation episodes of the run with this train.seed (to compare policies on
    /// the same start states).
    #[arg(long, value_name = "N")]
    episodes_of_run_seed: Option<u64>,
    /// Print the regret against this yardstick file (best known return per episode, such as
    /// data/pendulum_yardstick.json) per episode and by kind of start; it must hold the
    /// evaluation's set (same seed and episode count).
    #[arg(long, value_name = "FILE")]
    yardstick: Option<PathBuf>,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `cinder eval`; the error is one line for the user.
pub fn run(args: EvalArgs) -> Result<(), String> {
    let mut policy = Policy::load(&args.checkpoint).map_err(|e| e.to_string())?;
    let ckpt = policy.checkpoint().clone();
    let config = &ckpt.config;
    let episodes = args.episodes.unwrap_or(config.eval.episodes);
    if episodes == 0 {
        return Err("--episodes must be at least 1".into());
    }
    let mut venv = build_venv(config, episodes).map_err(|e| e.to_string())?;
    let spec = venv.spec().clone();
    let seed = chosen_eval_seed(config, args.seed, args.episodes_of_run_seed);
    let set = match &args.yardstick {
        Some(path) => Some(yardstick_set(path, &mut venv, seed, episodes)?),
        None => None,
    };
    let result = policy.evaluate(&mut venv, seed).map_err(|e| e.to_string())?;
    let regret = match &set {
        Some(set) => Some(set.regret(&result).map_err(|e| e.to_string())?),
        None => None,
    };
    if args.json {
        let json = serde_json::json!({
            "checkpoint": args.checkpoint.display().to_string(),
            "env": spec.id,
            "algo": ckpt.meta.algo,
            "env_steps": ckpt.meta.env_steps,
            "seed": seed,
            "episodes": episodes,
            "return_mean": result.mean(),
            "return_std": result.std(),
            "returns": result.returns,
            "lengths": result.lengths,
            "regret_mean": regret.as_ref().map(|r| r.mean()),
            "regret": regret,
        });
        println!("{json}");
    } else {
        println!("{}", eval_line(&args.checkpoint, &ckpt, &result, seed));
        if let Some(regret) = regret {
            print!("{}", regret.render());
        }
    }
    Ok(())
}

/// The set of the yardstick file at `path` that `venv` plays with `seed`, checked against
/// the env's start observations.
fn yardstick_set(
    path: &Path,
    venv: &mut VecEnv,
    seed: u64,
    episodes: usize,
) -> Result<YardstickSet, String> {
    let file = Yardstick::load(path).map_err(|e| e.to_string())?;
    let set = file
        .set_for(&venv.spec().id, seed, episodes)
        .map_err(|e| format!("{}: {e}", path.display()))?
        .clone();
    let obs = venv.reset(seed).map_err(|e| e.to_string())?;
    set.check_starts(&obs).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(set)
}

/// The evaluation seed `--seed` / `--episodes-of-run-seed` choose for a checkpoint of the run
/// configured by `config` (`cinder eval` and `cinder render`): the given seed, else that of
/// the run with train.seed `run_seed`, else the run's own.
pub fn chosen_eval_seed(config: &Config, seed: Option<u64>, run_seed: Option<u64>) -> u64 {
    match (seed, run_seed) {
        (Some(seed), _) => seed,
        (None, Some(run_seed)) => {
            let mut other = config.clone();
            other.train.seed = run_seed;
            eval_seed(&other)
        }
        (None, None) => eval_seed(config),
    }
}

/// `cinder eval`'s one-line result for the checkpoint in `dir`.
pub fn eval_line(dir: &Path, ckpt: &Checkpoint, result: &EvalResult, seed: u64) -> String {
    format!(
        "{} ({} on {}, {} env steps): return {:.2} ± {:.2} over {} episodes (seed {seed})",
        dir.display(),
        ckpt.meta.algo,
        ckpt.config.env.id,
        ckpt.meta.env_steps,
        result.mean(),
        result.std(),
        result.returns.len()
    )
}
