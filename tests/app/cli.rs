//! The `cinder` binary end to end: bad input fails in one line and leaves nothing behind; a
//! short run writes its logs and checkpoints; `cinder eval` reproduces `eval.csv`; the same
//! seed gives the same numbers; a checkpoint that does not fit is refused clearly.

use std::path::{Path, PathBuf};

use cinder::logger::tensorboard::read_scalars;

use super::cinder;

fn tmp(name: &str) -> PathBuf {
    super::fresh_tmp("cli", name)
}

const CONFIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/a2c_pendulum_no_sde.toml");
const PPO_CONFIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/ppo_pendulum_no_sde.toml");

/// A short A2C run with two milestones; returns its directory.
fn short_run(name: &str, seed: &str) -> PathBuf {
    let dir = tmp(name);
    let out = cinder(&[
        "train",
        "--config",
        CONFIG,
        "--seed",
        seed,
        "--total-steps",
        "3000",
        "--quiet",
        "--run-dir",
        dir.to_str().unwrap(),
        "--set",
        "eval.every=1000",
        "--set",
        "eval.episodes=3",
        "--set",
        "train.checkpoint_steps=[1000, 2000]",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    dir
}

fn csv(path: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

#[test]
fn bad_input_fails_in_one_line_and_leaves_no_run_dir() {
    let dir = tmp("bad");
    let d = dir.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--config", "/no/such.toml", "--run-dir", d], "/no/such.toml: "),
        (
            &["--config", CONFIG, "--run-dir", d, "--set", "agent.gamma=2"],
            "agent.gamma = 2.0 is not allowed",
        ),
        (&["--config", CONFIG, "--run-dir", d, "--set", "agent.bogus=1"], "unknown field `bogus`"),
        (&["--config", CONFIG, "--run-dir", d, "--set", "nokey"], "expected section.key=value"),
        (
            &["--config", CONFIG, "--run-dir", d, "--seed", "abc"],
            "invalid value 'abc' for '--seed <N>'",
        ),
        (
            &["--config", CONFIG, "--run-dir", d, "--set", "nn.sde_sample_freq=0"],
            "nn.sde_sample_freq = 0 is not allowed (allowed: -1 (once per rollout) or >= 1 (steps))",
        ),
        (&["eval", "--checkpoint", d], "not a checkpoint"),
    ];
    for (args, want) in cases {
        let out = cinder(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains(want), "{args:?}: {stderr}");
        assert!(!dir.exists(), "{args:?} left {d}");
    }
}

#[test]
fn argument_errors_keep_clap_detail_on_one_line() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["plot"],
            "cinder: the following required arguments were not provided: --group \
             <LABEL=FOLDER>, --out <FILE> (see `cinder plot --help`)",
        ),
        (
            &["train", "--confg", "x.toml"],
            "cinder: unexpected argument '--confg' found; a similar argument exists: \
             '--config' (see `cinder train --help`)",
        ),
        (
            &["trian"],
            "cinder: unrecognized subcommand 'trian'; a similar subcommand exists: 'train' \
             (see `cinder --help`)",
        ),
    ];
    for (args, want) in cases {
        let out = cinder(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert_eq!(String::from_utf8_lossy(&out.stderr), format!("{want}\n"), "{args:?}");
    }
}

