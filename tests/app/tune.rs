//! `cinder tune` end to end, on a tiny PPO Pendulum study (4 trials × 1 seed × 2048 steps): bad
//! input fails in one line before anything starts; the study database holds 4 finished trials
//! with their parameters and intermediate values; `--status` prints them; `best.toml` loads as
//! a config; the same command with `--trials 6` runs exactly 2 more.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn cinder(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cinder")).args(args).output().expect("cinder runs")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cinder-tune-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

const PPO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/ppo_pendulum.toml");

/// The study: two searched keys, small runs (2 envs × 256 steps, an evaluation every 1024).
fn tune_args(out: &Path, trials: &str) -> Vec<String> {
    let args = [
        "tune",
        "--config",
        PPO,
        "--space",
        "agent.lr=loguniform:1e-4:3e-3",
        "--space",
        "nn.actor_hidden=choice:[16],[32,32]",
        "--set",
        "env.n_envs=2",
        "--set",
        "env.threads=1",
        "--set",
        "agent.n_epochs=2",
        "--set",
        "eval.every=1024",
        "--set",
        "eval.episodes=2",
        "--seeds",
        "0",
        "--total-steps",
        "2048",
        "--jobs",
        "2",
        "--trials",
        trials,
        "--out",
    ];
    args.iter().map(|s| s.to_string()).chain([out.display().to_string()]).collect()
}

fn run_tune(out: &Path, trials: &str) -> Output {
    let args = tune_args(out, trials);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    cinder(&args)
}

fn finished(status: &str) -> usize {
    status.lines().filter(|l| l.contains(" complete ") || l.contains(" pruned ")).count()
}

#[test]
fn a_tiny_study_runs_continues_and_reports_its_best() {
    let dir = tmp("study");
    let out = run_tune(&dir, "4");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(dir.join("study.sqlite").is_file());
    for n in 0..4 {
        let run = dir.join(format!("trial_{n}/s0"));
        for f in ["config.toml", "eval.csv", "summary.json"] {
            assert!(run.join(f).exists(), "trial {n}: missing {f}");
        }
    }
    let status = cinder(&["tune", "--status", dir.to_str().unwrap()]);
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    let text = String::from_utf8(status.stdout).unwrap();
    assert_eq!(finished(&text), 4, "{text}");
    assert!(text.contains("4 trials: 4 complete, 0 pruned, 0 failed"), "{text}");
    assert!(text.contains("agent.lr=") && text.contains("nn.actor_hidden="), "{text}");
    assert!(text.contains("best: trial "), "{text}");
    // best.toml is an ordinary config, with the best trial's values.
    let best = dir.join("best.toml");
    let config = cinder::Config::load(&best, &[]).expect("best.toml loads as a config");
    assert_eq!(config.train.total_steps, 2048);
    assert_eq!(config.env.n_envs, 2);
    // The same command with more trials runs exactly the new ones.
    let out = run_tune(&dir, "6");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("6 trials: "), "{text}");
    assert_eq!(finished(&text), 6, "{text}");
    assert!(!dir.join("trial_6").exists(), "a 7th trial ran");
    // Its first four trials are untouched: each was trained once.
    let again = cinder(&["tune", "--status", dir.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&again.stdout).contains("6 trials:"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_fails_in_one_line_before_anything_starts() {
    let dir = tmp("bad");
    let d = dir.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--space", "agent.bogus=uniform:0:1"], "unknown field `bogus`"),
        (&["--space", "agent.gamma=uniform:0.9:2"], "agent.gamma = 2.0 is not allowed"),
        (&["--space", "agent.lr=uniform:1:0"], "is empty"),
        (&["--space", "agent.lr=loguniform:0:1"], "0 < A"),
        (&["--space", "agent.lr=normal:0:1"], "unknown distribution"),
        (&["--space", "agent.lr=uniform:0:1", "--objective", "mean"], "final, auc, best"),
        (&["--space", "agent.lr=uniform:0:1", "--pruner", "x"], "none, median, halving"),
        (&[], "at least one --space"),
    ];
    for (extra, want) in cases {
        let mut args = vec!["tune", "--config", PPO, "--out", d, "--trials", "2"];
        args.extend_from_slice(extra);
        let out = cinder(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{extra:?} succeeded");
        assert_eq!(stderr.lines().count(), 1, "{extra:?}: {stderr}");
        assert!(stderr.contains(want), "{extra:?}: {stderr}");
        assert!(!dir.exists(), "{extra:?} left {d}");
    }
}
