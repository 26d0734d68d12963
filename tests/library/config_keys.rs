//! The config keys no shipped config sets, each exercised: every one must change what a run
//! does in the way its documentation says (a key that is parsed but ignored fails here).

use std::path::PathBuf;

use cinder::config::Config;
use cinder::envs::{Env, Pendulum};
use cinder::train::{TrainOptions, train};

const PPO: &str = r#"
[env]
id = "Pendulum-v1"
n_envs = 2
[agent]
algo = "ppo"
n_steps = 64
n_epochs = 4
minibatch_size = 32
[train]
total_steps = 512
[eval]
every = 0
episodes = 2
"#;

const A2C: &str = r#"
[env]
id = "Pendulum-v1"
n_envs = 4
[agent]
algo = "a2c"
n_steps = 8
[train]
total_steps = 256
[eval]
every = 0
episodes = 2
"#;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cinder-keys-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// `train.csv` of a run of `base` with `overrides`, as (header, rows).
fn run(base: &str, name: &str, overrides: &[&str]) -> (Vec<String>, Vec<Vec<String>>) {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let config = Config::from_toml_str(base, name, &overrides).unwrap();
    let dir = scratch(name);
    train(&config, &TrainOptions::new(&dir), &mut []).unwrap();
    let text = std::fs::read_to_string(dir.join("train.csv")).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    let mut lines = text.lines().map(|l| l.split(',').map(String::from).collect::<Vec<_>>());
    (lines.next().unwrap(), lines.collect())
}

/// Column `name` of a run's rows.
fn column(log: &(Vec<String>, Vec<Vec<String>>), name: &str) -> Vec<f64> {
    let i = log.0.iter().position(|c| c == name).unwrap_or_else(|| panic!("no column {name}"));
    log.1.iter().map(|row| row[i].parse().unwrap()).collect()
}

#[test]
fn log_every_writes_one_row_per_that_many_updates() {
    // 512 / (64 × 2) = 4 updates.
    assert_eq!(column(&run(PPO, "log1", &[]), "env_steps"), [128.0, 256.0, 384.0, 512.0]);
    assert_eq!(column(&run(PPO, "log2", &["train.log_every=2"]), "env_steps"), [256.0, 512.0]);
}

#[test]
fn target_kl_stops_an_update_early() {
    let full = column(&run(PPO, "kl_off", &[]), "epochs");
    assert!(full.iter().all(|&e| e == 4.0), "{full:?}");
    let stopped = column(&run(PPO, "kl_on", &["agent.target_kl=1e-12"]), "epochs");
    // The first epoch starts at ρ = 1 (KL 0 only on its first minibatch): it stops after it.
    assert!(stopped.iter().all(|&e| e == 1.0), "{stopped:?}");
}

#[test]
fn clip_range_vf_changes_the_value_loss() {
    let plain = column(&run(PPO, "vf_off", &[]), "critic_loss");
    let clipped = column(&run(PPO, "vf_on", &["agent.clip_range_vf=1e-4"]), "critic_loss");
    assert_ne!(plain, clipped);
}

#[test]
fn normalize_advantage_and_adam_eps_change_the_update() {
    let base = run(PPO, "adv_on", &[]);
    let unnormalised = run(PPO, "adv_off", &["agent.normalize_advantage=false"]);
    assert_ne!(column(&base, "actor_loss"), column(&unnormalised, "actor_loss"));
    // With ε = 1 Adam's steps are far smaller than with 1e-5: the policy moves less.
    let eps = run(PPO, "adam_eps", &["agent.adam_eps=1.0"]);
    let kl = |log| column(log, "approx_kl").into_iter().sum::<f64>();
    assert!(kl(&eps) < kl(&base), "KL {} with eps 1, {} with 1e-5", kl(&eps), kl(&base));
}

#[test]
fn a2c_optimizer_eps_changes_the_update() {
    let base = run(A2C, "a2c_eps_default", &[]);
    let eps = run(A2C, "a2c_eps_large", &["agent.optimizer_eps=10.0"]);
    assert_eq!(column(&base, "actor_loss")[0], column(&eps, "actor_loss")[0], "same start");
    assert_ne!(column(&base, "actor_loss"), column(&eps, "actor_loss"));
}

#[test]
fn squash_mean_bounds_the_policy_mean_with_tanh() {
    let spec = Pendulum::new().spec().clone();
    let plain = Config::from_toml_str(PPO, "plain", &[]).unwrap();
    let squashed = Config::from_toml_str(PPO, "squashed", &["nn.squash_mean=true".into()]).unwrap();
    let build = |c: &Config| c.agent.build(&spec, &c.nn, 3);
    let (mut a, mut b) = (build(&plain), build(&squashed));
    let obs: Vec<f32> = (0..30).map(|i| (i as f32 * 0.7).sin() * 50.0).collect();
    let (raw, bounded) = (a.act(&obs, None, true).actions, b.act(&obs, None, true).actions);
    // Pendulum's box is [-2, 2]: μ = 2·tanh(raw μ), the same weights (same seed).
    for (r, s) in raw.iter().zip(&bounded) {
        assert!((2.0 * r.tanh() - s).abs() < 1e-5, "{s} vs 2·tanh({r})");
        assert!(s.abs() <= 2.0);
    }
}
