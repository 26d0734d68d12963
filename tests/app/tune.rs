//! `cinder tune` end to end, on tiny PPO Pendulum studies: bad input fails in one line before
//! anything starts; the study database holds the finished trials with their parameters and
//! intermediate values; `--status` prints them and writes the plots; `best.toml` loads as a
//! config; the same command with more trials runs exactly the new ones; one worker samples and
//! scores the same study twice; the median pruner cuts the steps trained; a second process
//! joins with `--worker`; a worker with nothing to claim waits for trials running elsewhere and
//! replaces one whose worker dies; a worker killed with SIGKILL loses only its trial in flight,
//! and a study stopped by SIGINT continues to its number of trials; `--stop-after-steps` scores
//! trials at an early evaluation of runs that keep the full budget's schedule.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use super::cinder;

fn tmp(name: &str) -> PathBuf {
    super::fresh_tmp("tune", name)
}

const PPO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/ppo_pendulum_no_sde.toml");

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

/// A longer study of one worker (8 evaluations of 1024 steps per trial), `extra` appended.
fn slow_args(out: &Path, trials: &str, extra: &[&str]) -> Vec<String> {
    let mut args = tune_args(out, trials);
    let at = |args: &[String], flag: &str| args.iter().position(|a| a == flag).unwrap() + 1;
    let i = at(&args, "--total-steps");
    args[i] = "8192".into();
    let i = at(&args, "--jobs");
    args[i] = "1".into();
    args.extend(extra.iter().map(|s| s.to_string()));
    args
}

fn spawn(args: &[String]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_cinder"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cinder starts")
}