#[test]
fn a_run_writes_logs_checkpoints_and_eval_reproduces_them() {
    let dir = short_run("run", "3");
    for f in [
        "config.toml",
        "train.csv",
        "eval.csv",
        "summary.json",
        "last/meta.json",
        "best/model.bpk",
        "checkpoints/step_1000/optimizer.json",
        "checkpoints/step_2000/normalizers.json",
    ] {
        assert!(dir.join(f).exists(), "missing {f}");
    }
    let eval = csv(&dir.join("eval.csv"));
    assert_eq!(eval[0], ["env_steps", "return_mean", "return_std", "episodes"]);
    let steps: Vec<u64> = eval[1..].iter().map(|r| r[0].parse().unwrap()).collect();
    assert_eq!(steps[0], 0);
    assert!(steps.windows(2).all(|w| w[0] < w[1]) && *steps.last().unwrap() >= 3000, "{steps:?}");

    let train = csv(&dir.join("train.csv"));
    for col in ["env_steps", "actor_loss", "critic_loss", "entropy", "lr", "sps"] {
        assert!(train[0].iter().any(|c| c == col), "train.csv lacks {col}");
    }

    // TensorBoard holds the same evaluations.
    let tb = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.file_name().unwrap().to_string_lossy().starts_with("events.out.tfevents"))
        .unwrap();
    let scalars = read_scalars(&tb).unwrap();
    let tb_eval: Vec<(i64, f32)> =
        scalars.iter().filter(|s| s.tag == "eval/return_mean").map(|s| (s.step, s.value)).collect();
    let csv_eval: Vec<(i64, f32)> = eval[1..]
        .iter()
        .map(|r| (r[0].parse().unwrap(), r[1].parse::<f64>().unwrap() as f32))
        .collect();
    assert_eq!(tb_eval, csv_eval);
    assert!(scalars.iter().any(|s| s.tag == "train/critic_loss"));

    // `cinder eval` on the last checkpoint gives the last row of eval.csv exactly.
    let out = cinder(&["eval", "--checkpoint", dir.join("last").to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let last = eval.last().unwrap();
    assert_eq!(json["return_mean"].as_f64().unwrap(), last[1].parse::<f64>().unwrap());
    assert_eq!(json["env_steps"].as_u64().unwrap(), last[0].parse::<u64>().unwrap());

    // And at a milestone.
    let out = cinder(&[
        "eval",
        "--checkpoint",
        dir.join("checkpoints/step_1000").to_str().unwrap(),
        "--json",
    ]);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let row = eval
        .iter()
        .find(|r| r[0] == json["env_steps"].as_u64().unwrap().to_string())
        .expect("milestone row");
    assert_eq!(json["return_mean"].as_f64().unwrap(), row[1].parse::<f64>().unwrap());

    // An existing run is never overwritten.
    let out = cinder(&["--config", CONFIG, "--run-dir", dir.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("already holds files"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn same_seed_same_numbers() {
    let (a, b, c) = (short_run("det-a", "5"), short_run("det-b", "5"), short_run("det-c", "6"));
    // Wall-clock columns differ; everything else is equal.
    let strip = |d: &Path| -> Vec<Vec<String>> {
        let rows = csv(&d.join("train.csv"));
        let keep: Vec<usize> = (0..rows[0].len())
            .filter(|&i| !["wall_s", "sps"].contains(&rows[0][i].as_str()))
            .collect();
        rows.iter().map(|r| keep.iter().map(|&i| r[i].clone()).collect()).collect()
    };
    assert_eq!(strip(&a), strip(&b));
    assert_eq!(csv(&a.join("eval.csv")), csv(&b.join("eval.csv")));
    assert_ne!(csv(&a.join("eval.csv")), csv(&c.join("eval.csv")));
    for d in [a, b, c] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn a_checkpoint_that_does_not_fit_is_refused() {
    let dir = tmp("ppo");
    let out = cinder(&[
        "--config",
        PPO_CONFIG,
        "--total-steps",
        "600",
        "--quiet",
        "--run-dir",
        dir.to_str().unwrap(),
        "--set",
        "agent.n_steps=64",
        "--set",
        "eval.episodes=2",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let config = dir.join("last/config.toml");
    let text = std::fs::read_to_string(&config).unwrap();
    std::fs::write(&config, text.replace("actor_hidden = [64, 64]", "actor_hidden = [32]"))
        .unwrap();
    let out = cinder(&["eval", "--checkpoint", dir.join("last").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("model.bpk does not fit this network"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");

    // Normaliser statistics that do not match the config are named, not used.
    std::fs::write(&config, text).unwrap();
    std::fs::write(dir.join("last/normalizers.json"), r#"{"obs":null,"reward":null}"#).unwrap();
    let out = cinder(&["eval", "--checkpoint", dir.join("last").to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("normalizers.json: reward statistics are missing, but config.toml has train.normalize_reward = true"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_config_reference_is_the_committed_page_and_loads_as_the_defaults() {
    let out = cinder(&["config", "--defaults", "--markdown"]);
    assert!(out.status.success());
    let page =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/reference/config.md"))
            .unwrap();
    assert!(
        String::from_utf8_lossy(&out.stdout) == page,
        "docs/reference/config.md is out of date: run `cargo run --release -- config --defaults --markdown > docs/reference/config.md`"
    );
    let toml = cinder(&["config", "--defaults"]).stdout;
    let parsed =
        cinder::config::Config::from_toml_str(&String::from_utf8(toml).unwrap(), "ref", &[]);
    assert_eq!(parsed.unwrap(), cinder::config::Config::default());
    let keys = ["target_kl", "clip_range_vf", "squash_mean", "sde", "sde_sample_freq"];
    for key in keys.into_iter().chain(["n_step_returns", "log_every"]) {
        assert!(page.contains(&format!("{key} =")), "{key} missing from the reference");
    }
}
