//! Learning, measured by returns: PPO and A2C with their shipped Pendulum-v1 configs (and PPO
//! with its CartPole-v1 one, which must balance the pole for all 500 steps) and a
//! fixed seed reach a return no unlearned policy reaches (a random policy scores about -1200,
//! the untrained initial policy about the same) within a stated budget of env steps.

use std::path::Path;

use cinder::config::Config;
use cinder::train::{TrainOptions, train};

/// Trains `config` (in configs/) with seed 0 for `steps` env steps, evaluating every 10 000
/// (20 episodes), and returns the best evaluation's mean return and the step of the first
/// evaluation at or above `bound`.
fn best_return(file: &str, steps: u64, bound: f64) -> (f64, Option<u64>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs").join(file);
    let overrides = [
        "train.seed=0".to_string(),
        format!("train.total_steps={steps}"),
        format!("train.target_return={bound}"),
        "eval.every=10000".into(),
        "eval.episodes=20".into(),
    ];
    let config = Config::load(&path, &overrides).unwrap();
    let dir = std::env::temp_dir().join(format!(
        "cinder-learning-{}-{}",
        std::process::id(),
        path.file_stem().unwrap().to_string_lossy()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let summary = train(&config, &TrainOptions::new(&dir), &mut []).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let best = summary.best_eval.expect("evaluations every 10 000 steps").return_mean;
    eprintln!("{file}: best {best:.1}, first at {bound}: {:?}", summary.first_step_at_target);
    (best, summary.first_step_at_target)
}

// Measured on 2026-12-18: best -135.3, first evaluation at or above -300 at 40 960 steps.
#[test]
fn ppo_learns_pendulum_to_minus_300_in_100k_steps() {
    let (best, first) = best_return("ppo_pendulum_no_sde.toml", 100_000, -300.0);
    assert!(first.is_some(), "PPO Pendulum-v1 seed 0: best return {best:.1} in 100k steps");
}

// Measured on 2026-12-18: best -146.6, first evaluation at or above -400 at 100 032 steps.
#[test]
fn a2c_learns_pendulum_to_minus_400_in_200k_steps() {
    let (best, first) = best_return("a2c_pendulum_no_sde.toml", 200_000, -400.0);
    assert!(first.is_some(), "A2C Pendulum-v1 seed 0: best return {best:.1} in 200k steps");
}

// Measured on 2026-12-21: 500 (the time limit, every episode) first at 30 208 steps.
#[test]
fn ppo_balances_cartpole_for_500_steps_in_100k_steps() {
    let (best, first) = best_return("ppo_cartpole.toml", 100_000, 500.0);
    assert!(first.is_some(), "PPO CartPole-v1 seed 0: best return {best:.1} in 100k steps");
}