/// `cinder tune --status DIR`'s output.
fn status(dir: &Path) -> String {
    let out = cinder(&["tune", "--status", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// Waits (up to two minutes) until the study in `dir` has `n` complete trials.
fn wait_for_complete(dir: &Path, n: usize) {
    let t0 = Instant::now();
    loop {
        if dir.join("study.sqlite").is_file() {
            let text = status(dir);
            if trial_lines(&text).iter().filter(|l| l.contains(" complete ")).count() >= n {
                return;
            }
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no {n} complete trials in {}",
            dir.display()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// The trial lines of a status, without their workers' timing: what must repeat.
fn trial_lines(status: &str) -> Vec<String> {
    status.lines().filter(|l| l.starts_with("trial ")).map(str::to_string).collect()
}

/// "env steps trained ...: N" of a status.
fn steps_trained(status: &str) -> u64 {
    let line = status.lines().find(|l| l.starts_with("env steps trained")).expect("a steps line");
    line.rsplit(' ').next().unwrap().parse().unwrap()
}

fn finished(status: &str) -> usize {
    trial_lines(status)
        .iter()
        .filter(|l| l.contains(" complete ") || l.contains(" pruned "))
        .count()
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
    let text = status(&dir);
    assert_eq!(finished(&text), 4, "{text}");
    assert!(text.contains("4 trials (study of 4): 4 complete, 0 pruned, 0 failed"), "{text}");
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
    assert!(text.contains("6 trials (study of 6): "), "{text}");
    assert_eq!(finished(&text), 6, "{text}");
    assert!(!dir.join("trial_6").exists(), "a 7th trial ran");
    assert!(status(&dir).contains("6 trials (study of 6):"));
    // Another study in the same folder is refused, naming the difference.
    let mut other = tune_args(&dir, "6");
    other.extend(["--startup-trials".to_string(), "3".to_string()]);
    let out = cinder(&other.iter().map(String::as_str).collect::<Vec<_>>());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--startup-trials: the study has 10, this command gives 3"),
        "{stderr}"
    );
    for plot in ["history.svg", "history.png", "params.svg", "params.png"] {
        let bytes = std::fs::metadata(dir.join(plot)).map(|m| m.len()).unwrap_or(0);
        assert!(bytes > 1000, "{plot}: {bytes} bytes");
    }
    // One worker: the same study again samples the same values and scores the same.
    let again = tmp("again");
    let args = slow_args(&again, "3", &[]);
    let first = cinder(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    let twice = tmp("twice");
    let args = slow_args(&twice, "3", &[]);
    assert!(cinder(&args.iter().map(String::as_str).collect::<Vec<_>>()).status.success());
    assert_eq!(trial_lines(&status(&again)), trial_lines(&status(&twice)));
    for d in [dir, again, twice] {
        std::fs::remove_dir_all(&d).unwrap();
    }
}

/// The rows of a run's CSV log, without its header.
fn csv_rows(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect()
}

#[test]
fn stop_after_steps_scores_each_trial_early_in_a_full_runs_schedule() {
    let dir = tmp("stop_after");
    let mut args = slow_args(&dir, "2", &["--stop-after-steps", "2048", "--pruner", "none"]);
    let i = args.iter().position(|a| a == "--total-steps").unwrap() + 1;
    args[i] = "20480".into();
    let out = cinder(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = status(&dir);
    assert!(text.contains("2 trials (study of 2): 2 complete, 0 pruned, 0 failed"), "{text}");
    // The tiny runs' batch is 2 envs x 256 steps: the evaluation due at 2048 is each run's
    // last, and training stops one update later, with the learning rate annealed over 20480.
    for n in 0..2 {
        let run = dir.join(format!("trial_{n}/s0"));
        let evals = csv_rows(&run.join("eval.csv"));
        let steps: Vec<&str> = evals.iter().map(|r| r[0].as_str()).collect();
        assert_eq!(steps, ["0", "1024", "2048"], "trial {n}");
        let train = csv_rows(&run.join("train.csv"));
        let last = train.last().unwrap();
        assert_eq!(last[0], "2560", "trial {n}");
        let (first, lr): (f64, f64) = (train[0][11].parse().unwrap(), last[11].parse().unwrap());
        assert!(lr > 0.8 * first, "trial {n}: lr {lr} at 2560 of 20480 steps, {first} at first");
    }
    // The best trial's value is its evaluation at the stop, and best.toml is the full run.
    let best = text.lines().find(|l| l.starts_with("best: trial ")).unwrap();
    let n: u64 = best["best: trial ".len()..].split(' ').next().unwrap().parse().unwrap();
    let evals = csv_rows(&dir.join(format!("trial_{n}/s0/eval.csv")));
    let value: f64 = evals.last().unwrap()[1].parse().unwrap();
    assert!(best.contains(&format!("(final {value:.4})")), "{best} against {value}");
    let config = cinder::Config::load(&dir.join("best.toml"), &[]).unwrap();
    assert_eq!(config.train.total_steps, 20480);
    // The same folder with another stop is another study.
    let mut other = args.clone();
    let i = other.iter().position(|a| a == "--stop-after-steps").unwrap() + 1;
    other[i] = "4096".into();
    let out = cinder(&other.iter().map(String::as_str).collect::<Vec<_>>());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--stop-after-steps: the study has 2048, this command gives 4096"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_median_pruner_cuts_the_steps_trained() {
    // A wide learning-rate range, so that some trials are clearly worse early on.
    let run = |pruner: &str| {
        let dir = tmp(&format!("prune-{pruner}"));
        let mut args = slow_args(&dir, "12", &["--pruner", pruner, "--startup-trials", "6"]);
        let i = args.iter().position(|a| a == "agent.lr=loguniform:1e-4:3e-3").unwrap();
        args[i] = "agent.lr=loguniform:1e-6:1e-2".into();
        let out = cinder(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = status(&dir);
        std::fs::remove_dir_all(&dir).unwrap();
        text
    };
    let (none, median) = (run("none"), run("median"));
    assert!(none.contains("12 complete, 0 pruned"), "{none}");
    let pruned = median.lines().filter(|l| l.contains(" pruned ")).count();
    assert!(pruned >= 1, "nothing pruned:\n{median}");
    let (all, cut) = (steps_trained(&none), steps_trained(&median));
    assert_eq!(all, 12 * 8192);
    assert!(cut < all, "pruning trained {cut} steps, without {all}");
    // The first trials (before any pruning) are the same in both.
    assert_eq!(trial_lines(&none)[..5], trial_lines(&median)[..5]);
}

#[test]
fn a_second_process_joins_with_worker() {
    let dir = tmp("workers");
    let mut first = spawn(&slow_args(&dir, "4", &[]));
    wait_for_complete(&dir, 0);
    let second = cinder(&["tune", "--worker", dir.to_str().unwrap(), "--jobs", "1"]);
    assert!(second.status.success(), "{}", String::from_utf8_lossy(&second.stderr));
    assert!(first.wait().unwrap().success());
    let text = status(&dir);
    assert!(text.contains("4 trials (study of 4): 4 complete"), "{text}");
    assert_eq!(processes_that_ran_trials(&dir), 2, "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_worker_with_nothing_to_claim_waits_and_replaces_a_trial_lost_meanwhile() {
    let dir = tmp("wait");
    let out = run_tune(&dir, "2");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // A third trial, claimed by a live process of this host (a `sleep`) that will die without
    // finishing it: the study's last place is taken while the worker below starts.
    let mut claimer = Command::new("sleep").arg("3").spawn().unwrap();
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap();
    let storage =
        cinder::tune::open_storage(&dir.join("study.sqlite").display().to_string()).unwrap();
    storage.set_target(3).unwrap();
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap();
    let ghost = format!("{}:{}:0", host.trim(), claimer.id());
    assert_eq!(storage.claim_trial(3, &ghost, now.as_secs_f64()).unwrap(), Some(2));
    let worker = spawn(&["tune".into(), "--worker".into(), dir.display().to_string()]);
    claimer.wait().unwrap();
    let out = worker.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = status(&dir);
    assert!(text.contains("3 complete, 0 pruned, 1 failed (1 of them interrupted)"), "{text}");
    assert!(text.contains("[interrupted: its worker is gone]"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// How many processes ran the study's trials: the distinct pids of the trials' workers
/// (`host:pid:thread`), read through the library.
fn processes_that_ran_trials(dir: &Path) -> usize {
    let storage =
        cinder::tune::open_storage(&dir.join("study.sqlite").display().to_string()).unwrap();
    let trials = storage.trials().unwrap();
    let pids: std::collections::BTreeSet<String> =
        trials.iter().map(|t| t.worker.split(':').nth(1).unwrap().to_string()).collect();
    pids.len()
}

#[test]
fn sigkill_loses_only_the_trial_in_flight_and_sigint_stops_cleanly() {
    let dir = tmp("kill");
    let args = slow_args(&dir, "4", &[]);
    let mut child = spawn(&args);
    wait_for_complete(&dir, 1);
    child.kill().unwrap();
    child.wait().unwrap();
    let text = status(&dir);
    let complete: Vec<String> =
        trial_lines(&text).into_iter().filter(|l| l.contains(" complete ")).collect();
    assert!(!complete.is_empty(), "{text}");
    // Killed between two trials there is none in flight.
    let in_flight = usize::from(text.contains(", 1 running"));
    // The same command again: the killed worker's trial is marked failed (interrupted) and
    // replaced; every trial finished before the kill is intact.
    let out = cinder(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = status(&dir);
    let after = trial_lines(&text);
    for line in &complete {
        assert!(after.contains(line), "{line} lost:\n{text}");
    }
    let counts =
        format!("4 complete, 0 pruned, {in_flight} failed ({in_flight} of them interrupted)");
    assert!(text.contains(&counts), "{text}");
    let lost = after.iter().filter(|l| l.contains("[interrupted: its worker is gone]")).count();
    assert_eq!(lost, in_flight, "{text}");
    std::fs::remove_dir_all(&dir).unwrap();

    // SIGINT: the trial in flight stops after its update, is recorded interrupted, the process
    // exits 130; the same command continues to 4 counted trials.
    let dir = tmp("int");
    let args = slow_args(&dir, "4", &[]);
    let child = spawn(&args);
    wait_for_complete(&dir, 1);
    let pid = child.id().to_string();
    assert!(Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("stopped; continue with `cinder tune"));
    let out = cinder(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = status(&dir);
    assert!(text.contains("4 complete, 0 pruned"), "{text}");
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
        (&["--space", "agent.lr=uniform:1e-4:1e-3", "--objective", "mean"], "final, auc, best"),
        (&["--space", "agent.lr=uniform:1e-4:1e-3", "--pruner", "x"], "none, median, halving"),
        (&["--space", "agent.lr=uniform:0:1e-3"], "agent.lr = 0.0 is not allowed"),
        (
            &[
                "--space",
                "agent.lr=uniform:1e-4:1e-3",
                "--storage",
                "postgres://nobody@127.0.0.1:1/x",
            ],
            "cannot connect",
        ),
        (
            &["--space", "agent.lr=uniform:1e-4:1e-3", "--stop-after-steps", "200000"],
            "--stop-after-steps 200000 is not below --total-steps 200000",
        ),
        (
            &["--space", "agent.lr=uniform:1e-4:1e-3", "--stop-after-steps", "15000"],
            "not a multiple of eval.every (10000)",
        ),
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
