//! `cinder eval --yardstick`: a policy's regrets against the committed Pendulum optimum
//! (`data/pendulum_yardstick.json`) add up to its return difference, per episode, per kind
//! and overall; a yardstick for other episodes is refused, naming both sets.

use std::path::{Path, PathBuf};
use std::process::Output;

use super::cinder;

const CONFIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/ppo_pendulum_no_sde.toml");
const YARDSTICK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/pendulum_yardstick.json");

fn tmp(name: &str) -> PathBuf {
    super::fresh_tmp("yardstick", name)
}

/// A short PPO run on Pendulum; returns its `last` checkpoint.
fn short_run(dir: &Path) -> PathBuf {
    let out = cinder(&[
        "train",
        "--config",
        CONFIG,
        "--total-steps",
        "4096",
        "--quiet",
        "--run-dir",
        dir.to_str().unwrap(),
        "--set",
        "eval.every=0",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    dir.join("last")
}

fn eval(ckpt: &Path, yardstick: &str, extra: &[&str]) -> Output {
    let mut args = vec!["eval", "--checkpoint", ckpt.to_str().unwrap(), "--yardstick", yardstick];
    args.extend_from_slice(extra);
    cinder(&args)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

/// Checks one `--json` answer against the yardstick set it was played on.
fn check_regret_adds_up(json: &serde_json::Value, set: &serde_json::Value) {
    let returns: Vec<f64> =
        json["returns"].as_array().unwrap().iter().map(|r| r.as_f64().unwrap()).collect();
    let episodes = json["regret"]["episodes"].as_array().unwrap();
    let file = set["per_episode"].as_array().unwrap();
    assert_eq!(episodes.len(), file.len());
    assert_eq!(returns.len(), file.len());
    for ((e, f), ret) in episodes.iter().zip(file).zip(&returns) {
        let opt = f["optimum"].as_f64().unwrap();
        assert_eq!(e["optimum"].as_f64().unwrap(), opt);
        assert_eq!(e["policy_return"].as_f64().unwrap(), *ret);
        assert!(close(e["regret"].as_f64().unwrap(), opt - ret), "{e}");
        // A barely trained policy does not beat optimal control on any start.
        assert!(opt - ret > 0.0, "return {ret} above the optimum {opt}");
        assert_eq!(e["kind"], f["kind"]);
    }
    let n = returns.len() as f64;
    let return_mean = returns.iter().sum::<f64>() / n;
    assert!(close(json["return_mean"].as_f64().unwrap(), return_mean));
    let optimum_mean = set["optimum_mean"].as_f64().unwrap();
    let regret_mean = json["regret_mean"].as_f64().unwrap();
    assert!(close(regret_mean, optimum_mean - return_mean), "{regret_mean} vs {optimum_mean}");
    // The kinds partition the episodes, and their sums make up the total.
    let kinds = json["regret"]["by_kind"].as_array().unwrap();
    let count: u64 = kinds.iter().map(|k| k["count"].as_u64().unwrap()).sum();
    assert_eq!(count, returns.len() as u64);
    let sum: f64 = kinds.iter().map(|k| k["sum"].as_f64().unwrap()).sum();
    assert!(close(sum / n, regret_mean));
    for k in kinds {
        let diff = k["optimum_sum"].as_f64().unwrap() - k["return_sum"].as_f64().unwrap();
        assert!(close(k["sum"].as_f64().unwrap(), diff), "{k}");
    }
}

#[test]
fn regrets_add_up_to_the_return_difference_and_a_wrong_set_is_refused() {
    let dir = tmp("run");
    let ckpt = short_run(&dir);
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(YARDSTICK).unwrap()).unwrap();
    let sets = file["sets"].as_array().unwrap();
    let fixed = sets.iter().find(|s| s["seed"] == 777 && s["episodes"] == 100).expect("fixed set");

    let out = eval(&ckpt, YARDSTICK, &["--seed", "777", "--episodes", "100", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    check_regret_adds_up(&serde_json::from_slice(&out.stdout).unwrap(), fixed);

    // A run seed's own evaluation episodes, chosen by run seed; and the text report.
    let seed3 = sets.iter().find(|s| s["label"].as_str().unwrap().ends_with("run seed 3"));
    let out = eval(&ckpt, YARDSTICK, &["--episodes-of-run-seed", "3", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    check_regret_adds_up(&serde_json::from_slice(&out.stdout).unwrap(), seed3.unwrap());
    let out = eval(&ckpt, YARDSTICK, &["--seed", "777", "--episodes", "100"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("\nall | 100 | "), "{text}");
    assert!(text.contains("two swings"), "{text}");

    // Another episode count of the same seed, and a seed the file lacks.
    for (seed, episodes) in [("777", "20"), ("778", "100")] {
        let out = eval(&ckpt, YARDSTICK, &["--seed", seed, "--episodes", episodes]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!("seed {seed} with {episodes} episodes")), "{err}");
        assert!(err.contains("seed 777 with 100 episodes"), "{err}");
        assert!(out.stdout.is_empty());
    }

    // A file whose start states are not the env's, or for another env.
    let mut wrong = file.clone();
    wrong["sets"][0]["per_episode"][5]["start_obs"][2] = serde_json::json!(0.123);
    let mut other_env = file.clone();
    other_env["env"] = serde_json::json!("Walker2d-v4");
    for (name, bad, expect) in [
        ("start.json", wrong, "episode 5: the yardstick's start observation"),
        ("env.json", other_env, "for env Walker2d-v4, the checkpoint's env is Pendulum-v1"),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, bad.to_string()).unwrap();
        let seed = bad_set_seed(&file);
        let out = eval(&ckpt, path.to_str().unwrap(), &["--seed", &seed, "--episodes", "20"]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expect), "{err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The evaluation seed of the file's first set (a run seed's 20 episodes).
fn bad_set_seed(file: &serde_json::Value) -> String {
    assert_eq!(file["sets"][0]["episodes"], 20);
    file["sets"][0]["seed"].as_u64().unwrap().to_string()
}
